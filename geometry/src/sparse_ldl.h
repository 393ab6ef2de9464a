// A sparse LDL^T factorization for the KKT systems of Ipopt's interior-point steps, and its
// registration as Ipopt's linear solver (through Ipopt's HSL loader, in place of MA27's routines).
//
// Why: the smoothing NLPs are small (40-700 rows in the KKT system) and Ipopt takes 5-30
// iterations on each; MUMPS's fixed cost per call (workspace allocation, its memory bookkeeping)
// was a third of Ipopt's time (bench/RESULTS.md). A factorization of these systems takes
// microseconds.
//
// Method: no pivoting. The order is AMD's (Eigen) on the symmetric pattern, changed once values
// are known so that every index whose diagonal is not positive (a constraint's multiplier in
// Ipopt's augmented system) comes after the neighbours that make its pivot negative. For an
// inequality row, Ipopt's system has the row's slack s (diagonal Sigma_s > 0) coupled to its
// multiplier alone: once s is eliminated the multiplier's diagonal is -1 / Sigma_s, and with
// every slack eliminated the rest, [W + S_x, J^T; J, -Sigma_s^-1], is symmetric quasi-definite
// (W + S_x positive definite here: the objective's Hessian with the ends fixed, plus bound
// terms), which has an LDL^T with those signs in any order (Vanderbei 1995). So such a multiplier
// only waits for its slack (a leaf, which AMD eliminates early anyway) and AMD's fill is kept; a
// multiplier without one (an equality row) waits for all of its neighbours with a positive
// diagonal, as for a quasi-definite matrix with a zero block. Deferring every multiplier behind
// all of its primal neighbours had 4x the fill on the Panda's NLPs (210k against 55k entries of
// L for 6500 rows) with the same iterates; it is still the order tried before a matrix is called
// singular (a multiplier's pivot is then only -1 / Sigma_s, and with slack terms above about
// 1e13 the primal pivots after it can cancel to roundoff). Sylvester's law of inertia
// makes the count of negative pivots the matrix's count of negative eigenvalues, which Ipopt's
// inertia correction needs. A pivot lost to cancellation reports the matrix singular; Ipopt then
// perturbs it (delta_x, delta_c) and factorizes again. Accuracy: Ipopt's iterative refinement
// works on residuals of the true system.
//
//   SparseLdl f;
//   f.analyze(n, rows, cols, nz);          // 0-based triplets, either triangle, duplicates summed
//   int negative = f.factorize(values);    // -1: singular
//   f.solve(rhs);                           // in place
#pragma once

#include <vector>

namespace weave::geometry::ldl {

class SparseLdl {
 public:
  // The pattern; computes the AMD order. Entries outside [0, n) throw std::invalid_argument.
  void analyze(int n, const int* rows, const int* cols, int nz);
  // Values in the order of analyze's triplets. Returns the number of negative pivots, or -1 when
  // a pivot is not finite or lost to cancellation (|d_k| at most 1e-13 of the largest term summed
  // into it): singular, nothing to solve with then (solve throws std::logic_error).
  int factorize(const double* values);
  void solve(double* rhs) const;
  // nnz(L) in AMD's order, every index where AMD puts it (before values are known).
  int estimateFill();

  int dim() const { return n_; }
  int factorNonzeros() const { return lp_.empty() ? 0 : lp_.back(); }
  // The elimination order of the last factorization: perm()[k] is the index eliminated k-th.
  const std::vector<int>& perm() const { return perm_; }
  const std::vector<int>& amdOrder() const { return amd_; }
  // The factor in compressed columns (strictly lower part of the unit-diagonal L) and D.
  const std::vector<int>& lp() const { return lp_; }
  const std::vector<int>& li() const { return li_; }
  const std::vector<double>& lx() const { return lx_; }
  const std::vector<double>& d() const { return d_; }

  // Solves L D L^T (P x) = P b with the factor's arrays as factorize leaves them (for callers that
  // keep them elsewhere). `work` has n entries.
  static void solveWith(int n, const int* lp, const int* li, const double* lx, const double* d, const int* perm,
                        double* rhs, double* work);

 private:
  void deferOrder();  // perm_ from amd_ and dual_ (and strict_)
  void symbolic();    // parent_, lnz_, lp_ and the arrays of L sized, for perm_
  int numeric();      // the factor for perm_ from cx_: the count of negative pivots, or -1

  int n_ = 0;
  // Full symmetric pattern in compressed columns (both triangles, the diagonal once); map_[t] is
  // where triplet t's value goes (two places for an off-diagonal: its mirror at mirror_[t]).
  std::vector<int> cp_, ci_, map_, mirror_, diag_;  // diag_[i]: where (i, i) is in ci_
  std::vector<int> amd_, perm_, pinv_, parent_, lnz_, lp_, li_;
  std::vector<double> cx_, lx_, d_;
  mutable std::vector<double> work_;
  std::vector<double> y_;
  std::vector<int> pattern_, flag_;
  std::vector<char> dual_, signs_;  // the signs perm_ was made for; this factorization's
  bool factored_ = false;  // the last factorize succeeded
  bool strict_ = false;    // every multiplier after all of its primal neighbours (sparse_ldl.h)
};

// Makes Ipopt's linear_solver "ma27" use SparseLdl (Ipopt's HSL loader, LSL_setMA27), once per
// process, unless MA27 is already there (a process that loaded HSL keeps its MA27; one that
// loads HSL later replaces SparseLdl for every Ipopt in the process). Returns whether Ipopt has
// an "ma27" now.
bool registerWithIpopt();
// Whether Ipopt's "ma27" is SparseLdl (registerWithIpopt set it), not HSL's MA27: only then may
// several threads run Ipopt at once.
bool ownsIpoptMa27();

// Factorizations done through Ipopt (MA27BD calls) on this thread so far: lets tests see which
// solver Ipopt used.
long ipoptFactorizations();

// Forgets this thread's kept analyses (the orders of the last patterns and the state that chose
// them), so that a solve does not depend on the solves before it.
void forgetAnalyses();

}  // namespace weave::geometry::ldl
