#include "weave/placement_graph/arm_graph.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "weave/geometry/collision_scene.h"
#include "weave/placement_graph/placement_graph.h"
#include "weave/problem/problem_scene.h"

namespace weave::placement_graph {
namespace {

using geometry::BodyId;

double yawOf(const Isometry3d& X) { return std::atan2(X.linear()(1, 0), X.linear()(0, 0)); }

struct Spot {
  Vector2d xy_m;
  double yaw_rad = 0;
  double surface_z_m = 0;  // top of what level 0 stands on
  std::string where;       // "initial of block_c", "in table_top"
};

class ArmBuilder {
 public:
  ArmBuilder(const Problem& problem, const ArmGraphOptions& options, geometry::Clock::time_point deadline)
      : p_(problem), options_(options), deadline_(deadline), ps_(buildScene(problem)) {}

  ArmGraph build() {
    ArmGraph g;
    g.problem = &p_;
    const Robot& robot = p_.robots[0];
    const geometry::RobotModel& model = *robot.model;
    robot_id_ = ps_.robots[0];
    geometry::allowCoupledFingers(ps_.scene, robot_id_);
    // The tool frame: the link named "*_grasptarget" (the validator finds the hand the same way).
    int tool_link = static_cast<int>(model.links().size()) - 1;
    const std::string suffix = "_grasptarget";
    for (std::size_t l = 0; l < model.links().size(); ++l) {
      const std::string& n = model.links()[l].name;
      if (n.size() >= suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0) {
        tool_link = static_cast<int>(l);
        break;
      }
    }
    g.tool = {tool_link, Isometry3d::Identity()};
    const int joint = model.links()[tool_link].parent_joint;
    g.hand_link = joint >= 0 ? model.joints()[joint].parent_link : tool_link;
    for (const Goal& goal : p_.goals)
      if (goal.kind == GoalKind::Fact || goal.kind == GoalKind::RobotAt || goal.kind == GoalKind::RobotIn)
        throw UnsupportedProblem("arm problems take object goals only ('in' a region, 'on' an object)");
    for (std::size_t o = 0; o < p_.objects.size(); ++o) ps_.scene.setEnabled(ps_.object_bodies[o], false);
    addFloorEdges(ps_.scene, p_);

    if (!stackLevels(g)) return g;
    makeSpots();
    g.task.robot_hands = 1;
    g.configs.push_back({robot.q_start, "start"});
    g.task.num_configs = 1;
    g.task.start_config = 0;
    g.objects.resize(p_.objects.size());
    for (std::size_t o = 0; o < p_.objects.size(); ++o) {
      const Object& obj = p_.objects[o];
      ObjectDomain d;
      d.name = obj.name;
      d.hands = static_cast<int>(obj.hands);
      g.task.objects.push_back(d);
      makeGrasps(g, static_cast<int>(o));
      makePlacements(g, static_cast<int>(o));
      if (g.timed_out) return g;
    }
    goals(g);
    conflicts(g);
    motionCosts(g);
    findInfeasibility(g);
    return g;
  }

