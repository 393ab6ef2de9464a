include(GoogleTest)

# weave_add_test(NAME SOURCES ... DEPS ...): one gtest executable, its cases registered in ctest.
function(weave_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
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
  DEPS weave_geometry)
