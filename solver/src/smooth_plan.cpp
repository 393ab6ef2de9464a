// The last stage of solve(): smoothing and timing every motion of a plan (solver.h).
//
// The plan is replayed on the problem's collision scene step by step: objects where the plan has
// them at that step, every other robot at the configuration it has reached by then, holding what
// it holds there (a giver waiting at a handover holds the object out), and the moving robot's
// carried object attached to the link that holds it (a planar base's base link, an arm's hand
// link). Each transit and transfer is smoothed against that scene with geometry::smoothPath,
// which certifies the clearance of its result and replays it at the validator's resolution
// before returning it. Then every motion is timed under the robot's velocity and acceleration
// limits, and validatePlan checks the whole plan; a smoothed motion it still rejects (the
// validator also requires the robot's bounding box to stay over the floor, which smoothing only
// re-checks) goes back to the planner's path. The motions are smoothed on
// SolverOptions::smoothing_threads threads, each with a scene of its own (the replay before each
// motion recorded first); the plan is the same for any number.
//
// Arms (joint_path): the straight tool moves at either end of a motion (leaving and reaching an
// access configuration, arm_oracle.h) are kept as they are: the gripper must approach and leave
// along that line, and at the access configuration the fingers are millimetres from the object,
// within the clearance margin. Only the joint-space part between the two lines is smoothed, with
// every joint weighted 1 (rad) and replayed at the validator's 0.02 rad.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <numeric>
#include <optional>
#include <system_error>
#include <thread>

#include "weave/geometry/inverse_kinematics.h"
#include "weave/geometry/joint_motion.h"
#include "weave/geometry/planar_motion.h"
#include "weave/problem/problem_scene.h"
#include "weave/solver/plan_replay.h"
#include "weave/solver/solver.h"
#include "weave/solver/symbolic_binding.h"

namespace weave {
namespace {

using geometry::Clock;

constexpr double kArmReplayStep_rad = 0.02;  // ValidationOptions::step_rad
// An arm's warm start for Ipopt: segments of at most this many radians (unit joint weights)
// before densification. With the swept rows (trajectory.h) 0.5 against 0.3 (21 Panda solves with
// --arm-ipopt, 2 rounds): 17 % less smoothing time, joint-space cost 622.1 against 622.7 rad;
// Sussman's median share over 3 seeds 28-29 against 30-32 %, problem2's 36 against 44 %. 0.7
// was about as good (621.7 rad, 9 % less time).
constexpr double kArmMaxSegment_rad = 0.5;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

geometry::Path toPath(const std::vector<Eigen::Vector3d>& path) {
  geometry::Path out;
  for (const Eigen::Vector3d& q : path) out.push_back(q);
  return out;
}

std::vector<Eigen::Vector3d> fromPath(const geometry::Path& path) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::VectorXd& q : path) out.push_back(q.head<3>());
  return out;
}

// The link an arm holds objects with, as the validator finds it.
int handLink(const geometry::RobotModel& m) { return geometry::handLinkOf(m); }

geometry::TimingLimits limitsOf(const Robot& robot, bool planar3) {
  if (planar3) return {robot.velocityLimits().head<3>(), robot.accelerationLimits().head<3>()};
  return {robot.velocityLimits(), robot.accelerationLimits()};
}

// Times action a along its path; fills the timing part of its statistics.
void timeAction(const Robot& robot, PlanAction& a, MotionSmoothing& m) {
  if (isArmRobot(robot)) {
    a.trajectory = geometry::timeParameterize(a.joint_path, limitsOf(robot, false));
  } else {
    // Unwrapped: theta moves along the shorter arc between waypoints, as the validator replays it.
    a.trajectory = geometry::timeParameterize(geometry::unwrapPath(toPath(a.path), {2}), limitsOf(robot, true));
  }
  const geometry::TrajectoryStats ts = geometry::trajectoryStats(a.trajectory);
  m.duration_s = ts.duration_s;
  m.max_jerk = ts.max_jerk;
}

