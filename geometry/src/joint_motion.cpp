// JointMotionPlanner on OMPL 1.5 (RRTConnect in a RealVectorStateSpace over the planned dofs)
// and CollisionScene. Every OMPL type stays in this file.
//
// Validity. A state is checked by setting the robot's configuration and asking the scene for
// the collisions of each robot link body and each attached body (findCollisions(body) honours
// the scene's allowed pairs and disabled bodies). A motion a -> b is checked at the states
// a + (b - a) i / n, i = 0..n, n = jointSegmentsFor(a, b, step_rad), from both ends inwards
// (a collision near either end, the common case for RRT extensions, is found early).
//
// Subsets of the present movable bodies (for the explanation of a failure) are made by
// disabling the others; the enabled flags, the robot's configuration and allowed pairs are
// restored when a query returns.
//
// Determinism: as in planar_motion.cpp, nothing that influences a result draws from OMPL's
// process-wide seeded RNGs: our sampler is seeded per planner call, RRTConnect's rng_ (unused
// by solve() in 1.5.2) is seeded anyway, GNAT's pivot selection gets a fixed seed, and the
// termination condition counts iterations.
#include "weave/geometry/joint_motion.h"

#include "ompl_support.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>

namespace weave::geometry {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Clock = std::chrono::steady_clock;

class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::vector<double> lo, std::vector<double> hi,
                std::uint32_t seed)
      : ob::StateSampler(space), lo_(std::move(lo)), hi_(std::move(hi)) {
    rng_.setLocalSeed(seed);
  }
  void sampleUniform(ob::State* state) override {
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (size_t i = 0; i < lo_.size(); ++i) v[i] = rng_.uniformReal(lo_[i], hi_[i]);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* c = near->as<ob::RealVectorStateSpace::StateType>()->values;
    for (size_t i = 0; i < lo_.size(); ++i)
      v[i] = std::clamp(c[i] + rng_.uniformReal(-distance, distance), lo_[i], hi_[i]);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stddev) override {
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    const double* c = mean->as<ob::RealVectorStateSpace::StateType>()->values;
    for (size_t i = 0; i < lo_.size(); ++i)
      v[i] = std::clamp(rng_.gaussian(c[i], stddev), lo_[i], hi_[i]);
  }

 private:
  std::vector<double> lo_, hi_;
};

enum class Outcome { Found, Failed, Timeout };

