// Trajectory smoothing (Ipopt) and time parameterization. Scenes are built here from boxes whose
// clearances are known by construction; every smoothed path is checked again independently of
// the smoother: signed distances along it at 2 mm, the end points, and the limits of every timed
// sample.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <cmath>
#include <limits>
#include <random>

#include "../../geometry/src/sparse_ldl.h"
#include "support/clearance_test_util.h"
#include "weave/geometry/collision_scene.h"
#include "weave/geometry/robot_model.h"
#include "weave/geometry/trajectory.h"

namespace weave::geometry {
namespace {

Isometry3d at(double x, double y, double z) {
  Isometry3d X = Isometry3d::Identity();
  X.translation() = Vector3d(x, y, z);
  return X;
}

Eigen::VectorXd xyt(double x, double y, double t) { return Eigen::Vector3d(x, y, t); }

// Adds a static box spanning [x0, x1] x [y0, y1] x [0, 1].
void addBox(CollisionScene& scene, const std::string& name, double x0, double x1, double y0, double y1) {
  scene.addBody(name, BodyKind::Static, {Geometry{Box{{x1 - x0, y1 - y0, 1.0}}, Isometry3d::Identity()}},
                at(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5));
}

// A disk robot of radius 0.2 m (or a 0.4 x 0.3 m box) on a planar base.
RobotModel diskRobot() { return RobotModel::planarFootprint("bot", Footprint{0.2, {}}, 0.5); }
RobotModel boxRobot() {
  return RobotModel::planarFootprint("bot", Footprint{0.0, {{-0.2, -0.15}, {0.2, -0.15}, {0.2, 0.15}, {-0.2, 0.15}}},
                                     0.5);
}

// Smallest signed distance of the moving bodies along the path, sampled every 2 mm (and 0.005
// rad), measured directly with the scene.
double sampledClearance(CollisionScene& scene, RobotId robot, const std::vector<BodyId>& bodies, const Path& path) {
  double c = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::VectorXd d = path[i + 1] - path[i];
    const int n = std::max(1, static_cast<int>(std::ceil(std::max(d.head<2>().norm() / 0.002, std::abs(d[2]) / 0.005))));
    for (int k = 0; k <= n; ++k) {
      scene.setRobotConfiguration(robot, path[i] + d * (static_cast<double>(k) / n));
      for (BodyId b : bodies) c = std::min(c, scene.minDistance(b).distance_m);
    }
  }
  return c;
}

double xyLength(const Path& p) {
  double s = 0;
  for (std::size_t i = 1; i < p.size(); ++i) s += (p[i].head<2>() - p[i - 1].head<2>()).norm();
  return s;
}

SmoothingOptions planarOptions() {
  SmoothingOptions o;
  o.dof_weights = Eigen::Vector3d(1, 1, 0.2);
  o.replay_step = Eigen::Vector3d(0.005, 0.005, 0.02);
  return o;
}

// A passage 0.46 m wide (3 cm on each side of the disk) in a wall at x = 1 .. 1.2.
struct Passage {
  CollisionScene scene;
  RobotModel model = diskRobot();
  RobotId robot;
  Passage() {
    addBox(scene, "wall_low", 1.0, 1.2, -2.0, -0.23);
    addBox(scene, "wall_high", 1.0, 1.2, 0.23, 2.0);
    robot = scene.addRobot(model);
  }
};

TEST(Smoothing, NarrowPassageKeepsItsClearance) {
  Passage p;
  SceneClearance clearance(p.scene, p.robot);
  // A jagged path through the passage, at least 1.5 cm from the walls where it passes them.
  const Path path = {xyt(0.2, -0.6, 0), xyt(0.5, 0.2, 0.5), xyt(0.75, -0.1, 0.2), xyt(0.9, 0.01, 0),
                     xyt(1.3, -0.01, 0.3), xyt(1.6, 0.3, -0.4), xyt(2.0, 0.5, 0)};
  ASSERT_GT(sampledClearance(p.scene, p.robot, p.scene.robotBodies(p.robot), path), 0.015);
  SmoothingOptions o = planarOptions();
  o.margin_m = 0.01;
  const SmoothingResult r = smoothPath(clearance, path, o);
  EXPECT_EQ(r.status, SmoothingStatus::Smoothed) << r.message;
  EXPECT_GT(r.ipopt_iterations, 0);
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_TRUE(r.path.front().isApprox(path.front(), 1e-12));
  EXPECT_TRUE(r.path.back().isApprox(path.back(), 1e-12));
  // The margin holds along the whole path, measured here, not by the smoother.
  const double c = sampledClearance(p.scene, p.robot, p.scene.robotBodies(p.robot), r.path);
  EXPECT_GE(c, o.margin_m - 1e-4);
  EXPECT_GE(r.min_clearance_m, o.margin_m - 1e-4);
  EXPECT_LE(r.min_clearance_m, c + 1e-9);  // certified is a lower bound of the sampled one
  // And it is smoother: shorter than the jagged path.
  EXPECT_LT(xyLength(r.path), 0.85 * xyLength(path));
  // The passage is only 6 cm wider than the robot: it must pass through it, near y = 0.
  for (std::size_t i = 1; i < r.path.size(); ++i)
    if ((r.path[i - 1].x() - 1.1) * (r.path[i].x() - 1.1) <= 0) {
      EXPECT_LT(std::abs(r.path[i].y()), 0.04);
    }
}

// replayPath checks a segment's states coarse to fine; it must still report the first colliding
// segment of the path, find a collision that only states in the middle of a segment have, and
// see a colliding start.
TEST(ReplayPath, ReportsTheFirstCollidingSegment) {
  Passage p;
  SceneClearance clearance(p.scene, p.robot);
  const Eigen::VectorXd step = Eigen::Vector3d(0.005, 0.005, 0.02);
  // Through the passage's middle (3 cm either side): free.
  EXPECT_EQ(replayPath(clearance, {xyt(0.2, 0, 0), xyt(1.5, 0, 0), xyt(2.0, 0.1, 0.3)}, step), -1);
  // Segment 1 crosses wall_high, and so does segment 2.
  EXPECT_EQ(replayPath(clearance, {xyt(0.2, 0, 0), xyt(0.5, 0, 0), xyt(1.5, 0.5, 0), xyt(1.1, 0.6, 0)}, step), 1);
  // Both ends free, the disk reaches 0.27 > 0.23 only while it is in the passage (x 0.8 .. 1.4).
  ASSERT_TRUE(clearance.collisionFree(xyt(0.5, 0, 0)));
  ASSERT_TRUE(clearance.collisionFree(xyt(1.5, 0.1, 0)));
  EXPECT_EQ(replayPath(clearance, {xyt(0.5, 0, 0), xyt(1.5, 0.1, 0)}, step), 0);
  EXPECT_EQ(replayPath(clearance, {xyt(0.2, 0, 0), xyt(0.5, 0, 0), xyt(1.5, 0.1, 0)}, step), 1);
  // A start inside the wall.
  EXPECT_EQ(replayPath(clearance, {xyt(1.1, 0.5, 0), xyt(0.5, 0.5, 0)}, step), 0);
  // A single waypoint: only it is checked.
  EXPECT_EQ(replayPath(clearance, {xyt(0.2, 0, 0)}, step), -1);
}

// weave's sparse LDL^T (the default) and MUMPS factorize the same KKT systems: Ipopt takes the
// same steps with either (up to rounding), on the passage above, all rows from the start and
// with the active set.
TEST(Smoothing, SparseLdlAndMumpsGiveTheSameSolution) {
  Passage p;
  SceneClearance clearance(p.scene, p.robot);
  const Path path = {xyt(0.2, -0.6, 0), xyt(0.5, 0.2, 0.5), xyt(0.75, -0.1, 0.2), xyt(0.9, 0.01, 0),
                     xyt(1.3, -0.01, 0.3), xyt(1.6, 0.3, -0.4), xyt(2.0, 0.5, 0)};
  for (double band : {std::numeric_limits<double>::infinity(), 0.15}) {
    SmoothingOptions o = planarOptions();
    o.margin_m = 0.01;
    o.active_band_m = band;
    ASSERT_EQ(o.kkt_solver, SmoothingOptions::KktSolver::SparseLdl);
    // Debian's Ipopt takes weave's LDL^T (smoothing threads rely on it: MUMPS is not thread-safe).
    ASSERT_EQ(effectiveKktSolver(o.kkt_solver), SmoothingOptions::KktSolver::SparseLdl);
    EXPECT_EQ(effectiveKktSolver(SmoothingOptions::KktSolver::Mumps), SmoothingOptions::KktSolver::Mumps);
    const long before = ldl::ipoptFactorizations();
    const SmoothingResult ldl = smoothPath(clearance, path, o);
    const long by_ldl = ldl::ipoptFactorizations() - before;
    o.kkt_solver = SmoothingOptions::KktSolver::Mumps;
    const SmoothingResult mumps = smoothPath(clearance, path, o);
    EXPECT_GE(by_ldl, ldl.ipopt_iterations) << "Ipopt factorized with SparseLdl at every iteration";
    EXPECT_EQ(ldl::ipoptFactorizations() - before, by_ldl) << "and not at all when MUMPS is chosen";
    ASSERT_EQ(ldl.status, SmoothingStatus::Smoothed) << ldl.message;
    ASSERT_EQ(mumps.status, SmoothingStatus::Smoothed) << mumps.message;
    EXPECT_EQ(ldl.ipopt_iterations, mumps.ipopt_iterations) << "band " << band;
    ASSERT_EQ(ldl.path.size(), mumps.path.size());
    for (std::size_t i = 0; i < ldl.path.size(); ++i)
      // The two factorizations round differently: with every row active (band inf) the
      // solutions differ by a few micrometres (1-4e-6 since the swept rows), 1e-6 before.
      EXPECT_LT((ldl.path[i] - mumps.path[i]).norm(), 1e-5) << "waypoint " << i << ", band " << band;
    EXPECT_GE(ldl.min_clearance_m, o.margin_m - 1e-4);
  }
}

// The active set starts empty (band 0: no row of the feasible warm start is within it), so
// Ipopt first cuts through the walls; the rows it violates are added and it solves again. The
// result keeps the margin as with every row from the start (band infinite, slacks everywhere).
TEST(Smoothing, ActiveSetGrowsUntilEveryRowHolds) {
  const Path path = {xyt(0.2, -0.6, 0), xyt(0.5, 0.2, 0.5), xyt(0.75, -0.1, 0.2), xyt(0.9, 0.01, 0),
                     xyt(1.3, -0.01, 0.3), xyt(1.6, 0.3, -0.4), xyt(2.0, 0.5, 0)};
  for (const bool all_rows : {false, true}) {
    Passage p;
    SceneClearance clearance(p.scene, p.robot);
    SmoothingOptions o = planarOptions();
    o.margin_m = 0.01;
    o.shortcut_first = false;  // keep the jagged warm start: Ipopt has corners to cut
    o.active_band_m = all_rows ? std::numeric_limits<double>::infinity() : 0.0;
    o.fix_direction_above = all_rows ? std::numeric_limits<double>::infinity() : 0.005;
    const SmoothingResult r = smoothPath(clearance, path, o);
    ASSERT_EQ(r.status, SmoothingStatus::Smoothed) << r.message << " (all rows " << all_rows << ", " << r.ipopt_iterations << " iterations in " << r.ipopt_solves << " solves)";
    if (all_rows) EXPECT_EQ(r.ipopt_solves, 1);
    else EXPECT_GE(r.ipopt_solves, 2);
    const double c = sampledClearance(p.scene, p.robot, p.scene.robotBodies(p.robot), r.path);
    EXPECT_GE(c, o.margin_m - 1e-4) << "all rows: " << all_rows;
    EXPECT_GE(r.min_clearance_m, o.margin_m - 1e-4);
    EXPECT_LT(xyLength(r.path), 0.9 * xyLength(path));
  }
}

TEST(Smoothing, FreeStraightLineBecomesNearlyStraight) {
  CollisionScene scene;
  addBox(scene, "far_block", 1.0, 1.5, 2.0, 2.5);  // 1.7 m from the straight line
  const RobotModel model = boxRobot();
  const RobotId robot = scene.addRobot(model);
  SceneClearance clearance(scene, robot);
  const Path path = {xyt(0, 0, 0), xyt(0.4, 0.35, 0.6), xyt(0.8, -0.3, -0.5), xyt(1.2, 0.3, 0.4),
                     xyt(1.6, -0.35, 0.2), xyt(2.0, 0, 0)};
  const SmoothingResult r = smoothPath(clearance, path, planarOptions());
  ASSERT_EQ(r.status, SmoothingStatus::Smoothed) << r.message;
  const double straight = 2.0;
  EXPECT_LE(xyLength(r.path), 1.02 * straight);
  for (const Eigen::VectorXd& q : r.path) {
    EXPECT_LT(std::abs(q.y()), 0.02);
    EXPECT_LT(std::abs(q.z()), 0.05);
  }
  EXPECT_LT(r.length_after, r.length_before);
}

// A certified straight line between the ends is the exact optimum of the objective (evenly
// spaced points on it: no acceleration, least velocity term): it comes back without Ipopt.
TEST(Smoothing, CertifiedStraightLineNeedsNoIpopt) {
  CollisionScene scene;
  addBox(scene, "far_block", 1.0, 1.5, 2.0, 2.5);
  const RobotModel model = boxRobot();
  const RobotId robot = scene.addRobot(model);
  SceneClearance clearance(scene, robot);
  const Path path = {xyt(0, 0, 0), xyt(0.5, 0.4, 0.6), xyt(1.0, -0.3, -0.5), xyt(2.0, 0, 0)};
  const SmoothingOptions o = planarOptions();
  const SmoothingResult r = smoothPath(clearance, path, o);
  ASSERT_EQ(r.status, SmoothingStatus::Smoothed) << r.message;
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.closed_form);
  EXPECT_EQ(r.ipopt_iterations, 0);
  EXPECT_EQ(r.ipopt_solves, 0);
  ASSERT_EQ(r.path.size(), 2u);
  EXPECT_EQ(r.path.front(), path.front());
  EXPECT_EQ(r.path.back(), path.back());
  EXPECT_NEAR(r.length_after, 2.0, 1e-12);
  EXPECT_GE(r.min_clearance_m, o.margin_m);
  EXPECT_LE(r.min_clearance_m, sampledClearance(scene, robot, scene.robotBodies(robot), r.path) + 1e-9);
}

