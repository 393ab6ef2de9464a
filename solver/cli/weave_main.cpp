// The weave program: check, solve and validate problems. Exit codes: exit_codes.h.
#include <CLI/CLI.hpp>
#include <console_bridge/console.h>
#include <exception>
#include <iostream>

#include "check_command.h"
#include "exit_codes.h"
#include "import_command.h"
#include "pddl_command.h"
#include "solve_command.h"

int main(int argc, char** argv) {
  using namespace weave::cli;
  // urdfdom reports through console_bridge on stderr; weave reports each error once itself.
  console_bridge::noOutputHandler();

  CLI::App app{"weave: integrated task and motion planning"};
  app.set_version_flag("--version", std::string("weave ") + WEAVE_VERSION);
  app.require_subcommand(1);
  bool quiet = false, verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print nothing but errors");
  app.add_flag("-v,--verbose", verbose, "Print more detail (solve: progress on stderr)");

  // XML scenes of the benchmark format (docs/import.md), for import, check, solve and validate.
  ImportCommandOptions scene;
  auto sceneOptions = [&scene](CLI::App* cmd) {
    cmd->add_option("--problem", scene.problem_pddl, "With an XML scene: its PDDL problem");
    cmd->add_option("--robot", scene.robot, "With an XML scene: the robot in place of the scene's (panda)");
    cmd->add_option("--domain", scene.domain, "With an XML scene: the PDDL domain (default: <domain name>.pddl next to the problem)");
    cmd->add_option("--grasps-per-template", scene.grasps_per_template, "With an XML scene: grasps about each template's free axis")
        ->check(CLI::Range(1, 360))
        ->capture_default_str();
    cmd->add_option("--mount-height", scene.mount_height_m,
                    "With an XML scene: a mobile base's arm this high (m) on its platform, 0 = on the floor")
        ->check(CLI::Range(0.0, 1.5))
        ->capture_default_str();
    cmd->add_flag("--strict", scene.strict, "With an XML scene: warnings (ignored input) are errors");
  };
  CLI::App* import_cmd = app.add_subcommand("import", "Convert a benchmark XML scene and its PDDL problem to a problem file");
  import_cmd->add_option("scene", scene.scene, "XML scene (Lagriffoul et al.'s benchmark format)")->required();
  import_cmd->add_option("pddl_problem", scene.problem_pddl, "Its PDDL problem")->required();
  import_cmd->add_option("-o,--output,--out", scene.out, "The problem file to write (YAML)")->required();
  import_cmd->add_option("--robot", scene.robot, "The robot in place of the scene's (panda)");
  import_cmd->add_option("--domain", scene.domain, "The PDDL domain (default: <domain name>.pddl next to the problem)");
  import_cmd->add_option("--grasps-per-template", scene.grasps_per_template, "Grasps about each template's free axis")
      ->check(CLI::Range(1, 360))
      ->capture_default_str();
  import_cmd->add_option("--mount-height", scene.mount_height_m, "A mobile base's arm this high (m) on its platform, 0 = on the floor")
      ->check(CLI::Range(0.0, 1.5))
      ->capture_default_str();
  import_cmd->add_flag("--strict", scene.strict, "Warnings (ignored input) are errors");

  CheckOptions check;
  CLI::App* check_cmd = app.add_subcommand("check", "Load and validate a problem file, print a summary");
  check_cmd->add_option("problem", check.problem_file, "Problem file (YAML or JSON)")->required();
  check_cmd->add_flag("--json", check.json, "Print the summary as JSON");
  sceneOptions(check_cmd);

  SolveCommandOptions solve;
  CLI::App* solve_cmd = app.add_subcommand("solve", "Find a plan, validate it, print it and write plan.json");
  solve_cmd->add_option("problem", solve.problem_file, "Problem file (YAML or JSON)")->required();
  solve_cmd->add_option("-o,--output,--out", solve.plan_out, "Write the plan to this file (JSON; with --pddl, IPC)");
  solve_cmd->add_option("--svg", solve.svg_out, "Write a top-down picture of the scene and the plan");
  solve_cmd->add_option("--seed", solve.seed, "Seed of every random choice")->capture_default_str();
  solve_cmd->add_option("--time-limit", solve.time_limit_s, "Seconds before giving up")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  solve_cmd->add_option("--max-horizon", solve.max_horizon, "Most steps (object moves) in a plan")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  solve_cmd->add_flag("--json", solve.json, "Print the outcome, plan and statistics as JSON");
  solve_cmd->add_flag("--no-smooth", solve.no_smooth, "Keep the planner's paths: no smoothing (motions are still timed)");
  CLI::Option* arm_shortcut =
      solve_cmd->add_flag("--arm-shortcut", solve.arm_shortcut,
                          "Only shortcut arms' motions against the replay (a few ms per motion, clearance not certified) "
                          "instead of smoothing them with Ipopt");
  // The default since arms go through Ipopt; kept so that scripts that ask for it still run.
  bool arm_ipopt_flag = false;
  solve_cmd->add_flag("--arm-ipopt", arm_ipopt_flag, "Smooth arms' motions with Ipopt (the default)")->excludes(arm_shortcut);
  solve_cmd->add_option("--smoothing-threads", solve.smoothing_threads,
                        "Threads smoothing motions at once, each with a scene of its own (the plan is the same for any number)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  solve_cmd->add_flag("--improve", solve.improve,
                      "After the first valid plan, search for cheaper plans of as many steps (at most 10 s, a quarter of the time limit)");
  PddlCommandOptions pddl;  // docs/pddl.md
  CLI::Option* pddl_opt = solve_cmd->add_option("--pddl", pddl.domain_file,
                                                "Plan a classical PDDL problem: this is the domain, the problem file the PDDL problem");
  solve_cmd->add_option("--dump-smt2", pddl.dump_smt2, "With --pddl: write the formula of the last horizon as SMT-LIB2")
      ->needs(pddl_opt);
  solve_cmd->add_flag("--parallel", pddl.parallel,
                      "Forall steps: with --pddl, the fewest parallel steps; with several robots, robots that do "
                      "not interfere act in one step (an error with one robot)");
  sceneOptions(solve_cmd);

  ValidateCommandOptions validate;
  CLI::App* validate_cmd = app.add_subcommand("validate", "Replay a plan on a problem and check every action");
  validate_cmd->add_option("problem", validate.problem_file, "Problem file")->required();
  validate_cmd->add_option("plan", validate.plan_file, "plan.json")->required();
  validate_cmd->add_option("--pddl", pddl.domain_file, "Validate an IPC plan of a PDDL problem: this is the domain");
  sceneOptions(validate_cmd);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help/version or the usage error
    return rc == 0 ? kOk : kBadInput;
  }
  const int verbosity = quiet ? 0 : (verbose ? 2 : 1);
  try {
    scene.verbosity = verbosity;
    ImportedScene imported;  // an XML scene given to check, solve or validate, as a temporary problem file
    if (*import_cmd) return runImport(scene, std::cout, std::cerr);
    if (*check_cmd) {
      check.verbosity = verbosity;
      if (const int rc = imported.prepare(check.problem_file, scene, std::cerr); rc != kOk) return rc;
      return runCheck(check, std::cout, std::cerr);
    }
    if (*solve_cmd) {
      solve.verbosity = verbosity;
      if (!pddl.domain_file.empty()) return runPddlSolve(solve, pddl, std::cout, std::cerr);
      if (const int rc = imported.prepare(solve.problem_file, scene, std::cerr); rc != kOk) return rc;
      solve.parallel = pddl.parallel;
      return runSolve(solve, std::cout, std::cerr);
    }
    if (*validate_cmd) {
      validate.verbosity = verbosity;
      if (!pddl.domain_file.empty()) return runPddlValidate(validate, pddl, std::cout, std::cerr);
      if (const int rc = imported.prepare(validate.problem_file, scene, std::cerr); rc != kOk) return rc;
      return runValidate(validate, std::cout, std::cerr);
    }
  } catch (const std::exception& e) {
    std::cerr << "weave: internal error: " << e.what() << "\n";
    return kInternalError;
  }
  return kInternalError;
}
