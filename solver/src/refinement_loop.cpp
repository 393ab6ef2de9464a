#include "weave/solver/refinement_loop.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <set>
#include <tuple>

namespace weave {
namespace {

using encoder::DiscreteStep;
using encoder::Placed;

// What refining one candidate found: the paths if every motion exists, else the constraints
// learned from the motions that do not.
struct Refinement {
  bool timed_out = false;
  std::vector<encoder::MotionBlock> blocks;        // from the candidate's own motions
  std::vector<encoder::MotionBlock> extra_blocks;  // implied by them for other motions
  std::vector<encoder::ConfigConflict> conflicts;
  std::vector<std::vector<Eigen::Vector3d>> paths;
};

class Refiner {
 public:
  Refiner(const encoder::DiscreteTask& task, MotionOracle& oracle, PlanStatistics& stats)
      : task_(task), oracle_(oracle), stats_(stats) {}

  // Every motion of the candidate is checked, also after a failure (assuming the failed motion
  // had succeeded): each learned fact holds whatever the plan, and one candidate then teaches
  // as much as it can.
  Refinement refine(const encoder::DiscretePlan& plan, Clock::time_point deadline) {
    Refinement out;
    std::vector<int> loc;
    for (const auto& o : task_.objects) loc.push_back(o.initial_placement);
    int conf = task_.start_config;
    for (const DiscreteStep& step : plan.steps) {
      if (step.kind == DiscreteStep::Kind::Move) {
        const encoder::Access& a = task_.accesses[step.pick_access];
        const encoder::Access& b = task_.accesses[step.place_access];
        motion(conf, a.config, loc, -1, -1, deadline, out);
        motion(a.config, b.config, loc, a.object, a.grasp, deadline, out);
        loc[a.object] = b.placement;
        conf = b.config;
      } else if (step.kind == DiscreteStep::Kind::Push) {
        const encoder::Push& p = task_.pushes[step.push];
        motion(conf, p.config, loc, -1, -1, deadline, out);
        loc[p.object] = p.to;
        conf = p.config;
      } else {
        motion(conf, step.config, loc, -1, -1, deadline, out);
        conf = step.config;
      }
      if (out.timed_out) return out;
    }
    return out;
  }

 private:
  void motion(int from, int to, const std::vector<int>& loc, int carried, int grasp, Clock::time_point deadline,
              Refinement& out) {
    if (out.timed_out) return;
    MotionQuery q;
    q.from = from;
    q.to = to;
    q.carried_object = carried;
    q.carried_grasp = grasp;
    for (std::size_t o = 0; o < loc.size(); ++o)
      if (static_cast<int>(o) != carried) q.present.push_back({static_cast<int>(o), loc[o]});
    if (from == to) {
      out.paths.push_back({});
      return;
    }
    const auto key = std::make_tuple(from, to, carried, grasp, q.present);
    auto it = cache_.find(key);
    MotionAnswer answer;
    if (it != cache_.end()) {
      ++stats_.motion_cache_hits;
      answer = it->second;
    } else {
      answer = oracle_.motion(q, deadline);
      ++stats_.motion_calls;
      stats_.motion_planner_calls += answer.planner_calls;
      stats_.motion_time_s += answer.time_s;
      if (answer.status == MotionAnswer::Status::Timeout) {
        out.timed_out = true;
        return;
      }
      cache_[key] = answer;
    }
    out.paths.push_back(answer.path);
    switch (answer.status) {
      case MotionAnswer::Status::Found:
      case MotionAnswer::Status::Timeout: break;
      case MotionAnswer::Status::Blocked: addBlocks(from, to, carried, grasp, answer, out); break;
      case MotionAnswer::Status::ConfigCollides:
        if (carried < 0 && !answer.blockers.empty()) {
          for (const Placed& p : answer.blockers) out.conflicts.push_back({answer.config, p});
        } else {
          out.blocks.push_back({from, to, carried, grasp, answer.blockers, {}, {}});
        }
        break;
    }
  }

