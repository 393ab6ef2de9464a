#include "weave/problem/problem.h"

#include <algorithm>

namespace weave {

std::string SourceLocation::str() const {
  if (line <= 0) return file + ": ";
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
}

ProblemError::ProblemError(SourceLocation where, const std::string& message)
    : std::runtime_error(where.str() + message), where_(std::move(where)), message_(message) {}

std::vector<geometry::Geometry> Container::walls() const {
  using geometry::Box;
  using geometry::Geometry;
  const double t = wall_thickness_m;
  const Vector3d& s = outer_size_m;
  auto at = [](double x, double y, double z) {
    Isometry3d X = Isometry3d::Identity();
    X.translation() = Vector3d(x, y, z);
    return X;
  };
  const double wall_h = s.z() - t;
  const double wall_z = t + wall_h / 2;
  return {
      Geometry{Box{{s.x(), s.y(), t}}, at(0, 0, t / 2)},
      Geometry{Box{{t, s.y(), wall_h}}, at(-(s.x() - t) / 2, 0, wall_z)},
      Geometry{Box{{t, s.y(), wall_h}}, at((s.x() - t) / 2, 0, wall_z)},
      Geometry{Box{{s.x() - 2 * t, t, wall_h}}, at(0, -(s.y() - t) / 2, wall_z)},
      Geometry{Box{{s.x() - 2 * t, t, wall_h}}, at(0, (s.y() - t) / 2, wall_z)},
  };
}

std::vector<Vector2d> Container::innerPolygon_W() const {
  const double hx = outer_size_m.x() / 2 - wall_thickness_m;
  const double hy = outer_size_m.y() / 2 - wall_thickness_m;
  std::vector<Vector2d> out;
  for (const Vector2d& c : {Vector2d(-hx, -hy), Vector2d(hx, -hy), Vector2d(hx, hy), Vector2d(-hx, hy)})
    out.push_back((X_WC * Vector3d(c.x(), c.y(), 0)).head<2>());
  return out;
}

double Container::innerBottomZ_m() const { return X_WC.translation().z() + wall_thickness_m; }

namespace {
template <class T>
const T* findByName(const std::vector<T>& items, const std::string& name) {
  auto it = std::find_if(items.begin(), items.end(), [&](const T& t) { return t.name == name; });
  return it == items.end() ? nullptr : &*it;
}
}  // namespace

const Object* Problem::findObject(const std::string& n) const { return findByName(objects, n); }
const Robot* Problem::findRobot(const std::string& n) const { return findByName(robots, n); }
const Region* Problem::findRegion(const std::string& n) const { return findByName(regions, n); }
const Container* Problem::findContainer(const std::string& n) const { return findByName(containers, n); }
const Obstacle* Problem::findObstacle(const std::string& n) const { return findByName(obstacles, n); }

}  // namespace weave
