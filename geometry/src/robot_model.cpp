#include "weave/geometry/robot_model.h"

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <tuple>

namespace weave::geometry {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool startsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// xacro leaves `$(optenv VAR default words...)` in some generated URDFs (husky.urdf); urdfdom
// would reject them as malformed numbers.
std::string substituteOptenv(const std::string& xml) {
  constexpr std::string_view kOpen = "$(optenv";
  std::string out;
  out.reserve(xml.size());
  std::size_t pos = 0;
  while (true) {
    const std::size_t start = xml.find(kOpen, pos);
    if (start == std::string::npos) break;
    const std::size_t after = start + kOpen.size();
    if (after < xml.size() && !std::isspace(static_cast<unsigned char>(xml[after]))) {
      out.append(xml, pos, after - pos);  // e.g. "$(optenvx": not ours, keep it
      pos = after;
      continue;
    }
    const std::size_t end = xml.find(')', after);
    if (end == std::string::npos) {
      throw GeometryError("invalid URDF: unterminated '$(optenv ...)'");
    }
    std::istringstream words(xml.substr(after, end - after));
    std::string var;
    words >> var;
    if (var.empty()) throw GeometryError("invalid URDF: '$(optenv)' without a variable name");
    std::string fallback, word;
    while (words >> word) {
      if (!fallback.empty()) fallback += ' ';
      fallback += word;
    }
    out.append(xml, pos, start - pos);
    const char* value = std::getenv(var.c_str());
    out += value != nullptr ? std::string(value) : fallback;
    pos = end + 1;
  }
  out.append(xml, pos, std::string::npos);
  return out;
}

// Checks the XML with TinyXML (which urdfdom uses too) so that malformed input gets a message
// with a line number instead of urdfdom's bare failure; returns the joint names in document order.
std::map<std::string, int> checkXmlAndJointOrder(const std::string& xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    const std::string line =
        doc.ErrorRow() > 0 ? " at line " + std::to_string(doc.ErrorRow()) : std::string();
    throw GeometryError("invalid URDF: malformed XML" + line + ": " + doc.ErrorDesc());
  }
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string_view(robot->Value()) != "robot") {
    throw GeometryError("invalid URDF: the root element is not <robot>");
  }
  std::map<std::string, int> order;
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e != nullptr;
       e = e->NextSiblingElement("joint")) {
    if (const char* name = e->Attribute("name"))
      order.emplace(name, static_cast<int>(order.size()));
  }
  return order;
}

Isometry3d toIsometry(const urdf::Pose& pose) {
  return poseFromXyzQuat(
      {pose.position.x, pose.position.y, pose.position.z},
      Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z));
}

// "package://x" means base_dir/x; relative names are relative to base_dir.
std::string resolveMeshPath(const std::string& filename, const std::string& base_dir) {
  namespace fs = std::filesystem;
  constexpr std::string_view kPackage = "package://";
  constexpr std::string_view kFile = "file://";
  std::string name = filename;
  if (startsWith(name, kPackage)) {
    name = name.substr(kPackage.size());
  } else if (startsWith(name, kFile)) {
    name = name.substr(kFile.size());
  }
  fs::path path(name);
  if (path.is_relative()) path = fs::path(base_dir) / path;
  return path.lexically_normal().string();
}

