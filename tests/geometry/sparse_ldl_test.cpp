// SparseLdl (geometry/src/sparse_ldl.h) on random KKT systems of Ipopt's shape against dense
// solves and eigenvalue counts (Eigen), and on the cases it must report: a singular matrix, a
// pattern index outside the matrix. Seeded.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "../../geometry/src/sparse_ldl.h"

namespace weave::geometry::ldl {
namespace {

struct Triplets {
  int n = 0;
  std::vector<int> rows, cols;
  std::vector<double> values;
  void add(int r, int c, double v) {
    rows.push_back(r);
    cols.push_back(c);
    values.push_back(v);
  }
  Eigen::MatrixXd dense() const {
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    for (std::size_t t = 0; t < rows.size(); ++t) {
      M(rows[t], cols[t]) += values[t];
      if (rows[t] != cols[t]) M(cols[t], rows[t]) += values[t];
    }
    return M;
  }
};

// Ipopt's augmented system for a chain of `waypoints` points of `dofs` each (a banded Hessian
// coupling neighbours, plus barrier terms spread over many orders of magnitude), `m` inequality
// rows d(x) - s = 0 each touching two neighbouring points: [H + S_x, 0, J^T; 0, S_s, -I; J, -I,
// -delta_c]. One triangle, in the order Ipopt uses (x, s, y), with every diagonal present.
Triplets chainKkt(int waypoints, int dofs, int m, double delta_c, double sigma_spread, std::mt19937& rng,
                  double hessian_shift = 0.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), e(0.0, 1.0);
  const int nx = waypoints * dofs;
  Triplets t;
  t.n = nx + 2 * m;
  for (int i = 0; i < nx; ++i) {
    const double sigma = std::pow(10.0, sigma_spread * (e(rng) - 0.5));
    t.add(i, i, 6.0 + sigma + hessian_shift);
    if (i + dofs < nx) t.add(i + dofs, i, -4.0);
    if (i + 2 * dofs < nx) t.add(i + 2 * dofs, i, 1.0);
  }
  for (int r = 0; r < m; ++r) {
    const int s = nx + r, y = nx + m + r;
    t.add(s, s, std::pow(10.0, sigma_spread * (e(rng) - 0.5)));
    t.add(y, s, -1.0);
    t.add(y, y, -delta_c);
    const int w = r % std::max(1, waypoints - 1);
    for (int j = 0; j < 2 * dofs && w * dofs + j < nx; ++j) t.add(y, w * dofs + j, u(rng));
  }
  return t;
}

int negativeEigenvalues(const Eigen::MatrixXd& M) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(M);
  return static_cast<int>((es.eigenvalues().array() < 0).count());
}

TEST(SparseLdl, SolvesIpoptShapedKktSystemsAndCountsTheirNegativeEigenvalues) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int waypoints = 3 + trial % 17, dofs = 1 + trial % 3, m = 2 + (trial * 7) % 40;
    const double spread = trial % 2 ? 12.0 : 2.0;  // barrier terms over 1e-6 .. 1e6 on odd trials
    const Triplets t = chainKkt(waypoints, dofs, m, trial % 3 == 0 ? 1e-8 : 0.0, spread, rng);
    SparseLdl f;
    f.analyze(t.n, t.rows.data(), t.cols.data(), static_cast<int>(t.rows.size()));
    const int negative = f.factorize(t.values.data());
    const Eigen::MatrixXd M = t.dense();
    ASSERT_EQ(negative, negativeEigenvalues(M)) << "trial " << trial;
    EXPECT_EQ(negative, m) << "a positive definite Hessian block: one negative eigenvalue per row";
    Eigen::VectorXd b(t.n);
    for (int i = 0; i < t.n; ++i) b[i] = u(rng);
    Eigen::VectorXd x = b;
    f.solve(x.data());
    const double residual = (M * x - b).norm() / (M.norm() * x.norm() + b.norm());
    EXPECT_LT(residual, 1e-12) << "trial " << trial;
  }
}

// Slack terms up to 1e16 (late interior-point iterations): a multiplier ordered right after its
// slack has a pivot of only -1 / Sigma_s, and the primal pivots after it can cancel to
// roundoff; the factorization then retries with every multiplier behind its primal neighbours
// instead of calling the matrix singular (found in review: 32 % of such systems at 1e16).
TEST(SparseLdl, HugeSlackTermsAreNotCalledSingular) {
  std::mt19937 rng(13);
  int huge = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int waypoints = 4 + trial % 13, dofs = 1 + trial % 3, m = 3 + (trial * 5) % 30;
    Triplets t = chainKkt(waypoints, dofs, m, 0.0, 2.0, rng);
    // The slacks' diagonals (after the x block) to 1e8 .. 1e16.
    const int nx = waypoints * dofs;
    for (std::size_t k = 0; k < t.rows.size(); ++k)
      if (t.rows[k] == t.cols[k] && t.rows[k] >= nx && t.rows[k] < nx + m) {
        t.values[k] = std::pow(10.0, 8.0 + 8.0 * std::uniform_real_distribution<double>(0.0, 1.0)(rng));
        huge += t.values[k] > 1e13;
      }
    SparseLdl f;
    f.analyze(t.n, t.rows.data(), t.cols.data(), static_cast<int>(t.rows.size()));
    EXPECT_EQ(f.factorize(t.values.data()), m) << "trial " << trial;
  }
  EXPECT_GT(huge, 100);
}

