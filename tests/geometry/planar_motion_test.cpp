// PlanarMotionPlanner: answers known by construction (gaps that a body does or does not fit), and
// every path found is replayed at 2 mm / 0.004 rad with plain collision checks in a scene built
// here, which must find no collision: the planner's margin makes its coarser checks agree.
#include "weave/geometry/planar_motion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>

#include "weave/geometry/collision_scene.h"

namespace weave::geometry {
namespace {

using Body = std::pair<std::vector<Geometry>, Isometry3d>;
using World = std::vector<Body>;

const Vector2d kFloorMin(0.0, 0.0), kFloorMax(3.0, 2.0);
constexpr double kHeight = 0.5;
constexpr double kWallX = 1.5, kWallThickness = 0.1, kWallHeight = 1.0;

Isometry3d at(double x, double y, double z) {
  Isometry3d X = Isometry3d::Identity();
  X.translation() = Vector3d(x, y, z);
  return X;
}

// An axis-aligned box spanning [x0, x1] x [y0, y1] x [0, height], as one body.
Body boxBody(double x0, double x1, double y0, double y1, double height = kWallHeight) {
  return {{Geometry{Box{{x1 - x0, y1 - y0, height}}, Isometry3d::Identity()}},
          at(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * height)};
}

// The room's wall at x = 1.5 with a gap over [gap_lo, gap_hi] in y.
World wallWithGap(double gap_lo, double gap_hi) {
  const double x0 = kWallX - 0.5 * kWallThickness, x1 = kWallX + 0.5 * kWallThickness;
  return {boxBody(x0, x1, kFloorMin.y(), gap_lo), boxBody(x0, x1, gap_hi, kFloorMax.y())};
}

Footprint disk(double r) {
  Footprint f;
  f.radius_m = r;
  return f;
}

Footprint rectangle(double length, double width) {
  Footprint f;
  f.polygon_m = {{-0.5 * length, -0.5 * width},
                 {0.5 * length, -0.5 * width},
                 {0.5 * length, 0.5 * width},
                 {-0.5 * length, 0.5 * width}};
  return f;
}

std::string str(const PlanarConfig& q) {
  std::ostringstream out;
  out << "(" << q.x() << ", " << q.y() << ", " << q.z() << ")";
  return out.str();
}

// Every fine-resolution state of `path`: 2 mm and 0.004 rad apart at most.
std::vector<PlanarConfig> fineStates(const std::vector<PlanarConfig>& path) {
  std::vector<PlanarConfig> states;
  if (!path.empty()) states.push_back(path.front());
  for (size_t k = 0; k + 1 < path.size(); ++k) {
    const int n = segmentsFor(path[k], path[k + 1], 0.002, 0.004);
    for (int i = 1; i <= n; ++i)
      states.push_back(interpolate(path[k], path[k + 1], static_cast<double>(i) / n));
  }
  return states;
}

struct Carry {
  std::vector<Geometry> geometries;
  Isometry3d X_BO;
};

// The independent validator: a scene of its own with the world, the present bodies, the robot and
// the carried body attached; plain collision checks and floor containment at every fine state.
testing::AssertionResult replayCollisionFree(const World& world, const World& present,
                                             const Footprint& footprint,
                                             const std::optional<Carry>& carried,
                                             const std::vector<PlanarConfig>& path) {
  if (path.size() < 2) return testing::AssertionFailure() << "a path needs two waypoints";
  CollisionScene scene;
  int k = 0;
  for (const World* bodies : {&world, &present})
    for (const auto& [geometries, X_WB] : *bodies)
      scene.addBody("body" + std::to_string(k++), BodyKind::Static, geometries, X_WB);
  const RobotId robot = scene.addRobot(RobotModel::planarFootprint("robot", footprint, kHeight));
  std::vector<BodyId> moving = scene.robotBodies(robot);
  if (carried) {
    const BodyId c =
        scene.addBody("carried", BodyKind::Movable, carried->geometries, carried->X_BO);
    scene.attach(c, robot, 0);  // the robot is at the origin: X_LB = X_BO
    moving.push_back(c);
  }
  for (const PlanarConfig& q : fineStates(path)) {
    scene.setRobotConfiguration(robot, q);
    if (!scene.findCollisions().empty())
      return testing::AssertionFailure() << "collision at " << str(q);
    for (BodyId b : moving) {
      const Aabb box = scene.bodyBounds(b);
      if (box.min_m.x() < kFloorMin.x() || box.min_m.y() < kFloorMin.y() ||
          box.max_m.x() > kFloorMax.x() || box.max_m.y() > kFloorMax.y())
        return testing::AssertionFailure() << "outside the floor at " << str(q);
    }
  }
  return testing::AssertionSuccess();
}

testing::AssertionResult segmentsValid(const PlanarMotionPlanner& planner,
                                       const std::vector<PlanarConfig>& path,
                                       const std::vector<int>& present,
                                       const std::optional<CarriedBody>& carried = std::nullopt) {
  for (size_t k = 0; k + 1 < path.size(); ++k)
    if (!planner.isMotionValid(path[k], path[k + 1], present, carried))
      return testing::AssertionFailure()
             << "segment " << k << " " << str(path[k]) << " -> " << str(path[k + 1]);
  return testing::AssertionSuccess();
}

const char* name(PlanarStatus s) {
  switch (s) {
    case PlanarStatus::Found: return "Found";
    case PlanarStatus::Blocked: return "Blocked";
    case PlanarStatus::InvalidStart: return "InvalidStart";
    case PlanarStatus::InvalidGoal: return "InvalidGoal";
    case PlanarStatus::Timeout: return "Timeout";
  }
  return "?";
}

// Figures for the record (never asserted).
void log(const std::string& what, const PlanarResult& r) {
  std::cout << "[ planar   ] " << what << ": " << name(r.status) << ", " << r.path.size()
            << " waypoints, " << r.planner_calls << " planner calls, " << r.planning_time_s * 1e3
            << " ms\n";
}

Clock::time_point later(double seconds = 60.0) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(seconds));
}

