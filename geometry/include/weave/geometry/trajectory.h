// Trajectories: smoothing a planner's path with Ipopt, re-validating it, and timing it under
// per-dof velocity and acceleration limits. Generic over n-dof configuration spaces (a planar
// base (x_m, y_m, theta_rad), an arm's joints, an arm on a planar base).
//
// A path is a polyline in configuration space: between waypoints q moves linearly (callers
// unwrap continuous joints first, see unwrapPath). Clearance comes from a ClearanceModel as a set
// of terms; the one built on a CollisionScene (SceneClearance) measures the signed distance of
// every moving body (robot links and attached, carried bodies) to everything that does not move
// with the robot, and of every pair of moving bodies that may collide, and turns the witness
// points into gradients d(distance)/dq = n^T J with RobotModel::pointJacobian.
//
// Smoothing solves, over the interior waypoints of the densified path (the ends are fixed):
//   minimize   w_v * N   * sum_i |W (q_{i+1} - q_i)|^2 + w_a * N^3 * sum_i |W (q_{i+1} - 2 q_i + q_{i-1})|^2
//   subject to joint limits, and for every segment i and clearance term k
//              (d_k(q_i) + d_k(q_{i+1}) - delta_k(q_i, q_{i+1})) / 2 >= margin
// where delta_k = sum_j L_kj |q_{i+1,j} - q_{i,j}| bounds how much term k's distance changes along
// the segment (L_kj: the largest speed per unit of dof j of the points it depends on, relative
// to the link both of a pair's bodies hang from, pointSpeedBound; certification and the
// checks of candidates use the model's segmentMotionBound, at most that sum: for a planar base
// sqrt(dx^2 + dy^2) replaces |dx| + |dy|, and an arm's speeds over the segment's own
// configurations, pointSpeedBoundIn, replace the speeds over all of them). Distance is 1-Lipschitz in the
// bodies' point positions, so the left side is a lower bound of term k's distance at every
// state of the segment, not only at the waypoints: a solution keeps the margin continuously.
// That first-order row falls with the segment's length even where the bodies move along an
// obstacle (a held box over a table), which made the warm starts of arms dense (a waypoint every
// few centimetres of motion near the table). A model with swept distances (sweptDistances, a
// SceneClearance) offers a second row, second order in the segment's length:
//              D_k(q_i, q_{i+1}) - rho_k(t_i) >= margin
// with D_k the distance between the term's pieces swept over the segment (convex hulls of both
// ends) and rho_k its chordDeviation of the motions t_i >= |q_{i+1} - q_i|. Each active row
// takes whichever of the two is higher on the warm start (first-order where the swept hulls touch
// at an iterate); certificates (densification, candidates' checks, certification) take the
// higher of the two bounds wherever the first-order one falls short.
// A row touching an end whose own clearance is below twice the margin keeps half of that end's
// clearance instead (a row's bound is at most the clearance of its ends, so a row at an end
// closer than the margin could never hold the margin; half of it can, with a short first or last
// segment); every other row keeps the margin.
// Only rows near their margin on the warm start enter the NLP (active_band_m); a candidate is
// checked on every row and violated rows are added before Ipopt solves again.
// The warm start is the planner's path, shortcut (segments certified at the margin) and densified:
// segments at most max_segment long, halved where their bound is below what their row needs with
// some room (never where halving cannot help: a piece's bound cannot exceed its ends'
// clearance, nor below min_piece_m of body motion: there Ipopt starts outside the row). When the shortcut path is one certified straight segment, that segment is the
// exact optimum (evenly spaced points on it: no acceleration, least velocity term) and is
// returned without Ipopt (status smoothed, closed_form, 0 iterations). Ipopt stops at its
// best feasible iterate once that stops improving (progress_iterations). A result longer than
// its warm start is not used (ipopt_longer; the shortcut path follows). If Ipopt fails,
// the path is shortcut instead (straight segments accepted only with the same certificate), or
// the original is kept; the result says which and why. Every result is replayed for collision at
// a fine resolution (replayPath) before it is returned as smoothed or shortcut.
// Certification (shortcutting, certifiedClearance) halves a segment only where that can matter:
// halving never lowers the bound, so any set of pieces is a valid certificate.
//
//   SceneClearance clearance(scene, robot, {{carried_body, hand_link}});
//   SmoothingResult s = smoothPath(clearance, path, SmoothingOptions{}, deadline);
//   Trajectory t = timeParameterize(s.path, TimingLimits{v_max, a_max});
//   TrajectoryStats ts = trajectoryStats(t);  // duration_s, max_velocity, max_jerk
#pragma once

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "weave/geometry/collision_scene.h"
#include "weave/geometry/robot_model.h"

