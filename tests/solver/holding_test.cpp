// (holding ?r ?o) as a precondition of PDDL actions bound to geometry (docs/symbolic-actions.md):
// the binding (held object and robot, groundings that never hold), the placement graph
// (configurations where the robot can stand carrying the object), solving the forklifts' scan
// and door-while-holding problems (examples/forklift/problem3_*.yaml) with the action between the
// pick and the place, the validator (the robot must hold the object at that moment) and the
// plan file's "holding" field. The binding errors are in door_key_test.cpp (BindingErrors).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "support/plan_test_util.h"
#include "support/temp_dir_test.h"
#include "weave/solver/solver.h"
#include "weave/solver/symbolic_binding.h"

namespace weave {
namespace {

using testing::objectIndex;

namespace fs = std::filesystem;
using placement_graph::MultiRobotGraph;

std::string example(const std::string& name) { return WEAVE_SOURCE_DIR "/examples/forklift/" + name; }

SolverOptions options(std::uint32_t seed = 1) {
  SolverOptions o;
  o.seed = seed;
  o.time_limit_s = 150;
  o.max_horizon = 6;
  return o;
}

int find(const Plan& plan, const std::function<bool(const PlanAction&)>& f, int from = 0) {
  for (int i = from; i < static_cast<int>(plan.actions.size()); ++i)
    if (f(plan.actions[i])) return i;
  return -1;
}

// A motion through the door gap of problem2_door.yaml's wall (x = 3, y in [3, 4]).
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

// The symbolic action named with `prefix` happens between a pick of `object` and the matching
// place, by the robot that carries it, with "holding" naming the object; only transfers of that
// object by that robot come between. Returns the index of the symbolic action.
int expectWhileHolding(const Plan& plan, const std::string& prefix, const std::string& object) {
  const int s = find(plan, [&](const PlanAction& a) { return a.type == ActionType::Symbolic && a.symbolic.rfind(prefix, 0) == 0; });
  EXPECT_GE(s, 0) << planToText(plan);
  if (s < 0) return -1;
  const PlanAction& sym = plan.actions[s];
  EXPECT_EQ(sym.object, object);
  int pick = -1;
  for (int i = s - 1; i >= 0 && pick < 0; --i)
    if (plan.actions[i].type == ActionType::Pick && plan.actions[i].object == object) pick = i;
  const int place = find(plan, [&](const PlanAction& a) { return a.type == ActionType::Place && a.object == object; }, s);
  EXPECT_GE(pick, 0) << planToText(plan);
  EXPECT_GT(place, s) << planToText(plan);
  if (pick < 0 || place < 0) return s;
  EXPECT_EQ(plan.actions[pick].robot, sym.robot);
  EXPECT_EQ(plan.actions[place].robot, sym.robot);
  for (int i = pick + 1; i < place; ++i) {
    if (i == s) continue;
    EXPECT_EQ(plan.actions[i].type, ActionType::Transfer) << "action " << i << "\n" << planToText(plan);
    EXPECT_EQ(plan.actions[i].object, object);
    EXPECT_EQ(plan.actions[i].robot, sym.robot);
  }
  EXPECT_EQ(plan.actions[pick].step, sym.step) << "the action happens inside the Move of " << object;
  EXPECT_EQ(plan.actions[place].step, sym.step);
  return s;
}

// A scratch directory for problem files (and domains) written from text.
class Scratch : public weave::testing::ScratchDir {
 public:
  Scratch() : ScratchDir("holding") {}
};

TEST(HoldingBinding, ScanIsGroundedForEveryRobotHoldingAMovableObject) {
  const Problem p = loadProblem(example("problem3_scan.yaml"));
  const SymbolicBinding b = bindSymbolic(p);
  // ?o - object ranges over robots and regions too; holding those never holds: dropped.
  ASSERT_EQ(b.layer.actions.size(), 2u);
  const auto* a = b.findAction("(scan forklift_a flat_box scanner_area)");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->held_object, objectIndex(p, "flat_box"));
  EXPECT_EQ(a->held_robot, 0);
  EXPECT_EQ(a->robot, 0);
  ASSERT_EQ(a->robot_regions.size(), 1u);
  EXPECT_EQ(p.regions[a->robot_regions[0]].name, "scanner_area");
  const auto* bb = b.findAction("(scan forklift_b flat_box scanner_area)");
  ASSERT_NE(bb, nullptr);
  EXPECT_EQ(bb->held_robot, 1);
  EXPECT_EQ(bb->robot, 1);
  EXPECT_EQ(b.findAction("(scan forklift_a forklift_b scanner_area)"), nullptr);
  EXPECT_EQ(b.findAction("(scan forklift_a scanner_area scanner_area)"), nullptr);
  // (scanned flat_box) is a fluent with a goal; actions without holding keep held_object -1.
  const int scanned = b.findFluent("(scanned flat_box)");
  ASSERT_GE(scanned, 0);
  EXPECT_EQ(b.layer.fluents[scanned].goal, 1);
  const SymbolicBinding door = bindSymbolic(loadProblem(example("problem2_door.yaml")));
  for (const auto& x : door.layer.actions) EXPECT_EQ(x.held_object, -1) << x.action.name;
}

TEST(HoldingBinding, WithoutRobotInTheHolderIsTheActionsRobotAndTheHeldObjectIsInNoRegion) {
  Scratch s;
  s.write("d.pddl", R"X((define (domain tag)
  (:requirements :strips :typing)
  (:types robot region)
  (:predicates (holding ?r - robot ?o - object) (object-in ?o - object ?g - region) (tagged ?o - object))
  (:action tag :parameters (?r - robot ?o - object) :precondition (holding ?r ?o) :effect (tagged ?o))
  (:action match :parameters (?r - robot ?o - object ?p - object ?g - region)
    :precondition (and (holding ?r ?o) (object-in ?p ?g)) :effect (tagged ?p)))
)X");
  const std::string file = s.write("p.yaml", R"X(weave: 1
name: tag
pddl: d.pddl
world:
  floor: {min: [0.0, 0.0], max: [4.0, 4.0]}
regions:
  - {name: spot, polygon: [[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5]]}
objects:
  - {name: a, shape: {box: [0.3, 0.3, 0.1]}, pose: [2.0, 1.0, 0.0]}
  - {name: b, shape: {box: [0.3, 0.3, 0.1]}, pose: [1.0, 1.0, 0.0]}
robots:
  - {name: bot, footprint: {polygon: [[-0.3, -0.2], [0.3, -0.2], [0.3, 0.2], [-0.3, 0.2]]}, height: 0.5, hands: 1, start: [1.0, 3.0, 0.0]}
goals:
  - {fact: "(tagged a)"}
)X");
  const Problem p = loadProblem(file);
  const SymbolicBinding b = bindSymbolic(p);
  const auto* tag = b.findAction("(tag bot a)");
  ASSERT_NE(tag, nullptr);
  EXPECT_EQ(tag->robot, 0);
  EXPECT_TRUE(tag->robot_regions.empty());
  EXPECT_EQ(tag->held_object, 0);
  EXPECT_EQ(tag->held_robot, 0);
  // match: holding a while b is in spot is kept; holding a while a itself is in spot never holds.
  const auto* ab = b.findAction("(match bot a b spot)");
  ASSERT_NE(ab, nullptr);
  EXPECT_EQ(ab->held_object, 0);
  ASSERT_EQ(ab->object_in.size(), 1u);
  EXPECT_EQ(ab->object_in[0].first, 1);
  EXPECT_EQ(b.findAction("(match bot a a spot)"), nullptr);

