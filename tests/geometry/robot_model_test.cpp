#include "weave/geometry/robot_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

namespace weave::geometry {
namespace {

const std::string kPandaUrdf = WEAVE_SOURCE_DIR "/examples/robots/franka_panda/panda.urdf";
const std::string kPandaDir = WEAVE_SOURCE_DIR "/examples/robots/franka_panda";
const std::string kHuskyUrdf = WEAVE_SOURCE_DIR "/examples/robots/husky/husky.urdf";
constexpr double kInf = std::numeric_limits<double>::infinity();

RobotModel loadPanda(const Isometry3d& X_WBase = Isometry3d::Identity()) {
  return RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Fixed, X_WBase);
}

Eigen::VectorXd pandaQ(const std::vector<double>& arm, double finger = 0.0) {
  Eigen::VectorXd q(8);
  for (int i = 0; i < 7; ++i) q[i] = arm[i];
  q[7] = finger;
  return q;
}

// Franka's published modified-DH (Craig) parameters, independent of the URDF:
// T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(theta_i) TransZ(d_i). Returns frames 1..7 and the
// flange (TransZ(0.107) after frame 7), all in the base (panda_link0) frame.
std::vector<Isometry3d> pandaDh(const std::vector<double>& q) {
  const double a[7] = {0, 0, 0, 0.0825, -0.0825, 0, 0.088};
  const double d[7] = {0.333, 0, 0.316, 0, 0.384, 0, 0};
  const double alpha[7] = {0, -M_PI / 2, M_PI / 2, M_PI / 2, -M_PI / 2, M_PI / 2, M_PI / 2};
  std::vector<Isometry3d> frames;
  Isometry3d T = Isometry3d::Identity();
  for (int i = 0; i < 7; ++i) {
    T = T * Eigen::AngleAxisd(alpha[i], Vector3d::UnitX()) * Eigen::Translation3d(a[i], 0, 0) *
        Eigen::AngleAxisd(q[i], Vector3d::UnitZ()) * Eigen::Translation3d(0, 0, d[i]);
    frames.push_back(T);
  }
  frames.push_back(T * Eigen::Translation3d(0, 0, 0.107));
  return frames;
}

void expectPoseNear(const Isometry3d& expected, const Isometry3d& actual, double tol,
                    const std::string& what) {
  EXPECT_LT((expected.translation() - actual.translation()).norm(), tol)
      << what << ": position " << actual.translation().transpose() << ", expected "
      << expected.translation().transpose();
  EXPECT_LT((expected.linear() - actual.linear()).norm(), tol) << what << ": rotation\n"
                                                               << actual.linear() << "\nexpected\n"
                                                               << expected.linear();
}

bool isMesh(const Geometry& g) {
  const Mesh* mesh = std::get_if<Mesh>(&g.shape);
  return mesh != nullptr && mesh->mesh != nullptr && !mesh->mesh->vertices_m.empty();
}

bool containsPair(const std::vector<std::pair<int, int>>& pairs, int a, int b) {
  const std::pair<int, int> p{std::min(a, b), std::max(a, b)};
  return std::find(pairs.begin(), pairs.end(), p) != pairs.end();
}

std::string whatOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const GeometryError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no GeometryError thrown";
  return "";
}

