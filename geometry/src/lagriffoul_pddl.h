// The PDDL dialect of the benchmark scenes (docs/import.md): a domain whose predicates carry
// `:discrete` / `:kinematic (...)` annotations and use types it never declares, and problems in
// plain STRIPS. weave's PDDL parser (encoder/pddl.h) is strict PDDL and lives above this layer,
// so the importer reads the dialect itself: s-expressions with locations (with the reader that
// weave's parser uses too, weave/problem/sexpr.h), the problem's objects, init and goal, and a
// check that the domain is the suite's pick/putdown domain.
#pragma once

#include <string>
#include <vector>

#include "weave/problem/problem.h"

namespace weave::lagriffoul {

struct PddlObject {
  std::string name, type;
  SourceLocation where;
};

struct PddlFact {
  std::string predicate;
  std::vector<std::string> args;
  std::vector<SourceLocation> arg_where;
  SourceLocation where;
};

struct PddlTask {
  std::string problem_file, domain_file;
  std::string name, domain_name;
  std::vector<PddlObject> objects;
  std::vector<PddlFact> init, goal;  // goal: the conjuncts of (and ...), or the single atom

  const PddlObject* findObject(const std::string& name) const;
};

// Reads the problem, finds the domain (domain_file, or "<domain name>.pddl" next to the problem)
// and checks it. Every fact's predicate is one of the domain's with its arity, every argument a
// declared object of the predicate's type. Throws ProblemError naming file:line:column.
PddlTask readPddlTask(const std::string& problem_file, const std::string& domain_file);

}  // namespace weave::lagriffoul
