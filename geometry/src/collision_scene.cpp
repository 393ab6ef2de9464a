// CollisionScene on FCL 0.7. Every FCL type stays in this file.
//
// Each body owns one fcl::CollisionObjectd per convex piece of its geometries (a primitive, a
// mesh, or one convex part of a prism), all registered in a single dynamic AABB tree. The body
// id rides in the object's user data.
//
// Shapes:
//   Box, Cylinder, Sphere -> the FCL primitive (solid).
//   Mesh                  -> BVHModel<OBBRSS>, built once per TriangleMesh and shared. A mesh is
//                            a surface: something wholly inside a closed mesh does not touch it.
//                            Robot links: a closed mesh whose convex hull adds at most
//                            kRobotHullVolumeExcess of its volume (an open one: whose hull stays
//                            within kRobotHullMaxGap_m of it) is its hull, an fcl::Convexd
//                            (solid; GJK distances, far cheaper than BVH-BVH ones). Every user of
//                            the scene (planners, smoothing, the validator) sees the same hull.
//   Prism                 -> the polygon cut into convex parts (ear clipping, then
//                            Hertel-Mehlhorn merging), each extruded into an fcl::Convexd.
//                            Prisms are therefore solid: a box inside a prism's arm collides even
//                            when it does not cross the prism's surface, which an extruded
//                            triangle mesh (a BVH surface) would miss.
//
// Signed distance (distance(), minDistance()): the minimum over the object pairs of two bodies.
// FCL 0.7's signed distance (enable_signed_distance) is not used, for three reasons found here:
// its libccd EPA trips an assertion that aborts the process on some box-box configurations
// (Debian builds libfcl with assertions on), it runs GJK on sphere pairs instead of the exact
// closed forms, and for meshes it only keeps a single contact. Instead:
//   * primitives and convex parts: unsigned fcl::distance (GJK; closed forms for sphere-sphere,
//     sphere-box, sphere-cylinder). When it says they touch or overlap (<= kTouch), a collision
//     query with contacts gives the depth (closed forms for box-box, sphere-box, sphere-sphere;
//     libccd MPR otherwise, approximate): distance = -depth, witnesses the deepest points.
//   * pairs with a mesh: a collision query with up to kMaxContacts contacts first; if it
//     collides, distance = -(largest contact depth), both witness points at that contact. This
//     is approximate: FCL's depths are per triangle (mesh-mesh contacts can report up to a
//     triangle's size, or 0 for coplanar faces, so at least kMinDepth is reported to keep the
//     sign). Otherwise the unsigned BVH distance, which is exact. The collision query comes
//     first because FCL leaves a sphere-triangle distance uninitialized when they intersect.
//     FCL 0.7 also reports sphere-mesh witnesses in local frames and does not swap its answer
//     for (shape, mesh) argument order: both are corrected here.
// Rule of thumb for callers: the sign is reliable everywhere; negative magnitudes are exact for
// sphere/box pairs and upright prisms, close for other primitives, and only indicative when a
// mesh is involved.
//
// Upright prisms: a cylinder whose axis is world z, a box with one of its axes along world z, a
// convex part of a Prism (an extrusion, recorded when it is made) whose extrusion axis is world
// z, each within kUprightTolerance. In the planar scenes every body is one. Two of them get the
// exact closed forms of upright_prism.h instead of FCL, for distances and collision tests alike
// (libccd GJK was the top of the smoothing profile). Their prism is computed from the object's
// transform when first needed after a move. Everything else (spheres, meshes, robot link hulls,
// tilted shapes) keeps the FCL path above. Exactly touching follows FCL: its
// box-box test (a closed form) calls touching boxes colliding, its GJK/MPR tests (every other
// pair) do not. As contactPenetration does, a collision reports at least kMinDepth, so for two
// upright prisms colliding is exactly a negative distance.
#include "weave/geometry/collision_scene.h"

