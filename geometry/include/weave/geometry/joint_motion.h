// Motion planning in joint space for URDF arms (OMPL behind this interface), with FCL validity
// checking on a caller's CollisionScene, and straight-line Cartesian moves of a tool frame by
// repeated inverse kinematics.
//
// The planner works on a scene the caller sets up: static world, movable bodies at their
// current poses (enabled = present), the robot, and a held object attached to a link
// (attachHeld()). It plans over a chosen set of dofs (default: the arm, every dof that is
// neither a planar base dof nor a finger's), the others (fingers) fixed at the start's values.
// A state is valid when no link of the robot and no attached body collides with anything the
// scene checks (self-collision with the scene's disabled pairs and the coupled fingers allowed;
// collisions among other bodies, such as objects resting on each other, do not count). A motion
// is valid when its states at a joint-space resolution are: consecutive checked states differ
// by at most step_rad in every planned dof. That is a discrete check, not a certificate of the
// continuous motion (unlike PlanarMotionPlanner's clearance margin).
//
// When no path is found the planner explains the failure as PlanarMotionPlanner does: the
// smallest set of present movable bodies it found that still blocks the motion (empty: the
// static world blocks it), so that "these objects block this motion" can be learned. The scene
// is left as it was found (robot configuration, enabled bodies, allowed pairs).
//
// Determinism: the sampler is seeded from (options.seed, query counter, call counter), the
// iteration budget is a count, nearest neighbours use a fixed seed; only a deadline differs.
// Not thread-safe.
//
//   using namespace weave::geometry;
//   CollisionScene scene;  ... static world, movable objects, robot = scene.addRobot(panda)
//   attachHeld(scene, cube, robot, panda.linkIndex("panda_hand"));
//   JointMotionPlanner planner(scene, robot, {}, JointPlannerOptions{});
//   JointResult r = planner.plan(q_from, q_to, deadline);
//   if (r.status == JointStatus::Blocked) learn(r.blockers);
//   CartesianResult up = planner.planStraightLine(tool, q_grasp, {0, 0, 0.1}, {}, deadline);
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "weave/geometry/collision_scene.h"
#include "weave/geometry/inverse_kinematics.h"
#include "weave/geometry/robot_model.h"

namespace weave::geometry {

struct JointPlannerOptions {
  std::uint32_t seed = 1;
  // Largest change of any planned dof between two checked states of a motion (rad, or m for
  // prismatic dofs).
  double step_rad = 0.02;
  int max_iterations = 5000;  // RRTConnect iterations per planner call (deterministic)
  double range_rad = 0.0;     // RRTConnect's extension length in joint space; 0: OMPL's default
  bool shortcut = true;
  // Bounds of planned dofs that the model leaves unbounded (a planar base's x_m, y_m,
  // theta_rad), indexed like q (numDofs() entries, used only where the model's limit is
  // infinite); empty: every planned dof needs finite limits.
  Eigen::VectorXd lower_bounds, upper_bounds;
};

enum class JointStatus {
  Found,         // path from start to goal
  Blocked,       // no path; `blockers` are movable bodies that explain it (empty: static world)
  InvalidStart,  // the start collides (`collisions`; movable bodies among them in `blockers`)
  InvalidGoal,   // the goal collides
  Timeout,       // the deadline passed first
};

struct JointResult {
  JointStatus status = JointStatus::Timeout;
  std::vector<Eigen::VectorXd> path;    // full configurations, start ... goal
  std::vector<BodyId> blockers;         // sorted movable bodies
  std::vector<std::string> collisions;  // InvalidStart / InvalidGoal: "a -- b"
  int planner_calls = 0;                // OMPL solve() calls for this query
  double planning_time_s = 0.0;
  std::string message;
};

struct CartesianOptions {
  double step_m = 0.005;            // spacing of the IK waypoints along the line
  double max_joint_step_rad = 0.1;  // continuity: largest change of a dof between waypoints
  double position_tolerance_m = 1e-4;
  double orientation_tolerance_rad = 1e-3;
  // Pairs allowed to touch during this move only (the grasped object and the fingers on the
  // approach, the object and its support on the retreat); restored afterwards.
  std::vector<std::pair<BodyId, BodyId>> allowed_pairs;
};

enum class CartesianStatus {
  Found,          // the tool followed the line, orientation fixed
  IkFailed,       // a waypoint has no IK solution near the previous one
  Discontinuous,  // consecutive waypoints need a joint jump above max_joint_step_rad
  Collision,      // a waypoint or the motion to it collides (`collisions`, `blockers`)
  Timeout,
};

struct CartesianResult {
  CartesianStatus status = CartesianStatus::Timeout;
  std::vector<Eigen::VectorXd> path;  // full configurations from q_start; up to the failure
  double fraction = 0.0;              // of the line achieved
  std::vector<BodyId> blockers;       // sorted movable bodies in collision
  std::vector<std::string> collisions;
  std::string message;
};

class JointMotionPlanner {
 public:
  // `dofs` empty: every dof that is not a planar base dof nor leads a coupled finger pair. The
  // planned dofs need finite limits. Allows the coupled finger pairs in the scene. The scene
  // must outlive the planner. Throws GeometryError on misuse.
  JointMotionPlanner(CollisionScene& scene, RobotId robot, std::vector<int> dofs,
                     JointPlannerOptions options);
  ~JointMotionPlanner();
  JointMotionPlanner(const JointMotionPlanner&) = delete;
  JointMotionPlanner& operator=(const JointMotionPlanner&) = delete;

  const std::vector<int>& dofs() const;
  const JointPlannerOptions& options() const;

  // Start and goal are full configurations that agree on the dofs not planned; both within the
  // limits (throws GeometryError otherwise).
  JointResult plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                   std::chrono::steady_clock::time_point deadline);

  // Collision-free at q (the scene's current movable bodies)? `collisions` receives "a -- b".
  bool isValid(const Eigen::VectorXd& q, std::vector<std::string>* collisions = nullptr);
  // Every checked state of the straight joint-space motion a -> b at step_rad.
  bool isMotionValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b);

  // Moves the tool frame from its pose at q_start by displacement_W (world frame), its
  // orientation fixed, through IK waypoints every step_m seeded by the previous one (only the
  // planned dofs change). Approach to a grasp: plan the retreat from it and reverse the path.
  CartesianResult planStraightLine(const ToolFrame& tool, const Eigen::VectorXd& q_start,
                                   const Vector3d& displacement_W, const CartesianOptions& options,
                                   std::chrono::steady_clock::time_point deadline);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Attaches `body` to `link` of `robot` at its current pose and allows it to touch that link and
// every link below it (the fingers that hold it).
void attachHeld(CollisionScene& scene, BodyId body, RobotId robot, int link);
// Detaches it and withdraws those allowances.
void detachHeld(CollisionScene& scene, BodyId body, RobotId robot, int link);

// Interpolation segments between a and b so that no dof changes by more than step (>= 1).
int jointSegmentsFor(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double step);

const char* toString(JointStatus status);
const char* toString(CartesianStatus status);

}  // namespace weave::geometry
