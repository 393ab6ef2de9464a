// Exit codes of the weave program (README, "Exit codes"). Library code never exits; only main
// maps outcomes to these.
#pragma once

namespace weave::cli {

enum ExitCode : int {
  kOk = 0,             // input valid / plan found and validated
  kNoPlan = 1,         // no plan: proven infeasible or none up to the maximum horizon
  kBadInput = 2,       // malformed or inconsistent input
  kTimeLimit = 3,      // time limit reached before an answer
  kInternalError = 4,  // a bug or an unexpected failure inside weave
};

}  // namespace weave::cli
