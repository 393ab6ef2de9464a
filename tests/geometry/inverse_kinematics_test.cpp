#include "weave/geometry/inverse_kinematics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "weave/geometry/collision_scene.h"

namespace weave::geometry {
namespace {

using Clock = std::chrono::steady_clock;
const std::string kPandaUrdf = WEAVE_SOURCE_DIR "/examples/robots/franka_panda/panda.urdf";

Clock::time_point later(double seconds = 30.0) {
  return Clock::now() + std::chrono::milliseconds(static_cast<long>(seconds * 1000));
}

RobotModel panda(BaseType base = BaseType::Fixed) {
  return RobotModel::fromUrdfFile(kPandaUrdf, base, Isometry3d::Identity());
}

ToolFrame graspTarget(const RobotModel& robot) {
  return {robot.linkIndex("panda_grasptarget"), Isometry3d::Identity()};
}

// Uniform within the limits, fingers open.
Eigen::VectorXd randomConfiguration(const RobotModel& robot, std::mt19937& rng) {
  Eigen::VectorXd q = robot.neutralConfiguration();
  for (int d = 0; d < robot.numDofs(); ++d) {
    const double lo = robot.lowerLimits()[d], hi = robot.upperLimits()[d];
    if (std::isfinite(lo) && std::isfinite(hi))
      q[d] = lo + (hi - lo) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  }
  return q;
}

double angleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(InverseKinematics, RoundTripsRandomTargetsWithinLimits) {
  const RobotModel robot = panda();
  const ToolFrame tool = graspTarget(robot);
  std::mt19937 rng(7);
  IkOptions options;
  options.attempts = 10;
  int solved = 0;
  const int trials = 30;
  std::string misses;
  for (int t = 0; t < trials; ++t) {
    const Eigen::VectorXd q_star = randomConfiguration(robot, rng);
    const Isometry3d X_WT = toolPose(robot, tool, q_star);
    const IkResult r = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), options, later());
    if (r.status != IkStatus::Solved) {
      misses += "trial " + std::to_string(t) + ": " + r.message + "\n";
      continue;
    }
    ++solved;
    // Judged independently of the solver's own error numbers.
    const Isometry3d X_WT_got = toolPose(robot, tool, r.q);
    EXPECT_LT((X_WT_got.translation() - X_WT.translation()).norm(), 1e-4) << "trial " << t;
    EXPECT_LT(angleBetween(X_WT_got.linear(), X_WT.linear()), 1e-3) << "trial " << t;
    EXPECT_TRUE(robot.withinLimits(r.q)) << "trial " << t;
    // The fingers are not on the chain to the grasp target: they keep the seed's value.
    EXPECT_EQ(r.q[7], robot.neutralConfiguration()[7]);
  }
  // A local method can miss a reachable target: 496 of 500 solved with 10 attempts, measured.
  EXPECT_GE(solved, trials - 1) << misses;
}

