#include "weave/geometry/shape.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

namespace weave::geometry {
namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// z-component of (b - a) x (c - b): > 0 when a, b, c turn left.
double cross(const Vector2d& a, const Vector2d& b, const Vector2d& c) {
  const Vector2d u = b - a, v = c - b;
  return u.x() * v.y() - u.y() * v.x();
}

}  // namespace

Aabb boundsOf(const Shape& shape, const Isometry3d& X_AG) {
  Aabb box;
  const Eigen::Matrix3d& R = X_AG.linear();
  const Vector3d c = X_AG.translation();
  std::visit(Overloaded{
                 [&](const Box& b) {
                   // Half extents of a rotated box: |R| * (size / 2), exact.
                   const Vector3d h = R.cwiseAbs() * (0.5 * b.size_m);
                   box.extend(c - h);
                   box.extend(c + h);
                 },
                 [&](const Cylinder& cy) {
                   // Axis a = R z. Along world axis i the extent is the axis segment's
                   // |a_i| h/2 plus the end disks' r sqrt(1 - a_i^2).
                   const Vector3d a = R.col(2);
                   Vector3d h;
                   for (int i = 0; i < 3; ++i)
                     h[i] = std::abs(a[i]) * 0.5 * cy.length_m +
                            cy.radius_m * std::sqrt(std::max(0.0, 1.0 - a[i] * a[i]));
                   box.extend(c - h);
                   box.extend(c + h);
                 },
                 [&](const Sphere& s) {
                   box.extend(c - Vector3d::Constant(s.radius_m));
                   box.extend(c + Vector3d::Constant(s.radius_m));
                 },
                 [&](const Mesh& m) {
                   if (!m.mesh) return;
                   for (const Vector3d& v : m.mesh->vertices_m) box.extend(X_AG * v);
                 },
                 [&](const Prism& p) {
                   for (const Vector2d& v : p.polygon_m)
                     for (double z : {-0.5 * p.height_m, 0.5 * p.height_m})
                       box.extend(X_AG * Vector3d(v.x(), v.y(), z));
                 },
             },
             shape);
  return box;
}

Aabb boundsOf(const std::vector<Geometry>& geometries, const Isometry3d& X_AB) {
  Aabb box;
  for (const Geometry& g : geometries) box.extend(boundsOf(g.shape, X_AB * g.X_BG));
  return box;
}

std::string describe(const Shape& shape) {
  return std::visit(
      Overloaded{
          [](const Box& b) {
            return "box " + fmt(b.size_m.x()) + " x " + fmt(b.size_m.y()) + " x " +
                   fmt(b.size_m.z());
          },
          [](const Cylinder& c) {
            return "cylinder radius " + fmt(c.radius_m) + " length " + fmt(c.length_m);
          },
          [](const Sphere& s) { return "sphere radius " + fmt(s.radius_m); },
          [](const Mesh& m) {
            std::string name = m.source.empty()
                                   ? std::string("<inline>")
                                   : std::filesystem::path(m.source).filename().string();
            const size_t n = m.mesh ? m.mesh->triangles.size() : 0;
            return "mesh " + name + " (" + std::to_string(n) + " triangles)";
          },
          [](const Prism& p) {
            return "prism " + std::to_string(p.polygon_m.size()) + "-gon height " + fmt(p.height_m);
          },
      },
      shape);
}

double signedArea(const std::vector<Vector2d>& polygon) {
  const size_t n = polygon.size();
  double twice = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Vector2d& a = polygon[i];
    const Vector2d& b = polygon[(i + 1) % n];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<Vector2d>& polygon) {
  const int n = static_cast<int>(polygon.size());
  if (n < 3)
    throw GeometryError("triangulatePolygon: a polygon needs at least 3 vertices, got " +
                        std::to_string(n));
  for (const Vector2d& p : polygon)
    if (!p.allFinite()) throw GeometryError("triangulatePolygon: non-finite vertex");

  Vector2d lo = polygon[0], hi = polygon[0];
  for (const Vector2d& p : polygon) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).norm();
  const double area = signedArea(polygon);
  // Degenerate: all points (nearly) coincident or collinear. Relative to the polygon's size so
  // that millimeter and kilometer polygons behave alike.
  if (extent <= 0.0 || std::abs(area) <= 1e-12 * extent * extent)
    throw GeometryError("triangulatePolygon: degenerate polygon (area " + fmt(area) + ")");

  const double orient = area > 0.0 ? 1.0 : -1.0;  // work as if counter-clockwise
  const double eps = 1e-12 * extent * extent;     // tolerance on cross products (m^2)

  std::vector<int> idx(n);
  for (int i = 0; i < n; ++i) idx[i] = i;
  std::vector<std::array<int, 3>> tris;
  tris.reserve(n - 2);

  auto insideOrOn = [&](const Vector2d& p, const Vector2d& a, const Vector2d& b,
                        const Vector2d& c) {
    return orient * cross(a, b, p) >= -eps && orient * cross(b, c, p) >= -eps &&
           orient * cross(c, a, p) >= -eps;
  };

  while (idx.size() > 3) {
    const int m = static_cast<int>(idx.size());
    bool clipped = false;
    for (int k = 0; k < m && !clipped; ++k) {
      const int ip = idx[(k + m - 1) % m], ic = idx[k], in = idx[(k + 1) % m];
      const Vector2d &a = polygon[ip], &b = polygon[ic], &c = polygon[in];
      if (orient * cross(a, b, c) <= eps) continue;  // reflex or flat: not an ear
      bool blocked = false;
      for (int j = 0; j < m && !blocked; ++j) {
        const int iq = idx[j];
        if (iq == ip || iq == ic || iq == in) continue;
        const Vector2d& q = polygon[iq];
        if (q == a || q == b || q == c) continue;  // a repeated vertex does not block
        blocked = insideOrOn(q, a, b, c);
      }
      if (blocked) continue;
      tris.push_back({ip, ic, in});
      idx.erase(idx.begin() + k);
      clipped = true;
    }
    if (clipped) continue;
    // No ear: drop a flat vertex (collinear with its neighbours, or repeated); it only adds a
    // zero-area triangle. If there is none, the polygon intersects itself.
    bool dropped = false;
    for (int k = 0; k < m && !dropped; ++k) {
      const Vector2d& a = polygon[idx[(k + m - 1) % m]];
      const Vector2d& b = polygon[idx[k]];
      const Vector2d& c = polygon[idx[(k + 1) % m]];
      if (std::abs(cross(a, b, c)) <= eps) {
        idx.erase(idx.begin() + k);
        dropped = true;
      }
    }
    if (!dropped)
      throw GeometryError("triangulatePolygon: polygon is not simple (it intersects itself)");
  }
  const Vector2d &a = polygon[idx[0]], &b = polygon[idx[1]], &c = polygon[idx[2]];
  if (orient * cross(a, b, c) > eps) tris.push_back({idx[0], idx[1], idx[2]});
  if (tris.empty()) throw GeometryError("triangulatePolygon: degenerate polygon");
  // A self-intersecting polygon can still lose all its ears; its triangles then cover a
  // different area than the shoelace formula gives.
  double covered = 0.0;
  for (const auto& t : tris)
    covered += 0.5 * std::abs(cross(polygon[t[0]], polygon[t[1]], polygon[t[2]]));
  if (std::abs(covered - std::abs(area)) > 1e-9 * std::max(1.0, std::abs(area)) + n * eps)
    throw GeometryError("triangulatePolygon: polygon is not simple (it intersects itself)");
  return tris;
}

}  // namespace weave::geometry
