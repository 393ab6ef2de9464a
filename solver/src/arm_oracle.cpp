#include "arm_oracle.h"

#include "solve_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <variant>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace weave {
namespace {

using encoder::DiscreteStep;
using encoder::Placed;
using placement_graph::ArmGraph;

// Length of the straight tool moves out of and into access configurations; the short one when
// the long one is blocked (a shelf hovering a few cm above the hand, problem2.yaml).
constexpr double kLift_m = 0.05;
constexpr double kShortLift_m = 0.025;


// The shortest straight move at configuration c that clears every static body over an object
// accessed from c (a disc leaving its rod, ArmPlacement::lift_m); 0 for most.
double clearanceAt(const ArmGraph& g, int c) {
  double lift = 0;
  for (const encoder::Access& a : g.task.accesses)
    if (a.config == c) lift = std::max(lift, g.objects[a.object].placements[a.placement].lift_m);
  return lift;
}

constexpr double kBaseStep = 0.02;  // m and rad between checked states (the validator's step)

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

double jointLength(const std::vector<Eigen::VectorXd>& path) {
  double length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

}  // namespace

ArmOracle::ArmOracle(const ArmGraph& graph, const geometry::JointPlannerOptions& options)
    : g_(graph), ps_(buildScene(*graph.problem)) {
  robot_ = ps_.robots[graph.robot];
  for (geometry::BodyId b : ps_.object_bodies) ps_.scene.setEnabled(b, false);
  placement_graph::addFloorEdges(ps_.scene, *graph.problem);
  planner_ = std::make_unique<geometry::JointMotionPlanner>(ps_.scene, robot_, std::vector<int>{}, options);
}

ArmOracle::~ArmOracle() = default;

MotionAnswer ArmOracle::motion(const MotionQuery& q, Clock::time_point deadline) {
  geometry::CollisionScene& s = ps_.scene;
  std::map<geometry::BodyId, Placed> placed_of_body;
  for (const Placed& p : q.present) {
    const geometry::BodyId b = ps_.object_bodies[p.object];
    s.setEnabled(b, true);
    s.setBodyPose(b, g_.objects[p.object].placements[p.placement].X_WO);
    placed_of_body[b] = p;
  }
  const Eigen::VectorXd& q_from = g_.configs[q.from].q;
  const Eigen::VectorXd& q_to = g_.configs[q.to].q;
  geometry::BodyId carried = -1;
  if (q.carried_object >= 0) {
    carried = ps_.object_bodies[q.carried_object];
    s.setRobotConfiguration(robot_, q_from);
    const Isometry3d X_WL = g_.problem->robots[g_.robot].model->forwardKinematics(q_from)[g_.hand_link];
    s.setEnabled(carried, true);
    s.setBodyPose(carried, X_WL * g_.objects[q.carried_object].X_LO[q.carried_grasp]);
    geometry::attachHeld(s, carried, robot_, g_.hand_link);
  }
  // Leaving and reaching an access configuration in a straight line of the tool: carrying,
  // straight up (lifting the object off its support, or lowering it onto it); empty-handed,
  // backing out along the gripper's approach axis (z_G). The start configuration has none.
  const geometry::RobotModel& model = *g_.problem->robots[g_.robot].model;
  auto leave = [&](int c, const Eigen::VectorXd& qc, double lift) -> Vector3d {
    if (c == g_.task.start_config) return Vector3d::Zero();
    if (carried >= 0) return Vector3d::UnitZ() * lift;
    return -geometry::toolPose(model, g_.tool, qc).linear().col(2) * lift;
  };
  geometry::JointResult r;
  std::vector<Eigen::VectorXd> head{q_from}, tail{q_to};
  std::optional<geometry::CartesianResult> failed_line;
  for (int end = 0; end < 2 && !failed_line; ++end) {
    const int c = end == 0 ? q.from : q.to;
    const double clearance = clearanceAt(g_, c);
    const Vector3d d = leave(c, g_.configs[c].q, std::max(kLift_m, clearance));
    if (d.isZero()) continue;
    geometry::CartesianResult line = planner_->planStraightLine(g_.tool, g_.configs[c].q, d, {}, deadline);
    if (line.status != geometry::CartesianStatus::Found && line.status != geometry::CartesianStatus::Timeout && clearance < kLift_m) {
      geometry::CartesianResult shorter =
          planner_->planStraightLine(g_.tool, g_.configs[c].q, leave(c, g_.configs[c].q, std::max(kShortLift_m, clearance)), {}, deadline);
      if (shorter.status == geometry::CartesianStatus::Found) line = std::move(shorter);
    }
    if (line.status == geometry::CartesianStatus::Found) {
      (end == 0 ? head : tail) = line.path;
    } else {
      failed_line = std::move(line);
    }
  }
  if (failed_line) {
    r.status = failed_line->status == geometry::CartesianStatus::Timeout ? geometry::JointStatus::Timeout
                                                                         : geometry::JointStatus::Blocked;
    r.blockers = failed_line->blockers;
  } else {
    const bool moves_base = g_.mobile && (head.back().head<3>() - tail.back().head<3>()).cwiseAbs().maxCoeff() > 1e-9;
    if (moves_base) {
      const Clock::time_point t0 = Clock::now();
      r = mobileMotion(head.back(), tail.back(), carried, {q.carried_object, q.carried_grasp}, deadline);
      r.planning_time_s = secondsSince(t0);
    } else {
      r = planner_->plan(head.back(), tail.back(), deadline);
    }
    if (r.status == geometry::JointStatus::InvalidStart || r.status == geometry::JointStatus::InvalidGoal)
      r.status = geometry::JointStatus::Blocked;  // the end of a straight move, not an access configuration
  }
  if (carried >= 0) geometry::detachHeld(s, carried, robot_, g_.hand_link);
  for (geometry::BodyId b : ps_.object_bodies) s.setEnabled(b, false);

  MotionAnswer a;
  a.planner_calls = r.planner_calls;
  a.time_s = r.planning_time_s;
  for (geometry::BodyId b : r.blockers)
    if (auto it = placed_of_body.find(b); it != placed_of_body.end()) a.blockers.push_back(it->second);
  switch (r.status) {
    case geometry::JointStatus::Found: {
      a.status = MotionAnswer::Status::Found;
      std::vector<Eigen::VectorXd> path = head;
      path.insert(path.end(), r.path.begin() + 1, r.path.end());
      path.insert(path.end(), tail.rbegin() + 1, tail.rend());
      paths_[Key{q.from, q.to, q.carried_object, q.carried_grasp, q.present}] = std::move(path);
      break;
    }
    case geometry::JointStatus::Blocked: a.status = MotionAnswer::Status::Blocked; break;
    case geometry::JointStatus::InvalidStart:
      a.status = MotionAnswer::Status::ConfigCollides;
      a.config = q.from;
      break;
    case geometry::JointStatus::InvalidGoal:
      a.status = MotionAnswer::Status::ConfigCollides;
      a.config = q.to;
      break;
    case geometry::JointStatus::Timeout: a.status = MotionAnswer::Status::Timeout; break;
  }
  return a;
}

// Movable bodies the robot (and what it carries) touches at q; `static_hit` when a static one.
std::vector<geometry::BodyId> ArmOracle::touchedAt(const Eigen::VectorXd& q, geometry::BodyId carried, bool& static_hit) {
  geometry::CollisionScene& s = ps_.scene;
  s.setRobotConfiguration(robot_, q);
  std::vector<geometry::BodyId> bodies = s.robotBodies(robot_);
  if (carried >= 0) bodies.push_back(carried);
  std::set<geometry::BodyId> movable;
  for (geometry::BodyId b : bodies)
    for (const geometry::CollisionPair& c : s.findCollisions(b)) {
      const geometry::BodyId other = c.a == b ? c.b : c.a;
      if (std::find(bodies.begin(), bodies.end(), other) != bodies.end()) continue;  // allowed in the scene's rules otherwise
      if (s.bodyKind(other) == geometry::BodyKind::Static) static_hit = true;
      else movable.insert(other);
    }
  return {movable.begin(), movable.end()};
}

// A base route through `via` (base poses, arm fixed): each segment checked at kBaseStep, as the
// validator replays it. Found, or Blocked with the movable bodies it touches (none: static).
geometry::JointResult ArmOracle::checkRoute(const std::vector<Eigen::VectorXd>& via, geometry::BodyId carried,
                                            Clock::time_point deadline) {
  geometry::JointResult r;
  r.status = geometry::JointStatus::Found;
  r.path = via;
  bool static_hit = false;
  std::set<geometry::BodyId> movable;
  for (std::size_t i = 0; i + 1 < via.size(); ++i) {
    const int n = geometry::jointSegmentsFor(via[i], via[i + 1], kBaseStep);
    for (int k = 0; k <= n; ++k) {
      if (Clock::now() >= deadline) {
        r.status = geometry::JointStatus::Timeout;
        return r;
      }
      for (geometry::BodyId b : touchedAt(via[i] + (via[i + 1] - via[i]) * (static_cast<double>(k) / n), carried, static_hit))
        movable.insert(b);
      if (static_hit) break;
    }
    if (static_hit) break;
  }
  if (static_hit || !movable.empty()) {
    r.status = geometry::JointStatus::Blocked;
    if (!static_hit) r.blockers.assign(movable.begin(), movable.end());
  }
  return r;
}

// A motion between configurations at different base stations: the base backs straight out of
// the station (the arm as it is: the hand leaves the table horizontally), the arm tucks (its
// start configuration; carrying, it stays as it is, the object lifted), the base drives to the
// goal station's back-out point and heading, the arm moves to the goal's arm configuration
// (OMPL) and the base drives forward into the station. The drive is tried first in straight
// legs (directly or through one corner; cheap), then planned (planDrive) when every leg is
// blocked. Every piece is checked against the world.
geometry::JointResult ArmOracle::mobileMotion(const Eigen::VectorXd& a, const Eigen::VectorXd& b, geometry::BodyId carried, Held held,
                                              Clock::time_point deadline) {
  const Eigen::VectorXd& q_start = g_.problem->robots[g_.robot].q_start;
  const int n_arm = static_cast<int>(a.size()) - 3;
  const Eigen::VectorXd arm_a = a.tail(n_arm), arm_b = b.tail(n_arm);
  const Eigen::VectorXd arm_mid = carried >= 0 ? arm_a : Eigen::VectorXd(q_start.tail(n_arm));
  auto at = [&](const Eigen::VectorXd& arm, const Vector2d& xy, double th) {
    Eigen::VectorXd q(arm.size() + 3);
    q << xy.x(), xy.y(), th, arm;
    return q;
  };
  const Vector3d A = a.head<3>(), B = b.head<3>();
  // The start configuration is no station: no back-out there.
  const double back_a = (a - g_.configs[g_.task.start_config].q).cwiseAbs().maxCoeff() < 1e-12 ? 0.0 : kBackOff_m;
  const Vector2d out_a = A.head<2>() - back_a * Vector2d(std::cos(A.z()), std::sin(A.z()));
  const Vector2d out_b = B.head<2>() - kBackOff_m * Vector2d(std::cos(B.z()), std::sin(B.z()));
  geometry::JointResult total;
  total.status = geometry::JointStatus::Found;
  std::vector<Eigen::VectorXd> path{a};
  auto append = [&](const std::vector<Eigen::VectorXd>& piece) { path.insert(path.end(), piece.begin() + 1, piece.end()); };
  // Straight base moves and arm motions in turn; false (and `total` says why) when one fails.
  auto drive = [&](const std::vector<Eigen::VectorXd>& via) {
    geometry::JointResult r = checkRoute(via, carried, deadline);
    if (r.status != geometry::JointStatus::Found) {
      total = std::move(r);
      return false;
    }
    append(via);
    return true;
  };
  auto arm = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& to) {
    if ((from - to).cwiseAbs().maxCoeff() < 1e-12) return true;
    geometry::JointResult r = planner_->plan(from, to, deadline);
    total.planner_calls += r.planner_calls;
    if (r.status != geometry::JointStatus::Found) {
      total = std::move(r);
      return false;
    }
    append(r.path);
    return true;
  };
  if (!drive({a, at(arm_a, out_a, A.z())})) return total;
  if (!arm(path.back(), at(arm_mid, out_a, A.z()))) return total;
  // Routes: out_a -> out_b directly, or through one corner of the rectangle they span.
  const std::vector<std::vector<Vector2d>> routes = {
      {out_a, out_b}, {out_a, Vector2d(out_a.x(), out_b.y()), out_b}, {out_a, Vector2d(out_b.x(), out_a.y()), out_b}};
  geometry::JointResult best;
  best.status = geometry::JointStatus::Blocked;
  bool have_blocked = false;
  std::vector<Eigen::VectorXd> best_via;
  for (const std::vector<Vector2d>& route : routes) {
    std::vector<Eigen::VectorXd> via{path.back()};
    double th = A.z();
    for (std::size_t i = 0; i + 1 < route.size(); ++i) {
      const Vector2d d = route[i + 1] - route[i];
      if (d.norm() < 1e-9) continue;
      th += wrap(std::atan2(d.y(), d.x()) - th);  // turn the short way
      via.push_back(at(arm_mid, route[i], th));
      via.push_back(at(arm_mid, route[i + 1], th));
    }
    via.push_back(at(arm_mid, out_b, B.z()));  // the exact station heading, as IK gave it
    geometry::JointResult r = checkRoute(via, carried, deadline);
    if (r.status == geometry::JointStatus::Timeout) return r;
    if (r.status == geometry::JointStatus::Found) {
      best = std::move(r);
      best_via = std::move(via);
      break;
    }
    // Blocked by movable bodies only: removing them frees this route (a sound explanation).
    if (!r.blockers.empty() && (!have_blocked || r.blockers.size() < best.blockers.size())) {
      best = std::move(r);
      have_blocked = true;
    }
  }
  if (best.status != geometry::JointStatus::Found) {
    geometry::JointResult planned = planDrive(path.back(), at(arm_mid, out_b, B.z()), held, deadline);
    planned.planner_calls += total.planner_calls;
    if (planned.status == geometry::JointStatus::Timeout) return planned;
    if (planned.status != geometry::JointStatus::Found) {
      // Both explanations hold: removing a leg's movable blockers frees that leg; the planner's
      // blockers are a set it found still blocking the drive (none: the static world). The
      // smaller generalizes further, and a leg's blockers refute "the static world".
      if (!have_blocked || (!planned.blockers.empty() && planned.blockers.size() < best.blockers.size())) best = planned;
      best.status = geometry::JointStatus::Blocked;
      best.planner_calls = planned.planner_calls;
      return best;
    }
    total.planner_calls = planned.planner_calls;
    best_via = std::move(planned.path);
  }
  append(best_via);
  if (!arm(path.back(), at(arm_b, out_b, B.z()))) return total;
  if (!drive({path.back(), b})) return total;
  ps_.scene.setRobotConfiguration(robot_, a);
  total.path = std::move(path);
  return total;
}

