// The discrete task: the placement graph as the SMT encoder sees it, index-based, with no
// geometry. Built by buildPlacementGraph; encoded by weave::encoder (docs/encoding.md).
//
// Robots, each with its own finite set of configurations (config_robot[c] says whose c is).
// Each object has a finite set of placements; symbolic fluents are Booleans. A step of a plan
// is one macro action:
//   Move(o, a_pick, a_place): the robot of a_pick transits to it from where it stands, picks o at
//     its current placement, transfers holding o to a_place, places o at a_place's placement.
//     Both accesses use the same grasp and belong to the same robot.
//   Move with a handover h: the giver (robot of a_pick == robot of h.giver_config) picks o at
//     a_pick and transfers it to h.giver_config; then the taker transits to h.taker_config, takes
//     o with h.taker_grasp, transfers it to a_place (the taker's) and places it. The giver ends
//     at h.giver_config.
//   Push(o, push): clutter o is pushed from push.from to push.to, its robot at push.config.
//   Go(c): the robot of c transits to c (robot goals).
//   Symbolic(s, c): a symbolic action (from PDDL): its robot transits to c (one of s.configs;
//     no robot and no motion when s.configs is empty), then its effects on fluents apply.
//   Move via s: a Move (no handover) during which symbolic action s with a held_object applies:
//     pick, transfer to c (one of s.configs; none when s.configs is empty: at the pick config),
//     s's effects, transfer on from c to a_place (planned in the state after s), place.
// Frame axioms keep everything else. Conflicts and blockers are sets of literals that may not
// hold together.
//
// A task with an empty `robots` list has one robot: start_config, goal_configs and robot_hands
// describe it, and every configuration is its (the single-robot shorthand).
//
//   DiscreteTask task;
//   task.num_configs = 3; task.start_config = 0;
//   task.objects.push_back({"cube", /*placements=*/2, /*initial=*/0, /*goal=*/{1}, 2, false});
//   task.accesses.push_back({0, 0, 0, 1, 1.0});   // pick cube at p0 with grasp 0 from config 1
//   task.accesses.push_back({0, 1, 0, 2, 1.0});
#pragma once

#include <string>
#include <vector>

namespace weave::placement_graph {

struct ObjectDomain {
  std::string name;
  int num_placements = 0;
  int initial_placement = 0;
  // The object must end at one of these; empty = no goal for this object.
  std::vector<int> goal_placements;
  int hands = 1;
  bool clutter = false;
};

// The robot at `config` can pick or place `object` at `placement` with `grasp`.
struct Access {
  int object = -1, placement = -1, grasp = -1, config = -1;
  double cost = 0.0;  // estimated cost of the pick or place itself
};

// Clutter `object` is pushed from placement `from` to `to`, the robot at `config` (before and
// after).
struct Push {
  int object = -1, from = -1, to = -1, config = -1;
  double cost = 0.0;
};

// (object, placement): object sits at placement.
struct Placed {
  int object = -1, placement = -1;
  bool operator<(const Placed& o) const { return object != o.object ? object < o.object : placement < o.placement; }
  bool operator==(const Placed& o) const { return object == o.object && placement == o.placement; }
};

// Two placements of different objects that overlap.
struct PlacementConflict {
  Placed a, b;
};

// The robot standing at `config` collides with `placed`.
struct ConfigConflict {
  int config = -1;
  Placed placed;
};

// A robot of a multi-robot task.
struct RobotDomain {
  std::string name;
  int start_config = 0;
  std::vector<int> goal_configs;  // the robot ends at one of these; empty = anywhere
  int hands = 2;
};

// Object `object` passes from the robot standing at giver_config, holding it with giver_grasp, to
// the robot standing at taker_config, which takes it with taker_grasp.
struct Handover {
  int object = -1;
  int giver_grasp = -1, giver_config = -1;
  int taker_grasp = -1, taker_config = -1;
  double cost = 0.0;
};

// Stacking: while `top` holds, one of `supports` holds too (the object below; for a tower, any
// object at the level below; empty: top never holds after the start). An object with something
// standing on it therefore cannot be picked, and nothing is put where it has no support.
struct SupportRequirement {
  Placed top;
  std::vector<Placed> supports;
};

// Two robots may not stand at config_a and config_b at the same time.
struct RobotConflict {
  int config_a = -1, config_b = -1;
};

struct Fluent {
  std::string name;
  bool initial = false;
  int goal = -1;  // -1: no goal, 0: must end false, 1: must end true
};

struct FluentValue {
  int fluent = -1;
  bool value = true;
  bool operator==(const FluentValue& o) const { return fluent == o.fluent && value == o.value; }
};

// A symbolic action (grounded, STRIPS with geometric preconditions). Delete effects apply
// before add effects, as in PDDL.
struct SymbolicAction {
  std::string name;
  std::vector<int> configs;  // its robot stands at one of these; empty = no robot involved
  std::vector<FluentValue> preconditions;
  // Each inner list is a disjunction: one of these (object, placement) holds before the step.
  std::vector<std::vector<Placed>> placed_preconditions;
  std::vector<int> add, del;  // fluents
  double cost = 0.0;
  // (holding r o): the action happens inside a Move of held_object by robot held_robot, never
  // in a step of its own: the robot picks the object, transfers it to one of `configs` (with
  // `configs` empty, it acts at the pick configuration), the action applies (preconditions read
  // before the step, effects after it), and the robot transfers the object on to its place.
  int held_object = -1;
  int held_robot = -1;  // index into robots (0 with the single-robot shorthand)

  // Its effects on fluent values (indexed like DiscreteTask::fluents): deletes, then adds.
  void applyTo(std::vector<bool>& fluents) const {
    for (int f : del) fluents[f] = false;
    for (int f : add) fluents[f] = true;
  }
};

struct DiscreteTask {
  int num_configs = 0;
  // Single-robot shorthand (robots empty): the robot's start, hands and goal configurations.
  int start_config = 0;
  int robot_hands = 2;
  // Several robots: each configuration belongs to one (config_robot, num_configs entries).
  std::vector<RobotDomain> robots;
  std::vector<int> config_robot;
  std::vector<Handover> handovers;
  std::vector<RobotConflict> robot_conflicts;
  std::vector<Fluent> fluents;
  std::vector<SymbolicAction> symbolic_actions;
  std::vector<ObjectDomain> objects;
  std::vector<Access> accesses;
  std::vector<Push> pushes;
  std::vector<PlacementConflict> placement_conflicts;
  std::vector<ConfigConflict> config_conflicts;
  std::vector<SupportRequirement> supports;
  // Single-robot shorthand: the final configuration is one of these; empty = none.
  std::vector<int> goal_configs;
  // Estimated motion cost between configurations (row-major num_configs^2), for plan costs.
  std::vector<double> motion_cost;

  double motionCost(int from, int to) const {
    return motion_cost.empty() ? 0.0 : motion_cost[static_cast<std::size_t>(from) * num_configs + to];
  }
};

}  // namespace weave::placement_graph
