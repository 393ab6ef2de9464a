#include "weave/placement_graph/multi_robot_graph.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>

#include "weave/problem/problem_scene.h"

namespace weave::placement_graph {
namespace {

using geometry::PlanarConfig;

double yawOf(const Isometry3d& X) { return std::atan2(X.linear()(1, 0), X.linear()(0, 0)); }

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

double frontExtent(const geometry::Footprint& f) {
  if (f.isDisk()) return f.radius_m;
  double m = 0;
  for (const Vector2d& v : f.polygon_m) m = std::max(m, v.x());
  return m;
}

// The robot's body as an obstacle for the others: its footprint extruded from z = 0 to height_m.
geometry::Geometry robotPrism(const geometry::Footprint& f, double height_m) {
  geometry::Geometry g;
  if (f.isDisk())
    g.shape = geometry::Cylinder{f.radius_m, height_m};
  else
    g.shape = geometry::Prism{f.polygon_m, height_m};
  g.X_BG = geometry::poseFromXyzRpy({0, 0, height_m / 2}, {0, 0, 0});
  return g;
}

class MultiBuilder {
 public:
  MultiBuilder(const Problem& problem, const PlacementGraphOptions& options, const MultiRobotOptions& multi,
               geometry::Clock::time_point deadline, const SymbolicLayer* symbolic)
      : p_(problem), o_(options), m_(multi), rng_(options.seed), deadline_(deadline), symbolic_(symbolic) {}

  MultiRobotGraph build() {
    MultiRobotGraph g;
    g.problem = &p_;
    for (const Robot& r : p_.robots)
      if (r.kind != RobotKind::PlanarFootprint)
        throw UnsupportedProblem("robot '" + r.name + "' is a URDF robot; several robots are planned for planar footprint robots only");
    for (const Object& ob : p_.objects)
      if (ob.clutter) throw UnsupportedProblem("clutter '" + ob.name + "': pushes are not planned with several robots yet");
    for (const Goal& goal : p_.goals)
      if (goal.kind != GoalKind::ObjectIn && goal.kind != GoalKind::RobotAt && !(goal.kind == GoalKind::Fact && symbolic_))
        throw UnsupportedProblem("with several robots weave solve plans object-in, robot-at and (with a PDDL domain) fact goals only");
    std::vector<bool> conditional(p_.obstacles.size(), false);
    if (symbolic_) {
      g.task.fluents = symbolic_->fluents;
      g.conditional = symbolic_->obstacles;
      for (const ConditionalObstacle& c : g.conditional) conditional[c.obstacle] = true;
    }

    std::vector<std::pair<std::vector<geometry::Geometry>, Isometry3d>> world;
    for (std::size_t i = 0; i < p_.obstacles.size(); ++i)
      if (!conditional[i]) world.push_back({{{p_.obstacles[i].shape, Isometry3d::Identity()}}, p_.obstacles[i].X_WO});
    for (const Container& c : p_.containers) world.push_back({c.walls(), c.X_WC});
    for (std::size_t r = 0; r < p_.robots.size(); ++r) {
      const Robot& robot = p_.robots[r];
      RobotGraph rg;
      rg.robot = static_cast<int>(r);
      const geometry::Footprint& f = *robot.model->footprint();
      rg.height_m = geometry::boundsOf(robot.model->links()[0].collision, Isometry3d::Identity()).max_m.z();
      rg.front_m = frontExtent(f);
      rg.radius_m = f.circumradius();
      geometry::PlanarPlannerOptions po = o_.planner;
      po.seed = o_.planner.seed + static_cast<std::uint32_t>(r);
      rg.planner = std::make_unique<geometry::PlanarMotionPlanner>(world, p_.floor_min_m, p_.floor_max_m, f, rg.height_m, po);
      for (const ConditionalObstacle& c : g.conditional) {
        const Obstacle& ob = p_.obstacles[c.obstacle];
        rg.conditional_body.push_back(rg.planner->addPlacementBody(ob.name, {{ob.shape, Isometry3d::Identity()}}, ob.X_WO));
      }
      g.robots.push_back(std::move(rg));
      RobotDomain d;
      d.name = robot.name;
      d.hands = robot.hands;
      d.start_config = addConfig(g, static_cast<int>(r), {robot.q_start[0], robot.q_start[1], robot.q_start[2]}, "start " + robot.name);
      g.task.robots.push_back(d);
    }
    static_scene_ = buildScene(p_);
    for (const RobotGraph& rg : g.robots) g_radius_.push_back(rg.radius_m);
    for (std::size_t i = 0; i < p_.objects.size(); ++i) static_scene_.scene.setEnabled(static_scene_.object_bodies[i], false);
    for (geometry::RobotId id : static_scene_.robots)
      for (geometry::BodyId b : static_scene_.scene.robotBodies(id)) static_scene_.scene.setEnabled(b, false);

    for (std::size_t ob = 0; ob < p_.objects.size(); ++ob) addObject(g, static_cast<int>(ob));
    addRobotGoals(g);
    for (std::size_t ob = 0; ob < p_.objects.size(); ++ob) {
      if (geometry::Clock::now() >= deadline_) {
        g.timed_out = true;
        return g;
      }
      if (hasGoal(p_.objects[ob].name)) addHandovers(g, static_cast<int>(ob));
    }
    if (symbolic_) addSymbolicActions(g);
    computeConflicts(g);
    computeMotionCosts(g);
    findInfeasibility(g);
    return g;
  }

