// validateSchedule (plan.h): the plan's timed schedule replayed with all robots at once.
//
// The replay is independent of the scheduler (schedule.cpp only calls it). Time is split at
// every action's start and end and at every trajectory sample; between two such breakpoints each
// moving robot moves linearly, and the interval is sampled so that no robot moves more than
// step_m in x, y or step_rad in theta between checked states. At each sample the bodies that
// changed since the previous one are checked: a moving robot's links and its carried object
// must touch nothing (no tolerance), an object put down must not penetrate anything deeper than
// kContactTolerance_m (resting contact), as in validatePlan.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>

#include "weave/problem/problem_scene.h"
#include "weave/solver/plan.h"
#include "weave/solver/symbolic_binding.h"

namespace weave {
namespace {

using geometry::BodyId;
using geometry::wrapAngle;

constexpr double kTimeTolerance_s = 1e-6;

std::string fmt(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

bool isMotion(ActionType t) { return t == ActionType::Transit || t == ActionType::Transfer; }

std::string describe(const PlanAction& a, std::size_t i) {
  std::string s = "action " + std::to_string(i) + " (" + toString(a.type) + ", step " + std::to_string(a.step);
  if (a.type != ActionType::Transit && !a.object.empty()) s += ", " + a.object;
  return s + ")";
}

// The state of a timed motion at tau seconds from its start (theta along the shorter arc).
Eigen::Vector3d trajectoryAt(const geometry::Trajectory& t, double tau) {
  if (tau <= t.t_s.front()) return t.q.front().head<3>();
  if (tau >= t.t_s.back()) return t.q.back().head<3>();
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(t.t_s.begin(), t.t_s.end(), tau) - t.t_s.begin()) - 1;
  const double s = (tau - t.t_s[k]) / (t.t_s[k + 1] - t.t_s[k]);
  const Eigen::Vector3d a = t.q[k].head<3>(), b = t.q[k + 1].head<3>();
  Eigen::Vector3d q;
  q.head<2>() = a.head<2>() + s * (b.head<2>() - a.head<2>());
  q.z() = a.z() + s * wrapAngle(b.z() - a.z());
  return q;
}

Isometry3d interpolatePose(const Isometry3d& from, const Isometry3d& to, double s) {
  Isometry3d X = Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(from.linear()).slerp(s, Eigen::Quaterniond(to.linear())).toRotationMatrix();
  X.translation() = from.translation() + s * (to.translation() - from.translation());
  return X;
}

class ScheduleReplay {
 public:
  ScheduleReplay(const Problem& problem, const Plan& plan, const ValidationOptions& options)
      : p_(problem), plan_(plan), s_(plan.schedule), options_(options) {}

  ValidationResult run() {
    if (auto r = checkShape()) return *r;
    if (auto r = checkDependencies()) return *r;
    return replay();
  }

 private:
  static ValidationResult fail(int action, std::string message) {
    ValidationResult r;
    r.action = action;
    r.message = std::move(message);
    return r;
  }
  double end(std::size_t i) const { return s_.start_s[i] + s_.duration_s[i]; }

  int robotIndex(const std::string& name) const { return p_.robotIndex(name); }
  int objectIndex(const std::string& name) const { return p_.objectIndex(name); }

