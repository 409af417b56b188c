// The local map's memory bound along a long route: keyframes and tree sizes stay capped by the
// config, however many keyframes are added, both for LocalMap on its own and for the map that
// ScanToMapMapping grows from scans. No simulator: synthetic points along a straight line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <utility>
#include <vector>

#include "arbor/frontend/local_map.hpp"
#include "arbor/frontend/mapping.hpp"

namespace af = arbor::frontend;

namespace {

Eigen::Isometry3d at_x(double x_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x_m, 0.0, 1.0);
  return T;
}

// `n` world points scattered in a 6 m cube around the keyframe's position.
std::vector<Eigen::Vector3f> scatter(const Eigen::Isometry3d& T_world_lidar, int n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  const Eigen::Vector3f c = T_world_lidar.translation().cast<float>();
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < n; ++i) points.push_back(c + Eigen::Vector3f(u(rng), u(rng), u(rng)));
  return points;
}

// Every kept keyframe lies within radius_m of the newest one and every tree point near a kept
// keyframe, so the trees were rebuilt from the kept keyframes only.
void expect_within_radius(const af::LocalMap& map, double spread_m) {
  const Eigen::Vector3d newest = map.keyframes().back().T_world_lidar.translation();
  for (const auto& k : map.keyframes())
    ASSERT_LE((k.T_world_lidar.translation() - newest).norm(), map.config().radius_m);
  const double reach_m = map.config().radius_m + spread_m;
  for (const std::vector<Eigen::Vector3f>* tree : {&map.edge_tree().points(), &map.surf_tree().points()})
    for (const Eigen::Vector3f& p : *tree) ASSERT_LE((p.cast<double>() - newest).norm(), reach_m);
}

}  // namespace

// 500 keyframes 2 m apart (1 km): with the defaults the 50 m radius binds (26 keyframes), with a
// cap of 10 keyframes the count does.
TEST(LocalMapBounds, KeyframesAndTreesStayBoundedAlongOneKilometre) {
  constexpr int kKeyframes = 500, kEdges = 100, kSurfs = 250;
  constexpr double kStepM = 2.0, kSpreadM = 3.0 * 1.7321;  // the cube's half diagonal
  for (const int max_keyframes : {50, 10}) {
    af::LocalMapConfig config;
    config.max_keyframes = max_keyframes;
    af::LocalMap map(config);
    std::mt19937 rng(7);
    const auto within_radius = static_cast<std::size_t>(config.radius_m / kStepM) + 1;
    const std::size_t cap = std::min(within_radius, static_cast<std::size_t>(max_keyframes));
    for (int k = 0; k < kKeyframes; ++k) {
      af::MapKeyframe kf;
      kf.T_world_lidar = at_x(kStepM * k);
      kf.edges = scatter(kf.T_world_lidar, kEdges, rng);
      kf.surfs = scatter(kf.T_world_lidar, kSurfs, rng);
      map.add_keyframe(std::move(kf));
      ASSERT_EQ(map.num_keyframes(), std::min(static_cast<std::size_t>(k) + 1, cap)) << k;
      ASSERT_LE(map.edge_tree().size(), static_cast<std::size_t>(config.max_keyframes) * kEdges) << k;
      ASSERT_LE(map.surf_tree().size(), static_cast<std::size_t>(config.max_keyframes) * kSurfs) << k;
      ASSERT_LE(map.edge_tree().size(), map.num_keyframes() * kEdges) << k;
      ASSERT_LE(map.surf_tree().size(), map.num_keyframes() * kSurfs) << k;
    }
    EXPECT_EQ(map.num_keyframes(), cap);
    EXPECT_DOUBLE_EQ(map.keyframes().back().T_world_lidar.translation().x(), kStepM * (kKeyframes - 1));
    EXPECT_DOUBLE_EQ(map.keyframes().front().T_world_lidar.translation().x(),
                     kStepM * static_cast<double>(kKeyframes - static_cast<int>(cap)));
    // Sparse points in 0.2 / 0.4 m voxels: most survive, so the map is not trivially empty.
    EXPECT_GT(map.edge_tree().size(), cap * kEdges / 2);
    EXPECT_GT(map.surf_tree().size(), cap * kSurfs / 2);
    expect_within_radius(map, kSpreadM);
  }
}