  // The graph: no robot-in, so no configuration (the action happens where the robot picks); the
  // task's held object and robot are set.
  MultiRobotGraph g = placement_graph::buildMultiRobotGraph(p, placement_graph::PlacementGraphOptions{}, {},
                                                            geometry::Clock::time_point::max(), &b.layer);
  bool found = false;
  for (std::size_t i = 0; i < g.task.symbolic_actions.size(); ++i) {
    const auto& sa = g.task.symbolic_actions[i];
    if (sa.name != "(tag bot a)") continue;
    found = true;
    EXPECT_TRUE(sa.configs.empty());
    EXPECT_EQ(sa.held_object, 0);
    EXPECT_EQ(sa.held_robot, 0);
  }
  EXPECT_TRUE(found);

  // Solved: bot picks a, tags it at the pick configuration (no leg before the action), puts it
  // down; the fact goal holds.
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  const int t = find(r.plan, [](const PlanAction& a) { return a.type == ActionType::Symbolic; });
  ASSERT_GT(t, 0) << planToText(r.plan);
  EXPECT_EQ(r.plan.actions[t - 1].type, ActionType::Pick) << planToText(r.plan);
  EXPECT_TRUE(r.plan.actions[t].base.isApprox(r.plan.actions[t - 1].base)) << planToText(r.plan);
  expectWhileHolding(r.plan, "(", r.plan.actions[t].object);
}