#include "convex_distance.h"
#include "upright_prism.h"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <numeric>
#include <set>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace weave::geometry {
namespace {

using Object = fcl::CollisionObjectd;
using GeometryPtr = std::shared_ptr<fcl::CollisionGeometryd>;
using Bvh = fcl::BVHModel<fcl::OBBRSSd>;

constexpr double kTouch = 1e-9;         // unsigned distances below this get a contact query
constexpr double kMinDepth = 1e-9;      // depth reported for a collision without a depth
constexpr double kGjkTolerance = 1e-9;  // GJK termination (FCL's default 1e-6 is coarse)
constexpr int kMaxContacts = 256;       // contacts gathered to estimate a mesh penetration depth
// A cylinder's axis (an extrusion's, one of a box's) this close to world z makes an upright prism.
constexpr double kUprightTolerance = 1e-9;

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// A convex polygon extruded along its local z over +-half_height_m (extrudedConvex), recorded
// when it is made: an fcl::Convexd does not say that it is one.
struct Extrusion {
  std::vector<Vector2d> polygon;  // counter-clockwise, no collinear vertices, object frame
  double half_height_m = 0.0;
};

// What each FCL object's user data points to: its body, and its upright prism (cached for the
// object's current transform, dropped by every move) when its shape can be one.
struct ObjectInfo {
  BodyId body = -1;
  enum class Source { None, Box, Cylinder, Extrusion } source = Source::None;
  std::shared_ptr<const Extrusion> extrusion;
  bool cached = false;
  bool upright = false;
  UprightPrism prism;
};

ObjectInfo* infoOf(const Object* o) { return static_cast<ObjectInfo*>(o->getUserData()); }
BodyId bodyOf(const Object* o) { return infoOf(o)->body; }

std::pair<BodyId, BodyId> ordered(BodyId a, BodyId b) { return {std::min(a, b), std::max(a, b)}; }

bool isBvh(const Object* o) { return o->getObjectType() == fcl::OT_BVH; }

struct PairDistance {
  double d = std::numeric_limits<double>::infinity();
  Vector3d p1 = Vector3d::Zero(), p2 = Vector3d::Zero();
};

const fcl::Sphered* asSphere(const Object* o) {
  return o->getObjectType() == fcl::OT_GEOM && o->getNodeType() == fcl::GEOM_SPHERE
             ? static_cast<const fcl::Sphered*>(o->collisionGeometry().get())
             : nullptr;
}

// Minus the deepest contact of a collision query, or false when the objects do not collide.
// FCL's depths are taken by magnitude: its sphere-triangle test reports them negative.
// Witnesses: for meshes both at the contact position; for primitives the deepest points along
// the contact normal n (from o1 to o2): a sphere's is c + r n (or c - r n), otherwise FCL's
// contact position is the middle of the penetration segment (box, cylinder, convex).
bool contactPenetration(const Object* o1, const Object* o2, PairDistance* out) {
  fcl::CollisionRequestd request;
  request.enable_contact = true;
  request.num_max_contacts = kMaxContacts;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::CollisionResultd result;
  fcl::collide(o1, o2, request, result);
  if (!result.isCollision()) return false;
  double depth = 0.0;
  Vector3d pos = 0.5 * (o1->getTranslation() + o2->getTranslation());
  Vector3d normal = Vector3d::Zero();
  for (size_t i = 0; i < result.numContacts(); ++i) {
    const fcl::Contactd& c = result.getContact(i);
    const double di = std::abs(c.penetration_depth);
    if (i == 0 || di > depth) {
      depth = di;
      pos = c.pos;
      normal = c.normal;
    }
  }
  // Colliding is negative even when FCL has no depth (coplanar triangles report 0).
  out->d = -std::max(depth, kMinDepth);
  out->p1 = out->p2 = pos;
  if (isBvh(o1) || isBvh(o2) || !(normal.norm() > 0.5)) return true;
  normal.normalize();
  if (const fcl::Sphered* s1 = asSphere(o1)) {
    out->p1 = o1->getTranslation() + s1->radius * normal;
    out->p2 = out->p1 - depth * normal;
  } else if (const fcl::Sphered* s2 = asSphere(o2)) {
    out->p2 = o2->getTranslation() - s2->radius * normal;
    out->p1 = out->p2 + depth * normal;
  } else {
    out->p1 = pos + 0.5 * depth * normal;
    out->p2 = pos - 0.5 * depth * normal;
  }
  return true;
}

// Unsigned fcl::distance (negative or meaningless when the objects overlap); false when FCL threw.
bool fclDistance(const Object* o1, const Object* o2, PairDistance* out,
                 fcl::DistanceResultd* raw = nullptr) {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.enable_signed_distance = false;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.distance_tolerance = kGjkTolerance;
  fcl::DistanceResultd result;
  try {
    fcl::distance(o1, o2, request, result);
  } catch (const std::exception&) {
    return false;
  }
  out->d = result.min_distance;
  out->p1 = result.nearest_points[0];
  out->p2 = result.nearest_points[1];
  if (raw) *raw = result;
  return true;
}

// Closest point to p on triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
Vector3d closestOnTriangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                           const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Distance between a mesh (first) and anything. FCL's BVH distance is unsigned, and when a sphere
// intersects a triangle it leaves that triangle's distance uninitialized, so collisions are
// settled first with a collision query; the distance query then only sees separated objects.
PairDistance meshDistance(const Object* mesh, const Object* other) {
  PairDistance out;
  if (contactPenetration(mesh, other, &out)) return out;
  fcl::DistanceResultd raw;
  if (!fclDistance(mesh, other, &out, &raw)) {
    out.d = 0.0;  // not colliding, distance unknown: say touching
    out.p1 = out.p2 = 0.5 * (mesh->getTranslation() + other->getTranslation());
    return out;
  }
  out.d = std::max(out.d, 0.0);
  // FCL 0.7 reports sphere-mesh witnesses in the two local frames; rebuild them in the world
  // from the nearest triangle (raw.b1, the mesh being first).
  if (other->getObjectType() == fcl::OT_GEOM && other->getNodeType() == fcl::GEOM_SPHERE &&
      raw.b1 >= 0) {
    const auto& bvh = static_cast<const Bvh&>(*mesh->collisionGeometry());
    const fcl::Triangle& t = bvh.tri_indices[raw.b1];
    const Isometry3d& X_WM = mesh->getTransform();
    const Vector3d c = other->getTranslation();
    const Vector3d q = X_WM * closestOnTriangle(X_WM.inverse() * c, bvh.vertices[t[0]],
                                                bvh.vertices[t[1]], bvh.vertices[t[2]]);
    const double r = static_cast<const fcl::Sphered&>(*other->collisionGeometry()).radius;
    const Vector3d n = (q - c).norm() > 0 ? Vector3d((q - c).normalized()) : Vector3d::UnitX();
    out.p1 = q;
    out.p2 = c + r * n;
  }
  return out;
}

// The column of R within kUprightTolerance of +-world z, or -1.
int verticalAxis(const Eigen::Matrix3d& R) {
  for (int k = 0; k < 3; ++k)
    if (std::hypot(R(0, k), R(1, k)) <= kUprightTolerance) return k;
  return -1;
}

// The object as an upright prism at its current transform; false when its shape is not one
// (spheres, meshes, robot link hulls) or its transform tilts it.
bool computeUprightPrism(const Object* o, const ObjectInfo& info, UprightPrism* prism) {
  const Eigen::Matrix3d& R = o->getRotation();
  const Vector3d& t = o->getTranslation();
  switch (info.source) {
    case ObjectInfo::Source::None:
      return false;
    case ObjectInfo::Source::Cylinder: {
      if (verticalAxis(R) != 2) return false;
      const auto& c = static_cast<const fcl::Cylinderd&>(*o->collisionGeometry());
      prism->setDisk(t.head<2>(), c.radius, t.z() - 0.5 * c.lz, t.z() + 0.5 * c.lz);
      return true;
    }
    case ObjectInfo::Source::Box: {
      const int k = verticalAxis(R);
      if (k < 0) return false;
      const Vector3d half = 0.5 * static_cast<const fcl::Boxd&>(*o->collisionGeometry()).side;
      int i = (k + 1) % 3, j = (k + 2) % 3;
      if (R(0, i) * R(1, j) - R(1, i) * R(0, j) < 0) std::swap(i, j);  // u_i, u_j counter-clockwise
      const Vector2d c = t.head<2>();
      const Vector2d ui = half[i] * R.col(i).head<2>(), uj = half[j] * R.col(j).head<2>();
      std::vector<Vector2d> v = std::move(prism->vertices_W);  // reuses its storage
      v.assign({c - ui - uj, c + ui - uj, c + ui + uj, c - ui + uj});
      prism->setPolygon(std::move(v), t.z() - half[k], t.z() + half[k]);
      return true;
    }
    case ObjectInfo::Source::Extrusion: {
      if (verticalAxis(R) != 2) return false;
      const Eigen::Matrix2d R_xy = R.topLeftCorner<2, 2>();
      std::vector<Vector2d> v = std::move(prism->vertices_W);
      v.clear();
      for (const Vector2d& p : info.extrusion->polygon) v.push_back(R_xy * p + t.head<2>());
      if (R(2, 2) < 0) std::reverse(v.begin(), v.end());  // upside down: mirrored in xy
      const double h = info.extrusion->half_height_m;
      prism->setPolygon(std::move(v), t.z() - h, t.z() + h);
      return true;
    }
  }
  return false;
}

const UprightPrism* uprightPrism(const Object* o) {
  ObjectInfo& info = *infoOf(o);
  if (info.source == ObjectInfo::Source::None) return nullptr;
  if (!info.cached) {
    try {
      info.upright = computeUprightPrism(o, info, &info.prism);
    } catch (const GeometryError&) {
      info.upright = false;  // degenerate after all: FCL decides
    }
    info.cached = true;
  }
  return info.upright ? &info.prism : nullptr;
}

// Both objects as upright prisms, or false.
bool uprightPair(const Object* o1, const Object* o2, const UprightPrism** a, const UprightPrism** b) {
  *a = uprightPrism(o1);
  *b = *a ? uprightPrism(o2) : nullptr;
  return *b != nullptr;
}

// FCL's box-box test (a closed form) counts exactly touching boxes as colliding; its GJK/MPR
// tests (every other pair) do not. The closed forms follow FCL pair by pair.
bool touchingCollides(const Object* o1, const Object* o2) {
  return infoOf(o1)->source == ObjectInfo::Source::Box && infoOf(o2)->source == ObjectInfo::Source::Box;
}

// The closed form of two upright prisms, with the scene's convention that a collision has a
// negative distance (at least kMinDepth deep, as contactPenetration reports).
PairDistance prismDistance(const Object* o1, const Object* o2, const UprightPrism& a, const UprightPrism& b) {
  const PrismDistance r = distance(a, b);
  const bool hit = touchingCollides(o1, o2) ? !r.separated : r.distance_m < 0.0;
  PairDistance out;
  out.d = hit ? std::min(r.distance_m, -kMinDepth) : std::max(r.distance_m, 0.0);
  out.p1 = r.p_W_a;
  out.p2 = r.p_W_b;
  return out;
}

// Whether a mesh's root bounding box and a convex object's local box (as an oriented box) are
// disjoint: then the two cannot collide. FCL's mesh-convex collision fits an oriented box to
// the convex's vertices in every call (covariance and eigenvectors over hundreds of vertices:
// a fifth of an arm's replay checks), before its own root test.
bool meshAndConvexBoxesDisjoint(const Object* mesh, const Object* convex) {
  if (convex->getObjectType() != fcl::OT_GEOM || convex->getNodeType() != fcl::GEOM_CONVEX) return false;
  const auto* bvh = static_cast<const Bvh*>(mesh->collisionGeometry().get());
  if (bvh->getNumBVs() == 0) return false;
  const fcl::OBBd& root_M = bvh->getBV(0).bv.obb;
  const fcl::AABBd& box_C = convex->collisionGeometry()->aabb_local;
  const Isometry3d X_MC = mesh->getTransform().inverse() * convex->getTransform();
  fcl::OBBd box_M;
  box_M.axis = X_MC.linear();
  box_M.To = X_MC * box_C.center();
  box_M.extent = 0.5 * (box_C.max_ - box_C.min_);
  return !root_M.overlap(box_M);
}

// The narrow phase of a collision query: the closed form for two upright prisms, FCL otherwise.
bool narrowCollide(const Object* o1, const Object* o2) {
  const UprightPrism *a, *b;
  if (uprightPair(o1, o2, &a, &b)) return intersects(*a, *b, touchingCollides(o1, o2));
  if ((isBvh(o1) && meshAndConvexBoxesDisjoint(o1, o2)) || (isBvh(o2) && meshAndConvexBoxesDisjoint(o2, o1)))
    return false;
  fcl::CollisionRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::CollisionResultd result;
  fcl::collide(o1, o2, request, result);
  return result.isCollision();
}

// Per pair of objects, where GJK's hill climbs ended last time (convex_distance.h): only where
// a search starts. Kept per scene, so that a scene's answers depend only on its own queries
// (results can differ in the last digits with where a climb starts, on shapes with parallel
// faces); entries of objects since freed (their addresses reused) are harmless.
struct ObjectPairHash {
  std::size_t operator()(const std::pair<const Object*, const Object*>& k) const {
    return std::hash<const void*>()(k.first) * 31u + std::hash<const void*>()(k.second);
  }
};
using SupportHintMap = std::unordered_map<std::pair<const Object*, const Object*>, gjk::SupportHints, ObjectPairHash>;

PairDistance pairDistance(const Object* o1, const Object* o2, SupportHintMap& hints) {
  if (const UprightPrism *a, *b; uprightPair(o1, o2, &a, &b)) return prismDistance(o1, o2, *a, *b);
  if (isBvh(o1)) return meshDistance(o1, o2);
  if (isBvh(o2)) {  // FCL does not swap its answer back for (shape, mesh): keep the mesh first
    PairDistance r = meshDistance(o2, o1);
    std::swap(r.p1, r.p2);
    return r;
  }
  // Primitives and convex parts: GJK distance when apart; when they overlap, the deepest
  // contact of a collision query (closed forms for box-box, sphere-box and sphere-sphere, MPR
  // otherwise). FCL's signed distance (libccd EPA) is not used: the Debian build keeps its
  // assertions and aborts the process on some box-box configurations.
  PairDistance out;
  // Pairs with a convex polytope (robot link hulls, extruded polygon parts): weave's GJK
  // (convex_distance.h). Pairs of primitives keep FCL, with its closed forms.
  using Kind = gjk::ConvexShape::Kind;
  if (const gjk::ConvexShape a = gjk::convexShapeOf(*o1), b = gjk::convexShapeOf(*o2);
      a.kind != Kind::None && b.kind != Kind::None && (a.kind == Kind::Polytope || b.kind == Kind::Polytope)) {
    const gjk::ConvexDistance d =
        gjk::convexDistance(a, o1->getTransform(), b, o2->getTransform(), kGjkTolerance, kTouch, &hints[{o1, o2}]);
    if (d.separated) return {d.distance_m, d.p_W_a, d.p_W_b};
    // Touching or overlapping: FCL's answer, as for the other pairs.
  }
  const bool ok = fclDistance(o1, o2, &out);
  if (ok && out.d > kTouch) return out;
  if (contactPenetration(o1, o2, &out)) return out;
  if (!ok) out.p1 = out.p2 = 0.5 * (o1->getTranslation() + o2->getTranslation());
  out.d = ok ? std::max(out.d, 0.0) : 0.0;  // touching
  return out;
}

bool collides(const Object* o1, const Object* o2) {
  if (!o1->getAABB().overlap(o2->getAABB())) return false;
  return narrowCollide(o1, o2);
}

double cross2(const Vector2d& a, const Vector2d& b, const Vector2d& c) {
  const Vector2d u = b - a, v = c - b;
  return u.x() * v.y() - u.y() * v.x();
}

// Convex parts of a simple polygon, each as counter-clockwise indices into `polygon`.
std::vector<std::vector<int>> convexParts(const std::vector<Vector2d>& polygon) {
  const int n = static_cast<int>(polygon.size());
  const bool ccw = signedArea(polygon) > 0.0;
  std::vector<std::array<int, 3>> tris = triangulatePolygon(polygon);  // throws if degenerate
  double extent = 0.0;
  for (const Vector2d& p : polygon) extent = std::max(extent, (p - polygon[0]).norm());
  const double eps = 1e-12 * extent * extent;
  auto convex = [&](const std::vector<int>& poly) {
    const size_t m = poly.size();
    for (size_t i = 0; i < m; ++i)
      if (cross2(polygon[poly[i]], polygon[poly[(i + 1) % m]], polygon[poly[(i + 2) % m]]) < -eps)
        return false;
    return true;
  };
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  if (!ccw) std::reverse(all.begin(), all.end());
  if (convex(all)) return {all};

  std::vector<std::vector<int>> parts;
  for (auto t : tris) {
    if (!ccw) std::swap(t[1], t[2]);
    parts.push_back({t[0], t[1], t[2]});
  }
  // Hertel-Mehlhorn: remove diagonals while the union of the two sides stays convex.
  bool merged = true;
  while (merged) {
    merged = false;
    for (size_t i = 0; i < parts.size() && !merged; ++i) {
      for (size_t j = i + 1; j < parts.size() && !merged; ++j) {
        const std::vector<int>&P = parts[i], &Q = parts[j];
        // Shared edge: u -> v in P and v -> u in Q.
        for (size_t k = 0; k < P.size() && !merged; ++k) {
          const int u = P[k], v = P[(k + 1) % P.size()];
          auto qv = std::find(Q.begin(), Q.end(), v);
          if (qv == Q.end()) continue;
          const size_t l = static_cast<size_t>(qv - Q.begin());
          if (Q[(l + 1) % Q.size()] != u) continue;
          std::vector<int> joined;
          for (size_t s = 0; s < P.size(); ++s) joined.push_back(P[(k + 1 + s) % P.size()]);
          // joined = v ... u; then Q after u up to before v.
          for (size_t s = 2; s < Q.size(); ++s) joined.push_back(Q[(l + s) % Q.size()]);
          if (!convex(joined)) continue;
          parts[i] = std::move(joined);
          parts.erase(parts.begin() + static_cast<std::ptrdiff_t>(j));
          merged = true;
        }
      }
    }
  }
  return parts;
}

// A convex polygon (counter-clockwise) extruded over z in +-h/2, and what it is made of.
std::pair<GeometryPtr, std::shared_ptr<const Extrusion>> extrudedConvex(const std::vector<Vector2d>& polygon,
                                                                        std::vector<int> part, double height) {
  // Drop repeated and collinear vertices: they would make degenerate side faces.
  double extent = 0.0;
  for (int i : part) extent = std::max(extent, (polygon[i] - polygon[part[0]]).norm());
  for (size_t k = 0; part.size() > 3 && k < part.size();) {
    const size_t m = part.size();
    if (std::abs(cross2(polygon[part[(k + m - 1) % m]], polygon[part[k]],
                        polygon[part[(k + 1) % m]])) <= 1e-12 * extent * extent)
      part.erase(part.begin() + static_cast<std::ptrdiff_t>(k));
    else
      ++k;
  }
  const int m = static_cast<int>(part.size());
  auto extrusion = std::make_shared<Extrusion>();
  for (int i : part) extrusion->polygon.push_back(polygon[i]);
  extrusion->half_height_m = 0.5 * height;
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (int i : part) {
    vertices->emplace_back(polygon[i].x(), polygon[i].y(), -0.5 * height);  // 2k: bottom
    vertices->emplace_back(polygon[i].x(), polygon[i].y(), 0.5 * height);   // 2k+1: top
  }
  auto faces = std::make_shared<std::vector<int>>();
  faces->push_back(m);  // bottom, seen from below: clockwise from above
  for (int k = m - 1; k >= 0; --k) faces->push_back(2 * k);
  faces->push_back(m);  // top
  for (int k = 0; k < m; ++k) faces->push_back(2 * k + 1);
  for (int k = 0; k < m; ++k) {  // sides, outward
    const int k1 = (k + 1) % m;
    faces->insert(faces->end(), {4, 2 * k, 2 * k1, 2 * k1 + 1, 2 * k + 1});
  }
  return {std::make_shared<gjk::SupportConvex>(vertices, m + 2, faces), std::move(extrusion)};
}

// The mesh's vertices with duplicates (within `tolerance`) merged, and its triangles over them.
TriangleMesh welded(const TriangleMesh& mesh, double tolerance) {
  TriangleMesh out;
  std::map<std::array<long long, 3>, int> index;
  std::vector<int> remap(mesh.vertices_m.size());
  for (std::size_t i = 0; i < mesh.vertices_m.size(); ++i) {
    const Vector3d& v = mesh.vertices_m[i];
    const std::array<long long, 3> key{std::llround(v.x() / tolerance), std::llround(v.y() / tolerance),
                                       std::llround(v.z() / tolerance)};
    auto [it, added] = index.emplace(key, static_cast<int>(out.vertices_m.size()));
    if (added) out.vertices_m.push_back(v);
    remap[i] = it->second;
  }
  for (const auto& t : mesh.triangles) {
    const std::array<int, 3> w{remap[t[0]], remap[t[1]], remap[t[2]]};
    if (w[0] != w[1] && w[1] != w[2] && w[0] != w[2]) out.triangles.push_back(w);
  }
  return out;
}

// Signed volume enclosed by consistently oriented triangles (divergence theorem).
double enclosedVolume(const TriangleMesh& mesh) {
  double v = 0.0;
  for (const auto& t : mesh.triangles)
    v += mesh.vertices_m[t[0]].dot(mesh.vertices_m[t[1]].cross(mesh.vertices_m[t[2]])) / 6.0;
  return v;
}

// Every undirected edge in exactly two triangles, once in each direction.
bool isClosed(const TriangleMesh& mesh) {
  std::map<std::pair<int, int>, int> directed;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, n] : directed) {
    auto back = directed.find({e.second, e.first});
    if (n != 1 || back == directed.end() || back->second != 1) return false;
  }
  return !mesh.triangles.empty();
}