TEST(InverseKinematics, ChainDofsOfTheHandAreTheSevenArmJoints) {
  const RobotModel robot = panda();
  EXPECT_EQ(chainDofs(robot, robot.linkIndex("panda_grasptarget")),
            (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(chainDofs(robot, robot.linkIndex("panda_link3")), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(chainDofs(robot, robot.linkIndex("panda_rightfinger")),
            (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));  // the mimic joint follows dof 7
  const RobotModel mobile = panda(BaseType::Planar);
  EXPECT_EQ(chainDofs(mobile, mobile.linkIndex("panda_link1")), (std::vector<int>{0, 1, 2, 3}));
}

TEST(InverseKinematics, TargetBeyondTheArmsLengthIsUnreachable) {
  const RobotModel robot = panda();
  const ToolFrame tool = graspTarget(robot);
  const Isometry3d X_WT = poseFromXyzRpy({2.0, 0.0, 0.5}, {M_PI, 0, 0});
  const IkResult r = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), {}, later());
  EXPECT_EQ(r.status, IkStatus::Unreachable);
  EXPECT_NE(r.message.find("unreachable"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("reaches at most"), std::string::npos) << r.message;
  EXPECT_EQ(r.attempts, 0);  // the reach bound decides without optimizing
}

TEST(InverseKinematics, TargetOffTheReachableSetIsUnreachableAfterOptimizing) {
  // Only joint 1 moves: the hand stays on a horizontal circle about the z axis. A target 0.2 m
  // farther out at the same height is within the chain's length but on no configuration.
  const RobotModel robot = panda();
  const ToolFrame tool = graspTarget(robot);
  const Vector3d p = toolPose(robot, tool, robot.neutralConfiguration()).translation();
  const Vector2d out = p.head<2>() + 0.2 * p.head<2>().normalized();
  const Isometry3d X_WT(Eigen::Translation3d(out.x(), out.y(), p.z()));
  IkOptions options;
  options.orientation = IkOrientation::None;
  options.dofs = {0};
  options.attempts = 4;
  const IkResult r = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), options, later());
  EXPECT_EQ(r.status, IkStatus::Unreachable) << r.message;
  EXPECT_EQ(r.attempts, 4);
  EXPECT_NEAR(r.position_error_m, 0.2, 1e-3);  // the nearest point of the circle
  EXPECT_TRUE(robot.withinLimits(r.q));
}

TEST(InverseKinematics, TargetOutsideTheJointLimitsIsReportedAsSuch) {
  // Only joint 1 may move; the target is where joint 1 = 3.3 rad (limit 2.9671) puts the hand.
  const RobotModel robot = panda();
  const ToolFrame tool = graspTarget(robot);
  Eigen::VectorXd q = robot.neutralConfiguration();
  q[0] = 3.3;
  const Isometry3d X_WT = toolPose(robot, tool, q);
  IkOptions options;
  options.dofs = {0};
  options.attempts = 3;
  const IkResult r = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), options, later());
  EXPECT_EQ(r.status, IkStatus::JointLimits) << r.message;
  EXPECT_NE(r.message.find("panda_joint1"), std::string::npos) << r.message;
  EXPECT_TRUE(robot.withinLimits(r.q));
}

TEST(InverseKinematics, FreeAxisLeavesTheRotationAboutItOpen) {
  const RobotModel robot = panda();
  const ToolFrame tool = graspTarget(robot);
  // Hand pointing down (tool z = -world z) at (0.5, 0.2, 0.3), turned 2.5 rad about z: with the
  // rotation about the tool's z free, only the position and the approach direction count.
  const Isometry3d X_WT = poseFromXyzRpy({0.5, 0.2, 0.3}, {M_PI, 0.0, 2.5});
  IkOptions options;
  options.orientation = IkOrientation::FreeAxis;
  options.free_axis_T = Vector3d::UnitZ();
  const IkResult r = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), options, later());
  ASSERT_EQ(r.status, IkStatus::Solved) << r.message;
  const Isometry3d X_WT_got = toolPose(robot, tool, r.q);
  EXPECT_LT((X_WT_got.translation() - X_WT.translation()).norm(), 1e-4);
  EXPECT_GT(X_WT_got.linear().col(2).dot(-Vector3d::UnitZ()), std::cos(1e-3));

  options.orientation = IkOrientation::None;
  const IkResult p = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), options, later());
  ASSERT_EQ(p.status, IkStatus::Solved) << p.message;
  EXPECT_LT((toolPose(robot, tool, p.q).translation() - X_WT.translation()).norm(), 1e-4);
}

TEST(InverseKinematics, SameSeedSameAnswer) {
  const RobotModel robot = panda();
  const ToolFrame tool = graspTarget(robot);
  const Isometry3d X_WT = poseFromXyzRpy({0.4, -0.3, 0.4}, {M_PI, 0.2, 0.7});
  IkOptions options;
  options.seed = 42;
  // Random starts only: the seed configuration is far from the target.
  const IkResult a = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), options, later());
  const IkResult b = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), options, later());
  ASSERT_EQ(a.status, IkStatus::Solved) << a.message;
  EXPECT_EQ(a.attempts, b.attempts);
  EXPECT_EQ(a.q, b.q);  // bitwise
}