 private:
  // The box every stacked object shares, the number of levels, and each object's chain level.
  bool stackLevels(ArmGraph& g) {
    const int n = static_cast<int>(p_.objects.size());
    chain_level_.assign(n, -1);
    on_target_.assign(n, -1);
    bool stacking = false;
    for (const Goal& goal : p_.goals)
      if (goal.kind == GoalKind::ObjectOn) {
        stacking = true;
        const int a = objectIndex(goal.subject), b = objectIndex(goal.target);
        if (on_target_[a] >= 0 && on_target_[a] != b) {
          g.infeasible_reason = "object '" + goal.subject + "' should stand on two objects";
          return false;
        }
        on_target_[a] = b;
      }
    // Chain levels: the bottom of a chain is at level 0.
    for (int a = 0; a < n; ++a) {
      int level = 0, x = a;
      while (on_target_[x] >= 0 && level <= n) {
        x = on_target_[x];
        ++level;
      }
      if (level > n) {
        g.infeasible_reason = "the 'on' goals of object '" + p_.objects[a].name + "' form a cycle";
        return false;
      }
      if (on_target_[a] >= 0 || std::find(on_target_.begin(), on_target_.end(), a) != on_target_.end()) chain_level_[a] = level;
    }
    for (int b = 0; b < n; ++b) {
      int below = 0;
      for (int a = 0; a < n; ++a) below += on_target_[a] == b;
      if (below > 1) {
        g.infeasible_reason = "two objects should stand on '" + p_.objects[b].name + "'";
        return false;
      }
    }
    const geometry::Aabb b0 = geometry::boundsOf(p_.objects[0].shape, Isometry3d::Identity());
    for (const Object& o : p_.objects) {
      const geometry::Aabb b = geometry::boundsOf(o.shape, Isometry3d::Identity());
      if (!std::holds_alternative<geometry::Box>(o.shape) || !b.min_m.isApprox(b0.min_m, 1e-9) ||
          !b.max_m.isApprox(b0.max_m, 1e-9)) {
        if (stacking)
          throw UnsupportedProblem("stacking needs objects with identical box shapes; '" + o.name + "' differs");
        same_boxes_ = false;
      }
    }
    half_ = (b0.max_m - b0.min_m) / 2;
    for (const Object& o : p_.objects)
      if (geometry::boundsOf(o.shape, o.X_WO_initial).min_m.z() > supportZ(o.X_WO_initial.translation().head<2>()) + 0.5 * half_.z())
        stacking = true;
    levels_ = stacking && same_boxes_ ? std::min<int>(n, options_.max_levels) : 1;
    for (int a = 0; a < n; ++a)
      if (chain_level_[a] >= levels_) {
        g.infeasible_reason = "the tower of object '" + p_.objects[a].name + "' needs more than " +
                              std::to_string(levels_) + " stack levels";
        return false;
      }
    return true;
  }

  // Height of the highest support region or obstacle top under p (0: the floor).
  double supportZ(const Vector2d& p) const {
    double z = 0;
    for (const Region& r : p_.regions)
      if (pointInPolygon(p, r.polygon_W_m)) z = std::max(z, r.z_m);
    for (const Obstacle& ob : p_.obstacles) {
      const geometry::Aabb box = geometry::boundsOf(ob.shape, ob.X_WO);
      if ((p.array() >= box.min_m.head<2>().array()).all() && (p.array() <= box.max_m.head<2>().array()).all())
        z = std::max(z, box.max_m.z());
    }
    return z;
  }

  int objectIndex(const std::string& name) const {
    for (std::size_t i = 0; i < p_.objects.size(); ++i)
      if (p_.objects[i].name == name) return static_cast<int>(i);
    return -1;
  }

  double levelPitch() const { return 2 * half_.z() + options_.rest_gap_m; }

  bool overlapsSpot(const Vector2d& xy) const {
    const double min_d = 2 * half_.head<2>().norm() + options_.spot_gap_m / 2;
    for (const Spot& s : spots_)
      if ((s.xy_m - xy).norm() < min_d) return true;
    return false;
  }

