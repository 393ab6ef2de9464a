// Inverse kinematics for URDF robots (NLopt behind this interface): joint values that put a tool
// frame T, fixed on a link (X_LT), at a target pose X_WT in the world.
//
// The optimizer (NLopt LD_SLSQP, bounds = joint limits, analytic gradients from
// RobotModel::pointJacobian) minimizes |p_WT(q) - p_WT*|^2 + w^2 * e_R(q), where e_R compares the
// columns of the rotations (full orientation: sum over the three axes of |R(q) e_i - R* e_i|^2 =
// 4 (1 - cos angle); free about an axis a_T: only |R(q) a_T - R* a_T|^2; position only: 0).
// Attempt 0 starts from the seed configuration, the others from uniformly random joint values
// (std::mt19937 seeded with options.seed; planar bases near the target). Every attempt has an
// evaluation budget, so results repeat exactly; only a deadline can cut them short.
//
// A converged attempt is checked with the optional collision check; the first collision-free one
// is returned. Failure reasons are distinct: Unreachable (no attempt converged even without joint
// limits, or the target is beyond the chain's total length), JointLimits (it converges only with
// joints outside their limits), OnlyColliding (every solution found collides; the pairs of the
// first one are named), Timeout (the deadline passed before a solution). Except for the reach
// bound (checked with the default dofs of a fixed base), these are diagnoses from the attempts
// made, not proofs: a local optimizer can miss solutions that exist.
//
//   using namespace weave::geometry;
//   const ToolFrame tool{panda.linkIndex("panda_grasptarget"), Isometry3d::Identity()};
//   IkOptions options;
//   options.orientation = IkOrientation::FreeAxis;   // e.g. a cylinder grasped from the top
//   options.free_axis_T = Vector3d::UnitZ();
//   IkCollisionCheck check = sceneCollisionCheck(scene, robot_id);
//   IkResult r = solveIk(panda, tool, X_WT, panda.neutralConfiguration(), options, deadline,
//                        check);
//   if (r.status == IkStatus::Solved) use(r.q); else report(r.message);
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "weave/geometry/collision_scene.h"
#include "weave/geometry/pose.h"
#include "weave/geometry/robot_model.h"

namespace weave::geometry {

// A frame T fixed on a link: the link's pose times X_LT.
struct ToolFrame {
  int link = -1;
  Isometry3d X_LT = Isometry3d::Identity();
};

enum class IkOrientation {
  Full,      // the whole rotation of the target
  FreeAxis,  // any rotation about free_axis_T (symmetric grasps)
  None,      // position only
};

struct IkOptions {
  IkOrientation orientation = IkOrientation::Full;
  Vector3d free_axis_T = Vector3d::UnitZ();  // in the tool frame; unit length is not required
  double position_tolerance_m = 1e-4;
  double orientation_tolerance_rad = 1e-3;
  // Weight of the orientation error in the objective (meters per radian).
  double orientation_weight_m = 0.2;
  int attempts = 20;          // the seed, then random starts
  int max_evaluations = 300;  // objective evaluations per attempt
  std::uint32_t seed = 1;
  // The degrees of freedom IK may change; empty: every dof that moves the tool link (the
  // chain from the root, planar base dofs included). The others keep their seed values.
  std::vector<int> dofs;
  // Planar bases: random starts put the base within this distance of the target (x, y).
  double base_sampling_radius_m = 1.0;
};

enum class IkStatus { Solved, Unreachable, JointLimits, OnlyColliding, Timeout };

struct IkResult {
  IkStatus status = IkStatus::Unreachable;
  // Solved: the solution. OnlyColliding: the first colliding solution. Otherwise the attempt
  // that came closest (within limits).
  Eigen::VectorXd q;
  double position_error_m = 0.0;
  double orientation_error_rad = 0.0;   // about the constrained axes
  int attempts = 0;                     // attempts made
  int colliding_solutions = 0;          // converged attempts rejected for collisions
  std::vector<std::string> collisions;  // OnlyColliding: "a -- b" pairs of the first solution
  std::string message;                  // one line: what happened
};

// Colliding pairs at q as "a -- b" names; empty when collision-free.
using IkCollisionCheck = std::function<std::vector<std::string>(const Eigen::VectorXd& q)>;

// Solves for the tool frame's pose X_WT. `q_seed` has robot.numDofs() entries (its values of the
// dofs not solved for are kept). Throws GeometryError on misuse (bad sizes, link or dof index,
// non-finite target, a free axis of length 0, non-positive tolerances or budgets).
IkResult solveIk(const RobotModel& robot, const ToolFrame& tool, const Isometry3d& X_WT,
                 const Eigen::VectorXd& q_seed, const IkOptions& options,
                 std::chrono::steady_clock::time_point deadline,
                 const IkCollisionCheck& collision_check = nullptr);

// The pose of the tool frame at q.
Isometry3d toolPose(const RobotModel& robot, const ToolFrame& tool, const Eigen::VectorXd& q);

// The grasp tool frame of an arm: the first link named "*_grasptarget" (the Panda's
// panda_grasptarget), else the last link; identity offset.
ToolFrame graspToolFrame(const RobotModel& robot);
// The link that holds grasped objects: the tool link's parent (the hand), or the tool link
// itself when it is the root.
int handLinkOf(const RobotModel& robot);

// The dofs that move `link`: those of the joints between the root and it (mimic joints count
// for the dof they follow), planar base dofs included, in increasing order.
std::vector<int> chainDofs(const RobotModel& robot, int link);

// Link pairs of a gripper whose fingers are coupled: two links whose joints have the same parent
// link, where one mimics the other's dof (the Panda's two fingers). Their relative motion is a
// single coupled dof along the closing axis and their pads meet by design when the gripper is
// closed (the Panda's finger meshes then overlap by 0.26 mm), so such pairs can never collide
// in a way the hardware allows and are not checked.
std::vector<std::pair<int, int>> coupledFingerPairs(const RobotModel& robot);
// Allows coupledFingerPairs() of `robot` in the scene.
void allowCoupledFingers(CollisionScene& scene, RobotId robot);

// A collision check for solveIk on `scene`: sets the robot's configuration and reports the
// pairs that involve one of its links or an attached body (collisions among other bodies, such
// as objects resting on a table, do not count). Allows the coupled finger pairs.
// The scene must outlive the check; the robot's configuration in it is left at the last q.
IkCollisionCheck sceneCollisionCheck(CollisionScene& scene, RobotId robot);

const char* toString(IkStatus status);

}  // namespace weave::geometry
