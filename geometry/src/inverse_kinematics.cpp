// solveIk on NLopt 2.7 (C++ API, LD_SLSQP). Every NLopt type stays in this file.
//
// Gradients. With J = pointJacobian(q, link, p_WT) = [J_w; J_v], the position term
// |p - p*|^2 has gradient 2 J_v^T (p - p*). A column r = R(q) e of the tool's rotation moves as
// dr = (J_w dq) x r, and (r - r*) . (w x r) = w . (r x (r - r*)) = -w . (r x r*), so |r - r*|^2
// has gradient -2 J_w^T (r x r*).
//
// Determinism: random starts come from std::mt19937 seeded with options.seed, converted to
// doubles by hand (std::uniform_real_distribution differs between standard libraries); NLopt's
// SLSQP is deterministic; the budget is a number of evaluations.
#include "weave/geometry/inverse_kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <set>
#include <sstream>

namespace weave::geometry {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

double uniform01(std::mt19937& rng) { return (static_cast<double>(rng()) + 0.5) / 4294967296.0; }

struct Objective {
  const RobotModel* robot = nullptr;
  ToolFrame tool;
  Vector3d p_target = Vector3d::Zero();
  Eigen::Matrix3d R_target = Eigen::Matrix3d::Identity();
  IkOrientation orientation = IkOrientation::Full;
  Vector3d axis_T = Vector3d::UnitZ();
  double w2 = 0.0;
  std::vector<int> dofs;
  Eigen::VectorXd q;  // full configuration, the dofs not solved for at their seed values
  Clock::time_point deadline;
  bool timed_out = false;

  void set(const std::vector<double>& x) {
    for (size_t i = 0; i < dofs.size(); ++i) q[dofs[i]] = x[i];
  }

  double value(const std::vector<double>& x, std::vector<double>& grad) {
    if (Clock::now() >= deadline) {
      timed_out = true;
      throw nlopt::forced_stop();
    }
    set(x);
    const Isometry3d X_WT = robot->forwardKinematics(q)[tool.link] * tool.X_LT;
    const Vector3d p = X_WT.translation();
    const Eigen::Matrix3d R = X_WT.linear();
    const Vector3d e_p = p - p_target;
    double f = e_p.squaredNorm();
    const bool want_grad = !grad.empty();
    Eigen::VectorXd g;
    Eigen::Matrix<double, 6, Eigen::Dynamic> J;
    if (want_grad) {
      J = robot->pointJacobian(q, tool.link, p);
      g = 2.0 * J.bottomRows<3>().transpose() * e_p;
    }
    auto column = [&](const Vector3d& r, const Vector3d& r_star) {
      f += w2 * (r - r_star).squaredNorm();
      if (want_grad) g -= 2.0 * w2 * J.topRows<3>().transpose() * r.cross(r_star);
    };
    if (orientation == IkOrientation::Full) {
      for (int i = 0; i < 3; ++i) column(R.col(i), R_target.col(i));
    } else if (orientation == IkOrientation::FreeAxis) {
      column(R * axis_T, R_target * axis_T);
    }
    if (want_grad)
      for (size_t i = 0; i < dofs.size(); ++i) grad[i] = g[dofs[i]];
    return f;
  }

