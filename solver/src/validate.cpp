#include "weave/solver/plan.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>

#include "weave/geometry/inverse_kinematics.h"
#include "weave/problem/problem_scene.h"
#include "weave/solver/symbolic_binding.h"

namespace weave {

namespace {

using geometry::BodyId;
using geometry::wrapAngle;

constexpr double kSameTolerance = 1e-6;  // m and rad: "the same" pose or base
constexpr double kReachTolerance_m = 1e-6;
constexpr double kFloorTolerance_m = 1e-9;
constexpr double kLimitTolerance = 1e-6;  // relative, on velocity and acceleration limits

std::string fmt(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}
std::string xyt(const Eigen::Vector3d& q) { return "(" + fmt(q.x(), 3) + ", " + fmt(q.y(), 3) + ", " + fmt(q.z(), 3) + ")"; }
std::string xyz(const Isometry3d& X) {
  const Eigen::Vector3d t = X.translation();
  return "(" + fmt(t.x(), 3) + ", " + fmt(t.y(), 3) + ", " + fmt(t.z(), 3) + ")";
}

double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::Quaterniond(a).angularDistance(Eigen::Quaterniond(b));
}
bool samePose(const Isometry3d& a, const Isometry3d& b) {
  return (a.translation() - b.translation()).norm() <= kSameTolerance &&
         rotationAngle(a.linear(), b.linear()) <= kSameTolerance;
}
// The same pose of an object of this shape: equal, or turned by one of the shape's own
// symmetries (a sphere any way, a cylinder about its axis, a box by a rotation that maps its
// axes onto axes of equal extent). A square box held from two sides differing by 90 degrees is
// the same physical state.
bool sameObjectPose(const geometry::Shape& shape, const Isometry3d& a, const Isometry3d& b) {
  if ((a.translation() - b.translation()).norm() > kSameTolerance) return false;
  if (rotationAngle(a.linear(), b.linear()) <= kSameTolerance) return true;
  const Eigen::Matrix3d R = a.linear().transpose() * b.linear();  // b's axes in a's frame
  if (std::holds_alternative<geometry::Sphere>(shape)) return true;
  if (std::holds_alternative<geometry::Cylinder>(shape)) return (R.col(2) - Eigen::Vector3d::UnitZ()).norm() <= kSameTolerance;
  if (const auto* box = std::get_if<geometry::Box>(&shape)) {
    for (int j = 0; j < 3; ++j) {
      int axis = -1;
      for (int i = 0; i < 3; ++i)
        if (std::abs(std::abs(R(i, j)) - 1.0) <= kSameTolerance) axis = i;
      if (axis < 0 || std::abs(box->size_m[axis] - box->size_m[j]) > 1e-9) return false;
    }
    return true;
  }
  return false;
}
bool sameBase(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a.head<2>() - b.head<2>()).norm() <= kSameTolerance && std::abs(wrapAngle(a.z() - b.z())) <= kSameTolerance;
}
bool finitePose(const Isometry3d& X) { return X.matrix().allFinite(); }

// A violation found while replaying: the message without the "action i (...)" prefix.
struct Violation {
  std::string message;
};

struct RobotState {
  geometry::RobotId id = -1;
  Eigen::VectorXd q;
  int held = -1;  // object index
  Isometry3d X_BO = Isometry3d::Identity();
  std::string grasp;
  // Pairs (carried body, robot link) this validator allowed while holding, to undo on release.
  std::vector<std::pair<BodyId, BodyId>> allowed_pairs;
};

class Validator {
 public:
  Validator(const Problem& problem, const ValidationOptions& options)
      : p_(problem), options_(options), ps_(buildScene(problem)) {
    for (std::size_t i = 0; i < p_.robots.size(); ++i) {
      RobotState r;
      r.id = ps_.robots[i];
      r.q = p_.robots[i].q_start;
      robots_.push_back(std::move(r));
    }
    for (const Object& o : p_.objects) poses_.push_back(o.X_WO_initial);
    try {
      binding_ = bindSymbolic(p_);
    } catch (const ProblemError& e) {
      binding_error_ = e.what();
    }
    for (const auto& f : binding_.layer.fluents) fluents_.push_back(f.initial);
    updateConditionalObstacles();
  }

  ValidationResult run(const Plan& plan) {
    if (!plan.problem.empty() && plan.problem != p_.name)
      return fail(-1, "the plan is for problem '" + plan.problem + "', not '" + p_.name + "'");
    if (!(options_.step_m > 0.0) || !(options_.step_rad > 0.0))
      return fail(-1, "validation steps must be positive");
    if (!binding_error_.empty()) return fail(-1, binding_error_);
    for (std::size_t i = 0; i < plan.actions.size(); ++i) {
      const PlanAction& a = plan.actions[i];
      if (a.type == ActionType::Symbolic) {
        if (std::optional<Violation> v = applySymbolic(a)) return fail(static_cast<int>(i), prefix(a, i) + v->message);
        continue;
      }
      if (std::optional<Violation> v = apply(a)) return fail(static_cast<int>(i), prefix(a, i) + v->message);
    }
    for (std::size_t r = 0; r < robots_.size(); ++r)
      if (robots_[r].held >= 0)
        return fail(-1, "plan ends holding " + p_.objects[robots_[r].held].name + " (robot " + p_.robots[r].name + ")");
    for (const Goal& g : p_.goals)
      if (std::optional<Violation> v = checkGoal(g)) return fail(-1, "goal not reached: " + v->message);
    ValidationResult ok;
    ok.ok = true;
    ok.message = "valid: " + std::to_string(plan.actions.size()) +
                 (plan.actions.size() == 1 ? " action" : " actions") + ", goals reached";
    return ok;
  }

