// PlanarMotionPlanner on OMPL 1.5 (RRTConnect in SE(2)) and CollisionScene. Every OMPL type stays
// in this file.
//
// Validity with a margin. A state is valid when the robot (and the carried body) keeps a signed
// distance of at least margin = step_m/2 + r_max*step_rad/2 (+ kSlack) from every present body,
// its AABB stays that far inside the floor bounds and the base origin is on the floor; r_max is
// the largest distance of a robot or carried point from the base's z axis. A motion a -> b is
// checked at the states interpolate(a, b, i/n), i = 0..n, n = segmentsFor(a, b, step_m,
// step_rad), so two consecutive checked states differ by at most step_m in translation and
// step_rad in rotation, and every point of the robot at any state between them is within margin
// of where it is at the nearer checked state: when the checked states are valid, every state of
// the motion is collision-free and inside the floor, whatever resolution a validator replays it
// at.
//
// Checking cost. Static and placement bodies are split into one scene body per geometry, each
// with its world AABB. A piece whose AABB is at least margin away from the robot's AABB needs no
// FCL call; for the others CollisionScene::distance gives the signed distance. The smallest of
// these values (AABB gaps for far pieces, exact distances for near ones) is a lower bound on the
// clearance c, so the next floor((c - margin) / d) states of a motion, d being the largest
// displacement of a robot point per segment, are valid without being evaluated: a motion check
// gives the same answer as evaluating every interpolated state, at a fraction of the cost.
//
// Determinism. OMPL seeds every ompl::RNG from a process-wide seed generator, so two planners (or
// two queries) would draw different numbers. Here nothing that influences a result draws from
// such an RNG: the state sampler is ours and seeded from (options.seed, query counter, call
// counter); RRTConnect 1.5.2 draws only from its sampler (its own rng_ is unused by solve(); we
// seed it anyway), and the GNAT nearest-neighbour structures, whose pivot choice is random (exact
// answers, but ties could depend on it), get a fixed seed. Termination counts evaluations of the
// termination condition (one per RRTConnect iteration), not time, so results repeat; only a run
// cut by the deadline differs, and it returns Timeout.
#include "weave/geometry/planar_motion.h"

#include "ompl_support.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <utility>
#include <variant>

#include "weave/geometry/collision_scene.h"

