// The sequential SMT encoding of a ground PDDL task and the planning loop (pddl_planner.h).
#include <algorithm>
#include <optional>
#include <sstream>

#include "weave/encoder/pddl_planner.h"

namespace weave::encoder::pddl {

using Clock = std::chrono::steady_clock;

const char* toString(PddlStatus s) {
  switch (s) {
    case PddlStatus::PlanFound: return "plan_found";
    case PddlStatus::Infeasible: return "infeasible";
    case PddlStatus::NoPlanInHorizon: return "no_plan_in_horizon";
    case PddlStatus::TimeLimit: return "time_limit";
  }
  return "unknown";
}

struct PddlEncoding::Impl {
  const GroundTask& task;
  SmtBackend& s;
  std::vector<std::vector<Lit>> fact;  // fact[t][f], states 0..steps
  std::vector<std::vector<Lit>> act;   // act[t][a], steps 1..steps (act[0] empty)
  std::vector<std::optional<Lit>> goal;  // g_k
  std::optional<Lit> true_lit;
  StepSemantics semantics = StepSemantics::Sequential;
  bool cnf_exactly_one = true;
  // ForallStep: per fact, the actions that change it and those that only read it.
  std::vector<std::vector<int>> writers, readers;

  Impl(const GroundTask& t, SmtBackend& b, StepSemantics sem, bool cnf)
      : task(t), s(b), semantics(sem), cnf_exactly_one(cnf) {
    if (semantics == StepSemantics::ForallStep) indexInterference();
    std::vector<Lit> state;
    for (std::size_t f = 0; f < task.facts.size(); ++f) {
      state.push_back(s.newBool(task.factName(static_cast<int>(f)) + "@0"));
      s.addClause({task.init[f] ? state.back() : ~state.back()});
    }
    fact.push_back(std::move(state));
    act.emplace_back();
  }

  Lit trueLit() {
    if (!true_lit) {
      true_lit = s.newBool("true");
      s.addClause({*true_lit});
    }
    return *true_lit;
  }

  // guard -> f in state t (f occurs positively: one-directional Tseitin).
  void assertImplies(Lit guard, const GroundFormula& f, int t) {
    using K = GroundFormula::Kind;
    switch (f.kind) {
      case K::True: return;
      case K::False: s.addClause({~guard}); return;
      case K::Lit: s.addClause({~guard, lit(f, t)}); return;
      case K::And:
        for (const GroundFormula& c : f.children) assertImplies(guard, c, t);
        return;
      case K::Or: {
        std::vector<Lit> clause{~guard};
        for (const GroundFormula& c : f.children) {
          if (c.kind == K::Lit) {
            clause.push_back(lit(c, t));
          } else {
            const Lit y = s.newBool("or@" + std::to_string(t));
            assertImplies(y, c, t);
            clause.push_back(y);
          }
        }
        s.addClause(clause);
        return;
      }
    }
  }

  Lit lit(const GroundFormula& f, int t) const {
    const Lit l = fact[t][f.fact];
    return f.positive ? l : ~l;
  }

  // A literal equivalent to f in state t (full Tseitin: effect conditions must be exact, the
  // frame axioms rely on an effect not firing when its condition is false).
  Lit define(const GroundFormula& f, int t) {
    using K = GroundFormula::Kind;
    switch (f.kind) {
      case K::True: return trueLit();
      case K::False: return ~trueLit();
      case K::Lit: return lit(f, t);
      case K::And:
      case K::Or: {
        const bool is_and = f.kind == K::And;
        std::vector<Lit> parts;
        for (const GroundFormula& c : f.children) parts.push_back(define(c, t));
        const Lit y = s.newBool(std::string(is_and ? "and@" : "or@") + std::to_string(t));
        std::vector<Lit> big{is_and ? y : ~y};
        for (const Lit& p : parts) {
          if (is_and) {
            s.addClause({~y, p});
            big.push_back(~p);
          } else {
            s.addClause({y, ~p});
            big.push_back(p);
          }
        }
        s.addClause(big);
        return y;
      }
    }
    return trueLit();
  }

