#include "multi_robot_solver.h"


#include <algorithm>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "solve_run.h"
#include "weave/encoder/encoder.h"
#include "weave/placement_graph/multi_robot_graph.h"
#include "weave/solver/refinement_loop.h"
#include "weave/solver/symbolic_binding.h"

namespace weave {
namespace {

using encoder::DiscreteStep;
using encoder::Placed;
using geometry::PlanarConfig;
using geometry::PlanarStatus;
using placement_graph::MultiRobotGraph;


// One motion of one robot: the other robots stand at `others` (configurations), `held` is an
// object another robot holds out at a handover (index into task.handovers, or -1), `conditional`
// the obstacles bound to fluents that are present (indices into MultiRobotGraph::conditional).
struct Query {
  int from = -1, to = -1, carried = -1, grasp = -1;
  std::vector<Placed> present;
  std::vector<int> others;
  int held_handover = -1;
  std::vector<int> conditional;
  auto key() const { return std::make_tuple(from, to, carried, grasp, present, others, held_handover, conditional); }
};

struct Answer {
  bool found = false, timed_out = false;
  std::vector<Eigen::Vector3d> path;
  encoder::MotionBlock block;
  bool conflict = false;  // block is a configuration conflict: (block.to or from) with blockers
  // Implied by the block: the same block between configurations joined to `from` and to `to` by
  // straight motions with only the blockers present (else from -> x -> y -> to would be a way
  // through them), and for a transit, the transfers between them (a carried object only adds
  // volume), as in refinement_loop.cpp.
  std::vector<encoder::MotionBlock> implied;
  encoder::ConfigConflict config_conflict;
};

// The composed robot (a robot and what it carries) planned among the objects where the plan
// has them and the other robots' bodies at their configurations.
class MultiOracle {
 public:
  MultiOracle(MultiRobotGraph& g, std::function<void(const std::string&)> log) : g_(g), log_(std::move(log)) {}

  Answer motion(const Query& q, Clock::time_point deadline, PlanStatistics& stats) {
    const int r = g_.robotOf(q.from);
    auto& rg = g_.robots[r];
    geometry::PlanarQuery pq;
    pq.start = g_.configs[q.from].q;
    pq.goal = g_.configs[q.to].q;
    std::map<int, Placed> placed_of;
    std::map<int, int> config_of;
    for (const Placed& p : q.present) {
      const int body = rg.placement_body[p.object][p.placement];
      pq.present.push_back(body);
      placed_of[body] = p;
    }
    for (int c : q.others) {
      const int body = g_.configBody(r, c);
      pq.present.push_back(body);
      config_of[body] = c;
    }
    std::map<int, int> conditional_of;
    for (int k : q.conditional) {
      const int body = rg.conditional_body[k];
      pq.present.push_back(body);
      conditional_of[body] = k;
    }
    int held_body = -1;
    if (q.held_handover >= 0) {
      held_body = heldBody(r, q.held_handover);
      pq.present.push_back(held_body);
    }
    if (q.carried >= 0) pq.carried = g_.carried(r, q.carried, q.grasp);
    const geometry::PlanarResult res = rg.planner->plan(pq, deadline);
    ++stats.motion_calls;
    stats.motion_planner_calls += res.planner_calls;
    stats.motion_time_s += res.planning_time_s;
    if (log_) {
      // Each query, for profiling: a blocked one usually runs every planner attempt to its budget.
      const char* status = res.status == PlanarStatus::Found          ? "found"
                           : res.status == PlanarStatus::Blocked      ? "blocked"
                           : res.status == PlanarStatus::InvalidStart ? "invalid start"
                           : res.status == PlanarStatus::InvalidGoal  ? "invalid goal"
                                                                      : "timeout";
      std::ostringstream s;
      s << "  motion " << q.from << " -> " << q.to << " of " << g_.problem->robots[r].name;
      if (q.carried >= 0) s << " carrying " << g_.task.objects[q.carried].name;
      s << ": " << status << ", " << res.planner_calls << " planner runs, " << res.planning_time_s << " s";
      log_(s.str());
    }
    Answer a;
    if (res.status == PlanarStatus::Timeout) {
      a.timed_out = true;
      return a;
    }
    if (res.status == PlanarStatus::Found) {
      a.found = true;
      a.path = res.path;
      return a;
    }
    a.block.from = q.from;
    a.block.to = q.to;
    a.block.carried_object = q.carried;
    a.block.carried_grasp = q.grasp;
    for (int b : res.blockers) {
      if (placed_of.count(b)) a.block.blockers.push_back(placed_of.at(b));
      if (config_of.count(b)) a.block.blocking_configs.push_back(config_of.at(b));
      // An obstacle bound to a fluent blocks while the fluent keeps the value that makes it present.
      if (conditional_of.count(b)) {
        const placement_graph::FluentValue& absent = g_.conditional[conditional_of.at(b)].absent_when;
        a.block.blocking_fluents.push_back({absent.fluent, !absent.value});
      }
      // The held object is where the giver holds it: its configuration stands for it (an
      // over-approximation: the same block is learned for the giver standing there empty-handed).
      if (b == held_body) a.block.blocking_configs.push_back(g_.task.handovers[q.held_handover].giver_config);
    }
    std::sort(a.block.blocking_configs.begin(), a.block.blocking_configs.end());
    a.block.blocking_configs.erase(std::unique(a.block.blocking_configs.begin(), a.block.blocking_configs.end()),
                                   a.block.blocking_configs.end());
    auto& fl = a.block.blocking_fluents;
    std::sort(fl.begin(), fl.end(), [](const auto& x, const auto& y) { return std::tie(x.fluent, x.value) < std::tie(y.fluent, y.value); });
    fl.erase(std::unique(fl.begin(), fl.end()), fl.end());
    const bool endpoint = res.status == PlanarStatus::InvalidStart || res.status == PlanarStatus::InvalidGoal;
    if (endpoint && q.carried < 0 && a.block.blocking_configs.empty() && fl.empty() && a.block.blockers.size() == 1) {
      a.conflict = true;
      a.config_conflict = {res.status == PlanarStatus::InvalidStart ? q.from : q.to, a.block.blockers.front()};
    }
    if (res.status == PlanarStatus::Blocked && held_body < 0) implyBlocks(r, res.blockers, pq.carried, a);
    return a;
  }

