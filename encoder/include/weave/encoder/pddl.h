// PDDL domains and problems, lifted: the parser's output, shared by the grounder
// (pddl_ground.h), the SMT planner (pddl_planner.h) and the independent plan validator
// (pddl_validate.h). docs/pddl.md lists the supported subset.
//
//   weave::encoder::pddl::Domain d = pddl::parseDomainFile("blocks.pddl");     // throws PddlError
//   weave::encoder::pddl::Problem p = pddl::parseProblemFile("sussman.pddl", d);
//   for (const pddl::Action& a : d.actions) std::cout << a.name << "\n";
//
// Names are lower-cased (PDDL is case-insensitive). Objects are indices into Problem::objects;
// the domain's constants come first, in declaration order, so a constant's index is the same in
// the domain and in every problem. Every element keeps its source location, so that later
// stages (binding actions to weave's geometric predicates, issue 4 item 2) can report errors at
// the right place.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "weave/problem/sexpr.h"

namespace weave::encoder::pddl {

using Loc = sexpr::Pos;  // line and column, 1-based; line 0 when the element has no place in a file

// Bad input: what() is "file:line:column: message" (or "file: message" without a location).
class PddlError : public std::runtime_error {
 public:
  PddlError(const std::string& file, Loc loc, const std::string& message);
  const std::string& file() const { return file_; }
  Loc loc() const { return loc_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_;
  Loc loc_;
  std::string message_;
};

// Requirements that the parser understands (others are an error).
struct Requirements {
  bool strips = false, typing = false, negative_preconditions = false, disjunctive_preconditions = false,
       equality = false, existential_preconditions = false, universal_preconditions = false,
       conditional_effects = false, action_costs = false;
};

struct Type {
  std::string name;
  int parent = -1;  // index in Domain::types; -1 only for "object" (index 0)
  Loc loc;
};

struct Param {
  std::string name;  // with the leading '?'
  int type = 0;      // index in Domain::types
  Loc loc;
};

struct Predicate {
  std::string name;
  std::vector<Param> params;
  Loc loc;
};

// A numeric function of the :action-costs subset: total-cost, or static costs given in :init.
struct Function {
  std::string name;
  std::vector<Param> params;
  Loc loc;
};

// An argument: a variable (index into the enclosing scope: an action's parameters, then the
// variables of the quantifiers around it, outermost first) or an object.
struct Term {
  bool is_var = false;
  int index = 0;  // variable index or object index
  Loc loc;
};

struct Formula {
  enum class Kind { True, False, Atom, Equal, Not, And, Or, Imply, Exists, Forall };
  Kind kind = Kind::True;
  int predicate = -1;          // Atom
  std::vector<Term> args;      // Atom, Equal (two)
  std::vector<Formula> children;  // Not (1), And, Or, Imply (2), Exists/Forall (1: the body)
  std::vector<Param> vars;     // Exists/Forall; their indices start at `first_var`
  int first_var = 0;
  Loc loc;
};

struct Atom {
  int predicate = -1;
  std::vector<Term> args;
  Loc loc;
};

// (increase (total-cost) N) or (increase (total-cost) (f args)).
struct CostTerm {
  bool present = false;
  int constant = 0;
  int function = -1;  // -1: constant
  std::vector<Term> args;
  Loc loc;
};

// One conditional effect, after flattening (forall (?v..) (when C (and adds dels))). An
// unconditional effect has condition True and no variables.
struct Effect {
  std::vector<Param> vars;  // forall variables, indices from `first_var`
  int first_var = 0;
  Formula condition;
  std::vector<Atom> adds, dels;
  Loc loc;
};

struct Action {
  std::string name;
  std::vector<Param> params;
  Formula precondition;
  std::vector<Effect> effects;
  CostTerm cost;
  Loc loc;
};

struct Domain {
  std::string file;
  std::string name;
  Requirements requirements;
  std::vector<Type> types;  // types[0] is "object"
  std::vector<std::string> constants;
  std::vector<int> constant_types;
  std::vector<Loc> constant_locs;
  std::vector<Predicate> predicates;
  std::vector<Function> functions;
  int total_cost = -1;  // index of total-cost in functions, -1 if not declared
  std::vector<Action> actions;

  int findType(const std::string& name) const;
  int findPredicate(const std::string& name) const;
  int findFunction(const std::string& name) const;
  int findAction(const std::string& name) const;
  bool isSubtype(int type, int of) const;
};

struct FunctionValue {
  int function = -1;
  std::vector<int> args;  // objects
  long long value = 0;
};

struct GroundAtom {
  int predicate = -1;
  std::vector<int> args;  // objects
  bool operator==(const GroundAtom& o) const { return predicate == o.predicate && args == o.args; }
  bool operator<(const GroundAtom& o) const {
    return predicate != o.predicate ? predicate < o.predicate : args < o.args;
  }
};

struct Problem {
  std::string file;
  std::string name;
  std::string domain_name;
  std::vector<std::string> objects;  // constants of the domain first
  std::vector<int> object_types;
  std::vector<Loc> object_locs;
  std::vector<GroundAtom> init;
  std::vector<FunctionValue> init_functions;
  Formula goal;  // no free variables
  bool minimize_total_cost = false;

  int findObject(const std::string& name) const;
};

Domain parseDomain(const std::string& text, const std::string& file);
Problem parseProblem(const std::string& text, const std::string& file, const Domain& domain);
// Read the file (PddlError "file: cannot open ..." if it cannot be read) and parse it.
Domain parseDomainFile(const std::string& path);
Problem parseProblemFile(const std::string& path, const Domain& domain);

// "(pred a b)", for messages and plans.
std::string toString(const Domain& d, const Problem& p, const GroundAtom& a);

// A plan step in the IPC plan format: "(name arg ...)", names as in the files (lower case).
struct PlanStep {
  std::string action;
  std::vector<std::string> args;
  int line = 0;  // in the plan text, for messages
};

// Reads an IPC plan: one "(action args)" a line, ';' starts a comment, blank lines ignored.
// Throws PddlError naming `file`, the line and the column on anything else.
std::vector<PlanStep> parsePlan(const std::string& text, const std::string& file);
// One "(action args)" a line, then "; cost = C (...)" as IPC planners write it.
std::string planToIpc(const std::vector<PlanStep>& plan, long long cost, bool unit_cost);

}  // namespace weave::encoder::pddl
