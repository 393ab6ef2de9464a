// The free space on CGAL (exact predicates and constructions): the only translation unit of weave
// that includes CGAL. See free_space.h for the interface and docs/free-space.md for soundness.
#include "weave/geometry/free_space.h"

#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/convex_hull_2.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>

namespace weave::geometry {
namespace {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using Point = K::Point_2;
using Polygon = CGAL::Polygon_2<K>;
using PolygonWithHoles = CGAL::Polygon_with_holes_2<K>;
using PolygonSet = CGAL::Polygon_set_2<K>;
using Clock = std::chrono::steady_clock;

// Rounding of the double-precision steps (rotations, disk polygon vertices) is absorbed by
// shrinking inner shapes and growing outer ones by this much (relative to the size, or absolute).
constexpr double kRelativeSlack = 1e-12;
constexpr double kAbsoluteSlack_m = 1e-9;

void require(bool ok, const std::string& what) {
  if (!ok) throw GeometryError("free space: " + what);
}

void checkParts(const std::vector<RoundedPolygon>& parts, const std::string& what) {
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const RoundedPolygon& p = parts[i];
    require(!p.core_m.empty(), what + " part " + std::to_string(i) + " has no core point");
    require(std::isfinite(p.radius_m) && p.radius_m >= 0,
            what + " part " + std::to_string(i) + " has radius " + std::to_string(p.radius_m) + " (must be >= 0)");
    for (const Vector2d& v : p.core_m) require(v.allFinite(), what + " part " + std::to_string(i) + " has a non-finite point");
  }
}

// Points whose hull is the part, the disk as a regular polygon inscribed in it (Inner) or
// circumscribed around it (Outer).
std::vector<Vector2d> polygonize(const RoundedPolygon& p, FreeSpaceBound bound, int segments) {
  if (p.radius_m <= 0) return p.core_m;
  const double rho = bound == FreeSpaceBound::Inner
                         ? p.radius_m * (1 - kRelativeSlack)
                         : p.radius_m / std::cos(M_PI / segments) * (1 + kRelativeSlack) + kAbsoluteSlack_m;
  std::vector<Vector2d> out;
  for (const Vector2d& c : p.core_m)
    for (int k = 0; k < segments; ++k) {
      const double a = 2 * M_PI * k / segments;
      out.push_back(c + rho * Vector2d(std::cos(a), std::sin(a)));
    }
  return out;
}

// Double-precision convex hull (monotone chain), counter-clockwise, for the shrinking step.
std::vector<Vector2d> hullOf(std::vector<Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Vector2d& a, const Vector2d& b) { return a.x() != b.x() ? a.x() < b.x() : a.y() < b.y(); });
  if (pts.size() < 3) return pts;
  auto cross = [](const Vector2d& o, const Vector2d& a, const Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i - 1]) <= 0) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The convex polygon (counter-clockwise) shrunk by d: clipped by every edge moved inward.
std::vector<Vector2d> shrinkConvex(const std::vector<Vector2d>& poly, double d) {
  std::vector<Vector2d> cur = poly;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n && cur.size() >= 3; ++i) {
    const Vector2d a = poly[i], b = poly[(i + 1) % n];
    const Vector2d normal = Vector2d(-(b - a).y(), (b - a).x()).normalized();  // inward for CCW
    const double offset = normal.dot(a) + d;
    std::vector<Vector2d> next;
    for (std::size_t j = 0; j < cur.size(); ++j) {
      const Vector2d p = cur[j], q = cur[(j + 1) % cur.size()];
      const double sp = normal.dot(p) - offset, sq = normal.dot(q) - offset;
      if (sp >= 0) next.push_back(p);
      if ((sp >= 0) != (sq >= 0)) next.push_back(p + (q - p) * (sp / (sp - sq)));
    }
    cur = std::move(next);
  }
  if (cur.size() < 3 || std::abs(signedArea(cur)) < 1e-12) return {};
  return cur;
}

Point toPoint(const Vector2d& v) { return Point(v.x(), v.y()); }

// The exact convex hull of the given exact points as a counter-clockwise polygon (possibly with
// fewer than 3 vertices when the points are collinear).
Polygon hullPolygon(const std::vector<Point>& pts) {
  std::vector<Point> out;
  CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(out));
  return Polygon(out.begin(), out.end());
}