 private:
  static ValidationResult fail(int action, std::string message) {
    ValidationResult r;
    r.ok = false;
    r.action = action;
    r.message = std::move(message);
    return r;
  }

  // Obstacles bound to fluents are in the scene exactly while their fluent says so.
  void updateConditionalObstacles() {
    for (const auto& c : binding_.layer.obstacles) ps_.scene.setEnabled(ps_.obstacle_bodies[c.obstacle], c.presentIn(fluents_));
  }

  // A PDDL action bound to geometry (docs/symbolic-actions.md): its robot stands at `base`, inside
  // every region of its robot-in preconditions; every object of an object-in precondition rests
  // in its region (not in a hand); with (holding r o), r holds o; its fluent preconditions hold.
  // Deletes, then adds; an obstacle that appears may not collide with anything.
  std::optional<Violation> applySymbolic(const PlanAction& a) {
    const placement_graph::BoundSymbolicAction* b = binding_.findAction(a.symbolic);
    if (!b) return Violation{"unknown symbolic action '" + a.symbolic + "' (not a ground action of the problem's PDDL domain)"};
    // (holding r o): its robot carries that object right now (between a pick and its place).
    const std::string held = b->held_object >= 0 ? p_.objects[b->held_object].name : std::string();
    if (b->held_object >= 0 && robots_[b->held_robot].held != b->held_object)
      return Violation{"precondition (holding " + p_.robots[b->held_robot].name + " " + held + ") does not hold: " +
                       p_.robots[b->held_robot].name +
                       (robots_[b->held_robot].held < 0 ? " holds nothing" : " holds " + p_.objects[robots_[b->held_robot].held].name)};
    if (!a.object.empty() && a.object != held)
      return Violation{"the plan says it holds '" + a.object + "' but " + a.symbolic +
                       (held.empty() ? " holds nothing" : " holds " + held)};
    if (b->robot >= 0) {
      const int r = robotIndex(a.robot);
      if (r != b->robot) return Violation{a.symbolic + " is done by " + p_.robots[b->robot].name + ", not by '" + a.robot + "'"};
      if (!sameBase(a.base, base(r))) return Violation{"the base is " + xyt(a.base) + " but the robot is at " + xyt(base(r))};
      for (int g : b->robot_regions)
        if (!pointInPolygon(base(r).head<2>(), p_.regions[g].polygon_W_m))
          return Violation{"robot " + a.robot + " at " + xyt(base(r)) + " is not in " + p_.regions[g].name};
    } else if (!a.robot.empty()) {
      return Violation{a.symbolic + " involves no robot, but the plan names '" + a.robot + "'"};
    }
    for (const auto& [o, g] : b->object_in)
      if (holderOf(o) >= 0 || !objectIn(p_, p_.objects[o], poses_[o], p_.regions[g].name))
        return Violation{p_.objects[o].name + " is not in " + p_.regions[g].name};
    for (const auto& v : b->action.preconditions)
      if (fluents_[v.fluent] != v.value)
        return Violation{"precondition " + std::string(v.value ? "" : "(not ") + binding_.layer.fluents[v.fluent].name +
                         (v.value ? "" : ")") + " does not hold"};
    std::vector<bool> before = fluents_;
    b->action.applyTo(fluents_);
    updateConditionalObstacles();
    for (const auto& c : binding_.layer.obstacles)
      if (c.presentIn(fluents_) && !c.presentIn(before))
        if (auto v = penetrates(ps_.obstacle_bodies[c.obstacle])) return Violation{"an obstacle appears: " + v->message};
    return std::nullopt;
  }

  static std::string prefix(const PlanAction& a, std::size_t i) {
    std::string s = "action " + std::to_string(i) + " (" + toString(a.type) + ", step " + std::to_string(a.step);
    if (a.type != ActionType::Transit && !a.object.empty()) s += ", " + a.object;
    return s + "): ";
  }

  int robotIndex(const std::string& name) const { return p_.robotIndex(name); }
  int objectIndex(const std::string& name) const { return p_.objectIndex(name); }
  int holderOf(int object) const {
    for (std::size_t r = 0; r < robots_.size(); ++r)
      if (robots_[r].held == object) return static_cast<int>(r);
    return -1;
  }

  Eigen::Vector3d base(int r) const { return robots_[r].q.head<3>(); }
  BodyId objectBody(int o) const { return ps_.object_bodies[o]; }
  const std::string& name(BodyId b) const { return ps_.scene.bodyName(b); }

  // Moves robot r's base (and what it carries) to q.
  void setBase(int r, const Eigen::Vector3d& q) {
    RobotState& s = robots_[r];
    s.q.head<3>() = q;
    ps_.scene.setRobotConfiguration(s.id, s.q);
    if (s.held >= 0) {
      poses_[s.held] = geometry::poseFromPlanar(q.x(), q.y(), q.z()) * s.X_BO;
      ps_.scene.setBodyPose(objectBody(s.held), poses_[s.held]);
    }
  }

  void hold(int r, int o, const Isometry3d& X_BO, const std::string& grasp) {
    RobotState& s = robots_[r];
    s.held = o;
    s.X_BO = X_BO;
    s.grasp = grasp;
    const BodyId carried = objectBody(o);
    for (BodyId link : ps_.scene.robotBodies(s.id)) {
      if (ps_.scene.isCollisionAllowed(carried, link)) continue;
      ps_.scene.allowCollision(carried, link);
      s.allowed_pairs.emplace_back(carried, link);
    }
    setBase(r, base(r));
  }

  void release(int r) {
    RobotState& s = robots_[r];
    for (const auto& [a, b] : s.allowed_pairs) ps_.scene.allowCollision(a, b, false);
    s.allowed_pairs.clear();
    s.held = -1;
    s.X_BO = Isometry3d::Identity();
    s.grasp.clear();
  }

