// Base stations of the Panda on a mobile base in front of the benchmark's tables (clutter_1.xml
// imported), and IK with the base locked at a station.
#include <gtest/gtest.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <set>

#include "weave/geometry/inverse_kinematics.h"
#include "weave/placement_graph/base_stations.h"
#include "weave/problem/lagriffoul_import.h"
#include "weave/problem/problem_scene.h"

namespace weave::placement_graph {
namespace {

using Clock = std::chrono::steady_clock;
const std::string kExamples = std::string(WEAVE_SOURCE_DIR) + "/examples/lagriffoul/";
const std::string kData = std::string(WEAVE_SOURCE_DIR) + "/tests/data/lagriffoul/";

Problem clutter1() {
  LagriffoulImportOptions o;
  o.robot = "panda";
  return importLagriffoul(kExamples + "clutter_1.xml", kExamples + "clutter_pb1.pddl", o).problem;
}

// Distance from p to the boundary of the polygon.
double distanceToPolygon(const Vector2d& p, const std::vector<Vector2d>& poly) {
  double d = INFINITY;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    d = std::min(d, (a + t * (b - a) - p).norm());
  }
  return d;
}

TEST(BaseStations, InFrontOfTheTableReachingItsSurface) {
  const Problem p = clutter1();
  const Robot& panda = p.robots.at(0);
  const Region& top = *p.findRegion("table1_surface");
  const BaseStationOptions options;
  const BaseStationResult r = chooseBaseStations(p, panda, top, options, Clock::now() + std::chrono::seconds(120));
  ASSERT_FALSE(r.timed_out);
  ASSERT_FALSE(r.probes_W.empty());
  EXPECT_GT(r.candidates, 0);
  // table1 stands 0.2 m from the arena's wall: the stations behind it would leave the floor.
  EXPECT_GT(r.outside_candidates, 0);
  ASSERT_FALSE(r.stations.empty()) << r.candidates << " candidates, " << r.colliding_candidates << " colliding";
  EXPECT_LE(static_cast<int>(r.stations.size()), options.max_stations);

  // The robot at every station: outside the region, facing it, touching no obstacle.
  Problem statics = p;
  statics.objects.clear();
  ProblemScene ps = buildScene(statics);
  const geometry::IkCollisionCheck check = geometry::sceneCollisionCheck(ps.scene, ps.robots.at(0));
  const geometry::ToolFrame tool{panda.model->linkIndex("panda_grasptarget"), Isometry3d::Identity()};
  Vector2d center = Vector2d::Zero();
  for (const Vector2d& v : top.polygon_W_m) center += v / static_cast<double>(top.polygon_W_m.size());
  for (const BaseStation& s : r.stations) {
    const Vector2d xy = s.xyt.head<2>();
    EXPECT_FALSE(pointInPolygon(xy, top.polygon_W_m));
    EXPECT_NEAR(distanceToPolygon(xy, top.polygon_W_m), options.standoff_m, 1e-9);
    EXPECT_TRUE((xy.array() > p.floor_min_m.array()).all() && (xy.array() < p.floor_max_m.array()).all());
    EXPECT_GT(Vector2d(std::cos(s.xyt.z()), std::sin(s.xyt.z())).dot(center - xy), 0.0);
    ASSERT_EQ(s.reached.size(), s.q.size());
    ASSERT_FALSE(s.reached.empty());
    for (std::size_t k = 0; k < s.reached.size(); ++k) {
      // The base stayed at the station; the tool is at the probe, collision-free.
      EXPECT_TRUE(s.q[k].head<3>().isApprox(s.xyt, 1e-12));
      const Isometry3d X = geometry::toolPose(*panda.model, tool, s.q[k]);
      const Vector3d& probe = r.probes_W[s.reached[k]];
      EXPECT_LT((X.translation() - probe).norm(), 1e-3);
      EXPECT_LT(std::abs(X.linear().col(2).z()), 1e-2);  // approached horizontally
      EXPECT_TRUE(check(s.q[k]).empty());
    }
  }
  // The greedy cover adds new probes with every station.
  std::set<int> covered;
  for (const BaseStation& s : r.stations) {
    const std::size_t before = covered.size();
    covered.insert(s.reached.begin(), s.reached.end());
    EXPECT_GT(covered.size(), before);
  }

  // Deterministic.
  const BaseStationResult again = chooseBaseStations(p, panda, top, options, Clock::now() + std::chrono::seconds(120));
  ASSERT_EQ(again.stations.size(), r.stations.size());
  for (std::size_t i = 0; i < r.stations.size(); ++i) {
    EXPECT_EQ(again.stations[i].xyt, r.stations[i].xyt);
    EXPECT_EQ(again.stations[i].reached, r.stations[i].reached);
  }
}

TEST(BaseStations, IkAtAStationMovesTheArmOnly) {
  const Problem p = clutter1();
  const geometry::RobotModel& m = *p.robots.at(0).model;
  const geometry::ToolFrame tool{m.linkIndex("panda_grasptarget"), Isometry3d::Identity()};
  const Vector3d station(1.0, 0.5, 0.0);
  // A point 0.5 m in front of the base at table height is within the arm's reach.
  const Isometry3d near = horizontalApproach(Vector3d(1.5, 0.5, 0.6), station.head<2>());
  const geometry::IkResult ok =
      ikAtStation(m, tool, near, station, p.robots[0].q_start, {}, Clock::now() + std::chrono::seconds(30));
  ASSERT_EQ(ok.status, geometry::IkStatus::Solved) << ok.message;
  EXPECT_TRUE(ok.q.head<3>().isApprox(station, 1e-12));
  EXPECT_LT((geometry::toolPose(m, tool, ok.q).translation() - near.translation()).norm(), 1e-3);
  // 3 m away: with the base free IK would drive there; locked, it fails and the base stays.
  const Isometry3d far = horizontalApproach(Vector3d(4.0, 0.5, 0.6), station.head<2>());
  const geometry::IkResult no =
      ikAtStation(m, tool, far, station, p.robots[0].q_start, {}, Clock::now() + std::chrono::seconds(30));
  EXPECT_NE(no.status, geometry::IkStatus::Solved);
  EXPECT_TRUE(no.q.head<3>().isApprox(station, 1e-12));
}

TEST(BaseStations, StopsAtTheDeadline) {
  const Problem p = clutter1();
  const BaseStationResult r =
      chooseBaseStations(p, p.robots[0], *p.findRegion("table3_surface"), {}, Clock::now() - std::chrono::seconds(1));
  EXPECT_TRUE(r.timed_out);
  EXPECT_TRUE(r.stations.empty());
}

TEST(BaseStations, NeedsAPlanarBase) {
  LagriffoulImportOptions o;
  o.robot = "panda";
  const Problem fixed = importLagriffoul(kData + "small_scene.xml", kData + "small_problem.pddl", o).problem;
  EXPECT_THROW(chooseBaseStations(fixed, fixed.robots[0], fixed.regions[0], {}, Clock::now() + std::chrono::seconds(5)),
               geometry::GeometryError);
  EXPECT_THROW(ikAtStation(*fixed.robots[0].model, {fixed.robots[0].model->linkIndex("panda_grasptarget"), Isometry3d::Identity()},
                           Isometry3d::Identity(), Vector3d::Zero(), fixed.robots[0].q_start, {},
                           Clock::now() + std::chrono::seconds(5)),
               geometry::GeometryError);
}

}  // namespace
}  // namespace weave::placement_graph
