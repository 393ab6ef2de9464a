# Several robots: two forklifts, a wall with a window and a door, a flat box to bring through
# (examples/forklift, docs/multi-robot.md).
weave_add_test(forklift_tests
  SOURCES solver/forklift_multi_robot_test.cpp
  DEPS weave_solver)

# weave solve and validate from the command line on each variant of problem 1.
foreach(example problem1 problem1_aside problem1_handover)
  add_test(NAME cli.solve.forklift.${example}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                   ${PROJECT_SOURCE_DIR}/examples/forklift/${example}.yaml 0)
endforeach()
