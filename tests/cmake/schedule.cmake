# The timed parallel schedule and its validation (solver/include/weave/solver/schedule.h,
# docs/plan-format.md "Schedule"): two robots crossing, forklift problem 1, the two-robot tidy-up.
weave_add_test(schedule_tests
  SOURCES solver/schedule_test.cpp
  DEPS weave_solver)

# weave solve and validate from the command line on the two-robot tidy-up.
add_test(NAME cli.solve.tidyup.two_robots
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                 ${PROJECT_SOURCE_DIR}/examples/tidyup/two_robots.yaml 0)
