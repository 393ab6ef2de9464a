#include "weave/problem/problem.h"

#include <algorithm>
#include <cmath>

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

bool pointInPolygon(const Vector2d& p, const std::vector<Vector2d>& polygon) {
  bool inside = false;
  const std::size_t n = polygon.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vector2d& a = polygon[i];
    const Vector2d& b = polygon[j];
    // On an edge counts as inside.
    const Vector2d ab = b - a, ap = p - a;
    const double cross = ab.x() * ap.y() - ab.y() * ap.x();
    if (std::abs(cross) < 1e-12 && ap.dot(ab) >= -1e-12 && ap.dot(ab) <= ab.squaredNorm() + 1e-12) return true;
    if ((a.y() > p.y()) != (b.y() > p.y()) && p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

bool objectIn(const Problem& problem, const Object& object, const Isometry3d& X_WO, const std::string& target) {
  const double bottom_z = geometry::boundsOf(object.shape, X_WO).min_m.z();
  const Vector2d center = X_WO.translation().head<2>();
  if (const Region* r = problem.findRegion(target))
    return pointInPolygon(center, r->polygon_W_m) && std::abs(bottom_z - r->z_m) <= kRestTolerance_m;
  if (const Container* c = problem.findContainer(target))
    return pointInPolygon(center, c->innerPolygon_W()) && std::abs(bottom_z - c->innerBottomZ_m()) <= kRestTolerance_m;
  return false;
}

namespace {
template <class T>
const T* findByName(const std::vector<T>& items, const std::string& name) {
  auto it = std::find_if(items.begin(), items.end(), [&](const T& t) { return t.name == name; });
  return it == items.end() ? nullptr : &*it;
}
}  // namespace

const Object* Problem::findObject(const std::string& n) const { return findByName(objects, n); }
int Problem::objectIndex(const std::string& n) const {
  const Object* o = findObject(n);
  return o ? static_cast<int>(o - objects.data()) : -1;
}
int Problem::robotIndex(const std::string& n) const {
  const Robot* r = findRobot(n);
  return r ? static_cast<int>(r - robots.data()) : -1;
}
Eigen::VectorXd Robot::velocityLimits() const {
  if (max_velocity.size() > 0) return max_velocity;
  Eigen::VectorXd v = model->velocityLimits();
  const bool planar = model->baseType() == geometry::BaseType::Planar;
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    if (planar && j < 2) v[j] = kDefaultBaseVelocity_m_s;
    else if (planar && j == 2) v[j] = kDefaultBaseVelocity_rad_s;
    else if (!(v[j] > 0) || !std::isfinite(v[j])) v[j] = kDefaultBaseVelocity_rad_s;
  }
  return v;
}

Eigen::VectorXd Robot::accelerationLimits() const {
  if (max_acceleration.size() > 0) return max_acceleration;
  return kDefaultAccelerationPerVelocity_1_s * velocityLimits();
}

const Robot* Problem::findRobot(const std::string& n) const { return findByName(robots, n); }
const Region* Problem::findRegion(const std::string& n) const { return findByName(regions, n); }
const Container* Problem::findContainer(const std::string& n) const { return findByName(containers, n); }
const Obstacle* Problem::findObstacle(const std::string& n) const { return findByName(obstacles, n); }

}  // namespace weave
