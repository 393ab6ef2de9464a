#include "weave/placement_graph/placement_graph.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <tuple>

#include "weave/geometry/collision_scene.h"
#include "weave/problem/problem_scene.h"

namespace weave::placement_graph {
namespace {

using geometry::PlanarConfig;

double yawOf(const Isometry3d& X) { return std::atan2(X.linear()(1, 0), X.linear()(0, 0)); }

// Half extents of a shape in its own frame (x, y, z) and its lowest z.
struct Extents {
  double hx, hy, bottom_z, radius_xy;
};
Extents extentsOf(const geometry::Shape& shape) {
  const geometry::Aabb b = geometry::boundsOf(shape, Isometry3d::Identity());
  Extents e;
  e.hx = std::max(-b.min_m.x(), b.max_m.x());
  e.hy = std::max(-b.min_m.y(), b.max_m.y());
  e.bottom_z = b.min_m.z();
  e.radius_xy = std::hypot(e.hx, e.hy);
  return e;
}

template <class F>
void forCells(const TrafficMap& t, const Vector2d& p, double radius_m, F f) {
  const int i0 = std::max(0, static_cast<int>(std::floor((p.x() - radius_m - t.origin_m.x()) / t.cell_m)));
  const int i1 = std::min(t.nx - 1, static_cast<int>(std::floor((p.x() + radius_m - t.origin_m.x()) / t.cell_m)));
  const int j0 = std::max(0, static_cast<int>(std::floor((p.y() - radius_m - t.origin_m.y()) / t.cell_m)));
  const int j1 = std::min(t.ny - 1, static_cast<int>(std::floor((p.y() + radius_m - t.origin_m.y()) / t.cell_m)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      // The cell counts when it comes within radius_m of p.
      const Vector2d lo = t.origin_m + t.cell_m * Vector2d(i, j);
      const Vector2d nearest = p.cwiseMax(lo).cwiseMin(lo + Vector2d::Constant(t.cell_m));
      if ((nearest - p).norm() <= radius_m) f(j * t.nx + i);
    }
}

class Builder {
 public:
  Builder(const Problem& problem, const PlacementGraphOptions& options, geometry::Clock::time_point deadline)
      : problem_(problem), options_(options), rng_(options.seed), deadline_(deadline) {}

  PlacementGraph build() {
    PlacementGraph g;
    g.problem = &problem_;
    if (problem_.robots.size() != 1)
      throw UnsupportedProblem("weave solve handles exactly one robot for now; the problem has " +
                               std::to_string(problem_.robots.size()));
    const Robot& robot = problem_.robots[0];
    if (robot.kind != RobotKind::PlanarFootprint)
      throw UnsupportedProblem("robot '" + robot.name +
                               "' is a URDF robot; weave solve plans for planar footprint robots for now");
    for (const Goal& goal : problem_.goals)
      if (goal.kind == GoalKind::Fact)
        throw UnsupportedProblem("goal fact " + goal.fact + " needs the PDDL layer, which weave solve does not have yet");
    robot_ = &robot;
    footprint_ = *robot.model->footprint();
    front_m_ = frontExtent(footprint_);
    robot_radius_m_ = footprint_.circumradius();
    const double height_m = geometry::boundsOf(robot.model->links()[0].collision, Isometry3d::Identity()).max_m.z();

    std::vector<std::pair<std::vector<geometry::Geometry>, Isometry3d>> world;
    for (const Obstacle& o : problem_.obstacles) world.push_back({{{o.shape, Isometry3d::Identity()}}, o.X_WO});
    for (const Container& c : problem_.containers) world.push_back({c.walls(), c.X_WC});
    g.planner = std::make_unique<geometry::PlanarMotionPlanner>(world, problem_.floor_min_m, problem_.floor_max_m,
                                                                 footprint_, height_m, options_.planner);
    planner_ = g.planner.get();
    robot_height_m_ = height_m;
    if (options_.free_space) {
      std::vector<geometry::RoundedPolygon> obstacles;
      for (const auto& [geometries, X_WB] : world)
        for (const geometry::Geometry& geo : geometries) {
          const auto parts = floorParts(geo.shape, X_WB * geo.X_BG);
          obstacles.insert(obstacles.end(), parts.begin(), parts.end());
        }
      geometry::FreeSpaceOptions fs_options = options_.free_space_options;
      fs_options.min_component_area_m2 = options_.split_min_area_m2;
      g.free_space = std::make_unique<geometry::FreeSpace>(problem_.floor_min_m, problem_.floor_max_m, obstacles,
                                                           geometry::robotParts(footprint_), geometry::FreeSpaceBound::Inner,
                                                           fs_options);
      free_space_ = g.free_space.get();
      for (const Object& o : problem_.objects)
        initial_movables_.push_back(free_space_->addMovable(o.name + "@initial", floorParts(o.shape, o.X_WO_initial)));
    }
    if (options_.foresighted_placement) computeTraffic(g);
    if (g.timed_out) return g;
    // Objects against the static world and each other (plain collision with the loader's
    // contact tolerance, as the validator checks them).
    static_scene_ = buildScene(problem_);
    for (std::size_t i = 0; i < problem_.objects.size(); ++i) static_scene_.scene.setEnabled(static_scene_.object_bodies[i], false);
    for (geometry::BodyId b : static_scene_.scene.robotBodies(static_scene_.robots[0])) static_scene_.scene.setEnabled(b, false);

    g.task.robot_hands = robot.hands;
    addConfig(g, {robot.q_start[0], robot.q_start[1], robot.q_start[2]}, "start");
    g.task.start_config = 0;

    for (std::size_t o = 0; o < problem_.objects.size(); ++o) addObject(g, static_cast<int>(o));
    addRobotGoals(g);
    pruneUnreachable(g);
    if (g.timed_out) return g;
    computeConflicts(g);
    computeMotionCosts(g);
    findInfeasibility(g);
    return g;
  }

 private:
  // The floor projection (inner bound) of a shape the robot's prism can touch: none above it.
  std::vector<geometry::RoundedPolygon> floorParts(const geometry::Shape& shape, const Isometry3d& X_WG) const {
    if (geometry::boundsOf(shape, X_WG).min_m.z() >= robot_height_m_) return {};
    return geometry::floorProjection(shape, X_WG, geometry::FreeSpaceBound::Inner);
  }

  // Traffic: paths planned in the static world between sampled free poses; every cell the
  // footprint sweeps counts once per path.
  void computeTraffic(PlacementGraph& g) {
    bool needed = false;
    for (const Goal& goal : problem_.goals) needed = needed || goal.kind == GoalKind::ObjectIn;
    if (!needed || options_.traffic_paths <= 0) return;
    TrafficMap& t = g.traffic;
    t.origin_m = problem_.floor_min_m;
    t.cell_m = options_.traffic_cell_m;
    const Vector2d size = problem_.floor_max_m - problem_.floor_min_m;
    t.nx = std::max(1, static_cast<int>(std::ceil(size.x() / t.cell_m)));
    t.ny = std::max(1, static_cast<int>(std::ceil(size.y() / t.cell_m)));
    std::vector<int> counts(static_cast<std::size_t>(t.nx) * t.ny, 0);
    std::mt19937 rng(options_.seed * 7919u + 17u);  // its own stream: other sampling is unchanged
    std::uniform_real_distribution<double> ux(problem_.floor_min_m.x(), problem_.floor_max_m.x());
    std::uniform_real_distribution<double> uy(problem_.floor_min_m.y(), problem_.floor_max_m.y());
    std::uniform_real_distribution<double> ut(-M_PI, M_PI);
    auto sample = [&]() -> std::optional<PlanarConfig> {
      for (int i = 0; i < 200; ++i) {
        const PlanarConfig q(ux(rng), uy(rng), ut(rng));
        if (planner_->isValid(q, {}, std::nullopt)) return q;
      }
      return std::nullopt;
    };
    for (int i = 0; i < options_.traffic_paths; ++i) {
      const auto a = sample(), b = sample();
      if (!a || !b) break;
      geometry::PlanarQuery query;
      query.start = *a;
      query.goal = *b;
      const geometry::PlanarResult r = planner_->plan(query, deadline_);
      if (r.status == geometry::PlanarStatus::Timeout) {
        g.timed_out = true;
        return;
      }
      if (r.status != geometry::PlanarStatus::Found) continue;
      std::set<int> crossed;
      for (std::size_t k = 0; k + 1 < r.path.size(); ++k) {
        const int n = std::max(1, static_cast<int>(std::ceil((r.path[k + 1] - r.path[k]).head<2>().norm() / (t.cell_m / 2))));
        for (int j = 0; j <= n; ++j) {
          const Vector2d p = geometry::interpolate(r.path[k], r.path[k + 1], double(j) / n).head<2>();
          forCells(t, p, robot_radius_m_, [&](int cell) { crossed.insert(cell); });
        }
      }
      for (int cell : crossed) ++counts[cell];
      ++t.paths;
    }
    t.traffic.assign(counts.size(), 0.0);
    for (std::size_t i = 0; i < counts.size(); ++i) t.traffic[i] = t.paths > 0 ? double(counts[i]) / t.paths : 0.0;
  }

  static double frontExtent(const geometry::Footprint& f) {
    if (f.isDisk()) return f.radius_m;
    double m = 0;
    for (const Vector2d& v : f.polygon_m) m = std::max(m, v.x());
    return m;
  }

  bool hasGoal(const std::string& object) const {
    for (const Goal& goal : problem_.goals)
      if (goal.kind == GoalKind::ObjectIn && goal.subject == object) return true;
    return false;
  }

  int addConfig(PlacementGraph& g, const PlanarConfig& q, const std::string& label) {
    const auto key = std::make_tuple(std::lround(q.x() * 1e5), std::lround(q.y() * 1e5),
                                     std::lround(geometry::wrapAngle(q.z()) * 1e5));
    auto it = config_index_.find(key);
    if (it != config_index_.end()) return it->second;
    const int id = static_cast<int>(g.configs.size());
    g.configs.push_back({PlanarConfig(q.x(), q.y(), geometry::wrapAngle(q.z())), label});
    config_index_[key] = id;
    g.task.num_configs = id + 1;
    return id;
  }

  // Is the object free of the static world at X_WO and inside the floor?
  bool objectPoseValid(int object, const Isometry3d& X_WO) {
    const Object& o = problem_.objects[object];
    const geometry::Aabb b = geometry::boundsOf(o.shape, X_WO);
    if (b.min_m.x() < problem_.floor_min_m.x() || b.min_m.y() < problem_.floor_min_m.y() ||
        b.max_m.x() > problem_.floor_max_m.x() || b.max_m.y() > problem_.floor_max_m.y())
      return false;
    geometry::CollisionScene& s = static_scene_.scene;
    const geometry::BodyId body = static_scene_.object_bodies[object];
    s.setEnabled(body, true);
    s.setBodyPose(body, X_WO);
    bool ok = true;
    for (const geometry::CollisionPair& c : s.findCollisions(body))
      if (s.distance(c.a, c.b).distance_m < -kContactTolerance_m) ok = false;
    s.setEnabled(body, false);
    return ok;
  }

  // Base pose facing the object at X_WO from grasp side k, nearest first within reach. With
  // `carried`, the pose must also be free while holding the object (the carrying robot keeps a
  // larger clearance margin, so a pose that is only just free would not be a transfer's end).
  std::optional<PlanarConfig> accessConfig(const Extents& e, const Isometry3d& X_WO, int k,
                                           const std::optional<geometry::CarriedBody>& carried = std::nullopt) {
    const double theta = yawOf(X_WO) + k * M_PI / 2;
    const double h = (k % 2 == 0) ? e.hx : e.hy;
    const Vector2d dir(std::cos(theta), std::sin(theta));
    const Vector2d p = X_WO.translation().head<2>();
    for (double d = front_m_ + h + options_.approach_gap_m; d <= front_m_ + h + robot_->reach_m + 1e-9; d += 0.02) {
      const Vector2d base = p - d * dir;
      const PlanarConfig q(base.x(), base.y(), theta);
      if (planner_->isValid(q, {}, std::nullopt) && (!carried || planner_->isValid(q, {}, carried))) return q;
    }
    return std::nullopt;
  }

  int addPlacement(PlacementGraph& g, int object, const Isometry3d& X_WO, const std::string& label, int target) {
    ObjectGraph& og = g.objects[object];
    const int p = static_cast<int>(og.placements.size());
    og.placements.push_back({X_WO, label, target});
    og.placement_body.push_back(planner_->addPlacementBody(
        problem_.objects[object].name + "@p" + std::to_string(p), {{problem_.objects[object].shape, Isometry3d::Identity()}}, X_WO));
    const Extents e = extentsOf(problem_.objects[object].shape);
    if (free_space_)
      og.free_space_body.push_back(free_space_->addMovable(problem_.objects[object].name + "@p" + std::to_string(p),
                                                           floorParts(problem_.objects[object].shape, X_WO)));
    const double traffic = g.traffic.empty() ? 0.0 : g.traffic.costAt(X_WO.translation().head<2>(), e.radius_xy);
    og.placement_traffic.push_back(traffic);
    // Putting an object down where paths run costs later motions: intermediates pay for it.
    const double access_cost = 1.0 + (label == "intermediate" ? options_.traffic_weight_m * traffic : 0.0);
    // Clutter without a goal is only ever pushed aside, never grasped.
    const bool graspable = !problem_.objects[object].clutter || !g.task.objects[object].goal_placements.empty() ||
                           hasGoal(problem_.objects[object].name);
    for (int k = 0; k < 4 && graspable; ++k) {
      const int grasp = og.symmetric ? 0 : k;
      if (const auto q = accessConfig(e, X_WO, k, g.carried(object, grasp))) {
        const int c = addConfig(g, *q, "access " + problem_.objects[object].name + "@p" + std::to_string(p) + " side" + std::to_string(k));
        g.task.accesses.push_back(Access{object, p, grasp, c, access_cost});
      }
    }
    g.task.objects[object].num_placements = p + 1;
    return p;
  }

  // Spots on a grid over a polygon at height z for an object of extents e with yaw `yaw`: as many
  // as fit side by side, centered, nearest to the middle first.
  std::vector<Isometry3d> spots(const std::vector<Vector2d>& polygon, double z, double yaw, const Extents& e) {
    const Eigen::Rotation2Dd R(yaw);
    Vector2d lo = Vector2d::Constant(1e18), hi = Vector2d::Constant(-1e18);
    for (const Vector2d& v : polygon) {
      const Vector2d local = R.inverse() * v;
      lo = lo.cwiseMin(local);
      hi = hi.cwiseMax(local);
    }
    const Vector2d pitch(2 * e.hx + options_.spot_gap_m, 2 * e.hy + options_.spot_gap_m);
    const Vector2d size = hi - lo;
    const int nx = std::max(1, static_cast<int>(std::floor((size.x() - 2 * e.hx) / pitch.x() + 1e-9)) + 1);
    const int ny = std::max(1, static_cast<int>(std::floor((size.y() - 2 * e.hy) / pitch.y() + 1e-9)) + 1);
    const Vector2d center = (lo + hi) / 2;
    std::vector<std::pair<double, Isometry3d>> ranked;
    for (int i = 0; i < nx; ++i) {
      for (int j = 0; j < ny; ++j) {
        const Vector2d local = center + Vector2d((i - (nx - 1) / 2.0) * pitch.x(), (j - (ny - 1) / 2.0) * pitch.y());
        bool inside = true;
        for (double sx : {-1.0, 1.0})
          for (double sy : {-1.0, 1.0})
            inside = inside && pointInPolygon(R * (local + Vector2d(sx * e.hx, sy * e.hy)), polygon);
        if (!inside) continue;
        const Vector2d c = R * local;
        ranked.push_back({(local - center).norm(), geometry::poseFromXyzRpy({c.x(), c.y(), z - e.bottom_z}, {0, 0, yaw})});
      }
    }
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Isometry3d> out;
    for (const auto& entry : ranked) {
      out.push_back(entry.second);
      if (static_cast<int>(out.size()) >= options_.max_spots_per_target) break;
    }
    return out;
  }

  void addObject(PlacementGraph& g, int o) {
    const Object& obj = problem_.objects[o];
    const Extents e = extentsOf(obj.shape);
    g.objects.emplace_back();
    ObjectGraph& og = g.objects.back();
    ObjectDomain dom;
    dom.name = obj.name;
    dom.hands = static_cast<int>(obj.hands);
    dom.clutter = obj.clutter;
    dom.initial_placement = 0;
    g.task.objects.push_back(dom);
    // A square box, a cylinder or a sphere looks the same from its four sides: one grasp then
    // serves every side, and the object turns with the robot (by multiples of 90 degrees).
    og.symmetric = std::holds_alternative<geometry::Cylinder>(obj.shape) ||
                   std::holds_alternative<geometry::Sphere>(obj.shape) ||
                   (std::holds_alternative<geometry::Box>(obj.shape) && std::abs(e.hx - e.hy) < 1e-9);
    for (int k = 0; k < (og.symmetric ? 1 : 4); ++k) {
      GraspInfo gi;
      gi.name = "side" + std::to_string(k);
      gi.relative_yaw_rad = -k * M_PI / 2;
      const double h = (k % 2 == 0) ? e.hx : e.hy;
      gi.X_BO_carry = geometry::poseFromXyzRpy({front_m_ + h + options_.carry_gap_m, 0, robot_->carry_height_m - e.bottom_z},
                                               {0, 0, gi.relative_yaw_rad});
      og.grasps.push_back(gi);
    }
    og.carried_body = planner_->addCarriedBody(obj.name + "@carried", {{obj.shape, Isometry3d::Identity()}});
    addPlacement(g, o, obj.X_WO_initial, "initial", -1);

    std::vector<std::string> targets;
    for (const Goal& goal : problem_.goals)
      if (goal.kind == GoalKind::ObjectIn && goal.subject == obj.name) targets.push_back(goal.target);
    for (const std::string& t : targets) {
      std::vector<Vector2d> poly;
      double z = 0, yaw = 0;
      int target = -1;
      if (const Region* r = problem_.findRegion(t)) {
        poly = r->polygon_W_m;
        z = r->z_m;
        target = static_cast<int>(r - problem_.regions.data());
      } else if (const Container* c = problem_.findContainer(t)) {
        poly = c->innerPolygon_W();
        z = c->innerBottomZ_m();
        yaw = yawOf(c->X_WC);
        target = -2 - static_cast<int>(c - problem_.containers.data());
      }
      for (const Isometry3d& X : spots(poly, z, yaw, e))
        if (objectPoseValid(o, X)) addPlacement(g, o, X, "in " + t, target);
    }
    if (!targets.empty()) {
      for (int p = 0; p < static_cast<int>(og.placements.size()); ++p) {
        bool all = true;
        for (const std::string& t : targets) all = all && objectIn(problem_, obj, og.placements[p].X_WO, t);
        if (all) g.task.objects[o].goal_placements.push_back(p);
      }
    }
    if (!targets.empty()) addIntermediates(g, o, e);
    if (obj.clutter) addPushes(g, o, e);
  }

  void addIntermediates(PlacementGraph& g, int o, const Extents& e) {
    if (options_.foresighted_placement && !g.traffic.empty()) {
      addForesightedIntermediates(g, o, e);
      return;
    }
    std::uniform_real_distribution<double> ux(problem_.floor_min_m.x() + e.radius_xy, problem_.floor_max_m.x() - e.radius_xy);
    std::uniform_real_distribution<double> uy(problem_.floor_min_m.y() + e.radius_xy, problem_.floor_max_m.y() - e.radius_xy);
    std::uniform_int_distribution<int> uyaw(0, 7);
    int added = 0;
    for (int attempt = 0; attempt < 400 && added < options_.intermediate_per_object; ++attempt) {
      const double x = ux(rng_), y = uy(rng_), yaw = uyaw(rng_) * M_PI / 4;
      const Isometry3d X = geometry::poseFromXyzRpy({x, y, -e.bottom_z}, {0, 0, yaw});
      if (!objectPoseValid(o, X)) continue;
      // Not on another object's initial pose.
      bool clear = true;
      for (std::size_t other = 0; other < problem_.objects.size(); ++other) {
        if (static_cast<int>(other) == o) continue;
        const double r = extentsOf(problem_.objects[other].shape).radius_xy;
        if ((problem_.objects[other].X_WO_initial.translation().head<2>() - X.translation().head<2>()).norm() < r + e.radius_xy)
          clear = false;
      }
      if (!clear) continue;
      int accesses = 0;
      for (int k = 0; k < 4; ++k) accesses += accessConfig(e, X, k, g.carried(o, g.objects[o].symmetric ? 0 : k)) ? 1 : 0;
      if (accesses == 0) continue;
      addPlacement(g, o, X, "intermediate", -1);
      ++added;
    }
  }

  // Section VII of Kaiser et al.: candidates sampled as above; dropped when they split a component
  // of free space or lie in another component than the object (both with every other object where
  // it starts: from there it could not be carried to them); the lowest traffic kept, nearer ones
  // first among equals (the paper samples near the robot).
  void addForesightedIntermediates(PlacementGraph& g, int o, const Extents& e) {
    std::uniform_real_distribution<double> ux(problem_.floor_min_m.x() + e.radius_xy, problem_.floor_max_m.x() - e.radius_xy);
    std::uniform_real_distribution<double> uy(problem_.floor_min_m.y() + e.radius_xy, problem_.floor_max_m.y() - e.radius_xy);
    std::uniform_int_distribution<int> uyaw(0, 7);
    std::vector<int> others;
    for (std::size_t k = 0; k < initial_movables_.size(); ++k)
      if (static_cast<int>(k) != o) others.push_back(initial_movables_[k]);
    std::set<int> home;  // components of the object's own accesses
    if (free_space_)
      for (const Access& a : g.task.accesses)
        if (a.object == o && a.placement == 0) home.insert(free_space_->component(g.configs[a.config].q, others));
    const Vector2d p0 = problem_.objects[o].X_WO_initial.translation().head<2>();
    std::vector<std::tuple<double, int, Isometry3d>> candidates;  // score, order, pose
    for (int attempt = 0; attempt < 400 && static_cast<int>(candidates.size()) < options_.intermediate_candidates; ++attempt) {
      const double x = ux(rng_), y = uy(rng_), yaw = uyaw(rng_) * M_PI / 4;
      const Isometry3d X = geometry::poseFromXyzRpy({x, y, -e.bottom_z}, {0, 0, yaw});
      if (!objectPoseValid(o, X)) continue;
      bool clear = true;
      for (std::size_t other = 0; other < problem_.objects.size(); ++other) {
        if (static_cast<int>(other) == o) continue;
        const double r = extentsOf(problem_.objects[other].shape).radius_xy;
        if ((problem_.objects[other].X_WO_initial.translation().head<2>() - X.translation().head<2>()).norm() < r + e.radius_xy)
          clear = false;
      }
      if (!clear) continue;
      int accesses = 0;
      bool at_home = home.empty();
      for (int k = 0; k < 4; ++k)
        if (const auto q = accessConfig(e, X, k, g.carried(o, g.objects[o].symmetric ? 0 : k))) {
          ++accesses;
          at_home = at_home || home.count(free_space_->component(*q, others)) > 0;
        }
      if (accesses == 0 || !at_home) continue;
      const double score = g.traffic.costAt(X.translation().head<2>(), e.radius_xy) +
                           options_.intermediate_distance_weight * (X.translation().head<2>() - p0).norm();
      candidates.emplace_back(score, static_cast<int>(candidates.size()), X);
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const auto& a, const auto& b) { return std::tie(std::get<0>(a), std::get<1>(a)) < std::tie(std::get<0>(b), std::get<1>(b)); });
    // The split test is the expensive one: only as far down the ranking as needed.
    int added = 0;
    for (std::size_t i = 0; i < candidates.size() && added < options_.intermediate_per_object; ++i) {
      const Isometry3d& X = std::get<2>(candidates[i]);
      if (free_space_) {
        const int m = free_space_->addMovable(problem_.objects[o].name + "@candidate", floorParts(problem_.objects[o].shape, X));
        if (free_space_->splits(m, others)) continue;
      }
      addPlacement(g, o, X, "intermediate", -1);
      ++added;
    }
  }

  void addPushes(PlacementGraph& g, int o, const Extents& e) {
    const Isometry3d X0 = problem_.objects[o].X_WO_initial;
    // Four directions, a short and a long push each: a short push can leave the object where it
    // blocks the way on.
    for (int i = 0; i < 8; ++i) {
      const int k = i % 4;
      const double distance = options_.push_distance_m * (i < 4 ? 1.0 : 2.0);
      const double psi = k * M_PI / 2;
      const Vector2d dir(std::cos(psi), std::sin(psi));
      Isometry3d X1 = X0;
      X1.translation().head<2>() += distance * dir;
      bool ok = true;
      for (double s = 0.25; s <= 1.0 + 1e-9 && ok; s += 0.25) {
        Isometry3d Xs = X0;
        Xs.translation().head<2>() += s * distance * dir;
        ok = objectPoseValid(o, Xs);
      }
      if (!ok) continue;
      const double h = std::abs(dir.x()) > 0.5 ? e.hx : e.hy;  // approximate for yawed objects
      const Vector2d base = X0.translation().head<2>() - (front_m_ + std::max(h, e.radius_xy) + options_.approach_gap_m) * dir;
      const PlanarConfig q(base.x(), base.y(), psi);
      if (!planner_->isValid(q, {}, std::nullopt)) continue;
      const int c = addConfig(g, q, "push " + problem_.objects[o].name + " dir" + std::to_string(k) + (i < 4 ? " short" : " long"));
      const int to = addPlacement(g, o, X1, "pushed", -1);
      g.task.pushes.push_back({o, 0, to, c, 1.0});
      push_sweeps_.push_back({o, to, X0, X1});
    }
  }

  void addRobotGoals(PlacementGraph& g) {
    for (const Goal& goal : problem_.goals) {
      if (goal.kind == GoalKind::RobotAt) {
        const PlanarConfig q = goal.pose_xyt;
        if (planner_->isValid(q, {}, std::nullopt)) g.task.goal_configs.push_back(addConfig(g, q, "goal"));
      } else if (goal.kind == GoalKind::RobotIn) {
        const Region& r = *problem_.findRegion(goal.target);
        Vector2d c = Vector2d::Zero();
        for (const Vector2d& v : r.polygon_W_m) c += v / static_cast<double>(r.polygon_W_m.size());
        std::vector<Vector2d> candidates{c};
        for (const Vector2d& v : r.polygon_W_m) candidates.push_back(c + 0.5 * (v - c));
        for (const Vector2d& p : candidates)
          for (int k = 0; k < 4; ++k) {
            const PlanarConfig q(p.x(), p.y(), k * M_PI / 2);
            if (pointInPolygon(p, r.polygon_W_m) && planner_->isValid(q, {}, std::nullopt))
              g.task.goal_configs.push_back(addConfig(g, q, "goal in " + r.name));
          }
      }
    }
    std::sort(g.task.goal_configs.begin(), g.task.goal_configs.end());
    g.task.goal_configs.erase(std::unique(g.task.goal_configs.begin(), g.task.goal_configs.end()), g.task.goal_configs.end());
  }

  // Drops accesses, pushes and goal configurations whose base configuration the empty-handed
  // robot cannot reach from its start even with no object in the way: no object can make them
  // reachable. A straight motion from a configuration already reached decides most; the rest
  // take one planner query from the start.
  void pruneUnreachable(PlacementGraph& g) {
    const int n = g.task.num_configs;
    std::vector<char> used(n, 0);
    for (const Access& a : g.task.accesses) used[a.config] = 1;
    for (const Push& p : g.task.pushes) used[p.config] = 1;
    for (int c : g.task.goal_configs) used[c] = 1;
    const PlanarConfig& q0 = g.configs[g.task.start_config].q;
    std::vector<int> order;
    for (int c = 0; c < n; ++c)
      if (used[c] && c != g.task.start_config) order.push_back(c);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return (g.configs[a].q - q0).head<2>().norm() < (g.configs[b].q - q0).head<2>().norm();
    });
    std::vector<char> reachable(n, 0);
    reachable[g.task.start_config] = 1;
    std::vector<int> reached{g.task.start_config};
    for (int c : order) {
      const PlanarConfig& q = g.configs[c].q;
      std::vector<int> near = reached;
      std::partial_sort(near.begin(), near.begin() + std::min<std::size_t>(3, near.size()), near.end(), [&](int a, int b) {
        return (g.configs[a].q - q).head<2>().norm() < (g.configs[b].q - q).head<2>().norm();
      });
      bool ok = false;
      for (std::size_t i = 0; i < std::min<std::size_t>(3, near.size()) && !ok; ++i)
        ok = planner_->isMotionValid(g.configs[near[i]].q, q, {}, std::nullopt);
      if (!ok && free_space_) {
        // Not connected in the inner free space of the static world: proven unreachable.
        const geometry::Connectivity c = free_space_->connectivity(q0, q, {});
        if (c == geometry::Connectivity::Disconnected || c == geometry::Connectivity::GoalBlocked) {
          ++g.configs_pruned_by_free_space;
          continue;
        }
      }
      if (!ok) {
        geometry::PlanarQuery query;
        query.start = q0;
        query.goal = q;
        const geometry::PlanarStatus status = planner_->plan(query, deadline_).status;
        if (status == geometry::PlanarStatus::Timeout) {
          g.timed_out = true;
          return;
        }
        ok = status == geometry::PlanarStatus::Found;
      }
      if (ok) {
        reachable[c] = 1;
        reached.push_back(c);
      }
    }
    auto gone = [&](int c) { return !reachable[c]; };
    std::vector<Access>& acc = g.task.accesses;
    acc.erase(std::remove_if(acc.begin(), acc.end(), [&](const Access& a) { return gone(a.config); }), acc.end());
    auto& pushes = g.task.pushes;
    std::vector<Sweep> kept_sweeps;
    std::vector<Push> kept_pushes;
    for (std::size_t i = 0; i < pushes.size(); ++i)
      if (!gone(pushes[i].config)) {
        kept_pushes.push_back(pushes[i]);
        kept_sweeps.push_back(push_sweeps_[i]);
      }
    pushes = std::move(kept_pushes);
    push_sweeps_ = std::move(kept_sweeps);
    auto& goals = g.task.goal_configs;
    const bool had_goal_configs = !goals.empty();
    goals.erase(std::remove_if(goals.begin(), goals.end(), gone), goals.end());
    if (had_goal_configs && goals.empty()) unreachable_robot_goal_ = true;
    for (int c = 0; c < n; ++c)
      if (used[c] && !reachable[c]) g.configs[c].label += " (unreachable)";
  }

