#include "weave/geometry/grasps.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <variant>

namespace weave::geometry {
namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// A pose from the gripper axes y_G (closing) and z_G (approach) in O, and the TCP position.
Isometry3d frameOf(const Vector3d& y_O, const Vector3d& z_O, const Vector3d& p_O) {
  Isometry3d X = Isometry3d::Identity();
  const Vector3d z = z_O.normalized();
  const Vector3d y = (y_O - y_O.dot(z) * z).normalized();
  X.linear().col(0) = y.cross(z);
  X.linear().col(1) = y;
  X.linear().col(2) = z;
  X.translation() = p_O;
  return X;
}

void checkGripper(const GripperSpec& g) {
  if (!(g.max_opening_m > 0.0) || !(g.finger_width_m >= 0.0) || !(g.grasp_depth_m >= 0.0) ||
      !(g.approach_distance_m >= 0.0) || !(g.retreat_distance_m >= 0.0) ||
      !std::isfinite(g.max_opening_m + g.finger_width_m + g.grasp_depth_m + g.approach_distance_m +
                     g.retreat_distance_m))
    throw GeometryError(
        "gripper: the opening must be positive, the finger width, grasp depth and approach and "
        "retreat distances finite and not negative");
}

std::string meters(double v) {
  std::ostringstream out;
  out.precision(4);
  out << v << " m";
  return out.str();
}

Grasp makeGrasp(const std::string& name, const Isometry3d& X_OG, const Shape* shape,
                const GripperSpec& gripper) {
  Grasp g;
  g.name = name;
  g.X_OG = X_OG;
  g.approach_O = X_OG.linear().col(2);
  g.approach_distance_m = gripper.approach_distance_m;
  g.retreat_O = Vector3d::UnitZ();
  g.retreat_distance_m = gripper.retreat_distance_m;
  if (shape) g.width_m = extentAlong(*shape, X_OG.linear().col(1));
  return g;
}

// Adds the grasp or records why it is rejected.
void keep(GeneratedGrasps& out, Grasp g, const GripperSpec& gripper) {
  if (auto why = graspProblem(g, gripper))
    out.rejected.push_back(g.name + ": " + *why);
  else
    out.grasps.push_back(std::move(g));
}

}  // namespace

GripperSpec pandaGripper() {
  GripperSpec g;
  g.max_opening_m = 0.08;    // panda_finger_joint1/2: 0 .. 0.04 each
  g.finger_width_m = 0.021;  // meshes/collision/finger.obj spans x in [-0.0105, 0.0105]
  g.grasp_depth_m = 0.02;
  g.approach_distance_m = 0.1;
  g.retreat_distance_m = 0.1;
  return g;
}

double extentAlong(const Shape& shape, const Vector3d& u_in) {
  if (!(u_in.norm() > 1e-12)) throw GeometryError("extentAlong: zero direction");
  const Vector3d u = u_in.normalized();
  return std::visit(Overloaded{
                        [&](const Box& b) { return u.cwiseAbs().dot(b.size_m); },
                        [&](const Cylinder& c) {
                          const double axial = std::abs(u.z());
                          return 2.0 * c.radius_m * std::sqrt(std::max(0.0, 1.0 - axial * axial)) +
                                 c.length_m * axial;
                        },
                        [&](const Sphere& s) { return 2.0 * s.radius_m; },
                        [&](const Mesh& m) {
                          if (!m.mesh || m.mesh->vertices_m.empty()) return 0.0;
                          double lo = INFINITY, hi = -INFINITY;
                          for (const Vector3d& v : m.mesh->vertices_m) {
                            lo = std::min(lo, u.dot(v));
                            hi = std::max(hi, u.dot(v));
                          }
                          return hi - lo;
                        },
                        [&](const Prism& p) {
                          double lo = INFINITY, hi = -INFINITY;
                          for (const Vector2d& v : p.polygon_m)
                            for (double z : {-0.5 * p.height_m, 0.5 * p.height_m}) {
                              const double d = u.dot(Vector3d(v.x(), v.y(), z));
                              lo = std::min(lo, d);
                              hi = std::max(hi, d);
                            }
                          return p.polygon_m.empty() ? 0.0 : hi - lo;
                        },
                    },
                    shape);
}

std::optional<std::string> graspProblem(const Grasp& grasp, const GripperSpec& gripper) {
  if (!grasp.X_OG.matrix().allFinite()) return "the grasp pose is not finite";
  // 1 nm of slack: a box exactly as wide as the opening, grasped at a quarter turn computed in
  // floating point, still fits.
  if (grasp.width_m > gripper.max_opening_m + 1e-9)
    return "needs an opening of " + meters(grasp.width_m) + ", the gripper opens at most " +
           meters(gripper.max_opening_m);
  return std::nullopt;
}

