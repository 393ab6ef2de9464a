#include "solve_command.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "exit_codes.h"
#include "weave/solver/plan.h"
#include "weave/solver/solver.h"
#include "weave/solver/symbolic_binding.h"

namespace weave::cli {
namespace {

// One line for all motions: how many were smoothed, lengths before and after, the smallest
// certified clearance, the largest jerk, Ipopt's work.
std::string smoothingText(const PlanStatistics& s) {
  if (s.motions.empty()) return "";
  int smoothed = 0, shortcut = 0, original = 0, skipped = 0;
  double before = 0, after = 0, duration = 0, jerk = 0;
  double clearance = std::numeric_limits<double>::infinity();
  for (const MotionSmoothing& m : s.motions) {
    smoothed += m.status == "smoothed";
    shortcut += m.status == "shortcut";
    original += m.status == "original";
    skipped += m.status == "skipped";
    before += m.length_before_m;
    after += m.length_after_m;
    duration += m.duration_s;
    jerk = std::max(jerk, m.max_jerk);
    if (m.status == "smoothed" || m.status == "shortcut") clearance = std::min(clearance, m.min_clearance_m);
  }
  std::ostringstream o;
  o << std::fixed << std::setprecision(3);
  o << "  smoothing: " << s.motions.size() << " motions (" << smoothed << " smoothed, " << shortcut << " shortcut, "
    << original << " kept, " << skipped << " skipped), length " << before << " m -> " << after << " m";
  if (std::isfinite(clearance)) o << ", min clearance " << clearance << " m";
  o << ", max jerk " << std::setprecision(1) << jerk << std::setprecision(3) << ", Ipopt " << s.ipopt_iterations
    << " iterations " << s.ipopt_time_s << " s, " << s.smoothing_time_s << " s; timed motions " << duration << " s\n";
  return o.str();
}

std::string statisticsText(const PlanStatistics& s) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(3);
  o << "statistics: horizon " << s.horizon << ", " << s.candidates << " candidates, " << s.learned_constraints
    << " learned constraints\n"
    << "  SMT: " << s.smt_calls << " calls, " << s.smt_time_s << " s\n"
    << "  motion planning: " << s.motion_calls << " queries (" << s.motion_planner_calls << " planner runs, "
    << s.motion_cache_hits << " cache hits), " << s.motion_time_s << " s\n"
    << "  placement graph: " << s.placements << " placements, " << s.configs << " base configurations, "
    << s.accesses << " accesses, " << s.graph_time_s << " s\n"
    << smoothingText(s)
    << "  total: " << s.total_time_s << " s\n";
  return o.str();
}

}  // namespace

int runSolve(const SolveCommandOptions& options, std::ostream& out, std::ostream& err) {
  Problem problem;
  try {
    problem = loadProblem(options.problem_file);
  } catch (const ProblemError& e) {
    err << e.what() << "\n";
    return kBadInput;
  }
  if (options.parallel && problem.robots.size() < 2) {
    err << options.problem_file << ": --parallel needs --pddl or a problem with several robots (this one has "
        << problem.robots.size() << ")\n";
    return kBadInput;
  }
  SolverOptions so;
  so.seed = options.seed;
  so.time_limit_s = options.time_limit_s;
  so.max_horizon = options.max_horizon;
  so.smooth = !options.no_smooth;
  so.arm_ipopt = !options.arm_shortcut;
  so.smoothing_threads = options.smoothing_threads;
  so.improve_cost = options.improve;
  so.encoder.parallel_robots = options.parallel;
  if (options.verbosity >= 2) so.log = [&err](const std::string& line) { err << "weave: " << line << "\n"; };
  SolveResult result;
  try {
    result = solve(problem, so);
  } catch (const placement_graph::UnsupportedProblem& e) {
    err << problem.file << ": " << e.what() << "\n";
    return kBadInput;
  } catch (const ProblemError& e) {  // the PDDL binding (symbolic_binding.h)
    err << e.what() << "\n";
    return kBadInput;
  }
  try {
    if (!options.svg_out.empty())
      writeFileAtomically(options.svg_out,
                          planToSvg(problem, result.status == SolveStatus::PlanFound ? &result.plan : nullptr));
    if (result.status == SolveStatus::PlanFound && !options.plan_out.empty()) writePlan(result.plan, options.plan_out);
  } catch (const PlanFormatError& e) {
    err << "weave: " << e.what() << "\n";
    return kBadInput;
  }
  if (options.json) {
    nlohmann::ordered_json j;
    j["status"] = toString(result.status);
    j["reason"] = result.reason;
    j["plan"] = nlohmann::ordered_json::parse(planToJson(result.plan));
    out << j.dump(2) << "\n";
  } else if (options.verbosity >= 1) {
    if (result.status == SolveStatus::PlanFound) {
      out << "plan found: " << result.plan.actions.size() << " actions in " << result.plan.stats.horizon
          << " steps, cost " << std::fixed << std::setprecision(2) << result.plan.cost << " m (validated)\n";
      out << planToText(result.plan);
      if (const Schedule& s = result.plan.schedule; !s.empty())
        out << "schedule: makespan " << s.makespan_s << " s, sequential " << s.sequential_s << " s (ratio "
            << (s.sequential_s > 0 ? s.makespan_s / s.sequential_s : 1.0) << ", validated)\n";
      else
        out << "schedule: none (sequential execution)\n";
    } else {
      out << "no plan: " << toString(result.status) << ": " << result.reason << "\n";
    }
    out << statisticsText(result.plan.stats);
  }
  switch (result.status) {
    case SolveStatus::PlanFound: return kOk;
    case SolveStatus::NoPlanInHorizon:
    case SolveStatus::Infeasible: return kNoPlan;
    case SolveStatus::TimeLimit: return kTimeLimit;
  }
  return kInternalError;
}

int runValidate(const ValidateCommandOptions& options, std::ostream& out, std::ostream& err) {
  Problem problem;
  Plan plan;
  try {
    problem = loadProblem(options.problem_file);
    bindSymbolic(problem);  // a bad PDDL binding is bad input (exit 2), not an invalid plan
    plan = readPlan(options.plan_file);
  } catch (const ProblemError& e) {
    err << e.what() << "\n";
    return kBadInput;
  } catch (const PlanFormatError& e) {
    err << e.what() << "\n";
    return kBadInput;
  }
  const ValidationResult v = validatePlan(problem, plan);
  if (!v.ok) {
    err << options.plan_file << ": invalid plan: " << v.message << "\n";
    return kNoPlan;
  }
  if (options.verbosity >= 1) out << v.message << "\n";
  return kOk;
}

}  // namespace weave::cli
