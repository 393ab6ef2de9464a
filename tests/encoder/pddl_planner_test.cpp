// Grounding, the sequential SMT encoding and the plan validator on the PDDL test problems.
// Every plan is checked by the lifted validator; optimal lengths (and which horizons have a
// plan of exactly that many steps) by breadth-first search over the lifted simulator's states,
// which shares nothing with the grounder or the encoding.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <queue>
#include <set>
#include <string>
#include <vector>

#include "weave/encoder/pddl.h"
#include "weave/encoder/pddl_ground.h"
#include "weave/encoder/pddl_planner.h"
#include "weave/encoder/pddl_validate.h"

namespace weave::encoder::pddl {
namespace {

using Clock = std::chrono::steady_clock;

const std::string kData = std::string(WEAVE_SOURCE_DIR) + "/tests/data/pddl/";
const std::string kExamples = std::string(WEAVE_SOURCE_DIR) + "/examples/pddl/";

Clock::time_point later() { return Clock::now() + std::chrono::seconds(60); }

struct Loaded {
  Domain domain;
  Problem problem;
};

Loaded load(const std::string& domain, const std::string& problem, const std::string& dir = kData) {
  Loaded l;
  l.domain = parseDomainFile(dir + domain);
  l.problem = parseProblemFile(dir + problem, l.domain);
  return l;
}

// Every (action, arguments) of the right types, lifted.
std::vector<std::pair<int, std::vector<int>>> allActions(const Domain& d, const Simulator& sim) {
  std::vector<std::pair<int, std::vector<int>>> out;
  for (std::size_t a = 0; a < d.actions.size(); ++a) {
    std::vector<int> args(d.actions[a].params.size());
    std::function<void(std::size_t)> rec = [&](std::size_t i) {
      if (i == args.size()) {
        out.push_back({static_cast<int>(a), args});
        return;
      }
      for (int o : sim.objectsOf(d.actions[a].params[i].type)) {
        args[i] = o;
        rec(i + 1);
      }
    };
    rec(0);
  }
  return out;
}

// has_plan[k]: some plan of exactly k steps reaches the goal (k = 0..max_k); and the fewest steps
// of any plan (-1 if none within max_k).
struct Layers {
  std::vector<bool> has_plan;
  int shortest = -1;
  bool exhausted = false;  // every reachable state was seen: no plan at any length if shortest < 0
};

Layers layeredSearch(const Loaded& l, int max_k) {
  const Simulator sim(l.domain, l.problem);
  const auto acts = allActions(l.domain, sim);
  Layers out;
  std::set<State> layer{sim.initial()}, seen = layer;
  for (int k = 0; k <= max_k; ++k) {
    bool goal = false;
    for (const State& s : layer) goal = goal || sim.goal(s);
    out.has_plan.push_back(goal);
    if (goal && out.shortest < 0) out.shortest = k;
    std::set<State> next;
    bool new_state = false;
    for (const State& s : layer)
      for (const auto& [a, args] : acts)
        if (sim.whyNotApplicable(s, a, args).empty()) {
          State t = sim.apply(s, a, args);
          if (seen.insert(t).second) new_state = true;
          next.insert(std::move(t));
        }
    if (!new_state && out.shortest < 0) out.exhausted = true;
    layer = std::move(next);
  }
  return out;
}

// The cheapest plan's cost (uniform-cost search), -1 if none.
long long cheapest(const Loaded& l) {
  const Simulator sim(l.domain, l.problem);
  const auto acts = allActions(l.domain, sim);
  using Item = std::pair<long long, State>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  std::map<State, long long> best;
  open.push({0, sim.initial()});
  while (!open.empty()) {
    auto [c, s] = open.top();
    open.pop();
    if (sim.goal(s)) return c;
    if (best.count(s) && best[s] < c) continue;
    for (const auto& [a, args] : acts)
      if (sim.whyNotApplicable(s, a, args).empty()) {
        long long step = 0;
        State t = sim.apply(s, a, args, &step);
        if (!best.count(t) || best[t] > c + step) {
          best[t] = c + step;
          open.push({c + step, t});
        }
      }
  }
  return -1;
}

PddlResult plan(const Loaded& l, int max_horizon = 30) {
  PddlPlannerOptions o;
  o.max_horizon = max_horizon;
  o.deadline = later();
  return planPddl(l.domain, l.problem, o);
}

// Solves, validates with the lifted validator, and compares the length with breadth-first search.
void solvesOptimally(const std::string& domain, const std::string& problem, int expected_length,
                     const std::string& dir = kData) {
  SCOPED_TRACE(problem);
  const Loaded l = load(domain, problem, dir);
  const PddlResult r = plan(l);
  ASSERT_EQ(r.status, PddlStatus::PlanFound) << r.reason;
  const PlanCheck c = validatePlan(l.domain, l.problem, r.steps);
  EXPECT_TRUE(c.ok) << c.message << "\n" << planToIpc(r.steps, r.cost, r.unit_cost);
  EXPECT_EQ(c.cost, r.cost);
  EXPECT_EQ(static_cast<int>(r.steps.size()), r.horizon);
  const Layers bfs = layeredSearch(l, expected_length);
  EXPECT_EQ(bfs.shortest, expected_length) << "breadth-first search";
  EXPECT_EQ(static_cast<int>(r.steps.size()), expected_length);
}

TEST(PddlPlanner, SussmanAnomalyTakesSixSteps) {
  solvesOptimally("blocksworld/domain.pddl", "blocksworld/sussman.pddl", 6);
  solvesOptimally("blocksworld-typed/domain.pddl", "blocksworld-typed/sussman.pddl", 6);
}

TEST(PddlPlanner, Blocksworld) {
  solvesOptimally("blocksworld/domain.pddl", "blocksworld/reverse4.pddl", 8);
  solvesOptimally("blocksworld-typed/domain.pddl", "blocksworld-typed/five.pddl", 12);
}

TEST(PddlPlanner, Gripper) {
  solvesOptimally("gripper/domain.pddl", "gripper/three-balls.pddl", 9);
  solvesOptimally("gripper/domain.pddl", "gripper/four-balls.pddl", 11);
}

TEST(PddlPlanner, Logistics) { solvesOptimally("logistics/domain.pddl", "logistics/two-cities.pddl", 15); }

TEST(PddlPlanner, ConditionalEffects) {
  solvesOptimally("briefcase/domain.pddl", "briefcase/office.pddl", 4);
  solvesOptimally("briefcase/domain.pddl", "briefcase/three-places.pddl", 5);
}

TEST(PddlPlanner, QuantifiersDisjunctionImplicationEquality) {
  solvesOptimally("adl/domain.pddl", "adl/tour.pddl", 8);
}

// Sat at horizon k exactly when a plan of exactly k steps exists (one action per step).
TEST(PddlPlanner, EveryHorizonAgreesWithBreadthFirstSearch) {
  const std::vector<std::pair<std::string, std::string>> problems = {
      {"blocksworld/domain.pddl", "blocksworld/sussman.pddl"},
      {"briefcase/domain.pddl", "briefcase/office.pddl"},
      {"adl/domain.pddl", "adl/tour.pddl"},
      {"costs/domain.pddl", "costs/detour.pddl"},
      {"mutex/domain.pddl", "mutex/both.pddl"},
      {"gripper/domain.pddl", "gripper/three-balls.pddl"},
  };
  int sat = 0, unsat = 0;
  for (const auto& [dom, prob] : problems) {
    for (const bool cnf : {true, false}) {
      SCOPED_TRACE(prob + (cnf ? " (ladder)" : " (cardinality)"));
      const Loaded l = load(dom, prob);
      const int max_k = 9;
      const Layers bfs = layeredSearch(l, max_k);
      const GroundTask task = ground(l.domain, l.problem, later());
      auto backend = makeZ3Backend();
      PddlEncoding enc(task, *backend, StepSemantics::Sequential, cnf);
      // Out of order on purpose: the goal assumption of one horizon must not leak into another.
      std::vector<int> order;
      for (int k = max_k; k >= 0; k -= 2) order.push_back(k);
      for (int k = max_k - 1; k >= 0; k -= 2) order.push_back(k);
      for (int k : order) {
        const SmtResult res = enc.solve(k, later());
        ASSERT_NE(res, SmtResult::Unknown);
        EXPECT_EQ(res == SmtResult::Sat, static_cast<bool>(bfs.has_plan[k])) << "horizon " << k;
        (res == SmtResult::Sat ? sat : unsat)++;
        if (res == SmtResult::Sat) {
          std::vector<PlanStep> steps;
          for (int a : enc.plan(k)) steps.push_back(task.step(task.actions[a]));
          EXPECT_EQ(static_cast<int>(steps.size()), k);
          const PlanCheck c = validatePlan(l.domain, l.problem, steps);
          EXPECT_TRUE(c.ok) << c.message;
        }
      }
    }
  }
  EXPECT_GT(sat, 0);
  EXPECT_GT(unsat, 0);
}

TEST(PddlPlanner, StepOptimalIsNotCostOptimal) {
  const Loaded l = load("costs/domain.pddl", "costs/detour.pddl");
  const PddlResult r = plan(l);
  ASSERT_EQ(r.status, PddlStatus::PlanFound);
  EXPECT_FALSE(r.unit_cost);
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_EQ(r.steps[0].action, "drive");
  EXPECT_EQ(r.steps[0].args, (std::vector<std::string>{"a", "d"}));
  EXPECT_EQ(r.cost, 10);
  const PlanCheck c = validatePlan(l.domain, l.problem, r.steps);
  EXPECT_TRUE(c.ok) << c.message;
  EXPECT_EQ(c.cost, 10);
  EXPECT_EQ(cheapest(l), 3);  // the three-step detour
  const PlanCheck detour = validatePlan(l.domain, l.problem, parsePlan("(drive a b)\n(drive b c)\n(drive c d)\n", "d"));
  EXPECT_TRUE(detour.ok) << detour.message;
  EXPECT_EQ(detour.cost, 3);
}

TEST(PddlPlanner, UnreachableGoalIsProvenInfeasibleWithoutSmt) {
  const Loaded l = load("unreachable/domain.pddl", "unreachable/island.pddl");
  const PddlResult r = plan(l);
  EXPECT_EQ(r.status, PddlStatus::Infeasible);
  EXPECT_EQ(r.solver_calls, 0);
  EXPECT_NE(r.reason.find("(at island)"), std::string::npos) << r.reason;
  const Layers bfs = layeredSearch(l, 6);
  EXPECT_TRUE(bfs.exhausted);
  EXPECT_EQ(bfs.shortest, -1);
}

TEST(PddlPlanner, ReachableFactsButNoPlanIsUnsatAtEveryHorizon) {
  const Loaded l = load("mutex/domain.pddl", "mutex/both.pddl");
  const GroundTask task = ground(l.domain, l.problem, later());
  EXPECT_FALSE(task.goal_unreachable);
  const PddlResult r = plan(l, 6);
  EXPECT_EQ(r.status, PddlStatus::NoPlanInHorizon);
  EXPECT_EQ(r.solver_calls, 7);  // horizons 0..6
  EXPECT_NE(r.reason.find("at most 6 steps"), std::string::npos) << r.reason;
  const Layers bfs = layeredSearch(l, 6);
  EXPECT_TRUE(bfs.exhausted);
  EXPECT_EQ(bfs.shortest, -1);
}

TEST(PddlGrounding, StaticFactsAreFoldedAndUnreachableActionsDropped) {
  const Loaded l = load("logistics/domain.pddl", "logistics/two-cities.pddl");
  const GroundTask t = ground(l.domain, l.problem, later());
  const int in_city = l.domain.findPredicate("in-city");
  for (const GroundAtom& f : t.facts) EXPECT_NE(f.predicate, in_city) << "static facts are not variables";
  EXPECT_EQ(t.stats.static_facts, 4);
  // Trucks drive only inside their city: truck1 never reaches apt2 or pos2.
  for (const GroundAction& a : t.actions) {
    const std::string n = t.actionName(a);
    EXPECT_EQ(n.find("(drive-truck truck1 pos2"), std::string::npos) << n;
    EXPECT_EQ(n.find("(drive-truck truck1 apt1 apt2"), std::string::npos) << n;
  }
  const int at = l.domain.findPredicate("at");
  const GroundAtom truck1_at_pos2{at, {l.problem.findObject("truck1"), l.problem.findObject("pos2")}};
  EXPECT_EQ(std::count(t.facts.begin(), t.facts.end(), truck1_at_pos2), 0);
  // drive-truck ?t ?from ?to ?city with types alone would be 2*4*4*2 = 64 actions per... far fewer.
  int drives = 0;
  for (const GroundAction& a : t.actions) drives += l.domain.actions[a.schema].name == "drive-truck";
  EXPECT_EQ(drives, 8);  // each truck: 2 places x 2 places in its city
}

TEST(PddlGrounding, ConditionalEffectsStayConditional) {
  const Loaded l = load("briefcase/domain.pddl", "briefcase/office.pddl");
  const GroundTask t = ground(l.domain, l.problem, later());
  int conditional = 0;
  for (const GroundAction& a : t.actions)
    for (const GroundEffect& e : a.effects) conditional += e.condition.kind != GroundFormula::Kind::True;
  // move home office and move office home, each with one effect per portable object; move home
  // home needs (at-b home) and (not (at-b home)), a contradiction the grounder drops.
  EXPECT_EQ(conditional, 4);
  EXPECT_EQ(t.actions.size(), 2u + 4u + 2u);  // 2 moves, put-in of 2 objects at 2 places, 2 take-outs
}

TEST(PddlPlanner, DeadlineInThePastIsATimeLimit) {
  const Loaded l = load("gripper/domain.pddl", "gripper/four-balls.pddl");
  PddlPlannerOptions o;
  o.deadline = Clock::now() - std::chrono::seconds(1);
  const PddlResult r = planPddl(l.domain, l.problem, o);
  EXPECT_EQ(r.status, PddlStatus::TimeLimit);
}

TEST(PddlValidator, RejectsWhatIsWrong) {
  const Loaded l = load("blocksworld/domain.pddl", "blocksworld/sussman.pddl");
  const std::string good =
      "(unstack c a)\n(put-down c)\n(pick-up b)\n(stack b c)\n(pick-up a)\n(stack a b)\n";
  const PlanCheck ok = validatePlan(l.domain, l.problem, parsePlan(good, "p"));
  EXPECT_TRUE(ok.ok) << ok.message;
  EXPECT_EQ(ok.cost, 6);
  auto check = [&](const std::string& text) { return validatePlan(l.domain, l.problem, parsePlan(text, "p")); };
  PlanCheck c = check("(unstack c a)\n(pick-up b)\n");
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.message, "step 2 (pick-up): the precondition of 'pick-up' does not hold");
  c = check("(unstack c a)\n(put-down c)\n");
  EXPECT_FALSE(c.ok);
  EXPECT_EQ(c.message, "the goal does not hold after the 2 steps of the plan");
  c = check("(fly c a)\n");
  EXPECT_EQ(c.message, "step 1 (fly): unknown action 'fly'");
  c = check("(unstack c)\n");
  EXPECT_EQ(c.message, "step 1 (unstack): 'unstack' takes 2 arguments, got 1");
  c = check("(unstack c q)\n");
  EXPECT_EQ(c.message, "step 1 (unstack): unknown object 'q'");
  const Loaded g = load("gripper/domain.pddl", "gripper/three-balls.pddl");
  c = validatePlan(g.domain, g.problem, parsePlan("(move ball1 roomb)\n", "p"));
  EXPECT_EQ(c.message, "step 1 (move): 'ball1' is not of type 'room' (?from)");
}

TEST(PddlValidator, ConditionalEffectsMoveTheContents) {
  const Loaded l = load("briefcase/domain.pddl", "briefcase/office.pddl");
  // Without take-out the dictionary comes back home with the briefcase.
  PlanCheck c = validatePlan(l.domain, l.problem,
                             parsePlan("(put-in dictionary home)\n(move home office)\n(move office home)\n", "p"));
  EXPECT_FALSE(c.ok);
  c = validatePlan(l.domain, l.problem,
                   parsePlan("(put-in dictionary home)\n(move home office)\n(take-out dictionary)\n(move office home)\n", "p"));
  EXPECT_TRUE(c.ok) << c.message;
}

bool commandExists(const std::string& cmd) {
  return std::system(("command -v " + cmd + " >/dev/null 2>&1").c_str()) == 0;
}

std::string runOn(const std::string& cmd, const std::string& text, const std::string& tag) {
  const std::string path = testing::TempDir() + "weave_pddl_" + tag + ".smt2";
  {
    std::ofstream f(path);
    f << text;
  }
  FILE* p = popen((cmd + " " + path + " 2>&1").c_str(), "r");
  if (!p) return "popen failed";
  std::string out;
  char buf[256];
  while (fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  const std::size_t nl = out.find('\n');
  return nl == std::string::npos ? out : out.substr(0, nl);
}

TEST(PddlPlanner, SmtLib2DumpAgreesWithZ3AndCvc5) {
  if (!commandExists("z3")) GTEST_SKIP() << "no z3 binary on PATH";
  const bool cvc5 = commandExists("cvc5");
  struct Case {
    std::string domain, problem;
    int horizon;
    const char* want;
  };
  const std::vector<Case> cases = {
      {"blocksworld/domain.pddl", "blocksworld/sussman.pddl", 6, "sat"},
      {"blocksworld/domain.pddl", "blocksworld/sussman.pddl", 5, "unsat"},
      {"briefcase/domain.pddl", "briefcase/office.pddl", 4, "sat"},
      {"briefcase/domain.pddl", "briefcase/office.pddl", 3, "unsat"},
      {"adl/domain.pddl", "adl/tour.pddl", 8, "sat"},
      {"mutex/domain.pddl", "mutex/both.pddl", 4, "unsat"},
  };
  int i = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.problem + " at " + std::to_string(c.horizon));
    const Loaded l = load(c.domain, c.problem);
    const GroundTask task = ground(l.domain, l.problem, later());
    auto backend = makeZ3Backend();
    PddlEncoding enc(task, *backend);
    const SmtResult api = enc.solve(c.horizon, later());
    EXPECT_EQ(api == SmtResult::Sat ? "sat" : "unsat", std::string(c.want));
    const std::string text = enc.toSmtLib2(c.horizon);
    EXPECT_EQ(runOn("z3", text, "z3_" + std::to_string(i)), c.want);
    if (cvc5) {
      EXPECT_EQ(runOn("cvc5 --incremental", text, "cvc5_" + std::to_string(i)), c.want);
    }
    ++i;
  }
  // The planner's own dump is the formula of its last horizon: sat when it found a plan.
  const Loaded l = load("gripper/domain.pddl", "gripper/three-balls.pddl");
  PddlPlannerOptions o;
  o.deadline = later();
  o.keep_smt2 = true;
  const PddlResult r = planPddl(l.domain, l.problem, o);
  ASSERT_EQ(r.status, PddlStatus::PlanFound);
  EXPECT_EQ(runOn("z3", r.smt2, "z3_planner"), "sat");
  if (!cvc5) GTEST_SKIP() << "z3 checked; cvc5 is not installed, so the cvc5 half was skipped";
  EXPECT_EQ(runOn("cvc5 --incremental", r.smt2, "cvc5_planner"), "sat");
}

