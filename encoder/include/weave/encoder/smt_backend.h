// A solver-neutral interface to an incremental SAT/SMT solver over Boolean literals, enough for
// the encoder: fresh Booleans, clauses, cardinality constraints, solving under assumptions, and
// the model. Z3 implements it (z3_backend.cpp, the only file that includes z3++.h).
//
//   std::unique_ptr<SmtBackend> s = makeZ3Backend();
//   Lit a = s->newBool("a"), b = s->newBool("b");
//   s->addClause({a, b});
//   s->addAtMostOne({a, b});
//   if (s->solve({~a}, deadline) == SmtResult::Sat) assert(s->value(b));
//   Lit cheap = s->newBool("cheap");               // a weighted bound under an assumption:
//   s->addWeightedAtMost({a, b}, {3, 5}, 4, cheap); // cheap -> 3a + 5b <= 4
//   s->solve({cheap}, deadline);                   // not b
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

namespace weave::encoder {

// A Boolean literal: variable index and sign. ~lit negates.
struct Lit {
  int var = -1;
  bool negated = false;
  Lit operator~() const { return {var, !negated}; }
  bool operator==(const Lit& o) const { return var == o.var && negated == o.negated; }
};

enum class SmtResult { Sat, Unsat, Unknown };

class SmtBackend {
 public:
  virtual ~SmtBackend() = default;
  virtual Lit newBool(const std::string& name) = 0;
  virtual int numVars() const = 0;
  virtual void addClause(const std::vector<Lit>& clause) = 0;
  virtual void addAtMostOne(const std::vector<Lit>& lits) = 0;
  virtual void addExactlyOne(const std::vector<Lit>& lits) = 0;
  // sum(lits) <= k / >= k (pseudo-Boolean cardinality).
  virtual void addAtMost(const std::vector<Lit>& lits, int k) = 0;
  virtual void addAtLeast(const std::vector<Lit>& lits, int k) = 0;
  // guard -> sum_i weights[i] * lits[i] <= bound (weighted pseudo-Boolean), weights >= 0. With
  // a fresh guard per bound, assumed in solve(), a bound can be tightened incrementally: the old
  // guards are simply no longer assumed. Throws std::invalid_argument on a negative weight or
  // sizes that differ, std::overflow_error when the weights sum past INT_MAX.
  virtual void addWeightedAtMost(const std::vector<Lit>& lits, const std::vector<int>& weights, int bound,
                                 Lit guard) = 0;
  // Unknown when the deadline passes first.
  virtual SmtResult solve(const std::vector<Lit>& assumptions, std::chrono::steady_clock::time_point deadline) = 0;
  // Value of a variable in the last Sat model.
  virtual bool value(Lit lit) const = 0;
  // The asserted formula plus `assumptions` asserted as facts, as SMT-LIB2.
  virtual std::string toSmtLib2(const std::vector<Lit>& assumptions) const = 0;
};

std::unique_ptr<SmtBackend> makeZ3Backend();

}  // namespace weave::encoder
