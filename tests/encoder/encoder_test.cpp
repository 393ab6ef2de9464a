// The encoder against an independent simulator of the discrete semantics (Simulator below, written
// from the contract in discrete_task.h / docs/encoding.md, not from the encoder): every plan the
// encoder returns is replayed, and on random tiny tasks every Sat/Unsat answer is compared with a
// breadth-first search over the simulator's states.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "weave/encoder/encoder.h"

namespace weave::encoder {
namespace {

using Clock = std::chrono::steady_clock;
using Kind = DiscreteStep::Kind;

Clock::time_point later() { return Clock::now() + std::chrono::seconds(120); }

// --- the simulator ----------------------------------------------------------------------------

struct SimState {
  std::vector<int> loc;
  int conf = 0;
  bool operator<(const SimState& o) const { return conf != o.conf ? conf < o.conf : loc < o.loc; }
};

class Simulator {
 public:
  explicit Simulator(DiscreteTask task, std::vector<MotionBlock> blocks = {})
      : task_(std::move(task)), blocks_(std::move(blocks)) {}

  void addBlock(const MotionBlock& b) { blocks_.push_back(b); }
  void addConfigConflict(const ConfigConflict& c) { task_.config_conflicts.push_back(c); }

  SimState initial() const {
    SimState s;
    for (const ObjectDomain& o : task_.objects) s.loc.push_back(o.initial_placement);
    s.conf = task_.start_config;
    return s;
  }

  bool goal(const SimState& s) const {
    for (std::size_t o = 0; o < task_.objects.size(); ++o) {
      const std::vector<int>& g = task_.objects[o].goal_placements;
      if (!g.empty() && std::find(g.begin(), g.end(), s.loc[o]) == g.end()) return false;
    }
    const std::vector<int>& gc = task_.goal_configs;
    return gc.empty() || std::find(gc.begin(), gc.end(), s.conf) != gc.end();
  }

  // The state after `step`, or nullopt with the reason when the step is not allowed in `s`.
  std::optional<SimState> apply(const SimState& s, const DiscreteStep& step, double& cost, std::string& why) const {
    const int n_acc = static_cast<int>(task_.accesses.size());
    SimState next = s;
    switch (step.kind) {
      case Kind::Move: {
        const int o = step.object;
        if (o < 0 || o >= static_cast<int>(task_.objects.size())) return fail(why, "bad object");
        if (step.pick_access < 0 || step.pick_access >= n_acc || step.place_access < 0 || step.place_access >= n_acc)
          return fail(why, "bad access index");
        const Access& a = task_.accesses[step.pick_access];
        const Access& b = task_.accesses[step.place_access];
        if (a.object != o || b.object != o) return fail(why, "access of another object");
        if (a.placement != s.loc[o]) return fail(why, "pick access not at the object's placement");
        if (a.grasp != b.grasp) return fail(why, "grasps differ");
        if (b.placement == s.loc[o]) return fail(why, "place at the current placement");
        if (task_.objects[o].hands > task_.robot_hands) return fail(why, "not enough hands");
        if (transitBlocked(s.conf, a.config, s)) return fail(why, "transit to the pick config blocked");
        if (!robotClear(a.config, s)) return fail(why, "pick config collides");
        if (transferBlocked(a.config, b.config, o, a.grasp, s)) return fail(why, "transfer blocked");
        cost += task_.motionCost(s.conf, a.config) + a.cost + task_.motionCost(a.config, b.config) + b.cost;
        next.loc[o] = b.placement;
        next.conf = b.config;
        break;
      }
      case Kind::Push: {
        if (step.push < 0 || step.push >= static_cast<int>(task_.pushes.size())) return fail(why, "bad push");
        const Push& p = task_.pushes[step.push];
        if (step.object >= 0 && step.object != p.object) return fail(why, "push of another object");
        if (!task_.objects[p.object].clutter) return fail(why, "push of a non-clutter object");
        if (s.loc[p.object] != p.from) return fail(why, "push from elsewhere");
        if (transitBlocked(s.conf, p.config, s)) return fail(why, "transit to the push config blocked");
        if (!robotClear(p.config, s)) return fail(why, "push config collides");
        cost += task_.motionCost(s.conf, p.config) + p.cost;
        next.loc[p.object] = p.to;
        next.conf = p.config;
        break;
      }
      case Kind::Go: {
        if (step.config < 0 || step.config >= task_.num_configs) return fail(why, "bad config");
        if (transitBlocked(s.conf, step.config, s)) return fail(why, "transit blocked");
        cost += task_.motionCost(s.conf, step.config);
        next.conf = step.config;
        break;
      }
      case Kind::Symbolic: return fail(why, "symbolic steps are simulated in multi_robot_test.cpp");
    }
    if (!valid(next, why)) return std::nullopt;
    return next;
  }

  testing::AssertionResult check(const DiscretePlan& plan) const {
    SimState s = initial();
    double cost = 0;
    for (std::size_t i = 0; i < plan.steps.size(); ++i) {
      std::string why;
      const std::optional<SimState> next = apply(s, plan.steps[i], cost, why);
      if (!next) return testing::AssertionFailure() << "step " << i << " (" << describe(plan.steps[i]) << "): " << why;
      s = *next;
    }
    if (!goal(s)) return testing::AssertionFailure() << "the plan does not reach the goal";
    if (std::abs(cost - plan.cost) > 1e-9)
      return testing::AssertionFailure() << "plan cost " << plan.cost << ", simulated " << cost;
    return testing::AssertionSuccess();
  }

  // Every step that might apply somewhere (the simulator filters).
  std::vector<DiscreteStep> allSteps() const {
    std::vector<DiscreteStep> v;
    for (std::size_t a = 0; a < task_.accesses.size(); ++a)
      for (std::size_t b = 0; b < task_.accesses.size(); ++b)
        if (task_.accesses[a].object == task_.accesses[b].object) {
          DiscreteStep st;
          st.kind = Kind::Move;
          st.object = task_.accesses[a].object;
          st.pick_access = static_cast<int>(a);
          st.place_access = static_cast<int>(b);
          v.push_back(st);
        }
    for (std::size_t q = 0; q < task_.pushes.size(); ++q) {
      DiscreteStep st;
      st.kind = Kind::Push;
      st.object = task_.pushes[q].object;
      st.push = static_cast<int>(q);
      v.push_back(st);
    }
    for (int c = 0; c < task_.num_configs; ++c) {
      DiscreteStep st;
      st.kind = Kind::Go;
      st.config = c;
      v.push_back(st);
    }
    return v;
  }

  std::set<SimState> successors(const std::set<SimState>& states) const {
    std::set<SimState> out;
    const std::vector<DiscreteStep> steps = allSteps();
    for (const SimState& s : states)
      for (const DiscreteStep& st : steps) {
        double cost = 0;
        std::string why;
        if (auto n = apply(s, st, cost, why)) out.insert(*n);
      }
    return out;
  }

