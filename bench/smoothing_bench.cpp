// Smoothing benchmark (issue 7): solves tidy-up problems with smoothing on, over several seeds,
// and reports per problem the median path-length reduction of a motion, the smoothing time per
// motion, smoothing's share of the total solve time, how motions ended (smoothed, of them in
// closed form: the certified straight line, no Ipopt; shortcut, of them because Ipopt's path was
// longer than its warm start; kept), and, for motions whose straight line between the ends is
// collision-free (replayed here at 5 mm / 0.02 rad in the scene of that step), the ratio of the
// smoothed length to it. Each seed is also solved with --no-smooth (the same plan with the
// planner's paths): the summed timed duration of the motions and the median of their largest
// jerk, smoothed against not, say whether smoothing made the motions quicker and smoother to
// execute.
//
//   build/bench/smoothing_bench [--seeds 5] [--time-limit 60] [--problems a.yaml,b.yaml] [--panda N] [--all-rows 1] [--why 1]
//                               [--motions FILE] [--band M] [--progress K] [--progress-tol F] [--kkt mumps]
//                               [--acceleration-weight W]
// --motions FILE: one CSV line per motion (status, Ipopt iterations and time, straight-free, lengths).
// --band M, --progress K, --progress-tol F: SmoothingOptions::active_band_m, progress_iterations
// (0: off) and progress_tolerance, for A/B runs in the same binary.
// --acceleration-weight W: SmoothingOptions::acceleration_weight.
// --kkt mumps: Ipopt's steps solved by MUMPS instead of weave's sparse LDL^T (SmoothingOptions::kkt_solver).
// --panda-examples LIST: after the tables above, the end-to-end Panda rows (smoothing_panda.h):
// each problem of LIST (names in examples/panda_table or paths, comma-separated; "default":
// sussman, three_blocks, blocks4, hanoi4, mixed_heights_tower) solved for seeds 1..--seeds, every
// plan validated again (failed runs listed; exit code 1 if any). --arm-ipopt 0: with the arms'
// motions only shortcut (weave solve --arm-shortcut; through Ipopt by default).
// --why 1: every motion that was not smoothed, with its time and the smoother's message, on stderr.
// "Outside the motions": smoothing_time_s of a run less the time of its motions (smoothing and
// timing each): building the scene for smoothing and the rest of that stage.
// --all-rows 1: every clearance row and every slack in the NLP (the formulation before the active
// set and the fixed directions), for an A/B in the same binary.
// Default problems: examples/tidyup/scenario1_n1..6, scenario2, scenario3. The solver does not
// plan arms yet, so for the Panda (examples/panda_table/three_blocks.yaml) N joint-space paths
// from the start to seeded random collision-free configurations are planned with
// JointMotionPlanner (OMPL RRTConnect, shortcut) and smoothed with the same smoother (8 dofs).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <random>

#include "weave/geometry/joint_motion.h"
#include "weave/geometry/planar_motion.h"
#include "weave/geometry/trajectory.h"
#include "weave/problem/problem_scene.h"
#include "weave/solver/solver.h"
#include "smoothing_panda.h"

