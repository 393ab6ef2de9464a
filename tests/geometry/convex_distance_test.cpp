// weave's GJK distance (geometry/src/convex_distance.h) against FCL's (libccd GJK) run on the
// same shapes: the Panda's link hulls, boxes, spheres and cylinders in random, tilted poses.
// Separated pairs must agree in distance, the witness points must lie on their shapes and be the
// distance apart; pairs GJK calls touching or overlapping must be within the tolerance of
// touching or colliding for FCL. Random cases are seeded.
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../../geometry/src/convex_distance.h"
#include "weave/geometry/collision_scene.h"
#include "weave/geometry/pose.h"
#include "weave/geometry/shape.h"

namespace weave::geometry {
namespace {

const std::string kPandaMeshes = WEAVE_SOURCE_DIR "/examples/robots/franka_panda/meshes/collision/";

struct TestShape {
  std::string name;
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  // Largest signed distance of a local point to the shape's bounding planes (0 on the surface).
  std::vector<std::pair<Vector3d, double>> planes;  // polytopes: n, offset (n . p <= offset)
  double radius_m = 0.0, half_length_m = 0.0;        // spheres, cylinders
  Vector3d half_m = Vector3d::Zero();                // boxes
};

double surfaceResidual(const TestShape& s, const Vector3d& p) {
  switch (s.geometry->getNodeType()) {
    case fcl::GEOM_BOX: return (p.cwiseAbs() - s.half_m).maxCoeff();
    case fcl::GEOM_SPHERE: return p.norm() - s.radius_m;
    case fcl::GEOM_CYLINDER: return std::max(std::hypot(p.x(), p.y()) - s.radius_m, std::abs(p.z()) - s.half_length_m);
    default: {
      double r = -std::numeric_limits<double>::infinity();
      for (const auto& [n, offset] : s.planes) r = std::max(r, n.dot(p) - offset);
      return r;
    }
  }
}

TestShape hullOf(const std::string& file) {
  const MeshHull h = convexHullOf(*loadMesh(kPandaMeshes + file));
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(h.hull.vertices_m.begin(), h.hull.vertices_m.end());
  auto faces = std::make_shared<std::vector<int>>();
  TestShape s;
  s.name = file;
  for (const auto& t : h.hull.triangles) {
    faces->insert(faces->end(), {3, t[0], t[1], t[2]});
    const Vector3d &a = h.hull.vertices_m[t[0]], &b = h.hull.vertices_m[t[1]], &c = h.hull.vertices_m[t[2]];
    const Vector3d n = (b - a).cross(c - a);
    if (n.norm() > 1e-12) s.planes.emplace_back(n.normalized(), n.normalized().dot(a));
  }
  s.geometry = std::make_shared<gjk::SupportConvex>(vertices, static_cast<int>(h.hull.triangles.size()), faces);
  return s;
}

std::vector<TestShape> shapes() {
  std::vector<TestShape> out;
  for (const char* f : {"link1.obj", "link4.obj", "link6.obj", "link7.obj", "hand.obj", "finger.obj"})
    out.push_back(hullOf(f));
  TestShape box;
  box.name = "box";
  box.half_m = Vector3d(0.1, 0.04, 0.25);
  box.geometry = std::make_shared<fcl::Boxd>(0.2, 0.08, 0.5);
  out.push_back(box);
  TestShape sphere;
  sphere.name = "sphere";
  sphere.radius_m = 0.06;
  sphere.geometry = std::make_shared<fcl::Sphered>(0.06);
  out.push_back(sphere);
  TestShape cylinder;
  cylinder.name = "cylinder";
  cylinder.radius_m = 0.05;
  cylinder.half_length_m = 0.15;
  cylinder.geometry = std::make_shared<fcl::Cylinderd>(0.05, 0.3);
  out.push_back(cylinder);
  return out;
}

Isometry3d randomPose(std::mt19937& rng, double spread_m) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return poseFromXyzRpy({spread_m * u(rng), spread_m * u(rng), spread_m * u(rng)},
                        {M_PI * u(rng), M_PI * u(rng), M_PI * u(rng)});
}

double fclDistance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  fcl::DistanceRequestd request;
  request.enable_nearest_points = true;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  request.distance_tolerance = 1e-9;
  fcl::DistanceResultd result;
  fcl::distance(&a, &b, request, result);
  return result.min_distance;
}