namespace weave::geometry {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// Added to the margin: FCL's GJK distances are accurate to about 1e-6 m.
constexpr double kSlack = 1e-5;

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

PlanarConfig configOf(const ob::State* state) {
  const auto* s = state->as<ob::SE2StateSpace::StateType>();
  return {s->getX(), s->getY(), s->getYaw()};
}

void setState(ob::State* state, const PlanarConfig& q) {
  auto* s = state->as<ob::SE2StateSpace::StateType>();
  s->setXY(q.x(), q.y());
  const double yaw = wrapAngle(q.z());  // (-pi, pi]; OMPL's SO(2) bounds are [-pi, pi)
  s->setYaw(yaw >= M_PI ? yaw - 2.0 * M_PI : yaw);
}

// Euclidean distance between two boxes (0 when they overlap): a lower bound of the distance
// between anything they hold.
double aabbGap(const Aabb& a, const Aabb& b) {
  const Vector3d gap = (a.min_m - b.max_m).cwiseMax(b.min_m - a.max_m).cwiseMax(0.0);
  return gap.norm();
}

// Largest distance from the z axis of frame B of a point of `geometries`, their body at X_B0.
double planarRadius(const std::vector<Geometry>& geometries, const Isometry3d& X_B0) {
  double r = 0.0;
  auto point = [&](const Vector3d& p_B) { r = std::max(r, p_B.head<2>().norm()); };
  for (const Geometry& g : geometries) {
    const Isometry3d X_BG = X_B0 * g.X_BG;
    std::visit(Overloaded{
                   [&](const Box& b) {
                     for (int i = 0; i < 8; ++i)
                       point(X_BG * Vector3d((i & 1 ? 0.5 : -0.5) * b.size_m.x(),
                                             (i & 2 ? 0.5 : -0.5) * b.size_m.y(),
                                             (i & 4 ? 0.5 : -0.5) * b.size_m.z()));
                   },
                   [&](const Cylinder& c) {
                     for (double z : {-0.5 * c.length_m, 0.5 * c.length_m})
                       r = std::max(r, (X_BG * Vector3d(0, 0, z)).head<2>().norm() + c.radius_m);
                   },
                   [&](const Sphere& s) {
                     r = std::max(r, X_BG.translation().head<2>().norm() + s.radius_m);
                   },
                   [&](const Mesh& m) {
                     if (m.mesh)
                       for (const Vector3d& v : m.mesh->vertices_m) point(X_BG * v);
                   },
                   [&](const Prism& p) {
                     for (const Vector2d& v : p.polygon_m)
                       for (double z : {-0.5 * p.height_m, 0.5 * p.height_m})
                         point(X_BG * Vector3d(v.x(), v.y(), z));
                   },
               },
               g.shape);
  }
  return r;
}

void checkFinite(const PlanarConfig& q, const char* what) {
  if (!q.allFinite())
    throw GeometryError(std::string("PlanarMotionPlanner: ") + what + " is not finite");
}

// Uniform in the floor bounds and in theta; its own RNG, seeded per planner call.
class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, const Vector2d& lo, const Vector2d& hi,
                std::uint32_t seed)
      : ob::StateSampler(space), lo_(lo), hi_(hi) {
    rng_.setLocalSeed(seed);
  }
  void sampleUniform(ob::State* state) override {
    setState(state, {rng_.uniformReal(lo_.x(), hi_.x()), rng_.uniformReal(lo_.y(), hi_.y()),
                     rng_.uniformReal(-M_PI, M_PI)});
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const PlanarConfig c = configOf(near);
    setState(state, clamp({c.x() + rng_.uniformReal(-distance, distance),
                           c.y() + rng_.uniformReal(-distance, distance),
                           c.z() + rng_.uniformReal(-distance, distance)}));
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stddev) override {
    const PlanarConfig c = configOf(mean);
    setState(state, clamp({rng_.gaussian(c.x(), stddev), rng_.gaussian(c.y(), stddev),
                           rng_.gaussian(c.z(), stddev)}));
  }

 private:
  PlanarConfig clamp(PlanarConfig q) const {
    q.x() = std::clamp(q.x(), lo_.x(), hi_.x());
    q.y() = std::clamp(q.y(), lo_.y(), hi_.y());
    return q;
  }
  Vector2d lo_, hi_;
};

struct Piece {
  BodyId body = -1;
  int owner = -1;  // placement id; -1 for the static world
  Aabb bounds;     // world frame
};

struct CarriedInfo {
  std::vector<Geometry> geometries;
  BodyId body = -1;
};

// What one check runs against: the pieces present, the carried body, the margin.
struct Setup {
  std::vector<int> pieces;
  int carried = -1;
  Isometry3d X_BO = Isometry3d::Identity();
  bool floor = true;  // also require the floor bounds (not for bodiesAlong)
  double r_max = 0.0;
  double margin = 0.0;
};

enum class Outcome { Found, Failed, Timeout };

struct Attempt {
  Outcome outcome = Outcome::Failed;
  std::vector<PlanarConfig> path;
};

