// Stacking objects of different heights with the Panda (docs/arms.md "Placements"): the arm
// graph puts an object's placements at the sums of the heights of the objects that can stand
// below it, each elevated placement is supported exactly by the placements whose top is its
// bottom, and the mixed-height tower and Sussman examples are solved and validated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "support/plan_test_util.h"
#include "support/temp_dir_test.h"
#include "weave/placement_graph/arm_graph.h"
#include "weave/solver/plan.h"
#include "weave/solver/solver.h"

namespace weave {
namespace {

using testing::objectIndex;
using testing::finalPoses;
using testing::movedObjects;

using placement_graph::ArmGraph;
using placement_graph::ArmGraphOptions;
using placement_graph::buildArmGraph;
using placement_graph::Placed;

const std::string kSussman = WEAVE_SOURCE_DIR "/examples/panda_table/mixed_heights_sussman.yaml";
const std::string kTower = WEAVE_SOURCE_DIR "/examples/panda_table/mixed_heights_tower.yaml";
constexpr double kTableTop_m = 0.7;
constexpr double kGap_m = 0.002;  // ArmGraphOptions::rest_gap_m

double heightOf(const Object& o) {
  const geometry::Aabb b = geometry::boundsOf(o.shape, Isometry3d::Identity());
  return b.max_m.z() - b.min_m.z();
}

double bottomOf(const Problem& p, const ArmGraph& g, int o, int pl) {
  return geometry::boundsOf(p.objects[o].shape, g.objects[o].placements[pl].X_WO).min_m.z();
}

double topOf(const Problem& p, const ArmGraph& g, int o, int pl) {
  return geometry::boundsOf(p.objects[o].shape, g.objects[o].placements[pl].X_WO).max_m.z();
}

// Bottom heights above the table of o's placements at spot s, sorted, merged at 0.1 mm.
std::vector<double> bottomsAt(const Problem& p, const ArmGraph& g, int o, int s) {
  std::vector<double> z;
  for (std::size_t pl = 0; pl < g.objects[o].placements.size(); ++pl)
    if (g.objects[o].placements[pl].spot == s) z.push_back(bottomOf(p, g, o, static_cast<int>(pl)) - kTableTop_m);
  std::sort(z.begin(), z.end());
  z.erase(std::unique(z.begin(), z.end(), [](double a, double b) { return std::abs(a - b) < 1e-4; }), z.end());
  return z;
}

// Every sum of (height + gap) over subsets of the other objects with at most max_below members.
std::vector<double> expectedBottoms(const Problem& p, int o, int max_below) {
  std::vector<int> others;
  for (int x = 0; x < static_cast<int>(p.objects.size()); ++x)
    if (x != o) others.push_back(x);
  std::vector<double> z;
  for (unsigned mask = 0; mask < (1u << others.size()); ++mask) {
    if (__builtin_popcount(mask) > max_below) continue;
    double sum = kGap_m;
    for (std::size_t i = 0; i < others.size(); ++i)
      if (mask & (1u << i)) sum += heightOf(p.objects[others[i]]) + kGap_m;
    z.push_back(sum);
  }
  std::sort(z.begin(), z.end());
  z.erase(std::unique(z.begin(), z.end(), [](double a, double b) { return std::abs(a - b) < 1e-4; }), z.end());
  return z;
}

// A spot that is no object's initial spot, where o has placements.
int someGridSpot(const ArmGraph& g, int o) {
  std::set<int> initial;
  for (std::size_t x = 0; x < g.objects.size(); ++x)
    initial.insert(g.objects[x].placements[g.task.objects[x].initial_placement].spot);
  for (const auto& pl : g.objects[o].placements)
    if (!initial.count(pl.spot)) return pl.spot;
  return -1;
}

SolverOptions fastOptions() {
  SolverOptions o;
  o.seed = 1;
  o.time_limit_s = 120;
  o.max_horizon = 6;
  return o;
}

// Sussman with blocks of 4 (A), 6 (B) and 3 cm (C): stacks of up to three, so each block's
// placements are at the four sums of the other two blocks' heights.
TEST(ArmStackingTest, PlacementsAreAtTheSumsOfTheHeightsBelow) {
  const Problem p = loadProblem(kSussman);
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_FALSE(g.timed_out);
  ASSERT_EQ(g.infeasible_reason, "");
  const int a = objectIndex(p, "block_a"), b = objectIndex(p, "block_b"), c = objectIndex(p, "block_c");
  ASSERT_NEAR(heightOf(p.objects[a]), 0.04, 1e-12);
  ASSERT_NEAR(heightOf(p.objects[b]), 0.06, 1e-12);
  ASSERT_NEAR(heightOf(p.objects[c]), 0.03, 1e-12);
  for (int o : {a, b, c}) {
    const int s = someGridSpot(g, o);
    ASSERT_GE(s, 0);
    const std::vector<double> got = bottomsAt(p, g, o, s), want = expectedBottoms(p, o, 2);
    ASSERT_EQ(got.size(), 4u) << p.objects[o].name;
    ASSERT_EQ(got.size(), want.size()) << p.objects[o].name;
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], 1e-9) << p.objects[o].name << " level " << i;
  }
  // A's heights written out: the table, on C, on B, on both.
  const std::vector<double> za = bottomsAt(p, g, a, someGridSpot(g, a));
  EXPECT_NEAR(za[0], 0.002, 1e-9);
  EXPECT_NEAR(za[1], 0.002 + 0.032, 1e-9);
  EXPECT_NEAR(za[2], 0.002 + 0.062, 1e-9);
  EXPECT_NEAR(za[3], 0.002 + 0.094, 1e-9);
  // Every placement's bottom is the spot's level offset above level 0; levels increase.
  for (int o : {a, b, c})
    for (std::size_t pl = 0; pl < g.objects[o].placements.size(); ++pl) {
      const auto& place = g.objects[o].placements[pl];
      ASSERT_GE(place.level, 0);
      ASSERT_LT(place.level, g.levels);
      EXPECT_NEAR(bottomOf(p, g, o, static_cast<int>(pl)), kTableTop_m + kGap_m + g.level_offset_m[place.level], 1e-4)
          << g.placementName(o, static_cast<int>(pl));
    }
  ASSERT_EQ(static_cast<int>(g.level_offset_m.size()), g.levels);
  for (int k = 1; k < g.levels; ++k) EXPECT_GT(g.level_offset_m[k], g.level_offset_m[k - 1]);
  // C starts on A with its initial pose, A's top 2 mm below its bottom.
  const int ci = g.task.objects[c].initial_placement, ai = g.task.objects[a].initial_placement;
  EXPECT_TRUE(g.objects[c].placements[ci].X_WO.isApprox(p.objects[c].X_WO_initial));
  EXPECT_EQ(g.objects[c].placements[ci].spot, g.objects[a].placements[ai].spot);
  EXPECT_NEAR(g.level_offset_m[g.objects[c].placements[ci].level], 0.042, 1e-9);
  // Goals follow the chain C, B, A: B at C's top, A at B's top on C.
  ASSERT_FALSE(g.task.objects[a].goal_placements.empty());
  for (int pl : g.task.objects[c].goal_placements) EXPECT_NEAR(bottomOf(p, g, c, pl), 0.702, 1e-9);
  for (int pl : g.task.objects[b].goal_placements) EXPECT_NEAR(bottomOf(p, g, b, pl), 0.702 + 0.032, 1e-9);
  for (int pl : g.task.objects[a].goal_placements) EXPECT_NEAR(bottomOf(p, g, a, pl), 0.702 + 0.032 + 0.062, 1e-9);
}

