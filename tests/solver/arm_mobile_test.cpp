// The arm graph with grasp templates (the benchmark format) and the Panda on a planar base
// (docs/arms.md, "Mobile base"): the imported clutter scene of Lagriffoul et al. solved end to
// end, its plan validated with the base dofs replayed.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "weave/geometry/inverse_kinematics.h"
#include "weave/placement_graph/arm_graph.h"
#include "weave/problem/lagriffoul_import.h"
#include "weave/solver/plan.h"
#include "weave/solver/solver.h"

namespace weave {
namespace {

using placement_graph::ArmGraph;
using placement_graph::ArmGraphOptions;
using placement_graph::buildArmGraph;

const std::string kSussman = WEAVE_SOURCE_DIR "/examples/panda_table/sussman.yaml";
const std::string kClutter = WEAVE_SOURCE_DIR "/examples/lagriffoul/clutter_1.xml";
const std::string kClutterPb1 = WEAVE_SOURCE_DIR "/examples/lagriffoul/clutter_pb1.pddl";

int objectIndex(const Problem& p, const std::string& name) {
  for (std::size_t i = 0; i < p.objects.size(); ++i)
    if (p.objects[i].name == name) return static_cast<int>(i);
  return -1;
}

Problem clutterProblem() {
  LagriffoulImportOptions o;
  o.robot = "panda";
  return importLagriffoul(kClutter, kClutterPb1, o).problem;
}

SolverOptions mobileOptions() {
  SolverOptions o;
  o.seed = 1;
  o.time_limit_s = 240;
  o.max_horizon = 3;
  o.smooth = false;
  return o;
}

// An object whose only grasps are a template (a top grasp about z, 8 turns) gets accesses from
// those grasps, and only from those (the fixed-base Sussman scene).
TEST(ArmMobileTest, TemplateOnlyObjectGetsAccesses) {
  Problem p = loadProblem(kSussman);
  const int c = objectIndex(p, "block_c");
  ASSERT_GE(c, 0);
  GraspSet& gs = p.objects[c].grasps;
  gs.families.clear();
  gs.explicit_X_OG.clear();
  // The benchmark's gripper frame T approaches along x_T: here straight down (x_T = -z_O), the
  // tool 1.5 cm below the block's top, turned about z_O.
  const geometry::Aabb box = geometry::boundsOf(p.objects[c].shape, Isometry3d::Identity());
  geometry::GraspTemplate t;
  t.X_OT.linear().col(0) = -Vector3d::UnitZ();
  t.X_OT.linear().col(1) = Vector3d::UnitY();
  t.X_OT.linear().col(2) = Vector3d::UnitX();
  t.X_OT.translation() = Vector3d(0, 0, box.max_m.z() - 0.015);
  t.axis_O = Vector3d::UnitZ();
  gs.templates = {t};
  gs.template_count = 8;
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_FALSE(g.timed_out);
  EXPECT_EQ(g.infeasible_reason, "");
  ASSERT_EQ(g.objects[c].grasps.size(), 8u);
  for (const geometry::Grasp& gr : g.objects[c].grasps) EXPECT_EQ(gr.name.rfind("template_0_", 0), 0u) << gr.name;
  int accesses = 0, initial = 0;
  const geometry::RobotModel& model = *p.robots[0].model;
  for (const auto& a : g.task.accesses) {
    if (a.object != c) continue;
    ++accesses;
    initial += a.placement == g.task.objects[c].initial_placement;
    const Isometry3d X_WG = g.objects[c].placements[a.placement].X_WO * g.objects[c].grasps[a.grasp].X_OG;
    EXPECT_LT((geometry::toolPose(model, g.tool, g.configs[a.config].q).translation() - X_WG.translation()).norm(), 1e-3);
  }
  EXPECT_GT(accesses, 0);
  EXPECT_GT(initial, 0);
}

// The clutter scene: the Panda on a planar base, bs1 on table1, tables 4.4 m apart. The graph
// puts every access configuration at a base station, the tool at the grasp.
TEST(ArmMobileTest, ClutterGraphHasStationsAndAccesses) {
  const Problem p = clutterProblem();
  ASSERT_TRUE(placement_graph::isArmProblem(p));
  ASSERT_EQ(p.robots[0].model->baseType(), geometry::BaseType::Planar);
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_FALSE(g.timed_out);
  EXPECT_EQ(g.infeasible_reason, "");
  EXPECT_TRUE(g.mobile);
  ASSERT_FALSE(g.stations.empty());
  const int bs1 = objectIndex(p, "bs1");
  ASSERT_GE(bs1, 0);
  const auto& d = g.task.objects[bs1];
  ASSERT_FALSE(d.goal_placements.empty());
  bool initial = false, goal = false;
  const geometry::RobotModel& model = *p.robots[0].model;
  for (const auto& a : g.task.accesses) {
    if (a.object != bs1) continue;
    initial = initial || a.placement == d.initial_placement;
    goal = goal || std::find(d.goal_placements.begin(), d.goal_placements.end(), a.placement) != d.goal_placements.end();
    const placement_graph::ArmConfig& cfg = g.configs[a.config];
    ASSERT_GE(cfg.station, 0);
    EXPECT_TRUE(cfg.q.head<3>().isApprox(g.stations[cfg.station], 1e-12));
    const Isometry3d X_WG = g.objects[bs1].placements[a.placement].X_WO * g.objects[bs1].grasps[a.grasp].X_OG;
    EXPECT_LT((geometry::toolPose(model, g.tool, cfg.q).translation() - X_WG.translation()).norm(), 1e-3);
  }
  EXPECT_TRUE(initial);
  EXPECT_TRUE(goal);
}

// bs1 from table1 to table3: one pick and place, the base driving between the tables, validated;
// a joint path driving the base through a table is rejected (the replay covers the base dofs).
TEST(ArmMobileTest, SolvesClutterPb1) {
  const Problem p = clutterProblem();
  const SolveResult r = solve(p, mobileOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  Isometry3d X = p.objects[objectIndex(p, "bs1")].X_WO_initial;
  double base_travel_m = 0;
  for (const PlanAction& a : r.plan.actions) {
    if (a.type == ActionType::Place && a.object == "bs1") X = a.X_WO;
    for (std::size_t i = 1; i < a.joint_path.size(); ++i)
      base_travel_m += (a.joint_path[i].head<2>() - a.joint_path[i - 1].head<2>()).norm();
  }
  EXPECT_TRUE(objectIn(p, p.objects[objectIndex(p, "bs1")], X, "table3_surface"));
  EXPECT_GT(base_travel_m, 2.0);  // table1 and table3 are 3.1 m apart (center to center)

  Plan bad = r.plan;
  bool tampered = false;
  for (PlanAction& a : bad.actions)
    if (!tampered && a.type == ActionType::Transfer && a.joint_path.size() > 2) {
      const std::size_t mid = a.joint_path.size() / 2;
      a.joint_path[mid].head<2>() = Vector2d(2.2, 0.0);  // table1's middle
      a.trajectory = {};
      tampered = true;
    }
  ASSERT_TRUE(tampered);
  const ValidationResult vb = validatePlan(p, bad);
  EXPECT_FALSE(vb.ok);
}

TEST(ArmMobileTest, ClutterIsDeterministic) {
  const Problem p = clutterProblem();
  ArmGraphOptions o;
  const ArmGraph a = buildArmGraph(p, o), b = buildArmGraph(p, o);
  ASSERT_EQ(a.task.num_configs, b.task.num_configs);
  ASSERT_EQ(a.task.accesses.size(), b.task.accesses.size());
  for (int c = 0; c < a.task.num_configs; ++c) EXPECT_TRUE(a.configs[c].q.isApprox(b.configs[c].q, 0)) << c;
}

}  // namespace
}  // namespace weave
