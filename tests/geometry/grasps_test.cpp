#include "weave/geometry/grasps.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "weave/geometry/collision_scene.h"
#include "weave/geometry/inverse_kinematics.h"
#include "weave/geometry/robot_model.h"

namespace weave::geometry {
namespace {

const std::string kPandaUrdf = WEAVE_SOURCE_DIR "/examples/robots/franka_panda/panda.urdf";

void expectVectorNear(const Vector3d& expected, const Vector3d& actual, const std::string& what) {
  EXPECT_LT((expected - actual).norm(), 1e-9)
      << what << ": " << actual.transpose() << ", expected " << expected.transpose();
}

void expectRotation(const Isometry3d& X, const std::string& what) {
  EXPECT_LT((X.linear().transpose() * X.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-9)
      << what;
  EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-9) << what;
}

const Grasp* find(const std::vector<Grasp>& grasps, const std::string& name) {
  for (const Grasp& g : grasps)
    if (g.name == name) return &g;
  return nullptr;
}

// The points where the closing fingers meet the object: TCP +- width/2 along y_G.
bool onBoxSurface(const Vector3d& p, const Vector3d& size) {
  const Vector3d d = (p.cwiseAbs() - 0.5 * size);
  return d.maxCoeff() < 1e-9 && d.maxCoeff() > -1e-9;
}

TEST(Grasps, CubeHasFourTopAndFourSideGrasps) {
  const Vector3d size(0.05, 0.05, 0.05);
  const GeneratedGrasps g = generateGrasps(Box{size}, GraspOptions{}, pandaGripper());
  EXPECT_EQ(g.grasps.size(), 8u);
  EXPECT_TRUE(g.rejected.empty());

  const Grasp* top = find(g.grasps, "top_0");
  ASSERT_NE(top, nullptr);
  // 2 cm below the top face (0.025), the hand pointing down, closing along x_O.
  expectVectorNear({0, 0, 0.005}, top->X_OG.translation(), "top_0 TCP");
  expectVectorNear({0, 0, -1}, top->X_OG.linear().col(2), "top_0 approach axis");
  expectVectorNear({1, 0, 0}, top->X_OG.linear().col(1), "top_0 closing axis");
  expectVectorNear({0, 0, -1}, top->approach_O, "top_0 approach");
  expectVectorNear({0, 0, 1}, top->retreat_O, "top_0 retreat");
  EXPECT_DOUBLE_EQ(top->width_m, 0.05);
  EXPECT_DOUBLE_EQ(top->approach_distance_m, 0.1);
  EXPECT_FALSE(top->free_axis_G.has_value());
  expectVectorNear({0, 0, 0.105}, preGraspPose(*top).translation(), "top_0 pre-grasp");
  const Grasp* top1 = find(g.grasps, "top_1");
  ASSERT_NE(top1, nullptr);
  expectVectorNear({0, 1, 0}, top1->X_OG.linear().col(1), "top_1 closing axis");

  const Grasp* side = find(g.grasps, "side_0");
  ASSERT_NE(side, nullptr);
  // From +x: 2 cm inside the +x face at mid-height, moving along -x, fingers across y.
  expectVectorNear({0.005, 0, 0}, side->X_OG.translation(), "side_0 TCP");
  expectVectorNear({-1, 0, 0}, side->approach_O, "side_0 approach");
  expectVectorNear({0, 1, 0}, side->X_OG.linear().col(1), "side_0 closing axis");
  expectVectorNear({0, 0, 1}, side->X_OG.linear().col(0), "side_0 x_G is up");
  const Grasp* side3 = find(g.grasps, "side_3");
  ASSERT_NE(side3, nullptr);
  expectVectorNear({0, 0.005, 0}, side3->X_OG.translation() * -1.0, "side_3 TCP (from -y)");
  expectVectorNear({0, 1, 0}, side3->approach_O, "side_3 approach");

  for (const Grasp& grasp : g.grasps) {
    expectRotation(grasp.X_OG, grasp.name);
    const Vector3d tcp = grasp.X_OG.translation(), y = grasp.X_OG.linear().col(1);
    EXPECT_TRUE(onBoxSurface(tcp + 0.5 * grasp.width_m * y, size)) << grasp.name;
    EXPECT_TRUE(onBoxSurface(tcp - 0.5 * grasp.width_m * y, size)) << grasp.name;
  }
}

TEST(Grasps, WidthsBeyondTheOpeningAreRejected) {
  // 6 cm along x, 10 cm along y: only grasps closing along x fit the 8 cm opening.
  const GeneratedGrasps g = generateGrasps(Box{{0.06, 0.10, 0.05}}, GraspOptions{}, pandaGripper());
  std::vector<std::string> kept;
  for (const Grasp& grasp : g.grasps) {
    kept.push_back(grasp.name);
    EXPECT_DOUBLE_EQ(grasp.width_m, 0.06) << grasp.name;
  }
  EXPECT_EQ(kept, (std::vector<std::string>{"top_0", "top_2", "side_1", "side_3"}));
  ASSERT_EQ(g.rejected.size(), 4u);
  EXPECT_NE(g.rejected[0].find("top_1: needs an opening of 0.1 m"), std::string::npos)
      << g.rejected[0];
  EXPECT_NE(g.rejected[0].find("at most 0.08 m"), std::string::npos) << g.rejected[0];

  // Exactly the opening is accepted; a millimeter more is not.
  EXPECT_EQ(generateGrasps(Box{{0.08, 0.08, 0.05}}, GraspOptions{}, pandaGripper()).grasps.size(),
            8u);
  EXPECT_EQ(generateGrasps(Box{{0.081, 0.081, 0.05}}, GraspOptions{}, pandaGripper()).grasps.size(),
            0u);
}

TEST(Grasps, FlatObjectsHaveNoSideGrasps) {
  // 1 cm high: a 2.1 cm wide finger would reach below its bottom.
  const GeneratedGrasps g = generateGrasps(Box{{0.05, 0.05, 0.01}}, GraspOptions{}, pandaGripper());
  EXPECT_EQ(g.grasps.size(), 4u);
  ASSERT_EQ(g.rejected.size(), 4u);
  EXPECT_NE(g.rejected[0].find("less than the finger width"), std::string::npos) << g.rejected[0];
  const Grasp* top = find(g.grasps, "top_0");
  ASSERT_NE(top, nullptr);
  expectVectorNear({0, 0, 0}, top->X_OG.translation(), "TCP at half the height when thin");

  GraspOptions only_top;
  only_top.side = false;
  only_top.top_count = 2;
  EXPECT_EQ(generateGrasps(Box{{0.05, 0.05, 0.05}}, only_top, pandaGripper()).grasps.size(), 2u);
}

TEST(Grasps, CylinderGraspsAreFreeAboutItsAxis) {
  GraspOptions options;
  options.top_count = 3;
  options.side_count = 6;
  const Cylinder can{0.03, 0.12};
  const GeneratedGrasps g = generateGrasps(can, options, pandaGripper());
  ASSERT_EQ(g.grasps.size(), 9u);
  for (const Grasp& grasp : g.grasps) {
    expectRotation(grasp.X_OG, grasp.name);
    EXPECT_NEAR(grasp.width_m, 0.06, 1e-12) << grasp.name;
    ASSERT_TRUE(grasp.free_axis_G.has_value()) << grasp.name;
    // The free axis is the cylinder's axis, through the TCP.
    expectVectorNear({0, 0, 1}, (grasp.X_OG.linear() * *grasp.free_axis_G).cwiseAbs(),
                     grasp.name + " free axis");
    EXPECT_NEAR(grasp.X_OG.translation().head<2>().norm(), 0.0, 1e-12) << grasp.name;
  }
  const Grasp* top = find(g.grasps, "top_1");
  ASSERT_NE(top, nullptr);
  expectVectorNear({0, 0, 0.04}, top->X_OG.translation(), "top TCP");
  expectVectorNear({std::cos(2 * M_PI / 3), std::sin(2 * M_PI / 3), 0}, top->X_OG.linear().col(1),
                   "top_1 closing axis");
  const Grasp* side = find(g.grasps, "side_2");
  ASSERT_NE(side, nullptr);
  expectVectorNear({-std::cos(2 * M_PI / 3), -std::sin(2 * M_PI / 3), 0}, side->approach_O,
                   "side_2 approach");
  expectVectorNear({0, 0, 0}, side->X_OG.translation(), "side TCP on the axis");

  const GeneratedGrasps wide = generateGrasps(Cylinder{0.05, 0.12}, options, pandaGripper());
  EXPECT_TRUE(wide.grasps.empty());
  EXPECT_EQ(wide.rejected.size(), 9u);
}

TEST(Grasps, OtherShapesAndBadInputThrow) {
  EXPECT_THROW(generateGrasps(Sphere{0.03}, GraspOptions{}, pandaGripper()), GeometryError);
  EXPECT_THROW(generateGrasps(Box{{0.05, -0.05, 0.05}}, GraspOptions{}, pandaGripper()),
               GeometryError);
  GraspOptions none;
  none.top_count = 0;
  EXPECT_THROW(generateGrasps(Box{{0.05, 0.05, 0.05}}, none, pandaGripper()), GeometryError);
  GripperSpec broken = pandaGripper();
  broken.max_opening_m = 0.0;
  EXPECT_THROW(generateGrasps(Box{{0.05, 0.05, 0.05}}, GraspOptions{}, broken), GeometryError);
}

TEST(Grasps, ExplicitGraspsGetTheirWidthAndAreCheckedByTheCaller) {
  // The problem format's mug example: [0, -0.06, 0, 0, 0, 1.5708] on a 4 cm radius cylinder.
  const Shape mug = Cylinder{0.04, 0.1};
  const Grasp g = explicitGrasp("explicit_0", poseFromXyzRpy({0, -0.06, 0}, {0, 0, 1.5708}), &mug,
                                pandaGripper());
  EXPECT_NEAR(g.width_m, 0.08, 1e-9);
  EXPECT_FALSE(graspProblem(g, pandaGripper()).has_value());
  expectVectorNear({0, 0, 1}, g.approach_O, "approach along z_G");

  const Shape big = Cylinder{0.06, 0.1};
  const Grasp wide = explicitGrasp("explicit_1", Isometry3d::Identity(), &big, pandaGripper());
  const auto why = graspProblem(wide, pandaGripper());
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("needs an opening of 0.12 m"), std::string::npos) << *why;