 private:
  int addConfig(MultiRobotGraph& g, int robot, const PlanarConfig& q, const std::string& label) {
    const auto key = std::make_tuple(robot, std::lround(q.x() * 1e5), std::lround(q.y() * 1e5),
                                     std::lround(geometry::wrapAngle(q.z()) * 1e5));
    auto it = config_index_.find(key);
    if (it != config_index_.end()) return it->second;
    const int id = static_cast<int>(g.configs.size());
    g.configs.push_back({PlanarConfig(q.x(), q.y(), geometry::wrapAngle(q.z())), label});
    g.task.config_robot.push_back(robot);
    config_index_[key] = id;
    g.task.num_configs = id + 1;
    return id;
  }

  bool hasGoal(const std::string& object) const {
    for (const Goal& goal : p_.goals)
      if (goal.kind == GoalKind::ObjectIn && goal.subject == object) return true;
    return false;
  }

  bool objectPoseValid(int object, const Isometry3d& X_WO) {
    const Object& ob = p_.objects[object];
    const geometry::Aabb b = geometry::boundsOf(ob.shape, X_WO);
    if (b.min_m.x() < p_.floor_min_m.x() || b.min_m.y() < p_.floor_min_m.y() || b.max_m.x() > p_.floor_max_m.x() ||
        b.max_m.y() > p_.floor_max_m.y())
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

  // Robot r's base facing the object at X_WO from side k, nearest first within its reach, free
  // empty-handed and holding the object with grasp `grasp`.
  std::optional<PlanarConfig> accessConfig(const MultiRobotGraph& g, int r, int object, const Isometry3d& X_WO, int k) {
    const RobotGraph& rg = g.robots[r];
    const Extents e = extentsOf(p_.objects[object].shape);
    const double theta = yawOf(X_WO) + k * M_PI / 2;
    const double h = (k % 2 == 0) ? e.hx : e.hy;
    const Vector2d dir(std::cos(theta), std::sin(theta));
    const Vector2d c = X_WO.translation().head<2>();
    const int grasp = g.objects[object].symmetric ? 0 : k;
    const geometry::CarriedBody carried = g.carried(r, object, grasp);
    for (double d = rg.front_m + h + o_.approach_gap_m; d <= rg.front_m + h + p_.robots[r].reach_m + 1e-9; d += 0.02) {
      const Vector2d base = c - d * dir;
      const PlanarConfig q(base.x(), base.y(), theta);
      if (rg.planner->isValid(q, {}, std::nullopt) && rg.planner->isValid(q, {}, carried)) return q;
    }
    return std::nullopt;
  }

  int addPlacement(MultiRobotGraph& g, int object, const Isometry3d& X_WO, const std::string& label, int target) {
    ObjectGraph& og = g.objects[object];
    const int pl = static_cast<int>(og.placements.size());
    og.placements.push_back({X_WO, label, target});
    const std::string name = p_.objects[object].name + "@p" + std::to_string(pl);
    for (RobotGraph& rg : g.robots)
      rg.placement_body[object].push_back(rg.planner->addPlacementBody(name, {{p_.objects[object].shape, Isometry3d::Identity()}}, X_WO));
    if (hasGoal(p_.objects[object].name) || label == "initial")
      for (std::size_t r = 0; r < g.robots.size(); ++r) {
        if (static_cast<int>(p_.objects[object].hands) > p_.robots[r].hands) continue;
        for (int k = 0; k < 4; ++k)
          if (const auto q = accessConfig(g, static_cast<int>(r), object, X_WO, k)) {
            const int c = addConfig(g, static_cast<int>(r), *q, "access " + name + " side" + std::to_string(k));
            g.task.accesses.push_back(Access{object, pl, og.symmetric ? 0 : k, c, 1.0});
          }
      }
    g.task.objects[object].num_placements = pl + 1;
    return pl;
  }

  std::vector<Isometry3d> spots(const std::vector<Vector2d>& polygon, double z, double yaw, const Extents& e) {
    const Eigen::Rotation2Dd R(yaw);
    Vector2d lo = Vector2d::Constant(1e18), hi = Vector2d::Constant(-1e18);
    for (const Vector2d& v : polygon) {
      lo = lo.cwiseMin(R.inverse() * v);
      hi = hi.cwiseMax(R.inverse() * v);
    }
    const Vector2d pitch(2 * e.hx + o_.spot_gap_m, 2 * e.hy + o_.spot_gap_m);
    const int nx = std::max(1, static_cast<int>(std::floor((hi.x() - lo.x() - 2 * e.hx) / pitch.x() + 1e-9)) + 1);
    const int ny = std::max(1, static_cast<int>(std::floor((hi.y() - lo.y() - 2 * e.hy) / pitch.y() + 1e-9)) + 1);
    const Vector2d center = (lo + hi) / 2;
    std::vector<std::pair<double, Isometry3d>> ranked;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) {
        const Vector2d local = center + Vector2d((i - (nx - 1) / 2.0) * pitch.x(), (j - (ny - 1) / 2.0) * pitch.y());
        bool inside = true;
        for (double sx : {-1.0, 1.0})
          for (double sy : {-1.0, 1.0}) inside = inside && pointInPolygon(R * (local + Vector2d(sx * e.hx, sy * e.hy)), polygon);
        if (!inside) continue;
        const Vector2d c = R * local;
        ranked.push_back({(local - center).norm(), geometry::poseFromXyzRpy({c.x(), c.y(), z - e.bottom_z}, {0, 0, yaw})});
      }
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<Isometry3d> out;
    for (const auto& entry : ranked) {
      out.push_back(entry.second);
      if (static_cast<int>(out.size()) >= o_.max_spots_per_target) break;
    }
    return out;
  }