// Each placement above the table has exactly one support requirement, whose supports are the
// placements at its spot of other objects (that it may stand on) whose top is its bottom less
// the rest gap; at its chain height an object with an 'on' goal stands on its goal support only.
void expectSupportsMatchTops(const std::string& path) {
  const Problem p = loadProblem(path);
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_FALSE(g.timed_out);
  ASSERT_EQ(g.infeasible_reason, "");
  const int n = static_cast<int>(p.objects.size());
  std::vector<int> on_target(n, -1);
  for (const Goal& goal : p.goals)
    if (goal.kind == GoalKind::ObjectOn) on_target[objectIndex(p, goal.subject)] = objectIndex(p, goal.target);
  int elevated = 0, nonempty = 0;
  for (int o = 0; o < n; ++o)
    for (int pl = 0; pl < static_cast<int>(g.objects[o].placements.size()); ++pl) {
      const auto& place = g.objects[o].placements[pl];
      std::vector<const placement_graph::SupportRequirement*> reqs;
      for (const auto& r : g.task.supports)
        if (r.top == Placed{o, pl}) reqs.push_back(&r);
      const double bottom = bottomOf(p, g, o, pl);
      if (bottom < kTableTop_m + kGap_m + 1e-4) {
        EXPECT_TRUE(reqs.empty()) << g.placementName(o, pl) << " stands on the table";
        continue;
      }
      ++elevated;
      ASSERT_EQ(reqs.size(), 1u) << g.placementName(o, pl);
      // The goal height of o: its chain's heights below it.
      double chain_bottom = -1;
      if (on_target[o] >= 0) {
        chain_bottom = kTableTop_m + kGap_m;
        for (int x = on_target[o]; x >= 0; x = on_target[x]) chain_bottom += heightOf(p.objects[x]) + kGap_m;
      }
      const bool at_chain_height = chain_bottom > 0 && std::abs(bottom - chain_bottom) < 1e-4 && pl != g.task.objects[o].initial_placement;
      std::set<std::pair<int, int>> want, got;
      for (int o2 = 0; o2 < n; ++o2) {
        if (o2 == o || !mayStandOn(p.objects[o], p.objects[o2]) || (at_chain_height && o2 != on_target[o])) continue;
        for (int p2 = 0; p2 < static_cast<int>(g.objects[o2].placements.size()); ++p2)
          if (g.objects[o2].placements[p2].spot == place.spot && std::abs(topOf(p, g, o2, p2) + kGap_m - bottom) < 1e-4)
            want.insert({o2, p2});
      }
      for (const Placed& s : reqs[0]->supports) got.insert({s.object, s.placement});
      EXPECT_EQ(got, want) << g.placementName(o, pl);
      nonempty += !got.empty();
    }
  EXPECT_GT(elevated, 0);
  EXPECT_GT(nonempty, 0);
}

