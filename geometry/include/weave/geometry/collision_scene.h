// A scene of rigid bodies for collision and distance queries (FCL behind this interface).
//
// Bodies are static (obstacles, containers), movable (objects) or robot links. Robots are added
// from a RobotModel: one body per link with collision geometry, moved by setRobotConfiguration.
// A movable body can be attached to a robot link; it then keeps its pose relative to that link
// (X_LB) and moves with it until detached. Collision between two bodies is checked unless the
// pair is allowed: static-static pairs, a robot's disabled link pairs, an attached body and the
// link that holds it, and pairs named with allowCollision(). Disabled bodies take part in nothing.
// Queries keep caches (upright prisms per object, GJK's starting vertices per pair): one scene is
// not for concurrent use, even through const methods.
//
//   using namespace weave::geometry;
//   CollisionScene scene;
//   BodyId table = scene.addBody("table", BodyKind::Static, {{Box{{1, 1, 0.7}}, X_WT}});
//   BodyId cube = scene.addBody("cube", BodyKind::Movable, {{Box{{0.05, 0.05, 0.05}}}}, X_WC);
//   RobotId panda = scene.addRobot(model);
//   scene.setRobotConfiguration(panda, q);
//   for (const CollisionPair& c : scene.findCollisions()) report(scene.bodyName(c.a), ...);
//   scene.attach(cube, panda, model.linkIndex("panda_hand"));
//   DistanceResult d = scene.distance(cube, table);   // signed: negative when penetrating
#pragma once

#include <Eigen/Core>
#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "weave/geometry/pose.h"
#include "weave/geometry/robot_model.h"
#include "weave/geometry/shape.h"

namespace weave::geometry {

using BodyId = int;
using RobotId = int;

enum class BodyKind { Static, Movable, RobotLink };

struct CollisionPair {
  BodyId a, b;  // a < b
};

struct DistanceResult {
  // Signed distance in meters: > 0 separated, < 0 penetration depth (approximate for meshes).
  double distance_m = std::numeric_limits<double>::infinity();
  Vector3d p_W_a = Vector3d::Zero();  // witness point on body a, world frame
  Vector3d p_W_b = Vector3d::Zero();  // witness point on body b, world frame
  BodyId a = -1, b = -1;
};

// The convex hull of a triangle mesh's vertices, and the volumes that say how convex it is.
struct MeshHull {
  TriangleMesh hull;            // outward triangles over the hull's vertices only
  bool closed = false;          // the mesh (duplicate vertices merged) is a closed oriented surface
  double mesh_volume_m3 = 0.0;  // enclosed by the mesh; 0 when it is not closed
  double hull_volume_m3 = 0.0;
  // Open meshes only (0 otherwise): the largest distance from the hull's surface to the mesh,
  // sampled at each hull triangle's centroid and edge midpoints.
  double max_gap_m = 0.0;
};
// Throws GeometryError for an empty mesh or one whose vertices are all on a plane.
MeshHull convexHullOf(const TriangleMesh& mesh);

// Robot link meshes (addRobot) that are closed and whose hull adds at most this fraction to their
// volume, or open ones whose hull stays within kRobotHullMaxGap_m of them, are represented by
// their hull (solid, convex): a conservative, slightly larger link. The criterion only decides
// how conservative; a hull always contains the mesh.
inline constexpr double kRobotHullVolumeExcess = 0.10;
inline constexpr double kRobotHullMaxGap_m = 0.005;

// How distances treat robot link meshes that stay BVH surfaces (those whose hull would add too
// much, kRobotHullMaxGap_m): Exact measures the mesh; HullLowerBound measures its convex hull
// instead, which contains the mesh: where they are separated never more than the exact distance
// (up to GJK's tolerance, under a micrometre: a lower bound for certificates), negative wherever
// the mesh penetrates, continuous, and GJK on one convex piece instead of a BVH traversal (the
// Panda's link6: 1308 triangles). Collision queries always use the mesh.
enum class DistanceMode { Exact, HullLowerBound };

// The distance between a body swept from one pose to another, as the convex hull of each of its
// convex pieces at the two poses, and another body (at one pose, or swept too). Robot link
// meshes are measured by their hulls (DistanceMode::HullLowerBound). The witness points are
// split into their parts at each pose: p_a = weight_a[0] p_a_at[0] + weight_a[1] p_a_at[1]
// (the weights sum to 1; a part of weight 0 is zero), which the gradients with respect to each
// pose need.
struct SweptDistanceResult {
  bool convex = true;     // false: a pair of pieces is not convex (a mesh), nothing else is set
  bool separated = true;  // false: two swept hulls touch or overlap, distance_m is 0, no witnesses
  double distance_m = std::numeric_limits<double>::infinity();
  BodyId a = -1, b = -1;  // b: the nearest body (sweptMinDistance), -1 if none
  std::array<Vector3d, 2> p_a_at{Vector3d::Zero(), Vector3d::Zero()};
  std::array<Vector3d, 2> p_b_at{Vector3d::Zero(), Vector3d::Zero()};
  std::array<double, 2> weight_a{0.0, 0.0}, weight_b{0.0, 0.0};
};

class CollisionScene {
 public:
  CollisionScene();
  ~CollisionScene();
  CollisionScene(CollisionScene&&) noexcept;
  CollisionScene& operator=(CollisionScene&&) noexcept;
  CollisionScene(const CollisionScene&) = delete;
  CollisionScene& operator=(const CollisionScene&) = delete;

