// List scheduling of a step plan into a timed parallel schedule (schedule.h).
#include "weave/solver/schedule.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace weave {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kTimeTolerance_s = 1e-9;

bool isMotion(ActionType t) { return t == ActionType::Transit || t == ActionType::Transfer; }

std::vector<double> durations(const Plan& plan, const ScheduleOptions& options) {
  if (!(options.manipulation_s >= 0.0) || !std::isfinite(options.manipulation_s))
    throw ScheduleError("schedule: the manipulation time must be finite and >= 0");
  std::vector<double> d;
  for (std::size_t i = 0; i < plan.actions.size(); ++i) {
    const PlanAction& a = plan.actions[i];
    if (!isMotion(a.type)) {
      d.push_back(options.manipulation_s);
      continue;
    }
    if (a.trajectory.q.empty())
      throw ScheduleError("action " + std::to_string(i) + " (" + toString(a.type) +
                          ") has no trajectory: untimed motions cannot be scheduled");
    d.push_back(a.trajectory.duration_s());
  }
  return d;
}

// Does action a depend on the earlier action b (the same robot, as robot or giver; the same
// object; a PDDL action depends on all before it and all after on it)?
bool dependsOn(const PlanAction& a, const PlanAction& b) {
  for (const std::string* ra : {&a.robot, &a.giver})
    for (const std::string* rb : {&b.robot, &b.giver})
      if (!ra->empty() && *ra == *rb) return true;
  if (a.type == ActionType::Symbolic || b.type == ActionType::Symbolic) return true;  // facts: a barrier
  return a.type != ActionType::Transit && b.type != ActionType::Transit && a.object == b.object;
}

void finishSchedule(Schedule& s) {
  s.makespan_s = 0.0;
  s.sequential_s = 0.0;
  for (std::size_t i = 0; i < s.start_s.size(); ++i) {
    s.makespan_s = std::max(s.makespan_s, s.start_s[i] + s.duration_s[i]);
    s.sequential_s += s.duration_s[i];
  }
}

std::string fmt(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

}  // namespace

Schedule sequentialSchedule(const Plan& plan, const ScheduleOptions& options) {
  Schedule s;
  s.duration_s = durations(plan, options);
  double t = 0.0;
  for (double d : s.duration_s) {
    s.start_s.push_back(t);
    t += d;
  }
  finishSchedule(s);
  return s;
}

ScheduleResult schedulePlan(const Problem& problem, const Plan& plan, const ScheduleOptions& options,
                            Clock::time_point deadline) {
  const Clock::time_point t0 = Clock::now();
  if (!(options.delay_step_s > 0.0) || !std::isfinite(options.delay_step_s))
    throw ScheduleError("schedule: the delay step must be finite and > 0");
  ScheduleResult result;
  const std::vector<double> d = durations(plan, options);
  Plan prefix;  // actions 0..i with their starts, as validateSchedule sees them
  prefix.problem = plan.problem;
  Schedule& s = prefix.schedule;
  for (std::size_t i = 0; i < plan.actions.size(); ++i) {
    const PlanAction& a = plan.actions[i];
    double start = 0.0, all_done = 0.0;  // all_done: when every action before i has ended
    std::vector<double> ends;
    for (std::size_t j = 0; j < i; ++j) {
      const double end = s.start_s[j] + s.duration_s[j];
      all_done = std::max(all_done, end);
      ends.push_back(end);
      if (dependsOn(a, plan.actions[j])) start = std::max(start, end);
    }
    std::sort(ends.begin(), ends.end());
    const double earliest = start;
    prefix.actions.push_back(a);
    s.start_s.push_back(start);
    s.duration_s.push_back(d[i]);
    ValidationOptions check = options.validation;
    while (start < all_done - kTimeTolerance_s) {
      if (Clock::now() >= deadline) {
        result.timed_out = true;
        start = all_done;
        break;
      }
      s.start_s.back() = start;
      finishSchedule(s);
      check.check_from_s = start;
      ++result.checks;
      if (validateSchedule(problem, prefix, check).ok) break;
      // The next candidate: a delay step later, or the next end of an action, if sooner.
      double next = start + options.delay_step_s;
      const auto e = std::upper_bound(ends.begin(), ends.end(), start + kTimeTolerance_s);
      if (e != ends.end()) next = std::min(next, *e);
      start = std::min(next, all_done);
    }
    // From all_done on, nothing else moves: the scene is the one validatePlan replayed action i in.
    s.start_s.back() = start;
    finishSchedule(s);
    if (start > earliest + kTimeTolerance_s) ++result.delayed;
  }
  result.schedule = s;
  result.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

std::string scheduleSolvedPlan(const Problem& problem, Plan& plan, const ScheduleOptions& options,
                               Clock::time_point deadline) {
  plan.schedule = Schedule{};
  for (const Robot& r : problem.robots)
    if (r.model->baseType() != geometry::BaseType::Planar) return "no schedule: fixed-base arms are not scheduled yet";
  try {
    const ScheduleResult r = schedulePlan(problem, plan, options, deadline);
    plan.schedule = r.schedule;
    const ValidationResult v = validateSchedule(problem, plan, options.validation);
    if (v.ok)
      return "schedule: makespan " + fmt(r.schedule.makespan_s, 2) + " s, sequential " +
             fmt(r.schedule.sequential_s, 2) + " s (" + std::to_string(r.checks) + " checks, " + fmt(r.time_s, 2) +
             " s" + (r.timed_out ? ", deadline reached: the rest sequential" : "") + ")";
    const std::string why = v.message;
    plan.schedule = sequentialSchedule(plan, options);
    const ValidationResult vs = validateSchedule(problem, plan, options.validation);
    if (vs.ok) return "schedule: the parallel schedule failed validation (" + why + "); sequential " +
                      fmt(plan.schedule.sequential_s, 2) + " s";
    plan.schedule = Schedule{};
    return "no schedule: the parallel schedule failed validation (" + why + "), and the sequential (" + vs.message + ")";
  } catch (const ScheduleError& e) {
    plan.schedule = Schedule{};
    return std::string("no schedule: ") + e.what();
  }
}

}  // namespace weave
