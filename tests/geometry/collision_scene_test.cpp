// CollisionScene: distances, collisions, allowed pairs, robots and attachments.
// Expected values are worked out by hand in the comments.
#include "weave/geometry/collision_scene.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include "weave/geometry/pose.h"
#include "weave/geometry/robot_model.h"
#include "weave/geometry/shape.h"

namespace weave::geometry {
namespace {

Isometry3d at(double x, double y, double z) { return poseFromXyzRpy({x, y, z}, {0, 0, 0}); }

std::vector<Geometry> one(const Shape& s, const Isometry3d& X_BG = Isometry3d::Identity()) {
  return {Geometry{s, X_BG}};
}

Shape cube(double a) { return Box{Vector3d::Constant(a)}; }

void expectVec(const Vector3d& actual, const Vector3d& expected, double tol) {
  EXPECT_NEAR(actual.x(), expected.x(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.y(), expected.y(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.z(), expected.z(), tol) << "actual " << actual.transpose();
}

std::set<std::pair<BodyId, BodyId>> asSet(const std::vector<CollisionPair>& pairs) {
  std::set<std::pair<BodyId, BodyId>> s;
  for (const auto& p : pairs) s.emplace(p.a, p.b);
  return s;
}

bool contains(const std::vector<CollisionPair>& pairs, BodyId a, BodyId b) {
  return asSet(pairs).count({std::min(a, b), std::max(a, b)}) > 0;
}

// A unit cube written as OBJ and loaded with a scale: a mesh body for the mesh code paths.
std::shared_ptr<const TriangleMesh> cubeMesh(double a) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("weave_collision_cube_" + std::to_string(::getpid()) + ".obj");
  {
    std::ofstream out(path);
    out << "v -0.5 -0.5 -0.5\nv 0.5 -0.5 -0.5\nv 0.5 0.5 -0.5\nv -0.5 0.5 -0.5\n"
           "v -0.5 -0.5 0.5\nv 0.5 -0.5 0.5\nv 0.5 0.5 0.5\nv -0.5 0.5 0.5\n"
           "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
           "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  }
  auto mesh = loadMesh(path.string(), Vector3d::Constant(a));
  std::filesystem::remove(path);
  return mesh;
}

// --- distances between primitives -----------------------------------------------------------

TEST(CollisionDistance, SphereSphere) {
  // Centers 1 m apart on x, radii 0.2 and 0.3: 1 - 0.2 - 0.3 = 0.5.
  // Witnesses: (0.2, 0, 0) on a, (1 - 0.3, 0, 0) = (0.7, 0, 0) on b.
  CollisionScene s;
  const BodyId a = s.addBody("a", BodyKind::Movable, one(Sphere{0.2}), at(0, 0, 0));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(Sphere{0.3}), at(1, 0, 0));
  const DistanceResult d = s.distance(a, b);
  EXPECT_NEAR(d.distance_m, 0.5, 1e-6);
  EXPECT_EQ(d.a, a);
  EXPECT_EQ(d.b, b);
  expectVec(d.p_W_a, {0.2, 0, 0}, 1e-6);
  expectVec(d.p_W_b, {0.7, 0, 0}, 1e-6);
  EXPECT_FALSE(s.inCollision(a, b));
}

TEST(CollisionDistance, SphereSpherePenetration) {
  // Centers 0.4 apart, radii 0.2 + 0.3 = 0.5: they overlap by 0.5 - 0.4 = 0.1 -> about -0.1.
  // Deepest points: a's surface toward b at (0.2, 0, 0), b's surface toward a at 0.4 - 0.3 = 0.1.
  CollisionScene s;
  const BodyId a = s.addBody("a", BodyKind::Movable, one(Sphere{0.2}), at(0, 0, 0));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(Sphere{0.3}), at(0.4, 0, 0));
  const DistanceResult d = s.distance(a, b);
  EXPECT_NEAR(d.distance_m, -0.1, 1e-3);
  EXPECT_NEAR(d.p_W_a.norm(), 0.2, 1e-3);                          // on a's surface
  EXPECT_NEAR((d.p_W_b - Vector3d(0.4, 0, 0)).norm(), 0.3, 1e-3);  // on b's surface
  expectVec(d.p_W_a, {0.2, 0, 0}, 1e-3);
  expectVec(d.p_W_b, {0.1, 0, 0}, 1e-3);
  EXPECT_TRUE(s.inCollision(a, b));
}

TEST(CollisionDistance, BoxBoxAlongX) {
  // Cube 0.2 at 0 (faces at x = +-0.1) and box 0.4 at x = 1 (faces at 1 +- 0.2):
  // gap 0.8 - 0.1 = 0.7; witnesses on the faces x = 0.1 and x = 0.8.
  CollisionScene s;
  const BodyId a = s.addBody("a", BodyKind::Static, one(cube(0.2)), at(0, 0, 0));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(cube(0.4)), at(1, 0, 0));
  const DistanceResult d = s.distance(a, b);
  EXPECT_NEAR(d.distance_m, 0.7, 1e-6);
  EXPECT_NEAR(d.p_W_a.x(), 0.1, 1e-6);
  EXPECT_NEAR(d.p_W_b.x(), 0.8, 1e-6);
  EXPECT_NEAR((d.p_W_a - d.p_W_b).norm(), 0.7, 1e-6);
}

TEST(CollisionDistance, BoxBoxPenetration) {
  // Two 0.2 cubes, centers 0.15 apart on x: [-0.1, 0.1] and [0.05, 0.25] overlap by 0.05.
  CollisionScene s;
  const BodyId a = s.addBody("a", BodyKind::Movable, one(cube(0.2)), at(0, 0, 0));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(cube(0.2)), at(0.15, 0, 0));
  EXPECT_NEAR(s.distance(a, b).distance_m, -0.05, 1e-3);
}