TEST(InverseKinematics, PrefersCollisionFreeSolutions) {
  const RobotModel robot = panda();
  const ToolFrame tool = graspTarget(robot);
  const Isometry3d X_WT = poseFromXyzRpy({0.45, 0.0, 0.35}, {M_PI, 0, 0});
  const IkResult free = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), {}, later());
  ASSERT_EQ(free.status, IkStatus::Solved) << free.message;

  // A ball where the first solution has its elbow (link 4): that solution collides now, the
  // arm's redundancy leaves others.
  CollisionScene scene;
  const RobotId id = scene.addRobot(robot);
  const Vector3d p_elbow =
      robot.forwardKinematics(free.q)[robot.linkIndex("panda_link4")].translation();
  const BodyId ball = scene.addBody("ball", BodyKind::Static, {{Sphere{0.06}}},
                                    Isometry3d(Eigen::Translation3d(p_elbow)));
  const IkCollisionCheck check = sceneCollisionCheck(scene, id);
  ASSERT_FALSE(check(free.q).empty());

  const IkResult r = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), {}, later(), check);
  ASSERT_EQ(r.status, IkStatus::Solved) << r.message;
  EXPECT_GE(r.colliding_solutions, 1);  // the seed's attempt finds the elbow-in-ball solution
  scene.setRobotConfiguration(id, r.q);
  for (BodyId b : scene.robotBodies(id)) EXPECT_TRUE(scene.findCollisions(b).empty());
  EXPECT_FALSE(scene.inCollision(scene.findBody("panda/panda_link4"), ball));
  EXPECT_LT((toolPose(robot, tool, r.q).translation() - X_WT.translation()).norm(), 1e-4);
}

TEST(InverseKinematics, TargetInsideAnObstacleHasOnlyCollidingSolutions) {
  const RobotModel robot = panda();
  const ToolFrame tool = graspTarget(robot);
  CollisionScene scene;
  const RobotId id = scene.addRobot(robot);
  const Isometry3d X_WT = poseFromXyzRpy({0.5, 0.0, 0.3}, {M_PI, 0, 0});
  scene.addBody("crate", BodyKind::Static, {{Box{{0.12, 0.12, 0.12}}}},
                Isometry3d(Eigen::Translation3d(0.5, 0.0, 0.3)));
  IkOptions options;
  options.attempts = 5;
  const IkResult r = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), options, later(),
                             sceneCollisionCheck(scene, id));
  EXPECT_EQ(r.status, IkStatus::OnlyColliding) << r.message;
  EXPECT_GE(r.colliding_solutions, 1);
  ASSERT_FALSE(r.collisions.empty());
  EXPECT_NE(r.collisions.front().find("crate"), std::string::npos) << r.collisions.front();
  EXPECT_NE(r.message.find("crate"), std::string::npos) << r.message;
  // The reported solution does reach the target.
  EXPECT_LT((toolPose(robot, tool, r.q).translation() - X_WT.translation()).norm(), 1e-4);
}

TEST(InverseKinematics, FingersClosedAreNotASelfCollision) {
  const RobotModel robot = panda();
  const int left = robot.linkIndex("panda_leftfinger"),
            right = robot.linkIndex("panda_rightfinger");
  EXPECT_EQ(coupledFingerPairs(robot),
            (std::vector<std::pair<int, int>>{{std::min(left, right), std::max(left, right)}}));
  CollisionScene scene;
  const RobotId id = scene.addRobot(robot);
  Eigen::VectorXd q = robot.neutralConfiguration();
  q[7] = 0.0;  // closed: the finger meshes overlap by 0.26 mm
  scene.setRobotConfiguration(id, q);
  const BodyId bl = scene.findBody("panda/panda_leftfinger"),
               br = scene.findBody("panda/panda_rightfinger");
  EXPECT_TRUE(scene.inCollision(bl, br));
  EXPECT_FALSE(scene.isCollisionAllowed(bl, br));
  const IkCollisionCheck check = sceneCollisionCheck(scene, id);
  EXPECT_TRUE(scene.isCollisionAllowed(bl, br));
  EXPECT_TRUE(check(q).empty());
}

