#include <gtest/gtest.h>

#include "support/temp_dir_test.h"
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "weave/solver/plan.h"

namespace weave {
namespace {

namespace fs = std::filesystem;
using geometry::poseFromXyzRpy;

// A 3 m x 2 m room. A wall (x = 1.6, y 0..0.8) and a post (x = 1.6, y 1.2..1.4) leave a 0.4 m
// gap at y = 1; box1 is on the floor at (1.0, 1.0), box2 next to the goal area (x 2.2..2.8).
// The robot is a disk of radius 0.15 starting at (0.4, 1.0); it reaches 0.3 m.
const char* kRoom = R"(weave: 1
name: room
world:
  floor: {min: [0, 0], max: [3, 2]}
  obstacles:
    - {name: wall, shape: {box: [0.05, 0.8, 0.5]}, pose: [1.6, 0.4, 0.25, 0, 0, 0]}
    - {name: post, shape: {box: [0.1, 0.2, 0.5]}, pose: [1.6, 1.3, 0.25, 0, 0, 0]}
regions:
  - {name: goal_area, box: {min: [2.2, 0.6], max: [2.8, 1.4]}}
objects:
  - {name: box1, shape: {box: [0.1, 0.1, 0.1]}, pose: [1.0, 1.0, 0]}
  - {name: box2, shape: {box: [0.1, 0.1, 0.1]}, pose: [2.6, 1.25, 0]}
robots:
  - {name: bot, footprint: {radius: 0.15}, height: 0.5, start: [0.4, 1.0, 0]}
goals:
  - {object: box1, in: goal_area}
)";

class ValidateTest : public weave::testing::TempDirTest {
 protected:
  Problem load(const std::string& text) { return loadProblem(write("p.yaml", text)); }
};

PlanAction transit(int step, std::vector<Eigen::Vector3d> path) {
  PlanAction a;
  a.type = ActionType::Transit;
  a.step = step;
  a.robot = "bot";
  a.path = std::move(path);
  return a;
}

PlanAction pick(int step, const std::string& object, const Eigen::Vector3d& base, const Isometry3d& X_WO,
                const Isometry3d& X_BO) {
  PlanAction a;
  a.type = ActionType::Pick;
  a.step = step;
  a.robot = "bot";
  a.object = object;
  a.grasp = "side0";
  a.base = base;
  a.X_WO = X_WO;
  a.X_BO = X_BO;
  return a;
}

PlanAction transfer(int step, const std::string& object, const Isometry3d& X_BO, std::vector<Eigen::Vector3d> path) {
  PlanAction a = transit(step, std::move(path));
  a.type = ActionType::Transfer;
  a.object = object;
  a.grasp = "side0";
  a.X_BO = X_BO;
  return a;
}

PlanAction place(int step, const std::string& object, const Eigen::Vector3d& base, const Isometry3d& X_WO,
                 const Isometry3d& X_BO) {
  PlanAction a = pick(step, object, base, X_WO, X_BO);
  a.type = ActionType::Place;
  a.placement = "goal_area#0";
  return a;
}

bool startsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Isometry3d at(double x, double y, double z, double yaw = 0.0) { return poseFromXyzRpy({x, y, z}, {0, 0, yaw}); }

// Carried in front of the robot, its bottom at the carry height 0.25.
const Isometry3d kAhead = at(0.22, 0.0, 0.30);
// Carried on the robot's left: at y = 1 the box spans y 1.17..1.27 and meets the post.
const Isometry3d kLeft = at(0.0, 0.22, 0.30);

const Eigen::Vector3d kStart(0.4, 1.0, 0.0);
const Eigen::Vector3d kPickBase(0.7, 1.0, 0.0);
const Eigen::Vector3d kPlaceBase(2.2, 1.0, 0.0);

// Fetch box1 through the gap and put it in the goal area.
Plan validPlan() {
  Plan plan;
  plan.problem = "room";
  plan.actions = {
      transit(1, {kStart, kPickBase}),
      pick(1, "box1", kPickBase, at(1.0, 1.0, 0.05), kAhead),
      transfer(1, "box1", kAhead, {kPickBase, {1.5, 1.0, 0.3}, {1.9, 1.0, -0.2}, kPlaceBase}),
      place(1, "box1", kPlaceBase, at(2.5, 1.0, 0.05, 0.3), kAhead),
  };
  return plan;
}

TEST_F(ValidateTest, PickTransferPlaceIsValid) {
  const Problem p = load(kRoom);
  const ValidationResult v = validatePlan(p, validPlan());
  EXPECT_TRUE(v.ok) << v.message;
  EXPECT_EQ(v.action, -1);
  EXPECT_EQ(v.message, "valid: 4 actions, goals reached");
}

TEST_F(ValidateTest, TransitThroughAWall) {
  const Problem p = load(kRoom);
  Plan plan;
  plan.actions = {transit(1, {kStart, {0.4, 0.4, 0.0}, {2.0, 0.4, 0.0}})};
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, 0);
  // The robot's edge reaches the wall's face (x = 1.575) when its center is at x = 1.425.
  EXPECT_TRUE(startsWith(v.message, "action 0 (transit, step 1): at waypoint 1 + 0.64 of the segment, ")) << v.message;
  EXPECT_TRUE(endsWith(v.message, ", 'bot/base' collides with 'wall'")) << v.message;
}

