# Table-top problems with a fixed-base arm (docs/arms.md): the arm placement graph, solving, plan
# output and validation of joint-space plans.
weave_add_test(arm_tests
  SOURCES solver/arm_sussman_test.cpp
  DEPS weave_solver)

# weave solve on the arm examples: a plan is found, written, and accepted by weave validate.
foreach(example sussman three_blocks blocks4)
  add_test(NAME cli.solve.panda_${example}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                   ${PROJECT_SOURCE_DIR}/examples/panda_table/${example}.yaml 0)
endforeach()
# The deadline is respected while building the arm graph (IK) and refining: exit code 3.
add_test(NAME cli.solve.panda_time_limit
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 3 $<TARGET_FILE:weave> solve --time-limit 0.0001
                 ${PROJECT_SOURCE_DIR}/examples/panda_table/sussman.yaml)
