# Trajectory smoothing (Ipopt, with weave's sparse LDL^T as its linear solver) and time parameterization.
weave_add_test(smoothing_tests SOURCES geometry/smoothing_test.cpp geometry/sparse_ldl_test.cpp DEPS weave_geometry)
# SceneClearance's point-speed bounds over boxes (pointSpeedBoundIn) against forward kinematics.
weave_add_test(scene_clearance_tests SOURCES geometry/scene_clearance_test.cpp DEPS weave_geometry)
# weave solve --no-smooth against the default (smoothed) run.
add_test(NAME cli.solve.no_smooth
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_no_smooth.sh $<TARGET_FILE:weave>
                 ${PROJECT_SOURCE_DIR}/examples/tidyup/scenario1_n2.yaml)
# An arm through Ipopt by default, only shortcut with --arm-shortcut.
add_test(NAME cli.solve.arm_smoothing
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_arm_smoothing.sh $<TARGET_FILE:weave>
                 ${PROJECT_SOURCE_DIR}/examples/panda_table/three_blocks.yaml)
# Arm motions in weave solve smoothed and timed, the Panda's link hulls, several robots smoothed
# against each other where they stand.
weave_add_test(arm_smoothing_tests SOURCES solver/arm_smoothing_test.cpp DEPS weave_solver)
