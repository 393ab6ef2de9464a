# Import of the benchmark format (docs/import.md): XML scenes with their PDDL problems.
weave_add_test(import_tests
  SOURCES problem/lagriffoul_import_test.cpp
  DEPS weave_problem)

set(lagriffoul_examples ${PROJECT_SOURCE_DIR}/examples/lagriffoul)
set(lagriffoul_data ${CMAKE_CURRENT_SOURCE_DIR}/data/lagriffoul)

# `weave import` writes a file that `weave check` loads, and check reads the XML directly too.
foreach(n 1 2)
  add_test(NAME cli.import.clutter_${n}
           COMMAND ${lagriffoul_data}/expect_import.sh $<TARGET_FILE:weave> ${lagriffoul_examples}/clutter_${n}.xml
                   ${lagriffoul_examples}/clutter_pb${n}.pddl --robot panda)
endforeach()
# --mount-height: the mobile Panda's root that high, on a platform reaching up to it; written and
# loaded back (expect_import.sh), and 0 leaves the arm on the floor without a platform.
add_test(NAME cli.import.mount_height
         COMMAND ${lagriffoul_data}/expect_import.sh $<TARGET_FILE:weave> ${lagriffoul_examples}/clutter_1.xml
                 ${lagriffoul_examples}/clutter_pb1.pddl --robot panda --mount-height 0.6)
add_test(NAME cli.import.mount_height_written
         COMMAND sh -c "d=$(mktemp -d) && trap 'rm -rf \"$d\"' EXIT && \"$0\" import \"$1\" \"$2\" --robot panda --mount-height 0.6 -o \"$d/a.yaml\" > /dev/null && grep -q 'base_pose: \\[0, 0, 0.6,' \"$d/a.yaml\" && grep -q 'platform: {polygon: \\[\\[-0.2, -0.2\\], \\[0.2, -0.2\\], \\[0.2, 0.2\\], \\[-0.2, 0.2\\]\\], height: 0.6}' \"$d/a.yaml\" && \"$0\" import \"$1\" \"$2\" --robot panda --mount-height 0 -o \"$d/b.yaml\" > /dev/null && grep -q 'base_pose: \\[0, 0, 0,' \"$d/b.yaml\" && ! grep -q platform \"$d/b.yaml\""
                 $<TARGET_FILE:weave> ${lagriffoul_examples}/clutter_1.xml ${lagriffoul_examples}/clutter_pb1.pddl)
add_test(NAME cli.import.mount_height_out_of_range
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave> import
                 ${lagriffoul_examples}/clutter_1.xml ${lagriffoul_examples}/clutter_pb1.pddl --robot panda --mount-height 2 -o /dev/null)
add_test(NAME cli.import.small_fixed_base
         COMMAND ${lagriffoul_data}/expect_import.sh $<TARGET_FILE:weave> ${lagriffoul_data}/small_scene.xml
                 ${lagriffoul_data}/small_problem.pddl --robot panda --grasps-per-template 4)

# Exit codes: pr2 without --robot, an XML scene without its problem, --robot with a YAML file.
add_test(NAME cli.import.no_robot
         COMMAND ${lagriffoul_data}/expect_import_error.sh $<TARGET_FILE:weave> ${lagriffoul_examples}/clutter_1.xml:86
                 "choose one with --robot NAME (available: panda)"
                 ${lagriffoul_examples}/clutter_1.xml ${lagriffoul_examples}/clutter_pb1.pddl)
add_test(NAME cli.check.xml_without_problem
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave> check
                 ${lagriffoul_examples}/clutter_1.xml --robot panda)
add_test(NAME cli.check.robot_option_with_yaml
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave> check
                 ${PROJECT_SOURCE_DIR}/examples/panda_table/sussman.yaml --robot panda)
add_test(NAME cli.check.xml_strict
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 2 $<TARGET_FILE:weave> check --strict
                 ${lagriffoul_examples}/clutter_1.xml --problem ${lagriffoul_examples}/clutter_pb1.pddl --robot panda)
add_test(NAME cli.check.xml_json
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect_exit.sh 0 $<TARGET_FILE:weave> check --json
                 ${lagriffoul_examples}/clutter_2.xml --problem ${lagriffoul_examples}/clutter_pb2.pddl --robot panda)

# Each class of bad input: file:line and exit code 2.
set(import_errors
  "malformed_xml.xml|small_problem.pddl|malformed_xml.xml:9|is not closed"
  "pose_11_numbers.xml|small_problem.pddl|pose_11_numbers.xml:7|must have 12 numbers"
  "pose_not_rotation.xml|small_problem.pddl|pose_not_rotation.xml:7|is not a rotation"
  "missing_mesh.xml|small_problem.pddl|missing_mesh.xml:6|does not exist"
  "attachment_fixed.xml|small_problem.pddl|attachment_fixed.xml:32|is a fixed object"
  "objects_collide.xml|small_problem.pddl|objects_collide.xml:24|starts in collision"
  "small_scene.xml|unknown_object_init.pddl|unknown_object_init.pddl:9|unknown object 'bs2'"
  "small_scene.xml|unknown_object_goal.pddl|unknown_object_goal.pddl:10|unknown object 'table9'")
foreach(case IN LISTS import_errors)
  string(REPLACE "|" ";" f "${case}")
  list(GET f 0 scene)
  list(GET f 1 problem)
  list(GET f 2 loc)
  list(GET f 3 msg)
  add_test(NAME cli.import.error.${scene}.${problem}
           COMMAND ${lagriffoul_data}/expect_import_error.sh $<TARGET_FILE:weave> ${lagriffoul_data}/${loc} "${msg}"
                   ${lagriffoul_data}/${scene} ${lagriffoul_data}/${problem} --robot panda)
endforeach()
add_test(NAME cli.import.error.attachment_unknown_strict
         COMMAND ${lagriffoul_data}/expect_import_error.sh $<TARGET_FILE:weave> ${lagriffoul_data}/attachment_unknown.xml:33
                 "names no object of the scene" ${lagriffoul_data}/attachment_unknown.xml
                 ${lagriffoul_data}/small_problem.pddl --robot panda --strict)
add_test(NAME cli.import.error.wrong_domain
         COMMAND ${lagriffoul_data}/expect_import_error.sh $<TARGET_FILE:weave> ${lagriffoul_data}/wrong_domain.pddl:16
                 "is not the suite's pick/putdown domain" ${lagriffoul_data}/small_scene.xml
                 ${lagriffoul_data}/small_problem.pddl --robot panda --domain ${lagriffoul_data}/wrong_domain.pddl)

# Mobile-base pieces for solving the imported scenes: base stations in front of a support region
# and IK with the base locked (placement_graph/base_stations.h).
weave_add_test(base_station_tests
  SOURCES placement_graph/base_stations_test.cpp
  DEPS weave_placement_graph)