namespace {

using namespace weave;

using weave::bench::median;

// For each transit and transfer of the plan (in order): is the straight motion between its ends
// collision-free with the objects where the plan has them (and the carried one attached)?
std::vector<bool> straightFree(const Problem& problem, const Plan& plan) {
  ProblemScene ps = buildScene(problem);
  geometry::CollisionScene& scene = ps.scene;
  const geometry::RobotId robot = ps.robots.front();
  const geometry::BodyId base = scene.robotBodies(robot).front();
  std::vector<Isometry3d> X_WO;
  for (const Object& o : problem.objects) X_WO.push_back(o.X_WO_initial);
  std::vector<bool> out;
  for (const PlanAction& a : plan.actions) {
    const int o = a.type == ActionType::Transit ? -1 : problem.objectIndex(a.object);
    if (a.type == ActionType::Place) X_WO[o] = a.X_WO;
    if (a.type == ActionType::Push) X_WO[o] = a.X_WO_to;
    if (a.type != ActionType::Transit && a.type != ActionType::Transfer) continue;
    for (std::size_t k = 0; k < X_WO.size(); ++k) scene.setBodyPose(ps.object_bodies[k], X_WO[k]);
    const Eigen::Vector3d q0 = a.path.front();
    scene.setRobotConfiguration(robot, q0);
    std::vector<std::pair<geometry::BodyId, int>> attached;
    if (a.type == ActionType::Transfer) {
      const geometry::BodyId body = ps.object_bodies[o];
      scene.setBodyPose(body, geometry::poseFromPlanar(q0.x(), q0.y(), q0.z()) * a.X_BO);
      scene.attach(body, robot, scene.linkOf(base));
      for (geometry::BodyId l : scene.robotBodies(robot)) scene.allowCollision(body, l);
      attached.emplace_back(body, scene.linkOf(base));
    }
    {
      geometry::SceneClearance clearance(scene, robot, attached);
      clearance.setFloorBounds(problem.floor_min_m, problem.floor_max_m);
      const geometry::Path line =
          geometry::unwrapPath({Eigen::VectorXd(a.path.front()), Eigen::VectorXd(a.path.back())}, {2});
      out.push_back(geometry::replayPath(clearance, line, Eigen::Vector3d(0.005, 0.005, 0.02)) < 0);
    }
    for (const auto& [body, link] : attached) {
      scene.detach(body);
      for (geometry::BodyId l : scene.robotBodies(robot)) scene.allowCollision(body, l, false);
    }
  }
  return out;
}

// Joint-space paths of the Panda smoothed: one table row.
void pandaRows(int n, std::uint32_t seed) {
  const Problem problem = loadProblem(std::string(WEAVE_SOURCE_DIR) + "/examples/panda_table/three_blocks.yaml");
  ProblemScene ps = buildScene(problem);
  const geometry::RobotId robot = ps.robots.front();
  const geometry::RobotModel& model = *problem.robots.front().model;
  geometry::JointPlannerOptions jo;
  jo.seed = seed;
  geometry::JointMotionPlanner planner(ps.scene, robot, {}, jo);
  std::mt19937 rng(seed);
  const Eigen::VectorXd q0 = problem.robots.front().q_start;
  std::vector<double> reduction, ms, ratio, iterations;
  int smoothed = 0, shortcut = 0, kept = 0, paths = 0, straight = 0;
  const auto far = geometry::Clock::now() + std::chrono::seconds(60);
  for (int attempt = 0; paths < n && attempt < 20 * n; ++attempt) {
    Eigen::VectorXd q = q0;
    for (int d : planner.dofs()) {
      std::uniform_real_distribution<double> u(model.lowerLimits()[d], model.upperLimits()[d]);
      q[d] = u(rng);
    }
    if (!planner.isValid(q)) continue;
    const geometry::JointResult r = planner.plan(q0, q, far);
    if (r.status != geometry::JointStatus::Found || r.path.size() < 2) continue;
    ++paths;
    ps.scene.setRobotConfiguration(robot, q0);
    geometry::SceneClearance clearance(ps.scene, robot);
    geometry::SmoothingOptions so;
    so.replay_step = Eigen::VectorXd::Constant(model.numDofs(), 0.01);
    const geometry::SmoothingResult s = geometry::smoothPath(clearance, r.path, so, far);
    smoothed += s.status == geometry::SmoothingStatus::Smoothed;
    shortcut += s.status == geometry::SmoothingStatus::Shortcut;
    kept += s.status == geometry::SmoothingStatus::Original;
    ms.push_back(1000 * s.time_s);
    iterations.push_back(s.ipopt_iterations);
    reduction.push_back(1 - s.length_after / s.length_before);
    if (planner.isMotionValid(q0, q)) {
      ++straight;
      ratio.push_back(s.length_after / (q - q0).norm());
    }
  }
  std::printf("| panda three_blocks (joint space, %d paths) | %d | %d / %d / %d | %.1f %% | %.1f | median Ipopt iterations %.0f | | %d | %.3f / %.3f |\n",
              n, paths, smoothed, shortcut, kept, 100 * median(reduction), median(ms), median(iterations), straight,
              median(ratio), ratio.empty() ? 0.0 : *std::max_element(ratio.begin(), ratio.end()));
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 5;
  double time_limit = 60;
  std::string problems;
  int panda = 10;
  bool all_rows = false, why = false;
  std::string motions_file;
  std::string panda_examples;  // --panda-examples
  bool arm_ipopt = true;       // --arm-ipopt 0: the Panda examples' arms only shortcut (weave solve --arm-shortcut)
  double band = -1;   // --band: SmoothingOptions::active_band_m (default: the solver's)
  bool mumps = false;  // --kkt mumps
  double acceleration_weight = -1;  // --acceleration-weight
  int progress = -1;  // --progress: SmoothingOptions::progress_iterations (0: off)
  double progress_tol = -1;  // --progress-tol: SmoothingOptions::progress_tolerance
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--seeds") seeds = std::atoi(argv[i + 1]);
    else if (a == "--time-limit") time_limit = std::atof(argv[i + 1]);
    else if (a == "--problems") problems = argv[i + 1];
    else if (a == "--panda") panda = std::atoi(argv[i + 1]);
    else if (a == "--all-rows") all_rows = std::atoi(argv[i + 1]) != 0;
    else if (a == "--why") why = std::atoi(argv[i + 1]) != 0;
    else if (a == "--motions") motions_file = argv[i + 1];
    else if (a == "--panda-examples") panda_examples = argv[i + 1];
    else if (a == "--arm-ipopt") arm_ipopt = std::atoi(argv[i + 1]) != 0;
    else if (a == "--band") band = std::atof(argv[i + 1]);
    else if (a == "--kkt") mumps = std::string(argv[i + 1]) == "mumps";
    else if (a == "--acceleration-weight") acceleration_weight = std::atof(argv[i + 1]);
    else if (a == "--progress") progress = std::atoi(argv[i + 1]);
    else if (a == "--progress-tol") progress_tol = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  std::vector<std::string> files;
  if (problems.empty()) {
    for (int n = 1; n <= 6; ++n) files.push_back(std::string(WEAVE_SOURCE_DIR) + "/examples/tidyup/scenario1_n" + std::to_string(n) + ".yaml");
    files.push_back(std::string(WEAVE_SOURCE_DIR) + "/examples/tidyup/scenario2.yaml");
    files.push_back(std::string(WEAVE_SOURCE_DIR) + "/examples/tidyup/scenario3.yaml");
  } else {
    std::stringstream s(problems);
    for (std::string f; std::getline(s, f, ',');) files.push_back(f);
  }
  std::printf("| problem | solved | motions | smoothed (closed form) / shortcut (Ipopt longer) / kept | median length reduction | median smoothing ms per motion | "
              "median smoothing share of total | median total s | straight-free motions | median / max length ratio to the straight line | "
              "median Ipopt iterations / ms per motion | median sum of motion times / stage time | "
              "timed duration s, smoothed / --no-smooth (sum) | median max jerk, smoothed / --no-smooth |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<double> all_reduction, all_share, all_time, all_ratio;
  double all_duration = 0.0, all_duration_raw = 0.0;
  FILE* motions_out = motions_file.empty() ? nullptr : std::fopen(motions_file.c_str(), "w");
  if (!motions_file.empty() && !motions_out) {
    std::fprintf(stderr, "cannot write %s\n", motions_file.c_str());
    return 2;
  }
  if (motions_out)
    std::fprintf(motions_out, "problem,seed,action,status,ipopt_iterations,ipopt_ms,ms,straight_free,length_before_m,length_after_m,smoothing_s,total_s,message\n");
  for (const std::string& file : files) {
    Problem problem;
    try {
      problem = loadProblem(file);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());  // names the file and what is wrong with it
      return 2;
    }
    weave::bench::SmoothingTally t;
    std::vector<double> ratio, jerk, jerk_raw;
    double duration = 0.0, duration_raw = 0.0;  // timed motions, summed over the seeds solved both ways
    int solved = 0, straight = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      SolverOptions o;
      o.seed = static_cast<std::uint32_t>(seed);
      o.time_limit_s = time_limit;
      if (band >= 0) o.smoothing.active_band_m = band;
      if (mumps) o.smoothing.kkt_solver = geometry::SmoothingOptions::KktSolver::Mumps;
      if (acceleration_weight >= 0) o.smoothing.acceleration_weight = acceleration_weight;
      if (progress >= 0) o.smoothing.progress_iterations = progress;
      if (progress_tol >= 0) o.smoothing.progress_tolerance = progress_tol;
      if (all_rows) {
        o.smoothing.active_band_m = std::numeric_limits<double>::infinity();
        o.smoothing.fix_direction_above = std::numeric_limits<double>::infinity();
      }
      const SolveResult r = solve(problem, o);
      if (r.status != SolveStatus::PlanFound) continue;
      ++solved;
      const PlanStatistics& s = r.plan.stats;
      // The same seed without smoothing: the planner's paths, timed the same way (same search,
      // same plan; only the motions differ).
      SolverOptions raw_options = o;
      raw_options.smooth = false;
      const SolveResult raw = solve(problem, raw_options);
      if (raw.status == SolveStatus::PlanFound && raw.plan.stats.motions.size() == s.motions.size()) {
        for (std::size_t k = 0; k < s.motions.size(); ++k) {
          duration += s.motions[k].duration_s;
          duration_raw += raw.plan.stats.motions[k].duration_s;
          jerk.push_back(s.motions[k].max_jerk);
          jerk_raw.push_back(raw.plan.stats.motions[k].max_jerk);
        }
      }
      t.addRun(s);
      const std::vector<bool> free = straightFree(problem, r.plan);
      for (std::size_t k = 0; k < s.motions.size(); ++k) {
        const MotionSmoothing& m = s.motions[k];
        if (why && m.status != "smoothed")
          std::fprintf(stderr, "%s seed %d action %d: %s after %d Ipopt iterations, %.1f ms: %s\n", file.c_str(), seed,
                       m.action, m.status.c_str(), m.ipopt_iterations, 1000 * m.time_s, m.message.c_str());
        if (motions_out)
          std::fprintf(motions_out, "%s,%d,%d,%s,%d,%.3f,%.3f,%d,%.4f,%.4f,%.4f,%.4f,\"%s\"\n",
                       file.substr(file.find_last_of('/') + 1).c_str(), seed, m.action, m.status.c_str(),
                       m.ipopt_iterations, 1000 * m.ipopt_time_s, 1000 * m.time_s, k < free.size() && free[k] ? 1 : 0,
                       m.length_before_m, m.length_after_m, s.smoothing_time_s, s.total_time_s, m.message.c_str());
        const PlanAction& a = r.plan.actions[m.action];
        const double line = (a.path.back().head<2>() - a.path.front().head<2>()).norm();
        if (k < free.size() && free[k] && line > 0.05) {
          ++straight;
          ratio.push_back(m.length_after_m / line);
        }
      }
    }
    const std::string name = file.substr(file.find_last_of('/') + 1);
    std::printf("| %s | %d/%d | %d | %d (%d) / %d (%d) / %d | %.1f %% | %.1f | %.1f %% | %.3f | %d | %.3f / %.3f | %.0f / %.1f | %.2f | %.1f / %.1f | %.0f / %.0f |\n", name.c_str(),
                solved, seeds, t.motions, t.smoothed, t.closed_form, t.shortcut, t.longer, t.kept, 100 * median(t.reduction),
                median(t.ms), 100 * median(t.share), median(t.total), straight, median(ratio),
                ratio.empty() ? 0.0 : *std::max_element(ratio.begin(), ratio.end()), median(t.iterations), median(t.ipopt_ms),
                median(t.overlap), duration, duration_raw, median(jerk), median(jerk_raw));
    all_duration += duration;
    all_duration_raw += duration_raw;
    std::fflush(stdout);
    all_reduction.insert(all_reduction.end(), t.reduction.begin(), t.reduction.end());
    all_share.insert(all_share.end(), t.share.begin(), t.share.end());
    all_time.insert(all_time.end(), t.ms.begin(), t.ms.end());
    all_ratio.insert(all_ratio.end(), ratio.begin(), ratio.end());
  }
  std::printf("| all | | %zu | | %.1f %% | %.1f | %.1f %% | | %zu | %.3f / %.3f | | | %.1f / %.1f | |\n", all_time.size(),
              100 * median(all_reduction), median(all_time), 100 * median(all_share), all_ratio.size(), median(all_ratio),
              all_ratio.empty() ? 0.0 : *std::max_element(all_ratio.begin(), all_ratio.end()), all_duration, all_duration_raw);
  if (motions_out) std::fclose(motions_out);
  if (panda > 0) {
    std::printf("\n| robot | paths | smoothed / shortcut / kept | median length reduction | median smoothing ms per path | | | straight-free paths | median / max length ratio to the straight line |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    pandaRows(panda, 1);
  }
  if (!panda_examples.empty()) {
    std::vector<std::string> names;
    if (panda_examples == "default") {
      names = weave::bench::defaultPandaExamples();
    } else {
      std::stringstream s(panda_examples);
      for (std::string n; std::getline(s, n, ',');) names.push_back(n);
    }
    if (weave::bench::pandaExampleRows(names, seeds, time_limit, arm_ipopt) > 0) return 1;
  }
  return 0;
}
