// The localiser in a map built in the same process: a later drive over the mapped ground (other
// sensor noise) is fixed without a pose and tracked in the map's frame; a place the map does not
// cover is never fixed; the thread count does not change a pose.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <memory>

#include "arbor/pipeline/localizer.hpp"
#include "arbor/pipeline/map_session.hpp"
#include "arbor/pipeline/slam.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"

namespace arbor::pipeline {
namespace {

struct Drive {
  sim::Scene scene = sim::build_scene(sim::scene_preset("vineyard"));
  sim::RouteConfig route;
  std::unique_ptr<sim::RobotPath> path;
  std::unique_ptr<sim::ScanSimulator> simulator;
  Drive() {
    route.kind = sim::RouteKind::Short;
    path = std::make_unique<sim::RobotPath>(sim::route_waypoints(route.kind, scene.layout), route,
                                            scene.world.terrain(), 3);
    simulator =
        std::make_unique<sim::ScanSimulator>(scene.world, sim::lidar_preset("os1-64"), sim::ScanSimConfig{});
  }
  // The scan at time t with the noise of `seed` (another seed: another day's sensor noise).
  PointCloud scan(double t, std::uint64_t seed) const { return simulator->simulate(*path, t, seed); }
  // The true pose at t in the map's frame (the first scan's).
  Eigen::Isometry3d truth(double t) const { return path->pose(0.0).inverse() * path->pose(t); }
};

const Drive& drive() {
  static const Drive d;
  return d;
}

// The first 20 s of the drive mapped (about 15 m of the alley).
const io::MapBundle& bundle() {
  static const io::MapBundle b = [] {
    Slam slam(SlamConfig::for_mode("sc-ndt-icp"));
    for (int k = 0; k < 200; ++k) slam.process(drive().scan(0.1 * k, static_cast<std::uint64_t>(k)));
    slam.finish();
    return make_map_bundle(slam, slam.trajectory());
  }();
  return b;
}

std::vector<LocalizerFrame> localise(double from_s, int scans) {
  Localizer localizer(bundle(), LocalizerConfig{});
  std::vector<LocalizerFrame> out;
  for (int k = 0; k < scans; ++k) {
    const double t = from_s + 0.1 * k;
    out.push_back(localizer.process(drive().scan(t, 100000 + static_cast<std::uint64_t>(k))));
  }
  return out;
}

TEST(Localizer, FixesALaterDriveWithoutAPoseAndTracksItInTheMapFrame) {
  const std::vector<LocalizerFrame> frames = localise(6.0, 60);
  int first_fix = -1, tracked = 0;
  double worst_m = 0.0;
  for (int k = 0; k < static_cast<int>(frames.size()); ++k) {
    if (frames[k].status != LocalizerStatus::Tracking) {
      EXPECT_EQ(first_fix, -1) << "lost at scan " << k << ": " << frames[k].note;
      continue;
    }
    if (first_fix < 0) first_fix = k;
    ++tracked;
    const Eigen::Vector3d error =
        frames[k].T_map_lidar.translation() - drive().truth(6.0 + 0.1 * k).translation();
    worst_m = std::max(worst_m, error.norm());
  }
  ASSERT_GE(first_fix, 0) << frames.back().note;
  EXPECT_LE(first_fix, 10) << "two tries half a second apart confirm the fix";
  EXPECT_TRUE(frames[first_fix].fixed_here);
  EXPECT_GE(tracked, 50);
  EXPECT_LT(worst_m, 0.25);
}

TEST(Localizer, NeverFixesWhereTheMapDoesNotReach) {
  // 70 s on: the far end of the route, 40 m and more from anything mapped.
  for (const LocalizerFrame& f : localise(70.0, 30))
    EXPECT_NE(f.status, LocalizerStatus::Tracking) << f.stamp_s;
}

TEST(Localizer, GivesTheSamePosesOnOneThreadAndOnTwo) {
  std::vector<LocalizerFrame> one, two;
  {
    const tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = localise(6.0, 25);
  }
  {
    const tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = localise(6.0, 25);
  }
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].status, two[k].status) << k;
    EXPECT_TRUE(one[k].T_map_lidar.matrix() == two[k].T_map_lidar.matrix()) << k;
  }
}

TEST(Localizer, AnInitialPoseOnTheMapIsTakenAndOneOffItIsNot) {
  Localizer on(bundle(), LocalizerConfig{});
  on.set_initial_pose(drive().truth(6.0));
  const LocalizerFrame f = on.process(drive().scan(6.0, 7));
  EXPECT_EQ(f.status, LocalizerStatus::Tracking);
  EXPECT_LT((f.T_map_lidar.translation() - drive().truth(6.0).translation()).norm(), 0.2);
  Localizer off(bundle(), LocalizerConfig{});
  Eigen::Isometry3d wrong = drive().truth(6.0);
  wrong.translation().x() += 6.0;
  wrong.translation().y() += 20.0;
  off.set_initial_pose(wrong);
  EXPECT_NE(off.process(drive().scan(6.0, 7)).status, LocalizerStatus::Tracking);
}

TEST(LocalizerConfig, ValidateNamesTheField) {
  LocalizerConfig c;
  c.min_fix_map_score = 1.5;
  try {
    c.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("min_fix_map_score"), std::string::npos);
  }
  EXPECT_THROW(Localizer(io::MapBundle{}, LocalizerConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace arbor::pipeline
