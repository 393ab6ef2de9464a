// SparseLdl (sparse_ldl.h): analysis, factorization, solves, and the MA27-protocol adapter for
// Ipopt's HSL loader.
#include "sparse_ldl.h"

#include <coin/HSLLoader.h>

#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

namespace weave::geometry::ldl {

// Relative size below which a pivot counts as zero, against the largest term summed into it.
constexpr double kPivotTolerance = 1e-13;

void SparseLdl::analyze(int n, const int* rows, const int* cols, int nz) {
  if (n < 0 || nz < 0) throw std::invalid_argument("SparseLdl: negative size");
  for (int t = 0; t < nz; ++t)
    if (rows[t] < 0 || rows[t] >= n || cols[t] < 0 || cols[t] >= n)
      throw std::invalid_argument("SparseLdl: entry " + std::to_string(t) + " outside the matrix");
  n_ = n;
  factored_ = false;
  // Both triangles and every diagonal, bucketed by column (counting), each column sorted by row
  // and its duplicates merged. An entry is (row, triplet), the triplet as ~t for a mirror, and
  // n (no triplet) for the diagonal added here.
  std::vector<int> start(n + 1, 0);
  for (int t = 0; t < nz; ++t) {
    const int r = rows[t], c = cols[t];
    ++start[c + 1];
    if (r != c) ++start[r + 1];
  }
  for (int i = 0; i < n; ++i) ++start[i + 1];
  for (int c = 0; c < n; ++c) start[c + 1] += start[c];
  std::vector<std::pair<int, int>> entries(start[n]);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int t = 0; t < nz; ++t) {
    const int r = rows[t], c = cols[t];
    entries[fill[c]++] = {r, t};
    if (r != c) entries[fill[r]++] = {c, ~t};
  }
  for (int i = 0; i < n; ++i) entries[fill[i]++] = {i, nz};
  cp_.assign(n + 1, 0);
  ci_.clear();
  ci_.reserve(entries.size());
  map_.assign(nz, -1);
  mirror_.assign(nz, -1);
  for (int c = 0; c < n; ++c) {
    std::sort(entries.begin() + start[c], entries.begin() + start[c + 1],
              [](const auto& a, const auto& b) { return a.first < b.first; });
    int last_r = -1;
    for (int e = start[c]; e < start[c + 1]; ++e) {
      const auto [r, t] = entries[e];
      if (r != last_r) {
        ci_.push_back(r);
        ++cp_[c + 1];
        last_r = r;
      }
      const int slot = static_cast<int>(ci_.size()) - 1;
      if (t < 0) mirror_[~t] = slot;
      else if (t < nz) map_[t] = slot;
    }
  }
  for (int c = 0; c < n; ++c) cp_[c + 1] += cp_[c];
  cx_.assign(ci_.size(), 0.0);
  diag_.assign(n, 0);
  for (int c = 0; c < n; ++c)
    for (int p = cp_[c]; p < cp_[c + 1]; ++p)
      if (ci_[p] == c) diag_[c] = p;

  // AMD (Eigen's) on the pattern: amd_[k] is the index it eliminates k-th.
  amd_.resize(n);
  if (n > 0) {
    Eigen::Map<const Eigen::SparseMatrix<double, Eigen::ColMajor, int>> A(
        n, n, static_cast<int>(ci_.size()), cp_.data(), ci_.data(), cx_.data());
    Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order;
    Eigen::AMDOrdering<int>()(A.selfadjointView<Eigen::Lower>(), order);
    for (int k = 0; k < n; ++k) amd_[k] = order.indices()[k];
  }
  perm_.clear();
  dual_.clear();
  lp_.clear();
}

void SparseLdl::symbolic() {
  const int n = n_;
  pinv_.assign(n, 0);
  for (int k = 0; k < n; ++k) pinv_[perm_[k]] = k;

  // Symbolic: the elimination tree and the column counts of L in this order.
  parent_.assign(n, -1);
  lnz_.assign(n, 0);
  flag_.assign(n, 0);
  for (int k = 0; k < n; ++k) {
    flag_[k] = k;
    const int kk = perm_[k];
    for (int p = cp_[kk]; p < cp_[kk + 1]; ++p)
      for (int i = pinv_[ci_[p]]; i < k && flag_[i] != k; i = parent_[i]) {
        if (parent_[i] == -1) parent_[i] = k;
        ++lnz_[i];
        flag_[i] = k;
      }
  }
  lp_.assign(n + 1, 0);
  for (int k = 0; k < n; ++k) lp_[k + 1] = lp_[k] + lnz_[k];
  li_.resize(lp_[n]);
  lx_.resize(lp_[n]);
  d_.assign(n, 0.0);
  y_.assign(n, 0.0);
  pattern_.assign(n, 0);
}