  void setObjectPose(int o, const Isometry3d& X_WO) {
    poses_[o] = X_WO;
    ps_.scene.setBodyPose(objectBody(o), X_WO);
  }

  std::optional<Violation> outsideFloor(BodyId b) const {
    const geometry::Aabb box = ps_.scene.bodyBounds(b);
    if (box.min_m.x() < p_.floor_min_m.x() - kFloorTolerance_m || box.min_m.y() < p_.floor_min_m.y() - kFloorTolerance_m ||
        box.max_m.x() > p_.floor_max_m.x() + kFloorTolerance_m || box.max_m.y() > p_.floor_max_m.y() + kFloorTolerance_m)
      return Violation{"'" + name(b) + "' leaves the floor (x " + fmt(box.min_m.x(), 3) + ".." + fmt(box.max_m.x(), 3) +
                       ", y " + fmt(box.min_m.y(), 3) + ".." + fmt(box.max_m.y(), 3) + " m)"};
    return std::nullopt;
  }

  // Any FCL contact of `b` with a body it may collide with.
  std::optional<Violation> collides(BodyId b) const {
    for (const geometry::CollisionPair& c : ps_.scene.findCollisions(b)) {
      const BodyId other = c.a == b ? c.b : c.a;
      return Violation{"'" + name(b) + "' collides with '" + name(other) + "'"};
    }
    return std::nullopt;
  }

  // Contacts of `b` deeper than the resting tolerance.
  std::optional<Violation> penetrates(BodyId b) const {
    for (const geometry::CollisionPair& c : ps_.scene.findCollisions(b)) {
      const BodyId other = c.a == b ? c.b : c.a;
      const double d = ps_.scene.distance(b, other).distance_m;
      if (d < -kContactTolerance_m)
        return Violation{"'" + name(b) + "' penetrates '" + name(other) + "' by " + fmt(-d * 1000.0, 1) + " mm"};
    }
    return std::nullopt;
  }

  // Robot r (and its carried object) at its current base: inside the floor, collision-free.
  std::optional<Violation> robotState(int r) const {
    const RobotState& s = robots_[r];
    for (BodyId b : ps_.scene.robotBodies(s.id))
      if (auto v = outsideFloor(b)) return v;
    for (BodyId b : ps_.scene.robotBodies(s.id))
      if (auto v = collides(b)) return v;
    if (s.held >= 0) {
      if (auto v = outsideFloor(objectBody(s.held))) return Violation{"carried " + v->message};
      if (auto v = collides(objectBody(s.held))) return Violation{"carried " + v->message};
    }
    return std::nullopt;
  }

  // reach_m is how far beyond its footprint a footprint robot reaches, in the plane: the distance
  // is measured with the object moved vertically to the middle of the robot's height.
  std::optional<Violation> withinReach(int r, int o, const char* verb) {
    const std::vector<BodyId>& links = ps_.scene.robotBodies(robots_[r].id);
    const BodyId body = objectBody(o);
    const bool planar = p_.robots[r].kind == RobotKind::PlanarFootprint && !links.empty();
    if (planar) {
      const geometry::Aabb robot = ps_.scene.bodyBounds(links.front()), object = ps_.scene.bodyBounds(body);
      Isometry3d X = poses_[o];
      X.translation().z() += (robot.min_m.z() + robot.max_m.z()) / 2 - (object.min_m.z() + object.max_m.z()) / 2;
      ps_.scene.setBodyPose(body, X);
    }
    double d = std::numeric_limits<double>::infinity();
    for (BodyId b : links) d = std::min(d, ps_.scene.distance(b, body).distance_m);
    if (planar) ps_.scene.setBodyPose(body, poses_[o]);
    const double reach = p_.robots[r].reach_m;
    if (d > reach + kReachTolerance_m)
      return Violation{"out of reach: the robot is " + fmt(d, 3) + " m from " + p_.objects[o].name + " at " +
                       xyz(poses_[o]) + ", it reaches " + fmt(reach, 3) + " m to " + verb};
    return std::nullopt;
  }

  // Does object o rest at X_WO on the floor, a region or a container's inner bottom? With
  // `obstacle_tops`, also on the top of a static obstacle (its bounding box) under its center.
  bool rests(int o, const Isometry3d& X_WO, bool obstacle_tops = false) const {
    const double bottom = geometry::boundsOf(p_.objects[o].shape, X_WO).min_m.z();
    const Vector2d c = X_WO.translation().head<2>();
    if (std::abs(bottom) <= kRestTolerance_m) return true;
    for (const Region& g : p_.regions)
      if (std::abs(bottom - g.z_m) <= kRestTolerance_m && pointInPolygon(c, g.polygon_W_m)) return true;
    for (const Container& k : p_.containers)
      if (std::abs(bottom - k.innerBottomZ_m()) <= kRestTolerance_m && pointInPolygon(c, k.innerPolygon_W())) return true;
    if (obstacle_tops) {
      for (const Obstacle& ob : p_.obstacles) {
        const geometry::Aabb box = geometry::boundsOf(ob.shape, ob.X_WO);
        if (std::abs(bottom - box.max_m.z()) <= kRestTolerance_m && (c.array() >= box.min_m.head<2>().array()).all() &&
            (c.array() <= box.max_m.head<2>().array()).all())
          return true;
      }
    }
    return false;
  }

  // Object o put at X_WO: inside the floor, touching but not penetrating anything, resting.
  std::optional<Violation> objectAt(int o, const Isometry3d& X_WO) {
    setObjectPose(o, X_WO);
    if (auto v = outsideFloor(objectBody(o))) return v;
    if (auto v = penetrates(objectBody(o))) return v;
    if (!rests(o, X_WO))
      return Violation{p_.objects[o].name + " at " + xyz(X_WO) +
                       " does not rest on the floor, a region or a container (its bottom is at z = " +
                       fmt(geometry::boundsOf(p_.objects[o].shape, X_WO).min_m.z(), 3) + " m)"};
    return std::nullopt;
  }

