// Import of the benchmark format (docs/import.md): the suite's two clutter scenes with their PDDL
// problems, the round trip through weave's YAML format, and every class of bad input.
#include <gtest/gtest.h>

#include "support/temp_dir_test.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "weave/geometry/grasps.h"
#include "weave/problem/lagriffoul_import.h"
#include "weave/problem/problem.h"

namespace weave {
namespace {

namespace fs = std::filesystem;

const std::string kExamples = std::string(WEAVE_SOURCE_DIR) + "/examples/lagriffoul/";
const std::string kData = std::string(WEAVE_SOURCE_DIR) + "/tests/data/lagriffoul/";

LagriffoulImportOptions panda() {
  LagriffoulImportOptions o;
  o.robot = "panda";
  return o;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The error of an import that must fail.
ProblemError importError(const std::string& scene, const std::string& pddl,
                         const LagriffoulImportOptions& options = panda()) {
  try {
    importLagriffoul(scene, pddl, options);
  } catch (const ProblemError& e) {
    return e;
  }
  ADD_FAILURE() << "expected a ProblemError importing " << scene << " with " << pddl;
  return ProblemError({}, "");
}

::testing::AssertionResult hasSet(const std::vector<Vector2d>& polygon, std::vector<Vector2d> corners) {
  if (polygon.size() != corners.size()) return ::testing::AssertionFailure() << polygon.size() << " corners";
  for (const Vector2d& p : polygon) {
    auto it = std::find_if(corners.begin(), corners.end(), [&](const Vector2d& c) { return (c - p).norm() < 1e-9; });
    if (it == corners.end()) return ::testing::AssertionFailure() << "unexpected corner " << p.transpose();
    corners.erase(it);
  }
  return ::testing::AssertionSuccess();
}

TEST(LagriffoulImport, Clutter1LoadsWithThePandaOnAMobileBase) {
  const LagriffoulImport im = importLagriffoul(kExamples + "clutter_1.xml", kExamples + "clutter_pb1.pddl", panda());
  const Problem& p = im.problem;
  EXPECT_EQ(p.name, "clutter_1");
  EXPECT_TRUE(p.floor_min_m.isApprox(Vector2d(-2.75, -2.75)));
  EXPECT_TRUE(p.floor_max_m.isApprox(Vector2d(2.75, 2.75)));

  // Four tables and the arena are mesh obstacles at their 3x4 poses.
  ASSERT_EQ(p.obstacles.size(), 5u);
  const Obstacle* table1 = p.findObstacle("table1");
  ASSERT_NE(table1, nullptr);
  ASSERT_TRUE(std::holds_alternative<geometry::Mesh>(table1->shape));
  EXPECT_EQ(fs::path(std::get<geometry::Mesh>(table1->shape).source).filename(), "table.obj");
  EXPECT_TRUE(table1->X_WO.translation().isApprox(Vector3d(2.2, 0, 0)));
  // R = [0 -1 0; 1 0 0; 0 0 1]: the table's x axis along world y.
  EXPECT_TRUE(table1->X_WO.linear().col(0).isApprox(Vector3d::UnitY(), 1e-9));
  ASSERT_NE(p.findObstacle("arena"), nullptr);
  EXPECT_NEAR(p.findObstacle("arena")->X_WO.translation().z(), 0.2, 1e-12);

  // Each sssp is a support region on its table: the rectangle turned into world x, y.
  ASSERT_EQ(p.regions.size(), 4u);
  const Region* top1 = p.findRegion("table1_surface");
  ASSERT_NE(top1, nullptr);
  EXPECT_EQ(top1->on, "table1");
  EXPECT_NEAR(top1->z_m, 0.765, 1e-6);  // the table mesh's top (float vertices); the sssp at 0.767 is 2 mm above
  EXPECT_TRUE(hasSet(top1->polygon_W_m, {{1.85, -0.75}, {2.55, -0.75}, {2.55, 0.75}, {1.85, 0.75}}));
  EXPECT_GT(geometry::signedArea(top1->polygon_W_m), 0.0);
  EXPECT_TRUE(hasSet(p.findRegion("table3_surface")->polygon_W_m, {{-0.75, 1.85}, {0.75, 1.85}, {0.75, 2.55}, {-0.75, 2.55}}));

  // The stick: a mesh object with the side grasp template, free about z.
  ASSERT_EQ(p.objects.size(), 1u);
  const Object& bs1 = p.objects[0];
  EXPECT_EQ(bs1.name, "bs1");
  ASSERT_TRUE(std::holds_alternative<geometry::Mesh>(bs1.shape));
  EXPECT_TRUE(bs1.X_WO_initial.translation().isApprox(Vector3d(2.1, 0.5, 0.767)));
  EXPECT_TRUE(bs1.X_WO_initial.linear().isIdentity(1e-12));
  EXPECT_TRUE(bs1.grasps.families.empty());
  EXPECT_TRUE(bs1.grasps.explicit_X_OG.empty());
  ASSERT_EQ(bs1.grasps.templates.size(), 1u);
  const geometry::GraspTemplate& t = bs1.grasps.templates[0];
  EXPECT_EQ(t.type, "side");
  EXPECT_TRUE(t.X_OT.translation().isApprox(Vector3d(0, 0, 0.12)));
  EXPECT_TRUE(t.axis_O.isApprox(Vector3d::UnitZ()));
  EXPECT_EQ(bs1.grasps.template_count, 8);
  // The stick is 4 cm thick: all 8 grasps about its axis fit the Panda's hand.
  const geometry::GeneratedGrasps g =
      geometry::graspsFromTemplate(t, bs1.grasps.template_count, &bs1.shape, geometry::pandaGripper());
  EXPECT_EQ(g.grasps.size(), 8u);
  EXPECT_NEAR(g.grasps[0].width_m, 0.04, 1e-9);
  // The scene says it rests on table1 (an attachment, and the PDDL init).
  EXPECT_TRUE(objectIn(p, bs1, bs1.X_WO_initial, "table1_surface"));

  // The Panda on a planar base (movebase true) at the basepose, arm in its ready pose.
  ASSERT_EQ(p.robots.size(), 1u);
  const Robot& r = p.robots[0];
  EXPECT_EQ(r.name, "panda");
  EXPECT_EQ(r.kind, RobotKind::Urdf);
  EXPECT_EQ(r.model->baseType(), geometry::BaseType::Planar);
  ASSERT_EQ(r.model->numDofs(), 11);
  EXPECT_TRUE(r.q_start.head<3>().isZero());
  for (int i = 0; i < 8; ++i) EXPECT_DOUBLE_EQ(r.q_start[3 + i], kPandaReadyPose[i]) << r.model->dofNames()[3 + i];
  EXPECT_EQ(r.hands, 1);
  // On its platform, the arm's root 0.45 m above the basepose (MobilePandaStandsOnItsPlatform).
  EXPECT_NEAR(r.model->basePose().translation().z(), kDefaultMountHeight_m, 1e-12);
  EXPECT_TRUE(r.model->platform().has_value());

  // (on-surface bs1 table3) -> bs1 in table3_surface; arm-empty adds no goal.
  ASSERT_EQ(p.goals.size(), 1u);
  EXPECT_EQ(p.goals[0].kind, GoalKind::ObjectIn);
  EXPECT_EQ(p.goals[0].subject, "bs1");
  EXPECT_EQ(p.goals[0].target, "table3_surface");
  EXPECT_EQ(p.goals[0].where.file, kExamples + "clutter_pb1.pddl");
  EXPECT_EQ(p.goals[0].where.line, 9);

  // table1's attachments name bs2 and gs1, which this scene does not have.
  ASSERT_EQ(im.warnings.size(), 2u);
  EXPECT_NE(im.warnings[0].find("clutter_1.xml:33:9: warning: attachment 'bs2'"), std::string::npos) << im.warnings[0];
}

TEST(LagriffoulImport, Clutter2LoadsBothSticksAndGoals) {
  const Problem p = importLagriffoul(kExamples + "clutter_2.xml", kExamples + "clutter_pb2.pddl", panda()).problem;
  ASSERT_EQ(p.objects.size(), 2u);
  EXPECT_EQ(p.objects[1].name, "gs1");
  EXPECT_TRUE(p.objects[1].X_WO_initial.translation().isApprox(Vector3d(2.2, -0.3, 0.767)));
  EXPECT_EQ(fs::path(std::get<geometry::Mesh>(p.objects[1].shape).source).filename(), "stick_green.obj");
  EXPECT_EQ(p.obstacles.size(), 5u);
  EXPECT_EQ(p.regions.size(), 4u);
  ASSERT_EQ(p.goals.size(), 2u);
  EXPECT_EQ(p.goals[0].target, "table3_surface");
  EXPECT_EQ(p.goals[1].subject, "gs1");
  EXPECT_EQ(p.goals[1].target, "table4_surface");
}

TEST(LagriffoulImport, FixedBaseAtTheBasePose) {
  const Problem p = importLagriffoul(kData + "small_scene.xml", kData + "small_problem.pddl", panda()).problem;
  const Robot& r = p.robots.at(0);
  EXPECT_EQ(r.model->baseType(), geometry::BaseType::Fixed);
  EXPECT_EQ(r.model->numDofs(), 8);
  EXPECT_TRUE(r.model->basePose().isApprox(Isometry3d::Identity()));
  EXPECT_TRUE(p.floor_min_m.isApprox(Vector2d(-1.0, -1.5)));
  // Mesh paths are relative to the XML file (../../../examples/lagriffoul/...).
  EXPECT_TRUE(fs::exists(std::get<geometry::Mesh>(p.objects.at(0).shape).source));
}

class LagriffoulRoundTrip : public weave::testing::TempDirTest {};

void expectSameProblem(const Problem& a, const Problem& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_TRUE(a.floor_min_m.isApprox(b.floor_min_m) && a.floor_max_m.isApprox(b.floor_max_m));
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_EQ(a.obstacles[i].name, b.obstacles[i].name);
    EXPECT_TRUE(a.obstacles[i].X_WO.isApprox(b.obstacles[i].X_WO, 1e-12)) << a.obstacles[i].name;
    EXPECT_EQ(geometry::describe(a.obstacles[i].shape), geometry::describe(b.obstacles[i].shape));
    EXPECT_EQ(a.obstacles[i].present_unless, b.obstacles[i].present_unless);
    if (const auto* m = std::get_if<geometry::Mesh>(&a.obstacles[i].shape)) {
      EXPECT_EQ(fs::canonical(m->source), fs::canonical(std::get<geometry::Mesh>(b.obstacles[i].shape).source));
    }
  }
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (std::size_t i = 0; i < a.regions.size(); ++i) {
    EXPECT_EQ(a.regions[i].name, b.regions[i].name);
    EXPECT_EQ(a.regions[i].on, b.regions[i].on);
    EXPECT_DOUBLE_EQ(a.regions[i].z_m, b.regions[i].z_m);
    ASSERT_EQ(a.regions[i].polygon_W_m.size(), b.regions[i].polygon_W_m.size());
    for (std::size_t k = 0; k < a.regions[i].polygon_W_m.size(); ++k)
      EXPECT_TRUE(a.regions[i].polygon_W_m[k].isApprox(b.regions[i].polygon_W_m[k], 1e-12));
  }
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const Object &x = a.objects[i], &y = b.objects[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.object_class, y.object_class);
    EXPECT_TRUE(x.X_WO_initial.isApprox(y.X_WO_initial, 1e-12));
    EXPECT_EQ(geometry::describe(x.shape), geometry::describe(y.shape));
    EXPECT_EQ(x.grasps.families, y.grasps.families);
    EXPECT_EQ(x.grasps.template_count, y.grasps.template_count);
    ASSERT_EQ(x.grasps.templates.size(), y.grasps.templates.size());
    for (std::size_t k = 0; k < x.grasps.templates.size(); ++k) {
      EXPECT_TRUE(x.grasps.templates[k].X_OT.isApprox(y.grasps.templates[k].X_OT, 1e-12));
      EXPECT_TRUE(x.grasps.templates[k].axis_O.isApprox(y.grasps.templates[k].axis_O, 1e-12));
      EXPECT_EQ(x.grasps.templates[k].type, y.grasps.templates[k].type);
    }
    EXPECT_EQ(x.grasps.top_count, y.grasps.top_count);
    ASSERT_EQ(x.grasps.explicit_X_OG.size(), y.grasps.explicit_X_OG.size());
    for (std::size_t k = 0; k < x.grasps.explicit_X_OG.size(); ++k)
      EXPECT_TRUE(x.grasps.explicit_X_OG[k].isApprox(y.grasps.explicit_X_OG[k], 1e-12));
    EXPECT_EQ(x.may_stand_on, y.may_stand_on);
    EXPECT_EQ(x.clutter, y.clutter);
    EXPECT_DOUBLE_EQ(x.mass_kg, y.mass_kg);
    EXPECT_EQ(x.hands, y.hands);
  }
  ASSERT_EQ(a.robots.size(), b.robots.size());
  for (std::size_t i = 0; i < a.robots.size(); ++i) {
    EXPECT_EQ(a.robots[i].name, b.robots[i].name);
    EXPECT_EQ(fs::canonical(a.robots[i].urdf_path), fs::canonical(b.robots[i].urdf_path));
    EXPECT_EQ(a.robots[i].model->baseType(), b.robots[i].model->baseType());
    EXPECT_TRUE(a.robots[i].model->basePose().isApprox(b.robots[i].model->basePose(), 1e-12));
    EXPECT_EQ(a.robots[i].q_start, b.robots[i].q_start);
    EXPECT_EQ(a.robots[i].hands, b.robots[i].hands);
    const auto &pa = a.robots[i].model->platform(), &pb = b.robots[i].model->platform();
    ASSERT_EQ(pa.has_value(), pb.has_value()) << a.robots[i].name;
    if (pa) {
      EXPECT_DOUBLE_EQ(pa->height_m, pb->height_m);
      ASSERT_EQ(pa->polygon_m.size(), pb->polygon_m.size());
      for (std::size_t k = 0; k < pa->polygon_m.size(); ++k) EXPECT_TRUE(pa->polygon_m[k].isApprox(pb->polygon_m[k], 1e-12));
    }
    EXPECT_EQ(a.robots[i].model->links().at(0).collision.size(), b.robots[i].model->links().at(0).collision.size());
  }
  ASSERT_EQ(a.goals.size(), b.goals.size());
  for (std::size_t i = 0; i < a.goals.size(); ++i) {
    EXPECT_EQ(a.goals[i].kind, b.goals[i].kind);
    EXPECT_EQ(a.goals[i].subject, b.goals[i].subject);
    EXPECT_EQ(a.goals[i].target, b.goals[i].target);
    EXPECT_EQ(a.goals[i].fact, b.goals[i].fact);
  }
  EXPECT_EQ(a.init_facts, b.init_facts);
  EXPECT_EQ(a.pddl_domain.empty(), b.pddl_domain.empty());
}

TEST_F(LagriffoulRoundTrip, WrittenYamlLoadsToTheSameProblem) {
  for (const auto& [scene, pddl] : {std::pair{"clutter_1.xml", "clutter_pb1.pddl"}, {"clutter_2.xml", "clutter_pb2.pddl"}}) {
    SCOPED_TRACE(scene);
    const Problem imported = importLagriffoul(kExamples + scene, kExamples + pddl, panda()).problem;
    const std::string yaml = write(fs::path(scene).stem().string() + ".yaml", problemToYaml(imported, dir_.string()));
    const Problem loaded = loadProblem(yaml);
    expectSameProblem(imported, loaded);
  }
}

// The writer on weave's own arm examples (box shapes, generated grasps, stacking rules).
TEST_F(LagriffoulRoundTrip, ArmExamplesRoundTrip) {
  for (const char* name : {"sussman.yaml", "hanoi3.yaml", "problem2.yaml"}) {
    SCOPED_TRACE(name);
    const Problem original = loadProblem(std::string(WEAVE_SOURCE_DIR) + "/examples/panda_table/" + name);
    expectSameProblem(original, loadProblem(write(name, problemToYaml(original, dir_.string()))));
  }
}

TEST_F(LagriffoulRoundTrip, PathsAreRelativeInsideATreeAndAbsoluteAcrossTrees) {
  const Problem imported = importLagriffoul(kData + "small_scene.xml", kData + "small_problem.pddl", panda()).problem;
  // Next to the examples: relative paths.
  const std::string in_tree = problemToYaml(imported, kExamples);
  EXPECT_NE(in_tree.find("file: \"stick_blue.obj\""), std::string::npos) << in_tree;
  EXPECT_NE(in_tree.find("urdf: \"../robots/franka_panda/panda.urdf\""), std::string::npos) << in_tree;
  // No yaml folder: absolute paths; the file loads wherever it is.
  const std::string abs = problemToYaml(imported, "");
  EXPECT_NE(abs.find("file: \"" + fs::canonical(kExamples + "stick_blue.obj").string() + "\""), std::string::npos) << abs;
  expectSameProblem(imported, loadProblem(write("abs.yaml", abs)));
}

TEST(LagriffoulImport, SceneRobotMustBeAvailableWithoutRobotOption) {
  const ProblemError e = importError(kExamples + "clutter_1.xml", kExamples + "clutter_pb1.pddl", {});
  EXPECT_EQ(e.where().file, kExamples + "clutter_1.xml");
  EXPECT_EQ(e.where().line, 86);
  EXPECT_NE(e.message().find("'pr2' is not one of weave's robots"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("available: panda"), std::string::npos) << e.what();
  LagriffoulImportOptions kuka;
  kuka.robot = "kuka";
  EXPECT_NE(std::string(importError(kExamples + "clutter_1.xml", kExamples + "clutter_pb1.pddl", kuka).what())
                .find("unknown robot 'kuka' (available: panda)"),
            std::string::npos);
}

struct BadInput {
  const char* scene;
  const char* pddl;
  const char* file;  // where the error is
  int line;
  const char* message;
};

class LagriffoulBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(LagriffoulBadInput, NamesFileLineAndTheProblem) {
  const BadInput& c = GetParam();
  LagriffoulImportOptions o = panda();
  if (std::string(c.file) == "wrong_domain.pddl") o.domain_file = kData + "wrong_domain.pddl";
  if (std::string(c.scene) == "attachment_unknown.xml") o.strict = true;
  const ProblemError e = importError(kData + c.scene, kData + c.pddl, o);
  EXPECT_EQ(e.where().file, kData + c.file) << e.what();
  EXPECT_EQ(e.where().line, c.line) << e.what();
  EXPECT_GT(e.where().column, 0) << e.what();
  EXPECT_NE(e.message().find(c.message), std::string::npos) << e.what();
}

INSTANTIATE_TEST_SUITE_P(
    Cases, LagriffoulBadInput,
    ::testing::Values(
        BadInput{"malformed_xml.xml", "small_problem.pddl", "malformed_xml.xml", 9, "malformed XML: <grasps> is not closed"},
        BadInput{"pose_11_numbers.xml", "small_problem.pddl", "pose_11_numbers.xml", 7, "must have 12 numbers, got 11"},
        BadInput{"pose_not_rotation.xml", "small_problem.pddl", "pose_not_rotation.xml", 7, "is not a rotation"},
        BadInput{"missing_mesh.xml", "small_problem.pddl", "missing_mesh.xml", 6, "stick_purple.obj' does not exist"},
        BadInput{"attachment_unknown.xml", "small_problem.pddl", "attachment_unknown.xml", 33,
                 "attachment 'bs7' of 'table1' names no object of the scene"},
        BadInput{"attachment_fixed.xml", "small_problem.pddl", "attachment_fixed.xml", 32, "is a fixed object"},
        BadInput{"sop_tilted.xml", "small_problem.pddl", "sop_tilted.xml", 16, "weave places objects upright"},
        BadInput{"objects_collide.xml", "small_problem.pddl", "objects_collide.xml", 24, "starts in collision with"},
        BadInput{"small_scene.xml", "unknown_object_init.pddl", "unknown_object_init.pddl", 9, "unknown object 'bs2'"},
        BadInput{"small_scene.xml", "unknown_object_goal.pddl", "unknown_object_goal.pddl", 10, "unknown object 'table9'"},
        BadInput{"small_scene.xml", "holding_init.pddl", "holding_init.pddl", 9, "'holding' in :init is not supported"},
        BadInput{"small_scene.xml", "small_problem.pddl", "wrong_domain.pddl", 16,
                 "action 'putdown' is not the suite's pick/putdown domain's: its add effect"}));

TEST(LagriffoulImport, UnknownAttachmentIsAWarningWithoutStrict) {
  const LagriffoulImport im = importLagriffoul(kData + "attachment_unknown.xml", kData + "small_problem.pddl", panda());
  ASSERT_EQ(im.warnings.size(), 1u);
  EXPECT_EQ(im.warnings[0].rfind(kData + "attachment_unknown.xml:33:9: warning: attachment 'bs7'", 0), 0u) << im.warnings[0];
}

TEST(LagriffoulImport, PddlObjectsMustBeInTheScene) {
  // clutter_pb2 declares gs1, which clutter_1.xml does not have.
  const ProblemError e = importError(kExamples + "clutter_1.xml", kExamples + "clutter_pb2.pddl");
  EXPECT_EQ(e.where().file, kExamples + "clutter_pb2.pddl");
  EXPECT_EQ(e.where().line, 6);
  EXPECT_NE(e.message().find("unknown object 'gs1'"), std::string::npos) << e.what();
}

TEST(LagriffoulImport, MissingDomainIsNamed) {
  LagriffoulImportOptions o = panda();
  o.domain_file = kData + "no_such_domain.pddl";
  const ProblemError e = importError(kData + "small_scene.xml", kData + "small_problem.pddl", o);
  EXPECT_EQ(e.where().file, kData + "no_such_domain.pddl");
  EXPECT_NE(e.message().find("cannot open"), std::string::npos);
}

TEST(LagriffoulImport, SuiteDomainIsRecognised) {
  // clutter.pddl next to the problem is found from (:domain clutter) and accepted; a scene with
  // its annotations (:discrete, :kinematic) and undeclared types.
  EXPECT_NO_THROW(importLagriffoul(kData + "small_scene.xml", kData + "small_problem.pddl", panda()));
  EXPECT_NE(slurp(kData + "clutter.pddl").find(":kinematic"), std::string::npos);
}

// The mobile Panda stands on its platform: a 0.4 m square prism from the floor up to the mount,
// 0.45 m above the basepose (the default), part of the root link's collision geometry.
TEST(LagriffoulImport, MobilePandaStandsOnItsPlatform) {
  const Problem p = importLagriffoul(kExamples + "clutter_2.xml", kExamples + "clutter_pb2.pddl", panda()).problem;
  const geometry::RobotModel& m = *p.robots.at(0).model;
  EXPECT_NEAR(m.basePose().translation().z(), kDefaultMountHeight_m, 1e-12);
  EXPECT_TRUE(m.basePose().linear().isIdentity(1e-12));
  ASSERT_TRUE(m.platform().has_value());
  EXPECT_DOUBLE_EQ(m.platform()->height_m, 0.45);
  EXPECT_TRUE(hasSet(m.platform()->polygon_m, {{-0.2, -0.2}, {0.2, -0.2}, {0.2, 0.2}, {-0.2, 0.2}}));
  // The root link keeps its mesh and gains the prism, standing on the floor in the world.
  const std::vector<geometry::Geometry>& root = m.links().at(0).collision;
  ASSERT_GE(root.size(), 2u);
  const geometry::Geometry& g = root.back();
  ASSERT_TRUE(std::holds_alternative<geometry::Prism>(g.shape));
  EXPECT_DOUBLE_EQ(std::get<geometry::Prism>(g.shape).height_m, 0.45);
  Eigen::VectorXd q = p.robots[0].q_start;
  q.head<3>() << 1.0, -0.5, 0.7;
  const Isometry3d X_WG = m.forwardKinematics(q)[0] * g.X_BG;
  EXPECT_TRUE(X_WG.translation().isApprox(Vector3d(1.0, -0.5, 0.225), 1e-12)) << X_WG.translation().transpose();
  EXPECT_TRUE(geometry::boundsOf(g.shape, X_WG).min_m.z() > -1e-12);
  EXPECT_NEAR(geometry::boundsOf(g.shape, X_WG).max_m.z(), 0.45, 1e-12);
  // Not checked against the first link it carries (panda_link1), checked against the others.
  const auto pairs = m.disabledCollisionPairs();
  const int link1 = m.linkIndex("panda_link1"), link3 = m.linkIndex("panda_link3");
  ASSERT_GT(link1, 0);
  EXPECT_NE(std::find(pairs.begin(), pairs.end(), std::pair<int, int>(0, link1)), pairs.end());
  EXPECT_EQ(std::find(pairs.begin(), pairs.end(), std::pair<int, int>(0, link3)), pairs.end());
}

TEST(LagriffoulImport, MountHeightOption) {
  LagriffoulImportOptions o = panda();
  o.mount_height_m = 0.6;
  const Problem high = importLagriffoul(kExamples + "clutter_1.xml", kExamples + "clutter_pb1.pddl", o).problem;
  EXPECT_NEAR(high.robots.at(0).model->basePose().translation().z(), 0.6, 1e-12);
  ASSERT_TRUE(high.robots[0].model->platform().has_value());
  EXPECT_DOUBLE_EQ(high.robots[0].model->platform()->height_m, 0.6);
  // 0: the arm on the floor, no platform (the importer's earlier robot).
  o.mount_height_m = 0.0;
  const Problem floor = importLagriffoul(kExamples + "clutter_1.xml", kExamples + "clutter_pb1.pddl", o).problem;
  EXPECT_NEAR(floor.robots.at(0).model->basePose().translation().z(), 0.0, 1e-12);
  EXPECT_FALSE(floor.robots[0].model->platform().has_value());
  // A fixed base ignores it.
  o.mount_height_m = 0.6;
  const Problem fixed = importLagriffoul(kData + "small_scene.xml", kData + "small_problem.pddl", o).problem;
  EXPECT_TRUE(fixed.robots.at(0).model->basePose().isApprox(Isometry3d::Identity()));
  EXPECT_FALSE(fixed.robots[0].model->platform().has_value());
  for (double bad : {-0.1, 2.0, std::nan("")}) {
    o.mount_height_m = bad;
    const ProblemError e = importError(kExamples + "clutter_1.xml", kExamples + "clutter_pb1.pddl", o);
    EXPECT_EQ(e.where().file, kExamples + "clutter_1.xml");
    EXPECT_NE(e.message().find("the mount height must be in 0..1.5 m"), std::string::npos) << e.what();
  }
}

TEST(LagriffoulImport, PlatformOnlyUnderAPlanarUrdfBase) {
  const std::string urdf = std::string(WEAVE_SOURCE_DIR) + "/examples/robots/franka_panda/panda.urdf";
  const geometry::Platform box{{{-0.2, -0.2}, {0.2, -0.2}, {0.2, 0.2}, {-0.2, 0.2}}, 0.45};
  geometry::RobotModel fixed = geometry::RobotModel::fromUrdfFile(urdf, geometry::BaseType::Fixed, Isometry3d::Identity());
  EXPECT_THROW(fixed.setPlatform(box), geometry::GeometryError);
  geometry::RobotModel disk = geometry::RobotModel::planarFootprint("disk", geometry::Footprint{0.3, {}}, 1.0);
  EXPECT_THROW(disk.setPlatform(box), geometry::GeometryError);
  geometry::RobotModel m = geometry::RobotModel::fromUrdfFile(urdf, geometry::BaseType::Planar, Isometry3d::Identity());
  const std::size_t root_geometries = m.links()[0].collision.size();
  EXPECT_THROW(m.setPlatform({box.polygon_m, 0.0}), geometry::GeometryError);
  EXPECT_THROW(m.setPlatform({{{0, 0}, {1, 0}, {2, 0}}, 0.4}), geometry::GeometryError);  // no area
  EXPECT_THROW(m.setPlatform({{{0, 0}, {1, 0}}, 0.4}), geometry::GeometryError);
  EXPECT_EQ(m.links()[0].collision.size(), root_geometries);  // nothing added by the failures
  m.setPlatform(box);
  EXPECT_EQ(m.links()[0].collision.size(), root_geometries + 1);
  EXPECT_THROW(m.setPlatform(box), geometry::GeometryError);  // one platform
}

// The loader's `platform` (docs/problem-format.md): a collision body checked against the world.
class PlatformLoader : public weave::testing::TempDirTest {
 protected:
  // platform_collides.yaml with its platform line (line 18) replaced (empty: removed), the URDF
  // path made absolute.
  std::string variant(const std::string& platform_line) {
    std::string text = slurp(kData + "platform_collides.yaml");
    const std::string urdf = "../../../examples/robots/franka_panda/panda.urdf";
    text.replace(text.find(urdf), urdf.size(), std::string(WEAVE_SOURCE_DIR) + "/examples/robots/franka_panda/panda.urdf");
    const std::string line = "    platform: {size: [0.4, 0.4], height: 0.45}\n";
    const std::size_t at = text.find(line);
    EXPECT_NE(at, std::string::npos);
    text.replace(at, line.size(), platform_line.empty() ? "" : "    " + platform_line + "\n");
    return write("platform.yaml", text);
  }
  ProblemError loadError(const std::string& file) {
    try {
      loadProblem(file);
    } catch (const ProblemError& e) {
      return e;
    }
    ADD_FAILURE() << "expected a ProblemError loading " << file;
    return ProblemError({}, "");
  }
};

TEST_F(PlatformLoader, PlatformCollidingWithABenchStartsInCollision) {
  const ProblemError e = loadError(kData + "platform_collides.yaml");
  EXPECT_EQ(e.where().file, kData + "platform_collides.yaml");
  EXPECT_EQ(e.where().line, 21) << e.what();  // the robot's start (where its mapping begins)
  EXPECT_NE(e.message().find("starts in collision"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("panda_link0"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("bench' (penetration 50 mm)"), std::string::npos) << e.what();  // 5 cm overlap
  // The arm alone is clear of the bench: without the platform the file loads.
  const Problem p = loadProblem(variant(""));
  EXPECT_FALSE(p.robots.at(0).model->platform().has_value());
  // A narrower platform (front edge at x = 0.1 m) is clear too; a polygon works as a box does.
  const Problem narrow = loadProblem(variant("platform: {polygon: [[-0.2, -0.2], [0.1, -0.2], [0.1, 0.2], [-0.2, 0.2]]}"));
  ASSERT_TRUE(narrow.robots.at(0).model->platform().has_value());
  EXPECT_DOUBLE_EQ(narrow.robots[0].model->platform()->height_m, 0.45);  // the mount height by default
}

TEST_F(PlatformLoader, BadValuesNameFileLineAndTheProblem) {
  const std::pair<const char*, const char*> cases[] = {
      {"platform: {size: [0.4, -0.4], height: 0.45}", "platform size must be positive"},
      {"platform: {size: [0.4, 0.4], height: 0.6}", "platform height 0.6 m is above the arm's mount height (base_pose z = 0.45 m)"},
      {"platform: {size: [0.4, 0.4], height: 0}", "platform height must be positive"},
      {"platform: {size: [0.4, 0.4], polygon: [[0, 0], [1, 0], [0, 1]]}", "give either size or polygon, not both"},
      {"platform: {height: 0.4}", "platform needs a size [x, y] or a polygon"},
      {"platform: {size: [0.4, 0.4], color: red}", "color"},
      {"platform: {polygon: [[0, 0], [1, 0], [2, 0]]}", "platform polygon"},
      {"platform: [0.4, 0.4]", "platform"},
  };
  for (const auto& [line, message] : cases) {
    SCOPED_TRACE(line);
    const ProblemError e = loadError(variant(line));
    EXPECT_EQ(e.where().line, 18) << e.what();
    EXPECT_GT(e.where().column, 0) << e.what();
    EXPECT_NE(e.message().find(message), std::string::npos) << e.what();
  }
  // Only URDF robots on a planar base stand on a platform.
  std::string fixed = slurp(variant("platform: {size: [0.4, 0.4]}"));
  fixed.replace(fixed.find("base: planar"), 12, "base: fixed");
  fixed.replace(fixed.find("      base: [0, 0, 0]\n"), 22, "");
  const ProblemError e = loadError(write("fixed.yaml", fixed));
  EXPECT_EQ(e.where().line, 18) << e.what();
  EXPECT_NE(e.message().find("a platform is only for a planar base"), std::string::npos) << e.what();
}

}  // namespace
}  // namespace weave