std::vector<BodyId> minus(const std::vector<BodyId>& a, const std::vector<BodyId>& b) {
  std::vector<BodyId> out;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

class Engine {
 public:
  Engine(CollisionScene& scene, RobotId robot, std::vector<int> dofs,
         const JointPlannerOptions& options)
      : scene_(scene), robot_(robot), model_(scene.robotModel(robot)), options_(options) {
    if (!(options.step_rad > 0.0) || !std::isfinite(options.step_rad))
      throw GeometryError("JointMotionPlanner: step_rad must be positive");
    if (options.max_iterations <= 0)
      throw GeometryError("JointMotionPlanner: max_iterations must be positive");
    if (!(options.range_rad >= 0.0))
      throw GeometryError("JointMotionPlanner: range_rad must not be negative");
    if (dofs.empty()) {
      std::set<int> fingers;
      for (const auto& pair : coupledFingerPairs(model_))
        for (int link : {pair.first, pair.second}) {
          const Joint& j = model_.joints()[model_.links()[link].parent_joint];
          if (j.dof >= 0) fingers.insert(j.dof);
        }
      for (int d = model_.baseType() == BaseType::Planar ? 3 : 0; d < model_.numDofs(); ++d)
        if (!fingers.count(d)) dofs.push_back(d);
    }
    std::sort(dofs.begin(), dofs.end());
    dofs.erase(std::unique(dofs.begin(), dofs.end()), dofs.end());
    if (dofs.empty()) throw GeometryError("JointMotionPlanner: no dofs to plan for");
    for (int d : dofs) {
      if (d < 0 || d >= model_.numDofs())
        throw GeometryError("JointMotionPlanner: robot '" + model_.name() + "' has no dof " +
                            std::to_string(d));
      auto bound = [&](const Eigen::VectorXd& model, const Eigen::VectorXd& given) {
        if (std::isfinite(model[d]) || given.size() != model_.numDofs()) return model[d];
        return given[d];
      };
      const double lo = bound(model_.lowerLimits(), options.lower_bounds);
      const double hi = bound(model_.upperLimits(), options.upper_bounds);
      if (!std::isfinite(lo) || !std::isfinite(hi))
        throw GeometryError("JointMotionPlanner: dof '" + model_.dofNames()[d] +
                            "' has no finite limits");
      if (!(lo < hi) && (lo != model_.lowerLimits()[d] || hi != model_.upperLimits()[d]))
        throw GeometryError("JointMotionPlanner: dof '" + model_.dofNames()[d] +
                            "' has empty bounds in the planner's options");
      lo_.push_back(lo);
      hi_.push_back(hi);
    }
    dofs_ = dofs;
    allowCoupledFingers(scene_, robot_);
    if (ompl::msg::getLogLevel() < ompl::msg::LOG_WARN) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

    auto space = std::make_shared<ob::RealVectorStateSpace>(static_cast<unsigned>(dofs_.size()));
    ob::RealVectorBounds bounds(static_cast<unsigned>(dofs_.size()));
    for (size_t i = 0; i < dofs_.size(); ++i) {
      bounds.setLow(static_cast<unsigned>(i), lo_[i]);
      bounds.setHigh(static_cast<unsigned>(i), hi_[i]);
    }
    space->setBounds(bounds);
    space->setStateSamplerAllocator([this](const ob::StateSpace* s) -> ob::StateSamplerPtr {
      return std::make_shared<SeededSampler>(s, lo_, hi_, sampler_seed_);
    });
    space_ = space;
    si_ = std::make_shared<ob::SpaceInformation>(space_);
    si_->setStateValidityChecker(std::make_shared<ompl_support::EngineChecker<Engine>>(si_, this));
    si_->setMotionValidator(std::make_shared<ompl_support::EngineMotionValidator<Engine>>(si_, this));
    si_->setup();
  }
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  const std::vector<int>& dofs() const { return dofs_; }
  const JointPlannerOptions& options() const { return options_; }

  // ---- configurations ----
  Eigen::VectorXd full(const ob::State* state) const {
    const double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    Eigen::VectorXd q = base_q_;
    for (size_t i = 0; i < dofs_.size(); ++i) q[dofs_[i]] = v[i];
    return q;
  }
  // For ompl_support's adapters.
  Eigen::VectorXd omplConfig(const ob::State* state) const { return full(state); }
  void omplWrite(ob::State* state, const Eigen::VectorXd& q) const { setState(state, q); }
  Eigen::VectorXd omplBetween(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double t) const {
    return a + (b - a) * t;
  }
  void setState(ob::State* state, const Eigen::VectorXd& q) const {
    double* v = state->as<ob::RealVectorStateSpace::StateType>()->values;
    for (size_t i = 0; i < dofs_.size(); ++i) v[i] = q[dofs_[i]];
  }

  void checkConfiguration(const Eigen::VectorXd& q, const char* what) const {
    if (q.size() != model_.numDofs() || !q.allFinite())
      throw GeometryError(std::string("JointMotionPlanner: ") + what + " must have " +
                          std::to_string(model_.numDofs()) + " finite entries");
  }

  // ---- validity ----
  // Collisions of the robot's links and the attached bodies at q, as sorted pairs.
  std::vector<CollisionPair> collisionsAt(const Eigen::VectorXd& q, bool first_only) {
    scene_.setRobotConfiguration(robot_, q);
    std::set<std::pair<BodyId, BodyId>> found;
    for (BodyId b : mine_) {
      for (const CollisionPair& c : scene_.findCollisions(b)) {
        found.insert({c.a, c.b});
        if (first_only) return {c};
      }
    }
    std::vector<CollisionPair> out;
    for (const auto& [a, b] : found) out.push_back({a, b});
    return out;
  }
  bool stateValid(const Eigen::VectorXd& q) { return collisionsAt(q, true).empty(); }

  bool motionValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                   double* last_valid = nullptr) {
    const int n = jointSegmentsFor(a, b, options_.step_rad);
    auto at = [&](int i) -> Eigen::VectorXd { return a + (b - a) * (static_cast<double>(i) / n); };
    if (last_valid) {  // from a, to report the last valid fraction
      for (int i = 1; i <= n; ++i)
        if (!stateValid(at(i))) {
          *last_valid = static_cast<double>(i - 1) / n;
          return false;
        }
      *last_valid = 1.0;
      return true;
    }
    for (int lo = 1, hi = n; lo <= hi; ++lo, --hi) {
      if (!stateValid(at(lo))) return false;
      if (hi != lo && !stateValid(at(hi))) return false;
    }
    return stateValid(a);
  }

  // Makes exactly `present` of the movable candidates enabled and refreshes the bodies checked.
  void use(const std::vector<BodyId>& present) {
    for (BodyId b : candidates_)
      scene_.setEnabled(b, std::binary_search(present.begin(), present.end(), b));
  }

  // Movable, enabled, unattached bodies of the scene: those that can block.
  void snapshot() {
    saved_q_ = scene_.robotConfiguration(robot_);
    candidates_.clear();
    mine_ = scene_.robotBodies(robot_);
    for (BodyId b = 0; b < scene_.numBodies(); ++b) {
      if (scene_.bodyKind(b) != BodyKind::Movable || !scene_.isEnabled(b)) continue;
      if (scene_.isAttached(b))
        mine_.push_back(b);
      else
        candidates_.push_back(b);
    }
  }
  void restore() {
    for (BodyId b : candidates_) scene_.setEnabled(b, true);
    scene_.setRobotConfiguration(robot_, saved_q_);
  }

  std::vector<std::string> names(const std::vector<CollisionPair>& pairs) const {
    std::vector<std::string> out;
    for (const CollisionPair& c : pairs)
      out.push_back(scene_.bodyName(c.a) + " -- " + scene_.bodyName(c.b));
    return out;
  }
  std::vector<BodyId> movableIn(const std::vector<CollisionPair>& pairs) const {
    std::set<BodyId> out;
    for (const CollisionPair& c : pairs)
      for (BodyId b : {c.a, c.b})
        if (std::binary_search(candidates_.begin(), candidates_.end(), b)) out.insert(b);
    return {out.begin(), out.end()};
  }

  // Candidates among `others` that the robot collides with at a checked state along `path`
  // (planned without them).
  std::vector<BodyId> bodiesAlong(const std::vector<Eigen::VectorXd>& path,
                                  const std::vector<BodyId>& active,
                                  const std::vector<BodyId>& others) {
    std::vector<BodyId> all;
    std::set_union(active.begin(), active.end(), others.begin(), others.end(),
                   std::back_inserter(all));
    use(all);
    std::set<BodyId> found;
    auto visit = [&](const Eigen::VectorXd& q) {
      for (BodyId b : movableIn(collisionsAt(q, false)))
        if (std::binary_search(others.begin(), others.end(), b)) found.insert(b);
    };
    visit(path.front());
    for (size_t k = 0; k + 1 < path.size(); ++k) {
      const int n = jointSegmentsFor(path[k], path[k + 1], options_.step_rad);
      for (int i = 1; i <= n; ++i)
        visit(path[k] + (path[k + 1] - path[k]) * (static_cast<double>(i) / n));
    }
    use(active);
    return {found.begin(), found.end()};
  }

  // ---- planning ----
  Outcome solve(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                const std::vector<BodyId>& present, Clock::time_point deadline, JointResult& result,
                std::vector<Eigen::VectorXd>& path) {
    ++result.planner_calls;
    use(present);
    sampler_seed_ = ompl_support::seedFor(options_.seed, query_counter_, call_counter_++);
    auto pdef = std::make_shared<ob::ProblemDefinition>(si_);
    ob::ScopedState<> from(space_), to(space_);
    setState(from.get(), start);
    setState(to.get(), goal);
    pdef->setStartAndGoalStates(from, to);
    auto planner = std::make_shared<ompl_support::SeededRRTConnect>(si_, sampler_seed_);
    planner->setNearestNeighbors<ompl_support::SeededGnat>();
    if (options_.range_rad > 0.0) planner->setRange(options_.range_rad);
    planner->setProblemDefinition(pdef);
    bool timed_out = false;
    planner->solve(ompl_support::iterationBudget(options_.max_iterations, deadline, &timed_out));
    path.clear();
    if (pdef->hasExactSolution()) {
      const auto p = std::static_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
      for (const ob::State* s : p->getStates()) path.push_back(full(s));
      path.front() = start;
      path.back() = goal;
      return Outcome::Found;
    }
    return timed_out ? Outcome::Timeout : Outcome::Failed;
  }

  bool shortcut(std::vector<Eigen::VectorXd>& path, Clock::time_point deadline) {
    if (!options_.shortcut || path.size() <= 2) return true;
    std::vector<Eigen::VectorXd> out{path.front()};
    size_t i = 0;
    while (i + 1 < path.size()) {
      if (Clock::now() >= deadline) return false;
      size_t j = path.size() - 1;
      while (j > i + 1 && !motionValid(path[i], path[j])) --j;
      out.push_back(path[j]);
      i = j;
    }
    path = std::move(out);
    return true;
  }

  JointResult plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                   Clock::time_point deadline) {
    checkConfiguration(start, "the start");
    checkConfiguration(goal, "the goal");
    for (int d = 0; d < model_.numDofs(); ++d)
      if (!std::binary_search(dofs_.begin(), dofs_.end(), d) && start[d] != goal[d])
        throw GeometryError("JointMotionPlanner: dof '" + model_.dofNames()[d] +
                            "' is not planned but differs between start and goal");
    for (const Eigen::VectorXd* q : {&start, &goal})
      if (!model_.withinLimits(*q, 1e-9))
        throw GeometryError(std::string("JointMotionPlanner: the ") +
                            (q == &start ? "start" : "goal") + " is outside the joint limits");

    const Clock::time_point t0 = Clock::now();
    ++query_counter_;
    call_counter_ = 0;
    base_q_ = start;
    snapshot();
    JointResult r;
    auto done = [&](JointStatus status, std::string message) {
      r.status = status;
      if (status != JointStatus::Found) r.path.clear();
      r.message = std::move(message);
      r.planning_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
      restore();
      return r;
    };
    if (Clock::now() >= deadline)
      return done(JointStatus::Timeout, "deadline passed before planning");
    const std::vector<BodyId> present = candidates_;
    use(present);
    for (const Eigen::VectorXd* q : {&start, &goal}) {
      const std::vector<CollisionPair> hits = collisionsAt(*q, false);
      if (hits.empty()) continue;
      r.collisions = names(hits);
      r.blockers = movableIn(hits);
      std::string msg = std::string(q == &start ? "the start" : "the goal") + " collides: ";
      for (size_t i = 0; i < r.collisions.size(); ++i) msg += (i ? ", " : "") + r.collisions[i];
      return done(q == &start ? JointStatus::InvalidStart : JointStatus::InvalidGoal, msg);
    }
    if (motionValid(start, goal)) {
      r.path = {start, goal};
      return done(JointStatus::Found, "direct motion");
    }

    auto found = [&](std::vector<Eigen::VectorXd> path) {
      use(present);
      if (!shortcut(path, deadline))
        return done(JointStatus::Timeout, "deadline passed while shortcutting");
      r.path = std::move(path);
      return done(JointStatus::Found, "path of " + std::to_string(r.path.size()) + " waypoints");
    };
    auto timeout = [&]() {
      return done(JointStatus::Timeout,
                  "deadline passed after " + std::to_string(r.planner_calls) + " planner call(s)");
    };
    auto blocked = [&](const std::vector<BodyId>& blockers) {
      r.blockers = blockers;
      std::string msg =
          "no path within " + std::to_string(options_.max_iterations) + " iterations; blocked by ";
      if (blockers.empty()) msg += "the static world";
      for (size_t i = 0; i < blockers.size(); ++i)
        msg += (i ? ", " : "") + scene_.bodyName(blockers[i]);
      return done(JointStatus::Blocked, msg);
    };
    // Touched bodies among `others` along a path planned with `bodies`, shortcut first under
    // `bodies` so that a detour does not drag in bodies it merely passes by.
    auto touched = [&](std::vector<Eigen::VectorXd>& path, const std::vector<BodyId>& bodies,
                       const std::vector<BodyId>& others) {
      use(bodies);
      shortcut(path, deadline);
      return bodiesAlong(path, bodies, others);
    };

    std::vector<Eigen::VectorXd> path;
    Outcome a = solve(start, goal, present, deadline, r, path);
    if (a == Outcome::Timeout) return timeout();
    if (a == Outcome::Found) return found(std::move(path));
    if (present.empty()) return blocked({});

    a = solve(start, goal, {}, deadline, r, path);
    if (a == Outcome::Timeout) return timeout();
    if (a == Outcome::Failed) return blocked({});
    std::vector<BodyId> S = touched(path, {}, present);
    if (S.empty()) return found(std::move(path));
    while (true) {
      if (Clock::now() >= deadline) return timeout();
      if (S == present) break;
      a = solve(start, goal, S, deadline, r, path);
      if (a == Outcome::Timeout) return timeout();
      if (a == Outcome::Failed) break;
      const std::vector<BodyId> more = touched(path, S, minus(present, S));
      if (more.empty()) return found(std::move(path));
      std::vector<BodyId> grown;
      std::set_union(S.begin(), S.end(), more.begin(), more.end(), std::back_inserter(grown));
      S = std::move(grown);
    }
    for (BodyId s : std::vector<BodyId>(S)) {
      const std::vector<BodyId> without = minus(S, {s});
      if (without.empty()) break;
      a = solve(start, goal, without, deadline, r, path);
      if (a == Outcome::Timeout) return timeout();
      if (a == Outcome::Failed) {
        S = without;
      } else if (touched(path, without, minus(present, without)).empty()) {
        return found(std::move(path));
      }
    }
    return blocked(S);
  }

  bool isValid(const Eigen::VectorXd& q, std::vector<std::string>* collisions) {
    checkConfiguration(q, "the configuration");
    base_q_ = q;
    snapshot();
    const std::vector<CollisionPair> hits = collisionsAt(q, collisions == nullptr);
    if (collisions) *collisions = names(hits);
    restore();
    return hits.empty();
  }

  bool isMotionValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    checkConfiguration(a, "the motion's start");
    checkConfiguration(b, "the motion's end");
    base_q_ = a;
    snapshot();
    const bool ok = motionValid(a, b);
    restore();
    return ok;
  }

  CartesianResult straightLine(const ToolFrame& tool, const Eigen::VectorXd& q_start,
                               const Vector3d& d_W, const CartesianOptions& options,
                               Clock::time_point deadline) {
    checkConfiguration(q_start, "the start");
    if (!d_W.allFinite()) throw GeometryError("planStraightLine: the displacement is not finite");
    if (!(options.step_m > 0.0) || !(options.max_joint_step_rad > 0.0))
      throw GeometryError("planStraightLine: step_m and max_joint_step_rad must be positive");
    const Isometry3d X_WT0 = toolPose(model_, tool, q_start);

    std::vector<std::pair<BodyId, BodyId>> added;
    for (const auto& [a, b] : options.allowed_pairs)
      if (!scene_.isCollisionAllowed(a, b)) {
        scene_.allowCollision(a, b);
        added.emplace_back(a, b);
      }
    base_q_ = q_start;
    snapshot();
    CartesianResult r;
    r.path.push_back(q_start);
    auto done = [&](CartesianStatus status, std::string message) {
      r.status = status;
      r.message = std::move(message);
      restore();
      for (const auto& [a, b] : added) scene_.allowCollision(a, b, false);
      return r;
    };
    auto collided = [&](const std::vector<CollisionPair>& hits, const std::string& where) {
      r.collisions = names(hits);
      r.blockers = movableIn(hits);
      std::string msg = where + " collides: ";
      for (size_t i = 0; i < r.collisions.size(); ++i) msg += (i ? ", " : "") + r.collisions[i];
      return done(CartesianStatus::Collision, msg);
    };
    if (const auto hits = collisionsAt(q_start, false); !hits.empty())
      return collided(hits, "the start");

    IkOptions ik;
    ik.attempts = 1;
    ik.dofs = dofs_;
    ik.position_tolerance_m = options.position_tolerance_m;
    ik.orientation_tolerance_rad = options.orientation_tolerance_rad;
    const int n = std::max(1, static_cast<int>(std::ceil(d_W.norm() / options.step_m)));
    for (int i = 1; i <= n; ++i) {
      if (Clock::now() >= deadline) return done(CartesianStatus::Timeout, "deadline passed");
      const double t = static_cast<double>(i) / n;
      Isometry3d X_WT = X_WT0;
      X_WT.translation() += t * d_W;
      const Eigen::VectorXd& prev = r.path.back();
      const IkResult s = solveIk(model_, tool, X_WT, prev, ik, deadline);
      if (s.status == IkStatus::Timeout) return done(CartesianStatus::Timeout, "deadline passed");
      std::ostringstream at;
      at.precision(3);
      at << "waypoint " << i << " of " << n << " (" << 100.0 * t << "% of the line)";
      if (s.status != IkStatus::Solved)
        return done(CartesianStatus::IkFailed, at.str() + ": " + s.message);
      const double jump = (s.q - prev).cwiseAbs().maxCoeff();
      if (jump > options.max_joint_step_rad) {
        std::ostringstream msg;
        msg << at.str() << ": a joint jumps by " << jump << " rad (at most "
            << options.max_joint_step_rad << ")";
        return done(CartesianStatus::Discontinuous, msg.str());
      }
      const int segments = jointSegmentsFor(prev, s.q, options_.step_rad);
      for (int k = 1; k <= segments; ++k) {
        const Eigen::VectorXd q = prev + (s.q - prev) * (static_cast<double>(k) / segments);
        if (const auto hits = collisionsAt(q, false); !hits.empty())
          return collided(hits, at.str());
      }
      r.path.push_back(s.q);
      r.fraction = t;
    }
    return done(CartesianStatus::Found, "straight line of " + std::to_string(n) + " waypoints");
  }

 private:
  CollisionScene& scene_;
  RobotId robot_;
  const RobotModel& model_;
  JointPlannerOptions options_;
  std::vector<int> dofs_;
  std::vector<double> lo_, hi_;
  Eigen::VectorXd base_q_;          // the values of the dofs not planned, from the query's start
  Eigen::VectorXd saved_q_;         // the robot's configuration in the scene before the query
  std::vector<BodyId> mine_;        // robot links and attached bodies: what is checked
  std::vector<BodyId> candidates_;  // movable, enabled, unattached: can block (sorted)

  ob::StateSpacePtr space_;
  ob::SpaceInformationPtr si_;
  std::uint32_t sampler_seed_ = 0;
  std::uint64_t query_counter_ = 0;
  std::uint64_t call_counter_ = 0;

};

}  // namespace

