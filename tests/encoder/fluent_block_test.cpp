// Motion blocks that hold only while a fluent has a value (MotionBlock::blocking_fluents: a door
// that is closed), as the refinement learns them from obstacles bound to fluents
// (docs/symbolic-actions.md): with the single-robot shorthand, for transfers, for both polarities,
// and with the fluent read in the state before the step (a step that opens the door cannot pass
// it in its own motion).
#include <gtest/gtest.h>

#include <chrono>

#include "weave/encoder/encoder.h"

namespace weave::encoder {
namespace {

using Kind = DiscreteStep::Kind;

std::chrono::steady_clock::time_point later() { return std::chrono::steady_clock::now() + std::chrono::seconds(60); }

struct Session {
  explicit Session(const DiscreteTask& t) : backend(makeZ3Backend()), enc(std::make_unique<Encoder>(t, *backend, EncoderOptions{})) {}
  SolveOutcome solve(int k) { return enc->solve(k, later()); }
  std::unique_ptr<SmtBackend> backend;
  std::unique_ptr<Encoder> enc;
};

// One robot (the shorthand), a cube to carry from p0 (picked from config 1) to p1 (placed from
// config 2), and "open" at config 3 that opens the door (fluent 0). Config 0 is the start.
DiscreteTask cubeBehindDoor() {
  DiscreteTask t;
  t.num_configs = 4;
  t.start_config = 0;
  t.objects.push_back({"cube", 2, 0, {1}, 1, false});
  t.accesses.push_back({0, 0, 0, 1, 1.0});
  t.accesses.push_back({0, 1, 0, 2, 1.0});
  t.fluents.push_back({"(door-open)", false, -1});
  t.symbolic_actions.push_back({"(open)", {3}, {{0, false}}, {}, {0}, {}, 1.0});
  return t;
}

TEST(FluentBlocks, ATransferBlockedWhileTheDoorIsClosedWaitsForTheDoor) {
  const DiscreteTask t = cubeBehindDoor();
  Session s(t);
  ASSERT_EQ(s.solve(1).status, SolveStatus::Sat);  // nothing learned yet: straight through
  // The transfer 1 -> 2 with the cube is blocked while (door-open) is false.
  s.enc->addMotionBlock({1, 2, 0, 0, {}, {}, {{0, false}}});
  EXPECT_EQ(s.solve(1).status, SolveStatus::Unsat);
  const SolveOutcome out = s.solve(2);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  ASSERT_EQ(out.plan.steps.size(), 2u);
  EXPECT_EQ(out.plan.steps[0].kind, Kind::Symbolic);
  EXPECT_EQ(out.plan.steps[0].config, 3);
  EXPECT_EQ(out.plan.steps[1].kind, Kind::Move);
  // The same block without the fluent forbids the transfer outright: no plan at any horizon.
  s.enc->addMotionBlock({1, 2, 0, 0, {}, {}, {}});
  for (int k = 1; k <= 4; ++k) EXPECT_EQ(s.solve(k).status, SolveStatus::Unsat) << k;
}

TEST(FluentBlocks, ATransitBlockedWhileTheDoorIsClosedWaitsForTheDoor) {
  const DiscreteTask t = cubeBehindDoor();
  Session s(t);
  // Every way to the pick config is blocked while closed: from the start and from "open"'s config.
  s.enc->addMotionBlock({0, 1, -1, -1, {}, {}, {{0, false}}});
  s.enc->addMotionBlock({3, 1, -1, -1, {}, {}, {{0, false}}});
  EXPECT_EQ(s.solve(1).status, SolveStatus::Unsat);
  const SolveOutcome out = s.solve(2);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  EXPECT_EQ(out.plan.steps[0].kind, Kind::Symbolic);
}

// The fluent is read at the start of the step: an action whose own transit is blocked while the
// door is closed cannot open it from the far side.
TEST(FluentBlocks, TheDoorOpensAfterTheStepsMotionNotDuringIt) {
  DiscreteTask t = cubeBehindDoor();
  Session s(t);
  s.enc->addMotionBlock({0, 3, -1, -1, {}, {}, {{0, false}}});  // to "open"'s config, the far side
  s.enc->addMotionBlock({1, 2, 0, 0, {}, {}, {{0, false}}});
  s.enc->addMotionBlock({0, 1, -1, -1, {}, {}, {{0, false}}});
  for (int k = 1; k <= 4; ++k) EXPECT_EQ(s.solve(k).status, SolveStatus::Unsat) << k;
}

// Blocked while the fluent is true (an obstacle present_unless (not (door-open))): a robot-goal
// that must be reached before the door opens, or after it closes again.
TEST(FluentBlocks, BlocksWhileAFluentIsTrue) {
  DiscreteTask t;
  t.num_configs = 3;
  t.robots.push_back({"r", 0, {1}, 1});
  t.config_robot = {0, 0, 0};
  t.fluents.push_back({"(door-open)", true, -1});
  t.symbolic_actions.push_back({"(close)", {2}, {{0, true}}, {}, {}, {0}, 1.0});  // deletes (door-open)
  Session s(t);
  s.enc->addMotionBlock({0, 1, -1, -1, {}, {}, {{0, true}}});
  s.enc->addMotionBlock({2, 1, -1, -1, {}, {}, {{0, true}}});
  EXPECT_EQ(s.solve(1).status, SolveStatus::Unsat);
  const SolveOutcome out = s.solve(2);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  ASSERT_EQ(out.plan.steps.size(), 2u);
  EXPECT_EQ(out.plan.steps[0].kind, Kind::Symbolic);
  EXPECT_EQ(out.plan.steps[1].kind, Kind::Go);
  EXPECT_EQ(out.plan.steps[1].config, 1);
}

}  // namespace
}  // namespace weave::encoder