  void makeSpots() {
    // Initial stacks: the lowest object of each (x, y) gives the spot.
    std::vector<int> order(p_.objects.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return p_.objects[a].X_WO_initial.translation().z() < p_.objects[b].X_WO_initial.translation().z();
    });
    initial_spot_.assign(p_.objects.size(), -1);
    initial_level_.assign(p_.objects.size(), 0);
    for (int o : order) {
      const Isometry3d& X = p_.objects[o].X_WO_initial;
      const Vector2d xy = X.translation().head<2>();
      int on = -1;
      for (int b : order)
        if (b != o && initial_spot_[b] >= 0 && same_boxes_ && (spots_[initial_spot_[b]].xy_m - xy).norm() < 0.25 * half_.x() &&
            std::abs(X.translation().z() - p_.objects[b].X_WO_initial.translation().z() - levelPitch()) < kRestTolerance_m)
          on = b;
      if (on >= 0) {
        initial_spot_[o] = initial_spot_[on];
        initial_level_[o] = initial_level_[on] + 1;
        continue;
      }
      initial_spot_[o] = static_cast<int>(spots_.size());
      const double bottom = geometry::boundsOf(p_.objects[o].shape, X).min_m.z();
      spots_.push_back({xy, yawOf(X), bottom - options_.rest_gap_m, "initial of " + p_.objects[o].name});
    }
    for (const Region& r : p_.regions) {
      if (r.on.empty()) continue;
      Vector2d lo = Vector2d::Constant(1e18), hi = Vector2d::Constant(-1e18);
      for (const Vector2d& v : r.polygon_W_m) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      const Vector2d pitch = 2 * half_.head<2>() + Vector2d::Constant(options_.spot_gap_m);
      const Vector2d center = (lo + hi) / 2;
      const int nx = std::max(1, static_cast<int>(std::floor((hi.x() - lo.x() - 2 * half_.x()) / pitch.x() + 1e-9)) + 1);
      const int ny = std::max(1, static_cast<int>(std::floor((hi.y() - lo.y() - 2 * half_.y()) / pitch.y() + 1e-9)) + 1);
      std::vector<std::pair<double, Vector2d>> cells;
      for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) {
          const Vector2d c = center + Vector2d((i - (nx - 1) / 2.0) * pitch.x(), (j - (ny - 1) / 2.0) * pitch.y());
          bool inside = true;
          for (double sx : {-1.0, 1.0})
            for (double sy : {-1.0, 1.0}) inside = inside && pointInPolygon(c + Vector2d(sx * half_.x(), sy * half_.y()), r.polygon_W_m);
          if (inside) cells.push_back({(c - center).norm(), c});
        }
      std::stable_sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      int taken = 0;
      for (const auto& cell : cells) {
        if (taken >= options_.max_spots_per_region) break;
        if (overlapsSpot(cell.second)) continue;
        spots_.push_back({cell.second, 0.0, r.z_m, "in " + r.name});
        ++taken;
      }
    }
  }

  void makeGrasps(ArmGraph& g, int o) {
    const Object& obj = p_.objects[o];
    geometry::GraspOptions go;
    go.top = std::find(obj.grasps.families.begin(), obj.grasps.families.end(), "top") != obj.grasps.families.end();
    go.side = std::find(obj.grasps.families.begin(), obj.grasps.families.end(), "side") != obj.grasps.families.end();
    go.top_count = obj.grasps.top_count;
    if (!go.top && !go.side && obj.grasps.explicit_X_OG.empty()) go.top = true;
    ArmObjectGraph& og = g.objects[o];
    const geometry::GripperSpec gripper = geometry::pandaGripper();
    if (go.top || go.side) og.grasps = geometry::generateGrasps(obj.shape, go, gripper).grasps;
    for (std::size_t i = 0; i < obj.grasps.explicit_X_OG.size(); ++i) {
      geometry::Grasp gr = geometry::explicitGrasp("explicit_" + std::to_string(i), obj.grasps.explicit_X_OG[i], &obj.shape, gripper);
      if (!geometry::graspProblem(gr, gripper)) og.grasps.push_back(gr);
    }
    // X_LO: the hand link L relative to the tool frame G is fixed (X_GL), so X_LO = X_GL * X_GO.
    const geometry::RobotModel& model = *p_.robots[0].model;
    const std::vector<Isometry3d> X_WL = model.forwardKinematics(model.neutralConfiguration());
    const Isometry3d X_LG = X_WL[g.hand_link].inverse() * X_WL[g.tool.link] * g.tool.X_LT;
    for (const geometry::Grasp& gr : og.grasps) og.X_LO.push_back(X_LG * gr.X_OG.inverse());
  }

  Isometry3d spotPose(const Spot& s, int level) const {
    const double z = s.surface_z_m + options_.rest_gap_m + half_.z() + level * levelPitch();
    return geometry::poseFromXyzRpy({s.xy_m.x(), s.xy_m.y(), z}, {0, 0, s.yaw_rad});
  }

