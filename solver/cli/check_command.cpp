#include "check_command.h"

#include <iomanip>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "exit_codes.h"
#include "weave/problem/problem.h"
#include "weave/problem/problem_scene.h"
#include "weave/solver/symbolic_binding.h"

namespace weave::cli {
namespace {

using nlohmann::json;

std::string fmt(double v) {
  std::ostringstream s;
  s << std::setprecision(4) << v;
  std::string r = s.str();
  return r == "-0" ? "0" : r;
}

json poseJson(const Isometry3d& X) {
  const Vector3d t = X.translation();
  const Vector3d rpy = geometry::rpyFromRotation(X.linear());
  return {{"xyz", {t.x(), t.y(), t.z()}}, {"rpy", {rpy.x(), rpy.y(), rpy.z()}}};
}

std::string poseText(const Isometry3d& X) {
  const Vector3d t = X.translation();
  const Vector3d rpy = geometry::rpyFromRotation(X.linear());
  std::string s = "(" + fmt(t.x()) + ", " + fmt(t.y()) + ", " + fmt(t.z()) + ")";
  if (rpy.head<2>().norm() > 1e-9) s += " rpy (" + fmt(rpy.x()) + ", " + fmt(rpy.y()) + ", " + fmt(rpy.z()) + ")";
  else if (std::abs(rpy.z()) > 1e-9) s += " yaw " + fmt(rpy.z());
  return s;
}

std::string goalText(const Goal& g) {
  switch (g.kind) {
    case GoalKind::ObjectIn: return g.subject + " in " + g.target;
    case GoalKind::ObjectOn: return g.subject + " on " + g.target;
    case GoalKind::RobotIn: return g.subject + " in " + g.target;
    case GoalKind::RobotAt:
      return g.subject + " at (" + fmt(g.pose_xyt.x()) + ", " + fmt(g.pose_xyt.y()) + ", " + fmt(g.pose_xyt.z()) +
             ") within " + fmt(g.tolerance.x()) + " m, " + fmt(g.tolerance.y()) + " rad";
    case GoalKind::Fact: return g.fact;
  }
  return "";
}

const char* goalKind(GoalKind k) {
  switch (k) {
    case GoalKind::ObjectIn: return "object_in";
    case GoalKind::ObjectOn: return "object_on";
    case GoalKind::RobotIn: return "robot_in";
    case GoalKind::RobotAt: return "robot_at";
    case GoalKind::Fact: return "fact";
  }
  return "";
}

std::string robotKind(const Robot& r) {
  if (r.kind == RobotKind::PlanarFootprint) {
    const geometry::Footprint& f = *r.model->footprint();
    return f.isDisk() ? "planar base, disk footprint r = " + fmt(f.radius_m) + " m"
                      : "planar base, polygon footprint (" + std::to_string(f.polygon_m.size()) + " vertices)";
  }
  return std::string("URDF ") + r.urdf_path + ", " +
         (r.model->baseType() == geometry::BaseType::Planar ? "planar base" : "fixed base");
}

std::string grasps(const Object& o) {
  std::string s;
  for (const std::string& f : o.grasps.families) s += (s.empty() ? "" : ", ") + f;
  if (!o.grasps.explicit_X_OG.empty())
    s += (s.empty() ? "" : ", ") + std::to_string(o.grasps.explicit_X_OG.size()) + " explicit";
  if (!o.grasps.templates.empty())
    s += (s.empty() ? "" : ", ") + std::to_string(o.grasps.templates.size()) + " template" +
         (o.grasps.templates.size() == 1 ? "" : "s") + " x " + std::to_string(o.grasps.template_count);
  return s;
}

}  // namespace

int runCheck(const CheckOptions& options, std::ostream& out, std::ostream& err) {
  Problem p;
  try {
    p = loadProblem(options.problem_file);
    bindSymbolic(p);  // the PDDL domain's binding (docs/symbolic-actions.md): its errors too
  } catch (const ProblemError& e) {
    err << e.what() << "\n";
    return kBadInput;
  }
  const ProblemScene ps = buildScene(p);
  // Pairs that touch within the contact tolerance (an object resting on a table).
  std::vector<std::pair<std::string, std::string>> touching;
  for (const geometry::CollisionPair& c : ps.scene.findCollisions())
    touching.emplace_back(ps.scene.bodyName(c.a), ps.scene.bodyName(c.b));

  if (options.json) {
    json j;
    j["problem"] = p.name;
    j["file"] = p.file;
    j["floor"] = {{"min", {p.floor_min_m.x(), p.floor_min_m.y()}}, {"max", {p.floor_max_m.x(), p.floor_max_m.y()}}};
    j["obstacles"] = json::array();
    for (const Obstacle& o : p.obstacles)
      j["obstacles"].push_back({{"name", o.name}, {"shape", geometry::describe(o.shape)}, {"pose", poseJson(o.X_WO)}});
    j["robots"] = json::array();
    for (const Robot& r : p.robots) {
      std::vector<double> q(r.q_start.data(), r.q_start.data() + r.q_start.size());
      j["robots"].push_back({{"name", r.name},
                             {"kind", r.kind == RobotKind::Urdf ? "urdf" : "planar_footprint"},
                             {"base", r.model->baseType() == geometry::BaseType::Planar ? "planar" : "fixed"},
                             {"dof", r.model->numDofs()},
                             {"dof_names", r.model->dofNames()},
                             {"start", q},
                             {"links", r.model->links().size()},
                             {"hands", r.hands}});
    }
    j["objects"] = json::array();
    for (const Object& o : p.objects)
      j["objects"].push_back({{"name", o.name},
                              {"class", o.object_class},
                              {"shape", geometry::describe(o.shape)},
                              {"pose", poseJson(o.X_WO_initial)},
                              {"mass_kg", o.mass_kg},
                              {"hands", static_cast<int>(o.hands)},
                              {"clutter", o.clutter},
                              {"grasp_families", o.grasps.families},
                              {"explicit_grasps", o.grasps.explicit_X_OG.size()},
                              {"grasp_templates", o.grasps.templates.size()}});
    j["regions"] = json::array();
    for (const Region& r : p.regions) {
      json poly = json::array();
      for (const Vector2d& v : r.polygon_W_m) poly.push_back({v.x(), v.y()});
      j["regions"].push_back({{"name", r.name}, {"polygon", poly}, {"z", r.z_m}, {"on", r.on}});
    }
    j["containers"] = json::array();
    for (const Container& c : p.containers)
      j["containers"].push_back({{"name", c.name}, {"pose", poseJson(c.X_WC)},
                                 {"size", {c.outer_size_m.x(), c.outer_size_m.y(), c.outer_size_m.z()}},
                                 {"accepts", c.accepts}});
    j["goals"] = json::array();
    for (const Goal& g : p.goals) j["goals"].push_back({{"kind", goalKind(g.kind)}, {"text", goalText(g)}});
    j["pddl"] = p.pddl_domain;
    j["initial_collisions"] = json::array();
    j["touching"] = json::array();
    for (const auto& [a, b] : touching) j["touching"].push_back({a, b});
    j["contact_tolerance_m"] = kContactTolerance_m;
    j["ok"] = true;
    out << j.dump(2) << "\n";
    return kOk;
  }

  if (options.verbosity == 0) return kOk;
  out << "problem " << p.name << " (" << p.file << ")\n";
  out << "world: floor [" << fmt(p.floor_min_m.x()) << ", " << fmt(p.floor_max_m.x()) << "] x ["
      << fmt(p.floor_min_m.y()) << ", " << fmt(p.floor_max_m.y()) << "] m, " << p.obstacles.size() << " obstacles\n";
  if (options.verbosity >= 2)
    for (const Obstacle& o : p.obstacles) out << "  " << o.name << ": " << geometry::describe(o.shape) << " at " << poseText(o.X_WO) << "\n";
  out << "robots (" << p.robots.size() << "):\n";
  for (const Robot& r : p.robots) {
    out << "  " << r.name << ": " << robotKind(r) << ", " << r.model->numDofs() << " dof, " << r.hands << " hand"
        << (r.hands == 1 ? "" : "s") << "\n";
    if (options.verbosity >= 2) {
      for (int i = 0; i < r.model->numDofs(); ++i)
        out << "    " << r.model->dofNames()[i] << " = " << fmt(r.q_start[i]) << "  [" << fmt(r.model->lowerLimits()[i])
            << ", " << fmt(r.model->upperLimits()[i]) << "]\n";
    }
  }
  out << "objects (" << p.objects.size() << "):\n";
  for (const Object& o : p.objects)
    out << "  " << o.name << ": " << o.object_class << ", " << geometry::describe(o.shape) << " at "
        << poseText(o.X_WO_initial) << ", " << static_cast<int>(o.hands) << "-hand" << (o.clutter ? ", clutter" : "")
        << ", grasps " << grasps(o) << "\n";
  out << "regions (" << p.regions.size() << "):";
  for (const Region& r : p.regions) out << " " << r.name << (r.on.empty() ? "" : " (on " + r.on + ")");
  out << "\ncontainers (" << p.containers.size() << "):";
  for (const Container& c : p.containers) out << " " << c.name;
  out << "\ngoals (" << p.goals.size() << "):\n";
  for (const Goal& g : p.goals) out << "  " << goalText(g) << "\n";
  if (!p.pddl_domain.empty()) out << "pddl domain: " << p.pddl_domain << "\n";
  out << "initial collisions: none (tolerance " << fmt(kContactTolerance_m * 1000) << " mm)\n";
  if (!touching.empty()) {
    out << "touching:";
    for (const auto& [a, b] : touching) out << " " << a << "|" << b;
    out << "\n";
  }
  out << "ok\n";
  return kOk;
}

}  // namespace weave::cli
