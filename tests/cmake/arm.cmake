# Table-top problems with a fixed-base arm (docs/arms.md): the arm placement graph, solving, plan
# output and validation of joint-space plans.
weave_add_test(arm_tests
  SOURCES solver/arm_sussman_test.cpp
  DEPS weave_solver)

# Towers of Hanoi, blocks world 5-8 and benchmark problem 2 (examples/panda_table): solved,
# validated, the stacking rule (may_stand_on) enforced.
weave_add_test(arm_hanoi_tests
  SOURCES solver/arm_hanoi_test.cpp
  DEPS weave_solver)
# Hanoi with 5 discs: 31 moves, 10 s alone, up to 45 s on a loaded 2-core machine (31 SMT
# horizons), above the budget of an ordinary test; labelled slow (ctest -LE slow leaves it out).
add_test(NAME arm.hanoi5
         COMMAND ${CMAKE_COMMAND} -E env WEAVE_SLOW_TESTS=1 $<TARGET_FILE:arm_hanoi_tests>
                 --gtest_filter=ArmHanoiTest.SolvesHanoiWithFiveDiscs)
set_tests_properties(arm.hanoi5 PROPERTIES LABELS slow TIMEOUT 600)

# Stacking objects of different heights (examples/panda_table/mixed_heights_*.yaml): placements
# at the sums of the heights below, supports by matching tops, both examples solved and validated.
weave_add_test(arm_stacking_tests
  SOURCES solver/arm_stacking_test.cpp
  DEPS weave_solver)

# weave solve on the arm examples: a plan is found, written, and accepted by weave validate.
foreach(example sussman three_blocks blocks4 mixed_heights_tower mixed_heights_sussman)
  add_test(NAME cli.solve.panda_${example}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                   ${PROJECT_SOURCE_DIR}/examples/panda_table/${example}.yaml 0)
endforeach()
# The deadline is respected while building the arm graph (IK) and refining: exit code 3.
add_test(NAME cli.solve.panda_time_limit
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 3 $<TARGET_FILE:weave> solve --time-limit 0.0001
                 ${PROJECT_SOURCE_DIR}/examples/panda_table/sussman.yaml)

# Grasp templates and the Panda on a planar base (docs/arms.md, "Mobile base"): the imported
# clutter scene of the benchmark solved and validated.
weave_add_test(arm_mobile_tests
  SOURCES solver/arm_mobile_test.cpp
  DEPS weave_solver)
# weave solve on the benchmark's clutter_1 scene with problem 1 (bs1 from table1 to table3):
# exit code 0, and weave validate accepts the plan it wrote.
add_test(NAME cli.solve.lagriffoul_clutter_pb1
         COMMAND sh -c "d=$(mktemp -d) && trap 'rm -rf \"$d\"' EXIT && \"$0\" solve \"$1\" --problem \"$2\" --robot panda --seed 1 --time-limit 240 --max-horizon 3 --no-smooth -o \"$d/plan.json\" > \"$d/out\" && grep -q '^plan found' \"$d/out\" && \"$0\" validate \"$1\" --problem \"$2\" --robot panda \"$d/plan.json\" | grep -q '^valid'"
                 $<TARGET_FILE:weave> ${PROJECT_SOURCE_DIR}/examples/lagriffoul/clutter_1.xml
                 ${PROJECT_SOURCE_DIR}/examples/lagriffoul/clutter_pb1.pddl)
set_tests_properties(cli.solve.lagriffoul_clutter_pb1 PROPERTIES TIMEOUT 400)
# clutter_2 with problem 2 (bs1 off table1, gs1 0.35 m deep in it, to table3 and table4): solved
# only with the Panda on its 0.45 m platform (docs/import.md "The robot"); validated likewise.
add_test(NAME cli.solve.lagriffoul_clutter_pb2
         COMMAND sh -c "d=$(mktemp -d) && trap 'rm -rf \"$d\"' EXIT && \"$0\" solve \"$1\" --problem \"$2\" --robot panda --seed 1 --time-limit 240 --max-horizon 3 --no-smooth -o \"$d/plan.json\" > \"$d/out\" && grep -q '^plan found' \"$d/out\" && \"$0\" validate \"$1\" --problem \"$2\" --robot panda \"$d/plan.json\" | grep -q '^valid'"
                 $<TARGET_FILE:weave> ${PROJECT_SOURCE_DIR}/examples/lagriffoul/clutter_2.xml
                 ${PROJECT_SOURCE_DIR}/examples/lagriffoul/clutter_pb2.pddl)
set_tests_properties(cli.solve.lagriffoul_clutter_pb2 PROPERTIES TIMEOUT 400)
# The platform is what makes it solvable: with the arm on the floor (--mount-height 0) gs1 is out
# of reach, "no plan" (exit code 1).
add_test(NAME cli.solve.lagriffoul_clutter_pb2_floor_mounted
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 1 $<TARGET_FILE:weave> solve
                 ${PROJECT_SOURCE_DIR}/examples/lagriffoul/clutter_2.xml --problem ${PROJECT_SOURCE_DIR}/examples/lagriffoul/clutter_pb2.pddl
                 --robot panda --mount-height 0 --seed 1 --time-limit 120 --max-horizon 3 --no-smooth)
set_tests_properties(cli.solve.lagriffoul_clutter_pb2_floor_mounted PROPERTIES TIMEOUT 200)
# The Panda on a planar base drives around a wall between two tables on a planned base path (no
# straight leg between their stations is free): weave solve exits 0, weave validate accepts.
add_test(NAME cli.solve.panda_mobile_detour
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                 ${PROJECT_SOURCE_DIR}/examples/panda_mobile/detour.yaml 0)
set_tests_properties(cli.solve.panda_mobile_detour PROPERTIES TIMEOUT 200)
