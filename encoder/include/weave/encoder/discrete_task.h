// What the encoder adds to the discrete task (placement_graph/discrete_task.h): learned motion
// blocks, and the plans it returns.
#pragma once

#include <vector>

#include "weave/placement_graph/discrete_task.h"

namespace weave::encoder {

using placement_graph::Access;
using placement_graph::ConfigConflict;
using placement_graph::DiscreteTask;
using placement_graph::Fluent;
using placement_graph::FluentValue;
using placement_graph::Handover;
using placement_graph::RobotConflict;
using placement_graph::RobotDomain;
using placement_graph::SupportRequirement;
using placement_graph::SymbolicAction;
using placement_graph::ObjectDomain;
using placement_graph::Placed;
using placement_graph::PlacementConflict;
using placement_graph::Push;

// A learned fact: the motion from config `from` to config `to` (empty-handed when
// carried_object < 0, else holding carried_object with carried_grasp) is impossible while every
// object in `blockers` is at its placement, every other robot named in `blocking_configs` stands
// at that configuration and every fluent in `blocking_fluents` has that value (a door that is
// closed). An empty blocker set forbids the motion outright.
struct MotionBlock {
  int from = -1, to = -1;
  int carried_object = -1, carried_grasp = -1;
  std::vector<Placed> blockers;
  std::vector<int> blocking_configs;  // configurations of robots other than the mover
  std::vector<FluentValue> blocking_fluents;
};

// One step of a discrete plan.
struct DiscreteStep {
  enum class Kind { Move, Push, Go, Symbolic } kind = Kind::Move;
  int object = -1;
  int pick_access = -1, place_access = -1;  // Move: indices into task.accesses
  int handover = -1;                        // Move: index into task.handovers, or -1
  int push = -1;                            // Push: index into task.pushes
  // Go: target; Symbolic: where its robot stands (or -1); Move via a symbolic action: where the
  // action happens (or -1: at the pick configuration).
  int config = -1;
  int symbolic = -1;  // Symbolic, and Move via a held-object action: index into task.symbolic_actions
};

struct DiscretePlan {
  std::vector<DiscreteStep> steps;
  double cost = 0.0;
};

}  // namespace weave::encoder
