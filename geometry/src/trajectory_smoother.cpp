// Path smoothing with Ipopt 3.11 (trajectory.h): the clearance model on CollisionScene, the NLP,
// shortcutting, replay. Every Ipopt type stays in this file (sparse_ldl.cpp, the linear solver
// given to Ipopt through its HSL loader, uses only the loader's C functions).
//
// The Hessian given to Ipopt is the objective's (constant, positive definite: the ends are
// fixed); the constraints' curvature is left out. The distance's second derivative is not
// available from witness points, and leaving it out keeps Ipopt's steps those of a convex model
// of the objective with linearized clearance (as sequential convex smoothers do); Ipopt's line
// search and filter still see the true constraint values.
#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include "sparse_ldl.h"
#include "weave/geometry/shape.h"
#include "weave/geometry/trajectory.h"

namespace weave::geometry {
namespace {

// Distances beyond this are capped (still a lower bound, still 1-Lipschitz): Ipopt needs finite
// constraint values, and nothing this far matters.
constexpr double kCap_m = 10.0;
// certifiedClearance splits so that no body point moves more than this per piece.
constexpr double kCertifyPiece_m = 0.01;
// Ipopt's constraint violation tolerance; the margin is raised by it so that an accepted
// solution keeps the margin.
constexpr double kConstraintTol = 1e-6;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

Eigen::VectorXd weightsFor(const SmoothingOptions& o, int n) {
  if (o.dof_weights.size() == 0) return Eigen::VectorXd::Ones(n);
  if (o.dof_weights.size() != n || !(o.dof_weights.array() >= 0).all())
    throw GeometryError("smoothPath: dof_weights must have one non-negative entry per dof");
  return o.dof_weights;
}

Eigen::VectorXd cappedDistances(const ClearanceModel& m, const Eigen::VectorXd& q, Eigen::MatrixXd* G,
                                const std::vector<char>* wanted = nullptr) {
  Eigen::VectorXd d;
  if (wanted) m.distancesOf(q, *wanted, d, G);
  else m.distances(q, d, G);
  for (Eigen::Index k = 0; k < d.size(); ++k)
    if (d[k] > kCap_m) {
      d[k] = kCap_m;
      if (G) G->row(k).setZero();
    }
  return d;
}

double maxDelta(const ClearanceModel& m, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double d = 0.0;
  for (int k = 0; k < m.numTerms(); ++k) d = std::max(d, m.segmentMotionBound(k, a, b));
  return d;
}

// Smallest entry; +inf for a model without moving bodies.
double minOf(const Eigen::VectorXd& d) { return d.size() ? d.minCoeff() : std::numeric_limits<double>::infinity(); }

struct Sample {
  Eigen::VectorXd q, d;  // a configuration and its capped distances
};

Sample sample(const ClearanceModel& m, const Eigen::VectorXd& q) { return {q, cappedDistances(m, q, nullptr)}; }

// The model's bounds over the segment a -> b of the terms with wanted[k] (segmentBounds: the
// swept distance less the chord deviation; -infinity where it has none), capped like the
// distances.
Eigen::VectorXd sweptBoundsOf(const ClearanceModel& m, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                              const std::vector<char>& wanted) {
  Eigen::VectorXd s;
  m.segmentBounds(a, b, wanted, s, nullptr, nullptr);
  return s.cwiseMin(kCap_m);
}

// Where bound[k] < need[k] (K entries each), raises bound[k] to the model's swept bound of the
// segment a -> b if that is higher, with one query for all those terms: both are lower bounds of
// the term over the segment.
void raiseBySwept(const ClearanceModel& m, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double* bound,
                  const double* need) {
  const int K = m.numTerms();
  std::vector<char> wanted(static_cast<std::size_t>(K), 0);
  bool any = false;
  for (int k = 0; k < K; ++k) any = (wanted[k] = bound[k] < need[k]) || any;
  if (!any) return;
  const Eigen::VectorXd swept = sweptBoundsOf(m, a, b, wanted);
  for (int k = 0; k < K; ++k)
    if (wanted[k]) bound[k] = std::max(bound[k], swept[k]);
}

// Certified clearance of the straight segment a -> b by halving it. Halving a piece never lowers
// its bound: d(mid) >= d(b) - delta/2 (distance is 1-Lipschitz in the points' positions, and
// no point moves more than delta/2 along the half), so (d(a) + d(mid) - delta/2) / 2 >=
// (d(a) + d(b) - delta) / 2. Every set of pieces therefore gives a valid lower bound, and a piece
// is only halved while that can matter:
// - a test (`enough` finite): is the clearance at least `enough`? A piece whose bound reaches it
//   is kept; a sampled state below it (every piece ending there has a bound at most its
//   distance) or a piece of at most kCertifyPiece_m still below it ends the test with a value
//   below `enough`.
// - a measure (`enough` infinite): pieces are halved until their bound is within
//   min(closest / 2, kCertifyPiece_m / 2) of the closest state sampled so far (`closest`, shared
//   over a path; the true clearance is at most it), or no term's distance changes by more than
//   kCertifyPiece_m along them.
// Per term: a term whose bound on a piece reaches the target is done there (its bound holds on
// every part of the piece), so a piece's halves carry, and its midpoint queries, only the terms
// still below it. An arm has dozens of terms (pairs of links) and one or two near the target.
// A piece's bound is the larger of the first-order one and the model's swept bound
// (sweptBoundsOf), which only the terms below the target ask for. Each is a valid bound of its
// own piece, so any set of pieces still certifies; halving never lowers the first-order bound
// (the swept one it may lower slightly).
double segmentClearance(const ClearanceModel& m, const Sample& a, const Sample& b, double enough, double& closest) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const bool test = enough < kInf;
  closest = std::min({closest, minOf(a.d), minOf(b.d)});
  if (test && closest < enough) return closest;
  const int K = m.numTerms();
  double c = kInf;
  struct Piece {
    Sample l, r;
    std::vector<int> terms;  // known at both ends
  };
  std::vector<Piece> stack;
  stack.push_back({a, b, {}});
  for (int k = 0; k < K; ++k) stack.back().terms.push_back(k);
  std::vector<char> wanted(static_cast<std::size_t>(K));
  std::vector<double> bounds(static_cast<std::size_t>(K)), targets(static_cast<std::size_t>(K));
  while (!stack.empty()) {
    Piece p = std::move(stack.back());
    stack.pop_back();
    const double slack = std::clamp(0.5 * closest, 0.0, 0.5 * kCertifyPiece_m);
    const double target = test ? enough : closest - slack;
    std::fill(bounds.begin(), bounds.end(), kInf);  // terms not on this piece: nothing to raise
    for (int k : p.terms) bounds[k] = 0.5 * (p.l.d[k] + p.r.d[k] - m.segmentMotionBound(k, p.l.q, p.r.q));
    std::fill(targets.begin(), targets.end(), target);
    raiseBySwept(m, p.l.q, p.r.q, bounds.data(), targets.data());
    std::vector<int> open;
    double open_bound = kInf;
    for (int k : p.terms) {
      if (bounds[k] >= target) c = std::min(c, bounds[k]);
      else {
        open.push_back(k);
        open_bound = std::min(open_bound, bounds[k]);
      }
    }
    if (open.empty()) continue;
    if (maxDelta(m, p.l.q, p.r.q) <= kCertifyPiece_m) {
      c = std::min(c, open_bound);
      if (test) return c;  // below enough
      continue;
    }
    std::fill(wanted.begin(), wanted.end(), 0);
    for (int k : open) wanted[k] = 1;
    const Eigen::VectorXd q_mid = 0.5 * (p.l.q + p.r.q);
    Sample mid{q_mid, cappedDistances(m, q_mid, nullptr, &wanted)};
    for (int k : open) closest = std::min(closest, mid.d[k]);
    if (test && closest < enough) return closest;
    stack.push_back({mid, std::move(p.r), open});
    stack.push_back({std::move(p.l), std::move(mid), std::move(open)});
  }
  return c;
}

// certifiedClearance over the path's waypoints with their distances.
double certifiedClearanceOf(const ClearanceModel& m, const std::vector<Sample>& samples) {
  if (samples.size() == 1) return minOf(samples.front().d);
  double c = std::numeric_limits<double>::infinity(), closest = c;
  for (std::size_t i = 0; i + 1 < samples.size(); ++i)
    c = std::min(c, segmentClearance(m, samples[i], samples[i + 1], std::numeric_limits<double>::infinity(), closest));
  return c;
}

// Term k's certificate on the segment a -> b, (d_a + d_b - delta_k) / 2 with delta_k the
// model's segmentMotionBound, where it could be below `need`: the per-dof sum with the static
// speeds is at least delta_k (at no kinematics cost), so where it already reaches `need` that
// value is returned instead. Either way the result is >= need exactly when the certificate is.
double certificateVs(const ClearanceModel& m, int k, const Eigen::VectorXd& a, const Eigen::VectorXd& b, double d_a,
                     double d_b, double need) {
  const double sum = 0.5 * (d_a + d_b);
  const double fast = sum - 0.5 * (m.pointSpeedBound(k).array() * (b - a).array().abs()).sum();
  return fast >= need ? fast : sum - 0.5 * m.segmentMotionBound(k, a, b);
}

// The certificate of every row (segment i, term k) at i * K + k against its `need`
// (certificateVs: each entry is >= need exactly when the certificate is), from the waypoints'
// distances; where that first-order certificate is below need, the model's swept bound
// (sweptBoundsOf) if it is higher. Both are lower bounds of the term over the segment.
std::vector<double> rowCertificatesOf(const ClearanceModel& m, const std::vector<Sample>& samples,
                                      const std::vector<double>& need) {
  const int K = m.numTerms();
  std::vector<double> out;
  for (std::size_t i = 0; i + 1 < samples.size(); ++i) {
    for (int k = 0; k < K; ++k)
      out.push_back(certificateVs(m, k, samples[i].q, samples[i + 1].q, samples[i].d[k], samples[i + 1].d[k],
                                  need[out.size()]));
    raiseBySwept(m, samples[i].q, samples[i + 1].q, &out[i * K], &need[i * K]);
  }
  return out;
}

// rowCertificatesOf the path; its waypoints' distances are left in `samples` (for certifiedClearanceOf).
std::vector<double> rowCertificates(const ClearanceModel& m, const Path& path, const std::vector<double>& need,
                                    std::vector<Sample>& samples) {
  samples.clear();
  for (const Eigen::VectorXd& q : path) samples.push_back(sample(m, q));
  return rowCertificatesOf(m, samples, need);
}

// The margin each row (segment i, term k, at i * K + k) keeps: `margin`, except on the first and
// last segment where an end's own clearance is below twice the margin: half of it there. A row's
// certificate is at most the smaller clearance of its two ends (the bound is 1-Lipschitz), so a
// row at an end closer than the margin could never hold; half of the end's clearance can, with a
// short first (last) segment.
std::vector<double> rowMargins(const Eigen::VectorXd& d_start, const Eigen::VectorXd& d_end, int segments,
                               double margin) {
  const int K = static_cast<int>(d_start.size());
  std::vector<double> out(static_cast<std::size_t>(segments * K), margin);
  for (int k = 0; k < K; ++k) {
    out[k] = std::min(out[k], 0.5 * d_start[k]);
    out[(segments - 1) * K + k] = std::min(out[(segments - 1) * K + k], 0.5 * d_end[k]);
  }
  return out;
}

// The bound of the NLP's first-order row of term k for a segment, (d_k(a) + d_k(b) - sum_j L_kj
// |b_j - a_j|) / 2 with the static point speeds L = pointSpeedBound(k) (at least the
// certificate's, which may use tighter ones over the segment's own configurations).
double rowBound(const ClearanceModel& m, const Eigen::VectorXd& da, const Eigen::VectorXd& db,
                const Eigen::VectorXd& a, const Eigen::VectorXd& b, int k) {
  return 0.5 * (da[k] + db[k] - (m.pointSpeedBound(k).array() * (b - a).array().abs()).sum());
}

// Ipopt's path is not used where it is longer than this times a collision-free warm start (the
// shortcut path is kept): at most the 1.1 of the target for free straight lines (issue 7).
constexpr double kDetour = 1.1;

// Solves with the active set grown by violated rows at most this often.
constexpr int kMaxRounds = 4;
// Stall test (SmoothingOptions::stall_iterations): the constraint violation's minimum over the
// last this many iterations against its minimum before them.
constexpr int kStallWindow = 10;

// Distances remembered per waypoint of a warm start and term, with the configuration each was
// queried at (column k of q[i]): lower bounds anywhere near it (SmoothingNlp::fullWorst).
struct DistanceMemo {
  std::vector<Eigen::MatrixXd> q;  // [i]: n x K
  std::vector<Eigen::VectorXd> d;  // [i]: K, capped