// Incremental 3D convex hull of points (outward triangles). Throws GeometryError when the
// points are all on a plane.
std::vector<std::array<int, 3>> hullTriangles(const std::vector<Vector3d>& P) {
  const int n = static_cast<int>(P.size());
  if (n < 4) throw GeometryError("convex hull: fewer than 4 distinct vertices");
  Aabb box;
  for (const Vector3d& p : P) box.extend(p);
  const double eps = 1e-10 * std::max(1e-6, (box.max_m - box.min_m).norm());
  // A first tetrahedron from extreme points.
  int i0 = 0;
  for (int i = 1; i < n; ++i)
    if (P[i].x() < P[i0].x()) i0 = i;
  int i1 = i0;
  for (int i = 0; i < n; ++i)
    if ((P[i] - P[i0]).norm() > (P[i1] - P[i0]).norm()) i1 = i;
  int i2 = i0;
  double best = 0.0;
  for (int i = 0; i < n; ++i) {
    const double d = (P[i] - P[i0]).cross(P[i1] - P[i0]).norm();
    if (d > best) best = d, i2 = i;
  }
  int i3 = i0;
  best = 0.0;
  const Vector3d n012 = (P[i1] - P[i0]).cross(P[i2] - P[i0]);
  for (int i = 0; i < n; ++i) {
    const double d = std::abs(n012.dot(P[i] - P[i0]));
    if (d > best) best = d, i3 = i;
  }
  if (i1 == i0 || i2 == i0 || best <= eps * n012.norm())
    throw GeometryError("convex hull: the vertices are on a plane");
  struct Face {
    std::array<int, 3> v;
    Vector3d normal;
    bool alive = true;
  };
  std::vector<Face> faces;
  const Vector3d inside = (P[i0] + P[i1] + P[i2] + P[i3]) / 4.0;
  auto add = [&](int a, int b, int c) {
    Vector3d nrm = (P[b] - P[a]).cross(P[c] - P[a]);
    if (nrm.dot(P[a] - inside) < 0) {
      std::swap(b, c);
      nrm = -nrm;
    }
    faces.push_back({{a, b, c}, nrm.normalized()});
  };
  add(i0, i1, i2);
  add(i0, i1, i3);
  add(i0, i2, i3);
  add(i1, i2, i3);
  for (int p = 0; p < n; ++p) {
    if (p == i0 || p == i1 || p == i2 || p == i3) continue;
    std::set<std::pair<int, int>> edges;  // directed edges of the faces p sees
    bool sees = false;
    for (Face& f : faces) {
      if (!f.alive || f.normal.dot(P[p] - P[f.v[0]]) <= eps) continue;
      f.alive = false;
      sees = true;
      for (int k = 0; k < 3; ++k) edges.insert({f.v[k], f.v[(k + 1) % 3]});
    }
    if (!sees) continue;
    // The horizon: edges of seen faces whose other face is not seen; new faces keep their direction.
    for (const auto& [a, b] : edges)
      if (!edges.count({b, a})) {
        const Vector3d nrm = (P[b] - P[a]).cross(P[p] - P[a]);
        faces.push_back({{a, b, p}, nrm.norm() > 0 ? Vector3d(nrm.normalized()) : Vector3d::UnitZ()});
      }
    faces.erase(std::remove_if(faces.begin(), faces.end(), [](const Face& f) { return !f.alive; }), faces.end());
  }
  std::vector<std::array<int, 3>> out;
  for (const Face& f : faces) out.push_back(f.v);
  return out;
}