// A planner path that is already one straight segment, 5 mm from a box at its middle, is no closed
// form under a 1 cm margin (found in review: it was returned as "certified" without a check):
// Ipopt moves it to the margin.
// The disk robot on the straight line (0, 0) -> (2, 0) past a box whose near side is at y = y0_m
// (clearance y0_m - 0.2), with a 1 cm margin.
struct NearBlock {
  CollisionScene scene;
  RobotId robot;
  SceneClearance clearance;
  SmoothingOptions o = planarOptions();
  const Path path;
  // The straight path from (0, 0, 0) to (2, 0, theta_end_rad), past a box y0_m to the side.
  explicit NearBlock(double y0_m, double theta_end_rad = 0.0)
      : robot((addBox(scene, "near_block", 0.8, 1.2, y0_m, 1.0), scene.addRobot(diskRobot()))),
        clearance(scene, robot),
        path{xyt(0, 0, 0), xyt(2.0, 0, theta_end_rad)} {
    o.margin_m = 0.01;
  }
};

TEST(Smoothing, AStraightPathCloserThanTheMarginIsNoClosedForm) {
  NearBlock b(0.205);
  auto& [scene, robot, clearance, o, path] = b;
  ASSERT_LT(sampledClearance(scene, robot, scene.robotBodies(robot), path), o.margin_m);
  const SmoothingResult r = smoothPath(clearance, path, o);
  EXPECT_FALSE(r.closed_form) << r.message;
  ASSERT_EQ(r.status, SmoothingStatus::Smoothed) << r.message;
  EXPECT_GT(r.ipopt_iterations, 0);
  EXPECT_GE(sampledClearance(scene, robot, scene.robotBodies(robot), r.path), o.margin_m - 1e-6);
}