PlanarQuery query(const PlanarConfig& start, const PlanarConfig& goal,
                  std::vector<int> present = {},
                  std::optional<CarriedBody> carried = std::nullopt) {
  return PlanarQuery{start, goal, std::move(present), std::move(carried)};
}

// Whether the path's fine states cross x = kWallX; `check` sees both states around each crossing
// of `point(q)`, the point that crosses.
template <class Point, class Check>
bool crossings(const std::vector<PlanarConfig>& path, Point point, Check check) {
  const std::vector<PlanarConfig> states = fineStates(path);
  bool crossed = false;
  for (size_t i = 0; i + 1 < states.size(); ++i) {
    const double a = point(states[i]).x() - kWallX, b = point(states[i + 1]).x() - kWallX;
    if ((a <= 0.0) != (b <= 0.0)) {
      crossed = true;
      check(states[i]);
      check(states[i + 1]);
    }
  }
  return crossed;
}

Vector2d baseOf(const PlanarConfig& q) { return q.head<2>(); }

// --- free functions ---------------------------------------------------------------------------

TEST(PlanarInterpolation, ShorterArcAndExactEndpoints) {
  const PlanarConfig a(0.0, 0.0, 3.0), b(1.0, 2.0, -3.0);
  const PlanarConfig mid = interpolate(a, b, 0.5);
  EXPECT_NEAR(mid.x(), 0.5, 1e-12);
  EXPECT_NEAR(mid.y(), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(mid.z()), M_PI, 1e-12);  // through pi, not through 0
  EXPECT_EQ(interpolate(a, b, 0.0), a);
  EXPECT_EQ(interpolate(a, b, 1.0), b);
}

