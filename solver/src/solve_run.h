// Internal to solver/src: what every solve entry point (planar, arm, several robots) starts with:
// the deadline from the time limit, the result with its plan header, and `finish`, which records
// the outcome and the total time.
#pragma once

#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "weave/geometry/planar_motion.h"
#include "weave/solver/plan.h"
#include "weave/solver/refinement_loop.h"
#include "weave/solver/solver.h"

namespace weave {

inline double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct SolveRun {
  SolveRun(const Problem& problem, const SolverOptions& options)
      : t0(Clock::now()),
        deadline(t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.time_limit_s))) {
    result.plan.problem = problem.name;
    result.plan.seed = options.seed;
  }
  SolveResult finish(SolveStatus status, std::string reason) {
    result.status = status;
    result.reason = std::move(reason);
    result.plan.stats.total_time_s = secondsSince(t0);
    return result;
  }

  const Clock::time_point t0;
  const Clock::time_point deadline;
  SolveResult result;
};

// A planar transit or transfer of `robot` along `path` (its one configuration q_from when the
// planner returned none: a motion that stays), costed by its length.
inline PlanAction motionAction(ActionType type, int step, const std::string& robot,
                               const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& q_from) {
  PlanAction a;
  a.type = type;
  a.step = step;
  a.robot = robot;
  a.path = path.empty() ? std::vector<Eigen::Vector3d>{q_from} : path;
  a.cost = geometry::pathLength(a.path);
  return a;
}

// A Move step's pick; the transfers that carry the object copy its object, grasp and X_BO
// (carrying), and so does its place (a copy of the pick with the place's fields).
inline PlanAction pickAction(int step, const std::string& robot, const std::string& object, const std::string& grasp,
                             const Isometry3d& X_BO, const Isometry3d& X_WO, const std::string& placement) {
  PlanAction pick;
  pick.type = ActionType::Pick;
  pick.step = step;
  pick.robot = robot;
  pick.object = object;
  pick.grasp = grasp;
  pick.X_BO = X_BO;
  pick.X_WO = X_WO;
  pick.placement = placement;
  return pick;
}
inline PlanAction carrying(PlanAction transfer, const PlanAction& pick) {
  transfer.object = pick.object;
  transfer.grasp = pick.grasp;
  transfer.X_BO = pick.X_BO;
  return transfer;
}

}  // namespace weave