  const Grasp unknown =
      explicitGrasp("explicit_2", Isometry3d::Identity(), nullptr, pandaGripper());
  EXPECT_EQ(unknown.width_m, 0.0);
  EXPECT_FALSE(graspProblem(unknown, pandaGripper()).has_value());
}

// The stick of ../shared/data/lagriffoul-format (stick_blue.obj): 4 x 4 cm, 20 cm high, its
// origin at the bottom's center; its template: identity rotation, 12 cm up, free about z.
Shape stickMesh() {
  auto mesh = std::make_shared<TriangleMesh>();
  for (double z : {0.0, 0.2})
    for (double y : {-0.02, 0.02})
      for (double x : {-0.02, 0.02}) mesh->vertices_m.emplace_back(x, y, z);
  mesh->triangles = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                     {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  return Mesh{mesh, "stick"};
}

TEST(Grasps, BenchmarkTemplatesAreDiscretizedAboutTheirAxis) {
  const GraspTemplate t{poseFromRowMajor3x4({1.000, 0.000, 0.000, 0.000, 0.000, 1.000, 0.000, 0.000,
                                             0.000, 0.000, 1.000, 0.120}),
                        {0.0, 0.0, 1.0},
                        "side"};
  expectVectorNear({0, 0, 0.12}, t.X_OT.translation(), "template translation");
  const Shape stick = stickMesh();
  const GeneratedGrasps g = graspsFromTemplate(t, 8, &stick, pandaGripper());
  ASSERT_EQ(g.grasps.size(), 8u);
  EXPECT_TRUE(g.rejected.empty());
  for (int k = 0; k < 8; ++k) {
    const Grasp& grasp = g.grasps[k];
    EXPECT_EQ(grasp.name, "template_0_" + std::to_string(k));
    expectRotation(grasp.X_OG, grasp.name);
    expectVectorNear({0, 0, 0.12}, grasp.X_OG.translation(), grasp.name + " TCP on the axis");
    const double a = 2 * M_PI * k / 8;
    // The benchmark's gripper approaches along its x: horizontal, turned by a about z.
    expectVectorNear({std::cos(a), std::sin(a), 0}, grasp.approach_O, grasp.name + " approach");
    expectVectorNear({-std::sin(a), std::cos(a), 0}, grasp.X_OG.linear().col(1),
                     grasp.name + " closing axis");
    // Square section: 4 cm across the faces, 4 sqrt(2) cm across the corners.
    EXPECT_NEAR(grasp.width_m, 0.04 * (std::abs(std::cos(a)) + std::abs(std::sin(a))), 1e-12)
        << grasp.name;
  }
  // The same template on a 10 cm wide box: nothing fits.
  const Shape crate = Box{{0.1, 0.1, 0.3}};
  EXPECT_TRUE(graspsFromTemplate(t, 4, &crate, pandaGripper(), 2).grasps.empty());
  EXPECT_EQ(graspsFromTemplate(t, 4, &crate, pandaGripper(), 2)
                .rejected.front()
                .rfind("template_2_0: needs", 0),
            0u);
  EXPECT_THROW(graspsFromTemplate(t, 0, &stick, pandaGripper()), GeometryError);
}

TEST(Grasps, RowMajorPosesMustBeRotations) {
  const Isometry3d X = poseFromRowMajor3x4(
      {-0.0, -1.0, 0.0, 2.2, 1.0, -0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0});  // table1 of clutter_1.xml
  expectVectorNear({2.2, 0, 0}, X.translation(), "translation");
  expectVectorNear({0, 1, 0}, X.linear().col(0), "x axis");
  EXPECT_THROW(poseFromRowMajor3x4({2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}), GeometryError);
  EXPECT_THROW(poseFromRowMajor3x4({-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}), GeometryError);
  EXPECT_THROW(poseFromRowMajor3x4({NAN, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}), GeometryError);
}

TEST(Grasps, PandaTakesAGeneratedTopGraspWithoutTouchingTheBlock) {
  // The Panda on a table top at z = 0.7, a 5 cm block 0.5 m in front of it.
  const RobotModel panda =
      RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, poseFromXyzRpy({0, 0, 0.7}, {0, 0, 0}));
  CollisionScene scene;
  const RobotId robot = scene.addRobot(panda);
  scene.addBody("table", BodyKind::Static, {{Box{{1.0, 1.2, 0.7}}}},
                poseFromXyzRpy({0.45, 0, 0.35}, {0, 0, 0}));
  scene.allowCollision(scene.findBody("table"), scene.findBody("panda/panda_link0"));
  const Isometry3d X_WO = poseFromXyzRpy({0.5, 0.1, 0.726}, {0, 0, 0.3});
  const BodyId block = scene.addBody("block", BodyKind::Movable, {{Box{{0.05, 0.05, 0.05}}}}, X_WO);

  const GeneratedGrasps g = generateGrasps(Box{{0.05, 0.05, 0.05}}, GraspOptions{}, pandaGripper());
  const Grasp* top = find(g.grasps, "top_0");
  ASSERT_NE(top, nullptr);
  Eigen::VectorXd seed = panda.neutralConfiguration();
  seed[7] = 0.04;  // open
  const ToolFrame tool{panda.linkIndex("panda_grasptarget"), Isometry3d::Identity()};
  const IkResult r = solveIk(panda, tool, X_WO * top->X_OG, seed, IkOptions{},
                             std::chrono::steady_clock::now() + std::chrono::seconds(30),
                             sceneCollisionCheck(scene, robot));
  ASSERT_EQ(r.status, IkStatus::Solved) << r.message;
  scene.setRobotConfiguration(robot, r.q);
  // The open fingers straddle the block: 8 cm apart around 5 cm, nothing touches.
  EXPECT_TRUE(scene.findCollisions(block).empty());
  const double gap = scene.distance(scene.findBody("panda/panda_leftfinger"), block).distance_m;
  EXPECT_GT(gap, 0.0);
  EXPECT_LT(gap, 0.02);  // about (0.08 - 0.05) / 2, the finger pad beside the block
  // Closing to the block's width: the fingers would then be at 0.025 each, touching it.
  Eigen::VectorXd closed = r.q;
  closed[7] = 0.5 * top->width_m - 0.001;
  scene.setRobotConfiguration(robot, closed);
  EXPECT_FALSE(scene.findCollisions(block).empty());
}

}  // namespace
}  // namespace weave::geometry
