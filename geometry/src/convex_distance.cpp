// GJK distance for separated convex shapes (convex_distance.h). The closest point of the
// simplex to the origin follows Ericson, Real-Time Collision Detection (2005), 5.1.5 and 5.1.6:
// Voronoi regions of the triangle's vertices and edges, and the tetrahedron's faces that have
// the origin outside.
#include "convex_distance.h"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>

namespace weave::geometry::gjk {
namespace {

constexpr int kMaxIterations = 128;

// One vertex of the Minkowski difference A - B, the support points it came from, and the pose
// of each (0 or 1: a swept shape is the convex hull of its two poses).
struct SimplexVertex {
  Vector3d w, a, b;
  int pose_a = 0, pose_b = 0;
};

// The closest point of a simplex (1-4 vertices) to the origin: its barycentric weights over the
// vertices it keeps (the smallest face holding that point), written back in place.
struct Simplex {
  std::array<SimplexVertex, 4> v;
  std::array<double, 4> lambda{};
  int size = 0;

  Vector3d point() const {
    Vector3d p = Vector3d::Zero();
    for (int i = 0; i < size; ++i) p += lambda[i] * v[i].w;
    return p;
  }

  // Keeps vertices index[0 .. count) with those weights, in that order.
  void keep(const int* index, const double* weight, int count) {
    std::array<SimplexVertex, 4> kept;
    for (int k = 0; k < count; ++k) kept[k] = v[index[k]];
    for (int k = 0; k < count; ++k) {
      v[k] = kept[k];
      lambda[k] = weight[k];
    }
    size = count;
  }
  void keep(int i, double weight) { keep(&i, &weight, 1); }
  void keep(int i, double wi, int j, double wj) {
    const int index[2] = {i, j};
    const double weight[2] = {wi, wj};
    keep(index, weight, 2);
  }

  // Closest point on triangle (i, j, k) to the origin, as weights over those vertices.
  struct TriangleResult {
    int count;
    std::array<int, 3> index;
    std::array<double, 3> weight;
    double dist2;
  };
  TriangleResult closestOnTriangle(int i, int j, int k) const {
    const Vector3d &A = v[i].w, &B = v[j].w, &C = v[k].w;
    auto result = [&](std::initializer_list<std::pair<int, double>> parts) {
      TriangleResult r{0, {}, {}, 0.0};
      Vector3d p = Vector3d::Zero();
      for (const auto& [idx, w] : parts) {
        r.index[r.count] = idx;
        r.weight[r.count] = w;
        ++r.count;
        p += w * v[idx].w;
      }
      r.dist2 = p.squaredNorm();
      return r;
    };
    const Vector3d ab = B - A, ac = C - A;
    const double d1 = -ab.dot(A), d2 = -ac.dot(A);
    if (d1 <= 0 && d2 <= 0) return result({{i, 1.0}});
    const double d3 = -ab.dot(B), d4 = -ac.dot(B);
    if (d3 >= 0 && d4 <= d3) return result({{j, 1.0}});
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
      const double t = d1 / (d1 - d3);
      return result({{i, 1 - t}, {j, t}});
    }
    const double d5 = -ab.dot(C), d6 = -ac.dot(C);
    if (d6 >= 0 && d5 <= d6) return result({{k, 1.0}});
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
      const double t = d2 / (d2 - d6);
      return result({{i, 1 - t}, {k, t}});
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
      const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
      return result({{j, 1 - t}, {k, t}});
    }
    const double sum = va + vb + vc;
    if (!(sum > 0)) {  // degenerate (collinear): the best of its edges
      TriangleResult best{0, {}, {}, std::numeric_limits<double>::infinity()};
      for (const auto& [p, q] : {std::pair{i, j}, std::pair{j, k}, std::pair{i, k}}) {
        const Vector3d e = v[q].w - v[p].w;
        const double ee = e.squaredNorm();
        const double t = ee > 0 ? std::clamp(-v[p].w.dot(e) / ee, 0.0, 1.0) : 0.0;
        const TriangleResult r = result({{p, 1 - t}, {q, t}});
        if (r.dist2 < best.dist2) best = r;
      }
      return best;
    }
    const double s = vb / sum, t = vc / sum;
    return result({{i, 1 - s - t}, {j, s}, {k, t}});
  }

  void keepTriangle(const TriangleResult& r) { keep(r.index.data(), r.weight.data(), r.count); }