std::string writeTempFile(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// A minimal two-link URDF around `joint_xml`, `link_b_xml` inserted into link "b".
std::string twoLinkUrdf(const std::string& joint_xml, const std::string& link_b_xml = "") {
  return "<robot name='two'><link name='a'/><link name='b'>" + link_b_xml + "</link>" + joint_xml +
         "</robot>";
}

TEST(RobotModelPanda, LoadsDofsAndLimits) {
  const RobotModel panda = loadPanda();
  EXPECT_EQ(panda.name(), "panda");
  EXPECT_EQ(panda.baseType(), BaseType::Fixed);
  ASSERT_EQ(panda.numDofs(), 8);
  const std::vector<std::string> expected = {"panda_joint1", "panda_joint2",       "panda_joint3",
                                             "panda_joint4", "panda_joint5",       "panda_joint6",
                                             "panda_joint7", "panda_finger_joint1"};
  EXPECT_EQ(panda.dofNames(), expected);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(panda.dofIndex(expected[i]), i);
  EXPECT_EQ(panda.dofIndex("panda_finger_joint2"), -1);  // mimic
  EXPECT_EQ(panda.dofIndex("panda_joint8"), -1);         // fixed

  const int j4 = panda.dofIndex("panda_joint4"), j6 = panda.dofIndex("panda_joint6");
  EXPECT_DOUBLE_EQ(panda.lowerLimits()[j4], -3.1416);
  EXPECT_DOUBLE_EQ(panda.upperLimits()[j4], 0.0);
  EXPECT_DOUBLE_EQ(panda.lowerLimits()[j6], -0.0873);
  EXPECT_DOUBLE_EQ(panda.upperLimits()[j6], 3.8223);
  EXPECT_DOUBLE_EQ(panda.lowerLimits()[0], -2.9671);
  EXPECT_DOUBLE_EQ(panda.upperLimits()[0], 2.9671);
  EXPECT_DOUBLE_EQ(panda.lowerLimits()[7], 0.0);
  EXPECT_DOUBLE_EQ(panda.upperLimits()[7], 0.04);
  EXPECT_DOUBLE_EQ(panda.velocityLimits()[0], 2.175);
  EXPECT_DOUBLE_EQ(panda.velocityLimits()[4], 2.61);
  EXPECT_DOUBLE_EQ(panda.velocityLimits()[7], 0.2);

  const Joint& joint1 = panda.joints()[panda.links()[panda.linkIndex("panda_link1")].parent_joint];
  EXPECT_EQ(joint1.name, "panda_joint1");
  EXPECT_EQ(joint1.type, JointType::Revolute);
  EXPECT_DOUBLE_EQ(joint1.effort_limit, 87.0);
  EXPECT_TRUE(joint1.axis_J.isApprox(Vector3d::UnitZ()));
}

TEST(RobotModelPanda, LinksAreTopologicallySorted) {
  const RobotModel panda = loadPanda();
  ASSERT_EQ(panda.links().size(), 13u);  // link0..8, hand, 2 fingers, grasp target
  ASSERT_EQ(panda.joints().size(), 12u);
  EXPECT_EQ(panda.links()[0].name, "panda_link0");
  EXPECT_EQ(panda.links()[0].parent_joint, -1);
  for (std::size_t i = 1; i < panda.links().size(); ++i) {
    const Link& link = panda.links()[i];
    ASSERT_GE(link.parent_joint, 0) << link.name;
    const Joint& joint = panda.joints()[link.parent_joint];
    EXPECT_EQ(joint.child_link, static_cast<int>(i));
    EXPECT_LT(joint.parent_link, static_cast<int>(i)) << link.name;
  }
  EXPECT_EQ(panda.linkIndex("no_such_link"), -1);
}

TEST(RobotModelPanda, HasMeshCollisionGeometry) {
  const RobotModel panda = loadPanda();
  for (const std::string name :
       {"panda_link0", "panda_link1", "panda_link2", "panda_link3", "panda_link4", "panda_link5",
        "panda_link6", "panda_link7", "panda_hand", "panda_leftfinger", "panda_rightfinger"}) {
    const int i = panda.linkIndex(name);
    ASSERT_GE(i, 0) << name;
    ASSERT_EQ(panda.links()[i].collision.size(), 1u) << name;
    EXPECT_TRUE(isMesh(panda.links()[i].collision[0])) << name;
  }
  const Mesh& link3 =
      std::get<Mesh>(panda.links()[panda.linkIndex("panda_link3")].collision[0].shape);
  EXPECT_EQ(std::filesystem::path(link3.source),
            std::filesystem::path(kPandaDir + "/meshes/collision/link3.obj").lexically_normal());
  EXPECT_TRUE(panda.links()[panda.linkIndex("panda_link8")].collision.empty());
  EXPECT_TRUE(panda.links()[panda.linkIndex("panda_grasptarget")].collision.empty());

  // The right finger's collision origin rotates the finger mesh by pi about z.
  const Geometry& right = panda.links()[panda.linkIndex("panda_rightfinger")].collision[0];
  EXPECT_TRUE(right.X_BG.linear().isApprox(
      Eigen::AngleAxisd(M_PI, Vector3d::UnitZ()).toRotationMatrix(), 1e-9));
}

TEST(RobotModelPanda, ForwardKinematicsMatchesFrankaDh) {
  const RobotModel panda = loadPanda();
  const std::vector<std::vector<double>> configurations = {
      {0, 0, 0, 0, 0, 0, 0},
      {0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4},  // "ready"
      {0.5, 0.3, -0.4, -1.2, 0.8, 1.5, -0.7},
      {-2.5, 1.7, 2.8, -3.0, -2.9, 3.7, 2.9},
      {1.2, -1.5, -2.0, -0.1, 2.2, 0.0, -1.9},
      {-0.3, 0.9, 1.1, -2.4, -1.0, 2.5, 0.6},
  };
  for (const auto& arm : configurations) {
    std::ostringstream q_text;
    q_text << pandaQ(arm).transpose();
    SCOPED_TRACE("q = " + q_text.str());
    ASSERT_TRUE(panda.withinLimits(pandaQ(arm)));
    const std::vector<Isometry3d> X_WL = panda.forwardKinematics(pandaQ(arm));
    ASSERT_EQ(X_WL.size(), panda.links().size());
    const std::vector<Isometry3d> dh = pandaDh(arm);
    for (int i = 1; i <= 8; ++i) {
      const std::string link = "panda_link" + std::to_string(i);
      expectPoseNear(dh[i - 1], X_WL[panda.linkIndex(link)], 1e-6, link);
    }
    expectPoseNear(Isometry3d::Identity(), X_WL[panda.linkIndex("panda_link0")], 1e-12,
                   "panda_link0");
  }
}

TEST(RobotModelPanda, FlangeAtHandWorkedPositions) {
  const RobotModel panda = loadPanda();
  const int flange = panda.linkIndex("panda_link8");

  // q = 0: the arm is straight up, link7's z points down: z = 0.333 + 0.316 + 0.384 - 0.107.
  const Isometry3d X_W8_zero = panda.forwardKinematics(Eigen::VectorXd::Zero(8))[flange];
  EXPECT_LT((X_W8_zero.translation() - Vector3d(0.088, 0.0, 0.926)).norm(), 1e-9);
  EXPECT_LT((X_W8_zero.linear() * Vector3d::UnitZ() - Vector3d(0, 0, -1)).norm(), 1e-9);

  // The "ready" pose: the values below were computed once from the DH table (outside weave).
  const std::vector<double> ready = {0, -M_PI / 4, 0, -3 * M_PI / 4, 0, M_PI / 2, M_PI / 4};
  const Vector3d expected_ready(0.3068905666, 0.0, 0.5902820523);
  EXPECT_LT((pandaDh(ready)[7].translation() - expected_ready).norm(), 1e-9);
  const Isometry3d X_W8_ready = panda.forwardKinematics(pandaQ(ready))[flange];
  EXPECT_LT((X_W8_ready.translation() - expected_ready).norm(), 1e-9);
  Eigen::Matrix3d R_ready;
  R_ready << M_SQRT1_2, -M_SQRT1_2, 0,  //
      -M_SQRT1_2, -M_SQRT1_2, 0,        //
      0, 0, -1;
  EXPECT_LT((X_W8_ready.linear() - R_ready).norm(), 1e-9);
}

TEST(RobotModelPanda, HandIsRotatedMinusQuarterTurnFromFlange) {
  const RobotModel panda = loadPanda();
  const auto X_WL = panda.forwardKinematics(pandaQ({0.4, -0.2, 0.3, -1.9, 0.1, 1.6, 0.5}));
  const Isometry3d X_8H =
      X_WL[panda.linkIndex("panda_link8")].inverse() * X_WL[panda.linkIndex("panda_hand")];
  EXPECT_LT(X_8H.translation().norm(), 1e-12);
  EXPECT_LT(
      (X_8H.linear() - Eigen::AngleAxisd(-M_PI / 4, Vector3d::UnitZ()).toRotationMatrix()).norm(),
      1e-9);
  const Isometry3d X_HT =
      X_WL[panda.linkIndex("panda_hand")].inverse() * X_WL[panda.linkIndex("panda_grasptarget")];
  EXPECT_LT((X_HT.translation() - Vector3d(0, 0, 0.105)).norm(), 1e-12);
}

TEST(RobotModelPanda, MimicFingerMovesOpposite) {
  const RobotModel panda = loadPanda();
  const int left = panda.linkIndex("panda_leftfinger");
  const int right = panda.linkIndex("panda_rightfinger");
  const Joint& joint2 = panda.joints()[panda.links()[right].parent_joint];
  EXPECT_EQ(joint2.name, "panda_finger_joint2");
  EXPECT_EQ(joint2.dof, -1);
  EXPECT_EQ(joint2.mimic_dof, panda.dofIndex("panda_finger_joint1"));
  EXPECT_DOUBLE_EQ(joint2.mimic_multiplier, 1.0);
  EXPECT_DOUBLE_EQ(joint2.mimic_offset, 0.0);
  EXPECT_TRUE(joint2.axis_J.isApprox(-Vector3d::UnitY()));

  const auto X_WL = panda.forwardKinematics(pandaQ({0.3, 0.2, -0.1, -2.0, 0.4, 1.8, -0.6}, 0.03));
  const Isometry3d X_WH = X_WL[panda.linkIndex("panda_hand")];
  EXPECT_LT(((X_WH.inverse() * X_WL[left]).translation() - Vector3d(0, 0.03, 0.0584)).norm(),
            1e-12);
  EXPECT_LT(((X_WH.inverse() * X_WL[right]).translation() - Vector3d(0, -0.03, 0.0584)).norm(),
            1e-12);
}

TEST(RobotModelUrdf, MimicMultiplierOffsetAndChains) {
  const std::string urdf = R"(
    <robot name="mimics">
      <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
      <joint name="drive" type="prismatic"><parent link="a"/><child link="b"/>
        <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="follow" type="prismatic"><parent link="a"/><child link="c"/>
        <axis xyz="1 0 0"/><limit lower="-5" upper="5" effort="1" velocity="1"/>
        <mimic joint="drive" multiplier="2" offset="0.5"/></joint>
      <joint name="follow2" type="prismatic"><parent link="a"/><child link="d"/>
        <axis xyz="1 0 0"/><limit lower="-9" upper="9" effort="1" velocity="1"/>
        <mimic joint="follow" multiplier="-3" offset="0.25"/></joint>
    </robot>)";
  const RobotModel robot =
      RobotModel::fromUrdfString(urdf, "", BaseType::Fixed, Isometry3d::Identity());
  ASSERT_EQ(robot.numDofs(), 1);
  const auto X_WL = robot.forwardKinematics(Eigen::VectorXd::Constant(1, 0.2));
  EXPECT_NEAR(X_WL[robot.linkIndex("b")].translation().x(), 0.2, 1e-12);
  EXPECT_NEAR(X_WL[robot.linkIndex("c")].translation().x(), 2 * 0.2 + 0.5, 1e-12);
  EXPECT_NEAR(X_WL[robot.linkIndex("d")].translation().x(), -3 * (2 * 0.2 + 0.5) + 0.25, 1e-12);
}