std::vector<Geometry> collisionGeometry(const urdf::Link& link, const std::string& base_dir) {
  using MeshKey = std::tuple<std::string, double, double, double>;
  std::map<MeshKey, std::shared_ptr<const TriangleMesh>> loaded;  // one link may repeat a mesh
  std::vector<Geometry> out;
  for (const urdf::CollisionSharedPtr& collision : link.collision_array) {
    if (!collision || !collision->geometry) continue;
    Geometry g;
    g.X_BG = toIsometry(collision->origin);
    const urdf::Geometry& geometry = *collision->geometry;
    switch (geometry.type) {
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(geometry);
        g.shape = Box{{box.dim.x, box.dim.y, box.dim.z}};
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cylinder = static_cast<const urdf::Cylinder&>(geometry);
        g.shape = Cylinder{cylinder.radius, cylinder.length};
        break;
      }
      case urdf::Geometry::SPHERE:
        g.shape = Sphere{static_cast<const urdf::Sphere&>(geometry).radius};
        break;
      case urdf::Geometry::MESH: {
        const auto& mesh = static_cast<const urdf::Mesh&>(geometry);
        const std::string path = resolveMeshPath(mesh.filename, base_dir);
        const Vector3d scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
        const MeshKey key{path, scale.x(), scale.y(), scale.z()};
        auto it = loaded.find(key);
        if (it == loaded.end()) {
          try {
            it = loaded.emplace(key, loadMesh(path, scale)).first;
          } catch (const std::exception& e) {
            throw GeometryError("URDF link '" + link.name + "': cannot load collision mesh '" +
                                mesh.filename + "' (resolved to '" + path + "'): " + e.what());
          }
        }
        g.shape = Mesh{it->second, path};
        break;
      }
      default:
        throw GeometryError("URDF link '" + link.name + "': unknown collision geometry type");
    }
    out.push_back(std::move(g));
  }
  return out;
}

const char* urdfJointTypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

struct MimicSpec {
  std::string joint;
  double multiplier = 1.0, offset = 0.0;
};

Joint convertJoint(const urdf::Joint& uj) {
  Joint j;
  j.name = uj.name;
  j.X_PJ = toIsometry(uj.parent_to_joint_origin_transform);
  switch (uj.type) {
    case urdf::Joint::REVOLUTE:
      j.type = JointType::Revolute;
      break;
    case urdf::Joint::CONTINUOUS:
      j.type = JointType::Continuous;
      break;
    case urdf::Joint::PRISMATIC:
      j.type = JointType::Prismatic;
      break;
    case urdf::Joint::FIXED:
      j.type = JointType::Fixed;
      break;
    default:
      throw GeometryError(std::string("unsupported joint type '") + urdfJointTypeName(uj.type) +
                          "' of URDF joint '" + uj.name +
                          "' (weave handles revolute, continuous, prismatic and fixed joints)");
  }
  if (j.type == JointType::Fixed) return j;

  const Vector3d axis(uj.axis.x, uj.axis.y, uj.axis.z);
  if (!(axis.norm() > 1e-12)) {
    throw GeometryError("URDF joint '" + uj.name + "' has a zero axis");
  }
  j.axis_J = axis.normalized();
  if (uj.limits) {
    j.velocity_limit = uj.limits->velocity;
    j.effort_limit = uj.limits->effort;
  }
  if (j.type == JointType::Continuous) {
    j.lower = -kInf;
    j.upper = kInf;
  } else {
    // urdfdom already rejects revolute and prismatic joints without <limit>.
    j.lower = uj.limits ? uj.limits->lower : 0.0;
    j.upper = uj.limits ? uj.limits->upper : 0.0;
    if (j.lower > j.upper) {
      throw GeometryError("URDF joint '" + uj.name + "' has lower limit " +
                          std::to_string(j.lower) + " above upper limit " +
                          std::to_string(j.upper));
    }
  }
  return j;
}