 private:
  int heldBody(int r, int h) {
    const auto key = std::make_pair(r, h);
    auto it = held_.find(key);
    if (it != held_.end()) return it->second;
    const int o = g_.task.handovers[h].object;
    const int body = g_.robots[r].planner->addPlacementBody(g_.problem->objects[o].name + "@handover" + std::to_string(h),
                                                            {{g_.problem->objects[o].shape, Isometry3d::Identity()}},
                                                            g_.handovers[h].X_WO);
    held_[key] = body;
    return body;
  }

  void implyBlocks(int r, const std::vector<int>& bodies, const std::optional<geometry::CarriedBody>& carried, Answer& a) {
    auto& planner = *g_.robots[r].planner;
    std::vector<int> A{a.block.from}, B{a.block.to};
    for (int c = 0; c < g_.task.num_configs; ++c) {
      if (g_.robotOf(c) != r || c == a.block.from || c == a.block.to) continue;
      if (planner.isMotionValid(g_.configs[a.block.from].q, g_.configs[c].q, bodies, carried)) A.push_back(c);
      else if (planner.isMotionValid(g_.configs[a.block.to].q, g_.configs[c].q, bodies, carried)) B.push_back(c);
    }
    auto add = [&](int from, int to, int object, int grasp) {
      if (from == to || (from == a.block.from && to == a.block.to && object == a.block.carried_object)) return;
      encoder::MotionBlock b = a.block;
      b.from = from;
      b.to = to;
      b.carried_object = object;
      b.carried_grasp = grasp;
      a.implied.push_back(b);
    };
    for (int x : A)
      for (int y : B) {
        add(x, y, a.block.carried_object, a.block.carried_grasp);
        add(y, x, a.block.carried_object, a.block.carried_grasp);
      }
    if (a.block.carried_object >= 0) return;
    std::set<int> in_a(A.begin(), A.end()), in_b(B.begin(), B.end());
    for (const encoder::Access& pick : g_.task.accesses) {
      const bool pa = in_a.count(pick.config) > 0, pb = in_b.count(pick.config) > 0;
      if (!pa && !pb) continue;
      bool in_hand_blocks = false;
      for (const Placed& p : a.block.blockers) in_hand_blocks = in_hand_blocks || p.object == pick.object;
      if (in_hand_blocks) continue;
      for (const encoder::Access& place : g_.task.accesses)
        if (place.object == pick.object && place.grasp == pick.grasp && place.config != pick.config &&
            ((pa && in_b.count(place.config)) || (pb && in_a.count(place.config))))
          add(pick.config, place.config, pick.object, pick.grasp);
    }
  }