  explicit DistanceMemo(const std::vector<Sample>& samples) {
    for (const Sample& s : samples) {
      q.push_back(s.q.replicate(1, s.d.size()));
      d.push_back(s.d);
    }
  }
};

// ---- the NLP ----
//
// Variables: the interior waypoints q_1 .. q_{N-2} (n each), then, for every segment i with at
// least one clearance row, per dof j a slack t_ij >= |q_{i+1,j} - q_{i,j}| (two linear
// constraints), so that delta_k = sum_j L_kj t_ij is linear and smooth: |x| itself has a kink
// where a dof stops moving, on which Ipopt cycles. Constraints: the clearance rows (segment i,
// term k) of the active set, then the slack rows. A clearance row is first-order, (d_k(q_i) +
// d_k(q_{i+1}) - sum_j L_kj t_ij) / 2, or swept, D_k(q_i, q_{i+1}) - rho_k(t_i) (trajectory.h),
// whichever is higher on the warm start; rho_k is a quadratic in the motions, smooth and
// increasing, so the slacks serve it as they do delta_k. Its curvature is left out of the
// Hessian, as the distances' is.
//
// The active set: a row whose certificate on the warm start exceeds the margin by a wide band
// cannot bind near it, so it is left out of the NLP (with its segment's slacks, and the distance
// queries of waypoints no active row needs). Every candidate (the solution, a best feasible
// iterate) is checked against all rows (fullWorst); smoothPath adds the violated rows and solves
// again, so what is returned keeps the margin on every segment and term, as with all rows.
class SmoothingNlp : public Ipopt::TNLP {
  // How dof j's motion |q_{i+1,j} - q_{i,j}| on segment i enters the clearance rows: a slack
  // (slack >= 0: its index; rows t - dq >= 0, t + dq >= 0), or, where the warm start moves the
  // dof by more than options.fix_direction_above, its signed motion s dq with the row s dq >= 0 (|dq| = s dq there:
  // the same bound with one variable and one row fewer; the dof keeps its direction on that
  // segment). First row of it: `row` after the clearance rows.
  struct Move {
    int i, j, slack;
    double sign;
    int row;
  };

