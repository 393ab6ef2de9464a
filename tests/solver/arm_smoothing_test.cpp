// Smoothing and timing of every motion in plans (issue 7): the Panda's joint-space motions in
// `weave solve` (Sussman, three blocks), the convex hulls that stand for its link meshes, and a
// multi-robot plan whose motions are smoothed against the other robot where it stands.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "support/temp_dir_test.h"
#include "weave/geometry/collision_scene.h"
#include "weave/problem/problem_scene.h"
#include "weave/solver/plan.h"
#include "weave/solver/solver.h"

namespace weave {
namespace {

const std::string kSussman = WEAVE_SOURCE_DIR "/examples/panda_table/sussman.yaml";
const std::string kThreeBlocks = WEAVE_SOURCE_DIR "/examples/panda_table/three_blocks.yaml";
const std::string kMixedTower = WEAVE_SOURCE_DIR "/examples/panda_table/mixed_heights_tower.yaml";
const std::string kPandaMeshes = "/work/shared/robots/franka_panda/meshes/collision/";

// ---- convex hulls ----

geometry::TriangleMesh cube(double s) {
  geometry::TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices_m.emplace_back(i & 1 ? s : 0.0, i & 2 ? s : 0.0, i & 4 ? s : 0.0);
  // Outward faces of the unit cube (two triangles each).
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

TEST(ConvexHull, CubeIsItsOwnHull) {
  const geometry::MeshHull h = geometry::convexHullOf(cube(0.1));
  EXPECT_TRUE(h.closed);
  EXPECT_NEAR(h.mesh_volume_m3, 1e-3, 1e-12);
  EXPECT_NEAR(h.hull_volume_m3, 1e-3, 1e-12);
  EXPECT_EQ(h.hull.vertices_m.size(), 8u);
  EXPECT_EQ(h.hull.triangles.size(), 12u);  // 8 vertices, 18 edges: Euler
}

TEST(ConvexHull, PointsInsideAreNotOnTheHullAndFlatMeshesAreRejected) {
  geometry::TriangleMesh m = cube(1.0);
  m.vertices_m.emplace_back(0.5, 0.5, 0.5);  // unused inner point
  const geometry::MeshHull h = geometry::convexHullOf(m);
  EXPECT_EQ(h.hull.vertices_m.size(), 8u);
  EXPECT_NEAR(h.hull_volume_m3, 1.0, 1e-9);
  geometry::TriangleMesh flat;
  flat.vertices_m = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  flat.triangles = {{0, 1, 2}, {1, 3, 2}};
  EXPECT_THROW(geometry::convexHullOf(flat), geometry::GeometryError);
  // Every triangle degenerate (found in review: the gap's search read a triangle that welding
  // had removed): no surface to be near, the hull of the points is not the mesh.
  geometry::TriangleMesh degenerate;
  degenerate.vertices_m = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  degenerate.triangles = {{0, 0, 1}, {2, 3, 3}};
  const geometry::MeshHull d = geometry::convexHullOf(degenerate);
  EXPECT_FALSE(d.closed);
  EXPECT_TRUE(std::isinf(d.max_gap_m));
}

// The Panda's collision meshes but link6 are closed and nearly convex: their hulls add little
// volume, so the robot's links are represented by them (kRobotHullVolumeExcess).
TEST(ConvexHull, PandaLinkMeshesAreNearlyConvex) {
  for (const char* name : {"link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand", "finger"}) {
    const auto mesh = geometry::loadMesh(kPandaMeshes + name + ".obj");
    const geometry::MeshHull h = geometry::convexHullOf(*mesh);
    if (!h.closed) {
      // link6 is several open shells: no volume; its hull gets 18 mm from them, so it stays a
      // BVH mesh (kRobotHullMaxGap_m).
      std::printf("  %s: open, %zu -> %zu vertices, hull up to %.2f mm from the mesh\n", name, mesh->vertices_m.size(),
                  h.hull.vertices_m.size(), 1000 * h.max_gap_m);
      EXPECT_STREQ(name, "link6");
      EXPECT_GT(h.max_gap_m, geometry::kRobotHullMaxGap_m) << name;
      continue;
    }
    const double excess = h.hull_volume_m3 / h.mesh_volume_m3 - 1.0;
    std::printf("  %s: %zu -> %zu vertices, volume %.4g -> %.4g m^3 (+%.2f %%)\n", name, mesh->vertices_m.size(),
                h.hull.vertices_m.size(), h.mesh_volume_m3, h.hull_volume_m3, 100 * excess);
    EXPECT_GE(excess, -1e-9) << name;  // a hull holds the mesh
    EXPECT_LE(excess, geometry::kRobotHullVolumeExcess) << name;
  }
}

// A hull link is solid: a small box wholly inside the link collides (a BVH surface would not).
TEST(ConvexHull, RobotLinkHullsAreSolid) {
  const Problem p = loadProblem(kThreeBlocks);
  ProblemScene ps = buildScene(p);
  geometry::CollisionScene& scene = ps.scene;
  const geometry::BodyId link = scene.findBody(p.robots[0].name + "/panda_link3");
  ASSERT_GE(link, 0);
  const geometry::Aabb box = scene.bodyBounds(link);
  const Vector3d mid = (box.min_m + box.max_m) / 2;
  Isometry3d X = Isometry3d::Identity();
  X.translation() = mid;
  const geometry::BodyId probe = scene.addBody("probe", geometry::BodyKind::Movable, {{geometry::Box{{0.005, 0.005, 0.005}}}}, X);
  EXPECT_TRUE(scene.inCollision(probe, link));
}

// link6 stays a BVH mesh; DistanceMode::HullLowerBound measures it by its hull: never more
// than the exact distance where they are separated, less somewhere (a probe in one of the
// mesh's hollows), negative wherever the mesh penetrates; links that are their hulls anyway
// measure the same. Seeded probes (small spheres) around the links at the start configuration.
TEST(ConvexHull, HullLowerBoundNeverExceedsTheMeshDistance) {
  const Problem p = loadProblem(kThreeBlocks);
  ProblemScene ps = buildScene(p);
  geometry::CollisionScene& scene = ps.scene;
  std::mt19937 rng(61);
  for (const char* name : {"panda_link6", "panda_link3"}) {
    const geometry::BodyId link = scene.findBody(p.robots[0].name + "/" + name);
    ASSERT_GE(link, 0);
    const geometry::Aabb box = scene.bodyBounds(link);
    const geometry::BodyId probe =
        scene.addBody(std::string("probe_") + name, geometry::BodyKind::Movable, {{geometry::Sphere{0.003}}});
    int lower = 0, separated = 0;
    for (int k = 0; k < 400; ++k) {
      Isometry3d X = Isometry3d::Identity();
      for (int i = 0; i < 3; ++i) {
        std::uniform_real_distribution<double> u(box.min_m[i] - 0.03, box.max_m[i] + 0.03);
        X.translation()[i] = u(rng);
      }
      scene.setBodyPose(probe, X);
      const double exact = scene.distance(link, probe).distance_m;
      const double hull = scene.distance(link, probe, geometry::DistanceMode::HullLowerBound).distance_m;
      if (exact >= 0.0) {
        ++separated;
        EXPECT_LE(hull, exact + 1e-6) << name << ", probe " << k;  // GJK's tolerance on the hull
        lower += hull < exact - 1e-4;
      } else {
        EXPECT_LT(hull, 0.0) << name << ", probe " << k;
      }
      if (std::string(name) == "panda_link3") {
        EXPECT_EQ(hull, exact) << "probe " << k;
      }
    }
    EXPECT_GT(separated, 100) << name;
    if (std::string(name) == "panda_link6") {
      EXPECT_GT(lower, 0) << "the hull stands for link6 somewhere";
    }
  }
}

// ---- arm plans ----

SolverOptions armOptions(std::uint32_t seed) {
  SolverOptions o;
  o.seed = seed;
  o.time_limit_s = 120;
  o.max_horizon = 6;
  return o;
}

// Every arm motion has a trajectory from the first to the last configuration of its joint path,
// within the robot's limits; the plan validates, also after a round trip through plan.json.
void expectTimedArmPlan(const Problem& p, const Plan& plan, bool smoothed) {
  const Robot& robot = p.robots[0];
  const geometry::TimingLimits limits{robot.velocityLimits(), robot.accelerationLimits()};
  int motions = 0, changed = 0;
  for (const MotionSmoothing& m : plan.stats.motions) {
    const PlanAction& a = plan.actions[m.action];
    ++motions;
    ASSERT_FALSE(a.joint_path.empty());
    ASSERT_FALSE(a.trajectory.q.empty()) << "action " << m.action;
    EXPECT_LE((a.trajectory.q.front() - a.joint_path.front()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LE((a.trajectory.q.back() - a.joint_path.back()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(geometry::checkTrajectory(a.trajectory, limits, 1e-6), "") << "action " << m.action;
    EXPECT_GT(m.duration_s, 0.0);
    if (smoothed) {
      EXPECT_NE(m.status, "skipped") << m.message;
      EXPECT_LE(m.length_after_m, m.length_before_m + 1e-9) << "action " << m.action << ": " << m.message;
      changed += m.status == "smoothed" || m.status == "shortcut";
    } else {
      EXPECT_EQ(m.status, "skipped");
    }
  }
  EXPECT_EQ(motions, 2 * static_cast<int>(std::count_if(plan.actions.begin(), plan.actions.end(),
                                                       [](const PlanAction& a) { return a.type == ActionType::Pick; })));
  if (smoothed) {
    EXPECT_GT(changed, 0);
  }
  const ValidationResult v = validatePlan(p, plan);
  EXPECT_TRUE(v.ok) << v.message;
}

class ArmSmoothingTest : public testing::TempDirTest {};

// The problem solved with `seed` with the arms' replay shortcut (arm_ipopt off) and by default
// (arm_ipopt); both found plans with the same motions (checked here).
std::pair<SolveResult, SolveResult> solveBothWays(const Problem& p, std::uint32_t seed) {
  SolverOptions o = armOptions(seed);
  o.arm_ipopt = false;
  std::pair<SolveResult, SolveResult> out{solve(p, o), {}};
  o.arm_ipopt = true;
  out.second = solve(p, o);
  EXPECT_EQ(out.first.status, SolveStatus::PlanFound) << out.first.reason;
  EXPECT_EQ(out.first.plan.stats.motions.size(), out.second.plan.stats.motions.size());
  return out;
}

TEST_F(ArmSmoothingTest, SussmanMotionsAreSmoothedTimedAndValid) {
  const Problem p = loadProblem(kSussman);
  const SolveResult r = solve(p, armOptions(1));
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  expectTimedArmPlan(p, r.plan, true);
  // plan.json keeps the joint-space trajectories, and the plan read back validates.
  const std::string file = (dir_ / "sussman.json").string();
  writePlan(r.plan, file);
  const Plan back = readPlan(file);
  for (const MotionSmoothing& m : r.plan.stats.motions) {
    const geometry::Trajectory& t0 = r.plan.actions[m.action].trajectory;
    const geometry::Trajectory& t1 = back.actions[m.action].trajectory;
    ASSERT_EQ(t0.q.size(), t1.q.size());
    EXPECT_LE((t0.q.back() - t1.q.back()).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_TRUE(validatePlan(p, back).ok) << validatePlan(p, back).message;
}

TEST_F(ArmSmoothingTest, ThreeBlocksMotionsAreSmoothedTimedAndValid) {
  const Problem p = loadProblem(kThreeBlocks);
  const SolveResult r = solve(p, armOptions(2));
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  expectTimedArmPlan(p, r.plan, true);
}

// SolverOptions::arm_ipopt (`--arm-ipopt`): the arm's motions through Ipopt. Each is smoothed
// (Ipopt's path, or the certified straight line) with a certified clearance, or it falls back to
// a shortcut and says why; the plan validates; no motion is longer than the default's
// replay shortcut of the same plan by more than a percent, and the plan's total is shorter.
TEST_F(ArmSmoothingTest, ArmIpoptSmoothsWithCertifiedClearance) {
  const Problem p = loadProblem(kThreeBlocks);
  const auto [shortcut, r] = solveBothWays(p, 2);
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  ASSERT_EQ(r.plan.stats.motions.size(), shortcut.plan.stats.motions.size());
  expectTimedArmPlan(p, r.plan, true);
  int through_ipopt = 0;
  double total = 0.0, total_shortcut = 0.0;
  for (std::size_t k = 0; k < r.plan.stats.motions.size(); ++k) {
    const MotionSmoothing& m = r.plan.stats.motions[k];
    const MotionSmoothing& s = shortcut.plan.stats.motions[k];
    ASSERT_EQ(m.action, s.action);
    EXPECT_EQ(s.status, "shortcut") << s.message;
    if (m.status == "smoothed") {
      EXPECT_GT(m.min_clearance_m, 0.0) << "action " << m.action;
      through_ipopt += m.ipopt_iterations > 0;
    } else {
      EXPECT_EQ(m.status, "shortcut") << m.message;
      EXPECT_FALSE(m.message.empty()) << "a fallback says why";
    }
    EXPECT_LE(m.length_after_m, 1.01 * s.length_after_m) << "action " << m.action << ": " << m.message;
    total += m.length_after_m;
    total_shortcut += s.length_after_m;
  }
  EXPECT_GT(through_ipopt, 0);
  EXPECT_LT(total, total_shortcut);
}

// Ipopt's path is at most 1.1 times as long as the default's replay shortcut: in seed 2 of
// mixed_heights_tower the fingers pass 2.9 mm from the block they left, under the 3 mm margin.
// With Ipopt's gradient-based scaling, keeping the margin there took a path 18-72 % longer than
// the collision-free straight line (sessions 7-8), and the straight line was kept (the detour
// rule, tested on its own in Smoothing.ALongDetourToKeepTheMarginIsNotUsed); without it Ipopt
// keeps the margin 0.3 % longer. Either way no motion exceeds 1.1 times, and one that is not
// smoothed says why. (Elsewhere a path may be a few percent longer than the planner's to keep
// the margin.)
TEST_F(ArmSmoothingTest, ArmIpoptStaysWithinATenthOfTheShortcutWhereTheFingersSkimTheBlock) {
  const Problem p = loadProblem(kMixedTower);
  const auto [shortcut, r] = solveBothWays(p, 2);
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  ASSERT_EQ(r.plan.stats.motions.size(), shortcut.plan.stats.motions.size());
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  for (std::size_t k = 0; k < r.plan.stats.motions.size(); ++k) {
    const MotionSmoothing& m = r.plan.stats.motions[k];
    const MotionSmoothing& s = shortcut.plan.stats.motions[k];
    EXPECT_LE(m.length_after_m, 1.1 * s.length_after_m) << "action " << m.action << ": " << m.message;
    if (m.status == "smoothed") {
      EXPECT_GT(m.min_clearance_m, 0.0) << "action " << m.action;
    } else {
      EXPECT_FALSE(m.message.empty()) << "action " << m.action << " (" << m.status << ") says why";
    }
  }
}

TEST_F(ArmSmoothingTest, NoSmoothKeepsThePathsButTimesThem) {
  const Problem p = loadProblem(kThreeBlocks);
  SolverOptions o = armOptions(2);
  o.smooth = false;
  const SolveResult r = solve(p, o);
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  expectTimedArmPlan(p, r.plan, false);
}

// The validator checks an arm trajectory against the joint path and the limits.
TEST_F(ArmSmoothingTest, ValidatorRejectsArmTrajectoriesOffThePathOrTooFast) {
  const Problem p = loadProblem(kThreeBlocks);
  SolverOptions o = armOptions(2);
  o.smooth = false;
  const SolveResult r = solve(p, o);
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const int i = r.plan.stats.motions.front().action;
  Plan off = r.plan;
  geometry::Trajectory& t = off.actions[i].trajectory;
  ASSERT_GE(t.q.size(), 3u);
  t.q[t.q.size() / 2][0] += 0.05;  // a sample off the joint path
  ValidationResult v = validatePlan(p, off);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, i);
  EXPECT_NE(v.message.find("trajectory"), std::string::npos) << v.message;
  Plan fast = r.plan;
  for (double& s : fast.actions[i].trajectory.t_s) s *= 0.5;  // twice as fast
  v = validatePlan(p, fast);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("trajectory"), std::string::npos) << v.message;
}

// ---- several robots ----

// Two disk robots on an empty floor: b first moves from its start into the middle of a's way;
// then a goes around it. Against b at its start (where smoothing used to see it), a's straight
// line is free and smoothing would straighten a's motion through b.
const char* kTwoRobots = R"(weave: 1
name: two-disks
world:
  floor: {min: [0.0, 0.0], max: [6.0, 4.0]}
robots:
  - {name: a, footprint: {radius: 0.2}, height: 0.5, start: [1.0, 2.0, 0.0]}
  - {name: b, footprint: {radius: 0.2}, height: 0.5, start: [3.0, 0.5, 0.0]}
goals:
  - {robot: a, at: [5.0, 2.0, 0.0]}
  - {robot: b, at: [3.0, 2.0, 0.0]}
)";

// Motions are smoothed on several threads, each with a scene of its own; the plan must be the
// one a single thread gives, bit for bit (an arm through Ipopt, and a planar tidy-up plan).
TEST_F(ArmSmoothingTest, SmoothingThreadsDoNotChangeThePlan) {
  for (const std::string& file : {kSussman, std::string(WEAVE_SOURCE_DIR "/examples/tidyup/scenario1_n3.yaml")}) {
    SCOPED_TRACE(file);
    const Problem p = loadProblem(file);
    SolverOptions o = armOptions(3);
    o.max_horizon = 40;
    o.smooth = false;  // the planner's paths, to smooth below
    const SolveResult planned = solve(p, o);
    ASSERT_EQ(planned.status, SolveStatus::PlanFound) << planned.reason;
    o.smooth = true;
    o.arm_ipopt = true;
    std::vector<Plan> plans;
    for (int threads : {1, 2, 3}) {
      o.smoothing_threads = threads;
      Plan plan = planned.plan;
      const ValidationResult v = smoothAndTimePlan(p, plan, o, geometry::Clock::now() + std::chrono::seconds(120));
      ASSERT_TRUE(v.ok) << v.message;
      plans.push_back(std::move(plan));
    }
    int ipopt = 0;
    for (const MotionSmoothing& m : plans[0].stats.motions) ipopt += m.ipopt_iterations;
    EXPECT_GT(ipopt, 0);
    for (std::size_t t = 1; t < plans.size(); ++t) {
      ASSERT_EQ(plans[t].actions.size(), plans[0].actions.size());
      for (std::size_t i = 0; i < plans[0].actions.size(); ++i) {
        const PlanAction &a = plans[0].actions[i], &b = plans[t].actions[i];
        EXPECT_EQ(a.path, b.path) << "action " << i << ", " << t + 1 << " threads";
        EXPECT_EQ(a.joint_path, b.joint_path) << "action " << i << ", " << t + 1 << " threads";
        EXPECT_EQ(a.trajectory.t_s, b.trajectory.t_s) << "action " << i;
        EXPECT_EQ(a.trajectory.q, b.trajectory.q) << "action " << i;
      }
      ASSERT_EQ(plans[t].stats.motions.size(), plans[0].stats.motions.size());
      for (std::size_t k = 0; k < plans[0].stats.motions.size(); ++k) {
        EXPECT_EQ(plans[t].stats.motions[k].status, plans[0].stats.motions[k].status);
        EXPECT_EQ(plans[t].stats.motions[k].message, plans[0].stats.motions[k].message);
        EXPECT_EQ(plans[t].stats.motions[k].ipopt_iterations, plans[0].stats.motions[k].ipopt_iterations);
      }
    }
  }
}

TEST_F(ArmSmoothingTest, MultiRobotMotionsAreSmoothedAgainstTheOtherRobotWhereItStands) {
  const Problem p = loadProblem(write("two.yaml", kTwoRobots));
  Plan plan;
  plan.problem = p.name;
  PlanAction b;
  b.type = ActionType::Transit;
  b.step = 1;
  b.robot = "b";
  b.path = {{3.0, 0.5, 0.0}, {3.0, 2.0, 0.0}};
  PlanAction a;
  a.type = ActionType::Transit;
  a.step = 2;
  a.robot = "a";
  a.path = {{1.0, 2.0, 0.0}, {3.0, 2.8, 0.0}, {5.0, 2.0, 0.0}};  // around b at (3, 2)
  plan.actions = {b, a};
  ASSERT_TRUE(validatePlan(p, plan).ok) << validatePlan(p, plan).message;

  SolverOptions o;
  const ValidationResult v = smoothAndTimePlan(p, plan, o, geometry::Clock::now() + std::chrono::seconds(60));
  ASSERT_TRUE(v.ok) << v.message;
  ASSERT_EQ(plan.stats.motions.size(), 2u);
  const MotionSmoothing& m = plan.stats.motions[1];
  EXPECT_EQ(m.status, "smoothed") << m.message;
  EXPECT_EQ(m.message.find("rejected"), std::string::npos) << m.message;
  // Shorter than the planner's detour, and still around b: at x = 3 the path passes b's disk by
  // the clearance margin at least (radii 0.2 + 0.2).
  const double detour = (Eigen::Vector2d(2.0, 0.8)).norm() * 2;
  EXPECT_LT(m.length_after_m, detour - 1e-3);
  EXPECT_GT(m.length_after_m, 4.0 + 1e-3);
  const std::vector<Eigen::Vector3d>& path = plan.actions[1].path;
  double closest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < path.size(); ++k)
    for (int s = 0; s <= 100; ++s) {
      const Eigen::Vector2d q = path[k].head<2>() + (path[k + 1].head<2>() - path[k].head<2>()) * (s / 100.0);
      closest = std::min(closest, (q - Eigen::Vector2d(3.0, 2.0)).norm());
    }
  EXPECT_GE(closest, 0.4 + o.smoothing.margin_m - 1e-4);
  EXPECT_GT(m.min_clearance_m, 0.0);
}

}  // namespace
}  // namespace weave
