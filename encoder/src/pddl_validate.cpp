// The lifted plan simulator and validator (pddl_validate.h). Deliberately shares nothing with
// the grounder: formulas are evaluated as parsed, quantifiers over the objects of their types.
#include <functional>

#include "weave/encoder/pddl_validate.h"

namespace weave::encoder::pddl {

Simulator::Simulator(const Domain& d, const Problem& p) : d_(d), p_(p) {
  objects_of_.resize(d.types.size());
  for (std::size_t t = 0; t < d.types.size(); ++t)
    for (std::size_t o = 0; o < p.objects.size(); ++o)
      if (d.isSubtype(p.object_types[o], static_cast<int>(t))) objects_of_[t].push_back(static_cast<int>(o));
}

State Simulator::initial() const { return State(p_.init.begin(), p_.init.end()); }

namespace {

int valueOf(const Term& t, const std::vector<int>& b) { return t.is_var ? b.at(t.index) : t.index; }

GroundAtom atomOf(int predicate, const std::vector<Term>& args, const std::vector<int>& b) {
  GroundAtom a{predicate, {}};
  for (const Term& t : args) a.args.push_back(valueOf(t, b));
  return a;
}

}  // namespace

bool Simulator::holds(const Formula& f, const State& s, std::vector<int>& b) const {
  using K = Formula::Kind;
  switch (f.kind) {
    case K::True: return true;
    case K::False: return false;
    case K::Atom: return s.count(atomOf(f.predicate, f.args, b)) > 0;
    case K::Equal: return valueOf(f.args[0], b) == valueOf(f.args[1], b);
    case K::Not: return !holds(f.children[0], s, b);
    case K::And:
      for (const Formula& c : f.children)
        if (!holds(c, s, b)) return false;
      return true;
    case K::Or:
      for (const Formula& c : f.children)
        if (holds(c, s, b)) return true;
      return false;
    case K::Imply: return !holds(f.children[0], s, b) || holds(f.children[1], s, b);
    case K::Exists:
    case K::Forall: {
      const bool exists = f.kind == K::Exists;
      const std::size_t need = static_cast<std::size_t>(f.first_var) + f.vars.size();
      if (b.size() < need) b.resize(need, -1);
      std::function<bool(std::size_t)> rec = [&](std::size_t i) {
        if (i == f.vars.size()) return holds(f.children[0], s, b);
        for (int o : objects_of_[f.vars[i].type]) {
          b[f.first_var + i] = o;
          if (rec(i + 1) == exists) return exists;
        }
        return !exists;
      };
      return rec(0);
    }
  }
  return false;
}

std::string Simulator::whyNotApplicable(const State& s, int action, const std::vector<int>& args) const {
  const Action& a = d_.actions[action];
  if (args.size() != a.params.size())
    return "'" + a.name + "' takes " + std::to_string(a.params.size()) + " arguments, got " + std::to_string(args.size());
  for (std::size_t i = 0; i < args.size(); ++i)
    if (!d_.isSubtype(p_.object_types[args[i]], a.params[i].type))
      return "'" + p_.objects[args[i]] + "' is not of type '" + d_.types[a.params[i].type].name + "' (" +
             a.params[i].name + ")";
  std::vector<int> b = args;
  if (!holds(a.precondition, s, b)) return "the precondition of '" + a.name + "' does not hold";
  return "";
}

State Simulator::apply(const State& s, int action, const std::vector<int>& args, long long* cost) const {
  const Action& a = d_.actions[action];
  std::vector<GroundAtom> adds, dels;
  for (const Effect& e : a.effects) {
    std::vector<int> b = args;
    b.resize(static_cast<std::size_t>(e.first_var) + e.vars.size(), -1);
    std::function<void(std::size_t)> rec = [&](std::size_t i) {
      if (i == e.vars.size()) {
        if (!holds(e.condition, s, b)) return;
        for (const Atom& x : e.adds) adds.push_back(atomOf(x.predicate, x.args, b));
        for (const Atom& x : e.dels) dels.push_back(atomOf(x.predicate, x.args, b));
        return;
      }
      for (int o : objects_of_[e.vars[i].type]) {
        b[e.first_var + i] = o;
        rec(i + 1);
      }
    };
    rec(0);
  }
  State next = s;
  for (const GroundAtom& x : dels) next.erase(x);
  for (const GroundAtom& x : adds) next.insert(x);
  if (cost) {
    const bool costs = d_.requirements.action_costs || d_.total_cost >= 0;
    if (!a.cost.present) {
      *cost = costs ? 0 : 1;
    } else if (a.cost.function < 0) {
      *cost = a.cost.constant;
    } else {
      *cost = -1;
      std::vector<int> fargs;
      for (const Term& t : a.cost.args) fargs.push_back(valueOf(t, args));
      for (const FunctionValue& v : p_.init_functions)
        if (v.function == a.cost.function && v.args == fargs) *cost = v.value;
    }
  }
  return next;
}

bool Simulator::goal(const State& s) const {
  std::vector<int> b;
  return holds(p_.goal, s, b);
}

PlanCheck validatePlan(const Domain& d, const Problem& p, const std::vector<PlanStep>& plan) {
  PlanCheck c;
  const Simulator sim(d, p);
  State s = sim.initial();
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const PlanStep& step = plan[i];
    const std::string at = "step " + std::to_string(i + 1) + " (" + step.action + "): ";
    const int a = d.findAction(step.action);
    if (a < 0) {
      c.message = at + "unknown action '" + step.action + "'";
      return c;
    }
    std::vector<int> args;
    for (const std::string& n : step.args) {
      const int o = p.findObject(n);
      if (o < 0) {
        c.message = at + "unknown object '" + n + "'";
        return c;
      }
      args.push_back(o);
    }
    const std::string why = sim.whyNotApplicable(s, a, args);
    if (!why.empty()) {
      c.message = at + why;
      return c;
    }
    long long cost = 0;
    s = sim.apply(s, a, args, &cost);
    if (cost < 0) {
      c.message = at + "its cost is undefined (no value in :init)";
      return c;
    }
    c.cost += cost;
  }
  c.steps = static_cast<int>(plan.size());
  if (!sim.goal(s)) {
    c.message = "the goal does not hold after the " + std::to_string(plan.size()) + " steps of the plan";
    return c;
  }
  c.ok = true;
  c.message = "plan valid: " + std::to_string(plan.size()) + " steps, cost " + std::to_string(c.cost);
  return c;
}

}  // namespace weave::encoder::pddl