// An fcl::Convexd over the hull's triangles.
GeometryPtr makeConvex(const TriangleMesh& hull) {
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(hull.vertices_m.begin(), hull.vertices_m.end());
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& t : hull.triangles) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  return std::make_shared<gjk::SupportConvex>(vertices, static_cast<int>(hull.triangles.size()), faces);
}

GeometryPtr makeBvh(const TriangleMesh& mesh) {
  auto bvh = std::make_shared<Bvh>();
  std::vector<fcl::Vector3d> vertices(mesh.vertices_m.begin(), mesh.vertices_m.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  bvh->addSubModel(vertices, triangles);
  bvh->endModel();
  return bvh;
}

struct Body {
  std::string name;
  BodyKind kind = BodyKind::Static;
  std::vector<Geometry> geometries;
  Isometry3d X_WB = Isometry3d::Identity();
  bool enabled = true;
  RobotId robot = -1;  // RobotLink bodies
  int link = -1;
  RobotId holder_robot = -1;  // attached movable bodies
  int holder_link = -1;
  Isometry3d X_LB = Isometry3d::Identity();
  std::vector<std::unique_ptr<Object>> objects;
  // Per object: the convex hull of a robot link mesh kept as a BVH (null otherwise), placed with
  // it, for DistanceMode::HullLowerBound; never in the broad phase.
  std::vector<std::unique_ptr<Object>> hull_proxies;
  std::vector<std::unique_ptr<ObjectInfo>> infos;  // each object's user data (stable addresses)
  std::vector<Isometry3d> X_BO;  // pose of each object in the body frame
  // Per geometry: the vertices of a robot link mesh's convex hull (geometry frame), whose bounds
  // are the mesh's (a linear function is largest at a hull vertex) at a fraction of its vertices;
  // null: bounds of the shape itself.
  std::vector<const std::vector<fcl::Vector3d>*> hull_points;
};

struct Robot {
  std::unique_ptr<RobotModel> model;  // stable address for robotModel()
  Eigen::VectorXd q;
  std::vector<Isometry3d> X_WL;
  std::vector<BodyId> bodies;
  std::set<std::pair<int, int>> disabled_links;
  std::vector<int> rigid_group;  // links joined by fixed joints share a group
};

}  // namespace

MeshHull convexHullOf(const TriangleMesh& mesh) {
  if (mesh.vertices_m.empty() || mesh.triangles.empty()) throw GeometryError("convex hull: empty mesh");
  Aabb box;
  for (const Vector3d& p : mesh.vertices_m) box.extend(p);
  const TriangleMesh w = welded(mesh, 1e-9 * std::max(1e-6, (box.max_m - box.min_m).norm()));
  MeshHull out;
  out.closed = isClosed(w);
  if (out.closed) out.mesh_volume_m3 = std::abs(enclosedVolume(w));
  // Only the hull's vertices, renumbered.
  const std::vector<std::array<int, 3>> tris = hullTriangles(w.vertices_m);
  std::map<int, int> used;
  for (const auto& t : tris)
    for (int i : t)
      if (used.emplace(i, static_cast<int>(out.hull.vertices_m.size())).second) out.hull.vertices_m.push_back(w.vertices_m[i]);
  for (const auto& t : tris) out.hull.triangles.push_back({used[t[0]], used[t[1]], used[t[2]]});
  out.hull_volume_m3 = enclosedVolume(out.hull);
  if (!out.closed && w.triangles.empty()) {
    out.max_gap_m = std::numeric_limits<double>::infinity();  // nothing of the mesh is left to be near
  } else if (!out.closed) {
    // No volume to compare: how far the hull's surface gets from the mesh, sampled at every hull
    // triangle's centroid and edge midpoints (exact over the mesh's triangles; a triangle whose
    // box is farther than the nearest found so far is skipped, starting from the triangle nearest
    // to the previous sample: the Panda's link6, 1308 triangles, took 80 ms by brute force, a
    // sixth of a table-top solve).
    std::vector<Aabb> boxes(w.triangles.size());
    for (std::size_t i = 0; i < w.triangles.size(); ++i)
      for (int v : w.triangles[i]) boxes[i].extend(w.vertices_m[v]);
    auto distanceTo = [&](const Vector3d& p, std::size_t i) {
      const auto& m = w.triangles[i];
      return (p - closestOnTriangle(p, w.vertices_m[m[0]], w.vertices_m[m[1]], w.vertices_m[m[2]])).norm();
    };
    std::size_t nearest = 0;
    for (const auto& t : out.hull.triangles) {
      const Vector3d& a = out.hull.vertices_m[t[0]];
      const Vector3d& b = out.hull.vertices_m[t[1]];
      const Vector3d& c = out.hull.vertices_m[t[2]];
      for (const Vector3d& p : {Vector3d((a + b + c) / 3), Vector3d((a + b) / 2), Vector3d((b + c) / 2), Vector3d((c + a) / 2)}) {
        double d = distanceTo(p, nearest);
        for (std::size_t i = 0; i < boxes.size(); ++i) {
          const Vector3d gap = (boxes[i].min_m - p).cwiseMax(p - boxes[i].max_m).cwiseMax(0.0);
          if (gap.squaredNorm() >= d * d) continue;
          if (const double di = distanceTo(p, i); di < d) {
            d = di;
            nearest = i;
          }
        }
        out.max_gap_m = std::max(out.max_gap_m, d);
      }
    }
  }
  return out;
}