  void computeConflicts(PlacementGraph& g) {
    geometry::CollisionScene& s = static_scene_.scene;
    // Placement bodies for object-object overlap tests.
    std::vector<std::vector<geometry::BodyId>> bodies(g.objects.size());
    for (std::size_t o = 0; o < g.objects.size(); ++o)
      for (std::size_t p = 0; p < g.objects[o].placements.size(); ++p)
        bodies[o].push_back(s.addBody(problem_.objects[o].name + "#" + std::to_string(p), geometry::BodyKind::Movable,
                                      {{problem_.objects[o].shape, Isometry3d::Identity()}}, g.objects[o].placements[p].X_WO));
    auto overlap = [&](geometry::BodyId a, geometry::BodyId b) {
      return s.inCollision(a, b) && s.distance(a, b).distance_m < -kContactTolerance_m;
    };
    std::vector<Extents> ext;
    for (const Object& o : problem_.objects) ext.push_back(extentsOf(o.shape));
    for (std::size_t o1 = 0; o1 < g.objects.size(); ++o1)
      for (std::size_t o2 = o1 + 1; o2 < g.objects.size(); ++o2)
        for (std::size_t p1 = 0; p1 < g.objects[o1].placements.size(); ++p1)
          for (std::size_t p2 = 0; p2 < g.objects[o2].placements.size(); ++p2) {
            const double d = (g.objects[o1].placements[p1].X_WO.translation() - g.objects[o2].placements[p2].X_WO.translation()).head<2>().norm();
            if (d > ext[o1].radius_xy + ext[o2].radius_xy) continue;
            if (overlap(bodies[o1][p1], bodies[o2][p2]))
              g.task.placement_conflicts.push_back({{int(o1), int(p1)}, {int(o2), int(p2)}});
          }
    // Push sweeps: the pushed object's path against every other object's placements.
    for (const auto& sweep : push_sweeps_) {
      const Extents& e = ext[sweep.object];
      const Vector2d a = sweep.X0.translation().head<2>(), b = sweep.X1.translation().head<2>();
      const Vector2d mid = (a + b) / 2;
      const double len = (b - a).norm();
      Isometry3d X = geometry::poseFromXyzRpy({mid.x(), mid.y(), sweep.X0.translation().z()}, {0, 0, std::atan2((b - a).y(), (b - a).x())});
      const geometry::Aabb ob = geometry::boundsOf(problem_.objects[sweep.object].shape, Isometry3d::Identity());
      const geometry::BodyId swept = s.addBody("sweep" + std::to_string(s.numBodies()), geometry::BodyKind::Movable,
                                               {{geometry::Box{{len + 2 * e.radius_xy, 2 * e.radius_xy, ob.max_m.z() - ob.min_m.z()}}, Isometry3d::Identity()}}, X);
      for (std::size_t o2 = 0; o2 < g.objects.size(); ++o2) {
        if (static_cast<int>(o2) == sweep.object) continue;
        for (std::size_t p2 = 0; p2 < g.objects[o2].placements.size(); ++p2)
          if (overlap(swept, bodies[o2][p2]))
            g.task.placement_conflicts.push_back({{sweep.object, sweep.to}, {int(o2), int(p2)}});
      }
      s.setEnabled(swept, false);
    }
    for (auto& v : bodies)
      for (geometry::BodyId b : v) s.setEnabled(b, false);
    // Base configurations against placements, with the planner's own validity test.
    for (int c = 0; c < g.task.num_configs; ++c)
      for (std::size_t o = 0; o < g.objects.size(); ++o)
        for (std::size_t p = 0; p < g.objects[o].placements.size(); ++p) {
          const double d = (g.configs[c].q.head<2>() - g.objects[o].placements[p].X_WO.translation().head<2>()).norm();
          if (d > robot_radius_m_ + ext[o].radius_xy + 0.05) continue;
          if (!planner_->isValid(g.configs[c].q, {g.objects[o].placement_body[p]}, std::nullopt))
            g.task.config_conflicts.push_back({c, {int(o), int(p)}});
        }
  }

