#include "weave/solver/plan.h"
#include "weave/solver/symbolic_binding.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <type_traits>

namespace weave {

namespace {

using geometry::Geometry;
using geometry::Shape;

// World x, y -> SVG: y flipped (SVG y grows downwards). SVG user units are millimeters: text
// renderers that hint glyphs in user units garble fonts a few hundredths of a unit tall.
struct Pt {
  double x, y;
};

std::string plain(double v) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(4) << (std::abs(v) < 5e-5 ? 0.0 : v);
  return s.str();
}

// A length or coordinate in meters, written in millimeters.
std::string num(double v_m) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1) << (std::abs(v_m) < 5e-5 ? 0.0 : v_m * 1000.0);
  return s.str();
}

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string points(const std::vector<Pt>& pts) {
  std::string s;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i) s += ' ';
    s += num(pts[i].x) + "," + num(-pts[i].y);
  }
  return s;
}

// Andrew's monotone chain; counter-clockwise, without collinear points.
std::vector<Pt> convexHull(std::vector<Pt> p) {
  std::sort(p.begin(), p.end(), [](const Pt& a, const Pt& b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
  p.erase(std::unique(p.begin(), p.end(), [](const Pt& a, const Pt& b) { return a.x == b.x && a.y == b.y; }), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const Pt& o, const Pt& a, const Pt& b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); };
  std::vector<Pt> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

Pt project(const Isometry3d& X, const Vector3d& p) {
  const Vector3d w = X * p;
  return {w.x(), w.y()};
}

bool upright(const Isometry3d& X) { return (X.linear() * Vector3d::UnitZ()).z() > 1.0 - 1e-9; }

// The top-down outline of a shape posed at X_WG: a circle (center, radius) or a polygon.
struct Outline {
  bool circle = false;
  Pt center{0, 0};
  double radius = 0.0;
  std::vector<Pt> polygon;
};

Outline outlineOf(const Shape& shape, const Isometry3d& X_WG) {
  Outline out;
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        std::vector<Pt> pts;
        if constexpr (std::is_same_v<T, geometry::Sphere>) {
          out.circle = true;
          out.center = project(X_WG, Vector3d::Zero());
          out.radius = s.radius_m;
        } else if constexpr (std::is_same_v<T, geometry::Cylinder>) {
          if (upright(X_WG)) {
            out.circle = true;
            out.center = project(X_WG, Vector3d::Zero());
            out.radius = s.radius_m;
          } else {
            for (int i = 0; i < 32; ++i) {
              const double a = 2 * M_PI * i / 32;
              for (double z : {-s.length_m / 2, s.length_m / 2})
                pts.push_back(project(X_WG, Vector3d(s.radius_m * std::cos(a), s.radius_m * std::sin(a), z)));
            }
          }
        } else if constexpr (std::is_same_v<T, geometry::Box>) {
          const Vector3d h = s.size_m / 2;
          for (int i = 0; i < 8; ++i)
            pts.push_back(project(X_WG, Vector3d(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z())));
        } else if constexpr (std::is_same_v<T, geometry::Prism>) {
          if (upright(X_WG)) {
            for (const Vector2d& v : s.polygon_m) out.polygon.push_back(project(X_WG, Vector3d(v.x(), v.y(), 0)));
            return;
          }
          for (const Vector2d& v : s.polygon_m)
            for (double z : {-s.height_m / 2, s.height_m / 2}) pts.push_back(project(X_WG, Vector3d(v.x(), v.y(), z)));
        } else if constexpr (std::is_same_v<T, geometry::Mesh>) {
          if (s.mesh)
            for (const Vector3d& v : s.mesh->vertices_m) pts.push_back(project(X_WG, v));
        }
        if (!out.circle) out.polygon = convexHull(std::move(pts));
      },
      shape);
  return out;
}

struct Style {
  std::string fill = "none", stroke = "#333333";
  double stroke_width = 0.005;
  std::string dash;  // stroke-dasharray, in meters
  double opacity = 1.0;
};

std::string styleAttributes(const Style& s) {
  std::string a = " fill=\"" + s.fill + "\" stroke=\"" + s.stroke + "\" stroke-width=\"" + num(s.stroke_width) + "\"";
  if (!s.dash.empty()) a += " stroke-dasharray=\"" + s.dash + "\"";
  if (s.opacity < 1.0) a += " fill-opacity=\"" + plain(s.opacity) + "\"";
  return a;
}

