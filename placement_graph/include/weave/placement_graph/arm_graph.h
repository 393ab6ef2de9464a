// The placement graph of a table-top problem for one fixed-base URDF arm (the Panda): the
// discrete task the encoder solves, with joint configurations instead of base poses.
//
// Discretization (docs/arms.md):
// - spots: the objects' initial (x, y, yaw) at the bottom of their stacks, then a grid over
//   every support region (a region `on` an obstacle, e.g. the table top), nearest to the
//   region's middle first, skipping cells that overlap a spot already taken;
// - placements of every object: (spot, level), a level being a bottom height above the spot's
//   surface (level_offset_m): 0, or the heights (+ rest_gap_m each) of other objects that can
//   stand below it in a stack of at most one more object than the tallest goal tower or initial
//   stack (distinct sums, at most max_stack_heights per object, the goal chains' and initial
//   stacks' exact heights first; with objects of one height, level k is k object heights up).
//   Heights and footprints may differ (Hanoi's discs; mixed_heights_*.yaml). Each placement
//   rests rest_gap_m above what is below it. A cell where the object would penetrate a static
//   body (an obstacle hovering over the table) is no placement. A placement above level 0
//   carries a SupportRequirement: some other object at the same spot, one it may stand on
//   (Object::may_stand_on), at a placement whose top is this bottom ("on o2": the world pose
//   follows from o2's placement). The initial placement is the (spot, level) of the initial
//   stack the initial pose is in (each object resting on the one below), with the pose itself;
// - goals: "in region": level 0 at spots over the region; "a on b": the "on" goals form chains
//   whose bottom stands on level 0; a's goal placements are its placements at its chain height
//   (the top of b in b's goal placements), and those are supported by b alone (a never stands on
//   another object there);
// - grasps: generateGrasps() with the object's families (top, side), explicit grasps, and
//   graspsFromTemplate() per grasp template (the benchmark format);
// - accesses: (object, placement, grasp) with an IK solution for the tool frame
//   (<robot>_grasptarget, or the last link) at X_WO * X_OG that is free of the static world and
//   of self-collision; the solution is the robot configuration. Equal tool poses share one;
// - conflicts: overlapping placements of different objects, and each configuration against
//   every placement it collides with (FCL, the arm's links against the object's box).
// - mobile base (a planar base, dofs 0-2): base stations per support region (base_stations.h);
//   accesses are solved with the base locked at the stations near the spot (ArmConfig::station).
// Every random choice (IK restarts) is seeded with options.seed; the deadline is checked between
// IK calls, and a graph cut short says so (timed_out).
//
//   if (isArmProblem(problem)) {
//     ArmGraph g = buildArmGraph(problem, ArmGraphOptions{}, deadline);
//     if (!g.timed_out && g.infeasible_reason.empty()) solveWith(g.task);  // indices into g
//   }
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "weave/geometry/collision_scene.h"
#include "weave/geometry/grasps.h"
#include "weave/geometry/inverse_kinematics.h"
#include "weave/geometry/planar_motion.h"
#include "weave/placement_graph/base_stations.h"
#include "weave/placement_graph/discrete_task.h"
#include "weave/problem/problem.h"

namespace weave::placement_graph {

struct ArmGraphOptions {
  std::uint32_t seed = 1;
  double spot_gap_m = 0.03;     // between neighbouring grid spots
  int max_spots_per_region = 6;
  // A placement's bottom is this far above its support: a carried object's start and end then
  // never touch what it stands on (within kRestTolerance_m, so it still rests there).
  double rest_gap_m = 0.002;
  int max_levels = 8;           // objects in one stack (at most the number of objects)
  int max_stack_heights = 8;    // distinct bottom heights (levels) per object
  // Enumerated stack heights this close to one already met are that level (goal-chain and
  // initial heights are never moved); at most rest_gap_m / 2, so a support's top stays under what
  // stands on it.
  double height_tolerance_m = 0.001;
  int ik_attempts = 12;
  // Mobile base (a URDF arm on a planar base, docs/arms.md "Mobile base"): the stations of every
  // support region (chooseBaseStations), and per spot the nearest ones within station_reach_m
  // of it, at most stations_per_spot, at which its accesses are solved.
  // The arm reaches about 0.8 m: stations 0.3 m from a table's edge (not base_stations.h's 0.45).
  BaseStationOptions stations = [] {
    BaseStationOptions o;
    o.standoff_m = 0.3;
    o.spacing_m = 0.25;
    return o;
  }();
  double station_reach_m = 1.0;
  int stations_per_spot = 2;
};

struct ArmPlacement {
  Isometry3d X_WO = Isometry3d::Identity();
  std::string label;  // "initial", "spot 3 level 1"
  int spot = -1, level = 0;  // level: index into ArmGraph::level_offset_m
  // The straight lift out of (and descent into) this placement clears every static body over
  // the object's footprint when at least this long (a rod through a disc); 0: nothing above.
  double lift_m = 0;
};

struct ArmObjectGraph {
  std::vector<ArmPlacement> placements;
  std::vector<geometry::Grasp> grasps;
  std::vector<Isometry3d> X_LO;  // per grasp: the object in the hand link's frame while held
};

struct ArmConfig {
  Eigen::VectorXd q;  // full configuration, the model's dofNames() order
  std::string label;  // "start", "access block_a@p3 top_1"
  int station = -1;   // mobile base: index into ArmGraph::stations (-1: the start, or a fixed base)
};

struct ArmGraph {
  const Problem* problem = nullptr;
  int robot = 0;
  DiscreteTask task;
  std::vector<ArmConfig> configs;     // like task.num_configs
  std::vector<ArmObjectGraph> objects;  // like problem->objects
  geometry::ToolFrame tool;
  int hand_link = -1;  // the link held objects are attached to (the tool link's parent)
  std::string infeasible_reason;
  bool timed_out = false;
  int ik_calls = 0;
  int levels = 1;             // distinct bottom heights per spot (level_offset_m.size())
  // Per level, increasing: the bottom's height above a level-0 bottom at the same spot.
  std::vector<double> level_offset_m;
  int pruned_placements = 0;  // (spot, level) cells where the object would penetrate a static body
  bool mobile = false;                 // the arm is on a planar base (dofs 0-2: x_m, y_m, theta_rad)
  std::vector<Vector3d> stations;      // mobile base: base stations (x_m, y_m, theta_rad)

  std::string placementName(int object, int placement) const;
};

// Static walls just outside the floor's x, y bounds (1 m thick, 20 m high), so that motion
// planning and IK keep the arm and what it carries over the floor, as the validator requires.
void addFloorEdges(geometry::CollisionScene& scene, const Problem& problem);

// One URDF robot on a fixed or a planar base: the problems buildArmGraph handles.
bool isArmProblem(const Problem& problem);

// Throws UnsupportedProblem for what it does not handle (several robots, fact goals).
ArmGraph buildArmGraph(const Problem& problem, const ArmGraphOptions& options,
                       geometry::Clock::time_point deadline = geometry::Clock::time_point::max());

}  // namespace weave::placement_graph