  // Reduces the simplex to the face closest to the origin. False: the origin is inside the
  // tetrahedron (the shapes overlap).
  bool reduce() {
    switch (size) {
      case 1: lambda[0] = 1.0; return true;
      case 2: {
        const Vector3d e = v[1].w - v[0].w;
        const double ee = e.squaredNorm();
        const double t = ee > 0 ? -v[0].w.dot(e) / ee : 0.0;
        if (t <= 0) keep(0, 1.0);
        else if (t >= 1) keep(1, 1.0);
        else keep(0, 1 - t, 1, t);
        return true;
      }
      case 3: keepTriangle(closestOnTriangle(0, 1, 2)); return true;
      default: {
        // Faces with the origin on the other side than the opposite vertex; a flat tetrahedron
        // has every face tried.
        const Vector3d &A = v[0].w, &B = v[1].w, &C = v[2].w, &D = v[3].w;
        const double volume = (B - A).dot((C - A).cross(D - A));
        const double scale = std::max({(B - A).norm(), (C - A).norm(), (D - A).norm()});
        const bool flat = std::abs(volume) <= 1e-12 * scale * scale * scale;
        const std::array<std::array<int, 4>, 4> faces{{{0, 1, 2, 3}, {0, 2, 3, 1}, {0, 3, 1, 2}, {1, 3, 2, 0}}};
        TriangleResult best{0, {}, {}, std::numeric_limits<double>::infinity()};
        bool outside_any = false;
        for (const auto& f : faces) {
          const Vector3d &P = v[f[0]].w, &Q = v[f[1]].w, &R = v[f[2]].w, &O = v[f[3]].w;
          const Vector3d n = (Q - P).cross(R - P);
          const double origin_side = -n.dot(P), opposite_side = n.dot(O - P);
          if (!flat && origin_side * opposite_side >= 0) continue;  // same side (or on it)
          outside_any = true;
          const TriangleResult r = closestOnTriangle(f[0], f[1], f[2]);
          if (r.dist2 < best.dist2) best = r;
        }
        if (!outside_any) return false;
        keepTriangle(best);
        return true;
      }
    }
  }
};

// A posed shape's support point (world) in world direction d; `hint` carries a polytope's last
// extreme vertex from one call to the next.
Vector3d support(const ConvexShape& s, const Isometry3d& X_WS, const Vector3d& d_W, int& hint) {
  const Vector3d d = X_WS.linear().transpose() * d_W;
  Vector3d p_S = Vector3d::Zero();
  switch (s.kind) {
    case ConvexShape::Kind::Box:
      p_S = Vector3d(d.x() >= 0 ? s.half_m.x() : -s.half_m.x(), d.y() >= 0 ? s.half_m.y() : -s.half_m.y(),
                     d.z() >= 0 ? s.half_m.z() : -s.half_m.z());
      break;
    case ConvexShape::Kind::Sphere: p_S = Vector3d::Zero(); break;  // its centre: the radius comes after
    case ConvexShape::Kind::Cylinder: {
      const double n = std::hypot(d.x(), d.y());
      p_S = Vector3d(n > 0 ? s.radius_m * d.x() / n : 0.0, n > 0 ? s.radius_m * d.y() / n : 0.0,
                     d.z() >= 0 ? s.half_m.z() : -s.half_m.z());
      break;
    }
    case ConvexShape::Kind::Polytope:
      hint = s.polytope->extremeVertex(d, hint);
      p_S = s.polytope->getVertices()[hint];
      break;
    case ConvexShape::Kind::None: break;
  }
  return X_WS * p_S;
}

}  // namespace

SupportConvex::SupportConvex(const std::shared_ptr<const std::vector<fcl::Vector3d>>& vertices, int num_faces,
                             const std::shared_ptr<const std::vector<int>>& faces)
    : fcl::Convexd(vertices, num_faces, faces) {
  const int n = static_cast<int>(vertices->size());
  std::vector<std::set<int>> nb(static_cast<std::size_t>(n));
  for (std::size_t at = 0, f = 0; f < static_cast<std::size_t>(num_faces) && at < faces->size(); ++f) {
    const int count = (*faces)[at];
    for (int k = 0; k < count; ++k) {
      const int p = (*faces)[at + 1 + k], q = (*faces)[at + 1 + (k + 1) % count];
      nb[p].insert(q);
      nb[q].insert(p);
    }
    at += 1 + static_cast<std::size_t>(count);
  }
  first_.push_back(0);
  for (const std::set<int>& s : nb) {
    adjacent_.insert(adjacent_.end(), s.begin(), s.end());
    first_.push_back(static_cast<int>(adjacent_.size()));
  }
}

