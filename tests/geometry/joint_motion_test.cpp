#include "weave/geometry/joint_motion.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "weave/geometry/collision_scene.h"
#include "weave/geometry/grasps.h"
#include "weave/geometry/inverse_kinematics.h"
#include "weave/geometry/robot_model.h"

namespace weave::geometry {
namespace {

using Clock = std::chrono::steady_clock;
const std::string kPandaUrdf = WEAVE_SOURCE_DIR "/examples/robots/franka_panda/panda.urdf";

Clock::time_point later(double seconds = 30.0) {
  return Clock::now() + std::chrono::milliseconds(static_cast<long>(seconds * 1000));
}

// The Panda at the origin on a table whose top is z = 0.
struct TableScene {
  RobotModel panda = RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, Isometry3d::Identity());
  CollisionScene scene;
  RobotId robot = -1;
  BodyId table = -1;
  ToolFrame tool;

  TableScene() {
    robot = scene.addRobot(panda);
    table = scene.addBody("table", BodyKind::Static, {{Box{{1.2, 1.4, 0.1}}}},
                          Isometry3d(Eigen::Translation3d(0.4, 0.0, -0.05)));
    scene.allowCollision(table, scene.findBody("panda/panda_link0"));
    tool = {panda.linkIndex("panda_grasptarget"), Isometry3d::Identity()};
  }

  // The hand pointing down with its TCP at p_W, fingers open 3 cm each.
  Eigen::VectorXd handDownAt(const Vector3d& p_W, double yaw = 0.0) const {
    Eigen::VectorXd seed = panda.neutralConfiguration();
    seed[7] = 0.03;
    const IkResult r =
        solveIk(panda, tool, poseFromXyzRpy(p_W, {M_PI, 0, yaw}), seed, IkOptions{}, later());
    EXPECT_EQ(r.status, IkStatus::Solved) << r.message;
    return r.q;
  }

  BodyId addBox(const std::string& name, BodyKind kind, const Vector3d& size, const Vector3d& p) {
    return scene.addBody(name, kind, {{Box{size}}}, Isometry3d(Eigen::Translation3d(p)));
  }

