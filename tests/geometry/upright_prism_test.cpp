// Upright prisms: the closed forms (geometry/src/upright_prism.h) on hand-worked cases, and
// CollisionScene, which uses them for upright cylinders, boxes and extruded polygons, against
// FCL run directly on the same shapes (GJK distances, FCL's collision tests, its box-box
// closed form for depths), and its mesh-convex collisions (which the scene pre-tests with boxes).
// Random cases are seeded.
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include "../../geometry/src/upright_prism.h"
#include "weave/geometry/collision_scene.h"
#include "weave/geometry/pose.h"
#include "weave/geometry/shape.h"

namespace weave::geometry {
namespace {

Isometry3d at(double x, double y, double z) { return poseFromXyzRpy({x, y, z}, {0, 0, 0}); }

UprightPrism square(double cx, double cy, double half, double z_min, double z_max) {
  UprightPrism p;
  p.setPolygon({{cx - half, cy - half}, {cx + half, cy - half}, {cx + half, cy + half}, {cx - half, cy + half}},
               z_min, z_max);
  return p;
}

UprightPrism disk(double cx, double cy, double r, double z_min, double z_max) {
  UprightPrism p;
  p.setDisk({cx, cy}, r, z_min, z_max);
  return p;
}

void expectVec(const Vector3d& actual, const Vector3d& expected, double tol) {
  EXPECT_NEAR((actual - expected).norm(), 0.0, tol) << "actual " << actual.transpose() << ", expected "
                                                    << expected.transpose();
}

// --- the closed forms, by hand ---------------------------------------------------------------

TEST(UprightPrism, DiskAndSquareSideBySide) {
  // Disk r 0.1 at 0, z in [0, 0.4]; square [0.3, 0.5] x [-0.1, 0.1], z in [0, 0.2]: the gap is
  // 0.3 - 0.1 = 0.2 in x, the z intervals overlap in [0, 0.2] (witnesses at its middle, 0.1).
  const UprightPrism a = disk(0, 0, 0.1, 0.0, 0.4), b = square(0.4, 0, 0.1, 0.0, 0.2);
  const PrismDistance d = distance(a, b);
  EXPECT_NEAR(d.distance_m, 0.2, 1e-15);
  EXPECT_TRUE(d.separated);
  expectVec(d.p_W_a, {0.1, 0, 0.1}, 1e-15);
  expectVec(d.p_W_b, {0.3, 0, 0.1}, 1e-15);
  EXPECT_FALSE(intersects(a, b));
  // Swapped: the same distance, the witnesses swapped.
  const PrismDistance e = distance(b, a);
  EXPECT_NEAR(e.distance_m, 0.2, 1e-15);
  expectVec(e.p_W_a, {0.3, 0, 0.1}, 1e-15);
  expectVec(e.p_W_b, {0.1, 0, 0.1}, 1e-15);
}

TEST(UprightPrism, DiagonalGapIsTheHypotenuse) {
  // Squares of half side 0.1 at (0, 0), z [0, 0.1], and at (0.5, 0.5), z [0.4, 0.5]: the nearest
  // corners are (0.1, 0.1) and (0.4, 0.4), 0.3 sqrt(2) apart in xy; z gap 0.3.
  // sqrt(0.18 + 0.09) = sqrt(0.27).
  const UprightPrism a = square(0, 0, 0.1, 0.0, 0.1), b = square(0.5, 0.5, 0.1, 0.4, 0.5);
  const PrismDistance d = distance(a, b);
  EXPECT_NEAR(d.distance_m, std::sqrt(0.27), 1e-15);
  expectVec(d.p_W_a, {0.1, 0.1, 0.1}, 1e-15);
  expectVec(d.p_W_b, {0.4, 0.4, 0.4}, 1e-15);
}

TEST(UprightPrism, StackedOneMillimetreApart) {
  // A disk r 0.2 on top of a square of half side 0.3, 1 mm above it: the distance is the z gap,
  // the witnesses share their xy (in both cross-sections) and differ by 1 mm in z.
  const UprightPrism a = square(0, 0, 0.3, 0.0, 0.5), b = disk(0.1, 0.05, 0.2, 0.501, 0.9);
  const PrismDistance d = distance(a, b);
  EXPECT_NEAR(d.distance_m, 0.001, 1e-12);
  expectVec(d.p_W_a - d.p_W_b, {0, 0, -0.001}, 1e-12);
  EXPECT_NEAR(d.p_W_a.z(), 0.5, 1e-15);
  EXPECT_LE((d.p_W_a.head<2>() - Vector2d(0.1, 0.05)).norm(), 0.2);
  // 1 mm into it instead: the least penetration is along z (the xy overlap is much deeper),
  // p_a - p_b = depth n with n = +z from a (below) to b.
  const UprightPrism c = disk(0.1, 0.05, 0.2, 0.499, 0.9);
  const PrismDistance e = distance(a, c);
  EXPECT_NEAR(e.distance_m, -0.001, 1e-12);
  expectVec(e.p_W_a - e.p_W_b, {0, 0, 0.001}, 1e-12);
  EXPECT_TRUE(intersects(a, c));
  EXPECT_TRUE(intersects(a, c, false));
  // Two squares stacked: the common xy point is inside both.
  const UprightPrism f = square(0.25, -0.25, 0.1, 0.501, 0.6);
  const PrismDistance g = distance(a, f);
  EXPECT_NEAR(g.distance_m, 0.001, 1e-12);
  EXPECT_LE(std::abs(g.p_W_a.x() - 0.25), 0.1 + 1e-12);
  EXPECT_LE(std::abs(g.p_W_a.x()), 0.3 + 1e-12);
  EXPECT_LE(std::abs(g.p_W_a.y() + 0.25), 0.1 + 1e-12);
}

TEST(UprightPrism, PenetrationDepthIsTheSmallestOverlap) {
  // Squares half 0.1 at 0 and at (0.15, 0.05): x overlap 0.2 - 0.15 = 0.05, y overlap 0.15,
  // z overlap 0.2 (both [0, 0.2]): depth 0.05 along +x. b's deepest vertex into a is (0.05, -0.05)
  // (either of its left ones), a's deepest point into b 0.05 further along x.
  const UprightPrism a = square(0, 0, 0.1, 0, 0.2), b = square(0.15, 0.05, 0.1, 0, 0.2);
  const PrismDistance d = distance(a, b);
  EXPECT_NEAR(d.distance_m, -0.05, 1e-15);
  EXPECT_FALSE(d.separated);
  expectVec(d.p_W_a - d.p_W_b, {0.05, 0, 0}, 1e-15);
  EXPECT_NEAR(d.p_W_b.x(), 0.05, 1e-15);
  // Disks r 0.3 and 0.2, centers 0.4 apart on y: 0.5 - 0.4 = 0.1 deep; a's deepest point is
  // 0.3 toward b, b's 0.2 toward a.
  const PrismDistance e = distance(disk(0, 0, 0.3, 0, 1), disk(0, 0.4, 0.2, 0.5, 2));
  EXPECT_NEAR(e.distance_m, -0.1, 1e-15);
  expectVec(e.p_W_a, {0, 0.3, 0.75}, 1e-15);
  expectVec(e.p_W_b, {0, 0.2, 0.75}, 1e-15);
  // A disk r 0.05 centered inside a square of half 0.1, 0.02 from its right edge: depth
  // 0.02 + 0.05 = 0.07 to push it out through that edge (+x from the square to the disk).
  const PrismDistance f = distance(square(0, 0, 0.1, 0, 1), disk(0.08, 0.01, 0.05, 0, 1));
  EXPECT_NEAR(f.distance_m, -0.07, 1e-15);
  expectVec(f.p_W_a, {0.1, 0.01, 0.5}, 1e-15);
  expectVec(f.p_W_b, {0.03, 0.01, 0.5}, 1e-15);
}

TEST(UprightPrism, TouchingIsAnIntersectionOfTheClosedSetsOnly) {
  const UprightPrism a = square(0, 0, 0.1, 0, 0.2), b = square(0.2, 0, 0.1, 0, 0.2);
  EXPECT_EQ(distance(a, b).distance_m, 0.0);
  EXPECT_FALSE(distance(a, b).separated);
  EXPECT_TRUE(intersects(a, b, true));
  EXPECT_FALSE(intersects(a, b, false));
  const UprightPrism c = square(0, 0, 0.1, 0.2, 0.3);  // on top of a
  EXPECT_TRUE(intersects(a, c, true));
  EXPECT_FALSE(intersects(a, c, false));
}

TEST(UprightPrism, BadPolygonsAreRefused) {
  UprightPrism p;
  EXPECT_THROW(p.setPolygon({{0, 0}, {1, 0}}, 0, 1), GeometryError);                  // 2 vertices
  EXPECT_THROW(p.setPolygon({{0, 0}, {0, 1}, {1, 1}, {1, 0}}, 0, 1), GeometryError);  // clockwise
  EXPECT_THROW(p.setPolygon({{0, 0}, {1, 0}, {1, 0}, {0, 1}}, 0, 1), GeometryError);  // repeated
  EXPECT_THROW(p.setPolygon({{0, 0}, {1, 0}, {0, 1}}, 1, 1), GeometryError);          // flat
  EXPECT_THROW(p.setDisk({0, 0}, 0.0, 0, 1), GeometryError);
  EXPECT_THROW(p.setDisk({0, 0}, 1.0, 2, 1), GeometryError);
}

// --- CollisionScene against FCL on random shapes ---------------------------------------------

// A random upright shape: its weave geometry at X_WG and the same solid built directly in FCL.
struct RandomShape {
  std::string kind;
  Shape shape;
  Isometry3d X_WG;
  std::shared_ptr<fcl::CollisionGeometryd> fcl;
  // max over the bounding planes (for a cylinder: the side and the caps) of a world point's
  // signed distance to them: 0 on the surface, < 0 inside, > 0 outside.
  double (*surfaceFn)(const RandomShape&, const Vector3d& p_G) = nullptr;
  std::vector<Vector2d> polygon;  // prisms
};

double boxPlanes(const RandomShape& s, const Vector3d& p) {
  const Vector3d half = 0.5 * std::get<Box>(s.shape).size_m;
  return (p.cwiseAbs() - half).maxCoeff();
}
double cylinderPlanes(const RandomShape& s, const Vector3d& p) {
  const Cylinder& c = std::get<Cylinder>(s.shape);
  return std::max(std::hypot(p.x(), p.y()) - c.radius_m, std::abs(p.z()) - 0.5 * c.length_m);
}
double prismPlanes(const RandomShape& s, const Vector3d& p) {
  const Prism& pr = std::get<Prism>(s.shape);
  double out = std::abs(p.z()) - 0.5 * pr.height_m;
  const size_t n = s.polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Vector2d e = s.polygon[(i + 1) % n] - s.polygon[i];
    const Vector2d nrm = Vector2d(e.y(), -e.x()).normalized();
    out = std::max(out, nrm.dot(p.head<2>() - s.polygon[i]));
  }
  return out;
}
double onSurface(const RandomShape& s, const Vector3d& p_W) { return s.surfaceFn(s, s.X_WG.inverse() * p_W); }

// A convex polygon (counter-clockwise) extruded over z in +-h/2, as an fcl::Convexd.
std::shared_ptr<fcl::Convexd> fclExtrusion(const std::vector<Vector2d>& poly, double h) {
  const int m = static_cast<int>(poly.size());
  auto v = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const Vector2d& p : poly) {
    v->emplace_back(p.x(), p.y(), -h / 2);
    v->emplace_back(p.x(), p.y(), h / 2);
  }
  auto f = std::make_shared<std::vector<int>>();
  f->push_back(m);
  for (int k = m - 1; k >= 0; --k) f->push_back(2 * k);
  f->push_back(m);
  for (int k = 0; k < m; ++k) f->push_back(2 * k + 1);
  for (int k = 0; k < m; ++k) f->insert(f->end(), {4, 2 * k, 2 * ((k + 1) % m), 2 * ((k + 1) % m) + 1, 2 * k + 1});
  return std::make_shared<fcl::Convexd>(v, m + 2, f);
}

