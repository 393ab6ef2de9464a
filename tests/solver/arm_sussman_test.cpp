// Table-top problems with the Panda end to end (docs/arms.md): the arm placement graph, solving
// the Sussman anomaly and three blocks, plan.json round trips, and the validator rejecting
// tampered arm plans.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

#include "support/plan_test_util.h"
#include "support/temp_dir_test.h"
#include "weave/placement_graph/arm_graph.h"
#include "weave/solver/plan.h"
#include "weave/solver/solver.h"

namespace weave {
namespace {

using testing::objectIndex;
using testing::finalPoses;

using placement_graph::ArmGraph;
using placement_graph::ArmGraphOptions;
using placement_graph::buildArmGraph;

const std::string kSussman = WEAVE_SOURCE_DIR "/examples/panda_table/sussman.yaml";
const std::string kThreeBlocks = WEAVE_SOURCE_DIR "/examples/panda_table/three_blocks.yaml";

SolverOptions fastOptions() {
  SolverOptions o;
  o.seed = 1;
  o.time_limit_s = 60;
  o.max_horizon = 6;
  return o;
}

class ArmTest : public testing::TempDirTest {};

TEST_F(ArmTest, GoalOnObjectIsLoaded) {
  const Problem p = loadProblem(kSussman);
  ASSERT_EQ(p.goals.size(), 2u);
  EXPECT_EQ(p.goals[0].kind, GoalKind::ObjectOn);
  EXPECT_EQ(p.goals[0].subject, "block_a");
  EXPECT_EQ(p.goals[0].target, "block_b");
  const Object& a = p.objects[0];
  const Object& c = p.objects[2];
  EXPECT_TRUE(objectOn(c, c.X_WO_initial, a, a.X_WO_initial));   // C starts on A
  EXPECT_FALSE(objectOn(a, a.X_WO_initial, c, c.X_WO_initial));  // not the other way round
}

TEST_F(ArmTest, SussmanGraphStacksWithSupports) {
  const Problem p = loadProblem(kSussman);
  ASSERT_TRUE(placement_graph::isArmProblem(p));
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_FALSE(g.timed_out);
  EXPECT_EQ(g.infeasible_reason, "");
  const int a = objectIndex(p, "block_a"), b = objectIndex(p, "block_b"), c = objectIndex(p, "block_c");
  // C starts one level above A, at A's spot.
  const auto& pc = g.objects[c].placements[g.task.objects[c].initial_placement];
  const auto& pa = g.objects[a].placements[g.task.objects[a].initial_placement];
  EXPECT_EQ(pc.level, 1);
  EXPECT_EQ(pa.level, 0);
  EXPECT_EQ(pc.spot, pa.spot);
  EXPECT_TRUE(pc.X_WO.isApprox(p.objects[c].X_WO_initial));
  // Goal levels follow the chain A on B on C.
  for (int pl : g.task.objects[a].goal_placements) EXPECT_EQ(g.objects[a].placements[pl].level, 2);
  for (int pl : g.task.objects[b].goal_placements) EXPECT_EQ(g.objects[b].placements[pl].level, 1);
  for (int pl : g.task.objects[c].goal_placements) EXPECT_EQ(g.objects[c].placements[pl].level, 0);
  EXPECT_FALSE(g.task.objects[a].goal_placements.empty());
  // C's initial placement needs a support: A's initial placement is one of them.
  bool found = false;
  for (const auto& req : g.task.supports)
    if (req.top.object == c && req.top.placement == g.task.objects[c].initial_placement) {
      found = true;
      EXPECT_NE(std::find(req.supports.begin(), req.supports.end(),
                          placement_graph::Placed{a, g.task.objects[a].initial_placement}),
                req.supports.end());
    }
  EXPECT_TRUE(found);
  // A at its goal level stands on B only.
  for (const auto& req : g.task.supports)
    if (req.top.object == a && g.objects[a].placements[req.top.placement].level == 2) {
      for (const auto& s : req.supports) EXPECT_EQ(s.object, b);
    }
  // Accesses carry IK solutions: the tool is at the grasp.
  ASSERT_FALSE(g.task.accesses.empty());
  const geometry::RobotModel& model = *p.robots[0].model;
  for (std::size_t i = 0; i < g.task.accesses.size(); i += 17) {
    const auto& acc = g.task.accesses[i];
    const Isometry3d X_WG = g.objects[acc.object].placements[acc.placement].X_WO * g.objects[acc.object].grasps[acc.grasp].X_OG;
    const Isometry3d X_tool = geometry::toolPose(model, g.tool, g.configs[acc.config].q);
    EXPECT_LT((X_tool.translation() - X_WG.translation()).norm(), 1e-3);
  }
  EXPECT_FALSE(g.task.placement_conflicts.empty());
}

TEST_F(ArmTest, SolvesTheSussmanAnomaly) {
  const Problem p = loadProblem(kSussman);
  const SolveResult r = solve(p, fastOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  // The anomaly: C must be moved off A first, then B onto C, then A onto B.
  std::vector<std::string> moved;
  for (const PlanAction& a : r.plan.actions)
    if (a.type == ActionType::Place) moved.push_back(a.object);
  ASSERT_EQ(moved.size(), 3u);
  EXPECT_EQ(moved, (std::vector<std::string>{"block_c", "block_b", "block_a"}));
  const std::vector<Isometry3d> X = finalPoses(p, r.plan);
  EXPECT_TRUE(objectOn(p.objects[0], X[0], p.objects[1], X[1]));
  EXPECT_TRUE(objectOn(p.objects[1], X[1], p.objects[2], X[2]));
  // Motions are joint paths from the start configuration on.
  ASSERT_EQ(r.plan.actions[0].type, ActionType::Transit);
  ASSERT_FALSE(r.plan.actions[0].joint_path.empty());
  EXPECT_TRUE(r.plan.actions[0].joint_path.front().isApprox(p.robots[0].q_start));
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
}

// Transfers start by lifting the object straight up and end by lowering it straight down; transits
// back out of and into a grasp along the gripper's axis (top grasps: vertically as well).
TEST_F(ArmTest, MotionsLeaveAndReachGraspsInStraightLines) {
  const Problem p = loadProblem(kSussman);
  const SolveResult r = solve(p, fastOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const geometry::RobotModel& model = *p.robots[0].model;
  const geometry::ToolFrame tool{model.linkIndex("panda_grasptarget"), Isometry3d::Identity()};
  int checked = 0;
  for (std::size_t i = 0; i < r.plan.actions.size(); ++i) {
    const PlanAction& a = r.plan.actions[i];
    if (a.type != ActionType::Transfer && !(a.type == ActionType::Transit && i > 0)) continue;
    ASSERT_GE(a.joint_path.size(), 3u);
    const std::size_t n = a.joint_path.size();
    for (const auto& [k0, k1] : {std::pair<std::size_t, std::size_t>{0, 1}, {n - 1, n - 2}}) {
      const Vector3d t0 = geometry::toolPose(model, tool, a.joint_path[k0]).translation();
      const Vector3d t1 = geometry::toolPose(model, tool, a.joint_path[k1]).translation();
      EXPECT_LT((t1 - t0).head<2>().norm(), 1e-3) << "action " << i;
      EXPECT_GT(t1.z() - t0.z(), 1e-3) << "action " << i;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 2 * 5);  // three transfers, two transits after the first
}

TEST_F(ArmTest, SameSeedSamePlan) {
  const Problem p = loadProblem(kSussman);
  const SolveResult r1 = solve(p, fastOptions());
  const SolveResult r2 = solve(p, fastOptions());
  ASSERT_EQ(r1.status, SolveStatus::PlanFound);
  ASSERT_EQ(r2.status, SolveStatus::PlanFound);
  EXPECT_EQ(planToJson(r1.plan).substr(0, planToJson(r1.plan).find("\"statistics\"")),
            planToJson(r2.plan).substr(0, planToJson(r2.plan).find("\"statistics\"")));
}

TEST_F(ArmTest, WrittenPlanReadsBackAndValidates) {
  const Problem p = loadProblem(kSussman);
  const SolveResult r = solve(p, fastOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound);
  const std::string path = (dir_ / "plan.json").string();
  writePlan(r.plan, path);
  const Plan back = readPlan(path);
  ASSERT_EQ(back.actions.size(), r.plan.actions.size());
  for (std::size_t i = 0; i < back.actions.size(); ++i) {
    ASSERT_EQ(back.actions[i].joint_path.size(), r.plan.actions[i].joint_path.size());
    for (std::size_t k = 0; k < back.actions[i].joint_path.size(); ++k)
      EXPECT_TRUE(back.actions[i].joint_path[k].isApprox(r.plan.actions[i].joint_path[k], 1e-12));
  }
  const ValidationResult v = validatePlan(p, back);
  EXPECT_TRUE(v.ok) << v.message;
}

TEST_F(ArmTest, ValidatorRejectsTamperedArmPlans) {
  const Problem p = loadProblem(kSussman);
  const SolveResult r = solve(p, fastOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound);
  const std::vector<PlanAction>& actions = r.plan.actions;

  {  // Without the first step (C aside), B would be put on C's spot with nothing below it.
    Plan bad = r.plan;
    bad.actions.erase(bad.actions.begin(), bad.actions.begin() + 4);
    bad.actions[0].joint_path.front() = p.robots[0].q_start;  // the transit starts at the start
    bad.actions[0].trajectory = {};  // a tampered path: its trajectory no longer follows it
    const ValidationResult v = validatePlan(p, bad);
    EXPECT_FALSE(v.ok);
    EXPECT_EQ(v.action, 3);
    EXPECT_NE(v.message.find("does not rest"), std::string::npos) << v.message;
  }
  {  // Going for A while C still stands on it: the hand runs into C where it grasps A.
    Plan bad;
    bad.problem = r.plan.problem;
    PlanAction transit = actions[8];  // the transit to A's pick configuration
    transit.joint_path = {p.robots[0].q_start, actions[9].joint_path.front()};
    transit.trajectory = {};  // a tampered path: its trajectory no longer follows it
    bad.actions = {transit, actions[9]};
    const ValidationResult v = validatePlan(p, bad);
    EXPECT_FALSE(v.ok);
    EXPECT_NE(v.message.find("collides with 'block_c'"), std::string::npos) << v.message;
  }
  {  // A transit waypoint that drives the arm into the table: shoulder (joint 2) down, elbow stretched.
    Plan bad = r.plan;
    std::vector<Eigen::VectorXd>& path = bad.actions[0].joint_path;
    Eigen::VectorXd q = path.front();
    q[1] = 1.5;
    q[3] = -1.2;
    const geometry::RobotModel& model = *p.robots[0].model;
    ASSERT_LT(model.forwardKinematics(q)[model.linkIndex("panda_hand")].translation().z(), 0.7);  // below the top
    path.insert(path.begin() + 1, q);
    bad.actions[0].trajectory = {};  // a tampered path: its trajectory no longer follows it
    const ValidationResult v = validatePlan(p, bad);
    EXPECT_FALSE(v.ok);
    EXPECT_EQ(v.action, 0);
    EXPECT_NE(v.message.find("collides"), std::string::npos) << v.message;
  }
  {  // The last place puts A somewhere the hand is not.
    Plan bad = r.plan;
    bad.actions.back().X_WO.translation().x() += 0.05;
    const ValidationResult v = validatePlan(p, bad);
    EXPECT_FALSE(v.ok);
    EXPECT_EQ(v.action, static_cast<int>(actions.size()) - 1);
    EXPECT_NE(v.message.find("the hand holds X_BO"), std::string::npos) << v.message;
  }
  {  // Stopping before the last step leaves the goal A on B unreached.
    Plan bad = r.plan;
    bad.actions.resize(bad.actions.size() - 4);
    const ValidationResult v = validatePlan(p, bad);
    EXPECT_FALSE(v.ok);
    EXPECT_NE(v.message.find("block_a is not on block_b"), std::string::npos) << v.message;
  }
  {  // A joint path that jumps: it does not start where the arm is.
    Plan bad = r.plan;
    bad.actions[4].joint_path.front()[0] += 0.3;
    const ValidationResult v = validatePlan(p, bad);
    EXPECT_FALSE(v.ok);
    EXPECT_EQ(v.action, 4);
  }
}

TEST_F(ArmTest, SolvesThreeBlocksIntoTheGoalArea) {
  const Problem p = loadProblem(kThreeBlocks);
  const SolveResult r = solve(p, fastOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const std::vector<Isometry3d> X = finalPoses(p, r.plan);
  for (std::size_t o = 0; o < p.objects.size(); ++o) EXPECT_TRUE(objectIn(p, p.objects[o], X[o], "goal_area"));
  EXPECT_TRUE(validatePlan(p, r.plan).ok);
}

TEST_F(ArmTest, SolvesBlocksWorldWithFourBlocks) {
  const Problem p = loadProblem(WEAVE_SOURCE_DIR "/examples/panda_table/blocks4.yaml");
  const SolveResult r = solve(p, fastOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const std::vector<Isometry3d> X = finalPoses(p, r.plan);
  EXPECT_TRUE(objectOn(p.objects[0], X[0], p.objects[1], X[1]));  // A on B
  EXPECT_TRUE(objectOn(p.objects[1], X[1], p.objects[2], X[2]));  // B on C
  EXPECT_TRUE(objectOn(p.objects[2], X[2], p.objects[3], X[3]));  // C on D
  EXPECT_TRUE(validatePlan(p, r.plan).ok);
}

TEST_F(ArmTest, OnGoalCycleIsInfeasible) {
  std::string text;
  {
    std::ifstream in(kSussman);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  text.replace(text.find("urdf: ../robots"), std::string("urdf: ../robots").size(),
               "urdf: " WEAVE_SOURCE_DIR "/examples/robots");
  text += "  - {object: block_c, on: block_a}\n";
  const Problem p = loadProblem(write("cycle.yaml", text));
  const SolveResult r = solve(p, fastOptions());
  EXPECT_EQ(r.status, SolveStatus::Infeasible);
  EXPECT_NE(r.reason.find("cycle"), std::string::npos) << r.reason;
}

}  // namespace
}  // namespace weave
