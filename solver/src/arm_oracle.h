// Table-top problems for one fixed-base URDF arm, end to end (docs/arms.md): the arm placement
// graph (placement_graph/arm_graph.h), the refinement loop with ArmOracle, the plan's actions
// with joint-space paths, validation.
//
// ArmOracle plans every transit and transfer with JointMotionPlanner (OMPL RRTConnect, FCL) in
// a scene with the objects at the placements the candidate has them at; a transfer carries its
// object attached to the hand link. A failed motion comes back with the movable bodies that
// block it, as (object, placement) blockers. The joint paths it finds are kept (the refinement
// loop's answers hold planar paths only) and looked up with path().
// On a planar base, a motion between base stations backs out, tucks the arm and drives: in
// straight legs when they are free, else along a base path planned with OMPL over the base dofs
// (planDrive), unless the platform's exact free space proves that none exists (platformSpace).
// Every motion leaves and reaches an access configuration in a straight tool line of 5 cm
// (JointMotionPlanner::planStraightLine): carrying, straight up off the support (down onto it);
// empty-handed, backing out along the gripper's approach axis. OMPL plans between the ends of
// those lines. Placements rest rest_gap_m above their support, so a carried object never starts
// or ends touching it (no collision allowances are needed, in the planner or the validator).
//
//   ArmGraph graph = buildArmGraph(problem, options, deadline);
//   ArmOracle oracle(graph, JointPlannerOptions{});
//   LoopResult loop = runRefinementLoop(graph.task, oracle, loop_options, stats);
//   const std::vector<Eigen::VectorXd>* path = oracle.path(query);
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "weave/geometry/free_space.h"
#include "weave/geometry/joint_motion.h"
#include "weave/placement_graph/arm_graph.h"
#include "weave/problem/problem_scene.h"
#include "weave/solver/refinement_loop.h"
#include "weave/solver/solver.h"

namespace weave {

// Mobile base: before a base motion the base backs straight out this far from its station (the
// arm and what it holds leave the table's edge) and drives forward into the next one.
constexpr double kBackOff_m = 0.4;

class ArmOracle : public MotionOracle {
 public:
  ArmOracle(const placement_graph::ArmGraph& graph, const geometry::JointPlannerOptions& options);
  ~ArmOracle() override;

  MotionAnswer motion(const MotionQuery& query, Clock::time_point deadline) override;
  // The joint path of a motion this oracle found (start ... goal); null if it found none.
  const std::vector<Eigen::VectorXd>* path(const MotionQuery& query) const;

 private:
  using Key = std::tuple<int, int, int, int, std::vector<encoder::Placed>>;
  std::vector<geometry::BodyId> touchedAt(const Eigen::VectorXd& q, geometry::BodyId carried, bool& static_hit);
  geometry::JointResult checkRoute(const std::vector<Eigen::VectorXd>& via, geometry::BodyId carried, Clock::time_point deadline);
  // (object, grasp) carried, (-1, -1) empty-handed.
  using Held = std::pair<int, int>;
  geometry::JointResult mobileMotion(const Eigen::VectorXd& a, const Eigen::VectorXd& b, geometry::BodyId carried,
                                     Held held, Clock::time_point deadline);
  geometry::JointResult planDrive(const Eigen::VectorXd& from, const Eigen::VectorXd& to, Held held,
                                  Clock::time_point deadline);
  geometry::FreeSpace* platformSpace();
  const placement_graph::ArmGraph& g_;
  ProblemScene ps_;
  geometry::RobotId robot_ = -1;
  std::unique_ptr<geometry::JointMotionPlanner> planner_;
  std::map<Key, std::vector<Eigen::VectorXd>> paths_;
  std::uint32_t drives_planned_ = 0;  // planDrive calls so far: each seeds its planner anew
  // Drives (from, to, held) the planner found blocked by the static world alone: whatever
  // objects are present, asked again they fail at once (an empty-handed drive between two
  // stations recurs for every pair of configurations at them).
  std::set<std::tuple<std::vector<double>, std::vector<double>, Held>> static_blocked_drives_;
  std::unique_ptr<geometry::FreeSpace> platform_space_;  // built at the first planned drive
  bool platform_space_built_ = false;
};

// solve() for problems where placement_graph::isArmProblem() holds.
SolveResult solveArm(const Problem& problem, const SolverOptions& options);

}  // namespace weave
