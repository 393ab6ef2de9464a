// SceneClearance's point-speed bounds: the configuration-dependent bound over a box
// (pointSpeedBoundIn) and the segment bound built on it (segmentMotionBound) hold for every point
// of every moving body, checked against forward kinematics of the bodies' collision geometry
// (every mesh vertex, box corner, prism vertex; rims of cylinders) and points inside it.
#include "weave/geometry/trajectory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "support/clearance_test_util.h"
#include "weave/geometry/collision_scene.h"
#include "weave/geometry/robot_model.h"

namespace weave::geometry {
namespace {

const std::string kPandaUrdf = WEAVE_SOURCE_DIR "/examples/robots/franka_panda/panda.urdf";
constexpr double kInf = std::numeric_limits<double>::infinity();

// Points of a shape posed at X_BG, in frame B.
void appendPoints(const Geometry& g, std::vector<Vector3d>& out_B) {
  std::vector<Vector3d> p_G;
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, Box>) {
          for (int i = 0; i < 8; ++i)
            p_G.emplace_back(((i & 1) ? 0.5 : -0.5) * s.size_m.x(), ((i & 2) ? 0.5 : -0.5) * s.size_m.y(),
                             ((i & 4) ? 0.5 : -0.5) * s.size_m.z());
        } else if constexpr (std::is_same_v<T, Cylinder>) {
          for (int i = 0; i < 32; ++i)
            for (double z : {-0.5 * s.length_m, 0.5 * s.length_m})
              p_G.emplace_back(s.radius_m * std::cos(2 * M_PI * i / 32), s.radius_m * std::sin(2 * M_PI * i / 32), z);
        } else if constexpr (std::is_same_v<T, Sphere>) {
          for (int i = 0; i < 27; ++i) {
            const Vector3d d(i % 3 - 1.0, (i / 3) % 3 - 1.0, i / 9 - 1.0);
            if (d.norm() > 0) p_G.push_back(s.radius_m * d.normalized());
          }
        } else if constexpr (std::is_same_v<T, Mesh>) {
          p_G = s.mesh->vertices_m;
        } else if constexpr (std::is_same_v<T, Prism>) {
          for (const Vector2d& v : s.polygon_m)
            for (double z : {-0.5 * s.height_m, 0.5 * s.height_m}) p_G.emplace_back(v.x(), v.y(), z);
        }
      },
      g.shape);
  for (const Vector3d& p : p_G) out_B.push_back(g.X_BG * p);
}

// Points of one moving body in the frame of the link that moves it.
struct BodyPoints {
  int link = -1;
  std::vector<Vector3d> p_L;
};

// The points of a clearance term's bodies (one against the world, or two) and the frame the
// term's bound is for.
struct TermPoints {
  std::vector<BodyPoints> bodies;
  int frame_link = -1;
};

// A robot in a scene, with boxes it holds; the points of every SceneClearance body.
struct Rig {
  RobotModel model;
  CollisionScene scene;
  RobotId robot = -1;
  std::vector<std::pair<BodyId, int>> attached;
  std::vector<BodyPoints> attached_points;

  explicit Rig(RobotModel m) : model(std::move(m)) { robot = scene.addRobot(model); }

  // A box held by `link` at X_LB (link frame), attached at the current configuration.
  void attachBox(const std::string& name, int link, const Vector3d& size_m, const Isometry3d& X_LB) {
    const Isometry3d X_WL = model.forwardKinematics(scene.robotConfiguration(robot))[link];
    const Geometry box{Box{size_m}, Isometry3d::Identity()};
    const BodyId b = scene.addBody(name, BodyKind::Movable, {box}, X_WL * X_LB);
    scene.attach(b, robot, link);
    attached.push_back({b, link});
    BodyPoints bp{link, {}};
    std::vector<Vector3d> p_B;
    appendPoints(box, p_B);
    for (const Vector3d& p : p_B) bp.p_L.push_back(X_LB * p);
    attached_points.push_back(bp);
  }

  // Per moving body of the SceneClearance (by body id): every vertex of its geometry and points
  // inside it (the bounds are for the body's points; a link frame's origin need not be one, e.g.
  // for a carried box).
  std::map<BodyId, BodyPoints> movingPoints(const SceneClearance& c) const {
    std::map<BodyId, BodyPoints> out;
    const std::vector<BodyId>& links = scene.robotBodies(robot);
    for (int k = 0; k < c.numTerms(); ++k) {
      const BodyId b = c.term(k).a;
      if (c.term(k).b >= 0) continue;  // the terms against the world name every moving body
      BodyPoints bp;
      if (std::find(links.begin(), links.end(), b) != links.end()) {
        bp.link = scene.linkOf(b);
        for (const Geometry& g : model.links()[bp.link].collision) appendPoints(g, bp.p_L);
      } else {
        for (std::size_t i = 0; i < attached.size(); ++i)
          if (attached[i].first == b) bp = attached_points[i];
      }
      EXPECT_GE(bp.link, 0) << "body " << b;
      EXPECT_FALSE(bp.p_L.empty()) << "body " << b;
      // Points inside: the vertices' centroid and seeded convex combinations of vertex pairs.
      std::mt19937 rng(static_cast<std::uint32_t>(b));
      std::uniform_int_distribution<std::size_t> pick(0, bp.p_L.size() - 1);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      Vector3d centroid = Vector3d::Zero();
      for (const Vector3d& p : bp.p_L) centroid += p / double(bp.p_L.size());
      for (int i = 0; i < 20; ++i) {
        const double t = u(rng);
        bp.p_L.push_back(t * bp.p_L[pick(rng)] + (1 - t) * bp.p_L[pick(rng)]);
      }
      bp.p_L.push_back(centroid);
      out[b] = bp;
    }
    return out;
  }