TEST_F(ValidateTest, PathMustStartAtTheCurrentBase) {
  const Problem p = load(kRoom);
  Plan plan = validPlan();
  plan.actions[0].path.front().x() += 0.01;
  ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, 0);
  EXPECT_NE(v.message.find("the path starts at (0.410, 1.000, 0.000) but the robot is at (0.400, 1.000, 0.000)"),
            std::string::npos)
      << v.message;

  // The same for a transfer that starts somewhere else than the pick.
  plan = validPlan();
  plan.actions[2].path.front().y() += 0.05;
  v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 2) << v.message;
  EXPECT_NE(v.message.find("action 2 (transfer, step 1, box1): the path starts at"), std::string::npos) << v.message;

  // Angles compare modulo 2 pi.
  plan = validPlan();
  plan.actions[0].path = {{0.4, 1.0, 2 * M_PI}, kPickBase};
  EXPECT_TRUE(validatePlan(p, plan).ok);
}

TEST_F(ValidateTest, PickOutOfReach) {
  const Problem p = load(kRoom);
  Plan plan = validPlan();
  // From (0.5, 1): the robot's edge is at 0.65, the box's near face at 0.95.
  const Eigen::Vector3d far(0.49, 1.0, 0.0);
  plan.actions[0].path.back() = far;
  plan.actions[1].base = far;
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, 1);
  EXPECT_NE(v.message.find("action 1 (pick, step 1, box1): out of reach: the robot is 0.310 m from box1"),
            std::string::npos)
      << v.message;

  // Just within reach: allowed.
  const Eigen::Vector3d edge(0.501, 1.0, 0.0);
  plan.actions[0].path.back() = edge;
  plan.actions[1].base = edge;
  plan.actions[2].path.front() = edge;
  EXPECT_TRUE(validatePlan(p, plan).ok) << validatePlan(p, plan).message;
}

