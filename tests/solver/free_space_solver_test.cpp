// Exact free space in the placement graph and the solver: blocked motions decided without motion
// planning, blockers named exactly (also two objects that close a gap only together),
// unreachable configurations pruned, foresighted intermediate placements.
#include <gtest/gtest.h>

#include <algorithm>

#include "../../solver/src/free_space_oracle.h"
#include "support/temp_dir_test.h"
#include "weave/placement_graph/placement_graph.h"
#include "weave/solver/solver.h"

namespace weave {
namespace {

using encoder::Placed;
using placement_graph::PlacementGraph;

const std::string kExamples = std::string(WEAVE_SOURCE_DIR) + "/examples/tidyup/";

// The first configuration of the graph right of x_min_m (in the container's room).
int configRightOf(const PlacementGraph& g, double x_min_m) {
  for (int c = 0; c < g.task.num_configs; ++c)
    if (g.configs[c].q.x() > x_min_m && g.configs[c].label.find("unreachable") == std::string::npos) return c;
  return -1;
}

MotionQuery transitWithAllAtInitial(const PlacementGraph& g, int from, int to) {
  MotionQuery q;
  q.from = from;
  q.to = to;
  for (std::size_t o = 0; o < g.objects.size(); ++o) q.present.push_back({static_cast<int>(o), 0});
  return q;
}

std::vector<int> usedConfigs(const PlacementGraph& g) {
  std::vector<int> out;
  for (int c = 0; c < g.task.num_configs; ++c) out.push_back(c);
  return out;
}

TEST(FreeSpaceSolver, CubeInTheDoorwayIsTheExactBlockerWithoutMotionPlanning) {
  const Problem problem = loadProblem(kExamples + "scenario3.yaml");
  PlacementGraph g = placement_graph::buildPlacementGraph(problem, {});
  ASSERT_TRUE(g.free_space);
  const int right = configRightOf(g, 1.8);
  ASSERT_GE(right, 0);
  const std::optional<MotionAnswer> a = decideByFreeSpace(g, transitWithAllAtInitial(g, g.task.start_config, right), usedConfigs(g));
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->status, MotionAnswer::Status::Blocked);
  EXPECT_EQ(a->planner_calls, 0);
  // cube_a (object 0) stands in the doorway; cube_b and cube_c are not to blame.
  EXPECT_EQ(a->blockers, (std::vector<Placed>{{0, 0}}));
  EXPECT_NE(std::find(a->from_side.begin(), a->from_side.end(), g.task.start_config), a->from_side.end());
  EXPECT_NE(std::find(a->to_side.begin(), a->to_side.end(), right), a->to_side.end());
  for (int c : a->from_side) EXPECT_LT(g.configs[c].q.x(), 1.7);
  for (int c : a->to_side) EXPECT_GT(g.configs[c].q.x(), 1.7);
  // Without cube_a the doorway is open: the exact test does not decide, OMPL plans the path.
  MotionQuery open = transitWithAllAtInitial(g, g.task.start_config, right);
  open.present.erase(open.present.begin());
  EXPECT_FALSE(decideByFreeSpace(g, open, usedConfigs(g)).has_value());
}

class FreeSpaceSolverFiles : public testing::TempDirTest {};

// A wall at x = 1.7 with a 0.6 m doorway (y in [1.6, 2.2]); two cubes in it leave 0.44 m each
// alone (the 0.3 m robot passes) and 0.28 m together (it does not).
const char* kTwoCubesDoorway = R"(weave: 1
name: two-cubes-doorway
world:
  floor: {min: [0.0, 0.0], max: [2.5, 2.5]}
  obstacles:
    - {name: wall_low, shape: {box: [0.1, 1.6, 0.6]}, pose: [1.7, 0.8, 0.3, 0, 0, 0]}
    - {name: wall_high, shape: {box: [0.1, 0.3, 0.6]}, pose: [1.7, 2.35, 0.3, 0, 0, 0]}
containers:
  - {name: red_container, pose: [2.2, 0.4, 0.0], size: [0.4, 0.4, 0.15], accepts: [cube]}
objects:
  - {name: cube_a, class: cube, shape: {box: [0.12, 0.12, 0.12]}, pose: [1.7, 1.70, 0.0], hands: 2}
  - {name: cube_b, class: cube, shape: {box: [0.12, 0.12, 0.12]}, pose: [1.7, 2.10, 0.0], hands: 2}
robots:
  - {name: nao, footprint: {radius: 0.15}, height: 0.58, hands: 2, start: [0.5, 0.5, 0.0]}
goals:
  - {object: cube_a, in: red_container}
  - {object: cube_b, in: red_container}
)";

