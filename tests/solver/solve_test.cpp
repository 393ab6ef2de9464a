// End-to-end: solve every tidy-up example with a fixed seed and validate the plan.
#include <gtest/gtest.h>

#include "weave/solver/solver.h"

namespace weave {
namespace {

std::string example(const std::string& name) { return WEAVE_SOURCE_DIR "/examples/tidyup/" + name; }

SolveResult solveFile(const std::string& file, std::uint32_t seed = 1, double time_limit_s = 120) {
  const Problem p = loadProblem(file);
  SolverOptions o;
  o.seed = seed;
  o.time_limit_s = time_limit_s;
  o.max_horizon = 12;
  return solve(p, o);
}

void expectValidPlan(const std::string& file, const SolveResult& r) {
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << file << ": " << r.reason;
  const ValidationResult v = validatePlan(loadProblem(file), r.plan);
  EXPECT_TRUE(v.ok) << v.message;
}

class Scenario1 : public ::testing::TestWithParam<int> {};

TEST_P(Scenario1, SolvesAndValidates) {
  const int n = GetParam();
  const std::string file = example("scenario1_n" + std::to_string(n) + ".yaml");
  const SolveResult r = solveFile(file);
  expectValidPlan(file, r);
  // Every object needs one move; nothing forces a detour in scenario 1.
  EXPECT_EQ(r.plan.stats.horizon, n);
  EXPECT_EQ(static_cast<int>(r.plan.actions.size()), 4 * n);
}

INSTANTIATE_TEST_SUITE_P(Tidyup, Scenario1, ::testing::Range(1, 7));

// Bucket 5 stands where Cube 3 is picked up, and Cube 2 in front of the bucket container.
TEST(Scenario1Order, BlockersAreMovedFirst) {
  const SolveResult r = solveFile(example("scenario1_n6.yaml"));
  ASSERT_EQ(r.status, SolveStatus::PlanFound);
  auto pickIndex = [&](const std::string& object) {
    for (std::size_t i = 0; i < r.plan.actions.size(); ++i)
      if (r.plan.actions[i].type == ActionType::Pick && r.plan.actions[i].object == object) return static_cast<int>(i);
    return -1;
  };
  EXPECT_LT(pickIndex("bucket5"), pickIndex("cube3"));
  for (const char* bucket : {"bucket1", "bucket4", "bucket5"}) EXPECT_LT(pickIndex("cube2"), pickIndex(bucket));
}

TEST(Scenario2, ClutterIsPushedAside) {
  const std::string file = example("scenario2.yaml");
  const SolveResult r = solveFile(file);
  expectValidPlan(file, r);
  int pushes = 0;
  for (const PlanAction& a : r.plan.actions) pushes += a.type == ActionType::Push;
  EXPECT_EQ(pushes, 2);  // each ball alone already closes the doorway
  EXPECT_EQ(r.plan.stats.horizon, 3);
}

TEST(Scenario3, AnIntermediatePlacementIsNeeded) {
  const std::string file = example("scenario3.yaml");
  const SolveResult r = solveFile(file);
  expectValidPlan(file, r);
  EXPECT_EQ(r.plan.stats.horizon, 4);  // three cubes, one of them put down on the way
  int intermediate = 0;
  for (const PlanAction& a : r.plan.actions) intermediate += a.type == ActionType::Place && a.placement == "intermediate";
  EXPECT_EQ(intermediate, 1);
  // The first candidate was geometrically infeasible; what it taught made the last one right.
  const PlanStatistics& s = r.plan.stats;
  ASSERT_GE(s.candidates, 2);
  EXPECT_GE(s.learned_per_candidate.front(), 1);
  EXPECT_EQ(s.learned_per_candidate.back(), 0);
  EXPECT_GE(s.learned_constraints, 1);
}

// Every motion is smoothed (or says why not) and timed; with smoothing off the planner's paths
// stay, still timed. Both validate.
TEST(Smoothing, MotionsAreSmoothedAndTimed) {
  const std::string file = example("scenario1_n2.yaml");
  const Problem p = loadProblem(file);
  SolverOptions o;
  o.max_horizon = 12;
  const SolveResult on = solve(p, o);
  expectValidPlan(file, on);
  o.smooth = false;
  const SolveResult off = solve(p, o);
  expectValidPlan(file, off);
  const PlanStatistics &s = on.plan.stats, &t = off.plan.stats;
  ASSERT_EQ(s.motions.size(), t.motions.size());
  ASSERT_FALSE(s.motions.empty());
  int smoothed = 0;
  double before = 0, after = 0;
  for (std::size_t k = 0; k < s.motions.size(); ++k) {
    const MotionSmoothing& m = s.motions[k];
    const PlanAction& a = on.plan.actions[m.action];
    EXPECT_TRUE(a.type == ActionType::Transit || a.type == ActionType::Transfer);
    EXPECT_FALSE(a.trajectory.q.empty());
    EXPECT_GT(m.duration_s, 0.0);
    EXPECT_NEAR(a.trajectory.duration_s(), m.duration_s, 1e-12);
    smoothed += m.status == "smoothed";
    if (m.status == "smoothed" || m.status == "shortcut") {
      EXPECT_GE(m.min_clearance_m, o.smoothing.margin_m - 1e-6) << k;
      // The objective also weighs turning and acceleration: x, y length may grow a little.
      EXPECT_LE(m.length_after_m, 1.05 * m.length_before_m) << k;
    } else {
      EXPECT_FALSE(m.message.empty()) << k;
    }
    before += m.length_before_m;
    after += m.length_after_m;
    EXPECT_EQ(t.motions[k].status, "skipped");
    EXPECT_EQ(t.motions[k].length_after_m, t.motions[k].length_before_m);
    EXPECT_FALSE(off.plan.actions[t.motions[k].action].trajectory.q.empty());
  }
  EXPECT_GE(smoothed, 1);
  EXPECT_LT(after, before);
  EXPECT_NEAR(on.plan.cost, after, 1e-9);  // motions cost their smoothed length
  EXPECT_GT(s.ipopt_iterations, 0);
  EXPECT_GT(s.smoothing_time_s, 0.0);
  EXPECT_EQ(t.ipopt_iterations, 0);
}

TEST(NoPlan, ClosedRoomIsProvenInfeasibleQuickly) {
  const SolveResult r = solveFile(example("unreachable_container.yaml"));
  EXPECT_EQ(r.status, SolveStatus::Infeasible);
  EXPECT_NE(r.reason.find("cannot be placed at its goal"), std::string::npos) << r.reason;
  EXPECT_EQ(r.plan.stats.smt_calls, 0);
  EXPECT_TRUE(r.plan.actions.empty());
}

TEST(NoPlan, AContainerTooSmallForItsObjectsIsProvenInfeasible) {
  const SolveResult r = solveFile(example("full_container.yaml"));
  EXPECT_EQ(r.status, SolveStatus::Infeasible);
  EXPECT_NE(r.reason.find("cannot hold every object"), std::string::npos) << r.reason;
  EXPECT_EQ(r.plan.stats.smt_calls, 0);
}

TEST(Determinism, SameSeedSamePlan) {
  const std::string file = example("scenario3.yaml");
  const SolveResult a = solveFile(file, 5), b = solveFile(file, 5);
  ASSERT_EQ(a.status, SolveStatus::PlanFound);
  ASSERT_EQ(b.status, SolveStatus::PlanFound);
  Plan pa = a.plan, pb = b.plan;
  pa.stats = pb.stats = PlanStatistics{};  // times differ; the plan may not
  EXPECT_EQ(planToJson(pa), planToJson(pb));
}

TEST(TimeLimit, ATinyLimitStopsCleanly) {
  const SolveResult r = solveFile(example("scenario3.yaml"), 1, 1e-4);
  EXPECT_EQ(r.status, SolveStatus::TimeLimit);
  EXPECT_NE(r.reason.find("time limit"), std::string::npos);
}

}  // namespace
}  // namespace weave
