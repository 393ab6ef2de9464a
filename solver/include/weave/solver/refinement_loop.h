// The refinement loop on its own, independent of geometry: grow the horizon, ask the encoder for
// a candidate, check every motion of the candidate with a MotionOracle, turn every failure into a
// learned constraint, re-solve, until a candidate holds, the horizon runs out or the deadline
// passes. solve() runs it with the geometric oracle (OMPL + FCL); tests run it with scripted ones.
//
//   struct Scripted : MotionOracle {
//     MotionAnswer motion(const MotionQuery& q, Clock::time_point) override {
//       if (q.from == 0 && q.to == 1) return MotionAnswer::blocked({{2, 0}});  // object 2 at p0
//       return MotionAnswer::found();
//     }
//   } oracle;
//   LoopResult r = runRefinementLoop(task, oracle, LoopOptions{});
//
// With LoopOptions::improve_cost, the first valid plan at the first horizon k that has one is
// only the start: the loop asks the encoder for a plan of k steps strictly cheaper (at the
// encoder's kCostResolution), refines it like any candidate (learned constraints keep applying),
// keeps it if valid, and repeats until no cheaper candidate exists (the plan is then
// cost-optimal among plans of k steps in this discretization) or the improvement budget or the
// deadline passes (then the best valid plan so far is the answer). The horizon never grows for
// a cheaper plan: step-optimality comes first.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "weave/encoder/discrete_task.h"
#include "weave/encoder/encoder.h"
#include "weave/solver/plan.h"

namespace weave {

using Clock = std::chrono::steady_clock;

// A motion of a candidate plan: from configuration `from` to `to`, empty-handed or carrying
// `carried_object` with `carried_grasp`, with the other objects where the plan has them.
struct MotionQuery {
  int from = -1, to = -1;
  int carried_object = -1, carried_grasp = -1;
  std::vector<encoder::Placed> present;  // sorted by object
};

struct MotionAnswer {
  enum class Status {
    Found,
    Blocked,          // impossible while every blocker holds (no blockers: impossible outright)
    ConfigCollides,   // the robot at configuration `config` collides with the blockers
    Timeout,
  } status = Status::Found;
  std::vector<encoder::Placed> blockers;
  int config = -1;
  // Blocked: configurations joined to `from` (to `to`) by a straight motion with only the
  // blockers present. Every motion from one side to the other is blocked by them as well (else
  // from -> x -> y -> to would be a way through), and a transit block blocks transfers too,
  // since a carried object only adds volume. May be empty.
  std::vector<int> from_side, to_side;
  std::vector<Eigen::Vector3d> path;  // when Found
  int planner_calls = 0;
  double time_s = 0.0;

  static MotionAnswer found(std::vector<Eigen::Vector3d> path = {}) {
    MotionAnswer a;
    a.path = std::move(path);
    return a;
  }
  static MotionAnswer blocked(std::vector<encoder::Placed> blockers) {
    MotionAnswer a;
    a.status = Status::Blocked;
    a.blockers = std::move(blockers);
    return a;
  }
};

class MotionOracle {
 public:
  virtual ~MotionOracle() = default;
  virtual MotionAnswer motion(const MotionQuery& query, Clock::time_point deadline) = 0;
};

struct LoopOptions {
  int max_horizon = 40;
  Clock::time_point deadline = Clock::time_point::max();
  encoder::EncoderOptions encoder;
  std::function<void(const std::string&)> log;
  bool verbose_learning = true;  // log every learned constraint
  // Anytime cost improvement at the first horizon with a valid plan (see the top of this file),
  // for at most improve_budget_s after the first valid plan (and never past `deadline`).
  bool improve_cost = false;
  double improve_budget_s = 10.0;
};

// What cost improvement did (LoopOptions::improve_cost). Costs are DiscretePlan::cost.
struct CostImprovement {
  bool attempted = false;
  int improvements = 0;        // valid plans, each strictly cheaper than the one before
  int candidates = 0;          // cost-bounded candidates refined (valid or not)
  double first_cost = 0.0;     // of the first valid plan
  double final_cost = 0.0;     // of the plan returned
  bool proven_optimal = false; // no cheaper plan of that many steps exists (the last solve: Unsat)
  double time_s = 0.0;         // spent improving, after the first valid plan
  std::string stopped;         // "optimal", "improvement budget", "deadline", "motion timeout"
};

enum class LoopStatus { Found, NoPlanInHorizon, TimeLimit };

struct LoopResult {
  LoopStatus status = LoopStatus::TimeLimit;
  std::string reason;
  encoder::DiscretePlan plan;
  // The path of every motion of the plan, in order: per step one transit, then for a Move one
  // transfer.
  std::vector<std::vector<Eigen::Vector3d>> paths;
  CostImprovement cost;
};

// Updates stats (SMT and motion counters, candidates, learned constraints, horizon).
LoopResult runRefinementLoop(const encoder::DiscreteTask& task, MotionOracle& oracle, const LoopOptions& options,
                             PlanStatistics& stats);

}  // namespace weave
