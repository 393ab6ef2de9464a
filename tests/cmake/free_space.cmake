# Exact planar free space (CGAL).
weave_add_test(free_space_tests SOURCES geometry/free_space_test.cpp DEPS weave_free_space)
# Free space in the placement graph and the solver (blocked motions without motion planning).
weave_add_test(free_space_solver_tests SOURCES solver/free_space_solver_test.cpp DEPS weave_solver)
