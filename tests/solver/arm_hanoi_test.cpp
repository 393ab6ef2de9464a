// Towers of Hanoi, blocks world 5-8 and benchmark problem 2 with the Panda (docs/arms.md): discs
// of different footprints threaded on rods, the stacking rule of the problem file
// (may_stand_on) in the loader, the arm graph and the validator, and stack levels pruned by
// geometry under a hovering obstacle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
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

const std::string kDir = WEAVE_SOURCE_DIR "/examples/panda_table/";

SolverOptions options(int max_horizon) {
  SolverOptions o;
  o.seed = 1;
  o.time_limit_s = 120;
  o.max_horizon = max_horizon;
  o.smooth = false;  // the search and validation are tested here; arm smoothing elsewhere
  return o;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The example's text with the URDF path made absolute, so that it loads from a temporary folder.
std::string exampleText(const std::string& name) {
  std::string text = readText(kDir + name);
  text.replace(text.find("urdf: ../robots"), std::string("urdf: ../robots").size(), "urdf: " WEAVE_SOURCE_DIR "/examples/robots");
  return text;
}

void replaceOnce(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

// Replays the plan's places: after each, every object standing on another is allowed there by
// its may_stand_on (checked independently of the validator, from the poses alone).
void expectStackingRuleKept(const Problem& p, const Plan& plan) {
  std::vector<Isometry3d> X;
  for (const Object& o : p.objects) X.push_back(o.X_WO_initial);
  for (std::size_t i = 0; i < plan.actions.size(); ++i) {
    const PlanAction& a = plan.actions[i];
    if (a.type != ActionType::Place) continue;
    X[objectIndex(p, a.object)] = a.X_WO;
    for (std::size_t t = 0; t < p.objects.size(); ++t)
      for (std::size_t b = 0; b < p.objects.size(); ++b)
        if (t != b && objectOn(p.objects[t], X[t], p.objects[b], X[b])) {
          EXPECT_TRUE(mayStandOn(p.objects[t], p.objects[b])) << "action " << i << ": " << p.objects[t].name << " on " << p.objects[b].name;
        }
  }
}

int places(const Plan& plan) {
  return static_cast<int>(std::count_if(plan.actions.begin(), plan.actions.end(),
                                        [](const PlanAction& a) { return a.type == ActionType::Place; }));
}

// Every goal of the problem holds at the plan's end (checked here, not by the validator).
void expectGoals(const Problem& p, const Plan& plan) {
  const std::vector<Isometry3d> X = finalPoses(p, plan);
  for (const Goal& g : p.goals) {
    const int o = objectIndex(p, g.subject);
    if (g.kind == GoalKind::ObjectIn) {
      EXPECT_TRUE(objectIn(p, p.objects[o], X[o], g.target)) << g.subject << " in " << g.target;
    }
    if (g.kind == GoalKind::ObjectOn) {
      const int b = objectIndex(p, g.target);
      EXPECT_TRUE(objectOn(p.objects[o], X[o], p.objects[b], X[b])) << g.subject << " on " << g.target;
    }
  }
}

class ArmHanoiTest : public testing::TempDirTest {};

TEST_F(ArmHanoiTest, HanoiGraphStacksDiscsOfDifferentSizesByTheRule) {
  const Problem p = loadProblem(kDir + "hanoi3.yaml");
  const int d1 = objectIndex(p, "disc_1"), d3 = objectIndex(p, "disc_3");
  ASSERT_TRUE(p.objects[d1].may_stand_on.has_value());
  EXPECT_EQ(*p.objects[d1].may_stand_on, (std::vector<std::string>{"disc_2", "disc_3"}));
  EXPECT_TRUE(mayStandOn(p.objects[d1], p.objects[d3]));
  EXPECT_FALSE(mayStandOn(p.objects[d3], p.objects[d1]));
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_FALSE(g.timed_out);
  ASSERT_EQ(g.infeasible_reason, "");
  EXPECT_EQ(g.levels, 3);
  // Discs start stacked on rod a: disc_3 at level 0, disc_1 at level 2.
  EXPECT_EQ(g.objects[d1].placements[g.task.objects[d1].initial_placement].level, 2);
  EXPECT_EQ(g.objects[d3].placements[g.task.objects[d3].initial_placement].level, 0);
  // Supports come from may_stand_on: never a smaller disc under a larger one.
  int supports = 0;
  for (const auto& req : g.task.supports) {
    for (const auto& s : req.supports) {
      EXPECT_TRUE(mayStandOn(p.objects[req.top.object], p.objects[s.object]))
          << p.objects[req.top.object].name << " on " << p.objects[s.object].name;
      ++supports;
    }
    if (req.top.object == d3) {
      EXPECT_TRUE(req.supports.empty());  // the largest disc stands on the table only
    }
  }
  EXPECT_GT(supports, 0);
  // Leaving a rod takes a lift past its top: longer than the default 5 cm at the bottom of rod a.
  const auto& bottom = g.objects[d3].placements[g.task.objects[d3].initial_placement];
  const Obstacle* rod = nullptr;
  for (const Obstacle& ob : p.obstacles)
    if (ob.name == "rod_a") rod = &ob;
  ASSERT_NE(rod, nullptr);
  const double rod_top = geometry::boundsOf(rod->shape, rod->X_WO).max_m.z();
  const double disc_bottom = geometry::boundsOf(p.objects[d3].shape, bottom.X_WO).min_m.z();
  EXPECT_GT(bottom.lift_m, rod_top - disc_bottom);
  // The discs' holes let the rods through: every spot of the graph is a rod, and no placement
  // there collides with it (none was pruned).
  EXPECT_EQ(g.pruned_placements, 0);
}

TEST_F(ArmHanoiTest, SolvesHanoiWithThreeDiscs) {
  const Problem p = loadProblem(kDir + "hanoi3.yaml");
  const SolveResult r = solve(p, options(10));
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  EXPECT_EQ(places(r.plan), 7);  // 2^3 - 1
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  expectGoals(p, r.plan);
  expectStackingRuleKept(p, r.plan);
  // plan.json round trip: the plan read back validates too.
  const std::string path = (dir_ / "plan.json").string();
  writePlan(r.plan, path);
  const ValidationResult back = validatePlan(p, readPlan(path));
  EXPECT_TRUE(back.ok) << back.message;
}

TEST_F(ArmHanoiTest, SolvesHanoiWithFourDiscs) {
  const Problem p = loadProblem(kDir + "hanoi4.yaml");
  const SolveResult r = solve(p, options(20));
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  EXPECT_EQ(places(r.plan), 15);  // 2^4 - 1
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  expectGoals(p, r.plan);
  expectStackingRuleKept(p, r.plan);
}

// 31 moves, 10 s alone and up to 45 s on a loaded machine (the SMT horizons 1..31,
// bench/RESULTS.md): run by the ctest entry
// arm.hanoi5 (label slow), which sets WEAVE_SLOW_TESTS; skipped in the discovered tests.
TEST_F(ArmHanoiTest, SolvesHanoiWithFiveDiscs) {
  if (!std::getenv("WEAVE_SLOW_TESTS")) GTEST_SKIP() << "slow: ctest runs it as arm.hanoi5";
  const Problem p = loadProblem(kDir + "hanoi5.yaml");
  SolverOptions o = options(40);
  o.time_limit_s = 300;
  const SolveResult r = solve(p, o);
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  EXPECT_EQ(places(r.plan), 31);  // 2^5 - 1
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  expectGoals(p, r.plan);
  expectStackingRuleKept(p, r.plan);
}

// The same plan on the same geometry, but with a rule that forbids one of its places: the
// validator names that place.
TEST_F(ArmHanoiTest, ValidatorRejectsALargerDiscOnASmallerOne) {
  const Problem p = loadProblem(kDir + "hanoi3.yaml");
  const SolveResult r = solve(p, options(10));
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  ASSERT_TRUE(validatePlan(p, r.plan).ok);
  // The first place of the plan onto another disc: which disc on which.
  std::vector<Isometry3d> X;
  for (const Object& o : p.objects) X.push_back(o.X_WO_initial);
  int action = -1, top = -1, below = -1;
  for (std::size_t i = 0; i < r.plan.actions.size() && action < 0; ++i) {
    const PlanAction& a = r.plan.actions[i];
    if (a.type != ActionType::Place) continue;
    const int o = objectIndex(p, a.object);
    X[o] = a.X_WO;
    for (std::size_t b = 0; b < p.objects.size(); ++b)
      if (static_cast<int>(b) != o && objectOn(p.objects[o], X[o], p.objects[b], X[b])) {
        action = static_cast<int>(i);
        top = o;
        below = static_cast<int>(b);
      }
  }
  ASSERT_GE(action, 0);
  Problem swapped = p;  // `top` may no longer stand on `below`: as if it were the larger disc
  auto& allowed = *swapped.objects[top].may_stand_on;
  allowed.erase(std::remove(allowed.begin(), allowed.end(), p.objects[below].name), allowed.end());
  const ValidationResult v = validatePlan(swapped, r.plan);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, action);
  EXPECT_NE(v.message.find(p.objects[top].name + " may not stand on " + p.objects[below].name), std::string::npos) << v.message;
}

TEST_F(ArmHanoiTest, LoaderEnforcesTheStackingRule) {
  {  // disc_2 starts on disc_3, but may stand on nothing: an error at disc_2's pose.
    std::string text = exampleText("hanoi3.yaml");
    replaceOnce(text, "may_stand_on: [disc_3]", "may_stand_on: []");
    const std::string path = write("start.yaml", text);
    try {
      loadProblem(path);
      ADD_FAILURE() << "no error";
    } catch (const ProblemError& e) {
      EXPECT_NE(std::string(e.what()).find("object 'disc_2' starts on 'disc_3', which is not in its may_stand_on"), std::string::npos) << e.what();
      EXPECT_EQ(e.where().file, path);
      EXPECT_GT(e.where().line, 0);
    }
  }
  {  // An unknown name.
    std::string text = exampleText("hanoi3.yaml");
    replaceOnce(text, "may_stand_on: [disc_3]", "may_stand_on: [disc_3, disc_9]");
    try {
      loadProblem(write("unknown.yaml", text));
      ADD_FAILURE() << "no error";
    } catch (const ProblemError& e) {
      EXPECT_NE(std::string(e.what()).find("may_stand_on names unknown object 'disc_9'"), std::string::npos) << e.what();
      EXPECT_GT(e.where().line, 0);
    }
  }
  {  // A goal against the rule: the large disc on the small one.
    std::string text = exampleText("hanoi3.yaml");
    text += "  - {object: disc_3, on: disc_1}\n";
    try {
      loadProblem(write("goal.yaml", text));
      ADD_FAILURE() << "no error";
    } catch (const ProblemError& e) {
      EXPECT_NE(std::string(e.what()).find("which is not in its may_stand_on"), std::string::npos) << e.what();
    }
  }
}

// Benchmark problem 2: under the shelf the arm handles two levels, not three (IK against the
// shelf); the goal tower of three therefore stands on the free part of the table.
TEST_F(ArmHanoiTest, ProblemTwoBuildsTheTowerOnTheFreePart) {
  const Problem p = loadProblem(kDir + "problem2.yaml");
  const ArmGraph g = buildArmGraph(p, ArmGraphOptions{});
  ASSERT_EQ(g.infeasible_reason, "");
  ASSERT_GE(g.levels, 3);
  const Obstacle* shelf = nullptr;
  for (const Obstacle& ob : p.obstacles)
    if (ob.name == "shelf") shelf = &ob;
  ASSERT_NE(shelf, nullptr);
  const geometry::Aabb under = geometry::boundsOf(shelf->shape, shelf->X_WO);
  auto underShelf = [&](const Isometry3d& X) {
    const Vector3d t = X.translation();
    return t.x() > under.min_m.x() && t.x() < under.max_m.x() && t.y() > under.min_m.y() && t.y() < under.max_m.y();
  };
  int accessible[2][3] = {{0, 0, 0}, {0, 0, 0}};  // [under the shelf][level]
  for (const auto& a : g.task.accesses) {
    const auto& pl = g.objects[a.object].placements[a.placement];
    if (pl.level < 3) ++accessible[underShelf(pl.X_WO) ? 1 : 0][pl.level];
  }
  EXPECT_GT(accessible[1][0], 0);
  EXPECT_GT(accessible[1][1], 0);
  EXPECT_EQ(accessible[1][2], 0);  // the third level under the shelf is out of the arm's reach
  EXPECT_GT(accessible[0][2], 0);
  const SolveResult r = solve(p, options(8));
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  expectGoals(p, r.plan);
  const std::vector<Isometry3d> X = finalPoses(p, r.plan);
  for (const Isometry3d& x : X) EXPECT_FALSE(underShelf(x));
  // Without the shelf two moves would do (B onto C where C stands, A onto B); C moves out first.
  EXPECT_EQ(places(r.plan), 3);
}

class ArmBlocksTest : public ::testing::TestWithParam<int> {};

TEST_P(ArmBlocksTest, SolvesAndValidates) {
  const Problem p = loadProblem(kDir + "blocks" + std::to_string(GetParam()) + ".yaml");
  const SolveResult r = solve(p, options(12));
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  expectGoals(p, r.plan);
  EXPECT_GE(places(r.plan), static_cast<int>(p.objects.size()) - 1);
}

INSTANTIATE_TEST_SUITE_P(Blocks, ArmBlocksTest, ::testing::Values(5, 6, 7, 8));

}  // namespace
}  // namespace weave
