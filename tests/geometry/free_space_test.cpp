// The exact free space (CGAL) on worlds with known answers: a corridor closed by a box, a window
// the base cannot pass but a small object can, two objects that close a gap only together, a
// placement that splits a room, and areas against the closed-form Minkowski sum.
#include "weave/geometry/free_space.h"

#include <gtest/gtest.h>

#include <cmath>

namespace weave::geometry {
namespace {

using Bound = FreeSpaceBound;

// An axis-aligned rectangle [x0, x1] x [y0, y1].
RoundedPolygon rect(double x0, double y0, double x1, double y1) { return {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, 0.0}; }
RoundedPolygon disk(double r) { return {{Vector2d::Zero()}, r}; }

// A 6 m x 3 m floor, two rooms joined by a corridor y in [1, 1.6] between x = 2 and x = 4.
std::vector<RoundedPolygon> corridorWorld() { return {rect(2, 0, 4, 1.0), rect(2, 1.6, 4, 3)}; }

const Vector3d kLeft(1.0, 1.3, 0.0), kRight(5.0, 1.3, 0.0);

TEST(FreeSpace, CorridorOpenThenClosedByABox) {
  for (Bound bound : {Bound::Inner, Bound::Outer}) {
    FreeSpace fs({0, 0}, {6, 3}, corridorWorld(), {disk(0.15)}, bound);
    EXPECT_EQ(fs.numSlices(), 1);  // a disk about the origin is rotation invariant
    const int box = fs.addMovable("box", {rect(2.9, 0.95, 3.1, 1.65)});
    const int pebble = fs.addMovable("pebble", {rect(2.95, 1.05, 3.05, 1.15)});
    EXPECT_EQ(fs.connectivity(kLeft, kRight, {}), Connectivity::Connected);
    EXPECT_EQ(fs.numComponents({}), 1);
    EXPECT_EQ(fs.connectivity(kLeft, kRight, {box}), Connectivity::Disconnected);
    EXPECT_EQ(fs.numComponents({box}), 2);
    // A pebble leaves 0.45 m of the 0.6 m corridor: the 0.3 m robot passes.
    EXPECT_EQ(fs.connectivity(kLeft, kRight, {pebble}), Connectivity::Connected);
    const auto blockers = fs.singleBlockers(kLeft, kRight, {}, {box, pebble});
    EXPECT_TRUE(blockers.complete);
    EXPECT_EQ(blockers.blockers, std::vector<int>{box});
    EXPECT_EQ(fs.explainDisconnection(kLeft, kRight, {box, pebble}), std::vector<int>{box});
    // A configuration inside the box is not free.
    EXPECT_EQ(fs.connectivity(Vector3d(3.0, 1.3, 0), kRight, {box}), Connectivity::StartBlocked);
    EXPECT_EQ(fs.connectivity(kLeft, Vector3d(3.0, 1.3, 0), {box}), Connectivity::GoalBlocked);
    EXPECT_EQ(fs.component(Vector3d(3.0, 1.3, 0), {box}), -1);
    EXPECT_NE(fs.component(kLeft, {box}), fs.component(kRight, {box}));
  }
}

TEST(FreeSpace, WindowTooNarrowForTheBaseButWideEnoughForAnObject) {
  // A wall at x = 3 with a 0.2 m window (y in [1.4, 1.6]).
  const std::vector<RoundedPolygon> wall{rect(2.95, 0, 3.05, 1.4), rect(2.95, 1.6, 3.05, 3)};
  // The base (0.3 m across) cannot pass: the inner bound proves it, with no movable to blame.
  FreeSpace base({0, 0}, {6, 3}, wall, {disk(0.15)}, Bound::Inner);
  EXPECT_EQ(base.connectivity(kLeft, kRight, {}), Connectivity::Disconnected);
  EXPECT_TRUE(base.explainDisconnection(kLeft, kRight, {}).empty());
  // A 0.1 m box handed through the window at any orientation: the outer bound (the box swept
  // over each orientation slice) proves its region is connected through the gap.
  FreeSpace object({0, 0}, {6, 3}, wall, {rect(-0.05, -0.05, 0.05, 0.05)}, Bound::Outer);
  EXPECT_EQ(object.numSlices(), 16);
  EXPECT_EQ(object.connectivity({1, 1.5, 0.7}, {5, 1.5, -2.0}, {}), Connectivity::Connected);
  // An object as wide as the base does not fit through the window: not even its inner bound.
  FreeSpace big({0, 0}, {6, 3}, wall, {rect(-0.15, -0.15, 0.15, 0.15)}, Bound::Inner);
  EXPECT_EQ(big.connectivity({1, 1.5, 0}, {5, 1.5, 0}, {}), Connectivity::Disconnected);
}

TEST(FreeSpace, TwoObjectsCloseAGapOnlyTogether) {
  FreeSpace fs({0, 0}, {6, 3}, corridorWorld(), {disk(0.15)}, Bound::Inner);
  const int a = fs.addMovable("a", {rect(2.9, 0.95, 3.1, 1.25)});
  const int b = fs.addMovable("b", {rect(2.9, 1.35, 3.1, 1.65)});
  // Each alone leaves 0.35 m; together 0.1 m.
  EXPECT_EQ(fs.connectivity(kLeft, kRight, {a}), Connectivity::Connected);
  EXPECT_EQ(fs.connectivity(kLeft, kRight, {b}), Connectivity::Connected);
  EXPECT_TRUE(fs.singleBlockers(kLeft, kRight, {}, {a, b}).blockers.empty());
  // With everything placed the exact test catches them, and the explanation names both.
  EXPECT_EQ(fs.connectivity(kLeft, kRight, {a, b}), Connectivity::Disconnected);
  EXPECT_EQ(fs.explainDisconnection(kLeft, kRight, {b, a}), (std::vector<int>{a, b}));
  // With one of them placed, the other becomes a single blocker.
  EXPECT_EQ(fs.singleBlockers(kLeft, kRight, {a}, {b}).blockers, std::vector<int>{b});
}

TEST(FreeSpace, PlacementThatSplitsARoomInTwo) {
  FreeSpace fs({0, 0}, {4, 2}, {}, {disk(0.15)}, Bound::Inner);
  const int divider = fs.addMovable("divider", {rect(1.9, -0.1, 2.1, 2.1)});
  const int box = fs.addMovable("box", {rect(0.9, 0.9, 1.1, 1.1)});
  const int near_wall = fs.addMovable("near_wall", {rect(3.0, 0.0, 3.2, 0.2)});
  EXPECT_TRUE(fs.splits(divider, {}));
  EXPECT_FALSE(fs.splits(box, {}));
  EXPECT_FALSE(fs.splits(near_wall, {}));
  EXPECT_EQ(fs.numComponents({divider}), 2);
  // With the divider placed, the box does not split anything further.
  EXPECT_FALSE(fs.splits(box, {divider}));
  // A box closing the last gap next to another one splits.
  const int half = fs.addMovable("half", {rect(1.9, -0.1, 2.1, 1.0)});
  const int other_half = fs.addMovable("other_half", {rect(1.9, 1.1, 2.1, 2.1)});
  EXPECT_FALSE(fs.splits(half, {}));
  EXPECT_TRUE(fs.splits(other_half, {half}));
}

TEST(FreeSpace, AreasBracketTheExactMinkowskiSum) {
  // A 1 m x 1 m obstacle in a 4 m x 4 m room, a disk robot of 0.15 m: the configuration
  // obstacle is the square grown by the disk, 1 + 4 * 0.15 + pi * 0.15^2 m^2, and the floor
  // shrinks to 3.7 m x 3.7 m.
  const double exact = 3.7 * 3.7 - (1 + 4 * 0.15 + M_PI * 0.15 * 0.15);
  FreeSpace inner({0, 0}, {4, 4}, {rect(1.5, 1.5, 2.5, 2.5)}, {disk(0.15)}, Bound::Inner);
  FreeSpace outer({0, 0}, {4, 4}, {rect(1.5, 1.5, 2.5, 2.5)}, {disk(0.15)}, Bound::Outer);
  const double a_in = inner.freeArea(0, {}), a_out = outer.freeArea(0, {});
  EXPECT_GT(a_in, exact);
  EXPECT_LT(a_out, exact);
  EXPECT_NEAR(a_in, exact, 0.01);
  // The circumscribed 16-gon is 1/cos(pi/16) = 1.9 % wider than the disk, also at the floor's edge.
  EXPECT_NEAR(a_out, exact, 0.07);
  // A rectangle robot: the inner bound is a superset at every slice, the outer a subset.
  const std::vector<RoundedPolygon> robot{rect(-0.25, -0.1, 0.25, 0.1)};
  FreeSpace r_in({0, 0}, {4, 4}, {rect(1.5, 1.5, 2.5, 2.5)}, robot, Bound::Inner);
  FreeSpace r_out({0, 0}, {4, 4}, {rect(1.5, 1.5, 2.5, 2.5)}, robot, Bound::Outer);
  for (double theta : {0.0, 0.3, M_PI / 2, 2.0, -1.0}) {
    const double c = std::abs(std::cos(theta)), s = std::abs(std::sin(theta));
    const double w = 0.5 * c + 0.2 * s, h = 0.5 * s + 0.2 * c;  // robot's bounding box at theta
    // Exact free area at theta: floor shrunk by the box, minus square + rotated rectangle sum
    // (the sum of two convex polygons: area 1 + 0.1 + perimeter terms w + h).
    const double at_theta = (4 - w) * (4 - h) - (1 + 0.5 * 0.2 + w + h);
    EXPECT_GT(r_in.freeArea(theta, {}), r_out.freeArea(theta, {}));
    EXPECT_GT(r_in.freeArea(theta, {}), at_theta - 1e-9) << theta;
    EXPECT_LT(r_out.freeArea(theta, {}), at_theta + 1e-9) << theta;
  }
}

TEST(FreeSpace, RectangleRobotTurnsToPassACorridorOnlyInTheOuterBound) {
  // A 0.5 m x 0.2 m robot facing the wall (theta = pi/2) must turn to pass a 0.36 m corridor:
  // the outer bound joins orientation slices where their free spaces overlap.
  const std::vector<RoundedPolygon> world{rect(2, 0, 4, 1.32), rect(2, 1.68, 4, 3)};
  const std::vector<RoundedPolygon> robot{rect(-0.25, -0.1, 0.25, 0.1)};
  FreeSpace outer({0, 0}, {6, 3}, world, robot, Bound::Outer);
  EXPECT_EQ(outer.connectivity({1, 1.5, M_PI / 2}, {5, 1.5, M_PI / 2}, {}), Connectivity::Connected);
  // Turned across the corridor it does not fit in it.
  EXPECT_EQ(outer.component({3, 1.5, M_PI / 2}, {}), -1);
  // A 0.15 m corridor is narrower than the robot's inscribed disk: proven closed.
  const std::vector<RoundedPolygon> narrow{rect(2, 0, 4, 1.425), rect(2, 1.575, 4, 3)};
  FreeSpace inner({0, 0}, {6, 3}, narrow, {robot[0], disk(0.1)}, Bound::Inner);
  EXPECT_EQ(inner.connectivity({1, 1.5, 0}, {5, 1.5, 0}, {}), Connectivity::Disconnected);
}

TEST(FreeSpace, ResultsAreCached) {
  FreeSpace fs({0, 0}, {6, 3}, corridorWorld(), {disk(0.15)}, Bound::Inner);
  const int box = fs.addMovable("box", {rect(2.9, 0.95, 3.1, 1.65)});
  fs.connectivity(kLeft, kRight, {box});
  const int computed = fs.stats().free_space_computations;
  EXPECT_EQ(fs.connectivity(kLeft, kRight, {box, box}), Connectivity::Disconnected);
  EXPECT_EQ(fs.stats().free_space_computations, computed);
  EXPECT_GE(fs.stats().cache_hits, 1);
}

TEST(FreeSpace, BadInputIsAClearError) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const GeometryError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { FreeSpace({0, 0}, {1, 1}, {{{{0, 0}}, -1.0}}, {disk(0.1)}, Bound::Inner); }).find("radius"),
            std::string::npos);
  EXPECT_NE(message([] { FreeSpace({0, 0}, {1, 1}, {{{}, 0.1}}, {disk(0.1)}, Bound::Inner); }).find("no core point"),
            std::string::npos);
  EXPECT_NE(message([] { FreeSpace({1, 1}, {0, 0}, {}, {disk(0.1)}, Bound::Inner); }).find("floor"), std::string::npos);
  FreeSpaceOptions few;
  few.orientation_slices = 2;
  EXPECT_NE(message([&] { FreeSpace({0, 0}, {1, 1}, {}, {rect(0, 0, 0.1, 0.1)}, Bound::Outer, few); }).find("orientation_slices"),
            std::string::npos);
  FreeSpace fs({0, 0}, {6, 3}, corridorWorld(), {disk(0.15)}, Bound::Inner);
  EXPECT_NE(message([&] { fs.connectivity(kLeft, kRight, {7}); }).find("unknown movable 7"), std::string::npos);
  EXPECT_NE(message([&] { fs.explainDisconnection(kLeft, kRight, {}); }).find("different components"), std::string::npos);
}

