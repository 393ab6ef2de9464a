// Grounding a PDDL problem: reachability-based, into facts and actions by index.
//
// A relaxed fixpoint (deletes ignored, negative fluent literals assumed possible) from the
// initial state gives the fluent facts that can ever become true and the actions whose
// preconditions can ever hold; only those are kept. Static predicates (in no effect) are folded
// into constants, as are facts that can never become true; quantifiers are expanded over the
// objects of their types, implications and negations pushed down (negation normal form), and
// conditional effects stay conditional (a condition per effect). A goal that folds to false is
// a proof that no plan exists.
//
//   pddl::GroundTask g = pddl::ground(domain, problem, deadline);
//   if (g.goal_unreachable) std::cout << "infeasible: " << g.unreachable_reason << "\n";
//   for (const pddl::GroundAction& a : g.actions) std::cout << g.actionName(a) << "\n";
//
// Facts keep their predicate and objects (GroundAtom), so that a later stage can bind them to
// weave's geometric predicates by predicate name.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "weave/encoder/pddl.h"

namespace weave::encoder::pddl {

// A ground formula in negation normal form over fact indices.
struct GroundFormula {
  enum class Kind { True, False, Lit, And, Or };
  Kind kind = Kind::True;
  int fact = -1;         // Lit
  bool positive = true;  // Lit
  std::vector<GroundFormula> children;  // And, Or (each with at least two children)
};

struct GroundEffect {
  GroundFormula condition;  // True for an unconditional effect
  std::vector<int> adds, dels;  // a fact both added and deleted is added (deletes apply first)
};

struct GroundAction {
  int schema = -1;        // index in Domain::actions
  std::vector<int> args;  // objects
  GroundFormula precondition;
  std::vector<GroundEffect> effects;
  long long cost = 1;  // 1 without :action-costs
};

struct GroundStats {
  int fluent_facts = 0;
  int static_facts = 0;
  int actions = 0;
  int relaxed_iterations = 0;
  double time_s = 0.0;
};

struct GroundTask {
  std::vector<GroundAtom> facts;  // the fluent facts that can be true in some reachable state
  std::vector<bool> init;         // per fact
  std::vector<GroundAction> actions;
  GroundFormula goal;
  bool goal_unreachable = false;  // proven: no reachable state satisfies the goal
  std::string unreachable_reason;
  bool unit_cost = true;  // no :action-costs (every action costs 1)
  bool timed_out = false;  // the deadline passed while grounding; the task is incomplete
  GroundStats stats;

  std::string actionName(const GroundAction& a) const;  // "(move a b)"
  std::string factName(int fact) const;                 // "(on a b)"
  PlanStep step(const GroundAction& a) const;

  const Domain* domain = nullptr;
  const Problem* problem = nullptr;
};

// Both must outlive the result. The deadline stops the fixpoint (timed_out is then set).
GroundTask ground(const Domain& domain, const Problem& problem, std::chrono::steady_clock::time_point deadline);

// Value of a ground formula in a state (one bool per fact).
bool evaluate(const GroundFormula& f, const std::vector<bool>& state);

}  // namespace weave::encoder::pddl
