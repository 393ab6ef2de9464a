// Shapes: bounds, descriptions, polygon triangulation, mesh loading. Expected values by hand.
#include "weave/geometry/shape.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "weave/geometry/pose.h"

namespace weave::geometry {
namespace {

namespace fs = std::filesystem;

void expectVec(const Vector3d& actual, const Vector3d& expected, double tol = 1e-9) {
  EXPECT_NEAR(actual.x(), expected.x(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.y(), expected.y(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.z(), expected.z(), tol) << "actual " << actual.transpose();
}

double triangleArea(const std::vector<Vector2d>& p, const std::array<int, 3>& t) {
  return signedArea({p[t[0]], p[t[1]], p[t[2]]});
}

// --- bounds ---------------------------------------------------------------------------------

TEST(ShapeBounds, AxisAlignedBox) {
  // Box 0.4 x 0.2 x 0.1 at (1, 2, 3): center +- half sizes (0.2, 0.1, 0.05).
  const Aabb b = boundsOf(Box{{0.4, 0.2, 0.1}}, poseFromXyzRpy({1, 2, 3}, {0, 0, 0}));
  expectVec(b.min_m, {0.8, 1.9, 2.95});
  expectVec(b.max_m, {1.2, 2.1, 3.05});
}

TEST(ShapeBounds, CubeRotated45DegreesAboutZ) {
  // Cube a = 0.2 turned 45 deg about z: its diagonal lies on x, half-width = a*sqrt(2)/2
  // = 0.2 * 0.7071068 = 0.1414214 in x and y; z keeps a/2 = 0.1.
  const double a = 0.2;
  const Aabb b = boundsOf(Box{{a, a, a}}, poseFromXyzRpy({0, 0, 1}, {0, 0, M_PI / 4}));
  const double h = a * std::sqrt(2.0) / 2.0;
  expectVec(b.min_m, {-h, -h, 0.9});
  expectVec(b.max_m, {h, h, 1.1});
}

TEST(ShapeBounds, RectangularBoxRotated45DegreesAboutZ) {
  // Box 2 x 1 x 0.5 turned 45 deg about z: half extent in x and y
  // = (2/2) cos45 + (1/2) sin45 = 1.5 * 0.7071068 = 1.0606602; z: 0.25.
  const Aabb b = boundsOf(Box{{2, 1, 0.5}}, poseFromXyzRpy({0, 0, 0}, {0, 0, M_PI / 4}));
  const double h = 1.5 * std::sqrt(0.5);
  expectVec(b.min_m, {-h, -h, -0.25});
  expectVec(b.max_m, {h, h, 0.25});
}

TEST(ShapeBounds, CylinderLyingAlongX) {
  // r = 0.1, length 1, pitched 90 deg about y: axis R z = (1, 0, 0).
  // x: |1| * 0.5 + 0.1 * sqrt(1 - 1) = 0.5;  y, z: 0 + 0.1 * sqrt(1 - 0) = 0.1.
  const Aabb b = boundsOf(Cylinder{0.1, 1.0}, poseFromXyzRpy({0, 0, 0}, {0, M_PI / 2, 0}));
  expectVec(b.min_m, {-0.5, -0.1, -0.1});
  expectVec(b.max_m, {0.5, 0.1, 0.1});
}

TEST(ShapeBounds, CylinderTilted45DegreesAboutX) {
  // r = 0.1, length 1, rolled 45 deg about x: axis R z = (0, -sin45, cos45) = (0, -.7071, .7071).
  // x: 0 * 0.5 + 0.1 * sqrt(1 - 0)   = 0.1
  // y: 0.7071 * 0.5 + 0.1 * sqrt(1 - 0.5) = 0.3535534 + 0.0707107 = 0.4242641
  // z: same as y = 0.4242641;   center (1, 0, 2).
  const Aabb b = boundsOf(Cylinder{0.1, 1.0}, poseFromXyzRpy({1, 0, 2}, {M_PI / 4, 0, 0}));
  const double hy = 0.5 * std::sqrt(0.5) + 0.1 * std::sqrt(0.5);  // = 0.4242641
  expectVec(b.min_m, {0.9, -hy, 2 - hy});
  expectVec(b.max_m, {1.1, hy, 2 + hy});

  // Cross-check against points sampled on the two rim circles (the extreme points).
  const Isometry3d X = poseFromXyzRpy({1, 0, 2}, {M_PI / 4, 0, 0});
  Aabb sampled;
  for (int k = 0; k < 36000; ++k) {
    const double t = 2 * M_PI * k / 36000;
    for (double z : {-0.5, 0.5})
      sampled.extend(X * Vector3d(0.1 * std::cos(t), 0.1 * std::sin(t), z));
  }
  expectVec(b.min_m, sampled.min_m, 1e-6);
  expectVec(b.max_m, sampled.max_m, 1e-6);
}

TEST(ShapeBounds, Sphere) {
  // Center (1, -1, 2), r 0.5: center +- 0.5 whatever the rotation.
  const Aabb b = boundsOf(Sphere{0.5}, poseFromXyzRpy({1, -1, 2}, {0.3, 0.2, 0.1}));
  expectVec(b.min_m, {0.5, -1.5, 1.5});
  expectVec(b.max_m, {1.5, -0.5, 2.5});
}

TEST(ShapeBounds, PrismRotated90DegreesAboutZ) {
  // Triangle (0,0), (1,0), (0,2), height 0.4, yaw 90 deg: (x, y) -> (-y, x) gives
  // (0,0), (0,1), (-2,0); z in 1 +- 0.2.
  const Prism p{{{0, 0}, {1, 0}, {0, 2}}, 0.4};
  const Aabb b = boundsOf(p, poseFromXyzRpy({0, 0, 1}, {0, 0, M_PI / 2}));
  expectVec(b.min_m, {-2, 0, 0.8});
  expectVec(b.max_m, {0, 1, 1.2});
}

TEST(ShapeBounds, BodyOfSeveralGeometries) {
  // Spheres r 0.1 at x = -1 and x = +1 in B, B at (0, 0, 1): x in [-1.1, 1.1], y in +-0.1,
  // z in 1 +- 0.1.
  const std::vector<Geometry> gs{{Sphere{0.1}, poseFromXyzRpy({-1, 0, 0}, {0, 0, 0})},
                                 {Sphere{0.1}, poseFromXyzRpy({1, 0, 0}, {0, 0, 0})}};
  const Aabb b = boundsOf(gs, poseFromXyzRpy({0, 0, 1}, {0, 0, 0}));
  expectVec(b.min_m, {-1.1, -0.1, 0.9});
  expectVec(b.max_m, {1.1, 0.1, 1.1});
  EXPECT_TRUE(boundsOf(std::vector<Geometry>{}, Isometry3d::Identity()).empty());
}

TEST(ShapeDescribe, Texts) {
  EXPECT_EQ(describe(Box{{0.1, 0.2, 0.3}}), "box 0.1 x 0.2 x 0.3");
  EXPECT_EQ(describe(Sphere{0.05}), "sphere radius 0.05");
  EXPECT_EQ(describe(Cylinder{0.05, 0.2}), "cylinder radius 0.05 length 0.2");
  EXPECT_EQ(describe(Prism{{{0, 0}, {1, 0}, {0, 1}}, 0.5}), "prism 3-gon height 0.5");
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices_m = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh->triangles = {{0, 1, 2}};
  EXPECT_EQ(describe(Mesh{mesh, "/data/meshes/table.obj"}), "mesh table.obj (1 triangles)");
}

// --- polygons -------------------------------------------------------------------------------

TEST(ShapePolygon, SignedArea) {
  // Unit square: +1 counter-clockwise, -1 clockwise.
  EXPECT_DOUBLE_EQ(signedArea({{0, 0}, {1, 0}, {1, 1}, {0, 1}}), 1.0);
  EXPECT_DOUBLE_EQ(signedArea({{0, 0}, {0, 1}, {1, 1}, {1, 0}}), -1.0);
}

TEST(ShapePolygon, ConvexSquare) {
  const std::vector<Vector2d> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const auto tris = triangulatePolygon(square);
  ASSERT_EQ(tris.size(), 2u);  // n - 2
  double area = 0;
  for (const auto& t : tris) {
    EXPECT_GT(triangleArea(square, t), 0.0);  // same (CCW) orientation as the input
    area += triangleArea(square, t);
  }
  EXPECT_NEAR(area, 1.0, 1e-12);
}

// L shape: the 2 x 2 square minus its [1,2] x [1,2] corner; area 2*1 + 1*1 = 3.
const std::vector<Vector2d> kL{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};

TEST(ShapePolygon, ConcaveLShape) {
  const auto tris = triangulatePolygon(kL);
  ASSERT_EQ(tris.size(), 4u);  // 6 - 2
  double area = 0;
  for (const auto& t : tris) {
    const double a = triangleArea(kL, t);
    EXPECT_GT(a, 0.0);
    area += a;
    // No triangle covers the notch: its centroid is outside (1,2) x (1,2).
    const Vector2d c = (kL[t[0]] + kL[t[1]] + kL[t[2]]) / 3.0;
    EXPECT_FALSE(c.x() > 1 && c.y() > 1) << "centroid " << c.transpose();
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
}

TEST(ShapePolygon, ClockwiseInput) {
  const std::vector<Vector2d> cw(kL.rbegin(), kL.rend());
  EXPECT_NEAR(signedArea(cw), -3.0, 1e-12);
  const auto tris = triangulatePolygon(cw);
  ASSERT_EQ(tris.size(), 4u);
  double area = 0;
  for (const auto& t : tris) {
    EXPECT_LT(triangleArea(cw, t), 0.0);  // triangles keep the clockwise orientation
    area += triangleArea(cw, t);
  }
  EXPECT_NEAR(area, -3.0, 1e-12);
}

TEST(ShapePolygon, CollinearVertexOnAnEdge) {
  // 2 x 1 rectangle with an extra vertex (1, 0) on its bottom edge: area 2.
  const std::vector<Vector2d> p{{0, 0}, {1, 0}, {2, 0}, {2, 1}, {0, 1}};
  double area = 0;
  for (const auto& t : triangulatePolygon(p)) area += triangleArea(p, t);
  EXPECT_NEAR(area, 2.0, 1e-12);
}

TEST(ShapePolygon, DegenerateThrows) {
  EXPECT_THROW(triangulatePolygon({}), GeometryError);
  EXPECT_THROW(triangulatePolygon({{0, 0}, {1, 0}}), GeometryError);
  EXPECT_THROW(triangulatePolygon({{0, 0}, {1, 0}, {2, 0}}), GeometryError);  // collinear
  EXPECT_THROW(triangulatePolygon({{1, 1}, {1, 1}, {1, 1}}), GeometryError);  // one point
  EXPECT_THROW(triangulatePolygon({{0, 0}, {1, 0}, {1, 1e-15}}), GeometryError);
}

TEST(ShapePolygon, SelfIntersectingThrows) {
  // Bow tie: edges (1,0)-(0,1) and (1,1)-(0,0) cross; shoelace area 0.
  EXPECT_THROW(triangulatePolygon({{0, 0}, {1, 0}, {0, 1}, {1, 1}}), GeometryError);
}

// --- mesh loading ---------------------------------------------------------------------------

class MeshLoading : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("weave_mesh_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
  fs::path dir_;
};

// Unit cube centered on the origin: 8 vertices, 6 faces x 2 triangles.
const char* kCubeObj = R"(# unit cube
v -0.5 -0.5 -0.5
v  0.5 -0.5 -0.5
v  0.5  0.5 -0.5
v -0.5  0.5 -0.5
v -0.5 -0.5  0.5
v  0.5 -0.5  0.5
v  0.5  0.5  0.5
v -0.5  0.5  0.5
f 1 3 2
f 1 4 3
f 5 6 7
f 5 7 8
f 1 2 6
f 1 6 5
f 2 3 7
f 2 7 6
f 3 4 8
f 3 8 7
f 4 1 5
f 4 5 8
)";

// Tetrahedron (0,0,0), (1,0,0), (0,1,0), (0,0,1): 4 facets of 3 vertices each, 4 distinct.
const char* kTetraStl = R"(solid tetra
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 1 0
  vertex 1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 0 1
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 1
  vertex 0 1 0
 endloop
endfacet
facet normal 0.57735 0.57735 0.57735
 outer loop
  vertex 1 0 0
  vertex 0 1 0
  vertex 0 0 1
 endloop
endfacet
endsolid tetra
)";

TEST_F(MeshLoading, ObjCube) {
  const std::string path = write("cube.obj", kCubeObj);
  const auto mesh = loadMesh(path);
  EXPECT_EQ(mesh->vertices_m.size(), 8u);
  EXPECT_EQ(mesh->triangles.size(), 12u);
  const Aabb b = boundsOf(Mesh{mesh, path}, Isometry3d::Identity());
  expectVec(b.min_m, {-0.5, -0.5, -0.5});
  expectVec(b.max_m, {0.5, 0.5, 0.5});
}

TEST_F(MeshLoading, ObjCubeScaled) {
  // Scale (2, 1, 0.5) on +-0.5: x in +-1, y in +-0.5, z in +-0.25.
  const std::string path = write("cube.obj", kCubeObj);
  const auto mesh = loadMesh(path, {2, 1, 0.5});
  EXPECT_EQ(mesh->triangles.size(), 12u);
  const Aabb b = boundsOf(Mesh{mesh, path}, Isometry3d::Identity());
  expectVec(b.min_m, {-1, -0.5, -0.25});
  expectVec(b.max_m, {1, 0.5, 0.25});
}

TEST_F(MeshLoading, ObjQuadsAreTriangulated) {
  // Same cube with 6 quads: 12 triangles after aiProcess_Triangulate.
  const std::string path = write("quads.obj", R"(v -0.5 -0.5 -0.5
v 0.5 -0.5 -0.5
v 0.5 0.5 -0.5
v -0.5 0.5 -0.5
v -0.5 -0.5 0.5
v 0.5 -0.5 0.5
v 0.5 0.5 0.5
v -0.5 0.5 0.5
f 1 4 3 2
f 5 6 7 8
f 1 2 6 5
f 2 3 7 6
f 3 4 8 7
f 4 1 5 8
)");
  const auto mesh = loadMesh(path);
  EXPECT_EQ(mesh->vertices_m.size(), 8u);
  EXPECT_EQ(mesh->triangles.size(), 12u);
}

TEST_F(MeshLoading, AsciiStlTetrahedron) {
  const std::string path = write("tetra.stl", kTetraStl);
  const auto mesh = loadMesh(path, Vector3d::Constant(0.1));
  EXPECT_EQ(mesh->vertices_m.size(), 4u);  // the 12 facet corners joined
  EXPECT_EQ(mesh->triangles.size(), 4u);
  // Corners at 0 and 1, times 0.1.
  const Aabb b = boundsOf(Mesh{mesh, path}, Isometry3d::Identity());
  expectVec(b.min_m, {0, 0, 0});
  expectVec(b.max_m, {0.1, 0.1, 0.1});
}

TEST_F(MeshLoading, CachedPerPathAndScale) {
  const std::string path = write("cube.obj", kCubeObj);
  const auto a = loadMesh(path);
  EXPECT_EQ(loadMesh(path), a);
  EXPECT_EQ(loadMesh((dir_ / "." / "cube.obj").string()), a);  // same absolute path
  EXPECT_NE(loadMesh(path, {2, 2, 2}), a);
}

TEST_F(MeshLoading, MissingFileThrowsWithPath) {
  const std::string path = (dir_ / "no_such_mesh.obj").string();
  try {
    loadMesh(path);
    FAIL() << "no exception";
  } catch (const GeometryError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST_F(MeshLoading, GarbageFileThrowsWithPath) {
  for (const char* name : {"garbage.stl", "garbage.obj", "garbage.xyz123"}) {
    const std::string path = write(name, std::string("\x01\x02 this is not a mesh \xff\xfe\n"));
    try {
      loadMesh(path);
      FAIL() << name << ": no exception";
    } catch (const GeometryError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

TEST(MeshLoadingPanda, Link0Collision) {
  const std::string path =
      std::string(WEAVE_SOURCE_DIR) + "/examples/robots/franka_panda/meshes/collision/link0.obj";
  const auto mesh = loadMesh(path);
  EXPECT_GT(mesh->triangles.size(), 10u);
  const Aabb b = boundsOf(Mesh{mesh, path}, Isometry3d::Identity());
  ASSERT_FALSE(b.empty());
  const Vector3d size = b.max_m - b.min_m;
  EXPECT_GT(size.minCoeff(), 0.01);  // a real 3-d body, not a flat or empty one
  EXPECT_LT(size.maxCoeff(), 0.5);   // the Panda base is about 0.25 x 0.2 x 0.14 m
  EXPECT_LT(b.max_m.cwiseAbs().maxCoeff(), 0.5);
  EXPECT_LT(b.min_m.cwiseAbs().maxCoeff(), 0.5);
}

}  // namespace
}  // namespace weave::geometry