TEST(ArmStackingTest, SupportsAreThePlacementsWhoseTopMatchesSussman) { expectSupportsMatchTops(kSussman); }
TEST(ArmStackingTest, SupportsAreThePlacementsWhoseTopMatchesTower) { expectSupportsMatchTops(kTower); }

// Capped heights: at most max_stack_heights levels per object, but its chain (goal) and
// initial heights always.
TEST(ArmStackingTest, StackHeightsAreCappedButKeepGoalAndInitialHeights) {
  const Problem p = loadProblem(kSussman);
  ArmGraphOptions options;
  options.max_stack_heights = 1;
  const ArmGraph g = buildArmGraph(p, options);
  ASSERT_FALSE(g.timed_out);
  ASSERT_EQ(g.infeasible_reason, "");
  const int a = objectIndex(p, "block_a"), b = objectIndex(p, "block_b"), c = objectIndex(p, "block_c");
  // A: the table and its goal height; B: the table and its goal height; C: the table (its goal)
  // and its initial height on A.
  EXPECT_EQ(bottomsAt(p, g, a, someGridSpot(g, a)).size(), 2u);
  EXPECT_EQ(bottomsAt(p, g, b, someGridSpot(g, b)).size(), 2u);
  const int ci = g.task.objects[c].initial_placement;
  EXPECT_EQ(bottomsAt(p, g, c, g.objects[c].placements[ci].spot).size(), 2u);
  for (int pl : g.task.objects[a].goal_placements) EXPECT_NEAR(bottomOf(p, g, a, pl), 0.702 + 0.032 + 0.062, 1e-9);
  EXPECT_FALSE(g.task.objects[a].goal_placements.empty());
}

// The tower of three heights: tall in the goal area, mid at its top (8 cm + 2 mm up), short at
// mid's top.
TEST(ArmStackingTest, TowerGoalHeightsFollowTheChain) {
  const Problem p = loadProblem(kTower);
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_EQ(g.infeasible_reason, "");
  const int tall = objectIndex(p, "tall"), mid = objectIndex(p, "mid"), shrt = objectIndex(p, "short");
  for (int o : {tall, mid, shrt}) ASSERT_FALSE(g.task.objects[o].goal_placements.empty()) << p.objects[o].name;
  for (int pl : g.task.objects[tall].goal_placements) {
    EXPECT_NEAR(bottomOf(p, g, tall, pl), 0.702, 1e-9);
    EXPECT_TRUE(objectIn(p, p.objects[tall], g.objects[tall].placements[pl].X_WO, "goal_area"));
  }
  for (int pl : g.task.objects[mid].goal_placements) EXPECT_NEAR(bottomOf(p, g, mid, pl), 0.702 + 0.082, 1e-9);
  for (int pl : g.task.objects[shrt].goal_placements) EXPECT_NEAR(bottomOf(p, g, shrt, pl), 0.702 + 0.082 + 0.052, 1e-9);
}

