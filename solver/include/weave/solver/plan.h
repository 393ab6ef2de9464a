// A geometric plan: the ordered actions weave outputs, with every motion as waypoints, and the
// statistics of the search that found it. Written and read as plan.json (docs/plan-format.md).
//
// Actions of a planar mobile manipulator, in order:
//   transit  (robot, path)                       move empty-handed along path
//   pick     (robot, object, grasp, base, X_WO)  take the object at X_WO, standing at base; it is
//                                                then carried at X_BO (object in the base frame)
//   transfer (robot, object, path)               move holding the object at X_BO
//   place    (robot, object, base, X_WO)         put it down at X_WO
//   push     (robot, object, base, X_WO_from, X_WO_to)  move clutter aside without a grasp
// Base configurations are (x_m, y_m, theta_rad).
//
//   weave::Plan plan = weave::readPlan("plan.json");          // throws PlanFormatError
//   weave::ValidationResult v = weave::validatePlan(problem, plan);
//   if (!v.ok) std::cerr << v.message << "\n";
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "weave/geometry/pose.h"
#include "weave/problem/problem.h"

namespace weave {

enum class ActionType { Transit, Pick, Transfer, Place, Push };
const char* toString(ActionType type);

struct PlanAction {
  ActionType type = ActionType::Transit;
  int step = 0;  // the macro step (1-based) this action belongs to
  std::string robot;
  std::string object;                  // pick, transfer, place, push
  std::string grasp;                   // pick, transfer, place
  std::string placement;               // place, push: label of the placement
  Isometry3d X_BO = Isometry3d::Identity();         // pick, transfer, place: carried pose
  Eigen::Vector3d base = Eigen::Vector3d::Zero();   // pick, place, push
  Isometry3d X_WO = Isometry3d::Identity();         // pick: before; place: after; push: from
  Isometry3d X_WO_to = Isometry3d::Identity();      // push: after
  std::vector<Eigen::Vector3d> path;                // transit, transfer
  double cost = 0.0;                                // estimated (path length in meters)
};

struct PlanStatistics {
  int horizon = 0;
  int smt_calls = 0;
  double smt_time_s = 0.0;
  int motion_calls = 0;        // motion-planning queries refined (cache misses)
  int motion_planner_calls = 0;  // OMPL solve() calls inside them
  int motion_cache_hits = 0;
  double motion_time_s = 0.0;
  int learned_constraints = 0;
  int candidates = 0;          // SMT plans refined with geometry
  double graph_time_s = 0.0;
  double total_time_s = 0.0;
  int placements = 0, configs = 0, accesses = 0;
  std::vector<int> learned_per_candidate;  // constraints learned after candidate i
};

struct Plan {
  std::string problem;  // problem name
  std::uint32_t seed = 0;
  std::vector<PlanAction> actions;
  double cost = 0.0;
  PlanStatistics stats;
};

class PlanFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// plan.json (docs/plan-format.md). writePlan writes to a temporary file and renames it, so a
// failed write leaves nothing half-written.
std::string planToJson(const Plan& plan);
void writePlan(const Plan& plan, const std::string& path);
// Writes text to path through path + ".tmp" and a rename, so that nothing is left half-written.
// Throws PlanFormatError naming the file.
void writeFileAtomically(const std::string& path, const std::string& text);
Plan readPlan(const std::string& path);  // throws PlanFormatError naming the file and the problem
// A readable plan, one action a line.
std::string planToText(const Plan& plan);

struct ValidationOptions {
  double step_m = 0.005;    // finer than the planner's default 0.01
  double step_rad = 0.02;
};

struct ValidationResult {
  bool ok = false;
  int action = -1;  // index of the first violating action; -1 for the goal or the whole plan
  std::string message;
};

// Replays the plan on the problem, independently of the solver: preconditions and effects of
// every action, collisions of every motion at a fine resolution, the goals at the end.
ValidationResult validatePlan(const Problem& problem, const Plan& plan, const ValidationOptions& options = {});

// A top-down SVG picture: floor, obstacles, containers, regions, objects at their initial
// poses, the placements the plan uses, and every motion path, numbered by step.
std::string planToSvg(const Problem& problem, const Plan* plan);

}  // namespace weave
