// Classical PDDL planning with weave's incremental SMT encoding (symbolic-only mode,
// `weave solve --pddl`). docs/pddl.md describes the encoding.
//
// The problem is grounded (pddl_ground.h); a goal that the reachability analysis rules out is
// "proven infeasible" without any SMT call. Otherwise a sequential encoding (one action per step,
// frame axioms that account for conditional effects) grows one step at a time on one
// incremental solver, the goal of horizon k under an assumption literal g_k, for k = 0, 1, ...
// up to the maximum horizon. The first Sat horizon gives a plan of the fewest steps
// (step-optimal); its cost (total-cost) is reported beside it and is not minimized. The
// forall-step encoding (StepSemantics::ForallStep) allows non-interfering actions in one step
// and minimizes the number of steps instead of actions.
//
//   pddl::Domain d = pddl::parseDomainFile("gripper.pddl");
//   pddl::Problem p = pddl::parseProblemFile("gripper-4.pddl", d);
//   pddl::PddlPlannerOptions o;
//   o.deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
//   pddl::PddlResult r = pddl::planPddl(d, p, o);
//   if (r.status == pddl::PddlStatus::PlanFound) std::cout << pddl::planToIpc(r.steps, r.cost, r.unit_cost);
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "weave/encoder/pddl.h"
#include "weave/encoder/pddl_ground.h"
#include "weave/encoder/smt_backend.h"

namespace weave::encoder::pddl {

// How actions share a step.
enum class StepSemantics {
  Sequential,  // exactly one action per step: the horizon is the plan length
  ForallStep,  // any set of pairwise non-interfering actions per step, valid in every order
};

// The encoding of a ground task, incremental over the horizon. Steps are encoded once and kept;
// solve(k) encodes up to step k and solves under {g_k}.
class PddlEncoding {
 public:
  // cnf_exactly_one (sequential only): "one action per step" as clauses (a ladder), else as the
  // backend's cardinality constraint (PddlPlannerOptions::cnf_exactly_one).
  PddlEncoding(const GroundTask& task, SmtBackend& backend, StepSemantics semantics = StepSemantics::Sequential,
               bool cnf_exactly_one = true);
  ~PddlEncoding();
  SmtResult solve(int horizon, std::chrono::steady_clock::time_point deadline);
  // After a Sat solve(horizon): the ground actions of every step 1..horizon (one each when
  // sequential; possibly none or several under ForallStep, in index order).
  std::vector<std::vector<int>> steps(int horizon) const;
  // The same, one step after the other.
  std::vector<int> plan(int horizon) const;
  // The whole formula with the goal of `horizon` asserted, as SMT-LIB2 (encodes up to it first).
  std::string toSmtLib2(int horizon);
  int encodedSteps() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class PddlStatus { PlanFound, Infeasible, NoPlanInHorizon, TimeLimit };
const char* toString(PddlStatus status);

struct PddlPlannerOptions {
  int max_horizon = 40;
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
  // "One action per step" as clauses (true) or as a cardinality constraint. Clauses keep the
  // SMT-LIB2 dump in QF_UF (docs/pddl.md has the measurements).
  bool cnf_exactly_one = true;
  // ForallStep: fewest parallel steps instead of fewest actions (docs/pddl.md).
  StepSemantics semantics = StepSemantics::Sequential;
  bool keep_smt2 = false;  // PddlResult::smt2: the formula of the last horizon solved
  std::function<void(const std::string&)> log;  // progress, one line per horizon
};

struct PddlResult {
  PddlStatus status = PddlStatus::NoPlanInHorizon;
  std::string reason;  // why there is no plan
  std::vector<PlanStep> steps;
  long long cost = 0;  // total-cost of the plan (its length without :action-costs)
  bool unit_cost = true;
  int horizon = -1;  // the last horizon solved (with a plan: its number of steps)
  std::vector<int> step_sizes;  // actions in each step of the plan (all 1 when sequential)
  std::string smt2;
  GroundStats grounding;
  int solver_calls = 0;
  double solve_time_s = 0.0;
  int variables = 0;
  double total_time_s = 0.0;
};

PddlResult planPddl(const Domain& domain, const Problem& problem, const PddlPlannerOptions& options);

}  // namespace weave::encoder::pddl