  void makePlacements(ArmGraph& g, int o) {
    ArmObjectGraph& og = g.objects[o];
    for (std::size_t s = 0; s < spots_.size(); ++s)
      for (int k = 0; k < levels_; ++k) {
        const bool initial = initial_spot_[o] == static_cast<int>(s) && initial_level_[o] == k;
        ArmPlacement pl;
        pl.X_WO = initial ? p_.objects[o].X_WO_initial : spotPose(spots_[s], k);
        pl.label = initial ? "initial" : "spot " + std::to_string(s) + " level " + std::to_string(k);
        pl.spot = static_cast<int>(s);
        pl.level = k;
        if (initial) g.task.objects[o].initial_placement = static_cast<int>(og.placements.size());
        og.placements.push_back(pl);
      }
    g.task.objects[o].num_placements = static_cast<int>(og.placements.size());
    for (std::size_t p = 0; p < og.placements.size(); ++p)
      for (std::size_t k = 0; k < og.grasps.size(); ++k) {
        if (geometry::Clock::now() >= deadline_) {
          g.timed_out = true;
          return;
        }
        const int c = accessConfig(g, og.placements[p].X_WO * og.grasps[k].X_OG);
        if (c >= 0)
          g.task.accesses.push_back({o, static_cast<int>(p), static_cast<int>(k), c, 1.0});
      }
  }

  // The configuration (index) holding the tool at X_WG, free of the static world; -1 if none.
  int accessConfig(ArmGraph& g, const Isometry3d& X_WG) {
    const Vector3d t = X_WG.translation();
    const Eigen::Quaterniond q(X_WG.linear());
    const auto key = std::make_tuple(std::lround(t.x() * 1e5), std::lround(t.y() * 1e5), std::lround(t.z() * 1e5),
                                     std::lround(q.w() * 1e5), std::lround(q.x() * 1e5), std::lround(q.y() * 1e5),
                                     std::lround(q.z() * 1e5));
    if (auto it = ik_cache_.find(key); it != ik_cache_.end()) return it->second;
    const Robot& robot = p_.robots[0];
    geometry::IkOptions ik;
    ik.seed = options_.seed + static_cast<std::uint32_t>(g.ik_calls);
    ik.attempts = options_.ik_attempts;
    ++g.ik_calls;
    const geometry::IkResult r = geometry::solveIk(*robot.model, g.tool, X_WG, robot.q_start, ik, deadline_,
                                                   geometry::sceneCollisionCheck(ps_.scene, robot_id_));
    int c = -1;
    if (r.status == geometry::IkStatus::Solved) {
      c = static_cast<int>(g.configs.size());
      g.configs.push_back({r.q, "access " + std::to_string(ik_cache_.size())});
      g.task.num_configs = c + 1;
    } else if (r.status == geometry::IkStatus::Timeout) {
      g.timed_out = true;
    }
    ik_cache_[key] = c;
    return c;
  }