// What is built from a mesh: its BVH; a robot link's hull where it stands for the link (null when
// the hull is not used); the hull that measures a BVH link's distances (HullLowerBound).
enum class MeshGeometry { Bvh, AcceptedHull, DistanceHull };

// The FCL geometry of a mesh (its BVH, or a robot link's hull: null when the hull is not used),
// built once per mesh and process and shared by every scene: loadMesh caches meshes, so scenes
// built again from the same problem (the solver, the smoothing stage, the validator) find them
// here. Computing the Panda's link hulls was about a quarter of a table-top solve when every
// scene did it. An entry whose mesh has been freed is built again (the address may be reused).
// Meshes are immutable once shared (Mesh holds a shared_ptr<const TriangleMesh>; loadMesh hands
// out its cached copy): one changed in place through another pointer would keep its old geometry
// here. FCL's queries do not modify the geometry, but constructing an fcl::CollisionObject on it
// computes its local AABB in place: scenes sharing meshes must not be built concurrently (weave
// builds them on one thread). The mutex only guards the cache itself.
template <class Build>
GeometryPtr sharedGeometry(const std::shared_ptr<const TriangleMesh>& mesh, MeshGeometry kind, Build build) {
  struct Entry {
    std::weak_ptr<const TriangleMesh> mesh;
    GeometryPtr geometry;
  };
  static std::mutex mutex;
  static std::map<std::pair<const TriangleMesh*, MeshGeometry>, Entry> cache;
  const std::pair<const TriangleMesh*, MeshGeometry> key{mesh.get(), kind};
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key);
    if (it != cache.end() && it->second.mesh.lock() == mesh) return it->second.geometry;
  }
  GeometryPtr g = build();
  std::lock_guard<std::mutex> lock(mutex);
  for (auto it = cache.begin(); it != cache.end();)  // drop entries of freed meshes
    it = it->second.mesh.expired() ? cache.erase(it) : std::next(it);
  cache[key] = Entry{mesh, g};
  return g;
}

struct CollisionScene::Impl {
  std::vector<Body> bodies;
  std::vector<Robot> robots;
  std::unordered_map<std::string, BodyId> by_name;
  std::set<std::pair<BodyId, BodyId>> allowed;  // explicit allowCollision pairs (a < b)
  mutable SupportHintMap support_hints;          // GJK's starting vertices (pairDistance)
  mutable std::unordered_map<std::pair<const Object*, const Object*>, gjk::SweptHints, ObjectPairHash>
      swept_hints;  // the same for swept pairs (sweptBodyDistance)
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> manager =
      std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
  // Moved objects whose broad-phase leaves are refitted lazily, before the manager's next use
  // (findCollisions, addBody): planners move a robot thousands of times between two such uses
  // and ask pairwise distances, which do not need the tree; refitting and rebalancing it on every
  // move was most of their time. In the order first moved (deterministic).
  std::vector<Object*> stale;
  std::unordered_set<const Object*> stale_set;
  void markStale(const std::vector<Object*>& moved) {
    for (Object* o : moved)
      if (stale_set.insert(o).second) stale.push_back(o);
  }
  void refit() {
    if (stale.empty()) return;
    manager->update(stale);
    stale.clear();
    stale_set.clear();
  }

  const Body& body(BodyId id) const {
    if (id < 0 || id >= static_cast<int>(bodies.size()))
      throw GeometryError("CollisionScene: no body " + std::to_string(id) + " (the scene has " +
                          std::to_string(bodies.size()) + ")");
    return bodies[id];
  }
  Body& body(BodyId id) { return const_cast<Body&>(std::as_const(*this).body(id)); }
  const Robot& robot(RobotId id) const {
    if (id < 0 || id >= static_cast<int>(robots.size()))
      throw GeometryError("CollisionScene: no robot " + std::to_string(id) + " (the scene has " +
                          std::to_string(robots.size()) + ")");
    return robots[id];
  }
  Robot& robot(RobotId id) { return const_cast<Robot&>(std::as_const(*this).robot(id)); }

  void addPieces(Body& b, const Geometry& g) {
    auto fail = [&](const std::string& why) {
      throw GeometryError("CollisionScene: body '" + b.name + "': " + describe(g.shape) + ": " +
                          why);
    };
    auto positive = [&](double v) { return std::isfinite(v) && v > 0.0; };
    std::vector<GeometryPtr> pieces;
    std::vector<ObjectInfo> infos;  // one per piece
    std::vector<GeometryPtr> proxies;  // one per piece: Body::hull_proxies' geometry, or null
    const std::vector<fcl::Vector3d>* hull_points = nullptr;  // Body::hull_points of g
    auto add = [&](GeometryPtr piece, ObjectInfo::Source source = ObjectInfo::Source::None,
                   std::shared_ptr<const Extrusion> extrusion = nullptr) {
      pieces.push_back(std::move(piece));
      proxies.emplace_back();
      infos.emplace_back();
      infos.back().source = source;
      infos.back().extrusion = std::move(extrusion);
    };
    std::visit(
        Overloaded{
            [&](const Box& s) {
              if (!positive(s.size_m.x()) || !positive(s.size_m.y()) || !positive(s.size_m.z()))
                fail("sizes must be positive");
              add(std::make_shared<fcl::Boxd>(s.size_m.x(), s.size_m.y(), s.size_m.z()),
                  ObjectInfo::Source::Box);
            },
            [&](const Cylinder& s) {
              if (!positive(s.radius_m) || !positive(s.length_m))
                fail("radius and length must be positive");
              add(std::make_shared<fcl::Cylinderd>(s.radius_m, s.length_m), ObjectInfo::Source::Cylinder);
            },
            [&](const Sphere& s) {
              if (!positive(s.radius_m)) fail("radius must be positive");
              add(std::make_shared<fcl::Sphered>(s.radius_m));
            },
            [&](const Mesh& s) {
              if (!s.mesh || s.mesh->triangles.empty()) fail("empty mesh");
              const int nv = static_cast<int>(s.mesh->vertices_m.size());
              for (const auto& t : s.mesh->triangles)
                for (int i : t)
                  if (i < 0 || i >= nv) fail("triangle index out of range");
              if (b.kind == BodyKind::RobotLink) {
                // The hull, computed at most once here (both uses below may need it).
                std::optional<MeshHull> h;
                auto hullOf = [&]() -> const MeshHull& {
                  if (!h) h = convexHullOf(*s.mesh);
                  return *h;
                };
                // A closed, nearly convex link mesh is its hull: solid, and GJK instead of BVH.
                if (GeometryPtr hull = sharedGeometry(s.mesh, MeshGeometry::AcceptedHull, [&]() -> GeometryPtr {
                      try {
                        const MeshHull& mh = hullOf();
                        if (mh.closed ? mh.hull_volume_m3 <= (1.0 + kRobotHullVolumeExcess) * mh.mesh_volume_m3
                                      : mh.max_gap_m <= kRobotHullMaxGap_m)
                          return makeConvex(mh.hull);
                      } catch (const GeometryError&) {
                        // flat: stays a BVH surface
                      }
                      return nullptr;
                    })) {
                  hull_points = &static_cast<const fcl::Convexd&>(*hull).getVertices();
                  add(hull);
                  return;
                }
                // Stays a BVH surface; its hull measures distances for DistanceMode::HullLowerBound.
                add(sharedGeometry(s.mesh, MeshGeometry::Bvh, [&] { return makeBvh(*s.mesh); }));
                proxies.back() = sharedGeometry(s.mesh, MeshGeometry::DistanceHull, [&]() -> GeometryPtr {
                  try {
                    return makeConvex(hullOf().hull);
                  } catch (const GeometryError&) {
                    return nullptr;  // flat: no volume to stand for it
                  }
                });
                if (proxies.back()) hull_points = &static_cast<const fcl::Convexd&>(*proxies.back()).getVertices();
                return;
              }
              add(sharedGeometry(s.mesh, MeshGeometry::Bvh, [&] { return makeBvh(*s.mesh); }));
            },
            [&](const Prism& s) {
              if (!positive(s.height_m)) fail("height must be positive");
              try {
                for (const auto& part : convexParts(s.polygon_m)) {
                  auto [piece, extrusion] = extrudedConvex(s.polygon_m, part, s.height_m);
                  add(std::move(piece), ObjectInfo::Source::Extrusion, std::move(extrusion));
                }
              } catch (const GeometryError& e) {
                fail(e.what());
              }
            },
        },
        g.shape);
    for (size_t i = 0; i < pieces.size(); ++i) {
      auto object = std::make_unique<Object>(pieces[i], b.X_WB * g.X_BG);
      std::unique_ptr<Object> proxy;
      if (proxies[i]) proxy = std::make_unique<Object>(proxies[i], b.X_WB * g.X_BG);
      b.infos.push_back(std::make_unique<ObjectInfo>(std::move(infos[i])));
      object->setUserData(b.infos.back().get());
      if (proxy) proxy->setUserData(b.infos.back().get());
      b.objects.push_back(std::move(object));
      b.hull_proxies.push_back(std::move(proxy));
      b.X_BO.push_back(g.X_BG);
    }
    b.hull_points.push_back(hull_points);
  }