  // Per term: the points whose motion bounds its distance's change, with the frame they move in
  // (the common link; -1: the world).
  std::vector<TermPoints> points(const SceneClearance& c) const {
    const std::map<BodyId, BodyPoints> moving = movingPoints(c);
    std::vector<TermPoints> out;
    for (int k = 0; k < c.numTerms(); ++k) {
      const SceneClearance::Term t = c.term(k);
      TermPoints tp;
      tp.frame_link = t.common_link;
      tp.bodies.push_back(moving.at(t.a));
      if (t.b >= 0) tp.bodies.push_back(moving.at(t.b));
      out.push_back(tp);
    }
    return out;
  }
};

// Per term: the largest path length of a point of each of its bodies in the term's frame while q
// moves linearly from a to b (summed over `steps` pieces), added over its bodies.
std::vector<double> travelled(const RobotModel& model, const std::vector<TermPoints>& terms, const Eigen::VectorXd& a,
                              const Eigen::VectorXd& b, int steps = 200) {
  std::vector<double> out(terms.size(), 0.0);
  std::vector<std::vector<std::vector<double>>> length(terms.size());
  std::vector<std::vector<std::vector<Vector3d>>> last(terms.size());
  for (int t = 0; t <= steps; ++t) {
    const std::vector<Isometry3d> X_WL = model.forwardKinematics(a + (b - a) * (double(t) / steps));
    for (std::size_t k = 0; k < terms.size(); ++k) {
      const Isometry3d X_FW =
          terms[k].frame_link >= 0 ? X_WL[terms[k].frame_link].inverse() : Isometry3d(Isometry3d::Identity());
      length[k].resize(terms[k].bodies.size());
      last[k].resize(terms[k].bodies.size());
      for (std::size_t m = 0; m < terms[k].bodies.size(); ++m) {
        const BodyPoints& bp = terms[k].bodies[m];
        if (t == 0) {
          length[k][m].assign(bp.p_L.size(), 0.0);
          last[k][m].resize(bp.p_L.size());
        }
        for (std::size_t i = 0; i < bp.p_L.size(); ++i) {
          const Vector3d p_F = X_FW * (X_WL[bp.link] * bp.p_L[i]);
          if (t > 0) length[k][m][i] += (p_F - last[k][m][i]).norm();
          last[k][m][i] = p_F;
        }
      }
    }
  }
  for (std::size_t k = 0; k < terms.size(); ++k)
    for (const auto& l : length[k]) out[k] += *std::max_element(l.begin(), l.end());
  return out;
}

// Speed of each point of the body per unit of each dof at q (points x dofs): |v_o + w x (p - o)|
// from the Jacobian at the link frame's origin o; relative to link `frame_link` (-1: the world),
// where the dofs that move that link move the point with it (speed 0).
Eigen::MatrixXd pointSpeeds(const RobotModel& model, const BodyPoints& body, const Eigen::VectorXd& q,
                            int frame_link = -1) {
  const std::vector<Isometry3d> X_WL_all = model.forwardKinematics(q);
  const Isometry3d X_WL = X_WL_all[body.link];
  const Eigen::Matrix<double, 6, Eigen::Dynamic> J = model.pointJacobian(q, body.link, X_WL.translation());
  std::vector<char> shared(static_cast<std::size_t>(model.numDofs()), 0);
  if (frame_link >= 0) {
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J_F =
        model.pointJacobian(q, frame_link, X_WL_all[frame_link].translation());
    for (int j = 0; j < model.numDofs(); ++j) shared[j] = J_F.col(j).norm() > 0;
  }
  Eigen::MatrixXd speed(body.p_L.size(), model.numDofs());
  for (std::size_t i = 0; i < body.p_L.size(); ++i) {
    const Vector3d r_W = X_WL.linear() * body.p_L[i];
    for (int j = 0; j < model.numDofs(); ++j)
      speed(i, j) = shared[j] ? 0.0 : (J.block<3, 1>(3, j) + J.block<3, 1>(0, j).cross(r_W)).norm();
  }
  return speed;
}

// Per dof, the largest speed of a point of each of the term's bodies in its frame, added.
Eigen::RowVectorXd termSpeeds(const RobotModel& model, const TermPoints& term, const Eigen::VectorXd& q) {
  Eigen::RowVectorXd out = Eigen::RowVectorXd::Zero(model.numDofs());
  for (const BodyPoints& bp : term.bodies) out += pointSpeeds(model, bp, q, term.frame_link).colwise().maxCoeff();
  return out;
}

// Seeded random boxes inside the joint limits (a planar base's x, y in [-2, 2] m, theta in
// [-pi, pi]): half widths up to max_half_rad for revolute dofs, up to a quarter of the range for
// prismatic (finger) dofs and up to 0.5 m for the base's translation.
struct BoxSampler {
  const RobotModel& model;
  std::mt19937 rng;
  double max_half_rad = 0.5;

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  void sample(Eigen::VectorXd& lo, Eigen::VectorXd& hi, double fixed_half = -1.0) {
    const int n = model.numDofs();
    lo.resize(n);
    hi.resize(n);
    const bool planar = model.baseType() == BaseType::Planar;
    for (int d = 0; d < n; ++d) {
      double l = model.lowerLimits()[d], u = model.upperLimits()[d];
      double h_max = max_half_rad;
      if (planar && d < 2) {
        l = -2.0, u = 2.0, h_max = 0.5;
      } else if (planar && d == 2) {
        l = -M_PI, u = M_PI;
      } else if (!std::isfinite(l) || !std::isfinite(u)) {
        l = -M_PI, u = M_PI;
      } else if (u - l < 0.2) {
        h_max = 0.25 * (u - l);  // the fingers
      }
      const double h = fixed_half >= 0 && !(planar && d < 2) && u - l >= 0.2 ? fixed_half : uniform(0.0, h_max);
      const double c = uniform(l, u);
      lo[d] = std::max(l, c - h);
      hi[d] = std::min(u, c + h);
    }
  }
  Eigen::VectorXd inside(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
    Eigen::VectorXd q(lo.size());
    for (Eigen::Index d = 0; d < q.size(); ++d) q[d] = uniform(lo[d], hi[d]);
    return q;
  }
};