// Cylinders, boxes (any of their axes vertical) and convex prisms, turned about z and possibly
// upside down, centered in [-spread, spread]^2 x [-spread_z, spread_z].
RandomShape randomShape(std::mt19937& rng, double spread, double spread_z) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * u(rng); };
  RandomShape s;
  const double yaw = in(-M_PI, M_PI);
  const bool flipped = u(rng) < 0.3;
  Eigen::Matrix3d R = rotationFromRpy({flipped ? M_PI : 0.0, 0.0, yaw});
  const int kind = std::uniform_int_distribution<int>(0, 2)(rng);
  if (kind == 0) {
    s.kind = "cylinder";
    const double r = in(0.03, 0.4), len = in(0.05, 0.8);
    s.shape = Cylinder{r, len};
    s.fcl = std::make_shared<fcl::Cylinderd>(r, len);
    s.surfaceFn = cylinderPlanes;
  } else if (kind == 1) {
    s.kind = "box";
    const Vector3d size(in(0.05, 0.6), in(0.05, 0.6), in(0.05, 0.6));
    s.shape = Box{size};
    s.fcl = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
    s.surfaceFn = boxPlanes;
    const int vertical = std::uniform_int_distribution<int>(0, 2)(rng);  // the box axis along z
    if (vertical == 0) R = R * rotationFromRpy({0, -M_PI / 2, 0});
    if (vertical == 1) R = R * rotationFromRpy({M_PI / 2, 0, 0});
    s.kind += "(" + std::to_string(vertical) + " up)";
  } else {
    s.kind = "prism";
    // Points on an ellipse at sorted angles at least 0.3 rad apart: convex, counter-clockwise.
    const int n = std::uniform_int_distribution<int>(3, 8)(rng);
    std::vector<double> angles;
    while (static_cast<int>(angles.size()) < n) {
      const double a = in(0, 2 * M_PI);
      bool ok = true;
      for (double b : angles) ok = ok && std::abs(std::remainder(a - b, 2 * M_PI)) > 0.3;
      if (ok) angles.push_back(a);
    }
    std::sort(angles.begin(), angles.end());
    const double rx = in(0.05, 0.4), ry = in(0.05, 0.4);
    const Vector2d off(in(-0.1, 0.1), in(-0.1, 0.1));
    for (double a : angles) s.polygon.push_back(off + Vector2d(rx * std::cos(a), ry * std::sin(a)));
    const double h = in(0.05, 0.6);
    s.shape = Prism{s.polygon, h};
    s.fcl = fclExtrusion(s.polygon, h);
    s.surfaceFn = prismPlanes;
  }
  if (flipped) s.kind += " flipped";
  s.X_WG.setIdentity();
  s.X_WG.linear() = R;
  s.X_WG.translation() = Vector3d(in(-spread, spread), in(-spread, spread), in(-spread_z, spread_z));
  return s;
}