TEST_F(ValidateTest, PickOfAnObjectNotAtThatPose) {
  const Problem p = load(kRoom);
  Plan plan = validPlan();
  plan.actions[1].X_WO = at(1.0, 1.0, 0.05, 0.2);
  ValidationResult v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 1);
  EXPECT_NE(v.message.find("box1 is not at X_WO (1.000, 1.000, 0.050): it is at (1.000, 1.000, 0.050) (rotated)"),
            std::string::npos)
      << v.message;

  plan.actions[1].X_WO = at(1.05, 1.0, 0.05);
  v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 1);
  EXPECT_NE(v.message.find("box1 is not at X_WO (1.050, 1.000, 0.050)"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, TransferCollidesOnlyBecauseOfTheCarriedObject) {
  const std::vector<Eigen::Vector3d> through_gap = {kPickBase, kPlaceBase};
  // The robot alone passes the gap between wall and post (box1 moved out of its way).
  std::string room = kRoom;
  const std::string box1_pose = "pose: [1.0, 1.0, 0]";
  room.replace(room.find(box1_pose), box1_pose.size(), "pose: [1.0, 0.3, 0]");
  Plan alone;
  alone.actions = {transit(1, {kStart, kPickBase}), transit(1, through_gap)};
  ValidationResult v = validatePlan(load(room), alone);
  EXPECT_EQ(v.action, -1) << v.message;
  EXPECT_NE(v.message.find("goal not reached"), std::string::npos) << v.message;

  const Problem p = load(kRoom);

  // Carrying box1 on its left side, the box meets the post.
  Plan plan;
  plan.actions = {transit(1, {kStart, kPickBase}), pick(1, "box1", kPickBase, at(1.0, 1.0, 0.05), kLeft),
                  transfer(1, "box1", kLeft, through_gap)};
  v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, 2);
  // The box's corner reaches the post (x = 1.55) when the robot is at x = 1.5.
  EXPECT_TRUE(startsWith(v.message, "action 2 (transfer, step 1, box1): at waypoint 0 + 0.53 of the segment, "))
      << v.message;
  EXPECT_TRUE(endsWith(v.message, ", carried 'box1' collides with 'post'")) << v.message;
}

TEST_F(ValidateTest, TransferMustKeepThePicksCarriedPose) {
  const Problem p = load(kRoom);
  Plan plan = validPlan();
  plan.actions[2].X_BO = at(0.23, 0.0, 0.30);
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 2);
  EXPECT_NE(v.message.find("is not the carried pose of the pick"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, PlaceFloatingAboveTheFloor) {
  const Problem p = load(kRoom);
  Plan plan = validPlan();
  plan.actions[3].X_WO = at(2.5, 1.0, 0.10);  // bottom 5 cm above the floor
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, 3);
  EXPECT_NE(v.message.find("action 3 (place, step 1, box1): placed at X_WO, box1 at (2.500, 1.000, 0.100) does not "
                           "rest on the floor, a region or a container (its bottom is at z = 0.050 m)"),
            std::string::npos)
      << v.message;
}

TEST_F(ValidateTest, PlaceOverlappingAnotherObject) {
  const Problem p = load(kRoom);
  Plan plan = validPlan();
  plan.actions[3].X_WO = at(2.55, 1.2, 0.05);  // box2 spans 2.55..2.65 x 1.2..1.3
  ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, 3);
  EXPECT_NE(v.message.find("placed at X_WO, 'box1' penetrates 'box2'"), std::string::npos) << v.message;

  // Touching it face to face is fine (resting contact).
  plan.actions[3].X_WO = at(2.5, 1.25, 0.05);
  v = validatePlan(p, plan);
  EXPECT_TRUE(v.ok) << v.message;
}

TEST_F(ValidateTest, PlanEndsWithTheGoalNotReached) {
  const Problem p = load(kRoom);
  Plan plan = validPlan();
  plan.actions[3].X_WO = at(2.1, 0.6, 0.05);  // on the floor, outside the goal area
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, -1);
  EXPECT_EQ(v.message, "goal not reached: box1 is not in goal_area (it is at (2.100, 0.600, 0.050))");
}

TEST_F(ValidateTest, PlanEndsHolding) {
  const Problem p = load(kRoom);
  Plan plan = validPlan();
  plan.actions.pop_back();
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, -1);
  EXPECT_EQ(v.message, "plan ends holding box1 (robot bot)");
}