int SupportConvex::extremeVertex(const Vector3d& dir_C, int start) const {
  const std::vector<fcl::Vector3d>& V = getVertices();
  int best = start >= 0 && start < static_cast<int>(V.size()) ? start : 0;
  double value = dir_C.dot(V[best]);
  // On a convex polytope a vertex no neighbour improves on is a maximum (its edges span the
  // tangent cone there); strictly increasing values end the climb.
  for (;;) {
    int next = best;
    for (int e = first_[best]; e < first_[best + 1]; ++e)
      if (const double x = dir_C.dot(V[adjacent_[e]]); x > value) {
        value = x;
        next = adjacent_[e];
      }
    if (next == best) return best;
    best = next;
  }
}

ConvexShape convexShapeOf(const fcl::CollisionObjectd& object) {
  ConvexShape s;
  if (object.getObjectType() != fcl::OT_GEOM) return s;
  const fcl::CollisionGeometryd* g = object.collisionGeometry().get();
  switch (object.getNodeType()) {
    case fcl::GEOM_BOX:
      s.kind = ConvexShape::Kind::Box;
      s.half_m = 0.5 * static_cast<const fcl::Boxd*>(g)->side;
      break;
    case fcl::GEOM_SPHERE:
      s.kind = ConvexShape::Kind::Sphere;
      s.radius_m = static_cast<const fcl::Sphered*>(g)->radius;
      break;
    case fcl::GEOM_CYLINDER: {
      const auto* c = static_cast<const fcl::Cylinderd*>(g);
      s.kind = ConvexShape::Kind::Cylinder;
      s.radius_m = c->radius;
      s.half_m = Vector3d(c->radius, c->radius, 0.5 * c->lz);
      break;
    }
    case fcl::GEOM_CONVEX:
      if (const auto* p = dynamic_cast<const SupportConvex*>(g)) {
        s.kind = ConvexShape::Kind::Polytope;
        s.polytope = p;
      }
      break;
    default: break;
  }
  return s;
}

