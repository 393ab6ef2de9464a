#include "upright_prism.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "weave/geometry/shape.h"

namespace weave::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vector2d closestOnSegment(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return a + t * ab;
}

// The cross-sections' 2D signed distance d. With witnesses: for d > 0 the nearest points; for
// d <= 0 the deepest points, q_a - q_b = -d n with n (unit) from a to b. For a disk pair,
// `common` is a point of both when they overlap (polygon pairs: commonPoint).
struct Section {
  double d = kInf;
  bool separated = false;
  Vector2d q_a = Vector2d::Zero(), q_b = Vector2d::Zero();
  Vector2d common = Vector2d::Zero();
};

// SAT over P's edge normals: the largest over P's edges of min over Q's vertices of the signed
// distance to the edge's line. Positive: that edge's line separates them (stops there).
struct Axis {
  double s = -kInf;
  int edge = -1, vertex = -1;
};
Axis satAxis(const UprightPrism& P, const UprightPrism& Q) {
  Axis best;
  const size_t n = P.vertices_W.size(), m = Q.vertices_W.size();
  for (size_t i = 0; i < n; ++i) {
    const Vector2d& nrm = P.normals_W[i];
    const double offset = nrm.dot(P.vertices_W[i]);
    double low = kInf;
    int low_j = 0;
    for (size_t j = 0; j < m; ++j) {
      const double s = nrm.dot(Q.vertices_W[j]);
      if (s < low) low = s, low_j = static_cast<int>(j);
    }
    if (low - offset > best.s) best = {low - offset, static_cast<int>(i), low_j};
    if (best.s > 0.0) break;
  }
  return best;
}

// The point of Q deepest across P's edge `axis.edge` (for penetration witnesses). Where several
// of Q's vertices are that deep (an edge of Q parallel to P's, as with boxes turned alike), the
// middle of the part of that edge of Q that lies along P's edge, so that both witnesses are on
// the bodies (the first of them could be far beyond P's edge); else the deepest vertex.
Vector2d deepestPoint(const UprightPrism& P, const Axis& axis, const UprightPrism& Q) {
  const Vector2d& nrm = P.normals_W[axis.edge];
  const Vector2d& e0 = P.vertices_W[axis.edge];
  const Vector2d& e1 = P.vertices_W[(axis.edge + 1) % P.vertices_W.size()];
  const Vector2d t = (e1 - e0).normalized();
  const double low = nrm.dot(Q.vertices_W[axis.vertex]);
  const double scale = std::max(1.0, (e1 - e0).norm());
  double lo = kInf, hi = -kInf;  // along t, relative to e0: the tied vertices' extent
  for (const Vector2d& v : Q.vertices_W)
    if (nrm.dot(v) <= low + 1e-12 * scale) {
      lo = std::min(lo, t.dot(v - e0));
      hi = std::max(hi, t.dot(v - e0));
    }
  if (!(hi > lo)) return Q.vertices_W[axis.vertex];
  const double a = std::max(lo, 0.0), b = std::min(hi, (e1 - e0).norm());
  const double m = a <= b ? 0.5 * (a + b) : (hi < 0.0 ? hi : lo);  // no overlap: the tied end nearest the edge
  return e0 + m * t + (low - nrm.dot(e0)) * nrm;
}

// Nearest points of separated convex polygons: the closest vertex-edge pair of either.
double separatedPolygons(const UprightPrism& A, const UprightPrism& B, Vector2d* q_a, Vector2d* q_b) {
  double best = kInf;
  auto scan = [&](const UprightPrism& P, const UprightPrism& Q, bool p_is_a) {
    const size_t n = P.vertices_W.size(), m = Q.vertices_W.size();
    for (size_t j = 0; j < m; ++j) {
      const Vector2d& a = Q.vertices_W[j];
      const Vector2d& b = Q.vertices_W[(j + 1) % m];
      for (size_t i = 0; i < n; ++i) {
        const Vector2d c = closestOnSegment(P.vertices_W[i], a, b);
        const double d2 = (P.vertices_W[i] - c).squaredNorm();
        if (d2 < best) {
          best = d2;
          *q_a = p_is_a ? P.vertices_W[i] : c;
          *q_b = p_is_a ? c : P.vertices_W[i];
        }
      }
    }
  };
  scan(A, B, true);
  scan(B, A, false);
  return std::sqrt(best);
}