double motionLength(const Robot& robot, const PlanAction& a) {
  if (!isArmRobot(robot)) return geometry::pathLength(a.path);
  return a.joint_path.empty() ? 0.0 : geometry::pathLength(a.joint_path, Eigen::VectorXd::Ones(a.joint_path[0].size()));
}

// Arms: the path resampled every kArmResample_rad (largest joint change), then shortcut greedily:
// from each point, on to a far following point such that the straight joint-space motion to it
// replays collision-free at `step` (the validator's check).
// Corners are cut between waypoints too, which the planner's shortcutting (between its
// waypoints only) leaves. Not Ipopt by default: Ipopt with a certified clearance costs tens of
// milliseconds per arm motion, up to 60 % of the solve on the table-top examples (docs/arms.md).
constexpr double kArmResample_rad = 0.1;

geometry::Path replayShortcut(const geometry::ClearanceModel& m, const geometry::Path& path, const Eigen::VectorXd& step,
                              Clock::time_point deadline) {
  geometry::Path dense{path.front()};
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::VectorXd d = path[i + 1] - path[i];
    const int pieces = std::max(1, static_cast<int>(std::ceil(d.cwiseAbs().maxCoeff() / kArmResample_rad)));
    for (int p = 1; p < pieces; ++p) dense.push_back(path[i] + d * (static_cast<double>(p) / pieces));
    dense.push_back(path[i + 1]);  // exactly, so that the ends stay the path's
  }
  // From each point i the farthest j such that i -> j replays free is searched by galloping
  // (i + 2, i + 4, i + 8, ... while free) and then bisecting between the last free and the first
  // colliding one: O(log n) replays per step instead of one per point passed (the extension one
  // point at a time replayed the whole growing segment again each time: quadratic). Where the
  // free ends from i are a prefix (i -> j free up to some j and colliding after it) the result is
  // the same as extending one at a time; otherwise a shortcut that is also free. Every accepted
  // segment replays free.
  auto replaysFree = [&](std::size_t a, std::size_t b) {
    return geometry::replayPath(m, {dense[a], dense[b]}, step) < 0;
  };
  const std::size_t last = dense.size() - 1;
  geometry::Path out{dense.front()};
  std::size_t i = 0;
  while (i < last) {
    std::size_t good = i + 1, bad = last + 1;  // i -> good free (a piece of the path); i -> bad not
    for (std::size_t s = 2; good < last && Clock::now() < deadline; s *= 2) {
      const std::size_t j = std::min(i + s, last);
      if (!replaysFree(i, j)) {
        bad = j;
        break;
      }
      good = j;
    }
    while (bad <= last && good + 1 < bad && Clock::now() < deadline) {
      const std::size_t mid = good + (bad - good) / 2;
      (replaysFree(i, mid) ? good : bad) = mid;
    }
    out.push_back(dense[good]);
    i = good;
  }
  return out;
}

struct Smoothed {
  geometry::SmoothingResult result;
  geometry::Path path;  // the whole motion (for arms with the straight tool moves kept)
};

// The floors of every arm's own link pairs in scene ps (SceneClearance::termFloor at the arms'
// smoothing margin), found with each arm at its neutral configuration and nothing attached. A
// floor's value depends on the speed bounds of the SceneClearance that finds it, and those on
// where the robot stood when it was made: found here, they are the same for every worker, and
// the motions only look them up (otherwise the first motion of a worker would set them, and the
// plan would depend on which worker smoothed what).
void findLinkPairFloors(const Problem& problem, ProblemScene& ps, double margin_m, geometry::LinkPairFloors& floors) {
  geometry::CollisionScene& scene = ps.scene;
  for (std::size_t r = 0; r < problem.robots.size(); ++r) {
    if (!isArmRobot(problem.robots[r])) continue;
    const geometry::RobotId robot_id = ps.robots[r];
    const Eigen::VectorXd q0 = scene.robotConfiguration(robot_id);
    scene.setRobotConfiguration(robot_id, problem.robots[r].model->neutralConfiguration());
    {
      geometry::SceneClearance clearance(scene, robot_id);
      clearance.shareLinkPairFloors(&floors);
      const std::vector<geometry::BodyId>& links = scene.robotBodies(robot_id);
      auto isLink = [&](geometry::BodyId b) { return std::find(links.begin(), links.end(), b) != links.end(); };
      for (int k = 0; k < clearance.numTerms(); ++k) {
        const geometry::SceneClearance::Term t = clearance.term(k);
        if (t.b >= 0 && isLink(t.a) && isLink(t.b)) clearance.termFloor(k, margin_m);
      }
    }
    scene.setRobotConfiguration(robot_id, q0);
  }
}

