// Problem format v1 (docs/problem-format.md): YAML or JSON read with yaml-cpp, whose marks give
// the line and column of every node for error messages.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "weave/problem/problem.h"
#include "weave/problem/problem_scene.h"

namespace weave {
namespace {

namespace fs = std::filesystem;
using geometry::GeometryError;

class Reader {
 public:
  Reader(std::string file, fs::path base_dir) : file_(std::move(file)), base_dir_(std::move(base_dir)) {}

  SourceLocation at(const YAML::Node& node) const {
    SourceLocation loc{file_, 0, 0};
    if (node.IsDefined() && node.Mark().line >= 0) {
      loc.line = node.Mark().line + 1;
      loc.column = node.Mark().column + 1;
    }
    return loc;
  }
  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
    throw ProblemError(at(node), message);
  }

  void expectMap(const YAML::Node& node, const std::string& what) const {
    if (!node.IsMap()) fail(node, what + " must be a mapping (key: value)");
  }
  void expectSeq(const YAML::Node& node, const std::string& what) const {
    if (!node.IsSequence()) fail(node, what + " must be a list");
  }

  // Rejects keys not in `allowed` and repeated keys; requires every key in `required`.
  void checkKeys(const YAML::Node& map, const std::string& what,
                 std::initializer_list<const char*> allowed,
                 std::initializer_list<const char*> required = {}) const {
    expectMap(map, what);
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, what + ": keys must be plain names");
      const std::string key = kv.first.Scalar();
      bool known = false;
      for (const char* a : allowed) known = known || key == a;
      if (!known) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(kv.first, what + ": unknown key '" + key + "' (expected one of: " + list + ")");
      }
      if (!seen.insert(key).second) fail(kv.first, what + ": key '" + key + "' appears twice");
    }
    for (const char* r : required)
      if (!map[r]) fail(map, what + ": missing required key '" + std::string(r) + "'");
  }

  double number(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(node, what + " must be a number");
    const std::string& s = node.Scalar();
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v))
      fail(node, what + " must be a number, got '" + s + "'");
    return v;
  }
  double positive(const YAML::Node& node, const std::string& what) const {
    const double v = number(node, what);
    if (v <= 0.0) fail(node, what + " must be positive, got " + node.Scalar());
    return v;
  }
  int integer(const YAML::Node& node, const std::string& what) const {
    const double v = number(node, what);
    if (v != std::floor(v) || std::abs(v) > 1e9) fail(node, what + " must be an integer");
    return static_cast<int>(v);
  }
  bool boolean(const YAML::Node& node, const std::string& what) const {
    if (node.IsScalar()) {
      const std::string& s = node.Scalar();
      if (s == "true" || s == "yes") return true;
      if (s == "false" || s == "no") return false;
    }
    fail(node, what + " must be true or false");
  }
  std::string string(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar() || node.Scalar().empty()) fail(node, what + " must be a non-empty string");
    return node.Scalar();
  }
  std::string name(const YAML::Node& node, const std::string& what) const {
    std::string s = string(node, what);
    for (char c : s)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
        fail(node, what + " '" + s + "' may only contain letters, digits, '_', '-' and '.'");
    return s;
  }
  std::vector<double> numbers(const YAML::Node& node, const std::string& what) const {
    expectSeq(node, what);
    std::vector<double> out;
    for (std::size_t i = 0; i < node.size(); ++i)
      out.push_back(number(node[i], what + " entry " + std::to_string(i + 1)));
    return out;
  }
  std::vector<double> numbers(const YAML::Node& node, std::size_t n, const std::string& what) const {
    std::vector<double> v = numbers(node, what);
    if (v.size() != n)
      fail(node, what + " must have " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
    return v;
  }
  Vector2d vec2(const YAML::Node& node, const std::string& what) const {
    auto v = numbers(node, 2, what);
    return {v[0], v[1]};
  }
  Vector3d vec3(const YAML::Node& node, const std::string& what) const {
    auto v = numbers(node, 3, what);
    return {v[0], v[1], v[2]};
  }

  // [x, y, z, roll, pitch, yaw], [x, y, z, qw, qx, qy, qz], {xyz, rpy} or {xyz, quat}. With
  // `planar_z` set, also [x, y, yaw] at height *planar_z.
  Isometry3d pose(const YAML::Node& node, const std::string& what,
                  std::optional<double> planar_z = std::nullopt) const {
    if (node.IsSequence()) {
      auto v = numbers(node, what);
      if (v.size() == 6) return geometry::poseFromXyzRpy({v[0], v[1], v[2]}, {v[3], v[4], v[5]});
      if (v.size() == 7) return quatPose(node, {v[0], v[1], v[2]}, {v[3], v[4], v[5], v[6]}, what);
      if (v.size() == 3 && planar_z)
        return geometry::poseFromXyzRpy({v[0], v[1], *planar_z}, {0, 0, v[2]});
      fail(node, what + " must be [x, y, z, roll, pitch, yaw] or [x, y, z, qw, qx, qy, qz]" +
                     std::string(planar_z ? " or [x, y, yaw]" : "") + ", got " +
                     std::to_string(v.size()) + " numbers");
    }
    if (node.IsMap()) {
      checkKeys(node, what, {"xyz", "rpy", "quat"}, {"xyz"});
      const Vector3d xyz = vec3(node["xyz"], what + " xyz");
      if (node["rpy"] && node["quat"]) fail(node, what + ": give either rpy or quat, not both");
      if (node["quat"]) {
        auto q = numbers(node["quat"], 4, what + " quat [w, x, y, z]");
        return quatPose(node["quat"], xyz, {q[0], q[1], q[2], q[3]}, what);
      }
      Vector3d rpy = node["rpy"] ? vec3(node["rpy"], what + " rpy") : Vector3d::Zero();
      return geometry::poseFromXyzRpy(xyz, rpy);
    }
    fail(node, what + " must be a list of numbers or a mapping with xyz and rpy/quat");
  }

  fs::path resolvePath(const YAML::Node& node, const std::string& what) const {
    fs::path p = string(node, what);
    if (p.is_relative()) p = base_dir_ / p;
    p = p.lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) fail(node, what + ": file '" + p.string() + "' does not exist");
    std::ifstream in(p);
    if (!in) fail(node, what + ": file '" + p.string() + "' cannot be read");
    return p;
  }

  const std::string& file() const { return file_; }

 private:
  Isometry3d quatPose(const YAML::Node& node, const Vector3d& xyz, const Eigen::Vector4d& wxyz,
                      const std::string& what) const {
    if (wxyz.norm() < 1e-9) fail(node, what + ": the quaternion is zero");
    return geometry::poseFromXyzQuat(xyz, Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]));
  }

  std::string file_;
  fs::path base_dir_;
};

