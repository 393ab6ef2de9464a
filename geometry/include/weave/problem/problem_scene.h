// The collision scene of a problem in its initial state: obstacles, container walls, objects at
// their initial poses, robots at their start configurations.
//
//   weave::ProblemScene ps = weave::buildScene(problem);
//   for (const weave::Contact& c : weave::findContacts(ps, 1e-3)) std::cout << c.a << " " << c.b;
#pragma once

#include <string>
#include <vector>

#include "weave/geometry/collision_scene.h"
#include "weave/problem/problem.h"

namespace weave {

struct ProblemScene {
  geometry::CollisionScene scene;
  std::vector<geometry::BodyId> obstacle_bodies;   // indexed like problem.obstacles
  std::vector<geometry::BodyId> container_bodies;  // like problem.containers
  std::vector<geometry::BodyId> object_bodies;     // like problem.objects
  std::vector<geometry::RobotId> robots;           // like problem.robots
};

ProblemScene buildScene(const Problem& problem);

// A colliding pair whose penetration is deeper than the tolerance (touching is not a contact).
struct Contact {
  std::string a, b;  // body names
  double depth_m = 0.0;
  geometry::BodyId body_a = -1, body_b = -1;
};
std::vector<Contact> findContacts(const ProblemScene& ps, double tolerance_m);

// Default contact tolerance for resting bodies: 1 mm.
inline constexpr double kContactTolerance_m = 1e-3;

}  // namespace weave
