// The incremental one-hot encoding of a DiscreteTask (docs/encoding.md has the full list of
// variables and constraints).
//
// State t (t = 0..k): L[o][p][t] (object o at placement p), R[c][t] (the robot of c stands at
// c; exactly one per robot) and F[f][t] (fluent f). Step t (t = 1..k) goes from state t-1 to
// state t: Mv[o][t], A[a][t] (pick access), B[b][t] (place access), H[h][t] (handover),
// Pu[q][t], Go[c][t], S[s][c][t] (symbolic action s, its robot at c), Noop[t], with exactly one
// of Mv / Pu / Go / S / Noop, except for the S of actions with a held object, which happen inside
// an Mv (at most one per step; docs/encoding.md) (with parallel_robots: of S, Noop or Par[t], and
// Mv / Pu / Go at most one per robot; Inv[r][o][t] and Pr[o][p][r][t] for the forall conditions, docs/encoding.md
// "Parallel steps"). T[c][t] ("a transit of step t ends at c"), the transfer-side
// literals of motion blocks and the handover literals of blocks are auxiliary, created when
// first needed; they are only implied by the action literals (or defined exactly) and appear
// negatively elsewhere, so they never cut a plan.
//
// Cost literals (only once a cost bound is asked for, docs/encoding.md "Costs"): per step the
// action literals with their own cost, TC[c1][c2][t] ("the robot was at c1 and a transit of step
// t ends at c2") and TR[c1][c2][t] ("a transfer of step t goes from c1 to c2"), each implied by
// its cause and weighted by the scaled motion cost. They are only implied, so a model may set
// one true without cause; that only raises the weighted sum, so the decoded plan's cost is at most
// the bound, and every plan within the bound has a model within it.
#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>

#include "weave/encoder/encoder.h"

namespace weave::encoder {
namespace {

// A literal that does not exist: the option it would stand for is impossible.
constexpr Lit kNone{};

bool has(Lit l) { return l.var >= 0; }

std::string name(const char* kind, std::initializer_list<std::pair<char, int>> fields) {
  std::string s = kind;
  for (const auto& [key, value] : fields) {
    s += '_';
    s += key;
    s += std::to_string(value);
  }
  return s;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("DiscreteTask: " + what);
}

void validatePlaced(const DiscreteTask& task, const Placed& p, const std::string& where) {
  require(p.object >= 0 && p.object < static_cast<int>(task.objects.size()), where + ": object out of range");
  require(p.placement >= 0 && p.placement < task.objects[p.object].num_placements,
          where + ": placement out of range");
}

void validateConfig(const DiscreteTask& task, int c, const std::string& where) {
  require(c >= 0 && c < task.num_configs, where + ": configuration out of range");
}

void validateFluent(const DiscreteTask& task, int f, const std::string& where) {
  require(f >= 0 && f < static_cast<int>(task.fluents.size()), where + ": fluent out of range");
}

// The task with the single-robot shorthand spelled out: robots and config_robot always filled.
DiscreteTask normalized(DiscreteTask task) {
  require(task.num_configs > 0, "num_configs must be positive");
  if (task.robots.empty()) {
    validateConfig(task, task.start_config, "start_config");
    for (int c : task.goal_configs) validateConfig(task, c, "goal config");
    task.robots.push_back({"robot", task.start_config, task.goal_configs, task.robot_hands});
    require(task.config_robot.empty() || task.config_robot == std::vector<int>(task.num_configs, 0),
            "config_robot names robots but the robots list is empty");
    task.config_robot.assign(task.num_configs, 0);
  } else {
    require(task.config_robot.size() == static_cast<std::size_t>(task.num_configs),
            "config_robot must have num_configs entries");
    require(task.goal_configs.empty(), "goal_configs is the single-robot shorthand: use RobotDomain::goal_configs");
  }
  const int n_rob = static_cast<int>(task.robots.size());
  for (int r : task.config_robot) require(r >= 0 && r < n_rob, "config_robot: robot out of range");
  for (std::size_t r = 0; r < task.robots.size(); ++r) {
    const RobotDomain& rd = task.robots[r];
    const std::string where = "robot " + std::to_string(r);
    validateConfig(task, rd.start_config, where + " start");
    require(task.config_robot[rd.start_config] == static_cast<int>(r), where + ": start config of another robot");
    for (int c : rd.goal_configs) {
      validateConfig(task, c, where + " goal");
      require(task.config_robot[c] == static_cast<int>(r), where + ": goal config of another robot");
    }
  }
  return task;
}

void validateTask(const DiscreteTask& task) {
  for (std::size_t o = 0; o < task.objects.size(); ++o) {
    const ObjectDomain& d = task.objects[o];
    const std::string where = "object " + std::to_string(o);
    require(d.num_placements > 0, where + ": no placements");
    require(d.initial_placement >= 0 && d.initial_placement < d.num_placements,
            where + ": initial placement out of range");
    for (int p : d.goal_placements)
      require(p >= 0 && p < d.num_placements, where + ": goal placement out of range");
  }
  for (std::size_t i = 0; i < task.accesses.size(); ++i) {
    const Access& a = task.accesses[i];
    const std::string where = "access " + std::to_string(i);
    validatePlaced(task, {a.object, a.placement}, where);
    validateConfig(task, a.config, where);
  }
  for (std::size_t i = 0; i < task.pushes.size(); ++i) {
    const Push& q = task.pushes[i];
    const std::string where = "push " + std::to_string(i);
    validatePlaced(task, {q.object, q.from}, where);
    validatePlaced(task, {q.object, q.to}, where);
    validateConfig(task, q.config, where);
  }
  for (const PlacementConflict& pc : task.placement_conflicts) {
    validatePlaced(task, pc.a, "placement conflict");
    validatePlaced(task, pc.b, "placement conflict");
  }
  for (const SupportRequirement& sr : task.supports) {
    validatePlaced(task, sr.top, "support requirement");
    for (const Placed& p : sr.supports) {
      validatePlaced(task, p, "support requirement");
      require(p.object != sr.top.object, "support requirement: an object supporting itself");
    }
  }
  for (const ConfigConflict& cc : task.config_conflicts) {
    validateConfig(task, cc.config, "config conflict");
    validatePlaced(task, cc.placed, "config conflict");
  }
  for (std::size_t i = 0; i < task.handovers.size(); ++i) {
    const Handover& h = task.handovers[i];
    const std::string where = "handover " + std::to_string(i);
    require(h.object >= 0 && h.object < static_cast<int>(task.objects.size()), where + ": object out of range");
    validateConfig(task, h.giver_config, where);
    validateConfig(task, h.taker_config, where);
    require(task.config_robot[h.giver_config] != task.config_robot[h.taker_config],
            where + ": giver and taker are the same robot");
  }
  for (const RobotConflict& rc : task.robot_conflicts) {
    validateConfig(task, rc.config_a, "robot conflict");
    validateConfig(task, rc.config_b, "robot conflict");
    require(task.config_robot[rc.config_a] != task.config_robot[rc.config_b], "robot conflict within one robot");
  }
  for (const Fluent& f : task.fluents) require(f.goal >= -1 && f.goal <= 1, "fluent " + f.name + ": bad goal");
  for (std::size_t i = 0; i < task.symbolic_actions.size(); ++i) {
    const SymbolicAction& a = task.symbolic_actions[i];
    const std::string where = "symbolic action " + std::to_string(i);
    for (int c : a.configs) validateConfig(task, c, where);
    for (const FluentValue& v : a.preconditions) validateFluent(task, v.fluent, where);
    for (const std::vector<Placed>& any : a.placed_preconditions) {
      require(!any.empty(), where + ": empty placed precondition");
      for (const Placed& p : any) validatePlaced(task, p, where);
    }
    for (int f : a.add) validateFluent(task, f, where);
    for (int f : a.del) validateFluent(task, f, where);
    if (a.held_object < 0) continue;
    require(a.held_object < static_cast<int>(task.objects.size()), where + ": held object out of range");
    require(a.held_robot >= 0 && a.held_robot < static_cast<int>(task.robots.size()), where + ": held robot out of range");
    for (int c : a.configs)
      require(task.config_robot[c] == a.held_robot, where + ": a configuration of another robot than the holder");
    for (const std::vector<Placed>& any : a.placed_preconditions)
      for (const Placed& p : any)
        require(p.object != a.held_object, where + ": the held object in a placed precondition");
  }
  require(task.motion_cost.empty() ||
              task.motion_cost.size() == static_cast<std::size_t>(task.num_configs) * task.num_configs,
          "motion_cost must be empty or num_configs^2");
}

bool contains(const std::vector<int>& v, int x) {
  for (int y : v)
    if (y == x) return true;
  return false;
}

bool contains(const std::vector<Lit>& v, const Lit& x) {
  for (const Lit& y : v)
    if (y == x) return true;
  return false;
}

}  // namespace

struct Encoder::Impl {
  struct State {
    std::vector<std::vector<Lit>> loc;  // [o][p]
    std::vector<Lit> conf;              // [c]
    std::vector<Lit> fluent;            // [f]
  };
  struct Step {
    std::vector<Lit> move;          // [o]
    std::vector<Lit> pick, place;   // [access]
    std::vector<Lit> handover;      // [h]
    std::vector<Lit> push;          // [push]
    std::vector<Lit> go;            // [c]
    std::vector<std::vector<Lit>> sym;  // [s][i]: s with its robot at configs[i] (one entry if none)
    // Moves via a held-object action (SymbolicAction::held_object): any via of o (defined
    // exactly) and any via of o at configuration c (-1: at the pick configuration; implied by
    // its vias), lazily; via_legs: some via with a configuration (exactly).
    std::map<int, Lit> via_of;
    std::map<std::pair<int, int>, Lit> via_at;
    Lit via_legs = kNone;
    Lit noop = kNone;
    Lit detour = kNone;             // a Go to a non-goal configuration is allowed
    std::vector<Lit> target;        // [c], lazily
    std::vector<Lit> act;           // [o], lazily: o is moved or pushed
    std::map<std::pair<int, int>, Lit> gives;   // (giver robot, taker robot), lazily
    std::map<std::pair<int, int>, Lit> handed;  // (object, taker robot), lazily
    // Parallel steps only: acts[r] holds iff robot r makes an act; inv[(r, o)] iff r picks or
    // places o (both defined exactly); present[(o, p, mover)] "o stands at p during some motion
    // of the mover" (implied by its causes), lazily.
    std::vector<Lit> acts;
    std::map<std::pair<int, int>, Lit> inv;
    std::map<std::array<int, 3>, Lit> present;
    bool costs_encoded = false;
    std::vector<Lit> cost_lits;  // with their scaled costs (all positive)
    std::vector<std::int64_t> cost_weights;
  };