  // Independent replay: every state at a 0.005 rad resolution, each robot link and attached
  // body checked against everything.
  bool pathCollisionFree(const std::vector<Eigen::VectorXd>& path, BodyId held = -1) {
    const Eigen::VectorXd saved = scene.robotConfiguration(robot);
    bool ok = true;
    for (size_t k = 0; ok && k + 1 < path.size(); ++k) {
      const int n = jointSegmentsFor(path[k], path[k + 1], 0.005);
      for (int i = 0; ok && i <= n; ++i) {
        scene.setRobotConfiguration(robot, path[k] + (path[k + 1] - path[k]) * (double(i) / n));
        for (BodyId b : scene.robotBodies(robot)) ok = ok && scene.findCollisions(b).empty();
        if (held >= 0) ok = ok && scene.findCollisions(held).empty();
      }
    }
    scene.setRobotConfiguration(robot, saved);
    return ok;
  }
};

JointPlannerOptions fastOptions() {
  JointPlannerOptions o;
  o.max_iterations = 2000;
  o.step_rad = 0.02;
  return o;
}

TEST(JointMotion, DefaultDofsAreTheArmJoints) {
  TableScene t;
  JointMotionPlanner planner(t.scene, t.robot, {}, fastOptions());
  EXPECT_EQ(planner.dofs(), (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
  const RobotModel mobile =
      RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Planar, Isometry3d::Identity());
  CollisionScene scene;
  const RobotId id = scene.addRobot(mobile);
  JointMotionPlanner arm(scene, id, {}, fastOptions());
  EXPECT_EQ(arm.dofs(), (std::vector<int>{3, 4, 5, 6, 7, 8, 9}));
  EXPECT_THROW(JointMotionPlanner(scene, id, {0}, fastOptions()), GeometryError);  // x: no limits
  EXPECT_EQ(jointSegmentsFor(Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, -0.05), 0.02), 5);
}

TEST(JointMotion, PathAroundAWallOnTheTable) {
  TableScene t;
  const Eigen::VectorXd a = t.handDownAt({0.45, -0.3, 0.15});
  const Eigen::VectorXd b = t.handDownAt({0.45, 0.3, 0.15});
  t.addBox("wall", BodyKind::Static, {0.4, 0.04, 0.45}, {0.45, 0.0, 0.225});
  JointMotionPlanner planner(t.scene, t.robot, {}, fastOptions());
  ASSERT_TRUE(planner.isValid(a));
  ASSERT_TRUE(planner.isValid(b));
  EXPECT_FALSE(planner.isMotionValid(a, b));  // straight through the wall

  const JointResult r = planner.plan(a, b, later());
  ASSERT_EQ(r.status, JointStatus::Found) << r.message;
  ASSERT_GE(r.path.size(), 3u);
  EXPECT_EQ(r.path.front(), a);
  EXPECT_EQ(r.path.back(), b);
  for (const Eigen::VectorXd& q : r.path) {
    EXPECT_TRUE(t.panda.withinLimits(q));
    EXPECT_EQ(q[7], a[7]);  // fingers fixed
  }
  EXPECT_TRUE(t.pathCollisionFree(r.path));
  // The hand went over the wall (0.45 m high) or around it: somewhere it is above or beside it.
  bool cleared = false;
  for (const Eigen::VectorXd& q : r.path) {
    const Vector3d p = toolPose(t.panda, t.tool, q).translation();
    cleared = cleared || p.z() > 0.45 || p.x() < 0.25 || p.x() > 0.65;
  }
  EXPECT_TRUE(cleared);
  // The scene is as it was.
  EXPECT_EQ(t.scene.robotConfiguration(t.robot), t.panda.neutralConfiguration());
}

TEST(JointMotion, SameSeedSamePath) {
  auto run = [](std::uint32_t seed) {
    TableScene t;
    const Eigen::VectorXd a = t.handDownAt({0.45, -0.3, 0.15});
    const Eigen::VectorXd b = t.handDownAt({0.45, 0.3, 0.15});
    t.addBox("wall", BodyKind::Static, {0.4, 0.04, 0.45}, {0.45, 0.0, 0.225});
    JointPlannerOptions o = fastOptions();
    o.seed = seed;
    o.shortcut = false;  // compare the raw RRTConnect paths
    JointMotionPlanner planner(t.scene, t.robot, {}, o);
    return planner.plan(a, b, later());
  };
  const JointResult x = run(5), y = run(5);
  ASSERT_EQ(x.status, JointStatus::Found) << x.message;
  ASSERT_EQ(x.path.size(), y.path.size());
  for (size_t i = 0; i < x.path.size(); ++i) EXPECT_EQ(x.path[i], y.path[i]) << i;
}

// Only joint 1 moves: the stretched arm sweeps a circle, and whatever stands in it blocks.
struct Sweep {
  TableScene t;
  Eigen::VectorXd a, b;
  Sweep() {
    a = t.panda.neutralConfiguration();
    a << -1.0, 0.3, 0.0, -1.6, 0.0, 1.9, 0.785, 0.02;
    b = a;
    b[0] = 1.0;
  }
  Vector3d handAt(double joint1) const {
    Eigen::VectorXd q = a;
    q[0] = joint1;
    return toolPose(t.panda, t.tool, q).translation();
  }
};

TEST(JointMotion, BlockedMotionNamesItsBlocker) {
  Sweep s;
  const Vector3d mid = s.handAt(0.0);
  const BodyId block = s.t.addBox("block", BodyKind::Movable, {0.06, 0.06, 0.06}, mid);
  const BodyId decoy =
      s.t.addBox("decoy", BodyKind::Movable, {0.06, 0.06, 0.06}, {-0.4, 0.5, 0.03});
  JointPlannerOptions o = fastOptions();
  o.max_iterations = 200;
  JointMotionPlanner planner(s.t.scene, s.t.robot, {0}, o);
  const JointResult r = planner.plan(s.a, s.b, later());
  ASSERT_EQ(r.status, JointStatus::Blocked) << r.message;
  EXPECT_EQ(r.blockers, (std::vector<BodyId>{block}));
  EXPECT_NE(r.message.find("block"), std::string::npos) << r.message;
  EXPECT_TRUE(r.path.empty());
  EXPECT_TRUE(s.t.scene.isEnabled(block));  // restored
  EXPECT_TRUE(s.t.scene.isEnabled(decoy));

  // Without the block, the same sweep is free.
  s.t.scene.setEnabled(block, false);
  const JointResult free = planner.plan(s.a, s.b, later());
  EXPECT_EQ(free.status, JointStatus::Found) << free.message;
  EXPECT_TRUE(s.t.pathCollisionFree(free.path));
}

TEST(JointMotion, StaticWorldBlockHasNoBlockers) {
  Sweep s;
  s.t.addBox("post", BodyKind::Static, {0.06, 0.06, 0.06}, s.handAt(0.2));
  s.t.addBox("cup", BodyKind::Movable, {0.06, 0.06, 0.06}, s.handAt(-0.3));
  JointPlannerOptions o = fastOptions();
  o.max_iterations = 200;
  JointMotionPlanner planner(s.t.scene, s.t.robot, {0}, o);
  const JointResult r = planner.plan(s.a, s.b, later());
  ASSERT_EQ(r.status, JointStatus::Blocked) << r.message;
  EXPECT_TRUE(r.blockers.empty());  // the post alone blocks: the cup is not needed
  EXPECT_NE(r.message.find("static world"), std::string::npos) << r.message;
}

TEST(JointMotion, CollidingGoalIsInvalidAndNamesTheBodies) {
  Sweep s;
  const BodyId block = s.t.addBox("block", BodyKind::Movable, {0.06, 0.06, 0.06}, s.handAt(1.0));
  JointMotionPlanner planner(s.t.scene, s.t.robot, {0}, fastOptions());
  const JointResult r = planner.plan(s.a, s.b, later());
  ASSERT_EQ(r.status, JointStatus::InvalidGoal) << r.message;
  EXPECT_EQ(r.blockers, (std::vector<BodyId>{block}));
  ASSERT_FALSE(r.collisions.empty());
  EXPECT_NE(r.collisions.front().find("block"), std::string::npos) << r.collisions.front();
  EXPECT_THROW(planner.plan(s.a, Eigen::VectorXd::Zero(3), later()), GeometryError);
  Eigen::VectorXd other_fingers = s.b;
  other_fingers[7] = 0.0;  // not planned, but different
  EXPECT_THROW(planner.plan(s.a, other_fingers, later()), GeometryError);
}

TEST(JointMotion, DeadlineIsHonoured) {
  Sweep s;
  s.t.addBox("block", BodyKind::Movable, {0.06, 0.06, 0.06}, s.handAt(0.0));
  JointPlannerOptions o = fastOptions();
  o.max_iterations = 100000000;  // would run for hours
  JointMotionPlanner planner(s.t.scene, s.t.robot, {0}, o);
  const auto t0 = Clock::now();
  const JointResult r = planner.plan(s.a, s.b, later(0.1));
  EXPECT_EQ(r.status, JointStatus::Timeout) << r.message;
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0);
  EXPECT_EQ(planner.plan(s.a, s.b, Clock::now()).status, JointStatus::Timeout);
}