  std::optional<ValidationResult> checkShape() {
    const std::size_t n = plan_.actions.size();
    if (s_.start_s.size() != n || s_.duration_s.size() != n)
      return fail(-1, "schedule: " + std::to_string(s_.start_s.size()) + " start times and " +
                          std::to_string(s_.duration_s.size()) + " durations for " + std::to_string(n) + " actions");
    double makespan = 0.0, sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const PlanAction& a = plan_.actions[i];
      const std::string what = "schedule: " + describe(a, i) + ": ";
      if (!std::isfinite(s_.start_s[i]) || s_.start_s[i] < 0.0)
        return fail(static_cast<int>(i), what + "start " + fmt(s_.start_s[i], 3) + " s must be a finite time >= 0");
      if (!std::isfinite(s_.duration_s[i]) || s_.duration_s[i] < 0.0)
        return fail(static_cast<int>(i), what + "duration " + fmt(s_.duration_s[i], 3) + " s must be finite and >= 0");
      const int r = robotIndex(a.robot);
      if (a.type == ActionType::Symbolic && a.robot.empty()) {
        // a PDDL action of no robot
      } else if (r < 0) {
        return fail(static_cast<int>(i), what + "unknown robot '" + a.robot + "'");
      } else if (p_.robots[r].model->baseType() != geometry::BaseType::Planar)
        return fail(static_cast<int>(i), what + "schedules are validated for planar bases only");
      if (a.type == ActionType::Handover && robotIndex(a.giver) < 0)
        return fail(static_cast<int>(i), what + "unknown giver '" + a.giver + "'");
      if (a.type != ActionType::Transit && a.type != ActionType::Symbolic && objectIndex(a.object) < 0)
        return fail(static_cast<int>(i), what + "unknown object '" + a.object + "'");
      if (isMotion(a.type)) {
        if (a.trajectory.q.empty() || a.trajectory.t_s.size() != a.trajectory.q.size())
          return fail(static_cast<int>(i), what + "a scheduled motion needs its trajectory");
        if (std::abs(s_.duration_s[i] - a.trajectory.duration_s()) > kTimeTolerance_s)
          return fail(static_cast<int>(i), what + "duration " + fmt(s_.duration_s[i], 3) + " s is not its trajectory's, " +
                                               fmt(a.trajectory.duration_s(), 3) + " s");
      }
      makespan = std::max(makespan, end(i));
      sum += s_.duration_s[i];
    }
    if (std::abs(makespan - s_.makespan_s) > kTimeTolerance_s * (1.0 + makespan))
      return fail(-1, "schedule: makespan " + fmt(s_.makespan_s, 3) + " s, but the last action ends at " + fmt(makespan, 3) + " s");
    if (std::abs(sum - s_.sequential_s) > kTimeTolerance_s * (1.0 + sum))
      return fail(-1, "schedule: sequential duration " + fmt(s_.sequential_s, 3) + " s, but the durations add up to " +
                          fmt(sum, 3) + " s");
    return std::nullopt;
  }

  // An action never starts before an earlier one it depends on has ended: the same robot (as
  // robot or giver) or the same object; a PDDL action (symbolic) depends on everything before it
  // and everything after depends on it (its facts and the obstacles bound to them).
  std::optional<ValidationResult> checkDependencies() const {
    for (std::size_t i = 0; i < plan_.actions.size(); ++i) {
      const PlanAction& a = plan_.actions[i];
      for (std::size_t j = 0; j < i; ++j) {
        const PlanAction& b = plan_.actions[j];
        std::string why;
        for (const std::string* ra : {&a.robot, &a.giver})
          for (const std::string* rb : {&b.robot, &b.giver})
            if (why.empty() && !ra->empty() && *ra == *rb) why = "the same robot " + *ra;
        if (why.empty() && (a.type == ActionType::Symbolic || b.type == ActionType::Symbolic))
          why = "a symbolic action";
        if (why.empty() && a.type != ActionType::Transit && b.type != ActionType::Transit && a.object == b.object)
          why = "the same object " + a.object;
        if (why.empty() || s_.start_s[i] >= end(j) - kTimeTolerance_s) continue;
        return fail(static_cast<int>(i), "schedule: " + describe(a, i) + " starts at " + fmt(s_.start_s[i], 3) +
                                             " s, before " + describe(b, j) + " ends at " + fmt(end(j), 3) +
                                             " s, which it depends on (" + why + ")");
      }
    }
    return std::nullopt;
  }

  // ---- the timed replay ----

  struct RobotState {
    Eigen::Vector3d q = Eigen::Vector3d::Zero();
    int held = -1;
    Isometry3d X_BO = Isometry3d::Identity();
    std::vector<std::pair<BodyId, BodyId>> allowed;
    int action = -1;  // the action it is in (or last was in)
  };

  void hold(int r, int o, const Isometry3d& X_BO) {
    RobotState& s = robots_[r];
    s.held = o;
    s.X_BO = X_BO;
    const BodyId carried = ps_->object_bodies[o];
    for (BodyId link : ps_->scene.robotBodies(ps_->robots[r])) {
      if (ps_->scene.isCollisionAllowed(carried, link)) continue;
      ps_->scene.allowCollision(carried, link);
      s.allowed.emplace_back(carried, link);
    }
  }
  void release(int r) {
    RobotState& s = robots_[r];
    for (const auto& [a, b] : s.allowed) ps_->scene.allowCollision(a, b, false);
    s.allowed.clear();
    s.held = -1;
  }