  void addObject(MultiRobotGraph& g, int ob) {
    const Object& obj = p_.objects[ob];
    const Extents e = extentsOf(obj.shape);
    g.objects.emplace_back();
    ObjectGraph& og = g.objects.back();
    ObjectDomain dom;
    dom.name = obj.name;
    dom.hands = static_cast<int>(obj.hands);
    g.task.objects.push_back(dom);
    og.symmetric = std::holds_alternative<geometry::Cylinder>(obj.shape) || std::holds_alternative<geometry::Sphere>(obj.shape) ||
                   (std::holds_alternative<geometry::Box>(obj.shape) && std::abs(e.hx - e.hy) < 1e-9);
    for (std::size_t r = 0; r < g.robots.size(); ++r) {
      RobotGraph& rg = g.robots[r];
      std::vector<GraspInfo> grasps;
      for (int k = 0; k < (og.symmetric ? 1 : 4); ++k) {
        GraspInfo gi;
        gi.name = "side" + std::to_string(k);
        gi.relative_yaw_rad = -k * M_PI / 2;
        const double h = (k % 2 == 0) ? e.hx : e.hy;
        gi.X_BO_carry = geometry::poseFromXyzRpy({rg.front_m + h + m_.carry_gap_m, 0, p_.robots[r].carry_height_m - e.bottom_z},
                                                 {0, 0, gi.relative_yaw_rad});
        grasps.push_back(gi);
      }
      rg.grasps.push_back(grasps);
      rg.carried_body.push_back(rg.planner->addCarriedBody(obj.name + "@carried", {{obj.shape, Isometry3d::Identity()}}));
      rg.placement_body.emplace_back();
    }
    addPlacement(g, ob, obj.X_WO_initial, "initial", -1);
    std::vector<std::string> targets;
    for (const Goal& goal : p_.goals)
      if (goal.kind == GoalKind::ObjectIn && goal.subject == obj.name) targets.push_back(goal.target);
    for (const std::string& t : targets) {
      std::vector<Vector2d> poly;
      double z = 0, yaw = 0;
      int target = -1;
      if (const Region* rg = p_.findRegion(t)) {
        poly = rg->polygon_W_m;
        z = rg->z_m;
        target = static_cast<int>(rg - p_.regions.data());
      } else if (const Container* c = p_.findContainer(t)) {
        poly = c->innerPolygon_W();
        z = c->innerBottomZ_m();
        yaw = yawOf(c->X_WC);
        target = -2 - static_cast<int>(c - p_.containers.data());
      }
      for (const Isometry3d& X : spots(poly, z, yaw, e))
        if (objectPoseValid(ob, X)) addPlacement(g, ob, X, "in " + t, target);
    }
    for (int pl = 0; pl < static_cast<int>(og.placements.size()) && !targets.empty(); ++pl) {
      bool all = true;
      for (const std::string& t : targets) all = all && objectIn(p_, obj, og.placements[pl].X_WO, t);
      if (all) g.task.objects[ob].goal_placements.push_back(pl);
    }
    // Intermediate placements: seeded samples on free floor, away from the other objects' initial
    // poses, with an access of at least one robot.
    std::uniform_real_distribution<double> ux(p_.floor_min_m.x() + e.radius_xy, p_.floor_max_m.x() - e.radius_xy);
    std::uniform_real_distribution<double> uy(p_.floor_min_m.y() + e.radius_xy, p_.floor_max_m.y() - e.radius_xy);
    std::uniform_int_distribution<int> uyaw(0, 7);
    int added = 0;
    for (int attempt = 0; attempt < 400 && added < o_.intermediate_per_object; ++attempt) {
      const Isometry3d X = geometry::poseFromXyzRpy({ux(rng_), uy(rng_), -e.bottom_z}, {0, 0, uyaw(rng_) * M_PI / 4});
      if (!objectPoseValid(ob, X)) continue;
      bool clear = true;
      for (std::size_t other = 0; other < p_.objects.size(); ++other)
        if (static_cast<int>(other) != ob &&
            (p_.objects[other].X_WO_initial.translation().head<2>() - X.translation().head<2>()).norm() <
                extentsOf(p_.objects[other].shape).radius_xy + e.radius_xy)
          clear = false;
      if (!clear) continue;
      bool accessible = false;
      for (std::size_t r = 0; r < g.robots.size() && !accessible; ++r)
        for (int k = 0; k < 4 && !accessible; ++k) accessible = accessConfig(g, static_cast<int>(r), ob, X, k).has_value();
      if (!accessible) continue;
      const std::size_t before = g.task.accesses.size();
      addPlacement(g, ob, X, "intermediate", -1);
      if (!hasGoal(obj.name)) {
        // Objects without a goal are only moved out of the way: accesses at intermediates too.
        for (std::size_t r = 0; r < g.robots.size(); ++r)
          for (int k = 0; k < 4; ++k)
            if (const auto q = accessConfig(g, static_cast<int>(r), ob, X, k)) {
              const int c = addConfig(g, static_cast<int>(r), *q, "access " + obj.name + "@p" +
                                                                     std::to_string(og.placements.size() - 1) + " side" + std::to_string(k));
              g.task.accesses.push_back(Access{ob, static_cast<int>(og.placements.size()) - 1, og.symmetric ? 0 : k, c, 1.0});
            }
      }
      (void)before;
      ++added;
    }
  }