// Smooths the motion of robot r (planar: a.path, arm: a.joint_path) in the scene as `replay`
// has it before the motion. Returns nothing when the motion is not smoothed (the reason in m).
// floors: the floors of the robots' link pairs found in this scene so far (SceneClearance::termFloor).
std::optional<Smoothed> smoothMotion(const Problem& problem, ProblemScene& ps, geometry::LinkPairFloors& floors,
                                     const PlanReplay& replay, int r, int o,
                                     const PlanAction& a, const SolverOptions& options, MotionSmoothing& m,
                                     Clock::time_point deadline) {
  const Robot& robot = problem.robots[r];
  const bool arm = isArmRobot(robot);
  const geometry::RobotId robot_id = ps.robots[r];
  geometry::CollisionScene& scene = ps.scene;
  scene.forgetDistanceWarmStarts();  // the result depends on this motion only (smoothAndTimePlan)
  replay.pose(problem, ps);
  const geometry::Path full = arm ? a.joint_path : geometry::unwrapPath(toPath(a.path), {2});
  scene.setRobotConfiguration(robot_id, full.front());

  // The part that is smoothed: for arms, between the straight tool moves.
  int head = 0, tail = 0;
  const int hand = arm ? handLink(*robot.model) : -1;
  if (arm) {
    head = straightToolSegments(*robot.model, hand, full);
    std::vector<Eigen::VectorXd> reversed(full.rbegin(), full.rend());
    tail = straightToolSegments(*robot.model, hand, reversed);
  }
  const int last = static_cast<int>(full.size()) - 1 - tail;
  if (last <= head) {
    m.status = "original";
    m.message = "the motion is only the straight tool moves";
    return std::nullopt;
  }
  const geometry::Path middle(full.begin() + head, full.begin() + last + 1);

  std::vector<std::pair<geometry::BodyId, int>> attached;
  std::vector<geometry::BodyId> allowed;  // planar: pairs allowed here; arm: pairs allowed before
  const geometry::BodyId body = a.type == ActionType::Transfer && o >= 0 ? ps.object_bodies[o] : -1;
  if (body >= 0 && arm) {
    scene.setBodyPose(body, robot.model->forwardKinematics(full.front())[hand] * a.X_BO);
    // detachHeld disallows the hand's links again, also those the problem allows: restored below,
    // so that the scene is as before for the next motion smoothed in it.
    for (geometry::BodyId link : scene.robotBodies(robot_id))
      if (scene.isCollisionAllowed(body, link)) allowed.push_back(link);
    geometry::attachHeld(scene, body, robot_id, hand);
    attached.emplace_back(body, hand);
  } else if (body >= 0) {
    const geometry::BodyId base_body = scene.robotBodies(robot_id).front();
    const int base_link = scene.linkOf(base_body);
    const Eigen::VectorXd& q = full.front();
    scene.setBodyPose(body, geometry::poseFromPlanar(q[0], q[1], q[2]) * a.X_BO);
    scene.attach(body, robot_id, base_link);
    for (geometry::BodyId link : scene.robotBodies(robot_id))
      if (!scene.isCollisionAllowed(body, link)) {
        scene.allowCollision(body, link);
        allowed.push_back(link);
      }
    attached.emplace_back(body, base_link);
  }
  scene.setRobotConfiguration(robot_id, middle.front());

  geometry::SmoothingOptions so = options.smoothing;
  Smoothed out;
  {
    geometry::SceneClearance clearance(scene, robot_id, attached);
    clearance.setFloorBounds(problem.floor_min_m, problem.floor_max_m);
    clearance.shareLinkPairFloors(&floors);
    const int n = robot.model->numDofs();
    const Eigen::VectorXd step = Eigen::VectorXd::Constant(n, kArmReplayStep_rad);
    // The arm's default: shortcut against the validator's replay (prefix: why Ipopt's result,
    // if any, was not used).
    auto armShortcut = [&](const std::string& prefix) {
      const Clock::time_point t_arm = Clock::now();
      geometry::SmoothingResult r;
      r.length_before = geometry::pathLength(middle, Eigen::VectorXd::Ones(n));
      if (Clock::now() >= deadline) {
        r.status = geometry::SmoothingStatus::Original;
        r.path = middle;
        r.message = prefix + "no time left to smooth";
      } else {
        r.path = replayShortcut(clearance, middle, step, deadline);
        const bool free = geometry::replayPath(clearance, r.path, step) < 0;
        r.status = free ? geometry::SmoothingStatus::Shortcut : geometry::SmoothingStatus::Original;
        if (!free) r.path = middle;
        r.message = prefix + (free ? "arm: shortcut against the validator's replay at 0.02 rad; clearance not certified"
                                   : "arm: the shortcut path collides in the replay");
      }
      r.length_after = geometry::pathLength(r.path, Eigen::VectorXd::Ones(n));
      r.waypoints = static_cast<int>(r.path.size());
      r.time_s = secondsSince(t_arm);
      return r;
    };
    if (arm && options.arm_ipopt) {
      // Ipopt over the joints (unit weights, the validator's replay step), warm-started from the
      // certified shortcut, which is also its fallback. Where neither holds (status original),
      // the replay shortcut follows.
      so.dof_weights = Eigen::VectorXd::Ones(n);
      so.replay_step = step;
      so.max_segment = kArmMaxSegment_rad;
      out.result = geometry::smoothPath(clearance, middle, so, deadline);
      if (out.result.status == geometry::SmoothingStatus::Original) {
        geometry::SmoothingResult fallback = armShortcut(out.result.message + "; ");
        fallback.ipopt_iterations = out.result.ipopt_iterations;
        fallback.ipopt_solves = out.result.ipopt_solves;
        fallback.ipopt_time_s = out.result.ipopt_time_s;
        fallback.converged = out.result.converged;
        fallback.time_s += out.result.time_s;
        out.result = std::move(fallback);
      }
    } else if (arm) {
      out.result = armShortcut("");
    } else {
      out.result = geometry::smoothPath(clearance, middle, so, deadline);
    }
  }
  out.path.assign(full.begin(), full.begin() + head);
  out.path.insert(out.path.end(), out.result.path.begin(), out.result.path.end());
  out.path.insert(out.path.end(), full.begin() + last + 1, full.end());

  if (body >= 0 && arm) {
    geometry::detachHeld(scene, body, robot_id, hand);
    for (geometry::BodyId l : allowed) scene.allowCollision(body, l);
  } else if (body >= 0) {
    scene.detach(body);
    for (geometry::BodyId l : allowed) scene.allowCollision(body, l, false);
  }
  return out;
}

}  // namespace

