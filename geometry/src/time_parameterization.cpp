// Time parameterization of a polyline under per-dof velocity and acceleration limits
// (trajectory.h). The unknowns are the segment speeds sigma_k = 1 / dt_k (segments per second).
// The velocity limit caps each sigma_k; the acceleration at sample k involves only sigma_{k-1}
// and sigma_k and is always met when either tends to 0 (the averaged time step grows without
// bound), so:
//   forward pass:  sigma_k = the largest value <= its cap that meets sample k given sigma_{k-1}
//                  (at least the previous piece's speed or the cap: see below);
//   backward pass: where sample k is violated, sigma_{k-1} = the largest value below its
//                  current one that meets it given sigma_k (final by then).
// After the backward pass every sample holds: when sample k is processed sigma_k is final, and
// sigma_{k-1} is final after it (sample k-1 changes only sigma_{k-2}). Lowering sigma_0 keeps
// the start sample met. The largest feasible value is found by bisection whose lower end is
// always feasible, so the result meets the limits even where the feasible set is no interval.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "weave/geometry/shape.h"
#include "weave/geometry/trajectory.h"

namespace weave::geometry {
namespace {

constexpr int kBisections = 50;

// Acceleration at a sample between segments with displacements d_prev, d_next (zero vectors for
// the virtual segments before the start and after the end) and speeds s_prev, s_next (0: the
// virtual segment has no duration).
bool sampleOk(const Eigen::VectorXd* d_prev, double s_prev, const Eigen::VectorXd* d_next, double s_next,
              const Eigen::VectorXd& a_max) {
  const double dt = 0.5 * ((d_prev ? 1.0 / s_prev : 0.0) + (d_next ? 1.0 / s_next : 0.0));
  for (Eigen::Index j = 0; j < a_max.size(); ++j) {
    const double v_next = d_next ? (*d_next)[j] * s_next : 0.0;
    const double v_prev = d_prev ? (*d_prev)[j] * s_prev : 0.0;
    if (std::abs(v_next - v_prev) > a_max[j] * dt) return false;
  }
  return true;
}

// A large feasible s in (0, hi]: hi itself if feasible; else the largest feasible of `hint` (the
// neighbour's speed, feasible on a straight path) and a grid of kGrid values below hi (then
// hi / 2^i below the grid), refined by bisection towards the infeasible candidate above it.
// ok(s) holds as s -> 0, but the feasible set need not be an interval: at a corner between pieces
// of different directions it is (0, x1] and a band [x2, x3] around the speed that keeps the
// velocity change small, and a search that only halved from hi fell into (0, x1] (the robot
// nearly stopped at gentle corners of smoothed paths). The search keeps a feasible lower end.
constexpr int kGrid = 64;

template <class Ok>
double largestFeasible(double hi, double hint, Ok ok) {
  if (ok(hi)) return hi;
  double upper = hi, lo = 0.0;
  for (int i = 1; i < kGrid; ++i) {
    const double c = hi * (kGrid - i) / kGrid;
    if (ok(c)) {
      lo = c;
      break;
    }
    upper = c;
  }
  if (hint > lo && hint < hi && ok(hint)) {
    lo = hint;
    upper = std::min(hi, hi * (std::floor(hint / hi * kGrid) + 1) / kGrid);  // the grid value above it failed
  }
  if (lo == 0.0) {
    for (double c = hi / kGrid; c > hi * 1e-12; c *= 0.5) {
      if (ok(c)) {
        lo = c;
        break;
      }
      upper = c;
    }
    if (lo == 0.0) return hi * 1e-12;
  }
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (lo + upper);
    if (ok(mid)) lo = mid;
    else upper = mid;
  }
  return lo;
}

}  // namespace

