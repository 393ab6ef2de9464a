#include "weave/solver/plan.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace weave {

namespace {

using nlohmann::json;
using ojson = nlohmann::ordered_json;  // written in the documented field order
namespace fs = std::filesystem;

constexpr const char* kFormat = "weave-plan";
constexpr int kVersion = 1;

// Which optional fields an action type carries (docs/plan-format.md lists the same table).
struct Fields {
  bool object, grasp, placement, X_BO, base, X_WO, X_WO_to, path;
};

Fields fieldsOf(ActionType type) {
  switch (type) {
    case ActionType::Transit: return {false, false, false, false, false, false, false, true};
    case ActionType::Pick: return {true, true, false, true, true, true, false, false};
    case ActionType::Transfer: return {true, true, false, true, false, false, false, true};
    case ActionType::Place: return {true, true, true, true, true, true, false, false};
    case ActionType::Push: return {true, false, true, false, true, true, true, false};
    case ActionType::Handover: return {true, true, false, true, true, true, false, false};  // and "giver"
    case ActionType::Symbolic: return {false, false, false, false, true, false, false, false};  // and "action"
  }
  return {};
}

// ---- writing ----

// Non-finite doubles would be written as null and could not be read back.
double finite(double v, const std::string& what) {
  if (!std::isfinite(v)) throw PlanFormatError("plan: " + what + " is not finite (" + std::to_string(v) + ")");
  return v;
}

ojson poseToJson(const Isometry3d& X, const std::string& what) {
  Eigen::Quaterniond q(X.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one of the two equal quaternions, for stable output
  const Eigen::Vector3d t = X.translation();
  return ojson{{"xyz", {finite(t.x(), what), finite(t.y(), what), finite(t.z(), what)}},
              {"quat", {finite(q.w(), what), finite(q.x(), what), finite(q.y(), what), finite(q.z(), what)}}};
}

ojson xytToJson(const Eigen::Vector3d& q, const std::string& what) {
  return ojson::array({finite(q.x(), what), finite(q.y(), what), finite(q.z(), what)});
}

ojson actionToJson(const PlanAction& a, std::size_t index) {
  const std::string what = "action " + std::to_string(index) + " (" + toString(a.type) + ")";
  const Fields f = fieldsOf(a.type);
  ojson j;
  j["type"] = toString(a.type);
  j["step"] = a.step;
  j["robot"] = a.robot;
  if (a.type == ActionType::Handover) j["giver"] = a.giver;
  if (a.type == ActionType::Symbolic) j["action"] = a.symbolic;
  if (a.type == ActionType::Symbolic && !a.object.empty()) j["holding"] = a.object;  // while carrying it
  if (f.object) j["object"] = a.object;
  if (f.grasp) j["grasp"] = a.grasp;
  if (f.placement) j["placement"] = a.placement;
  if (f.X_BO) j["X_BO"] = poseToJson(a.X_BO, what + " X_BO");
  if (f.base) j["base"] = xytToJson(a.base, what + " base");
  if (f.X_WO) j["X_WO"] = poseToJson(a.X_WO, what + " X_WO");
  if (f.X_WO_to) j["X_WO_to"] = poseToJson(a.X_WO_to, what + " X_WO_to");
  if (f.path) {
    ojson path = ojson::array();
    for (std::size_t k = 0; k < a.path.size(); ++k)
      path.push_back(xytToJson(a.path[k], what + " path[" + std::to_string(k) + "]"));
    j["path"] = std::move(path);
    if (!a.trajectory.q.empty()) {
      ojson samples = ojson::array();
      for (std::size_t k = 0; k < a.trajectory.q.size(); ++k) {
        const std::string w = what + " trajectory[" + std::to_string(k) + "]";
        ojson sample = ojson::array({finite(a.trajectory.t_s.at(k), w)});
        for (Eigen::Index d = 0; d < a.trajectory.q[k].size(); ++d) sample.push_back(finite(a.trajectory.q[k][d], w));
        samples.push_back(std::move(sample));
      }
      j["trajectory"] = std::move(samples);
    }
  }
  if (!a.joint_path.empty()) {  // fixed-base arms
    ojson path = ojson::array();
    for (std::size_t k = 0; k < a.joint_path.size(); ++k) {
      ojson q = ojson::array();
      for (Eigen::Index d = 0; d < a.joint_path[k].size(); ++d)
        q.push_back(finite(a.joint_path[k][d], what + " joint_path[" + std::to_string(k) + "]"));
      path.push_back(std::move(q));
    }
    j["joint_path"] = std::move(path);
  }
  j["cost"] = finite(a.cost, what + " cost");
  return j;
}

ojson smoothingToJson(const PlanStatistics& s) {
  ojson motions = ojson::array();
  for (const MotionSmoothing& m : s.motions)
    motions.push_back(ojson{{"action", m.action},
                            {"status", m.status},
                            {"message", m.message},
                            {"length_before_m", finite(m.length_before_m, "smoothing length_before_m")},
                            {"length_after_m", finite(m.length_after_m, "smoothing length_after_m")},
                            {"min_clearance_m", finite(m.min_clearance_m, "smoothing min_clearance_m")},
                            {"max_jerk", finite(m.max_jerk, "smoothing max_jerk")},
                            {"duration_s", finite(m.duration_s, "smoothing duration_s")},
                            {"ipopt_iterations", m.ipopt_iterations},
                            {"ipopt_time_s", finite(m.ipopt_time_s, "smoothing ipopt_time_s")},
                            {"time_s", finite(m.time_s, "smoothing time_s")}});
  return ojson{{"time_s", finite(s.smoothing_time_s, "statistics smoothing time_s")},
               {"ipopt_iterations", s.ipopt_iterations},
               {"ipopt_time_s", finite(s.ipopt_time_s, "statistics smoothing ipopt_time_s")},
               {"motions", std::move(motions)}};
}

ojson statisticsToJson(const PlanStatistics& s) {
  return ojson{{"horizon", s.horizon},
              {"smt_calls", s.smt_calls},
              {"smt_time_s", finite(s.smt_time_s, "statistics smt_time_s")},
              {"motion_calls", s.motion_calls},
              {"motion_planner_calls", s.motion_planner_calls},
              {"motion_cache_hits", s.motion_cache_hits},
              {"motion_time_s", finite(s.motion_time_s, "statistics motion_time_s")},
              {"learned_constraints", s.learned_constraints},
              {"candidates", s.candidates},
              {"graph_time_s", finite(s.graph_time_s, "statistics graph_time_s")},
              {"total_time_s", finite(s.total_time_s, "statistics total_time_s")},
              {"placements", s.placements},
              {"configs", s.configs},
              {"accesses", s.accesses},
              {"learned_per_candidate", s.learned_per_candidate},
              {"smoothing", smoothingToJson(s)}};
}

ojson scheduleToJson(const Schedule& s) {
  ojson start = ojson::array(), duration = ojson::array();
  for (std::size_t i = 0; i < s.start_s.size(); ++i) {
    start.push_back(finite(s.start_s[i], "schedule start_s[" + std::to_string(i) + "]"));
    duration.push_back(finite(s.duration_s.at(i), "schedule duration_s[" + std::to_string(i) + "]"));
  }
  return ojson{{"makespan_s", finite(s.makespan_s, "schedule makespan_s")},
               {"sequential_s", finite(s.sequential_s, "schedule sequential_s")},
               {"start_s", std::move(start)},
               {"duration_s", std::move(duration)}};
}

bool isFlat(const ojson& j) {
  if (j.is_array()) {
    for (const ojson& e : j)
      if (e.is_structured()) return false;
    return true;
  }
  if (j.is_object()) {
    // A pose {"xyz": [...], "quat": [...]} stays on one line.
    for (const auto& [k, v] : j.items())
      if (v.is_object() || (v.is_array() && !isFlat(v))) return false;
    return j.contains("xyz");
  }
  return true;
}

void printFlat(const ojson& j, std::string& out) {
  if (j.is_array()) {
    out += '[';
    bool first = true;
    for (const ojson& e : j) {
      if (!first) out += ", ";
      first = false;
      printFlat(e, out);
    }
    out += ']';
  } else if (j.is_object()) {
    out += '{';
    bool first = true;
    for (const auto& [k, v] : j.items()) {
      if (!first) out += ", ";
      first = false;
      out += ojson(k).dump() + ": ";
      printFlat(v, out);
    }
    out += '}';
  } else {
    out += j.dump();  // numbers with enough digits to round-trip
  }
}

// Pretty-prints with numeric arrays and poses on one line, so that a path is one waypoint a line.
void print(const ojson& j, int indent, std::string& out) {
  if (isFlat(j)) {
    printFlat(j, out);
    return;
  }
  const std::string pad(indent + 2, ' ');
  if (j.is_array()) {
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      out += pad;
      print(j[i], indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += std::string(indent, ' ') + "]";
    return;
  }
  out += "{\n";
  std::size_t i = 0;
  for (const auto& [k, v] : j.items()) {
    out += pad + ojson(k).dump() + ": ";
    print(v, indent + 2, out);
    out += ++i < j.size() ? ",\n" : "\n";
  }
  out += std::string(indent, ' ') + "}";
}

// ---- reading ----

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& message) const {
    throw PlanFormatError(file_ + ": " + (where.empty() ? "" : where + ": ") + message);
  }

  void checkKeys(const json& j, const std::string& where, const std::set<std::string>& known) const {
    for (const auto& [k, v] : j.items())
      if (!known.count(k)) fail(where, "unknown field '" + k + "'");
  }

  const json& field(const json& j, const char* key, const std::string& where) const {
    auto it = j.find(key);
    if (it == j.end()) fail(where, std::string("missing field '") + key + "'");
    return *it;
  }

  double number(const json& j, const char* key, const std::string& where) const {
    const json& v = field(j, key, where);
    if (!v.is_number()) fail(where, std::string("field '") + key + "' must be a number, got " + v.type_name());
    return v.get<double>();
  }

  long long integer(const json& j, const char* key, const std::string& where, long long lo, long long hi) const {
    const json& v = field(j, key, where);
    if (!v.is_number_integer())
      fail(where, std::string("field '") + key + "' must be an integer, got " + describe(v));
    long long x = 0;
    if (v.is_number_unsigned()) {
      const auto u = v.get<unsigned long long>();
      if (u > static_cast<unsigned long long>(hi)) fail(where, std::string("field '") + key + "' is out of range");
      x = static_cast<long long>(u);
    } else {
      x = v.get<long long>();
    }
    if (x < lo || x > hi)
      fail(where, std::string("field '") + key + "' must be in " + std::to_string(lo) + ".." + std::to_string(hi) +
                      ", got " + std::to_string(x));
    return x;
  }

  std::string string(const json& j, const char* key, const std::string& where) const {
    const json& v = field(j, key, where);
    if (!v.is_string()) fail(where, std::string("field '") + key + "' must be a string, got " + v.type_name());
    return v.get<std::string>();
  }

  std::vector<double> numbers(const json& v, std::size_t n, const std::string& what, const std::string& where) const {
    if (!v.is_array() || v.size() != n)
      fail(where, what + " must be an array of " + std::to_string(n) + " numbers, got " + describe(v));
    std::vector<double> out;
    for (const json& e : v) {
      if (!e.is_number()) fail(where, what + " must be an array of " + std::to_string(n) + " numbers, got " + describe(v));
      out.push_back(e.get<double>());
    }
    return out;
  }

  Eigen::Vector3d xyt(const json& v, const std::string& what, const std::string& where) const {
    const std::vector<double> x = numbers(v, 3, what + " [x, y, theta]", where);
    return {x[0], x[1], x[2]};
  }

  Isometry3d pose(const json& j, const char* key, const std::string& where) const {
    const json& v = field(j, key, where);
    const std::string what = std::string("field '") + key + "'";
    if (!v.is_object()) fail(where, what + " must be a pose {\"xyz\": [x, y, z], \"quat\": [w, x, y, z]}, got " + describe(v));
    checkKeys(v, where + ": " + key, {"xyz", "quat"});
    const std::vector<double> t = numbers(field(v, "xyz", where + ": " + key), 3, what + " xyz", where);
    const std::vector<double> q = numbers(field(v, "quat", where + ": " + key), 4, what + " quat [w, x, y, z]", where);
    Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
    if (!(quat.norm() > 1e-9)) fail(where, what + " has a zero quaternion");
    quat.normalize();
    Isometry3d X = Isometry3d::Identity();
    X.linear() = quat.toRotationMatrix();
    X.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    return X;
  }

  static std::string describe(const json& v) {
    std::string s = v.dump();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return s;
  }

 private:
  std::string file_;
};

ActionType parseType(const Reader& r, const std::string& s, const std::string& where) {
  for (ActionType t : {ActionType::Transit, ActionType::Pick, ActionType::Transfer, ActionType::Place, ActionType::Push,
                       ActionType::Handover, ActionType::Symbolic})
    if (s == toString(t)) return t;
  r.fail(where, "unknown action type '" + s + "' (expected transit, pick, transfer, place, push, handover or symbolic)");
}

PlanAction readAction(const Reader& r, const json& j, std::size_t index) {
  const std::string at = "action " + std::to_string(index);
  if (!j.is_object()) r.fail(at, "must be an object, got " + Reader::describe(j));
  PlanAction a;
  a.type = parseType(r, r.string(j, "type", at), at);
  const std::string where = at + " (" + toString(a.type) + ")";
  const Fields f = fieldsOf(a.type);
  std::set<std::string> known = {"type", "step", "robot", "cost"};
  auto optional = [&](bool used, const char* key) {
    if (used) known.insert(key);
    return used;
  };
  a.step = static_cast<int>(r.integer(j, "step", where, 0, std::numeric_limits<int>::max()));
  a.robot = r.string(j, "robot", where);
  if (a.type == ActionType::Handover) {
    known.insert("giver");
    a.giver = r.string(j, "giver", where);
  }
  if (a.type == ActionType::Symbolic) {
    known.insert("action");
    a.symbolic = r.string(j, "action", where);
    known.insert("holding");
    if (j.contains("holding")) a.object = r.string(j, "holding", where);
  }
  a.cost = r.number(j, "cost", where);
  if (optional(f.object, "object")) a.object = r.string(j, "object", where);
  // Grasp and placement labels are informational: optional on input.
  if (optional(f.grasp, "grasp") && j.contains("grasp")) a.grasp = r.string(j, "grasp", where);
  if (optional(f.placement, "placement") && j.contains("placement")) a.placement = r.string(j, "placement", where);
  if (optional(f.X_BO, "X_BO")) a.X_BO = r.pose(j, "X_BO", where);
  if (optional(f.base, "base")) a.base = r.xyt(r.field(j, "base", where), "field 'base'", where);
  if (optional(f.X_WO, "X_WO")) a.X_WO = r.pose(j, "X_WO", where);
  if (optional(f.X_WO_to, "X_WO_to")) a.X_WO_to = r.pose(j, "X_WO_to", where);
  if (optional(f.path, "path")) {
    const json& p = r.field(j, "path", where);
    if (!p.is_array()) r.fail(where, "field 'path' must be an array of [x, y, theta], got " + Reader::describe(p));
    for (std::size_t k = 0; k < p.size(); ++k)
      a.path.push_back(r.xyt(p[k], "path[" + std::to_string(k) + "]", where));
    known.insert("trajectory");
    if (j.contains("trajectory")) {  // optional: plans written before trajectories have none
      const json& t = j.at("trajectory");
      if (!t.is_array() || t.empty())
        r.fail(where, "field 'trajectory' must be a non-empty array of [t, x, y, theta], got " + Reader::describe(t));
      // [t, x, y, theta] for a planar base; [t, q...] (every joint) with a joint_path.
      const bool joints = j.contains("joint_path");
      const std::size_t width = joints && t[0].is_array() && t[0].size() >= 2 ? t[0].size() : 4;
      const std::string form = joints ? " [t, joint values...]" : " [t, x, y, theta]";
      for (std::size_t k = 0; k < t.size(); ++k) {
        const std::vector<double> v = r.numbers(t[k], width, "trajectory[" + std::to_string(k) + "]" + form, where);
        a.trajectory.t_s.push_back(v[0]);
        a.trajectory.q.push_back(Eigen::Map<const Eigen::VectorXd>(v.data() + 1, static_cast<Eigen::Index>(width - 1)));
      }
    }
  }
  known.insert("joint_path");
  if (j.contains("joint_path")) {  // fixed-base arms: full configurations
    const json& p = j.at("joint_path");
    if (!p.is_array() || p.empty() || !p[0].is_array() || p[0].empty())
      r.fail(where, "field 'joint_path' must be a non-empty array of joint configurations, got " + Reader::describe(p));
    for (std::size_t k = 0; k < p.size(); ++k) {
      const std::vector<double> v = r.numbers(p[k], p[0].size(), "joint_path[" + std::to_string(k) + "]", where);
      a.joint_path.push_back(Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
    }
  }
  r.checkKeys(j, where, known);
  return a;
}

PlanStatistics readStatistics(const Reader& r, const json& j) {
  const std::string where = "statistics";
  if (!j.is_object()) r.fail(where, "must be an object, got " + Reader::describe(j));
  PlanStatistics s;
  constexpr long long kMaxInt = std::numeric_limits<int>::max();
  // Every field is optional (0 when absent), but a field that is there must have the right type.
  auto integer = [&](const char* key, int& out) {
    if (j.contains(key)) out = static_cast<int>(r.integer(j, key, where, 0, kMaxInt));
  };
  auto number = [&](const char* key, double& out) {
    if (j.contains(key)) out = r.number(j, key, where);
  };
  integer("horizon", s.horizon);
  integer("smt_calls", s.smt_calls);
  number("smt_time_s", s.smt_time_s);
  integer("motion_calls", s.motion_calls);
  integer("motion_planner_calls", s.motion_planner_calls);
  integer("motion_cache_hits", s.motion_cache_hits);
  number("motion_time_s", s.motion_time_s);
  integer("learned_constraints", s.learned_constraints);
  integer("candidates", s.candidates);
  number("graph_time_s", s.graph_time_s);
  number("total_time_s", s.total_time_s);
  integer("placements", s.placements);
  integer("configs", s.configs);
  integer("accesses", s.accesses);
  if (j.contains("learned_per_candidate")) {
    const json& v = j.at("learned_per_candidate");
    if (!v.is_array()) r.fail(where, "field 'learned_per_candidate' must be an array of integers");
    for (const json& e : v) {
      if (!e.is_number_integer() || e.get<long long>() < 0 || e.get<long long>() > kMaxInt)
        r.fail(where, "field 'learned_per_candidate' must be an array of non-negative integers, got " + Reader::describe(e));
      s.learned_per_candidate.push_back(e.get<int>());
    }
  }
  if (j.contains("smoothing")) {
    const json& sm = j.at("smoothing");
    const std::string sw = "statistics: smoothing";
    if (!sm.is_object()) r.fail(sw, "must be an object, got " + Reader::describe(sm));
    if (sm.contains("time_s")) s.smoothing_time_s = r.number(sm, "time_s", sw);
    if (sm.contains("ipopt_iterations")) s.ipopt_iterations = static_cast<int>(r.integer(sm, "ipopt_iterations", sw, 0, kMaxInt));
    if (sm.contains("ipopt_time_s")) s.ipopt_time_s = r.number(sm, "ipopt_time_s", sw);
    if (sm.contains("motions")) {
      const json& ms = sm.at("motions");
      if (!ms.is_array()) r.fail(sw, "field 'motions' must be an array, got " + Reader::describe(ms));
      for (std::size_t i = 0; i < ms.size(); ++i) {
        const json& e = ms[i];
        const std::string mw = sw + ": motion " + std::to_string(i);
        if (!e.is_object()) r.fail(mw, "must be an object, got " + Reader::describe(e));
        MotionSmoothing m;
        m.action = static_cast<int>(r.integer(e, "action", mw, 0, kMaxInt));
        m.status = r.string(e, "status", mw);
        if (e.contains("message")) m.message = r.string(e, "message", mw);
        m.length_before_m = r.number(e, "length_before_m", mw);
        m.length_after_m = r.number(e, "length_after_m", mw);
        m.min_clearance_m = r.number(e, "min_clearance_m", mw);
        m.max_jerk = r.number(e, "max_jerk", mw);
        m.duration_s = r.number(e, "duration_s", mw);
        m.ipopt_iterations = static_cast<int>(r.integer(e, "ipopt_iterations", mw, 0, kMaxInt));
        m.ipopt_time_s = r.number(e, "ipopt_time_s", mw);
        m.time_s = r.number(e, "time_s", mw);
        r.checkKeys(e, mw,
                    {"action", "status", "message", "length_before_m", "length_after_m", "min_clearance_m", "max_jerk",
                     "duration_s", "ipopt_iterations", "ipopt_time_s", "time_s"});
        s.motions.push_back(std::move(m));
      }
    }
    r.checkKeys(sm, sw, {"time_s", "ipopt_iterations", "ipopt_time_s", "motions"});
  }
  r.checkKeys(j, where,
              {"horizon", "smt_calls", "smt_time_s", "motion_calls", "motion_planner_calls", "motion_cache_hits",
               "motion_time_s", "learned_constraints", "candidates", "graph_time_s", "total_time_s", "placements",
               "configs", "accesses", "learned_per_candidate", "smoothing"});
  return s;
}

Schedule readSchedule(const Reader& r, const json& j, std::size_t actions) {
  const std::string where = "schedule";
  if (!j.is_object()) r.fail(where, "must be an object, got " + Reader::describe(j));
  r.checkKeys(j, where, {"makespan_s", "sequential_s", "start_s", "duration_s"});
  Schedule s;
  s.makespan_s = r.number(j, "makespan_s", where);
  s.sequential_s = r.number(j, "sequential_s", where);
  s.start_s = r.numbers(r.field(j, "start_s", where), actions, "start_s (one per action)", where);
  s.duration_s = r.numbers(r.field(j, "duration_s", where), actions, "duration_s (one per action)", where);
  return s;
}

// nlohmann reports the 1-based byte index of the last character it read.
std::string lineColumn(const std::string& text, std::size_t byte) {
  const std::size_t end = std::min(byte == 0 ? 0 : byte - 1, text.size());
  int line = 1, column = 1;
  for (std::size_t i = 0; i < end; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return std::to_string(line) + ":" + std::to_string(column);
}

std::string parseErrorReason(const std::string& what) {
  // "[json.exception.parse_error.101] parse error at line 3, column 8: syntax error while ..."
  std::size_t p = what.find("column");
  if (p != std::string::npos) p = what.find(": ", p);
  if (p == std::string::npos) p = what.find("] ");
  return p == std::string::npos ? what : what.substr(p + 2);
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string xyt(const Eigen::Vector3d& q) {
  return "(" + fixed(q.x(), 2) + ", " + fixed(q.y(), 2) + ", " + fixed(q.z(), 3) + ")";
}

std::string xyz(const Isometry3d& X) {
  const Eigen::Vector3d t = X.translation();
  return "(" + fixed(t.x(), 2) + ", " + fixed(t.y(), 2) + ", " + fixed(t.z(), 3) + ")";
}

double pathLength(const std::vector<Eigen::Vector3d>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i].head<2>() - path[i - 1].head<2>()).norm();
  return length;
}

}  // namespace

const char* toString(ActionType type) {
  switch (type) {
    case ActionType::Transit: return "transit";
    case ActionType::Pick: return "pick";
    case ActionType::Transfer: return "transfer";
    case ActionType::Place: return "place";
    case ActionType::Push: return "push";
    case ActionType::Handover: return "handover";
    case ActionType::Symbolic: return "symbolic";
  }
  return "unknown";
}

std::string planToJson(const Plan& plan) {
  ojson actions = ojson::array();
  for (std::size_t i = 0; i < plan.actions.size(); ++i) actions.push_back(actionToJson(plan.actions[i], i));
  ojson j{{"format", kFormat},
               {"version", kVersion},
               {"problem", plan.problem},
               {"seed", plan.seed},
               {"cost", finite(plan.cost, "cost")},
               {"actions", std::move(actions)},
               {"statistics", statisticsToJson(plan.stats)}};
  if (!plan.schedule.empty()) j["schedule"] = scheduleToJson(plan.schedule);
  std::string out;
  print(j, 0, out);
  out += '\n';
  return out;
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw PlanFormatError(path + ": cannot write the file (cannot create " + tmp + ")");
    out << text;
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      fs::remove(tmp, ignored);
      throw PlanFormatError(path + ": cannot write the file (write to " + tmp + " failed)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw PlanFormatError(path + ": cannot write the file (rename from " + tmp + " failed: " + ec.message() + ")");
  }
}

void writePlan(const Plan& plan, const std::string& path) {
  writeFileAtomically(path, planToJson(plan));  // planToJson throws before anything is created
}

Plan readPlan(const std::string& path) {
  const Reader r(path);
  std::error_code ec;
  if (fs::is_directory(path, ec)) r.fail("", "cannot read the plan file: it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) r.fail("", "cannot open the plan file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) r.fail("", "cannot read the plan file");
  const std::string text = buffer.str();

  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw PlanFormatError(path + ":" + lineColumn(text, e.byte) + ": JSON " + parseErrorReason(e.what()));
  }
  if (!j.is_object()) r.fail("", "a plan must be a JSON object, got " + Reader::describe(j));
  const std::string format = r.string(j, "format", "");
  if (format != kFormat) r.fail("", "field 'format' must be \"" + std::string(kFormat) + "\", got \"" + format + "\"");
  const long long version = r.integer(j, "version", "", 0, std::numeric_limits<int>::max());
  if (version != kVersion)
    r.fail("", "unsupported plan format version " + std::to_string(version) + " (this weave reads version " +
                   std::to_string(kVersion) + ")");
  r.checkKeys(j, "", {"format", "version", "problem", "seed", "cost", "actions", "statistics", "schedule"});

