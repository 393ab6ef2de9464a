// The arm graph with grasp templates (the benchmark format) and the Panda on a planar base
// (docs/arms.md, "Mobile base"): the imported clutter scene of Lagriffoul et al. solved end to
// end, its plan validated with the base dofs replayed; a wall between two tables that the base
// drives around on a planned path (examples/panda_mobile/detour.yaml).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "../../solver/src/arm_oracle.h"
#include "support/plan_test_util.h"
#include "weave/geometry/inverse_kinematics.h"
#include "weave/geometry/joint_motion.h"
#include "weave/placement_graph/arm_graph.h"
#include "weave/problem/lagriffoul_import.h"
#include "weave/problem/problem_scene.h"
#include "weave/solver/plan.h"
#include "weave/solver/solver.h"

namespace weave {
namespace {

using testing::objectIndex;

using placement_graph::ArmGraph;
using placement_graph::ArmGraphOptions;
using placement_graph::buildArmGraph;

const std::string kSussman = WEAVE_SOURCE_DIR "/examples/panda_table/sussman.yaml";
const std::string kClutter = WEAVE_SOURCE_DIR "/examples/lagriffoul/clutter_1.xml";
const std::string kClutterPb1 = WEAVE_SOURCE_DIR "/examples/lagriffoul/clutter_pb1.pddl";
const std::string kDetour = WEAVE_SOURCE_DIR "/examples/panda_mobile/detour.yaml";
// detour.yaml's wall: x in [-0.05, 0.05], y in [-2, 2]; the floor's edges at y = +-3.
constexpr double kWallHalfLength_m = 2.0;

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

int obstacleBody(const Problem& p, const ProblemScene& ps, const std::string& name) {
  for (std::size_t i = 0; i < p.obstacles.size(); ++i)
    if (p.obstacles[i].name == name) return ps.obstacle_bodies[i];
  return -1;
}

// The robot (every link, the platform) at base pose xyt with the arm as in `arm` touches `body`.
bool robotTouches(ProblemScene& ps, const Vector3d& xyt, const Eigen::VectorXd& arm, int body) {
  Eigen::VectorXd q = arm;
  q.head<3>() = xyt;
  ps.scene.setRobotConfiguration(ps.robots[0], q);
  for (geometry::BodyId b : ps.scene.robotBodies(ps.robots[0]))
    for (const geometry::CollisionPair& c : ps.scene.findCollisions(b))
      if (c.a == body || c.b == body) return true;
  return false;
}

// Every straight-leg route of the old mobileMotion between two stations (the back-out points
// joined directly or through either corner of the rectangle they span) drives the tucked robot
// into the wall: the point where the route crosses x = 0 is inside the wall, and the robot there
// touches it.
void expectEveryStraightLegHitsTheWall(const Problem& p, const Vector3d& A, const Vector3d& B) {
  // The straight legs run between ArmOracle's back-out points.
  const Vector2d out_a = A.head<2>() - kBackOff_m * Vector2d(std::cos(A.z()), std::sin(A.z()));
  const Vector2d out_b = B.head<2>() - kBackOff_m * Vector2d(std::cos(B.z()), std::sin(B.z()));
  ASSERT_LT(out_a.x(), -0.05);
  ASSERT_GT(out_b.x(), 0.05);
  const double direct_y = out_a.y() + (out_b.y() - out_a.y()) * (0 - out_a.x()) / (out_b.x() - out_a.x());
  ProblemScene ps = buildScene(p);
  const int wall = obstacleBody(p, ps, "wall");
  ASSERT_GE(wall, 0);
  // Direct; through (out_a.x, out_b.y): crosses x = 0 on the leg at y = out_b.y; through
  // (out_b.x, out_a.y): at y = out_a.y.
  for (double y : {direct_y, out_b.y(), out_a.y()}) {
    EXPECT_LT(std::abs(y), kWallHalfLength_m) << y;
    EXPECT_TRUE(robotTouches(ps, Vector3d(0, y, 0), p.robots[0].q_start, wall)) << y;
  }
}

// A joint path replayed in a scene of its own (the problem's objects at their initial poses, the
// floor's edges): every 0.02 m / 0.02 rad collision-free, as the validator steps it.
bool replaysFree(const Problem& p, const std::vector<Eigen::VectorXd>& path) {
  ProblemScene ps = buildScene(p);
  placement_graph::addFloorEdges(ps.scene, p);
  geometry::JointMotionPlanner check(ps.scene, ps.robots[0], {}, geometry::JointPlannerOptions{});
  if (!check.isValid(path.front())) return false;
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    if (!check.isMotionValid(path[i], path[i + 1])) return false;
  return true;
}

double maxAbsY(const std::vector<Eigen::VectorXd>& path) {
  double y = 0;
  for (const Eigen::VectorXd& q : path) y = std::max(y, std::abs(q[1]));
  return y;
}

SolverOptions detourOptions() {
  SolverOptions o;
  o.seed = 1;
  o.time_limit_s = 120;
  o.max_horizon = 2;
  return o;
}

// detour.yaml: the cube from table_a to table_b with a wall between them. The transfer drives
// around the wall's end (|y| > 2 m), although it starts and ends at stations whose straight
// legs all run into the wall; the plan validates, and the transfer replays collision-free.
TEST(ArmMobileTest, DetourDrivesAroundTheWall) {
  const Problem p = loadProblem(kDetour);
  for (bool smooth : {false, true}) {
    SolverOptions o = detourOptions();
    o.smooth = smooth;
    const SolveResult r = solve(p, o);
    ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
    const ValidationResult v = validatePlan(p, r.plan);
    EXPECT_TRUE(v.ok) << v.message;
    int transfers = 0;
    for (const PlanAction& a : r.plan.actions) {
      if (a.type != ActionType::Transfer) continue;
      ++transfers;
      ASSERT_GE(a.joint_path.size(), 3u);
      const Vector3d A = a.joint_path.front().head<3>(), B = a.joint_path.back().head<3>();
      expectEveryStraightLegHitsTheWall(p, A, B);
      EXPECT_GT(maxAbsY(a.joint_path), kWallHalfLength_m) << "smooth " << smooth;
    }
    EXPECT_EQ(transfers, 1);
    Isometry3d X = p.objects[0].X_WO_initial;
    for (const PlanAction& a : r.plan.actions)
      if (a.type == ActionType::Place) X = a.X_WO;
    EXPECT_TRUE(objectIn(p, p.objects[0], X, "table_b_surface"));
  }
}

// Same seed, same plan: plan.json without its statistics (times) is identical.
TEST(ArmMobileTest, DetourIsDeterministic) {
  const Problem p = loadProblem(kDetour);
  SolveResult a = solve(p, detourOptions()), b = solve(p, detourOptions());
  ASSERT_EQ(a.status, SolveStatus::PlanFound) << a.reason;
  ASSERT_EQ(b.status, SolveStatus::PlanFound) << b.reason;
  a.plan.stats = PlanStatistics{};
  b.plan.stats = PlanStatistics{};
  EXPECT_EQ(planToJson(a.plan), planToJson(b.plan));
}

// The oracle itself, empty-handed from a station at table_a to one at table_b with the cube on
// table_a: the motion is found, its base path goes around the wall and replays collision-free;
// the same query with the deadline passed is a timeout.
TEST(ArmMobileTest, OraclePlansTheDriveAroundTheWall) {
  const Problem p = loadProblem(kDetour);
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_FALSE(g.timed_out);
  ASSERT_TRUE(g.mobile);
  ArmOracle oracle(g, geometry::JointPlannerOptions{});
  // The first access configuration at a station west of the wall and the first east of it.
  int west = -1, east = -1;
  for (const auto& acc : g.task.accesses) {
    const int s = g.configs[acc.config].station;
    if (s < 0) continue;
    if (g.stations[s].x() < 0 && west < 0) west = acc.config;
    if (g.stations[s].x() > 0 && east < 0) east = acc.config;
  }
  ASSERT_GE(west, 0);
  ASSERT_GE(east, 0);
  MotionQuery q;
  q.from = west;
  q.to = east;
  q.present = {{0, g.task.objects[0].initial_placement}};
  const MotionAnswer late = oracle.motion(q, std::chrono::steady_clock::now());
  EXPECT_EQ(late.status, MotionAnswer::Status::Timeout);
  EXPECT_EQ(oracle.path(q), nullptr);
  const MotionAnswer found = oracle.motion(q, std::chrono::steady_clock::now() + std::chrono::seconds(60));
  ASSERT_EQ(found.status, MotionAnswer::Status::Found);
  const std::vector<Eigen::VectorXd>* path = oracle.path(q);
  ASSERT_NE(path, nullptr);
  EXPECT_TRUE(path->front().isApprox(g.configs[west].q, 0));
  EXPECT_TRUE(path->back().isApprox(g.configs[east].q, 0));
  EXPECT_GT(maxAbsY(*path), kWallHalfLength_m);
  EXPECT_TRUE(replaysFree(p, *path));
}

// detour.yaml with its wall changed: a box of `size` at (0, 0, z_m).
Problem withWall(const Vector3d& size, double z_m) {
  Problem p = loadProblem(kDetour);
  for (Obstacle& o : p.obstacles)
    if (o.name == "wall") {
      o.shape = geometry::Box{size};
      o.X_WO.translation().z() = z_m;
    }
  return p;
}

// Empty-handed from the first access configuration at a station west of the wall to the first
// east of it.
MotionQuery westToEast(const ArmGraph& g) {
  MotionQuery q;
  for (const auto& acc : g.task.accesses) {
    const int s = g.configs[acc.config].station;
    if (s < 0) continue;
    if (g.stations[s].x() < 0 && q.from < 0) q.from = acc.config;
    if (g.stations[s].x() > 0 && q.to < 0) q.to = acc.config;
  }
  return q;
}

// A beam across the whole floor from 0.5 m to 1.2 m: the platform (0.45 m high) would pass
// under it, the arm above the platform not, so the platform's free space leaves the drive
// possible and the planner decides. With the default budget the motion is blocked by the static
// world (everything up to the drive succeeds, the drive's planner fails); given an iteration
// budget that no deadline lets it finish, the drive's planner stops at the deadline: a timeout.
TEST(ArmMobileTest, DriveStopsAtTheDeadline) {
  const Problem p = withWall(Vector3d(0.1, 6.0, 0.7), 0.85);
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_FALSE(g.timed_out);
  const MotionQuery q = westToEast(g);
  ASSERT_GE(q.from, 0);
  ASSERT_GE(q.to, 0);
  ArmOracle budgeted(g, geometry::JointPlannerOptions{});
  const MotionAnswer blocked = budgeted.motion(q, std::chrono::steady_clock::now() + std::chrono::seconds(120));
  EXPECT_EQ(blocked.status, MotionAnswer::Status::Blocked);
  EXPECT_TRUE(blocked.blockers.empty());
  geometry::JointPlannerOptions o;
  o.max_iterations = 100000000;
  ArmOracle unbounded(g, o);
  const MotionAnswer late = unbounded.motion(q, std::chrono::steady_clock::now() + std::chrono::seconds(1));
  EXPECT_EQ(late.status, MotionAnswer::Status::Timeout);
  EXPECT_EQ(unbounded.path(q), nullptr);
}

// The wall across the whole floor, full height: the platform's free space proves the drive
// impossible, so even a planner with an endless budget is not run (blocked, not a timeout).
TEST(ArmMobileTest, DriveThroughAClosedWallIsProvenBlocked) {
  const Problem p = withWall(Vector3d(0.1, 6.0, 1.2), 0.6);
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_FALSE(g.timed_out);
  const MotionQuery q = westToEast(g);
  ASSERT_GE(q.from, 0);
  ASSERT_GE(q.to, 0);
  geometry::JointPlannerOptions o;
  o.max_iterations = 100000000;
  ArmOracle unbounded(g, o);
  const MotionAnswer a = unbounded.motion(q, std::chrono::steady_clock::now() + std::chrono::seconds(1));
  EXPECT_EQ(a.status, MotionAnswer::Status::Blocked);
  EXPECT_TRUE(a.blockers.empty());
}

// The base planner over the base dofs needs bounds for them (the model has none).
TEST(ArmMobileTest, BasePlannerNeedsBoundsForTheBaseDofs) {
  const Problem p = loadProblem(kDetour);
  ProblemScene ps = buildScene(p);
  EXPECT_THROW(geometry::JointMotionPlanner(ps.scene, ps.robots[0], {0, 1, 2}, geometry::JointPlannerOptions{}),
               geometry::GeometryError);
  geometry::JointPlannerOptions o;
  o.lower_bounds = p.robots[0].model->lowerLimits();
  o.upper_bounds = p.robots[0].model->upperLimits();
  o.lower_bounds.head<3>() = Vector3d(-3, -3, -M_PI);
  o.upper_bounds.head<3>() = Vector3d(-3, 3, M_PI);  // x empty
  EXPECT_THROW(geometry::JointMotionPlanner(ps.scene, ps.robots[0], {0, 1, 2}, o), geometry::GeometryError);
}

}  // namespace
}  // namespace weave