struct JointMotionPlanner::Impl {
  Impl(CollisionScene& scene, RobotId robot, std::vector<int> dofs, JointPlannerOptions options)
      : engine(std::make_unique<Engine>(scene, robot, std::move(dofs), options)) {}
  std::unique_ptr<Engine> engine;
};

JointMotionPlanner::JointMotionPlanner(CollisionScene& scene, RobotId robot, std::vector<int> dofs,
                                       JointPlannerOptions options)
    : impl_(std::make_unique<Impl>(scene, robot, std::move(dofs), options)) {}

JointMotionPlanner::~JointMotionPlanner() = default;

const std::vector<int>& JointMotionPlanner::dofs() const { return impl_->engine->dofs(); }
const JointPlannerOptions& JointMotionPlanner::options() const { return impl_->engine->options(); }

JointResult JointMotionPlanner::plan(const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                     Clock::time_point deadline) {
  return impl_->engine->plan(start, goal, deadline);
}

bool JointMotionPlanner::isValid(const Eigen::VectorXd& q, std::vector<std::string>* collisions) {
  return impl_->engine->isValid(q, collisions);
}

bool JointMotionPlanner::isMotionValid(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return impl_->engine->isMotionValid(a, b);
}

CartesianResult JointMotionPlanner::planStraightLine(const ToolFrame& tool,
                                                     const Eigen::VectorXd& q_start,
                                                     const Vector3d& displacement_W,
                                                     const CartesianOptions& options,
                                                     Clock::time_point deadline) {
  return impl_->engine->straightLine(tool, q_start, displacement_W, options, deadline);
}

