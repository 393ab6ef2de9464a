// The benchmark scenes of Lagriffoul et al. (XML, read with tinyxml2: only in this file) and their
// PDDL problems (lagriffoul_pddl.h) into a weave Problem. docs/import.md has the mapping.
#include "weave/problem/lagriffoul_import.h"

#include <tinyxml2.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "lagriffoul_pddl.h"
#include "weave/problem/problem_scene.h"

#ifndef WEAVE_DEFAULT_ROBOTS_DIR
#define WEAVE_DEFAULT_ROBOTS_DIR ""
#endif

namespace weave {
namespace {

namespace fs = std::filesystem;
using geometry::GeometryError;
using tinyxml2::XMLElement;

// Grasps and placements are upright: a surface's normal and an object's sop within this of +z.
constexpr double kUprightTolerance = 1e-6;

class XmlReader {
 public:
  explicit XmlReader(std::string file) : file_(std::move(file)) {}

  const XMLElement& load() {
    std::error_code ec;
    if (fs::is_directory(file_, ec)) throw ProblemError({file_, 0, 0}, "is a directory, not a scene file");
    std::ifstream in(file_, std::ios::binary);
    if (!in) throw ProblemError({file_, 0, 0}, "cannot open the scene file");
    std::stringstream ss;
    ss << in.rdbuf();
    text_ = ss.str();
    std::istringstream lines(text_);
    for (std::string l; std::getline(lines, l);) lines_.push_back(l);
    if (doc_.Parse(text_.c_str(), text_.size()) != tinyxml2::XML_SUCCESS) {
      std::string msg = doc_.ErrorStr() ? doc_.ErrorStr() : "unknown error";
      // tinyxml2 says "Error=XML_ERROR_MISMATCHED_ELEMENT ErrorID=14 (0xe) Line number=12: ...".
      const std::size_t colon = msg.find(": ");
      if (msg.rfind("Error=", 0) == 0 && colon != std::string::npos) msg = msg.substr(colon + 2);
      if (doc_.ErrorID() == tinyxml2::XML_ERROR_MISMATCHED_ELEMENT && msg.rfind("XMLElement name=", 0) == 0)
        msg = "<" + msg.substr(16) + "> is not closed (its closing tag is missing or misspelled)";
      SourceLocation loc{file_, std::max(doc_.ErrorLineNum(), 0), 0};
      if (loc.line >= 1 && loc.line <= static_cast<int>(lines_.size()))
        loc.column = static_cast<int>(lines_[loc.line - 1].find_first_not_of(" \t")) + 1;
      throw ProblemError(loc, "malformed XML: " + msg + " (" + doc_.ErrorName() + ")");
    }
    const XMLElement* root = doc_.RootElement();
    if (!root) throw ProblemError({file_, 0, 0}, "the scene file has no XML element");
    if (std::string(root->Name()) != "problem")
      fail(*root, "the scene's root element must be <problem>, got <" + std::string(root->Name()) + ">");
    return *root;
  }

  // Column of the element's "<name" on its line (tinyxml2 records lines only).
  SourceLocation at(const XMLElement& e) const {
    SourceLocation loc{file_, e.GetLineNum(), 1};
    if (loc.line >= 1 && loc.line <= static_cast<int>(lines_.size())) {
      const std::size_t c = lines_[loc.line - 1].find(std::string("<") + e.Name());
      if (c != std::string::npos) loc.column = static_cast<int>(c) + 1;
    }
    return loc;
  }
  [[noreturn]] void fail(const XMLElement& e, const std::string& message) const { throw ProblemError(at(e), message); }
  std::string warning(const XMLElement& e, const std::string& message) const {
    return at(e).str() + "warning: " + message;
  }

