cmake_minimum_required(VERSION 3.22)
project(weave VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(WEAVE_BUILD_TESTS "Build the tests" ON)
option(WEAVE_WERROR "Treat warnings as errors" OFF)

add_compile_options(-Wall -Wextra)
if(WEAVE_WERROR)
  add_compile_options(-Werror)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(WeaveDependencies)
include(WeaveLibrary)

add_subdirectory(geometry)
add_subdirectory(solver)

if(WEAVE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