TEST(RobotModelPanda, FixedBasePoseShiftsAllLinks) {
  const Isometry3d X_WBase = poseFromXyzRpy({1.0, -2.0, 0.5}, {0.1, -0.2, 0.3});
  const RobotModel at_origin = loadPanda();
  const RobotModel moved = loadPanda(X_WBase);
  EXPECT_TRUE(moved.basePose().isApprox(X_WBase));
  const Eigen::VectorXd q = pandaQ({0.2, -0.5, 0.3, -2.0, 0.1, 1.9, 0.4}, 0.01);
  const auto X_WL0 = at_origin.forwardKinematics(q);
  const auto X_WL1 = moved.forwardKinematics(q);
  for (std::size_t i = 0; i < X_WL0.size(); ++i) {
    expectPoseNear(X_WBase * X_WL0[i], X_WL1[i], 1e-12, at_origin.links()[i].name);
  }
}

TEST(RobotModelPanda, PlanarBaseRotatesAndShifts) {
  const Isometry3d X_mount = poseFromXyzRpy({0.0, 0.0, 0.5}, {0.0, 0.0, 0.0});
  const RobotModel mobile = RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Planar, X_mount);
  const RobotModel fixed = loadPanda();
  ASSERT_EQ(mobile.numDofs(), 11);
  EXPECT_EQ(mobile.dofNames()[0], "base_x");
  EXPECT_EQ(mobile.dofNames()[1], "base_y");
  EXPECT_EQ(mobile.dofNames()[2], "base_theta");
  EXPECT_EQ(mobile.dofNames()[3], "panda_joint1");
  EXPECT_EQ(mobile.dofIndex("panda_finger_joint1"), 10);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(mobile.lowerLimits()[k], -kInf);
    EXPECT_EQ(mobile.upperLimits()[k], kInf);
  }
  EXPECT_DOUBLE_EQ(mobile.lowerLimits()[3 + 3], -3.1416);  // joint4 shifted by the base dofs
  const Joint& finger2 =
      mobile.joints()[mobile.links()[mobile.linkIndex("panda_rightfinger")].parent_joint];
  EXPECT_EQ(finger2.mimic_dof, 10);

  const std::vector<double> arm = {0.2, -0.5, 0.3, -2.0, 0.1, 1.9, 0.4};
  Eigen::VectorXd q(11);
  q << 1.0, 2.0, M_PI / 2, pandaQ(arm, 0.02);
  const auto X_WL = mobile.forwardKinematics(q);
  const auto X_BL = fixed.forwardKinematics(pandaQ(arm, 0.02));
  const Isometry3d X_WB = poseFromPlanar(1.0, 2.0, M_PI / 2);
  for (std::size_t i = 0; i < X_WL.size(); ++i) {
    expectPoseNear(X_WB * X_mount * X_BL[i], X_WL[i], 1e-12, mobile.links()[i].name);
  }
  // Hand-worked: the root sits on the mount, its x axis along world y.
  const Isometry3d& X_W0 = X_WL[mobile.linkIndex("panda_link0")];
  EXPECT_LT((X_W0.translation() - Vector3d(1.0, 2.0, 0.5)).norm(), 1e-12);
  EXPECT_LT((X_W0.linear() * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 1e-12);
  // Arm at zero: the flange (0.088, 0, 0.926) in link0 turns to (0, 0.088) in the plane.
  q.tail(8).setZero();
  const Isometry3d X_W8 = mobile.forwardKinematics(q)[mobile.linkIndex("panda_link8")];
  EXPECT_LT((X_W8.translation() - Vector3d(1.0, 2.088, 1.426)).norm(), 1e-9);
}

