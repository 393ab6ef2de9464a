// SceneClearance (trajectory.h): the clearance of a robot and what it carries on a
// CollisionScene, with gradients from the witness points, and the point-speed bounds the
// smoother's clearance certificate uses.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "weave/geometry/trajectory.h"

namespace weave::geometry {
namespace {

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

// Points whose convex hull holds every geometry (in the frame the geometries are posed in):
// vertices of meshes, boxes and prisms, corners of the bounds of cylinders and spheres.
std::vector<Vector3d> hullPoints(const std::vector<Geometry>& geometries) {
  std::vector<Vector3d> out;
  auto corners = [&](const Aabb& b) {
    for (int i = 0; i < 8; ++i)
      out.emplace_back((i & 1) ? b.max_m.x() : b.min_m.x(), (i & 2) ? b.max_m.y() : b.min_m.y(),
                       (i & 4) ? b.max_m.z() : b.min_m.z());
  };
  for (const Geometry& g : geometries) {
    if (const auto* mesh = std::get_if<Mesh>(&g.shape)) {
      if (mesh->mesh)
        for (const Vector3d& v : mesh->mesh->vertices_m) out.push_back(g.X_BG * v);
    } else if (const auto* box = std::get_if<Box>(&g.shape)) {
      for (int i = 0; i < 8; ++i)
        out.push_back(g.X_BG * Vector3d(((i & 1) ? 0.5 : -0.5) * box->size_m.x(), ((i & 2) ? 0.5 : -0.5) * box->size_m.y(),
                                        ((i & 4) ? 0.5 : -0.5) * box->size_m.z()));
    } else if (const auto* prism = std::get_if<Prism>(&g.shape)) {
      for (const Vector2d& v : prism->polygon_m)
        for (double z : {-0.5 * prism->height_m, 0.5 * prism->height_m}) out.push_back(g.X_BG * Vector3d(v.x(), v.y(), z));
    } else {
      corners(boundsOf(g.shape, g.X_BG));
    }
  }
  return out;
}

}  // namespace

Eigen::VectorXd ClearanceModel::pointSpeedBoundIn(int body, const Eigen::VectorXd&, const Eigen::VectorXd&) const {
  return pointSpeedBound(body);
}

void ClearanceModel::distancesOf(const Eigen::VectorXd& q, const std::vector<char>& wanted, Eigen::VectorXd& d,
                                 Eigen::MatrixXd* G) const {
  distances(q, d, G);
  for (Eigen::Index k = 0; k < d.size(); ++k)
    if (!wanted[static_cast<std::size_t>(k)]) {
      d[k] = std::numeric_limits<double>::quiet_NaN();
      if (G) G->row(k).setZero();
    }
}

double ClearanceModel::segmentMotionBound(int body, const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  const Eigen::VectorXd L = pointSpeedBoundIn(body, a.cwiseMin(b), a.cwiseMax(b));
  return (L.array() * (b - a).array().abs()).sum();
}

bool ClearanceModel::sweptDistances(const Eigen::VectorXd&, const Eigen::VectorXd&, const std::vector<char>&,
                                    Eigen::VectorXd&, Eigen::MatrixXd*, Eigen::MatrixXd*) const {
  return false;
}

double ClearanceModel::termFloor(int, double) const { return -std::numeric_limits<double>::infinity(); }

double ClearanceModel::chordDeviation(int, const Eigen::VectorXd& motion, Eigen::VectorXd* gradient) const {
  if (gradient) gradient->setZero(motion.size());
  return std::numeric_limits<double>::infinity();
}

void ClearanceModel::segmentBounds(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, const std::vector<char>& wanted,
                                   Eigen::VectorXd& bound, Eigen::MatrixXd* G0, Eigen::MatrixXd* G1) const {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  if (!sweptDistances(q0, q1, wanted, bound, G0, G1)) {
    bound.setConstant(numTerms(), kNone);
    if (G0) G0->setZero(numTerms(), numDofs());
    if (G1) G1->setZero(numTerms(), numDofs());
    return;
  }
  const Eigen::VectorXd dq = q1 - q0, motion = dq.cwiseAbs();
  Eigen::VectorXd g;
  for (int k = 0; k < numTerms(); ++k) {
    if (!(bound[k] > kNone) || !std::isfinite(bound[k])) continue;
    bound[k] -= chordDeviation(k, motion, G0 || G1 ? &g : nullptr);
    if (!G0 && !G1) continue;
    const Eigen::VectorXd signed_g = g.cwiseProduct(dq.cwiseSign());  // d rho / d dq
    if (G0) G0->row(k) += signed_g.transpose();
    if (G1) G1->row(k) -= signed_g.transpose();
  }
}

// ---- SceneClearance ----

// How far any point of a body on `link` (within radius_m of the link frame's origin, and within
// planar_radius_m of a planar base's z axis) moves per unit of each dof, as a sum over the joints
// between the link and the root (see trajectory.h). `chain` gets the moving joints, link first,
// each with its term of the sum.
Eigen::VectorXd SceneClearance::speedBound(const RobotModel& m, int link, double radius_m, double planar_radius_m,
                                           std::vector<ChainJoint>& chain) {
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
    if (J.type != JointType::Fixed && (J.dof >= 0 || J.mimic_dof >= 0))
      chain.push_back({j, J.dof >= 0 ? J.dof : J.mimic_dof, J.dof >= 0 ? 1.0 : std::abs(J.mimic_multiplier),
                       J.type == JointType::Prismatic, per_unit});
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

Eigen::VectorXd SceneClearance::pointSpeedBoundIn(int term, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const {
  const int n = model_.numDofs();
  if (term < 0 || term >= numTerms())
    throw GeometryError("SceneClearance::pointSpeedBoundIn: no clearance term " + std::to_string(term));
  if (lo.size() != n || hi.size() != n)
    throw GeometryError("SceneClearance::pointSpeedBoundIn: box of " + std::to_string(lo.size()) + " and " +
                        std::to_string(hi.size()) + " entries, expected " + std::to_string(n));
  const TermData& t = terms_[term];
  // Centre c and half widths h; a dof without a finite interval gets h = inf (its terms fall
  // back to the static bound) and any finite centre.
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n), h(n);
  for (int d = 0; d < n; ++d) {
    if (std::isfinite(lo[d]) && std::isfinite(hi[d])) {
      if (lo[d] > hi[d])
        throw GeometryError("SceneClearance::pointSpeedBoundIn: dof " + std::to_string(d) + " has lower bound " +
                            std::to_string(lo[d]) + " above upper bound " + std::to_string(hi[d]));
      c[d] = 0.5 * (lo[d] + hi[d]);
      h[d] = 0.5 * (hi[d] - lo[d]);
    } else {
      c[d] = std::isfinite(lo[d]) ? lo[d] : std::isfinite(hi[d]) ? hi[d] : 0.0;
      h[d] = std::numeric_limits<double>::infinity();
    }
  }
  const Moving& ma = bodies_[t.body_a];
  if (t.body_b < 0 && ma.chain.empty()) return t.L;
  // The distances below do not depend on the planar base's pose (a rigid motion that keeps the
  // base's z axis vertical through (x, y)): evaluate at the origin.
  if (planar_) c.head<3>().setZero();
  if (fk_q_.size() != n || fk_q_ != c) {
    fk_q_ = c;
    fk_X_WL_ = model_.forwardKinematics(c);
  }
  Eigen::VectorXd L = Eigen::VectorXd::Zero(n);
  if (t.body_b >= 0) {  // two bodies: their motion relative to the common link
    addChainBoundIn(ma, t.below_a, h, L, nullptr);
    addChainBoundIn(bodies_[t.body_b], t.below_b, h, L, nullptr);
    return L;
  }
  double theta_m = ma.L.size() > 2 && planar_ ? ma.L[2] : 0.0;
  addChainBoundIn(ma, ma.chain.size(), h, L, planar_ ? &theta_m : nullptr);
  if (planar_) {
    L[0] = ma.L[0];  // translation: 1 per m (speedBound)
    L[1] = ma.L[1];
    L[2] = theta_m;
  }
  return L;
}

void SceneClearance::addChainBoundIn(const Moving& mv, std::size_t below, const Eigen::VectorXd& h, Eigen::VectorXd& L,
                                     double* theta_m) const {
  // From the link towards the root, for each ball: the distance of its centre from joint j's axis
  // depends only on the joints after j (distal of it), and the centre moves relative to j's frame
  // over the box by at most `growth_m`, the sum of the bounds found for the joints after j times
  // their half widths (each holds at every configuration of the box, so on the straight path from
  // c to any of them). Distance to an axis is 1-Lipschitz: every point of the body is within the
  // radius of that bound. Each joint keeps the least of its static term and each ball's. The
  // first `below` joints only need the joints after them: the same terms as for the whole chain.
  std::vector<double> term(below, std::numeric_limits<double>::infinity());
  for (const auto& [p_LC, r_m] : mv.balls_L) {
    const Vector3d c_W = fk_X_WL_[mv.link] * p_LC;
    double growth_m = 0.0;
    for (std::size_t i = 0; i < below; ++i) {
      const ChainJoint& cj = mv.chain[i];
      double centre_speed = 1.0;  // prismatic: per unit of the joint's value
      if (!cj.prismatic) {
        const Joint& J = model_.joints()[cj.joint];
        const Isometry3d X_WJ = fk_X_WL_[J.parent_link] * J.X_PJ;
        const Vector3d axis_W = (X_WJ.linear() * J.axis_J).normalized();
        const Vector3d v = c_W - X_WJ.translation();
        centre_speed = (v - v.dot(axis_W) * axis_W).norm() + growth_m;
        term[i] = std::min(term[i], cj.scale * (centre_speed + r_m));
      }
      const double dh = h[cj.column];  // 0: the joint does not move over the box
      if (dh > 0.0 && cj.scale * centre_speed > 0.0)
        growth_m = std::isfinite(dh) ? growth_m + cj.scale * centre_speed * dh : std::numeric_limits<double>::infinity();
    }
    // A planar base's rotation: the distance from its z axis (through the origin at c).
    if (theta_m) *theta_m = std::min(*theta_m, c_W.head<2>().norm() + growth_m + r_m);
  }
  for (std::size_t i = 0; i < below; ++i) {
    const ChainJoint& cj = mv.chain[i];
    L[cj.column] += cj.prismatic ? cj.scale : std::min(cj.scale * cj.reach_m, term[i]);
  }
}

double SceneClearance::segmentMotionBound(int term, const Eigen::VectorXd& a, const Eigen::VectorXd& b) const {
  const Eigen::VectorXd L = pointSpeedBoundIn(term, a.cwiseMin(b), a.cwiseMax(b));
  if (!planar_ || terms_[term].body_b >= 0) return (L.array() * (b - a).array().abs()).sum();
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
  auto add = [&](BodyId b, int link, const std::vector<Geometry>* geometry_L) {
    Moving mv;
    mv.id = b;
    mv.link = link;
    const Aabb box = scene.bodyBounds(b);
    mv.radius_m = radiusAbout(box, scene.bodyPose(b), false);
    const double radius_link_m = radiusAbout(box, X_WL[link], false);
    mv.L = speedBound(model_, link, radius_link_m, radiusAbout(box, X_WBase, true), mv.chain);
    // Balls for pointSpeedBoundIn: about the link origin, and about the world box's centre or
    // (links) the centre of the link-frame box of the geometry's vertices, whichever is smaller.
    const Vector3d c_W = 0.5 * (box.min_m + box.max_m);
    std::pair<Vector3d, double> origin{Vector3d::Zero(), radius_link_m};
    std::pair<Vector3d, double> centre{X_WL[link].inverse() * c_W, 0.5 * (box.max_m - box.min_m).norm()};
    if (geometry_L) {
      const std::vector<Vector3d> p_L = hullPoints(*geometry_L);
      Aabb box_L;
      for (const Vector3d& p : p_L) box_L.extend(p);
      const Vector3d c_L = 0.5 * (box_L.min_m + box_L.max_m);
      double r_origin = 0.0, r_centre = 0.0;
      for (const Vector3d& p : p_L) {
        r_origin = std::max(r_origin, p.norm());
        r_centre = std::max(r_centre, (p - c_L).norm());
      }
      origin.second = std::min(origin.second, r_origin);
      if (!p_L.empty() && r_centre < centre.second) centre = {c_L, r_centre};
    }
    mv.balls_L = {origin, centre};
    if (planar) mv.planar_reach_m = mv.L[2];
    mv.robot_link = geometry_L != nullptr;
    bodies_.push_back(mv);
  };
  for (BodyId b : scene.robotBodies(robot)) add(b, scene.linkOf(b), &model_.links()[scene.linkOf(b)].collision);
  for (const auto& [b, link] : attached) {
    if (link < 0 || link >= static_cast<int>(model_.links().size()))
      throw GeometryError("SceneClearance: attached body '" + scene.bodyName(b) + "' on a link that does not exist");
    add(b, link, nullptr);
  }
  scene.setRobotConfiguration(robot, q0);
  for (const Moving& mv : bodies_) moving_ids_.push_back(mv.id);
  std::sort(moving_ids_.begin(), moving_ids_.end());
  for (int k = 0; k < numMovingBodies(); ++k) {
    TermData t;
    t.what = {bodies_[k].id, -1, -1};
    t.body_a = k;
    t.below_a = bodies_[k].chain.size();
    t.L = bodies_[k].L;
    terms_.push_back(t);
  }
  // Pairs: the chains (link first) share their joints above the common link, a suffix of both.
  for (int i = 0; i < numMovingBodies(); ++i)
    for (int k = i + 1; k < numMovingBodies(); ++k) {
      const Moving &a = bodies_[i], &b = bodies_[k];
      if (scene.isCollisionAllowed(a.id, b.id)) continue;
      std::size_t shared = 0;
      while (shared < a.chain.size() && shared < b.chain.size() &&
             a.chain[a.chain.size() - 1 - shared].joint == b.chain[b.chain.size() - 1 - shared].joint)
        ++shared;
      TermData t;
      t.body_a = i;
      t.body_b = k;
      t.below_a = a.chain.size() - shared;
      t.below_b = b.chain.size() - shared;
      // The common link: the child of the last shared joint (the root link when none is shared).
      int common = a.link;
      if (shared > 0) common = model_.joints()[a.chain[a.chain.size() - shared].joint].child_link;
      else
        while (model_.links()[common].parent_joint >= 0)
          common = model_.joints()[model_.links()[common].parent_joint].parent_link;
      t.what = {a.id, b.id, common};
      t.L = Eigen::VectorXd::Zero(model_.numDofs());
      for (const auto& [mv, below] : {std::pair{&a, t.below_a}, std::pair{&b, t.below_b}})
        for (std::size_t j = 0; j < below; ++j)
          t.L[mv->chain[j].column] += mv->chain[j].scale * mv->chain[j].reach_m;
      terms_.push_back(t);
    }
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

Eigen::MatrixXd SceneClearance::pointJacobian(const Eigen::VectorXd& q, const std::vector<Isometry3d>& X_WL, int link,
                                              const Vector3d& p_W) const {
  return model_.pointJacobian(q, X_WL, link, p_W).bottomRows<3>();
}

// d f / dq by central differences of step h, f evaluated with the robot at q +- h per dof; the
// robot is put back at q.
template <class F>
Eigen::RowVectorXd SceneClearance::centralDifferences(const Eigen::VectorXd& q, double h, F f) const {
  Eigen::RowVectorXd g(q.size());
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    Eigen::VectorXd qp = q, qm = q;
    qp[j] += h;
    qm[j] -= h;
    scene_.setRobotConfiguration(robot_, qp);
    const double fp = f();
    scene_.setRobotConfiguration(robot_, qm);
    g[j] = (fp - f()) / (2 * h);
  }
  scene_.setRobotConfiguration(robot_, q);
  return g;
}

void SceneClearance::distances(const Eigen::VectorXd& q, Eigen::VectorXd& d, Eigen::MatrixXd* G) const {
  distancesOf(q, std::vector<char>(terms_.size(), 1), d, G);
}

void SceneClearance::distancesOf(const Eigen::VectorXd& q, const std::vector<char>& wanted, Eigen::VectorXd& d,
                                 Eigen::MatrixXd* G) const {
  const int n = model_.numDofs();
  if (wanted.size() != terms_.size())
    throw GeometryError("SceneClearance::distancesOf: " + std::to_string(wanted.size()) + " flags for " +
                        std::to_string(terms_.size()) + " terms");
  scene_.setRobotConfiguration(robot_, q);
  d.setConstant(numTerms(), std::numeric_limits<double>::quiet_NaN());
  if (G) G->setZero(numTerms(), n);
  const std::vector<Isometry3d>& X_WL = scene_.robotLinkPoses(robot_);  // for the gradients
  for (int k = 0; k < numTerms(); ++k) {
    if (!wanted[k]) continue;
    const TermData& t = terms_[k];
    const Moving& mv = bodies_[t.body_a];
    const DistanceResult r = t.body_b < 0 ? scene_.minDistance(mv.id, DistanceMode::HullLowerBound, moving_ids_)
                                          : scene_.distance(mv.id, bodies_[t.body_b].id, DistanceMode::HullLowerBound);
    d[k] = r.distance_m;
    // The floor's edges count as obstacles: the gap of the body's bounds to them (as 1-Lipschitz
    // in the body's point positions as a distance). Gradient by central differences. The gap of
    // the body's bounding ball is a lower bound of it: where that is at least d, the floor is not
    // the closest and the exact bounds (of a mesh: every vertex) are not needed.
    if (t.body_b < 0 && has_floor_ && floorGapLowerBound(mv) < d[k]) {
      const double gap = floorGap(mv.id);
      if (gap < d[k]) {
        d[k] = gap;
        if (G) G->row(k) = centralDifferences(q, 1e-6, [&] { return floorGap(mv.id); });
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
    // Moving body a along n increases the distance: n points from the other body to a when
    // separated, the other way when penetrating (witnesses are then the deepest points).
    Vector3d normal = p_a - p_b;
    const double len = normal.norm();
    if (len > 1e-9) {
      normal /= len;
      if (r.distance_m < 0) normal = -normal;
      Eigen::RowVectorXd g = normal.transpose() * pointJacobian(q, X_WL, mv.link, p_a);
      const int other_link = linkOfBody(other);
      if (other_link >= 0) g -= normal.transpose() * pointJacobian(q, X_WL, other_link, p_b);
      G->row(k) = g;
    } else {
      // Touching: no direction from the witnesses; central differences of this pair's distance.
      G->row(k) = centralDifferences(q, 1e-5, [&] {
        return scene_.distance(mv.id, other, DistanceMode::HullLowerBound).distance_m;
      });
    }
  }
}

double SceneClearance::bodyChordDeviation(const Moving& mv, std::size_t below, bool with_base,
                                          const Eigen::VectorXd& motion, Eigen::VectorXd* gradient) const {
  // Joints root first: the planar base's rotation (no revolute joint before it), then the chain
  // from its root end (its entry below - 1 down to 0). With a_j = scale_j motion_j and R'_j the
  // reach (1 for a prismatic joint), joint j adds a_j (2 U_j R_j + after_j) if revolute and
  // a_j U_j if prismatic, where U_j sums a over the revolute joints before j and after_j sums
  // a_l R'_l over l >= j. Its derivative in a_l: the own factor, plus R'_l times the a of the
  // revolute joints at or before l (through after), plus, for a revolute l, the coefficients of
  // U of the joints after it (2 a_j R_j, or a_j): prefix and suffix sums, no allocation.
  const bool base = with_base && planar_;
  const std::size_t m = below + (base ? 1 : 0);
  struct J {
    int column;
    double a, reach_m;
    bool prismatic;
  };
  auto joint = [&](std::size_t i) {  // root first
    if (base && i == 0) return J{2, motion[2], mv.planar_reach_m, false};
    const ChainJoint& c = mv.chain[below - 1 - (i - (base ? 1 : 0))];
    return J{c.column, c.scale * motion[c.column], c.reach_m, c.prismatic};
  };
  double after = 0.0, coef_total = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    const J x = joint(i);
    after += x.a * x.reach_m;
    coef_total += x.prismatic ? x.a : 2 * x.a * x.reach_m;
  }
  double bound = 0.0, U = 0.0, prefix_rev = 0.0, coef_after = coef_total;
  for (std::size_t i = 0; i < m; ++i) {
    const J x = joint(i);
    const double own = x.prismatic ? U : 2 * U * x.reach_m + after;  // after: sum over l >= i
    bound += x.a * own;
    coef_after -= x.prismatic ? x.a : 2 * x.a * x.reach_m;  // now over the joints after i
    if (!x.prismatic) prefix_rev += x.a;
    if (gradient) {
      const double d_a = own + x.reach_m * prefix_rev + (x.prismatic ? 0.0 : coef_after);
      (*gradient)[x.column] += 0.125 * d_a * (base && i == 0 ? 1.0 : mv.chain[below - 1 - (i - (base ? 1 : 0))].scale);
    }
    after -= x.a * x.reach_m;
    if (!x.prismatic) U += x.a;
  }
  return 0.125 * bound;
}

double SceneClearance::chordDeviation(int term, const Eigen::VectorXd& motion, Eigen::VectorXd* gradient) const {
  if (term < 0 || term >= numTerms())
    throw GeometryError("SceneClearance::chordDeviation: no clearance term " + std::to_string(term));
  if (motion.size() != model_.numDofs())
    throw GeometryError("SceneClearance::chordDeviation: " + std::to_string(motion.size()) + " values for " +
                        std::to_string(model_.numDofs()) + " dofs");
  if (gradient) gradient->setZero(model_.numDofs());
  const TermData& t = terms_[term];
  if (t.body_b < 0) return bodyChordDeviation(bodies_[t.body_a], t.below_a, true, motion, gradient);
  return bodyChordDeviation(bodies_[t.body_a], t.below_a, false, motion, gradient) +
         bodyChordDeviation(bodies_[t.body_b], t.below_b, false, motion, gradient);
}

bool SceneClearance::sweptDistances(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, const std::vector<char>& wanted,
                                    Eigen::VectorXd& bound, Eigen::MatrixXd* G0, Eigen::MatrixXd* G1) const {
  const int n = model_.numDofs();
  if (wanted.size() != terms_.size() || q0.size() != n || q1.size() != n)
    throw GeometryError("SceneClearance::sweptDistances: " + std::to_string(wanted.size()) + " flags for " +
                        std::to_string(terms_.size()) + " terms, or configurations of the wrong size");
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  bound.setConstant(numTerms(), kNone);
  if (G0) G0->setZero(numTerms(), n);
  if (G1) G1->setZero(numTerms(), n);
  // The links and bodies at both ends, as the scene would place them (nothing is moved: the
  // swept queries take the poses). A segment's start is usually the last one's end: the two
  // configurations posed last are kept.
  const std::array<const Eigen::VectorXd*, 2> q{&q0, &q1};
  std::array<const Posed*, 2> at{};
  int used = -1;
  for (int e : {0, 1}) {
    int slot = -1;
    for (int s : {0, 1})
      if (posed_[s].q.size() == n && posed_[s].q == *q[e]) slot = s;
    if (slot < 0) {
      slot = used >= 0 ? 1 - used : next_posed_;
      Posed& p = posed_[slot];
      p.q = *q[e];
      p.X_WL = model_.forwardKinematics(p.q);
      p.X_WB.clear();
      for (const Moving& mv : bodies_) p.X_WB.push_back(scene_.bodyPoseWith(mv.id, robot_, p.X_WL));
    }
    used = slot;
    next_posed_ = 1 - slot;
    at[e] = &posed_[slot];
  }
  const std::array<const std::vector<Isometry3d>*, 2> X_WL{&at[0]->X_WL, &at[1]->X_WL};
  const std::array<const std::vector<Isometry3d>*, 2> X_WB{&at[0]->X_WB, &at[1]->X_WB};
  // The floor gap of body a's bounds at end e; the gap of its bounding ball first (as
  // distancesOf): only where that is below `than` are the exact bounds needed.
  auto floorGapAt = [&](int a, int e, double than) {
    const double ball = floorGapLowerBound(bodies_[a], (*X_WB[e])[a]);
    return ball >= than ? ball : floorGap(bodies_[a].id, (*X_WB[e])[a]);
  };
  for (int k = 0; k < numTerms(); ++k) {
    if (!wanted[k]) continue;
    const TermData& t = terms_[k];
    const Moving& mv = bodies_[t.body_a];
    SweptDistanceResult r;
    Isometry3d X_WC0 = Isometry3d::Identity(), X_WC1 = Isometry3d::Identity();
    if (t.body_b < 0) {
      r = scene_.sweptMinDistance(mv.id, (*X_WB[0])[t.body_a], (*X_WB[1])[t.body_a], moving_ids_);
    } else {
      const Moving& mb = bodies_[t.body_b];
      if (t.what.common_link >= 0) {
        X_WC0 = (*X_WL[0])[t.what.common_link];
        X_WC1 = (*X_WL[1])[t.what.common_link];
      }
      // A body with no joint below the common link does not move in its frame: one pose (the
      // two would differ by rounding and cost GJK twice the support calls).
      const Isometry3d XA0 = X_WC0.inverse() * (*X_WB[0])[t.body_a], XB0 = X_WC0.inverse() * (*X_WB[0])[t.body_b];
      const Isometry3d XA1 = t.below_a ? Isometry3d(X_WC1.inverse() * (*X_WB[1])[t.body_a]) : XA0;
      const Isometry3d XB1 = t.below_b ? Isometry3d(X_WC1.inverse() * (*X_WB[1])[t.body_b]) : XB0;
      r = scene_.sweptDistance(mv.id, XA0, XA1, mb.id, XB0, XB1);
    }
    if (!r.convex || !r.separated) continue;
    double value = r.distance_m;
    bool floor = false;
    std::array<double, 2> gap{0.0, 0.0};
    if (t.body_b < 0 && has_floor_) {
      gap = {floorGapAt(t.body_a, 0, value), floorGapAt(t.body_a, 1, value)};
      if (std::min(gap[0], gap[1]) < value) {
        value = std::min(gap[0], gap[1]);
        floor = true;
      }
    }
    if (!std::isfinite(value)) {
      bound[k] = value;  // nothing to measure against: +infinity
      continue;
    }
    bound[k] = value;
    if (!G0 && !G1) continue;
    Eigen::RowVectorXd g0 = Eigen::RowVectorXd::Zero(n), g1 = Eigen::RowVectorXd::Zero(n);
    if (floor) {
      // The smaller gap's end, by central differences (as distancesOf).
      const int e = gap[0] <= gap[1] ? 0 : 1;
      (e == 0 ? g0 : g1) = centralDifferences(*q[e], 1e-6, [&] { return floorGap(mv.id); });
    } else {
      // n from b's witness to a's (a moving away along it increases the distance), in F (the
      // world, or the common link at each end: the parts at end e are turned into the world
      // with that end's X_WC).
      const Vector3d p_a = r.weight_a[0] * r.p_a_at[0] + r.weight_a[1] * r.p_a_at[1];
      const Vector3d p_b = r.weight_b[0] * r.p_b_at[0] + r.weight_b[1] * r.p_b_at[1];
      Vector3d normal_F = p_a - p_b;
      const double len = normal_F.norm();
      if (len > 1e-12) {
        normal_F /= len;
        const int link_b = t.body_b >= 0 ? bodies_[t.body_b].link : -1;
        // Columns of the joints between the common link and the bodies (a pair's distance
        // depends on no others).
        Eigen::RowVectorXd mask = Eigen::RowVectorXd::Ones(n);
        if (t.body_b >= 0) {
          mask.setZero();
          for (std::size_t j = 0; j < t.below_a; ++j) mask[mv.chain[j].column] = 1.0;
          for (std::size_t j = 0; j < t.below_b; ++j) mask[bodies_[t.body_b].chain[j].column] = 1.0;
        }
        for (int e : {0, 1}) {
          const Isometry3d& X_WC = e == 0 ? X_WC0 : X_WC1;
          const Vector3d n_W = X_WC.linear() * normal_F;
          Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(n);
          if (r.weight_a[e] > 0)
            g += r.weight_a[e] * n_W.transpose() * pointJacobian(*q[e], *X_WL[e], mv.link, X_WC * r.p_a_at[e]);
          if (link_b >= 0 && r.weight_b[e] > 0)
            g -= r.weight_b[e] * n_W.transpose() * pointJacobian(*q[e], *X_WL[e], link_b, X_WC * r.p_b_at[e]);
          (e == 0 ? g0 : g1) = g.cwiseProduct(mask);
        }
      }
    }
    if (G0) G0->row(k) = g0;
    if (G1) G1->row(k) = g1;
  }
  return true;
}

double SceneClearance::floorGapLowerBound(const Moving& mv) const {
  return floorGapLowerBound(mv, scene_.bodyPose(mv.id));
}

double SceneClearance::floorGapLowerBound(const Moving& mv, const Isometry3d& X_WB) const {
  const Vector3d c = X_WB.translation();
  const double r = mv.radius_m;
  return std::min({c.x() - r - floor_min_m_.x(), c.y() - r - floor_min_m_.y(), floor_max_m_.x() - (c.x() + r),
                   floor_max_m_.y() - (c.y() + r)});
}

double SceneClearance::floorGap(BodyId b) const { return floorGap(b, scene_.bodyPose(b)); }

double SceneClearance::floorGap(BodyId b, const Isometry3d& X_WB) const {
  const Aabb box = scene_.bodyBounds(b, X_WB);
  return std::min({box.min_m.x() - floor_min_m_.x(), box.min_m.y() - floor_min_m_.y(), floor_max_m_.x() - box.max_m.x(),
                   floor_max_m_.y() - box.max_m.y()});
}

// Most dofs a floor is searched over, and most distance queries per search: a pair of the
// Panda's links two joints apart takes tens to a few hundred at a 3 mm threshold.
constexpr std::size_t kFloorDofs = 2;
constexpr int kFloorQueries = 3000;

double SceneClearance::termFloor(int term, double threshold_m) const {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  if (term < 0 || term >= numTerms())
    throw GeometryError("SceneClearance::termFloor: no clearance term " + std::to_string(term));
  const TermData& t = terms_[term];
  const int n = model_.numDofs();
  // The dofs the term depends on: a pair's joints below its common link; a body's whole chain
  // against the world (not on a planar base, whose translation has no bounds).
  std::vector<int> cols;
  auto addColumns = [&](const Moving& mv, std::size_t below) {
    for (std::size_t j = 0; j < below; ++j)
      if (std::find(cols.begin(), cols.end(), mv.chain[j].column) == cols.end()) cols.push_back(mv.chain[j].column);
  };
  addColumns(bodies_[t.body_a], t.below_a);
  if (t.body_b >= 0) addColumns(bodies_[t.body_b], t.below_b);
  else if (planar_) return kNone;
  if (cols.size() > kFloorDofs) return kNone;
  std::sort(cols.begin(), cols.end());
  const bool cached = t.body_b >= 0 && link_pair_floors_ && bodies_[t.body_a].robot_link && bodies_[t.body_b].robot_link;
  const std::tuple<BodyId, BodyId, double> key{t.what.a, t.what.b, threshold_m};
  if (cached)
    if (auto it = link_pair_floors_->find(key); it != link_pair_floors_->end()) return it->second;
  // The box of those dofs (a continuous joint: one turn); every other dof at the middle of its
  // limits (or 0), so that the queries do not depend on where the robot was left.
  const Eigen::VectorXd &lower = model_.lowerLimits(), &upper = model_.upperLimits();
  Eigen::VectorXd q(n);
  for (int d = 0; d < n; ++d)
    q[d] = std::isfinite(lower[d]) && std::isfinite(upper[d]) ? 0.5 * (lower[d] + upper[d]) : 0.0;
  struct Box {
    Eigen::VectorXd lo, hi;  // n entries; equal outside cols
  };
  Box all{q, q};
  for (int c : cols) {
    bool continuous = false, other = false;  // the dof drives continuous joints only (no mimic)
    for (const Joint& J : model_.joints()) {
      if (J.dof != c && J.mimic_dof != c) continue;
      if (J.type == JointType::Continuous && J.dof == c) continuous = true;
      else other = true;
    }
    continuous = continuous && !other;
    if (continuous && !std::isfinite(lower[c]) && !std::isfinite(upper[c])) {
      all.lo[c] = -M_PI;
      all.hi[c] = M_PI;
    } else if (std::isfinite(lower[c]) && std::isfinite(upper[c])) {
      all.lo[c] = lower[c];
      all.hi[c] = upper[c];
    } else {
      return kNone;
    }
  }
  std::vector<char> wanted(terms_.size(), 0);
  wanted[term] = 1;
  Eigen::VectorXd d;
  // A pair's distance at c: its two bodies posed by forward kinematics in the frame of their
  // common link (nothing in the scene moves; the scene's hull distance, as a swept query of one
  // pose); a term against the world, or a piece that is not convex, by distancesOf.
  auto distanceAt = [&](const Eigen::VectorXd& c) {
    if (t.body_b >= 0) {
      const std::vector<Isometry3d> X_WL = model_.forwardKinematics(c);
      const Isometry3d X_CW =
          t.what.common_link >= 0 ? Isometry3d(X_WL[t.what.common_link].inverse()) : Isometry3d::Identity();
      const Isometry3d X_CA = X_CW * scene_.bodyPoseWith(t.what.a, robot_, X_WL);
      const Isometry3d X_CB = X_CW * scene_.bodyPoseWith(t.what.b, robot_, X_WL);
      const SweptDistanceResult r = scene_.sweptDistance(t.what.a, X_CA, X_CA, t.what.b, X_CB, X_CB);
      if (r.convex) return r.separated ? r.distance_m : kNone;  // touching or overlapping: below any threshold
    }
    distancesOf(c, wanted, d, nullptr);
    return d[term];
  };
  scene_.forgetDistanceWarmStarts();
  double floor = std::numeric_limits<double>::infinity();
  int queries = 0;
  std::vector<Box> stack{all};
  while (!stack.empty() && floor > kNone) {
    Box b = std::move(stack.back());
    stack.pop_back();
    const Eigen::VectorXd c = 0.5 * (b.lo + b.hi);
    const double d_c = distanceAt(c);
    ++queries;
    if (!(d_c >= threshold_m)) {
      floor = kNone;
      break;
    }
    const Eigen::VectorXd L = pointSpeedBoundIn(term, b.lo, b.hi);
    double drop = 0.0, largest = -1.0;
    int split = -1;
    for (int col : cols) {
      const double x = L[col] * 0.5 * (b.hi[col] - b.lo[col]);
      drop += x;
      if (x > largest) {
        largest = x;
        split = col;
      }
    }
    if (d_c - drop >= threshold_m) {
      floor = std::min(floor, d_c - drop);
      continue;
    }
    if (queries >= kFloorQueries) {
      floor = kNone;
      break;
    }
    Box upper_half = b;
    b.hi[split] = upper_half.lo[split] = c[split];
    stack.push_back(std::move(upper_half));
    stack.push_back(std::move(b));
  }
  scene_.forgetDistanceWarmStarts();
  if (cached) (*link_pair_floors_)[key] = floor;
  return floor;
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