TEST(FreeSpace, FloorProjections) {
  const Isometry3d X = poseFromXyzRpy({1, 2, 0.5}, {0, 0, M_PI / 4});
  const auto box = floorProjection(Box{{0.2, 0.2, 1.0}}, X, Bound::Inner);
  ASSERT_EQ(box.size(), 1u);
  ASSERT_EQ(box[0].core_m.size(), 4u);
  for (const Vector2d& v : box[0].core_m) EXPECT_NEAR((v - Vector2d(1, 2)).norm(), std::sqrt(0.02), 1e-12);
  const auto cyl = floorProjection(Cylinder{0.1, 0.3}, X, Bound::Inner);
  ASSERT_EQ(cyl.size(), 1u);
  EXPECT_EQ(cyl[0].core_m.size(), 1u);
  EXPECT_DOUBLE_EQ(cyl[0].radius_m, 0.1);
  // A cylinder lying on its side: its axis segment, grown by r outside and by r |cos tilt|=0 inside.
  const auto lying = floorProjection(Cylinder{0.1, 0.4}, poseFromXyzRpy({0, 0, 0.1}, {M_PI / 2, 0, 0}), Bound::Outer);
  ASSERT_EQ(lying[0].core_m.size(), 2u);
  EXPECT_NEAR((lying[0].core_m[0] - lying[0].core_m[1]).norm(), 0.4, 1e-12);
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices_m = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh->triangles = {{0, 1, 2}};
  EXPECT_TRUE(floorProjection(Mesh{mesh, "t"}, Isometry3d::Identity(), Bound::Inner).empty());
  EXPECT_EQ(floorProjection(Mesh{mesh, "t"}, Isometry3d::Identity(), Bound::Outer)[0].core_m.size(), 3u);
  // An L-shaped prism is split into convex pieces; their union keeps the area.
  const Prism L{{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 0.5};
  const auto parts = floorProjection(L, Isometry3d::Identity(), Bound::Inner);
  double area = 0;
  for (const auto& p : parts) area += std::abs(signedArea(p.core_m));
  EXPECT_NEAR(area, 3.0, 1e-12);
  EXPECT_GT(parts.size(), 1u);
  // A rectangle footprint: the polygon and its inscribed disk about the origin.
  Footprint f;
  f.polygon_m = {{-0.3, -0.2}, {0.4, -0.2}, {0.4, 0.2}, {-0.3, 0.2}};
  const auto robot = robotParts(f);
  ASSERT_EQ(robot.size(), 2u);
  EXPECT_NEAR(robot[1].radius_m, 0.2, 1e-12);
}

}  // namespace
}  // namespace weave::geometry
