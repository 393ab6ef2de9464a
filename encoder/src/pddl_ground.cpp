// Reachability-based grounding (pddl_ground.h).
#include <algorithm>
#include <functional>
#include <map>
#include <set>

#include "weave/encoder/pddl_ground.h"

namespace weave::encoder::pddl {

using Clock = std::chrono::steady_clock;

std::string GroundTask::actionName(const GroundAction& a) const {
  std::string s = "(" + domain->actions[a.schema].name;
  for (int o : a.args) s += " " + problem->objects[o];
  return s + ")";
}

std::string GroundTask::factName(int fact) const { return toString(*domain, *problem, facts[fact]); }

PlanStep GroundTask::step(const GroundAction& a) const {
  PlanStep s;
  s.action = domain->actions[a.schema].name;
  for (int o : a.args) s.args.push_back(problem->objects[o]);
  return s;
}

bool evaluate(const GroundFormula& f, const std::vector<bool>& state) {
  switch (f.kind) {
    case GroundFormula::Kind::True: return true;
    case GroundFormula::Kind::False: return false;
    case GroundFormula::Kind::Lit: return state[f.fact] == f.positive;
    case GroundFormula::Kind::And:
      return std::all_of(f.children.begin(), f.children.end(), [&](const GroundFormula& c) { return evaluate(c, state); });
    case GroundFormula::Kind::Or:
      return std::any_of(f.children.begin(), f.children.end(), [&](const GroundFormula& c) { return evaluate(c, state); });
  }
  return false;
}

namespace {

using Kind = Formula::Kind;

// Negation normal form: Not only directly above Atom or Equal; no Imply.
Formula nnf(const Formula& f, bool negate) {
  Formula out;
  out.loc = f.loc;
  switch (f.kind) {
    case Kind::True:
    case Kind::False: {
      const bool value = (f.kind == Kind::True) != negate;
      out.kind = value ? Kind::True : Kind::False;
      return out;
    }
    case Kind::Atom:
    case Kind::Equal:
      if (!negate) return f;
      out.kind = Kind::Not;
      out.children.push_back(f);
      return out;
    case Kind::Not: return nnf(f.children[0], !negate);
    case Kind::And:
    case Kind::Or:
      out.kind = (f.kind == Kind::And) != negate ? Kind::And : Kind::Or;
      for (const Formula& c : f.children) out.children.push_back(nnf(c, negate));
      return out;
    case Kind::Imply: {  // a -> b  ==  (not a) or b
      Formula o;
      o.kind = Kind::Or;
      o.loc = f.loc;
      Formula na;
      na.kind = Kind::Not;
      na.loc = f.loc;
      na.children.push_back(f.children[0]);
      o.children = {na, f.children[1]};
      return nnf(o, negate);
    }
    case Kind::Exists:
    case Kind::Forall:
      out.kind = (f.kind == Kind::Exists) != negate ? Kind::Exists : Kind::Forall;
      out.vars = f.vars;
      out.first_var = f.first_var;
      out.children.push_back(nnf(f.children[0], negate));
      return out;
  }
  return out;
}

void flattenAnd(const Formula& f, std::vector<const Formula*>& out) {
  if (f.kind == Kind::And) {
    for (const Formula& c : f.children) flattenAnd(c, out);
  } else {
    out.push_back(&f);
  }
}

// The largest action parameter (index < n_params) a formula mentions, -1 if none.
int maxParam(const Formula& f, int n_params) {
  int m = -1;
  for (const Term& t : f.args)
    if (t.is_var && t.index < n_params) m = std::max(m, t.index);
  for (const Formula& c : f.children) m = std::max(m, maxParam(c, n_params));
  return m;
}

GroundFormula constant(bool v) {
  GroundFormula g;
  g.kind = v ? GroundFormula::Kind::True : GroundFormula::Kind::False;
  return g;
}

GroundFormula junction(GroundFormula::Kind kind, std::vector<GroundFormula> parts) {
  const bool is_and = kind == GroundFormula::Kind::And;
  const GroundFormula::Kind absorbing = is_and ? GroundFormula::Kind::False : GroundFormula::Kind::True;
  const GroundFormula::Kind neutral = is_and ? GroundFormula::Kind::True : GroundFormula::Kind::False;
  GroundFormula out;
  out.kind = kind;
  for (GroundFormula& p : parts) {
    if (p.kind == absorbing) return constant(!is_and);
    if (p.kind == neutral) continue;
    if (p.kind == kind) {
      for (GroundFormula& c : p.children) out.children.push_back(std::move(c));
    } else {
      out.children.push_back(std::move(p));
    }
  }
  // f and (not f) side by side: a contradiction (and) or a tautology (or).
  std::set<std::pair<int, bool>> lits;
  for (const GroundFormula& c : out.children)
    if (c.kind == GroundFormula::Kind::Lit) {
      if (lits.count({c.fact, !c.positive})) return constant(!is_and);
      lits.insert({c.fact, c.positive});
    }
  if (out.children.empty()) return constant(is_and);
  if (out.children.size() == 1) return std::move(out.children[0]);
  return out;
}

class Grounder {
 public:
  Grounder(const Domain& d, const Problem& p, Clock::time_point deadline) : d_(d), p_(p), deadline_(deadline) {
    fluent_.assign(d.predicates.size(), false);
    for (const Action& a : d.actions)
      for (const Effect& e : a.effects) {
        for (const Atom& x : e.adds) fluent_[x.predicate] = true;
        for (const Atom& x : e.dels) fluent_[x.predicate] = true;
      }
    for (const GroundAtom& a : p.init) {
      if (fluent_[a.predicate]) {
        reach(a);
      } else {
        static_true_.insert(a);
      }
    }
    objects_of_.resize(d.types.size());
    for (std::size_t t = 0; t < d.types.size(); ++t)
      for (std::size_t o = 0; o < p.objects.size(); ++o)
        if (d.isSubtype(p.object_types[o], static_cast<int>(t))) objects_of_[t].push_back(static_cast<int>(o));
    // Filled in place: conjuncts point into pre.
    schemas_.resize(d.actions.size());
    for (std::size_t i = 0; i < d.actions.size(); ++i) {
      const Action& a = d.actions[i];
      Schema& s = schemas_[i];
      s.pre = nnf(a.precondition, false);
      flattenAnd(s.pre, s.conjuncts);
      for (const Formula* c : s.conjuncts) s.ready_at.push_back(maxParam(*c, static_cast<int>(a.params.size())));
      for (const Effect& e : a.effects) s.conditions.push_back(nnf(e.condition, false));
    }
  }

