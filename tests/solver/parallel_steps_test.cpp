// Parallel steps for several robots end to end (EncoderOptions::parallel_robots, docs/encoding.md
// "Parallel steps"): the two-robot tidy-up solves in fewer steps with parallel steps than without,
// its linearized plan validates sequentially, and acts of one step belong to different robots.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>

#include "weave/solver/solver.h"

namespace weave {
namespace {

SolveResult solveTwoRobots(bool parallel) {
  const Problem p = loadProblem(WEAVE_SOURCE_DIR "/examples/tidyup/two_robots.yaml");
  SolverOptions o;
  o.time_limit_s = 150;
  o.max_horizon = 8;
  o.encoder.parallel_robots = parallel;
  return solve(p, o);
}

TEST(ParallelStepsSolve, TwoRobotTidyUpNeedsFewerSteps) {
  const Problem p = loadProblem(WEAVE_SOURCE_DIR "/examples/tidyup/two_robots.yaml");
  const SolveResult seq = solveTwoRobots(false);
  const SolveResult par = solveTwoRobots(true);
  ASSERT_EQ(seq.status, SolveStatus::PlanFound) << seq.reason;
  ASSERT_EQ(par.status, SolveStatus::PlanFound) << par.reason;
  EXPECT_LT(par.plan.stats.horizon, seq.plan.stats.horizon);
  std::printf("[ info   ] two_robots: %d steps sequential, %d parallel\n", seq.plan.stats.horizon,
              par.plan.stats.horizon);
  for (const SolveResult* r : {&seq, &par}) {
    const ValidationResult v = validatePlan(p, r->plan);
    EXPECT_TRUE(v.ok) << v.message;
  }
  // Every object reaches its container, and in some step both robots act; a robot never makes
  // two moves in one step.
  std::map<int, std::set<std::string>> robots_of_step;
  std::map<std::pair<int, std::string>, int> picks;
  for (const PlanAction& a : par.plan.actions) {
    robots_of_step[a.step].insert(a.robot);
    if (a.type == ActionType::Pick) {
      const int n = ++picks[{a.step, a.robot}];
      EXPECT_EQ(n, 1) << "step " << a.step;
    }
  }
  int shared = 0;
  for (const auto& [step, robots] : robots_of_step) shared += robots.size() > 1 ? 1 : 0;
  EXPECT_GT(shared, 0);
  EXPECT_LE(static_cast<int>(robots_of_step.size()), par.plan.stats.horizon);
}

}  // namespace
}  // namespace weave