TEST(CollisionDistance, BoxSphereAtACorner) {
  // Cube 0.2 at 0: corner k = (0.1, 0.1, 0.1). Sphere r 0.1 at c = (0.4, 0.5, 1.3):
  // c - k = (0.3, 0.4, 1.2), |c - k| = sqrt(0.09 + 0.16 + 1.44) = sqrt(1.69) = 1.3, so the
  // nearest box point is the corner and d = 1.3 - 0.1 = 1.2.
  // Witness on the sphere: c - 0.1 * (0.3, 0.4, 1.2) / 1.3.
  CollisionScene s;
  const BodyId box = s.addBody("box", BodyKind::Static, one(cube(0.2)), at(0, 0, 0));
  const BodyId ball = s.addBody("ball", BodyKind::Movable, one(Sphere{0.1}), at(0.4, 0.5, 1.3));
  const DistanceResult d = s.distance(box, ball);
  EXPECT_NEAR(d.distance_m, 1.2, 1e-6);
  expectVec(d.p_W_a, {0.1, 0.1, 0.1}, 1e-6);
  expectVec(d.p_W_b, Vector3d(0.4, 0.5, 1.3) - 0.1 * Vector3d(0.3, 0.4, 1.2) / 1.3, 1e-6);
  // Swapped arguments swap the witnesses.
  const DistanceResult e = s.distance(ball, box);
  EXPECT_NEAR(e.distance_m, 1.2, 1e-6);
  expectVec(e.p_W_b, {0.1, 0.1, 0.1}, 1e-6);
}

TEST(CollisionDistance, CylinderBox) {
  // Upright cylinder r 0.1, length 0.4 at 0 (side at x = 0.1); cube 0.2 at (0.5, 0, 0) (face at
  // x = 0.4): 0.4 - 0.1 = 0.3.
  CollisionScene s;
  const BodyId c = s.addBody("c", BodyKind::Movable, one(Cylinder{0.1, 0.4}), at(0, 0, 0));
  const BodyId b = s.addBody("b", BodyKind::Static, one(cube(0.2)), at(0.5, 0, 0));
  const DistanceResult d = s.distance(c, b);
  EXPECT_NEAR(d.distance_m, 0.3, 1e-5);
  EXPECT_NEAR(d.p_W_a.x(), 0.1, 1e-5);
  EXPECT_NEAR(std::hypot(d.p_W_a.x(), d.p_W_a.y()), 0.1, 1e-5);  // on the cylinder's side
  EXPECT_NEAR(d.p_W_b.x(), 0.4, 1e-5);

  // Lying along x (pitch 90 deg) and moved to (0, 0, 1): its lowest line is z = 1 - 0.1 = 0.9;
  // the cube's top face is z = 0.1 once it sits at (0, 0, 0): 0.9 - 0.1 = 0.8.
  s.setBodyPose(b, at(0, 0, 0));
  s.setBodyPose(c, poseFromXyzRpy({0, 0, 1}, {0, M_PI / 2, 0}));
  EXPECT_NEAR(s.distance(c, b).distance_m, 0.8, 1e-5);
}

TEST(CollisionDistance, BodyWithSeveralGeometriesTakesTheClosest) {
  // Body a: spheres r 0.1 at x = 0 and x = 1 (in a's frame). Sphere b r 0.1 at x = 1.5:
  // nearest is the second: 1.5 - 1 - 0.1 - 0.1 = 0.3.
  CollisionScene s;
  const BodyId a =
      s.addBody("a", BodyKind::Movable, {{Sphere{0.1}, at(0, 0, 0)}, {Sphere{0.1}, at(1, 0, 0)}});
  const BodyId b = s.addBody("b", BodyKind::Movable, one(Sphere{0.1}), at(1.5, 0, 0));
  const DistanceResult d = s.distance(a, b);
  EXPECT_NEAR(d.distance_m, 0.3, 1e-6);
  expectVec(d.p_W_a, {1.1, 0, 0}, 1e-6);
}

TEST(CollisionDistance, MeshSeparatedAndPenetrating) {
  // Mesh cube 0.2 (faces at +-0.1) and sphere r 0.1.
  CollisionScene s;
  const BodyId m = s.addBody("m", BodyKind::Static, one(Mesh{cubeMesh(0.2), "cube"}));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(Sphere{0.1}), at(0.5, 0, 0));
  // Separated: 0.5 - 0.1 - 0.1 = 0.3, witness on the face x = 0.1.
  DistanceResult d = s.distance(m, b);
  EXPECT_NEAR(d.distance_m, 0.3, 1e-6);
  EXPECT_NEAR(d.p_W_a.x(), 0.1, 1e-6);
  EXPECT_NEAR(d.p_W_b.x(), 0.4, 1e-6);
  // Sphere at x = 0.15 reaches x = 0.05: 0.05 past the face x = 0.1 -> about -0.05. FCL gives
  // no signed distance for meshes; the contact-based estimate is approximate.
  s.setBodyPose(b, at(0.15, 0, 0));
  d = s.distance(m, b);
  EXPECT_LT(d.distance_m, 0.0);
  EXPECT_NEAR(d.distance_m, -0.05, 0.02);
  EXPECT_TRUE(s.inCollision(m, b));

  // Two mesh cubes overlapping (centers 0.15 apart, slightly turned): negative. FCL's
  // triangle-level depths are coarse (they can reach a triangle's size, 0.2 here).
  const BodyId m2 =
      s.addBody("m2", BodyKind::Movable, one(Mesh{cubeMesh(0.2), "cube"}), at(0.15, 0, 0.5));
  s.setBodyPose(b, at(5, 0, 0));
  s.setBodyPose(m2, poseFromXyzRpy({0.15, 0.03, 0.02}, {0.05, 0.1, 0.15}));
  d = s.distance(m, m2);
  EXPECT_LT(d.distance_m, 0.0);
  EXPECT_GT(d.distance_m, -0.3);
  // Coplanar faces (FCL gives those contacts no depth): still negative.
  s.setBodyPose(m2, at(0.15, 0, 0));
  EXPECT_LT(s.distance(m, m2).distance_m, 0.0);
  // Apart by 0.3 along z: 0.4 - 0.1 = 0.3 between the faces.
  s.setBodyPose(m2, at(0, 0, 0.5));
  EXPECT_NEAR(s.distance(m, m2).distance_m, 0.3, 1e-6);
}

