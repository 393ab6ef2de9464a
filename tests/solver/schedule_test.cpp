// The timed parallel schedule (schedule.h) and its validation (validateSchedule): two robots
// crossing in an empty room (a case built so that starting at once collides), forklift problem 1
// and its variants, the two-robot tidy-up, a single robot, tampered schedules, plan.json.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "weave/solver/schedule.h"
#include "weave/solver/solver.h"

namespace weave {
namespace {

std::string example(const std::string& name) { return WEAVE_SOURCE_DIR "/examples/" + name; }

SolverOptions options() {
  SolverOptions o;
  o.time_limit_s = 150;
  o.max_horizon = 8;
  return o;
}

void recompute(Schedule& s) {
  s.makespan_s = 0.0;
  s.sequential_s = 0.0;
  for (std::size_t i = 0; i < s.start_s.size(); ++i) {
    s.makespan_s = std::max(s.makespan_s, s.start_s[i] + s.duration_s[i]);
    s.sequential_s += s.duration_s[i];
  }
}

double end(const Schedule& s, std::size_t i) { return s.start_s[i] + s.duration_s[i]; }

// Do two actions of different robots run at the same time (for a positive time)?
bool overlapsAcrossRobots(const Plan& plan) {
  const Schedule& s = plan.schedule;
  for (std::size_t i = 0; i < plan.actions.size(); ++i)
    for (std::size_t j = i + 1; j < plan.actions.size(); ++j)
      if (plan.actions[i].robot != plan.actions[j].robot &&
          std::min(end(s, i), end(s, j)) - std::max(s.start_s[i], s.start_s[j]) > 0.1)
        return true;
  return false;
}

void expectValidSchedule(const Problem& p, const Plan& plan) {
  ASSERT_FALSE(plan.schedule.empty());
  ASSERT_EQ(plan.schedule.start_s.size(), plan.actions.size());
  EXPECT_LE(plan.schedule.makespan_s, plan.schedule.sequential_s + 1e-9);
  const ValidationResult v = validateSchedule(p, plan);
  EXPECT_TRUE(v.ok) << v.message;
  const ValidationResult all = validatePlan(p, plan);
  EXPECT_TRUE(all.ok) << all.message;
}

// Two robots in an empty room: robot_b first crosses the corridor y = 1 going down at x = 2,
// then robot_a drives along the corridor. Started together they meet at (2, 1).
constexpr const char* kCrossing = R"(weave: 1
name: crossing
world:
  floor: {min: [0.0, 0.0], max: [4.0, 3.0]}
robots:
  - {name: robot_a, footprint: {radius: 0.15}, height: 0.5, hands: 1, reach: 0.3, start: [0.5, 1.0, 0.0]}
  - {name: robot_b, footprint: {radius: 0.15}, height: 0.5, hands: 1, reach: 0.3, start: [2.0, 2.5, -1.5707963267948966]}
goals:
  - {robot: robot_a, at: [3.5, 1.0, 0.0]}
  - {robot: robot_b, at: [2.0, 0.3, -1.5707963267948966]}
)";

class Crossing : public ::testing::Test {
 protected:
  void SetUp() override {
    // One file per test: ctest runs the tests of this fixture at once, in processes of their own.
    const std::string path = ::testing::TempDir() + "schedule_crossing_" +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".yaml";
    std::ofstream(path) << kCrossing;
    problem = loadProblem(path);
    plan.problem = problem.name;
    PlanAction b;
    b.type = ActionType::Transit;
    b.step = 1;
    b.robot = "robot_b";
    b.path = {{2.0, 2.5, -M_PI / 2}, {2.0, 0.3, -M_PI / 2}};
    PlanAction a = b;
    a.step = 2;
    a.robot = "robot_a";
    a.path = {{0.5, 1.0, 0.0}, {3.5, 1.0, 0.0}};
    plan.actions = {b, a};
    SolverOptions o;
    o.smooth = false;  // time the straight paths as they are
    const ValidationResult v = smoothAndTimePlan(problem, plan, o, geometry::Clock::time_point::max());
    ASSERT_TRUE(v.ok) << v.message;
  }
  Problem problem;
  Plan plan;
};

TEST_F(Crossing, SchedulerDelaysTheSecondRobotUntilItsMotionIsFreeAndStillOverlaps) {
  const ScheduleResult r = schedulePlan(problem, plan);
  plan.schedule = r.schedule;
  expectValidSchedule(problem, plan);
  // No dependency between the two transits, but starting at 0 would collide: delayed, not at 0.
  EXPECT_GT(plan.schedule.start_s[1], 0.5);
  EXPECT_EQ(r.delayed, 1);
  EXPECT_GE(r.checks, 2);
  // ... and still before robot_b has finished: the two overlap.
  EXPECT_LT(plan.schedule.start_s[1], end(plan.schedule, 0));
  EXPECT_LT(plan.schedule.makespan_s, plan.schedule.sequential_s - 0.5);
  EXPECT_TRUE(overlapsAcrossRobots(plan));
}

TEST_F(Crossing, ValidatorNamesTheCollisionOfRobotsStartedTogether) {
  plan.schedule = sequentialSchedule(plan);
  EXPECT_TRUE(validateSchedule(problem, plan).ok);
  plan.schedule.start_s[1] = 0.0;
  recompute(plan.schedule);
  const ValidationResult v = validateSchedule(problem, plan);
  ASSERT_FALSE(v.ok);
  EXPECT_NE(v.message.find("collides with"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("robot_"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("at t = "), std::string::npos) << v.message;
  EXPECT_TRUE(v.action == 0 || v.action == 1) << v.action;
  // validatePlan checks the schedule when there is one.
  EXPECT_FALSE(validatePlan(problem, plan).ok);
}

TEST_F(Crossing, ValidatorRejectsInconsistentSchedules) {
  plan.schedule = sequentialSchedule(plan);
  Schedule good = plan.schedule;
  plan.schedule.duration_s[0] += 1.0;  // not the trajectory's
  recompute(plan.schedule);
  ValidationResult v = validateSchedule(problem, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("is not its trajectory's"), std::string::npos) << v.message;
  plan.schedule = good;
  plan.schedule.makespan_s -= 1.0;
  v = validateSchedule(problem, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("makespan"), std::string::npos) << v.message;
  plan.schedule = good;
  plan.schedule.start_s.pop_back();
  v = validateSchedule(problem, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("1 start times and 2 durations for 2 actions"), std::string::npos) << v.message;
  plan.schedule = good;
  plan.schedule.start_s[0] = -1.0;
  v = validateSchedule(problem, plan);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("must be a finite time >= 0"), std::string::npos) << v.message;
}

TEST_F(Crossing, UntimedMotionsCannotBeScheduled) {
  plan.actions[0].trajectory = geometry::Trajectory{};
  EXPECT_THROW(schedulePlan(problem, plan), ScheduleError);
  EXPECT_THROW(sequentialSchedule(plan), ScheduleError);
}

TEST(ForkliftSchedule, HandoverThroughTheWindowOverlapsTheTakersApproach) {
  const Problem p = loadProblem(example("forklift/problem1_handover.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const Plan& plan = r.plan;
  expectValidSchedule(p, plan);
  // The taker's first transit depends on nothing of the giver's: it runs while the giver fetches
  // the flat box. The handover waits for both.
  int taker_transit = -1, giver_transfer = -1, handover = -1;
  for (std::size_t i = 0; i < plan.actions.size(); ++i) {
    const PlanAction& a = plan.actions[i];
    if (a.type == ActionType::Handover && handover < 0) handover = static_cast<int>(i);
    if (handover < 0 && a.type == ActionType::Transit && a.robot == "forklift_b" && taker_transit < 0)
      taker_transit = static_cast<int>(i);
    if (handover < 0 && a.type == ActionType::Transfer && a.robot == "forklift_a") giver_transfer = static_cast<int>(i);
  }
  ASSERT_GE(taker_transit, 0);
  ASSERT_GE(giver_transfer, 0);
  ASSERT_GE(handover, 0);
  const Schedule& s = plan.schedule;
  EXPECT_LT(s.start_s[taker_transit], end(s, giver_transfer));
  EXPECT_GE(s.start_s[handover], end(s, giver_transfer) - 1e-9);
  EXPECT_GE(s.start_s[handover], end(s, taker_transit) - 1e-9);
  EXPECT_LT(s.makespan_s, s.sequential_s);
  EXPECT_TRUE(overlapsAcrossRobots(plan));

  // Tampered: the handover starts before the giver has brought the box.
  Plan bad = plan;
  bad.schedule.start_s[handover] = s.start_s[giver_transfer];
  recompute(bad.schedule);
  const ValidationResult v = validateSchedule(p, bad);
  ASSERT_FALSE(v.ok);
  EXPECT_EQ(v.action, handover);
  EXPECT_NE(v.message.find("which it depends on (the same robot forklift_a)"), std::string::npos) << v.message;

  // plan.json keeps the schedule, exactly.
  const std::string path = ::testing::TempDir() + "forklift_schedule_plan.json";
  writePlan(plan, path);
  const Plan back = readPlan(path);
  ASSERT_EQ(back.schedule.start_s.size(), plan.actions.size());
  EXPECT_EQ(back.schedule.start_s, plan.schedule.start_s);
  EXPECT_EQ(back.schedule.duration_s, plan.schedule.duration_s);
  EXPECT_EQ(back.schedule.makespan_s, plan.schedule.makespan_s);
  EXPECT_EQ(back.schedule.sequential_s, plan.schedule.sequential_s);
  EXPECT_TRUE(validatePlan(p, back).ok);
}

TEST(ForkliftSchedule, EveryVariantOfProblem1HasAValidSchedule) {
  for (const char* name : {"problem1.yaml", "problem1_aside.yaml"}) {
    SCOPED_TRACE(name);
    const Problem p = loadProblem(example(std::string("forklift/") + name));
    const SolveResult r = solve(p, options());
    ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
    expectValidSchedule(p, r.plan);
  }
}

TEST(TidyupTwoRobots, SolvesValidatesAndWorksInParallel) {
  const Problem p = loadProblem(example("tidyup/two_robots.yaml"));
  ASSERT_EQ(p.robots.size(), 2u);
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  expectValidSchedule(p, r.plan);
  int places = 0;
  for (const PlanAction& a : r.plan.actions) places += a.type == ActionType::Place;
  EXPECT_GE(places, 4);
  EXPECT_LT(r.plan.schedule.makespan_s, r.plan.schedule.sequential_s);
  EXPECT_TRUE(overlapsAcrossRobots(r.plan));
}

// Seeds 3 and 4 hand square boxes over between grasps 90 degrees apart: the same physical state,
// which the validator must accept (a box is compared up to its symmetries).
TEST(TidyupTwoRobots, HandoversOfSymmetricBoxesValidateOnEverySeed) {
  const Problem p = loadProblem(example("tidyup/two_robots.yaml"));
  int handovers = 0;
  for (std::uint32_t seed : {3u, 4u}) {
    SolverOptions o = options();
    o.seed = seed;
    const SolveResult r = solve(p, o);
    ASSERT_EQ(r.status, SolveStatus::PlanFound) << "seed " << seed << ": " << r.reason;
    const ValidationResult v = validatePlan(p, r.plan);
    EXPECT_TRUE(v.ok) << "seed " << seed << ": " << v.message;
    for (const PlanAction& a : r.plan.actions) handovers += a.type == ActionType::Handover;
  }
  EXPECT_GT(handovers, 0);
}

TEST(SingleRobotSchedule, IsSequential) {
  const Problem p = loadProblem(example("tidyup/scenario1_n2.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  expectValidSchedule(p, r.plan);
  const Schedule& s = r.plan.schedule;
  EXPECT_NEAR(s.makespan_s, s.sequential_s, 1e-9);
  for (std::size_t i = 1; i < s.start_s.size(); ++i) EXPECT_NEAR(s.start_s[i], end(s, i - 1), 1e-9);
}

TEST(ScheduleFormat, ReadErrorsNameTheField) {
  const Problem p = loadProblem(example("tidyup/scenario1_n2.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  std::string json = planToJson(r.plan);
  const std::size_t at = json.find("\"start_s\": [");
  ASSERT_NE(at, std::string::npos);
  json.insert(at + std::string("\"start_s\": [").size(), "0, ");  // one start too many
  const std::string path = ::testing::TempDir() + "bad_schedule_plan.json";
  std::ofstream(path) << json;
  try {
    readPlan(path);
    FAIL() << "an extra start time was accepted";
  } catch (const PlanFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("schedule: start_s (one per action) must be an array of"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace weave
