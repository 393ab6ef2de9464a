# Discretization: placements, grasps, base configurations, conflicts (the discrete task).
weave_add_library(weave_placement_graph
  SOURCES src/placement_graph.cpp src/arm_graph.cpp src/multi_robot_graph.cpp src/base_stations.cpp
  PUBLIC_DEPS weave_problem weave_geometry weave_free_space)