void SparseLdl::deferOrder() {
  // AMD's order, each index with a non-positive diagonal (dual_) deferred until the neighbours
  // that make its pivot negative are eliminated (sparse_ldl.h): its leaves (positive indices
  // whose only neighbour it is: an inequality's slack) if it has any, else all of its neighbours
  // with a positive diagonal.
  const int n = n_;
  std::vector<int> degree(n, 0);
  for (int i = 0; i < n; ++i)
    for (int p = cp_[i]; p < cp_[i + 1]; ++p) degree[i] += ci_[p] != i;
  auto isLeaf = [&](int j) { return !dual_[j] && degree[j] == 1; };
  std::vector<char> leaf_waits(n, 0);  // the dual waits for its leaves only (not in the strict order)
  std::vector<int> waiting_for(n, 0);  // a dual index's neighbours not yet eliminated
  std::vector<char> reached(n, 0);     // AMD's order has passed it
  for (int i = 0; i < n; ++i) {
    if (!dual_[i]) continue;
    int leaves = 0, positive = 0;
    for (int p = cp_[i]; p < cp_[i + 1]; ++p) {
      const int j = ci_[p];
      if (j == i || dual_[j]) continue;
      ++positive;
      leaves += isLeaf(j);
    }
    leaf_waits[i] = leaves > 0 && !strict_;
    waiting_for[i] = leaf_waits[i] ? leaves : positive;
  }
  perm_.clear();
  perm_.reserve(n);
  for (int i : amd_) {
    if (dual_[i]) {
      if (waiting_for[i] == 0) perm_.push_back(i);
      else reached[i] = 1;
      continue;
    }
    perm_.push_back(i);
    for (int p = cp_[i]; p < cp_[i + 1]; ++p) {
      const int j = ci_[p];
      if (j == i || !dual_[j] || (leaf_waits[j] && !isLeaf(i))) continue;
      if (--waiting_for[j] == 0 && reached[j]) perm_.push_back(j);
    }
  }
}

int SparseLdl::estimateFill() {
  perm_ = amd_;
  symbolic();
  const int nnz_l = factorNonzeros();
  perm_.clear();  // the order of the first factorize comes from its values
  return nnz_l;
}

int SparseLdl::factorize(const double* values) {
  const int n = n_;
  factored_ = false;
  std::fill(cx_.begin(), cx_.end(), 0.0);
  for (std::size_t t = 0; t < map_.size(); ++t) {
    cx_[map_[t]] += values[t];
    if (mirror_[t] >= 0) cx_[mirror_[t]] += values[t];
  }
  // The order depends only on which diagonals are positive; Ipopt's iterations keep those, so
  // the order and elimination tree of the last factorization are reused.
  signs_.resize(n);
  for (int i = 0; i < n; ++i) signs_[i] = !(cx_[diag_[i]] > 0.0);
  if (perm_.empty() || signs_ != dual_) {
    dual_.swap(signs_);
    strict_ = false;
    deferOrder();
    symbolic();
  }
  int negative = numeric();
  // The order that keeps AMD's fill lets a multiplier's pivot be as small as -1 / Sigma_s: with
  // very large slack terms the primal pivots after it can cancel to roundoff (seen from about
  // Sigma_s = 1e13 in review). Before calling the matrix singular, the order that defers every
  // multiplier behind all of its primal neighbours is tried (kept while the signs stay).
  if (negative < 0 && !strict_) {
    strict_ = true;
    deferOrder();
    symbolic();
    negative = numeric();
  }
  factored_ = negative >= 0;
  return negative;
}

