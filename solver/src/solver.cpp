#include "weave/solver/solver.h"


#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "solve_run.h"
#include "arm_oracle.h"
#include "free_space_oracle.h"
#include "multi_robot_solver.h"
#include "weave/solver/refinement_loop.h"
#include "weave/solver/schedule.h"
#include "weave/solver/symbolic_binding.h"

namespace weave {
namespace {

using encoder::DiscreteStep;
using encoder::Placed;
using geometry::PlanarStatus;
using placement_graph::PlacementGraph;


// Motions checked with the placement graph's planar motion planner (OMPL, FCL).
class GeometricOracle : public MotionOracle {
 public:
  explicit GeometricOracle(PlacementGraph& graph) : g_(graph) {
    std::set<int> used{graph.task.start_config};
    for (const encoder::Access& a : graph.task.accesses) used.insert(a.config);
    for (const encoder::Push& p : graph.task.pushes) used.insert(p.config);
    used.insert(graph.task.goal_configs.begin(), graph.task.goal_configs.end());
    used_configs_.assign(used.begin(), used.end());
  }

  MotionAnswer motion(const MotionQuery& q, Clock::time_point deadline) override {
    // Proven blocked by exact free space: no motion planning (free_space_oracle.h).
    if (std::optional<MotionAnswer> a = decideByFreeSpace(g_, q, used_configs_)) return *a;
    geometry::PlanarQuery query;
    query.start = g_.configs[q.from].q;
    query.goal = g_.configs[q.to].q;
    std::map<int, Placed> placed_of_body;
    for (const Placed& p : q.present) {
      const int body = g_.placementBody(p);
      query.present.push_back(body);
      placed_of_body[body] = p;
    }
    if (q.carried_object >= 0) query.carried = g_.carried(q.carried_object, q.carried_grasp);
    const geometry::PlanarResult r = g_.planner->plan(query, deadline);
    MotionAnswer a;
    a.planner_calls = r.planner_calls;
    a.time_s = r.planning_time_s;
    for (int b : r.blockers) a.blockers.push_back(placed_of_body.at(b));
    switch (r.status) {
      case PlanarStatus::Found:
        a.status = MotionAnswer::Status::Found;
        a.path = r.path;
        break;
      case PlanarStatus::Blocked: {
        a.status = MotionAnswer::Status::Blocked;
        std::vector<int> blocker_bodies = r.blockers;
        a.from_side = side(query.start, q.from, blocker_bodies, query.carried);
        a.to_side = side(query.goal, q.to, blocker_bodies, query.carried);
        break;
      }
      case PlanarStatus::InvalidStart:
        a.status = MotionAnswer::Status::ConfigCollides;
        a.config = q.from;
        break;
      case PlanarStatus::InvalidGoal:
        a.status = MotionAnswer::Status::ConfigCollides;
        a.config = q.to;
        break;
      case PlanarStatus::Timeout: a.status = MotionAnswer::Status::Timeout; break;
    }
    return a;
  }

 private:
  // Configurations joined to q by a straight motion with only `bodies` present.
  std::vector<int> side(const geometry::PlanarConfig& q, int config, const std::vector<int>& bodies,
                        const std::optional<geometry::CarriedBody>& carried) {
    std::vector<int> out;
    for (int c : used_configs_)
      if (c == config || g_.planner->isMotionValid(q, g_.configs[c].q, bodies, carried)) out.push_back(c);
    return out;
  }