Trajectory timeParameterize(const Path& path, const TimingLimits& limits, double max_sample_step, double safety) {
  Trajectory out;
  if (path.empty()) return out;
  const Eigen::Index n = path.front().size();
  if (limits.max_velocity.size() != n || limits.max_acceleration.size() != n)
    throw GeometryError("timeParameterize: limits for " + std::to_string(limits.max_velocity.size()) + "/" +
                        std::to_string(limits.max_acceleration.size()) + " dofs, the path has " + std::to_string(n));
  if (!(limits.max_velocity.array() > 0).all() || !(limits.max_acceleration.array() > 0).all() ||
      !limits.max_velocity.allFinite() || !limits.max_acceleration.allFinite())
    throw GeometryError("timeParameterize: velocity and acceleration limits must be positive and finite");
  if (!(max_sample_step > 0) || !(safety > 0 && safety <= 1))
    throw GeometryError("timeParameterize: bad sample step or safety factor");
  for (const Eigen::VectorXd& q : path)
    if (q.size() != n || !q.allFinite()) throw GeometryError("timeParameterize: waypoints of mixed size or not finite");

  // Resample: every waypoint kept, long segments split evenly; repeated waypoints dropped.
  std::vector<Eigen::VectorXd> q{path.front()};
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::VectorXd d = path[i] - q.back();
    const double m = d.cwiseAbs().maxCoeff();
    if (m <= 1e-12) continue;
    const int pieces = std::max(1, static_cast<int>(std::ceil(m / max_sample_step)));
    const Eigen::VectorXd from = q.back();
    for (int p = 1; p < pieces; ++p) q.push_back(from + d * (static_cast<double>(p) / pieces));
    q.push_back(path[i]);
  }
  const std::size_t K = q.size() - 1;  // segments
  if (K == 0) {
    out.t_s = {0.0};
    out.q = {path.front()};
    return out;
  }
  const Eigen::VectorXd v_max = safety * limits.max_velocity, a_max = safety * limits.max_acceleration;
  std::vector<Eigen::VectorXd> d(K);
  std::vector<double> cap(K), s(K);
  for (std::size_t k = 0; k < K; ++k) {
    d[k] = q[k + 1] - q[k];
    double c = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < n; ++j)
      if (d[k][j] != 0.0) c = std::min(c, v_max[j] / std::abs(d[k][j]));
    cap[k] = c;
  }
  // Corners: passing sample k at the same speed u on both sides (s_{k-1} = u / l_{k-1}, s_k = u /
  // l_k, l the pieces' lengths) changes dof j's velocity by u |e_kj - e_{k-1,j}| (e: unit
  // directions) over the averaged step (l_{k-1} + l_k) / (2 u), which meets the limit up to
  // u_k^2 = min_j a_j (l_{k-1} + l_k) / (2 |e_kj - e_{k-1,j}|). Both pieces are capped at it.
  // Without the cap the forward pass reaches a corner too fast; the only speeds after it that
  // meet the sample are then tiny (a long, slow piece makes the averaged step long), and the
  // robot crawled through one piece after every gentle corner of a smoothed path.
  std::vector<double> len(K);
  for (std::size_t k = 0; k < K; ++k) len[k] = d[k].norm();
  for (std::size_t k = 1; k < K; ++k) {
    const Eigen::VectorXd turn = d[k] / len[k] - d[k - 1] / len[k - 1];
    double u2 = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < n; ++j)
      if (std::abs(turn[j]) > 1e-12) u2 = std::min(u2, a_max[j] * (len[k - 1] + len[k]) / (2 * std::abs(turn[j])));
    // Slightly inside: at exactly u the sample is met with equality, and rounding may break it;
    // the forward pass's same-speed fallback then left a violated sample that the backward pass
    // could only repair by nearly stopping before the corner (0.7 s on a 1 cm piece).
    const double u = (1.0 - 1e-6) * std::sqrt(u2);
    cap[k - 1] = std::min(cap[k - 1], u / len[k - 1]);
    cap[k] = std::min(cap[k], u / len[k]);
  }
  // Forward; the hint keeps the previous piece's speed (length per second). Where even that is
  // above the cap (the next piece is slower, e.g. another dof's velocity limit), the only
  // feasible values may be tiny; the cap is taken instead and the backward pass makes the sample
  // hold by slowing the piece before it (to the same speed at most: feasible below the corner's
  // cap), instead of crawling through this one.
  s[0] = largestFeasible(cap[0], 0.0, [&](double x) { return sampleOk(nullptr, 0.0, &d[0], x, a_max); });
  for (std::size_t k = 1; k < K; ++k) {
    const double same = s[k - 1] * len[k - 1] / len[k];
    s[k] = std::max(largestFeasible(cap[k], same, [&](double x) { return sampleOk(&d[k - 1], s[k - 1], &d[k], x, a_max); }),
                    std::min(cap[k], same));
  }
  // Backward: the end, then every inner sample.
  s[K - 1] = largestFeasible(s[K - 1], 0.0, [&](double x) { return sampleOk(&d[K - 1], x, nullptr, 0.0, a_max); });
  for (std::size_t k = K - 1; k >= 1; --k)
    s[k - 1] = largestFeasible(s[k - 1], s[k] * len[k] / len[k - 1],
                               [&](double x) { return sampleOk(&d[k - 1], x, &d[k], s[k], a_max); });
  // The start sample only involves s[0], which the backward pass only lowered: still met.

  out.t_s.reserve(K + 1);
  out.t_s.push_back(0.0);
  for (std::size_t k = 0; k < K; ++k) out.t_s.push_back(out.t_s.back() + 1.0 / s[k]);
  out.q = std::move(q);
  return out;
}

