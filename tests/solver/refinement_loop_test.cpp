// The refinement loop with scripted motion oracles: no geometry, no robot.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <set>
#include <tuple>

#include "weave/solver/refinement_loop.h"

namespace weave {
namespace {

using encoder::Access;
using encoder::DiscreteTask;
using encoder::Placed;

// Two objects on a line of places. Object "box" (index 0) goes from p0 to p1; object "blocker"
// (index 1) sits at p0 and may move to p1. Config 0 is the start; config 1 picks the box at p0,
// config 2 places it at p1; config 3 picks the blocker at p0, config 4 places it at p1.
DiscreteTask twoObjects() {
  DiscreteTask t;
  t.num_configs = 5;
  t.start_config = 0;
  t.objects.push_back({"box", 2, 0, {1}, 1, false});
  t.objects.push_back({"blocker", 2, 0, {}, 1, false});
  t.accesses = {Access{0, 0, 0, 1, 1.0}, Access{0, 1, 0, 2, 1.0}, Access{1, 0, 0, 3, 1.0}, Access{1, 1, 0, 4, 1.0}};
  return t;
}

struct Scripted : MotionOracle {
  std::function<MotionAnswer(const MotionQuery&)> script;
  std::vector<MotionQuery> asked;
  MotionAnswer motion(const MotionQuery& q, Clock::time_point) override {
    asked.push_back(q);
    return script(q);
  }
};

bool has(const std::vector<Placed>& v, Placed p) { return std::find(v.begin(), v.end(), p) != v.end(); }

TEST(RefinementLoop, EveryMotionFreeGivesTheFirstCandidate) {
  const DiscreteTask task = twoObjects();
  Scripted oracle;
  oracle.script = [](const MotionQuery&) { return MotionAnswer::found(); };
  PlanStatistics stats;
  const LoopResult r = runRefinementLoop(task, oracle, LoopOptions{}, stats);
  ASSERT_EQ(r.status, LoopStatus::Found);
  ASSERT_EQ(r.plan.steps.size(), 1u);
  EXPECT_EQ(stats.candidates, 1);
  EXPECT_EQ(stats.learned_constraints, 0);
  // One transit and one transfer, each asked once.
  ASSERT_EQ(oracle.asked.size(), 2u);
  EXPECT_EQ(oracle.asked[1].carried_object, 0);
  EXPECT_EQ(r.paths.size(), 2u);
}

TEST(RefinementLoop, LearnedBlockerForcesTheBlockerToMoveFirst) {
  // Carrying the box from config 1 to config 2 is blocked while the blocker is at p0.
  const DiscreteTask task = twoObjects();
  Scripted oracle;
  oracle.script = [](const MotionQuery& q) {
    if (q.carried_object == 0 && has(q.present, {1, 0})) return MotionAnswer::blocked({{1, 0}});
    return MotionAnswer::found();
  };
  PlanStatistics stats;
  const LoopResult r = runRefinementLoop(task, oracle, LoopOptions{}, stats);
  ASSERT_EQ(r.status, LoopStatus::Found);
  ASSERT_EQ(r.plan.steps.size(), 2u);
  EXPECT_EQ(task.accesses[r.plan.steps[0].pick_access].object, 1);  // the blocker first
  EXPECT_EQ(task.accesses[r.plan.steps[1].pick_access].object, 0);
  // The first candidate failed, taught one constraint, and the last candidate taught none.
  ASSERT_GE(stats.candidates, 2);
  EXPECT_GE(stats.learned_per_candidate.front(), 1);
  EXPECT_EQ(stats.learned_per_candidate.back(), 0);
  EXPECT_GT(stats.horizon, 1);
}

TEST(RefinementLoop, MotionImpossibleOutrightEndsAtTheMaximumHorizon) {
  const DiscreteTask task = twoObjects();
  Scripted oracle;
  oracle.script = [](const MotionQuery& q) {
    if (q.carried_object == 0) return MotionAnswer::blocked({});
    return MotionAnswer::found();
  };
  PlanStatistics stats;
  LoopOptions options;
  options.max_horizon = 4;
  const LoopResult r = runRefinementLoop(task, oracle, options, stats);
  EXPECT_EQ(r.status, LoopStatus::NoPlanInHorizon);
  EXPECT_NE(r.reason.find("4 steps"), std::string::npos);
  EXPECT_EQ(stats.horizon, 4);
}

TEST(RefinementLoop, RepeatedQueriesAreAnsweredFromTheCache) {
  // Every candidate starts with the same transit (start -> pick the box, blocker at p0), which
  // is free; the transfer is blocked, so later candidates repeat the transit: from the cache.
  const DiscreteTask task = twoObjects();
  Scripted oracle;
  oracle.script = [](const MotionQuery& q) {
    if (q.carried_object == 0 && has(q.present, {1, 0})) return MotionAnswer::blocked({{1, 0}});
    return MotionAnswer::found();
  };
  PlanStatistics stats;
  ASSERT_EQ(runRefinementLoop(task, oracle, LoopOptions{}, stats).status, LoopStatus::Found);
  std::set<std::tuple<int, int, int, std::vector<Placed>>> distinct;
  for (const MotionQuery& q : oracle.asked) distinct.insert({q.from, q.to, q.carried_object, q.present});
  EXPECT_EQ(distinct.size(), oracle.asked.size());  // nothing asked twice
  EXPECT_EQ(stats.motion_calls, static_cast<int>(oracle.asked.size()));
}

TEST(RefinementLoop, ConfigurationCollisionIsLearnedAsAConflict) {
  // Standing at config 1 (to pick the box) collides with the blocker at p0.
  const DiscreteTask task = twoObjects();
  Scripted oracle;
  oracle.script = [](const MotionQuery& q) {
    if (q.to == 1 && has(q.present, {1, 0})) {
      MotionAnswer a;
      a.status = MotionAnswer::Status::ConfigCollides;
      a.config = 1;
      a.blockers = {{1, 0}};
      return a;
    }
    return MotionAnswer::found();
  };
  PlanStatistics stats;
  const LoopResult r = runRefinementLoop(task, oracle, LoopOptions{}, stats);
  ASSERT_EQ(r.status, LoopStatus::Found);
  EXPECT_EQ(task.accesses[r.plan.steps[0].pick_access].object, 1);
  EXPECT_GE(stats.learned_constraints, 1);
}

TEST(RefinementLoop, SidesOfABlockExtendItToOtherMotions) {
  // Three pick configurations for the box, all on the far side of a blocked doorway: the first
  // block names the others as the same side, so one candidate teaches all three.
  DiscreteTask t;
  t.num_configs = 6;
  t.start_config = 0;
  t.objects.push_back({"box", 2, 0, {1}, 1, false});
  t.objects.push_back({"door", 2, 0, {}, 1, false});
  t.accesses = {Access{0, 0, 0, 1, 1.0}, Access{0, 0, 0, 2, 1.0}, Access{0, 0, 0, 3, 1.0},
                Access{0, 1, 0, 4, 1.0}, Access{1, 0, 0, 5, 1.0}, Access{1, 1, 0, 0, 1.0}};
  Scripted oracle;
  oracle.script = [](const MotionQuery& q) {
    const bool far = q.to >= 1 && q.to <= 3;
    if (q.carried_object < 0 && far && has(q.present, {1, 0})) {
      MotionAnswer a = MotionAnswer::blocked({{1, 0}});
      a.from_side = {0, 4, 5};  // everything on the near side
      a.to_side = {1, 2, 3};
      return a;
    }
    return MotionAnswer::found();
  };
  PlanStatistics stats;
  const LoopResult r = runRefinementLoop(t, oracle, LoopOptions{}, stats);
  ASSERT_EQ(r.status, LoopStatus::Found);
  EXPECT_EQ(t.accesses[r.plan.steps[0].pick_access].object, 1);  // the door first
  int blocked_queries = 0;
  for (const MotionQuery& q : oracle.asked) blocked_queries += (q.carried_object < 0 && q.to >= 1 && q.to <= 3 && has(q.present, {1, 0}));
  EXPECT_EQ(blocked_queries, 1);
}

// The box (p0) may end at p1, p2 or p3; placing at p1 is cheapest (0.5) but its transfer is
// impossible, p2 costs 3 and p3 costs 5; picking costs 1, and motions 0.25 each (config 0 is the
// start, 1 picks, 2..4 place at p1..p3).
DiscreteTask threeGoals() {
  DiscreteTask t;
  t.num_configs = 5;
  t.start_config = 0;
  t.objects.push_back({"box", 4, 0, {1, 2, 3}, 1, false});
  t.accesses = {Access{0, 0, 0, 1, 1.0}, Access{0, 1, 0, 2, 0.5}, Access{0, 2, 0, 3, 3.0}, Access{0, 3, 0, 4, 5.0}};
  t.motion_cost.assign(25, 0.25);
  for (int c = 0; c < 5; ++c) t.motion_cost[static_cast<std::size_t>(c * 5 + c)] = 0.0;
  return t;
}

MotionAnswer noTransferToP1(const MotionQuery& q) {
  if (q.carried_object == 0 && q.to == 2) return MotionAnswer::blocked({});
  return MotionAnswer::found();
}

TEST(RefinementLoop, CostImprovementEndsAtTheCheapestValidPlan) {
  const DiscreteTask task = threeGoals();
  // Without improvement: whatever valid plan comes first.
  Scripted plain;
  plain.script = noTransferToP1;
  PlanStatistics plain_stats;
  const LoopResult first = runRefinementLoop(task, plain, LoopOptions{}, plain_stats);
  ASSERT_EQ(first.status, LoopStatus::Found);
  EXPECT_FALSE(first.cost.attempted);
  ASSERT_EQ(first.plan.steps.size(), 1u);

  Scripted oracle;
  oracle.script = noTransferToP1;
  LoopOptions options;
  options.improve_cost = true;
  PlanStatistics stats;
  const LoopResult r = runRefinementLoop(task, oracle, options, stats);
  ASSERT_EQ(r.status, LoopStatus::Found);
  ASSERT_TRUE(r.cost.attempted);
  EXPECT_TRUE(r.cost.proven_optimal);
  EXPECT_EQ(r.cost.stopped, "optimal");
  // The same search, so the same first plan; then p2: 0.25 + 1 + 0.25 + 3.
  EXPECT_DOUBLE_EQ(r.cost.first_cost, first.plan.cost);
  ASSERT_EQ(r.plan.steps.size(), 1u);
  EXPECT_EQ(r.plan.steps[0].place_access, 2);
  EXPECT_DOUBLE_EQ(r.plan.cost, 4.5);
  EXPECT_DOUBLE_EQ(r.cost.final_cost, r.plan.cost);
  EXPECT_LE(r.cost.final_cost, r.cost.first_cost);
  EXPECT_EQ(r.cost.improvements, first.plan.cost > 4.5 ? 1 : 0);
  EXPECT_GE(r.cost.candidates, r.cost.improvements);
  EXPECT_EQ(r.paths.size(), 2u);  // the paths of the final plan
  EXPECT_EQ(stats.horizon, 1);
}

TEST(RefinementLoop, CheaperCandidateMustBeValidToCount) {
  // Every cheaper plan is invalid: the loop learns, finds none, and keeps the first plan.
  DiscreteTask task = threeGoals();
  task.accesses[1].cost = 5.0;  // p1 now costs as much as p3
  task.accesses[2].cost = 0.5;  // p2 is the cheapest, and invalid
  Scripted oracle;
  oracle.script = [](const MotionQuery& q) {
    if (q.carried_object == 0 && q.to == 3) return MotionAnswer::blocked({});
    if (q.carried_object == 0 && q.to == 2) return MotionAnswer::blocked({});
    return MotionAnswer::found();
  };
  LoopOptions options;
  options.improve_cost = true;
  PlanStatistics stats;
  const LoopResult r = runRefinementLoop(task, oracle, options, stats);
  ASSERT_EQ(r.status, LoopStatus::Found);
  EXPECT_EQ(r.plan.steps[0].place_access, 3);
  EXPECT_EQ(r.cost.improvements, 0);
  EXPECT_TRUE(r.cost.proven_optimal);
  EXPECT_DOUBLE_EQ(r.cost.final_cost, r.cost.first_cost);
}

TEST(RefinementLoop, ImprovementStopsAtItsBudgetOrATimeoutWithTheBestPlan) {
  const DiscreteTask task = threeGoals();
  {
    Scripted oracle;
    oracle.script = noTransferToP1;
    LoopOptions options;
    options.improve_cost = true;
    options.improve_budget_s = 0.0;
    PlanStatistics stats;
    const LoopResult r = runRefinementLoop(task, oracle, options, stats);
    ASSERT_EQ(r.status, LoopStatus::Found);
    EXPECT_EQ(r.cost.stopped, "improvement budget");
    EXPECT_FALSE(r.cost.proven_optimal);
    EXPECT_EQ(r.cost.candidates, 0);
    EXPECT_DOUBLE_EQ(r.plan.cost, r.cost.first_cost);
  }
  {
    // The oracle gives up (Timeout) on every motion asked after a valid transfer was found.
    Scripted oracle;
    bool valid_seen = false;
    oracle.script = [&](const MotionQuery& q) {
      if (valid_seen) {
        MotionAnswer a;
        a.status = MotionAnswer::Status::Timeout;
        return a;
      }
      MotionAnswer a = noTransferToP1(q);
      if (q.carried_object == 0 && a.status == MotionAnswer::Status::Found) valid_seen = true;
      return a;
    };
    LoopOptions options;
    options.improve_cost = true;
    PlanStatistics stats;
    const LoopResult r = runRefinementLoop(task, oracle, options, stats);
    // A timeout while improving is no time limit: the first valid plan stands.
    ASSERT_EQ(r.status, LoopStatus::Found);
    EXPECT_DOUBLE_EQ(r.plan.cost, r.cost.first_cost);
    EXPECT_EQ(r.cost.improvements, 0);
    EXPECT_EQ(r.paths.size(), 2u);
    // Unless the first valid plan was already the cheapest (p2, with p1 learned impossible),
    // a cheaper candidate was asked about and timed out.
    if (!r.cost.proven_optimal) {
      EXPECT_EQ(r.cost.candidates, 1);
      EXPECT_EQ(r.cost.stopped, "motion timeout");
    } else {
      EXPECT_DOUBLE_EQ(r.plan.cost, 4.5);
    }
  }
}

TEST(RefinementLoop, PastDeadlineIsATimeLimit) {
  const DiscreteTask task = twoObjects();
  Scripted oracle;
  oracle.script = [](const MotionQuery&) { return MotionAnswer::found(); };
  PlanStatistics stats;
  LoopOptions options;
  options.deadline = Clock::now() - std::chrono::seconds(1);
  EXPECT_EQ(runRefinementLoop(task, oracle, options, stats).status, LoopStatus::TimeLimit);
}

}  // namespace
}  // namespace weave
