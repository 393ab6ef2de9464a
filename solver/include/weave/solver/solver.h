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
#include "weave/geometry/trajectory.h"
#include "weave/placement_graph/placement_graph.h"
#include "weave/problem/problem.h"
#include "weave/solver/plan.h"

namespace weave {

// Smoothing options for a planar base (x_m, y_m, theta_rad): theta weighted 0.2 m/rad as in the
// planner, replayed at the validator's 5 mm / 0.02 rad.
geometry::SmoothingOptions defaultPlanarSmoothing();

struct SolverOptions {
  std::uint32_t seed = 1;
  double time_limit_s = 60.0;
  int max_horizon = 40;
  placement_graph::PlacementGraphOptions graph;
  encoder::EncoderOptions encoder;
  // Anytime cost improvement (LoopOptions::improve_cost): after the first valid plan, cheaper
  // plans of as many steps, each refined with geometry, for at most improve_budget_s (and a
  // quarter of time_limit_s). Off by default: on tidy-up scenario 3 it spends the whole budget
  // (bench/RESULTS.md); on: `weave solve --improve`.
  bool improve_cost = false;
  double improve_budget_s = 10.0;
  // Smooth every transit and transfer (Ipopt) before timing them; off: `weave solve --no-smooth`.
  // Motions are timed either way.
  bool smooth = true;
  geometry::SmoothingOptions smoothing = defaultPlanarSmoothing();
  // Arms' motions through Ipopt as well (the default): certified clearance and joint paths
  // shorter than the replay shortcut's, for tens of milliseconds per motion instead of a few
  // (docs/arms.md). Off (`weave solve --arm-shortcut`): arms are shortcut against the
  // validator's replay only, their clearance not certified.
  bool arm_ipopt = true;
  // Threads smoothing motions at once (`weave solve --smoothing-threads N`), each with a scene of
  // its own; the plan is the same for every value (unless the deadline cuts a motion short).
  int smoothing_threads = 2;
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

// The last stage of solve(), on a plan whose motions are the planner's paths: smooths (if
// options.smooth, until the deadline) and times every transit and transfer in place, with the
// objects where the plan has them at that step, records it in plan.stats (smoothing fields,
// action costs), and validates the plan. A smoothed motion the validator rejects is put back to
// the planner's path (retimed), and the plan validated again. Returns the last validation.
ValidationResult smoothAndTimePlan(const Problem& problem, Plan& plan, const SolverOptions& options,
                                   geometry::Clock::time_point deadline);

}  // namespace weave