// Replaces each mimic's target by the dof it ultimately follows (a mimic may mimic a mimic).
void resolveMimics(std::vector<Joint>& joints, const std::vector<std::optional<MimicSpec>>& mimic) {
  std::map<std::string, int> by_name;
  for (int k = 0; k < static_cast<int>(joints.size()); ++k) by_name[joints[k].name] = k;
  for (int k = 0; k < static_cast<int>(joints.size()); ++k) {
    if (!mimic[k] || joints[k].type == JointType::Fixed) continue;
    double multiplier = mimic[k]->multiplier, offset = mimic[k]->offset;
    std::string target = mimic[k]->joint;
    for (std::size_t steps = 0;; ++steps) {
      const auto it = by_name.find(target);
      if (it == by_name.end()) {
        throw GeometryError("URDF joint '" + joints[k].name + "' mimics unknown joint '" + target +
                            "'");
      }
      const Joint& t = joints[it->second];
      if (t.type == JointType::Fixed) {
        throw GeometryError("URDF joint '" + joints[k].name + "' mimics fixed joint '" + target +
                            "'");
      }
      if (!mimic[it->second]) {
        joints[k].mimic_dof = t.dof;
        break;
      }
      if (steps > joints.size()) {
        throw GeometryError("URDF joint '" + joints[k].name + "' is in a cycle of mimics");
      }
      offset += multiplier * mimic[it->second]->offset;
      multiplier *= mimic[it->second]->multiplier;
      target = mimic[it->second]->joint;
    }
    joints[k].mimic_multiplier = multiplier;
    joints[k].mimic_offset = offset;
  }
}

Isometry3d jointMotion(const Joint& joint, double value) {
  Isometry3d X = Isometry3d::Identity();
  switch (joint.type) {
    case JointType::Revolute:
    case JointType::Continuous:
      X.linear() = Eigen::AngleAxisd(value, joint.axis_J).toRotationMatrix();
      break;
    case JointType::Prismatic:
      X.translation() = joint.axis_J * value;
      break;
    case JointType::Fixed:
      break;
  }
  return X;
}

std::vector<std::string> planarDofNames() { return {"base_x", "base_y", "base_theta"}; }

// What fromUrdfString and fromUrdfFile build, before it goes into a RobotModel.
struct UrdfTree {
  std::string name;
  std::vector<Link> links;
  std::vector<Joint> joints;
  std::vector<std::string> dof_names;
  Eigen::VectorXd lower, upper, velocity;
};

UrdfTree parseUrdfTree(const std::string& urdf_xml, const std::string& base_dir, BaseType base) {
  const std::string xml = substituteOptenv(urdf_xml);
  const std::map<std::string, int> joint_order = checkXmlAndJointOrder(xml);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    throw GeometryError(std::string("invalid URDF: ") + e.what());
  }
  if (!model || !model->getRoot()) {
    throw GeometryError("invalid URDF: urdfdom rejected it (its log on stderr has the reason)");
  }

  UrdfTree tree;
  tree.name = model->getName();
  if (base == BaseType::Planar) tree.dof_names = planarDofNames();

  // Depth-first from the root, siblings in document order, so that a chain's dofs are
  // contiguous and follow the file.
  const auto documentIndex = [&](const urdf::JointSharedPtr& joint) {
    const auto it = joint_order.find(joint->name);
    return it == joint_order.end() ? std::numeric_limits<int>::max() : it->second;
  };
  std::vector<std::optional<MimicSpec>> mimic;
  std::vector<std::pair<urdf::LinkConstSharedPtr, int>> stack = {{model->getRoot(), -1}};
  while (!stack.empty()) {
    const auto [ulink, parent_link] = stack.back();
    stack.pop_back();
    const int index = static_cast<int>(tree.links.size());
    Link link;
    link.name = ulink->name;
    if (parent_link >= 0) {
      Joint joint = convertJoint(*ulink->parent_joint);
      joint.parent_link = parent_link;
      joint.child_link = index;
      const urdf::JointMimicSharedPtr& um = ulink->parent_joint->mimic;
      if (um && joint.type != JointType::Fixed) {
        mimic.push_back(MimicSpec{um->joint_name, um->multiplier, um->offset});
      } else {
        mimic.emplace_back();
        if (joint.type != JointType::Fixed) {
          joint.dof = static_cast<int>(tree.dof_names.size());
          tree.dof_names.push_back(joint.name);
        }
      }
      link.parent_joint = static_cast<int>(tree.joints.size());
      tree.joints.push_back(std::move(joint));
    }
    link.collision = collisionGeometry(*ulink, base_dir);
    tree.links.push_back(std::move(link));

    std::vector<urdf::JointSharedPtr> children = ulink->child_joints;
    std::stable_sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
      return documentIndex(a) < documentIndex(b);
    });
    for (auto it = children.rbegin(); it != children.rend(); ++it) {
      stack.emplace_back(model->getLink((*it)->child_link_name), index);
    }
  }
  resolveMimics(tree.joints, mimic);

  if (base == BaseType::Planar) {
    for (const Joint& joint : tree.joints) {
      for (const std::string& name : planarDofNames()) {
        if (joint.name == name) {
          throw GeometryError("URDF joint '" + name +
                              "' clashes with the planar base dof of the same name");
        }
      }
    }
  }

  const int n = static_cast<int>(tree.dof_names.size());
  tree.lower.setConstant(n, -kInf);
  tree.upper.setConstant(n, kInf);
  tree.velocity.setZero(n);
  for (const Joint& joint : tree.joints) {
    if (joint.dof < 0) continue;
    tree.lower[joint.dof] = joint.lower;
    tree.upper[joint.dof] = joint.upper;
    tree.velocity[joint.dof] = joint.velocity_limit;
  }
  return tree;
}

}  // namespace