TEST(HoldingGraph, ConfigurationsOfAnActionWhileHoldingAreFreeCarryingTheObject) {
  const Problem p = loadProblem(example("problem3_door_holding.yaml"));
  const SymbolicBinding b = bindSymbolic(p);
  MultiRobotGraph g = placement_graph::buildMultiRobotGraph(p, placement_graph::PlacementGraphOptions{}, {},
                                                            geometry::Clock::time_point::max(), &b.layer);
  const int box = objectIndex(p, "flat_box");
  int checked = 0;
  for (std::size_t i = 0; i < g.task.symbolic_actions.size(); ++i) {
    const auto& sa = g.task.symbolic_actions[i];
    const auto& src = b.layer.actions[g.symbolic_source[i]];
    EXPECT_EQ(sa.held_object, box) << sa.name;
    EXPECT_EQ(sa.held_robot, src.robot) << sa.name;
    ASSERT_FALSE(sa.configs.empty()) << sa.name;
    const auto& rg = g.robots[src.robot];
    for (int c : sa.configs) {
      ++checked;
      EXPECT_EQ(g.robotOf(c), src.robot);
      for (int region : src.robot_regions) EXPECT_TRUE(pointInPolygon(g.configs[c].q.head<2>(), p.regions[region].polygon_W_m));
      bool carriable = false;
      for (std::size_t k = 0; k < rg.grasps[box].size(); ++k)
        carriable = carriable || rg.planner->isValid(g.configs[c].q, rg.conditional_body, g.carried(src.robot, box, static_cast<int>(k)));
      EXPECT_TRUE(carriable) << sa.name << " at config " << c;
    }
  }
  EXPECT_GT(checked, 0);
  // problem2_door.yaml has the same walls and door, but door_key.pddl's open-door holds nothing:
  // there the action has configurations in door_area where the robot stands free but the box it
  // would carry is in the closed door with every grasp; the action while holding has none of them.
  const Problem key = loadProblem(example("problem2_door.yaml"));
  const SymbolicBinding kb = bindSymbolic(key);
  MultiRobotGraph kg = placement_graph::buildMultiRobotGraph(key, placement_graph::PlacementGraphOptions{}, {},
                                                             geometry::Clock::time_point::max(), &kb.layer);
  std::vector<geometry::PlanarConfig> box_in_door;
  const auto& ka = kg.robots[0];
  for (const auto& sa : kg.task.symbolic_actions) {
    if (sa.name != "(open-door forklift_a door_area)") continue;
    for (int c : sa.configs) {
      bool carriable = false;
      for (std::size_t k = 0; k < ka.grasps[box].size(); ++k)
        carriable = carriable || ka.planner->isValid(kg.configs[c].q, ka.conditional_body, kg.carried(0, box, static_cast<int>(k)));
      if (!carriable) box_in_door.push_back(kg.configs[c].q);
    }
  }
  int free_empty_handed = 0;  // the robot itself stands clear of the closed door there
  for (const geometry::PlanarConfig& q : box_in_door) {
    free_empty_handed += g.robots[0].planner->isValid(q, g.robots[0].conditional_body, std::nullopt) ? 1 : 0;
    for (const auto& sa : g.task.symbolic_actions)
      for (int c : sa.configs) EXPECT_FALSE(g.configs[c].q.isApprox(q, 1e-6)) << sa.name;
  }
  EXPECT_GT(free_empty_handed, 0);
}

