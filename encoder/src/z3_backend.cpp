// SmtBackend on the Z3 C++ API: the only file that includes z3++.h.
//
// The solver is z3::solver(ctx, "QF_FD"), Z3's SAT core with native cardinality constraints; it
// is incremental (constraints added between checks stay) and solves under assumptions. Every
// constraint is also recorded as given, so that toSmtLib2 can print standard SMT-LIB2 that other
// solvers read (Z3's own printer emits Z3-specific cardinality operators). A guarded weighted
// bound g -> sum w_i l_i <= B goes to Z3 as (implies g (pble ...)), which its SAT core handles
// as a native pseudo-Boolean constraint (measured on tidy-up scenario 3: as fast as the flat
// sum w_i l_i + M g <= B + M, M = sum w_i - B); SMT-LIB2 gets (=> g (<= (+ (ite l w 0) ...) B)).
#include <z3++.h>

#include <algorithm>
#include <climits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "weave/encoder/smt_backend.h"

namespace weave::encoder {
namespace {

// At-most-one over at most this many literals is asserted as pairwise binary clauses, above it
// as one cardinality constraint (see docs/encoding.md for the measurement).
constexpr std::size_t kPairwiseAmoMax = 4;

struct Recorded {
  enum class Kind { Clause, AtMost, AtLeast, Exactly, WeightedAtMost } kind;
  std::vector<Lit> lits;
  int bound = 0;
  std::vector<int> weights;  // WeightedAtMost
  Lit guard;                 // WeightedAtMost
};

std::string smtSymbol(int index, const std::string& name) {
  std::string s = "b" + std::to_string(index);
  if (!name.empty()) s += '_';
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    s += ok ? c : '_';
  }
  return s;
}

z3::solver makeSolver(z3::context& ctx) {
  try {
    return z3::solver(ctx, "QF_FD");
  } catch (const z3::exception&) {
    return z3::solver(ctx);
  }
}

class Z3Backend final : public SmtBackend {
 public:
  Z3Backend() : solver_(makeSolver(ctx_)), vars_(ctx_) {}

  Lit newBool(const std::string& name) override {
    const int index = static_cast<int>(names_.size());
    names_.push_back(smtSymbol(index, name));
    guard([&] { vars_.push_back(ctx_.bool_const(names_.back().c_str())); });
    return {index, false};
  }

  int numVars() const override { return static_cast<int>(names_.size()); }

  void addClause(const std::vector<Lit>& clause) override {
    check(clause);
    record_.push_back({Recorded::Kind::Clause, clause, 0, {}, {}});
    guard([&] { solver_.add(z3::mk_or(exprs(clause))); });
  }

  void addAtMostOne(const std::vector<Lit>& lits) override {
    check(lits);
    record_.push_back({Recorded::Kind::AtMost, lits, 1, {}, {}});
    guard([&] { assertAtMostOne(lits); });
  }

  void addExactlyOne(const std::vector<Lit>& lits) override {
    check(lits);
    record_.push_back({Recorded::Kind::Exactly, lits, 1, {}, {}});
    guard([&] {
      solver_.add(z3::mk_or(exprs(lits)));
      assertAtMostOne(lits);
    });
  }

  void addAtMost(const std::vector<Lit>& lits, int k) override {
    check(lits);
    record_.push_back({Recorded::Kind::AtMost, lits, k, {}, {}});
    guard([&] {
      if (k < 0) {
        solver_.add(ctx_.bool_val(false));
      } else if (k == 0) {
        for (const Lit& l : lits) solver_.add(!expr(l));
      } else if (k == 1) {
        assertAtMostOne(lits);
      } else if (static_cast<std::size_t>(k) < lits.size()) {
        solver_.add(z3::atmost(exprs(lits), static_cast<unsigned>(k)));
      }
    });
  }

  void addAtLeast(const std::vector<Lit>& lits, int k) override {
    check(lits);
    record_.push_back({Recorded::Kind::AtLeast, lits, k, {}, {}});
    guard([&] {
      if (k <= 0) return;
      if (static_cast<std::size_t>(k) > lits.size()) {
        solver_.add(ctx_.bool_val(false));
      } else if (k == 1) {
        solver_.add(z3::mk_or(exprs(lits)));
      } else if (static_cast<std::size_t>(k) == lits.size()) {
        for (const Lit& l : lits) solver_.add(expr(l));
      } else {
        solver_.add(z3::atleast(exprs(lits), static_cast<unsigned>(k)));
      }
    });
  }