TEST(PlanarInterpolation, SegmentsAndLength) {
  const PlanarConfig o = PlanarConfig::Zero();
  EXPECT_EQ(segmentsFor(o, o, 0.01, 0.05), 1);
  EXPECT_EQ(segmentsFor(o, PlanarConfig(0.1, 0.0, 0.0), 0.01, 0.05), 10);
  EXPECT_EQ(segmentsFor(o, PlanarConfig(0.0, 0.0, 1.0), 0.01, 0.05), 20);
  EXPECT_EQ(segmentsFor(o, PlanarConfig(0.3, 0.4, 0.1), 0.01, 0.05), 50);
  EXPECT_EQ(segmentsFor(PlanarConfig(0, 0, 3.0), PlanarConfig(0, 0, -3.0), 0.01, 0.05),
            static_cast<int>(std::ceil((2 * M_PI - 6.0) / 0.05)));
  EXPECT_NEAR(pathLength({o, PlanarConfig(3, 4, 0), PlanarConfig(3, 4, 1)}), 5.0, 1e-12);
  EXPECT_NEAR(pathLength({o, PlanarConfig(3, 4, 0), PlanarConfig(3, 4, 1)}, 0.5), 5.5, 1e-12);
}

// --- open room --------------------------------------------------------------------------------

TEST(PlanarMotion, OpenRoomIsOneStraightMotion) {
  PlanarMotionPlanner planner({}, kFloorMin, kFloorMax, disk(0.15), kHeight, {});
  const PlanarConfig start(0.5, 0.5, 0.0), goal(2.5, 1.5, 1.0);
  const PlanarResult r = planner.plan(query(start, goal), later());
  log("open room", r);
  ASSERT_EQ(r.status, PlanarStatus::Found);
  EXPECT_EQ(r.planner_calls, 0);
  ASSERT_EQ(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), start);
  EXPECT_EQ(r.path.back(), goal);
  EXPECT_TRUE(r.blockers.empty());
  EXPECT_TRUE(segmentsValid(planner, r.path, {}));
  EXPECT_TRUE(replayCollisionFree({}, {}, disk(0.15), std::nullopt, r.path));
}

TEST(PlanarMotion, ValidityRespectsFloorAndMargin) {
  PlanarMotionPlanner planner(wallWithGap(0.7, 1.3), kFloorMin, kFloorMax, disk(0.15), kHeight,
                              {});
  EXPECT_TRUE(planner.isValid({0.5, 0.5, 0.0}, {}, std::nullopt));
  EXPECT_FALSE(planner.isValid({0.1, 0.5, 0.0}, {}, std::nullopt));   // sticks out of the floor
  EXPECT_FALSE(planner.isValid({1.3, 0.3, 0.0}, {}, std::nullopt));   // overlaps the wall
  EXPECT_FALSE(planner.isValid({1.3 - 0.0025, 0.3, 0.0}, {}, std::nullopt));  // 2.5 mm: < margin
  EXPECT_TRUE(planner.isValid({1.25, 0.3, 0.0}, {}, std::nullopt));   // 5 cm away
  EXPECT_FALSE(planner.isMotionValid({0.5, 0.3, 0.0}, {2.5, 0.3, 0.0}, {}, std::nullopt));
  EXPECT_TRUE(planner.isMotionValid({0.5, 1.0, 0.0}, {2.5, 1.0, 0.0}, {}, std::nullopt));
}

// --- a wall with a gap ------------------------------------------------------------------------

constexpr double kGapLo = 0.7, kGapHi = 1.3;  // 0.6 m
const PlanarConfig kLeft(0.5, 0.3, 0.0), kRight(2.5, 0.3, 0.0);

