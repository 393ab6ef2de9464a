// Tidy-up scaling benchmark (issue 3): for N = 1..max_n objects, the median over several seeds of
// total time, SMT time, motion-planning time, plan length and learned constraints, for the
// default encoding and for the encoding without counting bounds.
//
//   build/bench/tidyup_bench [--min-n 1] [--max-n 20] [--seeds 5] [--time-limit 60]
//                            [--variants default,nocount] [--problems a.yaml,b.yaml]
// With --problems, the given problem files are solved instead of the generated world.
// A variant is a name made of switches: "nocount" (no counting bounds), "nofs" (no exact free
// space: every motion goes to OMPL), "random" (uniform intermediate placements instead of
// foresighted ones), "nosmooth" (the planner's paths, timed but not smoothed); "default" has none,
// e.g. --variants default,nofs,random.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "tidyup_world.h"
#include "weave/solver/solver.h"

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Row {
  std::vector<double> total, smt, mp, actions, steps, learned, candidates, planner_calls, cost;
  int solved = 0, runs = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int max_n = 20, seeds = 5, min_n = 1;
  double time_limit = 60.0;
  std::string variants = "default,nocount";
  std::string problems;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--max-n") max_n = std::atoi(argv[i + 1]);
    else if (a == "--min-n") min_n = std::atoi(argv[i + 1]);
    else if (a == "--seeds") seeds = std::atoi(argv[i + 1]);
    else if (a == "--time-limit") time_limit = std::atof(argv[i + 1]);
    else if (a == "--variants") variants = argv[i + 1];
    else if (a == "--problems") problems = argv[i + 1];
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "weave_tidyup_bench";
  std::filesystem::create_directories(dir);
  std::printf("| variant | problem | solved | total s | SMT s | motion s | steps | actions | learned | candidates | OMPL calls | plan cost |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::stringstream vs(variants);
  std::vector<std::string> names;
  for (std::string v; std::getline(vs, v, ',');) names.push_back(v);
  std::vector<std::pair<std::string, std::string>> runs;  // label, file
  if (!problems.empty()) {
    std::stringstream ps(problems);
    for (std::string f; std::getline(ps, f, ',');) runs.push_back({std::filesystem::path(f).stem().string(), f});
  } else {
    for (int n = min_n; n <= max_n; ++n) {
      const std::string path = (dir / ("tidyup_n" + std::to_string(n) + ".yaml")).string();
      std::ofstream(path) << weave::bench::tidyupWorld(n);
      runs.push_back({std::to_string(n), path});
    }
  }
  for (const auto& [label, path] : runs) {
    const weave::Problem problem = weave::loadProblem(path);
    const int n = static_cast<int>(problem.objects.size());
    for (const std::string& variant : names) {
      Row row;
      for (int seed = 1; seed <= seeds; ++seed) {
        weave::SolverOptions options;
        options.seed = static_cast<std::uint32_t>(seed);
        options.time_limit_s = time_limit;
        options.max_horizon = 3 * n + 4;
        auto has = [&](const char* sw) { return variant.find(sw) != std::string::npos; };
        options.encoder.counting_bounds = !has("nocount");
        options.graph.free_space = !has("nofs");
        options.graph.foresighted_placement = !has("random");
        options.smooth = !has("nosmooth");
        weave::SolveResult r;
        try {
          r = weave::solve(problem, options);
        } catch (const std::exception& e) {  // an internal error is a failed run, not the end of the benchmark
          std::cerr << label << " " << variant << " seed " << seed << ": internal error: " << e.what() << "\n";
          ++row.runs;
          continue;
        }
        const weave::PlanStatistics& s = r.plan.stats;
        ++row.runs;
        row.total.push_back(s.total_time_s);
        row.smt.push_back(s.smt_time_s);
        row.mp.push_back(s.motion_time_s);
        row.learned.push_back(s.learned_constraints);
        row.candidates.push_back(s.candidates);
        row.planner_calls.push_back(s.motion_planner_calls);
        if (r.status == weave::SolveStatus::PlanFound) {
          ++row.solved;
          row.steps.push_back(s.horizon);
          row.actions.push_back(static_cast<double>(r.plan.actions.size()));
          row.cost.push_back(r.plan.cost);
        }
      }
      std::printf("| %s | %s | %d/%d | %.3f | %.3f | %.3f | %.0f | %.0f | %.0f | %.0f | %.0f | %.2f |\n", variant.c_str(),
                  label.c_str(), row.solved, row.runs, median(row.total), median(row.smt), median(row.mp),
                  median(row.steps), median(row.actions), median(row.learned), median(row.candidates),
                  median(row.planner_calls), median(row.cost));
      std::fflush(stdout);
    }
  }
  return 0;
}