// 12 mm from a box with a 10 mm margin, moving straight past it: the swept hull of a body that
// only translates is exactly what it passes through, so the certificate proves the margin and
// the line is the closed form.
TEST(Smoothing, AStraightLineTheSweptBoundCertifiesIsTheClosedForm) {
  NearBlock b(0.212);
  auto& [scene, robot, clearance, o, path] = b;
  ASSERT_NEAR(sampledClearance(scene, robot, scene.robotBodies(robot), path), 0.012, 1e-6);
  EXPECT_NEAR(certifiedClearance(clearance, path), 0.012, 1e-6);
  const SmoothingResult r = smoothPath(clearance, path, o);
  EXPECT_EQ(r.status, SmoothingStatus::Smoothed) << r.message;
  EXPECT_TRUE(r.closed_form);
  EXPECT_EQ(r.ipopt_iterations, 0);
  EXPECT_NEAR(r.min_clearance_m, 0.012, 1e-6);
}

// The same, turning by 1.5 rad on the way: the line keeps the margin, but its certificate
// cannot prove it (the swept bound is 1/8 R dtheta^2 below the hulls, the first-order one falls
// with the turn over 1 cm pieces). Ipopt could only return a longer path, which would not be
// used: the line is kept without Ipopt, as a shortcut, with its certified (smaller) clearance.
// (Closer than the margin somewhere, Ipopt is still asked: the test above.)
TEST(Smoothing, AStraightLineThatKeepsTheMarginUncertifiedIsKeptWithoutIpopt) {
  NearBlock b(0.212, 1.5);
  auto& [scene, robot, clearance, o, path] = b;
  ASSERT_NEAR(sampledClearance(scene, robot, scene.robotBodies(robot), path), 0.012, 1e-6);
  ASSERT_LT(certifiedClearance(clearance, path), o.margin_m);
  const SmoothingResult r = smoothPath(clearance, path, o);
  EXPECT_EQ(r.status, SmoothingStatus::Shortcut) << r.message;
  EXPECT_FALSE(r.closed_form);
  EXPECT_EQ(r.ipopt_iterations, 0);
  EXPECT_NE(r.message.find("Ipopt could only lengthen it"), std::string::npos) << r.message;
  ASSERT_EQ(r.path.size(), 2u);
  EXPECT_TRUE(r.path.front().isApprox(path.front(), 0.0));
  EXPECT_TRUE(r.path.back().isApprox(path.back(), 0.0));
  EXPECT_GT(r.min_clearance_m, 0.0);
  EXPECT_LT(r.min_clearance_m, o.margin_m);
}

// A short path 5 mm under a narrow bump, with an 8 cm margin: keeping the margin means bowing
// the path 7.5 cm away over 20 cm, far more than 1.1 times its length. The planner's path is
// collision-free, so it is kept (status shortcut) rather than such a detour, and the message
// says so; its certified clearance is what it reports.
TEST(Smoothing, ALongDetourToKeepTheMarginIsNotUsed) {
  CollisionScene scene;
  addBox(scene, "bump", 0.98, 1.02, 0.205, 1.0);
  const RobotId robot = scene.addRobot(diskRobot());
  SceneClearance clearance(scene, robot);
  const Path path = {xyt(0.9, 0, 0), xyt(0.95, 0, 0), xyt(1.0, 0, 0), xyt(1.05, 0, 0), xyt(1.1, 0, 0)};
  const std::vector<BodyId> bodies = scene.robotBodies(robot);
  ASSERT_NEAR(sampledClearance(scene, robot, bodies, path), 0.005, 1e-6);
  SmoothingOptions o = planarOptions();
  o.margin_m = 0.08;
  const SmoothingResult r = smoothPath(clearance, path, o);
  EXPECT_EQ(r.status, SmoothingStatus::Shortcut) << r.message;
  EXPECT_TRUE(r.ipopt_longer) << r.message;
  EXPECT_GT(r.ipopt_iterations, 0);
  EXPECT_NE(r.message.find("collision-free though closer than the margin"), std::string::npos) << r.message;
  EXPECT_NEAR(r.length_after, r.length_before, 1e-9) << "the planner's straight path";
  EXPECT_GE(r.min_clearance_m, 0.0);
  EXPECT_LE(r.min_clearance_m, 0.005 + 1e-6);
}

// The start is 2 mm from a wall, closer than the 3 mm margin: no row at it could keep the margin
// (a segment's bound is at most the clearance of its ends), so the first segment keeps half of
// the start's clearance and every other one the margin. Ipopt smooths it instead of failing.
TEST(Smoothing, EndCloserThanTheMarginIsStillSmoothed) {
  CollisionScene scene;
  addBox(scene, "wall", 0.202, 0.5, -2.0, 2.0);
  const RobotModel model = diskRobot();
  const RobotId robot = scene.addRobot(model);
  SceneClearance clearance(scene, robot);
  const Path path = {xyt(0, 0, 0), xyt(-0.3, 0.3, 0), xyt(-0.6, -0.25, 0.3), xyt(-0.9, 0.3, -0.2), xyt(-1.2, -0.2, 0)};
  const std::vector<BodyId> bodies = scene.robotBodies(robot);
  const double start_clearance = sampledClearance(scene, robot, bodies, {path.front(), path.front()});
  ASSERT_NEAR(start_clearance, 0.002, 1e-6);
  const SmoothingOptions o = planarOptions();  // margin 3 mm
  const SmoothingResult r = smoothPath(clearance, path, o);
  ASSERT_EQ(r.status, SmoothingStatus::Smoothed) << r.message;
  EXPECT_GT(r.ipopt_iterations, 0);
  ASSERT_GE(r.path.size(), 3u);
  EXPECT_TRUE(r.path.front().isApprox(path.front(), 1e-12));
  EXPECT_TRUE(r.path.back().isApprox(path.back(), 1e-12));
  // Measured here: half the start's clearance on the first segment, the margin after it.
  EXPECT_GE(sampledClearance(scene, robot, bodies, r.path), 0.5 * start_clearance - 1e-4);
  EXPECT_GE(sampledClearance(scene, robot, bodies, Path(r.path.begin() + 1, r.path.end())), o.margin_m - 1e-4);
  EXPECT_GT(r.min_clearance_m, 0.0);
  EXPECT_LT(xyLength(r.path), 0.8 * xyLength(path));
}

// certifiedClearance halves segments only where it matters; it stays a lower bound of the
// clearance and within half a 1 cm piece of it.
TEST(Smoothing, CertifiedClearanceIsATightLowerBound) {
  Passage p;
  const Path path = {xyt(0.2, -0.6, 0), xyt(0.9, 0.015, 0.4), xyt(1.3, -0.01, -0.3), xyt(2.0, 0.5, 0)};
  SceneClearance clearance(p.scene, p.robot);
  const double sampled = sampledClearance(p.scene, p.robot, p.scene.robotBodies(p.robot), path);
  ASSERT_GT(sampled, 0.005);
  ASSERT_LT(sampled, 0.03);
  const double certified = certifiedClearance(clearance, path);
  EXPECT_LE(certified, sampled + 1e-9);
  EXPECT_GE(certified, sampled - 0.0065);
}