  // Length of the shortest plan, or -1 if none has at most max_depth steps.
  int shortest(int max_depth) const {
    std::set<SimState> seen{initial()}, frontier{initial()};
    for (int d = 0; d <= max_depth; ++d) {
      for (const SimState& s : frontier)
        if (goal(s)) return d;
      std::set<SimState> next;
      for (const SimState& s : successors(frontier))
        if (seen.insert(s).second) next.insert(s);
      frontier = std::move(next);
    }
    return -1;
  }

  // The least cost of a plan of at most k steps, or -1 if there is none (Bellman-Ford over the
  // states, k rounds, staying put allowed).
  double minCost(int k) const {
    std::map<SimState, double> cur{{initial(), 0.0}};
    const std::vector<DiscreteStep> steps = allSteps();
    for (int d = 0; d < k; ++d) {
      std::map<SimState, double> next = cur;
      for (const auto& [s, c] : cur)
        for (const DiscreteStep& st : steps) {
          double cost = c;
          std::string why;
          if (auto n = apply(s, st, cost, why)) {
            auto it = next.find(*n);
            if (it == next.end() || cost < it->second) next[*n] = cost;
          }
        }
      cur = std::move(next);
    }
    double best = -1;
    for (const auto& [s, c] : cur)
      if (goal(s) && (best < 0 || c < best)) best = c;
    return best;
  }

  // Whether some plan of exactly k steps (no noops) reaches the goal.
  bool exactly(int k) const {
    std::set<SimState> layer{initial()};
    for (int d = 0; d < k; ++d) layer = successors(layer);
    for (const SimState& s : layer)
      if (goal(s)) return true;
    return false;
  }

  static std::string describe(const DiscreteStep& st) {
    std::ostringstream o;
    switch (st.kind) {
      case Kind::Move: o << "move o" << st.object << " a" << st.pick_access << "->a" << st.place_access; break;
      case Kind::Push: o << "push q" << st.push; break;
      case Kind::Go: o << "go c" << st.config; break;
      case Kind::Symbolic: o << "symbolic s" << st.symbolic; break;
    }
    return o.str();
  }

 private:
  static std::nullopt_t fail(std::string& why, const char* what) {
    why = what;
    return std::nullopt;
  }

  bool holds(const Placed& p, const SimState& s) const { return s.loc[p.object] == p.placement; }

  bool robotClear(int c, const SimState& s) const {
    for (const ConfigConflict& cc : task_.config_conflicts)
      if (cc.config == c && holds(cc.placed, s)) return false;
    return true;
  }

  bool valid(const SimState& s, std::string& why) const {
    for (const PlacementConflict& pc : task_.placement_conflicts)
      if (holds(pc.a, s) && holds(pc.b, s)) {
        why = "placement conflict after the step";
        return false;
      }
    if (!robotClear(s.conf, s)) {
      why = "robot collides after the step";
      return false;
    }
    return true;
  }

  bool transitBlocked(int from, int to, const SimState& s) const {
    if (from == to) return false;
    for (const MotionBlock& b : blocks_) {
      if (b.carried_object >= 0 || b.from != from || b.to != to) continue;
      bool all = true;
      for (const Placed& p : b.blockers) all = all && holds(p, s);
      if (all) return true;
    }
    return false;
  }

  bool transferBlocked(int from, int to, int o, int g, const SimState& s) const {
    if (from == to) return false;
    for (const MotionBlock& b : blocks_) {
      if (b.carried_object != o || b.carried_grasp != g || b.from != from || b.to != to) continue;
      bool all = true;
      for (const Placed& p : b.blockers) all = all && p.object != o && holds(p, s);  // o is in the hand
      if (all) return true;
    }
    return false;
  }