struct Pair {
  RandomShape a, b;
  CollisionScene scene;
  BodyId ia = -1, ib = -1;
};

std::unique_ptr<Pair> makePair(std::mt19937& rng, double spread, double spread_z) {
  auto p = std::make_unique<Pair>();
  p->a = randomShape(rng, spread, spread_z);
  p->b = randomShape(rng, spread, spread_z);
  p->ia = p->scene.addBody("a", BodyKind::Movable, {{p->a.shape, Isometry3d::Identity()}}, p->a.X_WG);
  p->ib = p->scene.addBody("b", BodyKind::Movable, {{p->b.shape, Isometry3d::Identity()}}, p->b.X_WG);
  return p;
}

double fclGjkDistance(const RandomShape& a, const RandomShape& b) {
  fcl::CollisionObjectd oa(a.fcl, a.X_WG), ob(b.fcl, b.X_WG);
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.distance_tolerance = 1e-12;
  fcl::DistanceResultd result;
  fcl::distance(&oa, &ob, request, result);
  return result.min_distance;
}

// FCL's answer and its deepest contact (0 when it reports none).
bool fclCollide(const RandomShape& a, const RandomShape& b, double* depth = nullptr) {
  fcl::CollisionObjectd oa(a.fcl, a.X_WG), ob(b.fcl, b.X_WG);
  fcl::CollisionRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.enable_contact = depth != nullptr;
  request.num_max_contacts = 16;
  fcl::CollisionResultd result;
  fcl::collide(&oa, &ob, request, result);
  if (depth) {
    *depth = 0.0;
    for (size_t i = 0; i < result.numContacts(); ++i)
      *depth = std::max(*depth, std::abs(result.getContact(i).penetration_depth));
  }
  return result.isCollision();
}

