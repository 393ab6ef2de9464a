// Replaying a plan on the problem's collision scene, step by step: where every robot is, what it
// holds and where every object lies before each action, and which conditional obstacles (a PDDL
// binding's doors) are present. The smoothing stage (smoothAndTimePlan) smooths each motion in
// the scene as it is before that motion; benchmarks check motions in the same scene.
//
//   PlanReplay replay(problem);
//   ProblemScene ps = buildScene(problem);
//   for (const PlanAction& a : plan.actions) {
//     replay.pose(problem, ps);   // the scene before action a
//     ...                        // check or smooth a's motion here
//     replay.apply(problem, a);
//   }
#pragma once

#include <Eigen/Core>
#include <vector>

#include "weave/problem/problem.h"
#include "weave/problem/problem_scene.h"
#include "weave/solver/plan.h"
#include "weave/solver/symbolic_binding.h"

namespace weave {

struct PlanReplay {
  std::vector<Eigen::VectorXd> q;  // per robot, full configuration
  std::vector<int> held;           // per robot: object index, or -1
  std::vector<Isometry3d> X_HO;    // per robot: held object in the holding frame (base or hand link)
  std::vector<Isometry3d> X_WO;    // per object, while no robot holds it
  // Facts of the PDDL binding, for obstacles that exist only while a fact is false (the door).
  SymbolicBinding binding;
  std::vector<bool> fluents;

  // Everything at the problem's start. A PDDL binding that fails leaves every conditional
  // obstacle present (solve() reports the binding's errors; the validator names what collides).
  explicit PlanReplay(const Problem& p);
  // The frame robot r holds objects in: an arm's hand link, a planar base's base.
  Isometry3d holdingFrame(const Problem& p, int r) const;
  // The effect of action a (its motion ends where its path does).
  void apply(const Problem& p, const PlanAction& a);
  // Puts every robot at its configuration and every object where it is (held ones with their
  // holder) in the scene, and enables the conditional obstacles present now.
  void pose(const Problem& p, ProblemScene& ps) const;
};

// A URDF robot (fixed or on a planar base): its motions are joint paths over the full q.
bool isArmRobot(const Robot& robot);

// The number of segments at the start of `path` that are a straight move of link `link` with its
// orientation fixed (0 when the path does not start with one; a line needs two segments): the
// straight tool moves leaving and reaching an access configuration, which smoothing keeps.
// Tolerances: the orientation to 5e-3 rad, the line to 0.5 mm (IK holds 1e-3 rad and 0.1 mm).
int straightToolSegments(const geometry::RobotModel& m, int link, const std::vector<Eigen::VectorXd>& path);

}  // namespace weave
