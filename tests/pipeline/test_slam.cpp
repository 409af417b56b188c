// The SLAM pipeline's plumbing: the modes, the config checks, and a short simulated run whose
// trajectory, graph and map are consistent with the front end it wraps.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "arbor/core/compact_cloud.hpp"
#include "arbor/core/voxel_grid.hpp"
#include "arbor/pipeline/slam.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"

namespace ap = arbor::pipeline;

TEST(SlamConfig, ModesAreThePapersMethods) {
  EXPECT_EQ(ap::SlamConfig::for_mode("loam").detector, ap::LoopDetectorKind::None);
  const ap::SlamConfig lego = ap::SlamConfig::for_mode("lego");
  EXPECT_EQ(lego.detector, ap::LoopDetectorKind::Euclidean);
  EXPECT_EQ(lego.verifier, ap::LoopVerifierKind::LegoIcp);
  // LeGO-LOAM's loop edge: a plain between-factor with the fitness as its variance, no kernel.
  EXPECT_TRUE(lego.loop_variance_from_fitness);
  EXPECT_EQ(lego.optimizer.loop_loss, arbor::backend::LossKind::None);
  const ap::SlamConfig sc = ap::SlamConfig::for_mode("sc-ndt-icp");
  EXPECT_EQ(sc.detector, ap::LoopDetectorKind::ScanContext);
  EXPECT_EQ(sc.verifier, ap::LoopVerifierKind::NdtIcp);
  EXPECT_FALSE(sc.loop_variance_from_fitness);
  EXPECT_EQ(sc.optimizer.loop_loss, arbor::backend::LossKind::Cauchy);
  EXPECT_FALSE(sc.ndt_icp.start_offsets_m.empty());  // the along-row starts of the verification
  EXPECT_THROW(ap::SlamConfig::for_mode("slam"), std::invalid_argument);
  EXPECT_EQ(ap::parse_loop_detector(ap::to_string(ap::LoopDetectorKind::Euclidean)),
            ap::LoopDetectorKind::Euclidean);
  EXPECT_EQ(ap::parse_loop_verifier("icp"), ap::LoopVerifierKind::LegoIcp);
  EXPECT_THROW(ap::parse_loop_verifier("gicp"), std::invalid_argument);
  ap::SlamConfig bad = sc;
  bad.loop_sigma_m = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = sc;
  bad.keyframe_leaf_m = std::nan("");
  EXPECT_THROW(ap::Slam{bad}, std::invalid_argument);
}