  BodyId addBody(const std::string& name, BodyKind kind, std::vector<Geometry> geometries,
                 const Isometry3d& X_WB = Isometry3d::Identity());
  // Adds one RobotLink body per link that has collision geometry, named "name/link" (name
  // defaults to the model's), placed at the model's neutral configuration. Nearly convex link
  // meshes become their convex hull (kRobotHullVolumeExcess).
  RobotId addRobot(const RobotModel& model, const std::string& name = "");

  int numBodies() const;
  const std::string& bodyName(BodyId body) const;
  BodyKind bodyKind(BodyId body) const;
  BodyId findBody(const std::string& name) const;  // -1 if none
  const Isometry3d& bodyPose(BodyId body) const;
  // Its pose were robot `robot`'s links at X_WL (world poses, RobotModel's link order): a link of
  // that robot at its link's pose, a body it holds with its link, any other body where it is.
  // What setRobotConfiguration would place it at, without moving anything.
  Isometry3d bodyPoseWith(BodyId body, RobotId robot, const std::vector<Isometry3d>& X_WL) const;
  Aabb bodyBounds(BodyId body) const;  // in the world, at the current pose
  Aabb bodyBounds(BodyId body, const Isometry3d& X_WB) const;  // at pose X_WB
  // The robot a RobotLink body belongs to (-1 otherwise) and its link index.
  RobotId robotOf(BodyId body) const;
  int linkOf(BodyId body) const;
  const std::vector<BodyId>& robotBodies(RobotId robot) const;
  const RobotModel& robotModel(RobotId robot) const;

  void setBodyPose(BodyId body, const Isometry3d& X_WB);  // not for robot links
  void setRobotConfiguration(RobotId robot, const Eigen::VectorXd& q);
  // Distance queries start GJK from the vertices that ended the last query of the same pair;
  // this forgets them, so that what follows does not depend on the queries before it (results
  // agree to GJK's tolerance either way, but a witness point may differ).
  void forgetDistanceWarmStarts();
  const Eigen::VectorXd& robotConfiguration(RobotId robot) const;
  // Pose of every link of the robot in the world at robotConfiguration (RobotModel's link order).
  const std::vector<Isometry3d>& robotLinkPoses(RobotId robot) const;
  void setEnabled(BodyId body, bool enabled);
  bool isEnabled(BodyId body) const;

  void attach(BodyId body, RobotId robot, int link);  // keeps the current X_WB
  void detach(BodyId body);
  bool isAttached(BodyId body) const;

  void allowCollision(BodyId a, BodyId b, bool allowed = true);
  bool isCollisionAllowed(BodyId a, BodyId b) const;

  // Every colliding pair that is not allowed, each once, sorted. At most max_pairs.
  std::vector<CollisionPair> findCollisions(size_t max_pairs = 1000) const;
  bool inCollision() const;
  // Pairs between `body` and any other enabled body, not allowed ones.
  std::vector<CollisionPair> findCollisions(BodyId body) const;
  bool inCollision(BodyId a, BodyId b) const;
  // Ignores whether the pair is allowed.
  DistanceResult distance(BodyId a, BodyId b, DistanceMode mode = DistanceMode::Exact) const;
  // Smallest signed distance from `body` to any other enabled body it may collide with, leaving
  // out the bodies in `skip` (sorted).
  DistanceResult minDistance(BodyId body, DistanceMode mode = DistanceMode::Exact,
                             const std::vector<BodyId>& skip = {}) const;
  // minDistance of `body` swept from pose X_WB0 to X_WB1 (its current pose does not matter)
  // against every other enabled body it may collide with at its current pose, but those in
  // `skip` (sorted). Witnesses and frames: world.
  SweptDistanceResult sweptMinDistance(BodyId body, const Isometry3d& X_WB0, const Isometry3d& X_WB1,
                                       const std::vector<BodyId>& skip = {}) const;
  // Bodies a and b, each swept between two poses given in one frame F (any: the answer's points
  // are in it), whatever their current poses; ignores whether the pair is allowed.
  SweptDistanceResult sweptDistance(BodyId a, const Isometry3d& X_FA0, const Isometry3d& X_FA1, BodyId b,
                                    const Isometry3d& X_FB0, const Isometry3d& X_FB1) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace weave::geometry
