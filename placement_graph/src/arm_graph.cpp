#include "weave/placement_graph/arm_graph.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "weave/geometry/collision_scene.h"
#include "weave/placement_graph/base_stations.h"
#include "weave/placement_graph/placement_graph.h"
#include "weave/problem/problem_scene.h"

namespace weave::placement_graph {
namespace {

using geometry::BodyId;

constexpr std::size_t kMaxSums = 4096;  // enumerated stack sums per object (levelOffsets)

double yawOf(const Isometry3d& X) { return std::atan2(X.linear()(1, 0), X.linear()(0, 0)); }

struct Spot {
  Vector2d xy_m;
  double yaw_rad = 0;
  double surface_z_m = 0;  // top of what level 0 stands on
  std::string where;       // "initial of block_c", "in table_top"
  std::vector<int> stations;  // mobile base: indices into ArmGraph::stations, nearest first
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
    g.tool = geometry::graspToolFrame(model);  // the validator finds the hand the same way
    g.hand_link = geometry::handLinkOf(model);
    for (const Goal& goal : p_.goals)
      if (goal.kind == GoalKind::Fact || goal.kind == GoalKind::RobotAt || goal.kind == GoalKind::RobotIn)
        throw UnsupportedProblem("arm problems take object goals only ('in' a region, 'on' an object)");
    for (std::size_t o = 0; o < p_.objects.size(); ++o) ps_.scene.setEnabled(ps_.object_bodies[o], false);
    addFloorEdges(ps_.scene, p_);

    if (!stackLevels(g)) return g;
    g.mobile = model.baseType() == geometry::BaseType::Planar;
    if (g.mobile) {
      regionStations(g);
      if (g.timed_out) return g;
    }
    makeSpots(g);
    if (g.mobile) {
      spotStations(g);
      if (g.timed_out) return g;
    }
    // One level above the tallest goal tower or initial stack: room for an intermediate stack,
    // without a level per object in every spot (blocks 8 would otherwise have 8).
    int needed = 0;
    for (std::size_t o = 0; o < p_.objects.size(); ++o) needed = std::max({needed, chain_level_[o] + 1, initial_level_[o] + 1});
    levels_ = std::min(levels_, needed + 1);
    levelOffsets(g);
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
  // Each object's chain position (0: the bottom of an 'on' chain), its height, and the number
  // of objects a stack may hold (levels_; 1 when nothing stacks).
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
    // Heights may differ (a placement's height is a sum of the heights below it, see
    // levelOffsets); spots are spaced for the largest footprint. half_: the largest half extents.
    height_.assign(n, 0.0);
    bottom_O_.assign(n, 0.0);
    double min_height = std::numeric_limits<double>::infinity();
    for (int o = 0; o < n; ++o) {
      const geometry::Aabb b = geometry::boundsOf(p_.objects[o].shape, Isometry3d::Identity());
      height_[o] = b.max_m.z() - b.min_m.z();
      bottom_O_[o] = b.min_m.z();
      half_ = half_.cwiseMax((b.max_m - b.min_m) / 2);
      min_height = std::min(min_height, height_[o]);
    }
    for (const Object& o : p_.objects)
      if (geometry::boundsOf(o.shape, o.X_WO_initial).min_m.z() > supportZ(o.X_WO_initial.translation().head<2>()) + 0.25 * min_height)
        stacking = true;
    levels_ = stacking ? std::min<int>(n, options_.max_levels) : 1;
    for (int a = 0; a < n; ++a)
      if (chain_level_[a] >= levels_) {
        g.infeasible_reason = "the tower of object '" + p_.objects[a].name + "' needs more than " +
                              std::to_string(levels_) + " stack levels";
        return false;
      }
    return true;
  }

