// The PDDL parser: the structure it reads from valid files, and one malformed file per error
// class with the exact file:line:column (tests/data/pddl/malformed/EXPECTED.txt, shared with the
// command-line tests).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "weave/encoder/pddl.h"
#include "weave/encoder/pddl_planner.h"
#include "weave/encoder/pddl_validate.h"

namespace weave::encoder::pddl {
namespace {

const std::string kData = std::string(WEAVE_SOURCE_DIR) + "/tests/data/pddl/";

TEST(PddlParser, ReadsTheBlocksworld) {
  const Domain d = parseDomainFile(kData + "blocksworld/domain.pddl");
  EXPECT_EQ(d.name, "blocksworld");
  EXPECT_TRUE(d.requirements.strips);
  ASSERT_EQ(d.actions.size(), 4u);
  EXPECT_EQ(d.actions[2].name, "stack");
  EXPECT_EQ(d.actions[2].params.size(), 2u);
  EXPECT_EQ(d.actions[2].loc.line, 16);  // the name's line
  ASSERT_EQ(d.actions[2].effects.size(), 1u);
  EXPECT_EQ(d.actions[2].effects[0].adds.size(), 3u);
  EXPECT_EQ(d.actions[2].effects[0].dels.size(), 2u);
  EXPECT_EQ(d.actions[2].precondition.kind, Formula::Kind::And);
  const Problem p = parseProblemFile(kData + "blocksworld/sussman.pddl", d);
  EXPECT_EQ(p.objects, (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(p.init.size(), 6u);
  EXPECT_EQ(p.goal.kind, Formula::Kind::And);
  EXPECT_EQ(p.goal.children.size(), 2u);
}

TEST(PddlParser, TypeHierarchyWithParentsDeclaredLater) {
  const Domain d = parseDomainFile(kData + "logistics/domain.pddl");
  const int truck = d.findType("truck"), vehicle = d.findType("vehicle"), physobj = d.findType("physobj");
  const int airport = d.findType("airport"), place = d.findType("place");
  ASSERT_GE(truck, 0);
  ASSERT_GE(physobj, 0);
  EXPECT_TRUE(d.isSubtype(truck, vehicle));
  EXPECT_TRUE(d.isSubtype(truck, physobj));
  EXPECT_TRUE(d.isSubtype(truck, 0));
  EXPECT_FALSE(d.isSubtype(vehicle, truck));
  EXPECT_TRUE(d.isSubtype(airport, place));
  EXPECT_FALSE(d.isSubtype(airport, physobj));
  const Problem p = parseProblemFile(kData + "logistics/two-cities.pddl", d);
  EXPECT_EQ(d.types[p.object_types[p.findObject("apt1")]].name, "airport");
}

TEST(PddlParser, ConditionalEffectsUnderForallAreFlattened) {
  const Domain d = parseDomainFile(kData + "briefcase/domain.pddl");
  const Action& move = d.actions[d.findAction("move")];
  ASSERT_EQ(move.effects.size(), 2u);
  EXPECT_EQ(move.effects[0].condition.kind, Formula::Kind::True);
  EXPECT_TRUE(move.effects[0].vars.empty());
  const Effect& carried = move.effects[1];
  ASSERT_EQ(carried.vars.size(), 1u);
  EXPECT_EQ(carried.vars[0].name, "?o");
  EXPECT_EQ(carried.first_var, 2);  // after ?from ?to
  EXPECT_EQ(carried.condition.kind, Formula::Kind::Atom);
  EXPECT_EQ(carried.adds.size(), 1u);
  EXPECT_EQ(carried.dels.size(), 1u);
  // (at ?o ?to): ?o is variable 2, ?to variable 1.
  EXPECT_TRUE(carried.adds[0].args[0].is_var);
  EXPECT_EQ(carried.adds[0].args[0].index, 2);
  EXPECT_EQ(carried.adds[0].args[1].index, 1);
}

TEST(PddlParser, QuantifiersConstantsAndEquality) {
  const Domain d = parseDomainFile(kData + "adl/domain.pddl");
  EXPECT_EQ(d.constants, (std::vector<std::string>{"hall"}));
  const Formula& pre = d.actions[d.findAction("move")].precondition;
  ASSERT_EQ(pre.kind, Formula::Kind::And);
  ASSERT_EQ(pre.children.size(), 4u);
  EXPECT_EQ(pre.children[1].kind, Formula::Kind::Not);
  EXPECT_EQ(pre.children[1].children[0].kind, Formula::Kind::Equal);
  EXPECT_EQ(pre.children[2].kind, Formula::Kind::Or);
  const Formula& imply = pre.children[3];
  ASSERT_EQ(imply.kind, Formula::Kind::Imply);
  const Formula& exists = imply.children[1];
  ASSERT_EQ(exists.kind, Formula::Kind::Exists);
  EXPECT_EQ(exists.first_var, 2);
  const Formula& finish = d.actions[d.findAction("finish")].precondition;
  EXPECT_FALSE(finish.children[0].args[0].is_var);  // the constant hall
  EXPECT_EQ(finish.children[1].kind, Formula::Kind::Forall);
  const Problem p = parseProblemFile(kData + "adl/tour.pddl", d);
  EXPECT_EQ(p.objects[0], "hall");  // constants first
  EXPECT_EQ(p.objects.size(), 5u);
}

TEST(PddlParser, ActionCosts) {
  const Domain d = parseDomainFile(kData + "costs/domain.pddl");
  EXPECT_TRUE(d.requirements.action_costs);
  ASSERT_GE(d.total_cost, 0);
  const Action& drive = d.actions[d.findAction("drive")];
  EXPECT_TRUE(drive.cost.present);
  EXPECT_EQ(drive.cost.function, d.findFunction("length"));
  const Action& wait = d.actions[d.findAction("wait")];
  EXPECT_EQ(wait.cost.function, -1);
  EXPECT_EQ(wait.cost.constant, 100);
  const Problem p = parseProblemFile(kData + "costs/detour.pddl", d);
  EXPECT_TRUE(p.minimize_total_cost);
  EXPECT_EQ(p.init_functions.size(), 4u);  // total-cost's initial 0 is not a cost
}

TEST(PddlParser, CaseInsensitiveWithComments) {
  const Domain d = parseDomain(
      "; a comment\n(DEFINE (DOMAIN Tiny) ; more\n (:REQUIREMENTS :STRIPS)\n (:PREDICATES (P ?X))\n"
      " (:ACTION Flip :PARAMETERS (?X) :PRECONDITION (NOT (P ?X)) :EFFECT (P ?X)))\n",
      "tiny.pddl");
  EXPECT_EQ(d.name, "tiny");
  EXPECT_EQ(d.actions[0].name, "flip");
  const Problem p = parseProblem("(define (problem t) (:domain TINY) (:objects A) (:init) (:goal (p a)))", "t.pddl", d);
  EXPECT_EQ(p.objects, (std::vector<std::string>{"a"}));
  EXPECT_TRUE(p.init.empty());
}

struct Expectation {
  std::string file, domain, loc, message;
};

std::vector<Expectation> expectations() {
  std::ifstream in(kData + "malformed/EXPECTED.txt");
  std::vector<Expectation> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    std::stringstream s(line);
    for (std::string x; std::getline(s, x, '|');) f.push_back(x);
    if (f.size() == 4) out.push_back({f[0], f[1], f[2], f[3]});
  }
  return out;
}

TEST(PddlParser, EveryMalformedFileGivesItsErrorAtItsPlace) {
  const std::vector<Expectation> cases = expectations();
  ASSERT_GE(cases.size(), 30u);
  for (const Expectation& c : cases) {
    SCOPED_TRACE(c.file);
    const std::string path = kData + "malformed/" + c.file;
    try {
      if (c.domain == "-") {
        parseDomainFile(path);
      } else {
        const Domain d = parseDomainFile(kData + c.domain);
        parseProblemFile(path, d);
      }
      ADD_FAILURE() << c.file << " was accepted";
    } catch (const PddlError& e) {
      const std::string want = c.loc == "0" ? path + ": " : path + ":" + c.loc + ": ";
      EXPECT_EQ(std::string(e.what()).rfind(want, 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "one line";
      EXPECT_EQ(e.file(), path);
      if (c.loc != "0") {
        EXPECT_EQ(std::to_string(e.loc().line) + ":" + std::to_string(e.loc().column), c.loc);
      }
    }
  }
}

TEST(PddlParser, ErrorClassesInline) {
  auto error = [](const std::string& text) -> std::string {
    try {
      parseDomain(text, "x.pddl");
    } catch (const PddlError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(error("(define (domain d) (:types a - b b - a))"), "x.pddl:1:28: type 'a' is its own ancestor");
  EXPECT_EQ(error("(define (domain d) (:predicates (p)) (:predicates (q)))"),
            "x.pddl:1:38: section ':predicates' appears twice");
  EXPECT_EQ(error("(define (domain d) (:predicates (p)) (:action a :effect (p) :effect (p)))"),
            "x.pddl:1:61: ':effect' appears twice");
  EXPECT_EQ(error("(define (domain d) (:predicates (p)) (:action a :effect (assign (p) 1)))"),
            "x.pddl:1:58: unsupported: numeric effect 'assign'");
  EXPECT_EQ(error("(define (domain d)) x"), "x.pddl:1:21: unexpected text after the end of the definition");
  EXPECT_EQ(error("(define (domain d) (:types a) (:constants c - a) (:predicates (p ?x - a)) "
                  "(:action z :precondition (p c)))"),
            "accepted");
}

TEST(PddlParser, Plans) {
  const std::vector<PlanStep> plan = parsePlan("; header\n(Unstack c a)\n\n0: (put-down c) ; note\n(stack b c)\n", "p.ipc");
  ASSERT_EQ(plan.size(), 3u);
  EXPECT_EQ(plan[0].action, "unstack");
  EXPECT_EQ(plan[0].args, (std::vector<std::string>{"c", "a"}));
  EXPECT_EQ(plan[1].line, 4);
  EXPECT_EQ(planToIpc(plan, 3, true), "(unstack c a)\n(put-down c)\n(stack b c)\n; cost = 3 (unit cost)\n");
  auto error = [](const std::string& text) -> std::string {
    try {
      parsePlan(text, "p.ipc");
    } catch (const PddlError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(error("(a b)\n  stack a b\n"), "p.ipc:2:3: expected '(action args)'");
  EXPECT_EQ(error("(a b\n"), "p.ipc:1:1: unbalanced parentheses: this '(' is never closed");
  EXPECT_EQ(error("(a b) (c)\n"), "p.ipc:1:7: one action a line");
  EXPECT_EQ(error(" ()\n"), "p.ipc:1:2: empty plan step '()'");
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Damaged files (a character deleted, a parenthesis or a token inserted, seeded) never crash:
// they either parse, and then ground and plan with every plan validated, or give one PddlError
// whose location lies inside the file.
TEST(PddlParser, DamagedFilesGiveErrorsNotCrashes) {
  const std::string domain_text = slurp(kData + "briefcase/domain.pddl");
  const std::string problem_text = slurp(kData + "briefcase/office.pddl");
  const Domain domain = parseDomain(domain_text, "d.pddl");
  std::mt19937 rng(11);
  const std::vector<std::string> inserts = {"(", ")", " ?o ", " home ", " (not ", " - location ", " :effect ", " forall "};
  int errors = 0, parsed = 0;
  for (int i = 0; i < 240; ++i) {
    const bool damage_domain = i % 2 == 0;
    std::string text = damage_domain ? domain_text : problem_text;
    const std::size_t pos = std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(rng);
    if (rng() % 2) {
      text.erase(pos, 1);
    } else {
      text.insert(pos, inserts[rng() % inserts.size()]);
    }
    auto lines = [](const std::string& t) { return static_cast<int>(std::count(t.begin(), t.end(), '\n')) + 1; };
    try {
      const Domain d = damage_domain ? parseDomain(text, "d.pddl") : domain;
      const Problem p = parseProblem(damage_domain ? problem_text : text, "p.pddl", d);
      ++parsed;
      PddlPlannerOptions o;
      o.max_horizon = 5;
      o.deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      const PddlResult r = planPddl(d, p, o);
      if (r.status == PddlStatus::PlanFound) {
        const PlanCheck c = validatePlan(d, p, r.steps);
        EXPECT_TRUE(c.ok) << c.message << "\n" << text;
      }
    } catch (const PddlError& e) {
      ++errors;
      // A damaged domain that parses may still make the problem wrong (a predicate renamed).
      EXPECT_TRUE(e.file() == "p.pddl" || (damage_domain && e.file() == "d.pddl")) << e.what();
      const bool in_domain = e.file() == "d.pddl";
      EXPECT_GE(e.loc().line, 0);
      EXPECT_LE(e.loc().line, lines(in_domain ? text : damage_domain ? problem_text : text)) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    }
  }
  std::printf("[ info   ] %d damaged files rejected, %d parsed\n", errors, parsed);
  EXPECT_GT(errors, 60);
  EXPECT_GT(parsed, 12);
}

TEST(PddlParser, DeepNestingIsAnError) {
  const std::string text = "(define (domain d) (:predicates (p)) (:action a :precondition " + std::string(5000, '(');
  try {
    parseDomain(text, "deep.pddl");
    ADD_FAILURE() << "accepted";
  } catch (const PddlError& e) {
    EXPECT_NE(std::string(e.what()).find("nested deeper than"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace weave::encoder::pddl