TEST(Smoothing, CarriedBodyKeepsItsClearance) {
  // A robot carrying a long bar in front of it through the passage: the bar is what is tight.
  Passage p;
  const BodyId bar = p.scene.addBody("bar", BodyKind::Movable, {Geometry{Box{{0.1, 0.38, 0.05}}, Isometry3d::Identity()}},
                                     at(0.2 + 0.3, -0.6, 0.3));
  p.scene.setRobotConfiguration(p.robot, xyt(0.2, -0.6, 0));
  p.scene.attach(bar, p.robot, 0);
  for (BodyId b : p.scene.robotBodies(p.robot)) p.scene.allowCollision(bar, b);
  SceneClearance clearance(p.scene, p.robot, {{bar, 0}});
  ASSERT_EQ(clearance.numTerms(), 2);
  // theta = 0 through the passage keeps the bar (0.38 m wide) inside the 0.46 m gap.
  const Path path = {xyt(0.2, -0.6, 0), xyt(0.45, -0.1, 0.15), xyt(0.6, 0.0, 0), xyt(1.5, 0.0, 0), xyt(2.0, 0.5, 0)};
  std::vector<BodyId> bodies = p.scene.robotBodies(p.robot);
  bodies.push_back(bar);
  ASSERT_GT(sampledClearance(p.scene, p.robot, bodies, path), 0.01);
  SmoothingOptions o = planarOptions();
  o.margin_m = 0.005;
  const SmoothingResult r = smoothPath(clearance, path, o);
  // Ipopt does not always converge here (box-box distances switch faces as the bar turns: known
  // limit, see the report); whatever is returned keeps the margin and is no worse than the input.
  EXPECT_NE(r.status, SmoothingStatus::Original) << r.message;
  EXPECT_GE(sampledClearance(p.scene, p.robot, bodies, r.path), o.margin_m - 1e-4);
  EXPECT_LE(r.length_after, r.length_before + 1e-9);
}

TEST(Smoothing, IpoptFailureFallsBackToShortcutThenOriginal) {
  Passage p;
  SceneClearance clearance(p.scene, p.robot);
  const Path path = {xyt(0.2, -0.6, 0), xyt(0.5, 0.2, 0.5), xyt(0.75, -0.1, 0.2), xyt(0.9, 0.01, 0),
                     xyt(1.3, -0.01, 0.3), xyt(1.6, 0.3, -0.4), xyt(2.0, 0.5, 0)};
  SmoothingOptions o = planarOptions();
  o.max_iterations = 0;  // Ipopt stops at its starting point: a failure, and nothing better seen
  const SmoothingResult r = smoothPath(clearance, path, o);
  EXPECT_EQ(r.status, SmoothingStatus::Shortcut);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("Ipopt: maximum number of iterations"), std::string::npos) << r.message;
  EXPECT_TRUE(r.path.front().isApprox(path.front(), 1e-12));
  EXPECT_TRUE(r.path.back().isApprox(path.back(), 1e-12));
  EXPECT_LT(r.path.size(), path.size());
  EXPECT_LT(xyLength(r.path), xyLength(path));
  EXPECT_GE(r.min_clearance_m, o.margin_m - 1e-9);  // shortcuts are certified at the margin
  EXPECT_GT(sampledClearance(p.scene, p.robot, p.scene.robotBodies(p.robot), r.path), 0.0);

  // A margin wider than the passage: no solution exists; without shortcutting the input stays.
  o.max_iterations = 20;
  o.max_waypoints = 60;
  o.margin_m = 0.05;
  o.shortcut_fallback = false;
  const SmoothingResult q = smoothPath(clearance, path, o);
  EXPECT_EQ(q.status, SmoothingStatus::Original);
  EXPECT_NE(q.message.find("Ipopt"), std::string::npos) << q.message;
  ASSERT_EQ(q.path.size(), path.size());
  for (std::size_t i = 0; i < path.size(); ++i) EXPECT_EQ(q.path[i], path[i]);

  // The deadline already passed: the input, unchanged, and said so.
  const SmoothingResult late = smoothPath(clearance, path, planarOptions(), Clock::now());
  EXPECT_EQ(late.status, SmoothingStatus::Original);
  EXPECT_NE(late.message.find("time"), std::string::npos);
}