Section polygonPolygon(const UprightPrism& A, const UprightPrism& B, bool witnesses) {
  Section out;
  const Axis ab = satAxis(A, B);
  const Axis ba = ab.s > 0.0 ? Axis{} : satAxis(B, A);
  if (ab.s > 0.0 || ba.s > 0.0) {
    out.separated = true;
    out.d = witnesses ? separatedPolygons(A, B, &out.q_a, &out.q_b) : std::max(ab.s, ba.s);
    return out;
  }
  if (ab.s >= ba.s) {  // least penetration across a's edge: n is its outward normal
    out.d = ab.s;
    out.q_b = deepestPoint(A, ab, B);
    out.q_a = out.q_b - ab.s * A.normals_W[ab.edge];
  } else {  // across b's edge: n is minus its outward normal
    out.d = ba.s;
    out.q_a = deepestPoint(B, ba, A);
    out.q_b = out.q_a - ba.s * B.normals_W[ba.edge];
  }
  return out;
}

// Disk (center c, radius r) against polygon P, with u the unit direction from P to c (outward
// normal of the nearest edge when c is inside) and q P's boundary point nearest c.
Section diskPolygon(const Vector2d& c, double r, const UprightPrism& P, bool disk_is_a) {
  const size_t n = P.vertices_W.size();
  double s_max = -kInf;
  size_t i_max = 0;
  for (size_t i = 0; i < n; ++i) {
    const double s = P.normals_W[i].dot(c - P.vertices_W[i]);
    if (s > s_max) s_max = s, i_max = i;
  }
  Vector2d q = P.vertices_W[0], u = P.normals_W[0];
  double sd;
  if (s_max <= 0.0) {  // c inside (or on the boundary): the nearest edge
    u = P.normals_W[i_max];
    q = c - s_max * u;
    sd = s_max;
  } else {
    double best = kInf;
    for (size_t i = 0; i < n; ++i) {
      const Vector2d p = closestOnSegment(c, P.vertices_W[i], P.vertices_W[(i + 1) % n]);
      const double d2 = (c - p).squaredNorm();
      if (d2 < best) best = d2, q = p;
    }
    sd = std::sqrt(best);
    u = sd > 0.0 ? Vector2d((c - q) / sd) : P.normals_W[i_max];
  }
  Section out;
  out.d = sd - r;
  out.separated = out.d > 0.0;
  const Vector2d on_disk = c - r * u;
  out.q_a = disk_is_a ? on_disk : q;
  out.q_b = disk_is_a ? q : on_disk;
  out.common = s_max <= 0.0 ? c : q;
  return out;
}

Section diskDisk(const UprightPrism& a, const UprightPrism& b) {
  const Vector2d delta = b.center_W - a.center_W;
  const double len = delta.norm();
  const Vector2d u = len > 0.0 ? Vector2d(delta / len) : Vector2d::UnitX();
  Section out;
  out.d = len - a.radius_m - b.radius_m;
  out.separated = out.d > 0.0;
  out.q_a = a.center_W + a.radius_m * u;
  out.q_b = b.center_W - b.radius_m * u;
  // Along the centers' line, a spans [-r_a, r_a] and b [len - r_b, len + r_b]: the middle of
  // their common part.
  const double lo = std::max(-a.radius_m, len - b.radius_m), hi = std::min(a.radius_m, len + b.radius_m);
  out.common = a.center_W + 0.5 * (lo + hi) * u;
  return out;
}

Section section(const UprightPrism& a, const UprightPrism& b, bool witnesses) {
  if (a.isDisk() && b.isDisk()) return diskDisk(a, b);
  if (a.isDisk()) return diskPolygon(a.center_W, a.radius_m, b, true);
  if (b.isDisk()) return diskPolygon(b.center_W, b.radius_m, a, false);
  return polygonPolygon(a, b, witnesses);
}