TEST(CollisionDistance, MeshWitnessPointsInTheWorld) {
  // Mesh cube 0.2 turned 90 deg about z (same cube) at (1, 2, 0): faces at x = 1 +- 0.1.
  // Sphere r 0.1 at (1.6, 2.05, 0.02): nearest face x = 1.1, d = 1.6 - 1.1 - 0.1 = 0.4;
  // witnesses (1.1, 2.05, 0.02) on the mesh and (1.5, 2.05, 0.02) on the sphere.
  CollisionScene s;
  const BodyId m = s.addBody("m", BodyKind::Static, one(Mesh{cubeMesh(0.2), "cube"}),
                             poseFromXyzRpy({1, 2, 0}, {0, 0, M_PI / 2}));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(Sphere{0.1}), at(1.6, 2.05, 0.02));
  DistanceResult d = s.distance(m, b);
  EXPECT_NEAR(d.distance_m, 0.4, 1e-9);
  expectVec(d.p_W_a, {1.1, 2.05, 0.02}, 1e-9);
  expectVec(d.p_W_b, {1.5, 2.05, 0.02}, 1e-9);
  d = s.distance(b, m);  // the other order: witnesses follow the arguments
  EXPECT_NEAR(d.distance_m, 0.4, 1e-9);
  expectVec(d.p_W_a, {1.5, 2.05, 0.02}, 1e-9);
  expectVec(d.p_W_b, {1.1, 2.05, 0.02}, 1e-9);
  // A 0.2 cube (primitive) at (1, 2.6, 0): faces y = 2.1 (mesh) and 2.5 (box), 0.4 apart.
  const BodyId box = s.addBody("box", BodyKind::Movable, one(cube(0.2)), at(1, 2.6, 0));
  for (const auto& [x, y] : {std::pair{m, box}, std::pair{box, m}}) {
    d = s.distance(x, y);
    EXPECT_NEAR(d.distance_m, 0.4, 1e-6);
    const Vector3d on_mesh = x == m ? d.p_W_a : d.p_W_b;
    const Vector3d on_box = x == m ? d.p_W_b : d.p_W_a;
    EXPECT_NEAR(on_mesh.y(), 2.1, 1e-6);
    EXPECT_NEAR(on_box.y(), 2.5, 1e-6);
  }
}

TEST(CollisionDistance, DisabledBodyIsInfinitelyFar) {
  CollisionScene s;
  const BodyId a = s.addBody("a", BodyKind::Movable, one(Sphere{0.2}));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(Sphere{0.3}), at(1, 0, 0));
  s.setEnabled(b, false);
  EXPECT_TRUE(std::isinf(s.distance(a, b).distance_m));
  EXPECT_TRUE(std::isinf(s.minDistance(a).distance_m));
}

TEST(CollisionDistance, MinDistanceSkipsAllowedAndDisabled) {
  // From the sphere at 0 (r 0.1): static c at x = 0.5 (0.3 away), movable d at x = 0.4 (0.2),
  // movable e at x = 0.3 (0.1). e disabled, d allowed -> c at 0.5 - 0.1 - 0.1 = 0.3.
  CollisionScene s;
  const BodyId a = s.addBody("a", BodyKind::Movable, one(Sphere{0.1}));
  const BodyId c = s.addBody("c", BodyKind::Static, one(Sphere{0.1}), at(0.5, 0, 0));
  const BodyId d = s.addBody("d", BodyKind::Movable, one(Sphere{0.1}), at(0, 0.4, 0));
  const BodyId e = s.addBody("e", BodyKind::Movable, one(Sphere{0.1}), at(0, 0, 0.3));
  EXPECT_EQ(s.minDistance(a).b, e);
  EXPECT_NEAR(s.minDistance(a).distance_m, 0.1, 1e-6);
  s.setEnabled(e, false);
  EXPECT_EQ(s.minDistance(a).b, d);
  s.allowCollision(a, d);
  const DistanceResult m = s.minDistance(a);
  EXPECT_EQ(m.a, a);
  EXPECT_EQ(m.b, c);
  EXPECT_NEAR(m.distance_m, 0.3, 1e-6);
  // The explicit query ignores the allowed pair.
  EXPECT_NEAR(s.distance(a, d).distance_m, 0.2, 1e-6);
}

// --- collisions -----------------------------------------------------------------------------

TEST(CollisionFind, OverlappingTouchingSeparated) {
  // 0.2 cubes: the second at x = 0.19 overlaps by 0.01; at 0.2 + 1e-6 they are 1e-6 apart.
  CollisionScene s;
  const BodyId a = s.addBody("a", BodyKind::Movable, one(cube(0.2)));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(cube(0.2)), at(0.19, 0, 0));
  EXPECT_TRUE(s.inCollision(a, b));
  EXPECT_TRUE(s.inCollision());
  ASSERT_EQ(s.findCollisions().size(), 1u);

  s.setBodyPose(b, at(0.2 + 1e-6, 0, 0));
  EXPECT_FALSE(s.inCollision(a, b));
  EXPECT_FALSE(s.inCollision());
  EXPECT_TRUE(s.findCollisions().empty());
  EXPECT_NEAR(s.distance(a, b).distance_m, 1e-6, 1e-9);

  // Exactly touching faces: distance 0 (whether FCL calls it a collision is its own choice).
  s.setBodyPose(b, at(0.2, 0, 0));
  EXPECT_NEAR(s.distance(a, b).distance_m, 0.0, 1e-9);

  // Far apart again, then back to overlapping: the broadphase follows the poses.
  s.setBodyPose(b, at(3, 3, 3));
  EXPECT_TRUE(s.findCollisions().empty());
  s.setBodyPose(b, at(0, 0, 0.1));
  EXPECT_EQ(s.findCollisions().size(), 1u);
}

TEST(CollisionFind, StaticStaticNeverReported) {
  CollisionScene s;
  const BodyId a = s.addBody("table", BodyKind::Static, one(cube(1.0)));
  const BodyId b = s.addBody("shelf", BodyKind::Static, one(cube(1.0)), at(0.5, 0, 0));
  EXPECT_TRUE(s.isCollisionAllowed(a, b));
  EXPECT_TRUE(s.findCollisions().empty());
  EXPECT_TRUE(s.findCollisions(a).empty());
  EXPECT_FALSE(s.inCollision());
  // The explicit pair query is geometric: they do overlap.
  EXPECT_TRUE(s.inCollision(a, b));
}