  void addRobotGoals(MultiRobotGraph& g) {
    for (const Goal& goal : p_.goals) {
      if (goal.kind != GoalKind::RobotAt) continue;
      for (std::size_t r = 0; r < p_.robots.size(); ++r)
        if (p_.robots[r].name == goal.subject && g.robots[r].planner->isValid(goal.pose_xyt, {}, std::nullopt))
          g.task.robots[r].goal_configs.push_back(addConfig(g, static_cast<int>(r), goal.pose_xyt, "goal " + goal.subject));
    }
  }

  // Handovers of object ob between every ordered pair of robots with equal carry heights: object
  // positions on a grid, yaws 0 and pi/2 (and 0 only for symmetric objects), every giver side
  // and every other taker side. Kept: both bases and the object free of the static world, the
  // two robots (and the taker's view of the held object) free of each other; handovers whose
  // two bases are separated by the static world first, then the rest, spaced apart.
  void addHandovers(MultiRobotGraph& g, int ob) {
    const Object& obj = p_.objects[ob];
    const ObjectGraph& og = g.objects[ob];
    const int R = static_cast<int>(g.robots.size());
    const double step = m_.handover_grid_m;
    const int nx = static_cast<int>(std::floor((p_.floor_max_m.x() - p_.floor_min_m.x()) / step));
    const int ny = static_cast<int>(std::floor((p_.floor_max_m.y() - p_.floor_min_m.y()) / step));
    const int yaws = og.symmetric ? 1 : 2;
    // Robot r's base holding the object at grid cell (i, j) with yaw index yi from side k.
    auto baseAt = [&](int r, int i, int j, int yi, int k) {
      const Isometry3d& X_BO = g.robots[r].grasps[ob][og.symmetric ? 0 : k].X_BO_carry;
      const double theta = yi * M_PI / 2 + k * M_PI / 2;
      const Vector2d c(p_.floor_min_m.x() + i * step, p_.floor_min_m.y() + j * step);
      const Vector2d b = c - X_BO.translation().x() * Vector2d(std::cos(theta), std::sin(theta));
      return PlanarConfig(b.x(), b.y(), geometry::wrapAngle(theta));
    };
    // Whether robot r stands free holding the object there, for every cell, yaw and side: one
    // check per robot (not per pair and role), side by side so that the carried body stays.
    std::vector<std::vector<char>> free(R);
    auto index = [&](int i, int j, int yi, int k) { return ((k * yaws + yi) * nx + i) * ny + j; };
    for (int r = 0; r < R; ++r) {
      if (static_cast<int>(obj.hands) > p_.robots[r].hands) continue;
      free[r].assign(static_cast<std::size_t>(4 * yaws * nx * ny), 0);
      for (int k = 0; k < 4; ++k) {
        const geometry::CarriedBody carried = g.carried(r, ob, og.symmetric ? 0 : k);
        for (int yi = 0; yi < yaws; ++yi)
          for (int i = 1; i < nx; ++i) {
            if (geometry::Clock::now() >= deadline_) {
              g.timed_out = true;
              return;
            }
            for (int j = 1; j < ny; ++j)
              free[r][index(i, j, yi, k)] = g.robots[r].planner->isValid(baseAt(r, i, j, yi, k), {}, carried);
          }
      }
    }
    for (int giver = 0; giver < R; ++giver)
      for (int taker = 0; taker < R; ++taker) {
        if (giver == taker) continue;
        if (static_cast<int>(obj.hands) > p_.robots[giver].hands || static_cast<int>(obj.hands) > p_.robots[taker].hands) continue;
        if (std::abs(p_.robots[giver].carry_height_m - p_.robots[taker].carry_height_m) > 1e-9) continue;
        RobotGraph& rg = g.robots[giver];
        struct Candidate {
          Isometry3d X_WO;
          PlanarConfig qg, qt;
          int kg, kt;
        };
        std::vector<Candidate> candidates;
        for (int i = 1; i < nx; ++i)
          for (int j = 1; j < ny; ++j)
            for (int yi = 0; yi < yaws; ++yi)
              for (int kg = 0; kg < 4; ++kg) {
                if (!free[giver][index(i, j, yi, kg)]) continue;
                // The object where the giver's grasp kg holds it with the given yaw.
                const PlanarConfig qg = baseAt(giver, i, j, yi, kg);
                const Isometry3d X_WO =
                    geometry::poseFromPlanar(qg.x(), qg.y(), qg.z()) * rg.grasps[ob][og.symmetric ? 0 : kg].X_BO_carry;
                for (int kt = 0; kt < 4; ++kt) {
                  if (kt == kg || !free[taker][index(i, j, yi, kt)]) continue;
                  candidates.push_back({X_WO, qg, baseAt(taker, i, j, yi, kt), kg, kt});
                }
              }
        // Kept: the candidates where the robots do not touch, those whose two bases are separated
        // by the static world first (the giver's footprint collides with it somewhere on the way
        // from its base to the taker's), each in grid order, spaced apart. Both checks are made
        // only for a candidate far enough from those kept so far: the separated ones in a first
        // pass, the others in a second (a candidate too close in the first pass is too close in
        // the second, as kept ones only add up).
        enum class Rank : char { Unknown, Touch, Separated, Joined };
        std::vector<Rank> rank(candidates.size(), Rank::Unknown);
        std::vector<Vector2d> kept;
        std::vector<const Candidate*> chosen;
        auto far = [&](const Candidate& cand) {
          for (const Vector2d& k : kept)
            if ((k - cand.X_WO.translation().head<2>()).norm() < m_.handover_spacing_m) return false;
          return true;
        };
        for (int pass = 0; pass < 2; ++pass)
          for (std::size_t n = 0; n < candidates.size(); ++n) {
            if (static_cast<int>(kept.size()) >= m_.max_handovers_per_pair) break;
            const Candidate& cand = candidates[n];
            if (rank[n] == Rank::Touch || (pass == 0) != (rank[n] != Rank::Joined) || !far(cand)) continue;
            if (rank[n] == Rank::Unknown) {
              if (geometry::Clock::now() >= deadline_) {
                g.timed_out = true;
                return;
              }
              if (robotsTouch(giver, cand.qg, taker, cand.qt)) {
                rank[n] = Rank::Touch;
                continue;
              }
              bool separated = false;
              for (int k = 1; k <= 5 && !separated; ++k) {
                const Vector2d p = cand.qg.head<2>() + (k / 6.0) * (cand.qt.head<2>() - cand.qg.head<2>());
                separated = !rg.planner->isValid(PlanarConfig(p.x(), p.y(), cand.qg.z()), {}, std::nullopt);
              }
              rank[n] = separated ? Rank::Separated : Rank::Joined;
              if (!separated) continue;  // for the second pass
            }
            kept.push_back(cand.X_WO.translation().head<2>());
            chosen.push_back(&cand);
          }
        for (std::size_t n = 0; n < chosen.size(); ++n) {
          const Candidate& cand = *chosen[n];
          const std::string at = obj.name + " " + p_.robots[giver].name + "->" + p_.robots[taker].name + " #" + std::to_string(n + 1);
          Handover h;
          h.object = ob;
          h.giver_grasp = og.symmetric ? 0 : cand.kg;
          h.taker_grasp = og.symmetric ? 0 : cand.kt;
          h.giver_config = addConfig(g, giver, cand.qg, "handover giver " + at);
          h.taker_config = addConfig(g, taker, cand.qt, "handover taker " + at);
          h.cost = 1.0;
          g.task.handovers.push_back(h);
          g.handovers.push_back({cand.X_WO});
        }
      }
  }