// A point of two overlapping convex polygons: the mean of the vertices of A clipped by B's edge
// half-planes (Sutherland-Hodgman). When rounding leaves nothing (they only touch), `fallback`.
Vector2d commonPoint(const UprightPrism& A, const UprightPrism& B, const Vector2d& fallback) {
  std::vector<Vector2d> poly = A.vertices_W, next;
  for (size_t k = 0; k < B.vertices_W.size() && !poly.empty(); ++k) {
    const Vector2d& nrm = B.normals_W[k];
    const double offset = nrm.dot(B.vertices_W[k]);
    next.clear();
    for (size_t i = 0; i < poly.size(); ++i) {
      const Vector2d& p = poly[i];
      const Vector2d& q = poly[(i + 1) % poly.size()];
      const double sp = nrm.dot(p) - offset, sq = nrm.dot(q) - offset;
      if (sp <= 0.0) next.push_back(p);
      if ((sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0)) next.push_back(p + sp / (sp - sq) * (q - p));
    }
    poly.swap(next);
  }
  if (poly.empty()) return fallback;
  Vector2d sum = Vector2d::Zero();
  for (const Vector2d& p : poly) sum += p;
  return sum / static_cast<double>(poly.size());
}

}  // namespace

void UprightPrism::setDisk(const Vector2d& center, double radius, double z_min, double z_max) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    throw GeometryError("UprightPrism: disk radius must be positive, got " + std::to_string(radius));
  if (!(z_min < z_max))
    throw GeometryError("UprightPrism: empty z interval [" + std::to_string(z_min) + ", " + std::to_string(z_max) + "]");
  vertices_W.clear();
  normals_W.clear();
  center_W = center;
  radius_m = radius;
  z_min_m = z_min;
  z_max_m = z_max;
}

void UprightPrism::setPolygon(std::vector<Vector2d> vertices, double z_min, double z_max) {
  const size_t n = vertices.size();
  if (n < 3) throw GeometryError("UprightPrism: a polygon needs at least 3 vertices, got " + std::to_string(n));
  if (!(z_min < z_max))
    throw GeometryError("UprightPrism: empty z interval [" + std::to_string(z_min) + ", " + std::to_string(z_max) + "]");
  normals_W.resize(n);
  double twice_area = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Vector2d e = vertices[(i + 1) % n] - vertices[i];
    const double len = e.norm();
    if (!(len > 0.0)) throw GeometryError("UprightPrism: polygon edge " + std::to_string(i) + " has no length");
    normals_W[i] = Vector2d(e.y(), -e.x()) / len;
    twice_area += vertices[i].x() * vertices[(i + 1) % n].y() - vertices[(i + 1) % n].x() * vertices[i].y();
  }
  if (!(twice_area > 0.0)) throw GeometryError("UprightPrism: the polygon is clockwise or degenerate");
  vertices_W = std::move(vertices);
  z_min_m = z_min;
  z_max_m = z_max;
}

PrismDistance distance(const UprightPrism& a, const UprightPrism& b) {
  const Section s = section(a, b, true);
  const double gap_up = b.z_min_m - a.z_max_m, gap_down = a.z_min_m - b.z_max_m;
  const double dz = std::max(gap_up, gap_down);
  // The facing ends when apart in z; when penetrating in z, the ends that overlap least (a's
  // top and b's bottom if a goes down to separate), which are then the deepest points.
  const bool a_below = gap_up >= gap_down;
  const double z_a = a_below ? a.z_max_m : a.z_min_m, z_b = a_below ? b.z_min_m : b.z_max_m;
  const double z_mid = 0.5 * (std::max(a.z_min_m, b.z_min_m) + std::min(a.z_max_m, b.z_max_m));
  auto common = [&] {
    return a.isDisk() || b.isDisk() ? s.common : commonPoint(a, b, 0.5 * (s.q_a + s.q_b));
  };
  PrismDistance out;
  out.separated = s.separated || dz > 0.0;
  if (s.separated && dz > 0.0) {
    out.distance_m = std::hypot(s.d, dz);
    out.p_W_a << s.q_a, z_a;
    out.p_W_b << s.q_b, z_b;
  } else if (s.separated || (dz <= 0.0 && s.d >= dz)) {  // the cross-sections decide
    out.distance_m = s.d;
    out.p_W_a << s.q_a, z_mid;
    out.p_W_b << s.q_b, z_mid;
  } else {  // the z intervals decide
    out.distance_m = dz;
    const Vector2d q = common();
    out.p_W_a << q, z_a;
    out.p_W_b << q, z_b;
  }
  return out;
}

bool intersects(const UprightPrism& a, const UprightPrism& b, bool touching_counts) {
  const double dz = std::max(b.z_min_m - a.z_max_m, a.z_min_m - b.z_max_m);
  if (dz > 0.0 || (!touching_counts && dz >= 0.0)) return false;
  const Section s = section(a, b, false);
  if (s.separated) return false;
  return touching_counts || s.d < 0.0;
}

}  // namespace weave::geometry