class Engine {
 public:
  Engine(const std::vector<std::pair<std::vector<Geometry>, Isometry3d>>& world,
         const Vector2d& floor_min, const Vector2d& floor_max, const Footprint& footprint,
         double height, const PlanarPlannerOptions& options)
      : options_(options), floor_min_(floor_min), floor_max_(floor_max) {
    if (!(options.step_m > 0.0) || !(options.step_rad > 0.0))
      throw GeometryError("PlanarMotionPlanner: step_m and step_rad must be positive");
    if (options.max_iterations <= 0)
      throw GeometryError("PlanarMotionPlanner: max_iterations must be positive");
    if (!(options.rotation_weight_m > 0.0))
      throw GeometryError("PlanarMotionPlanner: rotation_weight_m must be positive");
    if (!floor_min.allFinite() || !floor_max.allFinite() || !(floor_min.x() < floor_max.x()) ||
        !(floor_min.y() < floor_max.y()))
      throw GeometryError("PlanarMotionPlanner: the floor bounds must be finite with min < max");
    if (ompl::msg::getLogLevel() < ompl::msg::LOG_WARN)
      ompl::msg::setLogLevel(ompl::msg::LOG_WARN);

    const RobotModel model = RobotModel::planarFootprint("planar_robot", footprint, height);
    robot_ = scene_.addRobot(model);
    robot_body_ = scene_.robotBodies(robot_).front();
    robot_geometries_ = model.links().front().collision;
    robot_radius_ = planarRadius(robot_geometries_, model.basePose());

    for (size_t i = 0; i < world.size(); ++i) {
      const auto& [geometries, X_WB] = world[i];
      for (size_t k = 0; k < geometries.size(); ++k)
        addPiece("world:" + std::to_string(i) + ":" + std::to_string(k), geometries[k], X_WB, -1);
    }
    for (size_t p = 0; p < pieces_.size(); ++p) static_pieces_.push_back(static_cast<int>(p));

    auto space = std::make_shared<ob::SE2StateSpace>();
    ob::RealVectorBounds bounds(2);
    bounds.setLow(0, floor_min.x());
    bounds.setHigh(0, floor_max.x());
    bounds.setLow(1, floor_min.y());
    bounds.setHigh(1, floor_max.y());
    space->setBounds(bounds);
    space->setSubspaceWeight(1, options.rotation_weight_m);
    space->setStateSamplerAllocator([this](const ob::StateSpace* s) -> ob::StateSamplerPtr {
      return std::make_shared<SeededSampler>(s, floor_min_, floor_max_, sampler_seed_);
    });
    space_ = space;
    si_ = std::make_shared<ob::SpaceInformation>(space_);
    si_->setStateValidityChecker(std::make_shared<ompl_support::EngineChecker<Engine>>(si_, this));
    // Our own validator: the states of interpolate() at step_m / step_rad, the same ones
    // isMotionValid() and bodiesAlong() look at (OMPL's DiscreteMotionValidator uses a single
    // longest-valid-segment length in the weighted SE(2) metric instead).
    si_->setMotionValidator(std::make_shared<ompl_support::EngineMotionValidator<Engine>>(si_, this));
    si_->setup();
  }
  // OMPL's callbacks hold `this`.
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  int addPlacement(const std::string& name, const std::vector<Geometry>& geometries,
                   const Isometry3d& X_WO) {
    if (geometries.empty())
      throw GeometryError("PlanarMotionPlanner::addPlacementBody('" + name +
                          "'): no geometry");
    const int id = static_cast<int>(placements_.size());
    std::vector<int> mine;
    for (size_t k = 0; k < geometries.size(); ++k) {
      mine.push_back(addPiece("placement:" + std::to_string(id) + ":" + name + ":" +
                                  std::to_string(k),
                              geometries[k], X_WO, id));
      scene_.setEnabled(pieces_.back().body, false);
    }
    placements_.push_back(std::move(mine));
    return id;
  }

  int addCarried(const std::string& name, const std::vector<Geometry>& geometries) {
    if (geometries.empty())
      throw GeometryError("PlanarMotionPlanner::addCarriedBody('" + name + "'): no geometry");
    const int id = static_cast<int>(carried_.size());
    CarriedInfo c;
    c.geometries = geometries;
    c.body = scene_.addBody("carried:" + std::to_string(id) + ":" + name, BodyKind::Movable,
                            geometries);
    scene_.setEnabled(c.body, false);
    carried_.push_back(std::move(c));
    return id;
  }

