// Distance between two separated convex shapes by GJK (Gilbert, Johnson, Keerthi 1988), for
// CollisionScene's pairs of convex pieces: boxes, spheres, cylinders and convex polytopes (link
// hulls, extruded polygon parts). Internal to weave_geometry (collision_scene.cpp).
//
// Why not fcl::distance: on the Panda's link hulls (100-260 vertices) the smoother spends most
// of its time in FCL's GJK (libccd), whose support function allocates and clears a visited
// array per call and starts its edge walk at vertex 0 every time. Here a polytope's support is a
// hill climb on its edge graph that starts from the vertex found in the previous GJK iteration,
// without allocation. Only separated shapes are answered: touching or overlapping ones (distance
// below `touch_m`) are reported as such and the caller asks FCL's contact query for the depth.
//
//   const ConvexShape a = convexShapeOf(*object_a), b = convexShapeOf(*object_b);
//   if (a.kind != ConvexShape::Kind::None && b.kind != ConvexShape::Kind::None) {
//     const ConvexDistance d = convexDistance(a, X_WA, b, X_WB, 1e-9, 1e-9);
//     if (d.separated) use(d.distance_m, d.p_W_a, d.p_W_b);
//   }
#pragma once

#include <fcl/geometry/shape/convex.h>
#include <fcl/narrowphase/collision_object.h>

#include <array>
#include <memory>
#include <vector>

#include "weave/geometry/pose.h"

namespace weave::geometry::gjk {

// An fcl::Convexd that also keeps its vertices' neighbours (from its faces' edges) for the hill
// climb. Every convex piece CollisionScene makes is one.
class SupportConvex : public fcl::Convexd {
 public:
  // faces: FCL's layout (per face its vertex count, then its vertex indices).
  SupportConvex(const std::shared_ptr<const std::vector<fcl::Vector3d>>& vertices, int num_faces,
                const std::shared_ptr<const std::vector<int>>& faces);
  // The vertex maximizing dot(v, dir_C), climbing from vertex `start` (any index).
  int extremeVertex(const Vector3d& dir_C, int start) const;

 private:
  std::vector<int> first_;      // neighbours of vertex i: adjacent_[first_[i] .. first_[i + 1])
  std::vector<int> adjacent_;
};

// A convex piece as GJK sees it (local frame: FCL's, centred primitives).
struct ConvexShape {
  enum class Kind { None, Box, Sphere, Cylinder, Polytope } kind = Kind::None;
  Vector3d half_m = Vector3d::Zero();  // Box: half sizes; Cylinder: (radius, radius, half length)
  double radius_m = 0.0;               // Sphere, Cylinder
  const SupportConvex* polytope = nullptr;
};

// Kind::None for anything else (meshes, other FCL primitives, convexes not made by weave). A
// sphere is measured exactly: GJK runs on its centre and the radius is subtracted.
ConvexShape convexShapeOf(const fcl::CollisionObjectd& object);

struct ConvexDistance {
  bool separated = false;  // false: touching or overlapping (distance below touch_m); nothing else set
  double distance_m = 0.0;
  Vector3d p_W_a = Vector3d::Zero(), p_W_b = Vector3d::Zero();  // witness points, world frame
};

// Where a polytope's hill climbs start (a vertex index; any value is valid) and, on return,
// where its last one ended: from a previous query of the same pair at a nearby pose, most
// climbs are a step or two.
struct SupportHints {
  int a = 0, b = 0;
};

// Stops when the distance is known to within tolerance_m (the returned distance is then the
// length of a point of the Minkowski difference, at most tolerance_m above the true one), or
// when floating point allows no more progress (nearly parallel faces): then the distance is the
// best lower bound found (below the true one; the witness points may be up to about 1e-7 m
// farther apart than it).
ConvexDistance convexDistance(const ConvexShape& a, const Isometry3d& X_WA, const ConvexShape& b,
                              const Isometry3d& X_WB, double tolerance_m, double touch_m,
                              SupportHints* hints = nullptr);

// The distance between two swept shapes, each the convex hull of one shape at two poses (pass
// the same pose twice for a shape that does not move). Every state of a body moving between
// the poses lies within the hull grown by how far its points leave their chords, so the hull
// distance less those deviations bounds the distance over the whole motion from below
// (SceneClearance::segmentBounds). Besides the witness points, the answer splits each into its
// parts on the two poses: p_W_a = weight_a0 * p_W_a_at[0] + weight_a1 * p_W_a_at[1] (the
// weights sum to 1; a part of weight 0 is zero), which is what the distance's gradient with
// respect to each pose needs.
struct SweptDistance {
  bool separated = false;  // false: touching or overlapping hulls (below touch_m); nothing else set
  double distance_m = 0.0;
  Vector3d p_W_a = Vector3d::Zero(), p_W_b = Vector3d::Zero();
  double weight_a0 = 0.0, weight_a1 = 0.0, weight_b0 = 0.0, weight_b1 = 0.0;
  std::array<Vector3d, 2> p_W_a_at{Vector3d::Zero(), Vector3d::Zero()};
  std::array<Vector3d, 2> p_W_b_at{Vector3d::Zero(), Vector3d::Zero()};
};

// Hill-climb starting vertices, per shape and pose.
struct SweptHints {
  int a0 = 0, a1 = 0, b0 = 0, b1 = 0;
};

SweptDistance sweptDistance(const ConvexShape& a, const Isometry3d& X_WA0, const Isometry3d& X_WA1,
                            const ConvexShape& b, const Isometry3d& X_WB0, const Isometry3d& X_WB1,
                            double tolerance_m, double touch_m, SweptHints* hints = nullptr);

}  // namespace weave::geometry::gjk