// Minkowski sum O + (-R) of two convex point sets: exactly the hull of all differences.
Polygon configurationObstacle(const std::vector<Vector2d>& obstacle, const std::vector<Vector2d>& robot) {
  std::vector<Point> pts;
  pts.reserve(obstacle.size() * robot.size());
  std::vector<Point> robot_pts;
  for (const Vector2d& r : robot) robot_pts.push_back(toPoint(r));
  for (const Vector2d& o : obstacle) {
    const Point po = toPoint(o);
    for (const Point& pr : robot_pts) pts.push_back(po + (CGAL::ORIGIN - pr));
  }
  return hullPolygon(pts);
}

double areaOf(const PolygonWithHoles& pwh) {
  double a = CGAL::to_double(pwh.outer_boundary().area());
  for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h) a -= std::abs(CGAL::to_double(h->area()));
  return a;
}

bool contains(const PolygonWithHoles& pwh, const Point& p) {
  if (pwh.outer_boundary().bounded_side(p) == CGAL::ON_UNBOUNDED_SIDE) return false;
  for (auto h = pwh.holes_begin(); h != pwh.holes_end(); ++h)
    if (h->bounded_side(p) == CGAL::ON_BOUNDED_SIDE) return false;
  return true;
}

struct Component {
  PolygonWithHoles region;
  CGAL::Bbox_2 bbox;
  double area_m2 = 0;
  int id = -1;  // global (across slices)
};

// The free space for one set of present movables.
struct Entry {
  std::vector<std::vector<Component>> slices;
  int num_components = 0;
};

int findRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

struct FreeSpace::Impl {
  FreeSpaceBound bound;
  FreeSpaceOptions options;
  int num_slices = 1;
  double half_width_rad = M_PI;
  // Per slice: the robot's point sets (one per part), the static free space.
  std::vector<std::vector<std::vector<Vector2d>>> robot_slices;
  std::vector<PolygonSet> static_free;
  std::vector<std::string> movable_names;
  std::vector<std::vector<RoundedPolygon>> movable_parts;
  std::vector<std::optional<std::vector<std::vector<Polygon>>>> movable_cobstacles;  // lazily, per slice
  std::map<std::vector<int>, std::shared_ptr<const Entry>> cache;
  FreeSpaceStats stats;

  int sliceOf(double theta_rad) const {
    if (num_slices == 1) return 0;
    const double step = 2 * M_PI / num_slices;
    int s = static_cast<int>(std::lround(wrapAngle(theta_rad) / step)) % num_slices;
    return s < 0 ? s + num_slices : s;
  }

  std::vector<std::vector<Vector2d>> polygonized(const std::vector<RoundedPolygon>& parts) const {
    std::vector<std::vector<Vector2d>> out;
    for (const RoundedPolygon& p : parts) out.push_back(polygonize(p, bound, options.disk_segments));
    return out;
  }

  std::vector<Polygon> cobstacles(const std::vector<std::vector<Vector2d>>& obstacle_pts, int slice) const {
    std::vector<Polygon> out;
    for (const auto& o : obstacle_pts)
      for (const auto& r : robot_slices[slice]) {
        Polygon c = configurationObstacle(o, r);
        if (c.size() >= 3) out.push_back(std::move(c));  // a degenerate sum has no interior
      }
    return out;
  }

  const std::vector<std::vector<Polygon>>& movableCobstacles(int m) {
    auto& slot = movable_cobstacles[m];
    if (!slot) {
      const auto pts = polygonized(movable_parts[m]);
      std::vector<std::vector<Polygon>> per_slice;
      for (int s = 0; s < num_slices; ++s) per_slice.push_back(cobstacles(pts, s));
      slot = std::move(per_slice);
    }
    return *slot;
  }

  std::vector<int> key(const std::vector<int>& present) const {
    std::vector<int> k = present;
    std::sort(k.begin(), k.end());
    k.erase(std::unique(k.begin(), k.end()), k.end());
    for (int m : k)
      require(m >= 0 && m < static_cast<int>(movable_parts.size()), "unknown movable " + std::to_string(m));
    return k;
  }

