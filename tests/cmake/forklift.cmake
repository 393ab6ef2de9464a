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

# PDDL actions bound to geometry: the forklifts' door and key (docs/symbolic-actions.md).
weave_add_test(door_key_tests
  SOURCES solver/door_key_test.cpp
  DEPS weave_solver)
target_compile_definitions(door_key_tests PRIVATE WEAVE_BINARY="$<TARGET_FILE:weave>")
add_dependencies(door_key_tests weave)
weave_add_test(fluent_block_tests
  SOURCES encoder/fluent_block_test.cpp
  DEPS weave_encoder)
foreach(example problem2 problem2_door problem2_handover)
  add_test(NAME cli.solve.forklift.${example}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                   ${PROJECT_SOURCE_DIR}/examples/forklift/${example}.yaml 0)
endforeach()
