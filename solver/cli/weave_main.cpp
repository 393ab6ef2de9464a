// The weave program: `weave check FILE` (and, as they land, solve / validate).
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "check_command.h"
#include "exit_codes.h"

int main(int argc, char** argv) {
  using namespace weave::cli;
  CLI::App app{"weave: integrated task and motion planning"};
  app.set_version_flag("--version", std::string("weave ") + WEAVE_VERSION);
  app.require_subcommand(1);
  bool quiet = false, verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print nothing but errors");
  app.add_flag("-v,--verbose", verbose, "Print more detail");

  CheckOptions check;
  CLI::App* check_cmd = app.add_subcommand("check", "Load and validate a problem file, print a summary");
  check_cmd->add_option("problem", check.problem_file, "Problem file (YAML or JSON)")->required();
  check_cmd->add_flag("--json", check.json, "Print the summary as JSON");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help/version or the usage error
    return rc == 0 ? kOk : kBadInput;
  }
  const int verbosity = quiet ? 0 : (verbose ? 2 : 1);
  try {
    if (*check_cmd) {
      check.verbosity = verbosity;
      return runCheck(check, std::cout, std::cerr);
    }
  } catch (const std::exception& e) {
    std::cerr << "weave: internal error: " << e.what() << "\n";
    return kInternalError;
  }
  return kInternalError;
}
