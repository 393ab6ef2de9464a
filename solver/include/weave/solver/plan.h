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
//   handover (robot, giver, object, grasp, base, X_WO)  the taker `robot` takes the object the giver
//                                                holds at X_WO; it then carries it at X_BO
//   symbolic (robot, action, base)               a PDDL action bound to geometry, its robot
//                                                standing at base (docs/symbolic-actions.md);
//                                                robot empty when the action involves none
// Base configurations are (x_m, y_m, theta_rad). Every transit and transfer also carries its
// timed trajectory: samples (t_s, q) along `path`, within the robot's velocity and acceleration
// limits (geometry/trajectory.h); the path is the smoothed one unless smoothing was off or fell
// back (statistics say which).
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
#include "weave/geometry/trajectory.h"
#include "weave/problem/problem.h"

namespace weave {

enum class ActionType { Transit, Pick, Transfer, Place, Push, Handover, Symbolic };
const char* toString(ActionType type);

struct PlanAction {
  ActionType type = ActionType::Transit;
  int step = 0;  // the macro step (1-based) this action belongs to
  std::string robot;
  // handover: `robot` (the taker) takes `object` from `giver`, standing at `base`, with `grasp` at
  // X_BO; the object is at X_WO, where the giver holds it (docs/multi-robot.md).
  std::string giver;
  std::string symbolic;  // symbolic: the ground PDDL action, "(open-door forklift_a door_area)"
  std::string object;                  // pick, transfer, place, push; symbolic: held ("holding")
  std::string grasp;                   // pick, transfer, place
  std::string placement;               // place, push: label of the placement
  Isometry3d X_BO = Isometry3d::Identity();         // pick, transfer, place: carried pose
  Eigen::Vector3d base = Eigen::Vector3d::Zero();   // pick, place, push
  Isometry3d X_WO = Isometry3d::Identity();         // pick: before; place: after; push: from
  Isometry3d X_WO_to = Isometry3d::Identity();      // push: after
  std::vector<Eigen::Vector3d> path;                // transit, transfer
  // URDF arms, on a fixed or a planar base: transit, transfer: the joint-space path, full
  // configurations in the model's dofNames() order (a planar base: base_x, base_y, base_theta
  // first; then `path` is empty); pick, place: the arm's configuration, one entry. X_BO is then
  // the object in the frame of the hand link that holds it.
  std::vector<Eigen::VectorXd> joint_path;
  // transit, transfer: the timed motion along `path`, samples q = (x_m, y_m, theta_rad) (arms:
  // along joint_path, every joint); empty when not timed (plans written before trajectories existed).
  geometry::Trajectory trajectory;
  double cost = 0.0;                                // estimated (path length in meters)
};

// How one motion (transit or transfer) of the plan was smoothed and timed.
struct MotionSmoothing {
  int action = -1;         // index into Plan::actions
  std::string status;      // "smoothed", "shortcut", "original" (smoothing fell back), "skipped" (off)
  std::string message;     // why it fell back
  double length_before_m = 0.0, length_after_m = 0.0;  // x, y path length (arms: joint-space, rad)
  double min_clearance_m = 0.0;  // certified lower bound along the final path (0 when skipped, or for an arm shortcut by --arm-shortcut: not certified)
  double max_jerk = 0.0;         // of the timed trajectory: largest |jerk| of a dof (m/s^3 or rad/s^3)
  double duration_s = 0.0;       // of the timed trajectory
  int ipopt_iterations = 0;
  double ipopt_time_s = 0.0;
  double time_s = 0.0;           // smoothing, re-validation and timing of this motion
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
  // Smoothing and time parameterization, after the search (included in total_time_s).
  double smoothing_time_s = 0.0;
  int ipopt_iterations = 0;
  double ipopt_time_s = 0.0;
  std::vector<MotionSmoothing> motions;  // one per transit and transfer, in order
};

// When every action runs (docs/plan-format.md, "Schedule"; computed by schedule.h). Action i runs
// over [start_s[i], start_s[i] + duration_s[i]]: a transit or transfer for its trajectory's
// duration, a pick, place, handover or push for a fixed manipulation time, during which the robot
// stands at its base; its effect (the object taken, put down, handed over, pushed) holds from its
// end. Empty: no schedule (the plan is then executed in order).
struct Schedule {
  std::vector<double> start_s;     // per action, seconds from the start of the plan
  std::vector<double> duration_s;  // per action
  double makespan_s = 0.0;         // largest end time
  double sequential_s = 0.0;       // sum of the durations: the plan executed one action after another
  bool empty() const { return start_s.empty(); }
};

struct Plan {
  std::string problem;  // problem name
  std::uint32_t seed = 0;
  std::vector<PlanAction> actions;
  double cost = 0.0;
  PlanStatistics stats;
  Schedule schedule;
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
  // validateSchedule: collisions are checked only at times >= check_from_s (the state before is
  // still replayed). The scheduler checks a new action's window with it; 0 checks everything.
  double check_from_s = 0.0;
};

struct ValidationResult {
  bool ok = false;
  int action = -1;  // index of the first violating action; -1 for the goal or the whole plan
  std::string message;
};

// Replays the plan on the problem, independently of the solver: preconditions and effects of
// every action, collisions of every motion at a fine resolution, the goals at the end. A motion's
// trajectory, when there is one, must follow its path from end to end, with time increasing
// from 0 and within the robot's velocity and acceleration limits.
// When the plan has a schedule, validatePlan then also checks it with validateSchedule.
ValidationResult validatePlan(const Problem& problem, const Plan& plan, const ValidationOptions& options = {});

// Checks plan.schedule alone (the actions' own validity is validatePlan's): one start and duration
// per action, motions lasting their trajectories, no action starting before an earlier action it
// depends on has ended (the same robot, as robot or giver; the same object), and a replay of all
// robots at once in time (objects taken, put down and handed over at their actions' ends):
// robots and carried objects collide with nothing, put-down objects penetrate nothing (1 mm),
// at time samples where no robot moves more than step_m / step_rad. Names the first violation.
ValidationResult validateSchedule(const Problem& problem, const Plan& plan, const ValidationOptions& options = {});

// A top-down SVG picture: floor, obstacles, containers, regions, objects at their initial
// poses, the placements the plan uses, and every motion path, numbered by step.
std::string planToSvg(const Problem& problem, const Plan* plan);

}  // namespace weave
