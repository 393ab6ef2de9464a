#include <gtest/gtest.h>

#include "support/temp_dir_test.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "weave/problem/problem.h"
#include "weave/problem/problem_scene.h"

namespace weave {
namespace {

namespace fs = std::filesystem;

class LoaderTest : public weave::testing::TempDirTest {
 protected:
  // Loads `text` and returns the error; fails the test if it loads.
  ProblemError loadError(const std::string& text) {
    const std::string path = write("p.yaml", text);
    try {
      loadProblem(path);
    } catch (const ProblemError& e) {
      return e;
    }
    ADD_FAILURE() << "expected a ProblemError";
    return ProblemError({}, "");
  }

};

const char* kWorld = "weave: 1\nworld:\n  floor: {min: [0, 0], max: [4, 4]}\n";

TEST_F(LoaderTest, PoseFormatsAgree) {
  // The same pose, yaw = pi/2 about z at (1, 2, 0.05), written three ways.
  const std::string text = std::string(kWorld) +
                           "objects:\n"
                           "  - {name: a, shape: {box: [0.1, 0.1, 0.1]}, pose: [1, 2, 0.05, 0, 0, 1.5707963267948966]}\n"
                           "  - {name: b, shape: {box: [0.1, 0.1, 0.1]}, pose: [2, 2, 0.05, 0.7071067811865476, 0, 0, 0.7071067811865476]}\n"
                           "  - {name: c, shape: {box: [0.1, 0.1, 0.1]}, pose: {xyz: [3, 2, 0.05], rpy: [0, 0, 1.5707963267948966]}}\n"
                           "  - {name: d, shape: {box: [0.1, 0.1, 0.1]}, pose: {xyz: [1, 3, 0.05], quat: [0.7071067811865476, 0, 0, 0.7071067811865476]}}\n"
                           "  - {name: e, shape: {box: [0.1, 0.1, 0.1]}, pose: [2, 3, 1.5707963267948966]}\n";
  const Problem p = loadProblem(write("p.yaml", text));
  ASSERT_EQ(p.objects.size(), 5u);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ()).toRotationMatrix();
  for (const Object& o : p.objects) {
    EXPECT_TRUE(o.X_WO_initial.linear().isApprox(R, 1e-12)) << o.name;
    // A planar pose [x, y, yaw] puts the object on the floor: half its height up.
    EXPECT_NEAR(o.X_WO_initial.translation().z(), 0.05, 1e-12) << o.name;
  }
  EXPECT_NEAR(p.objects[1].X_WO_initial.translation().x(), 2.0, 1e-12);
}

TEST_F(LoaderTest, RestingHeightOfACylinderAndSphere) {
  const std::string text = std::string(kWorld) +
                           "objects:\n"
                           "  - {name: can, shape: {cylinder: {radius: 0.05, length: 0.3}}, pose: [1, 1, 0.4]}\n"
                           "  - {name: ball, shape: {sphere: {radius: 0.07}}, pose: [2, 1, 0]}\n";
  const Problem p = loadProblem(write("p.yaml", text));
  EXPECT_NEAR(p.objects[0].X_WO_initial.translation().z(), 0.15, 1e-12);
  EXPECT_NEAR(p.objects[1].X_WO_initial.translation().z(), 0.07, 1e-12);
}

TEST_F(LoaderTest, RegionOnAnObstacleTakesItsTopHeight) {
  const std::string text = std::string(kWorld) +
                           "  obstacles:\n"
                           "    - {name: table, shape: {box: [1, 1, 0.7]}, pose: [2, 2, 0.35, 0, 0, 0]}\n"
                           "regions:\n"
                           "  - {name: top, polygon: [[1.6, 1.6], [1.6, 2.4], [2.4, 2.4], [2.4, 1.6]], on: table}\n";
  const Problem p = loadProblem(write("p.yaml", text));
  ASSERT_EQ(p.regions.size(), 1u);
  EXPECT_NEAR(p.regions[0].z_m, 0.7, 1e-12);
  // Given clockwise, stored counter-clockwise.
  EXPECT_GT(geometry::signedArea(p.regions[0].polygon_W_m), 0.0);
  EXPECT_NEAR(geometry::signedArea(p.regions[0].polygon_W_m), 0.64, 1e-12);
}

TEST_F(LoaderTest, ContainerWallsAndInterior) {
  const std::string text = std::string(kWorld) +
                           "containers:\n"
                           "  - {name: bin, pose: [2, 2, 0], size: [0.4, 0.3, 0.2], wall: 0.02}\n"
                           "objects:\n"
                           "  - {name: cube, shape: {box: [0.1, 0.1, 0.1]}, pose: [2, 2, 0.07, 0, 0, 0]}\n";
  const Problem p = loadProblem(write("p.yaml", text));  // a cube inside the bin: no collision
  const Container& c = p.containers[0];
  EXPECT_NEAR(c.innerBottomZ_m(), 0.02, 1e-12);
  const auto inner = c.innerPolygon_W();
  ASSERT_EQ(inner.size(), 4u);
  EXPECT_NEAR(geometry::signedArea(inner), 0.36 * 0.26, 1e-12);
  const ProblemScene ps = buildScene(p);
  const geometry::Aabb b = ps.scene.bodyBounds(ps.container_bodies[0]);
  EXPECT_NEAR(b.min_m.x(), 1.8, 1e-9);
  EXPECT_NEAR(b.max_m.y(), 2.15, 1e-9);
  EXPECT_NEAR(b.max_m.z(), 0.2, 1e-9);
}

TEST_F(LoaderTest, JsonAndYamlGiveTheSameProblem) {
  const Problem y = loadProblem(WEAVE_SOURCE_DIR "/tests/data/valid/minimal.yaml");
  const std::string json = write("p.json",
                                 "{\"weave\": 1, \"world\": {\"floor\": {\"min\": [0, 0], \"max\": [2, 2]},\n"
                                 "  \"obstacles\": [{\"name\": \"wall\", \"shape\": {\"box\": [0.1, 1.0, 0.5]}, \"pose\": [1.0, 1.0, 0.25, 0, 0, 0]}]},\n"
                                 " \"regions\": [{\"name\": \"goal_area\", \"box\": {\"min\": [1.5, 1.5], \"max\": [1.9, 1.9]}}],\n"
                                 " \"objects\": [{\"name\": \"box1\", \"shape\": {\"box\": [0.1, 0.1, 0.1]}, \"pose\": [0.5, 1.5, 0]}],\n"
                                 " \"robots\": [{\"name\": \"bot\", \"footprint\": {\"radius\": 0.15}, \"height\": 0.5, \"start\": [0.3, 0.3, 0]}],\n"
                                 " \"goals\": [{\"object\": \"box1\", \"in\": \"goal_area\"}]}\n");
  const Problem j = loadProblem(json);
  ASSERT_EQ(j.objects.size(), y.objects.size());
  EXPECT_TRUE(j.objects[0].X_WO_initial.isApprox(y.objects[0].X_WO_initial));
  EXPECT_TRUE(j.robots[0].q_start.isApprox(y.robots[0].q_start));
  EXPECT_EQ(j.goals[0].target, y.goals[0].target);
  EXPECT_EQ(j.obstacles.size(), 1u);
}

TEST_F(LoaderTest, PandaStartByJointName) {
  const Problem p = loadProblem(WEAVE_SOURCE_DIR "/examples/panda_table/three_blocks.yaml");
  ASSERT_EQ(p.robots.size(), 1u);
  const Robot& r = p.robots[0];
  EXPECT_EQ(r.kind, RobotKind::Urdf);
  EXPECT_EQ(r.model->numDofs(), 8);
  EXPECT_NEAR(r.q_start[r.model->dofIndex("panda_joint4")], -2.356, 1e-12);
  EXPECT_NEAR(r.q_start[r.model->dofIndex("panda_finger_joint1")], 0.04, 1e-12);
  EXPECT_NEAR(r.model->basePose().translation().z(), 0.7, 1e-12);
  EXPECT_EQ(p.regions[0].z_m, 0.7);
}

TEST_F(LoaderTest, PlanarUrdfRobotStartsWithABasePose) {
  const std::string text = std::string(kWorld) + "robots:\n  - name: husky\n    urdf: " WEAVE_SOURCE_DIR
                           "/examples/robots/husky/husky.urdf\n    base: planar\n    start: {base: [2, 2, 0.5]}\n";
  const Problem p = loadProblem(write("p.yaml", text));
  const Robot& r = p.robots[0];
  EXPECT_EQ(r.model->numDofs(), 7);
  EXPECT_NEAR(r.q_start[0], 2.0, 1e-12);
  EXPECT_NEAR(r.q_start[2], 0.5, 1e-12);
}

TEST_F(LoaderTest, ErrorsNameLineAndColumn) {
  // Line 4, column 46 is the value of radius.
  ProblemError e = loadError(std::string(kWorld) + "robots:\n  - {name: r, footprint: {radius: -1}, start: [1, 1, 0]}\n");
  EXPECT_EQ(e.where().line, 5);
  EXPECT_EQ(e.where().column, 35);
  EXPECT_NE(e.message().find("radius must be positive"), std::string::npos) << e.what();
  EXPECT_EQ(std::string(e.what()).rfind(e.where().file + ":5:35: ", 0), 0u) << e.what();
}

TEST_F(LoaderTest, UnknownRobotInGoal) {
  ProblemError e = loadError(std::string(kWorld) + "goals:\n  - {robot: ghost, at: [1, 1, 0]}\n");
  EXPECT_EQ(e.where().line, 5);
  EXPECT_NE(e.message().find("unknown robot 'ghost'"), std::string::npos);
}

TEST_F(LoaderTest, RobotGoalOutsideTheFloor) {
  ProblemError e = loadError(std::string(kWorld) +
                             "robots:\n  - {name: r, footprint: {radius: 0.1}, start: [1, 1, 0]}\n"
                             "goals:\n  - {robot: r, at: [5, 1, 0]}\n");
  EXPECT_NE(e.message().find("outside the floor"), std::string::npos) << e.what();
}

TEST_F(LoaderTest, TouchingIsNotACollision) {
  // A block resting exactly on a table top, and a block touching a wall side.
  const std::string text = std::string(kWorld) +
                           "  obstacles:\n"
                           "    - {name: table, shape: {box: [1, 1, 0.7]}, pose: [2, 2, 0.35, 0, 0, 0]}\n"
                           "objects:\n"
                           "  - {name: block, shape: {box: [0.1, 0.1, 0.1]}, pose: [2, 2, 0.75, 0, 0, 0]}\n"
                           "  - {name: side, shape: {box: [0.1, 0.1, 0.1]}, pose: [2.55, 2, 0.05, 0, 0, 0]}\n";
  EXPECT_NO_THROW(loadProblem(write("p.yaml", text)));
}

TEST_F(LoaderTest, PenetrationBeyondToleranceIsACollision) {
  // 2 mm into the table top: deeper than the 1 mm contact tolerance.
  const std::string text = std::string(kWorld) +
                           "  obstacles:\n"
                           "    - {name: table, shape: {box: [1, 1, 0.7]}, pose: [2, 2, 0.35, 0, 0, 0]}\n"
                           "objects:\n"
                           "  - {name: block, shape: {box: [0.1, 0.1, 0.1]}, pose: [2, 2, 0.748, 0, 0, 0]}\n";
  ProblemError e = loadError(text);
  EXPECT_EQ(e.where().line, 7);
  EXPECT_NE(e.message().find("starts in collision"), std::string::npos) << e.what();
}

TEST_F(LoaderTest, RobotSelfCollisionAtStart) {
  // Elbow folded back onto the base: panda_joint2 = 1.8 and joint4 = -3.0 put link 5-7 into 0-1.
  const std::string text = std::string(kWorld) + "robots:\n  - name: arm\n    urdf: " WEAVE_SOURCE_DIR
                           "/examples/robots/franka_panda/panda.urdf\n    base_pose: [2, 2, 0, 0, 0, 0]\n"
                           "    start: {panda_joint2: 1.8, panda_joint4: -3.0}\n";
  ProblemError e = loadError(text);
  EXPECT_NE(e.message().find("starts in collision"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("arm/"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace weave