TEST_F(ValidateTest, ThinWallSteppedOverByACoarseCheck) {
  // A 5 mm wall (x 1.5075..1.5125) whose end pokes 0.1 mm into the band the robot sweeps along
  // y = 1: the disk overlaps it only while its center is within 8 mm of x = 1.51, so the samples
  // of a 2 cm interpolation (x = 1.50, 1.52) straddle it. The path crosses it in one segment.
  const std::string text = R"(weave: 1
name: thin
world:
  floor: {min: [0, 0], max: [3, 2]}
  obstacles:
    - {name: sheet, shape: {box: [0.005, 0.6, 0.5]}, pose: [1.51, 1.4499, 0.25, 0, 0, 0]}
robots:
  - {name: bot, footprint: {radius: 0.15}, height: 0.5, start: [1.0, 1.0, 0]}
goals:
  - {robot: bot, at: [2.0, 1.0, 0]}
)";
  const Problem p = load(text);
  Plan plan;
  plan.actions = {transit(1, {{1.0, 1.0, 0.0}, {2.0, 1.0, 0.0}})};
  ValidationOptions coarse;
  coarse.step_m = 0.02;
  EXPECT_TRUE(validatePlan(p, plan, coarse).ok) << "the premise: 2 cm steps miss the sheet";
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, 0);
  EXPECT_TRUE(startsWith(v.message, "action 0 (transit, step 1): at waypoint 0 + 0.5")) << v.message;
  EXPECT_TRUE(endsWith(v.message, " of the segment, 'bot/base' collides with 'sheet'")) << v.message;
}

