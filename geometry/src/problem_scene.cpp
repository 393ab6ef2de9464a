#include "weave/problem/problem_scene.h"

#include <algorithm>

namespace weave {

using geometry::BodyKind;

ProblemScene buildScene(const Problem& problem) {
  ProblemScene ps;
  geometry::CollisionScene& s = ps.scene;
  for (const Obstacle& o : problem.obstacles)
    ps.obstacle_bodies.push_back(s.addBody(o.name, BodyKind::Static, {{o.shape, Isometry3d::Identity()}}, o.X_WO));
  for (const Container& c : problem.containers)
    ps.container_bodies.push_back(s.addBody(c.name, BodyKind::Static, c.walls(), c.X_WC));
  for (const Object& o : problem.objects)
    ps.object_bodies.push_back(
        s.addBody(o.name, BodyKind::Movable, {{o.shape, Isometry3d::Identity()}}, o.X_WO_initial));
  for (const Robot& r : problem.robots) {
    const geometry::RobotId id = s.addRobot(*r.model, r.name);
    s.setRobotConfiguration(id, r.q_start);
    for (const auto& [a, b] : r.allowed_collisions) {
      const geometry::BodyId ba = s.findBody(a), bb = s.findBody(b);
      if (ba >= 0 && bb >= 0) s.allowCollision(ba, bb);
    }
    ps.robots.push_back(id);
  }
  return ps;
}

std::vector<Contact> findContacts(const ProblemScene& ps, double tolerance_m) {
  std::vector<Contact> out;
  for (const geometry::CollisionPair& c : ps.scene.findCollisions()) {
    const geometry::DistanceResult d = ps.scene.distance(c.a, c.b);
    if (d.distance_m >= -tolerance_m) continue;
    out.push_back({ps.scene.bodyName(c.a), ps.scene.bodyName(c.b), -d.distance_m, c.a, c.b});
  }
  return out;
}

}  // namespace weave