  // Position error (m) and orientation error (rad) at the current q.
  std::pair<double, double> errors() const {
    const Isometry3d X_WT = robot->forwardKinematics(q)[tool.link] * tool.X_LT;
    const double e_p = (X_WT.translation() - p_target).norm();
    double e_r = 0.0;
    if (orientation == IkOrientation::Full) {
      e_r = Eigen::AngleAxisd(X_WT.linear().transpose() * R_target).angle();
    } else if (orientation == IkOrientation::FreeAxis) {
      const Vector3d u = X_WT.linear() * axis_T, u_star = R_target * axis_T;
      e_r = std::atan2(u.cross(u_star).norm(), u.dot(u_star));
    }
    return {e_p, e_r};
  }
};

double objectiveThunk(const std::vector<double>& x, std::vector<double>& grad, void* data) {
  return static_cast<Objective*>(data)->value(x, grad);
}

struct AttemptResult {
  Eigen::VectorXd q;
  double e_p = kInf, e_r = kInf;
  bool converged = false;
};

std::string formatQ(const RobotModel& robot, const std::vector<int>& dofs,
                    const Eigen::VectorXd& q) {
  std::ostringstream out;
  out.precision(3);
  for (size_t i = 0; i < dofs.size(); ++i)
    out << (i ? ", " : "") << robot.dofNames()[dofs[i]] << " = " << q[dofs[i]];
  return out.str();
}

// An upper bound on the distance from the first moving joint of the chain to the tool point
// (fixed bases): for revolute joints the distance between consecutive joint origins is constant;
// prismatic joints add their range. Returns {origin in the world, bound}, bound = inf if unknown.
std::pair<Vector3d, double> reachBound(const RobotModel& robot, const ToolFrame& tool) {
  std::vector<int> chain;  // joints from the tool link up to the root
  for (int link = tool.link; robot.links()[link].parent_joint >= 0;)
    link = robot.joints()[chain.emplace_back(robot.links()[link].parent_joint)].parent_link;
  std::reverse(chain.begin(), chain.end());
  const auto first = std::find_if(chain.begin(), chain.end(), [&](int j) {
    return robot.joints()[j].type != JointType::Fixed;
  });
  if (robot.baseType() != BaseType::Fixed || first == chain.end()) return {Vector3d::Zero(), kInf};
  const Joint& j0 = robot.joints()[*first];
  const Eigen::VectorXd q0 = robot.neutralConfiguration();
  const Vector3d origin_W = (robot.forwardKinematics(q0)[j0.parent_link] * j0.X_PJ).translation();
  double bound = tool.X_LT.translation().norm();
  for (auto it = first; it != chain.end(); ++it) {
    const Joint& j = robot.joints()[*it];
    if (it != first) bound += j.X_PJ.translation().norm();
    if (j.type == JointType::Prismatic) bound += std::max(std::abs(j.lower), std::abs(j.upper));
  }
  return {origin_W, bound};
}

}  // namespace

const char* toString(IkStatus status) {
  switch (status) {
    case IkStatus::Solved:
      return "solved";
    case IkStatus::Unreachable:
      return "unreachable";
    case IkStatus::JointLimits:
      return "joint limits";
    case IkStatus::OnlyColliding:
      return "only colliding solutions";
    case IkStatus::Timeout:
      return "timeout";
  }
  return "?";
}

ToolFrame graspToolFrame(const RobotModel& robot) {
  const std::string suffix = "_grasptarget";
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const std::string& n = robot.links()[l].name;
    if (n.size() >= suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      return {static_cast<int>(l), Isometry3d::Identity()};
  }
  return {static_cast<int>(robot.links().size()) - 1, Isometry3d::Identity()};
}

int handLinkOf(const RobotModel& robot) {
  const int tool = graspToolFrame(robot).link;
  const int joint = robot.links()[tool].parent_joint;
  return joint >= 0 ? robot.joints()[joint].parent_link : tool;
}

Isometry3d toolPose(const RobotModel& robot, const ToolFrame& tool, const Eigen::VectorXd& q) {
  if (tool.link < 0 || tool.link >= static_cast<int>(robot.links().size()))
    throw GeometryError("toolPose: robot '" + robot.name() + "' has no link " +
                        std::to_string(tool.link));
  return robot.forwardKinematics(q)[tool.link] * tool.X_LT;
}

std::vector<int> chainDofs(const RobotModel& robot, int link) {
  if (link < 0 || link >= static_cast<int>(robot.links().size()))
    throw GeometryError("chainDofs: robot '" + robot.name() + "' has no link " +
                        std::to_string(link));
  std::set<int> dofs;
  if (robot.baseType() == BaseType::Planar) dofs.insert({0, 1, 2});
  for (int l = link; robot.links()[l].parent_joint >= 0;) {
    const Joint& j = robot.joints()[robot.links()[l].parent_joint];
    if (j.dof >= 0) dofs.insert(j.dof);
    if (j.mimic_dof >= 0) dofs.insert(j.mimic_dof);
    l = j.parent_link;
  }
  return {dofs.begin(), dofs.end()};
}