TEST(CollisionFind, AllowCollisionSuppresses) {
  CollisionScene s;
  const BodyId table = s.addBody("table", BodyKind::Static, one(cube(1.0)));
  const BodyId cup = s.addBody("cup", BodyKind::Movable, one(Cylinder{0.05, 0.1}), at(0, 0, 0.5));
  ASSERT_EQ(s.findCollisions().size(), 1u);
  EXPECT_FALSE(s.isCollisionAllowed(table, cup));
  s.allowCollision(cup, table);
  EXPECT_TRUE(s.isCollisionAllowed(table, cup));
  EXPECT_TRUE(s.findCollisions().empty());
  EXPECT_TRUE(s.findCollisions(cup).empty());
  s.allowCollision(table, cup, false);
  EXPECT_EQ(s.findCollisions().size(), 1u);
}

TEST(CollisionFind, DisabledBodyIgnored) {
  CollisionScene s;
  const BodyId a = s.addBody("a", BodyKind::Movable, one(cube(0.2)));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(cube(0.2)), at(0.1, 0, 0));
  s.setEnabled(b, false);
  EXPECT_FALSE(s.isEnabled(b));
  EXPECT_TRUE(s.findCollisions().empty());
  EXPECT_TRUE(s.findCollisions(a).empty());
  EXPECT_TRUE(s.findCollisions(b).empty());
  EXPECT_FALSE(s.inCollision(a, b));
  s.setEnabled(b, true);
  EXPECT_EQ(s.findCollisions().size(), 1u);
}

TEST(CollisionFind, EachPairOnceSortedAndCapped) {
  // a and b have two overlapping geometries each: still one pair. c overlaps a; d is alone.
  CollisionScene s;
  const BodyId d = s.addBody("d", BodyKind::Movable, one(Sphere{0.1}), at(10, 0, 0));
  const BodyId b =
      s.addBody("b", BodyKind::Movable, {{cube(0.2), at(0, 0, 0)}, {cube(0.2), at(0, 0, 0.3)}});
  const BodyId a =
      s.addBody("a", BodyKind::Movable, {{Sphere{0.1}, at(0, 0, 0)}, {Sphere{0.1}, at(0, 0, 0.3)}});
  const BodyId c = s.addBody("c", BodyKind::Static, one(cube(0.2)), at(0.15, 0, 0.3));
  const auto pairs = s.findCollisions();
  // b-a, b-c, a-c; ids d=0, b=1, a=2, c=3 -> (1,2), (1,3), (2,3).
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].a, b);
  EXPECT_EQ(pairs[0].b, a);
  EXPECT_EQ(pairs[1].a, b);
  EXPECT_EQ(pairs[1].b, c);
  EXPECT_EQ(pairs[2].a, a);
  EXPECT_EQ(pairs[2].b, c);
  for (const auto& p : pairs) EXPECT_LT(p.a, p.b);
  EXPECT_EQ(s.findCollisions(size_t{2}).size(), 2u);  // max_pairs (an int would be a BodyId)
  EXPECT_TRUE(s.findCollisions(size_t{0}).empty());
  const auto of_a = s.findCollisions(a);
  EXPECT_EQ(of_a.size(), 2u);
  EXPECT_TRUE(contains(of_a, a, b));
  EXPECT_TRUE(contains(of_a, a, c));
  EXPECT_TRUE(s.findCollisions(d).empty());
}

TEST(CollisionFind, BroadphaseMatchesBruteForce) {
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> pos(0.0, 1.2), size(0.05, 0.4), angle(-M_PI, M_PI);
  std::uniform_int_distribution<int> kind(0, 9);
  const auto mesh = cubeMesh(0.25);
  CollisionScene s;
  const int n = 30;
  for (int i = 0; i < n; ++i) {
    // Mostly boxes and spheres, some cylinders, L prisms and mesh cubes.
    const int k = kind(rng);
    const double a = size(rng);
    const Shape shape =
        k < 4   ? Shape(Box{{size(rng), size(rng), a}})
        : k < 7 ? Shape(Sphere{0.5 * a})
        : k < 8 ? Shape(Cylinder{0.5 * a, size(rng)})
        : k < 9 ? Shape(Prism{{{0, 0}, {a, 0}, {a, a / 2}, {a / 2, a / 2}, {a / 2, a}, {0, a}},
                              size(rng)})
                : Shape(Mesh{mesh, "cube"});
    const BodyKind kind = i % 4 == 0 ? BodyKind::Static : BodyKind::Movable;
    s.addBody("body" + std::to_string(i), kind, one(shape),
              poseFromXyzRpy({pos(rng), pos(rng), pos(rng)}, {angle(rng), angle(rng), angle(rng)}));
  }
  s.setEnabled(7, false);
  s.allowCollision(1, 2);
  s.allowCollision(3, 5);

  auto brute = [&] {
    std::set<std::pair<BodyId, BodyId>> expected;
    for (BodyId a = 0; a < n; ++a)
      for (BodyId b = a + 1; b < n; ++b)
        if (s.isEnabled(a) && s.isEnabled(b) && !s.isCollisionAllowed(a, b) && s.inCollision(a, b))
          expected.emplace(a, b);
    return expected;
  };
  for (int round = 0; round < 5; ++round) {
    const auto expected = brute();
    EXPECT_GT(expected.size(), 3u) << "the scene should be cluttered";
    EXPECT_EQ(asSet(s.findCollisions()), expected) << "round " << round;
    for (BodyId a = 0; a < n; ++a) {
      std::set<std::pair<BodyId, BodyId>> mine;
      for (const auto& p : expected)
        if (p.first == a || p.second == a) mine.insert(p);
      EXPECT_EQ(asSet(s.findCollisions(a)), mine) << "body " << a;
      // Signed distance and the collision test agree on every pair.
      for (BodyId b = a + 1; b < n; ++b) {
        if (s.isEnabled(a) && s.isEnabled(b)) {
          EXPECT_EQ(s.distance(a, b).distance_m < 0.0, s.inCollision(a, b)) << a << ", " << b;
        }
      }
      // minDistance equals the minimum over the eligible bodies, computed one by one.
      double best = std::numeric_limits<double>::infinity();
      for (BodyId b = 0; b < n; ++b)
        if (b != a && s.isEnabled(a) && s.isEnabled(b) && !s.isCollisionAllowed(a, b))
          best = std::min(best, s.distance(a, b).distance_m);
      const double got = s.minDistance(a).distance_m;
      if (std::isinf(best))
        EXPECT_TRUE(std::isinf(got)) << "body " << a;  // disabled: nothing to measure
      else
        EXPECT_NEAR(got, best, 1e-9) << "body " << a;
    }
    // Move the movable bodies around and check again (the tree must follow).
    for (BodyId b = 0; b < n; ++b)
      if (s.bodyKind(b) == BodyKind::Movable)
        s.setBodyPose(b, poseFromXyzRpy({pos(rng), pos(rng), pos(rng)},
                                        {angle(rng), angle(rng), angle(rng)}));
  }
}