// A margin wider than the passage: no feasible point exists. The solve is stopped once it has
// seen none after stall_iterations and its constraint violation stops falling; the fallback
// follows and the message says why. With the test off, Ipopt runs all its iterations.
TEST(Smoothing, InfeasibleSolveStopsEarly) {
  Passage p;
  SceneClearance clearance(p.scene, p.robot);
  const Path path = {xyt(0.2, -0.6, 0), xyt(0.5, 0.2, 0.5), xyt(0.75, -0.1, 0.2), xyt(0.9, 0.01, 0),
                     xyt(1.3, -0.01, 0.3), xyt(1.6, 0.3, -0.4), xyt(2.0, 0.5, 0)};
  SmoothingOptions o = planarOptions();
  o.margin_m = 0.05;
  o.max_iterations = 60;
  o.max_waypoints = 60;
  o.shortcut_first = false;
  o.shortcut_fallback = false;
  o.stall_iterations = 0;
  const SmoothingResult full = smoothPath(clearance, path, o);
  EXPECT_EQ(full.status, SmoothingStatus::Original);
  EXPECT_EQ(full.ipopt_iterations, o.max_iterations);
  EXPECT_NE(full.message.find("maximum number of iterations"), std::string::npos) << full.message;

  o.stall_iterations = SmoothingOptions{}.stall_iterations;
  const SmoothingResult r = smoothPath(clearance, path, o);
  EXPECT_EQ(r.status, SmoothingStatus::Original);
  EXPECT_FALSE(r.converged);
  EXPECT_GE(r.ipopt_iterations, o.stall_iterations);
  EXPECT_LT(r.ipopt_iterations, o.max_iterations);
  EXPECT_NE(r.message.find("no feasible iterate"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("stopped early"), std::string::npos) << r.message;
  ASSERT_EQ(r.path.size(), path.size());
  for (std::size_t i = 0; i < path.size(); ++i) EXPECT_EQ(r.path[i], path[i]);

  // With the shortcut fallback, the shortcut path (certified at the margin where it can be).
  o.shortcut_fallback = true;
  o.margin_m = 0.01;
  o.max_iterations = 0;  // nothing seen: the stall test cannot fire before Ipopt's own limit
  const SmoothingResult s = smoothPath(clearance, path, o);
  EXPECT_EQ(s.status, SmoothingStatus::Shortcut);
  EXPECT_EQ(s.message.find("stopped early"), std::string::npos) << s.message;
}

// Once the best feasible iterate stops improving, the solve stops there and that iterate is the
// result: it keeps the margin like any other, after fewer iterations than Ipopt's own tests need.
TEST(Smoothing, SolveStopsWhenTheBestFeasibleIterateStopsImproving) {
  Passage p;
  SceneClearance clearance(p.scene, p.robot);
  const Path path = {xyt(0.2, -0.6, 0), xyt(0.5, 0.2, 0.5), xyt(0.75, -0.1, 0.2), xyt(0.9, 0.01, 0),
                     xyt(1.3, -0.01, 0.3), xyt(1.6, 0.3, -0.4), xyt(2.0, 0.5, 0)};
  SmoothingOptions o = planarOptions();
  o.margin_m = 0.01;
  o.shortcut_first = false;
  o.tolerance = 1e-4;         // Ipopt's own tests take a few iterations more
  o.progress_iterations = 0;  // Ipopt's own tests only
  const SmoothingResult full = smoothPath(clearance, path, o);
  ASSERT_EQ(full.status, SmoothingStatus::Smoothed) << full.message;
  EXPECT_EQ(full.message.find("fell by less than"), std::string::npos) << full.message;

  o.progress_iterations = 2;
  o.progress_tolerance = 0.2;  // coarse, so that it fires here
  const SmoothingResult r = smoothPath(clearance, path, o);
  ASSERT_EQ(r.status, SmoothingStatus::Smoothed) << r.message;
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.message.find("fell by less than 20 % in the last 2"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("best feasible iterate is used"), std::string::npos) << r.message;
  EXPECT_LT(r.ipopt_iterations, full.ipopt_iterations);
  const std::vector<BodyId> bodies = p.scene.robotBodies(p.robot);
  EXPECT_GE(sampledClearance(p.scene, p.robot, bodies, r.path), o.margin_m - 1e-4);
  EXPECT_GE(r.min_clearance_m, o.margin_m - 1e-4);
  EXPECT_LT(xyLength(r.path), 0.9 * xyLength(path));
}

// A clearance model that forwards every call to another.
class Forwarding : public ClearanceModel {
 public:
  explicit Forwarding(const ClearanceModel& m) : m_(m) {}
  int numDofs() const override { return m_.numDofs(); }
  int numTerms() const override { return m_.numTerms(); }
  const Eigen::VectorXd& pointSpeedBound(int k) const override { return m_.pointSpeedBound(k); }
  double segmentMotionBound(int k, const Eigen::VectorXd& a, const Eigen::VectorXd& b) const override {
    return m_.segmentMotionBound(k, a, b);
  }
  Eigen::VectorXd pointSpeedBoundIn(int k, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const override {
    return m_.pointSpeedBoundIn(k, lo, hi);
  }
  void distances(const Eigen::VectorXd& q, Eigen::VectorXd& d, Eigen::MatrixXd* G) const override {
    distancesOf(q, std::vector<char>(static_cast<std::size_t>(numTerms()), 1), d, G);
  }
  void distancesOf(const Eigen::VectorXd& q, const std::vector<char>& wanted, Eigen::VectorXd& d,
                   Eigen::MatrixXd* G) const override {
    m_.distancesOf(q, wanted, d, G);
  }
  bool sweptDistances(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, const std::vector<char>& wanted,
                      Eigen::VectorXd& d, Eigen::MatrixXd* G0, Eigen::MatrixXd* G1) const override {
    return m_.sweptDistances(q0, q1, wanted, d, G0, G1);
  }
  double chordDeviation(int k, const Eigen::VectorXd& motion, Eigen::VectorXd* gradient) const override {
    return m_.chordDeviation(k, motion, gradient);
  }
  double termFloor(int k, double threshold_m) const override { return m_.termFloor(k, threshold_m); }
  bool collisionFree(const Eigen::VectorXd& q) const override { return m_.collisionFree(q); }
  const Eigen::VectorXd& lowerLimits() const override { return m_.lowerLimits(); }
  const Eigen::VectorXd& upperLimits() const override { return m_.upperLimits(); }

 private:
  const ClearanceModel& m_;
};

// A clearance model that forwards to another but has no swept distances and no floors: the
// first-order rows and certificates only, as before swept distances.
class FirstOrderOnly : public Forwarding {
 public:
  using Forwarding::Forwarding;
  bool sweptDistances(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, const std::vector<char>& wanted,
                      Eigen::VectorXd& d, Eigen::MatrixXd* G0, Eigen::MatrixXd* G1) const override {
    return ClearanceModel::sweptDistances(q0, q1, wanted, d, G0, G1);
  }
  double chordDeviation(int k, const Eigen::VectorXd& motion, Eigen::VectorXd* gradient) const override {
    return ClearanceModel::chordDeviation(k, motion, gradient);
  }
  double termFloor(int k, double threshold_m) const override { return ClearanceModel::termFloor(k, threshold_m); }
};

// The least distance of every term of m at `per_segment` + 1 evenly spaced states of each segment.
double sampledTermClearance(const ClearanceModel& m, const Path& path, int per_segment) {
  Eigen::VectorXd d;
  double sampled = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    for (int t = 0; t <= per_segment; ++t) {
      m.distances(path[i] + (path[i + 1] - path[i]) * (t / static_cast<double>(per_segment)), d, nullptr);
      sampled = std::min(sampled, d.minCoeff());
    }
  return sampled;
}

// A Panda carrying a box 2-3 cm over a table (the fingers hold it; the arm stands on the
// table), and a path with its first joint turning by 1.2 rad with a bend in the middle.
struct PandaOverTable {
  RobotModel panda = RobotModel::fromUrdfFile(WEAVE_SOURCE_DIR "/examples/robots/franka_panda/panda.urdf",
                                              BaseType::Fixed, Isometry3d::Identity());
  CollisionScene scene;
  RobotId robot = scene.addRobot(panda);
  int hand = panda.linkIndex("panda_hand");
  Eigen::VectorXd q0 = panda.neutralConfiguration();
  BodyId box = -1;

  PandaOverTable() {
    q0[0] = -0.6;
    q0[1] = 0.5;
    q0[3] = -2.0;
    q0[5] = 2.5;
    scene.setRobotConfiguration(robot, q0);
    const Isometry3d X_WH = panda.forwardKinematics(q0)[hand];
    const Isometry3d X_WB = X_WH * poseFromXyzRpy({0.0, 0.0, 0.13}, {0.0, 0.0, 0.0});
    box = scene.addBody("held", BodyKind::Movable, {{Box{{0.05, 0.05, 0.05}}, Isometry3d::Identity()}}, X_WB);
    scene.attach(box, robot, hand);
    const double top_m = X_WB.translation().z() - 0.025 - 0.025;  // 2.5 cm under the box
    const BodyId table = scene.addBody("table", BodyKind::Static, {{Box{{1.6, 1.6, 0.1}}, Isometry3d::Identity()}},
                                       poseFromXyzRpy({0.3, 0.0, top_m - 0.05}, {0, 0, 0}));
    scene.allowCollision(table, scene.findBody("panda/panda_link0"));
    for (const char* finger : {"panda/panda_leftfinger", "panda/panda_rightfinger"})
      scene.allowCollision(box, scene.findBody(finger));
  }
  Path path() const {
    Eigen::VectorXd q_mid = q0, q1 = q0;
    q_mid[0] = 0.0;
    q_mid[6] += 0.3;  // a corner for Ipopt to smooth
    q1[0] = 0.6;
    return {q0, q_mid, q1};
  }
  SmoothingOptions options() const {
    SmoothingOptions o;
    o.dof_weights = Eigen::VectorXd::Ones(panda.numDofs());
    o.replay_step = Eigen::VectorXd::Constant(panda.numDofs(), 0.01);
    o.margin_m = 0.01;
    o.shortcut_first = false;  // the corner stays for Ipopt
    return o;
  }
};

// A Panda carrying a box 2-3 cm over a table, its first joint turning by 1.2 rad with a bend in
// the middle (a planner's corner). The first-order rows fall with the segments' length there
// (the box moves 20 cm per 0.3 rad of the first joint), so the warm start needs a waypoint every
// few centimetres; the swept rows (the box's hull over a segment less the chords' sagitta) hold
// along the table at the full segment length: a third of the waypoints or fewer, and Ipopt's
// path keeps the margin (certified, and sampled at 1/400 of each segment) and is as short.
TEST(Smoothing, SweptRowsCarryABoxAlongATableOnFewWaypoints) {
  PandaOverTable p;
  CollisionScene& scene = p.scene;
  SceneClearance swept(scene, p.robot, {{p.box, p.hand}});
  const FirstOrderOnly first_order(swept);
  const Path path = p.path();
  const SmoothingOptions o = p.options();
  const SmoothingResult a = smoothPath(swept, path, o);
  const SmoothingResult b = smoothPath(first_order, path, o);
  ASSERT_EQ(a.status, SmoothingStatus::Smoothed) << a.message;
  ASSERT_EQ(b.status, SmoothingStatus::Smoothed) << b.message;
  EXPECT_GT(a.ipopt_iterations, 0);
  EXPECT_LE(3 * a.waypoints, b.waypoints) << a.waypoints << " against " << b.waypoints;
  EXPECT_GE(a.min_clearance_m, o.margin_m - 1e-6);
  EXPECT_LE(a.length_after, a.length_before * (1 + 1e-9));
  EXPECT_LE(a.length_after, 1.01 * b.length_after);  // 7 waypoints against 49: 1.2018 against 1.2012
  EXPECT_GE(sampledTermClearance(swept, a.path, 400), o.margin_m - 1e-6);
}

// A clearance model that forwards to another and counts, per term, the distance queries that ask
// for it (at a configuration or swept over a segment); with floors = false it has none (the
// default termFloor).
class CountingQueries : public Forwarding {
 public:
  CountingQueries(const ClearanceModel& m, bool floors) : Forwarding(m), floors_(floors), asked(m.numTerms(), 0) {}
  void distancesOf(const Eigen::VectorXd& q, const std::vector<char>& wanted, Eigen::VectorXd& d,
                   Eigen::MatrixXd* G) const override {
    count(wanted);
    Forwarding::distancesOf(q, wanted, d, G);
  }
  bool sweptDistances(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, const std::vector<char>& wanted,
                      Eigen::VectorXd& d, Eigen::MatrixXd* G0, Eigen::MatrixXd* G1) const override {
    count(wanted);
    return Forwarding::sweptDistances(q0, q1, wanted, d, G0, G1);
  }
  double termFloor(int k, double threshold_m) const override {
    return floors_ ? Forwarding::termFloor(k, threshold_m) : ClearanceModel::termFloor(k, threshold_m);
  }

 private:
  void count(const std::vector<char>& wanted) const {
    for (std::size_t k = 0; k < wanted.size(); ++k) asked[k] += wanted[k] != 0;
  }
  bool floors_;

 public:
  mutable std::vector<long> asked;
};

// The terms whose floor reaches the margin (pairs of links two joints apart, the first links
// against the table: SceneClearance::termFloor) are never queried while smoothing; the path is
// as short as with every term, keeps the margin on every term where sampled, and the clearance
// reported is at most the least of those floors.
TEST(Smoothing, TermsWithAFloorAtTheMarginAreNotQueried) {
  PandaOverTable p;
  const SceneClearance clearance(p.scene, p.robot, {{p.box, p.hand}});
  const SmoothingOptions o = p.options();
  std::vector<double> floor(clearance.numTerms());
  double least_floor = std::numeric_limits<double>::infinity();
  int floored = 0;
  for (int k = 0; k < clearance.numTerms(); ++k) {
    floor[k] = clearance.termFloor(k, o.margin_m + 1e-6);  // as smoothPath asks (its constraint tolerance)
    if (floor[k] >= o.margin_m + 1e-6) {
      ++floored;
      least_floor = std::min(least_floor, floor[k]);
    }
  }
  EXPECT_GE(floored, 5);
  const CountingQueries with(clearance, true), without(clearance, false);
  const SmoothingResult a = smoothPath(with, p.path(), o);
  const SmoothingResult b = smoothPath(without, p.path(), o);
  ASSERT_EQ(a.status, SmoothingStatus::Smoothed) << a.message;
  ASSERT_EQ(b.status, SmoothingStatus::Smoothed) << b.message;
  EXPECT_GT(a.ipopt_iterations, 0);
  for (int k = 0; k < clearance.numTerms(); ++k) {
    if (floor[k] >= o.margin_m + 1e-6) {
      EXPECT_EQ(with.asked[k], 0) << "term " << k;
      EXPECT_GT(without.asked[k], 0) << "term " << k;
    } else {
      EXPECT_GT(with.asked[k], 0) << "term " << k;
    }
  }
  EXPECT_LE(a.length_after, 1.01 * b.length_after);
  EXPECT_GE(a.min_clearance_m, o.margin_m - 1e-6);
  EXPECT_LE(a.min_clearance_m, least_floor);
  EXPECT_GE(sampledTermClearance(clearance, a.path, 100), o.margin_m - 1e-6);
}

// Ipopt's result is never longer than its warm start. The warm start here is the shortest way
// around a box's corner: straight along two faces, 6 mm off them, and an arc around the corner
// in between. With the acceleration weighted far above the velocity, Ipopt spreads the turn over
// a wider arc, and the obstacle inside the turn makes every wider arc longer. That path is not
// used: the shortcut path is returned instead, and the result says why.
TEST(Smoothing, ResultLongerThanItsWarmStartIsNotUsed) {
  CollisionScene scene;
  addBox(scene, "block", -2.0, 0.0, 0.0, 2.0);  // its corner at the origin, the turn around it
  const RobotModel model = diskRobot();
  const RobotId robot = scene.addRobot(model);
  SceneClearance clearance(scene, robot);
  // Along y = -R, around the corner on an arc of radius R, up along x = R.
  auto around = [](double R) {
    Path path = {xyt(-1.0, -R, 0)};
    for (int k = 0; k <= 12; ++k) {
      const double a = -M_PI / 2 + (M_PI / 2) * k / 12.0;
      path.push_back(xyt(R * std::cos(a), R * std::sin(a), 0));
    }
    path.push_back(xyt(R, 1.0, 0));
    return path;
  };
  const Path path = around(0.2 + 0.006);  // disk radius and 6 mm: the shortest way round, nearly
  const std::vector<BodyId> bodies = scene.robotBodies(robot);
  ASSERT_GT(sampledClearance(scene, robot, bodies, path), 0.005);
  SmoothingOptions o = planarOptions();
  o.shortcut_first = false;  // the arc itself is the warm start
  o.velocity_weight = 1e-3;
  o.acceleration_weight = 10.0;
  const SmoothingResult r = smoothPath(clearance, path, o);
  EXPECT_TRUE(r.ipopt_longer) << r.message;
  EXPECT_GT(r.ipopt_iterations, 0);
  EXPECT_EQ(r.status, SmoothingStatus::Shortcut) << r.message;
  EXPECT_NE(r.message.find("longer than its warm start"), std::string::npos) << r.message;
  EXPECT_LE(r.length_after, r.length_before + 1e-12);
  EXPECT_TRUE(r.path.front().isApprox(path.front(), 1e-12));
  EXPECT_TRUE(r.path.back().isApprox(path.back(), 1e-12));
  EXPECT_GE(sampledClearance(scene, robot, bodies, r.path), o.margin_m - 1e-4);

  // A wide detour round the same corner, with the default weights: Ipopt's path is shorter than
  // the warm start, and used.
  o.velocity_weight = SmoothingOptions{}.velocity_weight;
  o.acceleration_weight = SmoothingOptions{}.acceleration_weight;
  const Path wide = around(0.5);
  const SmoothingResult d = smoothPath(clearance, wide, o);
  EXPECT_FALSE(d.ipopt_longer) << d.message;
  EXPECT_EQ(d.status, SmoothingStatus::Smoothed) << d.message;
  EXPECT_GT(d.ipopt_iterations, 0);
  EXPECT_LT(d.length_after, d.length_before);
}

TEST(Smoothing, BadInputIsAnError) {
  Passage p;
  SceneClearance clearance(p.scene, p.robot);
  EXPECT_THROW(smoothPath(clearance, {}, planarOptions()), GeometryError);
  EXPECT_THROW(smoothPath(clearance, {Eigen::Vector2d(0, 0)}, planarOptions()), GeometryError);
  EXPECT_THROW(smoothPath(clearance, {xyt(0, 0, NAN)}, planarOptions()), GeometryError);
  SmoothingOptions o = planarOptions();
  o.progress_tolerance = -0.1;
  EXPECT_THROW(smoothPath(clearance, {xyt(0, 0, 0), xyt(0.5, 0, 0)}, o), GeometryError);
}

// segmentMotionBound is at least how far any point of a moving body travels along a straight
// segment (measured here from the scene's body poses at 400 steps, for the corners of each
// body's bounds at theta = 0), at most the per-dof sum, and below it for a diagonal translation.
TEST(SceneClearance, SegmentMotionBoundCoversEveryPointsTravel) {
  CollisionScene scene;
  const RobotModel model = boxRobot();
  const RobotId robot = scene.addRobot(model);
  const BodyId bar = scene.addBody("bar", BodyKind::Movable, {Geometry{Box{{0.1, 0.38, 0.05}}, Isometry3d::Identity()}},
                                   at(0.3, 0.0, 0.3));
  scene.setRobotConfiguration(robot, xyt(0, 0, 0));
  scene.attach(bar, robot, 0);
  for (BodyId b : scene.robotBodies(robot)) scene.allowCollision(bar, b);
  SceneClearance clearance(scene, robot, {{bar, 0}});
  std::vector<BodyId> bodies = scene.robotBodies(robot);
  bodies.push_back(bar);
  ASSERT_EQ(clearance.numTerms(), static_cast<int>(bodies.size()));
  std::vector<std::vector<Vector3d>> points_B(bodies.size());  // in each body's frame
  scene.setRobotConfiguration(robot, xyt(0, 0, 0));
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    const Aabb box = scene.bodyBounds(bodies[k]);
    for (int c = 0; c < 8; ++c)
      points_B[k].push_back(scene.bodyPose(bodies[k]).inverse() *
                            Vector3d((c & 1) ? box.max_m.x() : box.min_m.x(), (c & 2) ? box.max_m.y() : box.min_m.y(),
                                     (c & 4) ? box.max_m.z() : box.min_m.z()));
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int tighter = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd a = xyt(2 * u(rng), 2 * u(rng), 3 * u(rng));
    // Mostly translations with some turning, and a few pure rotations.
    const Eigen::VectorXd b = a + xyt(trial % 10 ? u(rng) : 0.0, trial % 10 ? u(rng) : 0.0, (trial % 3) * u(rng));
    std::vector<std::vector<double>> travel(bodies.size());
    std::vector<std::vector<Vector3d>> last(bodies.size());
    constexpr int kSteps = 400;
    for (int step = 0; step <= kSteps; ++step) {
      scene.setRobotConfiguration(robot, a + (b - a) * (static_cast<double>(step) / kSteps));
      for (std::size_t k = 0; k < bodies.size(); ++k) {
        travel[k].resize(points_B[k].size(), 0.0);
        last[k].resize(points_B[k].size());
        for (std::size_t p = 0; p < points_B[k].size(); ++p) {
          const Vector3d p_W = scene.bodyPose(bodies[k]) * points_B[k][p];
          if (step > 0) travel[k][p] += (p_W - last[k][p]).norm();
          last[k][p] = p_W;
        }
      }
    }
    for (int k = 0; k < clearance.numTerms(); ++k) {
      const double bound = clearance.segmentMotionBound(k, a, b);
      const double per_dof = (clearance.pointSpeedBound(k).array() * (b - a).array().abs()).sum();
      EXPECT_LE(bound, per_dof + 1e-12);
      tighter += bound < per_dof - 1e-6;
      for (double t : travel[k]) EXPECT_LE(t, bound + 1e-9) << "trial " << trial << " body " << k;
    }
  }
  EXPECT_GT(tighter, 100);
  // A diagonal translation: sqrt(2) instead of 2 per unit.
  EXPECT_NEAR(clearance.segmentMotionBound(0, xyt(0, 0, 0), xyt(1, 1, 0)), std::sqrt(2.0), 1e-12);
  scene.detach(bar);
}

TEST(SceneClearance, GradientsMatchFiniteDifferences) {
  CollisionScene scene;
  addBox(scene, "wall", 1.0, 1.2, -1.0, 1.0);
  const RobotModel model = boxRobot();
  const RobotId robot = scene.addRobot(model);
  const BodyId bar = scene.addBody("bar", BodyKind::Movable, {Geometry{Box{{0.1, 0.3, 0.05}}, Isometry3d::Identity()}},
                                   at(0.35, 0.0, 0.3));
  scene.setRobotConfiguration(robot, xyt(0, 0, 0));
  scene.attach(bar, robot, 0);
  for (BodyId b : scene.robotBodies(robot)) scene.allowCollision(bar, b);
  SceneClearance clearance(scene, robot, {{bar, 0}});
  // Separated (bar 0.15 m from the wall, at an angle) and penetrating (the bar 2 cm into it).
  for (const Eigen::VectorXd& q : {xyt(0.45, 0.1, 0.3), xyt(0.62, -0.05, 0.2)}) {
    Eigen::VectorXd d;
    Eigen::MatrixXd G;
    clearance.distances(q, d, &G);
    const Eigen::MatrixXd fd = weave::testing::centralDifferenceGradients(clearance, q, 1e-6);
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 2; ++k)
        EXPECT_NEAR(G(k, j), fd(k, j), 1e-4) << "q " << q.transpose() << " body " << k << " dof " << j;
  }
  // Speed bounds: the box robot's corners are 0.25 m from its axis; the bar reaches 0.4 + 0.15.
  EXPECT_NEAR(clearance.pointSpeedBound(0)[2], 0.25, 0.06);
  EXPECT_GE(clearance.pointSpeedBound(1)[2], std::hypot(0.4, 0.15) - 1e-9);
  EXPECT_EQ(clearance.pointSpeedBound(0)[0], 1.0);
}