  void goals(ArmGraph& g) {
    for (const Goal& goal : p_.goals) {
      const int o = objectIndex(goal.subject);
      ObjectDomain& d = g.task.objects[o];
      const ArmObjectGraph& og = g.objects[o];
      if (goal.kind == GoalKind::ObjectIn) {
        for (std::size_t p = 0; p < og.placements.size(); ++p)
          if (objectIn(p_, p_.objects[o], og.placements[p].X_WO, goal.target) &&
              (chain_level_[o] < 0 || og.placements[p].level == chain_level_[o]))
            d.goal_placements.push_back(static_cast<int>(p));
        if (d.goal_placements.empty()) d.goal_placements.push_back(-1);  // marks "nowhere" (removed below)
      }
    }
    // Chains: every object of an 'on' chain ends at its chain level (the bottom on level 0).
    for (std::size_t o = 0; o < g.task.objects.size(); ++o) {
      ObjectDomain& d = g.task.objects[o];
      if (chain_level_[o] < 0 || !d.goal_placements.empty()) continue;
      for (std::size_t p = 0; p < g.objects[o].placements.size(); ++p)
        if (g.objects[o].placements[p].level == chain_level_[o]) d.goal_placements.push_back(static_cast<int>(p));
    }
    for (std::size_t o = 0; o < g.task.objects.size(); ++o) {
      auto& gp = g.task.objects[o].goal_placements;
      const bool nowhere = !gp.empty() && gp.front() == -1;
      gp.erase(std::remove(gp.begin(), gp.end(), -1), gp.end());
      if (nowhere && g.infeasible_reason.empty())
        g.infeasible_reason = "object '" + p_.objects[o].name + "' fits nowhere in its goal region";
    }
    // Supports: level k >= 1 needs an object at level k - 1 of the same spot; at its chain level
    // an object with an 'on' goal stands on its goal support only.
    for (std::size_t o = 0; o < g.objects.size(); ++o)
      for (std::size_t p = 0; p < g.objects[o].placements.size(); ++p) {
        const ArmPlacement& pl = g.objects[o].placements[p];
        if (pl.level == 0) continue;
        SupportRequirement req;
        req.top = {static_cast<int>(o), static_cast<int>(p)};
        for (std::size_t o2 = 0; o2 < g.objects.size(); ++o2) {
          if (o2 == o) continue;
          if (on_target_[o] >= 0 && pl.level == chain_level_[o] && static_cast<int>(o2) != on_target_[o]) continue;
          for (std::size_t p2 = 0; p2 < g.objects[o2].placements.size(); ++p2)
            if (g.objects[o2].placements[p2].spot == pl.spot && g.objects[o2].placements[p2].level == pl.level - 1)
              req.supports.push_back({static_cast<int>(o2), static_cast<int>(p2)});
        }
        g.task.supports.push_back(req);
      }
  }

  void conflicts(ArmGraph& g) {
    geometry::CollisionScene& s = ps_.scene;
    std::vector<std::vector<BodyId>> bodies(g.objects.size());
    for (std::size_t o = 0; o < g.objects.size(); ++o)
      for (std::size_t p = 0; p < g.objects[o].placements.size(); ++p) {
        const BodyId b = s.addBody(p_.objects[o].name + "#" + std::to_string(p), geometry::BodyKind::Movable,
                                   {{p_.objects[o].shape, Isometry3d::Identity()}}, g.objects[o].placements[p].X_WO);
        s.setEnabled(b, false);
        bodies[o].push_back(b);
      }
    auto overlap = [&](BodyId a, BodyId b) {
      s.setEnabled(a, true);
      s.setEnabled(b, true);
      const bool hit = s.inCollision(a, b) && s.distance(a, b).distance_m < -kContactTolerance_m;
      s.setEnabled(a, false);
      s.setEnabled(b, false);
      return hit;
    };
    for (std::size_t o1 = 0; o1 < g.objects.size(); ++o1)
      for (std::size_t o2 = o1 + 1; o2 < g.objects.size(); ++o2)
        for (std::size_t p1 = 0; p1 < g.objects[o1].placements.size(); ++p1)
          for (std::size_t p2 = 0; p2 < g.objects[o2].placements.size(); ++p2) {
            const Isometry3d& A = g.objects[o1].placements[p1].X_WO;
            const Isometry3d& B = g.objects[o2].placements[p2].X_WO;
            if ((A.translation() - B.translation()).norm() > 4 * half_.norm() + 0.01) continue;
            if (overlap(bodies[o1][p1], bodies[o2][p2])) g.task.placement_conflicts.push_back({{int(o1), int(p1)}, {int(o2), int(p2)}});
          }
    // Each configuration against each placement: the arm's links (fingers included) and the box.
    const std::vector<BodyId>& links = s.robotBodies(robot_id_);
    for (int c = 0; c < g.task.num_configs; ++c) {
      s.setRobotConfiguration(robot_id_, g.configs[c].q);
      for (std::size_t o = 0; o < g.objects.size(); ++o)
        for (std::size_t p = 0; p < g.objects[o].placements.size(); ++p) {
          const BodyId b = bodies[o][p];
          s.setEnabled(b, true);
          bool hit = false;
          for (const geometry::CollisionPair& pair : s.findCollisions(b)) {
            const BodyId other = pair.a == b ? pair.b : pair.a;
            hit = hit || std::find(links.begin(), links.end(), other) != links.end();
          }
          s.setEnabled(b, false);
          if (hit) g.task.config_conflicts.push_back({c, {int(o), int(p)}});
        }
    }
    s.setRobotConfiguration(robot_id_, p_.robots[0].q_start);
  }

