// The end-to-end Panda part of smoothing_bench (issue 7): solves table-top problems of
// examples/panda_table with smoothing on, as `weave solve` does, and prints one markdown row per
// problem with the columns of the tidy-up table where they make sense for arms (lengths in joint
// space, rad; "straight-free" judged for the smoothed part of a motion, between the straight tool
// moves at its ends that smoothing keeps).
//
//   const int failures = weave::bench::pandaExampleRows({"sussman", "hanoi4"}, 3, 60.0);
#pragma once

#include <string>
#include <vector>

#include "weave/solver/plan.h"

namespace weave::bench {

// What both tables report over the runs of a problem: per run the smoothing share, the total
// and the motions' smoothing times summed over the stage's own (threads); per motion how it ended
// and its times.
struct SmoothingTally {
  int motions = 0, smoothed = 0, shortcut = 0, kept = 0, closed_form = 0, longer = 0;
  std::vector<double> share, total, overlap;                   // per run
  std::vector<double> reduction, ms, iterations, ipopt_ms;     // per motion
  void addRun(const PlanStatistics& s);  // the run and each of its motions
};

double median(std::vector<double> v);

// The problems run when --panda-examples is "default".
std::vector<std::string> defaultPandaExamples();

// problems: names in examples/panda_table ("sussman") or paths to problem files (ending in .yaml
// or .json); seeds 1..seeds; time_limit_s per solve; arm_ipopt off as `weave solve --arm-shortcut`.
// Prints the table on stdout, then one line per run that did not end with a validated plan.
// Returns the number of such runs (a problem that fails to load counts once per seed).
int pandaExampleRows(const std::vector<std::string>& problems, int seeds, double time_limit_s, bool arm_ipopt = true);

}  // namespace weave::bench