geometry::Shape readShape(const Reader& r, const YAML::Node& node, const std::string& what) {
  r.checkKeys(node, what, {"box", "cylinder", "sphere", "mesh", "prism"});
  if (node.size() != 1) r.fail(node, what + " must have exactly one of box, cylinder, sphere, mesh, prism");
  const auto kv = *node.begin();
  const std::string kind = kv.first.Scalar();
  const YAML::Node& v = kv.second;
  if (kind == "box") {
    const Vector3d s = r.vec3(v, what + " box [size_x, size_y, size_z]");
    for (int i = 0; i < 3; ++i)
      if (s[i] <= 0) r.fail(v, what + " box sizes must be positive");
    return geometry::Box{s};
  }
  if (kind == "cylinder") {
    r.checkKeys(v, what + " cylinder", {"radius", "length"}, {"radius", "length"});
    return geometry::Cylinder{r.positive(v["radius"], what + " cylinder radius"),
                              r.positive(v["length"], what + " cylinder length")};
  }
  if (kind == "sphere") {
    r.checkKeys(v, what + " sphere", {"radius"}, {"radius"});
    return geometry::Sphere{r.positive(v["radius"], what + " sphere radius")};
  }
  if (kind == "prism") {
    r.checkKeys(v, what + " prism", {"polygon", "height"}, {"polygon", "height"});
    std::vector<Vector2d> poly;
    r.expectSeq(v["polygon"], what + " prism polygon");
    for (const auto& p : v["polygon"]) poly.push_back(r.vec2(p, what + " prism polygon vertex"));
    try {
      geometry::triangulatePolygon(poly);
    } catch (const GeometryError& e) {
      r.fail(v["polygon"], what + " prism polygon: " + e.what());
    }
    return geometry::Prism{poly, r.positive(v["height"], what + " prism height")};
  }
  // mesh
  r.checkKeys(v, what + " mesh", {"file", "scale"}, {"file"});
  const fs::path path = r.resolvePath(v["file"], what + " mesh");
  Vector3d scale = Vector3d::Ones();
  if (v["scale"]) {
    if (v["scale"].IsScalar()) {
      scale = Vector3d::Constant(r.positive(v["scale"], what + " mesh scale"));
    } else {
      scale = r.vec3(v["scale"], what + " mesh scale");
      if ((scale.array() <= 0).any()) r.fail(v["scale"], what + " mesh scale must be positive");
    }
  }
  try {
    return geometry::Mesh{geometry::loadMesh(path.string(), scale), path.string()};
  } catch (const GeometryError& e) {
    r.fail(v["file"], what + ": " + e.what());
  }
}

std::vector<Vector2d> readPolygon(const Reader& r, const YAML::Node& node, const std::string& what) {
  r.expectSeq(node, what);
  std::vector<Vector2d> poly;
  for (const auto& p : node) poly.push_back(r.vec2(p, what + " vertex [x, y]"));
  if (poly.size() < 3) r.fail(node, what + " needs at least 3 vertices");
  try {
    geometry::triangulatePolygon(poly);
  } catch (const GeometryError& e) {
    r.fail(node, what + ": " + e.what());
  }
  if (geometry::signedArea(poly) < 0) std::reverse(poly.begin(), poly.end());
  return poly;
}

// Height at which a shape rests on the floor when its frame has no roll or pitch.
double restingHeight(const geometry::Shape& shape, double yaw) {
  return -geometry::boundsOf(shape, geometry::poseFromXyzRpy({0, 0, 0}, {0, 0, yaw})).min_m.z();
}

class Loader {
 public:
  Loader(const std::string& path)
      : path_(path), reader_(path, fs::path(path).parent_path()) {}

