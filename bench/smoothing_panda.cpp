// The end-to-end Panda part of smoothing_bench (smoothing_panda.h).
//
// Straight-free: the plan is replayed on the problem's collision scene (objects where the plan
// has them at each step, every robot at the configuration it has reached, held objects with
// their hand: PlanReplay, as smoothAndTimePlan replays it). A motion's smoothed part is the joint
// path between the straight tool moves at its ends (straightToolSegments, which smoothing keeps
// unchanged); its straight joint-space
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
#include "weave/solver/plan_replay.h"
#include "weave/solver/solver.h"

namespace weave::bench {
namespace {

constexpr double kReplayStep_rad = 0.02;  // ValidationOptions::step_rad
// Motions whose smoothed part's ends are closer than this (joint space) get no ratio, as the
// tidy-up rows skip straight lines under 5 cm.
constexpr double kMinLine_rad = 0.05;

struct StraightCheck {
  bool checked = false;  // an arm motion with a smoothed part, in a plan this replay handles
  bool free = false;     // the straight line between that part's ends replays collision-free
  double line_rad = 0.0;      // its length (joint space, every joint weighted 1)
  double smoothed_rad = 0.0;  // the length of the smoothed part in the plan
};

// Per action index (transits and transfers of arms only).
std::map<int, StraightCheck> straightChecks(const Problem& problem, const Plan& plan) {
  std::map<int, StraightCheck> out;
  ProblemScene ps = buildScene(problem);
  for (std::size_t r = 0; r < problem.robots.size(); ++r)
    if (isArmRobot(problem.robots[r])) geometry::allowCoupledFingers(ps.scene, ps.robots[r]);
  PlanReplay replay(problem);
  for (std::size_t i = 0; i < plan.actions.size(); ++i) {
    const PlanAction& a = plan.actions[i];
    const int r = problem.robotIndex(a.robot);
    const int o = a.object.empty() ? -1 : problem.objectIndex(a.object);
    const bool motion = a.type == ActionType::Transit || a.type == ActionType::Transfer;
    if (r >= 0 && motion && isArmRobot(problem.robots[r]) && a.joint_path.size() >= 2 &&
        a.joint_path.front().size() == replay.q[r].size()) {
      const geometry::Path& full = a.joint_path;
      const geometry::RobotModel& model = *problem.robots[r].model;
      const int hand = geometry::handLinkOf(model);
      const int head = straightToolSegments(model, hand, full);
      const int tail = straightToolSegments(model, hand, geometry::Path(full.rbegin(), full.rend()));
      const int last = static_cast<int>(full.size()) - 1 - tail;
      if (last > head) {
        const geometry::Path middle(full.begin() + head, full.begin() + last + 1);
        replay.pose(problem, ps);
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
    replay.apply(problem, a);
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

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void SmoothingTally::addRun(const PlanStatistics& s) {
  share.push_back(s.smoothing_time_s / s.total_time_s);
  total.push_back(s.total_time_s);
  double motions_s = 0.0;  // smoothing and timing of the motions themselves
  for (const MotionSmoothing& m : s.motions) {
    motions_s += m.time_s;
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
  }
  // Above 1: motions smoothed at once (SolverOptions::smoothing_threads); the stage's work
  // outside the motions (scene building, stats) makes it smaller.
  overlap.push_back(s.smoothing_time_s > 0.0 ? motions_s / s.smoothing_time_s : 0.0);
}

std::vector<std::string> defaultPandaExamples() {
  return {"sussman", "three_blocks", "blocks4", "hanoi4", "mixed_heights_tower"};
}

int pandaExampleRows(const std::vector<std::string>& problems, int seeds, double time_limit_s, bool arm_ipopt) {
  std::printf("\n| Panda problem | solved (validated) | motions | smoothed (closed form) / shortcut (Ipopt longer) / kept | median length reduction (joint space) | "
              "median smoothing ms per motion | median smoothing share of total | median total s | straight-free motions (of checked) | "
              "median / max length ratio to the straight line | median Ipopt iterations / ms per motion | median sum of motion times / stage time |\n");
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
    SmoothingTally t;
    std::vector<double> ratio;
    int solved = 0, checked = 0, straight = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      SolverOptions o;  // as `weave solve --seed S --time-limit T` sets them
      o.seed = static_cast<std::uint32_t>(seed);
      o.time_limit_s = time_limit_s;
      o.arm_ipopt = arm_ipopt;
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
      t.addRun(s);
      const std::map<int, StraightCheck> lines = straightChecks(problem, r.plan);
      for (const MotionSmoothing& m : s.motions) {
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
    std::printf("| %s | %d/%d | %d | %d (%d) / %d (%d) / %d | %.1f %% | %.1f | %.1f %% | %.3f | %d (%d) | %.3f / %.3f | %.0f / %.1f | %.2f |\n",
                label.c_str(), solved, seeds, t.motions, t.smoothed, t.closed_form, t.shortcut, t.longer, t.kept,
                100 * median(t.reduction), median(t.ms), 100 * median(t.share), median(t.total), straight, checked, median(ratio),
                ratio.empty() ? 0.0 : *std::max_element(ratio.begin(), ratio.end()), median(t.iterations), median(t.ipopt_ms),
                median(t.overlap));
    std::fflush(stdout);
  }
  for (const std::string& f : failures) std::printf("failed: %s\n", f.c_str());
  return static_cast<int>(failures.size());
}

}  // namespace weave::bench
