# Every dependency is a Debian 12 package (scripts/install-deps.sh); see docs/building.md.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)   # parallel smoothing (solver)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)          # target `fcl`; not fcl.pc, which forces -std=c++11
find_package(urdfdom REQUIRED)
find_package(yaml-cpp 0.6 REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(CLI11 2.0 REQUIRED)
find_package(assimp REQUIRED)
# OMPL's config gives only variables (its libraries need libboost-filesystem-dev); not ompl.pc.
find_package(ompl REQUIRED)
if(NOT TARGET weave::ompl)
  add_library(weave::ompl INTERFACE IMPORTED)
  # Imported targets' include directories are SYSTEM: OMPL's headers do not warn under -Wextra.
  set_target_properties(weave::ompl PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OMPL_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${OMPL_LIBRARIES}")
endif()

# NLopt: the C++ build's config (the default config is the C build, where some algorithms throw).
find_package(NLopt 2.7 REQUIRED CONFIG
             PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx NO_DEFAULT_PATH)
# Ipopt 3.11 has only pkg-config (which also adds -DHAVE_CSTDDEF).
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
# CGAL is header-only and expensive to compile: only in geometry/src/free_space*.cpp.
find_package(CGAL REQUIRED)

if(WEAVE_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