TEST(Slam, WithoutLoopsTheTrajectoryIsTheOdometryAndTheGraphItsKeyframes) {
  const arbor::sim::Scene scene = arbor::sim::build_scene(arbor::sim::scene_preset("vineyard"));
  arbor::sim::RouteConfig route;
  route.kind = arbor::sim::RouteKind::Short;
  const arbor::sim::RobotPath path(arbor::sim::route_waypoints(route.kind, scene.layout), route,
                                   scene.world.terrain(), 3);
  const arbor::sim::ScanSimulator simulator(scene.world, arbor::sim::lidar_preset("os1-64"), {});
  // Scan Context runs on every keyframe but nothing is old enough to be a loop in 6 s.
  ap::Slam slam(ap::SlamConfig::for_mode("sc-ndt-icp"));
  const double period = slam.config().frontend.sensor.scan_period_s();
  constexpr int kScans = 60;
  for (int k = 0; k < kScans; ++k) {
    const ap::SlamFrameResult r =
        slam.process(simulator.simulate(path, k * period, static_cast<std::uint64_t>(k)));
    EXPECT_TRUE(r.T_map_lidar.isApprox(r.frontend.T_world_lidar, 1e-12)) << k;
    EXPECT_TRUE(r.loops.empty());
  }
  slam.finish();
  const arbor::Trajectory traj = slam.trajectory(), odom = slam.odometry();
  ASSERT_EQ(traj.size(), static_cast<std::size_t>(kScans));
  ASSERT_EQ(odom.size(), traj.size());
  for (std::size_t i = 0; i < traj.size(); ++i) EXPECT_TRUE(traj.poses[i].isApprox(odom.poses[i], 1e-9)) << i;
  EXPECT_GE(slam.keyframes().size(), 3u);  // 6 s at 0.5-1 m/s, one per metre
  EXPECT_EQ(slam.graph().size(), slam.keyframes().size());
  EXPECT_EQ(slam.graph().edges().size(), slam.keyframes().size() - 1);
  EXPECT_TRUE(slam.loops().empty());
  EXPECT_EQ(slam.optimizations(), 0u);
  for (const auto& kf : slam.keyframes()) EXPECT_GT(kf.cloud->size(), 1000u);
  const arbor::PointCloud map = slam.map();
  EXPECT_GT(map.size(), slam.keyframes().front().cloud->size());
  // The map is in the frame of the first scan, within the sensor's reach of the path.
  for (const auto& p : map.points) ASSERT_LT(p.head<2>().norm(), 130.0f);
  // Built tile by tile, it is the one voxel grid of every keyframe's placed points (the tiles of
  // 32 m from the origin cut this map, which spans both signs of x and y).
  arbor::PointCloud placed;
  for (std::size_t k = 0; k < slam.keyframes().size(); ++k) {
    const Eigen::Isometry3f T = slam.graph().node(k).pose.cast<float>();
    const arbor::CompactCloud& c = *slam.keyframes()[k].cloud;
    for (std::size_t i = 0; i < c.size(); ++i) {
      placed.points.push_back(T * c.point(i));
      placed.intensity.push_back(c.intensity(i));
    }
  }
  arbor::PointCloud reference = arbor::voxel_downsample(placed, slam.config().map_leaf_m);
  ASSERT_EQ(map.size(), reference.size());
  ASSERT_EQ(map.intensity.size(), map.size());
  const auto sorted = [](const arbor::PointCloud& c) {
    std::vector<std::array<float, 4>> v;
    for (std::size_t i = 0; i < c.size(); ++i)
      v.push_back({c.points[i].x(), c.points[i].y(), c.points[i].z(), c.intensity[i]});
    std::sort(v.begin(), v.end());
    return v;
  };
  EXPECT_EQ(sorted(map), sorted(reference));
  bool negative = false, positive = false;
  for (const auto& p : map.points) (p.x() < 0.0f ? negative : positive) = true;
  EXPECT_TRUE(negative && positive);
}

// A keyframe keeps at most keyframe_max_points of its voxels, spread over the whole scan (its
// extent and its intensities kept), and all of them under the bound.
TEST(KeyframeCloud, KeepsAtMostTheBoundEvenlyOverTheScan) {
  arbor::PointCloud scan;
  for (int a = 0; a < 3600; ++a)
    for (int r = 1; r <= 10; ++r) {
      const double t = a * M_PI / 1800.0;
      scan.points.emplace_back(static_cast<float>(2.0 * r * std::cos(t)),
                               static_cast<float>(2.0 * r * std::sin(t)), 0.0f);
      scan.intensity.push_back(static_cast<float>(r) / 10.0f);
    }
  scan.points.emplace_back(std::nanf(""), 0.0f, 0.0f);
  scan.intensity.push_back(0.5f);
  const arbor::PointCloud all = ap::keyframe_cloud(scan, 0.2);
  ASSERT_GT(all.size(), 4000u);
  EXPECT_EQ(ap::keyframe_cloud(scan, 0.2, all.size() + 10).size(), all.size());
  const arbor::PointCloud kept = ap::keyframe_cloud(scan, 0.2, 2000);
  ASSERT_EQ(kept.size(), 2000u);
  ASSERT_EQ(kept.intensity.size(), kept.size());
  // Every quadrant and every ring still there.
  int quadrant[4] = {0, 0, 0, 0};
  std::vector<int> ring(11, 0);
  for (const auto& p : kept.points) {
    ASSERT_TRUE(p.allFinite());
    ++quadrant[(p.x() >= 0 ? 0 : 1) + (p.y() >= 0 ? 0 : 2)];
    ++ring[static_cast<std::size_t>(std::lround(p.head<2>().norm() / 2.0))];
  }
  for (const int q : quadrant) EXPECT_GT(q, 300);
  for (int r = 1; r <= 10; ++r) EXPECT_GT(ring[static_cast<std::size_t>(r)], 20) << r;
}