TEST_F(ValidateTest, RotationInPlaceIsCheckedAlongTheShorterArc) {
  // A rectangular robot 0.6 m long turning in place next to a wall. From theta = 0.1 to
  // theta = -0.1 + 2 pi the shorter arc passes theta = 0 (clear), the longer one pi / 2 (wall).
  const std::string text = R"(weave: 1
name: turn
world:
  floor: {min: [0, 0], max: [3, 2]}
  obstacles:
    - {name: wall, shape: {box: [2.0, 0.05, 0.5]}, pose: [1.0, 1.3, 0.25, 0, 0, 0]}
robots:
  - {name: bot, footprint: {polygon: [[-0.3, -0.1], [0.3, -0.1], [0.3, 0.1], [-0.3, 0.1]]}, height: 0.5, start: [1.0, 1.0, 0.1]}
)";
  const Problem p = load(text);
  Plan plan;
  plan.actions = {transit(1, {{1.0, 1.0, 0.1}, {1.0, 1.0, 2 * M_PI - 0.1}})};
  EXPECT_TRUE(validatePlan(p, plan).ok) << validatePlan(p, plan).message;
  plan.actions = {transit(1, {{1.0, 1.0, 0.1}, {1.0, 1.0, M_PI / 2}})};
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 0);
  EXPECT_NE(v.message.find("'bot/base' collides with 'wall'"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, LeavingTheFloor) {
  const Problem p = load(kRoom);
  Plan plan;
  plan.actions = {transit(1, {kStart, {0.1, 1.0, 0.0}})};
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 0);
  EXPECT_NE(v.message.find("'bot/base' leaves the floor"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, CarriedObjectLeavingTheFloor) {
  const Problem p = load(kRoom);
  Plan plan;
  // Turned towards the left edge of the floor, the box carried ahead leaves it first.
  plan.actions = {transit(1, {kStart, kPickBase}), pick(1, "box1", kPickBase, at(1.0, 1.0, 0.05), kAhead),
                  transfer(1, "box1", kAhead, {kPickBase, {0.7, 1.0, M_PI}, {0.2, 1.0, M_PI}})};
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 2);
  EXPECT_NE(v.message.find("at waypoint 1 + 0.87 of the segment, carried 'box1' leaves the floor"), std::string::npos)
      << v.message;
}

TEST_F(ValidateTest, ClutterSlidesAlongATableTop) {
  // A cup on a 0.7 m table taller than the robot (0.5 m): 0.25 m away in the plane, within reach
  // (0.32 m in 3D, beyond it).
  const std::string text = R"(weave: 1
name: table
world:
  floor: {min: [0, 0], max: [3, 2]}
  obstacles:
    - {name: table, shape: {box: [0.8, 0.6, 0.7]}, pose: [1.5, 1.0, 0.35, 0, 0, 0]}
objects:
  - {name: cup, shape: {box: [0.1, 0.1, 0.1]}, pose: [1.2, 1.0, 0.75, 0, 0, 0], clutter: true}
robots:
  - {name: bot, footprint: {radius: 0.15}, height: 0.5, start: [0.75, 1.0, 0]}
)";
  const Problem p = load(text);
  PlanAction push;
  push.type = ActionType::Push;
  push.step = 1;
  push.robot = "bot";
  push.object = "cup";
  push.base = {0.75, 1.0, 0.0};
  push.X_WO = at(1.2, 1.0, 0.75);
  push.X_WO_to = at(1.4, 1.0, 0.75);
  Plan plan;
  plan.actions = {push};
  ValidationResult v = validatePlan(p, plan);
  EXPECT_TRUE(v.ok) << v.message;

  plan.actions[0].X_WO_to = at(2.0, 1.0, 0.75);  // off the far edge of the table (x = 1.9)
  v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 0);
  EXPECT_NE(v.message.find("cup pushed to (2.000, 1.000, 0.750) does not rest"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, PickWhileHoldingAndPlaceWithoutHolding) {
  const Problem p = load(kRoom);
  Plan plan = validPlan();
  plan.actions.insert(plan.actions.begin() + 2, pick(1, "box1", kPickBase, at(1.0, 1.0, 0.05), kAhead));
  ValidationResult v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 2);
  EXPECT_NE(v.message.find("the robot holds box1"), std::string::npos) << v.message;

  plan = validPlan();
  plan.actions.erase(plan.actions.begin() + 1, plan.actions.begin() + 3);
  plan.actions.back().base = kPickBase;
  v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 1);
  EXPECT_NE(v.message.find("the robot does not hold box1"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, UnknownNames) {
  const Problem p = load(kRoom);
  Plan plan = validPlan();
  plan.actions[1].object = "box9";
  ValidationResult v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 1);
  EXPECT_NE(v.message.find("unknown object 'box9'"), std::string::npos) << v.message;
  plan = validPlan();
  plan.actions[0].robot = "robby";
  v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 0);
  EXPECT_NE(v.message.find("unknown robot 'robby'"), std::string::npos) << v.message;
  plan = validPlan();
  plan.problem = "another";
  v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("the plan is for problem 'another'"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, PushAsideAndPushIntoAnObstacle) {
  // Push box1 0.2 m along -y from a base at its +x side... then into the wall.
  const Problem p = load(kRoom);
  PlanAction push;
  push.type = ActionType::Push;
  push.step = 1;
  push.robot = "bot";
  push.object = "box1";
  push.base = kPickBase;
  push.X_WO = at(1.0, 1.0, 0.05);
  push.X_WO_to = at(1.0, 0.7, 0.05, 0.5);
  Plan plan;
  plan.actions = {transit(1, {kStart, kPickBase}), push};
  ValidationResult v = validatePlan(p, plan);
  EXPECT_EQ(v.action, -1) << v.message;  // the pushes are fine, the goal is not reached

  plan.actions[1].X_WO_to = at(1.7, 0.7, 0.05);  // through the wall at x = 1.6
  v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 1);
  EXPECT_NE(v.message.find("of the push, 'box1' penetrates 'wall'"), std::string::npos) << v.message;

  plan.actions[1].X_WO_to = at(1.0, 0.7, 0.2);  // lifted
  v = validatePlan(p, plan);
  EXPECT_EQ(v.action, 1);
  EXPECT_NE(v.message.find("does not rest"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, GoalsOfRobots) {
  const std::string text = std::string(kRoom) +
                           "  - {robot: bot, at: [0.7, 1.0, 0.0], tolerance: [0.05, 0.1]}\n"
                           "  - {robot: bot, in: goal_area}\n";
  const Problem p = load(text);
  Plan plan = validPlan();
  plan.actions.push_back(transit(2, {kPlaceBase, {0.7, 1.03, 0.05}}));
  ValidationResult v = validatePlan(p, plan);
  EXPECT_EQ(v.action, -1);
  EXPECT_NE(v.message.find("robot bot at (0.700, 1.030, 0.050) is not in goal_area"), std::string::npos) << v.message;

  plan.actions.back().path.back() = {0.7, 1.1, 0.0};
  v = validatePlan(p, plan);
  EXPECT_NE(v.message.find("robot bot is at (0.700, 1.100, 0.000), not at (0.700, 1.000, 0.000)"), std::string::npos)
      << v.message;
}

TEST_F(ValidateTest, FactGoalsAreNotCheckable) {
  const Problem p = load(std::string(kRoom) + "  - {fact: \"(door-open)\"}\n");
  const ValidationResult v = validatePlan(p, validPlan());
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, -1);
  // Without a PDDL domain there is nothing to check it against (docs/symbolic-actions.md).
  EXPECT_NE(v.message.find("fact goal (door-open) needs a PDDL domain"),
            std::string::npos)
      << v.message;
}