  const XMLElement* child(const XMLElement& e, const char* name) const { return e.FirstChildElement(name); }
  const XMLElement& required(const XMLElement& e, const char* name, const std::string& what) const {
    const XMLElement* c = e.FirstChildElement(name);
    if (!c) fail(e, what + " has no <" + std::string(name) + ">");
    if (c->NextSiblingElement(name)) fail(*c->NextSiblingElement(name), what + " has more than one <" + name + ">");
    return *c;
  }
  std::string text(const XMLElement& e) const {
    std::string s = e.GetText() ? e.GetText() : "";
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
  }
  std::vector<double> numbers(const XMLElement& e, const std::string& what) const {
    std::vector<double> out;
    std::istringstream in(text(e));
    for (std::string tok; in >> tok;) {
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(tok.c_str(), &end);
      if (end != tok.c_str() + tok.size() || errno == ERANGE || !std::isfinite(v))
        fail(e, what + ": '" + tok + "' is not a number");
      out.push_back(v);
    }
    return out;
  }
  std::vector<double> numbers(const XMLElement& e, std::size_t n, const std::string& what) const {
    std::vector<double> v = numbers(e, what);
    if (v.size() != n)
      fail(e, what + " must have " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
    return v;
  }
  double number(const XMLElement& e, const std::string& what) const { return numbers(e, 1, what)[0]; }
  Vector3d vec3(const XMLElement& e, const std::string& what) const {
    const auto v = numbers(e, 3, what);
    return {v[0], v[1], v[2]};
  }
  // 12 numbers, row-major [R | t].
  Isometry3d pose(const XMLElement& e, const std::string& what) const {
    const auto v = numbers(e, 12, what + " (row-major 3x4 [R|t])");
    std::array<double, 12> m;
    std::copy(v.begin(), v.end(), m.begin());
    try {
      return geometry::poseFromRowMajor3x4(m);
    } catch (const GeometryError& g) {
      fail(e, what + ": " + g.what());
    }
  }
  bool boolean(const XMLElement& e, const std::string& what) const {
    const std::string s = text(e);
    if (s == "true" || s == "1") return true;
    if (s == "false" || s == "0") return false;
    fail(e, what + " must be true or false, got '" + s + "'");
  }
  std::string name(const XMLElement& e, const std::string& what) const {
    const std::string s = text(e);
    if (s.empty()) fail(e, what + " is empty");
    for (char c : s)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
        fail(e, what + " '" + s + "' may only contain letters, digits, '_', '-' and '.'");
    return s;
  }
  fs::path resolve(const XMLElement& e, const std::string& what) const {
    fs::path p = text(e);
    if (p.empty()) fail(e, what + " is empty");
    if (p.is_relative()) p = fs::path(file_).parent_path() / p;
    p = p.lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) fail(e, what + ": file '" + p.string() + "' does not exist");
    std::ifstream in(p);
    if (!in) fail(e, what + ": file '" + p.string() + "' cannot be read");
    return p;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_, text_;
  std::vector<std::string> lines_;
  tinyxml2::XMLDocument doc_;
};

bool isUpright(const Eigen::Matrix3d& R) { return (R * Vector3d::UnitZ() - Vector3d::UnitZ()).norm() < kUprightTolerance; }

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

struct SceneObject {
  const XMLElement* element = nullptr;
  std::string name;
  bool moveable = false;
  std::size_t index = 0;  // into problem.objects or problem.obstacles
  std::string region;     // fixed objects with an <sssp>: the region's name
  const XMLElement* attachments = nullptr;
};

fs::path robotsDir(const LagriffoulImportOptions& options) {
  if (!options.robots_dir.empty()) return options.robots_dir;
  if (const char* env = std::getenv("WEAVE_ROBOTS_DIR"); env && *env) return env;
  return WEAVE_DEFAULT_ROBOTS_DIR;
}

std::string robotList() {
  std::string s;
  for (const std::string& r : availableLagriffoulRobots()) s += (s.empty() ? "" : ", ") + r;
  return s;
}

class Importer {
 public:
  Importer(const std::string& scene, const std::string& pddl, const LagriffoulImportOptions& options)
      : x_(scene), pddl_file_(pddl), options_(options) {}