bool fclCollide(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b) {
  fcl::CollisionRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::CollisionResultd result;
  fcl::collide(&a, &b, request, result);
  return result.isCollision();
}

TEST(ConvexDistance, AgreesWithFclOnHullsAndPrimitives) {
  const std::vector<TestShape> all = shapes();
  std::mt19937 rng(2026);
  int separated = 0, close = 0, overlapping = 0;
  for (int k = 0; k < 6000; ++k) {
    const TestShape& sa = all[k % all.size()];
    const TestShape& sb = all[(k / all.size()) % all.size()];
    const Isometry3d X_WA = randomPose(rng, 0.05), X_WB = randomPose(rng, 0.25);
    fcl::CollisionObjectd oa(sa.geometry, X_WA), ob(sb.geometry, X_WB);
    const gjk::ConvexShape ga = gjk::convexShapeOf(oa), gb = gjk::convexShapeOf(ob);
    ASSERT_NE(ga.kind, gjk::ConvexShape::Kind::None) << sa.name;
    ASSERT_NE(gb.kind, gjk::ConvexShape::Kind::None) << sb.name;
    const gjk::ConvexDistance d = gjk::convexDistance(ga, X_WA, gb, X_WB, 1e-9, 1e-9);
    const std::string what = "case " + std::to_string(k) + ": " + sa.name + " / " + sb.name;
    if (!d.separated) {
      ++overlapping;
      EXPECT_TRUE(fclCollide(oa, ob) || fclDistance(oa, ob) < 1e-7) << what;
      continue;
    }
    ++separated;
    if (d.distance_m < 0.01) ++close;
    const double reference = fclDistance(oa, ob);
    // libccd stops at its own tolerance on curved shapes: within 1e-6 there, exact on polytopes.
    EXPECT_NEAR(d.distance_m, reference, 1e-6) << what;
    EXPECT_FALSE(fclCollide(oa, ob)) << what;
    EXPECT_NEAR((d.p_W_a - d.p_W_b).norm(), d.distance_m, 1e-9) << what;
    EXPECT_NEAR(surfaceResidual(sa, X_WA.inverse() * d.p_W_a), 0.0, 1e-7) << what;
    EXPECT_NEAR(surfaceResidual(sb, X_WB.inverse() * d.p_W_b), 0.0, 1e-7) << what;
  }
  EXPECT_GT(separated, 2000);
  EXPECT_GT(close, 50);
  EXPECT_GT(overlapping, 500);
}

