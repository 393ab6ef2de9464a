// `weave solve --pddl DOMAIN PROBLEM` (symbolic-only planning, docs/pddl.md) and
// `weave validate --pddl DOMAIN PROBLEM PLAN` (the independent validator on an IPC plan).
#pragma once

#include <iosfwd>
#include <string>

#include "solve_command.h"

namespace weave::cli {

struct PddlCommandOptions {
  std::string domain_file;  // --pddl; empty: not in PDDL mode
  std::string dump_smt2;    // --dump-smt2; empty: do not write
  bool parallel = false;    // --parallel: the forall-step encoding
};

// Uses the problem file, -o/--out (the IPC plan), --time-limit, --max-horizon, --json and the
// verbosity of `solve`.
int runPddlSolve(const SolveCommandOptions& solve, const PddlCommandOptions& pddl, std::ostream& out,
                 std::ostream& err);
int runPddlValidate(const ValidateCommandOptions& validate, const PddlCommandOptions& pddl, std::ostream& out,
                    std::ostream& err);

}  // namespace weave::cli
