// Motion planning for planar mobile bases (SE(2)) among static obstacles and movable bodies,
// with OMPL behind this interface and FCL validity checking.
//
// The planner owns a CollisionScene built from the static world (obstacles, container walls),
// one body per candidate blocker (an object at one of its placements: "placement bodies", all
// disabled until a query makes them active), the robot's footprint, and optionally a carried body
// attached to the base at X_BO (object pose in the base frame).
//
// A query plans from q_start to q_goal (x_m, y_m, theta_rad) with a given set of placement
// bodies present. When no path is found it explains the failure: the smallest set of present
// placement bodies it could find that still blocks the motion (empty when the static world alone
// blocks it), so the caller can learn "these placements block this motion".
//
// Valid means a clearance margin: a state is valid when the robot and the carried body keep a
// signed distance of at least step_m/2 + r_max*step_rad/2 (r_max: the farthest robot or carried
// point from the base's z axis; about 1 cm at the defaults) from every present body, their
// AABBs stay that far inside the floor bounds and the base origin is on the floor. A motion is
// valid when its states at step_m / step_rad are; then every state in between is collision-free,
// at any finer resolution. Start and goal poses closer than the margin to something are
// InvalidStart / InvalidGoal.
// Not thread-safe: the const queries reuse the planner's internal collision scene.
//
//   PlanarMotionPlanner planner(world_geometries, floor_min, floor_max, robot_footprint, 0.58,
//                               options);
//   int cube_at_p3 = planner.addPlacementBody("cube2@p3", {{Box{{.12, .12, .12}}}}, X_WO);
//   PlanarQuery query{q_start, q_goal, /*present=*/{cube_at_p3}, /*carried=*/std::nullopt};
//   PlanarResult r = planner.plan(query, deadline);
//   if (r.status == PlanarStatus::Blocked) learn(r.blockers);
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "weave/geometry/pose.h"
#include "weave/geometry/robot_model.h"
#include "weave/geometry/shape.h"

namespace weave::geometry {

using Clock = std::chrono::steady_clock;

// A planar base configuration: x_m, y_m, theta_rad.
using PlanarConfig = Eigen::Vector3d;

struct PlanarPlannerOptions {
  std::uint32_t seed = 1;
  // Collision checking resolution along a motion: translation step and rotation step.
  double step_m = 0.01;
  double step_rad = 0.05;
  // RRTConnect iteration budget per attempt (deterministic, unlike a time budget).
  int max_iterations = 5000;
  // Weight of rotation in the SE(2) distance (meters per radian).
  double rotation_weight_m = 0.2;
  bool shortcut = true;  // deterministic shortcutting of found paths
};

struct CarriedBody {
  int carried_id = -1;  // from addCarriedBody
  Isometry3d X_BO = Isometry3d::Identity();  // carried body pose in the robot base frame
};

struct PlanarQuery {
  PlanarConfig start = PlanarConfig::Zero();
  PlanarConfig goal = PlanarConfig::Zero();
  std::vector<int> present;  // placement bodies in the scene for this query
  std::optional<CarriedBody> carried;
};

enum class PlanarStatus {
  Found,         // path from start to goal
  Blocked,       // no path; `blockers` present placement bodies explain it (empty: static world)
  InvalidStart,  // the start collides (with `blockers` or the static world)
  InvalidGoal,   // the goal collides
  Timeout,       // the deadline passed first
};

struct PlanarResult {
  PlanarStatus status = PlanarStatus::Timeout;
  std::vector<PlanarConfig> path;  // start ... goal, every segment valid at the resolution
  std::vector<int> blockers;       // sorted placement body ids
  int planner_calls = 0;           // OMPL solve() calls made for this query
  double planning_time_s = 0.0;
};

class PlanarMotionPlanner {
 public:
  // `world` are static bodies, each a list of geometries at a world pose. The robot is the
  // footprint extruded from z = 0 to height_m; it must stay inside the floor bounds.
  PlanarMotionPlanner(const std::vector<std::pair<std::vector<Geometry>, Isometry3d>>& world,
                      const Vector2d& floor_min_m, const Vector2d& floor_max_m,
                      const Footprint& footprint, double height_m, PlanarPlannerOptions options);
  ~PlanarMotionPlanner();
  PlanarMotionPlanner(const PlanarMotionPlanner&) = delete;
  PlanarMotionPlanner& operator=(const PlanarMotionPlanner&) = delete;

  int addPlacementBody(const std::string& name, std::vector<Geometry> geometries, const Isometry3d& X_WO);
  int addCarriedBody(const std::string& name, std::vector<Geometry> geometries);

  // Is the robot (with `carried`) at q free of the static world, of the present placement bodies,
  // and inside the floor, with the margin? `colliding` (optional) receives the present bodies
  // closer than the margin.
  bool isValid(const PlanarConfig& q, const std::vector<int>& present,
               const std::optional<CarriedBody>& carried, std::vector<int>* colliding = nullptr) const;
  // Same, for every interpolated state of the straight motion a -> b at the options' resolution.
  bool isMotionValid(const PlanarConfig& a, const PlanarConfig& b, const std::vector<int>& present,
                     const std::optional<CarriedBody>& carried) const;
  // Placement bodies (among `candidates`) that the robot comes closer to than the margin at any
  // checked state along `path` (those that would make it invalid).
  std::vector<int> bodiesAlong(const std::vector<PlanarConfig>& path, const std::vector<int>& candidates,
                               const std::optional<CarriedBody>& carried) const;

  PlanarResult plan(const PlanarQuery& query, Clock::time_point deadline);

  const PlanarPlannerOptions& options() const { return options_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  PlanarPlannerOptions options_;
};

// Linear interpolation in SE(2), theta along the shorter arc.
PlanarConfig interpolate(const PlanarConfig& a, const PlanarConfig& b, double t);
// Number of interpolation segments needed between a and b at the given resolution (>= 1).
int segmentsFor(const PlanarConfig& a, const PlanarConfig& b, double step_m, double step_rad);
double pathLength(const std::vector<PlanarConfig>& path, double rotation_weight_m = 0.0);

}  // namespace weave::geometry
