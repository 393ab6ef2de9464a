// Import of the benchmark format of Lagriffoul et al. (RA-L 2018): an XML scene with its PDDL
// problem becomes a weave Problem (docs/import.md has the mapping, element by element).
//
// The scene's robot (pr2 in the suite's scenes) is replaced by one of weave's robots, chosen with
// `robot`; the scene's fixed objects become mesh obstacles, their <sssp> rectangles support
// regions named "<object>_surface", its moveable objects mesh objects with grasp templates, and
// the PDDL goal's (on-surface o s) becomes "o in s_surface". The PDDL domain must be the suite's
// pick/putdown domain (clutter.pddl), which weave maps to its built-in pick and place.
//
//   weave::LagriffoulImportOptions options;
//   options.robot = "panda";
//   options.mount_height_m = 0.45;   // a mobile base's arm on a 0.45 m platform (the default)
//   weave::LagriffoulImport imported =
//       weave::importLagriffoul("clutter_1.xml", "clutter_pb1.pddl", options);   // ProblemError
//   for (const std::string& w : imported.warnings) std::cerr << w << "\n";
//   std::string yaml = weave::problemToYaml(imported.problem, "out_dir");        // weave format v1
//
// Every error is a ProblemError "file:line:column: message" naming the XML or PDDL file.
#pragma once

#include <string>
#include <vector>

#include "weave/problem/problem.h"

namespace weave {

// The default mount height lets the Panda reach across a 0.7 m deep, 0.77 m high table from one
// side (the benchmark's clutter scenes); a mobile manipulator's platform is about this high.
inline constexpr double kDefaultMountHeight_m = 0.45;
inline constexpr double kMaxMountHeight_m = 1.5;
// The mobile Panda's platform: a box this size (x along the base's heading, y) centered under the
// arm's root.
inline constexpr double kPandaPlatformSize_m[2] = {0.4, 0.4};

struct LagriffoulImportOptions {
  // One of availableLagriffoulRobots(); empty: the scene's robot, which must be one of them.
  std::string robot;
  // Folder holding weave's robots (franka_panda/panda.urdf); empty: the environment variable
  // WEAVE_ROBOTS_DIR, else the repository's examples/robots.
  std::string robots_dir;
  // The PDDL domain; empty: "<domain name>.pddl" next to the PDDL problem.
  std::string domain_file;
  // Grasps per template (evenly about its free axis); Problem GraspSet::template_count.
  int grasps_per_template = 8;
  // Warnings (attachments naming objects the scene does not have) become errors.
  bool strict = false;
  // A mobile base (<movebase> true) carries the arm on a platform (kPandaPlatformSize_m, from the
  // floor up to the mount): the arm's root is mounted this high above the <basepose>, meters, in
  // 0..kMaxMountHeight_m; 0 puts the arm on the floor without a platform. Fixed bases ignore it.
  double mount_height_m = kDefaultMountHeight_m;
};

struct LagriffoulImport {
  Problem problem;
  // "file:line:column: warning: ..." for input that is ignored.
  std::vector<std::string> warnings;
};

// The robots weave can put in place of a scene's robot: {"panda"}.
std::vector<std::string> availableLagriffoulRobots();

// The Panda's ready pose (Franka's "ready" configuration), radians: joints 1..7, then the finger
// opening (m), in the order of the Panda URDF's actuated joints.
inline constexpr double kPandaReadyPose[8] = {0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785, 0.04};

// Reads the scene and its PDDL problem and validates the result as loadProblem() does (names,
// files, joint limits, bodies starting outside the world or in collision). Throws ProblemError.
LagriffoulImport importLagriffoul(const std::string& scene_xml, const std::string& problem_pddl,
                                  const LagriffoulImportOptions& options);

// The problem as a weave YAML problem file (format v1) that loadProblem() reads back to the same
// problem. File paths (meshes, URDF) are written relative to `yaml_dir` when it is not empty,
// absolute otherwise. Supports what the importer produces and more: obstacles, regions on
// obstacles or the floor, containers, objects of any shape with grasp families, explicit poses
// and templates, stacking rules, URDF robots, every goal kind, the PDDL domain and initial facts;
// throws ProblemError for footprint robots.
// Meshes are written at scale 1 (geometry::Mesh does not keep the scale it was loaded with), and
// properties the v1 format has no key for (added to Problem after this writer) are not written.
std::string problemToYaml(const Problem& problem, const std::string& yaml_dir);

}  // namespace weave