  // The state at time t: effects of the actions ended by t (in order of their ends), robots on
  // their trajectories, pushed objects sliding.
  void advance(double t) {
    while (next_effect_ < effects_.size() && end(effects_[next_effect_]) <= t + 1e-12) {
      const std::size_t i = effects_[next_effect_++];
      const PlanAction& a = plan_.actions[i];
      if (a.type == ActionType::Symbolic) {
        applySymbolic(a);
        continue;
      }
      const int r = robotIndex(a.robot);
      const int o = a.type == ActionType::Transit ? -1 : objectIndex(a.object);
      robots_[r].action = static_cast<int>(i);
      switch (a.type) {
        case ActionType::Transit:
        case ActionType::Transfer: robots_[r].q = a.trajectory.q.back().head<3>(); break;
        case ActionType::Pick:
          hold(r, o, a.X_BO);
          put_down_[o] = 0;
          changed_object_[o] = static_cast<int>(i);
          break;
        case ActionType::Place:
          if (robots_[r].held == o) release(r);
          X_WO_[o] = a.X_WO;
          put_down_[o] = 1;
          changed_object_[o] = static_cast<int>(i);
          break;
        case ActionType::Push:
          X_WO_[o] = a.X_WO_to;
          put_down_[o] = 1;
          changed_object_[o] = static_cast<int>(i);
          break;
        case ActionType::Handover: {
          const int g = robotIndex(a.giver);
          if (robots_[g].held == o) release(g);
          hold(r, o, a.X_BO);
          put_down_[o] = 0;
          changed_object_[o] = static_cast<int>(i);
          break;
        }
        case ActionType::Symbolic: break;
      }
    }
    for (std::size_t i : active(t)) {
      const PlanAction& a = plan_.actions[i];
      if (a.type == ActionType::Symbolic) continue;
      const int r = robotIndex(a.robot);
      robots_[r].action = static_cast<int>(i);
      if (isMotion(a.type)) {
        robots_[r].q = trajectoryAt(a.trajectory, t - s_.start_s[i]);
      } else if (a.type == ActionType::Push && s_.duration_s[i] > 0.0) {
        const int o = objectIndex(a.object);
        X_WO_[o] = interpolatePose(a.X_WO, a.X_WO_to, (t - s_.start_s[i]) / s_.duration_s[i]);
        put_down_[o] = 1;
        changed_object_[o] = static_cast<int>(i);
      }
    }
    for (std::size_t r = 0; r < robots_.size(); ++r) {
      const Eigen::Vector3d& q = robots_[r].q;
      Eigen::VectorXd full = ps_->scene.robotConfiguration(ps_->robots[r]);
      full.head<3>() = q;
      ps_->scene.setRobotConfiguration(ps_->robots[r], full);
      if (robots_[r].held >= 0) X_WO_[robots_[r].held] = geometry::poseFromPlanar(q.x(), q.y(), q.z()) * robots_[r].X_BO;
    }
    for (std::size_t o = 0; o < X_WO_.size(); ++o) ps_->scene.setBodyPose(ps_->object_bodies[o], X_WO_[o]);
  }

  // A PDDL action's effects on the obstacles bound to its facts (validatePlan checked the rest).
  void applySymbolic(const PlanAction& a) {
    const placement_graph::BoundSymbolicAction* b = binding_.findAction(a.symbolic);
    if (!b) return;
    b->action.applyTo(fluents_);
    updateObstacles();
  }
  void updateObstacles() {
    for (const auto& c : binding_.layer.obstacles) ps_->scene.setEnabled(ps_->obstacle_bodies[c.obstacle], c.presentIn(fluents_));
  }

  // Actions under way at t (started, not yet ended), in plan order.
  std::vector<std::size_t> active(double t) const {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < plan_.actions.size(); ++i)
      if (s_.start_s[i] <= t && t < end(i)) out.push_back(i);
    return out;
  }

