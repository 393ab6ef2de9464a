// weave's integrated solver: discretize the problem into a placement graph, encode it
// incrementally as SMT, and refine every candidate plan with real geometry, learning a constraint
// from every geometric failure, until a plan holds at both levels or the search ends.
//
//   weave::SolverOptions options;
//   options.seed = 7;
//   options.time_limit_s = 30;
//   weave::SolveResult r = weave::solve(problem, options);
//   switch (r.status) {
//     case weave::SolveStatus::PlanFound: weave::writePlan(r.plan, "plan.json"); break;
//     default: std::cerr << r.reason << "\n";   // no plan is an answer, with its reason
//   }
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "weave/encoder/encoder.h"
#include "weave/placement_graph/placement_graph.h"
#include "weave/problem/problem.h"
#include "weave/solver/plan.h"

namespace weave {

struct SolverOptions {
  std::uint32_t seed = 1;
  double time_limit_s = 60.0;
  int max_horizon = 40;
  placement_graph::PlacementGraphOptions graph;
  encoder::EncoderOptions encoder;
  // Called with one line of progress (horizon, candidates, learned constraints); may be empty.
  std::function<void(const std::string&)> log;
};

enum class SolveStatus {
  PlanFound,        // plan holds at both levels and passed validatePlan
  NoPlanInHorizon,  // no plan with at most max_horizon steps (in this discretization)
  Infeasible,       // no plan at any horizon, for the reason given
  TimeLimit,        // the deadline passed first
};
const char* toString(SolveStatus status);

struct SolveResult {
  SolveStatus status = SolveStatus::TimeLimit;
  std::string reason;  // why there is no plan
  Plan plan;           // with statistics also when no plan was found
};

// Throws placement_graph::UnsupportedProblem for problems outside what the solver handles.
SolveResult solve(const Problem& problem, const SolverOptions& options);

}  // namespace weave
