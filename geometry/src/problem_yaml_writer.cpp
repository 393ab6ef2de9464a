// problemToYaml (lagriffoul_import.h): a Problem as a format v1 file (docs/problem-format.md),
// written as text (flow style for the small mappings); numbers in the shortest form that reads
// back to the same double.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "weave/problem/lagriffoul_import.h"

namespace weave {
namespace {

namespace fs = std::filesystem;

std::string num(double v) {
  if (v == 0.0) return "0";
  char buf[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string list(std::initializer_list<double> v) {
  std::string s = "[";
  for (double x : v) s += (s.size() > 1 ? ", " : "") + num(x);
  return s + "]";
}

std::string list(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// [x, y, z, qw, qx, qy, qz]
std::string pose(const Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  const Vector3d t = X.translation();
  return list({t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()});
}

class Writer {
 public:
  explicit Writer(const std::string& yaml_dir) : dir_(yaml_dir.empty() ? fs::path() : fs::absolute(yaml_dir)) {}

  std::string path(const std::string& file) const {
    const fs::path abs = fs::absolute(file).lexically_normal();
    if (dir_.empty()) return quoted(abs.string());
    // Relative when the file and the problem file share a folder below the root (a repository).
    auto a = abs.begin(), d = dir_.begin();
    int common = 0;
    for (; a != abs.end() && d != dir_.end() && *a == *d; ++a, ++d) ++common;
    const fs::path rel = abs.lexically_relative(dir_);
    return quoted(common < 2 || rel.empty() ? abs.string() : rel.string());
  }

  std::string shape(const geometry::Shape& s, const std::string& where) const {
    if (const auto* b = std::get_if<geometry::Box>(&s)) return "{box: " + list({b->size_m.x(), b->size_m.y(), b->size_m.z()}) + "}";
    if (const auto* c = std::get_if<geometry::Cylinder>(&s))
      return "{cylinder: {radius: " + num(c->radius_m) + ", length: " + num(c->length_m) + "}}";
    if (const auto* sp = std::get_if<geometry::Sphere>(&s)) return "{sphere: {radius: " + num(sp->radius_m) + "}}";
    if (const auto* m = std::get_if<geometry::Mesh>(&s)) {
      if (m->source.empty()) throw ProblemError({where, 0, 0}, "a mesh without a source file cannot be written");
      return "{mesh: {file: " + path(m->source) + "}}";
    }
    const auto& p = std::get<geometry::Prism>(s);
    std::string poly = "[";
    for (const Vector2d& v : p.polygon_m) poly += (poly.size() > 1 ? ", " : "") + list({v.x(), v.y()});
    return "{prism: {polygon: " + poly + "], height: " + num(p.height_m) + "}}";
  }

 private:
  fs::path dir_;
};

std::string names(const std::vector<std::string>& v) {
  std::string s = "[";
  for (const std::string& x : v) s += (s.size() > 1 ? ", " : "") + x;
  return s + "]";
}

std::string linkName(const std::string& body, const std::string& robot) {
  return body.rfind(robot + "/", 0) == 0 ? body.substr(robot.size() + 1) : body;
}

}  // namespace

std::string problemToYaml(const Problem& p, const std::string& yaml_dir) {
  const Writer w(yaml_dir);
  std::ostringstream o;
  o << "# Written by weave" << (p.file.empty() ? "" : " from " + fs::path(p.file).filename().string())
    << " (docs/problem-format.md).\nweave: 1\nname: " << quoted(p.name) << "\n";
  o << "world:\n  floor: {min: " << list({p.floor_min_m.x(), p.floor_min_m.y()})
    << ", max: " << list({p.floor_max_m.x(), p.floor_max_m.y()}) << "}\n";
  if (!p.obstacles.empty()) o << "  obstacles:\n";
  for (const Obstacle& ob : p.obstacles) {
    o << "    - name: " << ob.name << "\n      shape: " << w.shape(ob.shape, p.file) << "\n      pose: " << pose(ob.X_WO)
      << "\n";
    if (!ob.present_unless.empty()) o << "      present_unless: " << quoted(ob.present_unless) << "\n";
  }
  if (!p.regions.empty()) o << "regions:\n";
  for (const Region& r : p.regions) {
    o << "  - name: " << r.name << "\n    polygon: [";
    for (std::size_t i = 0; i < r.polygon_W_m.size(); ++i)
      o << (i ? ", " : "") << list({r.polygon_W_m[i].x(), r.polygon_W_m[i].y()});
    o << "]\n";
    if (!r.on.empty()) o << "    on: " << r.on << "\n";
  }
  if (!p.containers.empty()) o << "containers:\n";
  for (const Container& c : p.containers) {
    o << "  - name: " << c.name << "\n    pose: " << pose(c.X_WC) << "\n    size: "
      << list({c.outer_size_m.x(), c.outer_size_m.y(), c.outer_size_m.z()}) << "\n    wall: " << num(c.wall_thickness_m)
      << "\n";
    if (!c.accepts.empty()) o << "    accepts: " << names(c.accepts) << "\n";
  }
  if (!p.objects.empty()) o << "objects:\n";
  for (const Object& ob : p.objects) {
    o << "  - name: " << ob.name << "\n    class: " << ob.object_class << "\n    shape: " << w.shape(ob.shape, p.file)
      << "\n    pose: " << pose(ob.X_WO_initial) << "\n    mass: " << num(ob.mass_kg)
      << "\n    hands: " << static_cast<int>(ob.hands) << "\n";
    if (ob.clutter) o << "    clutter: true\n";
    if (ob.may_stand_on) o << "    may_stand_on: " << names(*ob.may_stand_on) << "\n";
    const GraspSet& g = ob.grasps;
    o << "    grasps:\n      generate: " << names(g.families) << "\n      top_count: " << g.top_count << "\n";
    if (!g.explicit_X_OG.empty()) {
      o << "      poses:\n";
      for (const Isometry3d& X : g.explicit_X_OG) o << "        - " << pose(X) << "\n";
    }
    if (!g.templates.empty()) {
      o << "      template_count: " << g.template_count << "\n      templates:\n";
      for (const geometry::GraspTemplate& t : g.templates) {
        o << "        - {pose: " << pose(t.X_OT) << ", axis: " << list({t.axis_O.x(), t.axis_O.y(), t.axis_O.z()});
        if (!t.type.empty()) o << ", type: " << t.type;
        o << "}\n";
      }
    }
  }
  if (!p.robots.empty()) o << "robots:\n";
  for (const Robot& r : p.robots) {
    if (r.kind != RobotKind::Urdf)
      throw ProblemError(r.where, "robot '" + r.name + "': only URDF robots can be written (footprint robots are not supported)");
    const bool planar = r.model->baseType() == geometry::BaseType::Planar;
    o << "  - name: " << r.name << "\n    urdf: " << w.path(r.urdf_path) << "\n    base: " << (planar ? "planar" : "fixed")
      << "\n    base_pose: " << pose(r.model->basePose()) << "\n    hands: " << r.hands << "\n    reach: " << num(r.reach_m)
      << "\n    carry_height: " << num(r.carry_height_m) << "\n    start: " << list(r.q_start) << "\n";
    if (const auto& pf = r.model->platform()) {
      o << "    platform: {polygon: [";
      for (std::size_t i = 0; i < pf->polygon_m.size(); ++i)
        o << (i ? ", " : "") << list({pf->polygon_m[i].x(), pf->polygon_m[i].y()});
      o << "], height: " << num(pf->height_m) << "}\n";
    }
    if (r.max_velocity.size() > 0) o << "    max_velocity: " << list(r.max_velocity) << "\n";
    if (r.max_acceleration.size() > 0) o << "    max_acceleration: " << list(r.max_acceleration) << "\n";
    if (!r.allowed_collisions.empty()) {
      o << "    allowed_collisions:\n";
      for (const auto& [a, b] : r.allowed_collisions) o << "      - [" << linkName(a, r.name) << ", " << linkName(b, r.name) << "]\n";
    }
  }
  if (!p.goals.empty()) o << "goals:\n";
  for (const Goal& g : p.goals) {
    switch (g.kind) {
      case GoalKind::ObjectIn: o << "  - {object: " << g.subject << ", in: " << g.target << "}\n"; break;
      case GoalKind::ObjectOn: o << "  - {object: " << g.subject << ", on: " << g.target << "}\n"; break;
      case GoalKind::RobotIn: o << "  - {robot: " << g.subject << ", in: " << g.target << "}\n"; break;
      case GoalKind::RobotAt:
        o << "  - {robot: " << g.subject << ", at: " << list({g.pose_xyt.x(), g.pose_xyt.y(), g.pose_xyt.z()})
          << ", tolerance: " << list({g.tolerance.x(), g.tolerance.y()}) << "}\n";
        break;
      case GoalKind::Fact: o << "  - {fact: " << quoted(g.fact) << "}\n"; break;
    }
  }
  if (!p.pddl_domain.empty()) o << "pddl: " << w.path(p.pddl_domain) << "\n";
  if (!p.init_facts.empty()) o << "init:\n";
  for (const std::string& f : p.init_facts) o << "  - " << quoted(f) << "\n";
  return o.str();
}

}  // namespace weave