  // Sorted, deduplicated placement ids; throws on unknown ones.
  std::vector<int> normalized(const std::vector<int>& ids) const {
    std::vector<int> out(ids);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    for (int id : out)
      if (id < 0 || id >= static_cast<int>(placements_.size()))
        throw GeometryError("PlanarMotionPlanner: no placement body " + std::to_string(id) +
                            " (there are " + std::to_string(placements_.size()) + ")");
    return out;
  }

  Setup setupFor(const std::vector<int>& present, const std::optional<CarriedBody>& carried,
                 bool with_static = true) const {
    Setup s;
    s.floor = with_static;
    if (with_static) s.pieces = static_pieces_;
    for (int id : normalized(present))
      s.pieces.insert(s.pieces.end(), placements_[id].begin(), placements_[id].end());
    s.r_max = robot_radius_;
    if (carried) {
      if (carried->carried_id < 0 || carried->carried_id >= static_cast<int>(carried_.size()))
        throw GeometryError("PlanarMotionPlanner: no carried body " +
                            std::to_string(carried->carried_id) + " (there are " +
                            std::to_string(carried_.size()) + ")");
      s.carried = carried->carried_id;
      s.X_BO = carried->X_BO;
      s.r_max = std::max(s.r_max, planarRadius(carried_[s.carried].geometries, s.X_BO));
    }
    s.margin = 0.5 * options_.step_m + 0.5 * s.r_max * options_.step_rad + kSlack;
    return s;
  }

  // Makes `s` the setup that checks (and OMPL's callbacks) run against. Nothing to do when it is
  // the active one already (runs of validity checks with one setup, e.g. the handover grid).
  void use(const Setup& s) {
    if (has_active_ && s.pieces == active_.pieces && s.carried == active_.carried && s.floor == active_.floor &&
        (s.carried < 0 || s.X_BO.matrix() == active_.X_BO.matrix())) {
      active_ = s;
      return;
    }
    has_active_ = true;
    for (const auto& mine : placements_)
      for (int p : mine) scene_.setEnabled(pieces_[p].body, false);
    for (int p : s.pieces) scene_.setEnabled(pieces_[p].body, true);
    for (size_t c = 0; c < carried_.size(); ++c) {
      const bool on = static_cast<int>(c) == s.carried;
      if (scene_.isAttached(carried_[c].body)) scene_.detach(carried_[c].body);
      scene_.setEnabled(carried_[c].body, on);
      if (on) {
        scene_.setRobotConfiguration(robot_, Eigen::Vector3d::Zero());
        scene_.attach(carried_[c].body, robot_, 0);
        scene_.setBodyPose(carried_[c].body, s.X_BO);  // the base is at the origin
      }
    }
    active_ = s;
  }

  // A lower bound of the clearance at q, exact when below the margin. With `owners`, collects
  // every placement closer than the margin; without, returns at the first violation.
  double clearance(const PlanarConfig& q, const Setup& s, std::vector<int>* owners) {
    scene_.setRobotConfiguration(robot_, q);
    const Aabb robot_box = boundsOf(robot_geometries_, scene_.bodyPose(robot_body_));
    Aabb carried_box;
    const CarriedInfo* carried = s.carried >= 0 ? &carried_[s.carried] : nullptr;
    if (carried) carried_box = boundsOf(carried->geometries, scene_.bodyPose(carried->body));
    double c = std::numeric_limits<double>::infinity();
    if (s.floor) {
      // The base origin must be on the floor too (OMPL's state bounds), without a margin.
      c = s.margin + std::min({q.x() - floor_min_.x(), q.y() - floor_min_.y(),
                               floor_max_.x() - q.x(), floor_max_.y() - q.y()});
      for (const Aabb* box : {&robot_box, static_cast<const Aabb*>(&carried_box)}) {
        if (box->empty()) continue;
        c = std::min({c, box->min_m.x() - floor_min_.x(), box->min_m.y() - floor_min_.y(),
                      floor_max_.x() - box->max_m.x(), floor_max_.y() - box->max_m.y()});
      }
      if (!owners && c < s.margin) return c;
    }
    for (int index : s.pieces) {
      const Piece& piece = pieces_[index];
      bool hit = false;
      auto check = [&](BodyId body, const Aabb& box) {
        const double lower = aabbGap(box, piece.bounds);
        if (lower >= s.margin) {
          c = std::min(c, lower);
          return;
        }
        const double d = scene_.distance(body, piece.body).distance_m;
        c = std::min(c, d);
        if (d < s.margin) hit = true;
      };
      check(robot_body_, robot_box);
      if (carried && !hit) check(carried->body, carried_box);
      if (hit) {
        if (!owners) return c;
        if (piece.owner >= 0) owners->push_back(piece.owner);
      }
    }
    return c;
  }