  void addWeightedAtMost(const std::vector<Lit>& lits, const std::vector<int>& weights, int bound,
                         Lit enable) override {
    check(lits);
    check({enable});
    if (weights.size() != lits.size())
      throw std::invalid_argument("SmtBackend::addWeightedAtMost: " + std::to_string(lits.size()) + " literals but " +
                                  std::to_string(weights.size()) + " weights");
    long long total = 0;
    for (int w : weights) {
      if (w < 0) throw std::invalid_argument("SmtBackend::addWeightedAtMost: negative weight " + std::to_string(w));
      total += w;
    }
    if (total > INT_MAX)
      throw std::overflow_error("SmtBackend::addWeightedAtMost: weights sum to " + std::to_string(total) +
                                ", past INT_MAX");
    Recorded r{Recorded::Kind::WeightedAtMost, lits, bound, weights, enable};
    record_.push_back(std::move(r));
    guard([&] {
      if (bound < 0) {
        solver_.add(!expr(enable));
        return;
      }
      if (total <= bound) return;  // holds whatever the literals
      z3::expr_vector es(ctx_);
      std::vector<int> coeffs;
      for (std::size_t i = 0; i < lits.size(); ++i) {
        if (weights[i] == 0) continue;
        es.push_back(expr(lits[i]));
        coeffs.push_back(weights[i]);
      }
      solver_.add(z3::implies(expr(enable), z3::pble(es, coeffs.data(), bound)));
    });
  }

  SmtResult solve(const std::vector<Lit>& assumptions,
                  std::chrono::steady_clock::time_point deadline) override {
    check(assumptions);
    model_.reset();
    const auto now = std::chrono::steady_clock::now();
    if (deadline <= now) return SmtResult::Unknown;
    const auto left_ms = std::chrono::ceil<std::chrono::milliseconds>(deadline - now).count();
    // Z3 reads UINT_MAX as "no timeout".
    const unsigned timeout_ms = left_ms >= static_cast<long long>(UINT_MAX) ? UINT_MAX : static_cast<unsigned>(left_ms);
    SmtResult result = SmtResult::Unknown;
    guard([&] {
      z3::params p(ctx_);
      p.set("timeout", timeout_ms);
      // Z3 would otherwise take over SIGINT during the check.
      p.set("ctrl_c", false);
      // Deciding variables true first: on the tidy-up benchmark (N = 14..20, 5 seeds each) this
      // took the median at N = 20 from 9.6 s (one run of five past 40 s) to 3.3 s, with no
      // size where it was clearly slower. Default phase caching has a heavy tail here.
      p.set("phase", "always_true");
      solver_.set(p);
      switch (solver_.check(exprs(assumptions))) {
        case z3::sat:
          model_.emplace(solver_.get_model());
          result = SmtResult::Sat;
          break;
        case z3::unsat:
          result = SmtResult::Unsat;
          break;
        case z3::unknown:
          result = SmtResult::Unknown;
          break;
      }
    });
    return result;
  }

  bool value(Lit lit) const override {
    check({lit});
    if (!model_) throw std::logic_error("SmtBackend::value: the last solve() was not Sat");
    bool v = false;
    guard([&] { v = model_->eval(vars_[static_cast<unsigned>(lit.var)], true).is_true(); });
    return v != lit.negated;
  }