void drawOutline(std::ostringstream& out, const Outline& o, const Style& style) {
  if (o.circle) {
    out << "  <circle cx=\"" << num(o.center.x) << "\" cy=\"" << num(-o.center.y) << "\" r=\"" << num(o.radius) << "\""
        << styleAttributes(style) << "/>\n";
  } else if (o.polygon.size() >= 2) {
    out << "  <polygon points=\"" << points(o.polygon) << "\"" << styleAttributes(style) << "/>\n";
  }
}

// Bounds of a set of outlines, in world x, y.
void extend(const Outline& o, Pt& lo, Pt& hi) {
  auto add = [&](double x, double y) {
    lo.x = std::min(lo.x, x), lo.y = std::min(lo.y, y), hi.x = std::max(hi.x, x), hi.y = std::max(hi.y, y);
  };
  if (o.circle) {
    add(o.center.x - o.radius, o.center.y - o.radius);
    add(o.center.x + o.radius, o.center.y + o.radius);
  }
  for (const Pt& p : o.polygon) add(p.x, p.y);
}

Pt centerOf(const Outline& o) {
  if (o.circle) return o.center;
  Pt lo{1e300, 1e300}, hi{-1e300, -1e300};
  extend(o, lo, hi);
  return {(lo.x + hi.x) / 2, (lo.y + hi.y) / 2};
}

// Distinct, readable colors for plan steps and object classes.
const char* paletteColor(std::size_t i) {
  static const char* const kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                                        "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
  return kColors[i % std::size(kColors)];
}

struct Label {
  Pt at;
  std::string text;
  std::string color;
  bool bold = false;
};

}  // namespace

// For an obstacle bound to a fact: from which step of the plan it is absent (and again present).
static std::string conditionalNote(const Problem& problem, const Plan* plan, const Obstacle& ob) {
  if (!plan) return "";
  SymbolicBinding b;
  try {
    b = bindSymbolic(problem);
  } catch (const ProblemError&) {
    return "";
  }
  const auto it = std::find_if(b.layer.obstacles.begin(), b.layer.obstacles.end(),
                               [&](const auto& c) { return &problem.obstacles[c.obstacle] == &ob; });
  if (it == b.layer.obstacles.end()) return "";
  std::vector<bool> fluents;
  for (const auto& f : b.layer.fluents) fluents.push_back(f.initial);
  bool present = it->presentIn(fluents);
  std::string note = present ? "" : " (absent at the start";
  for (const PlanAction& a : plan->actions) {
    const auto* sa = a.type == ActionType::Symbolic ? b.findAction(a.symbolic) : nullptr;
    if (!sa) continue;
    for (int f : sa->action.del) fluents[f] = false;
    for (int f : sa->action.add) fluents[f] = true;
    if (it->presentIn(fluents) == present) continue;
    present = !present;
    note += (note.empty() ? " (" : ", ") + std::string(present ? "present" : "absent") + " after step " + std::to_string(a.step);
  }
  return note.empty() ? "" : note + ")";
}