  // For ompl_support's adapters.
  PlanarConfig omplConfig(const ob::State* state) const { return configOf(state); }
  void omplWrite(ob::State* state, const PlanarConfig& q) const { setState(state, q); }
  PlanarConfig omplBetween(const PlanarConfig& a, const PlanarConfig& b, double t) const { return interpolate(a, b, t); }

  bool stateValid(const PlanarConfig& q) {
    return clearance(q, active_, nullptr) >= active_.margin;
  }

  // Whether every checked state of a -> b is valid under the active setup. With `last_valid`,
  // scans from a and reports the fraction of the last valid state before the first invalid one.
  bool motionValid(const PlanarConfig& a, const PlanarConfig& b, double* last_valid = nullptr) {
    const Setup& s = active_;
    const int n = segmentsFor(a, b, options_.step_m, options_.step_rad);
    const double step = ((b.head<2>() - a.head<2>()).norm() +
                         s.r_max * std::abs(wrapAngle(b.z() - a.z()))) / n;
    auto skip = [&](double c) {
      if (!(step > 0.0)) return n;
      return static_cast<int>(std::min<double>(n, std::floor((c - s.margin) / step)));
    };
    auto at = [&](int i) { return interpolate(a, b, static_cast<double>(i) / n); };
    int lo = 0, hi = n;
    bool from_lo = true;
    while (lo <= hi) {
      const int i = from_lo ? lo : hi;
      const double c = clearance(at(i), s, nullptr);
      if (c < s.margin) {
        if (last_valid) *last_valid = i > 0 ? static_cast<double>(i - 1) / n : 0.0;
        return false;
      }
      if (from_lo)
        lo = i + 1 + skip(c);
      else
        hi = i - 1 - skip(c);
      if (!last_valid) from_lo = !from_lo;
    }
    if (last_valid) *last_valid = 1.0;
    return true;
  }

  std::vector<int> bodiesAlong(const std::vector<PlanarConfig>& path,
                               const std::vector<int>& candidates,
                               const std::optional<CarriedBody>& carried) {
    Setup s = setupFor(candidates, carried, /*with_static=*/false);
    for (const PlanarConfig& q : path) checkFinite(q, "a path configuration");
    use(s);
    std::set<int> found;
    auto visit = [&](const PlanarConfig& a, const PlanarConfig& b, int n, double step) {
      int i = 0;
      while (i <= n && !s.pieces.empty()) {
        std::vector<int> owners;
        const double c = clearance(interpolate(a, b, static_cast<double>(i) / n), s, &owners);
        if (!owners.empty()) {
          found.insert(owners.begin(), owners.end());
          s.pieces.erase(std::remove_if(s.pieces.begin(), s.pieces.end(),
                                        [&](int p) { return found.count(pieces_[p].owner); }),
                         s.pieces.end());
          ++i;
        } else if (!(step > 0.0)) {
          break;
        } else {
          i += 1 + static_cast<int>(std::min<double>(n, std::floor((c - s.margin) / step)));
        }
      }
    };
    if (path.size() == 1) visit(path[0], path[0], 1, 0.0);
    for (size_t k = 0; k + 1 < path.size(); ++k) {
      const PlanarConfig &a = path[k], &b = path[k + 1];
      const int n = segmentsFor(a, b, options_.step_m, options_.step_rad);
      visit(a, b, n,
            ((b.head<2>() - a.head<2>()).norm() + s.r_max * std::abs(wrapAngle(b.z() - a.z()))) /
                n);
    }
    return {found.begin(), found.end()};
  }