namespace {

// A shape at one pose, or the convex hull of it at two (poses == 2), with a hill-climb hint per pose.
struct Side {
  const ConvexShape& shape;
  std::array<const Isometry3d*, 2> X_WS;
  int poses;
  std::array<int*, 2> hint;
};

// The side's support point in direction d_W, and the pose it belongs to.
Vector3d supportOf(const Side& side, const Vector3d& d_W, int& pose) {
  pose = 0;
  Vector3d best = support(side.shape, *side.X_WS[0], d_W, *side.hint[0]);
  if (side.poses == 2) {
    const Vector3d other = support(side.shape, *side.X_WS[1], d_W, *side.hint[1]);
    if (d_W.dot(other) > d_W.dot(best)) {
      best = other;
      pose = 1;
    }
  }
  return best;
}

SweptDistance gjkDistance(const Side& a, const Side& b, double tolerance_m, double touch_m) {
  SweptDistance out;
  Simplex s;
  // First vertex: A's support towards B and B's towards A.
  Vector3d d = b.X_WS[0]->translation() - a.X_WS[0]->translation();
  if (!(d.squaredNorm() > 0)) d = Vector3d::UnitX();
  {
    int ia = 0, ib = 0;
    const Vector3d pa = supportOf(a, d, ia), pb = supportOf(b, -d, ib);
    s.v[0] = {pa - pb, pa, pb, ia, ib};
    s.lambda[0] = 1.0;
    s.size = 1;
  }
  Vector3d v = s.v[0].w;
  double vv = v.squaredNorm();
  // ||v|| is an upper bound of the distance, v.w / ||v|| a lower one. Where the loop ends other
  // than by closing that gap to tolerance_m (no progress left in floating point, a repeated
  // vertex: nearly parallel faces) the best lower bound is the distance, not ||v||.
  double lower = 0.0;
  bool converged = false;
  for (int it = 0; it < kMaxIterations; ++it) {
    if (vv <= touch_m * touch_m) return out;  // the cores touch or overlap
    int ia = 0, ib = 0;
    const Vector3d pa = supportOf(a, -v, ia), pb = supportOf(b, v, ib);
    const Vector3d w = pa - pb;
    lower = std::max(lower, v.dot(w) / std::sqrt(vv));
    if (vv - v.dot(w) <= tolerance_m * std::sqrt(vv)) {
      converged = true;
      break;
    }
    bool repeated = false;
    for (int i = 0; i < s.size; ++i) repeated = repeated || (s.v[i].w - w).squaredNorm() <= 1e-24;
    if (repeated) break;
    const Simplex before = s;
    s.v[s.size++] = {w, pa, pb, ia, ib};
    if (!s.reduce()) return out;  // the origin is inside: overlapping
    const Vector3d v_new = s.point();
    const double vv_new = v_new.squaredNorm();
    if (!(vv_new < vv)) {  // no progress left in floating point: the previous simplex is the answer
      s = before;
      break;
    }
    v = v_new;
    vv = vv_new;
  }
  // A sphere is its centre in GJK (exact, where its curved surface would only converge): the
  // distance between the cores less the radii, witnesses moved onto the spheres.
  const double ra = a.shape.kind == ConvexShape::Kind::Sphere ? a.shape.radius_m : 0.0;
  const double rb = b.shape.kind == ConvexShape::Kind::Sphere ? b.shape.radius_m : 0.0;
  const double core = std::sqrt(vv);
  const double core_distance = converged ? core : lower;
  if (core_distance - ra - rb <= touch_m) return out;
  out.separated = true;
  out.distance_m = core_distance - ra - rb;
  for (int i = 0; i < s.size; ++i) {
    out.p_W_a_at[s.v[i].pose_a] += s.lambda[i] * s.v[i].a;
    out.p_W_b_at[s.v[i].pose_b] += s.lambda[i] * s.v[i].b;
    (s.v[i].pose_a ? out.weight_a1 : out.weight_a0) += s.lambda[i];
    (s.v[i].pose_b ? out.weight_b1 : out.weight_b0) += s.lambda[i];
  }
  out.p_W_a = out.p_W_a_at[0] + out.p_W_a_at[1];
  out.p_W_b = out.p_W_b_at[0] + out.p_W_b_at[1];
  const Vector3d n_ab = (out.p_W_b - out.p_W_a) / core;  // from A's core to B's
  // The parts as points of each pose (weight 0: that pose's part is empty, left at zero).
  for (int pose : {0, 1}) {
    const double wa = pose ? out.weight_a1 : out.weight_a0, wb = pose ? out.weight_b1 : out.weight_b0;
    if (wa > 0) out.p_W_a_at[pose] = out.p_W_a_at[pose] / wa + ra * n_ab;
    if (wb > 0) out.p_W_b_at[pose] = out.p_W_b_at[pose] / wb - rb * n_ab;
  }
  out.p_W_a += ra * n_ab;
  out.p_W_b -= rb * n_ab;
  return out;
}

}  // namespace

ConvexDistance convexDistance(const ConvexShape& a, const Isometry3d& X_WA, const ConvexShape& b,
                              const Isometry3d& X_WB, double tolerance_m, double touch_m, SupportHints* hints) {
  SupportHints local;
  SupportHints& h = hints ? *hints : local;
  const SweptDistance d = gjkDistance(Side{a, {&X_WA, &X_WA}, 1, {&h.a, &h.a}},
                                      Side{b, {&X_WB, &X_WB}, 1, {&h.b, &h.b}}, tolerance_m, touch_m);
  ConvexDistance out;
  out.separated = d.separated;
  out.distance_m = d.distance_m;
  out.p_W_a = d.p_W_a;
  out.p_W_b = d.p_W_b;
  return out;
}

SweptDistance sweptDistance(const ConvexShape& a, const Isometry3d& X_WA0, const Isometry3d& X_WA1,
                            const ConvexShape& b, const Isometry3d& X_WB0, const Isometry3d& X_WB1,
                            double tolerance_m, double touch_m, SweptHints* hints) {
  SweptHints local;
  SweptHints& h = hints ? *hints : local;
  // A shape whose two poses are the same is one pose (half the support calls).
  const int poses_a = (X_WA0.matrix().array() == X_WA1.matrix().array()).all() ? 1 : 2,
            poses_b = (X_WB0.matrix().array() == X_WB1.matrix().array()).all() ? 1 : 2;
  return gjkDistance(Side{a, {&X_WA0, &X_WA1}, poses_a, {&h.a0, &h.a1}},
                     Side{b, {&X_WB0, &X_WB1}, poses_b, {&h.b0, &h.b1}}, tolerance_m, touch_m);
}

}  // namespace weave::geometry::gjk