TEST(RobotModelPanda, NeutralConfigurationAndLimits) {
  const RobotModel panda = loadPanda();
  const Eigen::VectorXd q = panda.neutralConfiguration();
  ASSERT_EQ(q.size(), 8);
  EXPECT_NEAR(q[0], 0.0, 1e-12);
  EXPECT_NEAR(q[3], -1.5708, 1e-12);
  EXPECT_NEAR(q[5], (-0.0873 + 3.8223) / 2, 1e-12);
  EXPECT_NEAR(q[7], 0.02, 1e-12);
  EXPECT_TRUE(panda.withinLimits(q));

  Eigen::VectorXd out = q;
  out[3] = 0.01;  // joint4 upper limit is 0
  EXPECT_FALSE(panda.withinLimits(out));
  EXPECT_TRUE(panda.withinLimits(out, 0.02));
  out[3] = 0.0;
  EXPECT_TRUE(panda.withinLimits(out));
  out[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(panda.withinLimits(out));
  EXPECT_THROW(panda.withinLimits(Eigen::VectorXd::Zero(7)), GeometryError);
}

TEST(RobotModelPanda, WrongConfigurationSizeThrows) {
  const RobotModel panda = loadPanda();
  EXPECT_THROW(panda.forwardKinematics(Eigen::VectorXd::Zero(7)), GeometryError);
  EXPECT_THROW(panda.forwardKinematics(Eigen::VectorXd::Zero(9)), GeometryError);
  EXPECT_NE(whatOf([&] { panda.forwardKinematics(Eigen::VectorXd::Zero(7)); }).find("expected 8"),
            std::string::npos);
}

TEST(RobotModelPanda, DisabledCollisionPairs) {
  const RobotModel panda = loadPanda();
  const auto pairs = panda.disabledCollisionPairs();
  EXPECT_TRUE(std::is_sorted(pairs.begin(), pairs.end()));
  EXPECT_EQ(std::adjacent_find(pairs.begin(), pairs.end()), pairs.end());
  for (const auto& [a, b] : pairs) EXPECT_LT(a, b);

  const auto idx = [&](const std::string& name) { return panda.linkIndex(name); };
  EXPECT_TRUE(containsPair(pairs, idx("panda_link0"), idx("panda_link1")));
  EXPECT_FALSE(containsPair(pairs, idx("panda_link0"), idx("panda_link2")));
  EXPECT_TRUE(containsPair(pairs, idx("panda_link3"), idx("panda_link4")));
  EXPECT_FALSE(containsPair(pairs, idx("panda_link3"), idx("panda_link5")));
  // link7 -> link8 -> hand are fixed: one rigid group.
  EXPECT_TRUE(containsPair(pairs, idx("panda_link7"), idx("panda_hand")));
  // link6 is adjacent to that group through joint7.
  EXPECT_TRUE(containsPair(pairs, idx("panda_link6"), idx("panda_hand")));
  EXPECT_FALSE(containsPair(pairs, idx("panda_link5"), idx("panda_hand")));
  EXPECT_TRUE(containsPair(pairs, idx("panda_hand"), idx("panda_leftfinger")));
  EXPECT_TRUE(containsPair(pairs, idx("panda_hand"), idx("panda_rightfinger")));
  EXPECT_TRUE(containsPair(pairs, idx("panda_link7"), idx("panda_leftfinger")));
  EXPECT_FALSE(containsPair(pairs, idx("panda_leftfinger"), idx("panda_rightfinger")));
  EXPECT_FALSE(containsPair(pairs, idx("panda_link0"), idx("panda_hand")));
  // Links without geometry never collide.
  for (int i = 0; i < static_cast<int>(panda.links().size()); ++i) {
    if (i == idx("panda_link8")) continue;
    EXPECT_TRUE(containsPair(pairs, i, idx("panda_link8"))) << panda.links()[i].name;
    if (i == idx("panda_grasptarget")) continue;
    EXPECT_TRUE(containsPair(pairs, i, idx("panda_grasptarget"))) << panda.links()[i].name;
  }
}

TEST(RobotModelHusky, LoadsWithOptenvDefaults) {
  const RobotModel husky =
      RobotModel::fromUrdfFile(kHuskyUrdf, BaseType::Fixed, Isometry3d::Identity());
  EXPECT_EQ(husky.name(), "husky_robot");
  EXPECT_EQ(husky.links()[0].name, "base_footprint");
  ASSERT_EQ(husky.numDofs(), 4);
  const std::vector<std::string> wheels = {"front_left_wheel", "front_right_wheel",
                                           "rear_left_wheel", "rear_right_wheel"};
  EXPECT_EQ(husky.dofNames(), wheels);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(husky.lowerLimits()[k], -kInf);
    EXPECT_EQ(husky.upperLimits()[k], kInf);
    EXPECT_EQ(husky.velocityLimits()[k], 0.0);  // the URDF gives no <limit>
    const Joint& joint =
        husky.joints()[husky.links()[husky.linkIndex(wheels[k] + "_link")].parent_joint];
    EXPECT_EQ(joint.type, JointType::Continuous);
  }
  EXPECT_TRUE(husky.withinLimits(Eigen::Vector4d(100.0, -100.0, 3.0, 1e6)));
  EXPECT_TRUE(husky.neutralConfiguration().isZero(0.0));

  // imu_joint's origin came from `$(optenv HUSKY_IMU_XYZ 0.19 0 0.149)` and its rpy default.
  const auto X_WL = husky.forwardKinematics(Eigen::VectorXd::Zero(4));
  const Isometry3d X_Base_Imu =
      X_WL[husky.linkIndex("base_link")].inverse() * X_WL[husky.linkIndex("imu_link")];
  EXPECT_LT((X_Base_Imu.translation() - Vector3d(0.19, 0.0, 0.149)).norm(), 1e-12);
  EXPECT_LT((X_Base_Imu.linear() - rotationFromRpy({0.0, -1.5708, 3.1416})).norm(), 1e-9);
  EXPECT_NEAR(X_WL[husky.linkIndex("base_link")].translation().z(), 0.14493, 1e-12);

  const auto& chassis = husky.links()[husky.linkIndex("base_link")].collision;
  ASSERT_EQ(chassis.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<Box>(chassis[0].shape));
  EXPECT_TRUE(std::get<Box>(chassis[0].shape).size_m.isApprox(Vector3d(1.0074, 0.5709, 0.2675)));
  EXPECT_NEAR(chassis[0].X_BG.translation().z(), 0.12498, 1e-12);
  const auto& wheel = husky.links()[husky.linkIndex("front_left_wheel_link")].collision;
  ASSERT_EQ(wheel.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<Cylinder>(wheel[0].shape));
  EXPECT_DOUBLE_EQ(std::get<Cylinder>(wheel[0].shape).radius_m, 0.17775);
  EXPECT_DOUBLE_EQ(std::get<Cylinder>(wheel[0].shape).length_m, 0.1143);
  // Visual-only links (top plate, bumpers, rail) have no collision geometry.
  EXPECT_TRUE(husky.links()[husky.linkIndex("top_plate_link")].collision.empty());

  const auto pairs = husky.disabledCollisionPairs();
  const int base = husky.linkIndex("base_link");
  const int fl = husky.linkIndex("front_left_wheel_link");
  const int rl = husky.linkIndex("rear_left_wheel_link");
  EXPECT_TRUE(containsPair(pairs, base, fl));
  EXPECT_FALSE(containsPair(pairs, fl, rl));
}