namespace {
// `link` and every link below it in the tree.
std::vector<int> subtree(const RobotModel& model, int link) {
  if (link < 0 || link >= static_cast<int>(model.links().size()))
    throw GeometryError("attachHeld: robot '" + model.name() + "' has no link " +
                        std::to_string(link));
  std::vector<bool> in(model.links().size(), false);
  in[link] = true;
  std::vector<int> out{link};
  for (size_t l = 0; l < model.links().size(); ++l) {  // parents come before children
    const int j = model.links()[l].parent_joint;
    if (j >= 0 && !in[l] && in[model.joints()[j].parent_link]) {
      in[l] = true;
      out.push_back(static_cast<int>(l));
    }
  }
  return out;
}

void allowHeld(CollisionScene& scene, BodyId body, RobotId robot, int link, bool allowed) {
  const std::vector<int> links = subtree(scene.robotModel(robot), link);
  for (BodyId b : scene.robotBodies(robot))
    if (std::find(links.begin(), links.end(), scene.linkOf(b)) != links.end())
      scene.allowCollision(body, b, allowed);
}
}  // namespace

void attachHeld(CollisionScene& scene, BodyId body, RobotId robot, int link) {
  allowHeld(scene, body, robot, link, true);
  scene.attach(body, robot, link);
}