  Impl(const DiscreteTask& t, SmtBackend& backend, EncoderOptions o);

  Step& step(int t) { return steps[static_cast<std::size_t>(t - 1)]; }
  const Step& step(int t) const { return steps[static_cast<std::size_t>(t - 1)]; }
  int horizon() const { return static_cast<int>(steps.size()); }
  int robotOf(int config) const { return task.config_robot[config]; }
  // Go steps to non-goal configurations exist with detours (one robot, gated: docs/encoding.md)
  // and always with several robots, where a robot may have to get out of another's way.
  bool gated() const { return opt.detours && n_rob == 1; }
  bool parallel() const { return opt.parallel_robots && n_rob > 1; }
  // Parallel steps: the literal "robot r picks or places o in step t", or kNone if it cannot.
  Lit involves(int t, int r, int o) const {
    const auto& m = step(t).inv;
    auto it = m.find({r, o});
    return it == m.end() ? kNone : it->second;
  }
  Lit presentDuringMotion(int t, const Placed& p, int mover);
  void encodeParallelStep(int t);

  void encodeUpTo(int k);
  void encodeState();
  void encodeStep();
  Lit target(int t, int c);
  Lit act(int t, int o);
  Lit transferSide(int t, int o, int grasp, int config, bool pick_side);
  Lit gives(int t, int giver, int taker);
  Lit handedTo(int t, int o, int taker);
  Lit viaOf(int t, int o);
  Lit viaAt(int t, int o, int config);
  bool held(int a) const { return task.symbolic_actions[a].held_object >= 0; }
  void holdsDuringMotion(std::vector<Lit>& clause, const Placed& p, int mover, int t);
  void encodeStateConflict(const ConfigConflict& cc, int t);
  void encodeTransitConflict(const ConfigConflict& cc, int t);
  void encodeRobotTransitConflict(const RobotConflict& rc, int t);
  void encodeBlock(const MotionBlock& b, int t);
  void encodeBlockedWith(std::vector<Lit> clause, const MotionBlock& b, int mover, int t);
  void encodeDetourGate(int t);
  void addDetourSource(const MotionBlock& b);
  Lit goal(int k);
  void encodeCountingBounds(int k, Lit g);
  std::vector<Lit> assumptions(Lit goal_lit) const {
    if (!has(relax)) return {goal_lit};
    return {goal_lit, ~relax};
  }
  DiscretePlan decode(int k, std::int64_t* scaled = nullptr, std::vector<int>* step_of = nullptr) const;
  int lowerBound() const;
  void encodeCosts(int t);
  void validateCosts() const;
  bool costs_validated = false;

  const DiscreteTask task;  // normalized: robots and config_robot filled
  SmtBackend& s;
  const EncoderOptions opt;
  int n_rob = 1;

  std::vector<bool> movable;                       // [o]
  std::vector<std::vector<int>> accesses_of;       // [o]
  std::vector<std::vector<int>> place_for;         // [a]: places that go with picking at a
  std::vector<std::vector<int>> pick_for;          // [b]: picks that go with placing at b
  std::vector<bool> usable_handover;               // [h]
  std::vector<std::vector<int>> handovers_of;      // [o]: usable handovers
  std::vector<std::vector<int>> handover_picks;    // [h]: picks that can start h
  std::vector<std::vector<int>> handover_places;   // [h]: places that can end h
  std::vector<std::vector<int>> handovers_after;   // [a]: usable handovers a pick can start
  std::vector<std::vector<int>> handovers_before;  // [b]: usable handovers a place can end
  std::vector<bool> usable_push;                   // [q]
  std::vector<std::vector<int>> pushes_of;         // [o]: usable pushes
  std::vector<std::vector<int>> picks_at_config;   // [c]
  std::vector<std::vector<int>> pushes_at_config;  // [c]
  std::vector<std::vector<int>> configs_of;        // [r]
  std::vector<bool> misplaced;                     // [o]
  int num_misplaced = 0;
  // precedes[b][a]: every goal placement of a overlaps b's initial placement, so b acts before
  // a reaches its goal. Such a b must act even without a goal of its own (must_act).
  std::vector<std::vector<bool>> precedes;
  std::vector<bool> must_act;  // [o]
  int num_must_act = 0;
  // Vertex-disjoint 2- and 3-cycles of `precedes` (greedy): each forces an act beyond m.
  std::vector<std::vector<int>> cycles;

  std::vector<ConfigConflict> config_conflicts;
  std::vector<MotionBlock> blocks;

  std::vector<State> states;
  std::vector<Step> steps;
  std::map<int, Lit> goals;
  std::map<std::array<int, 5>, Lit> transfer_sides;