std::string pairName(const Pair& p) { return p.a.kind + " / " + p.b.kind; }

TEST(UprightPrismScene, SeparatedPairsMatchGjkWithWitnessesOnTheSurfaces) {
  std::mt19937 rng(20261215);
  int tested = 0;
  for (int k = 0; k < 3000; ++k) {
    auto p = makePair(rng, 1.0, 0.6);
    const DistanceResult d = p->scene.distance(p->ia, p->ib);
    if (d.distance_m <= 1e-4) continue;  // overlapping ones: the next test
    ++tested;
    const double gjk = fclGjkDistance(p->a, p->b);
    ASSERT_NEAR(d.distance_m, gjk, 1e-6) << pairName(*p);
    ASSERT_NEAR((d.p_W_a - d.p_W_b).norm(), d.distance_m, 1e-9) << pairName(*p);
    ASSERT_NEAR(onSurface(p->a, d.p_W_a), 0.0, 1e-9) << pairName(*p);
    ASSERT_NEAR(onSurface(p->b, d.p_W_b), 0.0, 1e-9) << pairName(*p);
    EXPECT_FALSE(p->scene.inCollision(p->ia, p->ib)) << pairName(*p);
  }
  EXPECT_GT(tested, 1500);
}

TEST(UprightPrismScene, OverlappingPairsHaveTheLeastPenetration) {
  // For each overlapping pair: moving b by the penetration vector p_a - p_b and 1e-6 further
  // separates them by 1e-6 (the witnesses say the direction and depth of least penetration);
  // moving it by 1e-6 less than the depth in any of 32 other directions does not. For box pairs
  // the depth is FCL's box-box closed form.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int tested = 0, boxes = 0;
  for (int k = 0; k < 1500; ++k) {
    auto p = makePair(rng, 0.3, 0.2);
    const DistanceResult d = p->scene.distance(p->ia, p->ib);
    if (d.distance_m >= -1e-4) continue;
    ++tested;
    const double depth = -d.distance_m;
    EXPECT_TRUE(p->scene.inCollision(p->ia, p->ib)) << pairName(*p);
    ASSERT_TRUE(fclCollide(p->a, p->b)) << pairName(*p);
    const Vector3d v = d.p_W_a - d.p_W_b;
    ASSERT_NEAR(v.norm(), depth, 1e-9) << pairName(*p);
    const Vector3d n = v.normalized();
    Isometry3d X = p->b.X_WG;
    X.translation() += (depth + 1e-6) * n;
    p->scene.setBodyPose(p->ib, X);
    ASSERT_NEAR(p->scene.distance(p->ia, p->ib).distance_m, 1e-6, 1e-9) << pairName(*p);
    for (int j = 0; j < 32; ++j) {
      const Vector3d dir = Vector3d(u(rng), u(rng), u(rng)).normalized();
      X = p->b.X_WG;
      X.translation() += (depth - 1e-6) * dir;
      p->scene.setBodyPose(p->ib, X);
      ASSERT_TRUE(p->scene.inCollision(p->ia, p->ib)) << pairName(*p) << ", direction " << dir.transpose();
    }
    if (std::holds_alternative<Box>(p->a.shape) && std::holds_alternative<Box>(p->b.shape)) {
      ++boxes;
      double fcl_depth = 0.0;
      fclCollide(p->a, p->b, &fcl_depth);
      EXPECT_NEAR(depth, fcl_depth, 1e-9) << pairName(*p);
    }
  }
  EXPECT_GT(tested, 500);
  EXPECT_GT(boxes, 50);
}