  // Each bound action: its robot's configurations inside all its regions (the graph's own, else
  // up to kSampled sampled ones on a grid, free with every conditional obstacle present so that
  // the robot never stands inside a closed door), and for each object-in precondition the
  // object's placements inside the region. An action while holding an object (held_object) keeps
  // only configurations where the robot can stand carrying it with one of its grasps, free of the
  // static world and of every conditional obstacle (the graph's own first, else sampled ones): a
  // configuration where the carried object is in a wall for every grasp is useless. Actions with
  // none are left out, and so are
  // actions holding an object their robot cannot carry (too few hands).
  void addSymbolicActions(MultiRobotGraph& g) {
    constexpr int kSampled = 4;
    constexpr double kGrid_m = 0.1, kSpacing_m = 0.3;
    for (std::size_t i = 0; i < symbolic_->actions.size(); ++i) {
      const BoundSymbolicAction& b = symbolic_->actions[i];
      SymbolicAction sa = b.action;
      sa.configs.clear();
      sa.placed_preconditions.clear();
      sa.held_object = b.held_object;  // the task's objects and robots are the problem's
      sa.held_robot = b.held_object >= 0 ? b.held_robot : -1;
      if (b.held_object >= 0 && static_cast<int>(p_.objects[b.held_object].hands) > p_.robots[b.held_robot].hands) continue;
      auto carriable = [&](const PlanarConfig& q) {
        if (b.held_object < 0) return true;
        const RobotGraph& rg = g.robots[b.robot];
        for (std::size_t k = 0; k < rg.grasps[b.held_object].size(); ++k)
          if (rg.planner->isValid(q, rg.conditional_body, g.carried(b.robot, b.held_object, static_cast<int>(k)))) return true;
        return false;
      };
      bool ok = true;
      for (const auto& [object, region] : b.object_in) {
        std::vector<Placed> in;
        const ObjectGraph& og = g.objects[object];
        for (std::size_t pl = 0; pl < og.placements.size(); ++pl)
          if (objectIn(p_, p_.objects[object], og.placements[pl].X_WO, p_.regions[region].name))
            in.push_back({object, static_cast<int>(pl)});
        ok = ok && !in.empty();
        sa.placed_preconditions.push_back(in);
      }
      if (b.robot >= 0 && !b.robot_regions.empty()) {
        auto inside = [&](const Vector2d& xy) {
          for (int region : b.robot_regions)
            if (!pointInPolygon(xy, p_.regions[region].polygon_W_m)) return false;
          return true;
        };
        for (int c = 0; c < g.task.num_configs; ++c)
          if (g.robotOf(c) == b.robot && inside(g.configs[c].q.head<2>()) && carriable(g.configs[c].q)) sa.configs.push_back(c);
        if (sa.configs.empty()) {
          const RobotGraph& rg = g.robots[b.robot];
          const std::vector<Vector2d>& poly = p_.regions[b.robot_regions.front()].polygon_W_m;
          Vector2d lo = poly.front(), hi = poly.front(), centroid = Vector2d::Zero();
          for (const Vector2d& v : poly) {
            lo = lo.cwiseMin(v);
            hi = hi.cwiseMax(v);
            centroid += v / static_cast<double>(poly.size());
          }
          std::vector<std::pair<double, PlanarConfig>> candidates;
          for (double x = lo.x(); x <= hi.x() + 1e-9; x += kGrid_m)
            for (double y = lo.y(); y <= hi.y() + 1e-9; y += kGrid_m)
              if (inside({x, y}))
                for (int k = 0; k < 4; ++k) candidates.push_back({(Vector2d(x, y) - centroid).norm(), PlanarConfig(x, y, k * M_PI / 2)});
          std::stable_sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& c) { return a.first < c.first; });
          std::vector<Vector2d> kept;
          for (const auto& [d, q] : candidates) {
            if (static_cast<int>(kept.size()) >= kSampled) break;
            bool far = true;
            for (const Vector2d& k : kept) far = far && (k - q.head<2>()).norm() >= kSpacing_m - 1e-9;
            if (!far || !rg.planner->isValid(q, rg.conditional_body, std::nullopt) || !carriable(q)) continue;
            kept.push_back(q.head<2>());
            sa.configs.push_back(addConfig(g, b.robot, q, "symbolic " + sa.name));
          }
        }
        ok = ok && !sa.configs.empty();
      }
      if (!ok) continue;
      g.task.symbolic_actions.push_back(sa);
      g.symbolic_source.push_back(static_cast<int>(i));
    }
  }