// Fixed-base arms move in joint space (tests/solver/arm_sussman_test.cpp): a base path is not one.
TEST_F(ValidateTest, FixedBaseRobotsNeedJointPaths) {
  const Problem p = loadProblem(WEAVE_SOURCE_DIR "/examples/panda_table/three_blocks.yaml");
  Plan plan;
  PlanAction a = transit(1, {Eigen::Vector3d::Zero()});
  a.robot = p.robots.at(0).name;
  plan.actions = {a};
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, 0);
  EXPECT_NE(v.message.find("empty joint_path"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, ReadAndValidateTheWrittenPlan) {
  const Problem p = load(kRoom);
  const std::string path = (dir_ / "plan.json").string();
  writePlan(validPlan(), path);
  const ValidationResult v = validatePlan(p, readPlan(path));
  EXPECT_TRUE(v.ok) << v.message;
}

// Tags open and close in order; every element is closed or self-closing.
bool balancedTags(const std::string& svg, std::string* error) {
  std::vector<std::string> open;
  std::size_t i = 0;
  while ((i = svg.find('<', i)) != std::string::npos) {
    const std::size_t end = svg.find('>', i);
    if (end == std::string::npos) return *error = "unterminated tag", false;
    const std::string tag = svg.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.empty()) return *error = "empty tag", false;
    if (tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || open.back() != name) return *error = "unexpected </" + name + ">", false;
      open.pop_back();
    } else if (tag.back() != '/') {
      open.push_back(tag.substr(0, tag.find_first_of(" \n\t")));
    }
  }
  if (!open.empty()) return *error = "<" + open.back() + "> not closed", false;
  return true;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t i = text.find(what); i != std::string::npos; i = text.find(what, i + 1)) ++n;
  return n;
}

TEST_F(ValidateTest, SvgOfAPlan) {
  const Problem p = load(std::string(kRoom) +
                         "containers:\n  - {name: bin, pose: [2.6, 0.3, 0.0], size: [0.3, 0.3, 0.1]}\n");
  const Plan plan = validPlan();
  const std::string svg = planToSvg(p, &plan);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  std::string error;
  EXPECT_TRUE(balancedTags(svg, &error)) << error << "\n" << svg;
  EXPECT_EQ(count(svg, "<polyline"), 2u);  // one transit, one transfer
  for (const char* name : {">box1<", ">box2<", ">wall<", ">post<", ">goal_area<", ">bin<", ">bot<"})
    EXPECT_NE(svg.find(name), std::string::npos) << name;
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
  // Deterministic: the same picture twice.
  EXPECT_EQ(planToSvg(p, &plan), svg);

  // Without a plan: no paths.
  const std::string bare = planToSvg(p, nullptr);
  EXPECT_TRUE(balancedTags(bare, &error)) << error;
  EXPECT_EQ(count(bare, "<polyline"), 0u);
}

TEST_F(ValidateTest, SvgOfTheExamples) {
  int pictures = 0;
  for (const auto& entry : fs::directory_iterator(WEAVE_SOURCE_DIR "/examples/tidyup")) {
    if (entry.path().extension() != ".yaml") continue;
    const Problem p = loadProblem(entry.path().string());
    const std::string svg = planToSvg(p, nullptr);
    std::string error;
    EXPECT_TRUE(balancedTags(svg, &error)) << entry.path() << ": " << error;
    for (const Object& o : p.objects) EXPECT_NE(svg.find(">" + o.name + "<"), std::string::npos) << o.name;
    ++pictures;
  }
  EXPECT_GT(pictures, 0);
}

TEST_F(ValidateTest, SvgViewBoxIsTheFloorWithMargins) {
  const Problem p = load(kRoom);
  // 3 m x 2 m, margins 5 % of the larger side; y flipped; in millimeters.
  EXPECT_NE(planToSvg(p, nullptr).find("viewBox=\"-150.0 -2150.0 3300.0 2300.0\""), std::string::npos);
}


