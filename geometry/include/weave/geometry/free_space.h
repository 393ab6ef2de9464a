// Exact free space of the floor for a planar robot (CGAL behind this interface, plain Eigen here).
//
// The free space of a reference point (the robot base origin) is the floor, shrunk so that the
// robot stays on it, minus the Minkowski sums of every obstacle with the reflected robot. It is
// computed with exact predicates and constructions (CGAL Epeck polygon sets), split into
// connected components, and configurations are located in it. Queries: are two configurations
// connected with these movable bodies present; which single movables disconnect them (the
// blockers); which subset of the present ones still does (an explanation); does a movable split a
// component. Every free space computed is cached by its set of present movables.
//
// Shapes are RoundedPolygons: a convex core (a point, a segment or a convex polygon) grown by a
// disk, which represents boxes, prisms (split into convex pieces), cylinders and spheres exactly.
// Disks become polygons only at the Minkowski sum, inward or outward as the bound asks.
//
// Soundness (docs/free-space.md):
// - Bound::Inner approximates the robot and the obstacles from inside (inscribed disk polygons,
//   the robot at each orientation slice shrunk by the most its points move within the slice,
//   meshes dropped). Its free space is a SUPERSET of the true one: "disconnected" or "in collision"
//   is a proof that no collision-free path (with positive clearance) exists.
// - Bound::Outer approximates both from outside (circumscribed disk polygons, the hull swept by
//   the robot over each orientation slice, an extra clearance). Its free space is a SUBSET:
//   "connected" proves a path exists: rotate in place inside a slice, translate, and change slice
//   where both slices' free spaces overlap.
// For a robot whose parts are all disks centred on the base origin there is one slice and the
// two bounds differ only by the polygonization of disks (disk_segments).
// A config q = (x, y, theta) lies in the slice whose orientation interval holds theta. Slices
// join where their components' interiors overlap.
//
//   using namespace weave::geometry;
//   FreeSpace fs({0, 0}, {4, 4}, walls, robotParts(footprint), FreeSpace::Bound::Inner, {});
//   int box = fs.addMovable("box@p0", floorProjection(Box{{.3, .3, .3}}, X_WO, FreeSpace::Bound::Inner));
//   if (fs.connectivity(q1, q2, {box}) == Connectivity::Disconnected) ...  // proven blocked
//   std::vector<int> why = fs.explainDisconnection(q1, q2, {box, other});   // deletion-minimal
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "weave/geometry/pose.h"
#include "weave/geometry/robot_model.h"
#include "weave/geometry/shape.h"

namespace weave::geometry {

// The convex hull of core_m (one point, a segment, or any points) grown by a disk of radius_m:
// {c + d : c in hull(core_m), |d| <= radius_m}. In the frame of its owner (world for obstacles,
// the base frame for robot parts).
struct RoundedPolygon {
  std::vector<Vector2d> core_m;
  double radius_m = 0.0;
};

enum class Connectivity {
  Connected,     // same component (Inner: maybe a path; Outer: a path exists)
  Disconnected,  // different components (Inner: proven, no path exists)
  StartBlocked,  // the start is not in the free space (Inner: it certainly collides)
  GoalBlocked,   // the goal is not in the free space
};
const char* toString(Connectivity c);

enum class FreeSpaceBound { Inner, Outer };

struct FreeSpaceOptions {
  int disk_segments = 16;        // polygon standing in for each disk (inscribed or circumscribed)
  int orientation_slices = 16;   // for robots that are not disks about the base origin (>= 4)
  double clearance_m = 0.0;      // Outer: the robot grown by this much (the planner's margin)
  // Components smaller than this do not count as the pieces of a split.
  double min_component_area_m2 = 1e-4;
};

struct FreeSpaceStats {
  int free_space_computations = 0;  // free spaces computed (one per new set of movables)
  int cache_hits = 0;
  int queries = 0;
  double compute_time_s = 0.0;
};

class FreeSpace {
 public:
  using Bound = FreeSpaceBound;

  // `floor_min_m`/`floor_max_m`: the floor rectangle the robot must stay inside. `obstacles` in
  // world x, y; `robot` parts in the base frame. Throws GeometryError for malformed shapes (empty
  // cores, negative radii, non-finite coordinates) and for orientation_slices < 4.
  FreeSpace(const Vector2d& floor_min_m, const Vector2d& floor_max_m, const std::vector<RoundedPolygon>& obstacles,
            const std::vector<RoundedPolygon>& robot, Bound bound, FreeSpaceOptions options = {});
  ~FreeSpace();
  FreeSpace(const FreeSpace&) = delete;
  FreeSpace& operator=(const FreeSpace&) = delete;

  // A body that may be present or not in a query (an object at one placement). Returns its id.
  int addMovable(const std::string& name, const std::vector<RoundedPolygon>& parts_W);
  int numMovables() const;

  Bound bound() const;
  int numSlices() const;

  // The component holding q with `present` movables, -1 when q is not free. Component ids are
  // per set of present movables.
  int component(const Vector3d& q_xyt, const std::vector<int>& present);
  int numComponents(const std::vector<int>& present);
  // Free area of the slice that holds orientation theta (m^2).
  double freeArea(double theta_rad, const std::vector<int>& present);

  Connectivity connectivity(const Vector3d& q1_xyt, const Vector3d& q2_xyt, const std::vector<int>& present);
  bool connected(const Vector3d& q1_xyt, const Vector3d& q2_xyt, const std::vector<int>& present) {
    return connectivity(q1_xyt, q2_xyt, present) == Connectivity::Connected;
  }

  // The candidates each of which alone, added to `present`, disconnects q1 from q2 (while
  // they are connected with `present` only; otherwise empty). Stops at the deadline with the
  // candidates decided so far (`complete` false).
  struct BlockerResult {
    std::vector<int> blockers;
    bool complete = true;
  };
  BlockerResult singleBlockers(const Vector3d& q1_xyt, const Vector3d& q2_xyt, const std::vector<int>& present,
                               const std::vector<int>& candidates,
                               std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max());
  // For q1, q2 free and disconnected with `present`: a subset of present that still disconnects
  // them, from which no single movable can be dropped (deletion-minimal, deterministic order).
  // Empty when the static world alone disconnects them. Throws GeometryError when they are
  // connected or not free.
  std::vector<int> explainDisconnection(const Vector3d& q1_xyt, const Vector3d& q2_xyt, const std::vector<int>& present);

  // Does adding `movable` to `present` split a component (of area >= min_component_area_m2)
  // into two or more such components, in any slice?
  bool splits(int movable, const std::vector<int>& present);

  const FreeSpaceStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The floor projection of a shape posed at X_WG as rounded polygons, inside (Inner) or around
// (Outer) the true projection. Boxes and convex prisms are exact; non-convex prisms are split
// into triangles; upright cylinders and spheres are disks; a tilted cylinder is its axis segment
// grown by r (Outer) or r |cos tilt| (Inner); a mesh is the hull of its projected vertices (Outer)
// and nothing (Inner).
std::vector<RoundedPolygon> floorProjection(const Shape& shape, const Isometry3d& X_WG, FreeSpaceBound bound);
// The parts of a footprint robot in its base frame: a disk, or the polygon (split into convex
// pieces when it is not convex) plus its inscribed disk about the origin when the origin is inside.
std::vector<RoundedPolygon> robotParts(const Footprint& footprint);
// Parts posed by X_AB (x, y, yaw of a planar pose) into frame A.
std::vector<RoundedPolygon> transformed(const std::vector<RoundedPolygon>& parts, const Vector3d& X_AB_xyt);

}  // namespace weave::geometry