PddlResult planParallel(const Loaded& l) {
  PddlPlannerOptions o;
  o.max_horizon = 30;
  o.deadline = later();
  o.semantics = StepSemantics::ForallStep;
  return planPddl(l.domain, l.problem, o);
}

// A forall-step plan is valid with the actions of each step in any order: checked in the order
// given and with every step reversed.
void validInEveryOrder(const Loaded& l, const PddlResult& r) {
  std::vector<PlanStep> reversed;
  std::size_t at = 0;
  for (int n : r.step_sizes) {
    for (int i = n - 1; i >= 0; --i) reversed.push_back(r.steps[at + static_cast<std::size_t>(i)]);
    at += static_cast<std::size_t>(n);
  }
  ASSERT_EQ(at, r.steps.size());
  const PlanCheck forward = validatePlan(l.domain, l.problem, r.steps);
  EXPECT_TRUE(forward.ok) << forward.message;
  const PlanCheck backward = validatePlan(l.domain, l.problem, reversed);
  EXPECT_TRUE(backward.ok) << backward.message;
  EXPECT_EQ(forward.cost, r.cost);
}

TEST(PddlParallel, FewerStepsValidInEveryOrder) {
  struct Case {
    std::string domain, problem;
    int sequential, parallel;
  };
  // Sussman and briefcase have no parallelism (one arm; each step needs the last one). Gripper:
  // both grippers pick, the robot moves, both drop, back, pick, move, drop: 7 for 3 or 4 balls.
  const std::vector<Case> cases = {
      {"blocksworld/domain.pddl", "blocksworld/sussman.pddl", 6, 6},
      {"briefcase/domain.pddl", "briefcase/office.pddl", 4, 4},
      {"gripper/domain.pddl", "gripper/three-balls.pddl", 9, 7},
      {"gripper/domain.pddl", "gripper/four-balls.pddl", 11, 7},
      {"logistics/domain.pddl", "logistics/two-cities.pddl", 15, -1},
      {"adl/domain.pddl", "adl/tour.pddl", 8, -1},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.problem);
    const Loaded l = load(c.domain, c.problem);
    const PddlResult r = planParallel(l);
    ASSERT_EQ(r.status, PddlStatus::PlanFound) << r.reason;
    ASSERT_EQ(static_cast<int>(r.step_sizes.size()), r.horizon);
    validInEveryOrder(l, r);
    EXPECT_LE(r.horizon, c.sequential);
    EXPECT_GE(static_cast<int>(r.steps.size()), c.sequential);  // never fewer actions than the optimum
    if (c.parallel >= 0) {
      EXPECT_EQ(r.horizon, c.parallel);
    }
    // After action elimination no single action can be left out.
    for (std::size_t i = 0; i < r.steps.size(); ++i) {
      std::vector<PlanStep> without = r.steps;
      without.erase(without.begin() + static_cast<long>(i));
      EXPECT_FALSE(validatePlan(l.domain, l.problem, without).ok) << "step " << i + 1 << " is not needed";
    }
  }
}