  // The block itself, the same block between the two sides the oracle found, and for a
  // transit block the transfers of every object between pick and place configurations on the
  // two sides.
  void addBlocks(int from, int to, int carried, int grasp, const MotionAnswer& answer, Refinement& out) {
    out.blocks.push_back({from, to, carried, grasp, answer.blockers, {}, {}});
    std::vector<int> A = answer.from_side, B = answer.to_side;
    if (std::find(A.begin(), A.end(), from) == A.end()) A.push_back(from);
    if (std::find(B.begin(), B.end(), to) == B.end()) B.push_back(to);
    std::set<std::pair<int, int>> pairs;
    for (int a : A)
      for (int b : B)
        if (a != b) {
          pairs.insert({a, b});
          pairs.insert({b, a});
        }
    pairs.erase({from, to});
    for (const auto& [a, b] : pairs) out.extra_blocks.push_back({a, b, carried, grasp, answer.blockers, {}, {}});
    if (carried >= 0) return;
    std::set<int> in_a(A.begin(), A.end()), in_b(B.begin(), B.end());
    std::set<std::tuple<int, int, int, int>> transfers;
    for (const encoder::Access& pick : task_.accesses) {
      const bool pick_a = in_a.count(pick.config) > 0, pick_b = in_b.count(pick.config) > 0;
      if (!pick_a && !pick_b) continue;
      bool blocker_in_hand = false;
      for (const Placed& p : answer.blockers) blocker_in_hand = blocker_in_hand || p.object == pick.object;
      if (blocker_in_hand) continue;
      for (const encoder::Access& place : task_.accesses) {
        if (place.object != pick.object || place.grasp != pick.grasp || place.config == pick.config) continue;
        if ((pick_a && in_b.count(place.config)) || (pick_b && in_a.count(place.config)))
          transfers.insert({pick.config, place.config, pick.object, pick.grasp});
      }
    }
    for (const auto& [a, b, o, g] : transfers) out.extra_blocks.push_back({a, b, o, g, answer.blockers, {}, {}});
  }