  DiscreteTask task_;
  std::vector<MotionBlock> blocks_;
};

// --- task builders ----------------------------------------------------------------------------

struct Builder {
  DiscreteTask t;
  Builder() { t.num_configs = 1; }  // config 0: the start
  int config() { return t.num_configs++; }
  int object(int placements, int initial, std::vector<int> goals, int hands = 1, bool clutter = false) {
    t.objects.push_back({"o" + std::to_string(t.objects.size()), placements, initial, std::move(goals), hands, clutter});
    return static_cast<int>(t.objects.size()) - 1;
  }
  // An access with a configuration of its own.
  int access(int o, int p, int grasp = 0, double cost = 0.0) { return access(o, p, grasp, config(), cost); }
  int access(int o, int p, int grasp, int config, double cost) {
    t.accesses.push_back({o, p, grasp, config, cost});
    return static_cast<int>(t.accesses.size()) - 1;
  }
  // One access (grasp 0) per placement of o.
  std::vector<int> accessEveryPlacement(int o) {
    std::vector<int> v;
    for (int p = 0; p < t.objects[o].num_placements; ++p) v.push_back(access(o, p));
    return v;
  }
  int push(int o, int from, int to) {
    t.pushes.push_back({o, from, to, config(), 0.0});
    return static_cast<int>(t.pushes.size()) - 1;
  }
  void placementConflict(Placed a, Placed b) { t.placement_conflicts.push_back({a, b}); }
  int cfg(int access) const { return t.accesses[access].config; }
};

// --- helpers to drive the encoder -------------------------------------------------------------

// The simulator implements the whole discrete semantics, Go steps to any configuration included.
EncoderOptions fullSemantics() {
  EncoderOptions o;
  o.detours = true;
  return o;
}

struct Session {
  std::unique_ptr<SmtBackend> backend = makeZ3Backend();
  std::unique_ptr<Encoder> enc;
  Session(const DiscreteTask& task, EncoderOptions opt = fullSemantics()) : enc(std::make_unique<Encoder>(task, *backend, opt)) {}
  SolveOutcome solve(int k) { return enc->solve(k, later()); }
};

// Solves horizons lowerBound.. until Sat (at most max_k); returns the first Sat horizon or -1.
int firstSat(Session& r, int max_k, SolveOutcome* out) {
  for (int k = r.enc->lowerBound(); k <= max_k; ++k) {
    SolveOutcome o = r.solve(k);
    if (o.status == SolveStatus::Sat) {
      if (out) *out = o;
      return k;
    }
    EXPECT_EQ(o.status, SolveStatus::Unsat) << "horizon " << k;
  }
  return -1;
}

std::string str(SolveStatus s) {
  return s == SolveStatus::Sat ? "sat" : s == SolveStatus::Unsat ? "unsat" : "timeout";
}

// --- hand-built tasks -------------------------------------------------------------------------

TEST(Encoder, SingleObjectOneStep) {
  Builder b;
  const int cube = b.object(2, 0, {1});
  const std::vector<int> acc = b.accessEveryPlacement(cube);
  b.t.accesses[acc[0]].cost = 0.5;
  b.t.accesses[acc[1]].cost = 0.25;
  b.t.motion_cost.assign(static_cast<std::size_t>(b.t.num_configs * b.t.num_configs), 0.0);
  for (int i = 0; i < b.t.num_configs; ++i)
    for (int j = 0; j < b.t.num_configs; ++j) b.t.motion_cost[static_cast<std::size_t>(i * b.t.num_configs + j)] = i == j ? 0 : 1.0 + i + 2.0 * j;
  Session r(b.t);
  EXPECT_EQ(r.enc->lowerBound(), 1);
  EXPECT_EQ(r.solve(0).status, SolveStatus::Unsat);
  const SolveOutcome o = r.solve(1);
  ASSERT_EQ(o.status, SolveStatus::Sat);
  ASSERT_EQ(o.plan.steps.size(), 1u);
  const DiscreteStep& st = o.plan.steps[0];
  EXPECT_EQ(st.kind, Kind::Move);
  EXPECT_EQ(st.object, cube);
  EXPECT_EQ(st.pick_access, acc[0]);
  EXPECT_EQ(st.place_access, acc[1]);
  // 0 -> c1: 1 + 0 + 2; pick 0.5; c1 -> c2: 1 + 1 + 4; place 0.25.
  EXPECT_DOUBLE_EQ(o.plan.cost, 3.0 + 0.5 + 6.0 + 0.25);
  EXPECT_TRUE(Simulator(b.t).check(o.plan));
  // A longer horizon: any valid plan of at most 3 steps (noops are left out of it).
  const SolveOutcome o3 = r.solve(3);
  ASSERT_EQ(o3.status, SolveStatus::Sat);
  EXPECT_LE(o3.plan.steps.size(), 3u);
  EXPECT_TRUE(Simulator(b.t).check(o3.plan));
  EXPECT_EQ(r.enc->stats().solver_calls, 3);
  EXPECT_EQ(r.enc->stats().horizon, 3);
  EXPECT_GT(r.enc->stats().variables, 0);
}

TEST(Encoder, OrderMattersWhenAPlacementConflictsWithAGoal) {
  // B (index 0) must reach b1, which overlaps A's initial placement a0: A (index 1) moves first.
  Builder b;
  const int B = b.object(2, 0, {1});
  const int A = b.object(2, 0, {1});
  b.accessEveryPlacement(B);
  b.accessEveryPlacement(A);
  b.placementConflict({A, 0}, {B, 1});
  for (bool counting : {true, false}) {
    EncoderOptions opt = fullSemantics();
    opt.counting_bounds = counting;
    Session r(b.t, opt);
    EXPECT_EQ(r.enc->lowerBound(), 2);
    SolveOutcome o;
    ASSERT_EQ(firstSat(r, 4, &o), 2) << counting;
    ASSERT_EQ(o.plan.steps.size(), 2u);
    EXPECT_EQ(o.plan.steps[0].object, A);
    EXPECT_EQ(o.plan.steps[1].object, B);
    EXPECT_TRUE(Simulator(b.t).check(o.plan));
  }
}

TEST(Encoder, TwoHandedObjectNeedsTwoHands) {
  Builder b;
  const int box = b.object(3, 0, {2}, /*hands=*/2);
  b.accessEveryPlacement(box);
  b.t.robot_hands = 1;
  Session r(b.t);
  for (int k = 0; k <= 4; ++k) EXPECT_EQ(r.solve(k).status, SolveStatus::Unsat) << k;
  b.t.robot_hands = 2;
  Session r2(b.t);
  SolveOutcome o;
  EXPECT_EQ(firstSat(r2, 4, &o), 1);
  EXPECT_TRUE(Simulator(b.t).check(o.plan));
}

TEST(Encoder, NonMonotonicMoveAwayAndBack) {
  // A sits at its goal a0, but the robot picking B collides with A there: A goes to a1 and back.
  Builder b;
  const int A = b.object(2, 0, {0});
  const int B = b.object(2, 0, {1});
  b.accessEveryPlacement(A);
  const std::vector<int> bacc = b.accessEveryPlacement(B);
  b.t.config_conflicts.push_back({b.cfg(bacc[0]), {A, 0}});
  Session r(b.t);
  EXPECT_EQ(r.enc->lowerBound(), 1);
  SolveOutcome o;
  ASSERT_EQ(firstSat(r, 5, &o), 3);
  ASSERT_EQ(o.plan.steps.size(), 3u);
  EXPECT_EQ(o.plan.steps[0].object, A);
  EXPECT_EQ(o.plan.steps[1].object, B);
  EXPECT_EQ(o.plan.steps[2].object, A);
  EXPECT_TRUE(Simulator(b.t).check(o.plan));
  EXPECT_EQ(Simulator(b.t).shortest(5), 3);
}

// Objects on shared slots (placement p = slot p, one object per slot), each to go to the slot
// of the next one: a cycle that needs one extra move through the spare slot. The counting bounds
// see the cycle (lowerBound = objects + 1); without them the solver proves the short horizons
// unsat by search.
TEST(Encoder, RotationThroughASpareSlot) {
  for (int n : {2, 3}) {
    Builder b;
    const int slots = n + 1;
    for (int o = 0; o < n; ++o) {
      b.object(slots, o, {(o + 1) % n});
      b.accessEveryPlacement(o);
    }
    for (int x = 0; x < n; ++x)
      for (int y = x + 1; y < n; ++y)
        for (int p = 0; p < slots; ++p) b.placementConflict({x, p}, {y, p});
    EXPECT_EQ(Simulator(b.t).shortest(n + 2), n + 1);
    for (bool counting : {true, false}) {
      EncoderOptions opt = fullSemantics();
      opt.counting_bounds = counting;
      Session r(b.t, opt);
      EXPECT_EQ(r.enc->lowerBound(), n + 1) << n;
      for (int k = 0; k <= n; ++k) EXPECT_EQ(r.solve(k).status, SolveStatus::Unsat) << n << " " << k << " " << counting;
      const SolveOutcome o = r.solve(n + 1);
      ASSERT_EQ(o.status, SolveStatus::Sat) << n << " " << counting;
      EXPECT_EQ(o.plan.steps.size(), static_cast<std::size_t>(n + 1));
      EXPECT_TRUE(Simulator(b.t).check(o.plan));
    }
  }
}

// Clutter sitting on the only goal spot of another object must act although it has no goal.
TEST(Encoder, ObjectOnAnotherObjectsGoalMustMove) {
  Builder b;
  const int X = b.object(2, 0, {1});
  const int C = b.object(2, 0, {}, 1, /*clutter=*/true);
  b.accessEveryPlacement(X);
  b.push(C, 0, 1);
  b.placementConflict({X, 1}, {C, 0});
  for (bool counting : {true, false}) {
    EncoderOptions opt = fullSemantics();
    opt.counting_bounds = counting;
    Session r(b.t, opt);
    EXPECT_EQ(r.enc->lowerBound(), 2);
    EXPECT_EQ(r.solve(1).status, SolveStatus::Unsat);
    const SolveOutcome o = r.solve(2);
    ASSERT_EQ(o.status, SolveStatus::Sat);
    ASSERT_EQ(o.plan.steps.size(), 2u);
    EXPECT_EQ(o.plan.steps[0].kind, Kind::Push);
    EXPECT_TRUE(Simulator(b.t).check(o.plan));
  }
}

TEST(Encoder, PushClutterOutOfTheWay) {
  // Clutter C at c0 blocks every transit to X's pick config; pushing C to c1 clears it.
  Builder b;
  const int X = b.object(2, 0, {1});
  const int C = b.object(2, 0, {}, 1, /*clutter=*/true);
  const std::vector<int> xacc = b.accessEveryPlacement(X);
  const int q = b.push(C, 0, 1);
  Session r(b.t);
  {
    SolveOutcome o;
    EXPECT_EQ(firstSat(r, 3, &o), 1);  // before learning anything
  }
  Simulator sim(b.t);
  for (int from = 0; from < b.t.num_configs; ++from) {
    const MotionBlock blk{from, b.cfg(xacc[0]), -1, -1, {{C, 0}}, {}, {}};
    r.enc->addMotionBlock(blk);
    sim.addBlock(blk);
  }
  EXPECT_EQ(r.enc->stats().learned_constraints, b.t.num_configs);
  EXPECT_EQ(r.solve(1).status, SolveStatus::Unsat);
  const SolveOutcome o = r.solve(2);
  ASSERT_EQ(o.status, SolveStatus::Sat);
  ASSERT_EQ(o.plan.steps.size(), 2u);
  EXPECT_EQ(o.plan.steps[0].kind, Kind::Push);
  EXPECT_EQ(o.plan.steps[0].push, q);
  EXPECT_EQ(o.plan.steps[0].object, C);
  EXPECT_EQ(o.plan.steps[1].kind, Kind::Move);
  EXPECT_TRUE(sim.check(o.plan));
  // A non-clutter object cannot be pushed.
  b.t.objects[C].clutter = false;
  Session r2(b.t);
  for (int from = 0; from < b.t.num_configs; ++from) r2.enc->addMotionBlock({from, b.cfg(xacc[0]), -1, -1, {{C, 0}}, {}, {}});
  for (int k = 0; k <= 3; ++k) EXPECT_EQ(r2.solve(k).status, SolveStatus::Unsat) << k;
}

TEST(Encoder, LearnedBlocksCutPlansIncrementally) {
  // X goes x0 -> x1 (goal) with grasp 0 or 1; x2 is an intermediate placement.
  Builder b;
  const int X = b.object(3, 0, {1});
  std::map<std::pair<int, int>, int> acc;  // (placement, grasp) -> access
  for (int p = 0; p < 3; ++p)
    for (int g = 0; g < 2; ++g) acc[{p, g}] = b.access(X, p, g);
  Session r(b.t);
  Simulator sim(b.t);
  std::set<int> grasps_used;
  for (int round = 0; round < 2; ++round) {
    const SolveOutcome o = r.solve(1);
    ASSERT_EQ(o.status, SolveStatus::Sat) << round;
    ASSERT_TRUE(sim.check(o.plan));
    const Access& pick = b.t.accesses[o.plan.steps[0].pick_access];
    const Access& place = b.t.accesses[o.plan.steps[0].place_access];
    EXPECT_TRUE(grasps_used.insert(pick.grasp).second) << "the cut plan came back";
    // The transfer is impossible whatever the other objects do.
    const MotionBlock blk{pick.config, place.config, X, pick.grasp, {}, {}, {}};
    r.enc->addMotionBlock(blk);
    sim.addBlock(blk);
    EXPECT_FALSE(sim.check(o.plan));
  }
  EXPECT_EQ(r.solve(1).status, SolveStatus::Unsat);
  const SolveOutcome o2 = r.solve(2);
  ASSERT_EQ(o2.status, SolveStatus::Sat);
  EXPECT_EQ(o2.plan.steps.size(), 2u);
  EXPECT_TRUE(sim.check(o2.plan));
  // Cut this one too (the empty-handed transit from the start to its first pick while X sits at
  // x0): the next plan at horizon 2 must find another way, then horizon 3 still works.
  const Access& first_pick = b.t.accesses[o2.plan.steps[0].pick_access];
  const MotionBlock blk{0, first_pick.config, -1, -1, {{X, 0}}, {}, {}};
  r.enc->addMotionBlock(blk);
  sim.addBlock(blk);
  EXPECT_FALSE(sim.check(o2.plan));
  const SolveOutcome o3 = r.solve(2);
  ASSERT_EQ(o3.status, SolveStatus::Sat);
  EXPECT_TRUE(sim.check(o3.plan));
  const SolveOutcome o4 = r.solve(3);
  ASSERT_EQ(o4.status, SolveStatus::Sat);
  EXPECT_TRUE(sim.check(o4.plan));
  EXPECT_EQ(r.enc->stats().learned_constraints, 3);
}

TEST(Encoder, BlocksAddedEarlyApplyToStepsEncodedLater) {
  // X and Y each move once; the transits from X's place config to Y's pick config and from Y's
  // place config to X's pick config are blocked outright, so the second pick needs a detour
  // (a Go to some other configuration first): horizon 3, not 2.
  for (int encoded_first : {0, 1}) {
    Builder b;
    const int X = b.object(2, 0, {1});
    const int Y = b.object(2, 0, {1});
    const std::vector<int> xa = b.accessEveryPlacement(X);
    const std::vector<int> ya = b.accessEveryPlacement(Y);
    Session r(b.t);
    Simulator sim(b.t);
    for (int k = 0; k <= encoded_first; ++k) r.solve(k);  // only steps up to encoded_first exist
    EXPECT_EQ(r.enc->stats().horizon, encoded_first);
    for (const MotionBlock& blk : {MotionBlock{b.cfg(xa[1]), b.cfg(ya[0]), -1, -1, {}, {}, {}},
                                   MotionBlock{b.cfg(ya[1]), b.cfg(xa[0]), -1, -1, {}, {}, {}}}) {
      r.enc->addMotionBlock(blk);
      sim.addBlock(blk);
    }
    EXPECT_EQ(r.solve(2).status, SolveStatus::Unsat) << encoded_first;
    const SolveOutcome o = r.solve(3);
    ASSERT_EQ(o.status, SolveStatus::Sat);
    ASSERT_EQ(o.plan.steps.size(), 3u);
    EXPECT_EQ(o.plan.steps[1].kind, Kind::Go);
    EXPECT_TRUE(sim.check(o.plan));
    EXPECT_EQ(sim.shortest(4), 3);
  }
}

TEST(Encoder, LearnedConfigConflict) {
  // Same as NonMonotonicMoveAwayAndBack, but the collision is learned after a first plan.
  Builder b;
  const int A = b.object(2, 0, {0});
  const int B = b.object(2, 0, {1});
  b.accessEveryPlacement(A);
  const std::vector<int> bacc = b.accessEveryPlacement(B);
  Session r(b.t);
  Simulator sim(b.t);
  SolveOutcome o;
  ASSERT_EQ(firstSat(r, 3, &o), 1);
  const ConfigConflict cc{b.cfg(bacc[0]), {A, 0}};
  r.enc->addConfigConflict(cc);
  sim.addConfigConflict(cc);
  EXPECT_FALSE(sim.check(o.plan));
  EXPECT_EQ(r.solve(1).status, SolveStatus::Unsat);
  EXPECT_EQ(r.solve(2).status, SolveStatus::Unsat);
  o = r.solve(3);
  ASSERT_EQ(o.status, SolveStatus::Sat);
  EXPECT_TRUE(sim.check(o.plan));
  EXPECT_EQ(r.enc->stats().learned_constraints, 1);
}

TEST(Encoder, TransferBlockNamingTheCarriedObjectNeverApplies) {
  Builder b;
  const int X = b.object(2, 0, {1});
  const std::vector<int> xa = b.accessEveryPlacement(X);
  Session r(b.t);
  r.enc->addMotionBlock({b.cfg(xa[0]), b.cfg(xa[1]), X, 0, {{X, 0}}, {}, {}});
  const SolveOutcome o = r.solve(1);
  ASSERT_EQ(o.status, SolveStatus::Sat);
  r.enc->addMotionBlock({b.cfg(xa[0]), b.cfg(xa[1]), X, 0, {}, {}, {}});  // this one does
  EXPECT_EQ(r.solve(1).status, SolveStatus::Unsat);
  EXPECT_EQ(r.solve(3).status, SolveStatus::Unsat);
}

TEST(Encoder, RobotGoalWithGo) {
  Builder b;
  const int target = b.config();
  b.config();
  b.t.goal_configs = {target};
  {
    Session r(b.t);
    EXPECT_EQ(r.enc->lowerBound(), 1);
    EXPECT_EQ(r.solve(0).status, SolveStatus::Unsat);
    const SolveOutcome o = r.solve(1);
    ASSERT_EQ(o.status, SolveStatus::Sat);
    ASSERT_EQ(o.plan.steps.size(), 1u);
    EXPECT_EQ(o.plan.steps[0].kind, Kind::Go);
    EXPECT_EQ(o.plan.steps[0].config, target);
    EXPECT_TRUE(Simulator(b.t).check(o.plan));
    // The direct transit blocked: a waypoint.
    const MotionBlock blk{0, target, -1, -1, {}, {}, {}};
    r.enc->addMotionBlock(blk);
    EXPECT_EQ(r.solve(1).status, SolveStatus::Unsat);
    const SolveOutcome o2 = r.solve(2);
    ASSERT_EQ(o2.status, SolveStatus::Sat);
    EXPECT_EQ(o2.plan.steps.size(), 2u);
    EXPECT_TRUE(Simulator(b.t, {blk}).check(o2.plan));
  }
  // With an object to move as well: the move ends elsewhere, then Go.
  const int X = b.object(2, 0, {1});
  b.accessEveryPlacement(X);
  Session r(b.t);
  EXPECT_EQ(r.enc->lowerBound(), 1);
  SolveOutcome o;
  ASSERT_EQ(firstSat(r, 4, &o), 2);
  EXPECT_EQ(o.plan.steps[1].kind, Kind::Go);
  EXPECT_TRUE(Simulator(b.t).check(o.plan));
  // Starting at the goal config with nothing to do: horizon 0, empty plan.
  b.t.objects.clear();
  b.t.accesses.clear();
  b.t.start_config = target;
  Session r0(b.t);
  EXPECT_EQ(r0.enc->lowerBound(), 0);
  const SolveOutcome o0 = r0.solve(0);
  ASSERT_EQ(o0.status, SolveStatus::Sat);
  EXPECT_TRUE(o0.plan.steps.empty());
}

TEST(Encoder, NoNoopsMeansExactlyKSteps) {
  // Without noops a horizon-2 plan for a one-move task needs a second (Go) step.
  Builder b;
  const int X = b.object(2, 0, {1});
  b.accessEveryPlacement(X);
  EncoderOptions opt = fullSemantics();
  opt.allow_noop = false;
  Session r(b.t, opt);
  for (int k = 1; k <= 3; ++k) {
    const SolveOutcome o = r.solve(k);
    ASSERT_EQ(o.status, SolveStatus::Sat) << k;
    EXPECT_EQ(o.plan.steps.size(), static_cast<std::size_t>(k));
    EXPECT_TRUE(Simulator(b.t).check(o.plan));
  }
  // A robot with a single configuration pads with Go to where it already is.
  DiscreteTask still;
  still.num_configs = 1;
  still.goal_configs = {0};
  Session r2(still, opt);
  for (int k = 0; k <= 2; ++k) {
    const SolveOutcome o = r2.solve(k);
    ASSERT_EQ(o.status, SolveStatus::Sat) << k;
    EXPECT_EQ(o.plan.steps.size(), static_cast<std::size_t>(k));
    EXPECT_TRUE(Simulator(still).check(o.plan));
  }
}

TEST(Encoder, DeadlineInThePastTimesOut) {
  Builder b;
  const int X = b.object(2, 0, {1});
  b.accessEveryPlacement(X);
  Session r(b.t);
  const SolveOutcome o = r.enc->solve(1, Clock::now() - std::chrono::seconds(1));
  EXPECT_EQ(o.status, SolveStatus::Timeout);
  EXPECT_EQ(r.solve(1).status, SolveStatus::Sat);
  EXPECT_EQ(r.enc->stats().solver_calls, 2);
}

TEST(Encoder, InvalidTasksAndConstraintsThrow) {
  Builder b;
  const int X = b.object(2, 0, {1});
  b.accessEveryPlacement(X);
  auto backend = makeZ3Backend();
  {
    DiscreteTask t = b.t;
    t.objects[0].goal_placements = {2};
    EXPECT_THROW(Encoder(t, *backend), std::invalid_argument);
  }
  {
    DiscreteTask t = b.t;
    t.accesses.push_back({0, 0, 0, 99, 0.0});
    EXPECT_THROW(Encoder(t, *backend), std::invalid_argument);
  }
  {
    DiscreteTask t = b.t;
    t.motion_cost = {1.0};
    EXPECT_THROW(Encoder(t, *backend), std::invalid_argument);
  }
  Encoder enc(b.t, *backend);
  EXPECT_THROW(enc.addMotionBlock({0, 1, -1, -1, {{0, 5}}, {}, {}}), std::invalid_argument);
  EXPECT_THROW(enc.addConfigConflict({7, {0, 0}}), std::invalid_argument);
  EXPECT_THROW(enc.solve(-1, later()), std::invalid_argument);
}

TEST(Encoder, SmtLib2OfTheEncodingAgreesWithZ3Binary) {
  if (std::system("command -v z3 >/dev/null 2>&1") != 0) GTEST_SKIP() << "no z3 binary on PATH";
  // The non-monotonic task: unsat at horizon 2, sat at 3.
  Builder b;
  const int A = b.object(2, 0, {0});
  const int B = b.object(2, 0, {1});
  b.accessEveryPlacement(A);
  const std::vector<int> bacc = b.accessEveryPlacement(B);
  b.t.config_conflicts.push_back({b.cfg(bacc[0]), {A, 0}});
  Session r(b.t);
  for (int k : {2, 3}) {
    const std::string text = r.enc->toSmtLib2(k);
    const std::string path = testing::TempDir() + "weave_encoding_" + std::to_string(k) + ".smt2";
    std::ofstream(path) << text;
    FILE* p = popen(("z3 " + path).c_str(), "r");
    ASSERT_NE(p, nullptr);
    char buf[64] = {0};
    ASSERT_NE(fgets(buf, sizeof buf, p), nullptr);
    pclose(p);
    const SolveOutcome o = r.solve(k);
    EXPECT_EQ(std::string(buf), str(o.status) + "\n") << "horizon " << k;
  }
}

// --- random tasks against brute force ---------------------------------------------------------

// A random tiny task: 1-3 objects with 2-3 placements, 1-2 grasps, shared and private access
// configs, clutter with pushes, conflicts, robot goals, motion blocks (returned apart: they are
// learned constraints).
DiscreteTask randomTask(std::mt19937& rng, std::vector<MotionBlock>& blocks) {
  auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  auto chance = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  Builder b;
  b.t.robot_hands = chance(0.9) ? 2 : 1;
  const int n_obj = chance(0.2) ? 1 : uni(2, 3);
  if (chance(0.5)) {
    // Slots shared by all objects (placement p = slot p, one object per slot), one spare slot,
    // goals a random permutation of the initial slots: cycles need a detour through the spare.
    const int slots = n_obj + 1;
    std::vector<int> perm(static_cast<std::size_t>(n_obj));
    for (int o = 0; o < n_obj; ++o) perm[o] = o;
    std::shuffle(perm.begin(), perm.end(), rng);
    for (int o = 0; o < n_obj; ++o) {
      std::vector<int> goals;
      if (chance(0.85)) goals.push_back(perm[o]);
      b.object(slots, o, goals, chance(0.05) ? 2 : 1, chance(0.2));
    }
    for (int x = 0; x < n_obj; ++x)
      for (int y = x + 1; y < n_obj; ++y)
        for (int p = 0; p < slots; ++p) b.placementConflict({x, p}, {y, p});
  } else {
    for (int o = 0; o < n_obj; ++o) {
      const int np = chance(0.7) ? 3 : 2;
      const int initial = uni(0, np - 1);
      std::vector<int> goals;
      if (chance(0.8)) {  // mostly away from the initial placement
        goals.push_back(chance(0.8) ? (initial + uni(1, np - 1)) % np : initial);
        if (chance(0.2)) goals.push_back(uni(0, np - 1));
      }
      b.object(np, initial, goals, chance(0.1) ? 2 : 1, chance(0.3));
    }
  }
  for (int o = 0; o < n_obj; ++o) {
    const int grasps = uni(1, 2);
    for (int p = 0; p < b.t.objects[o].num_placements; ++p)
      for (int g = 0; g < grasps; ++g) {
        if (!chance(0.9)) continue;
        if (b.t.num_configs > 1 && chance(0.3))
          b.access(o, p, g, uni(0, b.t.num_configs - 1), uni(0, 3) * 0.5);
        else
          b.access(o, p, g, uni(0, 3) * 0.5);
      }
    if (b.t.objects[o].clutter || chance(0.2))  // pushes of non-clutter objects must be ignored
      for (int i = uni(0, 2); i > 0; --i) {
        const int np = b.t.objects[o].num_placements;
        if (chance(0.5)) b.t.pushes.push_back({o, uni(0, np - 1), uni(0, np - 1), uni(0, b.t.num_configs - 1), 0.5});
        else b.push(o, uni(0, np - 1), uni(0, np - 1));
      }
  }
  b.config();  // a configuration nothing refers to
  const int nc = b.t.num_configs;
  auto randomPlaced = [&] {
    const int o = uni(0, n_obj - 1);
    return Placed{o, uni(0, b.t.objects[o].num_placements - 1)};
  };
  auto initially = [&](const Placed& p) { return b.t.objects[p.object].initial_placement == p.placement; };
  for (int i = uni(0, 4); i > 0 && n_obj > 1; --i) {
    const Placed x = randomPlaced(), y = randomPlaced();
    if (x.object != y.object && !(initially(x) && initially(y))) b.placementConflict(x, y);
  }
  for (int i = uni(0, 3); i > 0; --i) {
    const ConfigConflict cc{uni(0, nc - 1), randomPlaced()};
    if (!(cc.config == b.t.start_config && initially(cc.placed))) b.t.config_conflicts.push_back(cc);
  }
  if (chance(0.25)) {
    b.t.goal_configs.push_back(uni(0, nc - 1));
    if (chance(0.5)) b.t.goal_configs.push_back(uni(0, nc - 1));
  }
  b.t.motion_cost.resize(static_cast<std::size_t>(nc * nc));
  for (double& c : b.t.motion_cost) c = uni(0, 4);
  blocks.clear();
  for (int i = uni(0, 6); i > 0; --i) {
    MotionBlock blk;
    blk.from = uni(0, nc - 1);
    blk.to = uni(0, nc - 1);
    if (chance(0.4)) {
      blk.carried_object = uni(0, n_obj - 1);
      blk.carried_grasp = uni(0, 1);
    }
    for (int j = chance(0.15) ? 0 : uni(1, 2); j > 0; --j) blk.blockers.push_back(randomPlaced());
    blocks.push_back(blk);
  }
  return b.t;
}

TEST(Encoder, RandomTasksAgreeWithBreadthFirstSearch) {
  // Counting bounds on and off must give the same answer at every horizon, and that answer must
  // be BFS's: Sat at k iff the shortest plan has at most k steps. Half the motion blocks are
  // added before anything is encoded, the other half after horizon 2, and then every horizon is
  // solved again.
  const int kMaxHorizon = 6, kTasks = 60;
  std::mt19937 rng(20240611);
  int sat = 0, unsat = 0;
  std::map<int, int> shortest_count;
  for (int task_i = 0; task_i < kTasks; ++task_i) {
    std::vector<MotionBlock> blocks;
    const DiscreteTask task = randomTask(rng, blocks);
    const std::size_t half = blocks.size() / 2;
    Simulator sim(task, std::vector<MotionBlock>(blocks.begin(), blocks.begin() + static_cast<long>(half)));
    Simulator full(task, blocks);
    const int shortest_early = sim.shortest(kMaxHorizon);
    const int shortest = full.shortest(kMaxHorizon);
    ++shortest_count[shortest];
    Session on(task), off(task, EncoderOptions{false, true, true});
    for (std::size_t i = 0; i < half; ++i) {
      on.enc->addMotionBlock(blocks[i]);
      off.enc->addMotionBlock(blocks[i]);
    }
    auto check = [&](int k, const Simulator& s, int expected_shortest, const char* phase) {
      const SolveOutcome a = on.solve(k), b = off.solve(k);
      const bool expect_sat = expected_shortest >= 0 && expected_shortest <= k;
      EXPECT_EQ(a.status, expect_sat ? SolveStatus::Sat : SolveStatus::Unsat)
          << "task " << task_i << " horizon " << k << " (" << phase << ", counting bounds on)";
      EXPECT_EQ(b.status, a.status) << "task " << task_i << " horizon " << k << " (" << phase << ", off vs on)";
      for (const SolveOutcome* o : {&a, &b})
        if (o->status == SolveStatus::Sat) {
          EXPECT_TRUE(s.check(o->plan)) << "task " << task_i << " horizon " << k << " (" << phase << ")";
          EXPECT_LE(o->plan.steps.size(), static_cast<std::size_t>(k));
        }
      (a.status == SolveStatus::Sat ? sat : unsat)++;
    };
    for (int k = 0; k <= 2; ++k) check(k, sim, shortest_early, "early blocks");
    for (std::size_t i = half; i < blocks.size(); ++i) {
      on.enc->addMotionBlock(blocks[i]);
      off.enc->addMotionBlock(blocks[i]);
    }
    for (int k = 0; k <= kMaxHorizon; ++k) check(k, full, shortest, "all blocks");
  }
  std::printf("[ info   ] %d sat, %d unsat answers; shortest plans (steps: tasks):", sat, unsat);
  for (const auto& [len, n] : shortest_count) std::printf(" %d: %d", len, n);
  std::printf(" (-1: none within %d)\n", kMaxHorizon);
  EXPECT_GT(sat, 0);
  EXPECT_GT(unsat, 0);
}

// Tightening the cost bound at a horizon until Unsat ends at the cheapest plan of that many
// steps, as Bellman-Ford over the simulator's states finds it. Every plan on the way is valid,
// strictly cheaper than the one before, and within its bound. Motion costs are Manhattan
// distances between grid points (a metric: a Go detour never pays, so the gated detours of the
// encoder lose no cheaper plan) and access and push costs multiples of 0.5 (exact at the
// resolution).
TEST(Encoder, CostBoundsReachTheCheapestPlanOfEachHorizon) {
  const int kMaxHorizon = 4, kTasks = 40;
  std::mt19937 rng(20261214);
  int improved = 0, optimal = 0;
  for (int task_i = 0; task_i < kTasks; ++task_i) {
    std::vector<MotionBlock> blocks;
    DiscreteTask task = randomTask(rng, blocks);
    const int nc = task.num_configs;
    std::vector<std::pair<int, int>> at;
    for (int c = 0; c < nc; ++c)
      at.push_back({std::uniform_int_distribution<int>(0, 4)(rng), std::uniform_int_distribution<int>(0, 4)(rng)});
    for (int i = 0; i < nc; ++i)
      for (int j = 0; j < nc; ++j)
        task.motion_cost[static_cast<std::size_t>(i * nc + j)] =
            std::abs(at[i].first - at[j].first) + std::abs(at[i].second - at[j].second);
    const Simulator sim(task, blocks);
    Session r(task);
    for (const MotionBlock& b : blocks) r.enc->addMotionBlock(b);
    for (int k = 0; k <= kMaxHorizon; ++k) {
      const double expected = sim.minCost(k);
      SolveOutcome o = r.solve(k);
      ASSERT_EQ(o.status == SolveStatus::Sat, expected >= 0) << "task " << task_i << " horizon " << k;
      if (o.status != SolveStatus::Sat) continue;
      if (r.enc->stats().cost_bounds == 0) {
        EXPECT_EQ(r.enc->stats().cost_literals, 0);  // none before a bound
      }
      double last = o.plan.cost;
      for (int round = 0;; ++round) {
        ASSERT_LT(round, 100) << "task " << task_i << ": the bound does not tighten";
        ASSERT_TRUE(sim.check(o.plan)) << "task " << task_i << " horizon " << k << " round " << round;
        EXPECT_NEAR(static_cast<double>(o.scaled_cost) * kCostResolution, o.plan.cost, 1e-9);
        const std::int64_t bound = o.scaled_cost;
        const SolveOutcome next = r.enc->solveWithCostBelow(k, bound, later());
        ASSERT_NE(next.status, SolveStatus::Timeout);
        if (next.status == SolveStatus::Unsat) break;
        EXPECT_LT(next.scaled_cost, bound) << "task " << task_i << " horizon " << k;
        EXPECT_LT(next.plan.cost, last);
        last = next.plan.cost;
        o = next;
        ++improved;
      }
      EXPECT_NEAR(last, expected, 1e-9) << "task " << task_i << " horizon " << k;
      ++optimal;
      // The bounds hold only under their own assumptions: the plain solve still finds a plan.
      EXPECT_EQ(r.solve(k).status, SolveStatus::Sat);
    }
  }
  std::printf("[ info   ] %d horizons proven cost-optimal, %d improvements on the way\n", optimal, improved);
  EXPECT_GT(optimal, 20);
  EXPECT_GT(improved, 5);
}

// Cost literals exist only once a bound is asked for; a bound of 0 (nothing is cheaper) and a
// bound below a plan with zero cost steps are Unsat; negative costs are refused then.
TEST(Encoder, CostBoundsAreOptInAndCheckTheirInput) {
  Builder b;
  const int o = b.object(3, 0, {2});
  const int a0 = b.access(o, 0, 0, 1.0), a1 = b.access(o, 1, 0, 0.25), a2 = b.access(o, 2, 0, 2.0);
  (void)a0;
  (void)a1;
  (void)a2;
  b.t.motion_cost.assign(static_cast<std::size_t>(b.t.num_configs * b.t.num_configs), 0.5);
  for (int c = 0; c < b.t.num_configs; ++c) b.t.motion_cost[static_cast<std::size_t>(c * b.t.num_configs + c)] = 0;
  Session r(b.t);
  const SolveOutcome first = r.solve(1);
  ASSERT_EQ(first.status, SolveStatus::Sat);
  EXPECT_EQ(r.enc->stats().cost_literals, 0);
  // 0 -> a0 (0.5) pick (1.0), transfer (0.5), place (2.0).
  EXPECT_DOUBLE_EQ(first.plan.cost, 4.0);
  const std::int64_t four = scaledCost(4.0);
  EXPECT_EQ(first.scaled_cost, four);
  EXPECT_EQ(r.enc->solveWithCostBelow(1, four, later()).status, SolveStatus::Unsat);
  EXPECT_GT(r.enc->stats().cost_literals, 0);
  EXPECT_EQ(r.enc->solveWithCostBelow(1, four + 1, later()).status, SolveStatus::Sat);
  EXPECT_EQ(r.enc->solveWithCostBelow(1, 0, later()).status, SolveStatus::Unsat);
  // Two steps via placement 1 cost more (0.5 + 1 + 0.5 + 0.25, then 0.25 + 0.5 + 2 = 5.0).
  const SolveOutcome two = r.enc->solveWithCostBelow(2, four + 1, later());
  ASSERT_EQ(two.status, SolveStatus::Sat);
  EXPECT_EQ(two.plan.steps.size(), 1u);
  EXPECT_EQ(r.enc->stats().cost_bounds, 4);
  EXPECT_EQ(scaledCost(0.4 * kCostResolution), 0);
  EXPECT_EQ(scaledCost(0.6 * kCostResolution), 1);
  EXPECT_EQ(scaledCost(2.5), static_cast<std::int64_t>(std::llround(2.5 / kCostResolution)));
  EXPECT_THROW(scaledCost(-1.0), std::invalid_argument);

  DiscreteTask bad = b.t;
  bad.accesses[1].cost = -0.5;
  Session rb(bad);
  EXPECT_EQ(rb.solve(1).status, SolveStatus::Sat);  // the default path does not look at costs
  EXPECT_THROW(rb.enc->solveWithCostBelow(1, scaledCost(10.0), later()), std::invalid_argument);
  bad = b.t;
  bad.motion_cost[1] = std::nan("");
  Session rn(bad);
  EXPECT_THROW(rn.enc->solveWithCostBelow(1, scaledCost(10.0), later()), std::invalid_argument);
}

TEST(Encoder, RandomTasksWithoutNoopsAgreeWithExactLengthSearch) {
  std::mt19937 rng(77);
  for (int task_i = 0; task_i < 20; ++task_i) {
    std::vector<MotionBlock> blocks;
    const DiscreteTask task = randomTask(rng, blocks);
    const Simulator sim(task, blocks);
    for (bool counting : {true, false}) {
      Session r(task, EncoderOptions{counting, /*allow_noop=*/false, /*detours=*/true});
      for (const MotionBlock& blk : blocks) r.enc->addMotionBlock(blk);
      for (int k = 0; k <= 4; ++k) {
        const SolveOutcome o = r.solve(k);
        EXPECT_EQ(o.status == SolveStatus::Sat, sim.exactly(k))
            << "task " << task_i << " horizon " << k << " counting " << counting;
        if (o.status == SolveStatus::Sat) {
          EXPECT_EQ(o.plan.steps.size(), static_cast<std::size_t>(k));
          EXPECT_TRUE(sim.check(o.plan)) << "task " << task_i << " horizon " << k;
        }
      }
    }
  }
}

}  // namespace
}  // namespace weave::encoder

