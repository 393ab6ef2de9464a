// PDDL actions bound to geometry (docs/symbolic-actions.md), end to end on the forklifts' door and
// key (examples/forklift/problem2*.yaml, door_key.pddl): the binding, solving each variant with
// two robots and with one, the plans' actions in order, the validator on doors and keys, fact
// goals, and every binding error with its file and line (also as `weave solve` exit code 2).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <unistd.h>

#include "support/temp_dir_test.h"
#include "weave/solver/solver.h"
#include "weave/solver/symbolic_binding.h"

namespace weave {
namespace {

namespace fs = std::filesystem;

std::string example(const std::string& name) { return WEAVE_SOURCE_DIR "/examples/forklift/" + name; }

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

SolverOptions options(std::uint32_t seed = 1) {
  SolverOptions o;
  o.seed = seed;
  o.time_limit_s = 150;
  o.max_horizon = 8;
  return o;
}

// Index of the first action matching, or -1.
int find(const Plan& plan, const std::function<bool(const PlanAction&)>& f, int from = 0) {
  for (int i = from; i < static_cast<int>(plan.actions.size()); ++i)
    if (f(plan.actions[i])) return i;
  return -1;
}
int symbolic(const Plan& plan, const std::string& prefix) {
  return find(plan, [&](const PlanAction& a) { return a.type == ActionType::Symbolic && a.symbolic.rfind(prefix, 0) == 0; });
}
// A motion of the flat box through the door gap (x = 3, y in [3, 4]).
bool throughDoor(const PlanAction& a) {
  if (a.type != ActionType::Transfer && a.type != ActionType::Transit) return false;
  for (std::size_t k = 0; k + 1 < a.path.size(); ++k) {
    const Eigen::Vector3d &p = a.path[k], &q = a.path[k + 1];
    if ((p.x() - 3.0) * (q.x() - 3.0) > 0) continue;
    const double t = std::abs(q.x() - p.x()) < 1e-12 ? 0.0 : (3.0 - p.x()) / (q.x() - p.x());
    const double y = p.y() + t * (q.y() - p.y());
    if (y > 3.0 && y < 4.0) return true;
  }
  return false;
}
int count(const Plan& plan, ActionType type) {
  return static_cast<int>(std::count_if(plan.actions.begin(), plan.actions.end(), [&](const PlanAction& a) { return a.type == type; }));
}

// get-key, then open-door, then the flat box carried through the door: checks the order.
void expectKeyDoorTransfer(const Plan& plan) {
  const int key = symbolic(plan, "(get-key ");
  const int door = symbolic(plan, "(open-door ");
  ASSERT_GE(key, 0) << planToText(plan);
  ASSERT_GT(door, key) << planToText(plan);
  EXPECT_EQ(plan.actions[key].robot, plan.actions[door].robot) << "the robot that opens the door has the key";
  const int through = find(plan, [](const PlanAction& a) { return a.type == ActionType::Transfer && a.object == "flat_box" && throughDoor(a); });
  ASSERT_GT(through, door) << planToText(plan);
  for (int i = 0; i < door; ++i) EXPECT_FALSE(throughDoor(plan.actions[i])) << "motion " << i << " passes the closed door";
}

TEST(DoorKeyBinding, GroundsTheDomainAgainstTheProblem) {
  const Problem p = loadProblem(example("problem2.yaml"));
  const SymbolicBinding b = bindSymbolic(p);
  // (have-magnetic-key forklift_a), (have-magnetic-key forklift_b), (door-open): the key and door
  // positions are static (in no effect) and fold away.
  ASSERT_EQ(b.layer.fluents.size(), 3u);
  const int open = b.findFluent("(door-open)");
  ASSERT_GE(open, 0);
  EXPECT_FALSE(b.layer.fluents[open].initial);
  EXPECT_EQ(b.findFluent("(key-position key_area)"), -1);
  // get-key and open-door for each robot, only at the regions the init facts name.
  ASSERT_EQ(b.layer.actions.size(), 4u);
  const auto* get = b.findAction("(get-key forklift_a key_area)");
  ASSERT_NE(get, nullptr);
  EXPECT_EQ(get->robot, 0);
  ASSERT_EQ(get->robot_regions.size(), 1u);
  EXPECT_EQ(p.regions[get->robot_regions[0]].name, "key_area");
  EXPECT_EQ(b.findAction("(get-key forklift_a door_area)"), nullptr);
  const auto* od = b.findAction("(open-door forklift_b door_area)");
  ASSERT_NE(od, nullptr);
  ASSERT_EQ(od->action.add, std::vector<int>{open});
  // The door: absent while (door-open) is true.
  ASSERT_EQ(b.layer.obstacles.size(), 1u);
  EXPECT_EQ(p.obstacles[b.layer.obstacles[0].obstacle].name, "door");
  EXPECT_EQ(b.layer.obstacles[0].absent_when.fluent, open);
  EXPECT_TRUE(b.layer.obstacles[0].absent_when.value);
}

TEST(DoorKeyGraph, SymbolicActionsGetConfigurationsInsideTheirRegions) {
  const Problem p = loadProblem(example("problem2_door.yaml"));
  const SymbolicBinding b = bindSymbolic(p);
  placement_graph::MultiRobotGraph g =
      placement_graph::buildMultiRobotGraph(p, placement_graph::PlacementGraphOptions{}, {}, geometry::Clock::time_point::max(), &b.layer);
  ASSERT_EQ(g.task.fluents.size(), b.layer.fluents.size());
  ASSERT_EQ(g.task.symbolic_actions.size(), g.symbolic_source.size());
  ASSERT_FALSE(g.task.symbolic_actions.empty());
  for (std::size_t i = 0; i < g.task.symbolic_actions.size(); ++i) {
    const auto& src = b.layer.actions[g.symbolic_source[i]];
    const auto& sa = g.task.symbolic_actions[i];
    EXPECT_EQ(sa.name, src.action.name);
    ASSERT_FALSE(sa.configs.empty()) << sa.name;
    for (int c : sa.configs) {
      EXPECT_EQ(g.robotOf(c), src.robot);
      for (int region : src.robot_regions) EXPECT_TRUE(pointInPolygon(g.configs[c].q.head<2>(), p.regions[region].polygon_W_m)) << sa.name;
    }
  }
  // The door is one body per planner, not part of the static world: a straight motion through
  // the door gap is free without it and blocked with it.
  ASSERT_EQ(g.conditional.size(), 1u);
  const auto& planner = *g.robots[0].planner;
  const geometry::PlanarConfig a(2.4, 3.5, 0.0), c(3.6, 3.5, 0.0);
  EXPECT_TRUE(planner.isMotionValid(a, c, {}, std::nullopt));
  EXPECT_FALSE(planner.isMotionValid(a, c, g.robots[0].conditional_body, std::nullopt));
}

TEST(DoorKey, WithoutTheWindowAForkliftGetsTheKeyOpensTheDoorAndCarriesTheBoxThrough) {
  const Problem p = loadProblem(example("problem2_door.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  EXPECT_EQ(count(r.plan, ActionType::Handover), 0);
  expectKeyDoorTransfer(r.plan);
  // Motions were blocked by the closed door before (candidates of 1 and 2 steps), yet the plan
  // passes it: the blocks hold only while the door is closed.
  EXPECT_GT(r.plan.stats.candidates, 1);
  EXPECT_EQ(r.plan.stats.horizon, 3);
  // The picture draws the door dashed, with the step after which it is gone.
  const int open_step = r.plan.actions[symbolic(r.plan, "(open-door ")].step;
  const std::string svg = planToSvg(p, &r.plan);
  EXPECT_NE(svg.find("door unless (door-open) (absent after step " + std::to_string(open_step) + ")"), std::string::npos);
  EXPECT_NE(planToSvg(p, nullptr).find("door unless (door-open)<"), std::string::npos);
}

TEST(DoorKey, WithoutTheKeyTheBoxIsHandedThroughTheWindow) {
  const Problem p = loadProblem(example("problem2_handover.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  EXPECT_EQ(count(r.plan, ActionType::Handover), 1);
  EXPECT_EQ(count(r.plan, ActionType::Symbolic), 0);
  for (const PlanAction& a : r.plan.actions) EXPECT_FALSE(throughDoor(a));
}

TEST(DoorKey, WithBothOptionsTheShorterHandoverIsFound) {
  const Problem p = loadProblem(example("problem2.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  EXPECT_EQ(r.plan.stats.horizon, 1);  // the handover takes one step, the door three
  EXPECT_EQ(count(r.plan, ActionType::Handover), 1);
}

// The validator replays the door: a plan without the symbolic actions drives into it; without
// get-key, open-door's precondition fails; with the wrong robot, it is not at the door.
TEST(DoorKeyValidator, RejectsPlansThatIgnoreTheDoorOrTheKey) {
  const Problem p = loadProblem(example("problem2_door.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  ASSERT_TRUE(validatePlan(p, r.plan).ok);
  const int key = symbolic(r.plan, "(get-key ");
  const int door = symbolic(r.plan, "(open-door ");
  ASSERT_GE(key, 0);
  ASSERT_GE(door, 0);

  Plan no_door = r.plan;
  no_door.schedule = {};
  no_door.actions.erase(no_door.actions.begin() + door);
  ValidationResult v = validatePlan(p, no_door);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("'door'"), std::string::npos) << v.message;

  Plan no_key = r.plan;
  no_key.schedule = {};
  no_key.actions.erase(no_key.actions.begin() + key);
  v = validatePlan(p, no_key);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("precondition (have-magnetic-key"), std::string::npos) << v.message;

  Plan elsewhere = r.plan;
  elsewhere.schedule = {};
  elsewhere.actions[door].base.x() += 1.0;
  v = validatePlan(p, elsewhere);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, door) << v.message;

  Plan unknown = r.plan;
  unknown.schedule = {};
  unknown.actions[door].symbolic = "(open-window forklift_a door_area)";
  v = validatePlan(p, unknown);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("unknown symbolic action"), std::string::npos) << v.message;
}

// A scratch directory for problem files (and domains) written from text.
class Scratch : public weave::testing::ScratchDir {
 public:
  Scratch() : ScratchDir("door_key") {}
};

// problem2_door.yaml with one forklift only: the same problem for one robot.
std::string oneRobot(std::string text) {
  const std::size_t b = text.find("  - name: forklift_b");
  const std::size_t g = text.find("goals:");
  return text.erase(b, g - b);
}

TEST(DoorKey, OneRobotGetsTheKeyOpensTheDoorAndCarriesTheBox) {
  Scratch s;
  s.write("door_key.pddl", readText(example("door_key.pddl")));
  const std::string file = s.write("one.yaml", oneRobot(readText(example("problem2_door.yaml"))));
  const Problem p = loadProblem(file);
  ASSERT_EQ(p.robots.size(), 1u);
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  expectKeyDoorTransfer(r.plan);
}

TEST(DoorKey, FactGoals) {
  Scratch s;
  s.write("door_key.pddl", readText(example("door_key.pddl")));
  std::string text = oneRobot(readText(example("problem2_door.yaml")));
  const std::size_t g = text.find("goals:");
  const std::string open = s.write("open.yaml", text.substr(0, g) + "goals:\n  - {fact: \"(door-open)\"}\n");
  const Problem p = loadProblem(open);
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  EXPECT_TRUE(validatePlan(p, r.plan).ok);
  EXPECT_EQ(r.plan.stats.horizon, 2);
  EXPECT_GE(symbolic(r.plan, "(open-door "), 0);
  // The validator checks fact goals: without open-door the goal is not reached.
  Plan cut = r.plan;
  cut.schedule = {};
  cut.actions.erase(cut.actions.begin() + symbolic(r.plan, "(open-door "));
  const ValidationResult v = validatePlan(p, cut);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("fact goal (door-open) does not hold"), std::string::npos) << v.message;

  // A static fact that is false can never hold: infeasible, found before any search.
  const std::string never = s.write("never.yaml", text.substr(0, g) + "goals:\n  - {fact: \"(key-position door_area)\"}\n");
  const SolveResult n = solve(loadProblem(never), options());
  EXPECT_EQ(n.status, SolveStatus::Infeasible);
  EXPECT_NE(n.reason.find("(key-position door_area)"), std::string::npos) << n.reason;
}

// ---- bad input: every binding error names its file and line ----

const char* const kDomain = R"((define (domain d)
  (:requirements :strips :typing :negative-preconditions :disjunctive-preconditions)
  (:types robot region)
  (:predicates (robot-in ?r - robot ?g - region) (holding ?r - robot ?o - object) (spot ?g - region)
               (has-key ?r - robot) (door-open))
  (:action get-key :parameters (?r - robot ?g - region)
    :precondition (and (spot ?g) (robot-in ?r ?g))
    :effect (has-key ?r))
  (:action open-door :parameters (?r - robot)
    :precondition (has-key ?r)
    :effect (door-open))
  ACTION)
)";

const char* const kProblem = R"(weave: 1
name: binding
PDDL
INIT
world:
  floor: {min: [0.0, 0.0], max: [4.0, 4.0]}
  obstacles:
    - {name: door, shape: {box: [0.1, 1.0, 1.0]}, pose: [3.0, 3.0, 0.5, 0, 0, 0]UNLESS}
regions:
  - {name: spot_a, polygon: [[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5]]}
objects:
  - {name: box, shape: {box: [0.3, 0.3, 0.1]}, pose: [2.0, 1.0, 0.0]}
robots:
  - {name: bot, footprint: {polygon: [[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]]}, height: 0.5, hands: 1, start: [1.0, 1.0, 0.0]}
goals:
  - {object: box, in: spot_a}
GOAL)";

std::string replace(std::string s, const std::string& key, const std::string& value) {
  const std::size_t at = s.find(key);
  return at == std::string::npos ? s : s.replace(at, key.size(), value);
}

int lineOf(const std::string& text, const std::string& marker) {
  const std::size_t at = text.find(marker);
  if (at == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

struct BadCase {
  std::string name;
  std::string action;   // extra domain action, or a replacement for the domain's text
  std::string init = "init: [\"(spot spot_a)\"]";
  std::string unless;   // appended to the door obstacle
  std::string goal;     // extra goal line
  bool pddl = true;
  bool in_domain = false;  // the error is in the domain file
  std::string marker;      // the text on the line the error names
  std::string message;     // a part of the message
};

class BindingErrors : public ::testing::TestWithParam<BadCase> {};

TEST_P(BindingErrors, NameTheFileAndLineAndExitWithCode2) {
  const BadCase& c = GetParam();
  Scratch s;
  const std::string domain = replace(kDomain, "ACTION", c.action);
  std::string problem = replace(kProblem, "PDDL", c.pddl ? "pddl: d.pddl" : "");
  problem = replace(problem, "INIT", c.init);
  problem = replace(problem, "UNLESS", c.unless);
  problem = replace(problem, "GOAL", c.goal);
  const std::string dfile = s.write("d.pddl", domain);
  const std::string pfile = s.write("p.yaml", problem);
  const int line = lineOf(c.in_domain ? domain : problem, c.marker);
  ASSERT_GT(line, 0) << "marker not in the text: " << c.marker;
  const Problem p = loadProblem(pfile);
  try {
    bindSymbolic(p);
    FAIL() << "no error for " << c.name;
  } catch (const ProblemError& e) {
    EXPECT_EQ(e.where().file, c.in_domain ? dfile : pfile) << e.what();
    EXPECT_EQ(e.where().line, line) << e.what();
    EXPECT_NE(e.message().find(c.message), std::string::npos) << e.what();
  }
  // weave solve: exit code 2, one line on stderr starting with file:line.
  const std::string err = s.write("err.txt", "");
  const std::string cmd = std::string(WEAVE_BINARY) + " solve " + pfile + " --time-limit 20 > /dev/null 2> " + err;
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string text = readText(err);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_EQ(text.rfind((c.in_domain ? dfile : pfile) + ":" + std::to_string(line) + ":", 0), 0u) << text;
}

INSTANTIATE_TEST_SUITE_P(
    Binding, BindingErrors,
    ::testing::Values(
        BadCase{"UnknownPredicateInInit", "", "init: [\"(spott spot_a)\"]", "", "", true, false, "init:", "unknown predicate 'spott'"},
        BadCase{"UnknownObjectInInit", "", "init: [\"(spot kitchen)\"]", "", "", true, false, "init:", "unknown object 'kitchen'"},
        BadCase{"WrongArityInInit", "", "init: [\"(spot spot_a bot)\"]", "", "", true, false, "init:", "takes 1 arguments"},
        BadCase{"WrongTypeInInit", "", "init: [\"(spot bot)\"]", "", "", true, false, "init:", "'bot' is not a region"},
        BadCase{"GeometricPredicateInInit", "", "init: [\"(robot-in bot spot_a)\"]", "", "", true, false, "init:", "geometric predicate"},
        BadCase{"NegatedInitFact", "", "init: [\"(not (spot spot_a))\"]", "", "", true, false, "init:", "negated"},
        BadCase{"GeometricPredicateInAnEffect",
                "(:action teleport :parameters (?r - robot ?g - region) :precondition (spot ?g) :effect (robot-in ?r ?g))",
                "init: [\"(spot spot_a)\"]", "", "", true, true, "(:action teleport", "cannot be an effect"},
        // holding (tests/solver/holding_test.cpp has the bound actions that use it)
        BadCase{"NegatedHolding",
                "(:action lift :parameters (?r - robot ?o - object) :precondition (not (holding ?r ?o)) :effect (door-open))",
                "init: [\"(spot spot_a)\"]", "", "", true, true, "(:action lift", "a negated holding"},
        BadCase{"HoldingInAnEffect",
                "(:action grab :parameters (?r - robot ?o - object) :precondition (has-key ?r) :effect (holding ?r ?o))",
                "init: [\"(spot spot_a)\"]", "", "", true, true, "(:action grab", "holding is a geometric predicate"},
        BadCase{"HoldingInInit", "", "init: [\"(holding bot box)\"]", "", "", true, false, "init:", "geometric predicate"},
        BadCase{"HoldingInAFactGoal", "", "init: [\"(spot spot_a)\"]", "", "  - {fact: \"(holding bot box)\"}", true, false,
                "{fact: \"(holding", "geometric predicate"},
        BadCase{"HoldingInPresentUnless", "", "init: [\"(spot spot_a)\"]", ", present_unless: \"(holding bot box)\"", "", true,
                false, "present_unless", "geometric predicate"},
        BadCase{"TwoHoldingLiterals",
                "(:action juggle :parameters (?r - robot ?o - object ?p - object) :precondition (and (holding ?r ?o) (holding ?r ?p)) "
                ":effect (door-open))",
                "init: [\"(spot spot_a)\"]", "", "", true, true, "(:action juggle", "two holding literals"},
        BadCase{"HoldingByAnotherRobotThanTheActions",
                "(:action lend :parameters (?r - robot ?s - robot ?o - object ?g - region) :precondition (and (robot-in ?r ?g) "
                "(holding ?s ?o)) :effect (door-open))",
                "init: [\"(spot spot_a)\"]", "", "", true, true, "(:action lend", "only the action's own robot"},
        BadCase{"HoldingSomethingThatIsNoMovableObject",
                "(:action hug :parameters (?r - robot ?g - region) :precondition (holding ?r ?g) :effect (door-open))",
                "init: [\"(spot spot_a)\"]", "", "", true, true, "(:action hug", "no movable object of the problem is a region"},
        BadCase{"NegatedRobotIn",
                "(:action leave :parameters (?r - robot ?g - region) :precondition (not (robot-in ?r ?g)) :effect (door-open))",
                "init: [\"(spot spot_a)\"]", "", "", true, true, "(:action leave", "negated robot-in"},
        BadCase{"DisjunctivePrecondition",
                "(:action either :parameters (?r - robot) :precondition (or (has-key ?r) (door-open)) :effect (door-open))",
                "init: [\"(spot spot_a)\"]", "", "", true, true, "(:action either", "conjunction of literals"},
        BadCase{"ConditionalEffect",
                "(:action maybe :parameters (?r - robot) :precondition (has-key ?r) :effect (when (door-open) (has-key ?r)))",
                "init: [\"(spot spot_a)\"]", "", "", true, true, "(:action maybe", "unconditional effects"},
        BadCase{"ObstacleBoundToAnUnknownFact", "", "init: [\"(spot spot_a)\"]", ", present_unless: \"(door-opn)\"", "", true, false,
                "present_unless", "unknown predicate 'door-opn'"},
        BadCase{"ObstacleBoundToAnUnknownObject", "", "init: [\"(spot spot_a)\"]", ", present_unless: \"(has-key robbie)\"", "",
                true, false, "present_unless", "unknown object 'robbie'"},
        BadCase{"FactGoalWithAnUnknownPredicate", "", "init: [\"(spot spot_a)\"]", "", "  - {fact: \"(door-closed)\"}", true,
                false, "door-closed", "unknown predicate 'door-closed'"},
        BadCase{"InitFactsWithoutADomain", "", "init: [\"(spot spot_a)\"]", "", "", false, false, "init:", "need a PDDL domain"},
        BadCase{"PresentUnlessWithoutADomain", "", "", ", present_unless: \"(door-open)\"", "", false, false, "present_unless",
                "needs a PDDL domain"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return info.param.name; });

}  // namespace
}  // namespace weave