// An empty step is allowed, so once a horizon has a plan every later one has; below the first,
// none (the planner's first Sat horizon is the fewest parallel steps).
TEST(PddlParallel, HorizonsAreMonotone) {
  const Loaded l = load("logistics/domain.pddl", "logistics/two-cities.pddl");
  const GroundTask task = ground(l.domain, l.problem, later());
  auto backend = makeZ3Backend();
  PddlEncoding enc(task, *backend, StepSemantics::ForallStep);
  const PddlResult r = planParallel(l);
  ASSERT_EQ(r.status, PddlStatus::PlanFound);
  for (int k = r.horizon + 3; k >= 0; --k) {
    const SmtResult res = enc.solve(k, later());
    EXPECT_EQ(res == SmtResult::Sat, k >= r.horizon) << "horizon " << k;
    if (res == SmtResult::Sat) {
      std::vector<PlanStep> steps;
      for (int a : enc.plan(k)) steps.push_back(task.step(task.actions[a]));
      const PlanCheck c = validatePlan(l.domain, l.problem, steps);
      EXPECT_TRUE(c.ok) << c.message;
    }
  }
}

TEST(PddlParallel, NoPlanCasesStayNoPlan) {
  const Loaded m = load("mutex/domain.pddl", "mutex/both.pddl");
  PddlPlannerOptions o;
  o.max_horizon = 5;
  o.deadline = later();
  o.semantics = StepSemantics::ForallStep;
  // Both switches at once would read each other's fact: they interfere, so no step holds both.
  EXPECT_EQ(planPddl(m.domain, m.problem, o).status, PddlStatus::NoPlanInHorizon);
  const Loaded u = load("unreachable/domain.pddl", "unreachable/island.pddl");
  EXPECT_EQ(planPddl(u.domain, u.problem, o).status, PddlStatus::Infeasible);
}

TEST(PddlExamples, EachIsSolvedAndValidated) {
  const std::vector<std::pair<std::string, std::string>> examples = {
      {"blocksworld/domain.pddl", "blocksworld/problem.pddl"},
      {"gripper/domain.pddl", "gripper/problem.pddl"},
      {"logistics/domain.pddl", "logistics/problem.pddl"},
  };
  for (const auto& [d, p] : examples) {
    SCOPED_TRACE(p);
    const Loaded l = load(d, p, kExamples);
    const PddlResult r = plan(l);
    ASSERT_EQ(r.status, PddlStatus::PlanFound) << r.reason;
    const PlanCheck c = validatePlan(l.domain, l.problem, r.steps);
    EXPECT_TRUE(c.ok) << c.message;
    EXPECT_EQ(c.cost, r.cost);
  }
}

}  // namespace
}  // namespace weave::encoder::pddl