  // A body with its FCL objects, not yet in the scene (throws on bad geometry).
  Body makeBody(const std::string& name, BodyKind kind, std::vector<Geometry> geometries,
                const Isometry3d& X_WB) {
    if (by_name.count(name))
      throw GeometryError("CollisionScene: a body named '" + name + "' already exists");
    Body b;
    b.name = name;
    b.kind = kind;
    b.X_WB = X_WB;
    b.geometries = std::move(geometries);
    for (const Geometry& g : b.geometries) addPieces(b, g);
    return b;
  }

  BodyId addBody(Body b) {
    refit();
    const BodyId id = static_cast<BodyId>(bodies.size());
    for (auto& info : b.infos) info->body = id;
    for (auto& o : b.objects) manager->registerObject(o.get());
    manager->setup();
    by_name[b.name] = id;
    bodies.push_back(std::move(b));
    return id;
  }

  void place(Body& b, const Isometry3d& X_WB, std::vector<Object*>& moved) {
    b.X_WB = X_WB;
    for (size_t i = 0; i < b.objects.size(); ++i) {
      b.objects[i]->setTransform(X_WB * b.X_BO[i]);
      b.objects[i]->computeAABB();
      if (b.hull_proxies[i]) b.hull_proxies[i]->setTransform(X_WB * b.X_BO[i]);
      b.infos[i]->cached = false;
      moved.push_back(b.objects[i].get());
    }
  }

  bool isAllowed(BodyId ia, BodyId ib) const {
    if (ia == ib) return true;
    const Body &a = bodies[ia], &b = bodies[ib];
    if (a.kind == BodyKind::Static && b.kind == BodyKind::Static) return true;
    if (a.kind == BodyKind::RobotLink && b.kind == BodyKind::RobotLink && a.robot == b.robot &&
        robots[a.robot].disabled_links.count(ordered(a.link, b.link)))
      return true;
    auto holds = [&](const Body& held, const Body& link) {
      return held.holder_robot >= 0 && link.kind == BodyKind::RobotLink &&
             link.robot == held.holder_robot &&
             robots[link.robot].rigid_group[link.link] ==
                 robots[link.robot].rigid_group[held.holder_link];
    };
    if (holds(a, b) || holds(b, a)) return true;
    return allowed.count(ordered(ia, ib)) > 0;
  }

  struct CollideData {
    const Impl* impl;
    size_t max_pairs;
    std::set<std::pair<BodyId, BodyId>> found;
  };

  static bool collideCallback(Object* o1, Object* o2, void* data) {
    auto* d = static_cast<CollideData*>(data);
    if (d->found.size() >= d->max_pairs) return true;
    const BodyId a = bodyOf(o1), b = bodyOf(o2);
    if (a == b) return false;
    const auto key = ordered(a, b);
    if (d->found.count(key)) return false;
    if (!d->impl->bodies[a].enabled || !d->impl->bodies[b].enabled) return false;
    if (d->impl->isAllowed(a, b)) return false;
    if (narrowCollide(o1, o2)) d->found.insert(key);
    return d->found.size() >= d->max_pairs;
  }

  static std::vector<CollisionPair> toPairs(const std::set<std::pair<BodyId, BodyId>>& found) {
    std::vector<CollisionPair> pairs;
    pairs.reserve(found.size());
    for (const auto& [a, b] : found) pairs.push_back({a, b});
    return pairs;
  }

  // Lower bound of the distance between two bodies from their objects' AABBs.
  static double aabbDistance(const Body& a, const Body& b) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& oa : a.objects)
      for (const auto& ob : b.objects) best = std::min(best, oa->getAABB().distance(ob->getAABB()));
    return best;
  }

  // Signed distance between two bodies (minimum over their object pairs), nothing checked.
  // Object pairs whose AABBs are farther apart than the best distance so far are skipped.
  // With DistanceMode::HullLowerBound an object with a hull proxy is measured by it (the AABBs
  // of a mesh and of its hull are the same box: the pruning is unchanged).
  DistanceResult bodyDistance(BodyId ia, BodyId ib, double bound, DistanceMode mode) const {
    const Body &a = bodies[ia], &b = bodies[ib];
    DistanceResult r;
    r.a = ia;
    r.b = ib;
    const bool hulls = mode == DistanceMode::HullLowerBound;
    auto measured = [&](const Body& body, std::size_t i) -> const Object* {
      return hulls && body.hull_proxies[i] ? body.hull_proxies[i].get() : body.objects[i].get();
    };
    std::vector<std::tuple<double, const Object*, const Object*>> pairs;
    for (std::size_t i = 0; i < a.objects.size(); ++i)
      for (std::size_t j = 0; j < b.objects.size(); ++j)
        pairs.emplace_back(a.objects[i]->getAABB().distance(b.objects[j]->getAABB()), measured(a, i), measured(b, j));
    std::sort(pairs.begin(), pairs.end(),
              [](const auto& x, const auto& y) { return std::get<0>(x) < std::get<0>(y); });
    double best = bound;
    for (const auto& [lower, oa, ob] : pairs) {
      // AABB distance is 0 when they overlap, so a negative best never prunes overlapping ones.
      if (lower > 0.0 && lower >= best) break;
      const PairDistance pd = pairDistance(oa, ob, support_hints);
      if (pd.d < r.distance_m) {
        r.distance_m = pd.d;
        r.p_W_a = pd.p1;
        r.p_W_b = pd.p2;
        best = std::min(best, pd.d);
      }
    }
    return r;
  }

  // A world box around an object's local bounds at pose X_WO.
  static Aabb objectBoundsAt(const Object& o, const Isometry3d& X_WO) {
    const fcl::AABBd& local = o.collisionGeometry()->aabb_local;
    Aabb box;
    for (int i = 0; i < 8; ++i)
      box.extend(X_WO * Vector3d((i & 1) ? local.max_.x() : local.min_.x(), (i & 2) ? local.max_.y() : local.min_.y(),
                                 (i & 4) ? local.max_.z() : local.min_.z()));
    return box;
  }

  // sweptDistance between two bodies, each at poses X0 and X1 of its body frame (one frame F
  // for both); pairs whose boxes are farther apart than `bound` are skipped.
  SweptDistanceResult sweptBodyDistance(BodyId ia, const Isometry3d& XA0, const Isometry3d& XA1, BodyId ib,
                                        const Isometry3d& XB0, const Isometry3d& XB1, double bound) const {
    const Body &a = bodies[ia], &b = bodies[ib];
    SweptDistanceResult r;
    r.a = ia;
    r.b = ib;
    auto measured = [](const Body& body, std::size_t i) -> const Object* {
      return body.hull_proxies[i] ? body.hull_proxies[i].get() : body.objects[i].get();
    };
    auto sweptBounds = [&](const Body& body, std::size_t i, const Isometry3d& X0, const Isometry3d& X1) {
      const Object& o = *measured(body, i);
      Aabb box = objectBoundsAt(o, X0 * body.X_BO[i]);
      if (!(X0.matrix().array() == X1.matrix().array()).all()) box.extend(objectBoundsAt(o, X1 * body.X_BO[i]));
      return box;
    };
    std::vector<Aabb> boxes_b;
    for (std::size_t j = 0; j < b.objects.size(); ++j) boxes_b.push_back(sweptBounds(b, j, XB0, XB1));
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
    for (std::size_t i = 0; i < a.objects.size(); ++i) {
      const Aabb box_a = sweptBounds(a, i, XA0, XA1);
      for (std::size_t j = 0; j < b.objects.size(); ++j) pairs.emplace_back(aabbGap(box_a, boxes_b[j]), i, j);
    }
    std::sort(pairs.begin(), pairs.end());
    double best = bound;
    for (const auto& [lower, i, j] : pairs) {
      if (lower > 0.0 && lower >= best) break;
      const Object *oa = measured(a, i), *ob = measured(b, j);
      const gjk::ConvexShape sa = gjk::convexShapeOf(*oa), sb = gjk::convexShapeOf(*ob);
      if (sa.kind == gjk::ConvexShape::Kind::None || sb.kind == gjk::ConvexShape::Kind::None) {
        SweptDistanceResult none;
        none.convex = false;
        return none;
      }
      const Isometry3d Xa0 = XA0 * a.X_BO[i], Xa1 = XA1 * a.X_BO[i], Xb0 = XB0 * b.X_BO[j], Xb1 = XB1 * b.X_BO[j];
      const gjk::SweptDistance d =
          gjk::sweptDistance(sa, Xa0, Xa1, sb, Xb0, Xb1, kGjkTolerance, kTouch, &swept_hints[{oa, ob}]);
      if (!d.separated) {
        r.separated = false;
        r.distance_m = 0.0;
        r.p_a_at = r.p_b_at = {Vector3d::Zero(), Vector3d::Zero()};
        r.weight_a = r.weight_b = {0.0, 0.0};
        return r;
      }
      if (d.distance_m < r.distance_m) {
        r.distance_m = d.distance_m;
        r.p_a_at = d.p_W_a_at;
        r.p_b_at = d.p_W_b_at;
        r.weight_a = {d.weight_a0, d.weight_a1};
        r.weight_b = {d.weight_b0, d.weight_b1};
        best = std::min(best, d.distance_m);
      }
    }
    return r;
  }

  // Lower bound of the distance between two boxes (0 when they overlap).
  static double aabbGap(const Aabb& x, const Aabb& y) {
    const Vector3d gap = (x.min_m - y.max_m).cwiseMax(y.min_m - x.max_m).cwiseMax(0.0);
    return gap.norm();
  }
};