  GroundTask run() {
    const auto start = Clock::now();
    GroundTask task;
    task.domain = &d_;
    task.problem = &p_;
    task.unit_cost = !d_.requirements.action_costs && d_.total_cost < 0;
    // Relaxed fixpoint: keep applying every relaxed-applicable action until no new fact.
    for (bool changed = true; changed && !timed_out_;) {
      changed = false;
      ++task.stats.relaxed_iterations;
      const std::size_t before = ids_.size();
      for (std::size_t a = 0; a < d_.actions.size() && !timed_out_; ++a) {
        binding_.assign(64, -1);
        enumerate(static_cast<int>(a), 0);
      }
      changed = ids_.size() != before;
    }
    task.timed_out = timed_out_;
    task.facts = facts_;
    task.init.assign(facts_.size(), false);
    for (const GroundAtom& a : p_.init)
      if (fluent_[a.predicate]) task.init[ids_.at(a)] = true;
    for (std::size_t a = 0; a < d_.actions.size(); ++a)
      for (const std::vector<int>& args : applicable_[static_cast<int>(a)]) {
        GroundAction g;
        if (build(static_cast<int>(a), args, g)) task.actions.push_back(std::move(g));
      }
    binding_.assign(64, -1);
    const Formula goal = nnf(p_.goal, false);
    task.goal = groundFormula(goal);
    if (task.goal.kind == GroundFormula::Kind::False) {
      task.goal_unreachable = true;
      task.unreachable_reason = explain(goal);
    }
    task.stats.fluent_facts = static_cast<int>(facts_.size());
    task.stats.static_facts = static_cast<int>(static_true_.size());
    task.stats.actions = static_cast<int>(task.actions.size());
    task.stats.time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return task;
  }

 private:
  struct Schema {
    Formula pre;
    std::vector<const Formula*> conjuncts;
    std::vector<int> ready_at;  // the conjunct can be checked once this parameter is bound
    std::vector<Formula> conditions;  // per effect, in NNF
  };

  bool reach(const GroundAtom& a) {
    if (ids_.count(a)) return false;
    ids_.emplace(a, static_cast<int>(facts_.size()));
    facts_.push_back(a);
    return true;
  }

  int value(const Term& t) const { return t.is_var ? binding_[t.index] : t.index; }

  GroundAtom atomOf(int predicate, const std::vector<Term>& args) const {
    GroundAtom g{predicate, {}};
    for (const Term& t : args) g.args.push_back(value(t));
    return g;
  }