TEST(TimeParameterization, LimitsHoldAtEverySample) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const TimingLimits limits{Eigen::Vector3d(0.5, 0.4, 1.0), Eigen::Vector3d(1.0, 0.8, 2.0)};
  for (int trial = 0; trial < 30; ++trial) {
    Path path{xyt(0, 0, 0)};
    for (int i = 0; i < 2 + trial % 7; ++i) path.push_back(path.back() + xyt(u(rng), u(rng), 2 * u(rng)));
    const Trajectory t = timeParameterize(path, limits, 0.02);
    EXPECT_EQ(checkTrajectory(t, limits), "") << "trial " << trial;
    const TrajectoryStats s = trajectoryStats(t);
    EXPECT_TRUE((s.max_velocity.array() <= limits.max_velocity.array() * (1 + 1e-9)).all());
    EXPECT_TRUE((s.max_acceleration.array() <= limits.max_acceleration.array() * (1 + 1e-9)).all());
    EXPECT_TRUE(t.q.front().isApprox(path.front()));
    EXPECT_TRUE(t.q.back().isApprox(path.back()));
    // Every waypoint is a sample: the timed motion follows the same polyline.
    std::size_t k = 0;
    for (const Eigen::VectorXd& w : path) {
      while (k < t.q.size() && !t.q[k].isApprox(w, 1e-9)) ++k;
      EXPECT_LT(k, t.q.size()) << "waypoint not sampled, trial " << trial;
    }
  }
}

