// The discrete task: the placement graph as the SMT encoder sees it, index-based, with no
// geometry. Built by buildPlacementGraph; encoded by weave::encoder (docs/encoding.md).
//
// One robot with a finite set of base configurations. Each object has a finite set of placements.
// A step of a plan is a macro action:
//   Move(o, a_pick, a_place): transit from the current configuration to the pick access a_pick
//     of o at its current placement, pick, transfer holding o to a_place, place o at a_place's
//     placement. Both accesses use the same grasp.
//   Push(o, push): clutter o is pushed from push.from to push.to, the robot standing at
//     push.config.
//   Go(c): transit to configuration c (robot goals).
// Frame axioms keep everything else. Conflicts and blockers are pairs or sets of literals that
// may not hold together.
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

struct DiscreteTask {
  int num_configs = 0;
  int start_config = 0;
  int robot_hands = 2;
  std::vector<ObjectDomain> objects;
  std::vector<Access> accesses;
  std::vector<Push> pushes;
  std::vector<PlacementConflict> placement_conflicts;
  std::vector<ConfigConflict> config_conflicts;
  // Robot goal: the final configuration is one of these; empty = none.
  std::vector<int> goal_configs;
  // Estimated motion cost between configurations (row-major num_configs^2), for plan costs.
  std::vector<double> motion_cost;

  double motionCost(int from, int to) const {
    return motion_cost.empty() ? 0.0 : motion_cost[static_cast<std::size_t>(from) * num_configs + to];
  }
};

}  // namespace weave::placement_graph