  std::shared_ptr<const Entry> entry(const std::vector<int>& present) {
    const std::vector<int> k = key(present);
    auto it = cache.find(k);
    if (it != cache.end()) {
      ++stats.cache_hits;
      return it->second;
    }
    const Clock::time_point t0 = Clock::now();
    auto e = std::make_shared<Entry>();
    e->slices.resize(num_slices);
    std::vector<int> parent;
    for (int s = 0; s < num_slices; ++s) {
      PolygonSet free = static_free[s];
      std::vector<Polygon> obstacles;
      for (int m : k) {
        const auto& c = movableCobstacles(m)[s];
        obstacles.insert(obstacles.end(), c.begin(), c.end());
      }
      if (!obstacles.empty()) {
        PolygonSet blocked;
        blocked.join(obstacles.begin(), obstacles.end());
        free.difference(blocked);
      }
      std::vector<PolygonWithHoles> regions;
      free.polygons_with_holes(std::back_inserter(regions));
      for (PolygonWithHoles& r : regions) {
        Component c;
        c.bbox = r.outer_boundary().bbox();
        c.area_m2 = areaOf(r);
        c.region = std::move(r);
        c.id = static_cast<int>(parent.size());
        parent.push_back(c.id);
        e->slices[s].push_back(std::move(c));
      }
    }
    // Neighbouring slices join where their components' interiors overlap.
    if (num_slices > 1)
      for (int s = 0; s < num_slices; ++s) {
        const int t = (s + 1) % num_slices;
        if (num_slices == 2 && s == 1) break;
        for (const Component& a : e->slices[s])
          for (const Component& b : e->slices[t])
            if (CGAL::do_overlap(a.bbox, b.bbox) && findRoot(parent, a.id) != findRoot(parent, b.id) &&
                CGAL::do_intersect(a.region, b.region))
              parent[findRoot(parent, a.id)] = findRoot(parent, b.id);
      }
    std::map<int, int> dense;
    for (auto& slice : e->slices)
      for (Component& c : slice) {
        const int root = findRoot(parent, c.id);
        auto [pos, fresh] = dense.emplace(root, static_cast<int>(dense.size()));
        (void)fresh;
        c.id = pos->second;
      }
    e->num_components = static_cast<int>(dense.size());
    ++stats.free_space_computations;
    stats.compute_time_s += std::chrono::duration<double>(Clock::now() - t0).count();
    if (cache.size() >= 4096) cache.clear();  // bounded memory; recomputation is exact anyway
    cache.emplace(k, e);
    return e;
  }

  int locate(const Entry& e, const Vector3d& q) const {
    require(q.allFinite(), "non-finite configuration");
    const Point p = toPoint(q.head<2>());
    for (const Component& c : e.slices[sliceOf(q.z())]) {
      if (q.x() < c.bbox.xmin() - 1e-9 || q.x() > c.bbox.xmax() + 1e-9 || q.y() < c.bbox.ymin() - 1e-9 ||
          q.y() > c.bbox.ymax() + 1e-9)
        continue;
      if (contains(c.region, p)) return c.id;
    }
    return -1;
  }

  Connectivity connectivity(const Vector3d& q1, const Vector3d& q2, const std::vector<int>& present) {
    ++stats.queries;
    const auto e = entry(present);
    const int c1 = locate(*e, q1);
    if (c1 < 0) return Connectivity::StartBlocked;
    const int c2 = locate(*e, q2);
    if (c2 < 0) return Connectivity::GoalBlocked;
    return c1 == c2 ? Connectivity::Connected : Connectivity::Disconnected;
  }
};