namespace {

// A corridor along +x: ground (z = 0), walls at y = -6 and y = +7, and poles every 5 m alternating
// between the two sides: every direction is constrained, wherever the robot is on the line.
af::FeatureSet corridor_scan(const Eigen::Isometry3d& T_world_lidar, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Isometry3d T_lidar_world = T_world_lidar.inverse();
  const double x0 = T_world_lidar.translation().x();
  af::FeatureSet f;
  auto add = [&](std::vector<af::FeaturePoint>& set, const Eigen::Vector3d& p_world) {
    af::FeaturePoint fp;
    fp.p = (T_lidar_world * p_world).cast<float>();
    set.push_back(fp);
  };
  constexpr double kReachM = 20.0;
  for (int i = 0; i < 600; ++i) add(f.less_flat, {x0 + kReachM * u(rng), 5.0 * u(rng), 0.0});
  for (int i = 0; i < 300; ++i) add(f.less_flat, {x0 + kReachM * u(rng), -6.0, 1.5 + 1.5 * u(rng)});
  for (int i = 0; i < 300; ++i) add(f.less_flat, {x0 + kReachM * u(rng), 7.0, 1.5 + 1.5 * u(rng)});
  const int first_pole = static_cast<int>(std::floor((x0 - kReachM) / 5.0));
  for (int pole = first_pole; pole <= first_pole + static_cast<int>(2 * kReachM / 5.0) + 1; ++pole) {
    const double y = (pole % 2 == 0) ? 4.0 : -4.5;
    for (int i = 0; i < 20; ++i) add(f.less_sharp, {5.0 * pole, y, 1.5 + 1.5 * u(rng)});
  }
  return f;
}

}  // namespace

// 120 scans 1.5 m apart (180 m, each a keyframe at the 1 m threshold): the map holds at most
// max_keyframes of them, all within radius_m of the newest, and its trees no more points than those
// keyframes' scans had.
TEST(LocalMapBounds, ScanToMapMappingKeepsTheMapBoundedAlongALine) {
  af::MappingConfig config;
  config.local_map.max_keyframes = 12;
  config.local_map.radius_m = 30.0;
  af::ScanToMapMapping mapping(config);
  std::mt19937 rng(3);
  constexpr int kScans = 120;
  constexpr double kStepM = 1.5;
  int keyframes_added = 0;
  std::size_t max_edges = 0, max_surfs = 0;
  for (int k = 0; k < kScans; ++k) {
    const Eigen::Isometry3d truth = at_x(kStepM * k);
    const af::FeatureSet scan = corridor_scan(truth, rng);
    max_edges = std::max(max_edges, scan.less_sharp.size());
    max_surfs = std::max(max_surfs, scan.less_flat.size());
    const af::MappingResult r = mapping.process(scan, truth);
    ASSERT_TRUE(r.registered) << k << ": " << r.warning;
    ASSERT_LT((r.T_world_lidar.translation() - truth.translation()).norm(), 0.05) << k;
    keyframes_added += r.is_keyframe ? 1 : 0;
    const af::LocalMap& map = mapping.local_map();
    ASSERT_LE(map.num_keyframes(), static_cast<std::size_t>(config.local_map.max_keyframes)) << k;
    ASSERT_LE(map.edge_tree().size(), map.num_keyframes() * max_edges) << k;
    ASSERT_LE(map.surf_tree().size(), map.num_keyframes() * max_surfs) << k;
  }
  // The cap was reached long ago and the map did not grow with the route.
  EXPECT_GE(keyframes_added, kScans - 1);
  EXPECT_EQ(mapping.local_map().num_keyframes(), static_cast<std::size_t>(config.local_map.max_keyframes));
  expect_within_radius(mapping.local_map(), 22.0);
}
