// Base stations of a mobile manipulator (a URDF arm on a planar base) in front of a support
// region: base poses (x_m, y_m, theta_rad) from which the arm reaches the region, for the arm
// graph of a mobile base (docs/import.md, "Mobile base").
//
// Candidates stand outside every edge of the region's polygon, standoff_m from it, spacing_m
// apart, facing the region (the base's x axis along the edge's inward normal). A candidate is
// kept when the robot's base link at the station touches no obstacle and stays over the floor
// (inside its bounds), and IK with the base dofs locked at the station
// (ikAtStation) reaches at least one probe: a grid of points over the region at probe_height_m
// above it, each approached horizontally from the station's side (the side grasps of the
// benchmark's sticks) with the fingers closing horizontally. The stations returned cover the
// probes greedily: first the one reaching the most, then the one adding the most not yet
// reached, until every reachable probe is covered or max_stations are chosen. Deterministic (IK seeded); stops at the deadline with what it has.
//
//   using namespace weave::placement_graph;
//   BaseStationResult r = chooseBaseStations(problem, problem.robots[0],
//                                            *problem.findRegion("table1_surface"), {}, deadline);
//   for (const BaseStation& s : r.stations) plan_arm_at(s.xyt, s.reached);   // probe indices
//   geometry::IkResult ik = ikAtStation(model, tool, X_WT, s.xyt, q_arm_seed, ik_options, deadline);
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "weave/geometry/inverse_kinematics.h"
#include "weave/problem/problem.h"

namespace weave::placement_graph {

struct BaseStationOptions {
  double standoff_m = 0.45;       // from the region's edge to the base origin
  double spacing_m = 0.3;         // between candidates along an edge
  double probe_spacing_m = 0.15;  // grid of probe points over the region
  double probe_height_m = 0.12;   // above the region: the tool center of a side grasp
  int max_stations = 6;
  std::string tool_link = "panda_grasptarget";
  geometry::IkOptions ik = [] {
    geometry::IkOptions o;
    o.attempts = 6;
    return o;
  }();
};

struct BaseStation {
  Vector3d xyt = Vector3d::Zero();  // base x_m, y_m, theta_rad
  std::vector<int> reached;         // indices into BaseStationResult::probes_W
  std::vector<Eigen::VectorXd> q;   // an IK solution per reached probe (full q, base locked)
};

struct BaseStationResult {
  std::vector<BaseStation> stations;  // in the order chosen
  std::vector<Vector3d> probes_W;     // probe points (tool centers), world frame
  int candidates = 0;                 // stations tried
  int colliding_candidates = 0;       // rejected: the base link touches an obstacle there
  int outside_candidates = 0;         // rejected: the base link is outside the floor's bounds
  bool timed_out = false;
};

// Throws geometry::GeometryError when the robot is not a URDF robot on a planar base, has no
// tool link, or the options are not positive. Only the problem's obstacles (and containers)
// are obstacles here: movable objects are the arm graph's business.
BaseStationResult chooseBaseStations(const Problem& problem, const Robot& robot, const Region& region,
                                     const BaseStationOptions& options,
                                     std::chrono::steady_clock::time_point deadline);

// IK for the tool frame at X_WT with the planar base dofs (0, 1, 2) locked at xyt: only the arm's
// dofs move (IkOptions::dofs = the tool link's chain without the base). q_arm_seed is a full q
// whose base entries are replaced by xyt.
geometry::IkResult ikAtStation(const geometry::RobotModel& robot, const geometry::ToolFrame& tool,
                               const Isometry3d& X_WT, const Vector3d& xyt, const Eigen::VectorXd& q_arm_seed,
                               geometry::IkOptions options, std::chrono::steady_clock::time_point deadline,
                               const geometry::IkCollisionCheck& collision_check = nullptr);

// The probe target of a side grasp at p_W approached horizontally from the station at xy_W: z_G
// from the station towards the point, x_G down, y_G horizontal (the gripper frame of grasps.h).
Isometry3d horizontalApproach(const Vector3d& p_W, const Vector2d& from_xy_W);

}  // namespace weave::placement_graph