  LagriffoulImport run() {
    if (options_.grasps_per_template < 1 || options_.grasps_per_template > 360)
      throw ProblemError({x_.file(), 0, 0}, "grasps per template must be in 1..360");
    if (!(options_.mount_height_m >= 0.0 && options_.mount_height_m <= kMaxMountHeight_m))
      throw ProblemError({x_.file(), 0, 0}, "the mount height must be in 0.." + fmt(kMaxMountHeight_m) + " m, got " +
                                                fmt(options_.mount_height_m));
    const XMLElement& root = x_.load();
    for (const XMLElement* e = root.FirstChildElement(); e; e = e->NextSiblingElement()) {
      const std::string n = e->Name();
      if (n != "objects" && n != "robots" && n != "workspace_bounds")
        warn(*e, "<" + n + "> is not read by weave");
    }
    p_.file = x_.file();
    p_.name = fs::path(x_.file()).stem().string();
    const XMLElement& objects = x_.required(root, "objects", "the scene");
    for (const XMLElement* o = objects.FirstChildElement(); o; o = o->NextSiblingElement()) {
      if (std::string(o->Name()) != "obj") {
        warn(*o, "<" + std::string(o->Name()) + "> in <objects> is not an <obj>");
        continue;
      }
      readObject(*o);
    }
    readFloor(root);
    for (SceneObject& so : scene_) readSupport(so);
    readRobot(root);
    for (SceneObject& so : scene_) checkAttachments(so);
    readTask();
    checkInitialState();
    return {std::move(p_), std::move(warnings_)};
  }

 private:
  // Input weave does not use: ignored with a warning, or an error with `strict`.
  void warn(const XMLElement& e, const std::string& message) {
    if (options_.strict) x_.fail(e, message + " (an error with --strict)");
    warnings_.push_back(x_.warning(e, message + " (ignored)"));
  }

  void claim(const std::string& name, const XMLElement& e) {
    if (!names_.emplace(name, x_.at(e)).second)
      x_.fail(e, "duplicate name '" + name + "' (first used at line " + std::to_string(names_[name].line) + ")");
  }

  const SceneObject* find(const std::string& name) const {
    for (const SceneObject& s : scene_)
      if (s.name == name) return &s;
    return nullptr;
  }

  void readObject(const XMLElement& o) {
    static const std::set<std::string> known = {"name", "geom", "pose", "moveable", "grasps", "sop", "sssp", "attachments"};
    SceneObject so;
    so.element = &o;
    const XMLElement& name_e = x_.required(o, "name", "<obj>");
    so.name = x_.name(name_e, "object name");
    claim(so.name, name_e);
    const std::string what = "object '" + so.name + "'";
    for (const XMLElement* c = o.FirstChildElement(); c; c = c->NextSiblingElement())
      if (!known.count(c->Name())) warn(*c, what + ": <" + std::string(c->Name()) + "> is not read by weave");
    const XMLElement& geom = x_.required(o, "geom", what);
    const fs::path mesh_path = x_.resolve(geom, what + " mesh <geom>");
    geometry::Shape shape;
    try {
      shape = geometry::Mesh{geometry::loadMesh(mesh_path.string()), mesh_path.string()};
    } catch (const GeometryError& e) {
      x_.fail(geom, what + ": " + e.what());
    }
    const XMLElement& pose_e = x_.required(o, "pose", what);
    const Isometry3d X_WO = x_.pose(pose_e, what + " <pose>");
    if (const XMLElement* m = x_.child(o, "moveable")) so.moveable = x_.boolean(*m, what + " <moveable>");
    if (so.moveable) {
      for (const char* k : {"sssp", "attachments"})
        if (const XMLElement* e = x_.child(o, k))
          x_.fail(*e, what + " is moveable: <" + std::string(k) + "> (a support surface) is only for fixed objects");
      Object obj;
      obj.name = so.name;
      obj.object_class = "object";
      obj.shape = shape;
      obj.X_WO_initial = X_WO;
      obj.where = x_.at(o);
      obj.pose_where = x_.at(pose_e);
      readGrasps(o, obj, what);
      readSop(o, obj, what);
      so.index = p_.objects.size();
      p_.objects.push_back(std::move(obj));
    } else {
      for (const char* k : {"grasps", "sop"})
        if (const XMLElement* e = x_.child(o, k)) warn(*e, what + " is fixed: weave does not read its <" + std::string(k) + ">");
      Obstacle obs;
      obs.name = so.name;
      obs.shape = shape;
      obs.X_WO = X_WO;
      obs.where = x_.at(o);
      so.index = p_.obstacles.size();
      p_.obstacles.push_back(std::move(obs));
      so.attachments = x_.child(o, "attachments");
    }
    scene_.push_back(so);
  }

