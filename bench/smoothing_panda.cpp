// The end-to-end Panda part of smoothing_bench (smoothing_panda.h).
//
// Straight-free: the plan is replayed on the problem's collision scene (objects where the plan
// has them at each step, every robot at the configuration it has reached, held objects with
// their hand), as smoothAndTimePlan (solver/src/smooth_plan.cpp) replays it. A motion's smoothed
// part is the joint path between the straight tool moves at its ends, found in the final path
// with the solver's tolerances (smoothing keeps those moves unchanged); its straight joint-space
// line is replayed at the validator's 0.02 rad with SceneClearance, the carried object attached
// to the hand.
#include "smoothing_panda.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <map>
#include <string>
#include <vector>

#include "weave/geometry/inverse_kinematics.h"
#include "weave/geometry/joint_motion.h"
#include "weave/geometry/trajectory.h"
#include "weave/problem/problem_scene.h"
#include "weave/solver/solver.h"

namespace weave::bench {
namespace {

// As in smooth_plan.cpp: IK holds the tool's orientation to 1e-3 rad and its position to 0.1 mm.
constexpr double kLineOrientation_rad = 5e-3;
constexpr double kLineOffset_m = 5e-4;
constexpr double kReplayStep_rad = 0.02;  // ValidationOptions::step_rad
// Motions whose smoothed part's ends are closer than this (joint space) get no ratio, as the
// tidy-up rows skip straight lines under 5 cm.
constexpr double kMinLine_rad = 0.05;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

bool isArm(const Robot& robot) { return !robot.model->footprint().has_value(); }

// The number of segments at the start of `path` that are a straight move of `link` with its
// orientation fixed (0 if none; a line needs two segments). The rule of smooth_plan.cpp.
int straightToolSegments(const geometry::RobotModel& m, int link, const geometry::Path& path) {
  if (path.size() < 3) return 0;
  const Isometry3d X0 = m.forwardKinematics(path[0])[link];
  const Isometry3d X1 = m.forwardKinematics(path[1])[link];
  const Vector3d d1 = X1.translation() - X0.translation();
  if (d1.norm() < 1e-4) return 0;
  const Vector3d u = d1.normalized();
  const Eigen::Quaterniond r0(X0.linear());
  double along = 0.0;
  int last = 0;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Isometry3d X = m.forwardKinematics(path[k])[link];
    const Vector3d p = X.translation() - X0.translation();
    const double s = p.dot(u);
    if (r0.angularDistance(Eigen::Quaterniond(X.linear())) > kLineOrientation_rad) break;
    if ((p - s * u).norm() > kLineOffset_m || s < along - kLineOffset_m) break;
    along = s;
    last = static_cast<int>(k);
  }
  return last >= 2 ? last : 0;
}

struct StraightCheck {
  bool checked = false;  // an arm motion with a smoothed part, in a plan this replay handles
  bool free = false;     // the straight line between that part's ends replays collision-free
  double line_rad = 0.0;      // its length (joint space, every joint weighted 1)
  double smoothed_rad = 0.0;  // the length of the smoothed part in the plan
};

// Per action index (transits and transfers of arms only). Plans with symbolic actions (whose
// conditional obstacles this replay does not model) get no entries.
std::map<int, StraightCheck> straightChecks(const Problem& problem, const Plan& plan) {
  std::map<int, StraightCheck> out;
  if (std::any_of(plan.actions.begin(), plan.actions.end(), [](const PlanAction& a) { return a.type == ActionType::Symbolic; }))
    return out;
  ProblemScene ps = buildScene(problem);
  std::vector<Eigen::VectorXd> q;
  std::vector<int> held;
  std::vector<Isometry3d> X_HO;  // held object in the hand (arms) or base (planar) frame
  std::vector<Isometry3d> X_WO;
  for (std::size_t r = 0; r < problem.robots.size(); ++r) {
    if (isArm(problem.robots[r])) geometry::allowCoupledFingers(ps.scene, ps.robots[r]);
    q.push_back(problem.robots[r].q_start);
    held.push_back(-1);
    X_HO.push_back(Isometry3d::Identity());
  }
  for (const Object& o : problem.objects) X_WO.push_back(o.X_WO_initial);
  auto holdingFrame = [&](int r) {
    const Robot& robot = problem.robots[r];
    if (isArm(robot)) return robot.model->forwardKinematics(q[r])[geometry::handLinkOf(*robot.model)];
    return geometry::poseFromPlanar(q[r][0], q[r][1], q[r][2]);
  };
  auto pose = [&]() {
    for (std::size_t r = 0; r < q.size(); ++r) ps.scene.setRobotConfiguration(ps.robots[r], q[r]);
    std::vector<Isometry3d> X = X_WO;
    for (std::size_t r = 0; r < held.size(); ++r)
      if (held[r] >= 0) X[held[r]] = holdingFrame(static_cast<int>(r)) * X_HO[r];
    for (std::size_t k = 0; k < X.size(); ++k) ps.scene.setBodyPose(ps.object_bodies[k], X[k]);
  };

  for (std::size_t i = 0; i < plan.actions.size(); ++i) {
    const PlanAction& a = plan.actions[i];
    const int r = problem.robotIndex(a.robot);
    const int o = a.object.empty() ? -1 : problem.objectIndex(a.object);
    if (r < 0) continue;
    const Robot& robot = problem.robots[r];
    const bool arm = isArm(robot);
    const bool motion = a.type == ActionType::Transit || a.type == ActionType::Transfer;
    if (motion && arm && a.joint_path.size() >= 2 && a.joint_path.front().size() == q[r].size()) {
      const geometry::Path& full = a.joint_path;
      const geometry::RobotModel& model = *robot.model;
      const int hand = geometry::handLinkOf(model);
      const int head = straightToolSegments(model, hand, full);
      const int tail = straightToolSegments(model, hand, geometry::Path(full.rbegin(), full.rend()));
      const int last = static_cast<int>(full.size()) - 1 - tail;
      if (last > head) {
        const geometry::Path middle(full.begin() + head, full.begin() + last + 1);
        pose();
        geometry::CollisionScene& scene = ps.scene;
        const geometry::RobotId id = ps.robots[r];
        std::vector<std::pair<geometry::BodyId, int>> attached;
        const geometry::BodyId body = a.type == ActionType::Transfer && o >= 0 ? ps.object_bodies[o] : -1;
        scene.setRobotConfiguration(id, middle.front());
        if (body >= 0) {
          scene.setBodyPose(body, model.forwardKinematics(middle.front())[hand] * a.X_BO);
          geometry::attachHeld(scene, body, id, hand);
          attached.emplace_back(body, hand);
        }
        StraightCheck c;
        c.checked = true;
        c.line_rad = (middle.back() - middle.front()).norm();
        c.smoothed_rad = geometry::pathLength(middle, Eigen::VectorXd::Ones(model.numDofs()));
        {
          geometry::SceneClearance clearance(scene, id, attached);
          clearance.setFloorBounds(problem.floor_min_m, problem.floor_max_m);
          const Eigen::VectorXd step = Eigen::VectorXd::Constant(model.numDofs(), kReplayStep_rad);
          c.free = geometry::replayPath(clearance, {middle.front(), middle.back()}, step) < 0;
        }
        if (body >= 0) geometry::detachHeld(scene, body, id, hand);
        out[static_cast<int>(i)] = c;
      }
    }
    // The action's effect, as smooth_plan.cpp's Replay::apply.
    switch (a.type) {
      case ActionType::Transit:
      case ActionType::Transfer:
        if (arm && !a.joint_path.empty() && a.joint_path.back().size() == q[r].size()) q[r] = a.joint_path.back();
        if (!arm && !a.path.empty() && q[r].size() >= 3) q[r].head<3>() = a.path.back();
        break;
      case ActionType::Pick:
        if (arm && a.joint_path.size() == 1 && a.joint_path[0].size() == q[r].size()) q[r] = a.joint_path[0];
        if (o >= 0) {
          held[r] = o;
          X_HO[r] = a.X_BO;
        }
        break;
      case ActionType::Place:
        if (arm && a.joint_path.size() == 1 && a.joint_path[0].size() == q[r].size()) q[r] = a.joint_path[0];
        if (o >= 0) X_WO[o] = a.X_WO;
        if (held[r] == o) held[r] = -1;
        break;
      case ActionType::Push:
        if (o >= 0) X_WO[o] = a.X_WO_to;
        break;
      case ActionType::Handover:
        for (int& h : held)
          if (h == o) h = -1;
        if (o >= 0) {
          X_WO[o] = a.X_WO;
          held[r] = o;
          X_HO[r] = a.X_BO;
        }
        break;
      default: break;
    }
  }
  return out;
}

std::string resolve(const std::string& name) {
  auto endsWith = [&](const char* s) {
    const std::string e(s);
    return name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  if (endsWith(".yaml") || endsWith(".yml") || endsWith(".json")) return name;
  return std::string(WEAVE_SOURCE_DIR) + "/examples/panda_table/" + name + ".yaml";
}

}  // namespace

std::vector<std::string> defaultPandaExamples() {
  return {"sussman", "three_blocks", "blocks4", "hanoi4", "mixed_heights_tower"};
}

int pandaExampleRows(const std::vector<std::string>& problems, int seeds, double time_limit_s) {
  std::printf("\n| Panda problem | solved (validated) | motions | smoothed (closed form) / shortcut (Ipopt longer) / kept | median length reduction (joint space) | "
              "median smoothing ms per motion | median smoothing share of total | median total s | straight-free motions (of checked) | "
              "median / max length ratio to the straight line | median Ipopt iterations / ms per motion | median ms per run outside the motions |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  std::vector<std::string> failures;
  for (const std::string& name : problems) {
    const std::string file = resolve(name);
    const std::string label = name.find('/') == std::string::npos ? name : file.substr(file.find_last_of('/') + 1);
    Problem problem;
    try {
      problem = loadProblem(file);
    } catch (const std::exception& e) {
      for (int seed = 1; seed <= seeds; ++seed) failures.push_back(label + " seed " + std::to_string(seed) + ": " + e.what());
      std::printf("| %s | 0/%d | | | | | | | | | | |\n", label.c_str(), seeds);
      continue;
    }
    std::vector<double> reduction, ms, share, total, ratio, iterations, ipopt_ms, outside_ms;
    int solved = 0, motions = 0, smoothed = 0, shortcut = 0, kept = 0, closed_form = 0, longer = 0, checked = 0, straight = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      SolverOptions o;  // as `weave solve --seed S --time-limit T` sets them
      o.seed = static_cast<std::uint32_t>(seed);
      o.time_limit_s = time_limit_s;
      const std::string run = label + " seed " + std::to_string(seed);
      SolveResult r;
      try {
        r = solve(problem, o);
      } catch (const std::exception& e) {
        failures.push_back(run + ": error: " + e.what());
        continue;
      }
      const PlanStatistics& s = r.plan.stats;
      if (r.status != SolveStatus::PlanFound) {
        failures.push_back(run + ": " + toString(r.status) + ": " + r.reason);
        continue;
      }
      const ValidationResult v = validatePlan(problem, r.plan);  // again, independently of solve()
      if (!v.ok) {
        failures.push_back(run + ": invalid plan (action " + std::to_string(v.action) + "): " + v.message);
        continue;
      }
      ++solved;
      share.push_back(s.smoothing_time_s / s.total_time_s);
      total.push_back(s.total_time_s);
      double motions_s = 0.0;
      for (const MotionSmoothing& m : s.motions) motions_s += m.time_s;
      outside_ms.push_back(1000 * (s.smoothing_time_s - motions_s));
      const std::map<int, StraightCheck> lines = straightChecks(problem, r.plan);
      for (const MotionSmoothing& m : s.motions) {
        ++motions;
        smoothed += m.status == "smoothed";
        shortcut += m.status == "shortcut";
        kept += m.status == "original";
        closed_form += m.message.rfind("closed form", 0) == 0;
        longer += m.message.find("longer than its warm start") != std::string::npos;
        ms.push_back(1000 * m.time_s);
        iterations.push_back(m.ipopt_iterations);
        ipopt_ms.push_back(1000 * m.ipopt_time_s);
        if (m.length_before_m > 1e-9) reduction.push_back(1 - m.length_after_m / m.length_before_m);
        const auto c = lines.find(m.action);
        if (c == lines.end()) continue;
        ++checked;
        if (c->second.free && c->second.line_rad > kMinLine_rad) {
          ++straight;
          ratio.push_back(c->second.smoothed_rad / c->second.line_rad);
        }
      }
      std::fprintf(stderr, "%s: ok, %.2f s (smoothing %.3f s), %zu motions\n", run.c_str(), s.total_time_s, s.smoothing_time_s,
                   s.motions.size());
    }
    std::printf("| %s | %d/%d | %d | %d (%d) / %d (%d) / %d | %.1f %% | %.1f | %.1f %% | %.3f | %d (%d) | %.3f / %.3f | %.0f / %.1f | %.1f |\n",
                label.c_str(), solved, seeds, motions, smoothed, closed_form, shortcut, longer, kept, 100 * median(reduction), median(ms),
                100 * median(share), median(total), straight, checked, median(ratio),
                ratio.empty() ? 0.0 : *std::max_element(ratio.begin(), ratio.end()), median(iterations), median(ipopt_ms),
                median(outside_ms));
    std::fflush(stdout);
  }
  for (const std::string& f : failures) std::printf("failed: %s\n", f.c_str());
  return static_cast<int>(failures.size());
}

}  // namespace weave::bench