void detachHeld(CollisionScene& scene, BodyId body, RobotId robot, int link) {
  scene.detach(body);
  allowHeld(scene, body, robot, link, false);
}

int jointSegmentsFor(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double step) {
  if (!(step > 0.0)) throw GeometryError("jointSegmentsFor: the step must be positive");
  if (a.size() != b.size() || !a.allFinite() || !b.allFinite())
    throw GeometryError("jointSegmentsFor: configurations must be finite and of one size");
  const double n = a.size() ? std::ceil((b - a).cwiseAbs().maxCoeff() / step) : 1.0;
  if (n > std::numeric_limits<int>::max() / 2)
    throw GeometryError("jointSegmentsFor: the motion needs too many segments at this step");
  return std::max(1, static_cast<int>(n));
}

const char* toString(JointStatus status) {
  switch (status) {
    case JointStatus::Found:
      return "found";
    case JointStatus::Blocked:
      return "blocked";
    case JointStatus::InvalidStart:
      return "invalid start";
    case JointStatus::InvalidGoal:
      return "invalid goal";
    case JointStatus::Timeout:
      return "timeout";
  }
  return "?";
}

const char* toString(CartesianStatus status) {
  switch (status) {
    case CartesianStatus::Found:
      return "found";
    case CartesianStatus::IkFailed:
      return "IK failed";
    case CartesianStatus::Discontinuous:
      return "discontinuous";
    case CartesianStatus::Collision:
      return "collision";
    case CartesianStatus::Timeout:
      return "timeout";
  }
  return "?";
}

}  // namespace weave::geometry