  // Checks the motion of robot r along `path` at the validation resolution, and moves it there.
  std::optional<Violation> move(int r, const std::vector<Eigen::Vector3d>& path) {
    if (path.empty()) return Violation{"empty path"};
    for (std::size_t i = 0; i < path.size(); ++i)
      if (!path[i].allFinite()) return Violation{"path[" + std::to_string(i) + "] is not finite"};
    if (!sameBase(path.front(), base(r)))
      return Violation{"the path starts at " + xyt(path.front()) + " but the robot is at " + xyt(base(r))};
    setBase(r, path.front());
    if (auto v = robotState(r)) return Violation{"at waypoint 0, " + v->message};
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const Eigen::Vector3d& a = path[i];
      const Eigen::Vector3d& b = path[i + 1];
      const double dtheta = wrapAngle(b.z() - a.z());
      const double dist = (b.head<2>() - a.head<2>()).norm();
      const double n = std::max({1.0, std::ceil(dist / options_.step_m), std::ceil(std::abs(dtheta) / options_.step_rad)});
      const long long steps = static_cast<long long>(n);
      for (long long k = 1; k <= steps; ++k) {
        const double t = static_cast<double>(k) / n;
        Eigen::Vector3d q;
        q.head<2>() = a.head<2>() + t * (b.head<2>() - a.head<2>());
        q.z() = a.z() + t * dtheta;
        setBase(r, q);
        if (auto v = robotState(r)) {
          const std::string at = k == steps ? "at waypoint " + std::to_string(i + 1)
                                            : "at waypoint " + std::to_string(i) + " + " + fmt(t, 2) + " of the segment";
          return Violation{at + ", " + v->message};
        }
      }
    }
    setBase(r, path.back());
    return std::nullopt;
  }

  // ---- fixed-base arms: joint-space paths, the held object attached to the hand link (the
  // parent of the link named "*_grasptarget"; docs/arms.md) ----

  int handLink(int r) const { return geometry::handLinkOf(*p_.robots[r].model); }

  Isometry3d handPose(int r, const Eigen::VectorXd& q) const { return p_.robots[r].model->forwardKinematics(q)[handLink(r)]; }

  void setArm(int r, const Eigen::VectorXd& q) {
    RobotState& s = robots_[r];
    s.q = q;
    ps_.scene.setRobotConfiguration(s.id, q);
    if (s.held >= 0) setObjectPose(s.held, handPose(r, q) * s.X_BO);
  }

  std::optional<Violation> armConfig(int r, const Eigen::VectorXd& q, const std::string& what) const {
    const geometry::RobotModel& m = *p_.robots[r].model;
    if (q.size() != m.numDofs())
      return Violation{what + " has " + std::to_string(q.size()) + " joint values, the robot has " + std::to_string(m.numDofs())};
    if (!q.allFinite()) return Violation{what + " is not finite"};
    if (!m.withinLimits(q, 1e-6)) return Violation{what + " is outside the joint limits"};
    return std::nullopt;
  }

  std::optional<Violation> atArmConfig(int r, const PlanAction& a) const {
    if (a.joint_path.size() != 1) return Violation{"an arm's pick or place needs joint_path with its one configuration"};
    if (auto v = armConfig(r, a.joint_path[0], "joint_path[0]")) return v;
    const double d = (a.joint_path[0] - robots_[r].q).cwiseAbs().maxCoeff();
    if (d > kSameTolerance) return Violation{"the configuration is not where the arm is (" + fmt(d, 4) + " rad away)"};
    return std::nullopt;
  }

  // The hand at its configuration holds X_BO where the object is (IK tolerance: 1 mm, 0.005 rad).
  std::optional<Violation> handAt(int r, const Isometry3d& X_BO, const Isometry3d& X_WO) const {
    const Isometry3d X = handPose(r, robots_[r].q) * X_BO;
    const double dp = (X.translation() - X_WO.translation()).norm();
    const double da = rotationAngle(X.linear(), X_WO.linear());
    if (dp > 1e-3 || da > 5e-3)
      return Violation{"the hand holds X_BO at " + xyz(X) + ", " + fmt(dp * 1000, 1) + " mm and " + fmt(da, 4) +
                       " rad from X_WO " + xyz(X_WO)};
    return std::nullopt;
  }

  std::optional<Violation> moveArm(int r, const std::vector<Eigen::VectorXd>& path) {
    if (path.empty()) return Violation{"empty joint_path"};
    for (std::size_t i = 0; i < path.size(); ++i)
      if (auto v = armConfig(r, path[i], "joint_path[" + std::to_string(i) + "]")) return v;
    const double d0 = (path.front() - robots_[r].q).cwiseAbs().maxCoeff();
    if (d0 > kSameTolerance) return Violation{"the joint path starts " + fmt(d0, 4) + " rad from where the arm is"};
    setArm(r, path.front());
    if (auto v = robotState(r)) return Violation{"at waypoint 0, " + v->message};
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const Eigen::VectorXd& a = path[i];
      const Eigen::VectorXd& b = path[i + 1];
      const double n = std::max(1.0, std::ceil((b - a).cwiseAbs().maxCoeff() / options_.step_rad));
      const long long steps = static_cast<long long>(n);
      for (long long k = 1; k <= steps; ++k) {
        const double t = static_cast<double>(k) / n;
        setArm(r, a + t * (b - a));
        if (auto v = robotState(r))
          return Violation{"at waypoint " + std::to_string(i) + " + " + fmt(t, 2) + " of the segment, " + v->message};
      }
    }
    setArm(r, path.back());
    return std::nullopt;
  }

  // An arm motion's trajectory, if it has one: within the joints' velocity and acceleration
  // limits, from joint_path's first configuration to its last through every waypoint in order
  // (each sample on the straight joint-space segment it is in), so that moveArm covers it.
  std::optional<Violation> timedArm(int r, const PlanAction& a) const {
    const geometry::Trajectory& t = a.trajectory;
    if (t.q.empty()) return std::nullopt;
    const Robot& robot = p_.robots[r];
    const geometry::TimingLimits limits{robot.velocityLimits(), robot.accelerationLimits()};
    for (std::size_t k = 0; k < t.q.size(); ++k)
      if (t.q[k].size() != limits.max_velocity.size())
        return Violation{"trajectory sample " + std::to_string(k) + " has " + std::to_string(t.q[k].size()) +
                         " joint values, the robot has " + std::to_string(limits.max_velocity.size())};
    if (const std::string m = geometry::checkTrajectory(t, limits, kLimitTolerance); !m.empty())
      return Violation{"trajectory: " + m};
    const std::vector<Eigen::VectorXd>& path = a.joint_path;
    if (path.empty()) return Violation{"trajectory without a joint_path"};
    for (const Eigen::VectorXd& q : path)
      if (q.size() != limits.max_velocity.size()) return std::nullopt;  // moveArm names it
    auto on = [](const Eigen::VectorXd& q, const Eigen::VectorXd& w) { return (q - w).cwiseAbs().maxCoeff() <= kSameTolerance; };
    auto onSegment = [](const Eigen::VectorXd& q, const Eigen::VectorXd& u, const Eigen::VectorXd& v) {
      const Eigen::VectorXd d = v - u;
      if (d.squaredNorm() < 1e-18) return false;
      const double s = (q - u).dot(d) / d.squaredNorm();
      return s >= -1e-9 && s <= 1 + 1e-9 && (q - (u + s * d)).cwiseAbs().maxCoeff() <= kSameTolerance;
    };
    if (!on(t.q.front(), path.front())) return Violation{"trajectory does not start at joint_path's first configuration"};
    if (!on(t.q.back(), path.back())) return Violation{"trajectory does not end at joint_path's last configuration"};
    std::size_t w = 0;  // the sample is on segment w -> w + 1 (or at waypoint w)
    for (std::size_t k = 0; k < t.q.size(); ++k) {
      while (w + 1 < path.size() && on(t.q[k], path[w + 1])) ++w;
      if (on(t.q[k], path[w])) continue;
      if (w + 1 < path.size() && onSegment(t.q[k], path[w], path[w + 1])) continue;
      return Violation{"trajectory sample " + std::to_string(k) + " (t = " + fmt(t.t_s[k], 3) +
                       " s) is not on the joint path after waypoint " + std::to_string(w)};
    }
    if (w + 1 != path.size() && !(path.size() == 1 && w == 0))
      return Violation{"trajectory ends before joint_path's waypoint " + std::to_string(w + 1)};
    return std::nullopt;
  }

  bool restsOnObject(int o, const Isometry3d& X_WO) const {
    for (std::size_t o2 = 0; o2 < p_.objects.size(); ++o2)
      if (static_cast<int>(o2) != o && holderOf(static_cast<int>(o2)) < 0 &&
          objectOn(p_.objects[o], X_WO, p_.objects[o2], poses_[o2]))
        return true;
    return false;
  }

  std::optional<Violation> applyArm(int r, const PlanAction& a) {
    RobotState& s = robots_[r];
    if (arm_ready_.size() < robots_.size()) arm_ready_.resize(robots_.size(), 0);
    if (!arm_ready_[r]) {
      geometry::allowCoupledFingers(ps_.scene, s.id);
      arm_ready_[r] = 1;
    }
    int o = -1;
    if (a.type != ActionType::Transit) {
      o = objectIndex(a.object);
      if (o < 0) return Violation{"unknown object '" + a.object + "'"};
    }
    switch (a.type) {
      case ActionType::Transit:
        if (s.held >= 0) return Violation{"the robot holds " + p_.objects[s.held].name};
        if (auto v = timedArm(r, a)) return v;
        return moveArm(r, a.joint_path);
      case ActionType::Transfer:
        if (s.held != o) return Violation{"the robot does not hold " + p_.objects[o].name};
        if (!samePose(a.X_BO, s.X_BO)) return Violation{"X_BO " + xyz(a.X_BO) + " is not the carried pose of the pick"};
        if (auto v = timedArm(r, a)) return v;
        return moveArm(r, a.joint_path);
      case ActionType::Pick: {
        if (s.held >= 0) return Violation{"the robot holds " + p_.objects[s.held].name};
        if (const int h = holderOf(o); h >= 0) return Violation{p_.objects[o].name + " is held by " + p_.robots[h].name};
        if (!finitePose(a.X_WO) || !finitePose(a.X_BO)) return Violation{"X_WO or X_BO is not finite"};
        if (!samePose(a.X_WO, poses_[o]))
          return Violation{p_.objects[o].name + " is not at X_WO " + xyz(a.X_WO) + ": it is at " + xyz(poses_[o])};
        if (auto v = atArmConfig(r, a)) return v;
        if (auto v = handAt(r, a.X_BO, poses_[o])) return v;
        for (std::size_t o2 = 0; o2 < p_.objects.size(); ++o2)
          if (static_cast<int>(o2) != o && holderOf(static_cast<int>(o2)) < 0 &&
              objectOn(p_.objects[o2], poses_[o2], p_.objects[o], poses_[o]))
            return Violation{p_.objects[o2].name + " stands on " + p_.objects[o].name};
        hold(r, o, a.X_BO, a.grasp);
        setArm(r, s.q);
        if (auto v = collides(objectBody(o))) return Violation{"once held, " + v->message};
        return std::nullopt;
      }
      case ActionType::Place: {
        if (s.held != o) return Violation{"the robot does not hold " + p_.objects[o].name};
        if (!samePose(a.X_BO, s.X_BO)) return Violation{"X_BO " + xyz(a.X_BO) + " is not the carried pose of the pick"};
        if (!finitePose(a.X_WO)) return Violation{"X_WO is not finite"};
        if (auto v = atArmConfig(r, a)) return v;
        if (auto v = handAt(r, a.X_BO, a.X_WO)) return v;
        release(r);
        setObjectPose(o, a.X_WO);
        if (auto v = outsideFloor(objectBody(o))) return Violation{"placed at X_WO, " + v->message};
        if (auto v = penetrates(objectBody(o))) return Violation{"placed at X_WO, " + v->message};
        for (std::size_t o2 = 0; o2 < p_.objects.size(); ++o2)
          if (static_cast<int>(o2) != o && holderOf(static_cast<int>(o2)) < 0 &&
              objectOn(p_.objects[o], a.X_WO, p_.objects[o2], poses_[o2]) && !mayStandOn(p_.objects[o], p_.objects[o2]))
            return Violation{p_.objects[o].name + " may not stand on " + p_.objects[o2].name + " (its may_stand_on)"};
        if (!rests(o, a.X_WO) && !restsOnObject(o, a.X_WO))
          return Violation{p_.objects[o].name + " at " + xyz(a.X_WO) +
                           " does not rest on the floor, a region, a container or another object"};
        return std::nullopt;
      }
      case ActionType::Push: return Violation{"an arm does not push"};
      case ActionType::Handover: return Violation{"arms do not hand over yet"};
      case ActionType::Symbolic: break;  // replayed by run()
    }
    return Violation{"unknown action type"};
  }

  std::optional<Violation> apply(const PlanAction& a) {
    const int r = robotIndex(a.robot);
    if (r < 0) return Violation{"unknown robot '" + a.robot + "'"};
    const Robot& robot = p_.robots[r];
    // URDF arms, on a fixed or a planar base: joint paths over the full q (base dofs included).
    if (robot.model->baseType() != geometry::BaseType::Planar || robot.kind == RobotKind::Urdf) return applyArm(r, a);
    RobotState& s = robots_[r];
    int o = -1;
    if (a.type != ActionType::Transit) {
      o = objectIndex(a.object);
      if (o < 0) return Violation{"unknown object '" + a.object + "'"};
    }
    const auto needsEmptyHands = [&]() -> std::optional<Violation> {
      if (s.held >= 0) return Violation{"the robot holds " + p_.objects[s.held].name};
      return std::nullopt;
    };
    const auto atCurrentBase = [&]() -> std::optional<Violation> {
      if (!a.base.allFinite()) return Violation{"base is not finite"};
      if (!sameBase(a.base, base(r)))
        return Violation{"base " + xyt(a.base) + " is not where the robot is, " + xyt(base(r))};
      return std::nullopt;
    };
    const auto atCurrentPose = [&]() -> std::optional<Violation> {
      if (const int h = holderOf(o); h >= 0) return Violation{p_.objects[o].name + " is held by " + p_.robots[h].name};
      if (!finitePose(a.X_WO)) return Violation{"X_WO is not finite"};
      if (!samePose(a.X_WO, poses_[o]))
        return Violation{p_.objects[o].name + " is not at X_WO " + xyz(a.X_WO) + ": it is at " + xyz(poses_[o]) +
                         (a.X_WO.translation().isApprox(poses_[o].translation(), kSameTolerance) ? " (rotated)" : "")};
      return std::nullopt;
    };
    const auto holdsIt = [&]() -> std::optional<Violation> {
      if (s.held != o)
        return Violation{"the robot does not hold " + p_.objects[o].name +
                         (s.held >= 0 ? " (it holds " + p_.objects[s.held].name + ")" : "")};
      if (!samePose(a.X_BO, s.X_BO))
        return Violation{"X_BO " + xyz(a.X_BO) + " is not the carried pose of the pick, " + xyz(s.X_BO)};
      if (!a.grasp.empty() && !s.grasp.empty() && a.grasp != s.grasp)
        return Violation{"grasp '" + a.grasp + "' is not the grasp of the pick, '" + s.grasp + "'"};
      return std::nullopt;
    };

    switch (a.type) {
      case ActionType::Transit:
        if (auto v = needsEmptyHands()) return v;
        if (auto v = timed(r, a)) return v;
        return move(r, a.path);

      case ActionType::Transfer:
        if (auto v = holdsIt()) return v;
        if (auto v = timed(r, a)) return v;
        return move(r, a.path);

      case ActionType::Pick: {
        if (auto v = needsEmptyHands()) return v;
        if (auto v = atCurrentBase()) return v;
        if (auto v = atCurrentPose()) return v;
        const Object& obj = p_.objects[o];
        if (static_cast<int>(obj.hands) > robot.hands)
          return Violation{obj.name + " needs " + std::to_string(static_cast<int>(obj.hands)) + " hands, the robot has " +
                           std::to_string(robot.hands)};
        if (auto v = withinReach(r, o, "pick it")) return v;
        if (!finitePose(a.X_BO)) return Violation{"X_BO is not finite"};
        hold(r, o, a.X_BO, a.grasp);
        if (auto v = collides(objectBody(o))) return Violation{"once lifted to X_BO, " + v->message};
        return std::nullopt;
      }

      case ActionType::Place: {
        if (auto v = holdsIt()) return v;
        if (auto v = atCurrentBase()) return v;
        if (!finitePose(a.X_WO)) return Violation{"X_WO is not finite"};
        release(r);
        if (auto v = objectAt(o, a.X_WO)) return Violation{"placed at X_WO, " + v->message};
        if (auto v = withinReach(r, o, "place it")) return v;
        return std::nullopt;
      }

      case ActionType::Push: {
        if (auto v = needsEmptyHands()) return v;
        if (auto v = atCurrentBase()) return v;
        if (auto v = atCurrentPose()) return v;
        if (!finitePose(a.X_WO_to)) return Violation{"X_WO_to is not finite"};
        if (auto v = robotState(r)) return Violation{"at the push base, " + v->message};
        if (auto v = withinReach(r, o, "push it")) return v;
        return sweep(o, a.X_WO, a.X_WO_to);
      }

      case ActionType::Symbolic: return Violation{"a symbolic action is replayed apart"};  // run() does
      case ActionType::Handover: {
        // The taker (robot r) takes o from the giver: both stand where they are, the giver holds
        // o at X_WO, and the taker's grasp at its base puts o at the same pose (the grasps meet).
        const int gv = robotIndex(a.giver);
        if (gv < 0) return Violation{"unknown giver '" + a.giver + "'"};
        if (gv == r) return Violation{"robot '" + a.robot + "' hands " + p_.objects[o].name + " to itself"};
        if (robots_[gv].held != o) return Violation{"the giver " + a.giver + " does not hold " + p_.objects[o].name};
        if (auto v = needsEmptyHands()) return v;
        if (auto v = atCurrentBase()) return v;
        if (!finitePose(a.X_WO) || !finitePose(a.X_BO)) return Violation{"X_WO or X_BO is not finite"};
        if (!samePose(a.X_WO, poses_[o]))
          return Violation{p_.objects[o].name + " is not at X_WO " + xyz(a.X_WO) + ": the giver holds it at " + xyz(poses_[o])};
        const Isometry3d X_WO_taker = geometry::poseFromPlanar(a.base.x(), a.base.y(), a.base.z()) * a.X_BO;
        if (!sameObjectPose(p_.objects[o].shape, X_WO_taker, poses_[o]))
          return Violation{"the grasps do not meet: the taker's grasp holds " + p_.objects[o].name + " at " + xyz(X_WO_taker) +
                           ", the giver's at " + xyz(poses_[o])};
        const Object& obj = p_.objects[o];
        if (static_cast<int>(obj.hands) > robot.hands)
          return Violation{obj.name + " needs " + std::to_string(static_cast<int>(obj.hands)) + " hands, the taker has " +
                           std::to_string(robot.hands)};
        if (auto v = withinReach(r, o, "take it")) return v;
        release(gv);
        hold(r, o, a.X_BO, a.grasp);
        if (auto v = collides(objectBody(o))) return Violation{"once taken, " + v->message};
        if (auto v = robotState(gv)) return Violation{"the giver, " + v->message};
        return std::nullopt;
      }
    }
    return Violation{"unknown action type"};
  }

  // The trajectory of a motion, if it has one: within robot r's limits, and on the path from its
  // first waypoint to its last, passing every waypoint in order, so that the collision check of
  // the path (move) covers what is executed.
  std::optional<Violation> timed(int r, const PlanAction& a) const {
    const geometry::Trajectory& t = a.trajectory;
    if (t.q.empty()) return std::nullopt;
    const Robot& robot = p_.robots[r];
    const geometry::TimingLimits limits{robot.velocityLimits(), robot.accelerationLimits()};
    if (limits.max_velocity.size() != 3)
      return Violation{"trajectory: robot '" + robot.name + "' has " + std::to_string(limits.max_velocity.size()) +
                       " dofs; trajectories are validated for planar bases (3 dofs) only"};
    if (const std::string m = geometry::checkTrajectory(t, limits, kLimitTolerance); !m.empty())
      return Violation{"trajectory: " + m};
    if (a.path.empty()) return Violation{"trajectory without a path"};
    auto on = [&](const Eigen::VectorXd& q, const Eigen::Vector3d& w) { return sameBase(q, w); };
    if (!on(t.q.front(), a.path.front()))
      return Violation{"trajectory starts at " + xyt(t.q.front()) + ", not at the path's start " + xyt(a.path.front())};
    if (!on(t.q.back(), a.path.back()))
      return Violation{"trajectory ends at " + xyt(t.q.back()) + ", not at the path's end " + xyt(a.path.back())};
    // Walk the samples along the path's segments.
    std::size_t w = 0;  // the sample is on segment w -> w + 1 (or at waypoint w)
    for (std::size_t k = 0; k < t.q.size(); ++k) {
      const Eigen::Vector3d q = t.q[k];
      while (w + 1 < a.path.size() && on(q, a.path[w + 1])) ++w;
      if (on(q, a.path[w])) continue;
      if (w + 1 < a.path.size() && onSegment(q, a.path[w], a.path[w + 1])) continue;
      return Violation{"trajectory sample " + std::to_string(k) + " " + xyt(q) + " (t = " + fmt(t.t_s[k], 3) +
                       " s) is not on the path after waypoint " + std::to_string(w)};
    }
    if (w + 1 != a.path.size() && !(a.path.size() == 1 && w == 0))
      return Violation{"trajectory ends before the path's waypoint " + std::to_string(w + 1)};
    return std::nullopt;
  }

  // Is q on the straight motion a -> b (theta along the shorter arc), within kSameTolerance?
  static bool onSegment(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    const Eigen::Vector2d d = b.head<2>() - a.head<2>();
    const double dtheta = wrapAngle(b.z() - a.z());
    // The fraction s that fits best in (x, y, theta) together: a segment that mostly turns has
    // too little translation to measure s on.
    const Eigen::Vector3d ab(d.x(), d.y(), dtheta);
    const Eigen::Vector3d aq(q.x() - a.x(), q.y() - a.y(), wrapAngle(q.z() - a.z()));
    if (ab.squaredNorm() < 1e-18) return false;
    const double s = aq.dot(ab) / ab.squaredNorm();
    if (s < -1e-9 || s > 1 + 1e-9) return false;
    const Eigen::Vector2d p = a.head<2>() + s * d;
    return (q.head<2>() - p).norm() <= kSameTolerance && std::abs(wrapAngle(q.z() - (a.z() + s * dtheta))) <= kSameTolerance;
  }

  // Object o slid in a straight line (rotation slerped) from `from` to `to`.
  std::optional<Violation> sweep(int o, const Isometry3d& from, const Isometry3d& to) {
    const Eigen::Quaterniond qa(from.linear()), qb(to.linear());
    const double dist = (to.translation() - from.translation()).norm();
    const double angle = qa.angularDistance(qb);
    const double n = std::max({1.0, std::ceil(dist / options_.step_m), std::ceil(angle / options_.step_rad)});
    const long long steps = static_cast<long long>(n);
    for (long long k = 1; k <= steps; ++k) {
      const double t = static_cast<double>(k) / n;
      Isometry3d X = Isometry3d::Identity();
      X.linear() = qa.slerp(t, qb).toRotationMatrix();
      X.translation() = from.translation() + t * (to.translation() - from.translation());
      setObjectPose(o, X);
      const std::string at = k == steps ? "at X_WO_to " + xyz(to) : "at " + fmt(t, 2) + " of the push";
      if (auto v = outsideFloor(objectBody(o))) return Violation{at + ", " + v->message};
      if (auto v = penetrates(objectBody(o))) return Violation{at + ", " + v->message};
    }
    // Clutter may stand on furniture without a region: a push slides it along any support.
    if (!rests(o, to, /*obstacle_tops=*/true))
      return Violation{p_.objects[o].name + " pushed to " + xyz(to) +
                       " does not rest on the floor, an obstacle, a region or a container (its bottom is at z = " +
                       fmt(geometry::boundsOf(p_.objects[o].shape, to).min_m.z(), 3) + " m)"};
    return std::nullopt;
  }

  std::optional<Violation> checkGoal(const Goal& g) const {
    switch (g.kind) {
      case GoalKind::ObjectIn: {
        const int o = objectIndex(g.subject);
        if (o < 0) return Violation{"unknown object '" + g.subject + "'"};
        if (!objectIn(p_, p_.objects[o], poses_[o], g.target))
          return Violation{g.subject + " is not in " + g.target + " (it is at " + xyz(poses_[o]) + ")"};
        return std::nullopt;
      }
      case GoalKind::ObjectOn: {
        const int o = objectIndex(g.subject), b = objectIndex(g.target);
        if (o < 0 || b < 0) return Violation{"unknown object '" + (o < 0 ? g.subject : g.target) + "'"};
        if (!objectOn(p_.objects[o], poses_[o], p_.objects[b], poses_[b]))
          return Violation{g.subject + " is not on " + g.target + " (they are at " + xyz(poses_[o]) + " and " + xyz(poses_[b]) + ")"};
        return std::nullopt;
      }
      case GoalKind::RobotAt:
      case GoalKind::RobotIn: {
        const int r = robotIndex(g.subject);
        if (r < 0) return Violation{"unknown robot '" + g.subject + "'"};
        if (p_.robots[r].model->baseType() != geometry::BaseType::Planar)
          return Violation{"robot " + g.subject + " has a fixed base: its base goal cannot be checked"};
        const Eigen::Vector3d q = base(r);
        if (g.kind == GoalKind::RobotAt) {
          if ((q.head<2>() - g.pose_xyt.head<2>()).norm() > g.tolerance.x() ||
              std::abs(wrapAngle(q.z() - g.pose_xyt.z())) > g.tolerance.y())
            return Violation{"robot " + g.subject + " is at " + xyt(q) + ", not at " + xyt(g.pose_xyt) + " within " +
                             fmt(g.tolerance.x(), 3) + " m, " + fmt(g.tolerance.y(), 3) + " rad"};
          return std::nullopt;
        }
        const Region* region = p_.findRegion(g.target);
        if (!region) return Violation{"robot " + g.subject + " should be in '" + g.target + "', which is not a region"};
        if (!pointInPolygon(q.head<2>(), region->polygon_W_m))
          return Violation{"robot " + g.subject + " at " + xyt(q) + " is not in " + g.target};
        return std::nullopt;
      }
      case GoalKind::Fact:
        for (const FactGoal& fg : binding_.fact_goals) {
          if (&p_.goals[fg.goal] != &g) continue;
          const bool holds = fg.fluent < 0 ? fg.static_holds : fluents_[fg.fluent] == fg.value;
          if (!holds) return Violation{"fact goal " + g.fact + " does not hold"};
          return std::nullopt;
        }
        return Violation{"fact goal " + g.fact + " cannot be checked: the problem names no PDDL domain"};
    }
    return Violation{"unknown goal kind"};
  }

  const Problem& p_;
  ValidationOptions options_;
  ProblemScene ps_;
  SymbolicBinding binding_;
  std::string binding_error_;
  std::vector<bool> fluents_;  // of binding_.layer.fluents, in the current state
  std::vector<RobotState> robots_;
  std::vector<Isometry3d> poses_;  // current object poses (held objects: their carried pose)
  std::vector<char> arm_ready_;    // per robot: coupled fingers allowed (arms)
};

}  // namespace

ValidationResult validatePlan(const Problem& problem, const Plan& plan, const ValidationOptions& options) {
  Validator v(problem, options);
  ValidationResult r = v.run(plan);
  if (!r.ok || plan.schedule.empty()) return r;
  ValidationResult s = validateSchedule(problem, plan, options);  // validate_schedule.cpp
  if (s.ok) s.message = r.message + "; " + s.message;
  return s;
}

}  // namespace weave
