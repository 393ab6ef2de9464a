// Several robots (issue 4, item 7): forklift problems 1 and 2 (every examples/forklift/problem*.yaml)
// and the two-robot tidy-up, over seeds 1..N: median total time (solve, smoothing, scheduling),
// steps, actions, and the makespan of the parallel schedule against the sequential plan.
//
//   build/bench/multi_robot_bench [--seeds 5] [--time-limit 120] [--problems a.yaml,b.yaml]
//
// Prints one Markdown table row per problem. The schedule is recomputed once more on the solved
// plan (the same, it is deterministic) to time the scheduler alone. Where the time goes (medians):
// the placement graph, motion planning (its OMPL runs), candidates and learned constraints.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "weave/solver/schedule.h"
#include "weave/solver/solver.h"

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 5;
  double time_limit = 120.0;
  std::string problems;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--seeds") seeds = std::atoi(argv[i + 1]);
    else if (a == "--time-limit") time_limit = std::atof(argv[i + 1]);
    else if (a == "--problems") problems = argv[i + 1];
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  std::vector<std::string> files = split(problems);
  if (files.empty()) {
    const std::filesystem::path forklift = std::filesystem::path(WEAVE_SOURCE_DIR) / "examples" / "forklift";
    for (const auto& e : std::filesystem::directory_iterator(forklift)) {
      const std::string name = e.path().filename().string();
      if (e.path().extension() == ".yaml" && name.rfind("problem", 0) == 0) files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    files.push_back(std::string(WEAVE_SOURCE_DIR) + "/examples/tidyup/two_robots.yaml");
  }

  std::cout << "| problem | solved | total s | steps | actions | sequential s | makespan s | makespan / sequential | "
               "schedule s (checks) | graph s | motion s (runs) | candidates | learned |\n"
               "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& file : files) {
    weave::Problem problem;
    try {
      problem = weave::loadProblem(file);
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      continue;
    }
    std::vector<double> total, steps, actions, sequential, makespan, ratio, schedule_s, checks;
    std::vector<double> graph_s, motion_s, planner_runs, candidates, learned;
    int solved = 0;
    std::string failure;
    for (int seed = 1; seed <= seeds; ++seed) {
      weave::SolverOptions options;
      options.seed = static_cast<std::uint32_t>(seed);
      options.time_limit_s = time_limit;
      options.max_horizon = 12;
      weave::SolveResult r;
      try {
        r = weave::solve(problem, options);
      } catch (const std::exception& e) {
        failure = e.what();
        continue;
      }
      if (r.status != weave::SolveStatus::PlanFound) {
        failure = std::string(weave::toString(r.status)) + ": " + r.reason;
        continue;
      }
      ++solved;
      total.push_back(r.plan.stats.total_time_s);
      graph_s.push_back(r.plan.stats.graph_time_s);
      motion_s.push_back(r.plan.stats.motion_time_s);
      planner_runs.push_back(r.plan.stats.motion_planner_calls);
      candidates.push_back(r.plan.stats.candidates);
      learned.push_back(r.plan.stats.learned_constraints);
      steps.push_back(r.plan.stats.horizon);
      actions.push_back(static_cast<double>(r.plan.actions.size()));
      const weave::Schedule& s = r.plan.schedule;
      if (s.empty()) {
        failure = "no schedule";
        continue;
      }
      sequential.push_back(s.sequential_s);
      makespan.push_back(s.makespan_s);
      ratio.push_back(s.makespan_s / s.sequential_s);
      const weave::ScheduleResult again = weave::schedulePlan(problem, r.plan);
      schedule_s.push_back(again.time_s);
      checks.push_back(again.checks);
      std::cerr << problem.name << " seed " << seed << ": " << r.plan.stats.total_time_s << " s, " << r.plan.stats.horizon
                << " steps, makespan " << s.makespan_s << " s / sequential " << s.sequential_s << " s\n";
    }
    const std::string name = std::filesystem::path(file).parent_path().filename().string() + "/" +
                             std::filesystem::path(file).filename().string();
    std::cout << "| " << name << " | " << solved << "/" << seeds << " | " << fixed(median(total), 2) << " | "
              << fixed(median(steps), 0) << " | " << fixed(median(actions), 0) << " | " << fixed(median(sequential), 1)
              << " | " << fixed(median(makespan), 1) << " | " << fixed(median(ratio), 2) << " | "
              << fixed(median(schedule_s), 2) << " (" << fixed(median(checks), 0) << ") | " << fixed(median(graph_s), 2)
              << " | " << fixed(median(motion_s), 2) << " (" << fixed(median(planner_runs), 0) << ") | "
              << fixed(median(candidates), 0) << " | " << fixed(median(learned), 0) << " |\n";
    if (solved < seeds) std::cout << "<!-- " << name << ": last failure: " << failure << " -->\n";
    std::cout.flush();
  }
  return 0;
}