namespace weave::encoder {
namespace {

// --- timing on a synthetic tidy-up abstraction (disabled: run by hand) ------------------------
//
//   encoder_tests --gtest_also_run_disabled_tests --gtest_filter='*SyntheticTiming*'
//
// N objects, 7 placements each on shared slots (initial, goal, 5 of N spare slots; two objects on
// one slot conflict), 2 access configurations per placement, N/3 ordering constraints (picking
// o at its initial placement collides with o' at its own), and `cycles` pairs of objects that
// swap places (each needs one extra move through a spare slot).
DiscreteTask syntheticTask(int n, int cycles, unsigned seed) {
  std::mt19937 rng(seed);
  Builder b;
  std::vector<int> goal_slot(static_cast<std::size_t>(n));
  for (int o = 0; o < n; ++o) goal_slot[o] = n + o;
  for (int c = 0; c < cycles; ++c) {
    goal_slot[2 * c] = 2 * c + 1;
    goal_slot[2 * c + 1] = 2 * c;
  }
  std::vector<std::vector<int>> slots(static_cast<std::size_t>(n));  // placement -> slot
  for (int o = 0; o < n; ++o) {
    slots[o] = {o, goal_slot[o]};
    std::vector<int> spare;
    for (int s = 0; s < n; ++s) spare.push_back(2 * n + s);
    std::shuffle(spare.begin(), spare.end(), rng);
    slots[o].insert(slots[o].end(), spare.begin(), spare.begin() + 5);
    b.object(7, 0, {1});
    for (int p = 0; p < 7; ++p)
      for (int i = 0; i < 2; ++i) b.access(o, p);
  }
  for (int x = 0; x < n; ++x)
    for (int y = x + 1; y < n; ++y)
      for (int p = 0; p < 7; ++p)
        for (int q = 0; q < 7; ++q)
          if (slots[x][p] == slots[y][q]) b.placementConflict({x, p}, {y, q});
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int o = 0; o < n; ++o) order[o] = o;
  std::shuffle(order.begin(), order.end(), rng);
  for (int i = 0; i < n / 3; ++i) {
    const int first = order[i], second = order[i + 1 + rng() % (n - i - 1)];
    for (int a = 0; a < static_cast<int>(b.t.accesses.size()); ++a) {
      const Access& acc = b.t.accesses[a];
      if (acc.object == second && acc.placement == 0) b.t.config_conflicts.push_back({acc.config, {first, 0}});
    }
  }
  return b.t;
}

struct Timing {
  double seconds = 0;
  int horizon = -1;  // of the last plan; -1 when the budget ran out
};

// Time to `plans` plans, horizons from the lower bound up: after each plan but the last, the
// transfer of its first move is learned as impossible (a block that cuts the plan) and the search
// goes on from the same horizon. One incremental encoder, or a fresh backend and encoder (with
// every block learned so far) per solve.
Timing planTime(const DiscreteTask& task, EncoderOptions opt, bool fresh, int plans, double budget_s) {
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(budget_s));
  std::vector<MotionBlock> blocks;
  std::unique_ptr<Session> r = std::make_unique<Session>(task, opt);
  int k = r->enc->lowerBound();
  for (int found = 0; found < plans && k < 3 * static_cast<int>(task.objects.size());) {
    if (fresh) {
      r = std::make_unique<Session>(task, opt);
      for (const MotionBlock& b : blocks) r->enc->addMotionBlock(b);
    }
    const SolveOutcome o = r->enc->solve(k, deadline);
    if (o.status == SolveStatus::Timeout) return {budget_s, -1};
    if (o.status == SolveStatus::Unsat) {
      ++k;
      continue;
    }
    EXPECT_TRUE(Simulator(task, blocks).check(o.plan));
    ++found;
    const DiscreteStep& first = o.plan.steps.at(0);
    const Access& pick = task.accesses[first.pick_access];
    blocks.push_back({pick.config, task.accesses[first.place_access].config, first.object, pick.grasp, {}, {}, {}});
    if (!fresh) r->enc->addMotionBlock(blocks.back());
  }
  return {std::chrono::duration<double>(Clock::now() - start).count(), k};
}

