// Collision shapes, in the frame of the geometry that holds them.
//
// Every primitive is centered on its frame's origin: a Box spans +-size/2, a Cylinder's axis is z
// and it spans +-length/2, a Prism is a planar polygon (x, y) extruded over z in +-height/2.
// Meshes are loaded once (assimp), scaled at load time, and shared between bodies.
//
//   using namespace weave::geometry;
//   Shape box = Box{{0.1, 0.1, 0.1}};
//   Shape table = Mesh{loadMesh("table.obj")};           // throws GeometryError if unreadable
//   Geometry g{box, poseFromXyzRpy({0, 0, 0.05}, {0, 0, 0})};   // X_BG: in body B
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "weave/geometry/pose.h"

namespace weave::geometry {

// Misuse of the geometry layer or unreadable geometry input (a mesh file that cannot be loaded).
class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TriangleMesh {
  std::vector<Vector3d> vertices_m;
  std::vector<std::array<int, 3>> triangles;
};

struct Box {
  Vector3d size_m;  // full extents along x, y, z
};
struct Cylinder {
  double radius_m;
  double length_m;  // along z
};
struct Sphere {
  double radius_m;
};
struct Mesh {
  std::shared_ptr<const TriangleMesh> mesh;
  std::string source;  // file it came from, for messages
};
// A planar polygon (counter-clockwise or clockwise, simple) extruded along z.
struct Prism {
  std::vector<Vector2d> polygon_m;
  double height_m;
};

using Shape = std::variant<Box, Cylinder, Sphere, Mesh, Prism>;

// A shape placed in a body's frame B.
struct Geometry {
  Shape shape;
  Isometry3d X_BG = Isometry3d::Identity();
};

struct Aabb {
  Vector3d min_m = Vector3d::Constant(std::numeric_limits<double>::infinity());
  Vector3d max_m = Vector3d::Constant(-std::numeric_limits<double>::infinity());
  bool empty() const { return (min_m.array() > max_m.array()).any(); }
  void extend(const Vector3d& p) {
    min_m = min_m.cwiseMin(p);
    max_m = max_m.cwiseMax(p);
  }
  void extend(const Aabb& o) {
    if (o.empty()) return;
    extend(o.min_m);
    extend(o.max_m);
  }
};

// Axis-aligned bounds of `shape` posed at X_AG, in frame A.
Aabb boundsOf(const Shape& shape, const Isometry3d& X_AG);
// Axis-aligned bounds of all geometries of a body posed at X_AB.
Aabb boundsOf(const std::vector<Geometry>& geometries, const Isometry3d& X_AB);

// "box 0.1 x 0.2 x 0.3", "mesh table.obj (124 triangles)": for summaries and messages.
std::string describe(const Shape& shape);

// Loads a triangle mesh (OBJ, STL, DAE, anything assimp reads), every sub-mesh merged, vertices
// multiplied by scale. Throws GeometryError naming the file when it cannot be read or is empty.
std::shared_ptr<const TriangleMesh> loadMesh(const std::string& path,
                                             const Vector3d& scale = Vector3d::Ones());

// Triangulates a simple polygon (ear clipping); indices into `polygon`. Throws GeometryError
// when the polygon has fewer than 3 vertices or is degenerate.
std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<Vector2d>& polygon);

// Signed area (positive when counter-clockwise).
double signedArea(const std::vector<Vector2d>& polygon);

}  // namespace weave::geometry
