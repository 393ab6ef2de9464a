// The problem description weave solves: a world with static obstacles, regions and containers,
// movable objects, robots, and goals. Format v1 is documented in docs/problem-format.md.
//
// Frames: W is the world; the floor is the plane z = 0 inside the floor bounds. Meters, radians.
// Every element remembers where it was written (file, line, column) so that later stages can
// report a problem with the input precisely.
//
//   weave::Problem problem = weave::loadProblem("examples/tidyup/scenario1.yaml");  // throws
//   for (const weave::Object& o : problem.objects) std::cout << o.name << "\n";      // ProblemError
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "weave/geometry/grasps.h"
#include "weave/geometry/pose.h"
#include "weave/geometry/robot_model.h"
#include "weave/geometry/shape.h"

namespace weave {

using geometry::Isometry3d;
using geometry::Vector2d;
using geometry::Vector3d;

// 1-based line and column; line 0 when the location is the file as a whole.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string str() const;  // "file:line:column: " or "file: "
};

// Bad input: `what()` is "file:line:column: message".
class ProblemError : public std::runtime_error {
 public:
  ProblemError(SourceLocation where, const std::string& message);
  const SourceLocation& where() const { return where_; }
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

struct Obstacle {
  std::string name;
  geometry::Shape shape;
  Isometry3d X_WO = Isometry3d::Identity();
  // A PDDL fact such as "(door-open)": the obstacle is in the scene exactly while it is false
  // (docs/symbolic-actions.md). Empty: always present.
  std::string present_unless;
  SourceLocation present_unless_where;
  SourceLocation where;
};

// A planar area at height z_m: on the floor (z = 0) or on top of a static obstacle.
struct Region {
  std::string name;
  std::vector<Vector2d> polygon_W_m;  // counter-clockwise, in world x, y
  std::string on;                     // obstacle that carries it; empty for the floor
  double z_m = 0.0;
  SourceLocation where;
};

// An open box standing on the floor: a bottom plate and four walls. Objects go inside.
struct Container {
  std::string name;
  Isometry3d X_WC = Isometry3d::Identity();  // center of the bottom face
  Vector3d outer_size_m = Vector3d::Zero();
  double wall_thickness_m = 0.02;
  std::vector<std::string> accepts;  // object classes; empty = any
  SourceLocation where;

  // Bottom and walls, in the container frame C.
  std::vector<geometry::Geometry> walls() const;
  // The inner area in world x, y (counter-clockwise) and the height of the inner bottom.
  std::vector<Vector2d> innerPolygon_W() const;
  double innerBottomZ_m() const;
};

enum class GraspHands { One = 1, Two = 2 };

// How an object may be held: poses X_OG of the grasp frame G in the object frame O.
struct GraspSet {
  std::vector<std::string> families;  // generated: "side" (4 side grasps), "top" (top grasps)
  int top_count = 4;                  // rotations about z for "top"
  std::vector<Isometry3d> explicit_X_OG;
  // Templates with a free rotation axis (the benchmark format, docs/import.md): each gives
  // template_count grasps, geometry::graspsFromTemplate(templates[i], template_count, ...).
  std::vector<geometry::GraspTemplate> templates;
  int template_count = 8;
  SourceLocation where;
};

struct Object {
  std::string name;
  std::string object_class;
  geometry::Shape shape;
  Isometry3d X_WO_initial = Isometry3d::Identity();
  double mass_kg = 0.1;
  GraspHands hands = GraspHands::One;
  GraspSet grasps;
  // Clutter is not carried to a goal: it may be pushed aside (move-aside) without a grasp.
  bool clutter = false;
  // Stacking rule: the objects this one may stand on (names); unset = any object, empty = none
  // (surfaces only). Hanoi's "never a larger disc on a smaller one" is written with it.
  std::optional<std::vector<std::string>> may_stand_on;
  SourceLocation may_stand_on_where;
  SourceLocation where;
  SourceLocation pose_where;
};

// May `top` stand on `below` (top.may_stand_on)?
inline bool mayStandOn(const Object& top, const Object& below) {
  if (!top.may_stand_on) return true;
  for (const std::string& n : *top.may_stand_on)
    if (n == below.name) return true;
  return false;
}

enum class RobotKind { PlanarFootprint, Urdf };

struct Robot {
  std::string name;
  RobotKind kind = RobotKind::PlanarFootprint;
  std::string urdf_path;  // resolved, for Urdf robots
  std::shared_ptr<const geometry::RobotModel> model;
  Eigen::VectorXd q_start;  // in model->dofNames() order
  int hands = 2;             // how many hands it holds objects with
  // Planar manipulation: how far beyond the footprint's edge the robot reaches to pick or place
  // (to the near face of the object), and the height of a carried object's bottom face.
  double reach_m = 0.3;
  double carry_height_m = 0.25;
  // Limits of timed trajectories, per dof (model->dofNames() order): m/s or rad/s, and m/s^2 or
  // rad/s^2. Empty: the defaults of velocityLimits() / accelerationLimits().
  Eigen::VectorXd max_velocity, max_acceleration;
  // max_velocity if given; else per dof the URDF's velocity limit, or kDefaultBaseVelocity for
  // planar base dofs (and joints whose URDF gives none).
  Eigen::VectorXd velocityLimits() const;
  // max_acceleration if given; else kDefaultAccelerationPerVelocity times velocityLimits().
  Eigen::VectorXd accelerationLimits() const;
  // Body pairs never checked: "robot/link" names, or obstacle, container and object names.
  std::vector<std::pair<std::string, std::string>> allowed_collisions;
  SourceLocation where;
  SourceLocation start_where;
};

// ObjectOn: the object rests on another object (target = its name), stacking with arms.
enum class GoalKind { ObjectIn, RobotAt, RobotIn, Fact, ObjectOn };

struct Goal {
  GoalKind kind = GoalKind::ObjectIn;
  std::string subject;  // object or robot name; empty for facts
  std::string target;   // region or container name (ObjectIn, RobotIn); object name (ObjectOn)
  Vector3d pose_xyt = Vector3d::Zero();           // RobotAt: x_m, y_m, theta_rad
  Vector2d tolerance = Vector2d(0.05, 0.1);       // RobotAt: meters, radians
  std::string fact;                               // Fact: "(door-open)"
  SourceLocation where;
};

struct Problem {
  std::string name;
  std::string file;  // the problem file as given
  Vector2d floor_min_m = Vector2d::Zero();
  Vector2d floor_max_m = Vector2d::Zero();
  std::vector<Obstacle> obstacles;
  std::vector<Region> regions;
  std::vector<Container> containers;
  std::vector<Object> objects;
  std::vector<Robot> robots;
  std::vector<Goal> goals;
  std::string pddl_domain;  // resolved path, empty if none
  SourceLocation pddl_where;
  // The PDDL facts true initially ("(key-position key_area)"), with where each was written
  // (docs/symbolic-actions.md).
  std::vector<std::string> init_facts;
  std::vector<SourceLocation> init_where;