// For seeded boxes and pairs a, b inside them: the bound over the box is at most the static one
// entry by entry; every point's speed per dof (Jacobian column) at a, b and a third configuration
// of the box is within it; and the finely integrated travel of every point from a to b is within
// both the box bound and segmentMotionBound. Returns the number of (pair, body) checks.
int checkBounds(const Rig& rig, const SceneClearance& c, std::uint32_t seed, int boxes, int pairs) {
  const std::vector<TermPoints> terms = rig.points(c);
  BoxSampler sampler{rig.model, std::mt19937(seed)};
  int checks = 0;
  Eigen::VectorXd lo, hi;
  for (int box = 0; box < boxes; ++box) {
    sampler.sample(lo, hi);
    std::vector<Eigen::VectorXd> L_box;
    for (int k = 0; k < c.numTerms(); ++k) {
      L_box.push_back(c.pointSpeedBoundIn(k, lo, hi));
      for (int j = 0; j < c.numDofs(); ++j)
        EXPECT_LE(L_box[k][j], c.pointSpeedBound(k)[j] + 1e-12) << "term " << k << " dof " << j;
    }
    for (int pair = 0; pair < pairs; ++pair) {
      const Eigen::VectorXd a = sampler.inside(lo, hi), b = sampler.inside(lo, hi);
      const Eigen::VectorXd m = sampler.inside(lo, hi);
      for (const Eigen::VectorXd* q : {&a, &b, &m})
        for (int k = 0; k < c.numTerms(); ++k) {
          const Eigen::RowVectorXd speed = termSpeeds(rig.model, terms[k], *q);
          for (int j = 0; j < c.numDofs(); ++j)
            EXPECT_LE(speed[j], L_box[k][j] + 1e-9) << "box " << box << " term " << k << " dof " << j;
        }
      const std::vector<double> moved = travelled(rig.model, terms, a, b);
      for (int k = 0; k < c.numTerms(); ++k) {
        const double per_dof = (L_box[k].array() * (b - a).array().abs()).sum();
        EXPECT_LE(moved[k], per_dof + 1e-9) << "box " << box << " pair " << pair << " body " << k;
        EXPECT_LE(moved[k], c.segmentMotionBound(k, a, b) + 1e-9) << "box " << box << " pair " << pair << " body " << k;
        ++checks;
      }
    }
  }
  return checks;
}

RobotModel mobilePanda() {
  RobotModel m = RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Planar, poseFromXyzRpy({0.15, -0.05, 0.45}, {0, 0, 0.3}));
  m.setPlatform(Platform{{{-0.4, -0.3}, {0.4, -0.3}, {0.4, 0.3}, {-0.4, 0.3}}, 0.45});
  return m;
}

TEST(SceneClearanceSpeed, PandaBoxBoundHoldsForEveryVertex) {
  Rig rig(RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, Isometry3d::Identity()));
  const int hand = rig.model.linkIndex("panda_hand");
  rig.attachBox("held", hand, {0.05, 0.06, 0.08}, poseFromXyzRpy({0.0, 0.0, 0.14}, {0.0, 0.0, 0.4}));
  SceneClearance c(rig.scene, rig.robot, rig.attached);
  EXPECT_GT(checkBounds(rig, c, 7, 30, 4), 0);
}

TEST(SceneClearanceSpeed, MobilePandaBoxBoundHoldsForEveryVertex) {
  Rig rig(mobilePanda());
  const int hand = rig.model.linkIndex("panda_hand");
  rig.attachBox("held", hand, {0.05, 0.06, 0.08}, poseFromXyzRpy({0.0, 0.0, 0.14}, {0.0, 0.0, 0.4}));
  Eigen::VectorXd q = rig.model.neutralConfiguration();
  q.head<3>() << 0.7, -0.4, 1.1;  // the bounds do not depend on where the base stood at construction
  rig.scene.setRobotConfiguration(rig.robot, q);
  SceneClearance c(rig.scene, rig.robot, rig.attached);
  EXPECT_GT(checkBounds(rig, c, 11, 30, 4), 0);
}

// Larger boxes (half widths up to 1.5 rad): the growth terms dominate and entries fall back to
// the static bound; still sound.
TEST(SceneClearanceSpeed, WideBoxesStaySound) {
  Rig rig(mobilePanda());
  SceneClearance c(rig.scene, rig.robot);
  const std::vector<TermPoints> terms = rig.points(c);
  BoxSampler sampler{rig.model, std::mt19937(5)};
  sampler.max_half_rad = 1.5;
  Eigen::VectorXd lo, hi;
  for (int box = 0; box < 20; ++box) {
    sampler.sample(lo, hi);
    const Eigen::VectorXd a = sampler.inside(lo, hi), b = sampler.inside(lo, hi);
    const std::vector<double> moved = travelled(rig.model, terms, a, b);
    for (int k = 0; k < c.numTerms(); ++k) {
      const Eigen::VectorXd L = c.pointSpeedBoundIn(k, lo, hi);
      EXPECT_LE(moved[k], (L.array() * (b - a).array().abs()).sum() + 1e-9) << "box " << box << " body " << k;
      EXPECT_LE(moved[k], c.segmentMotionBound(k, a, b) + 1e-9) << "box " << box << " body " << k;
    }
  }
}