  void bind(int var, int object) {
    if (var >= static_cast<int>(binding_.size())) binding_.resize(static_cast<std::size_t>(var) + 16, -1);
    binding_[var] = object;
  }

  // Relaxed truth (an over-approximation of "true in some reachable state").
  bool relaxed(const Formula& f) {
    switch (f.kind) {
      case Kind::True: return true;
      case Kind::False: return false;
      case Kind::Atom: {
        const GroundAtom g = atomOf(f.predicate, f.args);
        return fluent_[f.predicate] ? ids_.count(g) > 0 : static_true_.count(g) > 0;
      }
      case Kind::Equal: return value(f.args[0]) == value(f.args[1]);
      case Kind::Not: {
        const Formula& c = f.children[0];
        if (c.kind == Kind::Equal) return value(c.args[0]) != value(c.args[1]);
        return fluent_[c.predicate] || static_true_.count(atomOf(c.predicate, c.args)) == 0;
      }
      case Kind::And:
        for (const Formula& c : f.children)
          if (!relaxed(c)) return false;
        return true;
      case Kind::Or:
        for (const Formula& c : f.children)
          if (relaxed(c)) return true;
        return false;
      case Kind::Exists:
      case Kind::Forall: return quantify(f, 0, [&] { return relaxed(f.children[0]); });
      case Kind::Imply: break;  // not in NNF
    }
    return false;
  }

  // Exists: some binding of f.vars[i..] makes body() true; Forall: every binding does.
  bool quantify(const Formula& f, std::size_t i, const std::function<bool()>& body) {
    if (i == f.vars.size()) return body();
    const bool exists = f.kind == Kind::Exists;
    for (int o : objects_of_[f.vars[i].type]) {
      bind(f.first_var + static_cast<int>(i), o);
      if (quantify(f, i + 1, body) == exists) return exists;
    }
    return !exists;
  }

  void enumerate(int a, std::size_t param) {
    if (timed_out_) return;
    if ((++nodes_ & 1023) == 0 && Clock::now() >= deadline_) {
      timed_out_ = true;
      return;
    }
    const Action& act = d_.actions[a];
    Schema& s = schemas_[a];
    // Conjuncts that became checkable with the last bound parameter.
    const int last = static_cast<int>(param) - 1;
    for (std::size_t c = 0; c < s.conjuncts.size(); ++c)
      if (s.ready_at[c] == last && !relaxed(*s.conjuncts[c])) return;
    if (param < act.params.size()) {
      for (int o : objects_of_[act.params[param].type]) {
        bind(static_cast<int>(param), o);
        enumerate(a, param + 1);
      }
      return;
    }
    std::vector<int> args(binding_.begin(), binding_.begin() + static_cast<long>(act.params.size()));
    if (!costDefined(act)) return;
    applicable_[a].insert(args);
    for (std::size_t e = 0; e < act.effects.size(); ++e) {
      const Effect& eff = act.effects[e];
      Formula holder;
      holder.kind = Kind::Forall;
      holder.vars = eff.vars;
      holder.first_var = eff.first_var;
      quantify(holder, 0, [&] {
        if (relaxed(s.conditions[e]))
          for (const Atom& x : eff.adds) reach(atomOf(x.predicate, x.args));
        return true;
      });
    }
  }

  bool costDefined(const Action& act) const { return costOf(act) >= 0; }

  // -1: the cost function has no value for these arguments (the action is then inapplicable).
  long long costOf(const Action& act) const {
    if (!act.cost.present) return (d_.requirements.action_costs || d_.total_cost >= 0) ? 0 : 1;
    if (act.cost.function < 0) return act.cost.constant;
    std::vector<int> args;
    for (const Term& t : act.cost.args) args.push_back(value(t));
    for (const FunctionValue& v : p_.init_functions)
      if (v.function == act.cost.function && v.args == args) return v.value;
    return -1;
  }