TEST(SparseLdl, CountsNegativeCurvatureOfAnIndefiniteHessian) {
  // A Hessian block shifted until it is indefinite: Ipopt's inertia correction needs the count.
  std::mt19937 rng(11);
  for (double shift : {-9.0, -12.0, -20.0}) {
    const Triplets t = chainKkt(6, 2, 5, 0.0, 1.0, rng, shift);
    SparseLdl f;
    f.analyze(t.n, t.rows.data(), t.cols.data(), static_cast<int>(t.rows.size()));
    const int negative = f.factorize(t.values.data());
    const Eigen::MatrixXd M = t.dense();
    EXPECT_EQ(negative, negativeEigenvalues(M)) << "shift " << shift;
    EXPECT_GT(negative, 5) << "shift " << shift;
  }
}

TEST(SparseLdl, AmdOrderKeepsTheFillOfABandedChainLow) {
  std::mt19937 rng(3);
  const Triplets t = chainKkt(60, 3, 120, 0.0, 2.0, rng);
  SparseLdl f;
  f.analyze(t.n, t.rows.data(), t.cols.data(), static_cast<int>(t.rows.size()));
  ASSERT_GE(f.factorize(t.values.data()), 0);
  // Dense would be n^2 / 2 = 51,000; the chain keeps L within a band of a few dozen.
  EXPECT_LT(f.factorNonzeros(), 20 * t.n) << f.factorNonzeros() << " nonzeros for n = " << t.n;
}

TEST(SparseLdl, ReportsASingularMatrix) {
  // A multiplier row that touches nothing: its pivot is exactly zero.
  Triplets t;
  t.n = 3;
  t.add(0, 0, 2.0);
  t.add(1, 0, 1.0);
  t.add(1, 1, 0.0);
  t.add(2, 2, 0.0);
  SparseLdl f;
  f.analyze(t.n, t.rows.data(), t.cols.data(), static_cast<int>(t.rows.size()));
  EXPECT_EQ(f.factorize(t.values.data()), -1);
  // Regularized (as Ipopt perturbs it): factorizes, one positive and two negative pivots.
  t.values = {2.0, 1.0, -1e-8, -1e-8};
  EXPECT_EQ(f.factorize(t.values.data()), 2);
}

TEST(SparseLdl, ProportionalConstraintRowsAreSingular) {
  // H = I on two variables, two constraint rows J = (0.3, 0.7) and (0.6, 1.4): the multipliers'
  // Schur complement -J J^T is singular, and the second multiplier's pivot cancels to roundoff.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.1, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    const double a = u(rng), b = u(rng), scale = u(rng) * (trial % 2 ? 3.0 : 1.0 / 3.0);
    Triplets t;
    t.n = 4;
    t.add(0, 0, 1.0 + u(rng));
    t.add(1, 1, 1.0 + u(rng));
    t.add(2, 0, a);
    t.add(2, 1, b);
    t.add(3, 0, scale * a);
    t.add(3, 1, scale * b);
    t.add(2, 2, 0.0);
    t.add(3, 3, 0.0);
    SparseLdl f;
    f.analyze(t.n, t.rows.data(), t.cols.data(), static_cast<int>(t.rows.size()));
    EXPECT_EQ(f.factorize(t.values.data()), -1) << "trial " << trial;
    std::vector<double> x(4, 1.0);
    EXPECT_THROW(f.solve(x.data()), std::logic_error);
  }
}

TEST(SparseLdl, RejectsAnIndexOutsideTheMatrix) {
  const std::vector<int> rows{0, 3}, cols{0, 0};
  SparseLdl f;
  EXPECT_THROW(f.analyze(3, rows.data(), cols.data(), 2), std::invalid_argument);
}

TEST(SparseLdl, SumsDuplicateEntriesAndAcceptsEitherTriangle) {
  Triplets t;
  t.n = 2;
  t.add(0, 0, 1.0);
  t.add(0, 0, 3.0);   // 4 on the diagonal in all
  t.add(0, 1, 1.0);   // upper triangle
  t.add(1, 0, 0.5);   // and lower: 1.5 off the diagonal in all
  t.add(1, 1, 2.0);
  SparseLdl f;
  f.analyze(t.n, t.rows.data(), t.cols.data(), static_cast<int>(t.rows.size()));
  ASSERT_EQ(f.factorize(t.values.data()), 0);
  Eigen::Vector2d x(1.0, 2.0);
  f.solve(x.data());
  Eigen::Matrix2d M;
  M << 4.0, 1.5, 1.5, 2.0;
  EXPECT_LT((M * x - Eigen::Vector2d(1.0, 2.0)).norm(), 1e-14);
}

}  // namespace
}  // namespace weave::geometry::ldl
