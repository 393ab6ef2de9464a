// The Panda table-top benchmark (issue 6): Sussman, blocks world 4-8, Towers of Hanoi 3-5,
// benchmark problem 2 and the stacks of different heights (mixed_heights_tower, _sussman;
// examples/panda_table), each over several seeds with a random variation of
// the initial geometry. Seed s moves every initial stack, and every rod with its peg region and
// the discs on it, by up to --jitter-m in x and y and turns it by up to --jitter-rad about its
// axis (uniform, std::mt19937 seeded with s and the problem's name); the solver runs with seed s.
// Prints per problem: success rate, median total time, SMT and motion-planning shares of the
// total, median graph time, median plan length (actions and moves), and the time limit.
//
//   build/bench/arm_bench [--seeds 10] [--time-limit 120] [--jitter-m 0.02] [--jitter-rad 0.05]
//                         [--problems sussman,hanoi4,path/to/other.yaml] [--levels] [--smooth]
// Motions are not smoothed unless --smooth (the search is measured here; smoothing_bench measures
// smoothing).
// --levels prints, for each problem, the (spot, level) cells of the arm graph with an access
// (IK-reachable pick or place), instead of solving.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "weave/placement_graph/arm_graph.h"
#include "weave/solver/solver.h"

namespace {

using weave::Isometry3d;
using weave::Problem;
using weave::Vector2d;
using weave::Vector3d;

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Moves the pose X_W by (dxy, dyaw) about the vertical axis through pivot.
Isometry3d moved(const Isometry3d& X_W, const Vector2d& pivot, const Vector2d& dxy, double dyaw) {
  const Eigen::AngleAxisd R(dyaw, Vector3d::UnitZ());
  Isometry3d out = X_W;
  const Vector3d c(pivot.x(), pivot.y(), 0);
  out.translation() = R * (X_W.translation() - c) + c + Vector3d(dxy.x(), dxy.y(), 0);
  out.linear() = R.toRotationMatrix() * X_W.linear();
  return out;
}

// The seeded variation of the initial geometry described at the top.
void jitter(Problem& p, std::uint32_t seed, double max_m, double max_rad) {
  std::seed_seq seq{seed, static_cast<std::uint32_t>(std::hash<std::string>{}(p.name))};
  std::mt19937 rng(seq);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Stacks: objects sharing an initial (x, y) within 1 cm; rods: obstacles no wider than 3 cm.
  std::vector<Vector2d> centers;
  for (const weave::Object& o : p.objects) {
    const Vector2d xy = o.X_WO_initial.translation().head<2>();
    if (std::none_of(centers.begin(), centers.end(), [&](const Vector2d& c) { return (c - xy).norm() < 0.01; })) centers.push_back(xy);
  }
  for (const weave::Obstacle& ob : p.obstacles) {
    const weave::geometry::Aabb b = weave::geometry::boundsOf(ob.shape, ob.X_WO);
    const Vector2d xy = ob.X_WO.translation().head<2>();
    if ((b.max_m - b.min_m).head<2>().maxCoeff() <= 0.03 &&
        std::none_of(centers.begin(), centers.end(), [&](const Vector2d& c) { return (c - xy).norm() < 0.01; }))
      centers.push_back(xy);
  }
  for (const Vector2d& c : centers) {
    const Vector2d d(max_m * u(rng), max_m * u(rng));
    const double yaw = max_rad * u(rng);
    for (weave::Object& o : p.objects)
      if ((o.X_WO_initial.translation().head<2>() - c).norm() < 0.01) o.X_WO_initial = moved(o.X_WO_initial, c, d, yaw);
    for (weave::Obstacle& ob : p.obstacles) {
      const weave::geometry::Aabb b = weave::geometry::boundsOf(ob.shape, ob.X_WO);
      if ((b.max_m - b.min_m).head<2>().maxCoeff() <= 0.03 && (ob.X_WO.translation().head<2>() - c).norm() < 0.01)
        ob.X_WO = moved(ob.X_WO, c, d, yaw);
    }
    // A peg region (small, around a rod) moves with its rod; the table's regions stay.
    for (weave::Region& r : p.regions) {
      Vector2d lo = Vector2d::Constant(1e9), hi = Vector2d::Constant(-1e9);
      for (const Vector2d& v : r.polygon_W_m) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      if ((hi - lo).maxCoeff() <= 0.1 && ((lo + hi) / 2 - c).norm() < 0.01)
        for (Vector2d& v : r.polygon_W_m) v += d;
    }
  }
}

struct Row {
  std::string name;
  std::vector<double> total, smt_share, mp_share, graph, actions, moves;
  int solved = 0, runs = 0;
  std::map<std::string, int> failures;
};

void printLevels(const std::string& name, const Problem& p) {
  const weave::placement_graph::ArmGraph g = weave::placement_graph::buildArmGraph(p, {});
  std::map<std::pair<int, int>, std::set<std::string>> cells;
  std::map<int, Vector2d> where;
  for (const auto& a : g.task.accesses) {
    const auto& pl = g.objects[a.object].placements[a.placement];
    cells[{pl.spot, pl.level}].insert(p.objects[a.object].name);
    where[pl.spot] = pl.X_WO.translation().head<2>();
  }
  std::printf("%s: %d levels, %d cells pruned (static collision), %zu accesses\n", name.c_str(), g.levels,
              g.pruned_placements, g.task.accesses.size());
  for (const auto& [spot, xy] : where) {
    std::printf("  spot %2d (%.3f, %.3f): levels with an access:", spot, xy.x(), xy.y());
    for (int k = 0; k < g.levels; ++k)
      if (cells.count({spot, k})) std::printf(" %d", k);
    std::printf("\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10;
  double time_limit_s = 120, jitter_m = 0.02, jitter_rad = 0.05;
  bool levels = false, smooth = false;
  std::vector<std::string> names = {"sussman", "blocks4", "blocks5", "blocks6", "blocks7", "blocks8",
                                    "hanoi3",  "hanoi4",  "hanoi5",  "problem2", "mixed_heights_tower",
                                    "mixed_heights_sussman"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--seeds") seeds = std::atoi(value().c_str());
    else if (a == "--time-limit") time_limit_s = std::atof(value().c_str());
    else if (a == "--jitter-m") jitter_m = std::atof(value().c_str());
    else if (a == "--jitter-rad") jitter_rad = std::atof(value().c_str());
    else if (a == "--levels") levels = true;
    else if (a == "--smooth") smooth = true;
    else if (a == "--problems") {
      names.clear();
      std::stringstream ss(value());
      for (std::string n; std::getline(ss, n, ',');) names.push_back(n);
    } else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  std::vector<Row> rows;
  for (const std::string& name : names) {
    const bool file = name.size() > 5 && name.compare(name.size() - 5, 5, ".yaml") == 0;
    const Problem base = weave::loadProblem(file ? name : WEAVE_SOURCE_DIR "/examples/panda_table/" + name + ".yaml");
    if (levels) {
      printLevels(name, base);
      continue;
    }
    Row row;
    row.name = name;
    for (int s = 1; s <= seeds; ++s) {
      Problem p = base;
      jitter(p, static_cast<std::uint32_t>(s), jitter_m, jitter_rad);
      weave::SolverOptions o;
      o.seed = static_cast<std::uint32_t>(s);
      o.time_limit_s = time_limit_s;
      o.smooth = smooth;
      ++row.runs;
      std::string outcome;
      try {
        const weave::SolveResult r = weave::solve(p, o);
        const weave::PlanStatistics& st = r.plan.stats;
        if (r.status == weave::SolveStatus::PlanFound) {
          const weave::ValidationResult v = weave::validatePlan(p, r.plan);
          if (!v.ok) {
            outcome = "invalid plan: " + v.message;
          } else {
            ++row.solved;
            row.total.push_back(st.total_time_s);
            row.smt_share.push_back(st.smt_time_s / st.total_time_s);
            row.mp_share.push_back(st.motion_time_s / st.total_time_s);
            row.graph.push_back(st.graph_time_s);
            row.actions.push_back(static_cast<double>(r.plan.actions.size()));
            row.moves.push_back(static_cast<double>(std::count_if(r.plan.actions.begin(), r.plan.actions.end(), [](const auto& a) {
              return a.type == weave::ActionType::Place;
            })));
            outcome = "ok";
          }
        } else {
          outcome = weave::toString(r.status);
        }
        std::fprintf(stderr, "%s seed %d: %s, %.2f s (SMT %.2f s, motion %.2f s, graph %.2f s, horizon %d)\n", name.c_str(), s,
                     outcome.c_str(), st.total_time_s, st.smt_time_s, st.motion_time_s, st.graph_time_s, st.horizon);
      } catch (const std::exception& e) {
        outcome = std::string("error: ") + e.what();
        std::fprintf(stderr, "%s seed %d: %s\n", name.c_str(), s, outcome.c_str());
      }
      if (outcome != "ok") ++row.failures[outcome.substr(0, 60)];
    }
    rows.push_back(row);
  }
  if (levels) return 0;
  std::printf("| problem | success | median total (s) | SMT share | motion share | median graph (s) | actions | moves |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows)
    std::printf("| %s | %d/%d | %.2f | %.0f %% | %.0f %% | %.2f | %.0f | %.0f |\n", r.name.c_str(), r.solved, r.runs, median(r.total),
                100 * median(r.smt_share), 100 * median(r.mp_share), median(r.graph), median(r.actions), median(r.moves));
  for (const Row& r : rows)
    for (const auto& [what, count] : r.failures) std::printf("%s: %d x %s\n", r.name.c_str(), count, what.c_str());
  return 0;
}