TEST(PlanarMotion, ThroughTheGap) {
  const World world = wallWithGap(kGapLo, kGapHi);
  PlanarMotionPlanner planner(world, kFloorMin, kFloorMax, disk(0.15), kHeight, {});
  const PlanarResult r = planner.plan(query(kLeft, kRight), later());
  log("wall with a gap", r);
  ASSERT_EQ(r.status, PlanarStatus::Found);
  EXPECT_GE(r.planner_calls, 1);
  EXPECT_EQ(r.path.front(), kLeft);
  EXPECT_EQ(r.path.back(), kRight);
  EXPECT_TRUE(segmentsValid(planner, r.path, {}));
  EXPECT_TRUE(replayCollisionFree(world, {}, disk(0.15), std::nullopt, r.path));
  // Where the center crosses the wall the disk is within the gap.
  EXPECT_TRUE(crossings(r.path, baseOf, [](const PlanarConfig& q) {
    EXPECT_GE(q.y(), kGapLo + 0.15 - 0.005) << str(q);
    EXPECT_LE(q.y(), kGapHi - 0.15 + 0.005) << str(q);
  }));
}

TEST(PlanarMotion, SameSeedSameQueriesSamePaths) {
  const World world = wallWithGap(kGapLo, kGapHi);
  const std::vector<PlanarQuery> queries = {
      query(kLeft, kRight), query(kRight, {0.4, 1.7, 2.0}), query(kLeft, kRight),
      query({2.6, 1.8, -1.0}, {0.3, 0.2, 0.5})};
  auto run = [&](std::uint32_t seed) {
    PlanarPlannerOptions options;
    options.seed = seed;
    PlanarMotionPlanner planner(world, kFloorMin, kFloorMax, disk(0.15), kHeight, options);
    std::vector<std::vector<PlanarConfig>> paths;
    for (const PlanarQuery& q : queries) {
      const PlanarResult r = planner.plan(q, later());
      EXPECT_EQ(r.status, PlanarStatus::Found);
      EXPECT_TRUE(segmentsValid(planner, r.path, {}));
      paths.push_back(r.path);
    }
    return paths;
  };
  const auto first = run(7);
  const auto second = run(7);  // another instance: OMPL's own RNGs are seeded differently
  ASSERT_EQ(first.size(), second.size());
  for (size_t i = 0; i < first.size(); ++i) {
    ASSERT_EQ(first[i].size(), second[i].size()) << "query " << i;
    for (size_t k = 0; k < first[i].size(); ++k)
      EXPECT_EQ(first[i][k], second[i][k]) << "query " << i << " waypoint " << k;  // bitwise
  }
  const auto other = run(8);  // may differ; must still be valid (checked in run)
  EXPECT_EQ(other.size(), first.size());
}

// --- placement bodies blocking the gap --------------------------------------------------------

class GapBlockers : public testing::Test {
 protected:
  GapBlockers()
      : world(wallWithGap(kGapLo, kGapHi)),
        planner(world, kFloorMin, kFloorMax, disk(0.15), kHeight, {}) {}
  int add(const std::string& name, const Body& body) {
    bodies.push_back(body);
    return planner.addPlacementBody(name, body.first, body.second);
  }
  World presentBodies(const std::vector<int>& ids) const {
    World out;
    for (int id : ids) out.push_back(bodies[id]);
    return out;
  }
  World world;
  PlanarMotionPlanner planner;
  World bodies;  // by placement id
};

TEST_F(GapBlockers, BoxInTheGapIsTheBlocker) {
  const int plug = add("plug", boxBody(1.45, 1.55, kGapLo, kGapHi));
  const int far = add("far", boxBody(2.8, 2.95, 1.8, 1.95, 0.2));
  PlanarResult r = planner.plan(query(kLeft, kRight, {plug}), later());
  log("gap closed by a box", r);
  EXPECT_EQ(r.status, PlanarStatus::Blocked);
  EXPECT_EQ(r.blockers, std::vector<int>{plug});
  EXPECT_TRUE(r.path.empty());
  EXPECT_GE(r.planner_calls, 2);

  r = planner.plan(query(kLeft, kRight, {far, plug}), later());
  log("gap closed by a box, a far body present", r);
  EXPECT_EQ(r.status, PlanarStatus::Blocked);
  EXPECT_EQ(r.blockers, std::vector<int>{plug});

  r = planner.plan(query(kLeft, kRight, {far}), later());
  log("only the far body present", r);
  ASSERT_EQ(r.status, PlanarStatus::Found);
  EXPECT_TRUE(segmentsValid(planner, r.path, {far}));
  EXPECT_TRUE(replayCollisionFree(world, presentBodies({far}), disk(0.15), std::nullopt, r.path));
}

