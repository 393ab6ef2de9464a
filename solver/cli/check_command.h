// `weave check FILE`: load and validate a problem and summarize it.
#pragma once

#include <iosfwd>
#include <string>

namespace weave::cli {

struct CheckOptions {
  std::string problem_file;
  bool json = false;
  int verbosity = 1;  // 0 quiet, 1 normal, 2 verbose
};

// Writes the summary to out and errors to err; returns an exit code.
int runCheck(const CheckOptions& options, std::ostream& out, std::ostream& err);

}  // namespace weave::cli