// A mesh (a BVH surface in the scene) against a convex prism part: the scene first tests the
// mesh's root box against the convex's local box and answers "free" when they are disjoint;
// otherwise FCL decides. The answer must be FCL's in every case, bit for bit.
TEST(MeshConvexScene, CollisionsAgreeWithFcl) {
  std::mt19937 rng(515);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // An open, tilted tent of four triangles over a 0.3 x 0.2 base, ridge 0.15 high.
  auto tent = std::make_shared<TriangleMesh>();
  tent->vertices_m = {{-0.15, -0.1, 0}, {0.15, -0.1, 0}, {0.15, 0.1, 0}, {-0.15, 0.1, 0}, {-0.1, 0, 0.15},
                      {0.1, 0, 0.15}};
  tent->triangles = {{0, 1, 5}, {0, 5, 4}, {3, 4, 5}, {3, 5, 2}};
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  bvh->beginModel();
  for (const auto& t : tent->triangles)
    bvh->addTriangle(tent->vertices_m[t[0]], tent->vertices_m[t[1]], tent->vertices_m[t[2]]);
  bvh->endModel();
  int colliding = 0, free = 0;
  for (int k = 0; k < 3000; ++k) {
    RandomShape prism;
    do prism = randomShape(rng, 0.35, 0.25);
    while (prism.kind.rfind("prism", 0) != 0);
    const Isometry3d X_WM = poseFromXyzRpy({0.3 * u(rng), 0.3 * u(rng), 0.2 * u(rng)},
                                           {M_PI * u(rng), M_PI * u(rng), M_PI * u(rng)});
    CollisionScene s;
    const BodyId m = s.addBody("tent", BodyKind::Movable, {{Mesh{tent, "tent"}, Isometry3d::Identity()}}, X_WM);
    const BodyId c = s.addBody("prism", BodyKind::Movable, {{prism.shape, Isometry3d::Identity()}}, prism.X_WG);
    fcl::CollisionObjectd om(bvh, X_WM), oc(prism.fcl, prism.X_WG);
    fcl::CollisionRequestd request;
    request.gjk_solver_type = fcl::GST_LIBCCD;
    fcl::CollisionResultd result;
    fcl::collide(&om, &oc, request, result);
    const bool ours = s.inCollision(m, c);
    ASSERT_EQ(ours, result.isCollision()) << "case " << k << ": " << prism.kind;
    EXPECT_EQ(s.findCollisions(m).size(), ours ? 1u : 0u) << "case " << k;
    (ours ? colliding : free)++;
  }
  EXPECT_GT(colliding, 300);
  EXPECT_GT(free, 300);
}