  void computeMotionCosts(PlacementGraph& g) {
    const int n = g.task.num_configs;
    if (n > 3000) return;
    g.task.motion_cost.assign(static_cast<std::size_t>(n) * n, 0.0);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        g.task.motion_cost[static_cast<std::size_t>(a) * n + b] =
            (g.configs[a].q.head<2>() - g.configs[b].q.head<2>()).norm() +
            options_.planner.rotation_weight_m * std::abs(geometry::wrapAngle(g.configs[a].q.z() - g.configs[b].q.z()));
  }

  void findInfeasibility(PlacementGraph& g) {
    {
      std::vector<int> present, colliding;
      for (std::size_t o = 0; o < g.objects.size(); ++o) present.push_back(g.objects[o].placement_body[0]);
      if (!planner_->isValid(g.configs[g.task.start_config].q, present, std::nullopt, &colliding)) {
        std::string names;
        for (int b : colliding)
          for (std::size_t o = 0; o < g.objects.size(); ++o)
            if (g.objects[o].placement_body[0] == b) names += " '" + problem_.objects[o].name + "'";
        g.infeasible_reason = "robot '" + robot_->name + "' starts closer than the planner's clearance margin to" +
                              (names.empty() ? std::string(" the static world or the floor's edge") : names);
        return;
      }
    }
    bool robot_goal = false;
    for (const Goal& goal : problem_.goals) robot_goal = robot_goal || goal.kind == GoalKind::RobotAt || goal.kind == GoalKind::RobotIn;
    if (robot_goal && g.task.goal_configs.empty()) {
      g.infeasible_reason = unreachable_robot_goal_ ? "robot '" + robot_->name + "' cannot reach its goal from its start"
                                                    : "robot '" + robot_->name + "' has no free base pose at its goal";
      return;
    }
    for (std::size_t o = 0; o < g.task.objects.size(); ++o) {
      const ObjectDomain& d = g.task.objects[o];
      bool has_goal = false;
      for (const Goal& goal : problem_.goals) has_goal = has_goal || (goal.kind == GoalKind::ObjectIn && goal.subject == d.name);
      if (!has_goal) continue;
      if (std::find(d.goal_placements.begin(), d.goal_placements.end(), d.initial_placement) != d.goal_placements.end()) continue;
      if (d.hands > g.task.robot_hands) {
        g.infeasible_reason = "object '" + d.name + "' needs " + std::to_string(d.hands) + " hands; robot '" +
                              robot_->name + "' has " + std::to_string(g.task.robot_hands);
        return;
      }
      auto accessible = [&](int p) {
        return std::any_of(g.task.accesses.begin(), g.task.accesses.end(),
                           [&](const Access& a) { return a.object == int(o) && a.placement == p; });
      };
      if (!accessible(d.initial_placement)) {
        g.infeasible_reason = "object '" + d.name + "' cannot be picked up: no base pose within reach of it is free and reachable";
        return;
      }
      if (std::none_of(d.goal_placements.begin(), d.goal_placements.end(), accessible)) {
        g.infeasible_reason = d.goal_placements.empty()
                                  ? "object '" + d.name + "' fits nowhere in its goal target"
                                  : "object '" + d.name + "' cannot be placed at its goal: no base pose within reach is free and reachable";
        return;
      }
    }
    checkGoalCapacity(g);
  }