  std::optional<std::string> outsideFloor(BodyId b) const {
    const geometry::Aabb box = ps_->scene.bodyBounds(b);
    constexpr double tol = 1e-9;
    if (box.min_m.x() < p_.floor_min_m.x() - tol || box.min_m.y() < p_.floor_min_m.y() - tol ||
        box.max_m.x() > p_.floor_max_m.x() + tol || box.max_m.y() > p_.floor_max_m.y() + tol)
      return "'" + ps_->scene.bodyName(b) + "' leaves the floor";
    return std::nullopt;
  }
  std::optional<std::string> collides(BodyId b) const {
    for (const geometry::CollisionPair& c : ps_->scene.findCollisions(b)) {
      const BodyId other = c.a == b ? c.b : c.a;
      return "'" + ps_->scene.bodyName(b) + "' collides with '" + ps_->scene.bodyName(other) + "'";
    }
    return std::nullopt;
  }
  std::optional<std::string> penetrates(BodyId b) const {
    for (const geometry::CollisionPair& c : ps_->scene.findCollisions(b)) {
      const BodyId other = c.a == b ? c.b : c.a;
      const double d = ps_->scene.distance(b, other).distance_m;
      if (d < -kContactTolerance_m)
        return "'" + ps_->scene.bodyName(b) + "' penetrates '" + ps_->scene.bodyName(other) + "' by " + fmt(-d * 1000.0, 1) + " mm";
    }
    return std::nullopt;
  }

  // Checks every body that changed since the previous sample (previous robot bases, put-down or
  // re-held objects); updates what "previous" is.
  std::optional<ValidationResult> check(double t, bool checking) {
    std::optional<ValidationResult> out;
    auto violation = [&](int action, const std::string& m) {
      if (!out) {
        const std::string who = action >= 0 ? describe(plan_.actions[action], action) : std::string("the initial state");
        out = fail(action, "schedule: at t = " + fmt(t, 3) + " s, " + who + ": " + m);
      }
    };
    for (std::size_t r = 0; r < robots_.size() && checking && !out; ++r) {
      RobotState& s = robots_[r];
      const bool moved = (s.q - last_q_[r]).cwiseAbs().maxCoeff() > 1e-12;
      const bool regrasped = s.held >= 0 && changed_object_[s.held] >= 0;
      if (!moved && !regrasped) continue;
      if (moved) {
        for (BodyId b : ps_->scene.robotBodies(ps_->robots[r]))
          if (auto v = outsideFloor(b)) violation(s.action, *v);
        for (BodyId b : ps_->scene.robotBodies(ps_->robots[r]))
          if (auto v = collides(b)) violation(s.action, *v);
      }
      if (s.held >= 0) {
        const BodyId b = ps_->object_bodies[s.held];
        if (auto v = outsideFloor(b)) violation(s.action, "carried " + *v);
        if (auto v = collides(b)) violation(s.action, "carried " + *v);
      }
    }
    for (std::size_t o = 0; o < X_WO_.size() && checking && !out; ++o) {
      if (changed_object_[o] < 0 || !put_down_[o]) continue;
      const BodyId b = ps_->object_bodies[o];
      if (auto v = outsideFloor(b)) violation(changed_object_[o], *v);
      if (auto v = penetrates(b)) violation(changed_object_[o], *v);
    }
    for (std::size_t r = 0; r < robots_.size(); ++r) last_q_[r] = robots_[r].q;
    std::fill(changed_object_.begin(), changed_object_.end(), -1);
    return out;
  }