// The broad phase is refitted lazily, just before a collision query (collision_scene.cpp): many
// moves between two queries, a body added while moves are pending, and a body carried by a robot
// must all be seen where they are at the query.
TEST(CollisionFind, BroadphaseFollowsManyMovesBetweenQueries) {
  CollisionScene s;
  const BodyId wall = s.addBody("wall", BodyKind::Static, one(Box{{0.2, 2.0, 1.0}}), at(3, 0, 0.5));
  const BodyId ball = s.addBody("ball", BodyKind::Movable, one(Sphere{0.1}), at(0, 0, 0.5));
  EXPECT_TRUE(s.findCollisions().empty());
  // Far away, back, and finally inside the wall: one query sees the last pose only.
  for (double x : {10.0, -5.0, 1.0, 2.0, 3.05}) s.setBodyPose(ball, at(x, 0, 0.5));
  EXPECT_TRUE(contains(s.findCollisions(), wall, ball));
  EXPECT_EQ(s.findCollisions(ball).size(), 1u);
  // Out again, then a new body added while that move is pending, where the ball was.
  s.setBodyPose(ball, at(0, 0, 0.5));
  const BodyId crate = s.addBody("crate", BodyKind::Movable, one(cube(0.2)), at(3.05, 0.5, 0.5));
  std::set<std::pair<BodyId, BodyId>> expected{{std::min(wall, crate), std::max(wall, crate)}};
  EXPECT_EQ(asSet(s.findCollisions()), expected);
  EXPECT_TRUE(s.findCollisions(ball).empty());
  // A disk robot carrying the ball drives it into the crate: the carried body moves with it.
  const RobotModel model = RobotModel::planarFootprint("bot", Footprint{0.3, {}}, 1.0);
  const RobotId r = s.addRobot(model);
  s.setRobotConfiguration(r, Eigen::Vector3d(-0.45, 0, 0));
  s.attach(ball, r, 0);
  EXPECT_TRUE(s.findCollisions(ball).empty());
  for (double x : {0.5, 1.0, 1.5, 2.0, 2.5}) s.setRobotConfiguration(r, Eigen::Vector3d(x, 0.5, 0));
  // The ball (0.45 ahead of the robot) is now at (2.95, 0.5), inside the crate and the wall.
  const std::vector<CollisionPair> hits = s.findCollisions(ball);
  EXPECT_TRUE(contains(hits, ball, crate));
  EXPECT_TRUE(contains(s.findCollisions(), wall, ball));
}

// --- prisms ---------------------------------------------------------------------------------

// L shape: [0,2] x [0,2] without the notch [1,2] x [1,2]; height 1 (z in +-0.5).
const Prism kLPrism{{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 1.0};

TEST(CollisionPrism, BoxInTheNotchIsFreeBoxInTheArmCollides) {
  CollisionScene s;
  const BodyId l = s.addBody("counter", BodyKind::Static, one(kLPrism));
  // 0.2 cube at (1.5, 1.5): spans [1.4, 1.6]^2, 0.4 from the notch walls x = 1 and y = 1.
  const BodyId box = s.addBody("box", BodyKind::Movable, one(cube(0.2)), at(1.5, 1.5, 0));
  EXPECT_FALSE(s.inCollision(l, box));
  EXPECT_TRUE(s.findCollisions().empty());
  EXPECT_NEAR(s.distance(l, box).distance_m, 0.4, 1e-6);
  // Inside the arm, wholly within the solid (touching no face): collides.
  s.setBodyPose(box, at(0.5, 0.5, 0));
  EXPECT_TRUE(s.inCollision(l, box));
  EXPECT_EQ(s.findCollisions().size(), 1u);
  EXPECT_LT(s.distance(l, box).distance_m, 0.0);
  // Across the notch's wall x = 1: spans [0.95, 1.15] in x.
  s.setBodyPose(box, at(1.05, 1.5, 0));
  EXPECT_TRUE(s.inCollision(l, box));
  // Above the prism (top at z = 0.5, box bottom at 0.6): free, 0.1 away.
  s.setBodyPose(box, at(0.5, 0.5, 0.7));
  EXPECT_FALSE(s.inCollision(l, box));
  EXPECT_NEAR(s.distance(l, box).distance_m, 0.1, 1e-6);
}

TEST(CollisionPrism, ClockwiseConvexPrism) {
  // Clockwise unit square (x, y in [0, 1]), height 0.2; sphere r 0.1 at (0.5, 2, 0):
  // 2 - 1 - 0.1 = 0.9.
  CollisionScene s;
  const BodyId p =
      s.addBody("p", BodyKind::Static, one(Prism{{{0, 0}, {0, 1}, {1, 1}, {1, 0}}, 0.2}));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(Sphere{0.1}), at(0.5, 2, 0));
  EXPECT_NEAR(s.distance(p, b).distance_m, 0.9, 1e-6);
  s.setBodyPose(b, at(0.5, 0.5, 0));
  EXPECT_TRUE(s.inCollision(p, b));
}