  Problem load() {
    YAML::Node root = parse();
    const Reader& r = reader_;
    r.checkKeys(root, "problem",
                {"weave", "name", "world", "regions", "containers", "objects", "robots", "goals", "pddl", "init"},
                {"world"});
    Problem p;
    p.file = path_;
    if (root["weave"]) {
      const int version = r.integer(root["weave"], "format version 'weave'");
      if (version != 1) r.fail(root["weave"], "unsupported format version " + std::to_string(version) + " (this weave reads version 1)");
    }
    p.name = root["name"] ? r.string(root["name"], "name") : fs::path(path_).stem().string();
    readWorld(root["world"], p);
    forEach(root["regions"], "regions", [&](const YAML::Node& n) { readRegion(n, p); });
    forEach(root["containers"], "containers", [&](const YAML::Node& n) { readContainer(n, p); });
    forEach(root["objects"], "objects", [&](const YAML::Node& n) { readObject(n, p); });
    checkStacking(p);
    forEach(root["robots"], "robots", [&](const YAML::Node& n) { readRobot(n, p); });
    forEach(root["goals"], "goals", [&](const YAML::Node& n) { readGoal(n, p); });
    if (root["pddl"]) {
      p.pddl_where = r.at(root["pddl"]);
      p.pddl_domain = r.resolvePath(root["pddl"], "pddl domain").string();
    }
    forEach(root["init"], "init", [&](const YAML::Node& n) {
      p.init_facts.push_back(r.string(n, "init fact"));
      p.init_where.push_back(r.at(n));
      checkFact(n, p.init_facts.back(), "init fact");
    });
    checkInitialState(p);
    return p;
  }

 private:
  YAML::Node parse() {
    std::ifstream in(path_, std::ios::binary);
    std::error_code ec;
    if (fs::is_directory(path_, ec)) throw ProblemError({path_, 0, 0}, "is a directory, not a problem file");
    if (!in) throw ProblemError({path_, 0, 0}, "cannot open the problem file");
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    // JSON allows tabs as whitespace where YAML's flow style does not always; a raw tab can
    // only be whitespace in valid JSON, and one character for one keeps every column.
    if (fs::path(path_).extension() == ".json") std::replace(text.begin(), text.end(), '\t', ' ');
    try {
      YAML::Node root = YAML::Load(text);
      if (!root.IsDefined() || root.IsNull()) throw ProblemError({path_, 0, 0}, "the problem file is empty");
      return root;
    } catch (const YAML::Exception& e) {
      throw ProblemError({path_, e.mark.line + 1, e.mark.column + 1}, "syntax error: " + e.msg);
    }
  }

  template <class F>
  void forEach(const YAML::Node& node, const std::string& what, F f) {
    if (!node || node.IsNull()) return;
    reader_.expectSeq(node, what);
    for (const auto& item : node) f(item);
  }

  std::string newName(const YAML::Node& node, const std::string& what) {
    const std::string n = reader_.name(node, what + " name");
    auto [it, fresh] = names_.emplace(n, reader_.at(node));
    if (!fresh) {
      const SourceLocation& first = it->second;
      reader_.fail(node, "duplicate name '" + n + "' (first used at line " + std::to_string(first.line) + ")");
    }
    return n;
  }

  void readWorld(const YAML::Node& w, Problem& p) {
    const Reader& r = reader_;
    r.checkKeys(w, "world", {"floor", "obstacles"}, {"floor"});
    r.checkKeys(w["floor"], "world floor", {"min", "max"}, {"min", "max"});
    p.floor_min_m = r.vec2(w["floor"]["min"], "floor min [x, y]");
    p.floor_max_m = r.vec2(w["floor"]["max"], "floor max [x, y]");
    if ((p.floor_min_m.array() >= p.floor_max_m.array()).any())
      r.fail(w["floor"], "floor min must be below floor max in x and y");
    forEach(w["obstacles"], "world obstacles", [&](const YAML::Node& n) {
      r.checkKeys(n, "obstacle", {"name", "shape", "pose", "present_unless"}, {"name", "shape", "pose"});
      Obstacle o;
      o.name = newName(n["name"], "obstacle");
      o.where = r.at(n);
      o.shape = readShape(r, n["shape"], "obstacle '" + o.name + "' shape");
      o.X_WO = r.pose(n["pose"], "obstacle '" + o.name + "' pose");
      if (n["present_unless"]) {
        o.present_unless = r.string(n["present_unless"], "obstacle '" + o.name + "' present_unless");
        o.present_unless_where = r.at(n["present_unless"]);
        checkFact(n["present_unless"], o.present_unless, "present_unless fact");
      }
      p.obstacles.push_back(std::move(o));
    });
  }

  void readRegion(const YAML::Node& n, Problem& p) {
    const Reader& r = reader_;
    r.checkKeys(n, "region", {"name", "polygon", "box", "on"}, {"name"});
    Region g;
    g.name = newName(n["name"], "region");
    g.where = r.at(n);
    const std::string what = "region '" + g.name + "'";
    if (n["polygon"] && n["box"]) r.fail(n, what + ": give either polygon or box, not both");
    if (n["polygon"]) {
      g.polygon_W_m = readPolygon(r, n["polygon"], what + " polygon");
    } else if (n["box"]) {
      r.checkKeys(n["box"], what + " box", {"min", "max"}, {"min", "max"});
      const Vector2d lo = r.vec2(n["box"]["min"], what + " box min"), hi = r.vec2(n["box"]["max"], what + " box max");
      if ((lo.array() >= hi.array()).any()) r.fail(n["box"], what + " box: min must be below max");
      g.polygon_W_m = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
    } else {
      r.fail(n, what + " needs a polygon or a box");
    }
    if (n["on"]) {
      g.on = r.string(n["on"], what + " on");
      const Obstacle* o = p.findObstacle(g.on);
      if (!o) r.fail(n["on"], what + " is on '" + g.on + "', which is not an obstacle");
      g.z_m = geometry::boundsOf(o->shape, o->X_WO).max_m.z();
    }
    p.regions.push_back(std::move(g));
  }

