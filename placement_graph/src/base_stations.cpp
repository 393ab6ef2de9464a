#include "weave/placement_graph/base_stations.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "weave/geometry/shape.h"
#include "weave/placement_graph/arm_graph.h"
#include "weave/problem/problem_scene.h"

namespace weave::placement_graph {
namespace {

using geometry::GeometryError;

std::vector<Vector3d> probeGrid(const Region& region, double spacing_m, double height_m) {
  geometry::Aabb box;
  for (const Vector2d& v : region.polygon_W_m) box.extend(Vector3d(v.x(), v.y(), 0));
  std::vector<Vector3d> out;
  const int nx = std::max(1, static_cast<int>(std::floor((box.max_m.x() - box.min_m.x()) / spacing_m)));
  const int ny = std::max(1, static_cast<int>(std::floor((box.max_m.y() - box.min_m.y()) / spacing_m)));
  // Cell centers, so that every probe lies inside a rectangle with a margin.
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const Vector2d p(box.min_m.x() + (i + 0.5) * (box.max_m.x() - box.min_m.x()) / nx,
                       box.min_m.y() + (j + 0.5) * (box.max_m.y() - box.min_m.y()) / ny);
      if (pointInPolygon(p, region.polygon_W_m)) out.emplace_back(p.x(), p.y(), region.z_m + height_m);
    }
  return out;
}

}  // namespace

Isometry3d horizontalApproach(const Vector3d& p_W, const Vector2d& from_xy_W) {
  Vector3d d(p_W.x() - from_xy_W.x(), p_W.y() - from_xy_W.y(), 0.0);
  if (d.norm() < 1e-9) d = Vector3d::UnitX();
  d.normalize();
  Isometry3d X = Isometry3d::Identity();
  const Vector3d x_G = -Vector3d::UnitZ();
  X.linear().col(0) = x_G;
  X.linear().col(1) = d.cross(x_G);
  X.linear().col(2) = d;
  X.translation() = p_W;
  return X;
}

geometry::IkResult ikAtStation(const geometry::RobotModel& robot, const geometry::ToolFrame& tool,
                               const Isometry3d& X_WT, const Vector3d& xyt, const Eigen::VectorXd& q_arm_seed,
                               geometry::IkOptions options, std::chrono::steady_clock::time_point deadline,
                               const geometry::IkCollisionCheck& collision_check) {
  if (robot.baseType() != geometry::BaseType::Planar)
    throw GeometryError("ikAtStation: robot '" + robot.name() + "' has no planar base");
  if (q_arm_seed.size() != robot.numDofs()) throw GeometryError("ikAtStation: the seed has the wrong size");
  Eigen::VectorXd seed = q_arm_seed;
  seed.head<3>() = xyt;
  options.dofs.clear();
  for (int d : geometry::chainDofs(robot, tool.link))
    if (d >= 3) options.dofs.push_back(d);
  return geometry::solveIk(robot, tool, X_WT, seed, options, deadline, collision_check);
}