  void readGrasps(const XMLElement& o, Object& obj, const std::string& what) {
    obj.grasps.families.clear();
    obj.grasps.template_count = options_.grasps_per_template;
    const XMLElement* g = x_.child(o, "grasps");
    if (!g) x_.fail(o, what + " is moveable but has no <grasps> (weave needs its grasp templates <gc>)");
    obj.grasps.where = x_.at(*g);
    for (const XMLElement* gc = g->FirstChildElement(); gc; gc = gc->NextSiblingElement()) {
      if (std::string(gc->Name()) != "gc") {
        warn(*gc, what + ": <" + std::string(gc->Name()) + "> in <grasps> is not a <gc>");
        continue;
      }
      geometry::GraspTemplate t;
      if (const char* type = gc->Attribute("type")) t.type = type;
      const std::string gwhat = what + " grasp template " + std::to_string(obj.grasps.templates.size() + 1);
      if (!t.type.empty())
        for (char c : t.type)
          if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
            x_.fail(*gc, gwhat + ": type '" + t.type + "' may only contain letters, digits, '_', '-' and '.'");
      t.X_OT = x_.pose(x_.required(*gc, "template", gwhat), gwhat + " <template>");
      const XMLElement& axis = x_.required(*gc, "axis", gwhat);
      t.axis_O = x_.vec3(axis, gwhat + " <axis>");
      if (!(t.axis_O.norm() > 1e-9)) x_.fail(axis, gwhat + " <axis> must not be zero");
      t.axis_O.normalize();
      try {
        geometry::graspsFromTemplate(t, obj.grasps.template_count, &obj.shape, geometry::pandaGripper());
      } catch (const GeometryError& e) {
        x_.fail(*gc, gwhat + ": " + e.what());
      }
      obj.grasps.templates.push_back(t);
    }
    if (obj.grasps.templates.empty()) x_.fail(*g, what + ": <grasps> has no grasp template <gc>");
  }

  // weave places objects upright with any rotation about z, the lowest point on the surface: the
  // <sop> must say the same (rotation about z, free axis z, the frame `distance` above the bottom).
  void readSop(const XMLElement& o, const Object& obj, const std::string& what) {
    const XMLElement* sop = x_.child(o, "sop");
    if (!sop) return;
    const std::string swhat = what + " <sop>";
    const XMLElement& te = x_.required(*sop, "template", swhat);
    const auto v = x_.numbers(te, 9, swhat + " <template> (row-major 3x3 rotation)");
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c) = v[3 * r + c];
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0)
      x_.fail(te, swhat + " <template>: not a rotation");
    if (!isUpright(R))
      x_.fail(te, swhat + ": weave places objects upright (a rotation about z only); this template tilts the object");
    const XMLElement& axis = x_.required(*sop, "axis", swhat);
    const Vector3d a = x_.vec3(axis, swhat + " <axis>");
    if (!(a.norm() > 1e-9) || a.normalized().cross(Vector3d::UnitZ()).norm() > kUprightTolerance)
      x_.fail(axis, swhat + ": weave turns placed objects about the vertical only; the axis must be (0 0 1)");
    const XMLElement& de = x_.required(*sop, "distance", swhat);
    const double d = x_.number(de, swhat + " <distance>");
    const double bottom = geometry::boundsOf(obj.shape, Isometry3d::Identity()).min_m.z();
    if (std::abs(d + bottom) > 1e-3)
      x_.fail(de, swhat + ": the object's frame is " + fmt(-bottom) + " m above its lowest point, not " + fmt(d) +
                      " m: weave places objects on their lowest point");
  }