CollisionScene::CollisionScene() : impl_(std::make_unique<Impl>()) {}
CollisionScene::~CollisionScene() = default;
CollisionScene::CollisionScene(CollisionScene&&) noexcept = default;
CollisionScene& CollisionScene::operator=(CollisionScene&&) noexcept = default;

BodyId CollisionScene::addBody(const std::string& name, BodyKind kind,
                               std::vector<Geometry> geometries, const Isometry3d& X_WB) {
  if (kind == BodyKind::RobotLink)
    throw GeometryError("CollisionScene::addBody('" + name +
                        "'): robot links are added with addRobot");
  return impl_->addBody(impl_->makeBody(name, kind, std::move(geometries), X_WB));
}

RobotId CollisionScene::addRobot(const RobotModel& model, const std::string& name) {
  Impl& s = *impl_;
  const std::string& prefix = name.empty() ? model.name() : name;
  const auto& links = model.links();
  Robot r;
  r.model = std::make_unique<RobotModel>(model);
  r.q = model.neutralConfiguration();
  r.X_WL = model.forwardKinematics(r.q);
  for (const auto& [i, j] : model.disabledCollisionPairs()) r.disabled_links.insert(ordered(i, j));
  // Rigid groups: union-find over fixed joints.
  std::vector<int> parent(links.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Joint& j : model.joints())
    if (j.type == JointType::Fixed && j.parent_link >= 0 && j.child_link >= 0)
      parent[find(j.child_link)] = find(j.parent_link);
  r.rigid_group.resize(links.size());
  for (size_t i = 0; i < links.size(); ++i) r.rigid_group[i] = find(static_cast<int>(i));

  // Every link body is built before any is added, so a bad link leaves the scene unchanged.
  const RobotId id = static_cast<RobotId>(s.robots.size());
  std::vector<Body> link_bodies;
  for (size_t i = 0; i < links.size(); ++i) {
    if (links[i].collision.empty()) continue;
    link_bodies.push_back(s.makeBody(prefix + "/" + links[i].name, BodyKind::RobotLink,
                                     links[i].collision, r.X_WL[i]));
    link_bodies.back().robot = id;
    link_bodies.back().link = static_cast<int>(i);
  }
  for (Body& b : link_bodies) r.bodies.push_back(s.addBody(std::move(b)));
  s.robots.push_back(std::move(r));
  return id;
}

int CollisionScene::numBodies() const { return static_cast<int>(impl_->bodies.size()); }
const std::string& CollisionScene::bodyName(BodyId body) const { return impl_->body(body).name; }
BodyKind CollisionScene::bodyKind(BodyId body) const { return impl_->body(body).kind; }
BodyId CollisionScene::findBody(const std::string& name) const {
  auto it = impl_->by_name.find(name);
  return it == impl_->by_name.end() ? -1 : it->second;
}
const Isometry3d& CollisionScene::bodyPose(BodyId body) const { return impl_->body(body).X_WB; }
Aabb CollisionScene::bodyBounds(BodyId body) const { return bodyBounds(body, impl_->body(body).X_WB); }

Aabb CollisionScene::bodyBounds(BodyId body, const Isometry3d& X_WB) const {
  const Body& b = impl_->body(body);
  Aabb box;
  for (std::size_t i = 0; i < b.geometries.size(); ++i) {
    const Isometry3d X_WG = X_WB * b.geometries[i].X_BG;
    if (const std::vector<fcl::Vector3d>* points = b.hull_points[i]) {
      for (const fcl::Vector3d& v : *points) box.extend(X_WG * v);
    } else {
      box.extend(boundsOf(b.geometries[i].shape, X_WG));
    }
  }
  return box;
}
RobotId CollisionScene::robotOf(BodyId body) const { return impl_->body(body).robot; }
int CollisionScene::linkOf(BodyId body) const { return impl_->body(body).link; }
const std::vector<BodyId>& CollisionScene::robotBodies(RobotId robot) const {
  return impl_->robot(robot).bodies;
}
const RobotModel& CollisionScene::robotModel(RobotId robot) const {
  return *impl_->robot(robot).model;
}

void CollisionScene::setBodyPose(BodyId body, const Isometry3d& X_WB) {
  Body& b = impl_->body(body);
  if (b.kind == BodyKind::RobotLink)
    throw GeometryError("CollisionScene::setBodyPose: '" + b.name +
                        "' is a robot link; move it with setRobotConfiguration");
  // An attached body keeps following its link, from this new pose relative to it.
  if (b.holder_robot >= 0)
    b.X_LB = impl_->robots[b.holder_robot].X_WL[b.holder_link].inverse() * X_WB;
  std::vector<Object*> moved;
  impl_->place(b, X_WB, moved);
  impl_->markStale(moved);
}

void CollisionScene::setRobotConfiguration(RobotId robot, const Eigen::VectorXd& q) {
  Robot& r = impl_->robot(robot);
  if (q.size() != r.model->numDofs())
    throw GeometryError("CollisionScene::setRobotConfiguration: robot '" + r.model->name() +
                        "' has " + std::to_string(r.model->numDofs()) +
                        " degrees of freedom, got a configuration of size " +
                        std::to_string(q.size()));
  r.X_WL = r.model->forwardKinematics(q);
  r.q = q;
  std::vector<Object*> moved;
  for (BodyId b : r.bodies) {
    Body& body = impl_->bodies[b];
    impl_->place(body, r.X_WL[body.link], moved);
  }
  for (Body& body : impl_->bodies)
    if (body.holder_robot == robot) impl_->place(body, r.X_WL[body.holder_link] * body.X_LB, moved);
  impl_->markStale(moved);
}

Isometry3d CollisionScene::bodyPoseWith(BodyId body, RobotId robot, const std::vector<Isometry3d>& X_WL) const {
  const Body& b = impl_->body(body);
  if (X_WL.size() != impl_->robot(robot).X_WL.size())
    throw GeometryError("CollisionScene::bodyPoseWith: " + std::to_string(X_WL.size()) + " link poses for robot '" +
                        impl_->robot(robot).model->name() + "'");
  if (b.kind == BodyKind::RobotLink && b.robot == robot) return X_WL[b.link];
  if (b.holder_robot == robot) return X_WL[b.holder_link] * b.X_LB;
  return b.X_WB;
}