// Close to touching, where the smoother's rows live: a pair pushed apart along FCL's witness
// direction to 0.5-5 mm.
TEST(ConvexDistance, AgreesWithFclNearContact) {
  const std::vector<TestShape> all = shapes();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> gap(0.0005, 0.005);
  int tested = 0;
  for (int k = 0; k < 3000; ++k) {
    const TestShape& sa = all[k % all.size()];
    const TestShape& sb = all[(k / all.size()) % all.size()];
    const Isometry3d X_WA = randomPose(rng, 0.05);
    Isometry3d X_WB = randomPose(rng, 0.25);
    fcl::CollisionObjectd oa(sa.geometry, X_WA), ob(sb.geometry, X_WB);
    const gjk::ConvexShape ga = gjk::convexShapeOf(oa), gb = gjk::convexShapeOf(ob);
    const gjk::ConvexDistance far = gjk::convexDistance(ga, X_WA, gb, X_WB, 1e-9, 1e-9);
    if (!far.separated || far.distance_m < 0.01) continue;
    // Translate B towards A to leave a small gap.
    const double g = gap(rng);
    X_WB.translation() -= (far.distance_m - g) * (far.p_W_b - far.p_W_a).normalized();
    ob.setTransform(X_WB);
    const gjk::ConvexDistance d = gjk::convexDistance(ga, X_WA, gb, X_WB, 1e-9, 1e-9);
    const std::string what = "case " + std::to_string(k) + ": " + sa.name + " / " + sb.name;
    ASSERT_TRUE(d.separated) << what;
    EXPECT_LE(d.distance_m, g + 1e-9) << what;  // the old witnesses are still that close
    EXPECT_NEAR(d.distance_m, fclDistance(oa, ob), 1e-6) << what;
    EXPECT_NEAR(surfaceResidual(sa, X_WA.inverse() * d.p_W_a), 0.0, 1e-7) << what;
    EXPECT_NEAR(surfaceResidual(sb, X_WB.inverse() * d.p_W_b), 0.0, 1e-7) << what;
    ++tested;
  }
  EXPECT_GT(tested, 1000);
}

// Nearly parallel faces (a box's hull a small gap above a box, turned by 1e-7 to 1e-3 rad), where
// GJK runs out of floating-point progress: the distance never exceeds the exact distance of
// the hull's nearest vertex to the box (an upper bound of the true one) and is within the tilt's
// reach of the gap (a lower bound); the pair is never called touching at gaps of 0.1 mm and up.
TEST(ConvexDistance, NearlyParallelFacesKeepABound) {
  const Vector3d half(0.1, 0.07, 0.05);
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>();
  for (int i = 0; i < 8; ++i)
    vertices->emplace_back((i & 1) ? half.x() : -half.x(), (i & 2) ? half.y() : -half.y(), (i & 4) ? half.z() : -half.z());
  // The cube's 12 triangles (outward), over the corner indices above.
  const std::vector<std::array<int, 3>> tris = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                                {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& t : tris) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  auto hull = std::make_shared<gjk::SupportConvex>(vertices, static_cast<int>(tris.size()), faces);
  auto box = std::make_shared<fcl::Boxd>(0.3, 0.2, 0.1);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int k = 0; k < 20000; ++k) {
    const double gap = 1e-4 * std::pow(100.0, u(rng)), tilt = 1e-7 * std::pow(1e4, u(rng));
    const Isometry3d X_WB = Isometry3d::Identity();
    const Isometry3d X_WA = poseFromXyzRpy({0.05 * (u(rng) - 0.5), 0.05 * (u(rng) - 0.5), 0.05 + half.z() + gap},
                                           {tilt * (u(rng) - 0.5), tilt * (u(rng) - 0.5), 0.3 * (u(rng) - 0.5)});
    fcl::CollisionObjectd oa(hull, X_WA), ob(box, X_WB);
    const gjk::ConvexDistance d =
        gjk::convexDistance(gjk::convexShapeOf(oa), X_WA, gjk::convexShapeOf(ob), X_WB, 1e-9, 1e-9);
    const std::string what = "case " + std::to_string(k) + ": gap " + std::to_string(gap) + ", tilt " + std::to_string(tilt);
    ASSERT_TRUE(d.separated) << what;
    double upper = std::numeric_limits<double>::infinity();
    for (const auto& v : *vertices) {
      const Vector3d p = X_WA * v;  // the box B is axis-aligned at the origin, half sizes 0.15, 0.1, 0.05
      upper = std::min(upper, (p.cwiseAbs() - Vector3d(0.15, 0.1, 0.05)).cwiseMax(0.0).norm());
    }
    EXPECT_LE(d.distance_m, upper + 1e-9) << what;  // the tolerance: ||v|| may stop that far above
    EXPECT_GE(d.distance_m, gap - 2 * half.norm() * tilt - 1e-9) << what;
  }
}