FreeSpace::FreeSpace(const Vector2d& floor_min_m, const Vector2d& floor_max_m, const std::vector<RoundedPolygon>& obstacles,
                     const std::vector<RoundedPolygon>& robot, Bound bound, FreeSpaceOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  require(floor_min_m.allFinite() && floor_max_m.allFinite() && (floor_max_m.array() > floor_min_m.array()).all(),
          "the floor's max must exceed its min");
  require(!robot.empty(), "the robot has no parts");
  require(options.disk_segments >= 4, "disk_segments must be >= 4");
  require(options.orientation_slices >= 4, "orientation_slices must be >= 4 (slices wider than 90 degrees)");
  require(options.clearance_m >= 0, "clearance_m must be >= 0");
  checkParts(obstacles, "obstacle");
  checkParts(robot, "robot");
  I.bound = bound;
  I.options = options;
  // A part is rotation invariant when it is a disk about the base origin.
  bool invariant = true;
  for (const RoundedPolygon& p : robot)
    for (const Vector2d& v : p.core_m) invariant = invariant && v.norm() < 1e-15;
  I.num_slices = invariant ? 1 : options.orientation_slices;
  I.half_width_rad = M_PI / I.num_slices;
  const double delta = I.half_width_rad;
  for (int s = 0; s < I.num_slices; ++s) {
    const double theta = s * 2 * M_PI / I.num_slices;
    std::vector<std::vector<Vector2d>> parts;
    for (const RoundedPolygon& p : robot) {
      const bool centred = p.core_m.size() == 1 && p.core_m[0].norm() < 1e-15;
      if (centred || I.num_slices == 1) {
        RoundedPolygon q = p;
        if (bound == FreeSpaceBound::Outer) q.radius_m += options.clearance_m;
        parts.push_back(polygonize(q, bound, options.disk_segments));
        continue;
      }
      if (bound == FreeSpaceBound::Outer) {
        // Every point of the core sweeps an arc over [theta - delta, theta + delta], inside the
        // triangle of the arc's ends and the meeting point of its end tangents.
        RoundedPolygon q;
        q.radius_m = p.radius_m + options.clearance_m;
        for (const Vector2d& v : p.core_m) {
          q.core_m.push_back(Eigen::Rotation2Dd(theta - delta) * v);
          q.core_m.push_back(Eigen::Rotation2Dd(theta + delta) * v);
          q.core_m.push_back(Eigen::Rotation2Dd(theta) * v / std::cos(delta) * (1 + kRelativeSlack));
        }
        if (q.radius_m <= 0) q.radius_m = kAbsoluteSlack_m;  // absorbs the rotations' rounding
        parts.push_back(polygonize(q, bound, options.disk_segments));
      } else {
        // A point x of the part at theta whose ball of radius |x| delta lies in it stays covered
        // at every orientation of the slice.
        double r_max = 0;
        for (const Vector2d& v : p.core_m) r_max = std::max(r_max, v.norm());
        const double shrink = (r_max + p.radius_m) * delta + kAbsoluteSlack_m;
        std::vector<Vector2d> core;
        for (const Vector2d& v : p.core_m) core.push_back(Eigen::Rotation2Dd(theta) * v);
        if (p.radius_m >= shrink) {
          parts.push_back(polygonize({core, p.radius_m - shrink}, bound, options.disk_segments));
        } else {
          std::vector<Vector2d> shrunk = shrinkConvex(hullOf(core), shrink - p.radius_m);
          if (!shrunk.empty()) parts.push_back(shrunk);
        }
      }
    }
    require(!parts.empty() || bound == FreeSpaceBound::Inner, "no robot shape");
    if (parts.empty()) parts.push_back({Vector2d::Zero()});  // inner: at least the reference point
    I.robot_slices.push_back(parts);
    // The reference point keeps the robot's bounding box on the floor.
    Vector2d lo = Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const auto& part : parts)
      for (const Vector2d& v : part) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
    const Vector2d a = floor_min_m - lo, b = floor_max_m - hi;
    PolygonSet free;
    if ((b.array() > a.array()).all()) {
      Polygon rect;
      rect.push_back(Point(a.x(), a.y()));
      rect.push_back(Point(b.x(), a.y()));
      rect.push_back(Point(b.x(), b.y()));
      rect.push_back(Point(a.x(), b.y()));
      free.insert(rect);
      std::vector<Polygon> cob = I.cobstacles(I.polygonized(obstacles), s);
      if (!cob.empty()) {
        PolygonSet blocked;
        blocked.join(cob.begin(), cob.end());
        free.difference(blocked);
      }
    }
    I.static_free.push_back(std::move(free));
  }
}

FreeSpace::~FreeSpace() = default;