const Eigen::VectorXd& CollisionScene::robotConfiguration(RobotId robot) const {
  return impl_->robot(robot).q;
}

void CollisionScene::forgetDistanceWarmStarts() {
  impl_->support_hints.clear();
  impl_->swept_hints.clear();
}

const std::vector<Isometry3d>& CollisionScene::robotLinkPoses(RobotId robot) const {
  return impl_->robot(robot).X_WL;
}

void CollisionScene::setEnabled(BodyId body, bool enabled) { impl_->body(body).enabled = enabled; }
bool CollisionScene::isEnabled(BodyId body) const { return impl_->body(body).enabled; }

void CollisionScene::attach(BodyId body, RobotId robot, int link) {
  Body& b = impl_->body(body);
  const Robot& r = impl_->robot(robot);
  if (b.kind != BodyKind::Movable)
    throw GeometryError("CollisionScene::attach: '" + b.name + "' is " +
                        (b.kind == BodyKind::Static ? "static" : "a robot link") +
                        "; only movable bodies can be attached");
  if (link < 0 || link >= static_cast<int>(r.model->links().size()))
    throw GeometryError("CollisionScene::attach: robot '" + r.model->name() + "' has no link " +
                        std::to_string(link));
  b.holder_robot = robot;
  b.holder_link = link;
  b.X_LB = r.X_WL[link].inverse() * b.X_WB;
}

void CollisionScene::detach(BodyId body) {
  Body& b = impl_->body(body);
  b.holder_robot = -1;
  b.holder_link = -1;
  b.X_LB = Isometry3d::Identity();
}

bool CollisionScene::isAttached(BodyId body) const { return impl_->body(body).holder_robot >= 0; }

void CollisionScene::allowCollision(BodyId a, BodyId b, bool allowed) {
  impl_->body(a);
  impl_->body(b);
  if (allowed)
    impl_->allowed.insert(ordered(a, b));
  else
    impl_->allowed.erase(ordered(a, b));
}

bool CollisionScene::isCollisionAllowed(BodyId a, BodyId b) const {
  impl_->body(a);
  impl_->body(b);
  return impl_->isAllowed(a, b);
}

std::vector<CollisionPair> CollisionScene::findCollisions(size_t max_pairs) const {
  if (max_pairs == 0) return {};
  Impl::CollideData data{impl_.get(), max_pairs, {}};
  impl_->refit();
  impl_->manager->collide(&data, &Impl::collideCallback);
  return Impl::toPairs(data.found);
}

bool CollisionScene::inCollision() const { return !findCollisions(1).empty(); }

std::vector<CollisionPair> CollisionScene::findCollisions(BodyId body) const {
  const Body& b = impl_->body(body);
  if (!b.enabled) return {};
  // One body against every other directly (their AABBs first, then the narrow phase), not
  // through the broad phase: that needs the tree refitted after every move, which was the largest
  // part of a replay (SceneClearance::collisionFree at every 5 mm of a path asks this for each
  // moving body), and a scan of a few hundred AABBs costs less. Ascending `other`: sorted pairs.
  // Whether a pair is allowed (set lookups) is asked only of bodies whose boxes overlap.
  std::vector<CollisionPair> out;
  for (BodyId other = 0; other < numBodies(); ++other) {
    const Body& o = impl_->bodies[other];
    if (other == body || !o.enabled) continue;
    bool overlap = false;
    for (const auto& oa : b.objects) {
      for (const auto& ob : o.objects)
        if ((overlap = oa->getAABB().overlap(ob->getAABB()))) break;
      if (overlap) break;
    }
    if (!overlap || impl_->isAllowed(body, other)) continue;
    bool hit = false;
    for (const auto& oa : b.objects) {
      for (const auto& ob : o.objects)
        if ((hit = collides(oa.get(), ob.get()))) break;
      if (hit) break;
    }
    if (hit) out.push_back({std::min(body, other), std::max(body, other)});
  }
  return out;
}

bool CollisionScene::inCollision(BodyId a, BodyId b) const {
  const Body &ba = impl_->body(a), &bb = impl_->body(b);
  if (a == b || !ba.enabled || !bb.enabled) return false;
  for (const auto& oa : ba.objects)
    for (const auto& ob : bb.objects)
      if (collides(oa.get(), ob.get())) return true;
  return false;
}

DistanceResult CollisionScene::distance(BodyId a, BodyId b, DistanceMode mode) const {
  const Body &ba = impl_->body(a), &bb = impl_->body(b);
  if (a == b) throw GeometryError("CollisionScene::distance: body '" + ba.name + "' with itself");
  if (!ba.enabled || !bb.enabled) {
    DistanceResult r;
    r.a = a;
    r.b = b;
    return r;
  }
  return impl_->bodyDistance(a, b, std::numeric_limits<double>::infinity(), mode);
}

DistanceResult CollisionScene::minDistance(BodyId body, DistanceMode mode, const std::vector<BodyId>& skip) const {
  const Body& b = impl_->body(body);
  DistanceResult best;
  best.a = body;
  if (!b.enabled) return best;
  // Candidates nearest first by AABB distance (a lower bound); stop when it exceeds the best.
  std::vector<std::pair<double, BodyId>> candidates;
  for (BodyId other = 0; other < numBodies(); ++other) {
    if (other == body || !impl_->bodies[other].enabled || impl_->isAllowed(body, other)) continue;
    if (impl_->bodies[other].objects.empty() || std::binary_search(skip.begin(), skip.end(), other)) continue;
    candidates.emplace_back(Impl::aabbDistance(b, impl_->bodies[other]), other);
  }
  std::sort(candidates.begin(), candidates.end());
  for (const auto& [lower, other] : candidates) {
    if (lower > 0.0 && lower >= best.distance_m) break;
    DistanceResult d = impl_->bodyDistance(body, other, best.distance_m, mode);
    if (d.distance_m < best.distance_m) best = d;
  }
  return best;
}

SweptDistanceResult CollisionScene::sweptMinDistance(BodyId body, const Isometry3d& X_WB0, const Isometry3d& X_WB1,
                                                     const std::vector<BodyId>& skip) const {
  const Body& b = impl_->body(body);
  SweptDistanceResult best;
  best.a = body;
  if (!b.enabled) return best;
  Aabb swept;
  for (std::size_t i = 0; i < b.objects.size(); ++i) {
    const Object& o = b.hull_proxies[i] ? *b.hull_proxies[i] : *b.objects[i];
    swept.extend(Impl::objectBoundsAt(o, X_WB0 * b.X_BO[i]));
    swept.extend(Impl::objectBoundsAt(o, X_WB1 * b.X_BO[i]));
  }
  // Candidates nearest first by the gap of the swept box to their objects' boxes (kept by the
  // broad phase at their poses; as minDistance, no walk over a mesh's vertices).
  const fcl::AABBd swept_box(swept.min_m, swept.max_m);
  std::vector<std::pair<double, BodyId>> candidates;
  for (BodyId other = 0; other < numBodies(); ++other) {
    const Body& o = impl_->bodies[other];
    if (other == body || !o.enabled || impl_->isAllowed(body, other)) continue;
    if (o.objects.empty() || std::binary_search(skip.begin(), skip.end(), other)) continue;
    double lower = std::numeric_limits<double>::infinity();
    for (const auto& object : o.objects) lower = std::min(lower, swept_box.distance(object->getAABB()));
    candidates.emplace_back(lower, other);
  }
  std::sort(candidates.begin(), candidates.end());
  for (const auto& [lower, other] : candidates) {
    if (lower > 0.0 && lower >= best.distance_m) break;
    const Isometry3d& X_WO = impl_->bodies[other].X_WB;
    SweptDistanceResult d = impl_->sweptBodyDistance(body, X_WB0, X_WB1, other, X_WO, X_WO, best.distance_m);
    if (!d.convex || !d.separated) return d;
    if (d.distance_m < best.distance_m) best = d;
  }
  return best;
}

SweptDistanceResult CollisionScene::sweptDistance(BodyId a, const Isometry3d& X_FA0, const Isometry3d& X_FA1, BodyId b,
                                                  const Isometry3d& X_FB0, const Isometry3d& X_FB1) const {
  impl_->body(a);
  impl_->body(b);  // both exist
  if (a == b) throw GeometryError("CollisionScene::sweptDistance: body '" + bodyName(a) + "' with itself");
  return impl_->sweptBodyDistance(a, X_FA0, X_FA1, b, X_FB0, X_FB1, std::numeric_limits<double>::infinity());
}

}  // namespace weave::geometry