 public:
  // memo: the distances at the warm start's waypoints (all terms), kept up to date by the solve.
  SmoothingNlp(const ClearanceModel& model, Path warm, const SmoothingOptions& o, const Eigen::VectorXd& W,
               const std::vector<char>& active, const std::vector<double>& row_margin, DistanceMemo& memo,
               Clock::time_point deadline)
      : m_(model), memo_(memo), q_(std::move(warm)), n_(model.numDofs()), N_(static_cast<int>(q_.size())),
        K_(model.numTerms()), deadline_(deadline), row_margin_(row_margin), active_(active),
        stall_after_(o.stall_iterations), progress_window_(o.progress_iterations), progress_tol_(o.progress_tolerance) {
    const double M = N_ - 1;
    for (int j = 0; j < n_; ++j) {
      cv_.push_back(o.velocity_weight * M * W[j] * W[j]);
      ca_.push_back(o.acceleration_weight * M * M * M * W[j] * W[j]);
    }
    need_.assign(N_, 0);
    terms_at_.assign(N_, std::vector<char>(K_, 0));
    move_of_.assign(static_cast<std::size_t>((N_ - 1) * n_), -1);
    swept_terms_.assign(N_ - 1, std::vector<char>(K_, 0));
    row_kind_.assign(static_cast<std::size_t>((N_ - 1) * K_), 0);
    SD_.resize(N_ - 1);
    SG0_.resize(N_ - 1);
    SG1_.resize(N_ - 1);
    int slacks = 0, move_rows = 0;
    for (int i = 0; i + 1 < N_; ++i) {
      // Each active row is first-order or swept, whichever bound is higher on the warm start.
      std::vector<char> wanted(static_cast<std::size_t>(K_), 0);
      bool any = false;
      for (int k = 0; k < K_; ++k) any = (wanted[k] = active_[i * K_ + k]) || any;
      if (!any) continue;
      const Eigen::VectorXd swept = sweptBoundsOf(m_, q_[i], q_[i + 1], wanted);
      for (int k = 0; k < K_; ++k)
        if (active_[i * K_ + k]) {
          rows_.emplace_back(i, k);
          const double first_order = 0.5 * (memo_.d[i][k] + memo_.d[i + 1][k] -
                                            m_.pointSpeedBound(k).dot((q_[i + 1] - q_[i]).cwiseAbs()));
          const bool use_swept = swept[k] > first_order;
          row_kind_[i * K_ + k] = use_swept ? 2 : 1;
          swept_row_.push_back(use_swept);
          if (use_swept) {
            swept_terms_[i][k] = 1;
          } else {
            need_[i] = need_[i + 1] = 1;
            terms_at_[i][k] = terms_at_[i + 1][k] = 1;
          }
          if (move_of_[i * n_] >= 0) continue;
          for (int j = 0; j < n_; ++j) {
            const double dq = q_[i + 1][j] - q_[i][j];
            Move mv{i, j, -1, dq > 0 ? 1.0 : -1.0, move_rows};
            if (!(std::abs(dq) > o.fix_direction_above)) mv.slack = slacks++;
            move_rows += mv.slack >= 0 ? 2 : 1;
            move_of_[i * n_ + j] = static_cast<int>(moves_.size());
            moves_.push_back(mv);
          }
        }
    }
    fallback_.assign(rows_.size(), 0);
    num_move_rows_ = move_rows;
    D_.resize(N_);
    G_.resize(N_);
    for (int i : {0, N_ - 1}) D_[i] = cappedDistances(m_, q_[i], &G_[i]);
    t_.assign(static_cast<std::size_t>(slacks), 0.0);
    warm_f_ = objective();  // a "best feasible" point must improve on the warm start
    buildHessian();
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = numWaypointVars() + numSlacks();
    m = numClearanceRows() + num_move_rows_;
    nnz_jac_g = 0;
    for (const auto& [i, k] : rows_) {
      nnz_jac_g += n_ * (interior(i) + interior(i + 1));
      for (int j = 0; j < n_; ++j) nnz_jac_g += moves_[move_of_[i * n_ + j]].slack >= 0 ? 1 : interior(i) + interior(i + 1);
    }
    for (const Move& mv : moves_) nnz_jac_g += (mv.slack >= 0 ? 2 : 1) * (interior(mv.i) + interior(mv.i + 1) + (mv.slack >= 0));
    nnz_h_lag = static_cast<Ipopt::Index>(hess_.size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    const Eigen::VectorXd &lo = m_.lowerLimits(), &hi = m_.upperLimits();
    for (int v = 0; v < numWaypointVars(); ++v) {
      const int j = v % n_;
      x_l[v] = std::isfinite(lo[j]) ? lo[j] : -2e19;
      x_u[v] = std::isfinite(hi[j]) ? hi[j] : 2e19;
    }
    for (int v = numWaypointVars(); v < numWaypointVars() + numSlacks(); ++v) {
      x_l[v] = 0.0;
      x_u[v] = 2e19;
    }
    for (int c = 0; c < numClearanceRows(); ++c) {
      g_l[c] = row_margin_[rows_[c].first * K_ + rows_[c].second] + kConstraintTol;
      g_u[c] = 2e19;
    }
    for (int c = numClearanceRows(); c < numClearanceRows() + num_move_rows_; ++c) {
      g_l[c] = 0.0;
      g_u[c] = 2e19;
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool, Ipopt::Number*) override {
    if (!init_x) return true;
    for (int v = 0; v < numWaypointVars(); ++v) x[v] = q_[1 + v / n_][v % n_];
    for (const Move& mv : moves_)
      if (mv.slack >= 0) x[numWaypointVars() + mv.slack] = std::abs(q_[mv.i + 1][mv.j] - q_[mv.i][mv.j]) + 1e-9;
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Number& f) override {
    load(x, new_x);
    f = objective();
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad) override {
    load(x, new_x);
    std::fill(grad, grad + n, 0.0);
    auto add = [&](int i, int j, double v) {
      if (interior(i)) grad[(i - 1) * n_ + j] += v;
    };
    for (int i = 0; i + 1 < N_; ++i)
      for (int j = 0; j < n_; ++j) {
        const double e = 2 * cv_[j] * (q_[i + 1][j] - q_[i][j]);
        add(i + 1, j, e);
        add(i, j, -e);
      }
    for (int i = 1; i + 1 < N_; ++i)
      for (int j = 0; j < n_; ++j) {
        const double e = 2 * ca_[j] * (q_[i + 1][j] - 2 * q_[i][j] + q_[i - 1][j]);
        add(i + 1, j, e);
        add(i, j, -2 * e);
        add(i - 1, j, e);
      }
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Number* g) override {
    if (!evaluate(x, new_x)) return false;
    double worst = std::numeric_limits<double>::infinity();
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const auto [i, k] = rows_[r];
      if (swept_row_[r] && !fallback_[r]) {
        // The swept distance less the chord deviation of the segment's motions as the NLP sees
        // them (slacks >= |dq|, or s dq); the certificate: the actual |dq|.
        g[r] = SD_[i][k] - m_.chordDeviation(k, motions(i));
        if (worst >= 0.0)
          worst = std::min(worst, SD_[i][k] - m_.chordDeviation(k, (q_[i + 1] - q_[i]).cwiseAbs()) -
                                      row_margin_[i * K_ + k]);
        continue;
      }
      const Eigen::VectorXd& L = m_.pointSpeedBound(k);
      double dl = 0.0;
      for (int j = 0; j < n_; ++j) dl += L[j] * motion(moves_[move_of_[i * n_ + j]]);
      g[r] = 0.5 * (D_[i][k] + D_[i + 1][k] - dl);
      // The certificate itself, with |dq| for the slack: what decides feasibility below (only its
      // sign is used, so a row certificateVs clears cheaply needs no kinematics).
      if (worst < 0.0) continue;
      const double need = row_margin_[i * K_ + k];
      worst = std::min(worst, certificateVs(m_, k, q_[i], q_[i + 1], D_[i][k], D_[i + 1][k], need) - need);
    }
    for (const Move& mv : moves_) {
      const double dq = q_[mv.i + 1][mv.j] - q_[mv.i][mv.j];
      const int row = numClearanceRows() + mv.row;
      if (mv.slack >= 0) {
        g[row] = t_[mv.slack] - dq;
        g[row + 1] = t_[mv.slack] + dq;
      } else {
        g[row] = mv.sign * dq;
      }
    }
    // Remember the points feasible on the active rows (iterates and trial points alike) that
    // improve on the warm start. They are checked on every row only when one is to be used (the
    // progress stop, bestFeasible), lowest objective first: most solves converge and use none,
    // and checking each as it came was a sixth of the smoothing time of Panda problem2.
    if (worst >= 0.0) {
      const double f = objective();
      if (f < warm_f_) {
        candidates_.push_back({f, q_, D_, SD_, callbacks_, 0});
        makeRoom();
      }
    }
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool new_x, Ipopt::Index, Ipopt::Index, Ipopt::Index* rows,
                  Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values && !evaluate(x, new_x)) return false;
    Ipopt::Index e = 0;
    auto put = [&](int row, int col, double v) {
      if (values) values[e] = v;
      else {
        rows[e] = row;
        cols[e] = col;
      }
      ++e;
    };
    Eigen::VectorXd c(n_);  // d row / d motion_j
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      const auto [i, k] = rows_[r];
      const int row = static_cast<int>(r);
      const bool swept = swept_row_[r] && !fallback_[r];
      for (int w : {i, i + 1})
        if (interior(w))
          for (int j = 0; j < n_; ++j) {
            double v = 0.0;
            if (values) v = swept ? (w == i ? SG0_[i](k, j) : SG1_[i](k, j)) : 0.5 * G_[w](k, j);
            put(row, (w - 1) * n_ + j, v);
          }
      if (values && swept) {
        m_.chordDeviation(k, motions(i), &c);
        c = -c;
      } else if (values) {
        c = -0.5 * m_.pointSpeedBound(k);
      }
      for (int j = 0; j < n_; ++j) {
        const Move& mv = moves_[move_of_[i * n_ + j]];
        const double cj = values ? c[j] : 0.0;
        if (mv.slack >= 0) {
          put(row, numWaypointVars() + mv.slack, cj);
        } else {  // c_j s (q_{i+1,j} - q_{i,j}); Ipopt sums duplicate entries
          if (interior(i + 1)) put(row, i * n_ + j, cj * mv.sign);
          if (interior(i)) put(row, (i - 1) * n_ + j, -cj * mv.sign);
        }
      }
    }
    for (const Move& mv : moves_) {
      const int i = mv.i, j = mv.j;
      if (mv.slack >= 0) {
        for (int sign : {0, 1}) {
          const int row = numClearanceRows() + mv.row + sign;
          const double s = sign == 0 ? -1.0 : 1.0;  // row: t - dq  or  t + dq
          put(row, numWaypointVars() + mv.slack, 1.0);
          if (interior(i + 1)) put(row, i * n_ + j, s);          // q_{i+1}: variable block i
          if (interior(i)) put(row, (i - 1) * n_ + j, -s);       // q_i
        }
      } else {  // row: s dq >= 0
        const int row = numClearanceRows() + mv.row;
        if (interior(i + 1)) put(row, i * n_ + j, mv.sign);
        if (interior(i)) put(row, (i - 1) * n_ + j, -mv.sign);
      }
    }
    return true;
  }

  bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number obj_factor, Ipopt::Index, const Ipopt::Number*,
              bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    Ipopt::Index e = 0;
    for (const auto& [rc, v] : hess_) {
      if (values) values[e] = obj_factor * v;
      else {
        rows[e] = rc.first;
        cols[e] = rc.second;
      }
      ++e;
    }
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index, Ipopt::Number obj_value, Ipopt::Number inf_pr, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    if (Clock::now() >= deadline_) return false;
    // Once a feasible point has been seen, a solve whose best feasible objective improves by less
    // than progress_tol_ (relative) over progress_window_ iterations is stopped and that point is
    // used. On the tidy-up examples the distances' witness points switch between iterations, so
    // Ipopt's own optimality test is rarely met there; the iterations after the objective
    // flattens move the path by millimetres. Not while the iterate's own objective is still well
    // below the best feasible one (an infeasible iterate on its way: a warm start that keeps
    // every row is feasible at once, and Ipopt's first steps may leave the feasible set).
    // Candidates not yet checked on every row count as feasible here; the best one is checked
    // before the solve stops at it, and one that fails is dropped and the test made again.
    const int it = callbacks_++;
    while (progress_window_ > 0 && it >= progress_window_) {
      Candidate* best = bestCandidate(it);
      const double now = best ? best->f : std::numeric_limits<double>::infinity();
      const double then = bestObjective(it - progress_window_);
      if (!std::isfinite(now) || !(then - now <= progress_tol_ * now) || !(obj_value >= (1 - progress_tol_) * now))
        break;
      if (check(*best)) {
        no_progress_ = true;
        return false;
      }
    }
    // A solve that has seen no point feasible on the active rows and whose constraint violation
    // has not halved over the last kStallWindow iterations rarely finds one later (tidy-up
    // examples: such solves ran all iterations without one); stop it, the caller shortcuts.
    if (mode == Ipopt::RegularMode && stall_after_ > 0) {
      inf_pr_.push_back(inf_pr);
      const int it = static_cast<int>(inf_pr_.size()) - 1;
      if (candidates_.empty() && it >= stall_after_ && it >= kStallWindow) {
        const double before = *std::min_element(inf_pr_.begin(), inf_pr_.end() - kStallWindow);
        const double recent = *std::min_element(inf_pr_.end() - kStallWindow, inf_pr_.end());
        if (recent > 0.5 * before) {
          stalled_ = true;
          return false;
        }
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    load(x, true);
    solution_ = q_;
  }

  Ipopt::SolverReturn status() const { return status_; }
  const Path& solution() const { return solution_; }
  // The feasible point (certificate >= margin on every row) with the lowest objective seen, of the
  // kCandidatesKept lowest that were feasible on the active rows; empty if none. Queries the
  // clearance at those points (call it after the solve).
  const Path& bestFeasible() {
    static const Path kNone;
    for (;;) {
      Candidate* c = bestCandidate(std::numeric_limits<int>::max());
      if (!c) return kNone;
      if (check(*c)) return c->q;
    }
  }
  const std::string& error() const { return error_; }
  // Stopped early: no feasible point seen and no progress in the constraint violation.
  bool stalled() const { return stalled_; }
  // Stopped at a feasible point: the best feasible objective stopped improving (bestFeasible()).
  bool noProgress() const { return no_progress_; }
  int callbacks() const { return callbacks_ - 1; }
  int iterationsSeen() const { return static_cast<int>(inf_pr_.size()) - 1; }

 private:
  static double sq(double x) { return x * x; }
  int numWaypointVars() const { return (N_ - 2) * n_; }
  int numSlacks() const { return static_cast<int>(t_.size()); }
  int numClearanceRows() const { return static_cast<int>(rows_.size()); }
  // How far dof j moves along segment i, as the NLP sees it: the slack, or s dq (s dq >= 0 is a row).
  double motion(const Move& mv) const {
    return mv.slack >= 0 ? t_[mv.slack] : mv.sign * (q_[mv.i + 1][mv.j] - q_[mv.i][mv.j]);
  }
  bool interior(int i) const { return i > 0 && i < N_ - 1; }
  // motion() of every dof on segment i (a segment with active rows).
  Eigen::VectorXd motions(int i) const {
    Eigen::VectorXd m(n_);
    for (int j = 0; j < n_; ++j) m[j] = motion(moves_[move_of_[i * n_ + j]]);
    return m;
  }


  // q: the loaded point (q_; the swept rows' distances SD_ are its).
  // The smallest certificate less its row's margin over all rows (active or not) at the loaded
  // point (>= 0: feasible), or a value of the same sign; D_ is current (evaluate) at the
  // waypoints the active rows need. The other terms are first bounded from the distances
  // remembered for them (memo_: distance is 1-Lipschitz in body motion, and no point of term k
  // moves more than sum_j L_kj |q_j - q'_j| along the straight line from q' to q); only where a
  // row's certificate from those bounds falls short of its margin are they queried (and
  // remembered). The iterates of a solve move little from one to the next, so most rows far
  // from their margin cost no query.
  double fullWorst(const Path& q) const {
    std::vector<Eigen::VectorXd> d(N_);
    std::vector<std::vector<char>> bounded(N_);  // [i][k]: d[i][k] is a bound from memo_, not a query
    for (int i = 0; i < N_; ++i) {
      bounded[i].assign(K_, 0);
      if (!interior(i)) {
        d[i] = D_[i];
        continue;
      }
      d[i].resize(K_);
      for (int k = 0; k < K_; ++k) {
        if (need_[i] && terms_at_[i][k]) {
          d[i][k] = D_[i][k];
        } else {
          d[i][k] = memo_.d[i][k] - m_.pointSpeedBound(k).dot((q[i] - memo_.q[i].col(k)).cwiseAbs());
          bounded[i][k] = 1;
        }
      }
    }
    auto rowWorst = [&](int i, int k) {
      const double need = row_margin_[i * K_ + k];
      return certificateVs(m_, k, q[i], q[i + 1], d[i][k], d[i + 1][k], need) - need;
    };
    std::vector<std::vector<char>> query(N_, std::vector<char>(K_, 0));
    for (int i = 0; i + 1 < N_; ++i)
      for (int k = 0; k < K_; ++k)
        if ((bounded[i][k] || bounded[i + 1][k]) && rowWorst(i, k) < 0.0) query[i][k] = query[i + 1][k] = 1;
    Eigen::VectorXd exact;
    for (int i = 0; i < N_; ++i) {
      bool any = false;
      for (int k = 0; k < K_; ++k) any = any || (query[i][k] &= bounded[i][k]);
      if (!any) continue;
      exact = cappedDistances(m_, q[i], nullptr, &query[i]);
      for (int k = 0; k < K_; ++k)
        if (query[i][k]) {
          d[i][k] = memo_.d[i][k] = exact[k];
          memo_.q[i].col(k) = q[i];
        }
    }
    // Only the sign is used: rows the static per-dof sum already clears skip the kinematics.
    // Swept rows (active, with their distance at this point) by their own certificate; any
    // other row still short of its margin is given the swept bound too (a segment's in one query).
    constexpr double kNone = -std::numeric_limits<double>::infinity();
    double worst = std::numeric_limits<double>::infinity();
    std::vector<double> cert(static_cast<std::size_t>(K_)), need(static_cast<std::size_t>(K_));
    for (int i = 0; i + 1 < N_; ++i) {
      for (int k = 0; k < K_; ++k) {
        const double margin = row_margin_[i * K_ + k];
        const bool swept = row_kind_[i * K_ + k] == 2 && SD_[i][k] > kNone;
        cert[k] = swept ? SD_[i][k] - m_.chordDeviation(k, (q[i + 1] - q[i]).cwiseAbs()) : rowWorst(i, k) + margin;
        need[k] = swept ? kNone : margin;  // a swept row's certificate is its swept bound already
      }
      raiseBySwept(m_, q[i], q[i + 1], cert.data(), need.data());
      for (int k = 0; k < K_; ++k) worst = std::min(worst, cert[k] - row_margin_[i * K_ + k]);
      if (worst < 0.0) return worst;
    }
    return worst;
  }

  double objective() const {
    double f = 0.0;
    for (int i = 0; i + 1 < N_; ++i)
      for (int j = 0; j < n_; ++j) f += cv_[j] * sq(q_[i + 1][j] - q_[i][j]);
    for (int i = 1; i + 1 < N_; ++i)
      for (int j = 0; j < n_; ++j) f += ca_[j] * sq(q_[i + 1][j] - 2 * q_[i][j] + q_[i - 1][j]);
    return f;
  }

  void load(const Ipopt::Number* x, bool new_x) {
    if (new_x) evaluated_ = false;  // D_ and G_ belong to the previous x
    for (int i = 1; i + 1 < N_; ++i)
      for (int j = 0; j < n_; ++j) q_[i][j] = x[(i - 1) * n_ + j];
    for (int v = 0; v < numSlacks(); ++v) t_[v] = x[numWaypointVars() + v];
  }

  // Distances (and gradients) once per new x, at the waypoints an active row needs.

  // A point feasible on the active rows with the distances evaluate found there (what fullWorst
  // reads), seen before callback `seen_at`; state 0: not checked on every row yet, 1: checked
  // feasible (one that fails the check is dropped).
  struct Candidate {
    double f;
    Path q;
    std::vector<Eigen::VectorXd> D, SD;
    int seen_at;
    int state;
  };
  // The candidate with the lowest objective seen by callback `upto` (inclusive), or null.
  Candidate* bestCandidate(int upto) {
    Candidate* best = nullptr;
    for (Candidate& c : candidates_)
      if (c.seen_at <= upto && (!best || c.f < best->f)) best = &c;
    return best;
  }
  // At most kCandidatesKept candidates, never losing the one bestFeasible() would return: a
  // candidate above the lowest one known feasible is of no use and goes first; without one, the
  // lowest candidates are checked until one is feasible (those that fail are dropped).
  void makeRoom() {
    while (candidates_.size() > kCandidatesKept) {
      Candidate *feasible = nullptr, *unchecked = nullptr, *highest = &candidates_.front();
      for (Candidate& c : candidates_) {
        if (c.state == 1 && (!feasible || c.f < feasible->f)) feasible = &c;
        if (c.state == 0 && (!unchecked || c.f < unchecked->f)) unchecked = &c;
        if (c.f > highest->f) highest = &c;
      }
      if (feasible && highest->f > feasible->f) candidates_.erase(candidates_.begin() + (highest - candidates_.data()));
      else if (unchecked) check(*unchecked);
      else candidates_.erase(candidates_.begin() + (highest - candidates_.data()));
    }
  }
  double bestObjective(int upto) {
    const Candidate* c = bestCandidate(upto);
    return c ? c->f : std::numeric_limits<double>::infinity();
  }
  // Checks c on every row: true if feasible (its state becomes 1), else c is dropped. Its point
  // and distances are loaded (Ipopt's next call loads its own x, as every callback does, and
  // evaluated_ is left false).
  bool check(Candidate& c) {
    if (c.state == 1) return true;
    q_ = c.q;
    D_ = c.D;
    SD_ = c.SD;
    const bool ok = fullWorst(q_) >= 0.0;
    evaluated_ = false;
    if (ok) c.state = 1;
    else candidates_.erase(candidates_.begin() + (&c - candidates_.data()));
    return ok;
  }
  bool evaluate(const Ipopt::Number* x, bool new_x) {
    load(x, new_x);
    if (evaluated_) return true;
    try {
      for (int i = 1; i + 1 < N_; ++i)
        if (need_[i]) D_[i] = cappedDistances(m_, q_[i], &G_[i], &terms_at_[i]);
      // Swept rows: one query per segment. Where a swept distance is missing (hulls that
      // touch), the row is first-order at this point: the ends' distances of its term.
      std::vector<std::vector<char>> extra(N_);
      for (int i = 0; i + 1 < N_; ++i) {
        if (std::find(swept_terms_[i].begin(), swept_terms_[i].end(), 1) == swept_terms_[i].end()) continue;
        m_.sweptDistances(q_[i], q_[i + 1], swept_terms_[i], SD_[i], &SG0_[i], &SG1_[i]);
        for (int k = 0; k < K_; ++k)
          if (swept_terms_[i][k] && SD_[i][k] > kCap_m) {
            SD_[i][k] = kCap_m;
            SG0_[i].row(k).setZero();
            SG1_[i].row(k).setZero();
          }
      }
      for (std::size_t r = 0; r < rows_.size(); ++r) {
        const auto [i, k] = rows_[r];
        fallback_[r] = swept_row_[r] && !(SD_[i][k] > -std::numeric_limits<double>::infinity());
        if (!fallback_[r]) continue;
        for (int w : {i, i + 1}) {
          if (!interior(w) || (need_[w] && terms_at_[w][k])) continue;
          if (extra[w].empty()) extra[w].assign(K_, 0);  // one query per waypoint for all its rows' terms
          extra[w][k] = 1;
        }
      }
      for (int w = 1; w + 1 < N_; ++w) {
        if (extra[w].empty()) continue;
        Eigen::MatrixXd G;
        const Eigen::VectorXd d = cappedDistances(m_, q_[w], &G, &extra[w]);
        if (D_[w].size() != K_) {
          D_[w] = Eigen::VectorXd::Constant(K_, std::numeric_limits<double>::quiet_NaN());
          G_[w] = Eigen::MatrixXd::Zero(K_, n_);
        }
        for (int k = 0; k < K_; ++k)
          if (extra[w][k]) {
            D_[w][k] = d[k];
            G_[w].row(k) = G.row(k);
          }
      }
    } catch (const std::exception& e) {
      error_ = e.what();
      return false;
    }
    evaluated_ = true;
    return true;
  }

  void buildHessian() {
    auto add = [&](int a, int b, int j, double v) {  // waypoints a, b; dof j
      if (!interior(a) || !interior(b)) return;
      int r = (a - 1) * n_ + j, c = (b - 1) * n_ + j;
      if (r < c) std::swap(r, c);
      hess_[{r, c}] += v;
    };
    for (int i = 0; i + 1 < N_; ++i)
      for (int j = 0; j < n_; ++j) {
        add(i, i, j, 2 * cv_[j]);
        add(i + 1, i + 1, j, 2 * cv_[j]);
        add(i, i + 1, j, -2 * cv_[j]);
      }
    const int offs[3] = {-1, 0, 1};
    const double coef[3] = {1, -2, 1};
    for (int i = 1; i + 1 < N_; ++i)
      for (int j = 0; j < n_; ++j)
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b <= a; ++b)
            add(i + offs[a], i + offs[b], j, 2 * ca_[j] * coef[a] * coef[b]);  // each pair once: lower triangle
  }