  const Object* findObject(const std::string& name) const;
  const Robot* findRobot(const std::string& name) const;
  // Indices into objects and robots; -1 when no object (robot) has that name.
  int objectIndex(const std::string& name) const;
  int robotIndex(const std::string& name) const;
  const Region* findRegion(const std::string& name) const;
  const Container* findContainer(const std::string& name) const;
  const Obstacle* findObstacle(const std::string& name) const;
};

// Default limits: a planar base moves at 0.5 m/s and turns at 1 rad/s (also for URDF joints
// without a velocity limit); accelerations reach those speeds in 0.5 s.
inline constexpr double kDefaultBaseVelocity_m_s = 0.5;
inline constexpr double kDefaultBaseVelocity_rad_s = 1.0;
inline constexpr double kDefaultAccelerationPerVelocity_1_s = 2.0;

// How far an object's lowest point may be from the surface it rests on (goals, validation).
inline constexpr double kRestTolerance_m = 0.01;

// Is `p` inside the simple polygon (boundary included)?
bool pointInPolygon(const Vector2d& p, const std::vector<Vector2d>& polygon);

// The goal relation "object in target": the object's center lies over the region's polygon (or
// the container's inner area) and its lowest point rests at the region's height (or on the
// container's inner bottom) within 1 cm. `target` names a region or container.
bool objectIn(const Problem& problem, const Object& object, const Isometry3d& X_WO, const std::string& target);

// The goal relation "top on below": top's center lies over below's top face (its footprint at
// X_WB) and top's lowest point rests on below's highest point within 1 cm.
inline bool objectOn(const Object& top, const Isometry3d& X_WT, const Object& below, const Isometry3d& X_WB) {
  const geometry::Aabb bt = geometry::boundsOf(top.shape, X_WT);
  const geometry::Aabb bb = geometry::boundsOf(below.shape, X_WB);
  const geometry::Aabb local = geometry::boundsOf(below.shape, Isometry3d::Identity());
  const Vector3d c_B = X_WB.inverse() * X_WT.translation();
  const bool over = c_B.x() >= local.min_m.x() && c_B.x() <= local.max_m.x() && c_B.y() >= local.min_m.y() &&
                    c_B.y() <= local.max_m.y();
  return over && std::abs(bt.min_m.z() - bb.max_m.z()) <= kRestTolerance_m;
}

// Reads and validates a problem file (YAML, or JSON). Throws ProblemError for any bad input:
// syntax, unknown keys, wrong types, missing or unreadable files, duplicate or unknown names,
// bodies that start in collision or outside the world.
Problem loadProblem(const std::string& path);

}  // namespace weave