  void readFloor(const XMLElement& root) {
    if (const XMLElement* wb = x_.child(root, "workspace_bounds")) {
      for (int axis = 0; axis < 2; ++axis) {
        const char* an = axis == 0 ? "x" : "y";
        const XMLElement& ae = x_.required(*wb, an, "<workspace_bounds>");
        const double lo = x_.number(x_.required(ae, "low", std::string("<workspace_bounds> <") + an + ">"), "<low>");
        const double hi = x_.number(x_.required(ae, "high", std::string("<workspace_bounds> <") + an + ">"), "<high>");
        if (lo >= hi) x_.fail(ae, std::string("<workspace_bounds> <") + an + ">: low must be below high");
        p_.floor_min_m[axis] = lo;
        p_.floor_max_m[axis] = hi;
      }
      return;
    }
    // Without bounds the floor spans the fixed objects (the arena of the suite's scenes).
    geometry::Aabb box;
    for (const Obstacle& o : p_.obstacles) box.extend(geometry::boundsOf(o.shape, o.X_WO));
    for (const Object& o : p_.objects) box.extend(geometry::boundsOf(o.shape, o.X_WO_initial));
    if (box.empty() || box.max_m.x() <= box.min_m.x() || box.max_m.y() <= box.min_m.y())
      x_.fail(root, "the scene has no <workspace_bounds> and no objects to take the floor's bounds from");
    p_.floor_min_m = box.min_m.head<2>();
    p_.floor_max_m = box.max_m.head<2>();
  }

  // <sssp>: a horizontal rectangle in the object's frame -> a region on top of the obstacle.
  void readSupport(SceneObject& so) {
    const XMLElement* s = x_.child(*so.element, "sssp");
    if (!s || so.moveable) return;
    if (const XMLElement* second = s->NextSiblingElement("sssp"))
      x_.fail(*second, "object '" + so.name + "': weave reads one <sssp> per object");
    const std::string what = "object '" + so.name + "' <sssp>";
    auto value = [&](const char* k) { return x_.number(x_.required(*s, k, what), what + " <" + k + ">"); };
    const double x0 = value("xmin"), x1 = value("xmax"), y0 = value("ymin"), y1 = value("ymax");
    const double z0 = value("zmin"), z1 = value("zmax");
    if (x0 >= x1 || y0 >= y1) x_.fail(*s, what + ": xmin must be below xmax and ymin below ymax");
    if (z0 > z1) x_.fail(*s, what + ": zmin must not be above zmax");
    const Obstacle& obs = p_.obstacles[so.index];
    if (!isUpright(obs.X_WO.linear()))
      x_.fail(*s, what + ": the object is tilted, so its rectangle is not horizontal");
    Region r;
    r.name = so.name + "_surface";
    claim(r.name, *s);
    r.on = so.name;
    r.where = x_.at(*s);
    r.z_m = geometry::boundsOf(obs.shape, obs.X_WO).max_m.z();
    // Objects rest at zmax; weave's region lies on the obstacle's top, within the rest tolerance.
    const double z_W = (obs.X_WO * Vector3d(0, 0, z1)).z();
    if (std::abs(z_W - r.z_m) > kRestTolerance_m)
      x_.fail(*s, what + ": the rectangle is at z = " + fmt(z_W) + " m but the top of '" + so.name + "' is at " +
                      fmt(r.z_m) + " m: weave's support regions lie on top of their obstacle");
    for (const Vector2d& c : {Vector2d(x0, y0), Vector2d(x1, y0), Vector2d(x1, y1), Vector2d(x0, y1)})
      r.polygon_W_m.push_back((obs.X_WO * Vector3d(c.x(), c.y(), z1)).head<2>());
    if (geometry::signedArea(r.polygon_W_m) < 0) std::reverse(r.polygon_W_m.begin(), r.polygon_W_m.end());
    so.region = r.name;
    p_.regions.push_back(std::move(r));
  }