  MultiRobotGraph& g_;
  std::function<void(const std::string&)> log_;
  std::map<std::pair<int, int>, int> held_;
};

struct Refined {
  bool timed_out = false;
  std::vector<encoder::MotionBlock> blocks;
  std::vector<encoder::ConfigConflict> conflicts;
  std::vector<encoder::MotionBlock> implied;  // by the blocks, for other motions
  std::vector<std::vector<Eigen::Vector3d>> paths;  // in the order of the plan's motions
};

// Replays a discrete plan (the semantics of placement_graph/discrete_task.h): during a step only
// the acting robot(s) move; in a handover the giver picks and carries to its handover
// configuration, the taker comes to its own, takes the object and carries it to the place access.
// The acts of one parallel step (the same step_of entry, docs/encoding.md "Parallel steps") are
// replayed in the plan's order, each motion among the other acts' robots and objects in both
// their before and after states, so that any order of them is valid.
class MultiRefiner {
 public:
  MultiRefiner(MultiRobotGraph& g, MultiOracle& oracle, PlanStatistics& stats) : g_(g), oracle_(oracle), stats_(stats) {}

  Refined refine(const encoder::DiscretePlan& plan, const std::vector<int>& step_of, Clock::time_point deadline) {
    Refined out;
    const encoder::DiscreteTask& t = g_.task;
    std::vector<int> loc, conf;
    for (const auto& o : t.objects) loc.push_back(o.initial_placement);
    for (const auto& r : t.robots) conf.push_back(r.start_config);
    fluents_.clear();
    for (const auto& f : t.fluents) fluents_.push_back(f.initial);
    if (step_of.size() != plan.steps.size()) throw std::logic_error("MultiRefiner: step_of does not match the plan");
    for (std::size_t i = 0; i < plan.steps.size(); ++i) {
      const DiscreteStep& step = plan.steps[i];
      if (i == 0 || step_of[i] != step_of[i - 1]) step_conf_ = conf;
      extra_present_.clear();
      extra_others_.clear();
      for (std::size_t j = 0; j < plan.steps.size(); ++j)
        if (j != i && step_of[j] == step_of[i]) addBothStates(plan.steps[j]);
      if (step.kind == DiscreteStep::Kind::Move) {
        const encoder::Access& a = t.accesses[step.pick_access];
        const encoder::Access& b = t.accesses[step.place_access];
        const int r1 = g_.robotOf(a.config);
        if (step.handover >= 0 && step.symbolic >= 0)
          throw std::logic_error("a Move via a held-object action with a handover, which the encoder never offers");
        motion(conf[r1], a.config, loc, conf, -1, -1, -1, deadline, out);
        if (step.handover < 0 && step.symbolic >= 0) {
          // Via a held-object action: leg 1 to where it happens (none at the pick config) in the
          // scene before the step, its effects, leg 2 in the scene after them.
          const int via = step.config >= 0 ? step.config : a.config;
          if (step.config >= 0) motion(a.config, via, loc, conf, a.object, a.grasp, -1, deadline, out);
          applyEffects(t.symbolic_actions[step.symbolic]);
          motion(via, b.config, loc, conf, a.object, a.grasp, -1, deadline, out);
          conf[r1] = b.config;
        } else if (step.handover < 0) {
          motion(a.config, b.config, loc, conf, a.object, a.grasp, -1, deadline, out);
          conf[r1] = b.config;
        } else {
          const encoder::Handover& h = t.handovers[step.handover];
          const int r2 = g_.robotOf(h.taker_config);
          motion(a.config, h.giver_config, loc, conf, a.object, a.grasp, -1, deadline, out);
          conf[r1] = h.giver_config;
          motion(conf[r2], h.taker_config, loc, conf, a.object, -1, step.handover, deadline, out);
          motion(h.taker_config, b.config, loc, conf, a.object, h.taker_grasp, -1, deadline, out);
          conf[r2] = b.config;
        }
        loc[a.object] = b.placement;
      } else if (step.kind == DiscreteStep::Kind::Go) {
        const int r = g_.robotOf(step.config);
        motion(conf[r], step.config, loc, conf, -1, -1, -1, deadline, out);
        conf[r] = step.config;
      } else if (step.kind == DiscreteStep::Kind::Symbolic) {
        // Its robot transits to where the action happens, in the scene before its effects.
        if (step.config >= 0) {
          const int r = g_.robotOf(step.config);
          motion(conf[r], step.config, loc, conf, -1, -1, -1, deadline, out);
          conf[r] = step.config;
        }
        applyEffects(t.symbolic_actions[step.symbolic]);
      } else {
        throw std::logic_error("a multi-robot plan has a push step, which the graph never offers");
      }
      if (out.timed_out) return out;
    }
    return out;
  }

