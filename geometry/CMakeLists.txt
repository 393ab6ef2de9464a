# Continuous world: poses, shapes, meshes (assimp), robots (urdfdom), collision (FCL), motion
# planning (OMPL), inverse kinematics (NLopt), grasps, trajectory smoothing (Ipopt) and timing.
weave_add_library(weave_geometry
  SOURCES
    src/pose.cpp
    src/shape.cpp
    src/mesh_loader.cpp
    src/robot_model.cpp
    src/collision_scene.cpp
    src/planar_motion.cpp
    src/inverse_kinematics.cpp
    src/grasps.cpp
    src/joint_motion.cpp
    src/trajectory_smoother.cpp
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

# The problem description (world, objects, robots, goals), its loader and validation.
weave_add_library(weave_problem
  SOURCES
    src/problem.cpp
    src/problem_loader.cpp
    src/problem_scene.cpp
  PUBLIC_DEPS weave_geometry
  PRIVATE_DEPS yaml-cpp)