  void readRobot(const XMLElement& root) {
    const XMLElement* robots = x_.child(root, "robots");
    if (!robots) x_.fail(root, "the scene has no <robots>");
    const XMLElement* re = robots->FirstChildElement("robot");
    if (!re) x_.fail(*robots, "<robots> has no <robot>");
    if (re->NextSiblingElement("robot")) x_.fail(*re->NextSiblingElement("robot"), "weave imports scenes with one robot");
    const XMLElement& name_e = x_.required(*re, "name", "<robot>");
    const std::string scene_robot = x_.text(name_e);
    const auto available = availableLagriffoulRobots();
    std::string robot = options_.robot;
    if (robot.empty()) {
      if (std::find(available.begin(), available.end(), scene_robot) == available.end())
        x_.fail(name_e, "the scene's robot '" + scene_robot + "' is not one of weave's robots; choose one with --robot NAME (available: " +
                            robotList() + ")");
      robot = scene_robot;
    } else if (std::find(available.begin(), available.end(), robot) == available.end()) {
      throw ProblemError({x_.file(), 0, 0}, "unknown robot '" + robot + "' (available: " + robotList() + ")");
    }
    const std::string what = "robot '" + robot + "'";
    const XMLElement& bp = x_.required(*re, "basepose", "<robot>");
    const Isometry3d X_WBase = x_.pose(bp, "<robot> <basepose>");
    bool movebase = false;
    if (const XMLElement* m = x_.child(*re, "movebase")) movebase = x_.boolean(*m, "<robot> <movebase>");

    Robot rb;
    rb.name = robot;
    claim(rb.name, name_e);
    rb.kind = RobotKind::Urdf;
    rb.hands = 1;
    rb.where = x_.at(*re);
    rb.start_where = x_.at(bp);
    const fs::path urdf = robotsDir(options_) / "franka_panda" / "panda.urdf";
    std::error_code ec;
    if (!fs::is_regular_file(urdf, ec))
      throw ProblemError({x_.file(), 0, 0}, "the Panda's URDF '" + urdf.string() +
                                                "' does not exist (set WEAVE_ROBOTS_DIR to the folder holding franka_panda/)");
    rb.urdf_path = urdf.lexically_normal().string();
    Isometry3d X_mount = X_WBase;
    if (movebase) {
      // The base drives in the plane carrying the arm on a platform: the URDF root is mounted
      // mount_height_m above the basepose, the start base (x, y, yaw) is the basepose's.
      if (!isUpright(X_WBase.linear()))
        x_.fail(bp, what + " has a mobile base (<movebase> true): its <basepose> must be upright (a rotation about z)");
      X_mount = Isometry3d::Identity();
      X_mount.translation().z() = X_WBase.translation().z() + options_.mount_height_m;
    }
    try {
      auto model = std::make_shared<geometry::RobotModel>(geometry::RobotModel::fromUrdfFile(
          rb.urdf_path, movebase ? geometry::BaseType::Planar : geometry::BaseType::Fixed, X_mount));
      if (movebase && options_.mount_height_m > 0.0) {
        // The platform stands on the floor up to the mount (the basepose is on the floor in the
        // suite's scenes; a basepose below the floor is left to the initial-state check).
        const double h = X_mount.translation().z();
        if (!(h > 0.0))
          x_.fail(bp, what + ": the mount (" + fmt(h) + " m) must be above the floor for the platform under the arm");
        const double sx = kPandaPlatformSize_m[0] / 2.0, sy = kPandaPlatformSize_m[1] / 2.0;
        model->setPlatform({{{-sx, -sy}, {sx, -sy}, {sx, sy}, {-sx, sy}}, h});
      }
      rb.model = model;
    } catch (const GeometryError& e) {
      throw ProblemError({x_.file(), 0, 0}, what + ": " + e.what());
    }
    const geometry::RobotModel& m = *rb.model;
    const int arm = movebase ? 3 : 0;
    if (m.numDofs() != arm + 8)
      throw ProblemError({x_.file(), 0, 0}, what + ": the URDF '" + rb.urdf_path + "' is not the Panda weave knows (" +
                                                std::to_string(m.numDofs() - arm) + " joints, expected 8)");
    rb.q_start = m.neutralConfiguration();
    for (int i = 0; i < 8; ++i) rb.q_start[arm + i] = kPandaReadyPose[i];
    if (movebase) {
      rb.q_start[0] = X_WBase.translation().x();
      rb.q_start[1] = X_WBase.translation().y();
      const Vector3d x_W = X_WBase.linear().col(0);
      rb.q_start[2] = std::atan2(x_W.y(), x_W.x());
    }
    if (!m.withinLimits(rb.q_start, 1e-9))
      x_.fail(bp, what + ": the ready pose is outside the URDF's joint limits");
    // The scene robot's <urdf>, <torso> and <controllable_joints> do not apply to its replacement,
    // which starts in its ready pose.
    p_.robots.push_back(std::move(rb));
  }