  // One RRTConnect run with `present` placement bodies; the path's endpoints are exactly
  // start and goal.
  Attempt solve(const PlanarConfig& start, const PlanarConfig& goal,
                const std::vector<int>& present, const std::optional<CarriedBody>& carried,
                Clock::time_point deadline, PlanarResult& result) {
    ++result.planner_calls;
    const Setup s = setupFor(present, carried);
    use(s);
    sampler_seed_ = ompl_support::seedFor(options_.seed, query_counter_, call_counter_++);

    auto pdef = std::make_shared<ob::ProblemDefinition>(si_);
    ob::ScopedState<> from(space_), to(space_);
    setState(from.get(), start);
    setState(to.get(), goal);
    pdef->setStartAndGoalStates(from, to);
    auto planner = std::make_shared<ompl_support::SeededRRTConnect>(si_, sampler_seed_);
    planner->setNearestNeighbors<ompl_support::SeededGnat>();
    planner->setProblemDefinition(pdef);

    bool timed_out = false;
    planner->solve(ompl_support::iterationBudget(options_.max_iterations, deadline, &timed_out));

    Attempt attempt;
    if (pdef->hasExactSolution()) {
      const auto path = std::static_pointer_cast<og::PathGeometric>(pdef->getSolutionPath());
      for (const ob::State* state : path->getStates()) attempt.path.push_back(configOf(state));
      attempt.path.front() = start;
      attempt.path.back() = goal;
      attempt.outcome = Outcome::Found;
    } else {
      attempt.outcome = timed_out ? Outcome::Timeout : Outcome::Failed;
    }
    return attempt;
  }

