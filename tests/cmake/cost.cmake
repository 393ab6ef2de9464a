# Cost improvement end to end (solver/src/refinement_loop.cpp, docs/encoding.md "Costs").
weave_add_test(cost_tests SOURCES solver/cost_improvement_test.cpp DEPS weave_solver)