// The reason for the bound: on boxes of half width 0.1 rad the hand's speed bound is well below
// the static (worst case over all configurations) one.
TEST(SceneClearanceSpeed, MuchTighterThanStaticOnSmallBoxes) {
  for (const bool mobile : {false, true}) {
    Rig rig(mobile ? mobilePanda() : RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, Isometry3d::Identity()));
    SceneClearance c(rig.scene, rig.robot);
    int hand_body = -1;
    for (int k = 0; k < c.numTerms(); ++k)
      if (c.term(k).b < 0 && rig.scene.linkOf(c.term(k).a) == rig.model.linkIndex("panda_hand")) hand_body = k;
    ASSERT_GE(hand_body, 0);
    BoxSampler sampler{rig.model, std::mt19937(3)};
    Eigen::VectorXd lo, hi;
    std::vector<double> ratio;
    const int from = mobile ? 2 : 0;  // the base's translation is 1 m per m in both
    const double static_sum = c.pointSpeedBound(hand_body).tail(c.numDofs() - from).sum();
    for (int box = 0; box < 50; ++box) {
      sampler.sample(lo, hi, 0.1);
      ratio.push_back(c.pointSpeedBoundIn(hand_body, lo, hi).tail(c.numDofs() - from).sum() / static_sum);
    }
    std::sort(ratio.begin(), ratio.end());
    const double median = ratio[ratio.size() / 2];
    std::printf("%s hand, half width 0.1 rad: sum_j L_j(box) / sum_j L_static_j median %.3f, range %.3f .. %.3f\n",
                mobile ? "mobile Panda" : "Panda", median, ratio.front(), ratio.back());
    EXPECT_LT(median, 0.8);
    EXPECT_LE(ratio.back(), 1.0);
  }
}

// A box inside another gets a bound at most the other's (up to rounding): the certificate over
// a segment's own box is never looser than one over any box around it.
TEST(SceneClearanceSpeed, NestedBoxesGiveSmallerBounds) {
  Rig rig(mobilePanda());
  SceneClearance c(rig.scene, rig.robot);
  BoxSampler sampler{rig.model, std::mt19937(17)};
  Eigen::VectorXd lo, hi;
  for (int box = 0; box < 30; ++box) {
    sampler.sample(lo, hi);
    const Eigen::VectorXd a = sampler.inside(lo, hi), b = sampler.inside(lo, hi);
    for (int k = 0; k < c.numTerms(); ++k) {
      const Eigen::VectorXd outer = c.pointSpeedBoundIn(k, lo, hi), inner = c.pointSpeedBoundIn(k, a.cwiseMin(b), a.cwiseMax(b));
      for (int j = 0; j < c.numDofs(); ++j) EXPECT_LE(inner[j], outer[j] + 1e-12) << "box " << box << " body " << k;
    }
  }
}

// Where the base stands does not matter, and an unbounded base interval (the smoother's boxes
// for x, y, theta may be infinite) gives the same bound as a bounded one.
TEST(SceneClearanceSpeed, BaseIntervalsDoNotChangeTheArmTerms) {
  Rig rig(mobilePanda());
  SceneClearance c(rig.scene, rig.robot);
  BoxSampler sampler{rig.model, std::mt19937(23)};
  Eigen::VectorXd lo, hi;
  for (int box = 0; box < 10; ++box) {
    sampler.sample(lo, hi);
    Eigen::VectorXd lo_inf = lo, hi_inf = hi;
    lo_inf.head<3>().setConstant(-kInf);
    hi_inf.head<3>().setConstant(kInf);
    for (int k = 0; k < c.numTerms(); ++k) {
      const Eigen::VectorXd L = c.pointSpeedBoundIn(k, lo, hi), L_inf = c.pointSpeedBoundIn(k, lo_inf, hi_inf);
      for (int j = 0; j < c.numDofs(); ++j) EXPECT_NEAR(L[j], L_inf[j], 1e-12) << "term " << k << " dof " << j;
    }
  }
}

// An arm dof without a finite interval: the joints before it (towards the root) fall back to
// their static terms, and the result stays sound at every configuration within the limits.
TEST(SceneClearanceSpeed, InfiniteArmIntervalFallsBackToStatic) {
  Rig rig(RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, Isometry3d::Identity()));
  SceneClearance c(rig.scene, rig.robot);
  const std::vector<TermPoints> terms = rig.points(c);
  const int n = c.numDofs();
  const Eigen::VectorXd lo = Eigen::VectorXd::Constant(n, -kInf), hi = Eigen::VectorXd::Constant(n, kInf);
  int hand_body = -1;
  for (int k = 0; k < c.numTerms(); ++k)
    if (c.term(k).b < 0 && rig.scene.linkOf(c.term(k).a) == rig.model.linkIndex("panda_hand")) hand_body = k;
  ASSERT_GE(hand_body, 0);
  const Eigen::VectorXd L = c.pointSpeedBoundIn(hand_body, lo, hi);
  // Joints 1 to 4: a joint after them moves the hand with an unbounded interval. (The last ones
  // may stay tighter: the hand's balls are centred on joint 7's axis, which then moves nothing.)
  for (int j = 0; j < 4; ++j) EXPECT_EQ(L[j], c.pointSpeedBound(hand_body)[j]) << "dof " << j;
  for (int j = 0; j < n; ++j) EXPECT_LE(L[j], c.pointSpeedBound(hand_body)[j]) << "dof " << j;
  BoxSampler sampler{rig.model, std::mt19937(29)};
  for (int i = 0; i < 50; ++i) {
    const Eigen::VectorXd q = sampler.inside(rig.model.lowerLimits(), rig.model.upperLimits());
    for (int k = 0; k < c.numTerms(); ++k) {
      const Eigen::VectorXd Lk = c.pointSpeedBoundIn(k, lo, hi);
      const Eigen::RowVectorXd speed = termSpeeds(rig.model, terms[k], q);
      for (int j = 0; j < n; ++j) ASSERT_LE(speed[j], Lk[j] + 1e-9) << "term " << k << " dof " << j;
    }
  }
}

