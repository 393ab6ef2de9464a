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
# Parallel steps of several robots (docs/encoding.md "Parallel steps").
weave_add_test(parallel_steps_tests
  SOURCES solver/parallel_steps_test.cpp
  DEPS weave_solver)
# weave solve --parallel: the two-robot tidy-up in 2 parallel steps (4 sequentially), validated.
add_test(NAME cli.solve.parallel.two_robots
         COMMAND sh -c "dir=$(mktemp -d) && \"$0\" solve \"$1\" --parallel --seed 1 --time-limit 120 -o \"$dir/plan.json\" > \"$dir/out\" && grep -q '^plan found: .* in 2 steps' \"$dir/out\" && \"$0\" validate \"$1\" \"$dir/plan.json\" | grep -q '^valid'; rc=$?; rm -rf \"$dir\"; exit $rc"
                 $<TARGET_FILE:weave> ${PROJECT_SOURCE_DIR}/examples/tidyup/two_robots.yaml)
# (holding ?r ?o) in bound actions: a PDDL action inside the Move of the object it holds
# (docs/symbolic-actions.md): the scan on the way to the goal, the door opened by the robot that
# carries the box. Solve and validate (expect_solve.sh), and the plan's text has the symbolic
# action between the pick of flat_box and its place, by the robot that picked it, holding it.
weave_add_test(holding_tests
  SOURCES solver/holding_test.cpp
  DEPS weave_solver)
foreach(example problem3_scan problem3_door_holding)
  add_test(NAME cli.solve.forklift.${example}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                   ${PROJECT_SOURCE_DIR}/examples/forklift/${example}.yaml 0)
  add_test(NAME cli.solve.forklift.${example}.symbolic_while_holding
           COMMAND sh -c "\"$0\" solve \"$1\" --seed 1 --time-limit 120 | awk '$4 == \"pick\" && $6 == \"flat_box\" { r = $5; s = 0; p = 1 } $4 == \"symbolic\" && p && $5 == r && / holding flat_box / { s = 1 } $4 == \"place\" && $6 == \"flat_box\" { if (p && s && $5 == r) ok = 1; p = 0 } END { exit !ok }'"
                   $<TARGET_FILE:weave> ${PROJECT_SOURCE_DIR}/examples/forklift/${example}.yaml)
endforeach()