  void readContainer(const YAML::Node& n, Problem& p) {
    const Reader& r = reader_;
    r.checkKeys(n, "container", {"name", "pose", "size", "wall", "accepts"}, {"name", "pose", "size"});
    Container c;
    c.name = newName(n["name"], "container");
    c.where = r.at(n);
    const std::string what = "container '" + c.name + "'";
    c.X_WC = r.pose(n["pose"], what + " pose", 0.0);
    c.outer_size_m = r.vec3(n["size"], what + " size [x, y, z]");
    if ((c.outer_size_m.array() <= 0).any()) r.fail(n["size"], what + " sizes must be positive");
    if (n["wall"]) c.wall_thickness_m = r.positive(n["wall"], what + " wall");
    if (2 * c.wall_thickness_m >= c.outer_size_m.head<2>().minCoeff() || c.wall_thickness_m >= c.outer_size_m.z())
      r.fail(n["wall"] ? n["wall"] : n["size"], what + ": the walls leave no room inside");
    forEach(n["accepts"], what + " accepts", [&](const YAML::Node& a) {
      c.accepts.push_back(r.name(a, what + " accepted class"));
    });
    p.containers.push_back(std::move(c));
  }

  void readObject(const YAML::Node& n, Problem& p) {
    const Reader& r = reader_;
    r.checkKeys(n, "object", {"name", "class", "shape", "pose", "mass", "hands", "grasps", "clutter", "may_stand_on"},
                {"name", "shape", "pose"});
    Object o;
    o.name = newName(n["name"], "object");
    o.where = r.at(n);
    const std::string what = "object '" + o.name + "'";
    o.object_class = n["class"] ? r.name(n["class"], what + " class") : "object";
    o.shape = readShape(r, n["shape"], what + " shape");
    double yaw = 0.0;
    if (n["pose"].IsSequence() && n["pose"].size() == 3) yaw = r.number(n["pose"][2], what + " pose yaw");
    o.X_WO_initial = r.pose(n["pose"], what + " pose", restingHeight(o.shape, yaw));
    o.pose_where = r.at(n["pose"]);
    if (n["mass"]) o.mass_kg = r.positive(n["mass"], what + " mass");
    if (n["hands"]) {
      const int h = r.integer(n["hands"], what + " hands");
      if (h != 1 && h != 2) r.fail(n["hands"], what + " hands must be 1 or 2");
      o.hands = static_cast<GraspHands>(h);
    }
    if (n["clutter"]) o.clutter = r.boolean(n["clutter"], what + " clutter");
    if (n["may_stand_on"]) {  // names are checked once every object is read (checkStacking)
      o.may_stand_on_where = r.at(n["may_stand_on"]);
      o.may_stand_on.emplace();
      forEach(n["may_stand_on"], what + " may_stand_on",
              [&](const YAML::Node& s) { o.may_stand_on->push_back(r.name(s, what + " may_stand_on")); });
    }
    o.grasps.where = r.at(n);
    o.grasps.families = {"side", "top"};
    if (n["grasps"]) {
      const YAML::Node& g = n["grasps"];
      r.checkKeys(g, what + " grasps", {"generate", "top_count", "poses", "templates", "template_count"});
      o.grasps.where = r.at(g);
      o.grasps.families.clear();
      forEach(g["generate"], what + " grasps generate", [&](const YAML::Node& f) {
        const std::string fam = r.string(f, what + " grasp family");
        if (fam != "side" && fam != "top") r.fail(f, what + ": unknown grasp family '" + fam + "' (expected side or top)");
        o.grasps.families.push_back(fam);
      });
      if (g["top_count"]) {
        o.grasps.top_count = r.integer(g["top_count"], what + " grasps top_count");
        if (o.grasps.top_count < 1 || o.grasps.top_count > 360) r.fail(g["top_count"], what + " grasps top_count must be in 1..360");
      }
      forEach(g["poses"], what + " grasps poses", [&](const YAML::Node& gp) {
        o.grasps.explicit_X_OG.push_back(r.pose(gp, what + " grasp pose"));
      });
      forEach(g["templates"], what + " grasps templates", [&](const YAML::Node& t) {
        r.checkKeys(t, what + " grasp template", {"pose", "axis", "type"}, {"pose", "axis"});
        geometry::GraspTemplate gt;
        gt.X_OT = r.pose(t["pose"], what + " grasp template pose");
        gt.axis_O = r.vec3(t["axis"], what + " grasp template axis");
        if (!(gt.axis_O.norm() > 1e-9)) r.fail(t["axis"], what + " grasp template axis must not be zero");
        gt.axis_O.normalize();
        if (t["type"]) gt.type = r.name(t["type"], what + " grasp template type");
        o.grasps.templates.push_back(gt);
      });
      if (g["template_count"]) {
        o.grasps.template_count = r.integer(g["template_count"], what + " grasps template_count");
        if (o.grasps.template_count < 1 || o.grasps.template_count > 360)
          r.fail(g["template_count"], what + " grasps template_count must be in 1..360");
      }
      if (o.grasps.families.empty() && o.grasps.explicit_X_OG.empty() && o.grasps.templates.empty())
        r.fail(g, what + " has no grasps: generate a family or give poses or templates");
    }
    p.objects.push_back(std::move(o));
  }