// The vertices of a polytope or box shape (local frame).
std::vector<Vector3d> cornersOf(const TestShape& s) {
  std::vector<Vector3d> out;
  if (s.geometry->getNodeType() == fcl::GEOM_BOX) {
    for (int i = 0; i < 8; ++i)
      out.emplace_back((i & 1) ? s.half_m.x() : -s.half_m.x(), (i & 2) ? s.half_m.y() : -s.half_m.y(),
                       (i & 4) ? s.half_m.z() : -s.half_m.z());
  } else {
    for (const auto& v : static_cast<const gjk::SupportConvex&>(*s.geometry).getVertices()) out.push_back(v);
  }
  return out;
}

// The convex hull of a shape at two poses, as FCL geometry in the world frame: the hull of both
// vertex sets (polytopes, boxes) or a capsule (a sphere).
std::shared_ptr<fcl::CollisionGeometryd> sweptReference(const TestShape& s, const Isometry3d& X0, const Isometry3d& X1,
                                                        Isometry3d* X_WR) {
  *X_WR = Isometry3d::Identity();
  if (s.geometry->getNodeType() == fcl::GEOM_SPHERE) {
    const Vector3d c0 = X0.translation(), c1 = X1.translation();
    const Vector3d axis = (c1 - c0).normalized();
    Isometry3d X = Isometry3d::Identity();
    X.linear() = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
    X.translation() = 0.5 * (c0 + c1);
    *X_WR = X;
    return std::make_shared<fcl::Capsuled>(s.radius_m, (c1 - c0).norm());
  }
  TriangleMesh points;
  for (const Vector3d& v : cornersOf(s)) points.vertices_m.push_back(X0 * v);
  for (const Vector3d& v : cornersOf(s)) points.vertices_m.push_back(X1 * v);
  points.triangles.push_back({0, 1, 2});  // convexHullOf reads the vertices only
  const MeshHull h = convexHullOf(points);
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(h.hull.vertices_m.begin(), h.hull.vertices_m.end());
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& t : h.hull.triangles) faces->insert(faces->end(), {3, t[0], t[1], t[2]});
  return std::make_shared<gjk::SupportConvex>(vertices, static_cast<int>(h.hull.triangles.size()), faces);
}