int SparseLdl::numeric() {
  const int n = n_;
  // Row by row of L (up-looking): row k's pattern is the union of the tree paths from the
  // entries of column k of the permuted matrix.
  int negative = 0;
  for (int k = 0; k < n; ++k) {
    y_[k] = 0.0;
    int top = n;
    flag_[k] = k;
    lnz_[k] = 0;
    const int kk = perm_[k];
    for (int p = cp_[kk]; p < cp_[kk + 1]; ++p) {
      int i = pinv_[ci_[p]];
      if (i > k) continue;
      y_[i] += cx_[p];
      int len = 0;
      for (; flag_[i] != k; i = parent_[i]) {
        pattern_[len++] = i;
        flag_[i] = k;
      }
      while (len > 0) pattern_[--top] = pattern_[--len];
    }
    d_[k] = y_[k];
    y_[k] = 0.0;
    double scale = std::abs(d_[k]);  // the largest term of the sum that makes the pivot
    for (; top < n; ++top) {
      const int i = pattern_[top];
      const double yi = y_[i];
      y_[i] = 0.0;
      const int p2 = lp_[i] + lnz_[i];
      for (int p = lp_[i]; p < p2; ++p) y_[li_[p]] -= lx_[p] * yi;
      const double l_ki = yi / d_[i];
      d_[k] -= l_ki * yi;
      scale = std::max(scale, std::abs(l_ki * yi));
      li_[p2] = k;
      lx_[p2] = l_ki;
      ++lnz_[i];
    }
    // A pivot lost to cancellation (at roundoff of its largest term) is no pivot: the matrix is
    // treated as singular (two proportional rows of a Jacobian give exactly that).
    if (!std::isfinite(d_[k]) || !(std::abs(d_[k]) > kPivotTolerance * scale)) return -1;
    negative += d_[k] < 0.0;
  }
  return negative;
}

void SparseLdl::solveWith(int n, const int* lp, const int* li, const double* lx, const double* d, const int* perm,
                          double* rhs, double* x) {
  for (int k = 0; k < n; ++k) x[k] = rhs[perm[k]];
  for (int j = 0; j < n; ++j)
    for (int p = lp[j]; p < lp[j + 1]; ++p) x[li[p]] -= lx[p] * x[j];
  for (int j = 0; j < n; ++j) x[j] /= d[j];
  for (int j = n - 1; j >= 0; --j)
    for (int p = lp[j]; p < lp[j + 1]; ++p) x[j] -= lx[p] * x[li[p]];
  for (int k = 0; k < n; ++k) rhs[perm[k]] = x[k];
}

void SparseLdl::solve(double* rhs) const {
  if (!factored_) throw std::logic_error("SparseLdl::solve: no factorization (factorize failed or was not called)");
  work_.resize(n_);
  solveWith(n_, lp_.data(), li_.data(), lx_.data(), d_.data(), perm_.data(), rhs, work_.data());
}