  void readRobot(const YAML::Node& n, Problem& p) {
    const Reader& r = reader_;
    r.checkKeys(n, "robot", {"name", "footprint", "height", "urdf", "base", "base_pose", "platform", "start", "hands", "reach",
                 "carry_height", "max_velocity", "max_acceleration", "allowed_collisions"},
                {"name", "start"});
    Robot rb;
    rb.name = newName(n["name"], "robot");
    rb.where = r.at(n);
    const std::string what = "robot '" + rb.name + "'";
    if (n["footprint"] && n["urdf"]) r.fail(n, what + ": give either footprint or urdf, not both");
    if (n["footprint"]) {
      rb.kind = RobotKind::PlanarFootprint;
      for (const char* k : {"base", "base_pose", "platform"})
        if (n[k]) r.fail(n[k], what + ": '" + k + "' is only for URDF robots (a footprint robot has a planar base)");
      const YAML::Node& f = n["footprint"];
      r.checkKeys(f, what + " footprint", {"radius", "polygon"});
      geometry::Footprint fp;
      if (f["radius"] && f["polygon"]) r.fail(f, what + " footprint: give either radius or polygon");
      if (f["radius"]) fp.radius_m = r.positive(f["radius"], what + " footprint radius");
      else if (f["polygon"]) fp.polygon_m = readPolygon(r, f["polygon"], what + " footprint polygon");
      else r.fail(f, what + " footprint needs a radius or a polygon");
      const double h = n["height"] ? r.positive(n["height"], what + " height") : 1.0;
      try {
        rb.model = std::make_shared<geometry::RobotModel>(geometry::RobotModel::planarFootprint(rb.name, fp, h));
      } catch (const GeometryError& e) {
        r.fail(f, what + " footprint: " + e.what());
      }
    } else if (n["urdf"]) {
      rb.kind = RobotKind::Urdf;
      if (n["height"]) r.fail(n["height"], what + ": 'height' is only for footprint robots");
      rb.urdf_path = r.resolvePath(n["urdf"], what + " urdf").string();
      geometry::BaseType base = geometry::BaseType::Fixed;
      if (n["base"]) {
        const std::string b = r.string(n["base"], what + " base");
        if (b == "planar") base = geometry::BaseType::Planar;
        else if (b != "fixed") r.fail(n["base"], what + " base must be fixed or planar, got '" + b + "'");
      }
      const Isometry3d X = n["base_pose"] ? r.pose(n["base_pose"], what + " base_pose") : Isometry3d::Identity();
      std::shared_ptr<geometry::RobotModel> model;
      try {
        model = std::make_shared<geometry::RobotModel>(geometry::RobotModel::fromUrdfFile(rb.urdf_path, base, X));
      } catch (const GeometryError& e) {
        r.fail(n["urdf"], what + ": " + e.what());
      }
      if (n["platform"]) readPlatform(n["platform"], base, X, *model, what);
      rb.model = model;
    } else {
      r.fail(n, what + " needs a footprint (planar base) or a urdf");
    }
    readStart(n["start"], rb, what);
    if (n["hands"]) {
      rb.hands = r.integer(n["hands"], what + " hands");
      if (rb.hands < 1 || rb.hands > 8) r.fail(n["hands"], what + " hands must be in 1..8");
    }
    if (n["reach"]) rb.reach_m = r.positive(n["reach"], what + " reach");
    if (n["carry_height"]) rb.carry_height_m = r.positive(n["carry_height"], what + " carry_height");
    if (n["max_velocity"]) rb.max_velocity = readLimits(n["max_velocity"], *rb.model, what + " max_velocity");
    if (n["max_acceleration"])
      rb.max_acceleration = readLimits(n["max_acceleration"], *rb.model, what + " max_acceleration");
    forEach(n["allowed_collisions"], what + " allowed_collisions", [&](const YAML::Node& pair) {
      if (!pair.IsSequence() || pair.size() != 2) r.fail(pair, what + " allowed collision must be [link_a, link_b]");
      std::string body[2];
      for (int k = 0; k < 2; ++k) {
        const std::string n = r.string(pair[k], what + " allowed collision entry");
        if (rb.model->linkIndex(n) >= 0) body[k] = rb.name + "/" + n;
        else if (p.findObstacle(n) || p.findContainer(n) || p.findObject(n)) body[k] = n;
        else r.fail(pair[k], what + ": '" + n + "' is neither one of its links nor an obstacle, container or object");
      }
      if (body[0].rfind(rb.name + "/", 0) != 0 && body[1].rfind(rb.name + "/", 0) != 0)
        r.fail(pair, what + ": an allowed collision names at least one of the robot's links");
      rb.allowed_collisions.emplace_back(body[0], body[1]);
    });
    p.robots.push_back(std::move(rb));
  }