  // Objects that must end in goal placements need distinct spots: if no assignment of objects to
  // reachable goal poses exists (a bipartite matching; placements at the same pose count as one
  // spot), no plan exists. A SAT solver would have to discover this pigeonhole at every horizon.
  void checkGoalCapacity(PlacementGraph& g) {
    std::map<std::tuple<long, long, long>, int> spot_of_pose;
    std::vector<std::vector<int>> spots_of;  // per object needing a move: reachable goal spots
    std::vector<int> objects;
    for (std::size_t o = 0; o < g.task.objects.size(); ++o) {
      const ObjectDomain& d = g.task.objects[o];
      if (d.goal_placements.empty()) continue;
      std::vector<int> spots;
      for (int p : d.goal_placements) {
        const bool reachable = p == d.initial_placement ||
                               std::any_of(g.task.accesses.begin(), g.task.accesses.end(),
                                           [&](const Access& a) { return a.object == int(o) && a.placement == p; });
        if (!reachable) continue;
        const Vector3d t = g.objects[o].placements[p].X_WO.translation();
        const auto key = std::make_tuple(std::lround(t.x() * 1e4), std::lround(t.y() * 1e4), std::lround(t.z() * 1e4));
        auto [it, fresh] = spot_of_pose.emplace(key, static_cast<int>(spot_of_pose.size()));
        (void)fresh;
        spots.push_back(it->second);
      }
      spots_of.push_back(spots);
      objects.push_back(static_cast<int>(o));
    }
    std::vector<int> owner(spot_of_pose.size(), -1);
    std::function<bool(int, std::vector<char>&)> augment = [&](int i, std::vector<char>& seen) {
      for (int sp : spots_of[i]) {
        if (seen[sp]) continue;
        seen[sp] = 1;
        if (owner[sp] < 0 || augment(owner[sp], seen)) {
          owner[sp] = i;
          return true;
        }
      }
      return false;
    };
    for (std::size_t i = 0; i < spots_of.size(); ++i) {
      std::vector<char> seen(spot_of_pose.size(), 0);
      if (!augment(static_cast<int>(i), seen)) {
        g.infeasible_reason = "the goal targets cannot hold every object within reach: no free reachable spot is left for '" +
                              g.task.objects[objects[i]].name + "'";
        return;
      }
    }
  }