  void checkAttachments(const SceneObject& so) {
    if (!so.attachments) return;
    for (const XMLElement* a = so.attachments->FirstChildElement(); a; a = a->NextSiblingElement()) {
      if (std::string(a->Name()) != "name") {
        warn(*a, "<attachments> of '" + so.name + "': <" + std::string(a->Name()) + "> is not a <name>");
        continue;
      }
      const std::string n = x_.text(*a);
      const SceneObject* target = find(n);
      if (!target) {
        warn(*a, "attachment '" + n + "' of '" + so.name + "' names no object of the scene");
        continue;
      }
      if (!target->moveable)
        x_.fail(*a, "attachment '" + n + "' of '" + so.name + "' is a fixed object: only moveable objects rest on a surface");
      if (so.region.empty()) x_.fail(*a, "'" + so.name + "' has attachments but no <sssp> surface for them to rest on");
      const Object& obj = p_.objects[target->index];
      if (!objectIn(p_, obj, obj.X_WO_initial, so.region))
        x_.fail(*a, "attachment '" + n + "' does not rest on the <sssp> of '" + so.name + "' (its <pose> is at line " +
                        std::to_string(obj.pose_where.line) + ")");
    }
  }

  void readTask() {
    const lagriffoul::PddlTask task = lagriffoul::readPddlTask(pddl_file_, options_.domain_file);
    auto sceneObject = [&](const std::string& name, const SourceLocation& where) -> const SceneObject& {
      const SceneObject* so = find(name);
      if (!so) throw ProblemError(where, "unknown object '" + name + "': the scene " + x_.file() + " has no object of that name");
      return *so;
    };
    auto regionOf = [&](const std::string& surface, const SourceLocation& where) {
      const SceneObject& so = sceneObject(surface, where);
      if (so.moveable || so.region.empty())
        throw ProblemError(where, "surface '" + surface + "' is not a fixed object with an <sssp> in the scene");
      return so.region;
    };
    for (const lagriffoul::PddlObject& o : task.objects) {
      if (o.type == "objs") {
        if (!sceneObject(o.name, o.where).moveable)
          throw ProblemError(o.where, "'" + o.name + "' is declared -objs but is a fixed object of the scene");
      } else if (o.type == "surface") {
        regionOf(o.name, o.where);
      }
      // -manipulator names the scene robot's grippers; weave's robot holds with its own hands.
      // Other types (the suite's -link) carry nothing weave uses.
    }
    for (const lagriffoul::PddlFact& f : task.init) {
      if (f.predicate == "on-surface") {
        const SceneObject& so = sceneObject(f.args[0], f.arg_where[0]);
        const std::string region = regionOf(f.args[1], f.arg_where[1]);
        const Object& obj = p_.objects[so.index];
        if (!objectIn(p_, obj, obj.X_WO_initial, region))
          throw ProblemError(f.where, "'" + obj.name + "' does not rest on '" + f.args[1] + "' in the scene (its <pose> at " +
                                          obj.pose_where.str() + "differs)");
      } else if (f.predicate != "arm-empty") {
        throw ProblemError(f.where, "'" + f.predicate + "' in :init is not supported: weave starts with empty hands and "
                                    "reads the rest of the initial state from the scene's geometry");
      }
    }
    for (const lagriffoul::PddlFact& f : task.goal) {
      if (f.predicate == "on-surface") {
        Goal g;
        g.kind = GoalKind::ObjectIn;
        g.subject = f.args[0];
        sceneObject(g.subject, f.arg_where[0]);
        g.target = regionOf(f.args[1], f.arg_where[1]);
        g.where = f.where;
        for (const Goal& other : p_.goals)
          if (other.subject == g.subject && other.target != g.target)
            throw ProblemError(f.where, "'" + g.subject + "' has two surfaces as goals");
        p_.goals.push_back(g);
      } else if (f.predicate != "arm-empty") {
        // arm-empty: every weave plan ends with its objects placed, nothing held.
        throw ProblemError(f.where, "goal '" + f.predicate + "' is not supported (weave maps on-surface and arm-empty)");
      }
    }
  }