  // Greedy from the far end: from each kept waypoint, jump to the farthest one it reaches with a
  // valid motion under the active setup. False when the deadline passed.
  bool shortcut(std::vector<PlanarConfig>& path, Clock::time_point deadline) {
    if (!options_.shortcut || path.size() <= 2) return true;
    std::vector<PlanarConfig> out{path.front()};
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

  PlanarResult plan(const PlanarQuery& query, Clock::time_point deadline) {
    const Clock::time_point t0 = Clock::now();
    ++query_counter_;
    call_counter_ = 0;
    PlanarResult r;
    auto done = [&](PlanarStatus status) {
      r.status = status;
      if (status != PlanarStatus::Found) r.path.clear();
      r.planning_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
      return r;
    };
    checkFinite(query.start, "the start");
    checkFinite(query.goal, "the goal");
    const std::vector<int> present = normalized(query.present);
    const Setup full = setupFor(present, query.carried);
    if (Clock::now() >= deadline) return done(PlanarStatus::Timeout);

    use(full);
    std::vector<int> hits;
    if (clearance(query.start, full, &hits) < full.margin) {
      r.blockers = normalized(hits);
      return done(PlanarStatus::InvalidStart);
    }
    hits.clear();
    if (clearance(query.goal, full, &hits) < full.margin) {
      r.blockers = normalized(hits);
      return done(PlanarStatus::InvalidGoal);
    }
    if (motionValid(query.start, query.goal)) {
      r.path = {query.start, query.goal};
      return done(PlanarStatus::Found);
    }

    // A path planned with a subset of the present bodies that comes within the margin of none
    // of the others is valid with all of them.
    auto found = [&](std::vector<PlanarConfig> path) {
      use(full);
      if (!shortcut(path, deadline)) return done(PlanarStatus::Timeout);
      r.path = std::move(path);
      return done(PlanarStatus::Found);
    };
    auto attempt = [&](const std::vector<int>& bodies) {
      return solve(query.start, query.goal, bodies, query.carried, deadline, r);
    };
    // Touched bodies among `others` along a path planned with `bodies`, shortcut under `bodies`
    // first so that a detour does not drag in bodies it merely passes by.
    auto touched = [&](std::vector<PlanarConfig>& path, const std::vector<int>& others) {
      shortcut(path, deadline);  // cut short by the deadline: the loop then times out
      return bodiesAlong(path, others, query.carried);
    };
    auto minus = [](const std::vector<int>& a, const std::vector<int>& b) {
      std::vector<int> out;
      std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
      return out;
    };

    Attempt a = attempt(present);
    if (a.outcome == Outcome::Timeout) return done(PlanarStatus::Timeout);
    if (a.outcome == Outcome::Found) return found(std::move(a.path));
    if (present.empty()) return done(PlanarStatus::Blocked);

    // Explanation: grow S from the bodies that paths planned without them run into, until
    // planning with S alone fails; then drop the members S does not need.
    a = attempt({});
    if (a.outcome == Outcome::Timeout) return done(PlanarStatus::Timeout);
    if (a.outcome == Outcome::Failed) return done(PlanarStatus::Blocked);
    std::vector<int> S = touched(a.path, present);
    if (S.empty()) return found(std::move(a.path));
    while (true) {
      if (Clock::now() >= deadline) return done(PlanarStatus::Timeout);
      if (S == present) break;  // planning with all present bodies already failed
      a = attempt(S);
      if (a.outcome == Outcome::Timeout) return done(PlanarStatus::Timeout);
      if (a.outcome == Outcome::Failed) break;
      const std::vector<int> more = touched(a.path, minus(present, S));
      if (more.empty()) return found(std::move(a.path));
      std::vector<int> grown;
      std::set_union(S.begin(), S.end(), more.begin(), more.end(), std::back_inserter(grown));
      S = std::move(grown);
    }
    for (int s : std::vector<int>(S)) {
      const std::vector<int> without = minus(S, {s});
      if (without.empty()) break;  // the path planned with no bodies exists
      a = attempt(without);
      if (a.outcome == Outcome::Timeout) return done(PlanarStatus::Timeout);
      if (a.outcome == Outcome::Failed) {
        S = without;
      } else if (touched(a.path, minus(present, without)).empty()) {
        return found(std::move(a.path));
      }
    }
    r.blockers = S;
    return done(PlanarStatus::Blocked);
  }

  bool isValid(const PlanarConfig& q, const std::vector<int>& present,
               const std::optional<CarriedBody>& carried, std::vector<int>* colliding) {
    checkFinite(q, "the configuration");
    const Setup s = setupFor(present, carried);
    use(s);
    if (!colliding) return stateValid(q);
    std::vector<int> owners;
    const bool ok = clearance(q, s, &owners) >= s.margin;
    *colliding = normalized(owners);
    return ok;
  }

  bool isMotionValid(const PlanarConfig& a, const PlanarConfig& b,
                     const std::vector<int>& present, const std::optional<CarriedBody>& carried) {
    checkFinite(a, "the motion's start");
    checkFinite(b, "the motion's end");
    use(setupFor(present, carried));
    return motionValid(a, b);
  }

 private:
  int addPiece(const std::string& name, const Geometry& g, const Isometry3d& X_WB, int owner) {
    Piece p;
    p.body = scene_.addBody(name, BodyKind::Static, {g}, X_WB);
    p.owner = owner;
    p.bounds = boundsOf(g.shape, X_WB * g.X_BG);
    pieces_.push_back(p);
    return static_cast<int>(pieces_.size()) - 1;
  }

  PlanarPlannerOptions options_;
  Vector2d floor_min_, floor_max_;
  CollisionScene scene_;
  RobotId robot_ = -1;
  BodyId robot_body_ = -1;
  std::vector<Geometry> robot_geometries_;
  double robot_radius_ = 0.0;
  std::vector<Piece> pieces_;
  std::vector<int> static_pieces_;
  std::vector<std::vector<int>> placements_;  // pieces of each placement body
  std::vector<CarriedInfo> carried_;
  Setup active_;
  bool has_active_ = false;  // active_ is what the scene has enabled and attached

  ob::StateSpacePtr space_;
  ob::SpaceInformationPtr si_;
  std::uint32_t sampler_seed_ = 0;
  std::uint64_t query_counter_ = 0;
  std::uint64_t call_counter_ = 0;
};

}  // namespace

