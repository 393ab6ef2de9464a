// Symbolic actions with a held object (SymbolicAction::held_object, PDDL (holding r o)): they
// happen inside a Move of the object, between its two transfer legs. The legs are blocked like
// any transfer; the second one sees the action's effects (a door opened by the robot holding the
// box); the action's preconditions are read before the step; its robot stands still at the
// action's configuration in a parallel step's state (no other robot acts).
#include <gtest/gtest.h>

#include <chrono>

#include "weave/encoder/encoder.h"

namespace weave::encoder {
namespace {

using Kind = DiscreteStep::Kind;

std::chrono::steady_clock::time_point later() { return std::chrono::steady_clock::now() + std::chrono::seconds(60); }

struct Session {
  explicit Session(const DiscreteTask& t, EncoderOptions o = {})
      : backend(makeZ3Backend()), enc(std::make_unique<Encoder>(t, *backend, o)) {}
  SolveOutcome solve(int k) { return enc->solve(k, later()); }
  std::unique_ptr<SmtBackend> backend;
  std::unique_ptr<Encoder> enc;
};

SymbolicAction heldAction(std::string name, std::vector<int> configs, std::vector<FluentValue> pre, std::vector<int> add,
                          int object) {
  SymbolicAction a;
  a.name = std::move(name);
  a.configs = std::move(configs);
  a.preconditions = std::move(pre);
  a.add = std::move(add);
  a.cost = 1.0;
  a.held_object = object;
  a.held_robot = 0;
  return a;
}

// One robot (config 0 the start), a cube from p0 (picked from config 1) to p1 (placed from
// config 2), and (scan) at config 3 or 4 while holding the cube, which makes fluent 0 true: the
// goal.
DiscreteTask scanTask() {
  DiscreteTask t;
  t.num_configs = 5;
  t.start_config = 0;
  t.objects.push_back({"cube", 2, 0, {1}, 1, false});
  t.accesses.push_back({0, 0, 0, 1, 1.0});
  t.accesses.push_back({0, 1, 0, 2, 1.0});
  t.fluents.push_back({"(scanned cube)", false, 1});
  t.symbolic_actions.push_back(heldAction("(scan cube)", {3, 4}, {}, {0}, 0));
  return t;
}

TEST(HeldActions, HappenInsideTheMoveOfTheHeldObject) {
  Session s(scanTask());
  const SolveOutcome out = s.solve(1);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  ASSERT_EQ(out.plan.steps.size(), 1u);
  const DiscreteStep& st = out.plan.steps[0];
  EXPECT_EQ(st.kind, Kind::Move);
  EXPECT_EQ(st.symbolic, 0);
  EXPECT_TRUE(st.config == 3 || st.config == 4) << st.config;
  EXPECT_EQ(st.pick_access, 0);
  EXPECT_EQ(st.place_access, 1);
}

TEST(HeldActions, NeverAStepOfTheirOwn) {
  // The cube already stands at its goal: only a Move can scan it, so the plan moves it away and
  // back (2 steps), at least one of them via the scan (scanning twice is allowed).
  DiscreteTask t = scanTask();
  t.objects[0].goal_placements = {0};
  Session s(t);
  EXPECT_EQ(s.solve(1).status, SolveStatus::Unsat);
  const SolveOutcome out = s.solve(2);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  int vias = 0;
  for (const DiscreteStep& st : out.plan.steps) {
    EXPECT_EQ(st.kind, Kind::Move);
    vias += st.symbolic == 0 ? 1 : 0;
  }
  EXPECT_GE(vias, 1);
}

TEST(HeldActions, BlockedLegsAreLearned) {
  Session s(scanTask());
  // Carrying the cube (grasp 0) from the pick config 1 to either scan config is impossible: the
  // scan must happen on the way back, picked at p1 from config 2; then the cube goes out again.
  s.enc->addMotionBlock({1, 3, 0, 0, {}, {}, {}});
  s.enc->addMotionBlock({1, 4, 0, 0, {}, {}, {}});
  EXPECT_EQ(s.solve(1).status, SolveStatus::Unsat);
  EXPECT_EQ(s.solve(2).status, SolveStatus::Unsat);
  SolveOutcome out = s.solve(3);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  ASSERT_EQ(out.plan.steps.size(), 3u);
  EXPECT_EQ(out.plan.steps[1].symbolic, 0);
  EXPECT_EQ(out.plan.steps[1].pick_access, 1);
  // The second leg on from the scan configs to the place at config 1 is blocked too: no plan.
  s.enc->addMotionBlock({3, 1, 0, 0, {}, {}, {}});
  s.enc->addMotionBlock({4, 1, 0, 0, {}, {}, {}});
  for (int k = 1; k <= 4; ++k) EXPECT_EQ(s.solve(k).status, SolveStatus::Unsat) << k;
}

TEST(HeldActions, TheSecondLegSeesTheEffects) {
  // (open) while holding the cube at config 3 opens the door (fluent 1); the transfer to the
  // place config 2 is blocked while the door is closed, from 1 and from 3.
  DiscreteTask t = scanTask();
  t.fluents[0].goal = -1;
  t.fluents.push_back({"(door-open)", false, -1});
  t.symbolic_actions[0] = heldAction("(open)", {3}, {{1, false}}, {1}, 0);
  Session s(t);
  s.enc->addMotionBlock({1, 2, 0, 0, {}, {}, {{1, false}}});
  s.enc->addMotionBlock({3, 2, 0, 0, {}, {}, {{1, false}}});
  SolveOutcome out = s.solve(1);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  EXPECT_EQ(out.plan.steps[0].symbolic, 0);
  EXPECT_EQ(out.plan.steps[0].config, 3);
  // The first leg sees the state before the step: blocked while closed, there is no way.
  s.enc->addMotionBlock({1, 3, 0, 0, {}, {}, {{1, false}}});
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(s.solve(k).status, SolveStatus::Unsat) << k;
}

TEST(HeldActions, AtThePickConfigurationWithoutConfigs) {
  DiscreteTask t = scanTask();
  t.symbolic_actions[0].configs.clear();
  Session s(t);
  // The direct transfer is blocked while unscanned: scanned at the pick, it may go.
  s.enc->addMotionBlock({1, 2, 0, 0, {}, {}, {{0, false}}});
  const SolveOutcome out = s.solve(1);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  EXPECT_EQ(out.plan.steps[0].symbolic, 0);
  EXPECT_EQ(out.plan.steps[0].config, -1);
  // Blocked outright (in every fluent state): nothing can carry the cube to p1.
  s.enc->addMotionBlock({1, 2, 0, 0, {}, {}, {}});
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(s.solve(k).status, SolveStatus::Unsat) << k;
}

TEST(HeldActions, PreconditionsAreReadBeforeTheStep) {
  // (scan) needs (powered) (fluent 1), which (power) at config 4 makes true: two steps.
  DiscreteTask t = scanTask();
  t.fluents.push_back({"(powered)", false, -1});
  t.symbolic_actions[0] = heldAction("(scan cube)", {3}, {{1, true}}, {0}, 0);
  t.symbolic_actions.push_back({"(power)", {4}, {}, {}, {1}, {}, 1.0});
  Session s(t);
  EXPECT_EQ(s.solve(1).status, SolveStatus::Unsat);
  const SolveOutcome out = s.solve(2);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  EXPECT_EQ(out.plan.steps[0].kind, Kind::Symbolic);
  EXPECT_EQ(out.plan.steps[0].symbolic, 1);
  EXPECT_EQ(out.plan.steps[1].kind, Kind::Move);
  EXPECT_EQ(out.plan.steps[1].symbolic, 0);
}

TEST(HeldActions, TheRobotMayNotCollideWhereItStops) {
  // A second, immovable object at its only placement collides with the robot at config 3.
  DiscreteTask t = scanTask();
  t.symbolic_actions[0].configs = {3};
  t.objects.push_back({"wall", 1, 0, {}, 1, false});
  Session s(t);
  ASSERT_EQ(s.solve(1).status, SolveStatus::Sat);
  s.enc->addConfigConflict({3, {1, 0}});
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(s.solve(k).status, SolveStatus::Unsat) << k;
}

TEST(HeldActions, CostsChargeBothLegs) {
  DiscreteTask t = scanTask();
  t.symbolic_actions[0].configs = {3};
  t.motion_cost.assign(25, 1.0);
  for (int c = 0; c < 5; ++c) t.motion_cost[c * 5 + c] = 0;
  t.motion_cost[1 * 5 + 3] = 2.0;  // pick -> scan
  t.motion_cost[3 * 5 + 2] = 4.0;  // scan -> place
  Session s(t);
  const SolveOutcome out = s.solve(1);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  // transit 0 -> 1 (1), pick (1), legs 2 + 4, scan (1), place (1); not the direct 1 -> 2.
  EXPECT_NEAR(out.plan.cost, 10.0, 1e-9);
  // A cost bound just below it has no plan; at it, one.
  EXPECT_EQ(s.enc->solveWithCostBelow(1, scaledCost(10.0), later()).status, SolveStatus::Unsat);
  EXPECT_EQ(s.enc->solveWithCostBelow(1, scaledCost(10.0) + 1, later()).status, SolveStatus::Sat);
}

TEST(HeldActions, NoOtherRobotActsInAParallelStepWithAHeldAction) {
  // Robot 0 (configs 0-4) scans the cube; robot 1 (configs 5, 6) must go from 5 to 6.
  DiscreteTask t = scanTask();
  t.num_configs = 7;
  t.robots = {{"a", 0, {}, 1}, {"b", 5, {6}, 1}};
  t.config_robot = {0, 0, 0, 0, 0, 1, 1};
  EncoderOptions o;
  o.parallel_robots = true;
  Session s(t, o);
  EXPECT_EQ(s.solve(1).status, SolveStatus::Unsat);
  const SolveOutcome out = s.solve(2);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  ASSERT_EQ(out.step_of.size(), out.plan.steps.size());
  int vias = 0;
  for (std::size_t i = 0; i < out.plan.steps.size(); ++i) {
    if (out.plan.steps[i].symbolic != 0) continue;
    ++vias;
    for (std::size_t j = 0; j < out.plan.steps.size(); ++j)
      if (j != i) {
        EXPECT_NE(out.step_of[j], out.step_of[i]) << "another act shares the via's step";
      }
  }
  EXPECT_EQ(vias, 1);
  // Without the scan goal both act in one step.
  t.fluents[0].goal = -1;
  Session s2(t, o);
  EXPECT_EQ(s2.solve(1).status, SolveStatus::Sat);
}

TEST(HeldActions, BadTasksAreRejected) {
  DiscreteTask t = scanTask();
  t.symbolic_actions[0].held_object = 5;
  auto backend = makeZ3Backend();
  EXPECT_THROW(Encoder(t, *backend, {}), std::invalid_argument);
  t = scanTask();
  t.symbolic_actions[0].held_robot = 1;
  EXPECT_THROW(Encoder(t, *backend, {}), std::invalid_argument);
  t = scanTask();
  t.symbolic_actions[0].placed_preconditions = {{{0, 0}}};
  EXPECT_THROW(Encoder(t, *backend, {}), std::invalid_argument);
}

}  // namespace
}  // namespace weave::encoder