TEST(InverseKinematics, MobileManipulatorMovesItsBaseToReach) {
  const RobotModel robot = panda(BaseType::Planar);
  ASSERT_EQ(robot.numDofs(), 11);
  const ToolFrame tool = graspTarget(robot);
  // 2 m away: out of the arm's reach from the origin, the base has to move.
  const Isometry3d X_WT = poseFromXyzRpy({2.0, 1.0, 0.4}, {M_PI, 0, 0.3});
  IkOptions options;
  options.attempts = 10;
  const IkResult r = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), options, later());
  ASSERT_EQ(r.status, IkStatus::Solved) << r.message;
  const Isometry3d X_WT_got = toolPose(robot, tool, r.q);
  EXPECT_LT((X_WT_got.translation() - X_WT.translation()).norm(), 1e-4);
  EXPECT_LT(angleBetween(X_WT_got.linear(), X_WT.linear()), 1e-3);
  EXPECT_GT(Vector2d(r.q[0], r.q[1]).norm(), 1.0);
  EXPECT_TRUE(robot.withinLimits(r.q));

  // Base fixed where it is (only the arm's dofs): the same target is out of reach.
  options.dofs = {3, 4, 5, 6, 7, 8, 9};
  options.attempts = 3;
  const IkResult arm_only =
      solveIk(robot, tool, X_WT, robot.neutralConfiguration(), options, later());
  EXPECT_EQ(arm_only.status, IkStatus::Unreachable) << arm_only.message;
}

TEST(InverseKinematics, DeadlineStopsCleanly) {
  const RobotModel robot = panda();
  const ToolFrame tool = graspTarget(robot);
  const Isometry3d X_WT = poseFromXyzRpy({2.0, 0.0, 0.5}, {0, 0, 0});
  const IkResult r = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), {}, Clock::now());
  EXPECT_EQ(r.status, IkStatus::Timeout);
  EXPECT_EQ(r.q, robot.neutralConfiguration());
  // A deadline during the attempts: 1000 full attempts at a target 2 m away (the dofs given
  // explicitly skip the reach bound) take seconds.
  IkOptions many;
  many.attempts = 1000;
  many.dofs = {0, 1, 2, 3, 4, 5, 6};
  const auto t0 = Clock::now();
  const IkResult cut = solveIk(robot, tool, X_WT, robot.neutralConfiguration(), many, later(0.05));
  EXPECT_EQ(cut.status, IkStatus::Timeout) << cut.message;
  EXPECT_LT(cut.attempts, 1000);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0);
}

TEST(InverseKinematics, MisuseThrows) {
  const RobotModel robot = panda();
  const ToolFrame tool = graspTarget(robot);
  const Isometry3d X_WT = poseFromXyzRpy({0.5, 0, 0.3}, {M_PI, 0, 0});
  EXPECT_THROW(solveIk(robot, tool, X_WT, Eigen::VectorXd::Zero(3), {}, later()), GeometryError);
  EXPECT_THROW(
      solveIk(robot, {99, Isometry3d::Identity()}, X_WT, robot.neutralConfiguration(), {}, later()),
      GeometryError);
  IkOptions bad;
  bad.dofs = {12};
  EXPECT_THROW(solveIk(robot, tool, X_WT, robot.neutralConfiguration(), bad, later()),
               GeometryError);
  bad = IkOptions{};
  bad.orientation = IkOrientation::FreeAxis;
  bad.free_axis_T = Vector3d::Zero();
  EXPECT_THROW(solveIk(robot, tool, X_WT, robot.neutralConfiguration(), bad, later()),
               GeometryError);
  Isometry3d nan = X_WT;
  nan.translation().x() = std::nan("");
  EXPECT_THROW(solveIk(robot, tool, nan, robot.neutralConfiguration(), {}, later()), GeometryError);
}

}  // namespace
}  // namespace weave::geometry