geometry::SmoothingOptions defaultPlanarSmoothing() {
  geometry::SmoothingOptions o;
  o.dof_weights = Eigen::Vector3d(1.0, 1.0, 0.2);
  o.replay_step = Eigen::Vector3d(0.005, 0.005, 0.02);
  return o;
}

ValidationResult smoothAndTimePlan(const Problem& problem, Plan& plan, const SolverOptions& options,
                                   Clock::time_point deadline) {
  const Clock::time_point t0 = Clock::now();
  PlanStatistics& stats = plan.stats;
  stats.motions.clear();
  stats.ipopt_iterations = 0;
  stats.ipopt_time_s = 0.0;
  // The planner's motions, to go back to: planar paths, or arms' joint paths.
  std::vector<std::vector<Eigen::Vector3d>> original(plan.actions.size());
  std::vector<std::vector<Eigen::VectorXd>> original_joints(plan.actions.size());

  // The motions to smooth, each with the replay before it (the scene it is smoothed in): a
  // motion's smoothing depends only on that, since smoothing keeps every path's ends.
  struct Job {
    std::size_t action = 0;
    int robot = -1, object = -1;
    std::optional<PlanReplay> before;
    MotionSmoothing m;
    std::optional<Smoothed> smoothed;
    double smoothing_s = 0.0;
    std::exception_ptr error;
  };
  std::vector<Job> jobs;
  {
    PlanReplay replay(problem);
    for (std::size_t i = 0; i < plan.actions.size(); ++i) {
      const PlanAction& a = plan.actions[i];
      const int r = problem.robotIndex(a.robot);
      const bool motion = a.type == ActionType::Transit || a.type == ActionType::Transfer;
      if (motion && r >= 0) {
        const Robot& robot = problem.robots[r];
        const bool arm = isArmRobot(robot);
        if (arm ? a.joint_path.empty() : a.path.empty()) continue;  // the validator names it
        Job& j = jobs.emplace_back();
        j.action = i;
        j.robot = r;
        j.object = a.type == ActionType::Transit ? -1 : problem.objectIndex(a.object);
        j.before = replay;
        j.m.action = static_cast<int>(i);
        j.m.length_before_m = motionLength(robot, a);
        original[i] = a.path;
        original_joints[i] = a.joint_path;
      }
      replay.apply(problem, a);
    }
  }
  auto sceneFor = [&] {
    ProblemScene ps = buildScene(problem);
    for (std::size_t r = 0; r < problem.robots.size(); ++r)
      if (isArmRobot(problem.robots[r])) geometry::allowCoupledFingers(ps.scene, ps.robots[r]);  // as the validator
    return ps;
  };
  auto smoothJob = [&](ProblemScene& ps, geometry::LinkPairFloors& floors, Job& j) {
    const Clock::time_point t_motion = Clock::now();
    const PlanAction& a = plan.actions[j.action];
    const Robot& robot = problem.robots[j.robot];
    const bool arm = isArmRobot(robot);
    const bool planar3 = !arm && robot.model->numDofs() == 3;
    const bool arm_ok = arm && a.joint_path.front().size() == robot.model->numDofs();
    try {
      if (!options.smooth) {
        j.m.status = "skipped";
      } else if (!planar3 && !arm_ok) {
        j.m.status = "skipped";
        j.m.message = "only 3-dof planar footprint robots and URDF robots are smoothed in plans";
      } else {
        j.smoothed = smoothMotion(problem, ps, floors, *j.before, j.robot, j.object, a, options, j.m, deadline);
      }
    } catch (...) {
      j.error = std::current_exception();
    }
    j.smoothing_s = secondsSince(t_motion);
  };
  // Each worker (worker 0: this thread) has a scene of its own and takes the next motion of a
  // shared queue, the longest first (the planner's path length, a proxy for the smoothing's
  // cost, in each robot's own units: Panda sussman's two longest motions took 60 % of it, and
  // fixed turns gave one worker both); under a tight deadline the short motions are the ones
  // cut. Every motion starts from the same state of its worker (smoothMotion forgets GJK's warm
  // starts, smoothPath the linear solver's orders), so the plan depends neither on T nor on
  // which worker smooths what. (MUMPS is not thread-safe.)
  const bool mumps = geometry::effectiveKktSolver(options.smoothing.kkt_solver) ==
                     geometry::SmoothingOptions::KktSolver::Mumps;
  const int workers = mumps ? 1 : std::max(1, std::min(options.smoothing_threads, static_cast<int>(jobs.size())));
  {
    // Every scene built here, before any thread starts: scenes share their meshes' FCL objects
    // (sharedGeometry), whose bounding boxes building a scene writes. (0.1 ms per scene.)
    std::vector<ProblemScene> scenes;
    for (int w = 0; w < workers; ++w) scenes.push_back(sceneFor());
    std::vector<geometry::LinkPairFloors> floors(static_cast<std::size_t>(workers));
    std::vector<std::size_t> order(jobs.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return jobs[x].m.length_before_m > jobs[y].m.length_before_m;
    });
    std::atomic<std::size_t> next{0};
    const bool arm_floors = options.smooth && options.arm_ipopt &&
                            std::any_of(problem.robots.begin(), problem.robots.end(), isArmRobot);
    std::vector<std::exception_ptr> worker_error(static_cast<std::size_t>(workers));
    auto runWorker = [&](int w) {
      if (arm_floors) {
        try {
          findLinkPairFloors(problem, scenes[w], geometry::smoothPathFloorThreshold(options.smoothing), floors[w]);
        } catch (...) {
          worker_error[w] = std::current_exception();
          return;
        }
      }
      for (std::size_t k = next++; k < order.size(); k = next++) smoothJob(scenes[w], floors[w], jobs[order[k]]);
    };
    std::vector<std::thread> threads;
    try {
      for (int w = 1; w < workers; ++w) threads.emplace_back(runWorker, w);
    } catch (const std::system_error&) {
      // no more threads: the same plan from fewer (each motion starts from the same state)
    }
    runWorker(0);  // this thread is worker 0, and takes what the others leave
    for (std::thread& t : threads) t.join();
    for (const std::exception_ptr& e : worker_error)
      if (e) std::rethrow_exception(e);
  }
  for (const Job& j : jobs)
    if (j.error) std::rethrow_exception(j.error);  // the first in plan order

  for (Job& j : jobs) {
    PlanAction& a = plan.actions[j.action];
    const Robot& robot = problem.robots[j.robot];
    const bool arm = isArmRobot(robot);
    MotionSmoothing& m = j.m;
    const Clock::time_point t_timing = Clock::now();
    if (const std::optional<Smoothed>& s = j.smoothed) {
      m.status = toString(s->result.status);
      m.message = s->result.message;
      if (s->result.closed_form) m.message = "closed form: the straight line between the ends, certified (no Ipopt)";
      m.min_clearance_m = s->result.min_clearance_m;
      m.ipopt_iterations = s->result.ipopt_iterations;
      m.ipopt_time_s = s->result.ipopt_time_s;
      if (s->result.status != geometry::SmoothingStatus::Original) {
        if (arm)
          a.joint_path = s->path;
        else
          a.path = fromPath(s->path);
      }
    }
    timeAction(robot, a, m);
    a.cost = motionLength(robot, a);
    m.length_after_m = a.cost;
    m.time_s = j.smoothing_s + secondsSince(t_timing);
    stats.ipopt_iterations += m.ipopt_iterations;
    stats.ipopt_time_s += m.ipopt_time_s;
    stats.motions.push_back(m);
  }

  stats.smoothing_time_s = secondsSince(t0);  // the validation below is not smoothing
  ValidationResult v = validatePlan(problem, plan);
  // A rejected smoothed motion goes back to the planner's path (at most once each).
  auto changed = [&](int i) {
    const PlanAction& a = plan.actions[i];
    return (!original[i].empty() && original[i] != a.path) ||
           (!original_joints[i].empty() && original_joints[i] != a.joint_path);
  };
  while (!v.ok && v.action >= 0 && changed(v.action)) {
    PlanAction& a = plan.actions[v.action];
    const Robot& robot = problem.robots[problem.robotIndex(a.robot)];
    for (MotionSmoothing& m : stats.motions)
      if (m.action == v.action) {
        m.message = "smoothed path rejected by the validator (" + v.message + "); the planner's path is kept";
        m.status = "original";
        a.path = original[v.action];
        a.joint_path = original_joints[v.action];
        a.cost = motionLength(robot, a);
        m.length_after_m = a.cost;
        m.min_clearance_m = 0.0;
        timeAction(robot, a, m);
      }
    v = validatePlan(problem, plan);
  }
  return v;
}

}  // namespace weave
