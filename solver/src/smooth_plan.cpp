// The last stage of solve(): smoothing and timing every motion of a plan (solver.h).
//
// The plan is replayed on the problem's collision scene (objects where the plan has them at that
// step; a carried object attached to the robot's base link), and each transit and transfer is
// smoothed against that scene with geometry::smoothPath, which certifies the clearance of its
// result and replays it at the validator's resolution before returning it. Then every motion is
// timed under the robot's velocity and acceleration limits, and validatePlan checks the whole
// plan; a smoothed motion it still rejects (the validator also requires the robot's bounding box
// to stay over the floor, which smoothing only re-checks) goes back to the planner's path.
#include <chrono>

#include "weave/geometry/planar_motion.h"
#include "weave/problem/problem_scene.h"
#include "weave/solver/solver.h"

namespace weave {
namespace {

using geometry::Clock;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

geometry::Path toPath(const std::vector<Eigen::Vector3d>& path) {
  geometry::Path out;
  for (const Eigen::Vector3d& q : path) out.push_back(q);
  return out;
}

std::vector<Eigen::Vector3d> fromPath(const geometry::Path& path) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::VectorXd& q : path) out.push_back(q.head<3>());
  return out;
}

int indexOf(const std::vector<Robot>& robots, const std::string& name) {
  for (std::size_t i = 0; i < robots.size(); ++i)
    if (robots[i].name == name) return static_cast<int>(i);
  return -1;
}
int indexOf(const std::vector<Object>& objects, const std::string& name) {
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == name) return static_cast<int>(i);
  return -1;
}

// Times action a along its path; fills the timing part of its statistics.
void timeAction(const Robot& robot, PlanAction& a, MotionSmoothing& m) {
  const geometry::TimingLimits limits{robot.velocityLimits().head<3>(), robot.accelerationLimits().head<3>()};
  // Unwrapped: theta moves along the shorter arc between waypoints, as the validator replays it.
  a.trajectory = geometry::timeParameterize(geometry::unwrapPath(toPath(a.path), {2}), limits);
  const geometry::TrajectoryStats ts = geometry::trajectoryStats(a.trajectory);
  m.duration_s = ts.duration_s;
  m.max_jerk = ts.max_jerk;
}

}  // namespace

geometry::SmoothingOptions defaultPlanarSmoothing() {
  geometry::SmoothingOptions o;
  o.dof_weights = Eigen::Vector3d(1.0, 1.0, 0.2);
  o.replay_step = Eigen::Vector3d(0.005, 0.005, 0.02);
  return o;
}

ValidationResult smoothAndTimePlan(const Problem& problem, Plan& plan, const SolverOptions& options,
                                   Clock::time_point deadline) {
  const Clock::time_point t0 = Clock::now();
  PlanStatistics& stats = plan.stats;
  stats.motions.clear();
  stats.ipopt_iterations = 0;
  stats.ipopt_time_s = 0.0;
  std::vector<std::vector<Eigen::Vector3d>> original(plan.actions.size());

  ProblemScene ps = buildScene(problem);
  std::vector<Isometry3d> X_WO;
  for (const Object& o : problem.objects) X_WO.push_back(o.X_WO_initial);
  for (std::size_t i = 0; i < plan.actions.size(); ++i) {
    PlanAction& a = plan.actions[i];
    const int o = a.type == ActionType::Transit ? -1 : indexOf(problem.objects, a.object);
    if (a.type == ActionType::Place && o >= 0) X_WO[o] = a.X_WO;
    if (a.type == ActionType::Push && o >= 0) X_WO[o] = a.X_WO_to;
    if (a.type != ActionType::Transit && a.type != ActionType::Transfer) continue;
    const int r = indexOf(problem.robots, a.robot);
    if (r < 0 || a.path.empty()) continue;  // the validator names it
    const Robot& robot = problem.robots[r];
    MotionSmoothing m;
    m.action = static_cast<int>(i);
    m.length_before_m = geometry::pathLength(a.path);
    original[i] = a.path;
    const Clock::time_point t_motion = Clock::now();
    const bool planar3 = robot.model->baseType() == geometry::BaseType::Planar && robot.model->numDofs() == 3;
    if (!options.smooth) {
      m.status = "skipped";
    } else if (!planar3) {
      m.status = "skipped";
      m.message = "only 3-dof planar bases are smoothed in plans";
    } else {
      const geometry::RobotId robot_id = ps.robots[r];
      geometry::CollisionScene& scene = ps.scene;
      for (std::size_t k = 0; k < X_WO.size(); ++k) scene.setBodyPose(ps.object_bodies[k], X_WO[k]);
      scene.setRobotConfiguration(robot_id, a.path.front());
      std::vector<std::pair<geometry::BodyId, int>> attached;
      std::vector<geometry::BodyId> allowed;
      const geometry::BodyId base_body = scene.robotBodies(robot_id).front();
      const int base_link = scene.linkOf(base_body);
      if (a.type == ActionType::Transfer && o >= 0) {
        const geometry::BodyId body = ps.object_bodies[o];
        const Eigen::Vector3d& q = a.path.front();
        scene.setBodyPose(body, geometry::poseFromPlanar(q.x(), q.y(), q.z()) * a.X_BO);
        scene.attach(body, robot_id, base_link);
        for (geometry::BodyId link : scene.robotBodies(robot_id))
          if (!scene.isCollisionAllowed(body, link)) {
            scene.allowCollision(body, link);
            allowed.push_back(link);
          }
        attached.emplace_back(body, base_link);
      }
      {
        geometry::SceneClearance clearance(scene, robot_id, attached);
        clearance.setFloorBounds(problem.floor_min_m, problem.floor_max_m);
        const geometry::Path path = geometry::unwrapPath(toPath(a.path), {2});
        const geometry::SmoothingResult s = geometry::smoothPath(clearance, path, options.smoothing, deadline);
        m.status = toString(s.status);
        m.message = s.message;
        m.min_clearance_m = s.min_clearance_m;
        m.ipopt_iterations = s.ipopt_iterations;
        m.ipopt_time_s = s.ipopt_time_s;
        if (s.status != geometry::SmoothingStatus::Original) a.path = fromPath(s.path);
      }
      for (const auto& [body, link] : attached) {
        scene.detach(body);
        for (geometry::BodyId l : allowed) scene.allowCollision(body, l, false);
      }
    }
    timeAction(robot, a, m);
    a.cost = geometry::pathLength(a.path);
    m.length_after_m = a.cost;
    m.time_s = secondsSince(t_motion);
    stats.ipopt_iterations += m.ipopt_iterations;
    stats.ipopt_time_s += m.ipopt_time_s;
    stats.motions.push_back(m);
  }

  stats.smoothing_time_s = secondsSince(t0);  // the validation below is not smoothing
  ValidationResult v = validatePlan(problem, plan);
  // A rejected smoothed motion goes back to the planner's path (at most once each).
  while (!v.ok && v.action >= 0 && !original[v.action].empty() && original[v.action] != plan.actions[v.action].path) {
    PlanAction& a = plan.actions[v.action];
    for (MotionSmoothing& m : stats.motions)
      if (m.action == v.action) {
        m.message = "smoothed path rejected by the validator (" + v.message + "); the planner's path is kept";
        m.status = "original";
        a.path = original[v.action];
        a.cost = geometry::pathLength(a.path);
        m.length_after_m = a.cost;
        m.min_clearance_m = 0.0;
        timeAction(problem.robots[indexOf(problem.robots, a.robot)], a, m);
      }
    v = validatePlan(problem, plan);
  }
  return v;
}

}  // namespace weave