  // Do robots a and b at qa and qb come within kRobotGap_m of each other (FCL, their links)?
  bool robotsTouch(int a, const PlanarConfig& qa, int b, const PlanarConfig& qb) {
    constexpr double kRobotGap_m = 0.02;
    if ((qa.head<2>() - qb.head<2>()).norm() > g_radius_[a] + g_radius_[b] + kRobotGap_m) return false;
    geometry::CollisionScene& s = static_scene_.scene;
    s.setRobotConfiguration(static_scene_.robots[a], qa);
    s.setRobotConfiguration(static_scene_.robots[b], qb);
    const auto& links_a = s.robotBodies(static_scene_.robots[a]);
    const auto& links_b = s.robotBodies(static_scene_.robots[b]);
    for (geometry::BodyId l : links_a) s.setEnabled(l, true);  // disabled bodies have no distance
    for (geometry::BodyId l : links_b) s.setEnabled(l, true);
    bool touch = false;
    for (geometry::BodyId la : links_a)
      for (geometry::BodyId lb : links_b) touch = touch || s.distance(la, lb).distance_m < kRobotGap_m;
    for (geometry::BodyId l : links_a) s.setEnabled(l, false);
    for (geometry::BodyId l : links_b) s.setEnabled(l, false);
    return touch;
  }