// ---- the MA27 protocol (as Ipopt's Ma27TSolverInterface drives it) ----
//
// MA27AD analyzes the pattern and reports the workspace MA27BD needs; Ipopt then allocates
// A (real) and IW (integer) and calls MA27BD with the values in A's first NZ entries; MA27BD
// leaves the factor in A and IW, which Ipopt passes to every MA27CD. Only IKEEP (3N) lives from
// MA27AD to MA27BD, and IW is reallocated in between, so MA27BD analyzes again; the analysis of
// the last patterns is kept per thread (content compared). Layout written by MA27BD:
//   IW: N, nnz(L), Lp (N + 1), Li (nnz(L)), perm (N);   A: Lx (nnz(L)), D (N).
namespace {

thread_local long factorizations = 0;

constexpr int kCachedPatterns = 2;  // the main phase's and the restoration phase's

struct CachedAnalysis {
  std::vector<int> rows, cols;  // 1-based, as Ipopt gives them
  SparseLdl ldl;
};

thread_local std::vector<CachedAnalysis> cache;
thread_local int next = 0;

SparseLdl& analysisFor(int n, int nz, const int* irn, const int* icn) {
  for (CachedAnalysis& c : cache)
    if (c.ldl.dim() == n && static_cast<int>(c.rows.size()) == nz &&
        std::equal(irn, irn + nz, c.rows.begin()) && std::equal(icn, icn + nz, c.cols.begin()))
      return c.ldl;
  if (static_cast<int>(cache.size()) < kCachedPatterns) cache.emplace_back();
  CachedAnalysis& c = cache[next];
  next = (next + 1) % kCachedPatterns;
  c.rows.assign(irn, irn + nz);
  c.cols.assign(icn, icn + nz);
  std::vector<int> r(nz), k(nz);
  for (int t = 0; t < nz; ++t) {
    r[t] = irn[t] - 1;
    k[t] = icn[t] - 1;
  }
  try {
    c.ldl.analyze(n, r.data(), k.data(), nz);
  } catch (...) {
    c = CachedAnalysis{};  // a slot that matches nothing
    c.rows.assign(1, -1);  // (an empty pattern would match NZ = 0)
    throw;
  }
  return c.ldl;
}

int layoutInts(int n, int nnz_l) { return 2 + (n + 1) + nnz_l + n; }

void ma27id(ipfint* ICNTL, double* CNTL) {
  std::fill(ICNTL, ICNTL + 30, 0);
  std::fill(CNTL, CNTL + 5, 0.0);
  CNTL[0] = 0.1;
}

void ma27ad(ipfint* N, ipfint* NZ, const ipfint* IRN, const ipfint* ICN, ipfint* /*IW*/, ipfint* /*LIW*/,
            ipfint* IKEEP, ipfint* /*IW1*/, ipfint* NSTEPS, ipfint* IFLAG, ipfint* /*ICNTL*/, double* /*CNTL*/,
            ipfint* INFO, double* OPS) {
  std::fill(INFO, INFO + 20, 0);
  *OPS = 0.0;
  *IFLAG = 0;
  try {
    SparseLdl& ldl = analysisFor(*N, *NZ, IRN, ICN);
    std::copy(ldl.amdOrder().begin(), ldl.amdOrder().end(), IKEEP);
    // The fill of AMD's order with every diagonal kept where it is, as an estimate; MA27BD asks
    // for more (IFLAG -3 / -4) if the final order needs it.
    const int nnz_l = std::max(ldl.estimateFill(), *NZ);
    INFO[4] = std::max(*NZ, nnz_l + *N);
    INFO[5] = layoutInts(*N, nnz_l);
    *NSTEPS = std::max(1, static_cast<int>(*N));
  } catch (const std::exception&) {
    INFO[0] = *IFLAG = -1;  // an index out of range: Ipopt reports MA27AD's error
  }
}

void ma27bd(ipfint* N, ipfint* NZ, const ipfint* IRN, const ipfint* ICN, double* A, ipfint* LA, ipfint* IW,
            ipfint* LIW, ipfint* /*IKEEP*/, ipfint* /*NSTEPS*/, ipfint* MAXFRT, ipfint* /*IW1*/, ipfint* /*ICNTL*/,
            double* /*CNTL*/, ipfint* INFO) {
  std::fill(INFO, INFO + 20, 0);
  ++factorizations;
  *MAXFRT = std::max(1, static_cast<int>(*N));
  SparseLdl* ldl = nullptr;
  int negative = -1;
  try {
    ldl = &analysisFor(*N, *NZ, IRN, ICN);
    negative = ldl->factorize(A);
  } catch (const std::exception&) {  // a bad index, or no memory: Ipopt reports MA27BD's error
    INFO[0] = -1;
    return;
  }
  if (negative < 0) {
    INFO[0] = -5;  // singular: Ipopt perturbs the matrix and factorizes again
    return;
  }
  const int n = *N, nnz_l = ldl->factorNonzeros();
  if (*LA < nnz_l + n) {
    INFO[0] = -4;
    INFO[1] = nnz_l + n;
    return;
  }
  if (*LIW < layoutInts(n, nnz_l)) {
    INFO[0] = -3;
    INFO[1] = layoutInts(n, nnz_l);
    return;
  }
  IW[0] = n;
  IW[1] = nnz_l;
  std::copy(ldl->lp().begin(), ldl->lp().end(), IW + 2);
  std::copy(ldl->li().begin(), ldl->li().end(), IW + 3 + n);
  std::copy(ldl->perm().begin(), ldl->perm().end(), IW + 3 + n + nnz_l);
  std::copy(ldl->lx().begin(), ldl->lx().end(), A);
  std::copy(ldl->d().begin(), ldl->d().end(), A + nnz_l);
  INFO[14] = negative;
}

void ma27cd(ipfint* N, double* A, ipfint* /*LA*/, ipfint* IW, ipfint* /*LIW*/, double* W, ipfint* /*MAXFRT*/,
            double* RHS, ipfint* /*IW1*/, ipfint* /*NSTEPS*/, ipfint* /*ICNTL*/, double* /*CNTL*/) {
  const int n = IW[0], nnz_l = IW[1];
  (void)N;
  SparseLdl::solveWith(n, IW + 2, IW + 3 + n, A, A + nnz_l, IW + 3 + n + nnz_l, RHS, W);
}

}  // namespace

long ipoptFactorizations() { return factorizations; }

void forgetAnalyses() {
  cache.clear();
  next = 0;
}

namespace {
std::once_flag registration;
bool registered_ours = false;
}  // namespace

bool registerWithIpopt() {
  // A process that has loaded HSL's MA27 keeps it (both are valid solvers for Ipopt).
  std::call_once(registration, [] {
    if (!LSL_isMA27available()) {
      LSL_setMA27(&ma27ad, &ma27bd, &ma27cd, &ma27id);
      registered_ours = true;
    }
  });
  return LSL_isMA27available() != 0;
}

bool ownsIpoptMa27() { return registerWithIpopt() && registered_ours; }

}  // namespace weave::geometry::ldl