// A planar robot without an arm: exactly the static bound and the former segment bound
// (hypot(dx, dy) + L_theta |dtheta|), for the base and what it carries.
TEST(SceneClearanceSpeed, FootprintRobotKeepsTheStaticBound) {
  Rig rig(RobotModel::planarFootprint("bot", Footprint{0, {{-0.3, -0.2}, {0.4, -0.2}, {0.4, 0.25}, {-0.3, 0.2}}}, 0.6));
  Eigen::VectorXd q(3);
  q << 0.5, -1.0, 0.7;
  rig.scene.setRobotConfiguration(rig.robot, q);
  rig.attachBox("crate", 0, {0.3, 0.2, 0.2}, poseFromXyzRpy({0.6, 0.1, 0.7}, {0, 0, 0.3}));
  SceneClearance c(rig.scene, rig.robot, rig.attached);
  ASSERT_EQ(c.numTerms(), 2);
  BoxSampler sampler{rig.model, std::mt19937(31)};
  Eigen::VectorXd lo, hi;
  for (int box = 0; box < 20; ++box) {
    sampler.sample(lo, hi);
    const Eigen::VectorXd a = sampler.inside(lo, hi), b = sampler.inside(lo, hi);
    for (int k = 0; k < 2; ++k) {
      const Eigen::VectorXd& L = c.pointSpeedBound(k);
      const Eigen::VectorXd L_box = c.pointSpeedBoundIn(k, lo, hi);
      for (int j = 0; j < 3; ++j) EXPECT_EQ(L_box[j], L[j]) << "term " << k << " dof " << j;
      EXPECT_EQ(c.segmentMotionBound(k, a, b), std::hypot(b[0] - a[0], b[1] - a[1]) + L[2] * std::abs(b[2] - a[2]));
    }
  }
  EXPECT_GT(checkBounds(rig, c, 37, 10, 3), 0);
}

// Terms: every moving body against the world, then one per pair the scene checks (none for an
// allowed pair); a pair's bound counts only the joints below the link both hang from.
TEST(SceneClearanceTerms, PairsCountOnlyTheJointsBetweenThem) {
  Rig rig(RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, Isometry3d::Identity()));
  const int hand = rig.model.linkIndex("panda_hand");
  rig.attachBox("held", hand, {0.05, 0.06, 0.08}, poseFromXyzRpy({0.0, 0.0, 0.14}, {0.0, 0.0, 0.4}));
  SceneClearance c(rig.scene, rig.robot, rig.attached);
  const int moving = c.numMovingBodies();
  ASSERT_EQ(moving, static_cast<int>(rig.scene.robotBodies(rig.robot).size()) + 1);
  int pairs = 0;
  for (int i = 0; i < moving; ++i)
    for (int k = i + 1; k < moving; ++k) pairs += !rig.scene.isCollisionAllowed(c.term(i).a, c.term(k).a);
  ASSERT_EQ(c.numTerms(), moving + pairs);
  auto link = [&](const char* name) { return rig.model.linkIndex(name); };
  int world7 = -1, pair57 = -1;
  for (int k = 0; k < c.numTerms(); ++k) {
    const SceneClearance::Term t = c.term(k);
    EXPECT_EQ(t.b < 0, k < moving) << "term " << k;
    if (t.b >= 0) {
      EXPECT_FALSE(rig.scene.isCollisionAllowed(t.a, t.b)) << "term " << k;
    }
    if (t.b < 0 && rig.scene.linkOf(t.a) == link("panda_link7")) world7 = k;
    if (t.b >= 0 && rig.scene.linkOf(t.a) == link("panda_link5") && rig.scene.linkOf(t.b) == link("panda_link7"))
      pair57 = k;
  }
  ASSERT_GE(world7, 0);
  ASSERT_GE(pair57, 0);
  EXPECT_EQ(c.term(pair57).common_link, link("panda_link5"));
  const Eigen::VectorXd& L = c.pointSpeedBound(pair57);
  for (int j = 0; j < 5; ++j) EXPECT_EQ(L[j], 0.0) << "joint " << j + 1 << " moves link5 and link7 together";
  EXPECT_GT(L[5], 0.0);
  EXPECT_LE(L[5], c.pointSpeedBound(world7)[5]);
  EXPECT_LT(L.sum(), 0.25 * c.pointSpeedBound(world7).sum());
  // Distances: each pair's is the two bodies' own; the world term leaves the moving bodies out.
  rig.scene.setRobotConfiguration(rig.robot, rig.model.neutralConfiguration());
  Eigen::VectorXd d;
  c.distances(rig.model.neutralConfiguration(), d, nullptr);
  EXPECT_NEAR(d[pair57], rig.scene.distance(c.term(pair57).a, c.term(pair57).b, DistanceMode::HullLowerBound).distance_m,
              1e-12);
  EXPECT_TRUE(std::isinf(d[world7])) << "nothing but the robot and its load in the scene";
  std::vector<char> wanted(c.numTerms(), 0);
  wanted[pair57] = 1;
  Eigen::VectorXd d_some;
  Eigen::MatrixXd G;
  c.distancesOf(rig.model.neutralConfiguration(), wanted, d_some, &G);
  EXPECT_EQ(d_some[pair57], d[pair57]);
  EXPECT_TRUE(std::isnan(d_some[world7]));
  EXPECT_EQ(G.row(world7).norm(), 0.0);
  EXPECT_GT(G.row(pair57).norm(), 0.0);
}