TEST(CollisionPrism, ManySidedPrism) {
  // Regular 40-gon of circumradius 1 (more than 32 convex vertices once extruded), height 0.2.
  // Sphere r 0.1 at (2, 0, 0), facing the vertex (1, 0): 2 - 1 - 0.1 = 0.9. Facing the middle of
  // an edge (direction pi/40), at distance 2: 2 - cos(pi/40) - 0.1 = 2 - 0.9969173 - 0.1 =
  // 0.9030827.
  std::vector<Vector2d> polygon;
  for (int k = 0; k < 40; ++k)
    polygon.emplace_back(std::cos(2 * M_PI * k / 40), std::sin(2 * M_PI * k / 40));
  CollisionScene s;
  const BodyId p = s.addBody("disk", BodyKind::Static, one(Prism{polygon, 0.2}));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(Sphere{0.1}), at(2, 0, 0));
  EXPECT_NEAR(s.distance(p, b).distance_m, 0.9, 1e-6);
  s.setBodyPose(b, at(2 * std::cos(M_PI / 40), 2 * std::sin(M_PI / 40), 0));
  EXPECT_NEAR(s.distance(p, b).distance_m, 2 - std::cos(M_PI / 40) - 0.1, 1e-6);
  s.setBodyPose(b, at(0.5, 0.5, 0));
  EXPECT_TRUE(s.inCollision(p, b));
}

// --- errors ---------------------------------------------------------------------------------

TEST(CollisionErrors, BadIdsAndMisuse) {
  CollisionScene s;
  const BodyId a = s.addBody("a", BodyKind::Static, one(cube(0.2)));
  const BodyId b = s.addBody("b", BodyKind::Movable, one(cube(0.2)));
  EXPECT_EQ(s.numBodies(), 2);
  EXPECT_EQ(s.findBody("b"), b);
  EXPECT_EQ(s.findBody("nope"), -1);
  EXPECT_THROW(s.bodyName(2), GeometryError);
  EXPECT_THROW(s.bodyPose(-1), GeometryError);
  EXPECT_THROW(s.setBodyPose(5, Isometry3d::Identity()), GeometryError);
  EXPECT_THROW(s.distance(a, 9), GeometryError);
  EXPECT_THROW(s.findCollisions(BodyId{3}), GeometryError);
  EXPECT_THROW(s.setEnabled(-2, false), GeometryError);
  EXPECT_THROW(s.allowCollision(a, 4), GeometryError);
  EXPECT_THROW(s.robotBodies(0), GeometryError);
  EXPECT_THROW(s.setRobotConfiguration(0, Eigen::VectorXd::Zero(3)), GeometryError);
  EXPECT_THROW(s.addBody("a", BodyKind::Movable, one(cube(0.1))), GeometryError);  // taken
  EXPECT_THROW(s.addBody("r", BodyKind::RobotLink, one(cube(0.1))), GeometryError);
  EXPECT_THROW(s.addBody("neg", BodyKind::Movable, one(Sphere{-1})), GeometryError);
  EXPECT_THROW(s.addBody("flat", BodyKind::Static, one(Prism{{{0, 0}, {1, 0}, {2, 0}}, 1})),
               GeometryError);
  EXPECT_THROW(s.addBody("empty", BodyKind::Static, one(Mesh{nullptr, "none"})), GeometryError);
  EXPECT_EQ(s.numBodies(), 2);  // nothing half-added
  EXPECT_EQ(s.robotOf(a), -1);
  EXPECT_EQ(s.linkOf(a), -1);
}

TEST(CollisionScene, MoveKeepsTheScene) {
  CollisionScene s;
  s.addBody("a", BodyKind::Movable, one(cube(0.2)));
  s.addBody("b", BodyKind::Movable, one(cube(0.2)), at(0.1, 0, 0));
  CollisionScene t(std::move(s));
  EXPECT_EQ(t.findCollisions().size(), 1u);
  CollisionScene u;
  u = std::move(t);
  EXPECT_EQ(u.numBodies(), 2);
  EXPECT_EQ(u.findCollisions().size(), 1u);
  // bodyBounds: cube 0.2 at (0.1, 0, 0) spans [0, 0.2] x [-0.1, 0.1]^2.
  const Aabb bb = u.bodyBounds(1);
  EXPECT_NEAR(bb.min_m.x(), 0.0, 1e-12);
  EXPECT_NEAR(bb.max_m.x(), 0.2, 1e-12);
}

// --- robots ---------------------------------------------------------------------------------

TEST(CollisionRobot, PlanarDiskMovesIntoAndOutOfAnObstacle) {
  // Disk r 0.3, 1 m high; obstacle 0.2 cube at (2, 0, 0.5) (face at x = 1.9).
  CollisionScene s;
  const RobotModel model = RobotModel::planarFootprint("bot", Footprint{0.3, {}}, 1.0);
  const BodyId obstacle = s.addBody("crate", BodyKind::Static, one(cube(0.2)), at(2, 0, 0.5));
  const RobotId r = s.addRobot(model);
  ASSERT_EQ(s.robotBodies(r).size(), 1u);
  const BodyId base = s.robotBodies(r)[0];
  EXPECT_EQ(s.bodyName(base), "bot/base");
  EXPECT_EQ(s.findBody("bot/base"), base);
  EXPECT_EQ(s.bodyKind(base), BodyKind::RobotLink);
  EXPECT_EQ(s.robotOf(base), r);
  EXPECT_EQ(s.linkOf(base), 0);
  EXPECT_NE(&s.robotModel(r), &model);  // the scene keeps its own copy
  EXPECT_EQ(s.robotModel(r).name(), "bot");
  EXPECT_EQ(s.robotConfiguration(r).size(), 3);
  // At the origin: 1.9 - 0.3 = 1.6 away.
  EXPECT_TRUE(s.findCollisions().empty());
  EXPECT_NEAR(s.distance(base, obstacle).distance_m, 1.6, 1e-5);
  // At x = 1.8 the disk reaches 2.1 > 1.9.
  s.setRobotConfiguration(r, Eigen::Vector3d(1.8, 0, 0));
  EXPECT_TRUE(contains(s.findCollisions(), base, obstacle));
  EXPECT_EQ(s.robotConfiguration(r), Eigen::Vector3d(1.8, 0, 0));
  // Back out to x = 1.5: 1.9 - 1.8 = 0.1 away.
  s.setRobotConfiguration(r, Eigen::Vector3d(1.5, 0, 0));
  EXPECT_TRUE(s.findCollisions().empty());
  EXPECT_NEAR(s.minDistance(base).distance_m, 0.1, 1e-5);
  EXPECT_THROW(s.setBodyPose(base, Isometry3d::Identity()), GeometryError);
  EXPECT_THROW(s.setRobotConfiguration(r, Eigen::VectorXd::Zero(2)), GeometryError);
}

