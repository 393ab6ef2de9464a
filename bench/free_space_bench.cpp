// Reachability queries (issue 5): exact free space (CGAL, inner bound) against OMPL RRTConnect
// on the same motions. The worlds are the placement graphs of problem files (default: the tidy-up
// benchmark world with 20 objects, bench/tidyup_world.h): each query is a transit between two
// base configurations of the graph with every object at a placement (its initial one with
// probability 0.7, else a random one of its placements).
//
//   build/bench/free_space_bench [--queries 200] [--seed 1] [--problems a.yaml,b.yaml]
//
// Prints queries per second of each (CGAL cold: a new set of present objects is computed; warm:
// the same queries again, from the cache) and the table of answers. A CGAL "disconnected" is a
// proof, so "disconnected but OMPL found a path" must never occur (soundness column).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tidyup_world.h"
#include "weave/placement_graph/placement_graph.h"
#include "weave/problem/problem.h"

namespace {

using Clock = std::chrono::steady_clock;
using weave::geometry::Connectivity;
using weave::geometry::PlanarStatus;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Query {
  int from, to;
  std::vector<int> movables, bodies;  // free-space movables and planner bodies of the placements
};

}  // namespace

int main(int argc, char** argv) {
  int queries = 200;
  std::uint32_t seed = 1;
  std::string problems;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--queries") queries = std::atoi(argv[i + 1]);
    else if (a == "--seed") seed = static_cast<std::uint32_t>(std::atoi(argv[i + 1]));
    else if (a == "--problems") problems = argv[i + 1];
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  std::vector<std::pair<std::string, std::string>> runs;
  if (problems.empty()) {
    const std::filesystem::path path = std::filesystem::temp_directory_path() / "weave_free_space_bench_n20.yaml";
    std::ofstream(path) << weave::bench::tidyupWorld(20);
    runs.push_back({"tidyup n20", path.string()});
  } else {
    std::stringstream ps(problems);
    for (std::string f; std::getline(ps, f, ',');) runs.push_back({std::filesystem::path(f).stem().string(), f});
  }
  std::printf("| world | queries | CGAL cold q/s | CGAL warm q/s | OMPL q/s | OMPL solve() calls | both connected/found | "
              "both disconnected/blocked | CGAL connected, OMPL blocked | CGAL disconnected, OMPL found (unsound) | an end not free |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& [label, path] : runs) {
    const weave::Problem problem = weave::loadProblem(path);
    weave::placement_graph::PlacementGraphOptions options;
    options.seed = seed;
    options.planner.seed = seed;
    weave::placement_graph::PlacementGraph g = weave::placement_graph::buildPlacementGraph(problem, options);
    if (!g.free_space || g.timed_out) {
      std::cerr << path << ": no free space built\n";
      return 1;
    }
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> uc(0, g.task.num_configs - 1);
    std::uniform_real_distribution<double> u01(0, 1);
    std::vector<Query> qs;
    for (int i = 0; i < queries; ++i) {
      Query q{uc(rng), uc(rng), {}, {}};
      for (std::size_t o = 0; o < g.objects.size(); ++o) {
        const int n = static_cast<int>(g.objects[o].placements.size());
        const int p = u01(rng) < 0.7 ? 0 : std::uniform_int_distribution<int>(0, n - 1)(rng);
        q.movables.push_back(g.objects[o].free_space_body[p]);
        q.bodies.push_back(g.objects[o].placement_body[p]);
      }
      qs.push_back(q);
    }
    std::vector<Connectivity> cgal(qs.size());
    Clock::time_point t0 = Clock::now();
    for (std::size_t i = 0; i < qs.size(); ++i)
      cgal[i] = g.free_space->connectivity(g.configs[qs[i].from].q, g.configs[qs[i].to].q, qs[i].movables);
    const double cold_s = since(t0);
    t0 = Clock::now();
    for (std::size_t i = 0; i < qs.size(); ++i)
      g.free_space->connectivity(g.configs[qs[i].from].q, g.configs[qs[i].to].q, qs[i].movables);
    const double warm_s = since(t0);
    int solve_calls = 0, both_conn = 0, both_disc = 0, cgal_conn_ompl_blocked = 0, unsound = 0, not_free = 0;
    t0 = Clock::now();
    for (std::size_t i = 0; i < qs.size(); ++i) {
      weave::geometry::PlanarQuery pq;
      pq.start = g.configs[qs[i].from].q;
      pq.goal = g.configs[qs[i].to].q;
      pq.present = qs[i].bodies;
      const weave::geometry::PlanarResult r = g.planner->plan(pq, Clock::time_point::max());
      solve_calls += r.planner_calls;
      const bool found = r.status == PlanarStatus::Found;
      const bool ends_free = r.status != PlanarStatus::InvalidStart && r.status != PlanarStatus::InvalidGoal &&
                             cgal[i] != Connectivity::StartBlocked && cgal[i] != Connectivity::GoalBlocked;
      if (!ends_free) ++not_free;
      else if (cgal[i] == Connectivity::Connected) ++(found ? both_conn : cgal_conn_ompl_blocked);
      else ++(found ? unsound : both_disc);
    }
    const double ompl_s = since(t0);
    const double n = static_cast<double>(qs.size());
    std::printf("| %s | %d | %.0f | %.0f | %.0f | %d | %d | %d | %d | %d | %d |\n", label.c_str(), queries, n / cold_s,
                n / warm_s, n / ompl_s, solve_calls, both_conn, both_disc, cgal_conn_ompl_blocked, unsound, not_free);
    std::fflush(stdout);
  }
  return 0;
}