  Plan plan;
  plan.problem = r.string(j, "problem", "");
  plan.seed = static_cast<std::uint32_t>(r.integer(j, "seed", "", 0, std::numeric_limits<std::uint32_t>::max()));
  plan.cost = r.number(j, "cost", "");
  const json& actions = r.field(j, "actions", "");
  if (!actions.is_array()) r.fail("", "field 'actions' must be an array, got " + Reader::describe(actions));
  for (std::size_t i = 0; i < actions.size(); ++i) plan.actions.push_back(readAction(r, actions[i], i));
  if (j.contains("statistics")) plan.stats = readStatistics(r, j.at("statistics"));
  if (j.contains("schedule")) plan.schedule = readSchedule(r, j.at("schedule"), plan.actions.size());
  return plan;
}

std::string planToText(const Plan& plan) {
  std::ostringstream out;
  out << "plan for " << (plan.problem.empty() ? "(unnamed problem)" : plan.problem) << " (seed " << plan.seed
      << "): " << plan.actions.size() << (plan.actions.size() == 1 ? " action" : " actions") << ", cost "
      << fixed(plan.cost, 2) << "\n";
  const int width = static_cast<int>(std::to_string(plan.actions.size() == 0 ? 0 : plan.actions.size() - 1).size());
  for (std::size_t i = 0; i < plan.actions.size(); ++i) {
    const PlanAction& a = plan.actions[i];
    std::ostringstream line;
    line << std::setw(width) << i << "  step " << a.step << "  " << std::left << std::setw(8) << toString(a.type)
         << std::right << "  " << a.robot << "  ";
    if (!a.joint_path.empty()) {  // fixed-base arms: joint space
      if (a.type == ActionType::Transit || a.type == ActionType::Transfer) {
        double rad = 0;
        for (std::size_t k = 1; k < a.joint_path.size(); ++k) rad += (a.joint_path[k] - a.joint_path[k - 1]).norm();
        line << (a.type == ActionType::Transfer ? a.object + "  " : "") << a.joint_path.size() << " joint waypoints, "
             << fixed(rad, 2) << " rad";
      } else {
        line << a.object;
        if (!a.grasp.empty()) line << " grasp " << a.grasp;
        line << " at " << xyz(a.X_WO);
        if (!a.placement.empty() && a.type == ActionType::Place) line << " placement " << a.placement;
      }
      out << line.str() << "\n";
      continue;
    }
    switch (a.type) {
      case ActionType::Transit:
        line << a.path.size() << (a.path.size() == 1 ? " waypoint, " : " waypoints, ") << fixed(pathLength(a.path), 2)
             << " m";
        if (!a.trajectory.q.empty()) line << ", " << fixed(a.trajectory.duration_s(), 2) << " s";
        break;
      case ActionType::Transfer:
        line << a.object << "  " << a.path.size() << (a.path.size() == 1 ? " waypoint, " : " waypoints, ")
             << fixed(pathLength(a.path), 2) << " m";
        if (!a.trajectory.q.empty()) line << ", " << fixed(a.trajectory.duration_s(), 2) << " s";
        break;
      case ActionType::Pick:
        line << a.object;
        if (!a.grasp.empty()) line << " grasp " << a.grasp;
        line << " at " << xyz(a.X_WO) << " from base " << xyt(a.base);
        break;
      case ActionType::Place:
        line << a.object << " at " << xyz(a.X_WO);
        if (!a.placement.empty()) line << " placement " << a.placement;
        line << " from base " << xyt(a.base);
        break;
      case ActionType::Handover:
        line << a.object << " from " << a.giver << " at " << xyz(a.X_WO) << " from base " << xyt(a.base);
        break;
      case ActionType::Symbolic:
        line << a.symbolic;
        if (!a.object.empty()) line << " holding " << a.object;
        if (!a.robot.empty()) line << " at base " << xyt(a.base);
        break;
      case ActionType::Push:
        line << a.object << " " << xyz(a.X_WO) << " -> " << xyz(a.X_WO_to);
        if (!a.placement.empty()) line << " placement " << a.placement;
        line << " from base " << xyt(a.base);
        break;
    }
    if (i < plan.schedule.start_s.size() && i < plan.schedule.duration_s.size())
      line << "  @ " << fixed(plan.schedule.start_s[i], 2) << ".."
           << fixed(plan.schedule.start_s[i] + plan.schedule.duration_s[i], 2) << " s";
    out << line.str() << "\n";
  }
  return out.str();
}

}  // namespace weave