  void computeConflicts(MultiRobotGraph& g) {
    geometry::CollisionScene& s = static_scene_.scene;
    std::vector<std::vector<geometry::BodyId>> bodies(g.objects.size());
    for (std::size_t ob = 0; ob < g.objects.size(); ++ob)
      for (std::size_t pl = 0; pl < g.objects[ob].placements.size(); ++pl)
        bodies[ob].push_back(s.addBody(p_.objects[ob].name + "#" + std::to_string(pl), geometry::BodyKind::Movable,
                                       {{p_.objects[ob].shape, Isometry3d::Identity()}}, g.objects[ob].placements[pl].X_WO));
    std::vector<Extents> ext;
    for (const Object& ob : p_.objects) ext.push_back(extentsOf(ob.shape));
    for (std::size_t o1 = 0; o1 < g.objects.size(); ++o1)
      for (std::size_t o2 = o1 + 1; o2 < g.objects.size(); ++o2)
        for (std::size_t p1 = 0; p1 < g.objects[o1].placements.size(); ++p1)
          for (std::size_t p2 = 0; p2 < g.objects[o2].placements.size(); ++p2) {
            const double d = (g.objects[o1].placements[p1].X_WO.translation() - g.objects[o2].placements[p2].X_WO.translation()).head<2>().norm();
            if (d > ext[o1].radius_xy + ext[o2].radius_xy) continue;
            if (s.inCollision(bodies[o1][p1], bodies[o2][p2]) && s.distance(bodies[o1][p1], bodies[o2][p2]).distance_m < -kContactTolerance_m)
              g.task.placement_conflicts.push_back({{int(o1), int(p1)}, {int(o2), int(p2)}});
          }
    for (auto& v : bodies)
      for (geometry::BodyId b : v) s.setEnabled(b, false);
    for (int c = 0; c < g.task.num_configs; ++c) {
      const RobotGraph& rg = g.robots[g.robotOf(c)];
      for (std::size_t ob = 0; ob < g.objects.size(); ++ob)
        for (std::size_t pl = 0; pl < g.objects[ob].placements.size(); ++pl) {
          const double d = (g.configs[c].q.head<2>() - g.objects[ob].placements[pl].X_WO.translation().head<2>()).norm();
          if (d > rg.radius_m + ext[ob].radius_xy + 0.05) continue;
          if (!rg.planner->isValid(g.configs[c].q, {rg.placement_body[ob][pl]}, std::nullopt))
            g.task.config_conflicts.push_back({c, {int(ob), int(pl)}});
        }
    }
    for (int a = 0; a < g.task.num_configs; ++a)
      for (int b = a + 1; b < g.task.num_configs; ++b) {
        const int ra = g.robotOf(a), rb = g.robotOf(b);
        if (ra == rb) continue;
        if ((g.configs[a].q.head<2>() - g.configs[b].q.head<2>()).norm() > g.robots[ra].radius_m + g.robots[rb].radius_m + 0.05) continue;
        if (!g.robots[ra].planner->isValid(g.configs[a].q, {g.configBody(ra, b)}, std::nullopt))
          g.task.robot_conflicts.push_back({a, b});
      }
  }