TEST(TimeParameterization, StraightLineIsNearTimeOptimal) {
  // 1 m at 0.5 m/s and 1 m/s^2: the continuous optimum (trapezoid) takes 1/0.5 + 0.5/1 = 2.5 s.
  const TimingLimits limits{Eigen::Vector3d(0.5, 0.5, 1.0), Eigen::Vector3d(1.0, 1.0, 2.0)};
  const Trajectory t = timeParameterize({xyt(0, 0, 0), xyt(1, 0, 0)}, limits, 0.01);
  EXPECT_EQ(checkTrajectory(t, limits), "");
  EXPECT_GE(t.duration_s(), 2.5 - 0.02);
  EXPECT_LE(t.duration_s(), 2.5 * 1.1);
  const TrajectoryStats s = trajectoryStats(t);
  EXPECT_NEAR(s.max_velocity[0], 0.5, 0.01);
  EXPECT_GT(s.max_jerk, 0.0);
  // A single configuration is a trajectory of one sample.
  const Trajectory still = timeParameterize({xyt(1, 2, 3), xyt(1, 2, 3)}, limits);
  ASSERT_EQ(still.q.size(), 1u);
  EXPECT_EQ(still.duration_s(), 0.0);
  EXPECT_EQ(checkTrajectory(still, limits), "");
}