  std::string toSmtLib2(const std::vector<Lit>& assumptions) const override {
    check(assumptions);
    const bool arithmetic = std::any_of(record_.begin(), record_.end(), [](const Recorded& r) {
      return r.kind != Recorded::Kind::Clause;
    });
    std::ostringstream out;
    out << "; weave encoder formula: " << names_.size() << " Booleans, " << record_.size()
        << " constraints, " << assumptions.size() << " assumptions asserted as facts\n";
    out << "(set-logic " << (arithmetic ? "QF_LIA" : "QF_UF") << ")\n";
    for (const std::string& n : names_) out << "(declare-const " << n << " Bool)\n";
    for (const Recorded& r : record_) {
      out << "(assert ";
      switch (r.kind) {
        case Recorded::Kind::Clause:
          printNary(out, "or", r.lits, "false");
          break;
        case Recorded::Kind::AtMost:
          printSum(out, "<=", r.lits, r.bound);
          break;
        case Recorded::Kind::AtLeast:
          printSum(out, ">=", r.lits, r.bound);
          break;
        case Recorded::Kind::Exactly:
          printSum(out, "=", r.lits, r.bound);
          break;
        case Recorded::Kind::WeightedAtMost:
          out << "(=> " << text(r.guard) << ' ';
          printSum(out, "<=", r.lits, r.bound, &r.weights);
          out << ')';
          break;
      }
      out << ")\n";
    }
    for (const Lit& l : assumptions) out << "(assert " << text(l) << ")\n";
    out << "(check-sat)\n";
    return out.str();
  }

 private:
  // Z3 reports errors as z3::exception; callers of the backend see std::runtime_error.
  template <typename F>
  void guard(F&& f) const {
    try {
      f();
    } catch (const z3::exception& e) {
      throw std::runtime_error(std::string("Z3 error: ") + e.msg());
    }
  }

  void check(const std::vector<Lit>& lits) const {
    for (const Lit& l : lits)
      if (l.var < 0 || l.var >= numVars())
        throw std::out_of_range("SmtBackend: literal of unknown variable " + std::to_string(l.var));
  }

  z3::expr expr(Lit l) const {
    z3::expr v = vars_[static_cast<unsigned>(l.var)];
    return l.negated ? !v : v;
  }

  z3::expr_vector exprs(const std::vector<Lit>& lits) const {
    z3::expr_vector v(vars_.ctx());
    for (const Lit& l : lits) v.push_back(expr(l));
    return v;
  }

  void assertAtMostOne(const std::vector<Lit>& lits) {
    if (lits.size() <= 1) return;
    if (lits.size() <= kPairwiseAmoMax) {
      for (std::size_t i = 0; i < lits.size(); ++i)
        for (std::size_t j = i + 1; j < lits.size(); ++j) solver_.add(!expr(lits[i]) || !expr(lits[j]));
    } else {
      solver_.add(z3::atmost(exprs(lits), 1));
    }
  }

  std::string text(Lit l) const {
    const std::string& n = names_[static_cast<std::size_t>(l.var)];
    return l.negated ? "(not " + n + ")" : n;
  }

  // SMT-LIB's or and + take at least two arguments.
  void printNary(std::ostream& out, const char* op, const std::vector<Lit>& lits, const char* empty) const {
    if (lits.empty()) {
      out << empty;
    } else if (lits.size() == 1) {
      out << text(lits[0]);
    } else {
      out << '(' << op;
      for (const Lit& l : lits) out << ' ' << text(l);
      out << ')';
    }
  }

  void printSum(std::ostream& out, const char* rel, const std::vector<Lit>& lits, int bound,
                const std::vector<int>* weights = nullptr) const {
    out << '(' << rel << ' ';
    if (lits.empty()) {
      out << '0';
    } else {
      if (lits.size() > 1) out << "(+";
      for (std::size_t i = 0; i < lits.size(); ++i)
        out << (lits.size() > 1 ? " " : "") << "(ite " << text(lits[i]) << ' ' << (weights ? (*weights)[i] : 1) << " 0)";
      if (lits.size() > 1) out << ')';
    }
    if (bound < 0) {
      out << " (- " << -static_cast<long long>(bound) << "))";
    } else {
      out << ' ' << bound << ')';
    }
  }

  z3::context ctx_;
  z3::solver solver_;
  z3::expr_vector vars_;
  std::vector<std::string> names_;
  std::vector<Recorded> record_;
  std::optional<z3::model> model_;
};

}  // namespace

std::unique_ptr<SmtBackend> makeZ3Backend() {
  try {
    return std::make_unique<Z3Backend>();
  } catch (const z3::exception& e) {
    throw std::runtime_error(std::string("Z3 error: ") + e.msg());
  }
}

}  // namespace weave::encoder