TEST(CollisionRobot, PlanarPolygonTurnsIntoAnObstacle) {
  // Square footprint +-0.2; obstacle face at x = 1.9 as above.
  // At (1.65, 0, 0) it reaches 1.85: 0.05 away. Turned 45 deg its corner reaches
  // 1.65 + 0.2 * sqrt(2) = 1.65 + 0.2828 = 1.9328 > 1.9: collision.
  CollisionScene s;
  const RobotModel model = RobotModel::planarFootprint(
      "sq", Footprint{0, {{-0.2, -0.2}, {0.2, -0.2}, {0.2, 0.2}, {-0.2, 0.2}}}, 1.0);
  const BodyId obstacle = s.addBody("crate", BodyKind::Static, one(cube(0.2)), at(2, 0, 0.5));
  const RobotId r = s.addRobot(model);
  const BodyId base = s.robotBodies(r)[0];
  s.setRobotConfiguration(r, Eigen::Vector3d(1.65, 0, 0));
  EXPECT_FALSE(s.inCollision());
  EXPECT_NEAR(s.distance(base, obstacle).distance_m, 0.05, 1e-6);
  s.setRobotConfiguration(r, Eigen::Vector3d(1.65, 0, M_PI / 4));
  EXPECT_TRUE(contains(s.findCollisions(), base, obstacle));
}

TEST(CollisionRobot, AttachedBodyMovesWithTheLink) {
  // Disk robot r 0.3 at the origin. Box 0.1 at (0.34, 0, 0.5) spans x in [0.29, 0.39]: it overlaps
  // the disk (x <= 0.3) by 0.01.
  CollisionScene s;
  const RobotId r = s.addRobot(RobotModel::planarFootprint("bot", Footprint{0.3, {}}, 1.0));
  const BodyId base = s.robotBodies(r)[0];
  const BodyId box = s.addBody("box", BodyKind::Movable, one(cube(0.1)), at(0.34, 0, 0.5));
  // Obstacle at (1, 2.5, 0.5), 0.2 cube: y in [2.4, 2.6].
  const BodyId wall = s.addBody("wall", BodyKind::Static, one(cube(0.2)), at(1, 2.5, 0.5));
  EXPECT_TRUE(contains(s.findCollisions(), base, box));

  s.attach(box, r, 0);
  EXPECT_TRUE(s.isAttached(box));
  EXPECT_TRUE(s.isCollisionAllowed(box, base));
  EXPECT_TRUE(s.findCollisions().empty());

  // q = (1, 2, 90 deg): X_LB = translation (0.34, 0, 0.5) (the link was at the identity), so
  // X_WB = [Rz(90), (1, 2, 0)] * (0.34, 0, 0.5) = (1 - 0, 2 + 0.34, 0.5) = (1, 2.34, 0.5),
  // rotated 90 deg about z. Box y in [2.29, 2.39], wall from 2.4: 0.01 apart.
  s.setRobotConfiguration(r, Eigen::Vector3d(1, 2, M_PI / 2));
  expectVec(s.bodyPose(box).translation(), {1, 2.34, 0.5}, 1e-12);
  EXPECT_TRUE(s.bodyPose(box).linear().isApprox(rotationFromRpy({0, 0, M_PI / 2}), 1e-12));
  EXPECT_TRUE(s.findCollisions().empty());
  EXPECT_NEAR(s.distance(box, wall).distance_m, 0.01, 1e-6);
  // 0.05 further in y: the box spans y in [2.34, 2.44], 0.04 into the wall; the disk reaches
  // 2.05 + 0.3 = 2.35, clear of it.
  s.setRobotConfiguration(r, Eigen::Vector3d(1, 2.05, M_PI / 2));
  EXPECT_TRUE(contains(s.findCollisions(), box, wall));
  EXPECT_FALSE(contains(s.findCollisions(), box, base));

  // Detach, then move the robot away: the box stays where it was.
  s.setRobotConfiguration(r, Eigen::Vector3d(1, 2, M_PI / 2));
  s.detach(box);
  EXPECT_FALSE(s.isAttached(box));
  // Still overlapping the disk by 0.01, and no longer allowed.
  EXPECT_TRUE(contains(s.findCollisions(), base, box));
  s.setRobotConfiguration(r, Eigen::Vector3d(5, 5, 0));
  expectVec(s.bodyPose(box).translation(), {1, 2.34, 0.5}, 1e-12);
  EXPECT_TRUE(s.findCollisions().empty());
}

TEST(CollisionRobot, SetBodyPoseOfAnAttachedBodyMovesItOnTheLink) {
  // Attached at the identity robot pose with X_LB = (0.5, 0, 0.5); setBodyPose to (0.6, 0, 0.5)
  // makes X_LB = (0.6, 0, 0.5). Robot then at (1, 0, 0): the box goes to (1.6, 0, 0.5).
  CollisionScene s;
  const RobotId r = s.addRobot(RobotModel::planarFootprint("bot", Footprint{0.3, {}}, 1.0));
  const BodyId box = s.addBody("box", BodyKind::Movable, one(cube(0.1)), at(0.5, 0, 0.5));
  s.attach(box, r, 0);
  s.setBodyPose(box, at(0.6, 0, 0.5));
  s.setRobotConfiguration(r, Eigen::Vector3d(1, 0, 0));
  expectVec(s.bodyPose(box).translation(), {1.6, 0, 0.5}, 1e-12);
}