TEST_F(GapBlockers, TwoBoxesBlockOnlyTogether) {
  // Each leaves 0.35 m of the 0.6 m gap (the disk needs 0.3 m plus twice the margin); both
  // leave 0.1 m.
  const int low = add("low", boxBody(1.45, 1.55, kGapLo, 0.95));
  const int high = add("high", boxBody(1.45, 1.55, 1.05, kGapHi));
  for (int alone : {low, high}) {
    const PlanarResult r = planner.plan(query(kLeft, kRight, {alone}), later());
    log("one half-plug", r);
    ASSERT_EQ(r.status, PlanarStatus::Found) << alone;
    EXPECT_TRUE(segmentsValid(planner, r.path, {alone}));
    EXPECT_TRUE(
        replayCollisionFree(world, presentBodies({alone}), disk(0.15), std::nullopt, r.path));
  }
  const PlanarResult r = planner.plan(query(kLeft, kRight, {high, low}), later());
  log("two half-plugs", r);
  EXPECT_EQ(r.status, PlanarStatus::Blocked);
  EXPECT_EQ(r.blockers, (std::vector<int>{low, high}));
}

TEST_F(GapBlockers, PathsAvoidWhatBodiesAlongReports) {
  const int plug = add("plug", boxBody(1.45, 1.55, kGapLo, kGapHi));
  const int far = add("far", boxBody(2.8, 2.95, 1.8, 1.95, 0.2));
  const std::vector<PlanarConfig> through = {kLeft, {1.5, 1.0, 0.0}, kRight};
  EXPECT_EQ(planner.bodiesAlong(through, {plug, far}, std::nullopt), std::vector<int>{plug});
  EXPECT_TRUE(planner.bodiesAlong(through, {far}, std::nullopt).empty());
  std::vector<int> colliding;
  EXPECT_FALSE(planner.isValid({1.5, 1.0, 0.0}, {plug, far}, std::nullopt, &colliding));
  EXPECT_EQ(colliding, std::vector<int>{plug});
  EXPECT_TRUE(planner.isValid({1.5, 1.0, 0.0}, {far}, std::nullopt, &colliding));
  EXPECT_TRUE(colliding.empty());
}

TEST_F(GapBlockers, InvalidStartAndGoal) {
  const int on_goal = add("on_goal", boxBody(2.4, 2.6, 0.2, 0.4, 0.3));
  PlanarResult r = planner.plan(query({1.5, 0.3, 0.0}, kRight), later());  // inside the wall
  EXPECT_EQ(r.status, PlanarStatus::InvalidStart);
  EXPECT_TRUE(r.blockers.empty());
  EXPECT_EQ(r.planner_calls, 0);

  r = planner.plan(query({0.05, 1.0, 0.0}, kRight), later());  // off the floor
  EXPECT_EQ(r.status, PlanarStatus::InvalidStart);

  r = planner.plan(query(kLeft, kRight, {on_goal}), later());
  EXPECT_EQ(r.status, PlanarStatus::InvalidGoal);
  EXPECT_EQ(r.blockers, std::vector<int>{on_goal});

  r = planner.plan(query(kRight, kLeft, {on_goal}), later());
  EXPECT_EQ(r.status, PlanarStatus::InvalidStart);
  EXPECT_EQ(r.blockers, std::vector<int>{on_goal});
}