std::string planToSvg(const Problem& problem, const Plan* plan) {
  const Vector2d size = problem.floor_max_m - problem.floor_min_m;
  const double extent = std::max({size.x(), size.y(), 0.1});
  const double margin = 0.05 * extent;
  const double font = std::clamp(0.022 * extent, 0.02, 0.5);
  const double line = font * 0.08;

  // Anything drawn (a plan may leave the floor) widens the picture.
  Pt lo{problem.floor_min_m.x(), problem.floor_min_m.y()}, hi{problem.floor_max_m.x(), problem.floor_max_m.y()};
  std::vector<Label> labels;
  std::ostringstream body;

  // Floor.
  body << "  <rect x=\"" << num(problem.floor_min_m.x()) << "\" y=\"" << num(-problem.floor_max_m.y()) << "\" width=\""
       << num(size.x()) << "\" height=\"" << num(size.y()) << "\" fill=\"#f7f4ee\" stroke=\"#555555\" stroke-width=\""
       << num(2 * line) << "\"/>\n";

  // Regions: dashed outlines.
  body << "  <g id=\"regions\">\n";
  for (const Region& r : problem.regions) {
    std::vector<Pt> pts;
    for (const Vector2d& v : r.polygon_W_m) pts.push_back({v.x(), v.y()});
    Outline o;
    o.polygon = pts;
    extend(o, lo, hi);
    Style s;
    s.fill = "#e8f4e8";
    s.stroke = "#2e7d32";
    s.stroke_width = line;
    s.dash = num(4 * line) + " " + num(3 * line);
    drawOutline(body, o, s);
    labels.push_back({centerOf(o), r.name, "#2e7d32"});
  }
  body << "  </g>\n";

  // Containers: bottom plate light, walls dark.
  body << "  <g id=\"containers\">\n";
  for (const Container& c : problem.containers) {
    const std::vector<Geometry> walls = c.walls();
    for (std::size_t i = 0; i < walls.size(); ++i) {
      const Outline o = outlineOf(walls[i].shape, c.X_WC * walls[i].X_BG);
      extend(o, lo, hi);
      Style s;
      s.fill = i == 0 ? "#efe3c8" : "#a0845c";
      s.stroke = "#6d5536";
      s.stroke_width = line;
      drawOutline(body, o, s);
    }
    const Vector3d t = c.X_WC.translation();
    labels.push_back({{t.x(), t.y() + c.outer_size_m.y() / 2 + font * 0.6}, c.name, "#6d5536"});
  }
  body << "  </g>\n";

  // Obstacles.
  body << "  <g id=\"obstacles\">\n";
  for (const Obstacle& ob : problem.obstacles) {
    const Outline o = outlineOf(ob.shape, ob.X_WO);
    extend(o, lo, hi);
    Style s;
    s.fill = "#b0b0b0";
    s.stroke = "#555555";
    s.stroke_width = line;
    std::string label = ob.name;
    if (!ob.present_unless.empty()) {  // bound to a fact (docs/symbolic-actions.md): dashed
      s.dash = num(line * 4) + "," + num(line * 3);
      s.opacity = 0.4;
      label += " unless " + ob.present_unless + conditionalNote(problem, plan, ob);
    }
    drawOutline(body, o, s);
    labels.push_back({centerOf(o), label, "#333333"});
  }
  body << "  </g>\n";

  // Objects at their initial poses, colored by class.
  std::vector<std::string> classes;
  for (const Object& obj : problem.objects)
    if (std::find(classes.begin(), classes.end(), obj.object_class) == classes.end()) classes.push_back(obj.object_class);
  auto classColor = [&](const Object& obj) {
    return paletteColor(static_cast<std::size_t>(std::find(classes.begin(), classes.end(), obj.object_class) - classes.begin()) + 4);
  };
  body << "  <g id=\"objects\">\n";
  for (const Object& obj : problem.objects) {
    const Outline o = outlineOf(obj.shape, obj.X_WO_initial);
    extend(o, lo, hi);
    Style s;
    s.fill = classColor(obj);
    s.stroke = "#222222";
    s.stroke_width = line;
    s.opacity = obj.clutter ? 0.45 : 0.8;
    drawOutline(body, o, s);
    labels.push_back({centerOf(o), obj.name, "#000000", true});
  }
  body << "  </g>\n";

  if (plan) {
    // Placements the plan uses: outlines of the object where it is put or pushed.
    body << "  <g id=\"placements\">\n";
    for (const PlanAction& a : plan->actions) {
      if (a.type != ActionType::Place && a.type != ActionType::Push) continue;
      const Object* obj = problem.findObject(a.object);
      if (!obj) continue;
      const Outline o = outlineOf(obj->shape, a.type == ActionType::Place ? a.X_WO : a.X_WO_to);
      extend(o, lo, hi);
      Style s;
      s.stroke = paletteColor(static_cast<std::size_t>(std::max(a.step, 0)));
      s.stroke_width = 1.5 * line;
      s.dash = num(2 * line) + " " + num(2 * line);
      drawOutline(body, o, s);
    }
    body << "  </g>\n";

    // Motions: one polyline per transit or transfer, colored by step, numbered at its start.
    body << "  <g id=\"paths\" fill=\"none\" stroke-linejoin=\"round\" stroke-linecap=\"round\">\n";
    for (std::size_t i = 0; i < plan->actions.size(); ++i) {
      const PlanAction& a = plan->actions[i];
      if (a.type != ActionType::Transit && a.type != ActionType::Transfer) continue;
      const char* color = paletteColor(static_cast<std::size_t>(std::max(a.step, 0)));
      std::vector<Pt> pts;
      for (const Eigen::Vector3d& q : a.path) {
        pts.push_back({q.x(), q.y()});
        lo.x = std::min(lo.x, q.x()), lo.y = std::min(lo.y, q.y()), hi.x = std::max(hi.x, q.x()), hi.y = std::max(hi.y, q.y());
      }
      body << "    <polyline points=\"" << points(pts) << "\" stroke=\"" << color << "\" stroke-width=\""
           << num(a.type == ActionType::Transfer ? 3 * line : 1.5 * line) << "\""
           << (a.type == ActionType::Transit ? " stroke-dasharray=\"" + num(5 * line) + " " + num(3 * line) + "\"" : "")
           << "><title>action " << i << ": " << toString(a.type) << " step " << a.step << "</title></polyline>\n";
      if (!pts.empty()) labels.push_back({{pts.front().x + font * 0.3, pts.front().y + font * 0.3}, std::to_string(a.step), color, true});
    }
    body << "  </g>\n";
  }

  // Robots at their start: footprint and heading.
  body << "  <g id=\"robots\">\n";
  for (const Robot& r : problem.robots) {
    if (r.model->baseType() != geometry::BaseType::Planar || r.q_start.size() < 3) continue;
    const Eigen::Vector3d q = r.q_start.head<3>();
    const Isometry3d X = geometry::poseFromPlanar(q.x(), q.y(), q.z());
    Outline o;
    double radius = 0.1;
    if (const auto& fp = r.model->footprint()) {
      if (fp->isDisk()) {
        o.circle = true;
        o.center = {q.x(), q.y()};
        o.radius = fp->radius_m;
      } else {
        for (const Vector2d& v : fp->polygon_m) o.polygon.push_back(project(X, Vector3d(v.x(), v.y(), 0)));
      }
      radius = fp->circumradius();
    } else {
      o.circle = true;
      o.center = {q.x(), q.y()};
      o.radius = radius;
    }
    extend(o, lo, hi);
    Style s;
    s.fill = "#fff3b0";
    s.stroke = "#7a5c00";
    s.stroke_width = 1.5 * line;
    drawOutline(body, o, s);
    const Pt tip = project(X, Vector3d(radius, 0, 0));
    body << "  <line x1=\"" << num(q.x()) << "\" y1=\"" << num(-q.y()) << "\" x2=\"" << num(tip.x) << "\" y2=\""
         << num(-tip.y) << "\" stroke=\"#7a5c00\" stroke-width=\"" << num(1.5 * line) << "\"/>\n";
    labels.push_back({{q.x(), q.y() - radius - font * 0.9}, r.name, "#7a5c00"});
  }
  body << "  </g>\n";

  // Labels last, over everything. (A stroke halo with paint-order is not drawn the same by
  // every renderer: some paint the stroke over the glyphs.)
  body << "  <g id=\"labels\" font-family=\"sans-serif\" font-size=\"" << num(font)
       << "\" text-anchor=\"middle\" dominant-baseline=\"middle\">\n";
  for (const Label& l : labels)
    body << "    <text x=\"" << num(l.at.x) << "\" y=\"" << num(-l.at.y) << "\" fill=\"" << l.color << "\""
         << (l.bold ? " font-weight=\"bold\"" : "") << ">" << escape(l.text) << "</text>\n";
  body << "  </g>\n";

  const double x0 = lo.x - margin, y0 = -(hi.y + margin);
  const double w = hi.x - lo.x + 2 * margin, h = hi.y - lo.y + 2 * margin;
  constexpr double kPixelsPerMeter = 250.0;
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"" << num(x0) << " " << num(y0) << " " << num(w) << " "
      << num(h) << "\" width=\"" << static_cast<int>(std::lround(w * kPixelsPerMeter)) << "\" height=\""
      << static_cast<int>(std::lround(h * kPixelsPerMeter)) << "\">\n";
  out << "  <title>" << escape(problem.name) << (plan ? " (plan, " + std::to_string(plan->actions.size()) + " actions)" : "")
      << "</title>\n";
  out << body.str();
  out << "</svg>\n";
  return out.str();
}

}  // namespace weave