  PlacementGraph& g_;
  std::vector<int> used_configs_;
};

// The plan's actions: per step a transit and then pick, transfer, place or a push.
std::vector<PlanAction> actionsOf(const PlacementGraph& g, const LoopResult& loop) {
  const encoder::DiscreteTask& task = g.task;
  const std::string& robot = g.problem->robots[g.robot].name;
  std::vector<PlanAction> actions;
  // Actual object poses: for symmetric objects the yaw follows the robot (placement_graph.h).
  std::vector<Isometry3d> X_WO;
  for (const auto& o : g.objects) X_WO.push_back(o.placements[0].X_WO);
  std::size_t path = 0;
  int conf = task.start_config;
  int step_no = 0;
  for (const DiscreteStep& step : loop.plan.steps) {
    ++step_no;
    if (step.kind == DiscreteStep::Kind::Move) {
      const encoder::Access& a = task.accesses[step.pick_access];
      const encoder::Access& b = task.accesses[step.place_access];
      const placement_graph::ObjectGraph& og = g.objects[a.object];
      const placement_graph::GraspInfo& grasp = og.grasps[a.grasp];
      actions.push_back(motionAction(ActionType::Transit, step_no, robot, loop.paths[path++], g.configs[conf].q));
      PlanAction pick = pickAction(step_no, robot, g.problem->objects[a.object].name, grasp.name, grasp.X_BO_carry,
                                   X_WO[a.object], og.placements[a.placement].label);
      pick.base = g.configs[a.config].q;
      actions.push_back(pick);
      actions.push_back(
          carrying(motionAction(ActionType::Transfer, step_no, robot, loop.paths[path++], g.configs[a.config].q), pick));
      PlanAction place = pick;
      place.type = ActionType::Place;
      place.base = g.configs[b.config].q;
      place.X_WO = og.placements[b.placement].X_WO;
      if (og.symmetric) {
        const Eigen::Vector3d& base = g.configs[b.config].q;
        place.X_WO.linear() = (Eigen::AngleAxisd(base.z(), Eigen::Vector3d::UnitZ()) * grasp.X_BO_carry.linear());
      }
      place.placement = og.placements[b.placement].label;
      actions.push_back(place);
      X_WO[a.object] = place.X_WO;
      conf = b.config;
    } else if (step.kind == DiscreteStep::Kind::Push) {
      const encoder::Push& p = task.pushes[step.push];
      const placement_graph::ObjectGraph& og = g.objects[p.object];
      actions.push_back(motionAction(ActionType::Transit, step_no, robot, loop.paths[path++], g.configs[conf].q));
      PlanAction push;
      push.type = ActionType::Push;
      push.step = step_no;
      push.robot = robot;
      push.object = g.problem->objects[p.object].name;
      push.base = g.configs[p.config].q;
      push.X_WO = X_WO[p.object];
      push.X_WO_to = og.placements[p.to].X_WO;
      push.X_WO_to.linear() = push.X_WO.linear();
      X_WO[p.object] = push.X_WO_to;
      push.placement = og.placements[p.to].label;
      actions.push_back(push);
      conf = p.config;
    } else {
      actions.push_back(motionAction(ActionType::Transit, step_no, robot, loop.paths[path++], g.configs[conf].q));
      conf = step.config;
    }
  }
  return actions;
}

}  // namespace

const char* toString(SolveStatus status) {
  switch (status) {
    case SolveStatus::PlanFound: return "plan_found";
    case SolveStatus::NoPlanInHorizon: return "no_plan_in_horizon";
    case SolveStatus::Infeasible: return "infeasible";
    case SolveStatus::TimeLimit: return "time_limit";
  }
  return "";
}

// The step plan, smoothed, timed and validated; solve() then schedules it.
static SolveResult solveSteps(const Problem& problem, const SolverOptions& options) {
  // Several robots, or PDDL actions bound to geometry (docs/symbolic-actions.md; one robot too).
  if (problem.robots.size() > 1 || usesSymbolicLayer(problem)) return solveMultiRobot(problem, options);
  if (placement_graph::isArmProblem(problem)) return solveArm(problem, options);  // arm_oracle.h
  SolveRun run(problem, options);
  const Clock::time_point t0 = run.t0, deadline = run.deadline;
  Plan& plan = run.result.plan;
  PlanStatistics& stats = plan.stats;
  auto finish = [&](SolveStatus status, std::string reason) { return run.finish(status, std::move(reason)); };

  placement_graph::PlacementGraphOptions graph_options = options.graph;
  graph_options.seed = options.seed;
  graph_options.planner.seed = options.seed;
  PlacementGraph graph = placement_graph::buildPlacementGraph(problem, graph_options, deadline);
  stats.graph_time_s = secondsSince(t0);
  stats.configs = graph.task.num_configs;
  stats.accesses = static_cast<int>(graph.task.accesses.size());
  for (const auto& o : graph.task.objects) stats.placements += o.num_placements;
  if (options.log) {
    std::ostringstream s;
    s << "placement graph: " << stats.placements << " placements, " << stats.configs << " base configurations, "
      << stats.accesses << " accesses, " << graph.task.placement_conflicts.size() << " placement conflicts, "
      << graph.task.config_conflicts.size() << " configuration conflicts (" << stats.graph_time_s << " s)";
    options.log(s.str());
  }
  if (graph.timed_out)
    return finish(SolveStatus::TimeLimit, "time limit reached while building the placement graph (" +
                                              std::to_string(options.time_limit_s) + " s)");
  if (!graph.infeasible_reason.empty()) return finish(SolveStatus::Infeasible, graph.infeasible_reason);

  GeometricOracle oracle(graph);
  LoopOptions loop_options;
  loop_options.max_horizon = options.max_horizon;
  loop_options.deadline = deadline;
  loop_options.encoder = options.encoder;
  loop_options.log = options.log;
  loop_options.improve_cost = options.improve_cost;
  loop_options.improve_budget_s = std::min(options.improve_budget_s, 0.25 * options.time_limit_s);
  const LoopResult loop = runRefinementLoop(graph.task, oracle, loop_options, stats);
  switch (loop.status) {
    case LoopStatus::TimeLimit:
      return finish(SolveStatus::TimeLimit, loop.reason + " (" + std::to_string(options.time_limit_s) + " s)");
    case LoopStatus::NoPlanInHorizon: return finish(SolveStatus::NoPlanInHorizon, loop.reason);
    case LoopStatus::Found: break;
  }
  plan.actions = actionsOf(graph, loop);
  // Smoothed (unless options.smooth is off) and timed, then validated.
  const ValidationResult v = smoothAndTimePlan(problem, plan, options, deadline);
  for (const PlanAction& a : plan.actions) plan.cost += a.cost;
  stats.total_time_s = secondsSince(t0);
  if (!v.ok) throw std::logic_error("the solver's plan failed validation: " + v.message);
  return finish(SolveStatus::PlanFound, "");
}

SolveResult solve(const Problem& problem, const SolverOptions& options) {
  const Clock::time_point t0 = Clock::now();
  SolveResult r = solveSteps(problem, options);
  if (r.status != SolveStatus::PlanFound) return r;
  // The timed parallel schedule (schedule.h), validated; within what is left of the time limit.
  const Clock::time_point deadline =
      t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.time_limit_s));
  const std::string note = scheduleSolvedPlan(problem, r.plan, ScheduleOptions{}, deadline);
  if (options.log) options.log(note);
  r.plan.stats.total_time_s = secondsSince(t0);
  return r;
}

}  // namespace weave
