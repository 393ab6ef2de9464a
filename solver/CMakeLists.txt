# The weave program. CLI11 is slow to compile: it stays in weave_main.cpp alone.
add_executable(weave cli/weave_main.cpp cli/check_command.cpp)
target_include_directories(weave PRIVATE cli)
target_link_libraries(weave PRIVATE weave_problem CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(weave PRIVATE WEAVE_VERSION="${PROJECT_VERSION}")