struct PlanarMotionPlanner::Impl {
  template <class... Args>
  explicit Impl(Args&&... args) : engine(std::forward<Args>(args)...) {}
  Engine engine;
};

PlanarMotionPlanner::PlanarMotionPlanner(
    const std::vector<std::pair<std::vector<Geometry>, Isometry3d>>& world,
    const Vector2d& floor_min_m, const Vector2d& floor_max_m, const Footprint& footprint,
    double height_m, PlanarPlannerOptions options)
    : impl_(std::make_unique<Impl>(world, floor_min_m, floor_max_m, footprint, height_m, options)),
      options_(options) {}

PlanarMotionPlanner::~PlanarMotionPlanner() = default;

int PlanarMotionPlanner::addPlacementBody(const std::string& name,
                                          std::vector<Geometry> geometries,
                                          const Isometry3d& X_WO) {
  return impl_->engine.addPlacement(name, geometries, X_WO);
}

int PlanarMotionPlanner::addCarriedBody(const std::string& name, std::vector<Geometry> geometries) {
  return impl_->engine.addCarried(name, geometries);
}

bool PlanarMotionPlanner::isValid(const PlanarConfig& q, const std::vector<int>& present,
                                  const std::optional<CarriedBody>& carried,
                                  std::vector<int>* colliding) const {
  return impl_->engine.isValid(q, present, carried, colliding);
}

bool PlanarMotionPlanner::isMotionValid(const PlanarConfig& a, const PlanarConfig& b,
                                        const std::vector<int>& present,
                                        const std::optional<CarriedBody>& carried) const {
  return impl_->engine.isMotionValid(a, b, present, carried);
}

std::vector<int> PlanarMotionPlanner::bodiesAlong(const std::vector<PlanarConfig>& path,
                                                  const std::vector<int>& candidates,
                                                  const std::optional<CarriedBody>& carried) const {
  return impl_->engine.bodiesAlong(path, candidates, carried);
}

PlanarResult PlanarMotionPlanner::plan(const PlanarQuery& query, Clock::time_point deadline) {
  return impl_->engine.plan(query, deadline);
}

PlanarConfig interpolate(const PlanarConfig& a, const PlanarConfig& b, double t) {
  if (t <= 0.0) return a;
  if (t >= 1.0) return b;
  PlanarConfig q;
  q.head<2>() = a.head<2>() + t * (b.head<2>() - a.head<2>());
  q.z() = wrapAngle(a.z() + t * wrapAngle(b.z() - a.z()));
  return q;
}

int segmentsFor(const PlanarConfig& a, const PlanarConfig& b, double step_m, double step_rad) {
  if (!(step_m > 0.0) || !(step_rad > 0.0))
    throw GeometryError("segmentsFor: the steps must be positive");
  if (!a.allFinite() || !b.allFinite())
    throw GeometryError("segmentsFor: configurations must be finite");
  const double n = std::max({1.0, std::ceil((b.head<2>() - a.head<2>()).norm() / step_m),
                             std::ceil(std::abs(wrapAngle(b.z() - a.z())) / step_rad)});
  if (n > std::numeric_limits<int>::max() / 2)
    throw GeometryError("segmentsFor: the motion needs too many segments at this resolution");
  return static_cast<int>(n);
}

double pathLength(const std::vector<PlanarConfig>& path, double rotation_weight_m) {
  double length = 0.0;
  for (size_t k = 0; k + 1 < path.size(); ++k)
    length += (path[k + 1].head<2>() - path[k].head<2>()).norm() +
              rotation_weight_m * std::abs(wrapAngle(path[k + 1].z() - path[k].z()));
  return length;
}

}  // namespace weave::geometry
