// PDDL actions bound to geometry (docs/symbolic-actions.md): a problem file names a PDDL domain
// (`pddl:`), whose actions combine with weave's built-in geometric actions. This reads the domain,
// binds its objects to the problem's robots, objects and regions (plus the domain's constants),
// grounds its actions and turns them into what the placement graph and the encoder use: fluents,
// symbolic actions with geometric preconditions (robot-in, object-in, holding) and obstacles that
// exist only while a fact is false (`present_unless`).
//
//   weave::SymbolicBinding b = weave::bindSymbolic(problem);  // throws ProblemError (file:line)
//   if (!b.layer.empty()) graph = buildMultiRobotGraph(problem, options, {}, deadline, &b.layer);
//   int f = b.findFluent("(door-open)");                      // -1 if no such fluent
#pragma once

#include <string>
#include <vector>

#include "weave/placement_graph/multi_robot_graph.h"
#include "weave/problem/problem.h"

namespace weave {

// A fact goal of the problem, bound: problem.goals[goal] holds when fluent `fluent` has value
// `value`; fluent -1: the fact is static (in no effect) and `static_holds` says whether it holds.
struct FactGoal {
  int goal = -1;
  int fluent = -1;
  bool value = true;
  bool static_holds = false;
};

struct SymbolicBinding {
  // Fluents (names "(door-open)", initial values, goals), the ground actions and the conditional
  // obstacles, in problem indices.
  placement_graph::SymbolicLayer layer;
  std::vector<FactGoal> fact_goals;
  // Non-empty when a fact goal is static and false: no plan can reach it.
  std::string infeasible_reason;

  int findFluent(const std::string& name) const;
  // The ground action named "(open-door forklift_a door_area)", or null.
  const placement_graph::BoundSymbolicAction* findAction(const std::string& name) const;
};

// Empty when the problem names no PDDL domain (then init facts, present_unless and fact goals are
// errors). Throws ProblemError naming the problem or domain file, line and column: an unknown
// predicate, object or type; a wrong number of arguments; a geometric predicate in an effect, in
// init, a fact goal or present_unless, or negated; two holding literals in one action, holding by
// a robot other than the action's (of robot-in), holding something that is no movable object; an
// obstacle bound to an unknown fact; preconditions or effects outside the bound subset (a
// conjunction of literals, unconditional effects). An action with (holding ?r ?o) gets
// BoundSymbolicAction::held_object/held_robot and its robot is ?r.
SymbolicBinding bindSymbolic(const Problem& problem);

// Does the problem use the symbolic layer (a PDDL domain, init facts, an obstacle bound to a
// fact, a fact goal)? solve() then plans it with solveMultiRobot, for one robot too.
bool usesSymbolicLayer(const Problem& problem);

}  // namespace weave