// Timed trajectories: within the robot's limits (defaults here: 0.5 m/s, 1 rad/s; twice that per
// second), on the path from end to end.
geometry::TimingLimits roomLimits(const Problem& p) { return {p.robots[0].velocityLimits(), p.robots[0].accelerationLimits()}; }

Plan timedPlan(const Problem& p) {
  Plan plan = validPlan();
  for (PlanAction& a : plan.actions)
    if (a.type == ActionType::Transit || a.type == ActionType::Transfer) {
      geometry::Path path;
      for (const Eigen::Vector3d& q : a.path) path.push_back(q);
      a.trajectory = geometry::timeParameterize(path, roomLimits(p));
    }
  return plan;
}

TEST_F(ValidateTest, TimedTrajectoriesAreValid) {
  const Problem p = load(kRoom);
  EXPECT_EQ(roomLimits(p).max_velocity, Eigen::Vector3d(0.5, 0.5, 1.0));
  EXPECT_EQ(roomLimits(p).max_acceleration, Eigen::Vector3d(1.0, 1.0, 2.0));
  const ValidationResult v = validatePlan(p, timedPlan(p));
  EXPECT_TRUE(v.ok) << v.message;
}

TEST_F(ValidateTest, TrajectoryTooFast) {
  const Problem p = load(kRoom);
  Plan plan = timedPlan(p);
  for (double& t : plan.actions[2].trajectory.t_s) t *= 0.8;
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, 2);
  EXPECT_TRUE(startsWith(v.message, "action 2 (transfer, step 1, box1): trajectory: ")) << v.message;
  EXPECT_NE(v.message.find("> limit"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, TrajectoryTimeMustIncrease) {
  const Problem p = load(kRoom);
  Plan plan = timedPlan(p);
  plan.actions[0].trajectory.t_s[3] = plan.actions[0].trajectory.t_s[2];
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("time does not increase at sample 3"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, TrajectoryOffThePath) {
  const Problem p = load(kRoom);
  Plan plan = timedPlan(p);
  // A sample moved 1 cm sideways (still within the limits: the step is small).
  geometry::Trajectory& t = plan.actions[2].trajectory;
  ASSERT_GT(t.q.size(), 10u);
  t.q[5].y() += 0.001;
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("trajectory sample 5"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("is not on the path"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, TrajectoryMustSpanThePath) {
  const Problem p = load(kRoom);
  Plan plan = timedPlan(p);
  // Timed (within the limits) for the first half of the path only.
  const Eigen::Vector3d half = 0.5 * (plan.actions[0].path.front() + plan.actions[0].path.back());
  plan.actions[0].trajectory = geometry::timeParameterize({plan.actions[0].path.front(), half}, roomLimits(p));
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("trajectory ends at"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, TrajectoryLimitsComeFromTheProblem) {
  std::string slow = kRoom;
  const std::string robot = "start: [0.4, 1.0, 0]}";
  slow.replace(slow.find(robot), robot.size(), "start: [0.4, 1.0, 0], max_velocity: 0.2}");
  const Problem fast_problem = load(kRoom);
  const Plan plan = timedPlan(fast_problem);  // timed for 0.5 m/s
  const ValidationResult v = validatePlan(load(slow), plan);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("velocity"), std::string::npos) << v.message;
}

TEST_F(ValidateTest, DefaultLimitsOfUrdfRobots) {
  const Problem p = loadProblem(WEAVE_SOURCE_DIR "/examples/panda_table/three_blocks.yaml");
  const Robot& panda = p.robots.front();
  const Eigen::VectorXd v = panda.velocityLimits(), a = panda.accelerationLimits();
  ASSERT_EQ(v.size(), panda.model->numDofs());
  EXPECT_EQ(v[0], panda.model->velocityLimits()[0]);  // from the URDF
  EXPECT_GT(v[0], 0.0);
  EXPECT_EQ(a, 2.0 * v);
}

}  // namespace
}  // namespace weave