double Footprint::circumradius() const {
  if (isDisk()) return radius_m;
  double r = 0.0;
  for (const Vector2d& v : polygon_m) r = std::max(r, v.norm());
  return r;
}

RobotModel RobotModel::fromUrdfString(const std::string& urdf_xml, const std::string& base_dir,
                                      BaseType base, const Isometry3d& X_WBase_or_mount) {
  UrdfTree tree = parseUrdfTree(urdf_xml, base_dir, base);
  RobotModel robot;
  robot.name_ = std::move(tree.name);
  robot.base_ = base;
  robot.X_base_ = X_WBase_or_mount;
  robot.links_ = std::move(tree.links);
  robot.joints_ = std::move(tree.joints);
  robot.dof_names_ = std::move(tree.dof_names);
  robot.lower_ = std::move(tree.lower);
  robot.upper_ = std::move(tree.upper);
  robot.velocity_ = std::move(tree.velocity);
  return robot;
}

RobotModel RobotModel::fromUrdfFile(const std::string& path, BaseType base,
                                    const Isometry3d& X_WBase_or_mount) {
  std::error_code ec;
  std::ifstream in(path, std::ios::binary);
  if (!in || std::filesystem::is_directory(path, ec)) {
    throw GeometryError("cannot read URDF file '" + path + "'");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw GeometryError("cannot read URDF file '" + path + "'");
  try {
    return fromUrdfString(text.str(), std::filesystem::path(path).parent_path().string(), base,
                          X_WBase_or_mount);
  } catch (const GeometryError& e) {
    throw GeometryError("URDF file '" + path + "': " + e.what());
  }
}

RobotModel RobotModel::planarFootprint(const std::string& name, const Footprint& footprint,
                                       double height_m) {
  const std::string where = "planar footprint robot '" + name + "'";
  if (!(height_m > 0.0) || !std::isfinite(height_m)) {
    throw GeometryError(where + ": height must be positive, got " + std::to_string(height_m));
  }
  Geometry g;
  g.X_BG.translation() = Vector3d(0.0, 0.0, height_m / 2.0);
  if (footprint.isDisk()) {
    if (!(footprint.radius_m > 0.0) || !std::isfinite(footprint.radius_m)) {
      throw GeometryError(where + ": disk radius must be positive, got " +
                          std::to_string(footprint.radius_m));
    }
    g.shape = Cylinder{footprint.radius_m, height_m};
  } else {
    const auto& polygon = footprint.polygon_m;
    if (polygon.size() < 3) {
      throw GeometryError(where + ": a footprint polygon needs at least 3 vertices, got " +
                          std::to_string(polygon.size()));
    }
    for (const Vector2d& v : polygon) {
      if (!v.allFinite())
        throw GeometryError(where + ": footprint polygon has a non-finite vertex");
    }
    if (!(std::abs(signedArea(polygon)) > 1e-12)) {
      throw GeometryError(where + ": footprint polygon has zero area");
    }
    g.shape = Prism{polygon, height_m};
  }

  RobotModel robot;
  robot.name_ = name;
  robot.base_ = BaseType::Planar;
  Link link;
  link.name = "base";
  link.collision.push_back(std::move(g));
  robot.links_.push_back(std::move(link));
  robot.dof_names_ = planarDofNames();
  robot.lower_.setConstant(3, -kInf);
  robot.upper_.setConstant(3, kInf);
  robot.velocity_.setZero(3);
  robot.footprint_ = footprint;
  return robot;
}

void RobotModel::setPlatform(const Platform& platform) {
  const std::string where = "robot '" + name_ + "' platform";
  if (base_ != BaseType::Planar || footprint_ || links_.empty()) {
    throw GeometryError(where + ": only a URDF robot on a planar base stands on a platform");
  }
  if (platform_) throw GeometryError(where + ": the robot has a platform already");
  if (!(platform.height_m > 0.0) || !std::isfinite(platform.height_m)) {
    throw GeometryError(where + ": height must be positive, got " + std::to_string(platform.height_m));
  }
  for (const Vector2d& v : platform.polygon_m) {
    if (!v.allFinite()) throw GeometryError(where + ": the polygon has a non-finite vertex");
  }
  triangulatePolygon(platform.polygon_m);  // throws for fewer than 3 vertices or a degenerate one
  if (!(std::abs(signedArea(platform.polygon_m)) > 1e-12)) {
    throw GeometryError(where + ": the polygon has zero area");
  }
  // The prism stands on the floor in the planar base frame; the root link's frame is X_base_ in it.
  Geometry g;
  g.shape = Prism{platform.polygon_m, platform.height_m};
  Isometry3d X_PlanarG = Isometry3d::Identity();
  X_PlanarG.translation() = Vector3d(0.0, 0.0, platform.height_m / 2.0);
  g.X_BG = X_base_.inverse() * X_PlanarG;
  links_[0].collision.push_back(std::move(g));
  platform_ = platform;
}

Eigen::VectorXd RobotModel::neutralConfiguration() const {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(numDofs());
  for (int k = 0; k < numDofs(); ++k) {
    if (std::isfinite(lower_[k]) && std::isfinite(upper_[k])) q[k] = 0.5 * (lower_[k] + upper_[k]);
  }
  return q;
}

bool RobotModel::withinLimits(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != numDofs()) {
    throw GeometryError("robot '" + name_ + "': configuration has " + std::to_string(q.size()) +
                        " entries, expected " + std::to_string(numDofs()));
  }
  for (int k = 0; k < numDofs(); ++k) {
    if (!(q[k] >= lower_[k] - tolerance && q[k] <= upper_[k] + tolerance)) return false;
  }
  return true;
}

