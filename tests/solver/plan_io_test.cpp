#include <gtest/gtest.h>

#include "support/temp_dir_test.h"
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "weave/solver/plan.h"

namespace weave {
namespace {

namespace fs = std::filesystem;
using geometry::poseFromXyzRpy;

class PlanIoTest : public weave::testing::TempDirTest {
 protected:
  // Reads `text` as a plan file and returns the error message; fails the test if it reads.
  std::string readError(const std::string& text) {
    const std::string path = write("plan.json", text);
    try {
      readPlan(path);
    } catch (const PlanFormatError& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected a PlanFormatError for:\n" << text;
    return "";
  }

};

// One action of each type, poses with rotations that do not round-trip through decimal digits.
Plan samplePlan() {
  Plan plan;
  plan.problem = "tidyup-scenario1";
  plan.seed = 4000000000u;
  plan.cost = 7.123456789012345;

  PlanAction transit;
  transit.type = ActionType::Transit;
  transit.step = 1;
  transit.robot = "nao";
  transit.path = {{0.5, 0.3, 0.0}, {0.9, 0.7, 1.0 / 3.0}, {1.1, 1.3, M_PI / 2}};
  transit.cost = 1.2345678901234567;
  plan.actions.push_back(transit);

  PlanAction pick;
  pick.type = ActionType::Pick;
  pick.step = 1;
  pick.robot = "nao";
  pick.object = "cube3";
  pick.grasp = "side1";
  pick.X_BO = poseFromXyzRpy({0.27, 0.0, 0.31}, {0.0, 0.0, 0.1});
  pick.base = {1.1, 1.3, M_PI / 2};
  pick.X_WO = poseFromXyzRpy({1.1, 1.65, 0.06}, {0.01, -0.02, 2.9});
  pick.cost = 0.5;
  plan.actions.push_back(pick);

  PlanAction transfer;
  transfer.type = ActionType::Transfer;
  transfer.step = 2;
  transfer.robot = "nao";
  transfer.object = "cube3";
  transfer.grasp = "side1";
  transfer.X_BO = pick.X_BO;
  transfer.path = {pick.base, {1.8, 1.9, 0.7}, {2.0, 1.85, 0.1}};
  transfer.cost = 1.0 / 7.0;
  plan.actions.push_back(transfer);

  PlanAction place;
  place.type = ActionType::Place;
  place.step = 2;
  place.robot = "nao";
  place.object = "cube3";
  place.grasp = "side1";
  place.placement = "red_container#3";
  place.X_BO = pick.X_BO;
  place.base = {2.0, 1.85, 0.1};
  place.X_WO = poseFromXyzRpy({2.2, 2.2, 0.08}, {0.0, 0.0, -1.2});
  place.cost = 0.25;
  plan.actions.push_back(place);

  PlanAction push;
  push.type = ActionType::Push;
  push.step = 3;
  push.robot = "nao";
  push.object = "bucket5";
  push.placement = "aside#1";
  push.base = {1.0, 1.1, -0.3};
  push.X_WO = poseFromXyzRpy({1.1, 1.42, 0.06}, {0.0, 0.0, 0.0});
  push.X_WO_to = poseFromXyzRpy({1.3, 1.5, 0.06}, {0.0, 0.0, 0.4});
  push.cost = 0.2;
  plan.actions.push_back(push);

  PlanStatistics& s = plan.stats;
  s.horizon = 6;
  s.smt_calls = 11;
  s.smt_time_s = 0.123456789;
  s.motion_calls = 42;
  s.motion_planner_calls = 57;
  s.motion_cache_hits = 13;
  s.motion_time_s = 2.5e-3;
  s.learned_constraints = 9;
  s.candidates = 4;
  s.graph_time_s = 1e-7;
  s.total_time_s = 3.75;
  s.placements = 120;
  s.configs = 480;
  s.accesses = 960;
  s.learned_per_candidate = {3, 0, 6};
  return plan;
}

void expectSamePose(const Isometry3d& a, const Isometry3d& b, const std::string& what) {
  EXPECT_EQ(a.translation(), b.translation()) << what;
  EXPECT_TRUE(a.linear().isApprox(b.linear(), 1e-14)) << what << "\n" << a.linear() << "\n" << b.linear();
}

TEST_F(PlanIoTest, RoundTripKeepsEveryField) {
  const Plan plan = samplePlan();
  const std::string path = (dir_ / "plan.json").string();
  writePlan(plan, path);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const Plan back = readPlan(path);

  EXPECT_EQ(back.problem, plan.problem);
  EXPECT_EQ(back.seed, plan.seed);
  EXPECT_EQ(back.cost, plan.cost);
  ASSERT_EQ(back.actions.size(), plan.actions.size());
  for (std::size_t i = 0; i < plan.actions.size(); ++i) {
    const PlanAction& a = plan.actions[i];
    const PlanAction& b = back.actions[i];
    const std::string what = "action " + std::to_string(i);
    EXPECT_EQ(b.type, a.type) << what;
    EXPECT_EQ(b.step, a.step) << what;
    EXPECT_EQ(b.robot, a.robot) << what;
    EXPECT_EQ(b.object, a.object) << what;
    EXPECT_EQ(b.grasp, a.grasp) << what;
    EXPECT_EQ(b.placement, a.placement) << what;
    expectSamePose(b.X_BO, a.X_BO, what + " X_BO");
    EXPECT_EQ(b.base, a.base) << what;
    expectSamePose(b.X_WO, a.X_WO, what + " X_WO");
    expectSamePose(b.X_WO_to, a.X_WO_to, what + " X_WO_to");
    ASSERT_EQ(b.path.size(), a.path.size()) << what;
    for (std::size_t k = 0; k < a.path.size(); ++k) EXPECT_EQ(b.path[k], a.path[k]) << what << " path " << k;
    EXPECT_EQ(b.cost, a.cost) << what;
  }
  const PlanStatistics &s = plan.stats, &t = back.stats;
  EXPECT_EQ(t.horizon, s.horizon);
  EXPECT_EQ(t.smt_calls, s.smt_calls);
  EXPECT_EQ(t.smt_time_s, s.smt_time_s);
  EXPECT_EQ(t.motion_calls, s.motion_calls);
  EXPECT_EQ(t.motion_planner_calls, s.motion_planner_calls);
  EXPECT_EQ(t.motion_cache_hits, s.motion_cache_hits);
  EXPECT_EQ(t.motion_time_s, s.motion_time_s);
  EXPECT_EQ(t.learned_constraints, s.learned_constraints);
  EXPECT_EQ(t.candidates, s.candidates);
  EXPECT_EQ(t.graph_time_s, s.graph_time_s);
  EXPECT_EQ(t.total_time_s, s.total_time_s);
  EXPECT_EQ(t.placements, s.placements);
  EXPECT_EQ(t.configs, s.configs);
  EXPECT_EQ(t.accesses, s.accesses);
  EXPECT_EQ(t.learned_per_candidate, s.learned_per_candidate);

  // Deterministic output.
  EXPECT_EQ(planToJson(plan), planToJson(samplePlan()));
}

TEST_F(PlanIoTest, OnlyTheFieldsOfTheTypeAreWritten) {
  const std::string text = planToJson(samplePlan());
  EXPECT_EQ(text.rfind("{\n  \"format\": \"weave-plan\",\n  \"version\": 1,", 0), 0u) << text;
  // The transit is the first action: no object, base or poses before the pick starts.
  const std::size_t transit = text.find("\"type\": \"transit\"");
  const std::size_t pick = text.find("\"type\": \"pick\"");
  ASSERT_NE(transit, std::string::npos);
  ASSERT_NE(pick, std::string::npos);
  const std::string transit_text = text.substr(transit, pick - transit);
  for (const char* field : {"\"object\"", "\"grasp\"", "\"X_BO\"", "\"base\"", "\"X_WO\"", "\"X_WO_to\""})
    EXPECT_EQ(transit_text.find(field), std::string::npos) << field << " in\n" << transit_text;
  EXPECT_NE(transit_text.find("\"path\""), std::string::npos);
  // One waypoint a line.
  EXPECT_NE(text.find("\n        [0.5, 0.3, 0.0],\n"), std::string::npos) << text;
}

TEST_F(PlanIoTest, MissingFile) {
  const std::string path = (dir_ / "nope.json").string();
  try {
    readPlan(path);
    FAIL() << "expected a PlanFormatError";
  } catch (const PlanFormatError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open the plan file");
  }
}

TEST_F(PlanIoTest, SyntaxErrorNamesLineAndColumn) {
  const std::string path = (dir_ / "plan.json").string();
  const std::string message = readError("{\n  \"format\": \"weave-plan\",\n  \"version\": 1,\n  \"actions\": [,]\n}\n");
  EXPECT_EQ(message.rfind(path + ":4:15: JSON syntax error", 0), 0u) << message;
}

TEST_F(PlanIoTest, TruncatedFileIsASyntaxError) {
  const std::string full = planToJson(samplePlan());
  // Cut after a comma near the middle (not inside a string, where the error would be another).
  const std::string message = readError(full.substr(0, full.rfind(',', full.size() / 2) + 1));
  EXPECT_NE(message.find("JSON syntax error"), std::string::npos) << message;
  EXPECT_NE(message.find("unexpected end of input"), std::string::npos) << message;
}

std::string withAction(const std::string& action) {
  return "{\"format\": \"weave-plan\", \"version\": 1, \"problem\": \"p\", \"seed\": 1, \"cost\": 0,\n"
         " \"actions\": [\n"
         "  {\"type\": \"transit\", \"step\": 1, \"robot\": \"nao\", \"path\": [[0, 0, 0]], \"cost\": 0},\n  " +
         action + "\n]}\n";
}

TEST_F(PlanIoTest, MissingFieldNamesTheAction) {
  const std::string message = readError(
      withAction("{\"type\": \"pick\", \"step\": 1, \"robot\": \"nao\", \"object\": \"cube\", \"grasp\": \"g\","
                 " \"X_BO\": {\"xyz\": [0, 0, 0], \"quat\": [1, 0, 0, 0]}, \"cost\": 0,"
                 " \"X_WO\": {\"xyz\": [0, 0, 0], \"quat\": [1, 0, 0, 0]}}"));
  EXPECT_NE(message.find("plan.json: action 1 (pick): missing field 'base'"), std::string::npos) << message;
}

TEST_F(PlanIoTest, WrongTypeNamesTheField) {
  std::string message =
      readError(withAction("{\"type\": \"transit\", \"step\": \"two\", \"robot\": \"nao\", \"path\": [], \"cost\": 0}"));
  EXPECT_NE(message.find("action 1 (transit): field 'step' must be an integer"), std::string::npos) << message;
  message = readError(
      withAction("{\"type\": \"transit\", \"step\": 2, \"robot\": \"nao\", \"path\": [[0, 0]], \"cost\": 0}"));
  EXPECT_NE(message.find("action 1 (transit): path[0] [x, y, theta] must be an array of 3 numbers"), std::string::npos)
      << message;
  message = readError(withAction(
      "{\"type\": \"push\", \"step\": 2, \"robot\": \"nao\", \"object\": \"b\", \"base\": [0, 0, 0], \"cost\": 0,"
      " \"X_WO\": {\"xyz\": [0, 0, 0], \"quat\": [1, 0, 0, 0]}, \"X_WO_to\": {\"xyz\": [0, 0, 0], \"quat\": [0, 0, 0, 0]}}"));
  EXPECT_NE(message.find("action 1 (push): field 'X_WO_to' has a zero quaternion"), std::string::npos) << message;
}

TEST_F(PlanIoTest, FieldOfAnotherTypeIsRejected) {
  const std::string message = readError(
      withAction("{\"type\": \"transit\", \"step\": 2, \"robot\": \"nao\", \"path\": [], \"cost\": 0, \"base\": [0, 0, 0]}"));
  EXPECT_NE(message.find("action 1 (transit): unknown field 'base'"), std::string::npos) << message;
}

TEST_F(PlanIoTest, UnknownActionType) {
  const std::string message = readError(withAction("{\"type\": \"teleport\", \"step\": 1, \"robot\": \"nao\"}"));
  EXPECT_NE(message.find("plan.json: action 1: unknown action type 'teleport'"), std::string::npos) << message;
}

TEST_F(PlanIoTest, WrongFormatOrVersion) {
  EXPECT_NE(readError("{\"format\": \"other\", \"version\": 1}").find("field 'format' must be \"weave-plan\""),
            std::string::npos);
  EXPECT_NE(readError("{\"format\": \"weave-plan\", \"version\": 2}").find("unsupported plan format version 2"),
            std::string::npos);
  EXPECT_NE(readError("[1, 2]").find("a plan must be a JSON object"), std::string::npos);
}

TEST_F(PlanIoTest, StatisticsAreOptional) {
  const std::string path = write("plan.json",
                                 "{\"format\": \"weave-plan\", \"version\": 1, \"problem\": \"p\", \"seed\": 3,"
                                 " \"cost\": 1.5, \"actions\": []}");
  const Plan plan = readPlan(path);
  EXPECT_EQ(plan.seed, 3u);
  EXPECT_EQ(plan.stats.horizon, 0);
  EXPECT_TRUE(plan.actions.empty());
}

TEST_F(PlanIoTest, WriteIntoAMissingDirectoryThrowsAndLeavesNothing) {
  const fs::path missing = dir_ / "no_such_dir";
  const std::string path = (missing / "plan.json").string();
  EXPECT_THROW(writePlan(samplePlan(), path), PlanFormatError);
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(PlanIoTest, WriteReplacesAnExistingFile) {
  const std::string path = write("plan.json", "old contents");
  writePlan(samplePlan(), path);
  EXPECT_EQ(readPlan(path).actions.size(), 5u);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  // Only the plan file is in the directory.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(PlanIoTest, NonFiniteValuesAreNotWritten) {
  Plan plan = samplePlan();
  plan.actions[0].path[1].x() = std::nan("");
  const std::string path = (dir_ / "plan.json").string();
  try {
    writePlan(plan, path);
    FAIL() << "expected a PlanFormatError";
  } catch (const PlanFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("action 0 (transit) path[1]"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(PlanIoTest, TextHasOneLineAnAction) {
  const std::string text = planToText(samplePlan());
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 6u) << text;
  EXPECT_EQ(lines[0], "plan for tidyup-scenario1 (seed 4000000000): 5 actions, cost 7.12");
  EXPECT_EQ(lines[1], "0  step 1  transit   nao  3 waypoints, 1.20 m");
  EXPECT_EQ(lines[2], "1  step 1  pick      nao  cube3 grasp side1 at (1.10, 1.65, 0.060) from base (1.10, 1.30, 1.571)");
  EXPECT_NE(lines[3].find("transfer  nao  cube3  3 waypoints"), std::string::npos) << lines[3];
  EXPECT_NE(lines[4].find("place     nao  cube3 at (2.20, 2.20, 0.080) placement red_container#3"), std::string::npos)
      << lines[4];
  EXPECT_NE(lines[5].find("push      nao  bucket5 (1.10, 1.42, 0.060) -> (1.30, 1.50, 0.060)"), std::string::npos)
      << lines[5];
}

TEST_F(PlanIoTest, TheDocumentedExampleReads) {
  std::ifstream in(WEAVE_SOURCE_DIR "/docs/plan-format.md");
  ASSERT_TRUE(in) << "docs/plan-format.md";
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t begin = doc.find("```json\n");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = doc.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const Plan plan = readPlan(write("example.json", doc.substr(begin + 8, end - begin - 8)));
  ASSERT_EQ(plan.actions.size(), 5u);
  EXPECT_EQ(plan.actions[3].type, ActionType::Place);
  EXPECT_EQ(plan.actions[3].placement, "red_container#2");
  EXPECT_EQ(plan.stats.learned_per_candidate, (std::vector<int>{1, 1, 0}));
  EXPECT_TRUE(plan.actions[3].X_WO.linear().isApprox(
      Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-12));
  // Written back, it is the same document but for the last digit of quaternions (the rotation
  // matrix in between does not keep every bit).
  const std::string again = planToJson(plan);
  EXPECT_EQ(again.substr(0, 300), doc.substr(begin + 8, 300));
}

TEST(PlanIo, ActionTypeNames) {
  EXPECT_STREQ(toString(ActionType::Transit), "transit");
  EXPECT_STREQ(toString(ActionType::Pick), "pick");
  EXPECT_STREQ(toString(ActionType::Transfer), "transfer");
  EXPECT_STREQ(toString(ActionType::Place), "place");
  EXPECT_STREQ(toString(ActionType::Push), "push");
}

}  // namespace
}  // namespace weave

namespace weave {
namespace {

// Trajectories and smoothing statistics round-trip exactly; a plan without them (as written
// before they existed) still reads, and a malformed trajectory is named.
class PlanTrajectoryIoTest : public weave::testing::TempDirTest {};

TEST_F(PlanTrajectoryIoTest, TrajectoriesAndSmoothingStatisticsRoundTrip) {
  Plan plan;
  plan.problem = "p";
  PlanAction a;
  a.type = ActionType::Transit;
  a.robot = "nao";
  a.path = {{0, 0, 0}, {1, 0.5, 0.25}};
  a.trajectory = geometry::timeParameterize({a.path[0], a.path[1]},
                                            {Eigen::Vector3d(0.5, 0.5, 1), Eigen::Vector3d(1, 1, 2)}, 0.1);
  plan.actions.push_back(a);
  MotionSmoothing m;
  m.action = 0;
  m.status = "shortcut";
  m.message = "Ipopt: maximum number of iterations reached";
  m.length_before_m = 1.5;
  m.length_after_m = 1.1180339887498949;
  m.min_clearance_m = 0.012;
  m.max_jerk = 41.5;
  m.duration_s = 2.75;
  m.ipopt_iterations = 50;
  m.ipopt_time_s = 0.0123;
  m.time_s = 0.02;
  plan.stats.motions.push_back(m);
  plan.stats.smoothing_time_s = 0.03;
  plan.stats.ipopt_iterations = 50;
  plan.stats.ipopt_time_s = 0.0123;
  const std::string path = (dir_ / "plan.json").string();
  writePlan(plan, path);
  const Plan back = readPlan(path);
  ASSERT_EQ(back.actions.size(), 1u);
  const geometry::Trajectory &t = a.trajectory, &u = back.actions[0].trajectory;
  ASSERT_GT(t.q.size(), 2u);
  ASSERT_EQ(u.q.size(), t.q.size());
  for (std::size_t k = 0; k < t.q.size(); ++k) {
    EXPECT_EQ(u.t_s[k], t.t_s[k]);
    EXPECT_EQ(u.q[k], t.q[k]);
  }
  ASSERT_EQ(back.stats.motions.size(), 1u);
  const MotionSmoothing& n = back.stats.motions[0];
  EXPECT_EQ(n.action, 0);
  EXPECT_EQ(n.status, m.status);
  EXPECT_EQ(n.message, m.message);
  EXPECT_EQ(n.length_after_m, m.length_after_m);
  EXPECT_EQ(n.min_clearance_m, m.min_clearance_m);
  EXPECT_EQ(n.max_jerk, m.max_jerk);
  EXPECT_EQ(n.duration_s, m.duration_s);
  EXPECT_EQ(n.ipopt_iterations, 50);
  EXPECT_EQ(back.stats.smoothing_time_s, 0.03);
  EXPECT_EQ(back.stats.ipopt_iterations, 50);
  EXPECT_EQ(planToJson(back), planToJson(plan));
}

TEST_F(PlanTrajectoryIoTest, OlderPlansWithoutTrajectoriesStillRead) {
  const std::string path = write("old.json",
                                 "{\"format\": \"weave-plan\", \"version\": 1, \"problem\": \"p\", \"seed\": 1, \"cost\": 0,\n"
                                 " \"actions\": [{\"type\": \"transit\", \"step\": 1, \"robot\": \"nao\", \"path\": [[0, 0, 0]], \"cost\": 0}],\n"
                                 " \"statistics\": {\"horizon\": 1}}\n");
  const Plan plan = readPlan(path);
  ASSERT_EQ(plan.actions.size(), 1u);
  EXPECT_TRUE(plan.actions[0].trajectory.q.empty());
  EXPECT_TRUE(plan.stats.motions.empty());
}

TEST_F(PlanTrajectoryIoTest, MalformedTrajectoriesAreNamed) {
  auto error = [&](const std::string& trajectory) {
    const std::string path = write("bad.json",
                                   "{\"format\": \"weave-plan\", \"version\": 1, \"problem\": \"p\", \"seed\": 1, \"cost\": 0,\n"
                                   " \"actions\": [{\"type\": \"transit\", \"step\": 1, \"robot\": \"nao\", \"path\": [[0, 0, 0]],"
                                   " \"trajectory\": " + trajectory + ", \"cost\": 0}]}\n");
    try {
      readPlan(path);
    } catch (const PlanFormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("[[0, 0, 0]]").find("action 0 (transit): trajectory[0] [t, x, y, theta] must be an array of 4 numbers"),
            std::string::npos)
      << error("[[0, 0, 0]]");
  EXPECT_NE(error("[]").find("field 'trajectory' must be a non-empty array"), std::string::npos);
  EXPECT_NE(error("{}").find("field 'trajectory' must be a non-empty array"), std::string::npos);
  // Pick actions have no trajectory.
  const std::string pick = write("pick.json",
                                 "{\"format\": \"weave-plan\", \"version\": 1, \"problem\": \"p\", \"seed\": 1, \"cost\": 0,\n"
                                 " \"actions\": [{\"type\": \"pick\", \"step\": 1, \"robot\": \"nao\", \"object\": \"o\","
                                 " \"X_BO\": {\"xyz\": [0, 0, 0], \"quat\": [1, 0, 0, 0]}, \"base\": [0, 0, 0],"
                                 " \"X_WO\": {\"xyz\": [0, 0, 0], \"quat\": [1, 0, 0, 0]}, \"trajectory\": [[0, 0, 0, 0]], \"cost\": 0}]}\n");
  EXPECT_THROW(readPlan(pick), PlanFormatError);
}

}  // namespace
}  // namespace weave
