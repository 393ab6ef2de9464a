// `weave solve FILE` and `weave validate FILE PLAN`.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

namespace weave::cli {

struct SolveCommandOptions {
  std::string problem_file;
  std::string plan_out;  // -o; empty: do not write
  std::string svg_out;   // --svg; empty: do not write
  std::uint32_t seed = 1;
  double time_limit_s = 60.0;
  int max_horizon = 40;
  bool json = false;  // print the result (plan and statistics) as JSON
  bool no_smooth = false;  // --no-smooth: keep the planner's paths (still timed)
  bool arm_shortcut = false;  // --arm-shortcut: arms only shortcut, not through Ipopt (SolverOptions::arm_ipopt off)
  int smoothing_threads = 2;  // --smoothing-threads (SolverOptions::smoothing_threads)
  bool improve = false;  // --improve: search for cheaper plans of as many steps (SolverOptions::improve_cost)
  bool parallel = false;  // --parallel: several robots may act in one step (EncoderOptions::parallel_robots)
  int verbosity = 1;
};

int runSolve(const SolveCommandOptions& options, std::ostream& out, std::ostream& err);

struct ValidateCommandOptions {
  std::string problem_file;
  std::string plan_file;
  int verbosity = 1;
};

int runValidate(const ValidateCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace weave::cli