  void motionCosts(ArmGraph& g) {
    const int n = g.task.num_configs;
    if (n > 3000) return;
    g.task.motion_cost.assign(static_cast<std::size_t>(n) * n, 0.0);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) g.task.motion_cost[static_cast<std::size_t>(a) * n + b] = (g.configs[a].q - g.configs[b].q).norm();
  }

  void findInfeasibility(ArmGraph& g) {
    if (!g.infeasible_reason.empty()) return;
    for (std::size_t o = 0; o < g.task.objects.size(); ++o) {
      const ObjectDomain& d = g.task.objects[o];
      if (d.goal_placements.empty()) continue;
      if (std::find(d.goal_placements.begin(), d.goal_placements.end(), d.initial_placement) != d.goal_placements.end()) continue;
      auto accessible = [&](int p) {
        return std::any_of(g.task.accesses.begin(), g.task.accesses.end(),
                           [&](const Access& a) { return a.object == int(o) && a.placement == p; });
      };
      if (!accessible(d.initial_placement)) {
        g.infeasible_reason = "object '" + d.name + "' cannot be picked up: no grasp of it has a collision-free IK solution";
        return;
      }
      if (std::none_of(d.goal_placements.begin(), d.goal_placements.end(), accessible)) {
        g.infeasible_reason = "object '" + d.name + "' cannot be placed at its goal: no grasp there has a collision-free IK solution";
        return;
      }
    }
  }

  const Problem& p_;
  ArmGraphOptions options_;
  geometry::Clock::time_point deadline_;
  ProblemScene ps_;
  geometry::RobotId robot_id_ = -1;
  std::vector<Spot> spots_;
  std::vector<int> initial_spot_, initial_level_;
  std::vector<int> chain_level_, on_target_;
  bool same_boxes_ = true;
  Vector3d half_ = Vector3d::Zero();
  int levels_ = 1;
  std::map<std::tuple<long, long, long, long, long, long, long>, int> ik_cache_;
};

}  // namespace

std::string ArmGraph::placementName(int object, int placement) const {
  return problem->objects[object].name + "@p" + std::to_string(placement) + " (" + objects[object].placements[placement].label + ")";
}

void addFloorEdges(geometry::CollisionScene& scene, const Problem& problem) {
  const Vector2d lo = problem.floor_min_m, hi = problem.floor_max_m;
  const Vector2d size = hi - lo, mid = (lo + hi) / 2;
  const double t = 1.0, h = 20.0;
  const struct {
    Vector3d size, center;
  } walls[] = {{{t, size.y() + 2 * t, h}, {lo.x() - t / 2, mid.y(), 0}},
               {{t, size.y() + 2 * t, h}, {hi.x() + t / 2, mid.y(), 0}},
               {{size.x(), t, h}, {mid.x(), lo.y() - t / 2, 0}},
               {{size.x(), t, h}, {mid.x(), hi.y() + t / 2, 0}}};
  int i = 0;
  for (const auto& w : walls)
    scene.addBody("floor edge " + std::to_string(i++), geometry::BodyKind::Static, {{geometry::Box{w.size}, Isometry3d::Identity()}},
                  Isometry3d(Eigen::Translation3d(w.center)));
}

bool isArmProblem(const Problem& problem) {
  return problem.robots.size() == 1 && problem.robots[0].kind == RobotKind::Urdf &&
         problem.robots[0].model->baseType() == geometry::BaseType::Fixed;
}

ArmGraph buildArmGraph(const Problem& problem, const ArmGraphOptions& options, geometry::Clock::time_point deadline) {
  if (!isArmProblem(problem)) throw UnsupportedProblem("buildArmGraph handles one fixed-base URDF arm");
  if (problem.objects.empty()) throw UnsupportedProblem("an arm problem needs at least one object");
  return ArmBuilder(problem, options, deadline).build();
}

}  // namespace weave::placement_graph
