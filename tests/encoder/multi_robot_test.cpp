// The encoder with several robots, handovers, fluents and symbolic actions, against an
// independent simulator of the semantics in placement_graph/discrete_task.h (written from that
// contract, not from the encoder): every plan is replayed, and on random small tasks every
// Sat/Unsat answer is compared with breadth-first search over the simulator's states.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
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

using Kind = DiscreteStep::Kind;

std::chrono::steady_clock::time_point later() { return std::chrono::steady_clock::now() + std::chrono::seconds(120); }

bool in(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

struct State {
  std::vector<int> loc;   // [o]
  std::vector<int> conf;  // [r]
  std::vector<bool> fluent;
  bool operator<(const State& o) const {
    if (loc != o.loc) return loc < o.loc;
    if (conf != o.conf) return conf < o.conf;
    return fluent < o.fluent;
  }
};

// What is where while a robot moves: objects in the hand are at placement -1.
struct World {
  std::vector<int> loc;
  std::vector<int> conf;
  std::vector<bool> fluent;
};

class Simulator {
 public:
  explicit Simulator(DiscreteTask task, std::vector<MotionBlock> blocks = {})
      : t_(std::move(task)), blocks_(std::move(blocks)) {}

  State initial() const {
    State s;
    for (const ObjectDomain& o : t_.objects) s.loc.push_back(o.initial_placement);
    for (const RobotDomain& r : t_.robots) s.conf.push_back(r.start_config);
    for (const Fluent& f : t_.fluents) s.fluent.push_back(f.initial);
    return s;
  }

  bool goal(const State& s) const {
    for (std::size_t o = 0; o < t_.objects.size(); ++o) {
      const std::vector<int>& g = t_.objects[o].goal_placements;
      if (!g.empty() && !in(g, s.loc[o])) return false;
    }
    for (std::size_t r = 0; r < t_.robots.size(); ++r) {
      const std::vector<int>& g = t_.robots[r].goal_configs;
      if (!g.empty() && !in(g, s.conf[r])) return false;
    }
    for (std::size_t f = 0; f < t_.fluents.size(); ++f)
      if (t_.fluents[f].goal >= 0 && (t_.fluents[f].goal == 1) != s.fluent[f]) return false;
    return true;
  }

  int robot(int config) const { return t_.config_robot[config]; }

  std::optional<State> apply(const State& s, const DiscreteStep& st, double& cost, std::string& why) const {
    State n = s;
    World w{s.loc, s.conf, s.fluent};
    switch (st.kind) {
      case Kind::Move: {
        const int o = st.object;
        if (st.pick_access < 0 || st.place_access < 0) return fail(why, "no accesses");
        const Access& a = t_.accesses[st.pick_access];
        const Access& b = t_.accesses[st.place_access];
        if (a.object != o || b.object != o) return fail(why, "access of another object");
        if (a.placement != s.loc[o]) return fail(why, "pick not at the object's placement");
        if (b.placement == s.loc[o]) return fail(why, "place at the current placement");
        const int r1 = robot(a.config);
        if (t_.objects[o].hands > t_.robots[r1].hands) return fail(why, "giver lacks hands");
        if (!transit(r1, s.conf[r1], a.config, w)) return fail(why, "transit to pick blocked");
        cost += t_.motionCost(s.conf[r1], a.config) + a.cost;
        w.loc[o] = -1;
        if (st.symbolic >= 0) {
          // Via a held-object action: pick, leg to the action's configuration, the action, leg on.
          const SymbolicAction& sa = t_.symbolic_actions[st.symbolic];
          if (sa.held_object != o || sa.held_robot != r1) return fail(why, "via an action that holds something else");
          if (st.handover >= 0) return fail(why, "via during a handover");
          if (robot(b.config) != r1 || a.grasp != b.grasp) return fail(why, "place by another robot or grasp");
          if (!preconditionsHold(sa, s)) return fail(why, "via precondition");
          if (sa.configs.empty() != (st.config < 0)) return fail(why, "via config mismatch");
          int from = a.config;
          if (st.config >= 0) {
            if (!in(sa.configs, st.config)) return fail(why, "not one of the via's configs");
            if (blocked(a.config, st.config, o, a.grasp, w)) return fail(why, "first leg blocked");
            for (const ConfigConflict& cc : t_.config_conflicts)
              if (cc.config == st.config && w.loc[cc.placed.object] == cc.placed.placement)
                return fail(why, "via config conflict");
            for (const RobotConflict& rc : t_.robot_conflicts) {
              const int other = rc.config_a == st.config ? rc.config_b : rc.config_b == st.config ? rc.config_a : -1;
              if (other >= 0 && w.conf[robot(other)] == other) return fail(why, "via robot conflict");
            }
            cost += t_.motionCost(a.config, st.config);
            from = st.config;
          }
          for (int f : sa.del) w.fluent[f] = n.fluent[f] = false;
          for (int f : sa.add) w.fluent[f] = n.fluent[f] = true;
          cost += sa.cost;
          if (blocked(from, b.config, o, a.grasp, w)) return fail(why, "second leg blocked");
          cost += t_.motionCost(from, b.config) + b.cost;
          n.conf[r1] = b.config;
        } else if (st.handover < 0) {
          if (robot(b.config) != r1 || a.grasp != b.grasp) return fail(why, "place by another robot or grasp");
          if (blocked(a.config, b.config, o, a.grasp, w)) return fail(why, "transfer blocked");
          cost += t_.motionCost(a.config, b.config) + b.cost;
          n.conf[r1] = b.config;
        } else {
          const Handover& h = t_.handovers[st.handover];
          const int r2 = robot(h.taker_config);
          if (h.object != o || robot(h.giver_config) != r1 || h.giver_grasp != a.grasp) return fail(why, "bad giver");
          if (robot(b.config) != r2 || h.taker_grasp != b.grasp) return fail(why, "bad taker");
          if (t_.objects[o].hands > t_.robots[r2].hands) return fail(why, "taker lacks hands");
          if (blocked(a.config, h.giver_config, o, a.grasp, w)) return fail(why, "giver transfer blocked");
          w.conf[r1] = h.giver_config;
          if (!transit(r2, s.conf[r2], h.taker_config, w)) return fail(why, "taker transit blocked");
          if (blocked(h.taker_config, b.config, o, h.taker_grasp, w)) return fail(why, "taker transfer blocked");
          cost += t_.motionCost(a.config, h.giver_config) + h.cost + t_.motionCost(s.conf[r2], h.taker_config) +
                  t_.motionCost(h.taker_config, b.config) + b.cost;
          n.conf[r1] = h.giver_config;
          n.conf[r2] = b.config;
        }
        n.loc[o] = b.placement;
        break;
      }
      case Kind::Push: {
        const Push& p = t_.pushes[st.push];
        const int r = robot(p.config);
        if (!t_.objects[p.object].clutter || s.loc[p.object] != p.from) return fail(why, "bad push");
        if (!transit(r, s.conf[r], p.config, w)) return fail(why, "transit to push blocked");
        cost += t_.motionCost(s.conf[r], p.config) + p.cost;
        n.loc[p.object] = p.to;
        n.conf[r] = p.config;
        break;
      }
      case Kind::Go: {
        const int r = robot(st.config);
        if (!transit(r, s.conf[r], st.config, w)) return fail(why, "transit blocked");
        cost += t_.motionCost(s.conf[r], st.config);
        n.conf[r] = st.config;
        break;
      }
      case Kind::Symbolic: {
        const SymbolicAction& a = t_.symbolic_actions[st.symbolic];
        if (a.held_object >= 0) return fail(why, "a held-object action in a step of its own");
        if (!preconditionsHold(a, s)) return fail(why, "precondition");
        if (a.configs.empty() != (st.config < 0)) return fail(why, "robot config mismatch");
        if (st.config >= 0) {
          if (!in(a.configs, st.config)) return fail(why, "not one of the action's configs");
          const int r = robot(st.config);
          if (!transit(r, s.conf[r], st.config, w)) return fail(why, "transit blocked");
          cost += t_.motionCost(s.conf[r], st.config);
          n.conf[r] = st.config;
        }
        cost += a.cost;
        for (int f : a.del) n.fluent[f] = false;
        for (int f : a.add) n.fluent[f] = true;
        break;
      }
    }
    for (const PlacementConflict& pc : t_.placement_conflicts)
      if (n.loc[pc.a.object] == pc.a.placement && n.loc[pc.b.object] == pc.b.placement)
        return fail(why, "placement conflict");
    for (const ConfigConflict& cc : t_.config_conflicts)
      if (n.conf[robot(cc.config)] == cc.config && n.loc[cc.placed.object] == cc.placed.placement)
        return fail(why, "config conflict");
    for (const RobotConflict& rc : t_.robot_conflicts)
      if (n.conf[robot(rc.config_a)] == rc.config_a && n.conf[robot(rc.config_b)] == rc.config_b)
        return fail(why, "robot conflict");
    for (const SupportRequirement& sr : t_.supports) {
      if (n.loc[sr.top.object] != sr.top.placement) continue;
      bool supported = false;
      for (const Placed& p : sr.supports) supported = supported || n.loc[p.object] == p.placement;
      if (!supported) return fail(why, "no support");
    }
    return n;
  }

  bool preconditionsHold(const SymbolicAction& a, const State& s) const {
    for (const FluentValue& v : a.preconditions)
      if (s.fluent[v.fluent] != v.value) return false;
    for (const std::vector<Placed>& any : a.placed_preconditions) {
      bool ok = false;
      for (const Placed& p : any) ok = ok || s.loc[p.object] == p.placement;
      if (!ok) return false;
    }
    return true;
  }

  testing::AssertionResult check(const DiscretePlan& plan) const {
    State s = initial();
    double cost = 0;
    for (std::size_t i = 0; i < plan.steps.size(); ++i) {
      std::string why;
      const std::optional<State> n = apply(s, plan.steps[i], cost, why);
      if (!n) return testing::AssertionFailure() << "step " << i << ": " << why;
      s = *n;
    }
    if (!goal(s)) return testing::AssertionFailure() << "the plan does not reach the goal";
    if (std::abs(cost - plan.cost) > 1e-9) return testing::AssertionFailure() << "cost " << plan.cost << " vs " << cost;
    return testing::AssertionSuccess();
  }

  std::vector<DiscreteStep> allSteps() const {
    std::vector<DiscreteStep> v;
    const int n_acc = static_cast<int>(t_.accesses.size());
    for (int a = 0; a < n_acc; ++a)
      for (int b = 0; b < n_acc; ++b) {
        if (t_.accesses[a].object != t_.accesses[b].object) continue;
        for (int h = -1; h < static_cast<int>(t_.handovers.size()); ++h) {
          DiscreteStep st;
          st.kind = Kind::Move;
          st.object = t_.accesses[a].object;
          st.pick_access = a;
          st.place_access = b;
          st.handover = h;
          v.push_back(st);
          if (h >= 0) continue;
          for (std::size_t sa = 0; sa < t_.symbolic_actions.size(); ++sa) {
            if (t_.symbolic_actions[sa].held_object != st.object) continue;
            std::vector<int> cs = t_.symbolic_actions[sa].configs;
            if (cs.empty()) cs.push_back(-1);
            for (int c : cs) {
              DiscreteStep via = st;
              via.symbolic = static_cast<int>(sa);
              via.config = c;
              v.push_back(via);
            }
          }
        }
      }
    for (std::size_t q = 0; q < t_.pushes.size(); ++q) {
      DiscreteStep st;
      st.kind = Kind::Push;
      st.push = static_cast<int>(q);
      v.push_back(st);
    }
    for (int c = 0; c < t_.num_configs; ++c) {
      DiscreteStep st;
      st.kind = Kind::Go;
      st.config = c;
      v.push_back(st);
    }
    for (std::size_t a = 0; a < t_.symbolic_actions.size(); ++a) {
      if (t_.symbolic_actions[a].held_object >= 0) continue;
      std::vector<int> cs = t_.symbolic_actions[a].configs;
      if (cs.empty()) cs.push_back(-1);
      for (int c : cs) {
        DiscreteStep st;
        st.kind = Kind::Symbolic;
        st.symbolic = static_cast<int>(a);
        st.config = c;
        v.push_back(st);
      }
    }
    return v;
  }

  // The least cost of a plan of at most k steps, or -1 (Bellman-Ford, staying put allowed). A
  // state after a step must be valid, a stay too: the initial state (given, not checked) may
  // only stay if a robot could stand still in it.
  double minCost(int k) const {
    std::map<State, double> cur{{initial(), 0.0}};
    const std::vector<DiscreteStep> steps = allSteps();
    DiscreteStep stand;
    stand.kind = Kind::Go;
    stand.config = initial().conf[0];
    double ignored = 0;
    std::string why;
    const bool initial_valid = apply(initial(), stand, ignored, why).has_value();
    for (int d = 0; d < k; ++d) {
      std::map<State, double> next = cur;
      if (d == 0 && !initial_valid) next.clear();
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

  int shortest(int max_depth) const {
    std::set<State> seen{initial()}, frontier{initial()};
    const std::vector<DiscreteStep> steps = allSteps();
    for (int d = 0; d <= max_depth; ++d) {
      for (const State& s : frontier)
        if (goal(s)) return d;
      std::set<State> next;
      for (const State& s : frontier)
        for (const DiscreteStep& st : steps) {
          double cost = 0;
          std::string why;
          if (auto n = apply(s, st, cost, why))
            if (seen.insert(*n).second) next.insert(*n);
        }
      frontier = std::move(next);
    }
    return -1;
  }

  // Forall-step semantics (EncoderOptions::parallel_robots): the robots an act uses.
  std::vector<int> robotsOf(const DiscreteStep& st) const {
    switch (st.kind) {
      case Kind::Move: {
        std::vector<int> r{robot(t_.accesses[st.pick_access].config)};
        if (st.handover >= 0) r.push_back(robot(t_.handovers[st.handover].taker_config));
        return r;
      }
      case Kind::Push: return {robot(t_.pushes[st.push].config)};
      case Kind::Go: return {robot(st.config)};
      case Kind::Symbolic: return st.config >= 0 ? std::vector<int>{robot(st.config)} : std::vector<int>{};
    }
    return {};
  }

  // The acts of one parallel step: of different robots and objects, no symbolic action among
  // several, and every order of them valid, all ending in the same state.
  std::optional<State> applyAll(const State& s, const std::vector<DiscreteStep>& acts, double& cost,
                                std::string& why) const {
    if (acts.size() > 1) {
      std::set<int> robots, objects;
      std::size_t n_robots = 0;
      for (const DiscreteStep& st : acts) {
        if (st.kind == Kind::Symbolic || st.symbolic >= 0) return fail(why, "a symbolic action among several acts");
        for (int r : robotsOf(st)) robots.insert(r), ++n_robots;
        if (st.kind != Kind::Go && !objects.insert(st.object).second) return fail(why, "an object acts twice");
      }
      if (robots.size() != n_robots) return fail(why, "a robot acts twice");
    }
    std::vector<std::size_t> order(acts.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::optional<State> end;
    double first_cost = -1;
    do {
      State x = s;
      double c = 0;
      for (std::size_t i : order) {
        const std::optional<State> n = apply(x, acts[i], c, why);
        if (!n) return std::nullopt;
        x = *n;
      }
      if (end && (end->loc != x.loc || end->conf != x.conf || end->fluent != x.fluent))
        return fail(why, "orders end in different states");
      end = x;
      if (first_cost < 0) first_cost = c;
    } while (std::next_permutation(order.begin(), order.end()));
    cost += first_cost;
    return end;
  }

  testing::AssertionResult checkParallel(const DiscretePlan& plan, const std::vector<int>& step_of) const {
    if (step_of.size() != plan.steps.size()) return testing::AssertionFailure() << "step_of does not match the plan";
    State s = initial();
    double cost = 0;
    for (std::size_t i = 0; i < plan.steps.size();) {
      std::vector<DiscreteStep> acts;
      std::size_t j = i;
      for (; j < plan.steps.size() && step_of[j] == step_of[i]; ++j) acts.push_back(plan.steps[j]);
      if (i > 0 && step_of[i] <= step_of[i - 1]) return testing::AssertionFailure() << "step_of not increasing";
      std::string why;
      const std::optional<State> n = applyAll(s, acts, cost, why);
      if (!n) return testing::AssertionFailure() << "step " << step_of[i] << ": " << why;
      s = *n;
      i = j;
    }
    if (!goal(s)) return testing::AssertionFailure() << "the plan does not reach the goal";
    if (std::abs(cost - plan.cost) > 1e-9) return testing::AssertionFailure() << "cost " << plan.cost << " vs " << cost;
    return testing::AssertionSuccess();
  }

  // Breadth-first search over parallel steps of one act or two acts (enough for two robots).
  int shortestParallel(int max_depth) const {
    std::set<State> seen{initial()}, frontier{initial()};
    const std::vector<DiscreteStep> steps = allSteps();
    std::vector<std::vector<DiscreteStep>> groups;
    for (std::size_t i = 0; i < steps.size(); ++i) {
      groups.push_back({steps[i]});
      for (std::size_t j = i + 1; j < steps.size(); ++j) groups.push_back({steps[i], steps[j]});
    }
    for (int d = 0; d <= max_depth; ++d) {
      for (const State& s : frontier)
        if (goal(s)) return d;
      std::set<State> next;
      for (const State& s : frontier)
        for (const std::vector<DiscreteStep>& g : groups) {
          double cost = 0;
          std::string why;
          if (auto n = applyAll(s, g, cost, why))
            if (seen.insert(*n).second) next.insert(*n);
        }
      frontier = std::move(next);
    }
    return -1;
  }

 private:
  static std::nullopt_t fail(std::string& why, const std::string& w) {
    why = w;
    return std::nullopt;
  }

  // Robot r moves empty-handed from `from` to `to` in world w (r's own entry ignored): allowed
  // unless blocked, and `to` must not collide with w.
  bool transit(int r, int from, int to, const World& w) const {
    if (blocked(from, to, -1, -1, w)) return false;
    for (const ConfigConflict& cc : t_.config_conflicts)
      if (cc.config == to && w.loc[cc.placed.object] == cc.placed.placement) return false;
    for (const RobotConflict& rc : t_.robot_conflicts) {
      const int other = rc.config_a == to ? rc.config_b : rc.config_b == to ? rc.config_a : -1;
      if (other >= 0 && robot(other) != r && w.conf[robot(other)] == other) return false;
    }
    return true;
  }

  bool blocked(int from, int to, int carried, int grasp, const World& w) const {
    if (from == to) return false;
    for (const MotionBlock& b : blocks_) {
      if (b.from != from || b.to != to || b.carried_object != carried) continue;
      if (carried >= 0 && b.carried_grasp != grasp) continue;
      bool all = true;
      for (const Placed& p : b.blockers) all = all && w.loc[p.object] == p.placement;
      for (int c : b.blocking_configs) all = all && w.conf[robot(c)] == c;
      for (const FluentValue& v : b.blocking_fluents) all = all && w.fluent[v.fluent] == v.value;
      if (all) return true;
    }
    return false;
  }

  DiscreteTask t_;
  std::vector<MotionBlock> blocks_;
};

struct Session {
  std::unique_ptr<SmtBackend> backend = makeZ3Backend();
  std::unique_ptr<Encoder> enc;
  Session(const DiscreteTask& task, EncoderOptions opt) : enc(std::make_unique<Encoder>(task, *backend, opt)) {}
  SolveOutcome solve(int k) { return enc->solve(k, later()); }
};

// A two-robot builder: configurations belong to the robot they are made for.
struct Builder {
  DiscreteTask t;
  explicit Builder(int robots = 2) {
    for (int r = 0; r < robots; ++r) t.robots.push_back({"r" + std::to_string(r), config(r), {}, 2});
  }
  int config(int robot) {
    t.config_robot.push_back(robot);
    return t.num_configs++;
  }
  int object(int placements, int initial, std::vector<int> goals) {
    t.objects.push_back({"o" + std::to_string(t.objects.size()), placements, initial, std::move(goals), 1, false});
    return static_cast<int>(t.objects.size()) - 1;
  }
  int access(int robot, int o, int p, int grasp = 0) {
    t.accesses.push_back({o, p, grasp, config(robot), 0.0});
    return static_cast<int>(t.accesses.size()) - 1;
  }
  int handover(int o, int giver, int taker) {
    t.handovers.push_back({o, 0, config(giver), 0, config(taker), 0.0});
    return static_cast<int>(t.handovers.size()) - 1;
  }
  int fluent(bool initial, int goal) {
    t.fluents.push_back({"f" + std::to_string(t.fluents.size()), initial, goal});
    return static_cast<int>(t.fluents.size()) - 1;
  }
  int cfg(int access) const { return t.accesses[access].config; }
};

// Two rooms. o0 starts in room L (placement 0) and must reach room R (placement 1). Robot 0 works
// in L, robot 1 in R; neither reaches the other room. Only a handover through the window moves it.
TEST(MultiRobot, HandoverThroughAWindow) {
  Builder b;
  const int o = b.object(2, 0, {1});
  const int pick = b.access(0, o, 0);
  const int place = b.access(1, o, 1);
  const int h = b.handover(o, 0, 1);
  for (bool counting : {true, false}) {
    EncoderOptions opt;
    opt.counting_bounds = counting;
    Session r(b.t, opt);
    EXPECT_EQ(r.enc->lowerBound(), 1);
    EXPECT_EQ(r.solve(0).status, SolveStatus::Unsat);
    const SolveOutcome out = r.solve(1);
    ASSERT_EQ(out.status, SolveStatus::Sat);
    ASSERT_EQ(out.plan.steps.size(), 1u);
    EXPECT_EQ(out.plan.steps[0].pick_access, pick);
    EXPECT_EQ(out.plan.steps[0].handover, h);
    EXPECT_EQ(out.plan.steps[0].place_access, place);
    EXPECT_TRUE(Simulator(b.t).check(out.plan));
    // The taker's transit to the window (from anywhere) blocked while the giver stands at its
    // handover spot: robots in each other's way. The taker then goes to the window first and
    // waits there (its transit in the handover step is empty).
    const Handover& ho = b.t.handovers[h];
    std::vector<MotionBlock> blocks;
    for (int c = 0; c < b.t.num_configs; ++c)
      if (b.t.config_robot[c] == 1 && c != ho.taker_config)
        blocks.push_back({c, ho.taker_config, -1, -1, {}, {ho.giver_config}, {}});
    for (const MotionBlock& blk : blocks) r.enc->addMotionBlock(blk);
    EXPECT_EQ(Simulator(b.t, blocks).shortest(4), 2);
    EXPECT_EQ(r.solve(1).status, SolveStatus::Unsat);
    const SolveOutcome wait = r.solve(2);
    ASSERT_EQ(wait.status, SolveStatus::Sat);
    ASSERT_EQ(wait.plan.steps.size(), 2u);
    EXPECT_EQ(wait.plan.steps[0].kind, Kind::Go);
    EXPECT_EQ(wait.plan.steps[0].config, ho.taker_config);
    EXPECT_EQ(wait.plan.steps[1].handover, h);
    EXPECT_TRUE(Simulator(b.t, blocks).check(wait.plan));
    // And if the giver at its spot also blocks the taker's transfer away, nothing works.
    blocks.push_back({ho.taker_config, b.cfg(place), o, 0, {}, {ho.giver_config}, {}});
    r.enc->addMotionBlock(blocks.back());
    EXPECT_EQ(Simulator(b.t, blocks).shortest(4), -1);
    for (int k = 1; k <= 4; ++k) EXPECT_EQ(r.solve(k).status, SolveStatus::Unsat) << k;
  }
}

// Problem 1 of the forklift paper in miniature: the big box sits in the passage; robot 0 can put
// it aside, then robot 1 carries the flat box through; or robot 0 hands the flat box over.
TEST(MultiRobot, BigBoxAsideOrHandover) {
  for (bool with_handover : {true, false}) {
    Builder b;
    const int flat = b.object(2, 0, {1});
    const int big = b.object(2, 0, {});
    b.access(1, flat, 0);
    const int place_by_1 = b.access(1, flat, 1);
    const int flat_pick_0 = b.access(0, flat, 0);
    b.access(0, big, 0);
    b.access(0, big, 1);
    if (with_handover) b.handover(flat, 0, 1);
    // Robot 1's transfer of the flat box to its goal is blocked while the big box is in the passage.
    std::vector<MotionBlock> blocks{{b.cfg(0), b.cfg(place_by_1), flat, 0, {{big, 0}}, {}, {}}};
    Simulator sim(b.t, blocks);
    Session r(b.t, {});
    for (const MotionBlock& blk : blocks) r.enc->addMotionBlock(blk);
    const int expected = with_handover ? 1 : 2;
    EXPECT_EQ(sim.shortest(4), expected);
    int k = r.enc->lowerBound();
    SolveOutcome out;
    for (; k <= 4; ++k)
      if ((out = r.solve(k)).status == SolveStatus::Sat) break;
    ASSERT_EQ(k, expected);
    EXPECT_TRUE(sim.check(out.plan));
    if (with_handover) EXPECT_EQ(out.plan.steps[0].pick_access, flat_pick_0);
    else EXPECT_EQ(out.plan.steps[0].object, big);
  }
}

// Problem 2 in miniature: a door blocks robot 1's way to its goal until a key opens it.
// get-key needs robot 0 at the key position; open-door needs the key and robot 0 at the door.
TEST(MultiRobot, DoorAndKey) {
  Builder b;
  const int key_pos = b.config(0), door_pos = b.config(0), goal = b.config(1);
  b.t.robots[1].goal_configs = {goal};
  const int have_key = b.fluent(false, -1), open = b.fluent(false, -1);
  b.t.symbolic_actions.push_back({"get-key", {key_pos}, {}, {}, {have_key}, {}, 1.0});
  b.t.symbolic_actions.push_back({"open-door", {door_pos}, {{have_key, true}}, {}, {open}, {}, 1.0});
  // Robot 1's transit to its goal is blocked while the door is closed.
  const std::vector<MotionBlock> blocks{{b.t.robots[1].start_config, goal, -1, -1, {}, {}, {{open, false}}}};
  Simulator sim(b.t, blocks);
  EXPECT_EQ(sim.shortest(5), 3);
  for (bool counting : {true, false}) {
    EncoderOptions opt;
    opt.counting_bounds = counting;
    Session r(b.t, opt);
    for (const MotionBlock& blk : blocks) r.enc->addMotionBlock(blk);
    EXPECT_EQ(r.enc->lowerBound(), 1);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.solve(k).status, SolveStatus::Unsat) << k;
    const SolveOutcome out = r.solve(3);
    ASSERT_EQ(out.status, SolveStatus::Sat);
    ASSERT_EQ(out.plan.steps.size(), 3u);
    EXPECT_EQ(out.plan.steps[0].kind, Kind::Symbolic);
    EXPECT_EQ(out.plan.steps[0].symbolic, 0);
    EXPECT_EQ(out.plan.steps[1].symbolic, 1);
    EXPECT_EQ(out.plan.steps[2].kind, Kind::Go);
    EXPECT_TRUE(sim.check(out.plan));
    EXPECT_DOUBLE_EQ(out.plan.cost, 2.0);
  }
}

// A robot parked where the other must pass has to get out of the way (a Go to a configuration
// that is no goal), which the multi-robot encoding always allows.
TEST(MultiRobot, RobotStepsAside) {
  Builder b;
  const int aside = b.config(1), goal = b.config(0);
  b.t.robots[0].goal_configs = {goal};
  const std::vector<MotionBlock> blocks{{b.t.robots[0].start_config, goal, -1, -1, {}, {b.t.robots[1].start_config}, {}}};
  Simulator sim(b.t, blocks);
  EXPECT_EQ(sim.shortest(4), 2);
  Session r(b.t, {});
  r.enc->addMotionBlock(blocks[0]);
  EXPECT_EQ(r.solve(1).status, SolveStatus::Unsat);
  const SolveOutcome out = r.solve(2);
  ASSERT_EQ(out.status, SolveStatus::Sat);
  EXPECT_EQ(out.plan.steps[0].config, aside);
  EXPECT_TRUE(sim.check(out.plan));
}

// Towers: placement (rod r, level l) = r * n + l for every disc; a disc above level 0 needs a
// larger disc right below it; two discs never share a spot. One robot, one config per access.
DiscreteTask hanoi(int n, int rods = 3) {
  Builder b(1);
  const int places = rods * n;
  for (int d = 0; d < n; ++d) {  // disc 0 is the largest
    b.object(places, d, {(rods - 1) * n + d});
    for (int p = 0; p < places; ++p) b.access(0, d, p);
  }
  for (int d = 0; d < n; ++d)
    for (int e = d + 1; e < n; ++e)
      for (int p = 0; p < places; ++p) b.t.placement_conflicts.push_back({{d, p}, {e, p}});
  for (int d = 0; d < n; ++d)
    for (int r = 0; r < rods; ++r)
      for (int l = 1; l < n; ++l) {
        SupportRequirement sr{{d, r * n + l}, {}};
        for (int e = 0; e < d; ++e) sr.supports.push_back({e, r * n + l - 1});
        b.t.supports.push_back(sr);
      }
  return b.t;
}

TEST(Stacking, TowersOfHanoiTakeTwoToTheNMinusOneMoves) {
  for (int n : {2, 3, 4}) {
    const DiscreteTask task = hanoi(n);
    if (n <= 3) {
      EXPECT_EQ(Simulator(task).shortest(8), (1 << n) - 1);
    }
    Session r(task, {});
    EXPECT_EQ(r.solve((1 << n) - 2).status, SolveStatus::Unsat) << n;
    const SolveOutcome o = r.solve((1 << n) - 1);
    ASSERT_EQ(o.status, SolveStatus::Sat) << n;
    EXPECT_EQ(o.plan.steps.size(), static_cast<std::size_t>((1 << n) - 1));
    EXPECT_TRUE(Simulator(task).check(o.plan));
  }
}

// The Sussman anomaly: C on A, B on the table; goal A on B on C. Spots 0-2 on the table at
// levels 0-2 (placement = spot * 3 + level); any block may support any other. Three moves.
TEST(Stacking, SussmanAnomaly) {
  Builder b(1);
  const int A = 0, B = 1, C = 2;
  auto at = [](int spot, int level) { return spot * 3 + level; };
  const int initial[3] = {at(0, 0), at(1, 0), at(0, 1)};
  for (int o = 0; o < 3; ++o) {
    b.object(9, initial[o], {});
    for (int p = 0; p < 9; ++p) b.access(0, o, p);
  }
  // Goal: C somewhere at level 0, B on it at level 1, A on B: spot-independent, so as goals the
  // tower's levels, and support requirements that make them a tower.
  for (int spot = 0; spot < 3; ++spot) {
    b.t.objects[C].goal_placements.push_back(at(spot, 0));
    b.t.objects[B].goal_placements.push_back(at(spot, 1));
    b.t.objects[A].goal_placements.push_back(at(spot, 2));
  }
  for (int x = 0; x < 3; ++x)
    for (int y = x + 1; y < 3; ++y)
      for (int p = 0; p < 9; ++p) b.t.placement_conflicts.push_back({{x, p}, {y, p}});
  for (int o = 0; o < 3; ++o)
    for (int spot = 0; spot < 3; ++spot)
      for (int l = 1; l < 3; ++l) {
        SupportRequirement sr{{o, at(spot, l)}, {}};
        for (int e = 0; e < 3; ++e)
          if (e != o) sr.supports.push_back({e, at(spot, l - 1)});
        b.t.supports.push_back(sr);
      }
  // Levels pin the tower: A at level 2 needs two blocks below it at its spot, and with three
  // blocks those are B (at level 1) and C (at level 0).
  const Simulator sim(b.t);
  Session r(b.t, {});
  SolveOutcome o;
  int k = r.enc->lowerBound();
  for (; k <= 6; ++k)
    if ((o = r.solve(k)).status == SolveStatus::Sat) break;
  ASSERT_EQ(k, 3);  // C to the table, B on C, A on B
  EXPECT_TRUE(sim.check(o.plan));
  EXPECT_EQ(sim.shortest(6), 3);
  EXPECT_EQ(o.plan.steps[0].object, C);
  EXPECT_EQ(o.plan.steps[1].object, B);
  EXPECT_EQ(o.plan.steps[2].object, A);
}

TEST(MultiRobot, InvalidTasksThrow) {
  Builder b;
  b.object(2, 0, {1});
  b.access(0, 0, 0);
  auto expectThrow = [](DiscreteTask t) {
    auto backend = makeZ3Backend();
    EXPECT_THROW(Encoder(t, *backend), std::invalid_argument);
  };
  DiscreteTask t = b.t;
  t.config_robot.pop_back();
  expectThrow(t);
  t = b.t;
  t.robots[1].start_config = t.robots[0].start_config;
  expectThrow(t);
  t = b.t;
  t.handovers.push_back({0, 0, 0, 0, 2, 0.0});  // configs 0 and 2 are both robot 0's
  expectThrow(t);
  t = b.t;
  t.robot_conflicts.push_back({0, 2});
  expectThrow(t);
  t = b.t;
  t.symbolic_actions.push_back({"x", {}, {{3, true}}, {}, {}, {}, 0.0});
  expectThrow(t);
  auto backend = makeZ3Backend();
  Encoder enc(b.t, *backend);
  EXPECT_THROW(enc.addMotionBlock({0, 1, -1, -1, {}, {}, {}}), std::invalid_argument);  // two robots
  EXPECT_THROW(enc.addMotionBlock({0, 2, -1, -1, {}, {0}, {}}), std::invalid_argument);  // blocked by itself
}

// Random small tasks with two robots, handovers, robot conflicts, fluents, symbolic actions and
// blocks of every kind: Sat at k exactly when breadth-first search finds a plan of <= k steps.
DiscreteTask randomTask(std::mt19937& rng, bool held_actions = false) {
  auto coin = [&](double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; };
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  Builder b;
  for (int r = 0; r < 2; ++r)
    for (int i = 0; i < 2; ++i) b.config(r);
  const int n_obj = 1 + pick(2);
  for (int o = 0; o < n_obj; ++o) {
    const int places = 2 + pick(2);
    b.object(places, 0, coin(0.8) ? std::vector<int>{places - 1} : std::vector<int>{});
    for (int p = 0; p < places; ++p)
      for (int r = 0; r < 2; ++r)
        if (coin(0.5)) b.t.accesses.push_back({o, p, pick(2), coin(0.5) ? b.config(r) : pick(b.t.num_configs), 0.5});
    if (coin(0.6)) b.t.handovers.push_back({o, pick(2), b.config(0), pick(2), b.config(1), 0.25});
    if (coin(0.4)) b.t.handovers.push_back({o, pick(2), b.config(1), pick(2), b.config(0), 0.25});
  }
  // Accesses made with pick(num_configs) may name a config of the other robot: harmless.
  if (n_obj == 2 && coin(0.5)) b.t.placement_conflicts.push_back({{0, 1}, {1, 1}});
  for (int i = 0; i < 2; ++i) {
    const int c1 = pick(b.t.num_configs), c2 = pick(b.t.num_configs);
    if (b.t.config_robot[c1] != b.t.config_robot[c2] && coin(0.5)) b.t.robot_conflicts.push_back({c1, c2});
  }
  if (coin(0.3)) b.t.config_conflicts.push_back({pick(b.t.num_configs), {0, 0}});
  if (n_obj == 2 && coin(0.4)) b.t.supports.push_back({{1, 1}, {{0, 0}, {0, 1}}});
  const int n_fl = pick(3);
  for (int f = 0; f < n_fl; ++f) b.fluent(coin(0.3), coin(0.5) ? 1 : -1);
  for (int a = 0; a < 2 * n_fl; ++a) {
    SymbolicAction s;
    s.name = "s" + std::to_string(a);
    if (coin(0.7)) s.configs = {pick(b.t.num_configs)};
    if (coin(0.5)) s.preconditions.push_back({pick(n_fl), coin(0.5)});
    if (coin(0.3)) s.placed_preconditions.push_back({{0, 0}, {0, 1}});
    s.add = {pick(n_fl)};
    if (coin(0.4)) s.del = {pick(n_fl)};
    s.cost = 1.0;
    b.t.symbolic_actions.push_back(s);
  }
  if (coin(0.4)) b.t.robots[pick(2)].goal_configs = {};
  if (coin(0.3)) {
    const int r = pick(2);
    for (int c = 0; c < b.t.num_configs; ++c)
      if (b.t.config_robot[c] == r && coin(0.3)) b.t.robots[r].goal_configs.push_back(c);
  }
  if (held_actions) {
    // Actions while holding an object (at one of the holder's configurations, or at the pick).
    if (n_fl == 0) b.fluent(false, 1);
    const int fl = static_cast<int>(b.t.fluents.size());
    for (int a = 0; a < 2; ++a) {
      SymbolicAction s;
      s.name = "h" + std::to_string(a);
      s.held_object = pick(n_obj);
      s.held_robot = pick(2);
      for (int c = 0; c < b.t.num_configs; ++c)
        if (b.t.config_robot[c] == s.held_robot && coin(0.3)) s.configs.push_back(c);
      if (coin(0.4)) s.preconditions.push_back({pick(fl), coin(0.5)});
      if (n_obj == 2 && coin(0.3)) s.placed_preconditions.push_back({{1 - s.held_object, 0}});
      s.add = {pick(fl)};
      if (coin(0.3)) s.del = {pick(fl)};
      s.cost = 0.5;
      b.t.symbolic_actions.push_back(s);
    }
  }
  b.t.motion_cost.resize(static_cast<std::size_t>(b.t.num_configs) * b.t.num_configs);
  for (double& c : b.t.motion_cost) c = 0.1 * pick(5);
  return b.t;
}

std::vector<MotionBlock> randomBlocks(const DiscreteTask& t, std::mt19937& rng, int n) {
  auto pick = [&](int k) { return std::uniform_int_distribution<int>(0, k - 1)(rng); };
  std::vector<MotionBlock> out;
  while (static_cast<int>(out.size()) < n) {
    MotionBlock b;
    b.from = pick(t.num_configs);
    b.to = pick(t.num_configs);
    if (t.config_robot[b.from] != t.config_robot[b.to]) continue;
    if (pick(2) == 0) {
      b.carried_object = pick(static_cast<int>(t.objects.size()));
      b.carried_grasp = pick(2);
    }
    const int o = pick(static_cast<int>(t.objects.size()));
    if (pick(2) == 0) b.blockers.push_back({o, pick(t.objects[o].num_placements)});
    if (pick(2) == 0) {
      const int c = pick(t.num_configs);
      if (t.config_robot[c] != t.config_robot[b.from]) b.blocking_configs.push_back(c);
    }
    if (!t.fluents.empty() && pick(2) == 0)
      b.blocking_fluents.push_back({pick(static_cast<int>(t.fluents.size())), pick(2) == 0});
    out.push_back(b);
  }
  return out;
}

// With handovers, two robots and symbolic actions (and non-metric motion costs with non-zero
// diagonals: several robots Go anywhere), tightening the cost bound until Unsat ends at the
// simulator's cheapest plan of that many steps.
TEST(MultiRobot, CostBoundsReachTheCheapestPlan) {
  std::mt19937 rng(23);
  int optimal = 0, improved = 0, handover_optima = 0, handover_plans = 0;
  for (int i = 0; i < 60; ++i) {
    const DiscreteTask task = randomTask(rng);
    const std::vector<MotionBlock> blocks = randomBlocks(task, rng, 3);
    const Simulator sim(task, blocks);
    Session r(task, EncoderOptions{});
    for (const MotionBlock& b : blocks) r.enc->addMotionBlock(b);
    for (int k = 0; k <= 4; ++k) {
      const double expected = sim.minCost(k);
      SolveOutcome o = r.solve(k);
      ASSERT_EQ(o.status == SolveStatus::Sat, expected >= 0) << "task " << i << " k " << k;
      if (o.status != SolveStatus::Sat) continue;
      for (int round = 0;; ++round) {
        ASSERT_LT(round, 100) << "task " << i << ": the bound does not tighten";
        ASSERT_TRUE(sim.check(o.plan)) << "task " << i << " k " << k << " round " << round;
        for (const DiscreteStep& s : o.plan.steps) handover_plans += s.handover >= 0 ? 1 : 0;
        // Per-term rounding of multiples of 0.1 and 0.25 is exact up to the doubles.
        EXPECT_NEAR(static_cast<double>(o.scaled_cost) * kCostResolution, o.plan.cost, 1e-6);
        const SolveOutcome next = r.enc->solveWithCostBelow(k, o.scaled_cost, later());
        ASSERT_NE(next.status, SolveStatus::Timeout);
        if (next.status == SolveStatus::Unsat) break;
        EXPECT_LT(next.scaled_cost, o.scaled_cost) << "task " << i << " k " << k;
        o = next;
        ++improved;
      }
      EXPECT_NEAR(o.plan.cost, expected, 1e-6) << "task " << i << " k " << k;
      ++optimal;
      for (const DiscreteStep& s : o.plan.steps) handover_optima += s.handover >= 0 ? 1 : 0;
    }
  }
  std::printf("[ info   ] %d horizons proven cost-optimal, %d improvements, handovers: %d in plans, %d in optima\n",
              optimal, improved, handover_plans, handover_optima);
  EXPECT_GT(optimal, 20);
  EXPECT_GT(handover_plans, 0);
  EXPECT_GT(improved, 5);
}

TEST(MultiRobot, RandomTasksAgreeWithBreadthFirstSearch) {
  std::mt19937 rng(11);
  int sat = 0, unsat = 0, with_handover_plans = 0;
  for (int i = 0; i < 60; ++i) {
    const DiscreteTask task = randomTask(rng);
    const std::vector<MotionBlock> early = randomBlocks(task, rng, 3), late = randomBlocks(task, rng, 3);
    std::vector<MotionBlock> all = early;
    all.insert(all.end(), late.begin(), late.end());
    const int depth = 5;
    const int before = Simulator(task, early).shortest(depth);
    const int after = Simulator(task, all).shortest(depth);
    for (bool counting : {true, false}) {
      EncoderOptions opt;
      opt.counting_bounds = counting;
      Session r(task, opt);
      for (const MotionBlock& b : early) r.enc->addMotionBlock(b);
      for (int k = 0; k <= depth; ++k) {
        const SolveOutcome o = r.solve(k);
        ASSERT_EQ(o.status == SolveStatus::Sat, before >= 0 && before <= k) << "task " << i << " k " << k;
        if (o.status == SolveStatus::Sat) {
          EXPECT_TRUE(Simulator(task, early).check(o.plan)) << "task " << i << " k " << k;
          for (const DiscreteStep& s : o.plan.steps) with_handover_plans += s.handover >= 0 ? 1 : 0;
        }
      }
      for (const MotionBlock& b : late) r.enc->addMotionBlock(b);
      for (int k = depth; k >= 0; --k) {
        const SolveOutcome o = r.solve(k);
        ASSERT_EQ(o.status == SolveStatus::Sat, after >= 0 && after <= k) << "task " << i << " k " << k << " (late)";
        if (o.status == SolveStatus::Sat) {
          EXPECT_TRUE(Simulator(task, all).check(o.plan)) << "task " << i;
        }
        (o.status == SolveStatus::Sat ? sat : unsat)++;
      }
    }
  }
  // The sample exercises both answers and handover plans.
  EXPECT_GT(sat, 50);
  EXPECT_GT(unsat, 50);
  EXPECT_GT(with_handover_plans, 5);
}

// With actions that happen while holding an object (SymbolicAction::held_object): Sat exactly when
// breadth-first search finds a plan, every plan valid, the cost bound ends at the cheapest plan,
// in sequential and parallel steps.
TEST(MultiRobot, RandomTasksWithHeldActionsAgreeWithTheSimulator) {
  std::mt19937 rng(47);
  int sat = 0, unsat = 0, via_plans = 0, optimal = 0, parallel_plans = 0;
  for (int i = 0; i < 50; ++i) {
    const DiscreteTask task = randomTask(rng, true);
    const std::vector<MotionBlock> blocks = randomBlocks(task, rng, 4);
    const Simulator sim(task, blocks);
    const int depth = 4;
    const int best = sim.shortest(depth);
    for (bool counting : {true, false}) {
      EncoderOptions opt;
      opt.counting_bounds = counting;
      Session r(task, opt);
      for (const MotionBlock& b : blocks) r.enc->addMotionBlock(b);
      for (int k = 0; k <= depth; ++k) {
        SolveOutcome o = r.solve(k);
        ASSERT_EQ(o.status == SolveStatus::Sat, best >= 0 && best <= k) << "task " << i << " k " << k;
        if (o.status != SolveStatus::Sat) {
          ++unsat;
          continue;
        }
        ++sat;
        ASSERT_TRUE(sim.check(o.plan)) << "task " << i << " k " << k;
        for (const DiscreteStep& s : o.plan.steps) via_plans += s.kind == Kind::Move && s.symbolic >= 0 ? 1 : 0;
        if (!counting || k > 3) continue;
        for (int round = 0;; ++round) {
          ASSERT_LT(round, 100) << "task " << i << ": the bound does not tighten";
          const SolveOutcome next = r.enc->solveWithCostBelow(k, o.scaled_cost, later());
          ASSERT_NE(next.status, SolveStatus::Timeout);
          if (next.status == SolveStatus::Unsat) break;
          ASSERT_TRUE(sim.check(next.plan)) << "task " << i << " k " << k << " round " << round;
          o = next;
        }
        EXPECT_NEAR(o.plan.cost, sim.minCost(k), 1e-6) << "task " << i << " k " << k;
        ++optimal;
      }
    }
    EncoderOptions par;
    par.parallel_robots = true;
    Session r(task, par);
    for (const MotionBlock& b : blocks) r.enc->addMotionBlock(b);
    for (int k = 0; k <= depth; ++k) {
      const SolveOutcome o = r.solve(k);
      if (best >= 0 && best <= k) {
        EXPECT_EQ(o.status, SolveStatus::Sat) << "task " << i << " k " << k << " (parallel)";
      }
      if (o.status != SolveStatus::Sat) continue;
      EXPECT_TRUE(sim.checkParallel(o.plan, o.step_of)) << "task " << i << " k " << k << " (parallel)";
      ++parallel_plans;
    }
  }
  std::printf("[ info   ] %d sat, %d unsat, %d moves via a held action, %d cost optima, %d parallel plans\n", sat,
              unsat, via_plans, optimal, parallel_plans);
  EXPECT_GT(sat, 40);
  EXPECT_GT(unsat, 40);
  EXPECT_GT(via_plans, 10);
  EXPECT_GT(optimal, 20);
}

// Parallel steps (EncoderOptions::parallel_robots). Robot 0 moves o0 from placement 0 to 1, robot
// 1 moves o1 likewise; each variant adds one way in which the two acts interfere.
enum class Interference { None, PlacementOverlap, RobotConflict, BlockedByRobot, BlockedByObject, ConfigConflict };

struct TwoMoves {
  Builder b;
  int o0, o1, pick0, place0, pick1, place1;
  std::vector<MotionBlock> blocks;
  explicit TwoMoves(Interference kind) {
    o0 = b.object(2, 0, {1});
    o1 = b.object(3, 0, {1});
    pick0 = b.access(0, o0, 0);
    place0 = b.access(0, o0, 1);
    pick1 = b.access(1, o1, 0);
    place1 = b.access(1, o1, 1);
    switch (kind) {
      case Interference::None: break;
      // o1's goal overlaps o0's start: o0 must be gone first.
      case Interference::PlacementOverlap: b.t.placement_conflicts.push_back({{o0, 0}, {o1, 1}}); break;
      // Robot 0 placing o0 stands where robot 1 starts: robot 1 must have left first.
      case Interference::RobotConflict: b.t.robot_conflicts.push_back({b.cfg(place0), b.t.robots[1].start_config}); break;
      // Robot 1's transit to its pick is blocked by robot 0 at its place configuration.
      case Interference::BlockedByRobot:
        blocks.push_back({b.t.robots[1].start_config, b.cfg(pick1), -1, -1, {}, {b.cfg(place0)}, {}});
        break;
      // Robot 1's transfer of o1 is blocked by o0 at its goal.
      case Interference::BlockedByObject:
        blocks.push_back({b.cfg(pick1), b.cfg(place1), o1, 0, {{o0, 1}}, {}, {}});
        break;
      // Robot 1's place configuration collides with o0 at its start.
      case Interference::ConfigConflict: b.t.config_conflicts.push_back({b.cfg(place1), {o0, 0}}); break;
    }
  }
};

TEST(ParallelSteps, IndependentRobotsShareAStep) {
  TwoMoves m(Interference::None);
  const Simulator sim(m.b.t);
  EXPECT_EQ(sim.shortest(4), 2);
  EXPECT_EQ(sim.shortestParallel(4), 1);
  for (bool counting : {true, false}) {
    EncoderOptions seq_opt;
    seq_opt.counting_bounds = counting;
    Session seq(m.b.t, seq_opt);
    EXPECT_EQ(seq.enc->lowerBound(), 2);
    EXPECT_EQ(seq.solve(1).status, SolveStatus::Unsat);
    const SolveOutcome two = seq.solve(2);
    ASSERT_EQ(two.status, SolveStatus::Sat);
    EXPECT_EQ(two.step_of, (std::vector<int>{1, 2}));
    EXPECT_TRUE(sim.check(two.plan));

    EncoderOptions par_opt = seq_opt;
    par_opt.parallel_robots = true;
    Session par(m.b.t, par_opt);
    EXPECT_EQ(par.enc->lowerBound(), 1);
    EXPECT_EQ(par.solve(0).status, SolveStatus::Unsat);
    const SolveOutcome one = par.solve(1);
    ASSERT_EQ(one.status, SolveStatus::Sat);
    ASSERT_EQ(one.plan.steps.size(), 2u);
    EXPECT_EQ(one.step_of, (std::vector<int>{1, 1}));
    // In the order of their robots.
    EXPECT_EQ(one.plan.steps[0].pick_access, m.pick0);
    EXPECT_EQ(one.plan.steps[1].pick_access, m.pick1);
    EXPECT_TRUE(sim.checkParallel(one.plan, one.step_of));
    EXPECT_TRUE(sim.check(one.plan));  // linearized, the plan is valid sequentially
  }
}

TEST(ParallelSteps, InterferingActsTakeTwoStepsInBothModes) {
  for (Interference kind : {Interference::PlacementOverlap, Interference::RobotConflict, Interference::BlockedByRobot,
                            Interference::BlockedByObject, Interference::ConfigConflict}) {
    TwoMoves m(kind);
    const Simulator sim(m.b.t, m.blocks);
    const int k = static_cast<int>(kind);
    ASSERT_EQ(sim.shortest(4), 2) << k;
    ASSERT_EQ(sim.shortestParallel(4), 2) << k;
    for (bool parallel : {false, true}) {
      EncoderOptions opt;
      opt.parallel_robots = parallel;
      Session r(m.b.t, opt);
      for (const MotionBlock& blk : m.blocks) r.enc->addMotionBlock(blk);
      EXPECT_EQ(r.solve(1).status, SolveStatus::Unsat) << k << " parallel " << parallel;
      const SolveOutcome out = r.solve(2);
      ASSERT_EQ(out.status, SolveStatus::Sat) << k << " parallel " << parallel;
      ASSERT_FALSE(out.step_of.empty());
      EXPECT_EQ(out.step_of.back(), 2) << k;
      EXPECT_TRUE(sim.checkParallel(out.plan, out.step_of)) << k;
      EXPECT_TRUE(sim.check(out.plan)) << k;
    }
  }
}

// A handover is one act of both robots: nothing else shares its step; symbolic actions are alone.
TEST(ParallelSteps, HandoversAndSymbolicActionsStayAlone) {
  Builder b;
  const int o = b.object(2, 0, {1});
  b.access(0, o, 0);
  b.access(1, o, 1);
  b.handover(o, 0, 1);
  const int goal = b.config(1);
  b.t.robots[1].goal_configs = {goal};
  const int f = b.fluent(false, 1);
  b.t.symbolic_actions.push_back({"flip", {}, {}, {}, {f}, {}, 1.0});
  const Simulator sim(b.t);
  EXPECT_EQ(sim.shortest(5), 3);
  EXPECT_EQ(sim.shortestParallel(5), 3);
  EncoderOptions opt;
  opt.parallel_robots = true;
  Session r(b.t, opt);
  int k = r.enc->lowerBound();
  SolveOutcome out;
  for (; k <= 5; ++k)
    if ((out = r.solve(k)).status == SolveStatus::Sat) break;
  EXPECT_EQ(k, 3);
  EXPECT_EQ(out.step_of, (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(sim.checkParallel(out.plan, out.step_of));
}

// On random two-robot tasks: every parallel plan is valid in every order of each step's acts; the
// parallel encoding finds a plan whenever a sequential one of as many steps exists, and never
// one shorter than breadth-first search over parallel steps.
TEST(ParallelSteps, RandomTasksAreSoundAgainstTheForallSimulator) {
  std::mt19937 rng(31);
  int sat = 0, shorter = 0, multi = 0;
  for (int i = 0; i < 40; ++i) {
    const DiscreteTask task = randomTask(rng);
    const std::vector<MotionBlock> blocks = randomBlocks(task, rng, 4);
    const Simulator sim(task, blocks);
    const int depth = 4;
    const int seq = sim.shortest(depth), par_best = sim.shortestParallel(depth);
    for (bool counting : {true, false}) {
      EncoderOptions opt;
      opt.counting_bounds = counting;
      opt.parallel_robots = true;
      Session r(task, opt);
      for (const MotionBlock& b : blocks) r.enc->addMotionBlock(b);
      int found = -1;
      for (int k = 0; k <= depth; ++k) {
        const SolveOutcome o = r.solve(k);
        ASSERT_NE(o.status, SolveStatus::Timeout);
        if (seq >= 0 && seq <= k) {
          EXPECT_EQ(o.status, SolveStatus::Sat) << "task " << i << " k " << k;
        }
        if (o.status != SolveStatus::Sat) continue;
        EXPECT_TRUE(sim.checkParallel(o.plan, o.step_of)) << "task " << i << " k " << k;
        EXPECT_TRUE(sim.check(o.plan)) << "task " << i << " k " << k;
        EXPECT_GE(k, par_best) << "task " << i;
        if (found < 0) found = k;
        for (std::size_t s = 1; s < o.step_of.size(); ++s) multi += o.step_of[s] == o.step_of[s - 1] ? 1 : 0;
        ++sat;
      }
      if (found >= 0 && seq >= 0 && found < seq) ++shorter;
    }
  }
  std::printf("[ info   ] %d parallel plans, %d steps shared, %d tasks solved in fewer steps\n", sat, multi, shorter);
  EXPECT_GT(sat, 20);
  EXPECT_GT(multi, 0);
  EXPECT_GT(shorter, 0);
}

}  // namespace
}  // namespace weave::encoder
