// `weave import SCENE.xml PROBLEM.pddl -o problem.yaml`, and XML scenes given directly to check,
// solve and validate (`weave check SCENE.xml --problem PROBLEM.pddl --robot panda`). docs/import.md.
#pragma once

#include <iosfwd>
#include <memory>
#include <string>

namespace weave::cli {

struct ImportCommandOptions {
  std::string scene;         // the benchmark's XML scene
  std::string problem_pddl;  // its PDDL problem (import: positional; check/solve/validate: --problem)
  std::string out;           // import: -o problem.yaml
  std::string robot;         // --robot NAME
  std::string domain;        // --domain FILE; default: "<domain name>.pddl" next to the problem
  int grasps_per_template = 8;
  double mount_height_m = 0.45;  // --mount-height: a mobile base's arm above its basepose (kDefaultMountHeight_m)
  bool strict = false;
  int verbosity = 1;
};

// Imports and writes options.out through a temporary file; returns an exit code.
int runImport(const ImportCommandOptions& options, std::ostream& out, std::ostream& err);

// A scene imported into a temporary folder for check, solve or validate; removed on destruction.
class ImportedScene {
 public:
  ImportedScene();
  ~ImportedScene();
  ImportedScene(const ImportedScene&) = delete;
  ImportedScene& operator=(const ImportedScene&) = delete;

  // When `problem_file` is an XML scene: imports it (printing warnings and errors on err), and
  // replaces problem_file by the path of the imported YAML file. Returns kOk to go on, or the
  // exit code. Any other file is left alone, but --problem or --robot with it is an error.
  int prepare(std::string& problem_file, const ImportCommandOptions& options, std::ostream& err);

 private:
  std::string dir_;
};

}  // namespace weave::cli