  ValidationResult replay() {
    ProblemScene ps = buildScene(p_);
    ps_ = &ps;
    try {
      binding_ = bindSymbolic(p_);
    } catch (const ProblemError& e) {
      return fail(-1, e.what());
    }
    fluents_.clear();
    for (const auto& f : binding_.layer.fluents) fluents_.push_back(f.initial);
    updateObstacles();
    robots_.assign(p_.robots.size(), RobotState{});
    last_q_.clear();
    for (std::size_t r = 0; r < p_.robots.size(); ++r) {
      robots_[r].q = p_.robots[r].q_start.head<3>();
      last_q_.push_back(robots_[r].q);
    }
    X_WO_.clear();
    for (const Object& o : p_.objects) X_WO_.push_back(o.X_WO_initial);
    put_down_.assign(p_.objects.size(), 0);
    changed_object_.assign(p_.objects.size(), -1);
    effects_.clear();
    for (std::size_t i = 0; i < plan_.actions.size(); ++i) effects_.push_back(i);
    std::stable_sort(effects_.begin(), effects_.end(), [&](std::size_t a, std::size_t b) { return end(a) < end(b); });
    next_effect_ = 0;

    std::vector<double> times{0.0};
    for (std::size_t i = 0; i < plan_.actions.size(); ++i) {
      times.push_back(s_.start_s[i]);
      times.push_back(end(i));
      if (isMotion(plan_.actions[i].type))
        for (double tk : plan_.actions[i].trajectory.t_s) times.push_back(s_.start_s[i] + std::min(tk, s_.duration_s[i]));
    }
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end(), [](double a, double b) { return b - a <= 1e-12; }), times.end());

    const double from = options_.check_from_s;
    advance(0.0);
    check(0.0, false);
    std::size_t samples = 0;
    for (std::size_t k = 0; k + 1 < times.size(); ++k) {
      const double ta = times[k], tb = times[k + 1];
      if (tb < from - kTimeTolerance_s) {  // before the window: replayed, not checked
        advance(tb);
        check(tb, false);
        continue;
      }
      // Samples so that no robot (or pushed object) moves more than a step between two of them.
      double n = 1.0;
      for (std::size_t i : active(0.5 * (ta + tb))) {
        const PlanAction& a = plan_.actions[i];
        if (isMotion(a.type)) {
          const Eigen::Vector3d qa = trajectoryAt(a.trajectory, ta - s_.start_s[i]);
          const Eigen::Vector3d qb = trajectoryAt(a.trajectory, tb - s_.start_s[i]);
          n = std::max({n, std::ceil((qb.head<2>() - qa.head<2>()).norm() / options_.step_m),
                        std::ceil(std::abs(wrapAngle(qb.z() - qa.z())) / options_.step_rad)});
        } else if (a.type == ActionType::Push && s_.duration_s[i] > 0.0) {
          const double share = (tb - ta) / s_.duration_s[i];
          const double dist = (a.X_WO_to.translation() - a.X_WO.translation()).norm() * share;
          const double angle =
              Eigen::Quaterniond(a.X_WO.linear()).angularDistance(Eigen::Quaterniond(a.X_WO_to.linear())) * share;
          n = std::max({n, std::ceil(dist / options_.step_m), std::ceil(angle / options_.step_rad)});
        }
      }
      const long long steps = static_cast<long long>(n);
      for (long long j = 1; j <= steps; ++j) {
        const double t = j == steps ? tb : ta + (tb - ta) * static_cast<double>(j) / n;
        advance(t);
        ++samples;
        if (auto v = check(t, t >= from - kTimeTolerance_s)) return *v;
      }
    }
    ValidationResult ok;
    ok.ok = true;
    ok.message = "schedule valid: " + std::to_string(plan_.actions.size()) + " actions, makespan " +
                 fmt(s_.makespan_s, 2) + " s (sequential " + fmt(s_.sequential_s, 2) + " s), " +
                 std::to_string(samples) + " time samples";
    return ok;
  }

  const Problem& p_;
  const Plan& plan_;
  const Schedule& s_;
  ValidationOptions options_;
  ProblemScene* ps_ = nullptr;
  SymbolicBinding binding_;
  std::vector<bool> fluents_;
  std::vector<RobotState> robots_;
  std::vector<Eigen::Vector3d> last_q_;
  std::vector<Isometry3d> X_WO_;
  std::vector<char> put_down_;        // per object: resting (not held)
  std::vector<int> changed_object_;   // per object: the action that moved it since the last sample, or -1
  std::vector<std::size_t> effects_;  // actions in the order of their ends
  std::size_t next_effect_ = 0;
};

}  // namespace

ValidationResult validateSchedule(const Problem& problem, const Plan& plan, const ValidationOptions& options) {
  if (!(options.step_m > 0.0) || !(options.step_rad > 0.0)) {
    ValidationResult r;
    r.message = "validation steps must be positive";
    return r;
  }
  ScheduleReplay replay(problem, plan, options);
  return replay.run();
}

}  // namespace weave