TEST(RobotModelHusky, PlanarBaseHasSevenDofs) {
  const RobotModel husky =
      RobotModel::fromUrdfFile(kHuskyUrdf, BaseType::Planar, Isometry3d::Identity());
  ASSERT_EQ(husky.numDofs(), 7);
  EXPECT_EQ(husky.dofIndex("base_x"), 0);
  EXPECT_EQ(husky.dofIndex("base_y"), 1);
  EXPECT_EQ(husky.dofIndex("base_theta"), 2);
  EXPECT_EQ(husky.dofIndex("front_left_wheel"), 3);
  EXPECT_EQ(husky.dofIndex("rear_right_wheel"), 6);
  EXPECT_FALSE(husky.footprint().has_value());
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  q.head(3) << -1.0, 0.5, M_PI;
  const auto X_WL = husky.forwardKinematics(q);
  // The front left wheel at (0.256, 0.2854) in the base turns to (-0.256, -0.2854).
  const Vector3d p = X_WL[husky.linkIndex("front_left_wheel_link")].translation();
  EXPECT_LT((p - Vector3d(-1.0 - 0.256, 0.5 - 0.2854, 0.14493 + 0.03282)).norm(), 1e-9);
}

TEST(RobotModelUrdf, OptenvUsesEnvironmentWhenSet) {
  const std::string urdf = twoLinkUrdf(
      "<joint name='j' type='fixed'><parent link='a'/><child link='b'/>"
      "<origin xyz='$(optenv WEAVE_ROBOT_MODEL_TEST_XYZ 0.1  0.2 0.3)' rpy='0 0 0'/></joint>");
  unsetenv("WEAVE_ROBOT_MODEL_TEST_XYZ");
  const RobotModel fallback =
      RobotModel::fromUrdfString(urdf, "", BaseType::Fixed, Isometry3d::Identity());
  EXPECT_TRUE(fallback.forwardKinematics(Eigen::VectorXd(0))[1].translation().isApprox(
      Vector3d(0.1, 0.2, 0.3)));
  setenv("WEAVE_ROBOT_MODEL_TEST_XYZ", "1 2 3", 1);
  const RobotModel from_env =
      RobotModel::fromUrdfString(urdf, "", BaseType::Fixed, Isometry3d::Identity());
  unsetenv("WEAVE_ROBOT_MODEL_TEST_XYZ");
  EXPECT_TRUE(
      from_env.forwardKinematics(Eigen::VectorXd(0))[1].translation().isApprox(Vector3d(1, 2, 3)));
}