  const encoder::DiscreteTask& task_;
  MotionOracle& oracle_;
  PlanStatistics& stats_;
  std::map<std::tuple<int, int, int, int, std::vector<Placed>>, MotionAnswer> cache_;
};

}  // namespace

LoopResult runRefinementLoop(const encoder::DiscreteTask& task, MotionOracle& oracle, const LoopOptions& options,
                             PlanStatistics& stats) {
  auto log = [&](const std::string& line) {
    if (options.log) options.log(line);
  };
  LoopResult result;
  std::unique_ptr<encoder::SmtBackend> backend = encoder::makeZ3Backend();
  encoder::Encoder enc(task, *backend, options.encoder);
  Refiner refiner(task, oracle, stats);
  auto sync = [&] {
    stats.smt_calls = enc.stats().solver_calls;
    stats.smt_time_s = enc.stats().solve_time_s;
    stats.learned_constraints = enc.stats().learned_constraints;
  };
  auto timeLimit = [&](const std::string& where) {
    sync();
    result.status = LoopStatus::TimeLimit;
    result.reason = "time limit reached " + where;
    return result;
  };
  enum class Checked { Valid, Learned, TimedOut };
  // Refines one candidate; when every motion holds, its paths go to `paths`, else what it taught
  // goes to the encoder.
  auto refineCandidate = [&](const encoder::DiscretePlan& plan, int k, Clock::time_point deadline,
                             std::vector<std::vector<Eigen::Vector3d>>& paths) {
    ++stats.candidates;
    Refinement ref = refiner.refine(plan, deadline);
    if (ref.timed_out) return Checked::TimedOut;
    const int learned = static_cast<int>(ref.blocks.size() + ref.conflicts.size());
    stats.learned_per_candidate.push_back(learned);
    log("horizon " + std::to_string(k) + ": candidate " + std::to_string(stats.candidates) + " with " +
        std::to_string(plan.steps.size()) + " steps, cost " + std::to_string(plan.cost) + ", " +
        std::to_string(learned) + " constraints learned");
    if (options.log && options.verbose_learning) {
      for (const auto& b : ref.blocks) {
        std::string line = "  learned: motion " + std::to_string(b.from) + " -> " + std::to_string(b.to);
        if (b.carried_object >= 0)
          line += " carrying " + task.objects[b.carried_object].name + " (grasp " + std::to_string(b.carried_grasp) + ")";
        line += b.blockers.empty() ? " impossible" : " blocked by";
        for (const Placed& p : b.blockers) line += " " + task.objects[p.object].name + "@p" + std::to_string(p.placement);
        log(line);
      }
      for (const auto& c : ref.conflicts)
        log("  learned: configuration " + std::to_string(c.config) + " collides with " +
            task.objects[c.placed.object].name + "@p" + std::to_string(c.placed.placement));
    }
    if (learned == 0) {
      paths = std::move(ref.paths);
      return Checked::Valid;
    }
    for (const auto& b : ref.blocks) enc.addMotionBlock(b);
    for (const auto& b : ref.extra_blocks) enc.addMotionBlock(b);
    for (const auto& c : ref.conflicts) enc.addConfigConflict(c);
    sync();
    return Checked::Learned;
  };

  for (int k = enc.lowerBound(); k <= options.max_horizon;) {
    if (Clock::now() >= options.deadline) return timeLimit("at horizon " + std::to_string(k));
    const encoder::SolveOutcome outcome = enc.solve(k, options.deadline);
    sync();
    stats.horizon = k;
    if (outcome.status == encoder::SolveStatus::Timeout) return timeLimit("at horizon " + std::to_string(k));
    if (outcome.status == encoder::SolveStatus::Unsat) {
      log("horizon " + std::to_string(k) + ": no candidate");
      ++k;
      continue;
    }
    const Checked checked = refineCandidate(outcome.plan, k, options.deadline, result.paths);
    if (checked == Checked::TimedOut) return timeLimit("while refining candidate " + std::to_string(stats.candidates));
    if (checked == Checked::Learned) continue;
    result.status = LoopStatus::Found;
    result.plan = outcome.plan;
    if (!options.improve_cost) return result;

    // Anytime improvement at horizon k: the best valid plan so far is always the answer.
    CostImprovement& ci = result.cost;
    ci.attempted = true;
    ci.first_cost = ci.final_cost = outcome.plan.cost;
    std::int64_t best_scaled = outcome.scaled_cost;
    const Clock::time_point start = Clock::now();
    const auto budget = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(std::clamp(options.improve_budget_s, 0.0, 1e7)));
    const Clock::time_point stop = budget >= options.deadline - start ? options.deadline : start + budget;
    auto why = [&] { return stop < options.deadline ? "improvement budget" : "deadline"; };
    for (;;) {
      if (Clock::now() >= stop) {
        ci.stopped = why();
        break;
      }
      const encoder::SolveOutcome better = enc.solveWithCostBelow(k, best_scaled, stop);
      sync();
      log("horizon " + std::to_string(k) + ": cost below " + std::to_string(best_scaled * encoder::kCostResolution) +
          ": " + (better.status == encoder::SolveStatus::Sat ? "candidate" : better.status == encoder::SolveStatus::Unsat ? "none" : "timeout") +
          " (" + std::to_string(better.solve_time_s) + " s, " + std::to_string(enc.stats().cost_literals) + " cost literals)");
      if (better.status == encoder::SolveStatus::Timeout) {
        ci.stopped = why();
        break;
      }
      if (better.status == encoder::SolveStatus::Unsat) {
        ci.proven_optimal = true;
        ci.stopped = "optimal";
        break;
      }
      ++ci.candidates;
      std::vector<std::vector<Eigen::Vector3d>> paths;
      const Checked c = refineCandidate(better.plan, k, stop, paths);
      if (c == Checked::TimedOut) {
        ci.stopped = Clock::now() >= stop ? why() : "motion timeout";
        break;
      }
      if (c == Checked::Learned) continue;
      ++ci.improvements;
      best_scaled = better.scaled_cost;
      result.plan = better.plan;
      result.paths = std::move(paths);
      ci.final_cost = better.plan.cost;
    }
    ci.time_s = std::chrono::duration<double>(Clock::now() - start).count();
    sync();
    log("cost: first " + std::to_string(ci.first_cost) + ", final " + std::to_string(ci.final_cost) + " after " +
        std::to_string(ci.improvements) + " improvements (" + std::to_string(ci.candidates) + " candidates, " +
        std::to_string(ci.time_s) + " s); " +
        (ci.proven_optimal ? "cost-optimal among plans of " + std::to_string(k) + " steps"
                           : "stopped by the " + ci.stopped));
    return result;
  }
  result.status = LoopStatus::NoPlanInHorizon;
  result.reason = "no plan with at most " + std::to_string(options.max_horizon) + " steps";
  return result;
}

}  // namespace weave