  // As loadProblem(): bodies inside the floor's bounds and not in collision at the start.
  void checkInitialState() {
    const ProblemScene ps = buildScene(p_);
    auto outside = [&](const geometry::Aabb& b) {
      return b.min_m.x() < p_.floor_min_m.x() - 1e-9 || b.min_m.y() < p_.floor_min_m.y() - 1e-9 ||
             b.max_m.x() > p_.floor_max_m.x() + 1e-9 || b.max_m.y() > p_.floor_max_m.y() + 1e-9 ||
             b.min_m.z() < -kContactTolerance_m;
    };
    for (std::size_t i = 0; i < p_.objects.size(); ++i)
      if (outside(ps.scene.bodyBounds(ps.object_bodies[i])))
        throw ProblemError(p_.objects[i].pose_where,
                           "object '" + p_.objects[i].name + "' starts outside the <workspace_bounds> or below the floor");
    for (std::size_t i = 0; i < p_.robots.size(); ++i) {
      if (p_.robots[i].model->baseType() != geometry::BaseType::Planar) continue;
      for (geometry::BodyId b : ps.scene.robotBodies(ps.robots[i])) {
        geometry::Aabb box = ps.scene.bodyBounds(b);
        box.min_m.z() = 0.0;
        if (outside(box))
          throw ProblemError(p_.robots[i].start_where, "robot '" + p_.robots[i].name + "' starts outside the <workspace_bounds>");
      }
    }
    const std::vector<Contact> contacts = findContacts(ps, kContactTolerance_m);
    if (contacts.empty()) return;
    const Contact& c = contacts.front();
    SourceLocation where{p_.file, 0, 0};
    for (std::size_t i = 0; i < ps.robots.size(); ++i)
      if (ps.scene.robotOf(c.body_a) == ps.robots[i] || ps.scene.robotOf(c.body_b) == ps.robots[i])
        where = p_.robots[i].start_where;
    if (where.line == 0)
      for (std::size_t i = 0; i < ps.object_bodies.size(); ++i)
        if (ps.object_bodies[i] == c.body_a || ps.object_bodies[i] == c.body_b) where = p_.objects[i].pose_where;
    std::ostringstream msg;
    msg.precision(3);
    msg << "'" << c.a << "' starts in collision with '" << c.b << "' (penetration " << c.depth_m * 1000.0 << " mm)";
    throw ProblemError(where, msg.str());
  }

  XmlReader x_;
  std::string pddl_file_;
  LagriffoulImportOptions options_;
  Problem p_;
  std::vector<SceneObject> scene_;
  std::map<std::string, SourceLocation> names_;
  std::vector<std::string> warnings_;
};

}  // namespace

std::vector<std::string> availableLagriffoulRobots() { return {"panda"}; }

LagriffoulImport importLagriffoul(const std::string& scene_xml, const std::string& problem_pddl,
                                  const LagriffoulImportOptions& options) {
  return Importer(scene_xml, problem_pddl, options).run();
}

}  // namespace weave