  void computeMotionCosts(MultiRobotGraph& g) {
    const int n = g.task.num_configs;
    if (n > 3000) return;
    g.task.motion_cost.assign(static_cast<std::size_t>(n) * n, 0.0);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        g.task.motion_cost[static_cast<std::size_t>(a) * n + b] =
            (g.configs[a].q.head<2>() - g.configs[b].q.head<2>()).norm() +
            o_.planner.rotation_weight_m * std::abs(geometry::wrapAngle(g.configs[a].q.z() - g.configs[b].q.z()));
  }

  void findInfeasibility(MultiRobotGraph& g) {
    for (std::size_t ob = 0; ob < g.task.objects.size(); ++ob) {
      const ObjectDomain& d = g.task.objects[ob];
      if (!hasGoal(d.name)) continue;
      if (std::find(d.goal_placements.begin(), d.goal_placements.end(), d.initial_placement) != d.goal_placements.end()) continue;
      auto accessible = [&](int pl) {
        return std::any_of(g.task.accesses.begin(), g.task.accesses.end(),
                           [&](const Access& a) { return a.object == int(ob) && a.placement == pl; });
      };
      if (!accessible(d.initial_placement)) {
        g.infeasible_reason = "object '" + d.name + "' cannot be picked up: no robot has a free base pose within reach of it";
        return;
      }
      if (std::none_of(d.goal_placements.begin(), d.goal_placements.end(), accessible)) {
        g.infeasible_reason = d.goal_placements.empty() ? "object '" + d.name + "' fits nowhere in its goal target"
                                                        : "object '" + d.name + "' cannot be placed at its goal: no robot has a free base pose within reach";
        return;
      }
    }
  }

  const Problem& p_;
  PlacementGraphOptions o_;
  MultiRobotOptions m_;
  std::mt19937 rng_;
  geometry::Clock::time_point deadline_;
  ProblemScene static_scene_;
  std::map<std::tuple<int, long, long, long>, int> config_index_;
  std::vector<double> g_radius_;
  const SymbolicLayer* symbolic_ = nullptr;
};

}  // namespace

int MultiRobotGraph::configBody(int r, int config) {
  RobotGraph& rg = robots[r];
  auto it = rg.config_body.find(config);
  if (it != rg.config_body.end()) return it->second;
  const int of = robotOf(config);
  const geometry::Footprint& f = *problem->robots[of].model->footprint();
  const geometry::PlanarConfig& q = configs[config].q;
  std::vector<geometry::Geometry> prism(1, robotPrism(f, robots[of].height_m));
  const int body = rg.planner->addPlacementBody(problem->robots[of].name + "@c" + std::to_string(config), std::move(prism),
                                                geometry::poseFromPlanar(q.x(), q.y(), q.z()));
  rg.config_body[config] = body;
  return body;
}

MultiRobotGraph buildMultiRobotGraph(const Problem& problem, const PlacementGraphOptions& options,
                                     const MultiRobotOptions& multi, geometry::Clock::time_point deadline,
                                     const SymbolicLayer* symbolic) {
  return MultiBuilder(problem, options, multi, deadline, symbolic).build();
}

}  // namespace weave::placement_graph
