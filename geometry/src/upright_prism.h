// Exact distance and intersection of upright prisms (internal to weave_geometry).
//
// An upright prism is a convex cross-section in the world's xy plane (a convex polygon or a
// disk) times a z interval: an upright cylinder, a box turned only about z, a convex polygon
// extruded along z. Both factors are convex and live in orthogonal subspaces, so
//   separated:   distance = sqrt(d_xy^2 + d_z^2)   (d_xy, d_z the gaps, 0 when they overlap)
//   penetrating: depth    = min(depth_xy, overlap_z)
// which is what `distance` computes, exactly: 2D nearest points of the cross-sections, SAT over
// the edge normals for the 2D depth of two polygons, the nearest edge or boundary point for a
// disk. CollisionScene uses this instead of FCL's GJK for such pairs (collision_scene.cpp).
//
//   UprightPrism a, b;
//   a.setDisk({0, 0}, 0.1, 0.0, 0.4);                                      // r 0.1, z in [0, 0.4]
//   b.setPolygon({{0.3, -0.1}, {0.5, -0.1}, {0.5, 0.1}, {0.3, 0.1}}, 0.0, 0.2);
//   PrismDistance d = distance(a, b);   // 0.2, from (0.1, 0, z) on a to (0.3, 0, z) on b
//   bool hit = intersects(a, b);        // false
#pragma once

#include <vector>

#include "weave/geometry/pose.h"

namespace weave::geometry {

struct UprightPrism {
  // Polygon cross-section: counter-clockwise vertices in world xy and the unit outward normal
  // of each edge i (vertex i to i + 1). Empty for a disk.
  std::vector<Vector2d> vertices_W;
  std::vector<Vector2d> normals_W;
  Vector2d center_W = Vector2d::Zero();  // disk cross-section
  double radius_m = 0.0;
  double z_min_m = 0.0, z_max_m = 0.0;

  bool isDisk() const { return vertices_W.empty(); }
  // Throws GeometryError for a radius that is not positive or an empty z interval.
  void setDisk(const Vector2d& center_W, double radius_m, double z_min_m, double z_max_m);
  // The vertices must be convex and counter-clockwise; throws GeometryError for fewer than 3,
  // a zero-length edge, a clockwise or degenerate polygon or an empty z interval. Convexity
  // itself is the caller's promise (it is not checked: this runs on every pose change).
  void setPolygon(std::vector<Vector2d> vertices_W, double z_min_m, double z_max_m);
};

struct PrismDistance {
  // Signed: > 0 apart (exact Euclidean distance), < 0 minus the penetration depth, 0 touching.
  double distance_m = 0.0;
  // Separated: the nearest points, |p_W_a - p_W_b| = distance_m. Penetrating: the deepest
  // points along the direction n (from a to b) of least penetration, p_W_a - p_W_b = depth n:
  // p_W_a is a's point deepest inside b, p_W_b b's point deepest inside a.
  Vector3d p_W_a = Vector3d::Zero();
  Vector3d p_W_b = Vector3d::Zero();
  // The closed sets are disjoint (distance_m > 0 except for rounding at touching).
  bool separated = false;
};

PrismDistance distance(const UprightPrism& a, const UprightPrism& b);
// Whether the closed sets intersect (touching_counts) or their interiors do (!touching_counts).
// The same decision as distance(): !separated, and distance_m < 0 for interiors.
bool intersects(const UprightPrism& a, const UprightPrism& b, bool touching_counts = true);

}  // namespace weave::geometry