TEST(RobotModelUrdf, PrimitiveCollisionGeometry) {
  const std::string urdf = twoLinkUrdf(
      "<joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 2'/>"
      "<limit lower='-1' upper='1' effort='3' velocity='4'/></joint>",
      "<collision><origin xyz='1 2 3' rpy='0 0 1.5707963267948966'/>"
      "<geometry><box size='0.1 0.2 0.3'/></geometry></collision>"
      "<collision><geometry><cylinder radius='0.5' length='2'/></geometry></collision>"
      "<collision><geometry><sphere radius='0.25'/></geometry></collision>");
  const RobotModel robot =
      RobotModel::fromUrdfString(urdf, "", BaseType::Fixed, Isometry3d::Identity());
  const auto& geometry = robot.links()[robot.linkIndex("b")].collision;
  ASSERT_EQ(geometry.size(), 3u);
  ASSERT_TRUE(std::holds_alternative<Box>(geometry[0].shape));
  EXPECT_TRUE(std::get<Box>(geometry[0].shape).size_m.isApprox(Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE(geometry[0].X_BG.translation().isApprox(Vector3d(1, 2, 3)));
  EXPECT_TRUE(geometry[0].X_BG.linear().isApprox(
      Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitZ()).toRotationMatrix()));
  ASSERT_TRUE(std::holds_alternative<Cylinder>(geometry[1].shape));
  EXPECT_DOUBLE_EQ(std::get<Cylinder>(geometry[1].shape).radius_m, 0.5);
  EXPECT_DOUBLE_EQ(std::get<Cylinder>(geometry[1].shape).length_m, 2.0);
  ASSERT_TRUE(std::holds_alternative<Sphere>(geometry[2].shape));
  EXPECT_DOUBLE_EQ(std::get<Sphere>(geometry[2].shape).radius_m, 0.25);
  // The axis is normalized.
  EXPECT_TRUE(robot.joints()[0].axis_J.isApprox(Vector3d::UnitZ()));
  EXPECT_DOUBLE_EQ(robot.velocityLimits()[0], 4.0);
  EXPECT_DOUBLE_EQ(robot.joints()[0].effort_limit, 3.0);
}

TEST(RobotModelUrdf, MeshPathsAndScale) {
  const std::string abs_path = kPandaDir + "/meshes/collision/link0.obj";
  const auto meshLink = [](const std::string& name, const std::string& mesh_attributes) {
    return "<link name='" + name + "'><collision><geometry><mesh " + mesh_attributes +
           "/></geometry></collision></link>";
  };
  const std::string urdf =
      "<robot name='paths'>" + meshLink("a", "filename='package://meshes/collision/link0.obj'") +
      meshLink("b", "filename='meshes/collision/link0.obj'") +
      meshLink("c", "filename='" + abs_path + "'") +
      meshLink("d", "filename='file://" + abs_path + "' scale='2 2 2'") +
      "<joint name='ab' type='fixed'><parent link='a'/><child link='b'/></joint>"
      "<joint name='ac' type='fixed'><parent link='a'/><child link='c'/></joint>"
      "<joint name='ad' type='fixed'><parent link='a'/><child link='d'/></joint></robot>";
  const RobotModel robot =
      RobotModel::fromUrdfString(urdf, kPandaDir, BaseType::Fixed, Isometry3d::Identity());
  const std::filesystem::path expected = std::filesystem::path(abs_path).lexically_normal();
  double extent[4];
  for (const std::string name : {"a", "b", "c", "d"}) {
    const auto& geometry = robot.links()[robot.linkIndex(name)].collision;
    ASSERT_EQ(geometry.size(), 1u) << name;
    ASSERT_TRUE(isMesh(geometry[0])) << name;
    const Mesh& mesh = std::get<Mesh>(geometry[0].shape);
    EXPECT_EQ(std::filesystem::path(mesh.source), expected) << name;
    double m = 0.0;
    for (const Vector3d& v : mesh.mesh->vertices_m) m = std::max(m, v.cwiseAbs().maxCoeff());
    extent[name[0] - 'a'] = m;
  }
  EXPECT_NEAR(extent[1], extent[0], 1e-12);
  EXPECT_NEAR(extent[3], 2.0 * extent[0], 1e-9);
}

TEST(RobotModelUrdf, LinksSortedEvenWhenDeclaredChildFirst) {
  const std::string urdf = R"(
    <robot name="order">
      <link name="tip"/><link name="mid"/><link name="root"/><link name="side"/>
      <joint name="z_second" type="continuous"><parent link="root"/><child link="mid"/></joint>
      <joint name="tip_joint" type="continuous"><parent link="mid"/><child link="tip"/></joint>
      <joint name="a_side" type="continuous"><parent link="root"/><child link="side"/></joint>
    </robot>)";
  const RobotModel robot =
      RobotModel::fromUrdfString(urdf, "", BaseType::Fixed, Isometry3d::Identity());
  ASSERT_EQ(robot.links().size(), 4u);
  EXPECT_EQ(robot.links()[0].name, "root");
  // Depth first; siblings in the order their joints appear in the file.
  EXPECT_EQ(robot.links()[1].name, "mid");
  EXPECT_EQ(robot.links()[2].name, "tip");
  EXPECT_EQ(robot.links()[3].name, "side");
  const std::vector<std::string> dofs = {"z_second", "tip_joint", "a_side"};
  EXPECT_EQ(robot.dofNames(), dofs);
  // No <axis>: URDF's default is x.
  EXPECT_TRUE(robot.joints()[0].axis_J.isApprox(Vector3d::UnitX()));
}