// Swept shapes (each the hull of one shape at two poses) against FCL on the hulls built
// explicitly; the witness points split into parts on each pose that lie in the shape there; and
// the split is the distance's derivative: translating pose 1 of A by a small delta changes the
// distance by -weight_a1 n . delta (n from A's witness to B's), to first order.
TEST(ConvexDistance, SweptShapesAgreeWithTheirHullsAndSplitTheWitnesses) {
  std::vector<TestShape> all;
  for (const TestShape& s : shapes())
    if (s.geometry->getNodeType() != fcl::GEOM_CYLINDER) all.push_back(s);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto moved = [&](const Isometry3d& X, double step_m, double turn_rad) {
    return poseFromXyzRpy({step_m * u(rng), step_m * u(rng), step_m * u(rng)},
                          {turn_rad * u(rng), turn_rad * u(rng), turn_rad * u(rng)}) * X;
  };
  int separated = 0, both_poses = 0;
  for (int k = 0; k < 1500; ++k) {
    const TestShape& sa = all[k % all.size()];
    const TestShape& sb = all[(k / all.size()) % all.size()];
    const Isometry3d XA0 = randomPose(rng, 0.05), XB0 = randomPose(rng, 0.3);
    const Isometry3d XA1 = moved(XA0, 0.1, 0.5), XB1 = k % 3 == 0 ? XB0 : moved(XB0, 0.1, 0.5);
    fcl::CollisionObjectd oa(sa.geometry, XA0), ob(sb.geometry, XB0);
    const gjk::ConvexShape ga = gjk::convexShapeOf(oa), gb = gjk::convexShapeOf(ob);
    const gjk::SweptDistance d = gjk::sweptDistance(ga, XA0, XA1, gb, XB0, XB1, 1e-9, 1e-9);
    Isometry3d X_WRa, X_WRb;
    fcl::CollisionObjectd ra(sweptReference(sa, XA0, XA1, &X_WRa), X_WRa), rb(sweptReference(sb, XB0, XB1, &X_WRb), X_WRb);
    const std::string what = "case " + std::to_string(k) + ": " + sa.name + " / " + sb.name;
    if (!d.separated) {
      EXPECT_TRUE(fclCollide(ra, rb) || fclDistance(ra, rb) < 1e-7) << what;
      continue;
    }
    ++separated;
    EXPECT_NEAR(d.distance_m, fclDistance(ra, rb), 1e-6) << what;
    EXPECT_NEAR((d.p_W_a - d.p_W_b).norm(), d.distance_m, 1e-9) << what;
    EXPECT_NEAR(d.weight_a0 + d.weight_a1, 1.0, 1e-12) << what;
    EXPECT_NEAR(d.weight_b0 + d.weight_b1, 1.0, 1e-12) << what;
    EXPECT_LT((d.weight_a0 * d.p_W_a_at[0] + d.weight_a1 * d.p_W_a_at[1] - d.p_W_a).norm(), 1e-9) << what;
    EXPECT_LT((d.weight_b0 * d.p_W_b_at[0] + d.weight_b1 * d.p_W_b_at[1] - d.p_W_b).norm(), 1e-9) << what;
    const std::array<Isometry3d, 2> XA{XA0, XA1}, XB{XB0, XB1};
    for (int pose : {0, 1}) {
      if ((pose ? d.weight_a1 : d.weight_a0) > 1e-9) {
        EXPECT_LE(surfaceResidual(sa, XA[pose].inverse() * d.p_W_a_at[pose]), 1e-7) << what << ", pose " << pose;
      }
      if ((pose ? d.weight_b1 : d.weight_b0) > 1e-9) {
        EXPECT_LE(surfaceResidual(sb, XB[pose].inverse() * d.p_W_b_at[pose]), 1e-7) << what << ", pose " << pose;
      }
    }
    if (d.weight_a0 > 0.1 && d.weight_a1 > 0.1) ++both_poses;
    if (d.distance_m > 0.01) {
      const Vector3d n = (d.p_W_b - d.p_W_a) / d.distance_m;
      const Vector3d delta = 1e-6 * Vector3d(u(rng), u(rng), u(rng));
      Isometry3d XA1_moved = XA1;
      XA1_moved.translation() += delta;
      const gjk::SweptDistance e = gjk::sweptDistance(ga, XA0, XA1_moved, gb, XB0, XB1, 1e-12, 1e-9);
      ASSERT_TRUE(e.separated) << what;
      EXPECT_NEAR(e.distance_m - d.distance_m, -d.weight_a1 * n.dot(delta), 1e-8) << what;
    }
  }
  EXPECT_GT(separated, 600);
  EXPECT_GT(both_poses, 50);  // witnesses on the hull's sides between the poses, not only on one pose
}

// The hill climb finds the true extreme vertex from any start.
TEST(ConvexDistance, HillClimbFindsTheExtremeVertex) {
  const TestShape s = hullOf("link6.obj");
  const auto& poly = static_cast<const gjk::SupportConvex&>(*s.geometry);
  const std::vector<fcl::Vector3d>& V = poly.getVertices();
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_int_distribution<int> start(0, static_cast<int>(V.size()) - 1);
  for (int k = 0; k < 2000; ++k) {
    const Vector3d dir(n(rng), n(rng), n(rng));
    double best = -std::numeric_limits<double>::infinity();
    for (const auto& v : V) best = std::max(best, dir.dot(v));
    EXPECT_DOUBLE_EQ(dir.dot(V[poly.extremeVertex(dir, start(rng))]), best) << "direction " << k;
  }
}

}  // namespace
}  // namespace weave::geometry