// The base's drive from `from` to `to` (the same arm configuration; a carried object stays
// attached), planned by RRTConnect over the base dofs only: x_m, y_m within the floor's bounds,
// theta_rad half a turn beyond both ends (either way round; theta is not wrapped, as the
// validator interpolates q linearly), every 2 cm / 0.02 rad checked, shortcut. Against the
// scene as motion() set it up: the static world, the floor's edges, the present objects. Seeded
// per call, in the deterministic order of the oracle's queries.
geometry::JointResult ArmOracle::planDrive(const Eigen::VectorXd& from, const Eigen::VectorXd& to, Held held,
                                           Clock::time_point deadline) {
  const auto key = std::make_tuple(std::vector<double>(from.data(), from.data() + from.size()),
                                   std::vector<double>(to.data(), to.data() + to.size()), held);
  if (!static_blocked_drives_.count(key))
    if (geometry::FreeSpace* fs = platformSpace())
      if (fs->connectivity(from.head<3>(), to.head<3>(), {}) != geometry::Connectivity::Connected)
        static_blocked_drives_.insert(key);
  if (static_blocked_drives_.count(key)) {
    geometry::JointResult r;
    r.status = geometry::JointStatus::Blocked;
    return r;
  }
  const geometry::RobotModel& model = *g_.problem->robots[g_.robot].model;
  geometry::JointPlannerOptions o = planner_->options();
  o.seed = o.seed ^ (0x9E3779B9u * ++drives_planned_);
  o.step_rad = kBaseStep;
  o.lower_bounds = model.lowerLimits();
  o.upper_bounds = model.upperLimits();
  const Vector2d& lo = g_.problem->floor_min_m;
  const Vector2d& hi = g_.problem->floor_max_m;
  o.lower_bounds.head<3>() << std::min({lo.x(), from[0], to[0]}), std::min({lo.y(), from[1], to[1]}),
      std::min(from[2], to[2]) - M_PI;
  o.upper_bounds.head<3>() << std::max({hi.x(), from[0], to[0]}), std::max({hi.y(), from[1], to[1]}),
      std::max(from[2], to[2]) + M_PI;
  geometry::JointMotionPlanner base(ps_.scene, robot_, {0, 1, 2}, o);
  geometry::JointResult r = base.plan(from, to, deadline);
  if (r.status != geometry::JointStatus::Found && r.status != geometry::JointStatus::Timeout && r.blockers.empty())
    static_blocked_drives_.insert(key);
  return r;
}