TEST(UprightPrismScene, CollisionsAgreeWithFcl) {
  // Disagreement only within 1e-9 of touching.
  std::mt19937 rng(99);
  int colliding = 0, free = 0, disagree = 0;
  for (int k = 0; k < 4000; ++k) {
    auto p = makePair(rng, 0.4, 0.3);
    const bool ours = p->scene.inCollision(p->ia, p->ib);
    const bool theirs = fclCollide(p->a, p->b);
    const double d = p->scene.distance(p->ia, p->ib).distance_m;
    if (ours != theirs) {
      ++disagree;
      EXPECT_LE(std::abs(d), 1e-9) << pairName(*p) << ": ours " << ours << ", FCL " << theirs;
      continue;
    }
    (ours ? colliding : free)++;
    EXPECT_EQ(ours, d < 0.0) << pairName(*p) << ": distance " << d;
    EXPECT_EQ(p->scene.findCollisions().size(), ours ? 1u : 0u) << pairName(*p);
  }
  EXPECT_GT(colliding, 1000);
  EXPECT_GT(free, 1000);
}

TEST(UprightPrismScene, TouchingFollowsFcl) {
  // Faces exactly touching: FCL's box-box test calls it a collision, its GJK tests (cylinders,
  // extruded polygons) do not; the scene answers as FCL does, and a collision has a negative
  // distance.
  const Prism square_prism{{{-0.1, -0.1}, {0.1, -0.1}, {0.1, 0.1}, {-0.1, 0.1}}, 0.2};
  const std::vector<std::pair<Shape, std::shared_ptr<fcl::CollisionGeometryd>>> shapes{
      {Box{Vector3d::Constant(0.2)}, std::make_shared<fcl::Boxd>(0.2, 0.2, 0.2)},
      {Cylinder{0.1, 0.2}, std::make_shared<fcl::Cylinderd>(0.1, 0.2)},
      {square_prism, fclExtrusion(square_prism.polygon_m, 0.2)}};
  for (const auto& [sa, fa] : shapes)
    for (const auto& [sb, fb] : shapes)
      for (const Vector3d& offset : {Vector3d(0.2, 0, 0), Vector3d(0, 0, 0.2), Vector3d(0, -0.2, 0)}) {
        CollisionScene s;
        const BodyId a = s.addBody("a", BodyKind::Movable, {{sa, Isometry3d::Identity()}});
        const BodyId b = s.addBody("b", BodyKind::Movable, {{sb, Isometry3d::Identity()}}, at(offset.x(), offset.y(), offset.z()));
        fcl::CollisionObjectd oa(fa, fcl::Transform3d::Identity()), ob(fb, at(offset.x(), offset.y(), offset.z()));
        fcl::CollisionRequestd request;
        request.gjk_solver_type = fcl::GST_LIBCCD;
        fcl::CollisionResultd result;
        fcl::collide(&oa, &ob, request, result);
        const std::string what = describe(sa) + " / " + describe(sb) + " at " + std::to_string(offset.x()) + ", " +
                                 std::to_string(offset.y()) + ", " + std::to_string(offset.z());
        EXPECT_EQ(s.inCollision(a, b), result.isCollision()) << what;
        EXPECT_EQ(s.findCollisions().size(), result.isCollision() ? 1u : 0u) << what;
        const double d = s.distance(a, b).distance_m;
        EXPECT_NEAR(d, 0.0, 1e-9) << what;
        EXPECT_EQ(d < 0.0, result.isCollision()) << what;
      }
}