  // `platform: {size: [x, y] | polygon: [[x, y], ...], height: h}` under a planar base's arm; the
  // height defaults to the mount height (base_pose z) and may not exceed it.
  void readPlatform(const YAML::Node& f, geometry::BaseType base, const Isometry3d& X_mount,
                    geometry::RobotModel& model, const std::string& what) const {
    const Reader& r = reader_;
    const std::string pwhat = what + " platform";
    if (base != geometry::BaseType::Planar) r.fail(f, what + ": a platform is only for a planar base (base: planar)");
    r.checkKeys(f, pwhat, {"size", "polygon", "height"});
    geometry::Platform platform;
    if (f["size"] && f["polygon"]) r.fail(f, pwhat + ": give either size or polygon, not both");
    if (f["size"]) {
      const Vector2d size = r.vec2(f["size"], pwhat + " size [x, y]");
      if (!(size.x() > 0.0) || !(size.y() > 0.0)) r.fail(f["size"], pwhat + " size must be positive");
      const Vector2d h = size / 2.0;
      platform.polygon_m = {{-h.x(), -h.y()}, {h.x(), -h.y()}, {h.x(), h.y()}, {-h.x(), h.y()}};
    } else if (f["polygon"]) {
      platform.polygon_m = readPolygon(r, f["polygon"], pwhat + " polygon");
    } else {
      r.fail(f, pwhat + " needs a size [x, y] or a polygon");
    }
    const double mount_z_m = X_mount.translation().z();
    auto meters = [](double v) {
      std::ostringstream o;
      o << v;
      return o.str();
    };
    if (f["height"]) {
      platform.height_m = r.positive(f["height"], pwhat + " height");
      if (platform.height_m > mount_z_m + 1e-9)
        r.fail(f["height"], pwhat + " height " + meters(platform.height_m) +
                                " m is above the arm's mount height (base_pose z = " + meters(mount_z_m) + " m)");
    } else {
      if (!(mount_z_m > 0.0))
        r.fail(f, pwhat + ": without a height the platform reaches the mount height (base_pose z), which is " +
                      meters(mount_z_m) + " m; give base_pose z > 0 or a height");
      platform.height_m = mount_z_m;
    }
    try {
      model.setPlatform(platform);
    } catch (const GeometryError& e) {
      r.fail(f, pwhat + ": " + e.what());
    }
  }

  // One positive number for every dof, or a list of one per dof.
  Eigen::VectorXd readLimits(const YAML::Node& node, const geometry::RobotModel& m, const std::string& what) const {
    const Reader& r = reader_;
    const int n = m.numDofs();
    if (node.IsScalar()) return Eigen::VectorXd::Constant(n, r.positive(node, what));
    if (!node.IsSequence()) r.fail(node, what + " must be a number or a list of " + std::to_string(n) + " numbers (one per degree of freedom)");
    if (static_cast<int>(node.size()) != n)
      r.fail(node, what + " must have " + std::to_string(n) + " numbers (one per degree of freedom), got " +
                       std::to_string(node.size()));
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = r.positive(node[i], what + " entry " + std::to_string(i + 1));
    return v;
  }