TEST(ArmStackingTest, SolvesTheMixedHeightSussmanAnomaly) {
  const Problem p = loadProblem(kSussman);
  const SolveResult r = solve(p, fastOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  EXPECT_EQ(movedObjects(r.plan), (std::vector<std::string>{"block_c", "block_b", "block_a"}));
  const std::vector<Isometry3d> X = finalPoses(p, r.plan);
  const int a = objectIndex(p, "block_a"), b = objectIndex(p, "block_b"), c = objectIndex(p, "block_c");
  EXPECT_TRUE(objectOn(p.objects[a], X[a], p.objects[b], X[b]));
  EXPECT_TRUE(objectOn(p.objects[b], X[b], p.objects[c], X[c]));
  // Each at the top of the one below, 2 mm up.
  const auto box = [&](int o) { return geometry::boundsOf(p.objects[o].shape, X[o]); };
  EXPECT_NEAR(box(a).min_m.z() - box(b).max_m.z(), kGap_m, 1e-6);
  EXPECT_NEAR(box(b).min_m.z() - box(c).max_m.z(), kGap_m, 1e-6);
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
}

TEST(ArmStackingTest, SolvesTheTowerOfThreeHeights) {
  const Problem p = loadProblem(kTower);
  const SolveResult r = solve(p, fastOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  EXPECT_EQ(movedObjects(r.plan), (std::vector<std::string>{"tall", "mid", "short"}));
  const std::vector<Isometry3d> X = finalPoses(p, r.plan);
  const int tall = objectIndex(p, "tall"), mid = objectIndex(p, "mid"), shrt = objectIndex(p, "short");
  EXPECT_TRUE(objectIn(p, p.objects[tall], X[tall], "goal_area"));
  EXPECT_TRUE(objectOn(p.objects[mid], X[mid], p.objects[tall], X[tall]));
  EXPECT_TRUE(objectOn(p.objects[shrt], X[shrt], p.objects[mid], X[mid]));
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
}

class ArmStackingFileTest : public testing::TempDirTest {};

// The world (everything before objects:) and the robot (robots: up to goals:) of the mixed-height
// Sussman example, for problems written with other objects; the URDF path made absolute.
std::pair<std::string, std::string> sussmanWorldAndRobot() {
  std::ifstream in(kSussman);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::string robot = text.substr(text.find("robots:"));
  robot = robot.substr(0, robot.find("goals:"));
  robot.replace(robot.find("urdf: ../robots"), std::string("urdf: ../robots").size(), "urdf: " WEAVE_SOURCE_DIR "/examples/robots");
  return {text.substr(0, text.find("objects:")), robot};
}

// Five boxes of five heights (2 to 6 cm) spread on the table, the goal one tower of all five:
// 16 stack sums per object, capped at max_stack_heights (8) heights per spot, the goal heights
// among them, and each goal placement above the table supported by its goal support there.
TEST_F(ArmStackingFileTest, ManyHeightsAreCappedAndTheTowerSolved) {
  const auto [head, robot] = sussmanWorldAndRobot();
  const std::vector<std::string> names = {"b2", "b3", "b4", "b5", "b6"};  // bottom first in the goal
  const double xy[5][2] = {{0.4, -0.2}, {0.6, -0.2}, {0.4, 0.2}, {0.6, 0.2}, {0.5, 0.0}};
  std::string objects = "objects:\n", goals = "goals:\n";
  for (int i = 0; i < 5; ++i) {
    const double h = 0.02 + 0.01 * i;
    objects += "  - {name: " + names[i] + ", shape: {box: [0.05, 0.05, " + std::to_string(h) + "]}, pose: [" + std::to_string(xy[i][0]) +
               ", " + std::to_string(xy[i][1]) + ", " + std::to_string(kTableTop_m + kGap_m + h / 2) +
               ", 0, 0, 0], grasps: {generate: [top]}}\n";
    if (i > 0) goals += "  - {object: " + names[i] + ", on: " + names[i - 1] + "}\n";
  }
  const Problem p = loadProblem(write("five_heights.yaml", head + objects + robot + goals));
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_FALSE(g.timed_out);
  ASSERT_EQ(g.infeasible_reason, "");
  EXPECT_GT(g.levels, 8);  // the objects' heights together are more than one object's
  double chain_bottom = kTableTop_m + kGap_m;
  for (int i = 0; i < 5; ++i) {
    const int o = objectIndex(p, names[i]);
    EXPECT_GT(expectedBottoms(p, o, 4).size(), 8u);
    for (std::size_t s = 0; s < 6; ++s) EXPECT_LE(bottomsAt(p, g, o, static_cast<int>(s)).size(), 8u) << names[i];
    const auto& goal = g.task.objects[o].goal_placements;
    ASSERT_FALSE(goal.empty()) << names[i];
    for (int pl : goal) {
      EXPECT_NEAR(bottomOf(p, g, o, pl), chain_bottom, 1e-9) << names[i];
      if (i == 0) continue;
      bool supported = false;
      for (const auto& r : g.task.supports)
        if (r.top == Placed{o, pl}) {
          supported = !r.supports.empty();
          for (const Placed& below : r.supports) {
            EXPECT_EQ(below.object, objectIndex(p, names[i - 1]));
            EXPECT_NEAR(topOf(p, g, below.object, below.placement) + kGap_m, chain_bottom, 1e-9);
          }
        }
      EXPECT_TRUE(supported) << g.placementName(o, pl);
    }
    chain_bottom += 0.02 + 0.01 * i + kGap_m;
  }
  const SolveResult r = solve(p, fastOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  EXPECT_EQ(movedObjects(r.plan), (std::vector<std::string>{"b3", "b4", "b5", "b6"}));
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
}

// Heights within the 1 mm tolerance of one another along the goal chain (found in review): y's
// goal height (on z, 3.09 cm) is 0.9 mm above p's initial height (on q, 3.00 cm), x's (on y) 0.9
// mm below r's initial height (on s, 7.38 cm). Snapped to those, x's goal would float 1.8 mm over
// y's top and have no support; goal and initial heights are therefore never snapped.
TEST_F(ArmStackingFileTest, NearlyEqualHeightsKeepTheGoalTowerSupported) {
  const auto [head, robot] = sussmanWorldAndRobot();
  struct Box {
    const char* name;
    double x, y, h;
    const char* on;  // the box it starts on, or nullptr
  };
  const std::vector<Box> boxes = {{"s", 0.4, -0.2, 0.0738, nullptr}, {"r", 0.4, -0.2, 0.03, "s"},
                                  {"q", 0.6, -0.2, 0.03, nullptr},    {"p", 0.6, -0.2, 0.03, "q"},
                                  {"z", 0.4, 0.2, 0.0309, nullptr},   {"y", 0.6, 0.2, 0.04, nullptr},
                                  {"x", 0.5, 0.0, 0.03, nullptr}};
  std::string objects = "objects:\n";
  std::map<std::string, double> top;
  for (const Box& b : boxes) {
    const double bottom = b.on ? top[b.on] + kGap_m : kTableTop_m + kGap_m;
    top[b.name] = bottom + b.h;
    objects += std::string("  - {name: ") + b.name + ", class: block, shape: {box: [0.05, 0.05, " + std::to_string(b.h) +
               "]}, pose: [" + std::to_string(b.x) + ", " + std::to_string(b.y) + ", " + std::to_string(bottom + b.h / 2) +
               ", 0, 0, 0], grasps: {generate: [top]}}\n";
  }
  const Problem p = loadProblem(write("near_heights.yaml", head + objects + robot + "goals:\n  - {object: y, on: z}\n  - {object: x, on: y}\n"));
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_EQ(g.infeasible_reason, "");
  const int x = objectIndex(p, "x"), y = objectIndex(p, "y");
  const auto& x_goal = g.task.objects[x].goal_placements;
  ASSERT_FALSE(x_goal.empty());
  const auto& y_goal = g.task.objects[y].goal_placements;
  for (int pl : x_goal) {
    bool on_y_goal = false;  // exactly on y's top at one of y's goal placements
    for (const auto& req : g.task.supports)
      if (req.top == Placed{x, pl})
        for (const Placed& below : req.supports) {
          EXPECT_EQ(below.object, y);
          const double gap_m = bottomOf(p, g, x, pl) - topOf(p, g, y, below.placement);
          EXPECT_NEAR(gap_m, kGap_m, 0.001);  // height_tolerance_m
          on_y_goal = on_y_goal || (std::count(y_goal.begin(), y_goal.end(), below.placement) > 0 &&
                                    std::abs(gap_m - kGap_m) < 1e-9);
        }
    EXPECT_TRUE(on_y_goal) << g.placementName(x, pl);
  }
  const SolveResult r = solve(p, fastOptions());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  EXPECT_EQ(movedObjects(r.plan), (std::vector<std::string>{"y", "x"}));
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
}

}  // namespace
}  // namespace weave
