// The placement graph of a problem with several planar footprint robots (docs/multi-robot.md).
//
// Placements are shared by all robots (initial poses, spots in goal targets, seeded intermediate
// placements on free floor). Everything that depends on a robot's body is per robot: its own
// planar motion planner (its footprint, height), its grasps (its front extent and carry height),
// its accesses and its base configurations (task.config_robot says whose a configuration is).
// Other robots are bodies in a robot's planner: one "configuration body" per other robot's
// configuration, the other robot's footprint prism standing there, created on demand
// (configBody). Robot conflicts are pairs of configurations of different robots whose bodies
// collide. Handovers are object poses at carry height where a giver holding the object with one
// grasp and a taker holding it with another both stand free of the static world and of each
// other; they are sampled on a grid over the floor, those whose two bases are separated by the
// static world (a wall with a window between them) first (MultiRobotOptions).
//
//   MultiRobotGraph g = buildMultiRobotGraph(problem, PlacementGraphOptions{}, MultiRobotOptions{});
//   const DiscreteTask& task = g.task;                 // robots, config_robot, handovers, ...
//   geometry::PlanarMotionPlanner& p = *g.robots[r].planner;
//   int body = g.configBody(r, c);                     // robot config_robot[c] standing at c
//
// Symbolic actions (PDDL actions bound to geometry, docs/symbolic-actions.md) come in as a
// SymbolicLayer, built by the solver's binding (solver/symbolic_binding.h): the graph gives each
// action the configurations of its robot inside its regions (those it has, else sampled ones; for
// an action while holding an object, only those where the robot can carry it) and the placements
// inside the regions of its object-in preconditions; obstacles bound to a fluent
// are not part of the static world but one body per planner (RobotGraph::conditional_body),
// present in a motion query exactly while the fluent says so.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "weave/placement_graph/placement_graph.h"

namespace weave::placement_graph {

struct MultiRobotOptions {
  double handover_grid_m = 0.1;        // object positions sampled for handovers
  int max_handovers_per_pair = 8;      // per object, giver robot and taker robot
  double handover_spacing_m = 0.5;     // between the object positions of kept handovers
  // Between a robot's front and a carried object (instead of PlacementGraphOptions::carry_gap_m):
  // at a handover the object is this far from both robots, and it must exceed the planner's
  // clearance margin (planar_motion.h, about 2.5 cm for a carried box) for the taker to leave.
  double carry_gap_m = 0.05;
};

// A PDDL action bound to geometry: the graph fills action.configs and
// action.placed_preconditions from the regions.
struct BoundSymbolicAction {
  SymbolicAction action;  // name, fluent preconditions, add, del, cost
  int robot = -1;         // problem robot whose base must be in every robot_regions (-1: none)
  std::vector<int> robot_regions;             // problem region indices
  std::vector<std::pair<int, int>> object_in;  // (problem object, region): the object in the region
  // (holding r o): the action happens while robot held_robot (== robot) carries problem object
  // held_object, inside a Move of it (SymbolicAction::held_object); -1: no holding.
  int held_object = -1;
  int held_robot = -1;
};

// Problem obstacle `obstacle` is absent exactly while fluent absent_when.fluent has
// absent_when.value ("present_unless: (door-open)": absent while (door-open) is true).
struct ConditionalObstacle {
  int obstacle = -1;
  FluentValue absent_when;
  bool presentIn(const std::vector<bool>& fluents) const { return fluents[absent_when.fluent] != absent_when.value; }
};

struct SymbolicLayer {
  std::vector<Fluent> fluents;
  std::vector<BoundSymbolicAction> actions;
  std::vector<ConditionalObstacle> obstacles;
  bool empty() const { return fluents.empty() && actions.empty() && obstacles.empty(); }
};

struct RobotGraph {
  int robot = -1;  // index into problem->robots
  std::unique_ptr<geometry::PlanarMotionPlanner> planner;
  double height_m = 0, front_m = 0, radius_m = 0;
  std::vector<std::vector<GraspInfo>> grasps;      // [object][grasp]: this robot's carried poses
  std::vector<std::vector<int>> placement_body;    // [object][placement]: body in this planner
  std::vector<int> carried_body;                   // [object]
  std::map<int, int> config_body;                  // other robots' configurations -> body
  std::vector<int> conditional_body;               // [k]: MultiRobotGraph::conditional[k] in this planner
};

struct HandoverInfo {
  Isometry3d X_WO = Isometry3d::Identity();  // the object while it passes, at carry height
};

struct MultiRobotGraph {
  const Problem* problem = nullptr;
  DiscreteTask task;
  std::vector<ConfigInfo> configs;
  std::vector<ObjectGraph> objects;  // placements, symmetric (grasps and bodies: per robot)
  std::vector<RobotGraph> robots;
  std::vector<HandoverInfo> handovers;  // like task.handovers
  std::vector<ConditionalObstacle> conditional;  // obstacles bound to fluents
  // task.symbolic_actions[i] is SymbolicLayer::actions[symbolic_source[i]] (actions whose regions
  // hold no configuration or placement are left out).
  std::vector<int> symbolic_source;
  std::string infeasible_reason;
  bool timed_out = false;

  int robotOf(int config) const { return task.config_robot[config]; }
  geometry::CarriedBody carried(int robot, int object, int grasp) const {
    return {robots[robot].carried_body[object], robots[robot].grasps[object][grasp].X_BO_carry};
  }
  // The body of robot config_robot[config] standing at `config` in robot r's planner.
  int configBody(int r, int config);
};

// Throws UnsupportedProblem for URDF robots, clutter (pushes), robot-in goals, and fact goals
// without a symbolic layer. `symbolic` may be null (no PDDL domain).
MultiRobotGraph buildMultiRobotGraph(const Problem& problem, const PlacementGraphOptions& options,
                                     const MultiRobotOptions& multi = {},
                                     geometry::Clock::time_point deadline = geometry::Clock::time_point::max(),
                                     const SymbolicLayer* symbolic = nullptr);

}  // namespace weave::placement_graph