namespace weave::geometry {

using Path = std::vector<Eigen::VectorXd>;

// Clearance of a robot (and what it carries) at a configuration, with gradients. The clearance
// is a set of terms k, each a distance whose change along a straight segment of q is bounded by
// its own motion bound: a moving body against everything that does not move with the robot, or
// two moving bodies against each other (robot links that may collide, a carried body and a link).
class ClearanceModel {
 public:
  virtual ~ClearanceModel() = default;
  virtual int numDofs() const = 0;
  virtual int numTerms() const = 0;
  // How fast term k's distance can change per unit speed of each dof (meters per dof unit):
  // when q moves linearly by dq, every point that matters for the term moves by at most
  // sum_j L_kj |dq_j| (a body against the world: its points, in the world; two bodies: each
  // one's points relative to the last link both hang from, summed), so the distance changes by
  // at most that.
  virtual const Eigen::VectorXd& pointSpeedBound(int term) const = 0;
  // Upper bound of how much term k's distance changes (meters) while q moves linearly from a to
  // b. The default is the per-dof sum sum_j L_kj |b_j - a_j| with L from pointSpeedBoundIn over
  // the segment's box; a model may return less where it knows better, never more (the NLP's
  // rows keep the per-dof sum over a larger box, so they imply this bound's certificate).
  virtual double segmentMotionBound(int term, const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;
  // pointSpeedBound(term) at every configuration of the box [lo, hi] (per dof; entries may be
  // infinite): at most pointSpeedBound(term), entry by entry. The default segmentMotionBound
  // takes it over the segment's box. The default is pointSpeedBound(term).
  virtual Eigen::VectorXd pointSpeedBoundIn(int term, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const;
  // Each term's signed distance (meters; +inf when there is nothing), and, if `gradients` is
  // given, d(distance)/dq for each (numTerms x n).
  virtual void distances(const Eigen::VectorXd& q, Eigen::VectorXd& distance_m,
                         Eigen::MatrixXd* gradients) const = 0;
  // distances() of the terms k with wanted[k] only (numTerms entries); the others are NaN, with
  // zero gradient rows. The default queries every term.
  virtual void distancesOf(const Eigen::VectorXd& q, const std::vector<char>& wanted, Eigen::VectorXd& distance_m,
                           Eigen::MatrixXd* gradients) const;
  // Swept distances: for each wanted term, the distance between its bodies' pieces swept from
  // q0 to q1 (the convex hull of each piece at both configurations; for a pair, relative to
  // the link both hang from), and its gradients with respect to q0 and q1 (numTerms x n each,
  // optional). Every state of the segment lies within those hulls grown by chordDeviation, so
  // D - chordDeviation bounds the term's distance over the whole segment from below
  // (segmentBounds). Where the segment moves bodies along an obstacle rather than towards it,
  // that is far above the first-order bound of the motion bounds above, which falls with the
  // segment's length. Terms not wanted, with a piece that is not convex, or whose hulls touch or
  // overlap: -infinity, zero gradient rows. Returns false (and sets nothing) if the model has no
  // swept distances; the default.
  virtual bool sweptDistances(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, const std::vector<char>& wanted,
                              Eigen::VectorXd& distance_m, Eigen::MatrixXd* G0, Eigen::MatrixXd* G1) const;
  // How far any point of term k's bodies (relative to their common link, for a pair) can leave
  // its chord while q moves linearly by at most motion_j >= 0 in each dof j (meters), and, if
  // asked, its gradient in `motion` (non-decreasing in every entry). The default: infinity.
  virtual double chordDeviation(int term, const Eigen::VectorXd& motion, Eigen::VectorXd* gradient = nullptr) const;
  // sweptDistances less chordDeviation(|q1 - q0|), with gradients: a lower bound of each wanted
  // term's distance at every configuration of the segment (-infinity where there is none).
  void segmentBounds(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, const std::vector<char>& wanted,
                     Eigen::VectorXd& bound_m, Eigen::MatrixXd* G0, Eigen::MatrixXd* G1) const;
  // A lower bound of term k's distance at every configuration within the limits (meters), where
  // the model can show cheaply that it reaches `threshold_m`; -infinity otherwise (the default).
  // A smoother leaves out the rows of a term whose floor reaches their margin: they hold wherever
  // the path goes.
  virtual double termFloor(int term, double threshold_m) const;
  // Plain collision check (no margin) at q, as a validator sees it.
  virtual bool collisionFree(const Eigen::VectorXd& q) const = 0;
  virtual const Eigen::VectorXd& lowerLimits() const = 0;
  virtual const Eigen::VectorXd& upperLimits() const = 0;
};

// Floors of pairs of a robot's own links (SceneClearance::termFloor), kept across the
// SceneClearances of one scene: a lower bound of a pair's distance over the joint limits holds
// for any of them. Key: the two bodies and
// the threshold; value: the floor (-infinity: not shown to reach the threshold). Not thread-safe:
// one per scene.
using LinkPairFloors = std::map<std::tuple<BodyId, BodyId, double>, double>;

// A ClearanceModel over a CollisionScene: robot `robot`'s links and the `attached` bodies (each
// with the robot link that holds it; the caller attaches them with scene.attach first) are the
// moving bodies. Terms: every moving body against everything else it may collide with (its
// speed bound: every joint between its link and the root), first, in that order; then every pair of
// moving bodies the scene checks against each other (not an allowed pair when the SceneClearance
// is made: allow or disallow pairs before, not while it is in use), whose distance only
// the joints below the last link both hang from change (the joints above move both rigidly
// together): their speed bounds over those joints only. For an arm, whose links are centimetres
// from each other (the Panda's link5 and link7: about 2 cm) but far from most obstacles, this is
// what lets a segment be long: with one term per body against everything, the nearest other
// link and every upstream joint set the segment length everywhere on the path.
// Distances are DistanceMode::HullLowerBound: a link mesh kept as a BVH surface is measured by
// its convex hull (never more than its exact distance, so the certificates stay lower bounds);
// collisionFree checks the mesh itself. Optional floor bounds (x, y): collisionFree then also
// requires every moving body's AABB inside them, and each body's term against the world counts
// the gap of that AABB to the floor's edges as one more obstacle.
// The scene is modified (the robot's configuration) by every query: not thread-safe.
class SceneClearance : public ClearanceModel {
 public:
  // What term k measures: body `a` against body `b`, or against everything that does not move
  // with the robot (b = -1); the bound is for motion relative to `common_link`, the last robot
  // link both hang from (-1: the world).
  struct Term {
    BodyId a = -1, b = -1;
    int common_link = -1;
  };
  SceneClearance(CollisionScene& scene, RobotId robot, std::vector<std::pair<BodyId, int>> attached = {});
  void setFloorBounds(const Vector2d& floor_min_m, const Vector2d& floor_max_m);

  int numDofs() const override;
  int numTerms() const override { return static_cast<int>(terms_.size()); }
  const Eigen::VectorXd& pointSpeedBound(int term) const override { return terms_[term].L; }
  // pointSpeedBoundIn over the segment's box [min(a, b), max(a, b)]; a planar base translates
  // every point by (dx, dy): sqrt(dx^2 + dy^2) instead of |dx| + |dy| (terms against the world).
  double segmentMotionBound(int term, const Eigen::VectorXd& a, const Eigen::VectorXd& b) const override;
  // From forward kinematics at the box's centre c (half widths h), for a ball fixed on the link
  // that holds a body: a revolute joint j's term is the distance of the ball's centre from j's
  // axis at c, plus how far the joints after j (towards the body) can move that centre relative
  // to j over the box (their own terms times h), plus the ball's radius; at most the static
  // term. A pair's bound sums its two bodies' terms of the joints below their common link.
  // Throws GeometryError for a box of the wrong size or with lo > hi; dofs without a finite
  // interval keep the static terms of the joints before them. Bodies without a moving joint
  // between them and the base keep the static bound.
  Eigen::VectorXd pointSpeedBoundIn(int term, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const override;
  void distances(const Eigen::VectorXd& q, Eigen::VectorXd& distance_m, Eigen::MatrixXd* gradients) const override;
  void distancesOf(const Eigen::VectorXd& q, const std::vector<char>& wanted, Eigen::VectorXd& distance_m,
                   Eigen::MatrixXd* gradients) const override;
  // Swept pieces by CollisionScene::sweptMinDistance (against the world) and sweptDistance (a
  // pair, in the frame of its common link). The floor's edges count with the smaller gap of the
  // two configurations' bounds (a box's extent is linear along a chord).
  bool sweptDistances(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, const std::vector<char>& wanted,
                      Eigen::VectorXd& distance_m, Eigen::MatrixXd* G0, Eigen::MatrixXd* G1) const override;
  // 1/8 of a bound of the second derivative of every point along the segment (the largest
  // distance of a C2 curve from its chord):
  //   sum_j m_j (2 U_j R_j + sum_{l at or after j} m_l R_l)  over the revolute joints j
  //   sum_j m_j U_j                                          over the prismatic ones
  // between the body and the root (or the common link), root first, with m the joints'
  // motions (dofs' motions times the mimic multipliers), U_j the motion of the revolute joints
  // before j and R the static reaches (pointSpeedBound's terms: R_l = 1 for a prismatic joint).
  // A single joint turning by m: R m^2 / 8, the sagitta of the arc. A planar base's rotation is
  // its first revolute joint; its translation bends no chord.
  double chordDeviation(int term, const Eigen::VectorXd& motion, Eigen::VectorXd* gradient = nullptr) const override;
  // Terms whose distance depends on at most two dofs with finite limits (the joints below a
  // pair's common link, or a body's chain against the world on a fixed base; a continuous joint
  // spans one turn): branch and bound over those dofs' box. A box is done where its centre's
  // distance less sum_j L_j h_j (pointSpeedBoundIn over the box, half widths h) reaches the
  // threshold, and halved along its largest term otherwise; a centre below the threshold, or
  // more than a budget of queries, ends it at -infinity. The floor is the least bound of the
  // boxes. Pairs of the robot's own links are looked up in, and added to, the LinkPairFloors given
  // with shareLinkPairFloors. A search starts and ends with GJK's warm starts forgotten (its result
  // and the queries after it do not depend on the calls before). The speed bounds, and so a
  // floor's value (never its validity), depend on where the robot stood when this SceneClearance
  // was made: fill shared floors from one configuration (smooth_plan.cpp finds them with the
  // robot at its neutral configuration) for results that do not depend on which SceneClearance
  // asked first.
  double termFloor(int term, double threshold_m) const override;
  void shareLinkPairFloors(LinkPairFloors* floors) { link_pair_floors_ = floors; }
  bool collisionFree(const Eigen::VectorXd& q) const override;
  const Eigen::VectorXd& lowerLimits() const override;
  const Eigen::VectorXd& upperLimits() const override;
  Term term(int k) const { return terms_[k].what; }
  // The moving bodies (robot links with geometry, then the attached bodies).
  int numMovingBodies() const { return static_cast<int>(bodies_.size()); }

 private:
  // A moving joint between a body's link and the root, with its term of the static bound.
  struct ChainJoint {
    int joint = -1;
    int column = -1;     // the dof that moves it (a mimic joint: the mimicked dof)
    double scale = 1.0;  // |mimic multiplier|, 1 for an actuated joint
    bool prismatic = false;
    double reach_m = 0.0;  // static bound of the distance from its origin to the body (prismatic: 1)
  };
  struct Moving {
    BodyId id = -1;
    int link = -1;  // robot link that moves it
    Eigen::VectorXd L;
    double radius_m = 0.0;  // every point of the body within this of its frame's origin
    // Balls fixed on the link that hold the body (centre in the link frame, radius), for
    // pointSpeedBoundIn: about the link frame's origin, and the smallest found.
    std::vector<std::pair<Vector3d, double>> balls_L;
    std::vector<ChainJoint> chain;  // link first
    double planar_reach_m = 0.0;  // planar base: the rotation's term of L (dof 2)
    bool robot_link = false;      // one of the robot's links (else an attached body)
  };
  struct TermData {
    Term what;
    int body_a = -1, body_b = -1;  // into bodies_ (body_b -1: against the world)
    // How many of each body's chain joints (link first) lie below the common link.
    std::size_t below_a = 0, below_b = 0;
    Eigen::VectorXd L;
  };
  // The static bound L: per joint between the link and the root, a bound of the distance from
  // its origin to the body (the chain of link offsets plus radius_m); fills `chain`.
  static Eigen::VectorXd speedBound(const RobotModel& m, int link, double radius_m, double planar_radius_m,
                                    std::vector<ChainJoint>& chain);
  // Adds body mv's terms of its first `below` chain joints over the box (centre c, already in
  // fk_X_WL_, half widths h) to L; with `theta_m`, also bounds the planar base's rotation term.
  void addChainBoundIn(const Moving& mv, std::size_t below, const Eigen::VectorXd& h, Eigen::VectorXd& L,
                       double* theta_m) const;
  template <class F>
  Eigen::RowVectorXd centralDifferences(const Eigen::VectorXd& q, double h, F f) const;
  // d(p_W fixed on `link`)/dq, 3 x n, with X_WL = forwardKinematics(q).
  Eigen::MatrixXd pointJacobian(const Eigen::VectorXd& q, const std::vector<Isometry3d>& X_WL, int link,
                                const Vector3d& p_W) const;
  int linkOfBody(BodyId b) const;  // robot link moving b, -1 if b does not move with the robot
  double floorGap(BodyId b) const;  // smallest gap of b's AABB to the floor's edges (x, y)
  double floorGap(BodyId b, const Isometry3d& X_WB) const;  // with b at X_WB
  // At most floorGap: the gap of the ball of radius_m around the body's origin (no vertices).
  double floorGapLowerBound(const Moving& mv) const;
  double floorGapLowerBound(const Moving& mv, const Isometry3d& X_WB) const;  // with the body at X_WB
  // chordDeviation of one body over its first `below` chain joints (and the planar base's
  // rotation when `with_base`); adds its gradient in `motion` to `gradient` if given.
  double bodyChordDeviation(const Moving& mv, std::size_t below, bool with_base, const Eigen::VectorXd& motion,
                            Eigen::VectorXd* gradient) const;

  CollisionScene& scene_;
  RobotId robot_;
  const RobotModel& model_;
  std::vector<Moving> bodies_;
  std::vector<BodyId> moving_ids_;  // sorted: left out of the terms against the world
  std::vector<TermData> terms_;
  bool has_floor_ = false;
  bool planar_ = false;  // planar base: dofs 0, 1 translate every moving body by 1 m per m
  Vector2d floor_min_m_ = Vector2d::Zero(), floor_max_m_ = Vector2d::Zero();
  // Forward kinematics at the last box centre (pointSpeedBoundIn is called per term on one box).
  mutable Eigen::VectorXd fk_q_;
  mutable std::vector<Isometry3d> fk_X_WL_;
  LinkPairFloors* link_pair_floors_ = nullptr;
  // The robot's links and moving bodies at the two configurations sweptDistances posed last.
  struct Posed {
    Eigen::VectorXd q;
    std::vector<Isometry3d> X_WL, X_WB;  // X_WB: per moving body
  };
  mutable std::array<Posed, 2> posed_;
  mutable int next_posed_ = 0;  // the slot posed less recently
};

using Clock = std::chrono::steady_clock;

struct SmoothingOptions {
  double velocity_weight = 1.0;
  // 0.03 against 0.1, with the progress stop below, on the tidy-up examples (smoothing_bench,
  // 5 seeds): 1253 Ipopt iterations against 1364, median length reduction 3.9 against 3.6 %,
  // execution time and largest jerk the same. 0.01 takes fewer still (1167) but no longer finds a
  // feasible point from a jagged warm start with every row (Smoothing.ActiveSetGrowsUntilEveryRowHolds);
  // 0.05 hit the iteration limit in the narrow passage: the count is sensitive to the weights there.
  double acceleration_weight = 0.03;
  // Per-dof metric weights W (empty: all 1). For a planar base e.g. (1, 1, 0.2 m/rad).
  Eigen::VectorXd dof_weights;
  // Clearance kept along the whole path (continuously, by the segment bound above).
  double margin_m = 0.003;
  // Densification: segments at most this long in the W metric, and halved further while the
  // warm start's certified clearance is below what the row needs with some room (see above; at
  // most max_splits halvings, and none of a piece along which no body point moves more than
  // min_piece_m by the segment bound). 0.02 against 0 (smoothing_bench: 7 Panda examples x 3
  // seeds with --arm-ipopt): 63 % less smoothing time, joint-space cost 624.7 against 633.8 rad,
  // 12 motions falling back to the shortcut against 18; the tidy-up examples unchanged. (Both
  // with first-order rows only; a piece is now halved only where the swept bound falls short
  // too, which leaves the Panda motions 2-4x fewer waypoints.)
  double max_segment = 0.3;
  int max_splits = 10;
  double min_piece_m = 0.02;
  int max_waypoints = 400;
  // Active set: a clearance row (segment, body) whose certificate on the warm start exceeds the
  // margin by more than this is left out of the NLP, with its slacks and distance queries; rows a
  // candidate violates are added and Ipopt solves again (every returned path keeps the margin on
  // every row). Infinity: every row, always.
  double active_band_m = 0.15;
  // Where the warm start moves a dof by more than this (dof units) along a segment, the dof keeps
  // its direction on that segment and |dq| enters the clearance rows as s dq (one variable and
  // one row fewer than the slack t >= |dq| used elsewhere). Infinity: slacks everywhere.
  double fix_direction_above = 0.005;
  // The linear solver of Ipopt's steps: weave's sparse LDL^T (registered as Ipopt's "ma27"
  // through its HSL loader; geometry/src/sparse_ldl.h), or MUMPS (Ipopt's own, AMD order). The
  // systems are small; MUMPS's fixed cost per call made Ipopt's iterations several times slower.
  enum class KktSolver { SparseLdl, Mumps };
  KktSolver kkt_solver = KktSolver::SparseLdl;
  // Ipopt (3.11; adaptive barrier with the probing oracle, the affine corrector, no NLP scaling:
  // trajectory_smoother.cpp). 40: when it was set the narrow-passage tests took 24-26
  // (28 with the acceleration weight 0.1, 40 with 0.05); with the progress stop and the options
  // as they are they take 5 (Smoothing.NarrowPassageKeepsItsClearance) and 7 or 11
  // (Smoothing.ActiveSetGrowsUntilEveryRowHolds).
  int max_iterations = 40;
  // Once an iterate feasible on the active rows has been seen: a solve whose best such objective
  // fell by less than progress_tolerance (relative) over the last progress_iterations iterations
  // is stopped where its best point is feasible on every row, and that point is the result (0:
  // never). On the tidy-up examples (smoothing_bench,
  // 3 seeds, acceleration weight 0.1) 3 and 1 % took 30 % fewer iterations than Ipopt's own tests
  // alone (879 against 1254), for a median length reduction of 2.37 % against 2.49 %. 5 seeds,
  // acceleration weight 0.1: 2 and 2 % 1364 iterations against 1498 for 3 and 1 %, median
  // reductions 3.6 against 4.0 %, execution times within 0.2 %.
  int progress_iterations = 2;
  double progress_tolerance = 0.02;
  // Ipopt's tol; it also stops at the first iterate within 10x of it (acceptable_tol, after 1
  // iteration). The smoothing needs no tight optimality: 1e-2 gives the same length reductions
  // on the tidy-up examples as 1e-3 with 3 acceptable iterations, in about 60 % of the iterations.
  // (Measured with Ipopt's gradient-based scaling, which is off since session 9: for an arm, whose
  // objective gradients exceed 100, tol now applies to the unscaled problem. The progress stop
  // above ends most solves before it.)
  double tolerance = 1e-2;
  // A solve that has seen no feasible point (on every row) after this many iterations, and whose
  // constraint violation did not halve over the last 10 iterations, is stopped (the fallbacks
  // follow, the message says so). On the tidy-up examples such solves never found a feasible
  // point in 40 iterations; the narrow-passage test found its first one at iteration 31 (session 4) after a
  // violation that peaks at iteration 11 and still falls slowly at 20, so 20 would cut it off.
  // 0: never stop early.
  int stall_iterations = 30;
  // Shortcut the input before densifying it (the warm start is then the shortcut path; a
  // certified straight line needs no Ipopt at all).
  bool shortcut_first = true;
  // Fallbacks when Ipopt fails: shortcutting (else the original path is kept).
  bool shortcut_fallback = true;
  // Replay resolution per dof (empty: 0.005 for every dof).
  Eigen::VectorXd replay_step;
};

enum class SmoothingStatus {
  Smoothed,  // Ipopt's solution (or its best feasible iterate), certified and replayed
  Shortcut,  // Ipopt failed; the shortcut path, replayed
  Original,  // Ipopt and shortcutting failed (or no time): the input path, unchanged
};
const char* toString(SmoothingStatus status);

struct SmoothingResult {
  SmoothingStatus status = SmoothingStatus::Original;
  Path path;
  std::string message;        // why Ipopt (and shortcutting) failed; empty when smoothed
  double length_before = 0.0;  // W-metric path length
  double length_after = 0.0;
  // Certified lower bound of the clearance along the returned path (certifiedClearance). Meters.
  // 0 (not certified) for a result returned past the deadline, or where the bound is not
  // positive (a path closer than the certificate's resolution, about 5 mm, that still replays
  // free: a kept straight line).
  double min_clearance_m = 0.0;
  int waypoints = 0;  // of the optimized (densified) path
  // Ipopt converged. When it did not but saw a feasible point that improves on the warm start,
  // that point is the result (status Smoothed, message says so).
  bool converged = false;
  int ipopt_iterations = 0;  // summed over the solves
  int ipopt_solves = 0;      // 1, or more when rows outside the active set had to be added
  // The certified straight line between the ends, the exact optimum (no Ipopt; status smoothed).
  bool closed_form = false;
  // Ipopt's path was longer (W metric) than its warm start and was not used (message says so;
  // status shortcut or original, from the fallbacks).
  bool ipopt_longer = false;
  double ipopt_time_s = 0.0;
  double time_s = 0.0;  // everything: densification, Ipopt, fallbacks, replay
};

// The linear solver smoothPath's Ipopt uses for `requested`: SparseLdl only where Ipopt's "ma27"
// is weave's LDL^T (MUMPS otherwise, also where a process had loaded HSL's MA27 first; neither
// is thread-safe).
SmoothingOptions::KktSolver effectiveKktSolver(SmoothingOptions::KktSolver requested);

// Throws GeometryError for a path with a wrong dof count or non-finite values.
SmoothingResult smoothPath(const ClearanceModel& model, const Path& path, const SmoothingOptions& options,
                           Clock::time_point deadline = Clock::time_point::max());
// The threshold smoothPath asks ClearanceModel::termFloor to reach for a term it may leave out:
// the margin and Ipopt's constraint tolerance. A caller that fills shared floors beforehand
// (SceneClearance::shareLinkPairFloors) asks for the same.
double smoothPathFloorThreshold(const SmoothingOptions& options);

// Greedy deterministic shortcutting: from each waypoint, the farthest later waypoint reachable
// by a straight segment whose certified clearance is at least margin_m (pieces halved until
// their bound reaches margin_m, at most down to 1 cm of body point motion).
Path shortcutPath(const ClearanceModel& model, const Path& path, double margin_m, Clock::time_point deadline);

// Replays the path at `step` per dof (every state checked with collisionFree). Returns the
// index of the first segment with a colliding state, or -1 when the whole path is free.
int replayPath(const ClearanceModel& model, const Path& path, const Eigen::VectorXd& step);

// Certified lower bound of the clearance along the path: the segment bound above over pieces of
// the path, a piece halved until its bound is within min(c / 2, 5 mm) of the smallest clearance c
// sampled so far or until no body point moves more than 1 cm along it (so the result is at most
// about 5 mm below the true clearance, and never above it).
double certifiedClearance(const ClearanceModel& model, const Path& path);

// Makes the angle dofs `angles` (continuous joints, a planar base's theta) move along the shorter
// arc between waypoints, so that linear interpolation of the result is what a validator that
// interpolates angles along the shorter arc executes.
Path unwrapPath(const Path& path, const std::vector<int>& angles);

double pathLength(const Path& path, const Eigen::VectorXd& weights);

// ---- time parameterization ----

struct TimingLimits {
  Eigen::VectorXd max_velocity;      // per dof, > 0 (m/s or rad/s)
  Eigen::VectorXd max_acceleration;  // per dof, > 0 (m/s^2 or rad/s^2)
};

// Timed samples (t_s[k], q[k]), t_s[0] = 0, strictly increasing. Between samples q moves
// linearly: v_k = (q[k+1] - q[k]) / (t[k+1] - t[k]). It starts and ends at rest; the
// acceleration at sample k is a_k = (v_k - v_{k-1}) / ((dt_{k-1} + dt_k) / 2) with v_{-1} = v_K = 0
// and dt_{-1} = dt_K = 0 (K segments). The limits hold when |v_kj| <= max_velocity_j and
// |a_kj| <= max_acceleration_j for every k, j.
struct Trajectory {
  std::vector<double> t_s;
  std::vector<Eigen::VectorXd> q;
  double duration_s() const { return t_s.empty() ? 0.0 : t_s.back(); }
};

// Time-optimal along the path in the discrete sense above: the path is resampled so that no
// sample is farther than max_sample_step (max-norm over dofs, dof units) from the next (every
// waypoint kept: the same polyline), then forward and backward passes over the segment speeds.
// Limits are met with a factor `safety` (< 1) to spare. A path of one waypoint (or none that
// differ) gives a single sample at t = 0. Throws GeometryError on bad limits.
Trajectory timeParameterize(const Path& path, const TimingLimits& limits, double max_sample_step = 0.05,
                            double safety = 0.999);

struct TrajectoryStats {
  double duration_s = 0.0;
  Eigen::VectorXd max_velocity;      // largest |v_kj| per dof
  Eigen::VectorXd max_acceleration;  // largest |a_kj| per dof
  double max_jerk = 0.0;             // largest |(a_{k+1,j} - a_kj) / dt_k| over k, j
};
TrajectoryStats trajectoryStats(const Trajectory& trajectory);

// The first violated limit ("sample 4, dof 2: velocity 1.3 > 1.2"), or "" when within limits
// (relative tolerance `tolerance`). Also checks that times start at 0 and strictly increase.
std::string checkTrajectory(const Trajectory& trajectory, const TimingLimits& limits, double tolerance = 1e-6);

}  // namespace weave::geometry
