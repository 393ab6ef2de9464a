// The timed schedule of a plan: when every action starts, so that robots act at the same time
// whenever their actions do not depend on each other and their timed motions do not collide.
//
// The plan's actions are in step order and every motion carries its timed trajectory (solver.h,
// smoothAndTimePlan). List scheduling, in plan order: each action starts at the earliest time
// after the earlier actions it depends on have ended (the same robot, as robot or giver of a
// handover; the same object; a PDDL action is a barrier: its facts may enable anything after it),
// and is then delayed, by delay_step_s or to the next end of an
// action, until validateSchedule finds the schedule so far free of collisions from its start on:
// every robot, carried object and object put down, at the validator's resolution in time (a
// motion planned in the scene of step k assumed the earlier steps done; started earlier, it is
// checked against where robots and objects are then). An action that starts once everything
// scheduled before it has ended sees exactly the scene validatePlan replayed it in, and is not
// checked again. The baseline is the sequential schedule: one action after another.
//
//   weave::ScheduleOptions options;                      // 1 s per pick, place, handover, push
//   weave::ScheduleResult s = weave::schedulePlan(problem, plan, options, deadline);
//   plan.schedule = s.schedule;                          // s.schedule.makespan_s <= sequential_s
//   weave::ValidationResult v = weave::validateSchedule(problem, plan);
#pragma once

#include <chrono>
#include <stdexcept>
#include <string>

#include "weave/problem/problem.h"
#include "weave/solver/plan.h"

namespace weave {

struct ScheduleOptions {
  // Duration of a pick, place, handover or push (the robot stands at its base meanwhile).
  double manipulation_s = 1.0;
  // A start that collides is tried again this much later, or at the next end of an action
  // scheduled before, whichever comes first.
  double delay_step_s = 0.25;
  ValidationOptions validation;  // resolution of the collision checks
};

struct ScheduleResult {
  Schedule schedule;
  int checks = 0;          // validateSchedule calls (candidate starts checked)
  int delayed = 0;         // actions started later than their dependencies allow
  bool timed_out = false;  // the deadline passed: the remaining actions were scheduled sequentially
  double time_s = 0.0;
};

class ScheduleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One action after another: start_s[i] = the sum of the durations before i.
// Throws ScheduleError when a motion has no trajectory (arms' joint paths are not timed yet).
Schedule sequentialSchedule(const Plan& plan, const ScheduleOptions& options = {});

// The parallel schedule described above. Deterministic. At the deadline the remaining actions are
// scheduled sequentially after everything else (always sound). Throws ScheduleError as above.
ScheduleResult schedulePlan(const Problem& problem, const Plan& plan, const ScheduleOptions& options = {},
                            std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max());

// What solve() runs last on a validated plan: the parallel schedule, checked by validateSchedule;
// if that fails (it should not), the sequential schedule, checked too. Sets plan.schedule (left
// empty when the plan cannot be scheduled, e.g. an arm's untimed joint paths) and returns a
// one-line note of what happened.
std::string scheduleSolvedPlan(const Problem& problem, Plan& plan, const ScheduleOptions& options,
                               std::chrono::steady_clock::time_point deadline);

}  // namespace weave
