// End-to-end cost improvement on tidy-up scenario 3: the same search without and with
// SolverOptions::improve_cost, the first valid plan's discrete cost read from the first run's
// log, the improvement's first and final cost from the second's.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "weave/solver/solver.h"

namespace weave {
namespace {

std::string example(const std::string& name) { return WEAVE_SOURCE_DIR "/examples/tidyup/" + name; }

struct LoggedRun {
  SolveResult result;
  std::vector<std::string> log;
};

LoggedRun solveScenario3(bool improve) {
  LoggedRun run;
  SolverOptions o;
  o.seed = 1;
  o.time_limit_s = 120;
  o.max_horizon = 12;
  o.improve_cost = improve;
  o.improve_budget_s = 6.0;
  o.log = [&run](const std::string& line) { run.log.push_back(line); };
  run.result = solve(loadProblem(example("scenario3.yaml")), o);
  return run;
}

// The cost of the last candidate the loop found valid ("... cost C, 0 constraints learned").
double lastValidCandidateCost(const std::vector<std::string>& log) {
  double cost = -1;
  for (const std::string& line : log) {
    const std::size_t at = line.find(", cost ");
    if (line.find(": candidate ") == std::string::npos || at == std::string::npos) continue;
    if (line.find(", 0 constraints learned") == std::string::npos) continue;
    cost = std::stod(line.substr(at + 7));
  }
  return cost;
}

TEST(CostImprovement, Scenario3FinalPlanIsNoDearerThanTheFirst) {
  const LoggedRun plain = solveScenario3(false);
  ASSERT_EQ(plain.result.status, SolveStatus::PlanFound) << plain.result.reason;
  const double first = lastValidCandidateCost(plain.log);
  ASSERT_GT(first, 0.0);

  const LoggedRun better = solveScenario3(true);
  ASSERT_EQ(better.result.status, SolveStatus::PlanFound) << better.result.reason;
  EXPECT_TRUE(validatePlan(loadProblem(example("scenario3.yaml")), better.result.plan).ok);
  // Improvement never trades steps for cost.
  EXPECT_EQ(better.result.plan.stats.horizon, plain.result.plan.stats.horizon);
  double logged_first = -1, logged_final = -1;
  int improvements = -1;
  for (const std::string& line : better.log) {
    if (line.rfind("cost: first ", 0) != 0) continue;
    ASSERT_EQ(std::sscanf(line.c_str(), "cost: first %lf, final %lf after %d", &logged_first, &logged_final,
                          &improvements),
              3)
        << line;
  }
  ASSERT_GE(improvements, 0) << "no cost line in the log";
  // The same seed, so the same first plan.
  EXPECT_NEAR(logged_first, first, 1e-5);
  // The final plan is the last valid candidate of the second run.
  EXPECT_NEAR(logged_final, lastValidCandidateCost(better.log), 1e-5);
  EXPECT_LE(logged_final, first);
  if (improvements > 0) {
    EXPECT_LT(logged_final, first);
  }
  std::printf("[ info   ] scenario 3: first plan cost %.3f, final %.3f after %d improvements\n", first, logged_final,
              improvements);
}

}  // namespace
}  // namespace weave
