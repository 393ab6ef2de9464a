// Incremental SMT encoding of a DiscreteTask over a growing horizon.
//
// Step k's variables and transition constraints are added once and stay; the goal at horizon k
// is asserted under an assumption literal, so learned constraints (MotionBlock) stay valid for
// every step and every later horizon. The encoder talks to an SmtBackend (smt_backend.h), never
// to Z3 directly.
//
//   auto backend = makeZ3Backend();
//   Encoder enc(task, *backend, EncoderOptions{});
//   for (int k = enc.lowerBound(); k <= max_horizon; ++k) {
//     SolveOutcome r = enc.solve(k, deadline);
//     if (r.status == SolveStatus::Sat) { DiscretePlan p = r.plan; ... enc.addMotionBlock(b); }
//   }
//   // Anytime cost improvement at a fixed horizon k: a plan strictly cheaper than the last one,
//   // until Unsat (the last plan is then cost-optimal among plans of k steps).
//   SolveOutcome r = enc.solve(k, deadline);
//   while (r.status == SolveStatus::Sat) r = enc.solveWithCostBelow(k, r.scaled_cost, deadline);
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "weave/encoder/discrete_task.h"
#include "weave/encoder/smt_backend.h"

namespace weave::encoder {

struct EncoderOptions {
  // Redundant counting bounds under the goal assumption: every object that must act (away from
  // its goal, or on the only goal spots of another) acts at least once, none acts more than
  // k - m + 1 times (m such objects), extra acts total at most k - m, and around every cycle of
  // objects blocking each other's goals one acts twice (docs/encoding.md).
  bool counting_bounds = true;
  // Allow steps that do nothing (needed only when a goal may be reached early).
  bool allow_noop = true;
  // Go(c) steps to configurations that are not robot goals. In the discrete semantics they can
  // route around a learned block; geometrically they never help (a transit may follow any path,
  // so going through c first is never possible when going directly is not), and each one is a
  // variable per configuration and step. Off by default.
  bool detours = false;
  // Several robots only: forall steps (docs/encoding.md "Parallel steps"). In a step each robot
  // makes at most one act and several robots may act, if every order of their acts is valid:
  // different objects, no robot conflict between their configurations before and after, no
  // learned block by another acting robot or its object in either state; a symbolic action is
  // alone in its step. The per-object and total act limits of counting_bounds are off then and
  // lowerBound() divides by the number of robots. Ignored with one robot.
  bool parallel_robots = false;
};

enum class SolveStatus { Sat, Unsat, Timeout };

// Costs enter the SMT encoding as integers: every cost term (an access, push, handover or
// symbolic action cost, one motion_cost entry) is rounded to the nearest multiple of
// kCostResolution (1e-2: centimetres for metre costs; millimetres made Z3's pseudo-Boolean
// reasoning slower on tidy-up scenario 3, docs/encoding.md) on its own; a plan's scaled cost is the
// sum of its rounded terms, so it differs from plan.cost by at most half a resolution per term.
inline constexpr double kCostResolution = 1e-2;
// round(cost / kCostResolution); throws std::invalid_argument for a negative or non-finite cost.
std::int64_t scaledCost(double cost);

struct SolveOutcome {
  SolveStatus status = SolveStatus::Unsat;
  DiscretePlan plan;       // when Sat
  // When Sat: step_of[i] is the encoded step (1-based) of plan.steps[i]. Sequentially i + 1; with
  // parallel_robots the acts of one step share it, in the order of their robots.
  std::vector<int> step_of;
  std::int64_t scaled_cost = 0;  // when Sat: plan.cost in kCostResolution units, per-term rounding
  double solve_time_s = 0;
};

struct EncoderStats {
  int solver_calls = 0;
  double solve_time_s = 0.0;
  int learned_constraints = 0;
  int variables = 0;
  int horizon = 0;  // steps encoded so far
  int cost_literals = 0;  // weighted literals of cost bounds (0 until a bound is asked for)
  int cost_bounds = 0;    // solveWithCostBelow calls
};

class Encoder {
 public:
  Encoder(const DiscreteTask& task, SmtBackend& backend, EncoderOptions options = {});
  ~Encoder();

  // A horizon below which the goal cannot hold: the objects that must act, plus one for each of
  // some disjoint cycles of objects that sit on each other's goals (docs/encoding.md).
  int lowerBound() const;
  // Encodes steps up to `horizon` (once) and solves with the goal at `horizon`.
  SolveOutcome solve(int horizon, std::chrono::steady_clock::time_point deadline);
  // As solve(), for plans whose scaled cost (kCostResolution units) is below `scaled_bound`.
  // The bound holds under a fresh assumption literal, so later calls (lower or higher bounds,
  // other horizons) are unaffected; learned constraints keep applying. The first call encodes
  // cost literals for steps 1..horizon (only where a cost is non-zero); solve() never sees them.
  // Throws std::invalid_argument when the task has a negative or non-finite cost.
  SolveOutcome solveWithCostBelow(int horizon, std::int64_t scaled_bound,
                                  std::chrono::steady_clock::time_point deadline);
  // Permanent: holds for every step of every horizon.
  void addMotionBlock(const MotionBlock& block);
  // Permanent: the robot never stands at `config` while `placed` holds (a learned collision).
  void addConfigConflict(const ConfigConflict& conflict);

  const EncoderStats& stats() const { return stats_; }
  // The whole formula for `horizon` (learned constraints included) as SMT-LIB2 text.
  std::string toSmtLib2(int horizon);

 private:
  SolveOutcome solveImpl(int horizon, const std::int64_t* scaled_bound,
                         std::chrono::steady_clock::time_point deadline);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  EncoderStats stats_;
};

}  // namespace weave::encoder