BaseStationResult chooseBaseStations(const Problem& problem, const Robot& robot, const Region& region,
                                     const BaseStationOptions& options,
                                     std::chrono::steady_clock::time_point deadline) {
  if (robot.kind != RobotKind::Urdf || !robot.model || robot.model->baseType() != geometry::BaseType::Planar)
    throw GeometryError("base stations: robot '" + robot.name + "' is not a URDF robot on a planar base");
  if (!(options.standoff_m > 0) || !(options.spacing_m > 0) || !(options.probe_spacing_m > 0) || options.max_stations < 1)
    throw GeometryError("base stations: standoff, spacings and max_stations must be positive");
  const geometry::RobotModel& model = *robot.model;
  const int tool_link = model.linkIndex(options.tool_link);
  if (tool_link < 0) throw GeometryError("base stations: robot '" + robot.name + "' has no link '" + options.tool_link + "'");
  const geometry::ToolFrame tool{tool_link, Isometry3d::Identity()};

  // The static world and this robot only.
  Problem statics;
  statics.file = problem.file;
  statics.floor_min_m = problem.floor_min_m;
  statics.floor_max_m = problem.floor_max_m;
  statics.obstacles = problem.obstacles;
  statics.containers = problem.containers;
  statics.robots = {robot};
  ProblemScene ps = buildScene(statics);
  addFloorEdges(ps.scene, statics);  // the arm's IK solutions stay over the floor
  const geometry::IkCollisionCheck check = geometry::sceneCollisionCheck(ps.scene, ps.robots.at(0));

  BaseStationResult result;
  result.probes_W = probeGrid(region, options.probe_spacing_m, options.probe_height_m);
  std::vector<BaseStation> candidates;
  const std::vector<Vector2d>& poly = region.polygon_W_m;  // counter-clockwise
  for (std::size_t e = 0; e < poly.size(); ++e) {
    const Vector2d a = poly[e], b = poly[(e + 1) % poly.size()];
    const double length = (b - a).norm();
    if (length < 1e-9) continue;
    const Vector2d along = (b - a) / length;
    const Vector2d outward(along.y(), -along.x());
    const int n = std::max(1, static_cast<int>(std::floor(length / options.spacing_m)));
    for (int k = 0; k < n; ++k) {
      if (std::chrono::steady_clock::now() >= deadline) {
        result.timed_out = true;
        break;
      }
      const Vector2d xy = a + along * (length * (k + 0.5) / n) + outward * options.standoff_m;
      BaseStation s;
      s.xyt = Vector3d(xy.x(), xy.y(), std::atan2(-outward.y(), -outward.x()));
      ++result.candidates;
      Eigen::VectorXd q = robot.q_start;
      q.head<3>() = s.xyt;
      // The base link (the root's body) must be free and over the floor; the arm only at the
      // IK solutions below (its start configuration may reach under the table: the arm graph
      // tucks it after backing out, docs/arms.md "Mobile base").
      ps.scene.setRobotConfiguration(ps.robots[0], q);
      const geometry::BodyId base_body = ps.scene.robotBodies(ps.robots[0]).front();
      const geometry::Aabb box = ps.scene.bodyBounds(base_body);
      if (!box.empty() && ((box.min_m.head<2>().array() < problem.floor_min_m.array()).any() ||
                           (box.max_m.head<2>().array() > problem.floor_max_m.array()).any())) {
        ++result.outside_candidates;
        continue;
      }
      if (!ps.scene.findCollisions(base_body).empty()) {
        ++result.colliding_candidates;
        continue;
      }
      for (std::size_t i = 0; i < result.probes_W.size(); ++i) {
        const geometry::IkResult ik =
            ikAtStation(model, tool, horizontalApproach(result.probes_W[i], xy), s.xyt, q, options.ik, deadline, check);
        if (ik.status == geometry::IkStatus::Timeout) result.timed_out = true;
        if (ik.status != geometry::IkStatus::Solved) continue;
        s.reached.push_back(static_cast<int>(i));
        s.q.push_back(ik.q);
      }
      if (!s.reached.empty()) candidates.push_back(std::move(s));
    }
  }

  // Greedy cover of the probes; ties keep the earlier candidate (deterministic).
  std::set<int> covered;
  std::vector<bool> used(candidates.size(), false);
  while (static_cast<int>(result.stations.size()) < options.max_stations) {
    int best = -1, best_gain = 0;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      if (used[c]) continue;
      int gain = 0;
      for (int i : candidates[c].reached) gain += covered.count(i) ? 0 : 1;
      if (gain > best_gain) best = static_cast<int>(c), best_gain = gain;
    }
    if (best < 0) break;
    used[best] = true;
    covered.insert(candidates[best].reached.begin(), candidates[best].reached.end());
    result.stations.push_back(candidates[best]);
  }
  return result;
}

}  // namespace weave::placement_graph