  const ClearanceModel& m_;
  DistanceMemo& memo_;
  Path q_;
  int n_, N_, K_;
  Clock::time_point deadline_;
  std::vector<double> row_margin_;  // row (i, k) at i * K + k keeps at least this (meters)
  std::vector<double> cv_, ca_, t_;
  std::vector<Eigen::VectorXd> D_;
  std::vector<Eigen::MatrixXd> G_;
  std::map<std::pair<int, int>, double> hess_;  // lower triangle
  std::vector<char> active_;                       // row (i, k) at i * K + k is in the NLP
  std::vector<std::pair<int, int>> rows_;          // the active rows (segment, term), in order
  std::vector<char> need_;                         // waypoint i is needed by an active row
  std::vector<std::vector<char>> terms_at_;        // [i][k]: an active row needs term k at waypoint i
  std::vector<char> swept_row_;                    // active row r is swept (else first-order)
  std::vector<char> fallback_;                     // swept row r is first-order at this point (no swept distance)
  std::vector<char> row_kind_;                     // row (i, k) at i * K + k: 0 inactive, 1 first-order, 2 swept
  std::vector<std::vector<char>> swept_terms_;     // [i][k]: segment i's swept rows
  std::vector<Eigen::VectorXd> SD_;                // [i]: segment i's swept distances (its swept rows' terms)
  std::vector<Eigen::MatrixXd> SG0_, SG1_;         // [i]: their gradients at q_i, q_{i+1}
  std::vector<Move> moves_;                        // (segment, dof) of the segments with active rows
  std::vector<int> move_of_;                       // (i, j) at i * n + j: index in moves_, or -1
  int num_move_rows_ = 0;
  bool evaluated_ = false;
  Ipopt::SolverReturn status_ = Ipopt::UNASSIGNED;
  Path solution_;
  // Points feasible on the active rows with their objectives below warm_f_: the kCandidatesKept lowest.
  static constexpr std::size_t kCandidatesKept = 64;
  std::vector<Candidate> candidates_;
  double warm_f_ = 0.0;  // the warm start's objective
  int stall_after_ = 0;          // options.stall_iterations
  std::vector<double> inf_pr_;   // Ipopt's constraint violation per iteration (regular mode)
  bool stalled_ = false;
  int progress_window_ = 0;         // options.progress_iterations
  double progress_tol_ = 0.0;       // options.progress_tolerance
  int callbacks_ = 0;  // intermediate_callback calls so far
  bool no_progress_ = false;
  std::string error_;
};

// One IpoptApplication per thread, initialized once with the options every solve shares (each
// solve sets its own limits): creating one registers all of Ipopt's options, about 4 % of the
// smoothing time of a tidy-up plan with one per solve. Null if Ipopt cannot be initialized.
Ipopt::SmartPtr<Ipopt::IpoptApplication> ipoptApplication() {
  thread_local Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  if (Ipopt::IsValid(app)) return app;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> a = IpoptApplicationFactory();
  a->Options()->SetStringValue("sb", "yes");
  a->Options()->SetIntegerValue("print_level", 0);
  a->Options()->SetNumericValue("constr_viol_tol", kConstraintTol);
  a->Options()->SetNumericValue("acceptable_constr_viol_tol", kConstraintTol);
  a->Options()->SetIntegerValue("acceptable_iter", 1);
  a->Options()->SetStringValue("mu_strategy", "adaptive");
  // The quality-function oracle (the default of the adaptive strategy) solves the KKT system
  // several times per iteration; on these small systems MUMPS's fixed cost per call dominates,
  // so the probing oracle (two solves) and no forced refinement step are much cheaper per
  // iteration, with about as many iterations.
  a->Options()->SetStringValue("mu_oracle", "probing");
  a->Options()->SetIntegerValue("min_refinement_steps", 0);
  // No gradient-based scaling: an arm's objective has gradients above Ipopt's 100 (the
  // acceleration term grows with N^3), and scaling it down took more iterations to a longer
  // path. Panda examples with --arm-ipopt (7 problems x 3 seeds): smoothing 4.1-4.5 s against
  // 5.3-5.9 s, joint-space cost 621.7 against 624.7 rad, 10 motions falling back to the shortcut
  // against 12. Tidy-up (5 seeds): median length reduction 4.4 against 4.1 %, timed durations
  // 1096.7 against 1095.9 s, one fallback fewer.
  a->Options()->SetStringValue("nlp_scaling_method", "none");
  // The affine corrector (corrector_type; with the adaptive barrier): each iteration first tries
  // a corrected step from the factorization it has (its trial point evaluated like any other),
  // and fewer iterations are needed (each queries the distances of every active row). Panda
  // --arm-ipopt, 7 problems x 3 seeds: smoothing 2.67 s against 3.17 s, cost 621.5 against
  // 621.7 rad, the same 10 fallbacks. Tidy-up (5 seeds): timed durations 1091.0 against 1096.7 s,
  // median length reduction 4.2 against 4.4 %, a median Ipopt iteration fewer per motion.
  a->Options()->SetStringValue("corrector_type", "affine");
  // The Hessian is the objective's, constant (see the top of this file): evaluated once.
  a->Options()->SetStringValue("hessian_constant", "yes");
  // No least-squares estimate of the first multipliers (one more factorization per solve): from
  // zero, the same iterations and results on the tidy-up examples.
  a->Options()->SetNumericValue("constr_mult_init_max", 0.0);
  // MUMPS (when chosen): AMD instead of its automatic choice, 20 % less time per iteration on
  // the tidy-up examples with identical iterates.
  a->Options()->SetIntegerValue("mumps_pivot_order", 0);
  // No options file: Ipopt would otherwise read ./ipopt.opt from the working directory, and its
  // settings would override these.
  if (a->Initialize("") != Ipopt::Solve_Succeeded) return nullptr;
  app = a;
  return app;
}