  void readStart(const YAML::Node& s, Robot& rb, const std::string& what) {
    const Reader& r = reader_;
    const geometry::RobotModel& m = *rb.model;
    rb.start_where = r.at(s);
    rb.q_start = m.neutralConfiguration();
    const bool planar = m.baseType() == geometry::BaseType::Planar;
    auto setBase = [&](const YAML::Node& b) {
      if (!planar) r.fail(b, what + " has a fixed base: its pose is base_pose, not a start [x, y, theta]");
      const Vector3d xyt = r.vec3(b, what + " start base [x, y, theta]");
      rb.q_start.head<3>() = xyt;
    };
    if (s.IsSequence()) {
      if (planar && s.size() == 3 && m.numDofs() == 3) {
        setBase(s);
      } else {
        auto v = r.numbers(s, what + " start");
        if (static_cast<int>(v.size()) != m.numDofs())
          r.fail(s, what + " start has " + std::to_string(v.size()) + " values but the robot has " +
                        std::to_string(m.numDofs()) + " degrees of freedom");
        for (int i = 0; i < m.numDofs(); ++i) rb.q_start[i] = v[i];
      }
    } else if (s.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : s) {
        const std::string key = r.string(kv.first, what + " start key");
        if (!seen.insert(key).second) r.fail(kv.first, what + " start: '" + key + "' appears twice");
        if (key == "base") {
          setBase(kv.second);
          continue;
        }
        const int i = m.dofIndex(key);
        if (i < 0 || (planar && i < 3))
          r.fail(kv.first, what + " has no joint '" + key + "'");
        rb.q_start[i] = r.number(kv.second, what + " start " + key);
      }
      if (planar && !s["base"]) r.fail(s, what + " start needs 'base: [x, y, theta]'");
    } else {
      r.fail(s, what + " start must be a list of joint values or a mapping joint: value");
    }
    for (int i = 0; i < m.numDofs(); ++i) {
      if (rb.q_start[i] < m.lowerLimits()[i] - 1e-9 || rb.q_start[i] > m.upperLimits()[i] + 1e-9) {
        std::ostringstream msg;
        msg << what << " start: " << m.dofNames()[i] << " = " << rb.q_start[i] << " is outside its limits ["
            << m.lowerLimits()[i] << ", " << m.upperLimits()[i] << "]";
        r.fail(s, msg.str());
      }
    }
  }

  void readGoal(const YAML::Node& n, Problem& p) {
    const Reader& r = reader_;
    r.checkKeys(n, "goal", {"object", "robot", "in", "on", "at", "tolerance", "fact"});
    Goal g;
    g.where = r.at(n);
    const int subjects = (n["object"] ? 1 : 0) + (n["robot"] ? 1 : 0) + (n["fact"] ? 1 : 0);
    if (subjects != 1) r.fail(n, "a goal names exactly one of object, robot or fact");
    if (n["fact"]) {
      for (const char* k : {"in", "on", "at", "tolerance"})
        if (n[k]) r.fail(n[k], std::string("a fact goal takes no '") + k + "'");
      g.kind = GoalKind::Fact;
      g.fact = r.string(n["fact"], "goal fact");
      checkFact(n["fact"], g.fact);
    } else if (n["object"]) {
      g.kind = GoalKind::ObjectIn;
      g.subject = r.string(n["object"], "goal object");
      const Object* o = p.findObject(g.subject);
      if (!o) r.fail(n["object"], "goal names unknown object '" + g.subject + "'");
      for (const char* k : {"at", "tolerance"})
        if (n[k]) r.fail(n[k], std::string("an object goal takes no '") + k + "'");
      if (n["in"] && n["on"]) r.fail(n, "an object goal takes either 'in' or 'on', not both");
      if (n["on"]) {
        g.kind = GoalKind::ObjectOn;
        g.target = r.string(n["on"], "goal support object");
        if (!p.findObject(g.target)) r.fail(n["on"], "goal names unknown object '" + g.target + "' to stand on");
        if (g.target == g.subject) r.fail(n["on"], "object '" + g.subject + "' cannot stand on itself");
        if (!mayStandOn(*o, *p.findObject(g.target)))
          r.fail(n["on"], "goal puts '" + g.subject + "' on '" + g.target + "', which is not in its may_stand_on");
        p.goals.push_back(g);
        return;
      }
      if (!n["in"]) r.fail(n, "goal for object '" + g.subject + "' needs 'in: <region or container>' or 'on: <object>'");
      g.target = r.string(n["in"], "goal target");
      const Container* c = p.findContainer(g.target);
      if (!c && !p.findRegion(g.target)) r.fail(n["in"], "goal names unknown region or container '" + g.target + "'");
      if (c && !c->accepts.empty() &&
          std::find(c->accepts.begin(), c->accepts.end(), o->object_class) == c->accepts.end())
        r.fail(n["in"], "container '" + c->name + "' does not accept objects of class '" + o->object_class + "'");
    } else {
      g.subject = r.string(n["robot"], "goal robot");
      if (!p.findRobot(g.subject)) r.fail(n["robot"], "goal names unknown robot '" + g.subject + "'");
      if (n["on"]) r.fail(n["on"], "a robot goal takes no 'on'");
      if (n["in"] && n["at"]) r.fail(n, "a robot goal takes either 'in' or 'at', not both");
      if (n["in"]) {
        g.kind = GoalKind::RobotIn;
        g.target = r.string(n["in"], "goal region");
        if (!p.findRegion(g.target)) r.fail(n["in"], "goal names unknown region '" + g.target + "'");
        if (n["tolerance"]) r.fail(n["tolerance"], "a robot-in-region goal takes no tolerance");
      } else if (n["at"]) {
        g.kind = GoalKind::RobotAt;
        if (p.findRobot(g.subject)->model->baseType() != geometry::BaseType::Planar)
          r.fail(n["robot"], "robot '" + g.subject + "' has a fixed base: it cannot be asked to be at a pose");
        g.pose_xyt = r.vec3(n["at"], "goal at [x, y, theta]");
        if ((g.pose_xyt.head<2>().array() < p.floor_min_m.array()).any() ||
            (g.pose_xyt.head<2>().array() > p.floor_max_m.array()).any())
          r.fail(n["at"], "goal pose for robot '" + g.subject + "' is outside the floor");
        if (n["tolerance"]) {
          g.tolerance = r.vec2(n["tolerance"], "goal tolerance [meters, radians]");
          if ((g.tolerance.array() < 0).any()) r.fail(n["tolerance"], "goal tolerance must not be negative");
        }
      } else {
        r.fail(n, "goal for robot '" + g.subject + "' needs 'in: <region>' or 'at: [x, y, theta]'");
      }
    }
    p.goals.push_back(std::move(g));
  }

  // A fact is one atom, (name arg...), or its negation (not (name arg...)).
  void checkFact(const YAML::Node& node, const std::string& fact, const std::string& what = "goal fact") {
    std::vector<std::string> tokens;
    for (std::size_t i = 0; i < fact.size();) {
      const char c = fact[i];
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
      } else if (c == '(' || c == ')') {
        tokens.emplace_back(1, c);
        ++i;
      } else {
        std::size_t j = i;
        while (j < fact.size() && !std::isspace(static_cast<unsigned char>(fact[j])) && fact[j] != '(' &&
               fact[j] != ')')
          ++j;
        tokens.push_back(fact.substr(i, j - i));
        i = j;
      }
    }
    auto isName = [&](std::size_t k) { return k < tokens.size() && tokens[k] != "(" && tokens[k] != ")"; };
    // Index just past the atom starting at k, or 0 when there is none.
    auto atomEnd = [&](std::size_t k) -> std::size_t {
      if (k >= tokens.size() || tokens[k] != "(" || !isName(k + 1)) return 0;
      std::size_t j = k + 2;
      while (isName(j)) ++j;
      return j < tokens.size() && tokens[j] == ")" ? j + 1 : 0;
    };
    std::size_t end = 0;
    if (tokens.size() > 2 && tokens[0] == "(" && tokens[1] == "not") {
      const std::size_t inner = atomEnd(2);
      if (inner && inner < tokens.size() && tokens[inner] == ")") end = inner + 1;
    } else {
      end = atomEnd(0);
    }
    if (end == 0 || end != tokens.size())
      reader_.fail(node, what + " '" + fact + "' must be one atom such as (door-open) or (not (at key room))");
  }

  // may_stand_on names objects, and every object that starts on another is allowed there.
  void checkStacking(const Problem& p) {
    for (const Object& o : p.objects) {
      if (!o.may_stand_on) continue;
      for (const std::string& n : *o.may_stand_on) {
        if (!p.findObject(n))
          throw ProblemError(o.may_stand_on_where, "object '" + o.name + "' may_stand_on names unknown object '" + n + "'");
        if (n == o.name) throw ProblemError(o.may_stand_on_where, "object '" + o.name + "' cannot stand on itself");
      }
    }
    for (const Object& top : p.objects)
      for (const Object& below : p.objects)
        if (&top != &below && !mayStandOn(top, below) && objectOn(top, top.X_WO_initial, below, below.X_WO_initial))
          throw ProblemError(top.pose_where, "object '" + top.name + "' starts on '" + below.name +
                                                 "', which is not in its may_stand_on");
  }

  void checkInitialState(const Problem& p) {
    ProblemScene ps = buildScene(p);
    auto outside = [&](const geometry::Aabb& b) {
      return b.min_m.x() < p.floor_min_m.x() - 1e-9 || b.min_m.y() < p.floor_min_m.y() - 1e-9 ||
             b.max_m.x() > p.floor_max_m.x() + 1e-9 || b.max_m.y() > p.floor_max_m.y() + 1e-9 ||
             b.min_m.z() < -kContactTolerance_m;
    };
    for (std::size_t i = 0; i < p.objects.size(); ++i)
      if (outside(ps.scene.bodyBounds(ps.object_bodies[i])))
        throw ProblemError(p.objects[i].pose_where, "object '" + p.objects[i].name + "' starts outside the world (floor bounds or below the floor)");
    for (std::size_t i = 0; i < p.containers.size(); ++i)
      if (outside(ps.scene.bodyBounds(ps.container_bodies[i])))
        throw ProblemError(p.containers[i].where, "container '" + p.containers[i].name + "' is outside the world");
    for (std::size_t i = 0; i < p.robots.size(); ++i) {
      if (p.robots[i].model->baseType() != geometry::BaseType::Planar) continue;
      for (geometry::BodyId b : ps.scene.robotBodies(ps.robots[i])) {
        geometry::Aabb box = ps.scene.bodyBounds(b);
        box.min_m.z() = 0.0;  // wheels and bases touch the floor; only x, y matter here
        if (outside(box))
          throw ProblemError(p.robots[i].start_where, "robot '" + p.robots[i].name + "' starts outside the floor");
      }
    }
    const std::vector<Contact> contacts = findContacts(ps, kContactTolerance_m);
    if (contacts.empty()) return;
    const Contact& c = contacts.front();
    // Report at the element that moves: a robot's start, else an object's pose.
    auto locationOf = [&](geometry::BodyId b) -> std::optional<SourceLocation> {
      const geometry::RobotId robot = ps.scene.robotOf(b);
      for (std::size_t i = 0; i < ps.robots.size(); ++i)
        if (robot >= 0 && ps.robots[i] == robot) return p.robots[i].start_where;
      for (std::size_t i = 0; i < ps.object_bodies.size(); ++i)
        if (ps.object_bodies[i] == b) return p.objects[i].pose_where;
      return std::nullopt;
    };
    std::string first = c.a, second = c.b;
    std::optional<SourceLocation> where = locationOf(c.body_a);
    if (const auto robot_where = locationOf(c.body_b);
        !where || (ps.scene.robotOf(c.body_b) >= 0 && ps.scene.robotOf(c.body_a) < 0)) {
      where = robot_where;
      std::swap(first, second);
    }
    std::ostringstream msg;
    msg.precision(3);
    msg << "'" << first << "' starts in collision with '" << second << "' (penetration " << c.depth_m * 1000.0 << " mm)";
    throw ProblemError(where.value_or(SourceLocation{p.file, 0, 0}), msg.str());
  }

  std::string path_;
  Reader reader_;
  std::map<std::string, SourceLocation> names_;
};

}  // namespace

Problem loadProblem(const std::string& path) { return Loader(path).load(); }

}  // namespace weave
