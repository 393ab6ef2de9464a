# The solver library (refinement loop, plan output, validation, pictures) and the weave program.
weave_add_library(weave_solver
  SOURCES
    src/solver.cpp
    src/multi_robot_solver.cpp
    src/symbolic_binding.cpp
    src/free_space_oracle.cpp
    src/refinement_loop.cpp
    src/plan_io.cpp
    src/validate.cpp
    src/validate_schedule.cpp
    src/schedule.cpp
    src/svg.cpp
    src/smooth_plan.cpp
    src/plan_replay.cpp
    src/arm_oracle.cpp
  PUBLIC_DEPS weave_encoder weave_placement_graph weave_problem
  PRIVATE_DEPS nlohmann_json::nlohmann_json Threads::Threads)

# CLI11 is slow to compile: it stays in weave_main.cpp alone.
add_executable(weave cli/weave_main.cpp cli/check_command.cpp cli/solve_command.cpp cli/pddl_command.cpp
               cli/import_command.cpp)
target_include_directories(weave PRIVATE cli)
target_link_libraries(weave PRIVATE weave_solver weave_problem CLI11::CLI11 nlohmann_json::nlohmann_json
                      console_bridge::console_bridge)
target_compile_definitions(weave PRIVATE WEAVE_VERSION="${PROJECT_VERSION}")
