// Several robots end to end: the multi-robot placement graph (handovers through the window,
// robot conflicts), solving each variant of forklift problem 1, the validator on handovers, and
// plan.json with a handover.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "weave/placement_graph/multi_robot_graph.h"
#include "weave/solver/solver.h"

namespace weave {
namespace {

std::string example(const std::string& name) { return WEAVE_SOURCE_DIR "/examples/forklift/" + name; }

SolverOptions options() {
  SolverOptions o;
  o.time_limit_s = 150;
  o.max_horizon = 8;
  return o;
}

int count(const Plan& plan, ActionType type, const std::string& object = "") {
  return static_cast<int>(std::count_if(plan.actions.begin(), plan.actions.end(), [&](const PlanAction& a) {
    return a.type == type && (object.empty() || a.object == object);
  }));
}

TEST(ForkliftGraph, HandoversPassThroughTheWindowWithTheRobotsOnEitherSide) {
  const Problem p = loadProblem(example("problem1_handover.yaml"));
  placement_graph::MultiRobotGraph g = placement_graph::buildMultiRobotGraph(p, placement_graph::PlacementGraphOptions{});
  ASSERT_TRUE(g.infeasible_reason.empty()) << g.infeasible_reason;
  ASSERT_EQ(g.task.robots.size(), 2u);
  ASSERT_EQ(static_cast<int>(g.task.config_robot.size()), g.task.num_configs);
  ASSERT_FALSE(g.task.handovers.empty());
  ASSERT_EQ(g.task.handovers.size(), g.handovers.size());
  int through_window = 0;
  for (std::size_t h = 0; h < g.task.handovers.size(); ++h) {
    const auto& ho = g.task.handovers[h];
    EXPECT_NE(g.robotOf(ho.giver_config), g.robotOf(ho.taker_config));
    // Both grasps hold the object at the same pose (at carry height).
    const auto& qg = g.configs[ho.giver_config].q;
    const auto& qt = g.configs[ho.taker_config].q;
    const Isometry3d X_g = geometry::poseFromPlanar(qg.x(), qg.y(), qg.z()) *
                           g.robots[g.robotOf(ho.giver_config)].grasps[ho.object][ho.giver_grasp].X_BO_carry;
    const Isometry3d X_t = geometry::poseFromPlanar(qt.x(), qt.y(), qt.z()) *
                           g.robots[g.robotOf(ho.taker_config)].grasps[ho.object][ho.taker_grasp].X_BO_carry;
    EXPECT_TRUE(X_g.isApprox(X_t, 1e-9));
    EXPECT_TRUE(X_g.isApprox(g.handovers[h].X_WO, 1e-9));
    const Vector3d c = g.handovers[h].X_WO.translation();
    if (std::abs(c.x() - 3.0) < 0.15 && c.y() > 1.6 && c.y() < 2.4 && (qg.x() - 3.0) * (qt.x() - 3.0) < 0) ++through_window;
  }
  EXPECT_GT(through_window, 0) << "no handover passes the window between the two rooms";
}

TEST(ForkliftGraph, RobotConflictsAreConfigurationsOfDifferentRobotsThatCollide) {
  const Problem p = loadProblem(example("problem1.yaml"));
  placement_graph::MultiRobotGraph g = placement_graph::buildMultiRobotGraph(p, placement_graph::PlacementGraphOptions{});
  ASSERT_FALSE(g.task.robot_conflicts.empty());  // both forklifts have accesses to the big box in the door
  for (const auto& c : g.task.robot_conflicts) {
    EXPECT_NE(g.robotOf(c.config_a), g.robotOf(c.config_b));
    const int ra = g.robotOf(c.config_a);
    EXPECT_FALSE(g.robots[ra].planner->isValid(g.configs[c.config_a].q, {g.configBody(ra, c.config_b)}, std::nullopt));
  }
}

TEST(ForkliftSolve, HandoverThroughTheWindowWhenTheDoorIsBlocked) {
  const Problem p = loadProblem(example("problem1_handover.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  EXPECT_EQ(count(r.plan, ActionType::Handover, "flat_box"), 1);
  for (const PlanAction& a : r.plan.actions)
    if (a.type == ActionType::Handover) {
      EXPECT_EQ(a.giver, "forklift_a");
      EXPECT_EQ(a.robot, "forklift_b");
      EXPECT_NEAR(a.X_WO.translation().x(), 3.0, 0.15);
    }
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;

  // Tampered: the taker's grasp does not meet the giver's.
  Plan bad = r.plan;
  for (PlanAction& a : bad.actions)
    if (a.type == ActionType::Handover) a.X_BO.translation().x() += 0.1;
  const ValidationResult vb = validatePlan(p, bad);
  EXPECT_FALSE(vb.ok);
  EXPECT_NE(vb.message.find("grasps do not meet"), std::string::npos) << vb.message;

  // plan.json keeps the handover and its giver.
  const std::string path = ::testing::TempDir() + "forklift_handover_plan.json";
  writePlan(r.plan, path);
  const Plan back = readPlan(path);
  EXPECT_EQ(count(back, ActionType::Handover), 1);
  EXPECT_TRUE(validatePlan(p, back).ok);
}

TEST(ForkliftSolve, BigBoxMovedAsideWithoutAWindow) {
  const Problem p = loadProblem(example("problem1_aside.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  EXPECT_GE(count(r.plan, ActionType::Place, "big_box"), 1);
  // The wall is closed: the flat box goes through the door in a fork, never across the wall.
  for (const PlanAction& a : r.plan.actions) {
    if (a.type == ActionType::Handover) {
      EXPECT_GT(std::abs(a.X_WO.translation().x() - 3.0), 0.3);
    }
  }
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
}

}  // namespace
}  // namespace weave