TEST(CollisionRobot, AttachMisuse) {
  CollisionScene s;
  const RobotId r = s.addRobot(RobotModel::planarFootprint("bot", Footprint{0.3, {}}, 1.0));
  const BodyId table = s.addBody("table", BodyKind::Static, one(cube(0.2)), at(3, 0, 0));
  const BodyId box = s.addBody("box", BodyKind::Movable, one(cube(0.1)), at(3, 0, 1));
  EXPECT_THROW(s.attach(table, r, 0), GeometryError);
  EXPECT_THROW(s.attach(s.robotBodies(r)[0], r, 0), GeometryError);
  EXPECT_THROW(s.attach(box, r, 1), GeometryError);  // the robot has one link
  EXPECT_THROW(s.attach(box, 1, 0), GeometryError);  // no robot 1
  EXPECT_THROW(s.addRobot(RobotModel::planarFootprint("bot", Footprint{0.3, {}}, 1.0)),
               GeometryError);  // "bot/base" taken
}

std::string pandaUrdf() {
  return std::string(WEAVE_SOURCE_DIR) + "/examples/robots/franka_panda/panda.urdf";
}

TEST(CollisionRobot, PandaNeutralHasNoSelfCollision) {
  CollisionScene s;
  const RobotModel panda =
      RobotModel::fromUrdfFile(pandaUrdf(), BaseType::Fixed, Isometry3d::Identity());
  const RobotId r = s.addRobot(panda);
  EXPECT_GE(s.robotBodies(r).size(), 9u);  // link0..7, hand, two fingers
  EXPECT_GE(s.findBody("panda/panda_hand"), 0);
  const auto pairs = s.findCollisions();
  for (const auto& p : pairs)
    ADD_FAILURE() << s.bodyName(p.a) << " collides with " << s.bodyName(p.b);
  EXPECT_TRUE(pairs.empty());
  // Links far apart on the arm are not allowed pairs, and are apart: positive distance.
  const BodyId link0 = s.findBody("panda/panda_link0");
  const BodyId hand = s.findBody("panda/panda_hand");
  EXPECT_FALSE(s.isCollisionAllowed(link0, hand));
  EXPECT_GT(s.distance(link0, hand).distance_m, 0.05);
  // Adjacent links are allowed.
  EXPECT_TRUE(
      s.isCollisionAllowed(s.findBody("panda/panda_link3"), s.findBody("panda/panda_link4")));
}

// bodyPoseWith: where setRobotConfiguration would place a link, a held box and a static body,
// exactly, without moving anything.
TEST(CollisionRobot, BodyPoseWithIsWhereTheConfigurationPlacesIt) {
  CollisionScene s;
  const RobotModel panda = RobotModel::fromUrdfFile(pandaUrdf(), BaseType::Fixed, Isometry3d::Identity());
  const RobotId r = s.addRobot(panda);
  const int hand = panda.linkIndex("panda_hand");
  const Isometry3d X_WH = panda.forwardKinematics(s.robotConfiguration(r))[hand];
  const BodyId box = s.addBody("box", BodyKind::Movable, one(cube(0.04)), X_WH * at(0, 0, 0.1));
  s.attach(box, r, hand);
  const BodyId table = s.addBody("table", BodyKind::Static, one(cube(0.5)), at(0.5, 0, -0.3));
  const BodyId link4 = s.findBody("panda/panda_link4");
  Eigen::VectorXd q = panda.neutralConfiguration();
  q[0] += 0.4;
  q[3] -= 0.5;
  const std::vector<Isometry3d> X_WL = panda.forwardKinematics(q);
  const Isometry3d box_before = s.bodyPose(box);
  std::vector<Isometry3d> with;
  for (BodyId b : {link4, box, table}) with.push_back(s.bodyPoseWith(b, r, X_WL));
  EXPECT_TRUE(s.bodyPose(box).isApprox(box_before, 0.0)) << "nothing moves";
  s.setRobotConfiguration(r, q);
  EXPECT_EQ(with[0].matrix(), s.bodyPose(link4).matrix());
  EXPECT_EQ(with[1].matrix(), s.bodyPose(box).matrix());
  EXPECT_EQ(with[2].matrix(), s.bodyPose(table).matrix());
  EXPECT_FALSE(with[1].isApprox(box_before, 1e-3));
  EXPECT_THROW(s.bodyPoseWith(box, r, {}), GeometryError);
}

TEST(CollisionRobot, PandaBoxAtTheHand) {
  CollisionScene s;
  const RobotModel panda =
      RobotModel::fromUrdfFile(pandaUrdf(), BaseType::Fixed, Isometry3d::Identity());
  const RobotId r = s.addRobot(panda);
  const int hand_link = panda.linkIndex("panda_hand");
  ASSERT_GE(hand_link, 0);
  const BodyId hand = s.findBody("panda/panda_hand");
  ASSERT_GE(hand, 0);
  // The hand mesh spans x in +-0.032, y in [-0.104, 0.1], z in [-0.026, 0.066] in its frame: a
  // 0.1 cube at (0, 0, 0.02) in the hand frame crosses its x faces.
  const Isometry3d X_WH = panda.forwardKinematics(s.robotConfiguration(r))[hand_link];
  const BodyId box = s.addBody("box", BodyKind::Movable, one(cube(0.1)), X_WH * at(0, 0, 0.02));
  EXPECT_TRUE(contains(s.findCollisions(), hand, box));
  EXPECT_TRUE(contains(s.findCollisions(box), hand, box));
  EXPECT_LT(s.distance(hand, box).distance_m, 0.0);
  // Attached to the hand it is allowed against it; and through the fixed joint the grasp frame
  // (no geometry) holds it the same way.
  s.attach(box, r, panda.linkIndex("panda_grasptarget"));
  EXPECT_TRUE(s.isCollisionAllowed(box, hand));
  EXPECT_FALSE(contains(s.findCollisions(), hand, box));
  s.detach(box);
  // Moved 1 m up it is clear of everything.
  s.setBodyPose(box, at(0, 0, 1) * X_WH);
  EXPECT_TRUE(s.findCollisions(box).empty());
  EXPECT_GT(s.minDistance(box).distance_m, 0.3);
}

}  // namespace
}  // namespace weave::geometry