TEST(JointMotion, CarriesABoxAttachedToTheHand) {
  TableScene t;
  // A 5 cm box on the table, taken with its generated top grasp.
  const Vector3d size(0.05, 0.05, 0.05);
  const Isometry3d X_WO(Eigen::Translation3d(0.45, -0.3, 0.025 + 1e-4));
  const BodyId box = t.scene.addBody("box", BodyKind::Movable, {{Box{size}}}, X_WO);
  const GeneratedGrasps grasps = generateGrasps(Box{size}, GraspOptions{}, pandaGripper());
  ASSERT_EQ(grasps.grasps.front().name, "top_0");
  const Grasp grasp = grasps.grasps.front();
  Eigen::VectorXd seed = t.panda.neutralConfiguration();
  seed[7] = 0.025;  // closed on the 5 cm box
  const IkResult pick = solveIk(t.panda, t.tool, X_WO * grasp.X_OG, seed, IkOptions{}, later());
  ASSERT_EQ(pick.status, IkStatus::Solved) << pick.message;
  t.scene.setRobotConfiguration(t.robot, pick.q);
  attachHeld(t.scene, box, t.robot, t.panda.linkIndex("panda_hand"));
  EXPECT_TRUE(t.scene.isCollisionAllowed(box, t.scene.findBody("panda/panda_leftfinger")));

  JointMotionPlanner planner(t.scene, t.robot, {}, fastOptions());
  // Lift it straight up 15 cm.
  const CartesianResult lift = planner.planStraightLine(t.tool, pick.q, {0, 0, 0.15}, {}, later());
  ASSERT_EQ(lift.status, CartesianStatus::Found) << lift.message;
  const Eigen::VectorXd up = lift.path.back();

  // Carry it over the wall to the other side, put down 5 cm above the table.
  t.addBox("wall", BodyKind::Static, {0.4, 0.04, 0.45}, {0.45, 0.0, 0.225});
  Eigen::VectorXd goal_seed = up;
  goal_seed[0] = -goal_seed[0];  // the mirror image across the wall, near the goal
  IkOptions ik;
  const Isometry3d X_WO_goal(Eigen::Translation3d(0.45, 0.3, 0.075));
  const IkResult down = solveIk(t.panda, t.tool, X_WO_goal * grasp.X_OG, goal_seed, ik, later());
  ASSERT_EQ(down.status, IkStatus::Solved) << down.message;
  const JointResult r = planner.plan(up, down.q, later());
  ASSERT_EQ(r.status, JointStatus::Found) << r.message;
  EXPECT_TRUE(t.pathCollisionFree(r.path, box));
  // The box moved with the hand: at the goal it is where the grasp says.
  t.scene.setRobotConfiguration(t.robot, r.path.back());
  EXPECT_LT((t.scene.bodyPose(box).translation() - X_WO_goal.translation()).norm(), 1e-3);

  // 3 cm lower the box would be in the table, though the fingers alone are not.
  const IkResult low =
      solveIk(t.panda, t.tool, Isometry3d(Eigen::Translation3d(0.45, 0.3, 0.02)) * grasp.X_OG,
              down.q, ik, later());
  ASSERT_EQ(low.status, IkStatus::Solved);
  std::vector<std::string> hits;
  EXPECT_FALSE(planner.isValid(low.q, &hits));
  ASSERT_FALSE(hits.empty());
  EXPECT_NE(hits.front().find("box"), std::string::npos) << hits.front();
  EXPECT_NE(hits.front().find("table"), std::string::npos) << hits.front();
  const JointResult into = planner.plan(up, low.q, later());
  EXPECT_EQ(into.status, JointStatus::InvalidGoal) << into.message;
  detachHeld(t.scene, box, t.robot, t.panda.linkIndex("panda_hand"));
  EXPECT_FALSE(t.scene.isCollisionAllowed(box, t.scene.findBody("panda/panda_leftfinger")));
  t.scene.setEnabled(box, false);
  EXPECT_TRUE(planner.isValid(low.q));  // without the box
}