  // The distinct bottom heights of placements above a spot's lowest one (ArmGraph::level_offset_m):
  // an object's offsets are sums of (height + rest gap) of other objects that can stand below it
  // in a stack of at most levels_ objects, at most max_stack_heights of them per object: first
  // 0, its chain offset (the exact height of its 'on' goal) and its initial offset, then standing
  // on another object at that object's chain or initial offset, then the rest by the fewest
  // objects below and the lowest sum. An enumerated sum within height_tolerance_m of an offset
  // already met is that offset; 0, the chain and the initial offsets are never moved (two of
  // them snapped in opposite directions would leave a goal tower without its support).
  void levelOffsets(ArmGraph& g) {
    const int n = static_cast<int>(p_.objects.size());
    const double gap = options_.rest_gap_m, tol = options_.height_tolerance_m;
    std::vector<double> reps;
    constexpr double kExact = 1e-9;
    auto rep = [&](double v, double within) {
      int best = -1;
      for (std::size_t i = 0; i < reps.size(); ++i)
        if (std::abs(reps[i] - v) <= within && (best < 0 || std::abs(reps[i] - v) < std::abs(reps[best] - v)))
          best = static_cast<int>(i);
      if (best >= 0) return best;
      reps.push_back(v);
      return static_cast<int>(reps.size()) - 1;
    };
    // Chain offsets: the heights of the objects below in the goal chain.
    std::vector<double> chain_offset(n, -1.0);
    for (int a = 0; a < n; ++a) {
      if (chain_level_[a] < 0) continue;
      double z = 0;
      for (int x = on_target_[a]; x >= 0; x = on_target_[x]) z += height_[x] + gap;
      chain_offset[a] = z;
    }
    std::vector<int> chain_rep(n, -1), initial_rep(n, -1);
    rep(0.0, kExact);
    for (int o = 0; o < n; ++o) {
      if (chain_offset[o] >= 0) chain_rep[o] = rep(chain_offset[o], kExact);
      initial_rep[o] = rep(initial_offset_[o], kExact);
    }
    std::vector<std::vector<int>> allowed(n);  // per object: representative indices
    for (int o = 0; o < n; ++o) {
      // Every sum of up to levels_ - 1 other objects' pitches (objects of one pitch are one
      // class), with its fewest objects.
      std::vector<std::pair<double, int>> classes;  // pitch, how many objects
      for (int x = 0; x < n; ++x) {
        if (x == o) continue;
        const double pitch = height_[x] + gap;
        auto it = std::find_if(classes.begin(), classes.end(), [&](const auto& c) { return std::abs(c.first - pitch) <= 1e-9; });
        if (it == classes.end()) classes.push_back({pitch, 1});
        else ++it->second;
      }
      std::vector<std::pair<int, double>> sums;  // (objects below, offset)
      std::function<void(std::size_t, int, double)> enumerate = [&](std::size_t c, int count, double z) {
        if (sums.size() >= kMaxSums) return;
        if (c == classes.size()) {
          sums.push_back({count, z});
          return;
        }
        for (int k = 0; k <= classes[c].second && count + k <= levels_ - 1; ++k) enumerate(c + 1, count + k, z + k * classes[c].first);
      };
      enumerate(0, 0, 0.0);
      std::stable_sort(sums.begin(), sums.end());
      auto reachable = [&](double v) {
        return std::any_of(sums.begin(), sums.end(), [&](const auto& s) { return std::abs(s.second - v) <= tol; });
      };
      std::vector<int>& mine = allowed[o];
      auto take = [&](double v, bool forced) {
        if (!forced && static_cast<int>(mine.size()) >= options_.max_stack_heights) return;
        const int r = rep(v, forced ? kExact : tol);
        if (std::find(mine.begin(), mine.end(), r) == mine.end()) mine.push_back(r);
      };
      take(0.0, true);
      if (chain_rep[o] >= 0) take(reps[chain_rep[o]], true);
      take(reps[initial_rep[o]], true);
      for (int x = 0; x < n; ++x) {
        if (x == o) continue;
        for (int r : {chain_rep[x], initial_rep[x]})
          if (r >= 0 && reachable(reps[r] + height_[x] + gap)) take(reps[r] + height_[x] + gap, false);
      }
      for (const auto& s : sums) take(s.second, false);
    }
    // Levels: the representatives in increasing height.
    std::vector<int> order(reps.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return reps[a] < reps[b]; });
    std::vector<int> level_of(reps.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      level_of[order[k]] = static_cast<int>(k);
      g.level_offset_m.push_back(reps[order[k]]);
    }
    chain_k_.assign(n, -1);
    initial_k_.assign(n, 0);
    allowed_levels_.assign(n, {});
    for (int o = 0; o < n; ++o) {
      if (chain_rep[o] >= 0) chain_k_[o] = level_of[chain_rep[o]];
      initial_k_[o] = level_of[initial_rep[o]];
      for (int r : allowed[o]) allowed_levels_[o].push_back(level_of[r]);
      std::sort(allowed_levels_[o].begin(), allowed_levels_[o].end());
    }
    g.levels = static_cast<int>(g.level_offset_m.size());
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