TEST(PlanarMotion, StaticGapTooNarrowIsBlockedByTheWorld) {
  const World world = wallWithGap(0.85, 1.1);  // 0.25 m < 0.3 m
  PlanarMotionPlanner planner(world, kFloorMin, kFloorMax, disk(0.15), kHeight, {});
  const int far = planner.addPlacementBody("far", boxBody(2.8, 2.95, 1.8, 1.95, 0.2).first,
                                           boxBody(2.8, 2.95, 1.8, 1.95, 0.2).second);
  PlanarResult r = planner.plan(query(kLeft, kRight, {far}), later());
  log("static gap too narrow, a body present", r);
  EXPECT_EQ(r.status, PlanarStatus::Blocked);
  EXPECT_TRUE(r.blockers.empty());
  EXPECT_EQ(r.planner_calls, 2);  // with the body, then without

  r = planner.plan(query(kLeft, kRight), later());
  EXPECT_EQ(r.status, PlanarStatus::Blocked);
  EXPECT_TRUE(r.blockers.empty());
  EXPECT_EQ(r.planner_calls, 1);
}

TEST(PlanarMotion, DeadlineInThePastIsTimeout) {
  PlanarMotionPlanner planner(wallWithGap(kGapLo, kGapHi), kFloorMin, kFloorMax, disk(0.15),
                              kHeight, {});
  const PlanarResult r = planner.plan(query(kLeft, kRight), Clock::now() - std::chrono::seconds(1));
  EXPECT_EQ(r.status, PlanarStatus::Timeout);
  EXPECT_TRUE(r.path.empty());
  EXPECT_EQ(r.planner_calls, 0);
}

TEST_F(GapBlockers, DeadlineDuringTheExplanationIsTimeout) {
  // Blocked needs several full RRTConnect budgets; a millisecond is not enough for one.
  const int plug = add("plug", boxBody(1.45, 1.55, kGapLo, kGapHi));
  const PlanarResult r = planner.plan(query(kLeft, kRight, {plug}), later(0.001));
  EXPECT_EQ(r.status, PlanarStatus::Timeout);
  EXPECT_TRUE(r.path.empty());
  EXPECT_GE(r.planner_calls, 1);
}

TEST_F(GapBlockers, UnknownIdsThrow) {
  EXPECT_THROW(planner.plan(query(kLeft, kRight, {3}), later()), GeometryError);
  EXPECT_THROW(planner.isValid(kLeft, {}, CarriedBody{0, Isometry3d::Identity()}), GeometryError);
  EXPECT_THROW(planner.addPlacementBody("empty", {}, Isometry3d::Identity()), GeometryError);
}

// --- carried bodies ---------------------------------------------------------------------------

// A 0.7 m gap; the carried box sits 0.3 m in front of the base at z = 0.3 (within the wall).
constexpr double kWideGapLo = 0.65, kWideGapHi = 1.35;
const Isometry3d kInFront = at(0.3, 0.0, 0.3);

TEST(PlanarMotionCarrying, SquareBoxWiderThanTheGapIsBlockedByTheWorld) {
  // Any chord through the center of a 0.8 m square is >= 0.8 m: when its center crosses the wall
  // line the box meets the wall.
  const World world = wallWithGap(kWideGapLo, kWideGapHi);
  PlanarMotionPlanner planner(world, kFloorMin, kFloorMax, disk(0.15), kHeight, {});
  const std::vector<Geometry> square = {Geometry{Box{{0.8, 0.8, 0.1}}, Isometry3d::Identity()}};
  const int box = planner.addCarriedBody("square", square);
  const PlanarConfig start(0.6, 1.0, 0.0), goal(2.4, 1.0, M_PI);
  const CarriedBody carried{box, kInFront};
  ASSERT_TRUE(planner.isValid(start, {}, carried));
  ASSERT_TRUE(planner.isValid(goal, {}, carried));
  EXPECT_FALSE(planner.isValid({1.0, 1.0, 0.0}, {}, carried));  // the box reaches into the wall
  EXPECT_TRUE(planner.isValid({1.0, 1.0, 0.0}, {}, std::nullopt));
  EXPECT_FALSE(planner.isValid({2.4, 1.0, 0.0}, {}, carried));  // the box leaves the floor

  PlanarResult r = planner.plan(query(start, goal), later());
  log("carrying nothing", r);
  ASSERT_EQ(r.status, PlanarStatus::Found);
  EXPECT_TRUE(replayCollisionFree(world, {}, disk(0.15), std::nullopt, r.path));

  r = planner.plan(query(start, goal, {}, carried), later());
  log("carrying a 0.8 m square", r);
  EXPECT_EQ(r.status, PlanarStatus::Blocked);
  EXPECT_TRUE(r.blockers.empty());
}

