// An independent PDDL plan validator: it applies the lifted actions of the domain (not the
// grounder's output) to the problem's initial state, checks every precondition and the goal,
// and sums the action costs. The tests' breadth-first search uses the same simulator.
//
//   std::vector<pddl::PlanStep> plan = pddl::parsePlan(text, "plan.ipc");
//   pddl::PlanCheck c = pddl::validatePlan(domain, problem, plan);
//   if (!c.ok) std::cerr << c.message << "\n";   // names the step and what failed
#pragma once

#include <set>
#include <string>
#include <vector>

#include "weave/encoder/pddl.h"

namespace weave::encoder::pddl {

// The state: every true atom, static ones included (closed world).
using State = std::set<GroundAtom>;

class Simulator {
 public:
  Simulator(const Domain& domain, const Problem& problem);
  State initial() const;
  // The objects a parameter of that type can take.
  const std::vector<int>& objectsOf(int type) const { return objects_of_[type]; }
  // Empty when the action applies; else why not.
  std::string whyNotApplicable(const State& s, int action, const std::vector<int>& args) const;
  // Applies the effects (conditions read in s; deletes first, then adds). Cost: -1 if undefined.
  State apply(const State& s, int action, const std::vector<int>& args, long long* cost = nullptr) const;
  bool goal(const State& s) const;
  bool holds(const Formula& f, const State& s, std::vector<int>& binding) const;

 private:
  const Domain& d_;
  const Problem& p_;
  std::vector<std::vector<int>> objects_of_;
};

struct PlanCheck {
  bool ok = false;
  std::string message;  // the first violation, or a summary
  long long cost = 0;
  int steps = 0;
};

PlanCheck validatePlan(const Domain& domain, const Problem& problem, const std::vector<PlanStep>& plan);

}  // namespace weave::encoder::pddl
