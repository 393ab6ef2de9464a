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
