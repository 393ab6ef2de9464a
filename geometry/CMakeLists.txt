# Continuous world: poses, shapes, meshes (assimp), robots (urdfdom), collision (FCL), motion
# planning (OMPL), inverse kinematics (NLopt), grasps, trajectory smoothing (Ipopt) and timing.
weave_add_library(weave_geometry
  SOURCES
    src/pose.cpp
    src/shape.cpp
    src/mesh_loader.cpp
    src/robot_model.cpp
    src/collision_scene.cpp
    src/convex_distance.cpp
    src/upright_prism.cpp
    src/planar_motion.cpp
    src/inverse_kinematics.cpp
    src/grasps.cpp
    src/joint_motion.cpp
    src/trajectory_smoother.cpp
    src/sparse_ldl.cpp
    src/scene_clearance.cpp
    src/time_parameterization.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS fcl urdfdom::urdfdom_model assimp::assimp weave::ompl NLopt::nlopt_cxx PkgConfig::IPOPT)

# Exact planar free space (CGAL), in a library of its own: CGAL's translation units are slow to
# compile and need -frounding-math, which stays inside this target.
weave_add_library(weave_free_space
  SOURCES
    src/free_space.cpp
    src/free_space_shapes.cpp
  PUBLIC_DEPS weave_geometry
  PRIVATE_DEPS CGAL::CGAL)

# The problem description (world, objects, robots, goals), its loader and validation; the import
# of the benchmark format (XML scenes read with tinyxml2, only in lagriffoul_import.cpp).
find_package(tinyxml2 REQUIRED)
weave_add_library(weave_problem
  SOURCES
    src/problem.cpp
    src/problem_loader.cpp
    src/problem_scene.cpp
    src/lagriffoul_import.cpp
    src/lagriffoul_pddl.cpp
    src/sexpr.cpp
    src/problem_yaml_writer.cpp
  PUBLIC_DEPS weave_geometry
  PRIVATE_DEPS yaml-cpp tinyxml2::tinyxml2)
# `--robot panda` of an import finds the Panda here unless WEAVE_ROBOTS_DIR says otherwise.
set_source_files_properties(src/lagriffoul_import.cpp PROPERTIES
  COMPILE_DEFINITIONS WEAVE_DEFAULT_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/examples/robots")