const char* describe(Ipopt::SolverReturn s) {
  switch (s) {
    case Ipopt::SUCCESS: return "solved";
    case Ipopt::MAXITER_EXCEEDED: return "maximum number of iterations reached";
    case Ipopt::CPUTIME_EXCEEDED: return "time limit reached";
    case Ipopt::STOP_AT_TINY_STEP: return "stopped at a tiny step";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT: return "solved to an acceptable level";
    case Ipopt::LOCAL_INFEASIBILITY: return "converged to a point of local infeasibility";
    case Ipopt::USER_REQUESTED_STOP: return "stopped at the deadline";
    case Ipopt::RESTORATION_FAILURE: return "restoration phase failed";
    case Ipopt::DIVERGING_ITERATES: return "iterates diverging";
    case Ipopt::ERROR_IN_STEP_COMPUTATION: return "error in the step computation";
    case Ipopt::INVALID_NUMBER_DETECTED: return "invalid number in a function value";
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM: return "too few degrees of freedom";
    default: return "failed";
  }
}

// The warm start: segments at most max_segment long (W metric), then halved where the certified
// clearance of a piece is below what the NLP needs with some room: its row margin (rowMargins)
// plus half of what is left up to the clearance of its ends, at most twice the margin. A piece
// whose ends are not clearer than its row margin is not halved: halving cannot fix it (its bound
// is at most the smaller clearance of its ends). Nor is a piece along which no body point moves
// more than min_piece_m (segment bound): where the planner's path skims an obstacle at a few mm,
// halving until the rows hold took a Panda transfer to 400 waypoints (the cap) and Ipopt a
// second per motion; from coarser pieces the warm start misses the margin there and Ipopt moves
// it away (its rows are in the NLP), at a fraction of the time.
// Returns the waypoints with their distances (all terms).
std::vector<Sample> densify(const ClearanceModel& m, const Path& path, const SmoothingOptions& o,
                            const Eigen::VectorXd& W, Clock::time_point deadline) {
  Path even{path.front()};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::VectorXd d = path[i] - path[i - 1];
    const int pieces = std::max(1, static_cast<int>(std::ceil(W.cwiseProduct(d).norm() / o.max_segment)));
    for (int p = 1; p <= pieces; ++p) even.push_back(path[i - 1] + d * (static_cast<double>(p) / pieces));
  }
  using Node = Sample;
  std::vector<Node> nodes;
  for (const Eigen::VectorXd& q : even) nodes.push_back(sample(m, q));
  std::vector<Sample> out{nodes.front()};
  int budget = o.max_waypoints - static_cast<int>(nodes.size());
  const double start_margin = std::min(o.margin_m, 0.5 * minOf(nodes.front().d));
  const double end_margin = std::min(o.margin_m, 0.5 * minOf(nodes.back().d));
  auto needsSplit = [&](const Node& l, const Node& r, bool first, bool last) {
    double row = o.margin_m;
    if (first) row = std::min(row, start_margin);
    if (last) row = std::min(row, end_margin);
    const double ends = std::min(minOf(l.d), minOf(r.d));
    if (!(ends > row)) return false;
    // The warm start is densified for the NLP's rows: first-order or swept (SmoothingNlp), each
    // term by the larger of the two.
    const double need = std::min(2 * o.margin_m, row + 0.5 * (ends - row));
    std::vector<double> bound(static_cast<std::size_t>(m.numTerms())), needs(bound.size(), need);
    for (int k = 0; k < m.numTerms(); ++k) bound[k] = rowBound(m, l.d, r.d, l.q, r.q, k);
    raiseBySwept(m, l.q, r.q, bound.data(), needs.data());
    return std::any_of(bound.begin(), bound.end(), [&](double b) { return !(b >= need); });
  };
  Node left = nodes.front();
  // Depth-first halving of each segment, left to right.
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    std::vector<std::pair<Node, int>> stack{{nodes[i], 0}};
    while (!stack.empty()) {
      auto [right, depth] = stack.back();
      const bool first = out.size() == 1, last = i + 1 == nodes.size() && stack.size() == 1;
      if (depth < o.max_splits && budget > 0 && Clock::now() < deadline && needsSplit(left, right, first, last) &&
          maxDelta(m, left.q, right.q) > o.min_piece_m) {
        Eigen::VectorXd mid = 0.5 * (left.q + right.q);
        Node mnode{mid, cappedDistances(m, mid, nullptr)};
        stack.back().second = depth + 1;
        stack.push_back({mnode, depth + 1});
        --budget;
        continue;
      }
      stack.pop_back();
      out.push_back(right);
      left = std::move(right);
    }
  }
  return out;
}

}  // namespace

SmoothingOptions::KktSolver effectiveKktSolver(SmoothingOptions::KktSolver requested) {
  using K = SmoothingOptions::KktSolver;
  return requested == K::SparseLdl && ldl::ownsIpoptMa27() ? K::SparseLdl : K::Mumps;
}

const char* toString(SmoothingStatus s) {
  switch (s) {
    case SmoothingStatus::Smoothed: return "smoothed";
    case SmoothingStatus::Shortcut: return "shortcut";
    case SmoothingStatus::Original: return "original";
  }
  return "";
}

namespace {

// The terms of `model` listed in `keep` (in that order), as a model of their own: the smoother
// runs on it without the terms whose floor reaches the margin (smoothPath).
class TermSubset : public ClearanceModel {
 public:
  TermSubset(const ClearanceModel& model, std::vector<int> keep) : m_(model), keep_(std::move(keep)) {}
  int numDofs() const override { return m_.numDofs(); }
  int numTerms() const override { return static_cast<int>(keep_.size()); }
  const Eigen::VectorXd& pointSpeedBound(int k) const override { return m_.pointSpeedBound(keep_[k]); }
  double segmentMotionBound(int k, const Eigen::VectorXd& a, const Eigen::VectorXd& b) const override {
    return m_.segmentMotionBound(keep_[k], a, b);
  }
  Eigen::VectorXd pointSpeedBoundIn(int k, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) const override {
    return m_.pointSpeedBoundIn(keep_[k], lo, hi);
  }
  void distances(const Eigen::VectorXd& q, Eigen::VectorXd& d, Eigen::MatrixXd* G) const override {
    distancesOf(q, std::vector<char>(keep_.size(), 1), d, G);
  }
  void distancesOf(const Eigen::VectorXd& q, const std::vector<char>& wanted, Eigen::VectorXd& d,
                   Eigen::MatrixXd* G) const override {
    m_.distancesOf(q, expand(wanted), full_d_, G ? &full_G0_ : nullptr);
    select(full_d_, G ? &full_G0_ : nullptr, d, G);
  }
  bool sweptDistances(const Eigen::VectorXd& q0, const Eigen::VectorXd& q1, const std::vector<char>& wanted,
                      Eigen::VectorXd& d, Eigen::MatrixXd* G0, Eigen::MatrixXd* G1) const override {
    if (!m_.sweptDistances(q0, q1, expand(wanted), full_d_, G0 ? &full_G0_ : nullptr, G1 ? &full_G1_ : nullptr))
      return false;
    select(full_d_, G0 ? &full_G0_ : nullptr, d, G0);
    if (G1) select(full_d_, &full_G1_, d, G1);
    return true;
  }
  double chordDeviation(int k, const Eigen::VectorXd& motion, Eigen::VectorXd* gradient) const override {
    return m_.chordDeviation(keep_[k], motion, gradient);
  }
  double termFloor(int k, double threshold_m) const override { return m_.termFloor(keep_[k], threshold_m); }
  bool collisionFree(const Eigen::VectorXd& q) const override { return m_.collisionFree(q); }
  const Eigen::VectorXd& lowerLimits() const override { return m_.lowerLimits(); }
  const Eigen::VectorXd& upperLimits() const override { return m_.upperLimits(); }

 private:
  const std::vector<char>& expand(const std::vector<char>& wanted) const {
    if (wanted.size() != keep_.size())
      throw GeometryError("TermSubset: " + std::to_string(wanted.size()) + " flags for " +
                          std::to_string(keep_.size()) + " terms");
    full_wanted_.assign(static_cast<std::size_t>(m_.numTerms()), 0);
    for (std::size_t k = 0; k < keep_.size(); ++k) full_wanted_[keep_[k]] = wanted[k];
    return full_wanted_;
  }
  void select(const Eigen::VectorXd& full_d, const Eigen::MatrixXd* full_G, Eigen::VectorXd& d,
              Eigen::MatrixXd* G) const {
    d.resize(numTerms());
    if (G) G->resize(numTerms(), numDofs());
    for (int k = 0; k < numTerms(); ++k) {
      d[k] = full_d[keep_[k]];
      if (G) G->row(k) = full_G->row(keep_[k]);
    }
  }

  const ClearanceModel& m_;
  std::vector<int> keep_;
  mutable std::vector<char> full_wanted_;
  mutable Eigen::VectorXd full_d_;
  mutable Eigen::MatrixXd full_G0_, full_G1_;
};

SmoothingResult smoothPathOf(const ClearanceModel& model, const Path& input, const SmoothingOptions& o,
                             Clock::time_point deadline);

}  // namespace

// ---- free functions ----

double pathLength(const Path& path, const Eigen::VectorXd& weights) {
  double s = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) s += weights.cwiseProduct(path[i] - path[i - 1]).norm();
  return s;
}

Path unwrapPath(const Path& path, const std::vector<int>& angles) {
  Path out = path;
  for (std::size_t i = 1; i < out.size(); ++i)
    for (int j : angles) out[i][j] = out[i - 1][j] + wrapAngle(path[i][j] - path[i - 1][j]);  // (-pi, pi], as replayed
  return out;
}

