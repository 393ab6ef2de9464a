#include "import_command.h"

#include <stdlib.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <ostream>
#include <system_error>

#include "exit_codes.h"
#include "weave/problem/lagriffoul_import.h"
#include "weave/solver/plan.h"

namespace weave::cli {
namespace {

namespace fs = std::filesystem;

bool isXml(const std::string& file) {
  std::string ext = fs::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".xml";
}

LagriffoulImportOptions importOptions(const ImportCommandOptions& o) {
  LagriffoulImportOptions io;
  io.robot = o.robot;
  io.domain_file = o.domain;
  io.grasps_per_template = o.grasps_per_template;
  io.mount_height_m = o.mount_height_m;
  io.strict = o.strict;
  return io;
}

// Imports and prints the warnings; false after printing the error.
bool importScene(const ImportCommandOptions& o, LagriffoulImport& result, std::ostream& err) {
  try {
    result = importLagriffoul(o.scene, o.problem_pddl, importOptions(o));
  } catch (const ProblemError& e) {
    err << e.what() << "\n";
    return false;
  }
  if (o.verbosity >= 1)
    for (const std::string& w : result.warnings) err << w << "\n";
  return true;
}

}  // namespace

int runImport(const ImportCommandOptions& options, std::ostream& out, std::ostream& err) {
  LagriffoulImport imported;
  if (!importScene(options, imported, err)) return kBadInput;
  const fs::path out_dir = fs::absolute(options.out).parent_path();
  try {
    writeFileAtomically(options.out, problemToYaml(imported.problem, out_dir.string()));
  } catch (const PlanFormatError& e) {
    err << "weave: " << e.what() << "\n";
    return kBadInput;
  } catch (const ProblemError& e) {
    err << e.what() << "\n";
    return kBadInput;
  }
  if (options.verbosity >= 1) {
    const Problem& p = imported.problem;
    out << "imported " << options.scene << " with " << options.problem_pddl << ": " << p.obstacles.size()
        << " obstacles, " << p.regions.size() << " support regions, " << p.objects.size() << " objects, robot "
        << p.robots.front().name << ", " << p.goals.size() << " goals -> " << options.out << "\n";
  }
  return kOk;
}

ImportedScene::ImportedScene() = default;

ImportedScene::~ImportedScene() {
  if (dir_.empty()) return;
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

int ImportedScene::prepare(std::string& problem_file, const ImportCommandOptions& options, std::ostream& err) {
  if (!isXml(problem_file)) {
    if (!options.problem_pddl.empty() || !options.robot.empty() || !options.domain.empty()) {
      err << "weave: --problem, --robot and --domain are for XML scenes of the benchmark format, not for '"
          << problem_file << "'\n";
      return kBadInput;
    }
    return kOk;
  }
  if (options.problem_pddl.empty()) {
    err << problem_file << ": an XML scene needs its PDDL problem: --problem PROBLEM.pddl (docs/import.md)\n";
    return kBadInput;
  }
  ImportCommandOptions o = options;
  o.scene = problem_file;
  LagriffoulImport imported;
  if (!importScene(o, imported, err)) return kBadInput;
  std::string templ = (fs::temp_directory_path() / "weave-import-XXXXXX").string();
  if (!mkdtemp(templ.data())) {
    err << "weave: cannot create a temporary folder for the imported scene\n";
    return kInternalError;
  }
  dir_ = templ;
  const std::string yaml = (fs::path(dir_) / (fs::path(problem_file).stem().string() + ".yaml")).string();
  try {
    writeFileAtomically(yaml, problemToYaml(imported.problem, ""));
  } catch (const std::exception& e) {
    err << "weave: " << e.what() << "\n";
    return kInternalError;
  }
  problem_file = yaml;
  return kOk;
}

}  // namespace weave::cli