  struct Sweep {
    int object, to;
    Isometry3d X0, X1;
  };


  const Problem& problem_;
  PlacementGraphOptions options_;
  std::mt19937 rng_;
  const Robot* robot_ = nullptr;
  geometry::Footprint footprint_;
  double front_m_ = 0, robot_radius_m_ = 0;
  geometry::PlanarMotionPlanner* planner_ = nullptr;
  geometry::FreeSpace* free_space_ = nullptr;
  std::vector<int> initial_movables_;  // free-space movables of the objects where they start
  double robot_height_m_ = 0;
  ProblemScene static_scene_;
  std::map<std::tuple<long, long, long>, int> config_index_;
  std::vector<Sweep> push_sweeps_;
  bool unreachable_robot_goal_ = false;
  geometry::Clock::time_point deadline_;
};

}  // namespace

double TrafficMap::costAt(const Vector2d& p_m, double radius_m) const {
  double c = 0;
  forCells(*this, p_m, radius_m, [&](int cell) { c = std::max(c, traffic[cell]); });
  return c;
}

std::string PlacementGraph::placementName(int object, int placement) const {
  return problem->objects[object].name + "@p" + std::to_string(placement) + " (" + objects[object].placements[placement].label + ")";
}

PlacementGraph buildPlacementGraph(const Problem& problem, const PlacementGraphOptions& options,
                                   geometry::Clock::time_point deadline) {
  return Builder(problem, options, deadline).build();
}

}  // namespace weave::placement_graph