  int objectIndex(const std::string& name) const { return p_.objectIndex(name); }

  bool overlapsSpot(const Vector2d& xy) const {
    const double min_d = 2 * half_.head<2>().norm() + options_.spot_gap_m / 2;
    for (const Spot& s : spots_)
      if ((s.xy_m - xy).norm() < min_d) return true;
    return false;
  }

  void makeSpots(const ArmGraph& g) {
    // Initial stacks: the lowest object of each (x, y) gives the spot.
    std::vector<int> order(p_.objects.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return p_.objects[a].X_WO_initial.translation().z() < p_.objects[b].X_WO_initial.translation().z();
    });
    initial_spot_.assign(p_.objects.size(), -1);
    initial_level_.assign(p_.objects.size(), 0);
    initial_offset_.assign(p_.objects.size(), 0.0);
    for (int o : order) {
      const Isometry3d& X = p_.objects[o].X_WO_initial;
      const Vector2d xy = X.translation().head<2>();
      const double bottom_z = geometry::boundsOf(p_.objects[o].shape, X).min_m.z();
      int on = -1;
      for (int b : order)
        if (b != o && initial_spot_[b] >= 0 && (spots_[initial_spot_[b]].xy_m - xy).norm() < 0.25 * half_.x() &&
            std::abs(bottom_z - geometry::boundsOf(p_.objects[b].shape, p_.objects[b].X_WO_initial).max_m.z() - options_.rest_gap_m) <
                kRestTolerance_m)
          on = b;
      // On another object: the nominal offset of the placement it starts at is the stack below
      // it (its pose stays the initial pose).
      if (on >= 0) {
        initial_spot_[o] = initial_spot_[on];
        initial_level_[o] = initial_level_[on] + 1;
        initial_offset_[o] = initial_offset_[on] + height_[on] + options_.rest_gap_m;
        continue;
      }
      initial_spot_[o] = static_cast<int>(spots_.size());
      const double bottom = geometry::boundsOf(p_.objects[o].shape, X).min_m.z();
      spots_.push_back({xy, yawOf(X), bottom - options_.rest_gap_m, "initial of " + p_.objects[o].name, {}});
    }
    for (std::size_t ri = 0; ri < p_.regions.size(); ++ri) {
      const Region& r = p_.regions[ri];
      if (r.on.empty()) continue;
      // Mobile base: the cells nearest to a station of the region first (the arm reaches about
      // 0.8 m, the middle of a deep table may be out of reach from every side).
      auto key = [&](const Vector2d& c) {
        if (!g.mobile) return 0.0;
        double d = std::numeric_limits<double>::infinity();
        for (int st : region_stations_[ri]) d = std::min(d, (g.stations[st].head<2>() - c).norm());
        return std::isfinite(d) ? d : 0.0;
      };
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
          if (inside) cells.push_back({g.mobile ? key(c) : (c - center).norm(), c});
        }
      std::stable_sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      int taken = 0;
      for (const auto& cell : cells) {
        if (taken >= options_.max_spots_per_region) break;
        if (overlapsSpot(cell.second)) continue;
        spots_.push_back({cell.second, 0.0, r.z_m, "in " + r.name, {}});
        ++taken;
      }
    }
  }

  // Mobile base: the stations of every support region, then each spot's nearest stations (those
  // of the regions it is in; a spot in no region, e.g. an initial pose on an obstacle, gets the
  // stations of a 0.3 m square around it).
  void regionStations(ArmGraph& g) {
    region_stations_.assign(p_.regions.size(), {});
    for (std::size_t i = 0; i < p_.regions.size() && !g.timed_out; ++i)
      if (!p_.regions[i].on.empty()) region_stations_[i] = stationsOf(g, p_.regions[i]);
  }

  std::vector<int> stationsOf(ArmGraph& g, const Region& region) {
    const Robot& robot = p_.robots[0];
    BaseStationOptions so = options_.stations;
    so.tool_link = robot.model->links()[g.tool.link].name;
    so.ik.seed = options_.seed;
    const BaseStationResult r = chooseBaseStations(p_, robot, region, so, deadline_);
    g.timed_out = g.timed_out || r.timed_out;
    std::vector<int> out;
    for (const BaseStation& s : r.stations) {
      out.push_back(static_cast<int>(g.stations.size()));
      g.stations.push_back(s.xyt);
    }
    return out;
  }

  void spotStations(ArmGraph& g) {
    const std::vector<std::vector<int>>& of_region = region_stations_;
    for (Spot& spot : spots_) {
      if (g.timed_out) return;
      std::vector<int> near;
      bool in_region = false;
      for (std::size_t i = 0; i < p_.regions.size(); ++i)
        if (!p_.regions[i].on.empty() && pointInPolygon(spot.xy_m, p_.regions[i].polygon_W_m)) {
          in_region = true;
          near.insert(near.end(), of_region[i].begin(), of_region[i].end());
        }
      if (!in_region) {
        Region around;
        around.name = "around " + spot.where;
        around.z_m = spot.surface_z_m;
        for (const Vector2d& d : {Vector2d(-1, -1), Vector2d(1, -1), Vector2d(1, 1), Vector2d(-1, 1)})
          around.polygon_W_m.push_back(spot.xy_m + 0.15 * d);
        near = stationsOf(g, around);
      }
      auto dist = [&](int s) { return (g.stations[s].head<2>() - spot.xy_m).norm(); };
      near.erase(std::remove_if(near.begin(), near.end(), [&](int s) { return dist(s) > options_.station_reach_m; }), near.end());
      std::stable_sort(near.begin(), near.end(), [&](int a, int b) { return dist(a) < dist(b); });
      if (static_cast<int>(near.size()) > options_.stations_per_spot) near.resize(options_.stations_per_spot);
      spot.stations = near;
    }
  }

  void makeGrasps(ArmGraph& g, int o) {
    const Object& obj = p_.objects[o];
    geometry::GraspOptions go;
    go.top = std::find(obj.grasps.families.begin(), obj.grasps.families.end(), "top") != obj.grasps.families.end();
    go.side = std::find(obj.grasps.families.begin(), obj.grasps.families.end(), "side") != obj.grasps.families.end();
    go.top_count = obj.grasps.top_count;
    if (!go.top && !go.side && obj.grasps.explicit_X_OG.empty() && obj.grasps.templates.empty()) go.top = true;
    ArmObjectGraph& og = g.objects[o];
    const geometry::GripperSpec gripper = geometry::pandaGripper();
    if (go.top || go.side) og.grasps = geometry::generateGrasps(obj.shape, go, gripper).grasps;
    for (std::size_t i = 0; i < obj.grasps.explicit_X_OG.size(); ++i) {
      geometry::Grasp gr = geometry::explicitGrasp("explicit_" + std::to_string(i), obj.grasps.explicit_X_OG[i], &obj.shape, gripper);
      if (!geometry::graspProblem(gr, gripper)) og.grasps.push_back(gr);
    }
    for (std::size_t i = 0; i < obj.grasps.templates.size(); ++i)
      for (geometry::Grasp& gr : geometry::graspsFromTemplate(obj.grasps.templates[i], obj.grasps.template_count, &obj.shape, gripper,
                                                              static_cast<int>(i))
                                     .grasps)
        og.grasps.push_back(std::move(gr));
    // X_LO: the hand link L relative to the tool frame G is fixed (X_GL), so X_LO = X_GL * X_GO.
    const geometry::RobotModel& model = *p_.robots[0].model;
    const std::vector<Isometry3d> X_WL = model.forwardKinematics(model.neutralConfiguration());
    const Isometry3d X_LG = X_WL[g.hand_link].inverse() * X_WL[g.tool.link] * g.tool.X_LT;
    for (const geometry::Grasp& gr : og.grasps) og.X_LO.push_back(X_LG * gr.X_OG.inverse());
  }

  // Object o's frame need not be at its middle (the benchmark's meshes start at their bottom).
  Isometry3d spotPose(int o, const Spot& s, double offset_m) const {
    const double z = s.surface_z_m + options_.rest_gap_m - bottom_O_[o] + offset_m;
    return geometry::poseFromXyzRpy({s.xy_m.x(), s.xy_m.y(), z}, {0, 0, s.yaw_rad});
  }

  // Does object o at X_WO penetrate a static body (an obstacle hovering over a stack, a rod
  // that does not pass through its hole) deeper than the contact tolerance?
  bool hitsStatic(int o, const Isometry3d& X_WO) {
    geometry::CollisionScene& s = ps_.scene;
    const BodyId b = ps_.object_bodies[o];
    s.setEnabled(b, true);
    s.setBodyPose(b, X_WO);
    bool hit = false;
    for (const geometry::CollisionPair& pair : s.findCollisions(b)) {
      const BodyId other = pair.a == b ? pair.b : pair.a;
      hit = hit || (s.bodyKind(other) == geometry::BodyKind::Static && s.distance(b, other).distance_m < -kContactTolerance_m);
    }
    s.setEnabled(b, false);
    return hit;
  }

  // How far object o at X_WO must rise straight up before it clears every static body over its
  // footprint (a rod through a disc), plus 1 cm; 0 when nothing is above its bottom there.
  double clearanceLift(int o, const Isometry3d& X_WO) const {
    const geometry::Aabb box = geometry::boundsOf(p_.objects[o].shape, X_WO);
    double top = -std::numeric_limits<double>::infinity();
    for (const Obstacle& ob : p_.obstacles) {
      const geometry::Aabb b = geometry::boundsOf(ob.shape, ob.X_WO);
      const bool over = (b.min_m.head<2>().array() < box.max_m.head<2>().array()).all() &&
                        (b.max_m.head<2>().array() > box.min_m.head<2>().array()).all();
      if (over && b.max_m.z() > box.min_m.z() + kContactTolerance_m && b.min_m.z() < box.max_m.z()) top = std::max(top, b.max_m.z());
    }
    return std::isfinite(top) ? top - box.min_m.z() + 0.01 : 0.0;
  }

  // Object o has an 'on' goal, starts at its chain level, and does not start on its goal support.
  bool startsOffGoalSupport(int o) const {
    if (on_target_[o] < 0 || initial_k_[o] != chain_k_[o]) return false;
    const Object& b = p_.objects[on_target_[o]];
    return !objectOn(p_.objects[o], p_.objects[o].X_WO_initial, b, b.X_WO_initial);
  }

  void makePlacements(ArmGraph& g, int o) {
    ArmObjectGraph& og = g.objects[o];
    for (std::size_t s = 0; s < spots_.size(); ++s)
      for (int k : allowed_levels_[o]) {
        const bool initial = initial_spot_[o] == static_cast<int>(s) && initial_k_[o] == k;
        ArmPlacement pl;
        pl.X_WO = initial ? p_.objects[o].X_WO_initial : spotPose(o, spots_[s], g.level_offset_m[k]);
        if (!initial && hitsStatic(o, pl.X_WO)) {
          ++g.pruned_placements;
          continue;
        }
        pl.lift_m = clearanceLift(o, pl.X_WO);
        pl.label = initial ? "initial" : "spot " + std::to_string(s) + " level " + std::to_string(k);
        pl.spot = static_cast<int>(s);
        pl.level = k;
        if (initial) g.task.objects[o].initial_placement = static_cast<int>(og.placements.size());
        og.placements.push_back(pl);
        // An object starting at its chain level on another object than its goal support: the
        // initial placement keeps whatever carries it and is no goal; a twin at the same cell
        // is the goal placement on the goal support (docs/arms.md).
        if (initial && startsOffGoalSupport(o)) {
          pl.X_WO = spotPose(o, spots_[s], g.level_offset_m[k]);
          pl.label = "spot " + std::to_string(s) + " level " + std::to_string(k);
          og.placements.push_back(pl);
        }
      }
    g.task.objects[o].num_placements = static_cast<int>(og.placements.size());
    for (std::size_t p = 0; p < og.placements.size(); ++p)
      for (std::size_t k = 0; k < og.grasps.size(); ++k) {
        if (geometry::Clock::now() >= deadline_) {
          g.timed_out = true;
          return;
        }
        const Isometry3d X_WG = og.placements[p].X_WO * og.grasps[k].X_OG;
        if (!g.mobile) {
          const int c = accessConfig(g, X_WG, -1);
          if (c >= 0) g.task.accesses.push_back({o, static_cast<int>(p), static_cast<int>(k), c, 1.0});
          continue;
        }
        for (int station : spots_[og.placements[p].spot].stations) {
          const int c = accessConfig(g, X_WG, station);
          if (c >= 0) g.task.accesses.push_back({o, static_cast<int>(p), static_cast<int>(k), c, 1.0});
          if (g.timed_out) return;
        }
      }
  }

  // The configuration (index) holding the tool at X_WG, free of the static world; -1 if none.
  // station >= 0: the base locked at g.stations[station] (mobile base).
  int accessConfig(ArmGraph& g, const Isometry3d& X_WG, int station) {
    const Vector3d t = X_WG.translation();
    const Eigen::Quaterniond q(X_WG.linear());
    const auto key = std::make_tuple(std::lround(t.x() * 1e5), std::lround(t.y() * 1e5), std::lround(t.z() * 1e5),
                                     std::lround(q.w() * 1e5), std::lround(q.x() * 1e5), std::lround(q.y() * 1e5),
                                     std::lround(q.z() * 1e5), station);
    if (auto it = ik_cache_.find(key); it != ik_cache_.end()) return it->second;
    const Robot& robot = p_.robots[0];
    geometry::IkOptions ik;
    ik.seed = options_.seed + static_cast<std::uint32_t>(g.ik_calls);
    ik.attempts = options_.ik_attempts;
    ++g.ik_calls;
    const geometry::IkCollisionCheck check = geometry::sceneCollisionCheck(ps_.scene, robot_id_);
    const geometry::IkResult r =
        station < 0 ? geometry::solveIk(*robot.model, g.tool, X_WG, robot.q_start, ik, deadline_, check)
                    : ikAtStation(*robot.model, g.tool, X_WG, g.stations[station], robot.q_start, ik, deadline_, check);
    int c = -1;
    if (r.status == geometry::IkStatus::Solved) {
      c = static_cast<int>(g.configs.size());
      g.configs.push_back({r.q, "access " + std::to_string(ik_cache_.size()), station});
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
              (chain_k_[o] < 0 || og.placements[p].level == chain_k_[o]) &&
              !(static_cast<int>(p) == d.initial_placement && startsOffGoalSupport(o)))
            d.goal_placements.push_back(static_cast<int>(p));
        if (d.goal_placements.empty()) d.goal_placements.push_back(-1);  // marks "nowhere" (removed below)
      }
    }
    // Chains: every object of an 'on' chain ends at its chain offset, the heights of the objects
    // below it in the chain (the bottom on level 0).
    for (std::size_t o = 0; o < g.task.objects.size(); ++o) {
      ObjectDomain& d = g.task.objects[o];
      if (chain_k_[o] < 0 || !d.goal_placements.empty()) continue;
      for (std::size_t p = 0; p < g.objects[o].placements.size(); ++p)
        if (g.objects[o].placements[p].level == chain_k_[o] &&
            !(static_cast<int>(p) == d.initial_placement && startsOffGoalSupport(static_cast<int>(o))))
          d.goal_placements.push_back(static_cast<int>(p));
    }
    for (std::size_t o = 0; o < g.task.objects.size(); ++o) {
      auto& gp = g.task.objects[o].goal_placements;
      const bool nowhere = !gp.empty() && gp.front() == -1;
      gp.erase(std::remove(gp.begin(), gp.end(), -1), gp.end());
      if (nowhere && g.infeasible_reason.empty())
        g.infeasible_reason = "object '" + p_.objects[o].name + "' fits nowhere in its goal region";
    }
    // Supports: a placement above level 0 needs another object at the same spot whose top is
    // its bottom (less the rest gap): "on o2", so its world pose follows from o2's placement. At
    // its chain offset an object with an 'on' goal stands on its goal support only.
    for (std::size_t o = 0; o < g.objects.size(); ++o)
      for (std::size_t p = 0; p < g.objects[o].placements.size(); ++p) {
        const ArmPlacement& pl = g.objects[o].placements[p];
        if (pl.level == 0) continue;
        SupportRequirement req;
        req.top = {static_cast<int>(o), static_cast<int>(p)};
        for (std::size_t o2 = 0; o2 < g.objects.size(); ++o2) {
          if (o2 == o) continue;
          const bool initial_off = static_cast<int>(p) == g.task.objects[o].initial_placement && startsOffGoalSupport(static_cast<int>(o));
          if (on_target_[o] >= 0 && pl.level == chain_k_[o] && static_cast<int>(o2) != on_target_[o] && !initial_off) continue;
          if (!mayStandOn(p_.objects[o], p_.objects[o2])) continue;
          for (std::size_t p2 = 0; p2 < g.objects[o2].placements.size(); ++p2) {
            const ArmPlacement& below = g.objects[o2].placements[p2];
            const double top_offset_m = g.level_offset_m[below.level] + height_[o2] + options_.rest_gap_m;
            if (below.spot == pl.spot && std::abs(top_offset_m - g.level_offset_m[pl.level]) <= options_.height_tolerance_m)
              req.supports.push_back({static_cast<int>(o2), static_cast<int>(p2)});
          }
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
  std::vector<std::vector<int>> region_stations_;  // mobile base: per region, indices into ArmGraph::stations
  std::vector<int> initial_spot_, initial_level_;  // initial_level_: objects below in the initial stack
  std::vector<double> initial_offset_;             // nominal bottom offset of the initial placement
  std::vector<int> chain_level_, on_target_;       // chain_level_: objects below in the goal chain
  std::vector<int> chain_k_, initial_k_;           // the same as indices into ArmGraph::level_offset_m
  std::vector<std::vector<int>> allowed_levels_;   // per object: its levels, increasing
  std::vector<double> height_, bottom_O_;          // z extent; lowest z in the object's frame
  Vector3d half_ = Vector3d::Zero();
  int levels_ = 1;  // objects a stack may hold
  std::map<std::tuple<long, long, long, long, long, long, long, int>, int> ik_cache_;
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
  return problem.robots.size() == 1 && problem.robots[0].kind == RobotKind::Urdf && problem.robots[0].model;
}

ArmGraph buildArmGraph(const Problem& problem, const ArmGraphOptions& options, geometry::Clock::time_point deadline) {
  if (!isArmProblem(problem)) throw UnsupportedProblem("buildArmGraph handles one URDF arm (on a fixed or a planar base)");
  if (problem.objects.empty()) throw UnsupportedProblem("an arm problem needs at least one object");
  return ArmBuilder(problem, options, deadline).build();
}

}  // namespace weave::placement_graph
