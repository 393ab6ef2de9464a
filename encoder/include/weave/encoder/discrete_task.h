// What the encoder adds to the discrete task (placement_graph/discrete_task.h): learned motion
// blocks, and the plans it returns.
#pragma once

#include <vector>

#include "weave/placement_graph/discrete_task.h"

namespace weave::encoder {

using placement_graph::Access;
using placement_graph::ConfigConflict;
using placement_graph::DiscreteTask;
using placement_graph::ObjectDomain;
using placement_graph::Placed;
using placement_graph::PlacementConflict;
using placement_graph::Push;

// A learned fact: the motion from config `from` to config `to` (empty-handed when
// carried_object < 0, else holding carried_object with carried_grasp) is impossible while every
// object in `blockers` is at its placement. An empty blocker set forbids the motion outright.
struct MotionBlock {
  int from = -1, to = -1;
  int carried_object = -1, carried_grasp = -1;
  std::vector<Placed> blockers;
};

// One step of a discrete plan.
struct DiscreteStep {
  enum class Kind { Move, Push, Go } kind = Kind::Move;
  int object = -1;
  int pick_access = -1, place_access = -1;  // Move: indices into task.accesses
  int push = -1;                            // Push: index into task.pushes
  int config = -1;                          // Go: target configuration
};

struct DiscretePlan {
  std::vector<DiscreteStep> steps;
  double cost = 0.0;
};

}  // namespace weave::encoder