// Gradients of the pair terms (both bodies move: n^T (J_a(p_a) - J_b(p_b))) and of the terms
// against a table, against central differences at seeded configurations. Distances between
// convex pieces are smooth except where the closest features switch: nearly all entries agree.
TEST(SceneClearanceTerms, GradientsMatchFiniteDifferences) {
  Rig rig(RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, Isometry3d::Identity()));
  rig.scene.addBody("table", BodyKind::Static, {{Box{{1.0, 1.0, 0.1}}, Isometry3d::Identity()}},
                    poseFromXyzRpy({0.5, 0.0, 0.05}, {0, 0, 0}));
  SceneClearance c(rig.scene, rig.robot);
  BoxSampler sampler{rig.model, std::mt19937(41)};
  int checked = 0, agree = 0, pairs_checked = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = sampler.inside(rig.model.lowerLimits(), rig.model.upperLimits());
    Eigen::VectorXd d;
    Eigen::MatrixXd G;
    c.distances(q, d, &G);
    const Eigen::MatrixXd fds = weave::testing::centralDifferenceGradients(c, q, 1e-6);
    for (int j = 0; j < c.numDofs(); ++j) {
      for (int k = 0; k < c.numTerms(); ++k) {
        if (!std::isfinite(d[k]) || d[k] < 1e-3) continue;
        const double fd = fds(k, j);
        ++checked;
        pairs_checked += c.term(k).b >= 0;
        agree += std::abs(G(k, j) - fd) <= 1e-4 * (1.0 + std::abs(fd));
      }
    }
  }
  EXPECT_GT(pairs_checked, 1000);
  EXPECT_GE(agree, 0.98 * checked) << agree << " of " << checked;
}

TEST(SceneClearanceSpeed, BadBoxesAreErrors) {
  Rig rig(RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, Isometry3d::Identity()));
  SceneClearance c(rig.scene, rig.robot);
  const Eigen::VectorXd q = rig.model.neutralConfiguration();
  EXPECT_THROW(c.pointSpeedBoundIn(0, q.head(3), q.head(3)), GeometryError);
  Eigen::VectorXd hi = q;
  hi[2] -= 0.1;
  try {
    c.pointSpeedBoundIn(0, q, hi);
    ADD_FAILURE() << "no error for a box with lo > hi";
  } catch (const GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find("dof 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(c.pointSpeedBoundIn(c.numTerms(), q, q), GeometryError);
  EXPECT_THROW(c.pointSpeedBoundIn(-1, q, q), GeometryError);
}

// Per term: the largest distance of a point of each of its bodies (in the term's frame) from its
// chord while q moves linearly from a to b, added over its bodies.
std::vector<double> chordDeviations(const RobotModel& model, const std::vector<TermPoints>& terms,
                                    const Eigen::VectorXd& a, const Eigen::VectorXd& b, int steps = 64) {
  auto positions = [&](const Eigen::VectorXd& q, std::size_t k, std::size_t m) {
    const std::vector<Isometry3d> X_WL = model.forwardKinematics(q);
    const Isometry3d X_FW =
        terms[k].frame_link >= 0 ? X_WL[terms[k].frame_link].inverse() : Isometry3d(Isometry3d::Identity());
    std::vector<Vector3d> p;
    for (const Vector3d& p_L : terms[k].bodies[m].p_L) p.push_back(X_FW * (X_WL[terms[k].bodies[m].link] * p_L));
    return p;
  };
  std::vector<double> out(terms.size(), 0.0);
  for (std::size_t k = 0; k < terms.size(); ++k)
    for (std::size_t m = 0; m < terms[k].bodies.size(); ++m) {
      const std::vector<Vector3d> p0 = positions(a, k, m), p1 = positions(b, k, m);
      double worst = 0.0;
      for (int t = 1; t < steps; ++t) {
        const double s = double(t) / steps;
        const std::vector<Vector3d> p = positions(a + (b - a) * s, k, m);
        for (std::size_t i = 0; i < p.size(); ++i) worst = std::max(worst, (p[i] - ((1 - s) * p0[i] + s * p1[i])).norm());
      }
      out[k] += worst;
    }
  return out;
}

// chordDeviation bounds how far every point of every term's bodies leaves its chord, on seeded
// segments of up to 0.6 rad per joint (fixed and planar bases, a held box), and is the sagitta
// R dq^2 / 8 of the static reach R for one joint turning alone.
TEST(SceneClearanceSegments, ChordDeviationBoundsEveryPoint) {
  for (const bool mobile : {false, true}) {
    Rig rig(mobile ? mobilePanda() : RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, Isometry3d::Identity()));
    const int hand = rig.model.linkIndex("panda_hand");
    rig.attachBox("held", hand, {0.05, 0.06, 0.08}, poseFromXyzRpy({0.0, 0.0, 0.14}, {0.0, 0.0, 0.4}));
    SceneClearance c(rig.scene, rig.robot, rig.attached);
    const std::vector<TermPoints> terms = rig.points(c);
    BoxSampler sampler{rig.model, std::mt19937(mobile ? 23 : 17)};
    sampler.max_half_rad = 0.3;
    Eigen::VectorXd lo, hi;
    int tight = 0;
    for (int trial = 0; trial < 12; ++trial) {
      sampler.sample(lo, hi);
      const Eigen::VectorXd a = sampler.inside(lo, hi), b = sampler.inside(lo, hi);
      const std::vector<double> dev = chordDeviations(rig.model, terms, a, b);
      for (int k = 0; k < c.numTerms(); ++k) {
        const double rho = c.chordDeviation(k, (b - a).cwiseAbs());
        EXPECT_LE(dev[k], rho + 1e-12) << (mobile ? "mobile" : "fixed") << " trial " << trial << " term " << k;
        tight += dev[k] > 0.3 * rho;
      }
    }
    EXPECT_GT(tight, 0) << "the bound is within 3x of the deviation somewhere";
    const int arm0 = mobile ? 3 : 0;  // the first arm joint's dof
    for (int k = 0; k < c.numTerms(); ++k) {
      if (c.term(k).b >= 0) continue;
      Eigen::VectorXd dq = Eigen::VectorXd::Zero(c.numDofs());
      dq[arm0] = 0.4;
      EXPECT_NEAR(c.chordDeviation(k, dq), 0.125 * c.pointSpeedBound(k)[arm0] * 0.16, 1e-12) << "term " << k;
    }
  }
}