 private:
  void applyEffects(const encoder::SymbolicAction& sa) { sa.applyTo(fluents_); }

  // The robots and object of another act of the same parallel step, before and after it.
  void addBothStates(const DiscreteStep& other) {
    const encoder::DiscreteTask& t = g_.task;
    auto robotAt = [&](int r, int after) {
      extra_others_.push_back(step_conf_[r]);
      extra_others_.push_back(after);
    };
    if (other.kind == DiscreteStep::Kind::Go) {
      robotAt(g_.robotOf(other.config), other.config);
      return;
    }
    if (other.kind != DiscreteStep::Kind::Move) return;  // symbolic actions are alone in their step
    const encoder::Access& a = t.accesses[other.pick_access];
    const encoder::Access& b = t.accesses[other.place_access];
    extra_present_.push_back({a.object, a.placement});
    extra_present_.push_back({b.object, b.placement});
    if (other.handover < 0) {
      robotAt(g_.robotOf(a.config), b.config);
    } else {
      const encoder::Handover& h = t.handovers[other.handover];
      robotAt(g_.robotOf(a.config), h.giver_config);
      robotAt(g_.robotOf(h.taker_config), b.config);
    }
  }

  // `object` is in a hand (carried with `grasp`, or held out by the giver at handover `held`).
  void motion(int from, int to, const std::vector<int>& loc, const std::vector<int>& conf, int object, int grasp, int held,
              Clock::time_point deadline, Refined& out) {
    if (out.timed_out) return;
    if (from == to) {
      out.paths.push_back({});
      return;
    }
    Query q;
    q.from = from;
    q.to = to;
    q.carried = grasp >= 0 ? object : -1;
    q.grasp = grasp;
    q.held_handover = held;
    for (std::size_t o = 0; o < loc.size(); ++o)
      if (static_cast<int>(o) != object) q.present.push_back({static_cast<int>(o), loc[o]});
    const int r = g_.robotOf(from);
    for (std::size_t k = 0; k < conf.size(); ++k)
      if (static_cast<int>(k) != r) q.others.push_back(conf[k]);
    if (!extra_present_.empty() || !extra_others_.empty()) {
      // A parallel step: the other acts' objects and robots in both states (never this act's own).
      for (const Placed& p : extra_present_)
        if (p.object != object) q.present.push_back(p);
      for (int c : extra_others_)
        if (g_.robotOf(c) != r) q.others.push_back(c);
      std::sort(q.present.begin(), q.present.end());
      q.present.erase(std::unique(q.present.begin(), q.present.end()), q.present.end());
      q.others.erase(std::remove_if(q.others.begin(), q.others.end(), [&](int c) { return g_.robotOf(c) == r; }),
                     q.others.end());
    }
    std::sort(q.others.begin(), q.others.end());
    q.others.erase(std::unique(q.others.begin(), q.others.end()), q.others.end());
    for (std::size_t k = 0; k < g_.conditional.size(); ++k)
      if (g_.conditional[k].presentIn(fluents_)) q.conditional.push_back(static_cast<int>(k));
    auto it = cache_.find(q.key());
    Answer a;
    if (it != cache_.end()) {
      ++stats_.motion_cache_hits;
      a = it->second;
    } else {
      a = oracle_.motion(q, deadline, stats_);
      if (a.timed_out) {
        out.timed_out = true;
        return;
      }
      cache_[q.key()] = a;
    }
    out.paths.push_back(a.path);
    if (a.found) return;
    if (a.conflict) {
      out.conflicts.push_back(a.config_conflict);
    } else {
      out.blocks.push_back(a.block);
      out.implied.insert(out.implied.end(), a.implied.begin(), a.implied.end());
    }
  }

