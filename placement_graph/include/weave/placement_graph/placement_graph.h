// The placement graph: the problem discretized into placements, grasps and robot base
// configurations, with the discrete task the encoder solves (indices into the arrays here) and
// the geometry needed to refine its plans (a planar motion planner that holds one body per
// object placement).
//
// For planar mobile manipulators (footprint robots):
// - placements of each object: its initial pose; spots on a grid inside every goal region or
//   container (shared by the objects that go there); intermediate placements sampled (seeded) on
//   free floor;
// - grasps: the four sides of the object; grasp k holds the object with its yaw at -k*pi/2 in the
//   base frame, in front of the robot at carry height (one grasp for objects that look the same
//   from every side);
// - accesses: for every placement and grasp, the base pose facing the object from that side at
//   the nearest distance within reach that is free of the static world;
// - pushes (clutter): shoving the object a fixed distance in one of four directions;
// - conflicts: overlapping placements of different objects, base configurations that collide
//   with a placement, and the volume a push sweeps.
// - free space (options.free_space): the exact free space of the floor for the robot's footprint
//   (geometry/free_space.h, inner bound: "disconnected" is a proof), one movable per placement.
//   It prunes unreachable configurations without motion planning and decides blocked motions.
// - foresighted intermediate placements (options.foresighted_placement): a traffic cost map is
//   learned by planning between sampled start and goal poses and counting how often each cell is
//   crossed; intermediates prefer low traffic, never split a component of free space, and their
//   traffic enters the cost of their accesses.
//
//   PlacementGraph g = buildPlacementGraph(problem, PlacementGraphOptions{});
//   const DiscreteTask& task = g.task;
//   geometry::PlanarMotionPlanner& planner = *g.planner;   // placement_body[o][p] are its bodies
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "weave/placement_graph/discrete_task.h"
#include "weave/geometry/free_space.h"
#include "weave/geometry/planar_motion.h"
#include "weave/problem/problem.h"

namespace weave::placement_graph {

struct PlacementGraphOptions {
  std::uint32_t seed = 1;
  int intermediate_per_object = 3;
  double approach_gap_m = 0.05;   // between the footprint and the object when picking
  double carry_gap_m = 0.02;      // between the footprint and a carried object
  double push_distance_m = 0.3;
  double spot_gap_m = 0.02;       // between neighbouring goal spots
  int max_spots_per_target = 24;
  geometry::PlanarPlannerOptions planner;
  // Exact free space (CGAL) for pruning and for deciding blocked motions.
  bool free_space = true;
  geometry::FreeSpaceOptions free_space_options;
  // Traffic cost map and free-space-preserving intermediate placements; false: uniform sampling.
  bool foresighted_placement = true;
  int traffic_paths = 24;          // planned between sampled start and goal poses
  double traffic_cell_m = 0.1;
  double traffic_weight_m = 2.0;   // access cost added per unit of traffic (fraction of paths)
  int intermediate_candidates = 24;  // sampled per object, the lowest-scoring ones are kept
  // Score of a candidate: its traffic plus this per meter from the object's initial placement.
  double intermediate_distance_weight = 0.1;
  // A placement splits free space when it leaves two pieces at least this large (m^2 of base
  // positions); smaller pockets do not count.
  double split_min_area_m2 = 0.01;
};

// How often paths between sampled poses cross each floor cell (a fraction of the paths).
struct TrafficMap {
  Vector2d origin_m = Vector2d::Zero();
  double cell_m = 0.1;
  int nx = 0, ny = 0;
  std::vector<double> traffic;  // row-major, ny rows of nx cells
  int paths = 0;
  bool empty() const { return traffic.empty(); }
  // The largest traffic of the cells within radius_m of p (0 outside the map).
  double costAt(const Vector2d& p_m, double radius_m) const;
};

struct PlacementInfo {
  Isometry3d X_WO = Isometry3d::Identity();
  std::string label;  // "initial", "in red_container", "intermediate", "pushed"
  int target = -1;    // index into problem.regions (>= 0) or -(1 + container index) (< -1); -1 none
};

struct GraspInfo {
  std::string name;                             // "side0" .. "side3"
  Isometry3d X_BO_carry = Isometry3d::Identity();  // object in the base frame while carried
  double relative_yaw_rad = 0.0;                // object yaw in the base frame
};

struct ConfigInfo {
  geometry::PlanarConfig q = geometry::PlanarConfig::Zero();
  std::string label;  // "start", "access cube2@p0 side1", "goal"
};

struct ObjectGraph {
  std::vector<PlacementInfo> placements;
  std::vector<GraspInfo> grasps;
  std::vector<int> placement_body;  // planner body of each placement
  std::vector<int> free_space_body;  // free-space movable of each placement (when free space is on)
  std::vector<double> placement_traffic;  // traffic cost of each placement (0 without the map)
  int carried_body = -1;            // planner body used while carried
  // Invariant under quarter turns about z (square box, cylinder, sphere): a single grasp
  // serves all four sides, and a placement's yaw is then defined modulo pi/2 (the object's
  // actual yaw is the base's plus the grasp's).
  bool symmetric = false;
};

struct PlacementGraph {
  const Problem* problem = nullptr;
  int robot = 0;  // index into problem->robots
  DiscreteTask task;
  std::vector<ConfigInfo> configs;    // like task.num_configs
  std::vector<ObjectGraph> objects;   // like problem->objects and task.objects
  std::unique_ptr<geometry::PlanarMotionPlanner> planner;
  // The free space of the empty-handed robot, inner bound (null when options.free_space is off).
  std::unique_ptr<geometry::FreeSpace> free_space;
  TrafficMap traffic;
  int configs_pruned_by_free_space = 0;  // unreachable configurations proven without planning
  // Why the task cannot have a plan, found while building (an object with no reachable goal
  // placement); empty when nothing is known.
  std::string infeasible_reason;
  // The deadline passed while building: the graph is incomplete and must not be solved.
  bool timed_out = false;

  int placementBody(const Placed& p) const { return objects[p.object].placement_body[p.placement]; }
  geometry::CarriedBody carried(int object, int grasp) const {
    return {objects[object].carried_body, objects[object].grasps[grasp].X_BO_carry};
  }
  std::string placementName(int object, int placement) const;
};

// Not a mobile-manipulation problem weave can discretize yet (URDF arms: issue 6).
class UnsupportedProblem : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

PlacementGraph buildPlacementGraph(const Problem& problem, const PlacementGraphOptions& options,
                                   geometry::Clock::time_point deadline = geometry::Clock::time_point::max());

}  // namespace weave::placement_graph