TEST(Encoder, DISABLED_SyntheticTiming) {
  const double budget = 30;
  EncoderOptions bounds, none;
  none.counting_bounds = false;
  std::printf("median s over 5 seeds (horizon of the last plan), %.0f s budget\n", budget);
  std::printf(" N cycles | first plan: incremental  no bounds  fresh | 4 plans: incremental  fresh\n");
  for (int n : {6, 12, 20}) {
    for (int cycles : std::set<int>{1, n / 4}) {
      std::vector<std::vector<Timing>> runs(5);
      for (unsigned seed = 1; seed <= 5; ++seed) {
        const DiscreteTask task = syntheticTask(n, cycles, seed);
        runs[0].push_back(planTime(task, bounds, false, 1, budget));
        runs[1].push_back(planTime(task, none, false, 1, budget));
        runs[2].push_back(planTime(task, bounds, true, 1, budget));
        runs[3].push_back(planTime(task, bounds, false, 4, budget));
        runs[4].push_back(planTime(task, bounds, true, 4, budget));
      }
      std::printf("%2d %d |", n, cycles);
      for (std::vector<Timing>& v : runs) {
        std::sort(v.begin(), v.end(), [](const Timing& a, const Timing& b) { return a.seconds < b.seconds; });
        if (v[2].horizon < 0) std::printf("     > %2.0f    ", budget);
        else std::printf("  %7.3f (%d)", v[2].seconds, v[2].horizon);
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
}

}  // namespace
}  // namespace weave::encoder