std::vector<std::pair<int, int>> coupledFingerPairs(const RobotModel& robot) {
  std::vector<std::pair<int, int>> pairs;
  for (const Joint& mimic : robot.joints()) {
    if (mimic.mimic_dof < 0) continue;
    for (const Joint& leader : robot.joints()) {
      if (leader.dof != mimic.mimic_dof || leader.parent_link != mimic.parent_link) continue;
      pairs.emplace_back(std::min(leader.child_link, mimic.child_link),
                         std::max(leader.child_link, mimic.child_link));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

void allowCoupledFingers(CollisionScene& scene, RobotId robot) {
  const std::vector<BodyId>& bodies = scene.robotBodies(robot);
  auto bodyOfLink = [&](int link) {
    for (BodyId b : bodies)
      if (scene.linkOf(b) == link) return b;
    return -1;
  };
  for (const auto& [a, b] : coupledFingerPairs(scene.robotModel(robot))) {
    const BodyId ba = bodyOfLink(a), bb = bodyOfLink(b);
    if (ba >= 0 && bb >= 0) scene.allowCollision(ba, bb);
  }
}

IkCollisionCheck sceneCollisionCheck(CollisionScene& scene, RobotId robot) {
  allowCoupledFingers(scene, robot);
  return [&scene, robot](const Eigen::VectorXd& q) {
    scene.setRobotConfiguration(robot, q);
    std::vector<BodyId> mine = scene.robotBodies(robot);
    for (BodyId b = 0; b < scene.numBodies(); ++b)
      if (scene.isAttached(b)) mine.push_back(b);
    std::set<std::pair<BodyId, BodyId>> found;
    for (BodyId b : mine)
      for (const CollisionPair& c : scene.findCollisions(b)) found.insert({c.a, c.b});
    std::vector<std::string> names;
    for (const auto& [a, b] : found)
      names.push_back(scene.bodyName(a) + " -- " + scene.bodyName(b));
    return names;
  };
}

IkResult solveIk(const RobotModel& robot, const ToolFrame& tool, const Isometry3d& X_WT,
                 const Eigen::VectorXd& q_seed, const IkOptions& options,
                 Clock::time_point deadline, const IkCollisionCheck& collision_check) {
  const int n = robot.numDofs();
  if (tool.link < 0 || tool.link >= static_cast<int>(robot.links().size()))
    throw GeometryError("solveIk: robot '" + robot.name() + "' has no link " +
                        std::to_string(tool.link));
  if (q_seed.size() != n || !q_seed.allFinite())
    throw GeometryError("solveIk: the seed must have " + std::to_string(n) +
                        " finite entries (robot '" + robot.name() + "'), got " +
                        std::to_string(q_seed.size()));
  if (!X_WT.matrix().allFinite() || !tool.X_LT.matrix().allFinite())
    throw GeometryError("solveIk: the target and the tool frame must be finite");
  if (!(options.position_tolerance_m > 0.0) || !(options.orientation_tolerance_rad > 0.0) ||
      !(options.orientation_weight_m > 0.0))
    throw GeometryError("solveIk: tolerances and the orientation weight must be positive");
  if (options.attempts <= 0 || options.max_evaluations <= 0)
    throw GeometryError("solveIk: attempts and max_evaluations must be positive");
  if (options.orientation == IkOrientation::FreeAxis && !(options.free_axis_T.norm() > 1e-12))
    throw GeometryError("solveIk: the free axis must not be zero");

  std::vector<int> dofs = options.dofs.empty() ? chainDofs(robot, tool.link) : options.dofs;
  std::sort(dofs.begin(), dofs.end());
  dofs.erase(std::unique(dofs.begin(), dofs.end()), dofs.end());
  for (int d : dofs)
    if (d < 0 || d >= n)
      throw GeometryError("solveIk: robot '" + robot.name() + "' has no dof " + std::to_string(d));
  if (dofs.empty())
    throw GeometryError("solveIk: no degree of freedom moves link '" +
                        robot.links()[tool.link].name + "'");

  Objective obj;
  obj.robot = &robot;
  obj.tool = tool;
  obj.p_target = X_WT.translation();
  obj.R_target = X_WT.linear();
  obj.orientation = options.orientation;
  obj.axis_T = options.free_axis_T.normalized();
  obj.w2 = options.orientation_weight_m * options.orientation_weight_m;
  obj.dofs = dofs;
  obj.q = q_seed;
  obj.deadline = deadline;

  IkResult result;
  result.q = q_seed;
  auto finish = [&](IkStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    return result;
  };
  if (Clock::now() >= deadline) return finish(IkStatus::Timeout, "deadline passed before IK");

  std::ostringstream where;
  where.precision(3);
  where << "target (" << obj.p_target.x() << ", " << obj.p_target.y() << ", " << obj.p_target.z()
        << ") for link '" << robot.links()[tool.link].name << "'";

  const auto [origin_W, bound] = reachBound(robot, tool);
  if (options.dofs.empty() && std::isfinite(bound) && (obj.p_target - origin_W).norm() > bound) {
    std::ostringstream m;
    m.precision(3);
    m << "unreachable: " << where.str() << " is " << (obj.p_target - origin_W).norm()
      << " m from the first joint, the chain reaches at most " << bound << " m";
    result.position_error_m = (obj.p_target - origin_W).norm() - bound;
    return finish(IkStatus::Unreachable, m.str());
  }

  const int m = static_cast<int>(dofs.size());
  std::vector<double> lo(m), hi(m);
  for (int i = 0; i < m; ++i) {
    lo[i] = robot.lowerLimits()[dofs[i]];
    hi[i] = robot.upperLimits()[dofs[i]];
    if (!std::isfinite(lo[i])) lo[i] = -HUGE_VAL;
    if (!std::isfinite(hi[i])) hi[i] = HUGE_VAL;
  }
  const double rot_scale =
      options.orientation == IkOrientation::None
          ? kInf
          : obj.w2 * options.orientation_tolerance_rad * options.orientation_tolerance_rad;
  const double stopval =
      0.25 * std::min(options.position_tolerance_m * options.position_tolerance_m, rot_scale);

  std::mt19937 rng(options.seed);
  auto start = [&](int attempt) {
    std::vector<double> x(m);
    Vector2d base_xy = Vector2d::Zero();  // planar bases: uniform in the disk around the target
    if (attempt > 0 && robot.baseType() == BaseType::Planar) {
      const double angle = 2.0 * M_PI * uniform01(rng);
      const double r = options.base_sampling_radius_m * std::sqrt(uniform01(rng));
      base_xy = obj.p_target.head<2>() + r * Vector2d(std::cos(angle), std::sin(angle));
    }
    for (int i = 0; i < m; ++i) {
      const int d = dofs[i];
      double v = q_seed[d];
      if (attempt > 0) {
        const double u = uniform01(rng);
        if (robot.baseType() == BaseType::Planar && (d == 0 || d == 1)) {
          v = base_xy[d];
        } else if (std::isfinite(lo[i]) && std::isfinite(hi[i])) {
          v = lo[i] + u * (hi[i] - lo[i]);
        } else {
          v = -M_PI + 2.0 * M_PI * u;
        }
      }
      x[i] = std::clamp(v, lo[i], hi[i]);
    }
    return x;
  };

  // One local optimization from x0, with or without the joint limits.
  auto optimize = [&](std::vector<double> x, bool limits) {
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(m));
    if (limits) {
      opt.set_lower_bounds(lo);
      opt.set_upper_bounds(hi);
    }
    opt.set_min_objective(objectiveThunk, &obj);
    opt.set_stopval(stopval);
    opt.set_maxeval(options.max_evaluations);
    opt.set_ftol_abs(1e-16);
    opt.set_xtol_rel(1e-12);
    double f = 0.0;
    try {
      opt.optimize(x, f);
    } catch (const nlopt::forced_stop&) {
    } catch (const std::runtime_error&) {
      // roundoff-limited or a failed line search: x holds the last point, judged below.
    } catch (const std::invalid_argument&) {
    }
    AttemptResult a;
    if (limits)
      for (int i = 0; i < m; ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
    obj.set(x);
    a.q = obj.q;
    std::tie(a.e_p, a.e_r) = obj.errors();
    a.converged =
        a.e_p <= options.position_tolerance_m &&
        (options.orientation == IkOrientation::None || a.e_r <= options.orientation_tolerance_rad);
    return a;
  };

  AttemptResult best, first_colliding;
  std::vector<std::string> first_collisions;
  auto closer = [&](const AttemptResult& a, const AttemptResult& b) {
    return a.e_p + options.orientation_weight_m * (std::isfinite(a.e_r) ? a.e_r : 0.0) <
           b.e_p + options.orientation_weight_m * (std::isfinite(b.e_r) ? b.e_r : 0.0);
  };
  std::vector<std::vector<double>> starts;
  for (int k = 0; k < options.attempts; ++k) {
    starts.push_back(start(k));
    const AttemptResult a = optimize(starts.back(), true);
    if (obj.timed_out) break;
    ++result.attempts;
    if (!a.converged) {
      if (!best.q.size() || closer(a, best)) best = a;
      continue;
    }
    std::vector<std::string> hits =
        collision_check ? collision_check(a.q) : std::vector<std::string>{};
    if (hits.empty()) {
      result.q = a.q;
      result.position_error_m = a.e_p;
      result.orientation_error_rad = a.e_r;
      std::ostringstream msg;
      msg.precision(3);
      msg << "solved " << where.str() << " in " << result.attempts << " attempt(s)";
      return finish(IkStatus::Solved, msg.str());
    }
    if (result.colliding_solutions++ == 0) {
      first_colliding = a;
      first_collisions = std::move(hits);
    }
  }

  if (result.colliding_solutions > 0) {
    result.q = first_colliding.q;
    result.position_error_m = first_colliding.e_p;
    result.orientation_error_rad = first_colliding.e_r;
    result.collisions = first_collisions;
    std::string msg = "only colliding solutions for " + where.str() + ": " +
                      std::to_string(result.colliding_solutions) + " found, the first collides: ";
    for (size_t i = 0; i < first_collisions.size(); ++i)
      msg += (i ? ", " : "") + first_collisions[i];
    if (obj.timed_out)
      msg +=
          " (the deadline cut the search after " + std::to_string(result.attempts) + " attempt(s))";
    return finish(IkStatus::OnlyColliding, msg);
  }
  if (obj.timed_out) {
    if (best.q.size()) result.q = best.q;
    return finish(IkStatus::Timeout, "deadline passed during IK for " + where.str() + " after " +
                                         std::to_string(result.attempts) + " attempt(s)");
  }
  if (best.q.size()) {
    result.q = best.q;
    result.position_error_m = best.e_p;
    result.orientation_error_rad = best.e_r;
  }

  // Without limits: does the target need joints outside them? Same starts, a few of them.
  const int unlimited = std::min<int>(static_cast<int>(starts.size()), 5);
  for (int k = 0; k < unlimited; ++k) {
    const AttemptResult a = optimize(starts[k], false);
    if (obj.timed_out)
      return finish(IkStatus::Timeout, "deadline passed during IK for " + where.str());
    if (!a.converged) continue;
    std::vector<int> outside;
    for (int d : dofs)
      if (a.q[d] < robot.lowerLimits()[d] - 1e-9 || a.q[d] > robot.upperLimits()[d] + 1e-9)
        outside.push_back(d);
    if (outside.empty()) continue;  // within the limits after all: says nothing about them
    std::ostringstream msg;
    msg.precision(4);
    msg << "joint limits: " << where.str() << " is reached only outside the limits (";
    for (size_t i = 0; i < outside.size(); ++i) {
      const int d = outside[i];
      msg << (i ? ", " : "") << robot.dofNames()[d] << " = " << a.q[d] << " not in ["
          << robot.lowerLimits()[d] << ", " << robot.upperLimits()[d] << "]";
    }
    msg << ")";
    return finish(IkStatus::JointLimits, msg.str());
  }
  std::ostringstream msg;
  msg.precision(3);
  msg << "unreachable: " << where.str() << ": no attempt of " << result.attempts
      << " converged; the closest is " << result.position_error_m << " m and "
      << result.orientation_error_rad << " rad away (" << formatQ(robot, dofs, result.q) << ")";
  return finish(IkStatus::Unreachable, msg.str());
}

}  // namespace weave::geometry