// A Panda arm among boxes, holding one: on seeded segments the bound of every term
// (segmentBounds) stays below the term's distance at every sampled state of the segment; where
// the held box moves along the table top (joint 1 turning), it is far above the first-order
// bound of the ends; and its gradients agree with central differences nearly everywhere.
TEST(SceneClearanceSegments, SweptBoundHoldsAlongTheSegmentAndHasItsGradients) {
  Rig rig(RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, Isometry3d::Identity()));
  rig.scene.addBody("table", BodyKind::Static, {{Box{{1.2, 1.6, 0.1}}, Isometry3d::Identity()}},
                    poseFromXyzRpy({0.45, 0.0, -0.05}, {0, 0, 0}));
  rig.scene.addBody("post", BodyKind::Static, {{Box{{0.06, 0.06, 0.5}}, Isometry3d::Identity()}},
                    poseFromXyzRpy({0.35, -0.45, 0.25}, {0, 0, 0.3}));
  rig.scene.addBody("ball", BodyKind::Static, {{Sphere{0.05}, Isometry3d::Identity()}},
                    poseFromXyzRpy({0.5, 0.35, 0.3}, {0, 0, 0}));
  Eigen::VectorXd q_hold = rig.model.neutralConfiguration();
  q_hold[1] = 0.5;  // reaching forward, the hand low over the table
  q_hold[3] = -2.0;
  q_hold[5] = 2.5;
  rig.scene.setRobotConfiguration(rig.robot, q_hold);
  const int hand = rig.model.linkIndex("panda_hand");
  rig.attachBox("held", hand, {0.05, 0.05, 0.05}, poseFromXyzRpy({0.0, 0.0, 0.13}, {0.0, 0.0, 0.0}));
  SceneClearance c(rig.scene, rig.robot, rig.attached);
  const std::vector<char> all(c.numTerms(), 1);
  auto minAlong = [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    Eigen::VectorXd worst = Eigen::VectorXd::Constant(c.numTerms(), kInf), d;
    for (int t = 0; t <= 100; ++t) {
      c.distances(a + (b - a) * (t / 100.0), d, nullptr);
      worst = worst.cwiseMin(d);
    }
    return worst;
  };
  BoxSampler sampler{rig.model, std::mt19937(29)};
  sampler.max_half_rad = 0.2;
  Eigen::VectorXd lo, hi, bound;
  int finite = 0, checked = 0, agree = 0;
  for (int trial = 0; trial < 25; ++trial) {
    sampler.sample(lo, hi);
    const Eigen::VectorXd a = sampler.inside(lo, hi), b = sampler.inside(lo, hi);
    Eigen::MatrixXd G0, G1;
    c.segmentBounds(a, b, all, bound, &G0, &G1);
    const Eigen::VectorXd worst = minAlong(a, b);
    for (int k = 0; k < c.numTerms(); ++k) {
      if (!std::isfinite(bound[k])) continue;
      ++finite;
      EXPECT_LE(bound[k], worst[k] + 1e-9) << "trial " << trial << " term " << k;
    }
    if (trial >= 8) continue;
    for (int e : {0, 1})
      for (int j = 0; j < c.numDofs(); ++j) {
        Eigen::VectorXd p = e == 0 ? a : b, m = p, bp, bm;
        p[j] += 1e-6;
        m[j] -= 1e-6;
        c.segmentBounds(e == 0 ? p : a, e == 0 ? b : p, all, bp, nullptr, nullptr);
        c.segmentBounds(e == 0 ? m : a, e == 0 ? b : m, all, bm, nullptr, nullptr);
        for (int k = 0; k < c.numTerms(); ++k) {
          if (!std::isfinite(bound[k]) || !std::isfinite(bp[k]) || !std::isfinite(bm[k]) || bound[k] < 1e-3) continue;
          const double fd = (bp[k] - bm[k]) / 2e-6, g = (e == 0 ? G0 : G1)(k, j);
          ++checked;
          agree += std::abs(g - fd) <= 1e-4 * (1.0 + std::abs(fd));
        }
      }
  }
  EXPECT_GT(finite, 500);
  EXPECT_GT(checked, 1000);
  EXPECT_GE(agree, 0.97 * checked) << agree << " of " << checked;

  // The held box 1-2 cm over the table, joint 1 turning by 0.3 rad.
  int held = -1;
  for (int k = 0; k < c.numTerms(); ++k)
    if (c.term(k).a == rig.attached[0].first && c.term(k).b < 0) held = k;
  ASSERT_GE(held, 0);
  Eigen::VectorXd d0, d1;
  Eigen::VectorXd b = q_hold;
  b[0] += 0.3;
  c.distances(q_hold, d0, nullptr);
  c.distances(b, d1, nullptr);
  c.segmentBounds(q_hold, b, all, bound, nullptr, nullptr);
  const double first_order = 0.5 * (d0[held] + d1[held] - c.segmentMotionBound(held, q_hold, b));
  EXPECT_GT(d0[held], 0.0);
  EXPECT_LT(first_order, 0.0) << "the first-order bound cannot hold this segment";
  EXPECT_GT(bound[held], 0.5 * std::min(d0[held], d1[held])) << "d0 " << d0[held] << " d1 " << d1[held];
  EXPECT_LE(bound[held], minAlong(q_hold, b)[held] + 1e-9);
}