  GroundFormula groundFormula(const Formula& f) {
    switch (f.kind) {
      case Kind::True: return constant(true);
      case Kind::False: return constant(false);
      case Kind::Equal: return constant(value(f.args[0]) == value(f.args[1]));
      case Kind::Atom:
      case Kind::Not: {
        const bool positive = f.kind == Kind::Atom;
        const Formula& a = positive ? f : f.children[0];
        if (a.kind == Kind::Equal) return constant((value(a.args[0]) == value(a.args[1])) == positive);
        const GroundAtom g = atomOf(a.predicate, a.args);
        if (!fluent_[a.predicate]) return constant((static_true_.count(g) > 0) == positive);
        const auto it = ids_.find(g);
        if (it == ids_.end()) return constant(!positive);  // never true
        GroundFormula l;
        l.kind = GroundFormula::Kind::Lit;
        l.fact = it->second;
        l.positive = positive;
        return l;
      }
      case Kind::And:
      case Kind::Or: {
        std::vector<GroundFormula> parts;
        for (const Formula& c : f.children) parts.push_back(groundFormula(c));
        return junction(f.kind == Kind::And ? GroundFormula::Kind::And : GroundFormula::Kind::Or, std::move(parts));
      }
      case Kind::Exists:
      case Kind::Forall: {
        std::vector<GroundFormula> parts;
        expand(f, 0, parts);
        return junction(f.kind == Kind::Forall ? GroundFormula::Kind::And : GroundFormula::Kind::Or, std::move(parts));
      }
      case Kind::Imply: break;
    }
    return constant(false);
  }

  void expand(const Formula& f, std::size_t i, std::vector<GroundFormula>& parts) {
    if (i == f.vars.size()) {
      parts.push_back(groundFormula(f.children[0]));
      return;
    }
    for (int o : objects_of_[f.vars[i].type]) {
      bind(f.first_var + static_cast<int>(i), o);
      expand(f, i + 1, parts);
    }
  }

  bool build(int a, const std::vector<int>& args, GroundAction& g) {
    const Action& act = d_.actions[a];
    binding_.assign(64, -1);
    for (std::size_t i = 0; i < args.size(); ++i) bind(static_cast<int>(i), args[i]);
    g.schema = a;
    g.args = args;
    g.precondition = groundFormula(schemas_[a].pre);
    if (g.precondition.kind == GroundFormula::Kind::False) return false;
    g.cost = costOf(act);
    for (std::size_t e = 0; e < act.effects.size(); ++e) {
      const Effect& eff = act.effects[e];
      Formula holder;
      holder.kind = Kind::Forall;
      holder.vars = eff.vars;
      holder.first_var = eff.first_var;
      quantify(holder, 0, [&] {
        GroundEffect ge;
        ge.condition = groundFormula(schemas_[a].conditions[e]);
        if (ge.condition.kind == GroundFormula::Kind::False) return true;
        for (const Atom& x : eff.adds) {
          const auto it = ids_.find(atomOf(x.predicate, x.args));
          if (it != ids_.end()) ge.adds.push_back(it->second);
        }
        for (const Atom& x : eff.dels) {
          const auto it = ids_.find(atomOf(x.predicate, x.args));
          if (it != ids_.end() && std::find(ge.adds.begin(), ge.adds.end(), it->second) == ge.adds.end())
            ge.dels.push_back(it->second);
        }
        if (!ge.adds.empty() || !ge.dels.empty()) g.effects.push_back(std::move(ge));
        return true;
      });
    }
    return true;
  }

  // Why a goal folded to false: the first conjunct that can never hold.
  std::string explain(const Formula& goal) {
    std::vector<const Formula*> parts;
    flattenAnd(goal, parts);
    for (const Formula* c : parts) {
      if (groundFormula(*c).kind != GroundFormula::Kind::False) continue;
      if (c->kind == Kind::Atom) {
        const GroundAtom g = atomOf(c->predicate, c->args);
        const std::string name = toString(d_, p_, g);
        if (!fluent_[c->predicate]) return "the goal " + name + " is false initially and no action changes it";
        return "the goal " + name + " cannot be reached: no sequence of actions makes it true";
      }
      if (c->kind == Kind::Not && c->children[0].kind == Kind::Atom)
        return "the goal (not " + toString(d_, p_, atomOf(c->children[0].predicate, c->children[0].args)) +
               ") is true initially and no action changes it";
      return "the goal condition at line " + std::to_string(c->loc.line) + " cannot hold in any reachable state";
    }
    return "the goal cannot hold in any reachable state";
  }

  const Domain& d_;
  const Problem& p_;
  Clock::time_point deadline_;
  std::vector<bool> fluent_;
  std::set<GroundAtom> static_true_;
  std::map<GroundAtom, int> ids_;
  std::vector<GroundAtom> facts_;
  std::vector<std::vector<int>> objects_of_;
  std::vector<Schema> schemas_;
  std::vector<int> binding_;
  std::map<int, std::set<std::vector<int>>> applicable_;
  long long nodes_ = 0;
  bool timed_out_ = false;
};

}  // namespace

GroundTask ground(const Domain& domain, const Problem& problem, Clock::time_point deadline) {
  return Grounder(domain, problem, deadline).run();
}

}  // namespace weave::encoder::pddl