TEST(PlanarMotionCarrying, LongBoxForcesARotation) {
  // 0.1 x 0.8 m: facing the wall it is wider than the 0.7 m gap; the chord through its center
  // along the wall line is min(0.1 / |sin theta|, 0.8 / |cos theta|), so it passes only with
  // |sin theta| >= 1/7. Turned by 90 degrees the robot and box span 0.5 m.
  const World world = wallWithGap(kWideGapLo, kWideGapHi);
  PlanarMotionPlanner planner(world, kFloorMin, kFloorMax, disk(0.15), kHeight, {});
  const std::vector<Geometry> plank = {Geometry{Box{{0.1, 0.8, 0.1}}, Isometry3d::Identity()}};
  const int box = planner.addCarriedBody("plank", plank);
  const PlanarConfig start(0.6, 1.0, 0.0), goal(2.2, 1.0, 0.0);
  const CarriedBody carried{box, kInFront};
  EXPECT_FALSE(planner.isMotionValid(start, goal, {}, carried));
  EXPECT_TRUE(planner.isMotionValid(start, goal, {}, std::nullopt));

  const PlanarResult r = planner.plan(query(start, goal, {}, carried), later());
  log("carrying a 0.8 m plank", r);
  ASSERT_EQ(r.status, PlanarStatus::Found);
  EXPECT_EQ(r.path.front(), start);
  EXPECT_EQ(r.path.back(), goal);
  EXPECT_TRUE(segmentsValid(planner, r.path, {}, carried));
  EXPECT_TRUE(replayCollisionFree(world, {}, disk(0.15), Carry{plank, kInFront}, r.path));
  auto box_center = [](const PlanarConfig& q) -> Vector2d {
    return q.head<2>() + Eigen::Rotation2Dd(q.z()) * Vector2d(0.3, 0.0);
  };
  EXPECT_TRUE(crossings(r.path, box_center, [](const PlanarConfig& q) {
    EXPECT_GE(std::abs(std::sin(q.z())), 0.13) << str(q);
  }));
}

// --- polygon footprint ------------------------------------------------------------------------

TEST(PlanarMotion, RectangleTurnsToPassANarrowGap) {
  // 0.6 x 0.3 m through 0.45 m, starting and ending broadside (theta = pi/2). The chord through
  // the center along the wall line is min(0.6 / |sin theta|, 0.3 / |cos theta|): it fits only
  // with |cos theta| >= 2/3.
  const World world = wallWithGap(0.775, 1.225);
  const Footprint footprint = rectangle(0.6, 0.3);
  PlanarMotionPlanner planner(world, kFloorMin, kFloorMax, footprint, kHeight, {});
  const PlanarConfig start(0.6, 1.0, M_PI / 2), goal(2.4, 1.0, M_PI / 2);
  const PlanarResult r = planner.plan(query(start, goal), later());
  log("rectangle through a 0.45 m gap", r);
  ASSERT_EQ(r.status, PlanarStatus::Found);
  EXPECT_TRUE(segmentsValid(planner, r.path, {}));
  EXPECT_TRUE(replayCollisionFree(world, {}, footprint, std::nullopt, r.path));
  EXPECT_TRUE(crossings(r.path, baseOf, [](const PlanarConfig& q) {
    EXPECT_GE(std::abs(std::cos(q.z())), 0.65) << str(q);
  }));
}

}  // namespace
}  // namespace weave::geometry