  void encodeStep() {
    const int t = static_cast<int>(fact.size());  // the new state; the step goes from t-1 to t
    std::vector<Lit> state;
    for (std::size_t f = 0; f < task.facts.size(); ++f)
      state.push_back(s.newBool(task.factName(static_cast<int>(f)) + "@" + std::to_string(t)));
    fact.push_back(std::move(state));
    std::vector<Lit> acts;
    for (const GroundAction& a : task.actions) acts.push_back(s.newBool(task.actionName(a) + "@" + std::to_string(t)));
    act.push_back(acts);
    if (semantics == StepSemantics::ForallStep) {
      excludeInterference(acts, t);
    } else if (cnf_exactly_one) {
      exactlyOneLadder(acts, t);
    } else {
      s.addExactlyOne(acts);
    }
    std::vector<std::vector<Lit>> adders(task.facts.size()), deleters(task.facts.size());
    for (std::size_t i = 0; i < task.actions.size(); ++i) {
      const GroundAction& a = task.actions[i];
      assertImplies(acts[i], a.precondition, t - 1);
      for (const GroundEffect& e : a.effects) {
        Lit fire = acts[i];
        if (e.condition.kind != GroundFormula::Kind::True) {
          const Lit c = define(e.condition, t - 1);
          fire = s.newBool("fire@" + std::to_string(t));
          s.addClause({~fire, acts[i]});
          s.addClause({~fire, c});
          s.addClause({fire, ~acts[i], ~c});
        }
        for (int f : e.adds) adders[f].push_back(fire);
        for (int f : e.dels) deleters[f].push_back(fire);
      }
    }
    for (std::size_t f = 0; f < task.facts.size(); ++f) {
      const Lit before = fact[t - 1][f], after = fact[t][f];
      for (const Lit& e : adders[f]) s.addClause({~e, after});
      for (const Lit& d : deleters[f]) {
        std::vector<Lit> c{~d, ~after};
        c.insert(c.end(), adders[f].begin(), adders[f].end());  // an add of the same action wins
        s.addClause(c);
      }
      std::vector<Lit> stays_true{~before, after};
      stays_true.insert(stays_true.end(), deleters[f].begin(), deleters[f].end());
      s.addClause(stays_true);
      std::vector<Lit> stays_false{before, ~after};
      stays_false.insert(stays_false.end(), adders[f].begin(), adders[f].end());
      s.addClause(stays_false);
    }
  }

  static void collectFacts(const GroundFormula& f, std::vector<int>& out) {
    if (f.kind == GroundFormula::Kind::Lit) out.push_back(f.fact);
    for (const GroundFormula& c : f.children) collectFacts(c, out);
  }

  // Two actions interfere when one changes a fact (any effect, conditional or not) that the
  // other reads (precondition or effect condition) or also changes. Non-interfering actions give
  // the same result in every order, from the same state: the forall-step semantics.
  void indexInterference() {
    writers.assign(task.facts.size(), {});
    readers.assign(task.facts.size(), {});
    for (std::size_t a = 0; a < task.actions.size(); ++a) {
      const GroundAction& g = task.actions[a];
      std::vector<int> w, r;
      collectFacts(g.precondition, r);
      for (const GroundEffect& e : g.effects) {
        collectFacts(e.condition, r);
        w.insert(w.end(), e.adds.begin(), e.adds.end());
        w.insert(w.end(), e.dels.begin(), e.dels.end());
      }
      std::sort(w.begin(), w.end());
      w.erase(std::unique(w.begin(), w.end()), w.end());
      std::sort(r.begin(), r.end());
      r.erase(std::unique(r.begin(), r.end()), r.end());
      for (int f : w) writers[f].push_back(static_cast<int>(a));
      for (int f : r)
        if (!std::binary_search(w.begin(), w.end(), f)) readers[f].push_back(static_cast<int>(a));
    }
  }

  // Per fact: at most one writer, and no reader beside a writer. Linear in the size of the
  // index: a literal "f is written at step t" implied by every writer.
  void excludeInterference(const std::vector<Lit>& acts, int t) {
    for (std::size_t f = 0; f < task.facts.size(); ++f) {
      const std::vector<int>& w = writers[f];
      if (w.empty() || (w.size() == 1 && readers[f].empty())) continue;
      std::vector<Lit> wl;
      for (int a : w) wl.push_back(acts[a]);
      atMostOneLadder(wl, t);
      if (readers[f].empty()) continue;
      const Lit written = s.newBool("written@" + std::to_string(t));
      for (const Lit& l : wl) s.addClause({~l, written});
      for (int a : readers[f]) s.addClause({~acts[a], ~written});
    }
  }