  MultiRobotGraph& g_;
  MultiOracle& oracle_;
  PlanStatistics& stats_;
  std::map<decltype(Query{}.key()), Answer> cache_;
  std::vector<bool> fluents_;  // during refine: the fluents in the state before the current step
  // During refine, parallel steps: the configurations at the start of the current step, and the
  // other acts' objects (old and new placements) and robots (before and after configurations).
  std::vector<int> step_conf_;
  std::vector<Placed> extra_present_;
  std::vector<int> extra_others_;
};

// Each action's `step` is its encoded step (step_of): the acts of a parallel step share it.
std::vector<PlanAction> actionsOf(const MultiRobotGraph& g, const encoder::DiscretePlan& plan,
                                  const std::vector<int>& step_of,
                                  const std::vector<std::vector<Eigen::Vector3d>>& paths) {
  const encoder::DiscreteTask& t = g.task;
  const Problem& p = *g.problem;
  std::vector<PlanAction> actions;
  std::vector<Isometry3d> X_WO;
  for (const auto& o : g.objects) X_WO.push_back(o.placements[0].X_WO);
  std::vector<int> conf;
  for (const auto& r : t.robots) conf.push_back(r.start_config);
  std::size_t path = 0;
  int step_no = 0;
  auto name = [&](int config) -> const std::string& { return p.robots[g.robotOf(config)].name; };
  auto symbolic = [&](const DiscreteStep& step) {
    PlanAction s;
    s.type = ActionType::Symbolic;
    s.step = step_no;
    s.symbolic = t.symbolic_actions[step.symbolic].name;
    s.cost = t.symbolic_actions[step.symbolic].cost;
    return s;
  };
  for (std::size_t i = 0; i < plan.steps.size(); ++i) {
    const DiscreteStep& step = plan.steps[i];
    step_no = step_of[i];
    if (step.kind == DiscreteStep::Kind::Go) {
      const int r = g.robotOf(step.config);
      actions.push_back(motionAction(ActionType::Transit, step_no, name(step.config), paths[path++], g.configs[conf[r]].q));
      conf[r] = step.config;
      continue;
    }
    if (step.kind == DiscreteStep::Kind::Symbolic) {
      PlanAction s = symbolic(step);
      if (step.config >= 0) {
        const int r = g.robotOf(step.config);
        actions.push_back(motionAction(ActionType::Transit, step_no, name(step.config), paths[path++], g.configs[conf[r]].q));
        conf[r] = step.config;
        s.robot = name(step.config);
        s.base = g.configs[step.config].q;
      }
      actions.push_back(s);
      continue;
    }
    const encoder::Access& a = t.accesses[step.pick_access];
    const encoder::Access& b = t.accesses[step.place_access];
    const placement_graph::ObjectGraph& og = g.objects[a.object];
    const int r1 = g.robotOf(a.config);
    const placement_graph::GraspInfo& grasp = g.robots[r1].grasps[a.object][a.grasp];
    actions.push_back(motionAction(ActionType::Transit, step_no, name(a.config), paths[path++], g.configs[conf[r1]].q));
    PlanAction pick = pickAction(step_no, name(a.config), p.objects[a.object].name, grasp.name, grasp.X_BO_carry,
                                 X_WO[a.object], og.placements[a.placement].label);
    pick.base = g.configs[a.config].q;
    actions.push_back(pick);
    int last_config = a.config;  // of the robot that places
    const placement_graph::GraspInfo* place_grasp = &grasp;
    if (step.handover < 0 && step.symbolic >= 0) {
      // Via a held-object action: transfer to where it happens, the action, transfer on.
      const int via = step.config >= 0 ? step.config : a.config;
      if (step.config >= 0)
        actions.push_back(
            carrying(motionAction(ActionType::Transfer, step_no, pick.robot, paths[path++], g.configs[a.config].q), pick));
      PlanAction s = symbolic(step);
      s.robot = pick.robot;
      s.base = g.configs[via].q;
      s.object = pick.object;  // plan.json "holding"
      actions.push_back(s);
      actions.push_back(
          carrying(motionAction(ActionType::Transfer, step_no, pick.robot, paths[path++], g.configs[via].q), pick));
      conf[r1] = b.config;
    } else if (step.handover < 0) {
      actions.push_back(
          carrying(motionAction(ActionType::Transfer, step_no, pick.robot, paths[path++], g.configs[a.config].q), pick));
      conf[r1] = b.config;
    } else {
      const encoder::Handover& h = t.handovers[step.handover];
      const int r2 = g.robotOf(h.taker_config);
      actions.push_back(
          carrying(motionAction(ActionType::Transfer, step_no, pick.robot, paths[path++], g.configs[a.config].q), pick));
      conf[r1] = h.giver_config;
      actions.push_back(motionAction(ActionType::Transit, step_no, name(h.taker_config), paths[path++], g.configs[conf[r2]].q));
      const placement_graph::GraspInfo& tg = g.robots[r2].grasps[a.object][h.taker_grasp];
      PlanAction hand;
      hand.type = ActionType::Handover;
      hand.step = step_no;
      hand.robot = name(h.taker_config);
      hand.giver = pick.robot;
      hand.object = pick.object;
      hand.grasp = tg.name;
      hand.X_BO = tg.X_BO_carry;
      hand.base = g.configs[h.taker_config].q;
      const PlanarConfig& qg = g.configs[h.giver_config].q;
      hand.X_WO = geometry::poseFromPlanar(qg.x(), qg.y(), qg.z()) * grasp.X_BO_carry;
      actions.push_back(hand);
      PlanAction transfer2 = motionAction(ActionType::Transfer, step_no, hand.robot, paths[path++], g.configs[h.taker_config].q);
      transfer2.object = pick.object;
      transfer2.grasp = tg.name;
      transfer2.X_BO = tg.X_BO_carry;
      actions.push_back(transfer2);
      conf[r2] = b.config;
      place_grasp = &tg;
    }
    (void)last_config;
    PlanAction place;
    place.type = ActionType::Place;
    place.step = step_no;
    place.robot = name(b.config);
    place.object = pick.object;
    place.grasp = place_grasp->name;
    place.X_BO = place_grasp->X_BO_carry;
    place.base = g.configs[b.config].q;
    place.X_WO = og.placements[b.placement].X_WO;
    if (og.symmetric) {
      const Eigen::Vector3d& base = g.configs[b.config].q;
      place.X_WO.linear() = Eigen::AngleAxisd(base.z(), Eigen::Vector3d::UnitZ()) * place_grasp->X_BO_carry.linear();
    }
    place.placement = og.placements[b.placement].label;
    actions.push_back(place);
    X_WO[a.object] = place.X_WO;
  }
  return actions;
}

}  // namespace

SolveResult solveMultiRobot(const Problem& problem, const SolverOptions& options) {
  SolveRun run(problem, options);
  const Clock::time_point t0 = run.t0, deadline = run.deadline;
  Plan& plan = run.result.plan;
  PlanStatistics& stats = plan.stats;
  auto finish = [&](SolveStatus status, std::string reason) { return run.finish(status, std::move(reason)); };
  auto log = [&](const std::string& line) {
    if (options.log) options.log(line);
  };
  placement_graph::PlacementGraphOptions graph_options = options.graph;
  graph_options.seed = options.seed;
  graph_options.planner.seed = options.seed;
  const SymbolicBinding binding = bindSymbolic(problem);  // throws ProblemError
  if (!binding.infeasible_reason.empty()) return finish(SolveStatus::Infeasible, binding.infeasible_reason);
  MultiRobotGraph graph = placement_graph::buildMultiRobotGraph(problem, graph_options, {}, deadline,
                                                                problem.pddl_domain.empty() ? nullptr : &binding.layer);
  stats.graph_time_s = secondsSince(t0);
  stats.configs = graph.task.num_configs;
  stats.accesses = static_cast<int>(graph.task.accesses.size());
  for (const auto& o : graph.task.objects) stats.placements += o.num_placements;
  {
    std::ostringstream s;
    s << "multi-robot placement graph: " << graph.robots.size() << " robots, " << stats.placements << " placements, "
      << stats.configs << " base configurations, " << stats.accesses << " accesses, " << graph.task.handovers.size()
      << " handovers, " << graph.task.robot_conflicts.size() << " robot conflicts, " << graph.task.fluents.size()
      << " fluents, " << graph.task.symbolic_actions.size() << " symbolic actions (" << stats.graph_time_s << " s)";
    log(s.str());
  }
  for (std::size_t h = 0; h < graph.handovers.size(); ++h) {
    const auto& ho = graph.task.handovers[h];
    const Vector3d c = graph.handovers[h].X_WO.translation();
    std::ostringstream s;
    s << "  handover " << h << ": " << graph.task.objects[ho.object].name << " at (" << c.x() << ", " << c.y() << ") from "
      << problem.robots[graph.robotOf(ho.giver_config)].name << "@c" << ho.giver_config << " to "
      << problem.robots[graph.robotOf(ho.taker_config)].name << "@c" << ho.taker_config;
    log(s.str());
  }
  if (graph.timed_out) return finish(SolveStatus::TimeLimit, "time limit reached while building the placement graph");
  if (!graph.infeasible_reason.empty()) return finish(SolveStatus::Infeasible, graph.infeasible_reason);

  std::unique_ptr<encoder::SmtBackend> backend = encoder::makeZ3Backend();
  encoder::Encoder enc(graph.task, *backend, options.encoder);
  MultiOracle oracle(graph, options.log);
  MultiRefiner refiner(graph, oracle, stats);
  auto sync = [&] {
    stats.smt_calls = enc.stats().solver_calls;
    stats.smt_time_s = enc.stats().solve_time_s;
    stats.learned_constraints = enc.stats().learned_constraints;
  };
  for (int k = enc.lowerBound(); k <= options.max_horizon;) {
    if (Clock::now() >= deadline) return finish(SolveStatus::TimeLimit, "time limit reached at horizon " + std::to_string(k));
    const encoder::SolveOutcome outcome = enc.solve(k, deadline);
    sync();
    stats.horizon = k;
    if (outcome.status == encoder::SolveStatus::Timeout)
      return finish(SolveStatus::TimeLimit, "time limit reached at horizon " + std::to_string(k));
    if (outcome.status == encoder::SolveStatus::Unsat) {
      log("horizon " + std::to_string(k) + ": no candidate");
      ++k;
      continue;
    }
    ++stats.candidates;
    Refined ref = refiner.refine(outcome.plan, outcome.step_of, deadline);
    if (ref.timed_out) return finish(SolveStatus::TimeLimit, "time limit reached while refining a candidate");
    const int learned = static_cast<int>(ref.blocks.size() + ref.conflicts.size());
    stats.learned_per_candidate.push_back(learned);
    log("horizon " + std::to_string(k) + ": candidate " + std::to_string(stats.candidates) + " with " +
        std::to_string(outcome.plan.steps.size()) + " steps, " + std::to_string(learned) + " constraints learned");
    if (options.log) {
      for (const auto& b : ref.blocks) {
        std::string line = "  learned: motion " + std::to_string(b.from) + " -> " + std::to_string(b.to) + " of " +
                           problem.robots[graph.robotOf(b.from)].name;
        if (b.carried_object >= 0) line += " carrying " + graph.task.objects[b.carried_object].name;
        line += b.blockers.empty() && b.blocking_configs.empty() && b.blocking_fluents.empty() ? " impossible"
                : b.blockers.empty() && b.blocking_configs.empty()                             ? " blocked"
                                                                                               : " blocked by";
        for (const Placed& p : b.blockers) line += " " + graph.task.objects[p.object].name + "@p" + std::to_string(p.placement);
        for (int c : b.blocking_configs) line += " " + problem.robots[graph.robotOf(c)].name + "@c" + std::to_string(c);
        for (const auto& f : b.blocking_fluents)
          line += std::string(" while ") + (f.value ? "" : "not ") + graph.task.fluents[f.fluent].name;
        log(line);
      }
      for (const auto& c : ref.conflicts)
        log("  learned: configuration " + std::to_string(c.config) + " collides with " +
            graph.task.objects[c.placed.object].name + "@p" + std::to_string(c.placed.placement));
    }
    if (learned == 0) {
      plan.actions = actionsOf(graph, outcome.plan, outcome.step_of, ref.paths);
      const ValidationResult v = smoothAndTimePlan(problem, plan, options, deadline);
      for (const PlanAction& a : plan.actions) plan.cost += a.cost;
      if (!v.ok) throw std::logic_error("the solver's multi-robot plan failed validation: " + v.message);
      return finish(SolveStatus::PlanFound, "");
    }
    for (const auto& b : ref.blocks) enc.addMotionBlock(b);
    for (const auto& b : ref.implied) enc.addMotionBlock(b);
    for (const auto& c : ref.conflicts) enc.addConfigConflict(c);
    sync();
  }
  return finish(SolveStatus::NoPlanInHorizon, "no plan with at most " + std::to_string(options.max_horizon) + " steps");
}

}  // namespace weave
