include(GoogleTest)

# weave_add_test(NAME SOURCES ... DEPS ...): one gtest executable, its cases registered in ctest.
function(weave_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    WEAVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                       DISCOVERY_TIMEOUT 60)
endfunction()

weave_add_test(geometry_tests
  SOURCES
    geometry/shape_test.cpp
    geometry/robot_model_test.cpp
    geometry/collision_scene_test.cpp
    geometry/upright_prism_test.cpp
    geometry/convex_distance_test.cpp
  DEPS weave_geometry fcl)

weave_add_test(problem_tests
  SOURCES
    problem/loader_test.cpp
    problem/sexpr_test.cpp
  DEPS weave_problem)

# `weave check` on every malformed file under tests/data/malformed (expectations in EXPECTED.txt)
# and on every example and valid test file.
set(malformed_dir ${CMAKE_CURRENT_SOURCE_DIR}/data/malformed)
file(STRINGS ${malformed_dir}/EXPECTED.txt expectations REGEX "^[^#]")
foreach(line IN LISTS expectations)
  string(REPLACE "|" ";" fields "${line}")
  list(GET fields 0 case_file)
  list(GET fields 1 case_loc)
  list(GET fields 2 case_msg)
  add_test(NAME check_bad_input.${case_file}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_bad_input.sh $<TARGET_FILE:weave>
                   ${malformed_dir} ${case_file} ${case_loc} ${case_msg})
endforeach()

file(GLOB valid_problems ${PROJECT_SOURCE_DIR}/examples/*/*.yaml ${CMAKE_CURRENT_SOURCE_DIR}/data/valid/*)
foreach(problem IN LISTS valid_problems)
  file(RELATIVE_PATH rel ${PROJECT_SOURCE_DIR} ${problem})
  add_test(NAME check_ok.${rel} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_ok.sh $<TARGET_FILE:weave> ${problem})
endforeach()

add_test(NAME cli.missing_file COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_bad_input.sh $<TARGET_FILE:weave>
         ${malformed_dir} no_such_problem.yaml 0 "cannot open the problem file")
add_test(NAME cli.version COMMAND $<TARGET_FILE:weave> --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "^weave [0-9]+\\.[0-9]+\\.[0-9]+")
add_test(NAME cli.help COMMAND $<TARGET_FILE:weave> --help)
set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "check")
add_test(NAME cli.unknown_option
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave> check --frobnicate x.yaml)
add_test(NAME cli.no_subcommand COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave>)
add_test(NAME cli.bad_time_limit
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave> solve --time-limit -3
                 ${PROJECT_SOURCE_DIR}/examples/tidyup/scenario1_n1.yaml)
add_test(NAME cli.solve_time_limit
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 3 $<TARGET_FILE:weave> solve --time-limit 0.0001
                 ${PROJECT_SOURCE_DIR}/examples/tidyup/scenario3.yaml)

weave_add_test(encoder_tests
  SOURCES
    encoder/z3_backend_test.cpp
    encoder/encoder_test.cpp
    encoder/multi_robot_test.cpp
    encoder/held_action_test.cpp
  DEPS weave_encoder)

weave_add_test(planar_motion_tests SOURCES geometry/planar_motion_test.cpp DEPS weave_geometry)

weave_add_test(solver_tests
  SOURCES
    solver/plan_io_test.cpp
    solver/validate_test.cpp
    solver/refinement_loop_test.cpp
    solver/solve_test.cpp
  DEPS weave_solver)

# weave solve and validate from the command line: exit codes, files written, plans validated.
foreach(example scenario1_n3 scenario2 scenario3)
  add_test(NAME cli.solve.${example}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                   ${PROJECT_SOURCE_DIR}/examples/tidyup/${example}.yaml 0)
endforeach()
add_test(NAME cli.solve.full_container
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                 ${PROJECT_SOURCE_DIR}/examples/tidyup/full_container.yaml 1)
add_test(NAME cli.solve.unreachable_container
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                 ${PROJECT_SOURCE_DIR}/examples/tidyup/unreachable_container.yaml 1)
add_test(NAME cli.solve.bad_input
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_solve.sh $<TARGET_FILE:weave>
                 ${malformed_dir}/object_in_obstacle.yaml 2)
add_test(NAME cli.validate.tampered COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_tampered_plan.sh $<TARGET_FILE:weave>
         ${PROJECT_SOURCE_DIR}/examples/tidyup/scenario1_n2.yaml)

# Tests of each area in a file of its own.
include(cmake/free_space.cmake)
include(cmake/smoothing.cmake)
include(cmake/manipulation.cmake)
include(cmake/pddl.cmake)
include(cmake/arm.cmake)
include(cmake/forklift.cmake)
include(cmake/cost.cmake)
include(cmake/import.cmake)
include(cmake/schedule.cmake)