TEST(JointMotion, MobileManipulatorPlansItsArmWithTheBaseFixed) {
  const RobotModel mobile =
      RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Planar, Isometry3d::Identity());
  CollisionScene scene;
  const RobotId id = scene.addRobot(mobile);
  Eigen::VectorXd a = mobile.neutralConfiguration();
  a.head<3>() << 1.0, 2.0, M_PI / 2;
  Eigen::VectorXd b = a;
  b[3] += 1.5;  // panda_joint1
  b[6] -= 0.5;  // panda_joint4
  // A post where the hand passes when both joints move together.
  const ToolFrame tool{mobile.linkIndex("panda_grasptarget"), Isometry3d::Identity()};
  Eigen::VectorXd mid = a + 0.5 * (b - a);
  scene.addBody("post", BodyKind::Static, {{Cylinder{0.05, 3.0}}},
                Isometry3d(Eigen::Translation3d(toolPose(mobile, tool, mid).translation())));
  JointMotionPlanner planner(scene, id, {}, fastOptions());
  EXPECT_FALSE(planner.isMotionValid(a, b));
  const JointResult r = planner.plan(a, b, later());
  ASSERT_EQ(r.status, JointStatus::Found) << r.message;
  for (const Eigen::VectorXd& q : r.path) EXPECT_EQ(q.head<3>(), a.head<3>());
  for (size_t k = 0; k + 1 < r.path.size(); ++k)
    EXPECT_TRUE(planner.isMotionValid(r.path[k], r.path[k + 1]));
}