int FreeSpace::addMovable(const std::string& name, const std::vector<RoundedPolygon>& parts_W) {
  checkParts(parts_W, "movable '" + name + "'");
  impl_->movable_names.push_back(name);
  impl_->movable_parts.push_back(parts_W);
  impl_->movable_cobstacles.emplace_back();
  return static_cast<int>(impl_->movable_parts.size()) - 1;
}

int FreeSpace::numMovables() const { return static_cast<int>(impl_->movable_parts.size()); }
FreeSpace::Bound FreeSpace::bound() const { return impl_->bound; }
int FreeSpace::numSlices() const { return impl_->num_slices; }
const FreeSpaceStats& FreeSpace::stats() const { return impl_->stats; }

int FreeSpace::component(const Vector3d& q_xyt, const std::vector<int>& present) {
  ++impl_->stats.queries;
  return impl_->locate(*impl_->entry(present), q_xyt);
}

int FreeSpace::numComponents(const std::vector<int>& present) { return impl_->entry(present)->num_components; }

double FreeSpace::freeArea(double theta_rad, const std::vector<int>& present) {
  const auto e = impl_->entry(present);
  double a = 0;
  for (const Component& c : e->slices[impl_->sliceOf(theta_rad)]) a += c.area_m2;
  return a;
}

Connectivity FreeSpace::connectivity(const Vector3d& q1_xyt, const Vector3d& q2_xyt, const std::vector<int>& present) {
  return impl_->connectivity(q1_xyt, q2_xyt, present);
}

FreeSpace::BlockerResult FreeSpace::singleBlockers(const Vector3d& q1_xyt, const Vector3d& q2_xyt,
                                                   const std::vector<int>& present, const std::vector<int>& candidates,
                                                   std::chrono::steady_clock::time_point deadline) {
  BlockerResult out;
  if (impl_->connectivity(q1_xyt, q2_xyt, present) != Connectivity::Connected) return out;
  const std::vector<int> base = impl_->key(present);
  for (int c : impl_->key(candidates)) {
    if (std::binary_search(base.begin(), base.end(), c)) continue;
    if (Clock::now() >= deadline) {
      out.complete = false;
      return out;
    }
    std::vector<int> with = base;
    with.push_back(c);
    if (impl_->connectivity(q1_xyt, q2_xyt, with) != Connectivity::Connected) out.blockers.push_back(c);
  }
  return out;
}

std::vector<int> FreeSpace::explainDisconnection(const Vector3d& q1_xyt, const Vector3d& q2_xyt, const std::vector<int>& present) {
  std::vector<int> set = impl_->key(present);
  require(impl_->connectivity(q1_xyt, q2_xyt, set) == Connectivity::Disconnected,
          "explainDisconnection needs two free configurations in different components");
  for (std::size_t i = 0; i < set.size();) {
    std::vector<int> without = set;
    without.erase(without.begin() + static_cast<long>(i));
    if (impl_->connectivity(q1_xyt, q2_xyt, without) == Connectivity::Disconnected)
      set = std::move(without);
    else
      ++i;
  }
  return set;
}

bool FreeSpace::splits(int movable, const std::vector<int>& present) {
  Impl& I = *impl_;
  require(movable >= 0 && movable < numMovables(), "unknown movable " + std::to_string(movable));
  const auto e = I.entry(present);
  const double min_area = I.options.min_component_area_m2;
  for (int s = 0; s < I.num_slices; ++s) {
    const std::vector<Polygon>& cob = I.movableCobstacles(movable)[s];
    if (cob.empty()) continue;
    CGAL::Bbox_2 box = cob.front().bbox();
    for (const Polygon& p : cob) box += p.bbox();
    PolygonSet blocked;
    blocked.join(cob.begin(), cob.end());
    for (const Component& c : e->slices[s]) {
      if (c.area_m2 < min_area || !CGAL::do_overlap(c.bbox, box)) continue;
      PolygonSet rest(c.region);
      rest.difference(blocked);
      std::vector<PolygonWithHoles> pieces;
      rest.polygons_with_holes(std::back_inserter(pieces));
      int big = 0;
      for (const PolygonWithHoles& p : pieces) big += areaOf(p) >= min_area ? 1 : 0;
      if (big >= 2) return true;
    }
  }
  return false;
}

}  // namespace weave::geometry