// A necessary condition of every drive, decided exactly (geometry/free_space.h, the inner
// bound): the platform alone, which the robot contains, gets from one base pose to the other
// among the static bodies that reach below its top. Kept are the bodies whose floor projection
// is that of their part in the platform's height band (upright boxes, prisms and cylinders
// crossing it, or any body inside it); dropping the others (and obstacles that a PDDL fact
// removes) only enlarges the free space, so "not connected" stays a proof. Null without a
// platform.
geometry::FreeSpace* ArmOracle::platformSpace() {
  if (platform_space_built_) return platform_space_.get();
  platform_space_built_ = true;
  const Problem& p = *g_.problem;
  const geometry::RobotModel& model = *p.robots[g_.robot].model;
  if (!model.platform()) return nullptr;
  const double top_m = model.platform()->height_m;
  std::vector<geometry::RoundedPolygon> obstacles;
  auto add = [&](const geometry::Shape& shape, const Isometry3d& X_WG) {
    const geometry::Aabb box = geometry::boundsOf(shape, X_WG);
    if (box.max_m.z() <= 0.0 || box.min_m.z() >= top_m) return;
    const bool upright = X_WG.linear()(2, 2) > 1.0 - 1e-9;
    const bool extruded = std::holds_alternative<geometry::Box>(shape) || std::holds_alternative<geometry::Prism>(shape) ||
                          std::holds_alternative<geometry::Cylinder>(shape);
    const bool inside_band = box.min_m.z() >= 0.0 && box.max_m.z() <= top_m;
    if (!(upright && extruded) && !inside_band) return;
    const std::vector<geometry::RoundedPolygon> parts = geometry::floorProjection(shape, X_WG, geometry::FreeSpaceBound::Inner);
    obstacles.insert(obstacles.end(), parts.begin(), parts.end());
  };
  for (const Obstacle& o : p.obstacles)
    if (o.present_unless.empty()) add(o.shape, o.X_WO);
  for (const Container& c : p.containers)
    for (const geometry::Geometry& geo : c.walls()) add(geo.shape, c.X_WC * geo.X_BG);
  geometry::Footprint platform;
  platform.polygon_m = model.platform()->polygon_m;
  platform_space_ = std::make_unique<geometry::FreeSpace>(p.floor_min_m, p.floor_max_m, obstacles, geometry::robotParts(platform),
                                                          geometry::FreeSpaceBound::Inner);
  return platform_space_.get();
}