TEST(UprightPrismScene, StackedBodiesOneMillimetreApart) {
  // A box, a cylinder and an L-shaped prism (two convex parts) each 1 mm above a wide box: the
  // distance is the z gap and the witnesses are 1 mm apart straight up.
  const std::vector<Shape> tops{Box{{0.3, 0.2, 0.1}}, Cylinder{0.15, 0.3},
                                Prism{{{0, 0}, {0.4, 0}, {0.4, 0.2}, {0.2, 0.2}, {0.2, 0.4}, {0, 0.4}}, 0.1}};
  const std::vector<double> half_heights{0.05, 0.15, 0.05};
  for (size_t k = 0; k < tops.size(); ++k) {
    CollisionScene s;
    const BodyId table = s.addBody("table", BodyKind::Static, {{Box{{1.0, 1.0, 0.7}}, Isometry3d::Identity()}}, at(0, 0, 0.35));
    const Isometry3d X_WT = poseFromXyzRpy({0.1, -0.05, 0.7 + 0.001 + half_heights[k]}, {0, 0, 0.4});
    const BodyId top = s.addBody("top", BodyKind::Movable, {{tops[k], Isometry3d::Identity()}}, X_WT);
    const DistanceResult d = s.distance(top, table);
    EXPECT_NEAR(d.distance_m, 0.001, 1e-12) << describe(tops[k]);
    expectVec(d.p_W_a - d.p_W_b, {0, 0, 0.001}, 1e-12);
    EXPECT_NEAR(d.p_W_b.z(), 0.7, 1e-12);
    EXPECT_FALSE(s.inCollision(top, table));
    EXPECT_NEAR(s.minDistance(top).distance_m, 0.001, 1e-12);
  }
}

TEST(UprightPrismScene, TiltedShapesKeepFcl) {
  // A box tilted 0.3 rad (and one tilted 1e-6 rad, beyond the 1e-9 that still counts as upright)
  // next to an upright cylinder: the scene's answer is FCL's GJK, bit for bit, with the
  // scene's own request (libccd, tolerance 1e-9). The 0.3 rad tilt moves the box's nearest
  // point by millimetres: treated as upright, its distance would be the untilted one.
  double untilted = 0.0;
  {
    CollisionScene s;
    const BodyId c = s.addBody("c", BodyKind::Movable, {{Cylinder{0.1, 0.4}, Isometry3d::Identity()}});
    const BodyId b = s.addBody("b", BodyKind::Movable, {{Box{Vector3d::Constant(0.2)}, Isometry3d::Identity()}},
                               poseFromXyzRpy({0.3, 0.02, 0.05}, {0, 0, 0.1}));
    untilted = s.distance(c, b).distance_m;
  }
  for (double tilt : {0.3, 1e-6}) {
    CollisionScene s;
    const BodyId c = s.addBody("c", BodyKind::Movable, {{Cylinder{0.1, 0.4}, Isometry3d::Identity()}});
    const Isometry3d X_WB = poseFromXyzRpy({0.3, 0.02, 0.05}, {tilt, 0.2 * tilt, 0.1});
    const BodyId b = s.addBody("b", BodyKind::Movable, {{Box{Vector3d::Constant(0.2)}, Isometry3d::Identity()}}, X_WB);
    fcl::CollisionObjectd oc(std::make_shared<fcl::Cylinderd>(0.1, 0.4), fcl::Transform3d::Identity());
    fcl::CollisionObjectd ob(std::make_shared<fcl::Boxd>(0.2, 0.2, 0.2), X_WB);
    fcl::DistanceRequestd request;
    request.enable_nearest_points = true;
    request.gjk_solver_type = fcl::GST_LIBCCD;
    request.distance_tolerance = 1e-9;
    fcl::DistanceResultd result;
    fcl::distance(&oc, &ob, request, result);
    const DistanceResult d = s.distance(c, b);
    EXPECT_EQ(d.distance_m, result.min_distance) << "tilt " << tilt;
    EXPECT_EQ(d.p_W_a, result.nearest_points[0]) << "tilt " << tilt;
    if (tilt == 0.3) {
      EXPECT_GT(std::abs(d.distance_m - untilted), 1e-3);
    }
  }
}

