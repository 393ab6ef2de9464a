# Arms: inverse kinematics (NLopt), grasps, joint-space motion (OMPL) and straight-line moves.
weave_add_test(manipulation_tests
  SOURCES
    geometry/inverse_kinematics_test.cpp
    geometry/grasps_test.cpp
    geometry/joint_motion_test.cpp
  DEPS weave_geometry)