GeneratedGrasps generateGrasps(const Shape& shape, const GraspOptions& options,
                               const GripperSpec& gripper) {
  checkGripper(gripper);
  if ((options.top && options.top_count < 1) || (options.side && options.side_count < 1))
    throw GeometryError("generateGrasps: top_count and side_count must be at least 1");
  GeneratedGrasps out;
  const Vector3d z_O = Vector3d::UnitZ();
  auto sideTooShort = [&](const std::string& name, double height) {
    if (height >= gripper.finger_width_m) return false;
    out.rejected.push_back(name + ": the object is " + meters(height) +
                           " high, less than the finger width " + meters(gripper.finger_width_m));
    return true;
  };

  if (const Box* box = std::get_if<Box>(&shape)) {
    const Vector3d s = box->size_m;
    if (!(s.minCoeff() > 0.0) || !s.allFinite())
      throw GeometryError("generateGrasps: box sizes must be positive");
    if (options.top) {
      const double depth = std::min(gripper.grasp_depth_m, 0.5 * s.z());
      for (int k = 0; k < options.top_count; ++k) {
        const double yaw = 2.0 * M_PI * k / options.top_count;
        const Vector3d y(std::cos(yaw), std::sin(yaw), 0.0);
        keep(out,
             makeGrasp("top_" + std::to_string(k),
                       frameOf(y, -z_O, Vector3d(0, 0, 0.5 * s.z() - depth)), &shape, gripper),
             gripper);
      }
    }
    if (options.side) {
      // From +x, +y, -x, -y: the approach is the face's inward normal.
      for (int k = 0; k < 4; ++k) {
        const std::string name = "side_" + std::to_string(k);
        if (sideTooShort(name, s.z())) continue;
        const Vector3d n(std::cos(k * M_PI / 2), std::sin(k * M_PI / 2), 0.0);  // face normal
        const Vector3d normal = n.array().round().matrix();
        const double half = 0.5 * std::abs(normal.dot(s));
        const double depth = std::min(gripper.grasp_depth_m, half);
        const Vector3d y = (-normal).cross(z_O);  // so that x_G = y_G x z_G = +z_O
        keep(out, makeGrasp(name, frameOf(y, -normal, (half - depth) * normal), &shape, gripper),
             gripper);
      }
    }
  } else if (const Cylinder* c = std::get_if<Cylinder>(&shape)) {
    if (!(c->radius_m > 0.0) || !(c->length_m > 0.0) || !std::isfinite(c->radius_m + c->length_m))
      throw GeometryError("generateGrasps: cylinder radius and length must be positive");
    if (options.top) {
      const double depth = std::min(gripper.grasp_depth_m, 0.5 * c->length_m);
      for (int k = 0; k < options.top_count; ++k) {
        const double yaw = 2.0 * M_PI * k / options.top_count;
        Grasp g = makeGrasp("top_" + std::to_string(k),
                            frameOf({std::cos(yaw), std::sin(yaw), 0.0}, -z_O,
                                    Vector3d(0, 0, 0.5 * c->length_m - depth)),
                            &shape, gripper);
        g.free_axis_G = Vector3d::UnitZ();
        keep(out, std::move(g), gripper);
      }
    }
    if (options.side) {
      for (int k = 0; k < options.side_count; ++k) {
        const std::string name = "side_" + std::to_string(k);
        if (sideTooShort(name, c->length_m)) continue;
        const double phi = 2.0 * M_PI * k / options.side_count;
        const Vector3d n(std::cos(phi), std::sin(phi), 0.0);
        Grasp g = makeGrasp(name, frameOf((-n).cross(z_O), -n, Vector3d::Zero()), &shape, gripper);
        g.free_axis_G = Vector3d::UnitX();  // = z_O, through the TCP on the axis
        keep(out, std::move(g), gripper);
      }
    }
  } else {
    throw GeometryError("generateGrasps: grasps are generated for boxes and cylinders, not for " +
                        describe(shape) + "; give them explicitly or as templates");
  }
  return out;
}

Grasp explicitGrasp(const std::string& name, const Isometry3d& X_OG, const Shape* shape,
                    const GripperSpec& gripper) {
  checkGripper(gripper);
  if (!X_OG.matrix().allFinite())
    throw GeometryError("explicit grasp '" + name + "': the pose is not finite");
  return makeGrasp(name, X_OG, shape, gripper);
}

Isometry3d benchmarkGripperToG() {
  Isometry3d X_TG = Isometry3d::Identity();
  X_TG.linear() = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitY()).toRotationMatrix();
  return X_TG;
}

GeneratedGrasps graspsFromTemplate(const GraspTemplate& t, int count, const Shape* shape,
                                   const GripperSpec& gripper, int index, const Isometry3d& X_TG) {
  checkGripper(gripper);
  if (count < 1) throw GeometryError("grasp template: the count must be at least 1");
  if (!(t.axis_O.norm() > 1e-12) || !t.axis_O.allFinite())
    throw GeometryError("grasp template: the free axis must be a non-zero vector");
  if (!t.X_OT.matrix().allFinite() || !X_TG.matrix().allFinite())
    throw GeometryError("grasp template: the poses must be finite");
  const Vector3d axis = t.axis_O.normalized();
  GeneratedGrasps out;
  for (int k = 0; k < count; ++k) {
    const Isometry3d X_OG =
        Isometry3d(Eigen::AngleAxisd(2.0 * M_PI * k / count, axis)) * t.X_OT * X_TG;
    keep(out,
         makeGrasp("template_" + std::to_string(index) + "_" + std::to_string(k), X_OG, shape,
                   gripper),
         gripper);
  }
  return out;
}

Isometry3d poseFromRowMajor3x4(const std::array<double, 12>& m) {
  Eigen::Matrix3d R;
  Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = m[4 * r + c];
    t[r] = m[4 * r + 3];
  }
  if (!R.allFinite() || !t.allFinite()) throw GeometryError("3x4 pose: not finite");
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > 1e-3 || R.determinant() < 0.0) {
    std::ostringstream msg;
    msg << "3x4 pose: the rotation part is not a rotation (R^T R differs from the identity by "
        << off << ", det " << R.determinant() << ")";
    throw GeometryError(msg.str());
  }
  Isometry3d X = Isometry3d::Identity();
  X.linear() = Quaterniond(R).normalized().toRotationMatrix();
  X.translation() = t;
  return X;
}

Isometry3d preGraspPose(const Grasp& grasp) {
  return Eigen::Translation3d(-grasp.approach_distance_m * grasp.approach_O.normalized()) *
         grasp.X_OG;
}

}  // namespace weave::geometry
