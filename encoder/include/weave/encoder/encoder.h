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
#pragma once

#include <chrono>
#include <memory>
#include <string>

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
};

enum class SolveStatus { Sat, Unsat, Timeout };

struct SolveOutcome {
  SolveStatus status = SolveStatus::Unsat;
  DiscretePlan plan;       // when Sat
  double solve_time_s = 0;
};

struct EncoderStats {
  int solver_calls = 0;
  double solve_time_s = 0.0;
  int learned_constraints = 0;
  int variables = 0;
  int horizon = 0;  // steps encoded so far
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
  // Permanent: holds for every step of every horizon.
  void addMotionBlock(const MotionBlock& block);
  // Permanent: the robot never stands at `config` while `placed` holds (a learned collision).
  void addConfigConflict(const ConfigConflict& conflict);

  const EncoderStats& stats() const { return stats_; }
  // The whole formula for `horizon` (learned constraints included) as SMT-LIB2 text.
  std::string toSmtLib2(int horizon);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  EncoderStats stats_;
};

}  // namespace weave::encoder