TEST(UprightPrismScene, RobotFootprintUsesTheClosedForm) {
  // A square footprint (+-0.2) turned 30 deg at (1, 0) and a post r 0.1 at (1.6, 0.1), both
  // spanning the same heights. In the robot's frame the post's center is at
  // (0.6 cos 30 + 0.1 sin 30, -0.6 sin 30 + 0.1 cos 30) = (0.569615, -0.213397): beyond the
  // corner (0.2, -0.2), so the distance is hypot(0.369615, 0.013397) - 0.1 = 0.269858.
  CollisionScene s;
  const RobotModel model =
      RobotModel::planarFootprint("sq", Footprint{0, {{-0.2, -0.2}, {0.2, -0.2}, {0.2, 0.2}, {-0.2, 0.2}}}, 1.0);
  const RobotId r = s.addRobot(model);
  const BodyId base = s.robotBodies(r)[0];
  const BodyId post = s.addBody("post", BodyKind::Static, {{Cylinder{0.1, 4.0}, Isometry3d::Identity()}}, at(1.6, 0.1, 0));
  s.setRobotConfiguration(r, Eigen::Vector3d(1.0, 0.0, M_PI / 6));
  const double c = std::cos(M_PI / 6), sn = std::sin(M_PI / 6);
  const Vector2d center(0.6 * c + 0.1 * sn, -0.6 * sn + 0.1 * c);
  const double expected = (center - Vector2d(0.2, -0.2)).norm() - 0.1;
  EXPECT_NEAR(expected, 0.269858, 1e-6);
  const DistanceResult d = s.distance(base, post);
  EXPECT_NEAR(d.distance_m, expected, 1e-12);
  // The witness on the robot is its corner (0.2, -0.2) in the world.
  const Vector2d corner = Vector2d(1, 0) + Eigen::Rotation2Dd(M_PI / 6) * Vector2d(0.2, -0.2);
  EXPECT_NEAR((d.p_W_a.head<2>() - corner).norm(), 0.0, 1e-12);
  // Driven into the post: negative, and the collision checks agree.
  s.setRobotConfiguration(r, Eigen::Vector3d(1.35, 0.0, M_PI / 6));
  EXPECT_LT(s.distance(base, post).distance_m, 0.0);
  EXPECT_EQ(s.findCollisions().size(), 1u);
  EXPECT_TRUE(s.inCollision(base, post));
}

// Boxes turned alike (yaw in multiples of 90 degrees) have parallel edges: several vertices are
// equally deep, and the penetration witnesses must still lie on the bodies (the gradients of the
// smoother's clearance are taken at them). Review finding: the first tied vertex was used, up to
// 0.8 m beyond the other body's edge.
TEST(UprightPrismScene, PenetrationWitnessesOfParallelBoxesLieOnTheBodies) {
  auto outside = [](const Vector3d& p, const Vector3d& c, const Vector3d& h) { return ((p - c).cwiseAbs() - h).maxCoeff(); };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> size(0.1, 1.0), offset(-0.6, 0.6);
  int overlapping = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vector3d ha(size(rng) / 2, size(rng) / 2, 0.5), hb(size(rng) / 2, size(rng) / 2, 0.5);
    const int quarter = trial % 4;
    const Vector3d cb(offset(rng), offset(rng), 0.5 + 0.2 * offset(rng));
    CollisionScene scene;
    const BodyId a = scene.addBody("a", BodyKind::Movable, {{Box{2 * ha}, Isometry3d::Identity()}},
                                   poseFromXyzRpy({0, 0, 0.5}, {0, 0, 0}));
    // A box turned by a quarter turn is the box with its x and y sizes swapped.
    const Vector3d sb = quarter % 2 ? Vector3d(2 * hb.y(), 2 * hb.x(), 2 * hb.z()) : Vector3d(2 * hb);
    const BodyId b = scene.addBody("b", BodyKind::Movable, {{Box{sb}, Isometry3d::Identity()}},
                                   poseFromXyzRpy(cb, {0, 0, quarter * M_PI / 2}));
    const DistanceResult d = scene.distance(a, b);
    if (!(d.distance_m < 0.0)) continue;
    ++overlapping;
    const Vector3d p_a = d.a == a ? d.p_W_a : d.p_W_b, p_b = d.a == a ? d.p_W_b : d.p_W_a;
    ASSERT_LE(outside(p_a, Vector3d(0, 0, 0.5), ha), 1e-9) << "trial " << trial;
    ASSERT_LE(outside(p_b, cb, hb), 1e-9) << "trial " << trial;
    EXPECT_NEAR((p_a - p_b).norm(), -d.distance_m, 1e-9) << "trial " << trial;
  }
  EXPECT_GT(overlapping, 500);
}

}  // namespace
}  // namespace weave::geometry
