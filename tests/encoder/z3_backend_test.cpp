// The Z3 SmtBackend: clauses, cardinalities, assumptions, deadlines, models, and the SMT-LIB2
// text checked against the z3 (and, when installed, cvc5) command-line solvers.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "weave/encoder/smt_backend.h"

namespace weave::encoder {
namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point later() { return Clock::now() + std::chrono::seconds(60); }

std::vector<Lit> bools(SmtBackend& s, int n) {
  std::vector<Lit> v;
  for (int i = 0; i < n; ++i) v.push_back(s.newBool("x" + std::to_string(i)));
  return v;
}

int countTrue(const SmtBackend& s, const std::vector<Lit>& lits) {
  int n = 0;
  for (const Lit& l : lits) n += s.value(l) ? 1 : 0;
  return n;
}

bool commandExists(const std::string& cmd) {
  return std::system(("command -v " + cmd + " >/dev/null 2>&1").c_str()) == 0;
}

// Runs `cmd file` on `text` and returns the first output line ("sat", "unsat", ...).
std::string runOn(const std::string& cmd, const std::string& text, const std::string& tag) {
  const std::string path = testing::TempDir() + "weave_backend_" + tag + ".smt2";
  {
    std::ofstream f(path);
    f << text;
  }
  FILE* p = popen((cmd + " " + path + " 2>&1").c_str(), "r");
  if (!p) return "popen failed";
  std::string out;
  char buf[256];
  while (fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  const std::size_t nl = out.find('\n');
  return nl == std::string::npos ? out : out.substr(0, nl);
}

std::string answer(SmtResult r) {
  return r == SmtResult::Sat ? "sat" : r == SmtResult::Unsat ? "unsat" : "unknown";
}

// --- clauses and cardinalities ---------------------------------------------------------------

TEST(Z3Backend, ClausesAndModel) {
  auto s = makeZ3Backend();
  const Lit a = s->newBool("a"), b = s->newBool("b"), c = s->newBool("c");
  EXPECT_EQ(s->numVars(), 3);
  s->addClause({a, b});
  s->addClause({~a, c});
  ASSERT_EQ(s->solve({~b}, later()), SmtResult::Sat);
  EXPECT_TRUE(s->value(a));
  EXPECT_FALSE(s->value(b));
  EXPECT_TRUE(s->value(c));
  EXPECT_FALSE(s->value(~c));
  EXPECT_EQ(s->solve({~b, ~c}, later()), SmtResult::Unsat);
}

TEST(Z3Backend, EmptyClauseIsUnsat) {
  auto s = makeZ3Backend();
  s->newBool("a");
  s->addClause({});
  EXPECT_EQ(s->solve({}, later()), SmtResult::Unsat);
}

TEST(Z3Backend, AtMostOneSmallAndLarge) {
  // 3 literals take the pairwise encoding, 9 the cardinality constraint.
  for (int n : {3, 9}) {
    auto s = makeZ3Backend();
    const std::vector<Lit> x = bools(*s, n);
    s->addAtMostOne(x);
    ASSERT_EQ(s->solve({x[0]}, later()), SmtResult::Sat) << n;
    EXPECT_EQ(countTrue(*s, x), 1) << n;
    EXPECT_EQ(s->solve({x[0], x[n - 1]}, later()), SmtResult::Unsat) << n;
    ASSERT_EQ(s->solve({}, later()), SmtResult::Sat) << n;
    EXPECT_LE(countTrue(*s, x), 1) << n;
  }
}

TEST(Z3Backend, ExactlyOneSmallAndLarge) {
  for (int n : {2, 4, 10}) {
    auto s = makeZ3Backend();
    const std::vector<Lit> x = bools(*s, n);
    s->addExactlyOne(x);
    ASSERT_EQ(s->solve({}, later()), SmtResult::Sat) << n;
    EXPECT_EQ(countTrue(*s, x), 1) << n;
    std::vector<Lit> all_but_last;
    for (int i = 0; i + 1 < n; ++i) all_but_last.push_back(~x[i]);
    ASSERT_EQ(s->solve(all_but_last, later()), SmtResult::Sat) << n;
    EXPECT_TRUE(s->value(x[n - 1])) << n;
    all_but_last.push_back(~x[n - 1]);
    EXPECT_EQ(s->solve(all_but_last, later()), SmtResult::Unsat) << n;
  }
}

TEST(Z3Backend, AtMostK) {
  auto s = makeZ3Backend();
  const std::vector<Lit> x = bools(*s, 6);
  s->addAtMost(x, 2);
  ASSERT_EQ(s->solve({x[1], x[4]}, later()), SmtResult::Sat);
  EXPECT_EQ(countTrue(*s, x), 2);
  EXPECT_EQ(s->solve({x[1], x[4], x[5]}, later()), SmtResult::Unsat);
}

TEST(Z3Backend, AtLeastK) {
  auto s = makeZ3Backend();
  const std::vector<Lit> x = bools(*s, 6);
  s->addAtLeast(x, 4);
  ASSERT_EQ(s->solve({~x[0], ~x[1]}, later()), SmtResult::Sat);
  EXPECT_EQ(countTrue(*s, x), 4);
  EXPECT_EQ(s->solve({~x[0], ~x[1], ~x[2]}, later()), SmtResult::Unsat);
}

TEST(Z3Backend, CardinalityEdgeCases) {
  {
    auto s = makeZ3Backend();
    const std::vector<Lit> x = bools(*s, 3);
    s->addAtMost(x, 0);
    ASSERT_EQ(s->solve({}, later()), SmtResult::Sat);
    EXPECT_EQ(countTrue(*s, x), 0);
    s->addAtLeast(x, 0);  // trivially true
    s->addAtMost(x, 3);   // trivially true
    EXPECT_EQ(s->solve({}, later()), SmtResult::Sat);
  }
  {
    auto s = makeZ3Backend();
    const std::vector<Lit> x = bools(*s, 3);
    s->addAtLeast(x, 3);
    ASSERT_EQ(s->solve({}, later()), SmtResult::Sat);
    EXPECT_EQ(countTrue(*s, x), 3);
  }
  {
    auto s = makeZ3Backend();
    s->addAtLeast(bools(*s, 2), 3);
    EXPECT_EQ(s->solve({}, later()), SmtResult::Unsat);
  }
  {
    auto s = makeZ3Backend();
    s->addAtMost(bools(*s, 2), -1);
    EXPECT_EQ(s->solve({}, later()), SmtResult::Unsat);
  }
  {
    auto s = makeZ3Backend();
    s->addExactlyOne({});
    EXPECT_EQ(s->solve({}, later()), SmtResult::Unsat);
  }
}

TEST(Z3Backend, NegatedLiteralsInCardinalities) {
  auto s = makeZ3Backend();
  const std::vector<Lit> x = bools(*s, 5);
  std::vector<Lit> neg;
  for (const Lit& l : x) neg.push_back(~l);
  s->addAtMost(neg, 1);  // at least 4 of x
  ASSERT_EQ(s->solve({~x[2]}, later()), SmtResult::Sat);
  EXPECT_EQ(countTrue(*s, x), 4);
  EXPECT_EQ(s->solve({~x[2], ~x[3]}, later()), SmtResult::Unsat);
}

// --- assumptions, incrementality, deadlines ---------------------------------------------------

TEST(Z3Backend, AssumptionsLeaveTheSolverReusable) {
  auto s = makeZ3Backend();
  const Lit a = s->newBool("a"), b = s->newBool("b"), g1 = s->newBool("g1"), g2 = s->newBool("g2");
  s->addClause({~g1, a});
  s->addClause({~g2, ~a});
  s->addClause({~g2, b});
  s->addClause({~a, ~b});
  ASSERT_EQ(s->solve({g1}, later()), SmtResult::Sat);
  EXPECT_TRUE(s->value(a));
  EXPECT_EQ(s->solve({g1, g2}, later()), SmtResult::Unsat);
  ASSERT_EQ(s->solve({g2}, later()), SmtResult::Sat);
  EXPECT_FALSE(s->value(a));
  EXPECT_TRUE(s->value(b));
  // Constraints added after a solve hold from then on.
  const Lit c = s->newBool("c");
  s->addClause({~g2, c});
  ASSERT_EQ(s->solve({g2}, later()), SmtResult::Sat);
  EXPECT_TRUE(s->value(c));
  s->addClause({~c});
  EXPECT_EQ(s->solve({g2}, later()), SmtResult::Unsat);
  EXPECT_EQ(s->solve({g1}, later()), SmtResult::Sat);
}

TEST(Z3Backend, DeadlineInThePastIsUnknown) {
  auto s = makeZ3Backend();
  const Lit a = s->newBool("a");
  s->addClause({a});
  EXPECT_EQ(s->solve({}, Clock::now() - std::chrono::milliseconds(1)), SmtResult::Unknown);
  EXPECT_THROW(s->value(a), std::logic_error);
  ASSERT_EQ(s->solve({}, later()), SmtResult::Sat);
  EXPECT_TRUE(s->value(a));
}

TEST(Z3Backend, DeadlineInterruptsAHardProblem) {
  // Pigeonhole 13 into 12 with clauses only: hard for resolution, so a 50 ms deadline stops it.
  auto s = makeZ3Backend();
  const int holes = 12, pigeons = holes + 1;
  std::vector<std::vector<Lit>> x(pigeons);
  for (int p = 0; p < pigeons; ++p) {
    x[p] = bools(*s, holes);
    s->addClause(x[p]);
  }
  for (int h = 0; h < holes; ++h)
    for (int p = 0; p < pigeons; ++p)
      for (int q = p + 1; q < pigeons; ++q) s->addClause({~x[p][h], ~x[q][h]});
  const auto start = Clock::now();
  const SmtResult r = s->solve({}, start + std::chrono::milliseconds(50));
  const double took = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("[ timing ] pigeonhole 13/12 under a 50 ms deadline: %s after %.3f s\n", answer(r).c_str(), took);
  EXPECT_NE(r, SmtResult::Sat);
  const Lit extra = s->newBool("extra");
  s->addClause({extra});
  EXPECT_EQ(s->solve({}, Clock::now()), SmtResult::Unknown);
}

TEST(Z3Backend, BadLiteralsThrow) {
  auto s = makeZ3Backend();
  const Lit a = s->newBool("a");
  EXPECT_THROW(s->addClause({a, Lit{5, false}}), std::out_of_range);
  EXPECT_THROW(s->addAtMost({Lit{-1, false}}, 1), std::out_of_range);
  EXPECT_THROW(s->solve({Lit{1, true}}, later()), std::out_of_range);
  EXPECT_THROW(s->value(a), std::logic_error);  // no model yet
}

TEST(Z3Backend, DuplicateNamesStayDistinct) {
  auto s = makeZ3Backend();
  const Lit a = s->newBool("same"), b = s->newBool("same");
  ASSERT_EQ(s->solve({a, ~b}, later()), SmtResult::Sat);
  EXPECT_TRUE(s->value(a));
  EXPECT_FALSE(s->value(b));
}

// --- SMT-LIB2 ---------------------------------------------------------------------------------

TEST(Z3Backend, SmtLib2Text) {
  auto s = makeZ3Backend();
  const Lit a = s->newBool("a b"), b = s->newBool("b");
  s->addClause({a, ~b});
  std::string text = s->toSmtLib2({b});
  EXPECT_NE(text.find("(set-logic QF_UF)"), std::string::npos) << text;
  EXPECT_NE(text.find("(declare-const b0_a_b Bool)"), std::string::npos) << text;
  EXPECT_NE(text.find("(assert (or b0_a_b (not b1_b)))"), std::string::npos) << text;
  EXPECT_NE(text.find("(assert b1_b)"), std::string::npos) << text;
  EXPECT_NE(text.find("(check-sat)"), std::string::npos) << text;
  s->addAtMost({a, b}, 1);
  text = s->toSmtLib2({});
  EXPECT_NE(text.find("(set-logic QF_LIA)"), std::string::npos) << text;
  EXPECT_NE(text.find("(assert (<= (+ (ite b0_a_b 1 0) (ite b1_b 1 0)) 1))"), std::string::npos) << text;
}

// A random formula over 12 variables mixing clauses and every cardinality kind, kept as a
// predicate too so that brute force over the 4096 assignments can check the solver's answer.
struct RandomFormula {
  std::vector<Lit> assumptions;
  std::vector<std::function<bool(unsigned)>> holds;  // each constraint on an assignment bit mask

  bool satisfiable() const {
    for (unsigned m = 0; m < (1u << 12); ++m) {
      bool ok = true;
      for (const Lit& l : assumptions) ok = ok && (((m >> l.var) & 1u) != 0) != l.negated;
      for (const auto& h : holds) ok = ok && h(m);
      if (ok) return true;
    }
    return false;
  }
};

RandomFormula randomFormula(SmtBackend& s, std::mt19937& rng, int clauses) {
  RandomFormula f;
  const std::vector<Lit> x = bools(s, 12);
  std::uniform_int_distribution<int> coin(0, 1), len(2, 5);
  auto lits = [&](int k) {  // k distinct variables, random signs
    std::vector<Lit> v = x;
    std::shuffle(v.begin(), v.end(), rng);
    v.resize(static_cast<std::size_t>(k));
    for (Lit& l : v) l = coin(rng) ? ~l : l;
    return v;
  };
  auto count = [](unsigned m, const std::vector<Lit>& v) {
    int n = 0;
    for (const Lit& l : v) n += ((((m >> l.var) & 1u) != 0) != l.negated) ? 1 : 0;
    return n;
  };
  for (int i = 0; i < clauses; ++i) {
    const std::vector<Lit> v = lits(3);
    s.addClause(v);
    f.holds.push_back([=](unsigned m) { return count(m, v) >= 1; });
  }
  for (int i = 0; i < 2; ++i) {
    const std::vector<Lit> v = lits(len(rng));
    s.addAtMostOne(v);
    f.holds.push_back([=](unsigned m) { return count(m, v) <= 1; });
  }
  {
    const std::vector<Lit> v = lits(len(rng) + 2);
    s.addExactlyOne(v);
    f.holds.push_back([=](unsigned m) { return count(m, v) == 1; });
  }
  {
    const std::vector<Lit> v = lits(6);
    s.addAtMost(v, 3);
    f.holds.push_back([=](unsigned m) { return count(m, v) <= 3; });
  }
  {
    const std::vector<Lit> v = lits(6);
    s.addAtLeast(v, 2);
    f.holds.push_back([=](unsigned m) { return count(m, v) >= 2; });
  }
  f.assumptions = lits(2);
  return f;
}

TEST(Z3Backend, RandomFormulasAgreeWithBruteForce) {
  std::mt19937 rng(11);
  for (int i = 0; i < 40; ++i) {
    auto s = makeZ3Backend();
    const RandomFormula f = randomFormula(*s, rng, 4 + i / 2);
    const SmtResult r = s->solve(f.assumptions, later());
    ASSERT_NE(r, SmtResult::Unknown);
    EXPECT_EQ(r == SmtResult::Sat, f.satisfiable()) << "formula " << i;
    if (r != SmtResult::Sat) continue;
    unsigned m = 0;
    for (int v = 0; v < 12; ++v) m |= s->value(Lit{v, false}) ? 1u << v : 0u;
    for (const auto& h : f.holds) EXPECT_TRUE(h(m)) << "formula " << i << ": the model breaks a constraint";
  }
}

// --- weighted bounds -------------------------------------------------------------------------

// The smallest weighted sum over the assignments of 10 variables that satisfy `clauses`
// (brute force), or -1 if none does.
long long minWeightedSum(const std::vector<std::vector<Lit>>& clauses, const std::vector<Lit>& lits,
                         const std::vector<int>& weights) {
  auto on = [](unsigned m, const Lit& l) { return (((m >> l.var) & 1u) != 0) != l.negated; };
  long long best = -1;
  for (unsigned m = 0; m < (1u << 10); ++m) {
    bool ok = true;
    for (const auto& c : clauses) {
      bool any = false;
      for (const Lit& l : c) any = any || on(m, l);
      ok = ok && any;
    }
    if (!ok) continue;
    long long sum = 0;
    for (std::size_t i = 0; i < lits.size(); ++i) sum += on(m, lits[i]) ? weights[i] : 0;
    if (best < 0 || sum < best) best = sum;
  }
  return best;
}

// Tightening a guarded bound one fresh guard at a time reaches exactly the brute-force minimum
// of the weighted sum: Sat at every bound >= it (with a model within the bound), Unsat below.
TEST(Z3Backend, WeightedBoundsTightenToTheBruteForceMinimum) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> coin(0, 1), var(0, 9), weight(0, 40);
  for (int i = 0; i < 30; ++i) {
    auto s = makeZ3Backend();
    const std::vector<Lit> x = bools(*s, 10);
    std::vector<std::vector<Lit>> clauses;
    for (int c = 0; c < 8 + i / 3; ++c) {
      std::vector<Lit> cl;
      for (int j = 0; j < 3; ++j) cl.push_back(coin(rng) ? ~x[var(rng)] : x[var(rng)]);
      s->addClause(cl);
      clauses.push_back(cl);
    }
    std::vector<Lit> lits;
    std::vector<int> weights;
    for (int v = 0; v < 10; ++v) {
      lits.push_back(coin(rng) ? ~x[v] : x[v]);
      weights.push_back(weight(rng));
    }
    const long long expected = minWeightedSum(clauses, lits, weights);
    int bound = 0;
    for (int w : weights) bound += w;
    int reached = -1;
    for (int step = 0; step < 500; ++step) {
      const Lit g = s->newBool("bound" + std::to_string(step));
      s->addWeightedAtMost(lits, weights, bound, g);
      const SmtResult r = s->solve({g}, later());
      ASSERT_NE(r, SmtResult::Unknown);
      if (r == SmtResult::Unsat) break;
      int sum = 0;
      for (std::size_t j = 0; j < lits.size(); ++j) sum += s->value(lits[j]) ? weights[j] : 0;
      ASSERT_LE(sum, bound) << "formula " << i;
      reached = sum;
      bound = sum - 1;
    }
    EXPECT_EQ(reached, expected) << "formula " << i;
    // Old guards no longer assumed: the formula itself is untouched by the bounds.
    EXPECT_EQ(s->solve({}, later()), expected >= 0 ? SmtResult::Sat : SmtResult::Unsat);
  }
}

TEST(Z3Backend, WeightedBoundEdgeCases) {
  auto s = makeZ3Backend();
  const Lit a = s->newBool("a"), b = s->newBool("b"), g = s->newBool("g"), h = s->newBool("h");
  s->addClause({a, b});
  s->addWeightedAtMost({a, b}, {3, 5}, 4, g);  // g -> not b
  ASSERT_EQ(s->solve({g}, later()), SmtResult::Sat);
  EXPECT_TRUE(s->value(a));
  EXPECT_FALSE(s->value(b));
  s->addWeightedAtMost({a, b}, {3, 5}, -1, h);  // h -> false
  EXPECT_EQ(s->solve({h}, later()), SmtResult::Unsat);
  EXPECT_EQ(s->solve({g, ~a}, later()), SmtResult::Unsat);
  EXPECT_EQ(s->solve({~a}, later()), SmtResult::Sat);  // unguarded, b alone is fine
  const Lit z = s->newBool("z");
  s->addWeightedAtMost({a, b}, {0, 0}, 0, z);  // zero weights: always holds
  EXPECT_EQ(s->solve({z, ~a}, later()), SmtResult::Sat);
  EXPECT_THROW(s->addWeightedAtMost({a}, {-1}, 3, g), std::invalid_argument);
  EXPECT_THROW(s->addWeightedAtMost({a, b}, {1}, 3, g), std::invalid_argument);
  EXPECT_THROW(s->addWeightedAtMost({a, b}, {2000000000, 2000000000}, 3, g), std::overflow_error);
  EXPECT_THROW(s->addWeightedAtMost({Lit{99, false}}, {1}, 3, g), std::out_of_range);
  const std::string text = s->toSmtLib2({g});
  EXPECT_NE(text.find("(set-logic QF_LIA)"), std::string::npos) << text;
  EXPECT_NE(text.find("(assert (=> b2_g (<= (+ (ite b0_a 3 0) (ite b1_b 5 0)) 4)))"), std::string::npos) << text;
}

// The SMT-LIB2 text of a weighted bound, read by the z3 (and cvc5) binaries, agrees with the API
// at the minimum and one below it.
TEST(Z3Backend, WeightedBoundSmtLib2AgreesWithZ3Binary) {
  if (!commandExists("z3")) GTEST_SKIP() << "no z3 binary on PATH";
  const bool cvc5 = commandExists("cvc5");
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> coin(0, 1), var(0, 9), weight(1, 30);
  for (int i = 0; i < 6; ++i) {
    auto s = makeZ3Backend();
    const std::vector<Lit> x = bools(*s, 10);
    std::vector<std::vector<Lit>> clauses;
    for (int c = 0; c < 10; ++c) {
      std::vector<Lit> cl;
      for (int j = 0; j < 3; ++j) cl.push_back(coin(rng) ? ~x[var(rng)] : x[var(rng)]);
      s->addClause(cl);
      clauses.push_back(cl);
    }
    std::vector<int> weights;
    for (int v = 0; v < 10; ++v) weights.push_back(weight(rng));
    const long long best = minWeightedSum(clauses, x, weights);
    if (best < 0) continue;
    for (long long bound : {best, best - 1}) {
      const Lit g = s->newBool("g");
      s->addWeightedAtMost(x, weights, static_cast<int>(bound), g);
      const SmtResult api = s->solve({g}, later());
      EXPECT_EQ(api, bound >= best ? SmtResult::Sat : SmtResult::Unsat);
      const std::string text = s->toSmtLib2({g});
      EXPECT_EQ(runOn("z3", text, "wz3_" + std::to_string(i)), answer(api)) << text;
      if (cvc5) {
        EXPECT_EQ(runOn("cvc5", text, "wcvc5_" + std::to_string(i)), answer(api)) << text;
      }
    }
  }
}

TEST(Z3Backend, SmtLib2AgreesWithZ3AndCvc5) {
  if (!commandExists("z3")) GTEST_SKIP() << "no z3 binary on PATH";
  const bool cvc5 = commandExists("cvc5");
  std::mt19937 rng(7);
  int sat = 0, unsat = 0;
  for (int i = 0; i < 16; ++i) {
    auto s = makeZ3Backend();
    const RandomFormula f = randomFormula(*s, rng, 4 + i);
    const SmtResult api = s->solve(f.assumptions, later());
    ASSERT_NE(api, SmtResult::Unknown);
    (api == SmtResult::Sat ? sat : unsat)++;
    const std::string text = s->toSmtLib2(f.assumptions);
    EXPECT_EQ(runOn("z3", text, "z3_" + std::to_string(i)), answer(api)) << text;
    if (cvc5) {
      EXPECT_EQ(runOn("cvc5", text, "cvc5_" + std::to_string(i)), answer(api)) << text;
    }
  }
  std::printf("[ info   ] %d sat, %d unsat formulas cross-checked with the z3 binary (cvc5: %s)\n", sat,
              unsat, cvc5 ? "too" : "not installed");
  EXPECT_GT(sat, 0);
  EXPECT_GT(unsat, 0);
}

}  // namespace
}  // namespace weave::encoder