int RobotModel::linkIndex(const std::string& name) const {
  for (int k = 0; k < static_cast<int>(links_.size()); ++k) {
    if (links_[k].name == name) return k;
  }
  return -1;
}

int RobotModel::dofIndex(const std::string& name) const {
  const auto it = std::find(dof_names_.begin(), dof_names_.end(), name);
  return it == dof_names_.end() ? -1 : static_cast<int>(it - dof_names_.begin());
}

std::vector<Isometry3d> RobotModel::forwardKinematics(const Eigen::VectorXd& q) const {
  if (q.size() != numDofs()) {
    throw GeometryError("robot '" + name_ + "': configuration has " + std::to_string(q.size()) +
                        " entries, expected " + std::to_string(numDofs()));
  }
  std::vector<Isometry3d> X_WL(links_.size(), Isometry3d::Identity());
  if (links_.empty()) return X_WL;
  X_WL[0] = base_ == BaseType::Planar ? poseFromPlanar(q[0], q[1], q[2]) * X_base_ : X_base_;
  for (std::size_t i = 1; i < links_.size(); ++i) {
    const Joint& joint = joints_[links_[i].parent_joint];
    double value = 0.0;
    if (joint.dof >= 0) {
      value = q[joint.dof];
    } else if (joint.mimic_dof >= 0) {
      value = joint.mimic_multiplier * q[joint.mimic_dof] + joint.mimic_offset;
    }
    X_WL[i] = X_WL[joint.parent_link] * joint.X_PJ * jointMotion(joint, value);
  }
  return X_WL;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> RobotModel::pointJacobian(const Eigen::VectorXd& q, int link,
                                                                  const Vector3d& p_W) const {
  return pointJacobian(q, forwardKinematics(q), link, p_W);
}

Eigen::Matrix<double, 6, Eigen::Dynamic> RobotModel::pointJacobian(const Eigen::VectorXd& q,
                                                                  const std::vector<Isometry3d>& X_WL, int link,
                                                                  const Vector3d& p_W) const {
  if (link < 0 || link >= static_cast<int>(links_.size()))
    throw GeometryError("robot '" + name_ + "': no link with index " + std::to_string(link));
  if (X_WL.size() != links_.size())
    throw GeometryError("robot '" + name_ + "': " + std::to_string(X_WL.size()) + " link poses for " +
                        std::to_string(links_.size()) + " links");
  if (q.size() != numDofs())
    throw GeometryError("robot '" + name_ + "': configuration of " + std::to_string(q.size()) + " values, expected " +
                        std::to_string(numDofs()));
  Eigen::Matrix<double, 6, Eigen::Dynamic> J = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, numDofs());
  for (int l = link; links_[l].parent_joint >= 0;) {
    const Joint& joint = joints_[links_[l].parent_joint];
    l = joint.parent_link;
    const int column = joint.dof >= 0 ? joint.dof : joint.mimic_dof;
    if (joint.type == JointType::Fixed || column < 0) continue;
    const double scale = joint.dof >= 0 ? 1.0 : joint.mimic_multiplier;
    const Isometry3d X_WJ = X_WL[joint.parent_link] * joint.X_PJ;
    const Vector3d a_W = X_WJ.linear() * joint.axis_J;
    if (joint.type == JointType::Prismatic) {
      J.block<3, 1>(3, column) += scale * a_W;
    } else {
      J.block<3, 1>(0, column) += scale * a_W;
      J.block<3, 1>(3, column) += scale * a_W.cross(p_W - X_WJ.translation());
    }
  }
  if (base_ == BaseType::Planar) {
    J(3, 0) = 1.0;
    J(4, 1) = 1.0;
    J(2, 2) = 1.0;
    const Vector3d r = p_W - Vector3d(q[0], q[1], 0.0);
    J.block<3, 1>(3, 2) = Vector3d::UnitZ().cross(r);
  }
  return J;
}

std::vector<std::pair<int, int>> RobotModel::disabledCollisionPairs() const {
  const int n = static_cast<int>(links_.size());
  // Links are sorted parent first, so a fixed joint's parent already has its final group.
  std::vector<int> group(n);
  for (int i = 0; i < n; ++i) {
    group[i] = i;
    if (links_[i].parent_joint < 0) continue;
    const Joint& joint = joints_[links_[i].parent_joint];
    if (joint.type == JointType::Fixed) group[i] = group[joint.parent_link];
  }
  std::set<std::pair<int, int>> adjacent_groups;
  for (const Joint& joint : joints_) {
    if (joint.type == JointType::Fixed) continue;
    const int a = group[joint.parent_link], b = group[joint.child_link];
    adjacent_groups.emplace(std::min(a, b), std::max(a, b));
  }
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const int a = std::min(group[i], group[j]), b = std::max(group[i], group[j]);
      if (links_[i].collision.empty() || links_[j].collision.empty() || a == b ||
          adjacent_groups.count({a, b}) > 0) {
        pairs.emplace_back(i, j);
      }
    }
  }
  return pairs;
}

}  // namespace weave::geometry