namespace {

struct Derivatives {
  std::vector<Eigen::VectorXd> v;  // per segment
  std::vector<Eigen::VectorXd> a;  // per sample
  std::vector<double> dt;
};

Derivatives derivatives(const Trajectory& t) {
  Derivatives r;
  const std::size_t K = t.q.size() - 1;
  const Eigen::Index n = t.q.front().size();
  for (std::size_t k = 0; k < K; ++k) {
    r.dt.push_back(t.t_s[k + 1] - t.t_s[k]);
    r.v.push_back((t.q[k + 1] - t.q[k]) / r.dt.back());
  }
  for (std::size_t k = 0; k <= K; ++k) {
    const Eigen::VectorXd v_prev = k > 0 ? r.v[k - 1] : Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd v_next = k < K ? r.v[k] : Eigen::VectorXd::Zero(n);
    const double dt = 0.5 * ((k > 0 ? r.dt[k - 1] : 0.0) + (k < K ? r.dt[k] : 0.0));
    r.a.push_back((v_next - v_prev) / dt);
  }
  return r;
}

}  // namespace

TrajectoryStats trajectoryStats(const Trajectory& t) {
  TrajectoryStats s;
  if (t.q.empty()) return s;
  const Eigen::Index n = t.q.front().size();
  s.duration_s = t.duration_s();
  s.max_velocity = Eigen::VectorXd::Zero(n);
  s.max_acceleration = Eigen::VectorXd::Zero(n);
  if (t.q.size() < 2) return s;
  const Derivatives d = derivatives(t);
  for (const Eigen::VectorXd& v : d.v) s.max_velocity = s.max_velocity.cwiseMax(v.cwiseAbs());
  for (const Eigen::VectorXd& a : d.a) s.max_acceleration = s.max_acceleration.cwiseMax(a.cwiseAbs());
  for (std::size_t k = 0; k + 1 < d.a.size(); ++k)
    s.max_jerk = std::max(s.max_jerk, ((d.a[k + 1] - d.a[k]) / d.dt[k]).cwiseAbs().maxCoeff());
  return s;
}

std::string checkTrajectory(const Trajectory& t, const TimingLimits& limits, double tolerance) {
  std::ostringstream msg;
  if (t.q.empty()) return "no samples";
  if (t.t_s.size() != t.q.size()) return "times and configurations differ in number";
  const Eigen::Index n = t.q.front().size();
  if (limits.max_velocity.size() != n || limits.max_acceleration.size() != n)
    return "the limits have " + std::to_string(limits.max_velocity.size()) + " dofs, the samples " + std::to_string(n);
  for (std::size_t k = 0; k < t.q.size(); ++k) {
    if (t.q[k].size() != n) return "sample " + std::to_string(k) + " has " + std::to_string(t.q[k].size()) + " values";
    if (!t.q[k].allFinite() || !std::isfinite(t.t_s[k])) return "sample " + std::to_string(k) + " is not finite";
  }
  if (t.t_s.front() != 0.0) return "the first sample is at t = " + std::to_string(t.t_s.front()) + " s, not 0";
  for (std::size_t k = 1; k < t.t_s.size(); ++k)
    if (!(t.t_s[k] > t.t_s[k - 1]))
      return "time does not increase at sample " + std::to_string(k) + " (" + std::to_string(t.t_s[k - 1]) + " s, then " +
             std::to_string(t.t_s[k]) + " s)";
  if (t.q.size() < 2) return "";
  const Derivatives d = derivatives(t);
  for (std::size_t k = 0; k < d.v.size(); ++k)
    for (Eigen::Index j = 0; j < n; ++j)
      if (std::abs(d.v[k][j]) > limits.max_velocity[j] * (1 + tolerance)) {
        msg << "samples " << k << "-" << k + 1 << ", dof " << j << ": velocity " << std::abs(d.v[k][j]) << " > limit "
            << limits.max_velocity[j];
        return msg.str();
      }
  for (std::size_t k = 0; k < d.a.size(); ++k)
    for (Eigen::Index j = 0; j < n; ++j)
      if (std::abs(d.a[k][j]) > limits.max_acceleration[j] * (1 + tolerance)) {
        msg << "sample " << k << ", dof " << j << ": acceleration " << std::abs(d.a[k][j]) << " > limit "
            << limits.max_acceleration[j];
        return msg.str();
      }
  return "";
}

}  // namespace weave::geometry