TEST(Holding, TheFlatBoxIsScannedOnItsWayToTheGoal) {
  const Problem p = loadProblem(example("problem3_scan.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  EXPECT_EQ(r.plan.stats.horizon, 1);  // one Move, the scan inside it
  const int s = expectWhileHolding(r.plan, "(scan ", "flat_box");
  ASSERT_GE(s, 0);
  const PlanAction& scan = r.plan.actions[s];
  EXPECT_EQ(scan.symbolic, "(scan " + scan.robot + " flat_box scanner_area)");
  EXPECT_TRUE(pointInPolygon(scan.base.head<2>(), p.findRegion("scanner_area")->polygon_W_m)) << planToText(r.plan);
  // The leg before the scan ends where the scan happens; the leg after starts there.
  ASSERT_EQ(r.plan.actions[s - 1].type, ActionType::Transfer);
  ASSERT_EQ(r.plan.actions[s + 1].type, ActionType::Transfer);
  EXPECT_TRUE(r.plan.actions[s - 1].path.back().isApprox(scan.base, 1e-6));
  EXPECT_TRUE(r.plan.actions[s + 1].path.front().isApprox(scan.base, 1e-6));
}

TEST(Holding, TheDoorOpensForTheRobotHoldingTheBoxWhichCarriesItThrough) {
  const Problem p = loadProblem(example("problem3_door_holding.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  const ValidationResult v = validatePlan(p, r.plan);
  EXPECT_TRUE(v.ok) << v.message;
  EXPECT_EQ(r.plan.stats.horizon, 1);
  const int s = expectWhileHolding(r.plan, "(open-door ", "flat_box");
  ASSERT_GE(s, 0);
  EXPECT_TRUE(pointInPolygon(r.plan.actions[s].base.head<2>(), p.findRegion("door_area")->polygon_W_m));
  // Leg 1 (door closed) stays on this side; leg 2 (planned after the door opened) passes it.
  for (int i = 0; i < s; ++i) EXPECT_FALSE(throughDoor(r.plan.actions[i])) << "action " << i << "\n" << planToText(r.plan);
  ASSERT_EQ(r.plan.actions[s + 1].type, ActionType::Transfer);
  EXPECT_TRUE(throughDoor(r.plan.actions[s + 1])) << planToText(r.plan);
}

// The validator replays holding: the action is valid only while its robot holds the object.
TEST(HoldingValidator, RejectsTheActionWhenTheRobotDoesNotHoldTheObject) {
  const Problem p = loadProblem(example("problem3_door_holding.yaml"));
  const SolveResult r = solve(p, options());
  ASSERT_EQ(r.status, SolveStatus::PlanFound) << r.reason;
  ASSERT_TRUE(validatePlan(p, r.plan).ok);
  const int s = find(r.plan, [](const PlanAction& a) { return a.type == ActionType::Symbolic; });
  ASSERT_GE(s, 0);
  const int pick = find(r.plan, [](const PlanAction& a) { return a.type == ActionType::Pick; });
  ASSERT_GE(pick, 0);
  ASSERT_LT(pick, s);

  // Before the pick (the robot still at its start, holding nothing).
  Plan early = r.plan;
  early.schedule = {};
  PlanAction sym = early.actions[s];
  early.actions.erase(early.actions.begin() + s);
  sym.base = p.robots[0].q_start.head<3>();
  early.actions.insert(early.actions.begin(), sym);
  ValidationResult v = validatePlan(p, early);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, 0) << v.message;
  EXPECT_NE(v.message.find("(holding forklift_a flat_box) does not hold: forklift_a holds nothing"), std::string::npos) << v.message;

  // Without the open-door, the second leg drives the box into the door.
  Plan no_door = r.plan;
  no_door.schedule = {};
  no_door.actions.erase(no_door.actions.begin() + s);
  v = validatePlan(p, no_door);
  EXPECT_FALSE(v.ok);
  EXPECT_NE(v.message.find("'door'"), std::string::npos) << v.message;

  // The plan's "holding" must name what the robot holds; it is optional.
  Plan wrong = r.plan;
  wrong.schedule = {};
  wrong.actions[s].object = "forklift_b";
  v = validatePlan(p, wrong);
  EXPECT_FALSE(v.ok);
  EXPECT_EQ(v.action, s);
  EXPECT_NE(v.message.find("the plan says it holds 'forklift_b'"), std::string::npos) << v.message;
  Plan unnamed = r.plan;
  unnamed.schedule = {};
  unnamed.actions[s].object.clear();
  v = validatePlan(p, unnamed);
  EXPECT_TRUE(v.ok) << v.message;

  // plan.json keeps "holding" (and validate reads it back).
  Scratch dir;
  writePlan(r.plan, dir.path("plan.json"));
  std::ifstream in(dir.path("plan.json"));
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"holding\": \"flat_box\""), std::string::npos);
  const Plan back = readPlan(dir.path("plan.json"));
  ASSERT_EQ(back.actions.size(), r.plan.actions.size());
  EXPECT_EQ(back.actions[s].object, "flat_box");
  EXPECT_EQ(back.actions[s].symbolic, r.plan.actions[s].symbolic);
  EXPECT_TRUE(validatePlan(p, back).ok);
  EXPECT_NE(planToText(back).find("(open-door forklift_a door_area) holding flat_box"), std::string::npos) << planToText(back);
  // A symbolic action of a plan written before "holding" existed reads as holding nothing.
  std::string old = text.str();
  const std::size_t at = old.find("\"holding\": \"flat_box\",");
  ASSERT_NE(at, std::string::npos);
  old.erase(at, std::string("\"holding\": \"flat_box\",").size());
  const Plan without = readPlan(dir.write("old.json", old));
  EXPECT_TRUE(without.actions[s].object.empty());
}

}  // namespace
}  // namespace weave