  void atMostOneLadder(const std::vector<Lit>& x, int t) {
    if (x.size() <= 1) return;
    Lit prev = x[0];
    for (std::size_t i = 1; i < x.size(); ++i) {
      s.addClause({~prev, ~x[i]});
      if (i + 1 == x.size()) break;
      const Lit y = s.newBool("amo@" + std::to_string(t));
      s.addClause({~prev, y});
      s.addClause({~x[i], y});
      prev = y;
    }
  }

  // Exactly one as clauses: the at-least-one clause and a ladder (sequential counter) for at
  // most one, with y_i = "one of x_0..x_i is true". Plain CNF keeps the SMT-LIB2 dump in QF_UF.
  void exactlyOneLadder(const std::vector<Lit>& x, int t) {
    s.addClause(x);
    atMostOneLadder(x, t);
  }

  Lit goalLit(int k) {
    while (static_cast<int>(fact.size()) <= k) encodeStep();
    if (static_cast<int>(goal.size()) <= k) goal.resize(static_cast<std::size_t>(k) + 1);
    if (!goal[k]) {
      goal[k] = s.newBool("goal@" + std::to_string(k));
      assertImplies(*goal[k], task.goal, k);
    }
    return *goal[k];
  }
};

PddlEncoding::PddlEncoding(const GroundTask& task, SmtBackend& backend, StepSemantics semantics, bool cnf_exactly_one)
    : impl_(std::make_unique<Impl>(task, backend, semantics, cnf_exactly_one)) {}
PddlEncoding::~PddlEncoding() = default;

SmtResult PddlEncoding::solve(int horizon, Clock::time_point deadline) {
  const Lit g = impl_->goalLit(horizon);
  return impl_->s.solve({g}, deadline);
}

std::vector<std::vector<int>> PddlEncoding::steps(int horizon) const {
  std::vector<std::vector<int>> out;
  for (int t = 1; t <= horizon; ++t) {
    out.emplace_back();
    for (std::size_t a = 0; a < impl_->act[t].size(); ++a)
      if (impl_->s.value(impl_->act[t][a])) out.back().push_back(static_cast<int>(a));
  }
  return out;
}

std::vector<int> PddlEncoding::plan(int horizon) const {
  std::vector<int> out;
  for (const std::vector<int>& step : steps(horizon)) out.insert(out.end(), step.begin(), step.end());
  return out;
}

std::string PddlEncoding::toSmtLib2(int horizon) {
  const Lit g = impl_->goalLit(horizon);
  return impl_->s.toSmtLib2({g});
}

int PddlEncoding::encodedSteps() const { return static_cast<int>(impl_->fact.size()) - 1; }

namespace {

// Applies a ground action (conditions read before any change; deletes, then adds). False if
// its precondition does not hold.
bool applyGround(const GroundAction& a, std::vector<bool>& state) {
  if (!evaluate(a.precondition, state)) return false;
  std::vector<int> adds, dels;
  for (const GroundEffect& e : a.effects)
    if (evaluate(e.condition, state)) {
      adds.insert(adds.end(), e.adds.begin(), e.adds.end());
      dels.insert(dels.end(), e.dels.begin(), e.dels.end());
    }
  for (int f : dels) state[f] = false;
  for (int f : adds) state[f] = true;
  return true;
}

bool validGround(const GroundTask& task, const std::vector<std::vector<int>>& steps) {
  std::vector<bool> state = task.init;
  for (const std::vector<int>& step : steps)
    for (int a : step)
      if (!applyGround(task.actions[a], state)) return false;
  return evaluate(task.goal, state);
}

// A forall-step plan may carry actions that nothing needs (the solver is free to add any
// non-interfering action): drop each one whose removal keeps the plan valid. A subset of a
// non-interfering step is non-interfering, so the steps keep their semantics.
// Repeated until nothing changes: dropping a later action can free an earlier one (a truck that
// drives there and back).
void eliminateActions(const GroundTask& task, std::vector<std::vector<int>>& steps) {
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t t = 0; t < steps.size(); ++t)
      for (std::size_t i = 0; i < steps[t].size();) {
        const int a = steps[t][i];
        steps[t].erase(steps[t].begin() + static_cast<long>(i));
        if (validGround(task, steps)) {
          changed = true;
          continue;
        }
        steps[t].insert(steps[t].begin() + static_cast<long>(i), a);
        ++i;
      }
  }
  steps.erase(std::remove_if(steps.begin(), steps.end(), [](const std::vector<int>& s) { return s.empty(); }),
              steps.end());
}

}  // namespace

