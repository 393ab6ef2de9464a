# PDDL: parser, grounding, symbolic-only planning.
weave_add_test(pddl_tests
  SOURCES
    encoder/pddl_parser_test.cpp
    encoder/pddl_planner_test.cpp
  DEPS weave_encoder)

# `weave solve --pddl` from the command line.
set(pddl_data ${CMAKE_CURRENT_SOURCE_DIR}/data/pddl)
set(pddl_cli ${pddl_data}/cli)

# One malformed file per parser error class (expectations shared with pddl_parser_test.cpp).
file(STRINGS ${pddl_data}/malformed/EXPECTED.txt pddl_expectations REGEX "^[^#]")
foreach(line IN LISTS pddl_expectations)
  string(REPLACE "|" ";" fields "${line}")
  list(GET fields 0 case_file)
  list(GET fields 1 case_domain)
  list(GET fields 2 case_loc)
  list(GET fields 3 case_msg)
  add_test(NAME pddl_bad_input.${case_file}
           COMMAND ${pddl_cli}/expect_bad_pddl.sh $<TARGET_FILE:weave> ${pddl_data} ${case_file} ${case_domain}
                   ${case_loc} ${case_msg})
endforeach()

# The examples and some test problems: solved, the IPC plan validated, the SMT-LIB2 dump checked.
foreach(example blocksworld gripper logistics)
  add_test(NAME pddl_solve.example.${example}
           COMMAND ${pddl_cli}/expect_pddl_solve.sh $<TARGET_FILE:weave> ${PROJECT_SOURCE_DIR}/examples/pddl/${example}/domain.pddl
                   ${PROJECT_SOURCE_DIR}/examples/pddl/${example}/problem.pddl 0 "(validated; step-optimal")
endforeach()
add_test(NAME pddl_solve.sussman
         COMMAND ${pddl_cli}/expect_pddl_solve.sh $<TARGET_FILE:weave> ${pddl_data}/blocksworld/domain.pddl
                 ${pddl_data}/blocksworld/sussman.pddl 0 "plan found: 6 steps, cost 6")
add_test(NAME pddl_solve.action_costs
         COMMAND ${pddl_cli}/expect_pddl_solve.sh $<TARGET_FILE:weave> ${pddl_data}/costs/domain.pddl
                 ${pddl_data}/costs/detour.pddl 0 "plan found: 1 step, cost 10")
add_test(NAME pddl_solve.conditional_effects
         COMMAND ${pddl_cli}/expect_pddl_solve.sh $<TARGET_FILE:weave> ${pddl_data}/briefcase/domain.pddl
                 ${pddl_data}/briefcase/office.pddl 0 "plan found: 4 steps")
add_test(NAME pddl_solve.adl
         COMMAND ${pddl_cli}/expect_pddl_solve.sh $<TARGET_FILE:weave> ${pddl_data}/adl/domain.pddl
                 ${pddl_data}/adl/tour.pddl 0 "plan found: 8 steps")
add_test(NAME pddl_solve.infeasible
         COMMAND ${pddl_cli}/expect_pddl_solve.sh $<TARGET_FILE:weave> ${pddl_data}/unreachable/domain.pddl
                 ${pddl_data}/unreachable/island.pddl 1 "no plan: infeasible: the goal (at island)")
add_test(NAME pddl_solve.no_plan_in_horizon
         COMMAND ${pddl_cli}/expect_pddl_solve.sh $<TARGET_FILE:weave> ${pddl_data}/mutex/domain.pddl
                 ${pddl_data}/mutex/both.pddl 1 "no plan: no_plan_in_horizon: no plan of at most 7 steps"
                 --max-horizon 7)
add_test(NAME pddl_solve.time_limit
         COMMAND ${pddl_cli}/expect_pddl_solve.sh $<TARGET_FILE:weave> ${pddl_data}/gripper/domain.pddl
                 ${pddl_data}/gripper/twelve-balls.pddl 3 "no plan: time_limit" --time-limit 0.001)
add_test(NAME pddl_cli.dump_smt2_needs_pddl
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave> solve --dump-smt2 f.smt2
                 ${PROJECT_SOURCE_DIR}/examples/tidyup/scenario1_n1.yaml)
add_test(NAME pddl_cli.no_svg
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave> solve --svg f.svg
                 --pddl ${pddl_data}/blocksworld/domain.pddl ${pddl_data}/blocksworld/sussman.pddl)
add_test(NAME pddl_cli.validate_missing_plan
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave> validate
                 --pddl ${pddl_data}/blocksworld/domain.pddl ${pddl_data}/blocksworld/sussman.pddl no_such_plan.ipc)
add_test(NAME pddl_solve.parallel
         COMMAND ${pddl_cli}/expect_pddl_solve.sh $<TARGET_FILE:weave> ${pddl_data}/gripper/domain.pddl
                 ${pddl_data}/gripper/four-balls.pddl 0 "plan found: 11 actions in 7 parallel steps" --parallel)
add_test(NAME pddl_cli.parallel_needs_several_robots_or_pddl
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave> solve --parallel
                 ${PROJECT_SOURCE_DIR}/examples/tidyup/scenario1_n1.yaml)