const std::vector<Eigen::VectorXd>* ArmOracle::path(const MotionQuery& q) const {
  auto it = paths_.find(Key{q.from, q.to, q.carried_object, q.carried_grasp, q.present});
  return it == paths_.end() ? nullptr : &it->second;
}

namespace {

// The plan's actions, replaying the discrete plan: per step a transit, pick, transfer, place.
std::vector<PlanAction> armActions(const ArmGraph& g, const encoder::DiscretePlan& plan, const ArmOracle& oracle) {
  const encoder::DiscreteTask& task = g.task;
  const std::string& robot = g.problem->robots[g.robot].name;
  std::vector<PlanAction> actions;
  std::vector<int> loc;
  for (const auto& o : task.objects) loc.push_back(o.initial_placement);
  int conf = task.start_config;
  auto motion = [&](ActionType type, int step_no, int from, int to, int carried, int grasp) {
    MotionQuery q;
    q.from = from;
    q.to = to;
    q.carried_object = carried;
    q.carried_grasp = grasp;
    for (std::size_t o = 0; o < loc.size(); ++o)
      if (static_cast<int>(o) != carried) q.present.push_back({static_cast<int>(o), loc[o]});
    PlanAction a;
    a.type = type;
    a.step = step_no;
    a.robot = robot;
    if (from == to) {
      a.joint_path = {g.configs[from].q};
    } else {
      const std::vector<Eigen::VectorXd>* p = oracle.path(q);
      if (!p) throw std::logic_error("arm plan: no joint path recorded for motion " + std::to_string(from) + " -> " + std::to_string(to));
      a.joint_path = *p;
    }
    a.cost = jointLength(a.joint_path);
    return a;
  };
  int step_no = 0;
  for (const DiscreteStep& step : plan.steps) {
    ++step_no;
    if (step.kind != DiscreteStep::Kind::Move)
      throw std::logic_error("arm plan: only pick-and-place steps are expected");
    const encoder::Access& pa = task.accesses[step.pick_access];
    const encoder::Access& pb = task.accesses[step.place_access];
    const placement_graph::ArmObjectGraph& og = g.objects[pa.object];
    const std::string object = g.problem->objects[pa.object].name;
    actions.push_back(motion(ActionType::Transit, step_no, conf, pa.config, -1, -1));
    PlanAction pick = pickAction(step_no, robot, object, og.grasps[pa.grasp].name, og.X_LO[pa.grasp],
                                 og.placements[pa.placement].X_WO, og.placements[pa.placement].label);
    pick.joint_path = {g.configs[pa.config].q};
    actions.push_back(pick);
    actions.push_back(carrying(motion(ActionType::Transfer, step_no, pa.config, pb.config, pa.object, pa.grasp), pick));
    PlanAction place = pick;
    place.type = ActionType::Place;
    place.X_WO = og.placements[pb.placement].X_WO;
    place.placement = og.placements[pb.placement].label;
    place.joint_path = {g.configs[pb.config].q};
    actions.push_back(place);
    loc[pa.object] = pb.placement;
    conf = pb.config;
  }
  return actions;
}

}  // namespace