int replayPath(const ClearanceModel& m, const Path& path, const Eigen::VectorXd& step) {
  if (path.empty()) return -1;
  if (!m.collisionFree(path.front())) return 0;
  // Within a segment the states are checked coarse to fine (its end, then the midpoints of the
  // intervals left, breadth first): the same states, so the same answer, but a colliding
  // segment is usually found after a few checks instead of after every state before the
  // obstacle (shortcutting tries many segments that collide).
  std::vector<std::pair<int, int>> intervals;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::VectorXd d = path[i + 1] - path[i];
    const int pieces = std::max(1, static_cast<int>(std::ceil(d.cwiseQuotient(step).cwiseAbs().maxCoeff())));
    auto freeAt = [&](int p) { return m.collisionFree(path[i] + d * (static_cast<double>(p) / pieces)); };
    if (!freeAt(pieces)) return static_cast<int>(i);
    intervals.assign(1, {0, pieces});
    for (std::size_t k = 0; k < intervals.size(); ++k) {
      const auto [lo, hi] = intervals[k];
      if (hi - lo < 2) continue;
      const int mid = lo + (hi - lo) / 2;
      if (!freeAt(mid)) return static_cast<int>(i);
      intervals.emplace_back(lo, mid);
      intervals.emplace_back(mid, hi);
    }
  }
  return -1;
}

double certifiedClearance(const ClearanceModel& m, const Path& path) {
  std::vector<Sample> samples;
  for (const Eigen::VectorXd& q : path) samples.push_back(sample(m, q));
  return certifiedClearanceOf(m, samples);
}

Path shortcutPath(const ClearanceModel& m, const Path& path, double margin_m, Clock::time_point deadline) {
  if (path.size() <= 2) return path;
  Path out{path.front()};
  std::vector<Sample> samples(path.size());  // distances at the waypoints, each queried once
  auto at = [&](std::size_t k) -> const Sample& {
    if (samples[k].d.size() == 0) samples[k] = sample(m, path[k]);
    return samples[k];
  };
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t next = i + 1;  // the original segment, if nothing longer is certified
    for (std::size_t j = path.size() - 1; j > i + 1 && Clock::now() < deadline; --j)
      if (double closest = std::numeric_limits<double>::infinity();
          segmentClearance(m, at(i), at(j), margin_m, closest) >= margin_m) {
        next = j;
        break;
      }
    out.push_back(path[next]);
    i = next;
  }
  return out;
}

namespace {

// The path keeps the margin (half an end's clearance where that end is closer, as the rows ask)
// at states sampled every 5 mm of body motion: a choice between two paths that are both
// replayed, no certificate. A sample queries only the terms whose lower bound there is below
// the margin: the last distance queried for the term less how far its points can have moved
// since (the static speeds), so the answer is the one of querying every term at every sample,
// up to the distance queries' own rounding (GJK warm-starts from fewer queries). Panda hanoi5
// with --arm-ipopt: this check was 29 % of the smoothing time, querying all 60 terms at over a
// thousand states per motion. `samples`, if given, are the waypoints with their distances (all
// terms, as densify returns them): nothing is queried at a waypoint then.
bool keepsMarginSampled(const ClearanceModel& m, const Path& path, double margin_m,
                        const std::vector<Sample>* samples = nullptr) {
  auto at = [&](std::size_t i) { return samples ? (*samples)[i].d : cappedDistances(m, path[i], nullptr); };
  Eigen::VectorXd lower_m = at(0);
  const double need_m = std::min({margin_m, 0.5 * minOf(lower_m), 0.5 * minOf(at(path.size() - 1))});
  const int K = m.numTerms();
  std::vector<char> wanted(static_cast<std::size_t>(K));
  Eigen::VectorXd drop_m(K);
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::VectorXd dq = path[i + 1] - path[i];
    const int pieces = std::max(1, static_cast<int>(std::ceil(maxDelta(m, path[i], path[i + 1]) / 0.005)));
    // A piece moves term k's points by at most drop_m[k] (rounded up, with room for the rounding
    // of the subtractions below, which is far smaller than the distances' own).
    for (int k = 0; k < K; ++k) drop_m[k] = (1 + 1e-9) * m.pointSpeedBound(k).dot(dq.cwiseAbs()) / pieces;
    for (int p = 1; p <= pieces; ++p) {
      if (p == pieces && samples) {  // the next waypoint: its distances are known
        lower_m = (*samples)[i + 1].d;
        if (minOf(lower_m) < need_m) return false;
        continue;
      }
      bool any = false;
      for (int k = 0; k < K; ++k) {
        lower_m[k] -= drop_m[k];
        wanted[k] = lower_m[k] < need_m;
        any = any || wanted[k];
      }
      if (!any) continue;
      const Eigen::VectorXd d = cappedDistances(m, path[i] + dq * (static_cast<double>(p) / pieces), nullptr, &wanted);
      for (int k = 0; k < K; ++k)
        if (wanted[k]) {
          if (d[k] < need_m) return false;
          lower_m[k] = d[k];
        }
    }
  }
  return true;
}

}  // namespace

double smoothPathFloorThreshold(const SmoothingOptions& o) { return o.margin_m + kConstraintTol; }

// Terms whose floor reaches the margin (ClearanceModel::termFloor) hold on every row wherever the
// path goes: the smoother runs without them (a Panda's links two joints apart, against each
// other: about a quarter of the smoothing time), and the clearance it reports is at most the
// least of their floors.
SmoothingResult smoothPath(const ClearanceModel& model, const Path& input, const SmoothingOptions& o,
                           Clock::time_point deadline) {
  // Ipopt's iterates (and so a best feasible point) may leave the limits by its bound relaxation
  // (1e-8 relative): a floor is asked to reach the margin by kConstraintTol more, and counts for
  // that much less, which covers the distance's change over so small a step.
  const Clock::time_point t0 = Clock::now();
  std::vector<int> keep;
  double dropped_floor_m = std::numeric_limits<double>::infinity();
  if (o.margin_m >= 0 && Clock::now() < deadline)
    for (int k = 0; k < model.numTerms(); ++k) {
      const double floor_m = model.termFloor(k, smoothPathFloorThreshold(o));
      if (floor_m >= smoothPathFloorThreshold(o)) dropped_floor_m = std::min(dropped_floor_m, floor_m - kConstraintTol);
      else keep.push_back(k);
    }
  SmoothingResult r;
  if (keep.size() == static_cast<std::size_t>(model.numTerms())) {
    r = smoothPathOf(model, input, o, deadline);
  } else {
    const TermSubset subset(model, std::move(keep));
    r = smoothPathOf(subset, input, o, deadline);
    r.min_clearance_m = std::min(r.min_clearance_m, dropped_floor_m);
  }
  r.time_s = secondsSince(t0);  // the floors' search included
  return r;
}