TEST(RobotModelUrdf, MalformedXmlThrows) {
  const std::string what = whatOf([] {
    RobotModel::fromUrdfString("<robot name='x'><link name='a'></robot>", "", BaseType::Fixed,
                               Isometry3d::Identity());
  });
  EXPECT_NE(what.find("malformed XML"), std::string::npos) << what;
  EXPECT_THROW(RobotModel::fromUrdfString("", "", BaseType::Fixed, Isometry3d::Identity()),
               GeometryError);
  EXPECT_THROW(
      RobotModel::fromUrdfString("<notarobot/>", "", BaseType::Fixed, Isometry3d::Identity()),
      GeometryError);
}

TEST(RobotModelUrdf, InvalidUrdfThrows) {
  // Well-formed XML that urdfdom rejects: the joint names a link that does not exist.
  EXPECT_THROW(
      RobotModel::fromUrdfString(twoLinkUrdf("<joint name='j' type='fixed'><parent link='a'/>"
                                             "<child link='nope'/></joint>"),
                                 "", BaseType::Fixed, Isometry3d::Identity()),
      GeometryError);
  // A revolute joint with lower > upper.
  EXPECT_THROW(RobotModel::fromUrdfString(
                   twoLinkUrdf("<joint name='j' type='revolute'><parent link='a'/><child link='b'/>"
                               "<limit lower='1' upper='-1' effort='1' velocity='1'/></joint>"),
                   "", BaseType::Fixed, Isometry3d::Identity()),
               GeometryError);
}

TEST(RobotModelUrdf, UnsupportedJointTypesThrow) {
  for (const std::string type : {"floating", "planar"}) {
    const std::string what = whatOf([&] {
      RobotModel::fromUrdfString(twoLinkUrdf("<joint name='j' type='" + type +
                                             "'><parent link='a'/><child link='b'/></joint>"),
                                 "", BaseType::Fixed, Isometry3d::Identity());
    });
    EXPECT_NE(what.find("unsupported joint type '" + type + "'"), std::string::npos) << what;
  }
}

TEST(RobotModelUrdf, MissingFileNamesIt) {
  const std::string path = "/nonexistent/weave/robot_model_test/robot.urdf";
  const std::string what =
      whatOf([&] { RobotModel::fromUrdfFile(path, BaseType::Fixed, Isometry3d::Identity()); });
  EXPECT_NE(what.find(path), std::string::npos) << what;
  const std::string dir = testing::TempDir();
  const std::string dir_what =
      whatOf([&] { RobotModel::fromUrdfFile(dir, BaseType::Fixed, Isometry3d::Identity()); });
  EXPECT_NE(dir_what.find(dir), std::string::npos) << dir_what;
}

TEST(RobotModelUrdf, MalformedFileNamesIt) {
  const std::string path = writeTempFile("weave_robot_model_malformed.urdf", "<robot><link>");
  const std::string what =
      whatOf([&] { RobotModel::fromUrdfFile(path, BaseType::Fixed, Isometry3d::Identity()); });
  EXPECT_NE(what.find(path), std::string::npos) << what;
  std::filesystem::remove(path);
}

TEST(RobotModelUrdf, MissingMeshNamesLinkAndFile) {
  const std::string urdf = twoLinkUrdf(
      "<joint name='j' type='fixed'><parent link='a'/><child link='b'/></joint>",
      "<collision><geometry><mesh filename='meshes/does_not_exist.obj'/></geometry></collision>");
  const std::string what = whatOf([&] {
    RobotModel::fromUrdfString(urdf, kPandaDir, BaseType::Fixed, Isometry3d::Identity());
  });
  EXPECT_NE(what.find("does_not_exist.obj"), std::string::npos) << what;
  EXPECT_NE(what.find("'b'"), std::string::npos) << what;

  const std::string path = writeTempFile("weave_robot_model_missing_mesh.urdf", urdf);
  const std::string file_what =
      whatOf([&] { RobotModel::fromUrdfFile(path, BaseType::Fixed, Isometry3d::Identity()); });
  EXPECT_NE(file_what.find(path), std::string::npos) << file_what;
  EXPECT_NE(file_what.find("does_not_exist.obj"), std::string::npos) << file_what;
  std::filesystem::remove(path);
}

TEST(RobotModelFootprint, Circumradius) {
  Footprint disk;
  disk.radius_m = 0.3;
  EXPECT_TRUE(disk.isDisk());
  EXPECT_DOUBLE_EQ(disk.circumradius(), 0.3);
  Footprint rectangle;
  rectangle.polygon_m = {{-0.2, -0.1}, {0.4, -0.1}, {0.4, 0.3}, {-0.2, 0.3}};
  EXPECT_FALSE(rectangle.isDisk());
  EXPECT_DOUBLE_EQ(rectangle.circumradius(), 0.5);
}