TEST_F(FreeSpaceSolverFiles, TwoCubesCloseTheDoorwayOnlyTogether) {
  const Problem problem = loadProblem(write("two.yaml", kTwoCubesDoorway));
  PlacementGraph g = placement_graph::buildPlacementGraph(problem, {});
  const int right = configRightOf(g, 1.8);
  ASSERT_GE(right, 0);
  const std::optional<MotionAnswer> both = decideByFreeSpace(g, transitWithAllAtInitial(g, g.task.start_config, right), usedConfigs(g));
  ASSERT_TRUE(both.has_value());
  EXPECT_EQ(both->blockers, (std::vector<Placed>{{0, 0}, {1, 0}}));
  for (int o = 0; o < 2; ++o) {
    MotionQuery alone;
    alone.from = g.task.start_config;
    alone.to = right;
    alone.present = {{o, 0}};
    EXPECT_FALSE(decideByFreeSpace(g, alone, usedConfigs(g)).has_value()) << "object " << o;
  }
  // The solver moves one of them first and finds a plan (validated inside solve()). The same
  // search without the exact free space sends the failed transits through the doorway to OMPL.
  SolverOptions with;
  with.time_limit_s = 30;
  SolverOptions without = with;
  without.graph.free_space = false;
  const SolveResult a = solve(problem, with), b = solve(problem, without);
  ASSERT_EQ(a.status, SolveStatus::PlanFound) << a.reason;
  ASSERT_EQ(b.status, SolveStatus::PlanFound) << b.reason;
  EXPECT_LT(a.plan.stats.motion_planner_calls, b.plan.stats.motion_planner_calls);
}

TEST(FreeSpaceSolver, ClosedRoomIsPrunedWithoutMotionPlanning) {
  const Problem problem = loadProblem(kExamples + "unreachable_container.yaml");
  const PlacementGraph g = placement_graph::buildPlacementGraph(problem, {});
  EXPECT_GT(g.configs_pruned_by_free_space, 0);
  EXPECT_FALSE(g.infeasible_reason.empty());
}

TEST(FreeSpaceSolver, ForesightedIntermediatesAvoidTheDoorway) {
  const Problem problem = loadProblem(kExamples + "scenario3.yaml");
  const PlacementGraph g = placement_graph::buildPlacementGraph(problem, {});
  ASSERT_FALSE(g.traffic.empty());
  EXPECT_GT(g.traffic.paths, 0);
  // Every path between the two rooms crosses the doorway; a corner is crossed less.
  const double doorway = g.traffic.costAt({1.7, 1.8}, 0.05), corner = g.traffic.costAt({0.05, 2.45}, 0.05);
  EXPECT_GT(doorway, corner);
  int intermediates = 0;
  for (std::size_t o = 0; o < g.objects.size(); ++o)
    for (std::size_t p = 0; p < g.objects[o].placements.size(); ++p) {
      const auto& pl = g.objects[o].placements[p];
      if (pl.label != "intermediate") continue;
      ++intermediates;
      EXPECT_GT((pl.X_WO.translation().head<2>() - Eigen::Vector2d(1.7, 1.8)).norm(), 0.25) << g.placementName(o, p);
      EXPECT_LE(g.objects[o].placement_traffic[p], doorway) << g.placementName(o, p);
    }
  EXPECT_GT(intermediates, 0);
  // Their accesses pay for the traffic they stand in.
  for (const encoder::Access& acc : g.task.accesses) {
    if (g.objects[acc.object].placements[acc.placement].label != "intermediate") continue;
    EXPECT_DOUBLE_EQ(acc.cost, 1.0 + 2.0 * g.objects[acc.object].placement_traffic[acc.placement]);
  }
}

}  // namespace
}  // namespace weave