// A smooth curve given as a polyline with gentle corners (an arc of radius 1 m, turned every
// 8 cm, with theta turning along): the robot slows to what the curvature allows and never crawls.
// The continuous bound: speed at most min(0.5 m/s, sqrt(a R) = 1 m/s) per dof; a quarter circle
// of 1.57 m takes at least about 1.57 / (0.5 sqrt(2)) = 2.2 s (each of x, y at most 0.5 m/s),
// plus the ramps at both ends. The search for the next speed used to fall into the tiny
// speeds that meet a corner only because a long, slow piece averages the time step (2.4x the
// time on smoothed tidy-up paths).
TEST(TimeParameterization, GentleCornersAreNotCrawledThrough) {
  const TimingLimits limits{Eigen::Vector3d(0.5, 0.5, 1.0), Eigen::Vector3d(1.0, 1.0, 2.0)};
  Path arc;
  for (int k = 0; k <= 20; ++k) {
    const double phi = M_PI / 2 * k / 20;
    arc.push_back(xyt(std::sin(phi), 1 - std::cos(phi), phi));
  }
  const Trajectory t = timeParameterize(arc, limits);
  EXPECT_EQ(checkTrajectory(t, limits), "");
  EXPECT_GT(t.duration_s(), 2.2);
  EXPECT_LT(t.duration_s(), 3.6);  // 3.33 s; 4.14 s with the crawl
  // No piece is crawled through: every piece after the first and before the last at least a
  // fifth of the top speed.
  for (std::size_t k = 2; k + 3 < t.q.size(); ++k) {
    const double v = (t.q[k + 1] - t.q[k]).head<2>().norm() / (t.t_s[k + 1] - t.t_s[k]);
    EXPECT_GT(v, 0.1) << "piece " << k;
  }
}

// Winding paths of short pieces, where the corner caps bind on both sides of a sample and passing
// it at the same speed meets the acceleration limit with equality: rounding must not make that
// sample violated (the backward pass then nearly stopped the robot before it: a 0.7 s pause on
// a 1 cm piece of a tidy-up path). Seeded.
TEST(TimeParameterization, TightArcsAreNotCrawledThrough) {
  const TimingLimits limits{Eigen::Vector3d(0.5, 0.5, 1.0), Eigen::Vector3d(1.0, 1.0, 2.0)};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int crawled = 0;
  for (int trial = 0; trial < 300; ++trial) {
    // Pieces of 2-6 cm turning by 0.1-0.3 rad each way, as a smoothed path's are.
    const int pieces = 8 + static_cast<int>(40 * u(rng));
    Path arc{xyt(0, 0, 0)};
    double heading = 2 * M_PI * u(rng), sharpest = 0.0;
    for (int k = 0; k < pieces; ++k) {
      const double length = 0.02 + 0.04 * u(rng), turn = (u(rng) < 0.5 ? -1 : 1) * (0.1 + 0.2 * u(rng));
      if (k > 0) sharpest = std::max(sharpest, std::abs(turn) / length);  // curvature, 1/m
      heading += k > 0 ? turn : 0.0;
      arc.push_back(arc.back() + xyt(length * std::cos(heading), length * std::sin(heading), 1.5 * turn));
    }
    const Trajectory t = timeParameterize(arc, limits, 1.0);  // no resampling: the arc's own pieces
    ASSERT_EQ(checkTrajectory(t, limits), "") << "trial " << trial;
    // Centripetal limit at the sharpest turn, about sqrt(a / curvature) (a per dof, so up to
    // sqrt(2) less along a diagonal): every inner piece well above a tenth of it.
    const double v_arc = std::min(0.5, std::sqrt(limits.max_acceleration[0] / sharpest) / std::sqrt(2.0));
    for (std::size_t k = 2; k + 3 < t.q.size(); ++k) {
      const double v = (t.q[k + 1] - t.q[k]).head<2>().norm() / (t.t_s[k + 1] - t.t_s[k]);
      if (v < 0.1 * v_arc) {
        ++crawled;
        ADD_FAILURE() << "trial " << trial << " piece " << k << ": " << v << " m/s, the arc allows " << v_arc;
        break;
      }
    }
  }
  EXPECT_EQ(crawled, 0);
}

// The path that showed it (tests/data/timing): a smoothed tidy-up path of 64 pieces with the
// robot turning as it drives. Timed at the default limits of a tidy-up robot (0.5 m/s, 1 rad/s,
// accelerations twice that): 5.08 s with no pause; 6.36 s with a 0.76 s step before.
TEST(TimeParameterization, RecordedPathIsNotCrawledThrough) {
  std::ifstream in(std::string(WEAVE_SOURCE_DIR) + "/tests/data/timing/corner_caps_path.txt");
  ASSERT_TRUE(in) << "missing tests/data/timing/corner_caps_path.txt";
  Path path;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    Eigen::VectorXd q(3);
    row >> q[0] >> q[1] >> q[2];
    ASSERT_TRUE(row) << line;
    path.push_back(q);
  }
  ASSERT_EQ(path.size(), 65u);
  const TimingLimits limits{Eigen::Vector3d(0.5, 0.5, 1.0), Eigen::Vector3d(1.0, 1.0, 2.0)};
  const Trajectory t = timeParameterize(unwrapPath(path, {2}), limits);
  EXPECT_EQ(checkTrajectory(t, limits), "");
  EXPECT_LT(t.duration_s(), 5.3);
  for (std::size_t k = 2; k + 3 < t.q.size(); ++k) EXPECT_LT(t.t_s[k + 1] - t.t_s[k], 0.2) << "sample " << k;
}

TEST(TimeParameterization, CheckerNamesViolations) {
  const TimingLimits limits{Eigen::Vector3d(0.5, 0.5, 1.0), Eigen::Vector3d(1.0, 1.0, 2.0)};
  Trajectory t = timeParameterize({xyt(0, 0, 0), xyt(1, 0, 0)}, limits, 0.05);
  Trajectory fast = t;
  for (double& x : fast.t_s) x *= 0.5;
  EXPECT_NE(checkTrajectory(fast, limits).find("velocity"), std::string::npos);
  Trajectory back = t;
  back.t_s[2] = back.t_s[1];
  EXPECT_NE(checkTrajectory(back, limits).find("does not increase"), std::string::npos);
  EXPECT_THROW(timeParameterize({xyt(0, 0, 0), xyt(1, 0, 0)}, TimingLimits{Eigen::Vector3d(0.5, 0, 1), Eigen::Vector3d(1, 1, 1)}),
               GeometryError);
}

TEST(UnwrapPath, ContinuousJointsTakeTheShorterArc) {
  const Path p = unwrapPath({xyt(0, 0, 3.0), xyt(10, 0, -3.0), xyt(10, 0, 3.0)}, {2});
  EXPECT_NEAR(p[1][2], 2 * M_PI - 3.0, 1e-12);
  EXPECT_NEAR(p[2][2], 3.0, 1e-12);
  EXPECT_EQ(p[1][0], 10.0);  // translations untouched
}

}  // namespace
}  // namespace weave::geometry
