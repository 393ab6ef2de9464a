// SceneClearance (trajectory.h): the clearance of a robot and what it carries on a
// CollisionScene, with gradients from the witness points, and the point-speed bounds the
// smoother's clearance certificate uses.
#include <algorithm>
#include <cmath>

#include "weave/geometry/trajectory.h"

namespace weave::geometry {
namespace {

// How far any point of a body on `link` (within radius_m of the link frame's origin, and within
// planar_radius_m of a planar base's z axis) moves per unit of each dof, as a sum over the joints
// between the link and the root (see trajectory.h).
Eigen::VectorXd speedBound(const RobotModel& m, int link, double radius_m, double planar_radius_m) {
  bool on_base = true;  // no moving joint between the link and the base: planar_radius_m applies
  Eigen::VectorXd L = Eigen::VectorXd::Zero(m.numDofs());
  double reach = radius_m;  // bound of the distance from the current joint origin to the body
  for (int l = link; l >= 0;) {
    const int j = m.links()[l].parent_joint;
    if (j < 0) break;
    const Joint& J = m.joints()[j];
    double per_unit = 0.0, travel = 0.0;
    switch (J.type) {
      case JointType::Revolute:
      case JointType::Continuous: per_unit = reach; break;
      case JointType::Prismatic:
        per_unit = 1.0;
        travel = std::max(std::abs(J.lower), std::abs(J.upper));
        if (!std::isfinite(travel)) travel = 0.0;  // unbounded prismatic joints: bound grows with q, see below
        break;
      case JointType::Fixed: break;
    }
    if (J.type != JointType::Fixed) on_base = false;
    if (J.dof >= 0) L[J.dof] += per_unit;
    else if (J.mimic_dof >= 0) L[J.mimic_dof] += std::abs(J.mimic_multiplier) * per_unit;
    reach += J.X_PJ.translation().norm() + travel;
    l = J.parent_link;
  }
  if (m.baseType() == BaseType::Planar) {
    L[0] += 1.0;
    L[1] += 1.0;
    L[2] += on_base ? planar_radius_m : reach + m.basePose().translation().norm();
  }
  return L;
}

// Largest distance of a point of the box from the origin of frame X_WL (planar: from its z axis).
double radiusAbout(const Aabb& box_W, const Isometry3d& X_WL, bool planar) {
  double r = 0.0;
  for (int i = 0; i < 8; ++i) {
    const Vector3d c((i & 1) ? box_W.max_m.x() : box_W.min_m.x(), (i & 2) ? box_W.max_m.y() : box_W.min_m.y(),
                     (i & 4) ? box_W.max_m.z() : box_W.min_m.z());
    const Vector3d p_L = X_WL.inverse() * c;
    r = std::max(r, planar ? p_L.head<2>().norm() : p_L.norm());
  }
  return r;
}

}  // namespace

double ClearanceModel::segmentMotionBound(int body, const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  return (pointSpeedBound(body).array() * (b - a).array().abs()).sum();
}

// ---- SceneClearance ----

double SceneClearance::segmentMotionBound(int body, const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  const Eigen::VectorXd& L = bodies_[body].L;
  if (!planar_) return (L.array() * (b - a).array().abs()).sum();
  // speedBound adds exactly 1 to L_0 and L_1 for the base's translation; anything above 1 is
  // another contribution and keeps its per-dof term.
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  double s = std::hypot(dx, dy) + (L[0] - 1.0) * std::abs(dx) + (L[1] - 1.0) * std::abs(dy);
  for (Eigen::Index j = 2; j < L.size(); ++j) s += L[j] * std::abs(b[j] - a[j]);
  return s;
}

SceneClearance::SceneClearance(CollisionScene& scene, RobotId robot, std::vector<std::pair<BodyId, int>> attached)
    : scene_(scene), robot_(robot), model_(scene.robotModel(robot)) {
  // Radii from world AABBs, tightest with a planar base turned to theta = 0 (restored below).
  const Eigen::VectorXd q0 = scene.robotConfiguration(robot);
  const bool planar = model_.baseType() == BaseType::Planar;
  planar_ = planar;
  Eigen::VectorXd q = q0;
  if (planar) q[2] = 0.0;
  scene.setRobotConfiguration(robot, q);
  const std::vector<Isometry3d> X_WL = model_.forwardKinematics(q);
  const Isometry3d X_WBase = planar ? poseFromPlanar(q[0], q[1], 0.0) : Isometry3d::Identity();
  auto add = [&](BodyId b, int link) {
    Moving mv;
    mv.id = b;
    mv.link = link;
    const Aabb box = scene.bodyBounds(b);
    mv.radius_m = radiusAbout(box, scene.bodyPose(b), false);
    mv.L = speedBound(model_, link, radiusAbout(box, X_WL[link], false), radiusAbout(box, X_WBase, true));
    bodies_.push_back(mv);
  };
  for (BodyId b : scene.robotBodies(robot)) add(b, scene.linkOf(b));
  for (const auto& [b, link] : attached) {
    if (link < 0 || link >= static_cast<int>(model_.links().size()))
      throw GeometryError("SceneClearance: attached body '" + scene.bodyName(b) + "' on a link that does not exist");
    add(b, link);
  }
  scene.setRobotConfiguration(robot, q0);
}

void SceneClearance::setFloorBounds(const Vector2d& floor_min_m, const Vector2d& floor_max_m) {
  has_floor_ = true;
  floor_min_m_ = floor_min_m;
  floor_max_m_ = floor_max_m;
}

int SceneClearance::numDofs() const { return model_.numDofs(); }
const Eigen::VectorXd& SceneClearance::lowerLimits() const { return model_.lowerLimits(); }
const Eigen::VectorXd& SceneClearance::upperLimits() const { return model_.upperLimits(); }

int SceneClearance::linkOfBody(BodyId b) const {
  for (const Moving& m : bodies_)
    if (m.id == b) return m.link;
  return -1;
}

Eigen::MatrixXd SceneClearance::pointJacobian(const Eigen::VectorXd& q, int link, const Vector3d& p_W) const {
  return model_.pointJacobian(q, link, p_W).bottomRows<3>();
}

void SceneClearance::distances(const Eigen::VectorXd& q, Eigen::VectorXd& d, Eigen::MatrixXd* G) const {
  const int n = model_.numDofs();
  scene_.setRobotConfiguration(robot_, q);
  d.resize(numBodies());
  if (G) G->setZero(numBodies(), n);
  for (int k = 0; k < numBodies(); ++k) {
    const Moving& mv = bodies_[k];
    DistanceResult r = scene_.minDistance(mv.id);
    d[k] = r.distance_m;
    // The floor's edges count as obstacles: the gap of the body's bounds to them (as 1-Lipschitz
    // in the body's point positions as a distance). Gradient by central differences. The gap of
    // the body's bounding ball is a lower bound of it: where that is at least d, the floor is not
    // the closest and the exact bounds (of a mesh: every vertex) are not needed.
    if (has_floor_ && floorGapLowerBound(mv) < d[k]) {
      const double gap = floorGap(mv.id);
      if (gap < d[k]) {
        d[k] = gap;
        if (G) {
          const double h = 1e-6;
          for (int j = 0; j < n; ++j) {
            Eigen::VectorXd qp = q, qm = q;
            qp[j] += h;
            qm[j] -= h;
            scene_.setRobotConfiguration(robot_, qp);
            const double gp = floorGap(mv.id);
            scene_.setRobotConfiguration(robot_, qm);
            (*G)(k, j) = (gp - floorGap(mv.id)) / (2 * h);
          }
          scene_.setRobotConfiguration(robot_, q);
        }
        continue;
      }
    }
    if (!G || r.b < 0 || !std::isfinite(r.distance_m)) continue;
    BodyId other = r.b;
    Vector3d p_a = r.p_W_a, p_b = r.p_W_b;
    if (r.a != mv.id) {
      other = r.a;
      std::swap(p_a, p_b);
    }
    // Moving body k along n increases the distance: n points from the other body to k when
    // separated, the other way when penetrating (witnesses are then the deepest points).
    Vector3d normal = p_a - p_b;
    const double len = normal.norm();
    if (len > 1e-9) {
      normal /= len;
      if (r.distance_m < 0) normal = -normal;
      Eigen::RowVectorXd g = normal.transpose() * pointJacobian(q, mv.link, p_a);
      const int other_link = linkOfBody(other);
      if (other_link >= 0) g -= normal.transpose() * pointJacobian(q, other_link, p_b);
      G->row(k) = g;
    } else {
      // Touching: no direction from the witnesses; central differences of this pair's distance.
      const double h = 1e-5;
      for (int j = 0; j < n; ++j) {
        Eigen::VectorXd qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        scene_.setRobotConfiguration(robot_, qp);
        const double dp = scene_.distance(mv.id, other).distance_m;
        scene_.setRobotConfiguration(robot_, qm);
        const double dm = scene_.distance(mv.id, other).distance_m;
        (*G)(k, j) = (dp - dm) / (2 * h);
      }
      scene_.setRobotConfiguration(robot_, q);
    }
  }
}

double SceneClearance::floorGapLowerBound(const Moving& mv) const {
  const Vector3d c = scene_.bodyPose(mv.id).translation();
  const double r = mv.radius_m;
  return std::min({c.x() - r - floor_min_m_.x(), c.y() - r - floor_min_m_.y(), floor_max_m_.x() - (c.x() + r),
                   floor_max_m_.y() - (c.y() + r)});
}

double SceneClearance::floorGap(BodyId b) const {
  const Aabb box = scene_.bodyBounds(b);
  return std::min({box.min_m.x() - floor_min_m_.x(), box.min_m.y() - floor_min_m_.y(), floor_max_m_.x() - box.max_m.x(),
                   floor_max_m_.y() - box.max_m.y()});
}

bool SceneClearance::collisionFree(const Eigen::VectorXd& q) const {
  scene_.setRobotConfiguration(robot_, q);
  for (const Moving& mv : bodies_) {
    // The bounding ball inside the floor: so are the exact bounds.
    if (has_floor_ && floorGapLowerBound(mv) < 0.0) {
      const Aabb box = scene_.bodyBounds(mv.id);
      if (box.min_m.x() < floor_min_m_.x() || box.min_m.y() < floor_min_m_.y() || box.max_m.x() > floor_max_m_.x() ||
          box.max_m.y() > floor_max_m_.y())
        return false;
    }
    if (!scene_.findCollisions(mv.id).empty()) return false;
  }
  return true;
}

}  // namespace weave::geometry
