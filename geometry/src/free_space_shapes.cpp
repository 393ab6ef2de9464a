// Floor projections and robot parts for the free space: plain Eigen, no CGAL (that is in
// free_space.cpp alone, which is slow to compile).
#include <algorithm>
#include <cmath>
#include <limits>

#include "weave/geometry/free_space.h"

namespace weave::geometry {
namespace {

// True when the (simple) polygon is convex: all turns have one sign.
bool isConvex(const std::vector<Vector2d>& poly) {
  const std::size_t n = poly.size();
  int sign = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vector2d a = poly[(i + 1) % n] - poly[i], b = poly[(i + 2) % n] - poly[(i + 1) % n];
    const double cross = a.x() * b.y() - a.y() * b.x();
    if (std::abs(cross) < 1e-15) continue;
    const int s = cross > 0 ? 1 : -1;
    if (sign != 0 && s != sign) return false;
    sign = s;
  }
  return true;
}

// The polygon as convex parts in frame A, its vertices mapped by f.
template <class F>
std::vector<RoundedPolygon> convexParts(const std::vector<Vector2d>& poly, F f) {
  std::vector<RoundedPolygon> out;
  if (isConvex(poly)) {
    RoundedPolygon r;
    for (const Vector2d& v : poly) r.core_m.push_back(f(v));
    out.push_back(r);
    return out;
  }
  for (const auto& t : triangulatePolygon(poly)) {
    RoundedPolygon r;
    for (int i : t) r.core_m.push_back(f(poly[i]));
    out.push_back(r);
  }
  return out;
}

Vector2d xy(const Isometry3d& X, const Vector3d& p) { return (X * p).head<2>(); }

}  // namespace

const char* toString(Connectivity c) {
  switch (c) {
    case Connectivity::Connected: return "connected";
    case Connectivity::Disconnected: return "disconnected";
    case Connectivity::StartBlocked: return "start blocked";
    case Connectivity::GoalBlocked: return "goal blocked";
  }
  return "";
}

std::vector<RoundedPolygon> floorProjection(const Shape& shape, const Isometry3d& X_WG, FreeSpaceBound bound) {
  const Vector3d axis_W = X_WG.linear().col(2);
  const bool upright = std::abs(std::abs(axis_W.z()) - 1.0) < 1e-9;
  if (const auto* box = std::get_if<Box>(&shape)) {
    // A box is convex: its projection is exactly the hull of its projected corners.
    RoundedPolygon r;
    const Vector3d h = box->size_m / 2;
    for (int i = 0; i < 8; ++i)
      r.core_m.push_back(xy(X_WG, Vector3d((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z())));
    if (upright) r.core_m.resize(4);  // top and bottom project onto each other
    return {r};
  }
  if (const auto* cyl = std::get_if<Cylinder>(&shape)) {
    const Vector2d c = X_WG.translation().head<2>();
    if (upright) return {{{c}, cyl->radius_m}};
    const Vector2d d = axis_W.head<2>() * cyl->length_m / 2;
    // The end discs project to ellipses with semi-axes r and r |cos tilt|.
    return {{{c - d, c + d}, bound == FreeSpaceBound::Outer ? cyl->radius_m : cyl->radius_m * std::abs(axis_W.z())}};
  }
  if (const auto* sph = std::get_if<Sphere>(&shape)) return {{{X_WG.translation().head<2>()}, sph->radius_m}};
  if (const auto* prism = std::get_if<Prism>(&shape)) {
    if (upright || bound == FreeSpaceBound::Inner)
      // Upright: exact. Tilted, inside: the projection holds its middle cross-section.
      return convexParts(prism->polygon_m, [&](const Vector2d& v) { return xy(X_WG, Vector3d(v.x(), v.y(), 0)); });
    RoundedPolygon r;
    for (const Vector2d& v : prism->polygon_m)
      for (double z : {-prism->height_m / 2, prism->height_m / 2}) r.core_m.push_back(xy(X_WG, Vector3d(v.x(), v.y(), z)));
    return {r};
  }
  const auto& mesh = std::get<Mesh>(shape);
  if (bound == FreeSpaceBound::Inner || !mesh.mesh || mesh.mesh->vertices_m.empty()) return {};
  RoundedPolygon r;
  for (const Vector3d& v : mesh.mesh->vertices_m) r.core_m.push_back(xy(X_WG, v));
  return {r};
}

std::vector<RoundedPolygon> robotParts(const Footprint& footprint) {
  if (footprint.isDisk()) return {{{Vector2d::Zero()}, footprint.radius_m}};
  const std::vector<Vector2d>& poly = footprint.polygon_m;
  std::vector<RoundedPolygon> out = convexParts(poly, [](const Vector2d& v) { return v; });
  // The inscribed disk about the origin is covered at every orientation: it keeps the inner
  // bound useful when the slices' shrinking leaves little of the polygon.
  const std::size_t n = poly.size();
  bool inside = false;
  double r_in = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vector2d& a = poly[j];
    const Vector2d& b = poly[i];
    if ((a.y() > 0) != (b.y() > 0) && 0 < (b.x() - a.x()) * (0 - a.y()) / (b.y() - a.y()) + a.x()) inside = !inside;
    const Vector2d ab = b - a;
    const double t = std::clamp(-a.dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    r_in = std::min(r_in, (a + t * ab).norm());
  }
  if (inside && r_in > 0) out.push_back({{Vector2d::Zero()}, r_in});
  return out;
}

std::vector<RoundedPolygon> transformed(const std::vector<RoundedPolygon>& parts, const Vector3d& X_AB_xyt) {
  const Eigen::Rotation2Dd R(X_AB_xyt.z());
  const Vector2d t = X_AB_xyt.head<2>();
  std::vector<RoundedPolygon> out = parts;
  for (RoundedPolygon& p : out)
    for (Vector2d& v : p.core_m) v = R * v + t;
  return out;
}

}  // namespace weave::geometry