PddlResult planPddl(const Domain& domain, const Problem& problem, const PddlPlannerOptions& options) {
  const auto start = Clock::now();
  PddlResult r;
  auto log = [&](const std::string& line) {
    if (options.log) options.log(line);
  };
  auto finish = [&](PddlStatus status, std::string reason) {
    r.status = status;
    r.reason = std::move(reason);
    r.total_time_s = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
  };
  const GroundTask task = ground(domain, problem, options.deadline);
  r.grounding = task.stats;
  r.unit_cost = task.unit_cost;
  {
    std::ostringstream m;
    m << "grounded: " << task.stats.fluent_facts << " fluent facts, " << task.stats.static_facts
      << " static facts, " << task.stats.actions << " actions (" << task.stats.relaxed_iterations
      << " relaxed layers, " << task.stats.time_s << " s)";
    log(m.str());
  }
  if (task.timed_out) return finish(PddlStatus::TimeLimit, "time limit reached while grounding");
  std::unique_ptr<SmtBackend> backend = makeZ3Backend();
  PddlEncoding enc(task, *backend, options.semantics, options.cnf_exactly_one);
  if (task.goal_unreachable) {
    if (options.keep_smt2) r.smt2 = enc.toSmtLib2(0);
    r.horizon = 0;
    r.variables = backend->numVars();
    return finish(PddlStatus::Infeasible, task.unreachable_reason);
  }
  for (int k = 0; k <= options.max_horizon; ++k) {
    if (Clock::now() >= options.deadline) {
      if (options.keep_smt2) r.smt2 = enc.toSmtLib2(std::max(k - 1, 0));
      return finish(PddlStatus::TimeLimit,
                    k == 0 ? "time limit reached before the first horizon"
                           : "time limit reached after proving no plan of at most " + std::to_string(k - 1) + " steps");
    }
    const auto t0 = Clock::now();
    const SmtResult res = enc.solve(k, options.deadline);
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    ++r.solver_calls;
    r.solve_time_s += dt;
    r.horizon = k;
    r.variables = backend->numVars();
    log("horizon " + std::to_string(k) + ": " +
        (res == SmtResult::Sat ? "sat" : res == SmtResult::Unsat ? "unsat" : "unknown") + " (" +
        std::to_string(dt) + " s, " + std::to_string(r.variables) + " variables)");
    if (res == SmtResult::Unknown) {
      if (options.keep_smt2) r.smt2 = enc.toSmtLib2(k);
      return finish(PddlStatus::TimeLimit, "time limit reached at horizon " + std::to_string(k));
    }
    if (res == SmtResult::Sat) {
      std::vector<std::vector<int>> steps = enc.steps(k);
      if (options.semantics == StepSemantics::ForallStep) eliminateActions(task, steps);
      for (const std::vector<int>& step : steps) {
        r.step_sizes.push_back(static_cast<int>(step.size()));
        for (int a : step) {
          r.steps.push_back(task.step(task.actions[a]));
          r.cost += task.actions[a].cost;
        }
      }
      if (options.keep_smt2) r.smt2 = enc.toSmtLib2(k);
      return finish(PddlStatus::PlanFound, "");
    }
  }
  if (options.keep_smt2) r.smt2 = enc.toSmtLib2(std::max(r.horizon, 0));
  return finish(PddlStatus::NoPlanInHorizon, "no plan of at most " + std::to_string(options.max_horizon) +
                                                 " steps (the encoding is unsat at every horizon 0.." +
                                                 std::to_string(options.max_horizon) + ")");
}

}  // namespace weave::encoder::pddl