TEST(JointMotion, StraightLineRetreatFollowsTheLine) {
  TableScene t;
  const Eigen::VectorXd q0 = t.handDownAt({0.5, 0.0, 0.1}, 0.4);
  JointMotionPlanner planner(t.scene, t.robot, {}, fastOptions());
  const Isometry3d X0 = toolPose(t.panda, t.tool, q0);
  const Vector3d d(0.0, 0.0, 0.12);
  const CartesianResult r = planner.planStraightLine(t.tool, q0, d, {}, later());
  ASSERT_EQ(r.status, CartesianStatus::Found) << r.message;
  EXPECT_EQ(r.fraction, 1.0);
  ASSERT_EQ(r.path.size(), 25u);  // 12 cm at 5 mm, plus the start
  for (size_t i = 0; i < r.path.size(); ++i) {
    const Isometry3d X = toolPose(t.panda, t.tool, r.path[i]);
    const Vector3d expected = X0.translation() + d * (double(i) / 24);
    EXPECT_LT((X.translation() - expected).norm(), 1e-4) << i;
    EXPECT_LT(Eigen::AngleAxisd(X.linear().transpose() * X0.linear()).angle(), 1e-3) << i;
    if (i > 0) {
      EXPECT_LE((r.path[i] - r.path[i - 1]).cwiseAbs().maxCoeff(), 0.1) << i;
    }
  }
  EXPECT_TRUE(t.pathCollisionFree(r.path));
}

TEST(JointMotion, StraightLineStopsAtABlockerOrBeyondReach) {
  TableScene t;
  const Eigen::VectorXd q0 = t.handDownAt({0.5, 0.0, 0.1});
  const BodyId block = t.addBox("block", BodyKind::Movable, {0.05, 0.05, 0.05}, {0.5, 0.15, 0.1});
  JointMotionPlanner planner(t.scene, t.robot, {}, fastOptions());
  const CartesianResult r = planner.planStraightLine(t.tool, q0, {0, 0.2, 0}, {}, later());
  ASSERT_EQ(r.status, CartesianStatus::Collision) << r.message;
  EXPECT_EQ(r.blockers, (std::vector<BodyId>{block}));
  EXPECT_GT(r.fraction, 0.1);
  EXPECT_LT(r.fraction, 0.75);
  EXPECT_TRUE(t.pathCollisionFree(r.path));

  // The same move with the block allowed to touch the robot's bodies goes through.
  CartesianOptions allow;
  for (BodyId b : t.scene.robotBodies(t.robot)) allow.allowed_pairs.emplace_back(block, b);
  EXPECT_EQ(planner.planStraightLine(t.tool, q0, {0, 0.2, 0}, allow, later()).status,
            CartesianStatus::Found);
  EXPECT_FALSE(t.scene.isCollisionAllowed(block, t.scene.robotBodies(t.robot).back()));

  // 1.5 m out: the arm stretches towards its singularity, where the joints start to jump.
  const CartesianResult far = planner.planStraightLine(t.tool, q0, {1.5, 0, 0}, {}, later());
  EXPECT_EQ(far.status, CartesianStatus::Discontinuous) << far.message;
  EXPECT_LT(far.fraction, 0.5);
  EXPECT_NE(far.message.find("jumps"), std::string::npos) << far.message;
  // Jumps allowed: it goes on until IK fails, at the arm's reach.
  CartesianOptions jumpy;
  jumpy.max_joint_step_rad = 10.0;
  const CartesianResult beyond = planner.planStraightLine(t.tool, q0, {1.5, 0, 0}, jumpy, later());
  EXPECT_EQ(beyond.status, CartesianStatus::IkFailed) << beyond.message;
  EXPECT_GE(beyond.fraction, far.fraction);
  EXPECT_LT(beyond.fraction, 0.6);  // the hand starts 0.5 m out, the arm reaches about 0.85 m
}

}  // namespace
}  // namespace weave::geometry