SolveResult solveArm(const Problem& problem, const SolverOptions& options) {
  SolveRun run(problem, options);
  const Clock::time_point t0 = run.t0, deadline = run.deadline;
  Plan& plan = run.result.plan;
  PlanStatistics& stats = plan.stats;
  auto finish = [&](SolveStatus status, std::string reason) { return run.finish(status, std::move(reason)); };
  placement_graph::ArmGraphOptions graph_options;
  graph_options.seed = options.seed;
  const ArmGraph graph = placement_graph::buildArmGraph(problem, graph_options, deadline);
  stats.graph_time_s = secondsSince(t0);
  stats.configs = graph.task.num_configs;
  stats.accesses = static_cast<int>(graph.task.accesses.size());
  for (const auto& o : graph.task.objects) stats.placements += o.num_placements;
  if (options.log) {
    std::ostringstream s;
    s << "arm placement graph: " << stats.placements << " placements, " << stats.configs << " joint configurations ("
      << graph.ik_calls << " IK calls), " << stats.accesses << " accesses, " << graph.task.placement_conflicts.size()
      << " placement conflicts, " << graph.task.config_conflicts.size() << " configuration conflicts, "
      << graph.task.supports.size() << " support requirements (" << stats.graph_time_s << " s)";
    options.log(s.str());
  }
  if (graph.timed_out)
    return finish(SolveStatus::TimeLimit, "time limit reached while building the arm placement graph (" +
                                              std::to_string(options.time_limit_s) + " s)");
  if (!graph.infeasible_reason.empty()) return finish(SolveStatus::Infeasible, graph.infeasible_reason);

  geometry::JointPlannerOptions planner_options;
  planner_options.seed = options.seed;
  ArmOracle oracle(graph, planner_options);
  LoopOptions loop_options;
  loop_options.max_horizon = options.max_horizon;
  loop_options.deadline = deadline;
  loop_options.encoder = options.encoder;
  loop_options.log = options.log;
  const LoopResult loop = runRefinementLoop(graph.task, oracle, loop_options, stats);
  switch (loop.status) {
    case LoopStatus::TimeLimit:
      return finish(SolveStatus::TimeLimit, loop.reason + " (" + std::to_string(options.time_limit_s) + " s)");
    case LoopStatus::NoPlanInHorizon: return finish(SolveStatus::NoPlanInHorizon, loop.reason);
    case LoopStatus::Found: break;
  }
  plan.actions = armActions(graph, loop.plan, oracle);
  // Smoothed (unless options.smooth is off) and timed, then validated (docs/arms.md).
  const ValidationResult v = smoothAndTimePlan(problem, plan, options, deadline);
  for (const PlanAction& a : plan.actions) plan.cost += a.cost;
  stats.total_time_s = secondsSince(t0);
  if (!v.ok) throw std::logic_error("the solver's arm plan failed validation: " + v.message);
  return finish(SolveStatus::PlanFound, "");
}

}  // namespace weave
