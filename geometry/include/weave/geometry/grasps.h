// Grasps of a parallel-jaw gripper: poses X_OG of the gripper frame G in the object frame O,
// with the straight approach before closing and the retreat after it.
//
// Gripper frame G (the Panda's panda_grasptarget): origin at the tool center point, between the
// fingertip pads; z_G is the approach direction (from the palm out through the fingers); the
// fingers close along y_G; x_G = y_G x z_G runs across the fingers (their width).
//
// Generated grasps (boxes and cylinders, which are centered on O, cylinders along z_O):
//   top  : z_G = -z_O, the TCP on the z axis at depth min(grasp_depth, height/2) below the top
//          face; top_count rotations about z_O by 2 pi k / top_count, k = 0.., closing first along
//          x_O. Cylinders: free about z_G (any rotation about the axis holds as well).
//   side : boxes: one per vertical face, approached along its inward normal (from +x, +y, -x, -y),
//          the TCP at mid-height, min(grasp_depth, depth/2) inside the face, closing along the
//          face's horizontal axis, x_G = +z_O. Cylinders: side_count directions around z_O, the
//          TCP on the axis; free about x_G (= z_O). Side grasps need height >= finger width, or
//          the fingers would reach below the object's bottom (into what it stands on).
// width_m is the object's extent along y_G (what is between the fingers when they close); a
// grasp needing more than the gripper's max_opening_m is rejected, with its reason.
// Approach: the gripper moves along approach_O (= z_G in O) over approach_distance_m to the
// grasp; retreat: after closing it moves the object along retreat_O (+z_O: up for an object
// standing upright) over retreat_distance_m. Placing is the reverse.
//
// Grasp templates (the benchmark format of Lagriffoul et al., ../shared/data/lagriffoul-format):
// a 3x4 row-major [R|t] X_OT relative to the object and a free rotation axis through O's origin;
// the grasps are Rot(axis, 2 pi k / count) * X_OT * X_TG. T approaches along its x axis with the
// fingers closing along y (the PR2 gripper frame of the benchmark's robot): X_TG maps it to G.
//
//   using namespace weave::geometry;
//   const GripperSpec panda = pandaGripper();
//   GeneratedGrasps g = generateGrasps(Box{{0.05, 0.05, 0.05}}, GraspOptions{}, panda);
//   for (const Grasp& grasp : g.grasps) solveIk(robot, tool, X_WO * grasp.X_OG, ...);
//   GraspTemplate t{poseFromRowMajor3x4({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.12}), {0, 0, 1}};
//   std::vector<Grasp> side = graspsFromTemplate(t, 8, &stick_shape, panda).grasps;
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "weave/geometry/pose.h"
#include "weave/geometry/shape.h"

namespace weave::geometry {

struct GripperSpec {
  double max_opening_m = 0.08;
  double finger_width_m = 0.021;  // a finger's extent along x_G
  double grasp_depth_m = 0.02;    // how far past the first face the TCP goes
  double approach_distance_m = 0.1;
  double retreat_distance_m = 0.1;
};

// The Franka Hand: fingers 0..0.04 m each (opening 0.08 m), finger meshes 0.021 m wide.
GripperSpec pandaGripper();

struct Grasp {
  std::string name;  // "top_0", "side_2", "explicit_1", "template_0_3"
  Isometry3d X_OG = Isometry3d::Identity();
  Vector3d approach_O = -Vector3d::UnitZ();  // unit, in O
  double approach_distance_m = 0.1;
  Vector3d retreat_O = Vector3d::UnitZ();  // unit, in O
  double retreat_distance_m = 0.1;
  double width_m = 0.0;  // object extent between the fingers; 0 when unknown (no shape given)
  // An axis through the TCP, in G, about which the grasp may turn freely (symmetric objects);
  // meant for IkOptions::free_axis_T with IkOrientation::FreeAxis.
  std::optional<Vector3d> free_axis_G;
};

struct GraspOptions {
  bool top = true;
  bool side = true;
  int top_count = 4;
  int side_count = 8;  // cylinders
};

struct GeneratedGrasps {
  std::vector<Grasp> grasps;
  std::vector<std::string> rejected;  // "side_1: needs an opening of 0.1 m, ..." per rejection
};

// Top and side grasps of a box or a cylinder. Throws GeometryError for other shapes, non-positive
// sizes or counts, or a gripper with non-positive opening.
GeneratedGrasps generateGrasps(const Shape& shape, const GraspOptions& options,
                               const GripperSpec& gripper);

// A grasp given by the user: approach along z_G, retreat +z_O, width from the shape if given.
// Not filtered: check it with graspProblem() and report where it came from.
Grasp explicitGrasp(const std::string& name, const Isometry3d& X_OG, const Shape* shape,
                    const GripperSpec& gripper);

// Why the gripper cannot take this grasp ("needs an opening of 0.1 m, the gripper opens at most
// 0.08 m"), or nothing.
std::optional<std::string> graspProblem(const Grasp& grasp, const GripperSpec& gripper);

struct GraspTemplate {
  Isometry3d X_OT = Isometry3d::Identity();  // the template's gripper frame T in O
  Vector3d axis_O = Vector3d::UnitZ();       // free rotation axis through O's origin
  std::string type;                          // the benchmark's <gc type=...>, e.g. "side"
};

// X_TG of the benchmark's gripper frame: z_G = x_T, y_G = y_T (a quarter turn about y_T).
Isometry3d benchmarkGripperToG();

// `count` grasps evenly about the template's axis, width from `shape` (if given), filtered by
// the opening. Names "template_<index>_<k>". Throws GeometryError for count < 1 or a zero axis.
GeneratedGrasps graspsFromTemplate(const GraspTemplate& t, int count, const Shape* shape,
                                   const GripperSpec& gripper, int index = 0,
                                   const Isometry3d& X_TG = benchmarkGripperToG());

// The benchmark's 12 numbers, row-major [R|t]. Throws GeometryError naming the problem when R
// is not a rotation (orthonormal to 1e-3, determinant +1); R is re-orthonormalized.
Isometry3d poseFromRowMajor3x4(const std::array<double, 12>& m);

// Extent of `shape` (centered on O, as in shape.h) along the unit direction u_O.
double extentAlong(const Shape& shape, const Vector3d& u_O);

// The gripper pose before the grasp: X_OG moved back by approach_distance_m along approach_O.
Isometry3d preGraspPose(const Grasp& grasp);

}  // namespace weave::geometry