// Floors (termFloor) of a Panda among a box under its base: pairs of links two joints apart
// (distance over two joints) and link 1 against the world (one joint) reach a 3 mm threshold;
// link 5 and link 7 can touch (no floor), link 2 and link 5 depend on three joints (none sought).
// Every floor is below the term's distance at 5000 seeded configurations within the limits, does
// not depend on where the robot was left, and pairs of links are looked up in the shared floors.
TEST(SceneClearanceFloors, FloorsBoundEveryConfigurationAndPairsAreShared) {
  Rig rig(RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, Isometry3d::Identity()));
  rig.scene.addBody("under", BodyKind::Static, {{Box{{0.6, 0.6, 0.1}}, Isometry3d::Identity()}},
                    poseFromXyzRpy({0.0, 0.0, -0.06}, {0, 0, 0}));
  rig.scene.allowCollision(rig.scene.findBody("under"), rig.scene.findBody("panda/panda_link0"));
  LinkPairFloors shared;
  SceneClearance c(rig.scene, rig.robot);
  c.shareLinkPairFloors(&shared);
  auto link = [&](const char* name) { return rig.model.linkIndex(name); };
  auto termOf = [&](const char* a, const char* b) {
    for (int k = 0; k < c.numTerms(); ++k) {
      const SceneClearance::Term t = c.term(k);
      if (rig.scene.linkOf(t.a) != link(a)) continue;
      if (b ? t.b >= 0 && rig.scene.linkOf(t.b) == link(b) : t.b < 0) return k;
    }
    ADD_FAILURE() << a << " " << (b ? b : "world");
    return 0;
  };
  constexpr double kThreshold_m = 0.003;
  const int k02 = termOf("panda_link0", "panda_link2"), k35 = termOf("panda_link3", "panda_link5"),
            k57 = termOf("panda_link5", "panda_link7"), k25 = termOf("panda_link2", "panda_link5"),
            k1 = termOf("panda_link1", nullptr), k4 = termOf("panda_link4", nullptr);
  std::vector<double> floor(c.numTerms());
  for (int k = 0; k < c.numTerms(); ++k) floor[k] = c.termFloor(k, kThreshold_m);
  EXPECT_GE(floor[k02], kThreshold_m);
  EXPECT_GE(floor[k35], kThreshold_m);
  EXPECT_GE(floor[k1], kThreshold_m);
  EXPECT_EQ(floor[k57], -kInf);
  EXPECT_EQ(floor[k25], -kInf);
  EXPECT_EQ(floor[k4], -kInf);  // four joints
  int with_floor = 0;
  for (double f : floor) with_floor += f > -kInf;
  EXPECT_GE(with_floor, 6);

  std::mt19937 rng(7);
  const Eigen::VectorXd &lo = c.lowerLimits(), &hi = c.upperLimits();
  Eigen::VectorXd d, smallest = Eigen::VectorXd::Constant(c.numTerms(), kInf);
  for (int s = 0; s < 5000; ++s) {
    Eigen::VectorXd q(lo.size());
    for (Eigen::Index j = 0; j < q.size(); ++j) q[j] = std::uniform_real_distribution<double>(lo[j], hi[j])(rng);
    c.distances(q, d, nullptr);
    smallest = smallest.cwiseMin(d);
  }
  for (int k = 0; k < c.numTerms(); ++k)
    if (floor[k] > -kInf) {
      EXPECT_LE(floor[k], smallest[k]) << "term " << k;
    }
  EXPECT_LT(smallest[k57], 0.0) << "link 5 and link 7 overlap somewhere within the limits";

  // The same floors from a SceneClearance made where the sampling left the robot, and asked with
  // the robot elsewhere again (the Panda's bounds that decide them do not depend on where it
  // was made), without the shared ones; pairs of links found in them.
  SceneClearance fresh(rig.scene, rig.robot);
  rig.scene.setRobotConfiguration(rig.robot, lo + 0.3 * (hi - lo));
  for (int k = 0; k < c.numTerms(); ++k) EXPECT_EQ(fresh.termFloor(k, kThreshold_m), floor[k]) << "term " << k;
  const std::tuple<BodyId, BodyId, double> key{c.term(k02).a, c.term(k02).b, kThreshold_m};
  ASSERT_EQ(shared.count(key), 1u);
  EXPECT_EQ(shared.at(key), floor[k02]);
  EXPECT_EQ(shared.count({c.term(k1).a, -1, kThreshold_m}), 0u) << "terms against the world change with it";
  shared[key] = 0.25;
  SceneClearance again(rig.scene, rig.robot);
  again.shareLinkPairFloors(&shared);
  EXPECT_EQ(again.termFloor(k02, kThreshold_m), 0.25);
  EXPECT_THROW(c.termFloor(c.numTerms(), kThreshold_m), GeometryError);
}

}  // namespace
}  // namespace weave::geometry
