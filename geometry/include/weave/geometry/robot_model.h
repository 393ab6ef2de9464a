// Kinematic models of robots: a tree of links connected by joints, read from URDF (urdfdom) or
// built from a planar footprint, on a fixed or planar base.
//
// Configuration vector q: for a planar base first (x_m, y_m, theta_rad) of the base in the world,
// then one entry per actuated URDF joint in the order of dofNames(). Mimic joints have no entry;
// their value is multiplier * q[mimicked] + offset. Fixed bases take their pose X_WBase at
// construction. Link poses X_WL are in the world.
//
//   using namespace weave::geometry;
//   RobotModel panda = RobotModel::fromUrdfFile("panda.urdf", BaseType::Fixed,
//                                               Isometry3d::Identity());
//   Eigen::VectorXd q = panda.neutralConfiguration();
//   std::vector<Isometry3d> X_WL = panda.forwardKinematics(q);
//   Isometry3d X_W_hand = X_WL[panda.linkIndex("panda_hand")];
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "weave/geometry/pose.h"
#include "weave/geometry/shape.h"

namespace weave::geometry {

enum class BaseType { Fixed, Planar };

enum class JointType { Revolute, Continuous, Prismatic, Fixed };

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parent_link = -1;
  int child_link = -1;
  Isometry3d X_PJ = Isometry3d::Identity();  // joint frame in the parent link frame
  Vector3d axis_J = Vector3d::UnitZ();        // unit axis in the joint frame
  double lower = 0.0, upper = 0.0;            // m or rad; +-inf for continuous joints
  double velocity_limit = 0.0;                // m/s or rad/s; 0 when the URDF gives none
  double effort_limit = 0.0;
  int dof = -1;  // index into q, -1 for fixed and mimic joints
  // Mimic joints: value = mimic_multiplier * q[mimic_dof] + mimic_offset.
  int mimic_dof = -1;
  double mimic_multiplier = 1.0, mimic_offset = 0.0;
};

struct Link {
  std::string name;
  int parent_joint = -1;  // -1 for the root
  std::vector<Geometry> collision;  // X_BG with B the link frame
};

// A planar footprint: a disk of radius_m, or a simple polygon in the base frame.
struct Footprint {
  double radius_m = 0.0;            // > 0 for a disk
  std::vector<Vector2d> polygon_m;  // non-empty for a polygon
  bool isDisk() const { return polygon_m.empty(); }
  // Radius of the smallest disk around the base origin that holds the footprint.
  double circumradius() const;
};

// A mobile platform carrying a URDF arm on a planar base: a simple polygon in the planar base
// frame, extruded from the floor (z = 0) up to height_m, moving with the base. Its collision
// geometry belongs to the root link (links()[0]), so it is checked against the world like any
// link and, like the root, not against the arm's first moving link.
struct Platform {
  std::vector<Vector2d> polygon_m;
  double height_m = 0.0;
};

class RobotModel {
 public:
  // Parses URDF text. Mesh file names are resolved against base_dir ("package://x" means
  // base_dir/x). `$(optenv VAR default)` substitutions left by xacro are replaced by the
  // environment's value or the default, as xacro would. Throws GeometryError with the reason.
  static RobotModel fromUrdfString(const std::string& urdf_xml, const std::string& base_dir,
                                   BaseType base, const Isometry3d& X_WBase_or_mount);
  static RobotModel fromUrdfFile(const std::string& path, BaseType base,
                                 const Isometry3d& X_WBase_or_mount);
  // A planar mobile base with one link: the footprint extruded from z = 0 to height_m.
  static RobotModel planarFootprint(const std::string& name, const Footprint& footprint,
                                    double height_m);

  const std::string& name() const { return name_; }
  BaseType baseType() const { return base_; }
  // Fixed base: X_WBase. Planar base: the mount pose of the root link in the planar base frame.
  const Isometry3d& basePose() const { return X_base_; }

  int numDofs() const { return static_cast<int>(dof_names_.size()); }
  const std::vector<std::string>& dofNames() const { return dof_names_; }
  const Eigen::VectorXd& lowerLimits() const { return lower_; }
  const Eigen::VectorXd& upperLimits() const { return upper_; }
  const Eigen::VectorXd& velocityLimits() const { return velocity_; }
  // Midpoint of finite limits, 0 where unbounded; the planar base at the origin.
  Eigen::VectorXd neutralConfiguration() const;
  bool withinLimits(const Eigen::VectorXd& q, double tolerance = 1e-9) const;

  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  int linkIndex(const std::string& name) const;  // -1 if none
  int dofIndex(const std::string& name) const;   // -1 if none

  // X_WL for every link, indexed like links(). Throws GeometryError if q has the wrong size.
  std::vector<Isometry3d> forwardKinematics(const Eigen::VectorXd& q) const;

  // Geometric Jacobian of a point fixed on `link`, at world position p_W for configuration q:
  // rows 0-2 map qdot to the link's angular velocity w_W, rows 3-5 to the point's velocity v_W
  // (world frame). Planar base dofs and mimic joints included. Throws GeometryError on a bad q.
  Eigen::Matrix<double, 6, Eigen::Dynamic> pointJacobian(const Eigen::VectorXd& q, int link,
                                                          const Vector3d& p_W) const;
  // The same with X_WL = forwardKinematics(q) already at hand (callers taking several Jacobians
  // at one q).
  Eigen::Matrix<double, 6, Eigen::Dynamic> pointJacobian(const Eigen::VectorXd& q, const std::vector<Isometry3d>& X_WL,
                                                          int link, const Vector3d& p_W) const;

  // Link pairs (i < j) never checked against each other: links adjacent in the tree once chains
  // of fixed joints are merged, plus pairs where one side has no collision geometry.
  std::vector<std::pair<int, int>> disabledCollisionPairs() const;

  // For planar-footprint robots: the footprint; empty optional for URDF robots.
  const std::optional<Footprint>& footprint() const { return footprint_; }

  // URDF robots on a planar base: adds the platform's prism to the root link's collision
  // geometry (once). Throws GeometryError for another robot, a second platform, a polygon that
  // is not simple or has no area, or a height that is not positive.
  void setPlatform(const Platform& platform);
  const std::optional<Platform>& platform() const { return platform_; }

 private:
  std::string name_;
  BaseType base_ = BaseType::Fixed;
  Isometry3d X_base_ = Isometry3d::Identity();
  std::vector<Link> links_;    // topologically sorted: a parent before its children
  std::vector<Joint> joints_;  // joints_[links_[i].parent_joint].child_link == i
  std::vector<std::string> dof_names_;
  Eigen::VectorXd lower_, upper_, velocity_;
  std::optional<Footprint> footprint_;
  std::optional<Platform> platform_;
};

}  // namespace weave::geometry