TEST(RobotModelFootprint, Disk) {
  Footprint disk;
  disk.radius_m = 0.25;
  const RobotModel robot = RobotModel::planarFootprint("roomba", disk, 0.1);
  EXPECT_EQ(robot.name(), "roomba");
  EXPECT_EQ(robot.baseType(), BaseType::Planar);
  ASSERT_EQ(robot.numDofs(), 3);
  const std::vector<std::string> dofs = {"base_x", "base_y", "base_theta"};
  EXPECT_EQ(robot.dofNames(), dofs);
  ASSERT_EQ(robot.links().size(), 1u);
  EXPECT_EQ(robot.links()[0].name, "base");
  EXPECT_TRUE(robot.joints().empty());
  ASSERT_TRUE(robot.footprint().has_value());
  EXPECT_DOUBLE_EQ(robot.footprint()->radius_m, 0.25);
  const auto& geometry = robot.links()[0].collision;
  ASSERT_EQ(geometry.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<Cylinder>(geometry[0].shape));
  EXPECT_DOUBLE_EQ(std::get<Cylinder>(geometry[0].shape).radius_m, 0.25);
  EXPECT_DOUBLE_EQ(std::get<Cylinder>(geometry[0].shape).length_m, 0.1);
  EXPECT_TRUE(geometry[0].X_BG.isApprox(poseFromXyzRpy({0, 0, 0.05}, {0, 0, 0})));
  EXPECT_TRUE(robot.disabledCollisionPairs().empty());
  EXPECT_TRUE(robot.neutralConfiguration().isZero(0.0));

  const auto X_WL = robot.forwardKinematics(Eigen::Vector3d(1.0, 2.0, M_PI / 2));
  expectPoseNear(poseFromPlanar(1.0, 2.0, M_PI / 2), X_WL[0], 1e-12, "base");
}

TEST(RobotModelFootprint, Polygon) {
  Footprint footprint;
  footprint.polygon_m = {{-0.3, -0.2}, {0.3, -0.2}, {0.3, 0.2}, {-0.3, 0.2}};
  const RobotModel robot = RobotModel::planarFootprint("cart", footprint, 0.8);
  ASSERT_TRUE(robot.footprint().has_value());
  EXPECT_EQ(robot.footprint()->polygon_m.size(), 4u);
  const auto& geometry = robot.links()[0].collision;
  ASSERT_EQ(geometry.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<Prism>(geometry[0].shape));
  const Prism& prism = std::get<Prism>(geometry[0].shape);
  EXPECT_DOUBLE_EQ(prism.height_m, 0.8);
  ASSERT_EQ(prism.polygon_m.size(), 4u);
  EXPECT_TRUE(prism.polygon_m[2].isApprox(Vector2d(0.3, 0.2)));
  EXPECT_TRUE(geometry[0].X_BG.translation().isApprox(Vector3d(0, 0, 0.4)));
  EXPECT_TRUE(geometry[0].X_BG.linear().isIdentity());
}

TEST(RobotModelFootprint, InvalidInputsThrow) {
  Footprint disk;
  disk.radius_m = 0.0;
  EXPECT_THROW(RobotModel::planarFootprint("r", disk, 0.5), GeometryError);
  disk.radius_m = -1.0;
  EXPECT_THROW(RobotModel::planarFootprint("r", disk, 0.5), GeometryError);
  disk.radius_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(RobotModel::planarFootprint("r", disk, 0.5), GeometryError);
  disk.radius_m = 0.3;
  EXPECT_THROW(RobotModel::planarFootprint("r", disk, 0.0), GeometryError);
  EXPECT_THROW(RobotModel::planarFootprint("r", disk, -0.5), GeometryError);
  EXPECT_THROW(RobotModel::planarFootprint("r", disk, kInf), GeometryError);

  Footprint polygon;
  polygon.polygon_m = {{0, 0}, {1, 0}};
  EXPECT_THROW(RobotModel::planarFootprint("r", polygon, 0.5), GeometryError);
  polygon.polygon_m = {{0, 0}, {1, 0}, {2, 0}};  // collinear: zero area
  EXPECT_THROW(RobotModel::planarFootprint("r", polygon, 0.5), GeometryError);
  polygon.polygon_m = {{0, 0}, {1, 0}, {0, 1}};
  EXPECT_NO_THROW(RobotModel::planarFootprint("r", polygon, 0.5));
  EXPECT_THROW(RobotModel::planarFootprint("r", polygon, 0.0), GeometryError);
}


// The point Jacobian against central differences of forward kinematics: a point fixed on every
// link of the Panda on a planar base (base dofs, revolute joints, the mimic finger).
TEST(RobotModelPanda, PointJacobianMatchesFiniteDifferences) {
  const RobotModel mobile =
      RobotModel::fromUrdfFile(kPandaUrdf, BaseType::Planar, poseFromXyzRpy({0.1, 0.0, 0.5}, {0.0, 0.0, 0.3}));
  Eigen::VectorXd q(11);
  q << 0.4, -0.7, 0.9, 0.3, -0.5, 0.2, -2.0, 0.4, 1.6, -0.6, 0.02;
  const std::vector<Isometry3d> X_WL = mobile.forwardKinematics(q);
  const Vector3d p_L(0.03, -0.02, 0.05);
  const double h = 1e-6;
  for (int link = 0; link < static_cast<int>(mobile.links().size()); ++link) {
    const Vector3d p_W = X_WL[link] * p_L;
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J = mobile.pointJacobian(q, link, p_W);
    ASSERT_EQ(J.cols(), 11);
    for (int k = 0; k < 11; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      const Isometry3d Xp = mobile.forwardKinematics(qp)[link], Xm = mobile.forwardKinematics(qm)[link];
      const Vector3d v = (Xp * p_L - Xm * p_L) / (2 * h);
      // Angular velocity from the rotation derivative: skew(w) = dR R^T.
      const Eigen::Matrix3d W = (Xp.linear() - Xm.linear()) / (2 * h) * X_WL[link].linear().transpose();
      const Vector3d w(W(2, 1), W(0, 2), W(1, 0));
      EXPECT_NEAR((J.block<3, 1>(3, k) - v).norm(), 0.0, 1e-6) << mobile.links()[link].name << " dof " << k;
      EXPECT_NEAR((J.block<3, 1>(0, k) - w).norm(), 0.0, 1e-6) << mobile.links()[link].name << " dof " << k;
    }
  }
  EXPECT_THROW(mobile.pointJacobian(q, 99, Vector3d::Zero()), GeometryError);
}

}  // namespace
}  // namespace weave::geometry