namespace {

SmoothingResult smoothPathOf(const ClearanceModel& model, const Path& input, const SmoothingOptions& o,
                             Clock::time_point deadline) {
  const Clock::time_point t0 = Clock::now();
  const int n = model.numDofs();
  if (input.empty()) throw GeometryError("smoothPath: empty path");
  for (std::size_t i = 0; i < input.size(); ++i)
    if (input[i].size() != n || !input[i].allFinite())
      throw GeometryError("smoothPath: waypoint " + std::to_string(i) + " has " + std::to_string(input[i].size()) +
                          " values (the robot has " + std::to_string(n) + " dofs) or is not finite");
  if (!(o.margin_m >= 0) || !(o.max_segment > 0) || o.max_waypoints < 3 || o.max_iterations < 0 ||
      o.progress_iterations < 0 || !(o.progress_tolerance >= 0))
    throw GeometryError(
        "smoothPath: bad options (margin >= 0, max_segment > 0, max_waypoints >= 3, max_iterations >= 0, "
        "progress_iterations >= 0, progress_tolerance >= 0)");
  const Eigen::VectorXd W = weightsFor(o, n);
  ldl::forgetAnalyses();  // the result depends on this call only (parallel smoothing: smooth_plan.cpp)
  const Eigen::VectorXd replay_step =
      o.replay_step.size() == n ? o.replay_step : Eigen::VectorXd(Eigen::VectorXd::Constant(n, 0.005));

  SmoothingResult r;
  r.path = input;
  r.length_before = pathLength(input, W);
  auto finish = [&](SmoothingStatus status, Path path, std::string message,
                    double clearance = std::numeric_limits<double>::quiet_NaN()) {
    r.status = status;
    r.path = std::move(path);
    r.message = std::move(message);
    r.length_after = pathLength(r.path, W);
    // Past the deadline the path is not certified (that can take seconds on meshes): 0 then.
    if (std::isnan(clearance)) clearance = Clock::now() < deadline ? certifiedClearance(model, r.path) : 0.0;
    r.min_clearance_m = std::max(0.0, clearance);  // a bound that proves nothing: not certified
    r.time_s = secondsSince(t0);
    return r;
  };
  if (Clock::now() >= deadline) return finish(SmoothingStatus::Original, input, "no time left to smooth");

  Path warm;
  warm.push_back(input.front());
  for (std::size_t i = 1; i < input.size(); ++i)  // repeated waypoints would be a zero segment
    if ((input[i] - warm.back()).cwiseAbs().maxCoeff() > 1e-12) warm.push_back(input[i]);
  if (warm.size() == 1) return finish(SmoothingStatus::Smoothed, input, "");
  // The planner's path shortcut first (every new segment certified at the margin): fewer corners
  // for Ipopt to undo, and when the straight line itself is certified, nothing left to optimize.
  Path shortcut;  // the shortcut path, when computed: the fallback too
  // shortcutPath certifies every segment it makes; a path of two waypoints it leaves as it is.
  const bool was_straight = warm.size() <= 2;
  if (o.shortcut_first) shortcut = warm = shortcutPath(model, warm, o.margin_m, deadline);
  // Closed form: the straight segment between the ends, certified at the margin, is the exact
  // optimum of the objective as used (trajectory.h), for any densification N and any weights:
  // evenly spaced points on it make every second difference zero (the acceleration term at its
  // least, 0), and for each dof j the velocity term w_v N W_j^2 sum_i dq_ij^2 with sum_i dq_ij
  // fixed by the ends is least exactly when the steps are equal (convexity: Jensen). Both terms
  // are at their minimum at the same point, so nothing with the same ends has a lower objective,
  // and that point keeps the margin continuously (its certificate), so every clearance row of the
  // true problem is inactive. (The NLP's rows use the per-dof sum, a stricter bound than the
  // certificate's, so they might even exclude this point.) It is returned as it is: two
  // waypoints, the same polyline as the evenly spaced points.
  if (o.shortcut_first && warm.size() == 2) {
    // An input that was one segment is measured here (shortcutting certified the others); the
    // measure is also the result's clearance.
    const double c = was_straight ? certifiedClearance(model, warm) : std::numeric_limits<double>::quiet_NaN();
    if ((!was_straight || c >= o.margin_m) && replayPath(model, warm, replay_step) < 0) {
      r.converged = true;
      r.closed_form = true;
      return finish(SmoothingStatus::Smoothed, warm, "", c);
    }
    // A straight input that keeps the margin where sampled but is not certified at it (its
    // bound, at the certificate's 1 cm pieces, stays below the margin): Ipopt cannot shorten it
    // (the line is the shortest path between the ends and the objective's optimum, above), and
    // a longer result than a warm start that keeps the margin is not used (below). It is kept,
    // without Ipopt (Panda hanoi3: 0.2 s of Ipopt for a 2.5 % longer path, then dropped).
    if (was_straight && o.shortcut_fallback && keepsMarginSampled(model, warm, o.margin_m) &&
        replayPath(model, warm, replay_step) < 0)
      return finish(SmoothingStatus::Shortcut, warm,
                    "the straight line between the ends keeps the margin where sampled but is not certified at it; "
                    "Ipopt could only lengthen it",
                    c);
  }
  const double warm_length = pathLength(warm, W);  // densification keeps the polyline: its length
  const std::vector<Sample> warm_samples = densify(model, warm, o, W, deadline);
  warm.clear();
  for (const Sample& w : warm_samples) warm.push_back(w.q);
  r.waypoints = static_cast<int>(warm.size());

  std::string why;
  if (warm.size() >= 3) {
    // The active set: rows within active_band_m of the margin on the warm start (all rows when
    // the band is infinite), grown by the rows a candidate violates (at most max_rounds solves).
    const std::vector<double> row_margin =
        rowMargins(warm_samples.front().d, warm_samples.back().d,
                   static_cast<int>(warm.size()) - 1, o.margin_m);
    std::vector<char> active;
    {
      std::vector<double> need = row_margin;
      for (double& x : need) x += o.active_band_m;
      const std::vector<double> cert = rowCertificatesOf(model, warm_samples, need);
      for (std::size_t row = 0; row < cert.size(); ++row) active.push_back(!(cert[row] >= need[row]));
    }
    DistanceMemo memo(warm_samples);  // shared by the rounds' NLPs (the same warm start)
    Path candidate_path;
    std::vector<Sample> candidate_samples;  // its waypoints' distances, from the check of its rows
    for (int round = 0; round < kMaxRounds; ++round) {
    Ipopt::SmartPtr<SmoothingNlp> nlp = new SmoothingNlp(model, warm, o, W, active, row_margin, memo, deadline);
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = ipoptApplication();
    if (Ipopt::IsNull(app)) {
      why = "Ipopt: could not be initialized";
      break;
    }
    const bool ldl = effectiveKktSolver(o.kkt_solver) == SmoothingOptions::KktSolver::SparseLdl;
    app->Options()->SetStringValue("linear_solver", ldl ? "ma27" : "mumps");
    app->Options()->SetIntegerValue("max_iter", o.max_iterations);
    app->Options()->SetNumericValue("tol", o.tolerance);
    app->Options()->SetNumericValue("acceptable_tol", 10 * o.tolerance);
    const double remaining = std::chrono::duration<double>(deadline - Clock::now()).count();
    // Ipopt 3.11 counts the process's CPU time, which runs faster than the clock while other
    // threads smooth too: the deadline itself is checked every iteration (intermediate_callback).
    const double threads = std::max(1u, std::thread::hardware_concurrency());
    app->Options()->SetNumericValue("max_cpu_time", std::max(1e-3, std::min(threads * remaining, 1e6)));
    const Clock::time_point t_ipopt = Clock::now();
    app->OptimizeTNLP(nlp);
    r.ipopt_time_s += secondsSince(t_ipopt);
    if (Ipopt::IsValid(app->Statistics())) r.ipopt_iterations += app->Statistics()->IterationCount();
    r.converged = nlp->status() == Ipopt::SUCCESS || nlp->status() == Ipopt::STOP_AT_ACCEPTABLE_POINT;
    ++r.ipopt_solves;
    why.clear();
    const Path* candidate = r.converged ? &nlp->solution() : nullptr;
    if (!r.converged) {
      if (nlp->stalled())
        why = "Ipopt: no feasible iterate after " + std::to_string(nlp->iterationsSeen()) +
              " iterations and the constraint violation did not halve in the last " + std::to_string(kStallWindow) +
              "; stopped early";
      else if (nlp->noProgress())
        why = "Ipopt: stopped after " + std::to_string(nlp->callbacks()) +
              " iterations, the best feasible objective fell by less than " +
              std::to_string(static_cast<int>(std::lround(100 * o.progress_tolerance))) + " % in the last " +
              std::to_string(o.progress_iterations);
      else
        why = std::string("Ipopt: ") + describe(nlp->status());
      if (!nlp->error().empty()) why += " (" + nlp->error() + ")";
      // Not converged, but a feasible point better than the warm start was seen (on every row): use it.
      if (!nlp->bestFeasible().empty()) candidate = &nlp->bestFeasible();
    }
    if (!candidate) break;
    // Every row at the candidate, active or not: the violated ones join the active set.
    const std::vector<double> cert = rowCertificates(model, *candidate, row_margin, candidate_samples);
    bool grown = false;
    for (std::size_t row = 0; row < cert.size(); ++row)
      if (cert[row] < row_margin[row] && !active[row]) active[row] = grown = true;
    if (!grown) {  // the active rows hold as Ipopt enforced them, the others by the check above
      candidate_path = *candidate;
      break;
    }
    why = "Ipopt's path violates the margin on rows outside the active set";
    r.converged = false;
    }
    if (!candidate_path.empty()) {
      const Path& s = candidate_path;
      // Never longer than a warm start that keeps the margin: a smoother path that is longer
      // (Ipopt trades length for less acceleration, e.g. swinging wide around a corner the warm
      // start hugs) is not used; the shortcut path follows (the warm start itself when it was
      // shortcut first). A warm start closer than the margin is no solution: moving away from
      // the obstacle may take a longer path. But not much longer than a warm start that is
      // collision-free: beyond kDetour times its length the warm start is kept (the shortcut
      // path, with its smaller clearance, which the result reports) rather than a detour (an
      // arm's fingers 2.9 mm from the object they left, 3 mm asked: Ipopt's path was 72 % longer
      // than the straight line, Panda mixed_heights_tower seed 2).
      const double length = pathLength(s, W);
      const bool longer = length > warm_length * (1 + 1e-9);
      // Only a warm start that keeps the margin (sampled) makes a longer result worse than it.
      const bool keeps = longer && keepsMarginSampled(model, warm, o.margin_m, &warm_samples);
      const bool detour = !keeps && length > kDetour * warm_length && replayPath(model, warm, replay_step) < 0;
      if (keeps || detour) {
        r.ipopt_longer = true;
        std::ostringstream m;
        m << "Ipopt's path (length " << length << ") is longer than its warm start (" << warm_length
          << (keeps ? ")" : ", collision-free though closer than the margin)")
          << " by " << std::fixed << std::setprecision(1) << 100 * (length / warm_length - 1) << " %; not used";
        why = m.str();
      } else if (const double c = certifiedClearanceOf(model, candidate_samples); !(c > 0.0)) {
        why = "Ipopt's path is not certified collision-free (clearance bound " + std::to_string(c) + " m)";
      } else if (const int bad = replayPath(model, s, replay_step); bad >= 0) {
        why = "Ipopt's path collides in the replay (segment " + std::to_string(bad) + ")";
      } else {
        return finish(SmoothingStatus::Smoothed, s, r.converged ? "" : why + "; its best feasible iterate is used", c);
      }
    }
  } else {
    // One straight segment: nothing to optimize; it is the shortest path there is.
    if (replayPath(model, warm, replay_step) < 0) return finish(SmoothingStatus::Smoothed, warm, "");
    why = "the straight path collides in the replay";
  }
  if (o.shortcut_fallback && Clock::now() < deadline) {
    Path s = shortcut.empty() ? shortcutPath(model, input, o.margin_m, deadline) : std::move(shortcut);
    if (replayPath(model, s, replay_step) < 0) return finish(SmoothingStatus::Shortcut, s, why);
    why += "; the shortcut path collides in the replay";
  }
  return finish(SmoothingStatus::Original, input, why);
}

}  // namespace

}  // namespace weave::geometry