  // Go(c) to a configuration that is not a goal is only a detour around a blocked transit, which
  // helps only where some transit block starts (proof in docs/encoding.md). Step t's detour
  // literal requires a robot to stand at such a source before the step. Sources grow as blocks
  // are learned, and a clause cannot grow: each version of the source set gets its own clause,
  // relaxed by its own literal, and solve() assumes only the newest relaxation literal false.
  std::vector<bool> is_source;   // [c]
  std::vector<int> sources;
  Lit relax = kNone;
  std::vector<bool> is_goal_config;  // [c]
};

Encoder::Impl::Impl(const DiscreteTask& t, SmtBackend& backend, EncoderOptions o)
    : task(normalized(t)), s(backend), opt(o) {
  validateTask(task);
  n_rob = static_cast<int>(task.robots.size());
  const int n_obj = static_cast<int>(task.objects.size());
  const int n_acc = static_cast<int>(task.accesses.size());
  const int n_hand = static_cast<int>(task.handovers.size());
  configs_of.resize(n_rob);
  for (int c = 0; c < task.num_configs; ++c) configs_of[robotOf(c)].push_back(c);
  accesses_of.resize(n_obj);
  for (int a = 0; a < n_acc; ++a) accesses_of[task.accesses[a].object].push_back(a);
  auto can_hold = [&](int object, int config) {
    return task.objects[object].hands <= task.robots[robotOf(config)].hands;
  };
  place_for.resize(n_acc);
  pick_for.resize(n_acc);
  movable.assign(n_obj, false);
  for (int ob = 0; ob < n_obj; ++ob) {
    for (int a : accesses_of[ob])
      for (int b : accesses_of[ob]) {
        const Access& x = task.accesses[a];
        const Access& y = task.accesses[b];
        if (x.grasp != y.grasp || x.placement == y.placement || robotOf(x.config) != robotOf(y.config) ||
            !can_hold(ob, x.config))
          continue;
        place_for[a].push_back(b);
        pick_for[b].push_back(a);
        movable[ob] = true;
      }
  }
  handovers_of.resize(n_obj);
  handover_picks.resize(n_hand);
  handover_places.resize(n_hand);
  handovers_after.resize(n_acc);
  handovers_before.resize(n_acc);
  usable_handover.assign(n_hand, false);
  for (int h = 0; h < n_hand; ++h) {
    const Handover& ho = task.handovers[h];
    if (!can_hold(ho.object, ho.giver_config) || !can_hold(ho.object, ho.taker_config)) continue;
    for (int a : accesses_of[ho.object]) {
      const Access& x = task.accesses[a];
      if (x.grasp == ho.giver_grasp && robotOf(x.config) == robotOf(ho.giver_config)) handover_picks[h].push_back(a);
      if (x.grasp == ho.taker_grasp && robotOf(x.config) == robotOf(ho.taker_config)) handover_places[h].push_back(a);
    }
    if (handover_picks[h].empty() || handover_places[h].empty()) continue;
    usable_handover[h] = true;
    handovers_of[ho.object].push_back(h);
    for (int a : handover_picks[h]) handovers_after[a].push_back(h);
    for (int b : handover_places[h]) handovers_before[b].push_back(h);
    movable[ho.object] = true;
  }
  picks_at_config.resize(task.num_configs);
  pushes_at_config.resize(task.num_configs);
  for (int a = 0; a < n_acc; ++a)
    if (!place_for[a].empty() || !handovers_after[a].empty()) picks_at_config[task.accesses[a].config].push_back(a);
  pushes_of.resize(n_obj);
  usable_push.assign(task.pushes.size(), false);
  for (std::size_t q = 0; q < task.pushes.size(); ++q) {
    const Push& p = task.pushes[q];
    if (!task.objects[p.object].clutter) continue;
    usable_push[q] = true;
    pushes_of[p.object].push_back(static_cast<int>(q));
    pushes_at_config[p.config].push_back(static_cast<int>(q));
  }
  misplaced.assign(n_obj, false);
  for (int ob = 0; ob < n_obj; ++ob) {
    const ObjectDomain& d = task.objects[ob];
    if (!d.goal_placements.empty() && !contains(d.goal_placements, d.initial_placement)) {
      misplaced[ob] = true;
      ++num_misplaced;
    }
  }
  std::set<std::pair<Placed, Placed>> overlapping;
  for (const PlacementConflict& pc : task.placement_conflicts) {
    overlapping.insert({pc.a, pc.b});
    overlapping.insert({pc.b, pc.a});
  }
  precedes.assign(n_obj, std::vector<bool>(n_obj, false));
  must_act = misplaced;
  for (int a = 0; a < n_obj; ++a) {
    const std::vector<int>& goals_a = task.objects[a].goal_placements;
    if (goals_a.empty()) continue;
    for (int b = 0; b < n_obj; ++b) {
      if (b == a) continue;
      const Placed b0{b, task.objects[b].initial_placement};
      bool all = true;
      for (int p : goals_a) all = all && overlapping.count({Placed{a, p}, b0}) > 0;
      if (!all) continue;
      precedes[b][a] = true;
      must_act[b] = true;
    }
  }
  for (bool x : must_act) num_must_act += x ? 1 : 0;
  std::vector<bool> used(n_obj, false);
  auto take = [&](std::vector<int> cycle) {
    for (int o : cycle) used[o] = true;
    cycles.push_back(std::move(cycle));
  };
  for (int a = 0; a < n_obj; ++a)
    for (int b = a + 1; b < n_obj; ++b)
      if (!used[a] && !used[b] && precedes[a][b] && precedes[b][a]) take({a, b});
  for (int a = 0; a < n_obj; ++a)
    for (int b = 0; b < n_obj; ++b)
      for (int c = 0; c < n_obj; ++c)
        if (a != b && b != c && c != a && !used[a] && !used[b] && !used[c] && precedes[a][b] && precedes[b][c] &&
            precedes[c][a])
          take({a, b, c});
  config_conflicts = task.config_conflicts;
  is_source.assign(task.num_configs, false);
  is_goal_config.assign(task.num_configs, false);
  for (const RobotDomain& r : task.robots)
    for (int c : r.goal_configs) is_goal_config[c] = true;
  if (gated()) relax = s.newBool(name("Relax", {{'v', 0}}));
  encodeState();
}

int Encoder::Impl::lowerBound() const {
  if (num_must_act == 0) {
    bool unmet = false;
    for (const RobotDomain& r : task.robots)
      unmet = unmet || (!r.goal_configs.empty() && !contains(r.goal_configs, r.start_config));
    for (const Fluent& f : task.fluents) unmet = unmet || (f.goal >= 0 && (f.goal == 1) != f.initial);
    if (unmet) return 1;
  }
  const int acts = num_must_act + static_cast<int>(cycles.size());
  // A parallel step holds at most one act per robot.
  return parallel() ? (acts + n_rob - 1) / n_rob : acts;
}

void Encoder::Impl::encodeUpTo(int k) {
  while (horizon() < k) {
    encodeState();
    encodeStep();
  }
}

void Encoder::Impl::encodeState() {
  const int t = static_cast<int>(states.size());
  State st;
  st.loc.resize(task.objects.size());
  for (std::size_t o = 0; o < task.objects.size(); ++o) {
    for (int p = 0; p < task.objects[o].num_placements; ++p)
      st.loc[o].push_back(s.newBool(name("L", {{'o', static_cast<int>(o)}, {'p', p}, {'t', t}})));
    s.addExactlyOne(st.loc[o]);
  }
  for (int c = 0; c < task.num_configs; ++c) st.conf.push_back(s.newBool(name("R", {{'c', c}, {'t', t}})));
  for (int r = 0; r < n_rob; ++r) {
    std::vector<Lit> mine;
    for (int c : configs_of[r]) mine.push_back(st.conf[c]);
    s.addExactlyOne(mine);
  }
  for (std::size_t f = 0; f < task.fluents.size(); ++f)
    st.fluent.push_back(s.newBool(name("F", {{'f', static_cast<int>(f)}, {'t', t}})));
  states.push_back(std::move(st));
  if (t == 0) {
    for (std::size_t o = 0; o < task.objects.size(); ++o)
      s.addClause({states[0].loc[o][task.objects[o].initial_placement]});
    for (const RobotDomain& r : task.robots) s.addClause({states[0].conf[r.start_config]});
    for (std::size_t f = 0; f < task.fluents.size(); ++f)
      s.addClause({task.fluents[f].initial ? states[0].fluent[f] : ~states[0].fluent[f]});
    return;  // the initial state is given, not checked
  }
  const State& cur = states.back();
  for (const PlacementConflict& pc : task.placement_conflicts)
    s.addClause({~cur.loc[pc.a.object][pc.a.placement], ~cur.loc[pc.b.object][pc.b.placement]});
  for (const ConfigConflict& cc : config_conflicts) encodeStateConflict(cc, t);
  for (const RobotConflict& rc : task.robot_conflicts) s.addClause({~cur.conf[rc.config_a], ~cur.conf[rc.config_b]});
  for (const SupportRequirement& sr : task.supports) {
    std::vector<Lit> c{~cur.loc[sr.top.object][sr.top.placement]};
    for (const Placed& p : sr.supports) c.push_back(cur.loc[p.object][p.placement]);
    s.addClause(c);
  }
}

void Encoder::Impl::encodeStep() {
  const int t = horizon() + 1;
  const State& prev = states[t - 1];
  const State& cur = states[t];
  const int n_obj = static_cast<int>(task.objects.size());
  Step st;
  st.move.assign(n_obj, kNone);
  st.pick.assign(task.accesses.size(), kNone);
  st.place.assign(task.accesses.size(), kNone);
  st.handover.assign(task.handovers.size(), kNone);
  st.push.assign(task.pushes.size(), kNone);
  st.go.assign(task.num_configs, kNone);
  st.target.assign(task.num_configs, kNone);
  st.act.assign(n_obj, kNone);
  st.sym.resize(task.symbolic_actions.size());
  // The literals of each robot's acts in this step (for its frame axiom).
  std::vector<std::vector<Lit>> acts_of(n_rob);

  std::vector<Lit> actions;
  std::vector<Lit> geometric;  // moves, pushes and Go: the acts a parallel step may combine
  for (int o = 0; o < n_obj; ++o) {
    if (!movable[o]) continue;
    st.move[o] = s.newBool(name("Mv", {{'o', o}, {'t', t}}));
    actions.push_back(st.move[o]);
    geometric.push_back(st.move[o]);
    for (int a : accesses_of[o]) {
      const int r = robotOf(task.accesses[a].config);
      if (!place_for[a].empty() || !handovers_after[a].empty()) {
        st.pick[a] = s.newBool(name("A", {{'a', a}, {'t', t}}));
        acts_of[r].push_back(st.pick[a]);
      }
      if (!pick_for[a].empty() || !handovers_before[a].empty()) {
        st.place[a] = s.newBool(name("B", {{'a', a}, {'t', t}}));
        acts_of[r].push_back(st.place[a]);
      }
    }
    for (int h : handovers_of[o]) st.handover[h] = s.newBool(name("H", {{'h', h}, {'t', t}}));
  }
  for (std::size_t q = 0; q < task.pushes.size(); ++q) {
    if (!usable_push[q]) continue;
    st.push[q] = s.newBool(name("Pu", {{'q', static_cast<int>(q)}, {'t', t}}));
    actions.push_back(st.push[q]);
    geometric.push_back(st.push[q]);
    acts_of[robotOf(task.pushes[q].config)].push_back(st.push[q]);
  }
  for (int c = 0; c < task.num_configs; ++c) {
    if (!opt.detours && !is_goal_config[c] && n_rob == 1) continue;
    st.go[c] = s.newBool(name("Go", {{'c', c}, {'t', t}}));
    actions.push_back(st.go[c]);
    geometric.push_back(st.go[c]);
    acts_of[robotOf(c)].push_back(st.go[c]);
  }
  std::vector<Lit> vias;  // held-object actions: part of a Move, not actions of their own
  for (std::size_t a = 0; a < task.symbolic_actions.size(); ++a) {
    const SymbolicAction& sa = task.symbolic_actions[a];
    const std::size_t n = std::max<std::size_t>(1, sa.configs.size());
    if (held(static_cast<int>(a)) && !movable[sa.held_object]) continue;
    for (std::size_t i = 0; i < n; ++i) {
      const Lit x = s.newBool(name("S", {{'s', static_cast<int>(a)}, {'i', static_cast<int>(i)}, {'t', t}}));
      st.sym[a].push_back(x);
      if (held(static_cast<int>(a))) {
        vias.push_back(x);
      } else {
        actions.push_back(x);
        if (!sa.configs.empty()) {
          const int c = sa.configs[i];
          acts_of[robotOf(c)].push_back(x);
          s.addClause({~x, cur.conf[c]});
        }
      }
      for (const FluentValue& v : sa.preconditions)
        s.addClause({~x, v.value ? prev.fluent[v.fluent] : ~prev.fluent[v.fluent]});
      for (const std::vector<Placed>& any : sa.placed_preconditions) {
        std::vector<Lit> c{~x};
        for (const Placed& p : any) c.push_back(prev.loc[p.object][p.placement]);
        s.addClause(c);
      }
      for (int f : sa.del)
        if (!contains(sa.add, f)) s.addClause({~x, ~cur.fluent[f]});
      for (int f : sa.add) s.addClause({~x, cur.fluent[f]});
    }
  }
  if (opt.allow_noop) {
    st.noop = s.newBool(name("Noop", {{'t', t}}));
    actions.push_back(st.noop);
  }
  s.addAtMostOne(vias);
  if (!parallel()) {
    s.addExactlyOne(actions);
  } else {
    // Exactly one of: a symbolic action, the noop, or some geometric acts (Par), at most one per
    // robot (encodeParallelStep).
    std::vector<Lit> one;
    for (const Lit& x : actions)
      if (!contains(geometric, x)) one.push_back(x);
    if (!geometric.empty()) {
      const Lit par = s.newBool(name("Par", {{'t', t}}));
      std::vector<Lit> def{~par};
      for (const Lit& x : geometric) {
        s.addClause({~x, par});
        def.push_back(x);
      }
      s.addClause(def);
      one.push_back(par);
    }
    s.addExactlyOne(one);
  }

  // Move: pick at the current placement, place at another one with the same grasp by the same
  // robot, or hand the object over in between.
  for (int o = 0; o < n_obj; ++o) {
    if (!movable[o]) continue;
    std::vector<Lit> picks{~st.move[o]}, places{~st.move[o]}, amo_picks, amo_places, amo_handovers;
    for (int a : accesses_of[o]) {
      const Access& acc = task.accesses[a];
      if (has(st.pick[a])) {
        const Lit x = st.pick[a];
        s.addClause({~x, st.move[o]});
        s.addClause({~x, prev.loc[o][acc.placement]});
        std::vector<Lit> with{~x};
        for (int b : place_for[a]) with.push_back(st.place[b]);
        for (int h : handovers_after[a]) with.push_back(st.handover[h]);
        s.addClause(with);
        picks.push_back(x);
        amo_picks.push_back(x);
      }
      if (has(st.place[a])) {
        const Lit y = st.place[a];
        s.addClause({~y, st.move[o]});
        s.addClause({~y, cur.loc[o][acc.placement]});
        s.addClause({~y, ~prev.loc[o][acc.placement]});
        s.addClause({~y, cur.conf[acc.config]});
        std::vector<Lit> with{~y};
        for (int a2 : pick_for[a]) with.push_back(st.pick[a2]);
        for (int h : handovers_before[a]) with.push_back(st.handover[h]);
        s.addClause(with);
        places.push_back(y);
        amo_places.push_back(y);
      }
    }
    for (int h : handovers_of[o]) {
      const Lit x = st.handover[h];
      std::vector<Lit> from{~x}, to{~x};
      for (int a : handover_picks[h]) from.push_back(st.pick[a]);
      for (int b : handover_places[h]) to.push_back(st.place[b]);
      s.addClause(from);
      s.addClause(to);
      s.addClause({~x, cur.conf[task.handovers[h].giver_config]});
      amo_handovers.push_back(x);
    }
    s.addClause(picks);
    s.addClause(places);
    s.addAtMostOne(amo_picks);
    s.addAtMostOne(amo_places);
    s.addAtMostOne(amo_handovers);
  }
  // A Move via a held-object action: its robot picks the object itself (no handover), and
  // stands at the action's configuration between the two legs, where it may not collide.
  std::vector<Lit> legs;
  for (std::size_t a = 0; a < task.symbolic_actions.size(); ++a) {
    const SymbolicAction& sa = task.symbolic_actions[a];
    if (!held(static_cast<int>(a))) continue;
    const int o = sa.held_object;
    for (std::size_t i = 0; i < st.sym[a].size(); ++i) {
      const Lit x = st.sym[a][i];
      s.addClause({~x, st.move[o]});
      std::vector<Lit> pick{~x};
      for (int b : accesses_of[o])
        if (has(st.pick[b]) && robotOf(task.accesses[b].config) == sa.held_robot) pick.push_back(st.pick[b]);
      s.addClause(pick);
      for (int h : handovers_of[o]) s.addClause({~x, ~st.handover[h]});
      if (sa.configs.empty()) continue;
      legs.push_back(x);
      const int c = sa.configs[i];
      for (const RobotConflict& rc : task.robot_conflicts) {
        if (rc.config_a == c) s.addClause({~x, ~prev.conf[rc.config_b]});
        if (rc.config_b == c) s.addClause({~x, ~prev.conf[rc.config_a]});
      }
    }
  }
  if (!legs.empty()) {
    st.via_legs = s.newBool(name("Vl", {{'t', t}}));
    std::vector<Lit> def{~st.via_legs};
    for (const Lit& x : legs) {
      s.addClause({~x, st.via_legs});
      def.push_back(x);
    }
    s.addClause(def);
  }
  for (std::size_t q = 0; q < task.pushes.size(); ++q) {
    if (!has(st.push[q])) continue;
    const Push& p = task.pushes[q];
    s.addClause({~st.push[q], prev.loc[p.object][p.from]});
    s.addClause({~st.push[q], cur.loc[p.object][p.to]});
    s.addClause({~st.push[q], cur.conf[p.config]});
  }
  if (gated()) st.detour = s.newBool(name("Detour", {{'t', t}}));
  for (int c = 0; c < task.num_configs; ++c) {
    if (!has(st.go[c])) continue;
    s.addClause({~st.go[c], cur.conf[c]});
    // With noops available, going where the robot already is would only duplicate them.
    if (opt.allow_noop) s.addClause({~st.go[c], ~prev.conf[c]});
    if (is_goal_config[c] || !gated()) continue;
    // Without noops, a Go to where the robot stands pads the plan.
    if (opt.allow_noop) s.addClause({~st.go[c], st.detour});
    else s.addClause({~st.go[c], st.detour, prev.conf[c]});
  }
  if (opt.allow_noop && t >= 2) {
    // Noops only at the end: removing a noop from a plan keeps it valid, so this cuts no plan.
    s.addClause({~step(t - 1).noop, st.noop});
  }
  // Frame: a robot keeps its configuration unless it acts; Acts[r] only if one of its acts holds.
  // A lone robot acts in every step but noops (and symbolic actions without a robot), so then
  // the noop literal says it, without the long clause of Acts (measured: 5-30 % at N = 16-20).
  bool robotless = false;
  for (const SymbolicAction& sa : task.symbolic_actions) robotless = robotless || (sa.configs.empty() && sa.held_object < 0);
  if (n_rob == 1 && !robotless) {
    if (opt.allow_noop)
      for (int c = 0; c < task.num_configs; ++c) s.addClause({~st.noop, ~prev.conf[c], cur.conf[c]});
  } else {
    for (int r = 0; r < n_rob; ++r) {
      const Lit acts = s.newBool(name("Acts", {{'r', r}, {'t', t}}));
      std::vector<Lit> def{~acts};
      def.insert(def.end(), acts_of[r].begin(), acts_of[r].end());
      s.addClause(def);
      for (int c : configs_of[r]) s.addClause({~prev.conf[c], cur.conf[c], acts});
      if (parallel())
        for (const Lit& x : acts_of[r]) s.addClause({~x, acts});
      st.acts.push_back(acts);
    }
    // A parallel step with a held-object action holds no act of another robot: the action's
    // effects then apply between its own two legs only.
    if (parallel())
      for (std::size_t a = 0; a < task.symbolic_actions.size(); ++a) {
        if (!held(static_cast<int>(a))) continue;
        for (const Lit& x : st.sym[a])
          for (int r = 0; r < n_rob; ++r)
            if (r != task.symbolic_actions[a].held_robot) s.addClause({~x, ~st.acts[r]});
      }
  }
  // Frame: an object stays unless this step moves or pushes it.
  for (int o = 0; o < n_obj; ++o)
    for (int p = 0; p < task.objects[o].num_placements; ++p) {
      std::vector<Lit> c{~prev.loc[o][p], cur.loc[o][p]};
      if (movable[o]) c.push_back(st.move[o]);
      for (int q : pushes_of[o])
        if (task.pushes[q].from == p) c.push_back(st.push[q]);
      s.addClause(c);
    }
  // Frame: a fluent changes only by a symbolic action that adds or deletes it.
  for (std::size_t f = 0; f < task.fluents.size(); ++f) {
    std::vector<Lit> rise{prev.fluent[f], ~cur.fluent[f]}, fall{~prev.fluent[f], cur.fluent[f]};
    for (std::size_t a = 0; a < task.symbolic_actions.size(); ++a) {
      const SymbolicAction& sa = task.symbolic_actions[a];
      const int fi = static_cast<int>(f);
      if (contains(sa.add, fi)) rise.insert(rise.end(), st.sym[a].begin(), st.sym[a].end());
      else if (contains(sa.del, fi)) fall.insert(fall.end(), st.sym[a].begin(), st.sym[a].end());
    }
    s.addClause(rise);
    s.addClause(fall);
  }
  steps.push_back(std::move(st));

  if (parallel()) encodeParallelStep(t);
  if (gated()) encodeDetourGate(t);
  for (const ConfigConflict& cc : config_conflicts) encodeTransitConflict(cc, t);
  for (const RobotConflict& rc : task.robot_conflicts) encodeRobotTransitConflict(rc, t);
  for (const MotionBlock& b : blocks) encodeBlock(b, t);
}

void Encoder::Impl::encodeDetourGate(int t) {
  std::vector<Lit> c{~step(t).detour, relax};
  for (int f : sources) c.push_back(states[t - 1].conf[f]);
  s.addClause(c);
}

Lit Encoder::Impl::target(int t, int c) {
  Step& st = step(t);
  if (has(st.target[c])) return st.target[c];
  const Lit x = s.newBool(name("T", {{'c', c}, {'t', t}}));
  if (has(st.go[c])) s.addClause({~st.go[c], x});
  for (int a : picks_at_config[c]) s.addClause({~st.pick[a], x});
  for (int q : pushes_at_config[c]) s.addClause({~st.push[q], x});
  for (std::size_t h = 0; h < task.handovers.size(); ++h)
    if (has(st.handover[h]) && task.handovers[h].taker_config == c) s.addClause({~st.handover[h], x});
  for (std::size_t a = 0; a < task.symbolic_actions.size(); ++a) {
    if (held(static_cast<int>(a))) continue;  // reached by a transfer, not a transit
    const std::vector<int>& cs = task.symbolic_actions[a].configs;
    for (std::size_t i = 0; i < cs.size(); ++i)
      if (cs[i] == c) s.addClause({~st.sym[a][i], x});
  }
  st.target[c] = x;
  return x;
}

Lit Encoder::Impl::act(int t, int o) {
  Step& st = step(t);
  if (pushes_of[o].empty()) return st.move[o];
  if (has(st.act[o])) return st.act[o];
  const Lit x = s.newBool(name("Act", {{'o', o}, {'t', t}}));
  std::vector<Lit> def{~x};
  if (movable[o]) {
    def.push_back(st.move[o]);
    s.addClause({~st.move[o], x});
  }
  for (int q : pushes_of[o]) {
    def.push_back(st.push[q]);
    s.addClause({~st.push[q], x});
  }
  s.addClause(def);
  st.act[o] = x;
  return x;
}

// "Step t starts (pick side) or ends (place side) a transfer of o with `grasp` at `config`": a
// pick or place access, or a handover (the taker starts its transfer at the taker config, the
// giver ends its transfer at the giver config). One literal, or an auxiliary literal implied by
// each of several.
Lit Encoder::Impl::transferSide(int t, int o, int grasp, int config, bool pick_side) {
  const std::array<int, 5> key{t, o, grasp, config, pick_side ? 1 : 0};
  if (auto it = transfer_sides.find(key); it != transfer_sides.end()) return it->second;
  const Step& st = step(t);
  std::vector<Lit> lits;
  for (int a : accesses_of[o]) {
    const Access& acc = task.accesses[a];
    const Lit l = pick_side ? st.pick[a] : st.place[a];
    if (has(l) && acc.grasp == grasp && acc.config == config) lits.push_back(l);
  }
  for (int h : handovers_of[o]) {
    const Handover& ho = task.handovers[h];
    if (pick_side ? (ho.taker_grasp == grasp && ho.taker_config == config)
                  : (ho.giver_grasp == grasp && ho.giver_config == config))
      lits.push_back(st.handover[h]);
  }
  Lit side = kNone;
  if (lits.size() == 1) {
    side = lits[0];
  } else if (lits.size() > 1) {
    side = s.newBool(name(pick_side ? "Tp" : "Tq", {{'o', o}, {'g', grasp}, {'c', config}, {'t', t}}));
    for (const Lit& l : lits) s.addClause({~l, side});
  }
  transfer_sides[key] = side;
  return side;
}

// "Step t moves o via a held-object action" (defined exactly), or kNone if it cannot.
Lit Encoder::Impl::viaOf(int t, int o) {
  Step& st = step(t);
  if (auto it = st.via_of.find(o); it != st.via_of.end()) return it->second;
  std::vector<Lit> lits;
  for (std::size_t a = 0; a < task.symbolic_actions.size(); ++a)
    if (task.symbolic_actions[a].held_object == o) lits.insert(lits.end(), st.sym[a].begin(), st.sym[a].end());
  Lit x = kNone;
  if (lits.size() == 1) {
    x = lits[0];
  } else if (lits.size() > 1) {
    x = s.newBool(name("Vo", {{'o', o}, {'t', t}}));
    std::vector<Lit> def{~x};
    for (const Lit& l : lits) {
      s.addClause({~l, x});
      def.push_back(l);
    }
    s.addClause(def);
  }
  st.via_of[o] = x;
  return x;
}

// "Step t moves o via a held-object action at `config`" (-1: at the pick configuration, the
// actions without configs), implied by each such via, or kNone.
Lit Encoder::Impl::viaAt(int t, int o, int config) {
  Step& st = step(t);
  if (auto it = st.via_at.find({o, config}); it != st.via_at.end()) return it->second;
  std::vector<Lit> lits;
  for (std::size_t a = 0; a < task.symbolic_actions.size(); ++a) {
    const SymbolicAction& sa = task.symbolic_actions[a];
    if (sa.held_object != o) continue;
    for (std::size_t i = 0; i < st.sym[a].size(); ++i)
      if ((sa.configs.empty() ? -1 : sa.configs[i]) == config) lits.push_back(st.sym[a][i]);
  }
  Lit x = kNone;
  if (lits.size() == 1) {
    x = lits[0];
  } else if (lits.size() > 1) {
    x = s.newBool(name("Va", {{'o', o}, {'c', config}, {'t', t}}));
    for (const Lit& l : lits) s.addClause({~l, x});
  }
  st.via_at[{o, config}] = x;
  return x;
}

// "In step t, `giver` hands an object to `taker`" (defined exactly), or kNone if it cannot. The
// taker's motions then happen with the giver at its state-t configuration, not its state t-1 one.
Lit Encoder::Impl::gives(int t, int giver, int taker) {
  Step& st = step(t);
  if (auto it = st.gives.find({giver, taker}); it != st.gives.end()) return it->second;
  std::vector<Lit> lits;
  for (std::size_t h = 0; h < task.handovers.size(); ++h) {
    const Handover& ho = task.handovers[h];
    if (has(st.handover[h]) && robotOf(ho.giver_config) == giver && robotOf(ho.taker_config) == taker)
      lits.push_back(st.handover[h]);
  }
  Lit x = kNone;
  if (!lits.empty()) {
    x = s.newBool(name("Gv", {{'r', giver}, {'q', taker}, {'t', t}}));
    std::vector<Lit> def{~x};
    for (const Lit& l : lits) {
      s.addClause({~l, x});
      def.push_back(l);
    }
    s.addClause(def);
  }
  st.gives[{giver, taker}] = x;
  return x;
}

// "In step t, object o is handed over to `taker`" (defined exactly), or kNone: during the
// taker's motions o is in the giver's hand, not at its state t-1 placement.
Lit Encoder::Impl::handedTo(int t, int o, int taker) {
  Step& st = step(t);
  if (auto it = st.handed.find({o, taker}); it != st.handed.end()) return it->second;
  std::vector<Lit> lits;
  for (int h : handovers_of[o])
    if (robotOf(task.handovers[h].taker_config) == taker) lits.push_back(st.handover[h]);
  Lit x = kNone;
  if (!lits.empty()) {
    x = s.newBool(name("Hd", {{'o', o}, {'r', taker}, {'t', t}}));
    std::vector<Lit> def{~x};
    for (const Lit& l : lits) {
      s.addClause({~l, x});
      def.push_back(l);
    }
    s.addClause(def);
  }
  st.handed[{o, taker}] = x;
  return x;
}

// Appends to `clause` the literals of "p does not hold while robot `mover` moves in step t".
void Encoder::Impl::holdsDuringMotion(std::vector<Lit>& clause, const Placed& p, int mover, int t) {
  if (parallel()) {
    clause.push_back(~presentDuringMotion(t, p, mover));
    return;
  }
  clause.push_back(~states[t - 1].loc[p.object][p.placement]);
  const Lit handed = handedTo(t, p.object, mover);
  if (has(handed)) clause.push_back(handed);
}

// Parallel steps: p holds during some motion of the mover if it held before the step (and the
// object is not handed to the mover), or holds after it and the mover does not move the object
// itself (another acting robot may have moved it first).
Lit Encoder::Impl::presentDuringMotion(int t, const Placed& p, int mover) {
  Step& st = step(t);
  const std::array<int, 3> key{p.object, p.placement, mover};
  if (auto it = st.present.find(key); it != st.present.end()) return it->second;
  const Lit x = s.newBool(name("Pr", {{'o', p.object}, {'p', p.placement}, {'r', mover}, {'t', t}}));
  std::vector<Lit> before{~states[t - 1].loc[p.object][p.placement], x};
  const Lit handed = handedTo(t, p.object, mover);
  if (has(handed)) before.push_back(handed);
  s.addClause(before);
  std::vector<Lit> after{~states[t].loc[p.object][p.placement], x};
  const Lit own = involves(t, mover, p.object);
  if (has(own)) after.push_back(own);
  s.addClause(after);
  step(t).present[key] = x;
  return x;
}

// The forall-step conditions of a parallel step that do not depend on learned constraints (those
// are in encodeTransitConflict, encodeRobotTransitConflict and encodeBlock).
void Encoder::Impl::encodeParallelStep(int t) {
  Step& st = step(t);
  const State& prev = states[t - 1];
  const State& cur = states[t];
  const int n_obj = static_cast<int>(task.objects.size());
  // inv[(r, o)], and at most one act per robot: one object it handles, one Go or one push.
  std::vector<std::vector<Lit>> one_act(n_rob);
  for (int o = 0; o < n_obj; ++o) {
    std::vector<std::vector<Lit>> mine(n_rob);
    for (int a : accesses_of[o]) {
      const int r = robotOf(task.accesses[a].config);
      if (has(st.pick[a])) mine[r].push_back(st.pick[a]);
      if (has(st.place[a])) mine[r].push_back(st.place[a]);
    }
    for (int r = 0; r < n_rob; ++r) {
      if (mine[r].empty()) continue;
      const Lit x = s.newBool(name("Inv", {{'r', r}, {'o', o}, {'t', t}}));
      std::vector<Lit> def{~x};
      for (const Lit& l : mine[r]) {
        s.addClause({~l, x});
        def.push_back(l);
      }
      s.addClause(def);
      st.inv[{r, o}] = x;
      one_act[r].push_back(x);
    }
    std::vector<Lit> of_o;
    if (has(st.move[o])) of_o.push_back(st.move[o]);
    for (int q : pushes_of[o]) of_o.push_back(st.push[q]);
    if (of_o.size() > 1) s.addAtMostOne(of_o);
  }
  for (int c = 0; c < task.num_configs; ++c)
    if (has(st.go[c])) one_act[robotOf(c)].push_back(st.go[c]);
  for (std::size_t q = 0; q < task.pushes.size(); ++q)
    if (has(st.push[q])) one_act[robotOf(task.pushes[q].config)].push_back(st.push[q]);
  for (int r = 0; r < n_rob; ++r)
    if (one_act[r].size() > 1) s.addAtMostOne(one_act[r]);
  // Every order of the acts passes through states mixing before and after: overlapping
  // placements and supports must hold across them too.
  for (const PlacementConflict& pc : task.placement_conflicts) {
    if (pc.a.object == pc.b.object) continue;
    s.addClause({~prev.loc[pc.a.object][pc.a.placement], ~cur.loc[pc.b.object][pc.b.placement]});
    s.addClause({~cur.loc[pc.a.object][pc.a.placement], ~prev.loc[pc.b.object][pc.b.placement]});
  }
  for (const SupportRequirement& sr : task.supports) {
    std::vector<Lit> stays{~prev.loc[sr.top.object][sr.top.placement]};
    std::vector<Lit> was{~cur.loc[sr.top.object][sr.top.placement]};
    for (const Placed& p : sr.supports) {
      stays.push_back(cur.loc[p.object][p.placement]);
      was.push_back(prev.loc[p.object][p.placement]);
    }
    s.addClause(stays);
    s.addClause(was);
  }
}

void Encoder::Impl::encodeStateConflict(const ConfigConflict& cc, int t) {
  const State& st = states[t];
  s.addClause({~st.conf[cc.config], ~st.loc[cc.placed.object][cc.placed.placement]});
}

// Where a transit ends (pick or push config, Go target, handover taker config, symbolic action
// config) the robot may not collide with the state before the step.
void Encoder::Impl::encodeTransitConflict(const ConfigConflict& cc, int t) {
  std::vector<Lit> c{~target(t, cc.config)};
  holdsDuringMotion(c, cc.placed, robotOf(cc.config), t);
  s.addClause(c);
  // Nor where a Move stops for a held-object action (nothing else moves in that step).
  for (std::size_t a = 0; a < task.symbolic_actions.size(); ++a) {
      const SymbolicAction& sa = task.symbolic_actions[a];
      if (!held(static_cast<int>(a)) || sa.held_object == cc.placed.object) continue;
      for (std::size_t i = 0; i < sa.configs.size() && i < step(t).sym[a].size(); ++i)
        if (sa.configs[i] == cc.config)
          s.addClause({~step(t).sym[a][i], ~states[t - 1].loc[cc.placed.object][cc.placed.placement]});
    }
  if (!parallel()) return;
  // The robot stands at its configuration before or after the step while another acting robot
  // moves the object, in either order (unless the robot moves the object itself).
  const State& prev = states[t - 1];
  const State& cur = states[t];
  const Lit own = involves(t, robotOf(cc.config), cc.placed.object);
  for (const auto& [at, placed] : {std::pair{&prev, &cur}, std::pair{&cur, &prev}}) {
    std::vector<Lit> cl{~at->conf[cc.config], ~placed->loc[cc.placed.object][cc.placed.placement]};
    if (has(own)) cl.push_back(own);
    s.addClause(cl);
  }
}

// Nor with another robot where that one stands during the transit.
void Encoder::Impl::encodeRobotTransitConflict(const RobotConflict& rc, int t) {
  for (const auto& [mine, other] : {std::pair{rc.config_a, rc.config_b}, std::pair{rc.config_b, rc.config_a}}) {
    const Lit g = gives(t, robotOf(other), robotOf(mine));
    if (!has(g)) {
      s.addClause({~target(t, mine), ~states[t - 1].conf[other]});
    } else {
      s.addClause({~target(t, mine), ~states[t - 1].conf[other], g});
      s.addClause({~target(t, mine), ~states[t].conf[other], ~g});
    }
  }
  if (!parallel()) return;
  // Both robots act (and not in one handover): each one's start and transit end against the
  // other's configuration after the step (the other may have finished first).
  const int ra = robotOf(rc.config_a), rb = robotOf(rc.config_b);
  std::vector<Lit> base{~step(t).acts[ra], ~step(t).acts[rb]};
  for (const Lit& g : {gives(t, ra, rb), gives(t, rb, ra)})
    if (has(g)) base.push_back(g);
  for (const auto& [mine, other] : {std::pair{rc.config_a, rc.config_b}, std::pair{rc.config_b, rc.config_a}})
    for (const Lit& at : {target(t, mine), states[t - 1].conf[mine]}) {
      std::vector<Lit> cl = base;
      cl.push_back(~at);
      cl.push_back(~states[t].conf[other]);
      s.addClause(cl);
    }
}

void Encoder::Impl::encodeBlock(const MotionBlock& b, int t) {
  if (b.from == b.to) return;  // an empty motion is never blocked
  const int mover = robotOf(b.from);
  // Each way step t can make the motion: the literals that select it, and the state whose
  // fluents the motion sees (a Move's second leg after a held-object action: the state after).
  std::vector<std::pair<std::vector<Lit>, const State*>> ways;
  if (b.carried_object < 0) {
    ways.push_back({{~states[t - 1].conf[b.from], ~target(t, b.to)}, &states[t - 1]});
  } else {
    const int o = b.carried_object;
    // The carried object is in the hand, so a blocker naming it never holds during the transfer.
    for (const Placed& p : b.blockers)
      if (p.object == o) return;
    const Lit from = transferSide(t, o, b.carried_grasp, b.from, true);
    const Lit to = transferSide(t, o, b.carried_grasp, b.to, false);
    const Lit via = viaOf(t, o);
    if (has(from) && has(to)) {
      std::vector<Lit> direct{~from, ~to};
      if (has(via)) direct.push_back(via);
      ways.push_back({direct, &states[t - 1]});
      if (const Lit at_pick = viaAt(t, o, -1); has(at_pick)) ways.push_back({{~from, ~to, ~at_pick}, &states[t]});
    }
    // The first leg (pick to the action's configuration) and the second (on to the place); the
    // grasp is the one of the pick or place side.
    if (const Lit at = viaAt(t, o, b.to); has(from) && has(at)) ways.push_back({{~from, ~at}, &states[t - 1]});
    if (const Lit at = viaAt(t, o, b.from); has(at) && has(to)) ways.push_back({{~at, ~to}, &states[t]});
  }
  for (auto& [clause, fluent_state] : ways) {
    for (const Placed& p : b.blockers) holdsDuringMotion(clause, p, mover, t);
    for (const FluentValue& v : b.blocking_fluents)
      clause.push_back(v.value ? ~fluent_state->fluent[v.fluent] : fluent_state->fluent[v.fluent]);
    encodeBlockedWith(std::move(clause), b, mover, t);
  }
}

// Adds `clause` with the other robots of the block where they stand during the mover's motion.
void Encoder::Impl::encodeBlockedWith(std::vector<Lit> clause, const MotionBlock& b, int mover, int t) {
  const State& prev = states[t - 1];
  // Another robot stands at its state t-1 configuration during the mover's motions, unless it is
  // handing an object to the mover in this step: then at its state t one.
  std::vector<std::vector<Lit>> clauses{std::move(clause)};
  for (int c : b.blocking_configs) {
    const Lit g = gives(t, robotOf(c), mover);
    std::vector<std::vector<Lit>> next;
    if (parallel()) {
      // The other robot may also have finished its act first, unless the mover hands it an
      // object in this step (the taker moves after the giver).
      const Lit g2 = gives(t, mover, robotOf(c));
      for (std::vector<Lit> cl : clauses) {
        std::vector<Lit> after = cl;
        cl.push_back(~prev.conf[c]);
        if (has(g)) cl.push_back(g);
        after.push_back(~states[t].conf[c]);
        if (has(g2)) after.push_back(g2);
        next.push_back(std::move(cl));
        next.push_back(std::move(after));
      }
      clauses = std::move(next);
      continue;
    }
    for (std::vector<Lit> cl : clauses) {
      if (!has(g)) {
        cl.push_back(~prev.conf[c]);
        next.push_back(std::move(cl));
        continue;
      }
      std::vector<Lit> during_handover = cl;
      cl.push_back(~prev.conf[c]);
      cl.push_back(g);
      during_handover.push_back(~states[t].conf[c]);
      during_handover.push_back(~g);
      next.push_back(std::move(cl));
      next.push_back(std::move(during_handover));
    }
    clauses = std::move(next);
  }
  for (const std::vector<Lit>& cl : clauses) s.addClause(cl);
}

void Encoder::Impl::addDetourSource(const MotionBlock& b) {
  if (!gated() || b.carried_object >= 0 || b.from == b.to || is_source[b.from]) return;
  is_source[b.from] = true;
  sources.push_back(b.from);
  relax = s.newBool(name("Relax", {{'v', static_cast<int>(sources.size())}}));
  for (int t = 1; t <= horizon(); ++t) encodeDetourGate(t);
}

// Implied by the goal at k, with one action per step and m objects that must act at least once
// (must_act): an object acts at most k - m + 1 times if it must act, k - m times otherwise; and
// "extra" acts (beyond the one an object must make) total at most k - m. X[o] relaxes o's limit
// of must_act[o] acts; the X are limited to k - m in all. An object that acts once goes straight
// to its final placement, so around a cycle of `precedes` some object acts twice: the clause
// over the cycle's X (2- and 3-cycles). See docs/encoding.md.
void Encoder::Impl::encodeCountingBounds(int k, Lit g) {
  const int n_obj = static_cast<int>(task.objects.size());
  const int m = num_must_act;
  if (k < lowerBound()) {
    s.addClause({~g});
    return;
  }
  const int slack = std::max(0, k - m);
  // Literals forced true by g (fresh, so that they constrain only under g).
  std::vector<Lit> forced;
  auto forcedByGoal = [&](std::size_t n) {
    while (forced.size() < n) {
      forced.push_back(s.newBool(name("H", {{'k', k}, {'i', static_cast<int>(forced.size())}})));
      s.addClause({~g, forced.back()});
    }
    return std::vector<Lit>(forced.begin(), forced.begin() + static_cast<long>(n));
  };
  std::vector<Lit> extra(n_obj, kNone);
  std::vector<Lit> all_extra;
  for (int o = 0; o < n_obj; ++o) {
    if (!movable[o] && pushes_of[o].empty()) {
      if (must_act[o]) s.addClause({~g});
      continue;
    }
    std::vector<Lit> acts;
    for (int t = 1; t <= k; ++t) acts.push_back(act(t, o));
    const int must = must_act[o] ? 1 : 0;
    if (must) {
      std::vector<Lit> c{~g};
      c.insert(c.end(), acts.begin(), acts.end());
      s.addClause(c);
    }
    const int bound = slack + must;
    if (bound < k && !parallel()) {
      std::vector<Lit> lits = acts;
      const std::vector<Lit> h = forcedByGoal(static_cast<std::size_t>(k - bound));
      lits.insert(lits.end(), h.begin(), h.end());
      s.addAtMost(lits, k);
    }
    // not X[o] -> at most `must` acts: k - must literals forced by not X[o] fill the sum.
    const Lit x = s.newBool(name("X", {{'o', o}, {'k', k}}));
    extra[o] = x;
    all_extra.push_back(x);
    std::vector<Lit> lits = acts;
    for (int i = 0; i < k - must; ++i) {
      lits.push_back(s.newBool(name("Y", {{'o', o}, {'k', k}, {'i', i}})));
      s.addClause({x, lits.back()});
    }
    s.addAtMost(lits, k);
  }
  const int n_extra = static_cast<int>(all_extra.size());
  if (slack < n_extra && !parallel()) {
    const std::vector<Lit> h = forcedByGoal(static_cast<std::size_t>(n_extra - slack));
    all_extra.insert(all_extra.end(), h.begin(), h.end());
    s.addAtMost(all_extra, n_extra);
  }
  auto cycle = [&](std::initializer_list<int> objs) {
    std::vector<Lit> c{~g};
    for (int o : objs) {
      if (!has(extra[o])) return;  // an object that cannot act: the goal is refuted already
      c.push_back(extra[o]);
    }
    s.addClause(c);
  };
  for (int a = 0; a < n_obj; ++a)
    for (int b = a + 1; b < n_obj; ++b) {
      if (precedes[a][b] && precedes[b][a]) cycle({a, b});
      for (int c = b + 1; c < n_obj; ++c) {
        if (precedes[a][b] && precedes[b][c] && precedes[c][a]) cycle({a, b, c});
        if (precedes[a][c] && precedes[c][b] && precedes[b][a]) cycle({a, b, c});
      }
    }
}

Lit Encoder::Impl::goal(int k) {
  if (auto it = goals.find(k); it != goals.end()) return it->second;
  const Lit g = s.newBool(name("Goal", {{'k', k}}));
  const State& st = states[k];
  for (std::size_t o = 0; o < task.objects.size(); ++o) {
    const ObjectDomain& d = task.objects[o];
    if (d.goal_placements.empty()) continue;
    std::vector<Lit> c{~g};
    for (int p : d.goal_placements) c.push_back(st.loc[o][p]);
    s.addClause(c);
  }
  for (const RobotDomain& r : task.robots) {
    if (r.goal_configs.empty()) continue;
    std::vector<Lit> c{~g};
    for (int cf : r.goal_configs) c.push_back(st.conf[cf]);
    s.addClause(c);
  }
  for (std::size_t f = 0; f < task.fluents.size(); ++f)
    if (task.fluents[f].goal >= 0) s.addClause({~g, task.fluents[f].goal == 1 ? st.fluent[f] : ~st.fluent[f]});
  if (opt.counting_bounds && k >= 1) encodeCountingBounds(k, g);
  goals[k] = g;
  return g;
}

DiscretePlan Encoder::Impl::decode(int k, std::int64_t* scaled, std::vector<int>* step_of) const {
  DiscretePlan plan;
  std::int64_t scaled_sum = 0;
  // Every cost term is added twice: exactly to plan.cost, rounded to the scaled sum.
  auto add = [&](double cost) {
    plan.cost += cost;
    scaled_sum += std::isfinite(cost) && cost >= 0 ? scaledCost(cost) : 0;
  };
  std::vector<int> conf;  // [r]
  for (const RobotDomain& r : task.robots) conf.push_back(r.start_config);
  auto on = [&](const Lit& l) { return has(l) && s.value(l); };
  // A parallel step may hold several acts (of different robots, so their costs do not depend on
  // their order); they are listed in the order of their robots.
  const bool par = parallel();
  if (step_of) step_of->clear();
  for (int t = 1; t <= k; ++t) {
    const Step& st = step(t);
    if (on(st.noop)) continue;
    std::vector<std::pair<int, DiscreteStep>> acts;  // (robot, act)
    bool found = false;
    for (std::size_t o = 0; o < st.move.size() && (par || !found); ++o) {
      if (!on(st.move[o])) continue;
      DiscreteStep ds;
      ds.kind = DiscreteStep::Kind::Move;
      ds.object = static_cast<int>(o);
      for (int a : accesses_of[o]) {
        if (on(st.pick[a])) ds.pick_access = a;
        if (on(st.place[a])) ds.place_access = a;
      }
      for (int h : handovers_of[o])
        if (on(st.handover[h])) ds.handover = h;
      if (ds.pick_access < 0 || ds.place_access < 0)
        throw std::logic_error("Encoder: model moves an object without pick and place accesses");
      const Access& a = task.accesses[ds.pick_access];
      const Access& b = task.accesses[ds.place_access];
      const int r = robotOf(a.config);
      add(task.motionCost(conf[r], a.config));
      add(a.cost);
      for (std::size_t sa = 0; sa < st.sym.size(); ++sa) {
        if (task.symbolic_actions[sa].held_object != static_cast<int>(o)) continue;
        for (std::size_t i = 0; i < st.sym[sa].size(); ++i) {
          if (!on(st.sym[sa][i])) continue;
          const SymbolicAction& held = task.symbolic_actions[sa];
          ds.symbolic = static_cast<int>(sa);
          ds.config = held.configs.empty() ? -1 : held.configs[i];
          add(held.cost);
        }
      }
      if (ds.config >= 0) {
        add(task.motionCost(a.config, ds.config));
        add(task.motionCost(ds.config, b.config));
        add(b.cost);
        conf[r] = b.config;
      } else if (ds.handover >= 0) {
        const Handover& h = task.handovers[ds.handover];
        const int taker = robotOf(h.taker_config);
        add(task.motionCost(a.config, h.giver_config));
        add(h.cost);
        add(task.motionCost(conf[taker], h.taker_config));
        add(task.motionCost(h.taker_config, b.config));
        add(b.cost);
        conf[r] = h.giver_config;
        conf[taker] = b.config;
      } else {
        add(task.motionCost(a.config, b.config));
        add(b.cost);
        conf[r] = b.config;
      }
      acts.emplace_back(r, ds);
      found = true;
    }
    for (std::size_t q = 0; q < st.push.size() && (par || !found); ++q) {
      if (!on(st.push[q])) continue;
      const Push& p = task.pushes[q];
      DiscreteStep ds;
      ds.kind = DiscreteStep::Kind::Push;
      ds.object = p.object;
      ds.push = static_cast<int>(q);
      int& c = conf[robotOf(p.config)];
      add(task.motionCost(c, p.config));
      add(p.cost);
      c = p.config;
      acts.emplace_back(robotOf(p.config), ds);
      found = true;
    }
    for (int c = 0; c < task.num_configs && (par || !found); ++c) {
      if (!on(st.go[c])) continue;
      DiscreteStep ds;
      ds.kind = DiscreteStep::Kind::Go;
      ds.config = c;
      int& cr = conf[robotOf(c)];
      add(task.motionCost(cr, c));
      cr = c;
      acts.emplace_back(robotOf(c), ds);
      found = true;
    }
    for (std::size_t a = 0; a < st.sym.size() && !found; ++a)
      for (std::size_t i = 0; i < st.sym[a].size() && !found; ++i) {
        if (!on(st.sym[a][i]) || held(static_cast<int>(a))) continue;
        const SymbolicAction& sa = task.symbolic_actions[a];
        DiscreteStep ds;
        ds.kind = DiscreteStep::Kind::Symbolic;
        ds.symbolic = static_cast<int>(a);
        add(sa.cost);
        if (!sa.configs.empty()) {
          ds.config = sa.configs[i];
          int& cr = conf[robotOf(ds.config)];
          add(task.motionCost(cr, ds.config));
          cr = ds.config;
        }
        acts.emplace_back(0, ds);
        found = true;
      }
    if (!found) throw std::logic_error("Encoder: model has no action at step " + std::to_string(t));
    std::stable_sort(acts.begin(), acts.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (const auto& [r, ds] : acts) {
      plan.steps.push_back(ds);
      if (step_of) step_of->push_back(t);
    }
  }
  if (scaled) *scaled = scaled_sum;
  return plan;
}

void Encoder::Impl::validateCosts() const {
  auto ok = [](double c) { return std::isfinite(c) && c >= 0; };
  auto fail = [](const std::string& what, double c) {
    throw std::invalid_argument("DiscreteTask: " + what + " has cost " + std::to_string(c) +
                                ": a cost bound needs finite non-negative costs");
  };
  for (std::size_t i = 0; i < task.accesses.size(); ++i)
    if (!ok(task.accesses[i].cost)) fail("access " + std::to_string(i), task.accesses[i].cost);
  for (std::size_t i = 0; i < task.pushes.size(); ++i)
    if (!ok(task.pushes[i].cost)) fail("push " + std::to_string(i), task.pushes[i].cost);
  for (std::size_t i = 0; i < task.handovers.size(); ++i)
    if (!ok(task.handovers[i].cost)) fail("handover " + std::to_string(i), task.handovers[i].cost);
  for (std::size_t i = 0; i < task.symbolic_actions.size(); ++i)
    if (!ok(task.symbolic_actions[i].cost)) fail("symbolic action " + std::to_string(i), task.symbolic_actions[i].cost);
  for (std::size_t i = 0; i < task.motion_cost.size(); ++i)
    if (!ok(task.motion_cost[i]))
      fail("motion " + std::to_string(i / task.num_configs) + " -> " + std::to_string(i % task.num_configs),
           task.motion_cost[i]);
}

// The weighted literals of step t's cost (see the top of this file).
void Encoder::Impl::encodeCosts(int t) {
  Step& st = step(t);
  if (st.costs_encoded) return;
  st.costs_encoded = true;
  auto weigh = [&](Lit l, double cost) {
    const std::int64_t w = scaledCost(cost);
    if (!has(l) || w == 0) return;
    st.cost_lits.push_back(l);
    st.cost_weights.push_back(w);
  };
  const int n_conf = task.num_configs;
  // Where a transit of this step can end, and where a transfer can start and end.
  std::vector<bool> transit_end(n_conf, false);
  std::vector<std::vector<Lit>> starts(n_conf), ends(n_conf);
  for (std::size_t a = 0; a < task.accesses.size(); ++a) {
    const Access& acc = task.accesses[a];
    weigh(st.pick[a], acc.cost);
    weigh(st.place[a], acc.cost);
    if (has(st.pick[a])) {
      transit_end[acc.config] = true;
      starts[acc.config].push_back(st.pick[a]);
    }
    if (has(st.place[a])) ends[acc.config].push_back(st.place[a]);
  }
  for (std::size_t h = 0; h < task.handovers.size(); ++h) {
    if (!has(st.handover[h])) continue;
    const Handover& ho = task.handovers[h];
    weigh(st.handover[h], ho.cost);
    transit_end[ho.taker_config] = true;
    starts[ho.taker_config].push_back(st.handover[h]);
    ends[ho.giver_config].push_back(st.handover[h]);
  }
  for (std::size_t q = 0; q < task.pushes.size(); ++q) {
    if (!has(st.push[q])) continue;
    weigh(st.push[q], task.pushes[q].cost);
    transit_end[task.pushes[q].config] = true;
  }
  for (int c = 0; c < n_conf; ++c)
    if (has(st.go[c])) transit_end[c] = true;
  for (std::size_t a = 0; a < task.symbolic_actions.size(); ++a) {
    const SymbolicAction& sa = task.symbolic_actions[a];
    for (std::size_t i = 0; i < st.sym[a].size(); ++i) {
      weigh(st.sym[a][i], sa.cost);
      if (!sa.configs.empty() && !held(static_cast<int>(a))) transit_end[sa.configs[i]] = true;
    }
  }
  if (task.motion_cost.empty()) return;
  const State& prev = states[t - 1];
  for (int c2 = 0; c2 < n_conf; ++c2) {
    if (!transit_end[c2]) continue;
    for (int c1 : configs_of[robotOf(c2)]) {
      if (scaledCost(task.motionCost(c1, c2)) == 0) continue;  // c1 == c2 too: decode charges it
      const Lit x = s.newBool(name("TC", {{'c', c1}, {'d', c2}, {'t', t}}));
      s.addClause({~prev.conf[c1], ~target(t, c2), x});
      weigh(x, task.motionCost(c1, c2));
    }
  }
  // One literal per side and configuration (an auxiliary one if several actions imply it).
  auto side = [&](std::vector<Lit>& lits, const char* kind, int c) {
    if (lits.size() <= 1) return lits.empty() ? kNone : lits[0];
    const Lit x = s.newBool(name(kind, {{'c', c}, {'t', t}}));
    for (const Lit& l : lits) s.addClause({~l, x});
    return x;
  };
  std::vector<Lit> start(n_conf, kNone), end(n_conf, kNone);
  for (int c = 0; c < n_conf; ++c) {
    start[c] = side(starts[c], "Ts", c);
    end[c] = side(ends[c], "Te", c);
  }
  for (int c1 = 0; c1 < n_conf; ++c1) {
    if (!has(start[c1])) continue;
    for (int c2 : configs_of[robotOf(c1)]) {
      if (!has(end[c2]) || scaledCost(task.motionCost(c1, c2)) == 0) continue;
      const Lit x = s.newBool(name("TR", {{'c', c1}, {'d', c2}, {'t', t}}));
      std::vector<Lit> direct{~start[c1], ~end[c2], x};
      if (has(st.via_legs)) direct.push_back(st.via_legs);
      s.addClause(direct);
      weigh(x, task.motionCost(c1, c2));
    }
  }
  // A Move via a held-object action at a configuration: its two legs instead (nothing else
  // happens in that step, so start and end are the via's pick and place).
  for (std::size_t a = 0; a < task.symbolic_actions.size(); ++a) {
    const SymbolicAction& sa = task.symbolic_actions[a];
    if (!held(static_cast<int>(a))) continue;
    for (std::size_t i = 0; i < sa.configs.size() && i < st.sym[a].size(); ++i) {
      const int cv = sa.configs[i];
      for (int c : configs_of[sa.held_robot]) {
        if (has(start[c]) && scaledCost(task.motionCost(c, cv)) > 0) {
          const Lit x = s.newBool(name("TV", {{'c', c}, {'d', cv}, {'t', t}}));
          s.addClause({~start[c], ~st.sym[a][i], x});
          weigh(x, task.motionCost(c, cv));
        }
        if (has(end[c]) && scaledCost(task.motionCost(cv, c)) > 0) {
          const Lit x = s.newBool(name("TW", {{'c', cv}, {'d', c}, {'t', t}}));
          s.addClause({~st.sym[a][i], ~end[c], x});
          weigh(x, task.motionCost(cv, c));
        }
      }
    }
  }
}

Encoder::Encoder(const DiscreteTask& task, SmtBackend& backend, EncoderOptions options)
    : impl_(std::make_unique<Impl>(task, backend, options)) {
  stats_.variables = backend.numVars();
}

Encoder::~Encoder() = default;

int Encoder::lowerBound() const { return impl_->lowerBound(); }

std::int64_t scaledCost(double cost) {
  if (!std::isfinite(cost) || cost < 0)
    throw std::invalid_argument("scaledCost: cost " + std::to_string(cost) + " is negative or not finite");
  const double units = std::round(cost / kCostResolution);
  if (units > 1e15) throw std::invalid_argument("scaledCost: cost " + std::to_string(cost) + " is too large");
  return static_cast<std::int64_t>(units);
}

SolveOutcome Encoder::solve(int horizon, std::chrono::steady_clock::time_point deadline) {
  return solveImpl(horizon, nullptr, deadline);
}

SolveOutcome Encoder::solveWithCostBelow(int horizon, std::int64_t scaled_bound,
                                         std::chrono::steady_clock::time_point deadline) {
  return solveImpl(horizon, &scaled_bound, deadline);
}

SolveOutcome Encoder::solveImpl(int horizon, const std::int64_t* scaled_bound,
                                std::chrono::steady_clock::time_point deadline) {
  if (horizon < 0) throw std::invalid_argument("Encoder::solve: negative horizon");
  Impl& im = *impl_;
  im.encodeUpTo(horizon);
  const Lit g = im.goal(horizon);
  std::vector<Lit> assumptions = im.assumptions(g);
  if (scaled_bound) {
    if (!im.costs_validated) {
      im.validateCosts();
      im.costs_validated = true;
    }
    // sum <= bound - 1. A weight above that is clamped to it + 1: still too much on its own, and
    // the sum stays far from INT_MAX.
    const std::int64_t at_most = *scaled_bound - 1;
    std::vector<Lit> lits;
    std::vector<int> weights;
    if (at_most >= 0) {
      if (at_most >= INT_MAX / 2) throw std::invalid_argument("Encoder::solveWithCostBelow: bound too large");
      for (int t = 1; t <= horizon; ++t) {
        im.encodeCosts(t);
        const Impl::Step& st = im.step(t);
        for (std::size_t i = 0; i < st.cost_lits.size(); ++i) {
          lits.push_back(st.cost_lits[i]);
          weights.push_back(static_cast<int>(std::min(st.cost_weights[i], at_most + 1)));
        }
      }
      std::int64_t total = 0;
      for (int w : weights) total += w;
      if (total > INT_MAX) throw std::invalid_argument("Encoder::solveWithCostBelow: cost terms sum past INT_MAX");
    }
    const Lit bound_lit = im.s.newBool(name("CostBelow", {{'k', horizon}, {'i', stats_.cost_bounds}}));
    im.s.addWeightedAtMost(lits, weights, static_cast<int>(std::max<std::int64_t>(at_most, -1)), bound_lit);
    assumptions.push_back(bound_lit);
    ++stats_.cost_bounds;
    int n = 0;
    for (int t = 1; t <= im.horizon(); ++t) n += static_cast<int>(im.step(t).cost_lits.size());
    stats_.cost_literals = n;
  }
  stats_.horizon = im.horizon();
  stats_.variables = im.s.numVars();

  const auto start = std::chrono::steady_clock::now();
  const SmtResult r = im.s.solve(assumptions, deadline);
  SolveOutcome out;
  out.solve_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ++stats_.solver_calls;
  stats_.solve_time_s += out.solve_time_s;
  switch (r) {
    case SmtResult::Sat:
      out.status = SolveStatus::Sat;
      out.plan = im.decode(horizon, &out.scaled_cost, &out.step_of);
      break;
    case SmtResult::Unsat:
      out.status = SolveStatus::Unsat;
      break;
    case SmtResult::Unknown:
      out.status = SolveStatus::Timeout;
      break;
  }
  return out;
}

void Encoder::addMotionBlock(const MotionBlock& block) {
  const DiscreteTask& task = impl_->task;
  validateConfig(task, block.from, "motion block");
  validateConfig(task, block.to, "motion block");
  require(task.config_robot[block.from] == task.config_robot[block.to],
          "motion block: from and to are configurations of different robots");
  require(block.carried_object < static_cast<int>(task.objects.size()), "motion block: carried object out of range");
  for (const Placed& p : block.blockers) validatePlaced(task, p, "motion block blocker");
  for (int c : block.blocking_configs) {
    validateConfig(task, c, "motion block blocking config");
    require(task.config_robot[c] != task.config_robot[block.from], "motion block: a blocking config of the mover");
  }
  for (const FluentValue& v : block.blocking_fluents) validateFluent(task, v.fluent, "motion block");
  impl_->blocks.push_back(block);
  for (int t = 1; t <= impl_->horizon(); ++t) impl_->encodeBlock(block, t);
  impl_->addDetourSource(block);
  ++stats_.learned_constraints;
  stats_.variables = impl_->s.numVars();
}

void Encoder::addConfigConflict(const ConfigConflict& conflict) {
  validateConfig(impl_->task, conflict.config, "config conflict");
  validatePlaced(impl_->task, conflict.placed, "config conflict");
  impl_->config_conflicts.push_back(conflict);
  for (int t = 1; t <= impl_->horizon(); ++t) {
    impl_->encodeStateConflict(conflict, t);
    impl_->encodeTransitConflict(conflict, t);
  }
  ++stats_.learned_constraints;
  stats_.variables = impl_->s.numVars();
}

std::string Encoder::toSmtLib2(int horizon) {
  if (horizon < 0) throw std::invalid_argument("Encoder::toSmtLib2: negative horizon");
  impl_->encodeUpTo(horizon);
  const Lit g = impl_->goal(horizon);
  stats_.horizon = impl_->horizon();
  stats_.variables = impl_->s.numVars();
  return impl_->s.toSmtLib2(impl_->assumptions(g));
}

}  // namespace weave::encoder
