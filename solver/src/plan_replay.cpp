// PlanReplay and straightToolSegments (plan_replay.h).
#include "weave/solver/plan_replay.h"

#include "weave/geometry/inverse_kinematics.h"
#include "weave/geometry/joint_motion.h"
#include "weave/geometry/planar_motion.h"

namespace weave {
namespace {

// The straight tool moves: IK holds the orientation to 1e-3 rad and the position to 0.1 mm
// (joint_motion.h, CartesianOptions).
constexpr double kLineOrientation_rad = 5e-3;
constexpr double kLineOffset_m = 5e-4;

}  // namespace

bool isArmRobot(const Robot& robot) { return !robot.model->footprint().has_value(); }

PlanReplay::PlanReplay(const Problem& p) {
  try {
    binding = bindSymbolic(p);
  } catch (const ProblemError&) {
    // solve() bound it already; a failure here leaves every obstacle present, the validator names it
  }
  for (const auto& f : binding.layer.fluents) fluents.push_back(f.initial);
  for (const Robot& r : p.robots) {
    q.push_back(r.q_start);
    held.push_back(-1);
    X_HO.push_back(Isometry3d::Identity());
  }
  for (const Object& o : p.objects) X_WO.push_back(o.X_WO_initial);
}

Isometry3d PlanReplay::holdingFrame(const Problem& p, int r) const {
  const Robot& robot = p.robots[r];
  if (isArmRobot(robot)) return robot.model->forwardKinematics(q[r])[geometry::handLinkOf(*robot.model)];
  return geometry::poseFromPlanar(q[r][0], q[r][1], q[r][2]);
}

void PlanReplay::apply(const Problem& p, const PlanAction& a) {
  const int r = p.robotIndex(a.robot);
  const int o = a.object.empty() ? -1 : p.objectIndex(a.object);
  if (a.type == ActionType::Symbolic) {  // deletes, then adds, as the validator replays it
    if (const placement_graph::BoundSymbolicAction* b = binding.findAction(a.symbolic)) {
      b->action.applyTo(fluents);
    }
    return;
  }
  if (r < 0) return;
  const bool arm = isArmRobot(p.robots[r]);
  switch (a.type) {
    case ActionType::Transit:
    case ActionType::Transfer:
      if (arm && !a.joint_path.empty() && a.joint_path.back().size() == q[r].size()) q[r] = a.joint_path.back();
      if (!arm && !a.path.empty() && q[r].size() >= 3) q[r].head<3>() = a.path.back();
      break;
    case ActionType::Pick:
      if (arm && a.joint_path.size() == 1 && a.joint_path[0].size() == q[r].size()) q[r] = a.joint_path[0];
      if (o >= 0) {
        held[r] = o;
        X_HO[r] = a.X_BO;
      }
      break;
    case ActionType::Place:
      if (arm && a.joint_path.size() == 1 && a.joint_path[0].size() == q[r].size()) q[r] = a.joint_path[0];
      if (o >= 0) X_WO[o] = a.X_WO;
      if (held[r] == o) held[r] = -1;
      break;
    case ActionType::Push:
      if (o >= 0) X_WO[o] = a.X_WO_to;
      break;
    case ActionType::Handover:
      for (std::size_t g = 0; g < held.size(); ++g)
        if (held[g] == o) held[g] = -1;
      if (o >= 0) {
        X_WO[o] = a.X_WO;
        held[r] = o;
        X_HO[r] = a.X_BO;
      }
      break;
    default: break;
  }
}

void PlanReplay::pose(const Problem& p, ProblemScene& ps) const {
  for (std::size_t r = 0; r < q.size(); ++r) ps.scene.setRobotConfiguration(ps.robots[r], q[r]);
  std::vector<Isometry3d> X = X_WO;
  for (std::size_t r = 0; r < held.size(); ++r)
    if (held[r] >= 0) X[held[r]] = holdingFrame(p, static_cast<int>(r)) * X_HO[r];
  for (std::size_t k = 0; k < X.size(); ++k) ps.scene.setBodyPose(ps.object_bodies[k], X[k]);
  for (const placement_graph::ConditionalObstacle& c : binding.layer.obstacles)
    ps.scene.setEnabled(ps.obstacle_bodies[c.obstacle], c.presentIn(fluents));
}


int straightToolSegments(const geometry::RobotModel& m, int link, const std::vector<Eigen::VectorXd>& path) {
  if (path.size() < 3) return 0;
  const Isometry3d X0 = m.forwardKinematics(path[0])[link];
  const Isometry3d X1 = m.forwardKinematics(path[1])[link];
  const Vector3d d1 = X1.translation() - X0.translation();
  if (d1.norm() < 1e-4) return 0;
  const Vector3d u = d1.normalized();
  const Eigen::Quaterniond r0(X0.linear());
  double along = 0.0;
  int last = 0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Isometry3d X = m.forwardKinematics(path[k])[link];
    const Vector3d p = X.translation() - X0.translation();
    const double s = p.dot(u);
    if (r0.angularDistance(Eigen::Quaterniond(X.linear())) > kLineOrientation_rad) break;
    if ((p - s * u).norm() > kLineOffset_m || s < along - kLineOffset_m) break;
    along = s;
    last = static_cast<int>(k);
  }
  return last >= 2 ? last : 0;
}

}  // namespace weave
