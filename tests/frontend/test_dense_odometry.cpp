// The dense front end's parts: the voxel Gaussians of its map, and its registration on synthetic
// scenes where the answer is known (a corridor it cannot resolve along, a room it can).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <utility>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/frontend/dense_odometry.hpp"
#include "arbor/frontend/gaussian_voxel_map.hpp"

namespace af = arbor::frontend;

namespace {

// Points on the planes of a corridor, seen from `sensor` (world frame; within 30 m of it): the floor
// z = -1.23, walls y = +-2.13 along x, and, when `end_wall`, a wall x = 12.37 across the corridor.
arbor::PointCloud corridor_scan(const Eigen::Vector3d& sensor, bool end_wall, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  arbor::PointCloud scan;
  const auto add = [&](const Eigen::Vector3d& world) {
    const Eigen::Vector3d local = world - sensor;
    if (local.norm() > 30.0) return;
    scan.points.push_back((local + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))).cast<float>());
  };
  constexpr double half = 2.0;  // the corridor is 4.26 m wide; no plane lies on a voxel boundary
  for (int i = 0; i < 60000; ++i) {
    const double x = sensor.x() + 30.0 * u(rng);
    add({x, half + 0.13, 1.5 * u(rng) + 0.27});
    add({x, -half - 0.13, 1.5 * u(rng) + 0.27});
    add({x, half * u(rng), -1.23});
    if (end_wall && i % 2 == 0) add({12.37, half * u(rng), 1.5 * u(rng) + 0.27});
  }
  return scan;
}

Eigen::Isometry3d at(double x, double y = 0.0, double yaw = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

}  // namespace

TEST(GaussianVoxelMap, AVoxelOnAPlaneHasThePlaneAsItsShape) {
  af::GaussianVoxelMapConfig config;
  config.voxel_m = 1.0;
  config.max_points = 1000;
  af::GaussianVoxelMap map(config);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  std::vector<Eigen::Vector3d> points;
  const Eigen::Vector3d normal = Eigen::Vector3d(1.0, 0.0, 1.0).normalized();
  for (int i = 0; i < 400; ++i) {
    Eigen::Vector3d p(u(rng), u(rng), 0.5);
    p.z() = 0.5 - (p.x() - 0.5);  // the plane x + z = 1 through the voxel's centre
    points.push_back(p);
  }
  points.push_back(Eigen::Vector3d::Constant(std::nan("")));  // skipped
  map.add(points);
  ASSERT_EQ(map.size(), 1u);
  const af::VoxelShape* s = map.nearest({0.5, 0.5, 0.5}, 0.5);
  ASSERT_NE(s, nullptr);
  EXPECT_LT(std::abs(std::abs(s->normal.dot(normal)) - 1.0), 1e-9);
  EXPECT_NEAR(s->mean.x() + s->mean.z(), 1.0, 1e-9);
  // Along the normal a thousand times stiffer than along the plane, and in metres there.
  EXPECT_NEAR(normal.dot(s->information * normal), 1.0, 1e-9);
  const Eigen::Vector3d along(0.0, 1.0, 0.0);
  EXPECT_NEAR(along.dot(s->information * along), 1e-3, 1e-9);
  // Beyond the distance asked, or in a voxel far away, there is nothing.
  EXPECT_EQ(map.nearest({0.5, 0.5, 2.5}, 0.5), nullptr);
  EXPECT_EQ(map.nearest({5.5, 0.5, 0.5}, 10.0), nullptr);
}

// The flat table through growth, dropping and re-growth, and the cached lookup of registration:
// every query answers as a brute-force search over the voxels does, cache or none.
TEST(GaussianVoxelMap, CachedLookupsAgreeWithABruteForceSearch) {
  af::GaussianVoxelMapConfig config;
  config.voxel_m = 0.5;
  config.min_points = 3;
  config.radius_m = 6.0;
  af::GaussianVoxelMap map(config);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-8.0, 8.0);
  for (int round = 0; round < 3; ++round) {
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 20000; ++i) points.push_back({u(rng), u(rng), 0.1 * u(rng)});
    map.add(points);
    if (round == 1) map.remove_far(Eigen::Vector3d(1.0, 0.0, 0.0));
  }
  ASSERT_GT(map.size(), 1000u);
  // The usable voxels' means, by walking every index the points could have reached.
  std::vector<std::pair<arbor::VoxelIndex, const af::VoxelShape*>> all;
  for (int x = -17; x <= 17; ++x)
    for (int y = -17; y <= 17; ++y)
      for (int z = -3; z <= 2; ++z) {
        af::VoxelCandidates c;
        const arbor::VoxelIndex key{x, y, z};
        map.gather(key, c);
        arbor::VoxelIndex holder;  // a voxel's mean lies inside it: the first candidate is key's own
        if (c.count > 0 && map.index_of(c.shapes[0]->mean, holder) && holder == key)
          all.push_back({key, c.shapes[0]});
      }
  std::vector<af::VoxelCandidates> caches(200);
  std::size_t found = 0;
  for (int step = 0; step < 20; ++step)
    for (std::size_t i = 0; i < caches.size(); ++i) {
      const Eigen::Vector3d q(0.5 * u(rng) + 0.01 * step, 0.5 * u(rng), 0.02 * u(rng));
      const af::VoxelShape* cached = map.nearest(q, 0.4, caches[i]);
      EXPECT_EQ(cached, map.nearest(q, 0.4));
      arbor::VoxelIndex c;
      ASSERT_TRUE(map.index_of(q, c));
      const af::VoxelShape* brute = nullptr;
      double best = 0.4 * 0.4;
      for (const auto& [key, shape] : all) {
        const int manhattan = std::abs(key.x - c.x) + std::abs(key.y - c.y) + std::abs(key.z - c.z);
        const double d2 = (shape->mean - q).squaredNorm();
        if (manhattan <= 1 && (d2 < best || (!brute && d2 <= best))) {
          best = d2;
          brute = shape;
        }
      }
      if (brute)
        EXPECT_EQ(cached->mean, brute->mean) << "query " << q.transpose();
      else
        EXPECT_EQ(cached, nullptr);
      found += cached != nullptr;
    }
  EXPECT_GT(found, 1000u);
}

// Voxels no scan has seen over max_age_m of travel are dropped; seeing a full voxel (it takes no
// more points) still counts as seeing it.
TEST(GaussianVoxelMap, VoxelsNotSeenForMaxAgeOfTravelAreDropped) {
  af::GaussianVoxelMapConfig config;
  config.voxel_m = 1.0;
  config.max_points = 5;
  config.min_points = 3;
  config.max_age_m = 100.0;
  af::GaussianVoxelMap map(config);
  const auto cluster = [](double x) {
    std::vector<Eigen::Vector3d> p;
    for (int i = 0; i < 5; ++i) p.push_back({x + 0.1 + 0.15 * i, 0.2 + 0.1 * (i % 2), 0.5});
    return p;
  };
  map.add(cluster(0.0), 0.0);  // full at once
  map.add(cluster(3.0), 0.0);
  map.add(cluster(0.0), 60.0);  // seen again, full: no point taken
  map.remove_far(Eigen::Vector3d::Zero(), 150.0);
  EXPECT_EQ(map.size(), 1u);  // the one at x = 3 was last seen 150 m of travel ago
  EXPECT_NE(map.nearest({0.4, 0.2, 0.5}, 1.0), nullptr);
  map.remove_far(Eigen::Vector3d::Zero(), 161.0);
  EXPECT_TRUE(map.empty());
  af::GaussianVoxelMapConfig bad = config;
  bad.max_age_m = -1.0;
  EXPECT_THROW(af::GaussianVoxelMap{bad}, std::invalid_argument);
}

TEST(GaussianVoxelMap, VoxelsStopAtTheirCapAndFarOnesAreDropped) {
  af::GaussianVoxelMapConfig config;
  config.voxel_m = 1.0;
  config.max_points = 10;
  config.min_points = 5;
  config.radius_m = 20.0;
  af::GaussianVoxelMap map(config);
  std::vector<Eigen::Vector3d> near, far;
  for (int i = 0; i < 4; ++i) near.push_back({0.1 + 0.2 * i, 0.2 * (i % 2), 0.3});
  map.add(near);
  EXPECT_EQ(map.usable(), 0u);  // 4 < min_points
  near.assign({{0.5, 0.5, 0.3}, {0.7, 0.1, 0.3}});
  map.add(near);
  EXPECT_EQ(map.usable(), 1u);
  const Eigen::Vector3d before = map.nearest({0.5, 0.5, 0.5}, 1.0)->mean;
  std::vector<Eigen::Vector3d> more(20, Eigen::Vector3d(0.9, 0.9, 0.9));
  map.add(more);  // only 4 of them fit
  const Eigen::Vector3d after = map.nearest({0.5, 0.5, 0.5}, 1.0)->mean;
  EXPECT_NEAR(after.x(), (before.x() * 6 + 0.9 * 4) / 10.0, 1e-12);
  for (int i = 0; i < 6; ++i) far.push_back({50.0 + 0.1 * i, 0.1 * (i % 3), 0.0});
  map.add(far);
  EXPECT_EQ(map.size(), 2u);
  map.remove_far(Eigen::Vector3d::Zero());
  EXPECT_EQ(map.size(), 1u);
  EXPECT_THROW(af::GaussianVoxelMap(af::GaussianVoxelMapConfig{0.0}), std::invalid_argument);
}

TEST(DenseOdometry, ACorridorIsDetectedAndHeldAtThePredictionAlongIt) {
  af::DenseOdometry odometry({}, 0.5, 30.0);
  odometry.process(corridor_scan({0, 0, 0}, false, 1), Eigen::Isometry3d::Identity());
  // The sensor moved 1.0 m along the corridor; the prediction says 0.7 m and is 5 cm and 1 deg off
  // across it. Along the corridor every scan looks the same: the prediction has to stand there.
  const af::DenseResult r = odometry.process(corridor_scan({1.0, 0, 0}, false, 2), at(0.7, 0.05, 0.0175));
  ASSERT_TRUE(r.registered) << r.warning;
  EXPECT_TRUE(r.degenerate);
  EXPECT_NEAR(r.T_world_lidar.translation().x(), 0.7, 0.01);
  EXPECT_NEAR(r.T_world_lidar.translation().y(), 0.0, 0.01);
  EXPECT_NEAR(r.T_world_lidar.translation().z(), 0.0, 0.01);
  EXPECT_LT(arbor::rotation_angle_rad(r.T_world_lidar.linear()), 0.002);
}

TEST(DenseOdometry, AWallAcrossTheCorridorFixesThePositionAlongIt) {
  af::DenseOdometry odometry({}, 0.5, 30.0);
  odometry.process(corridor_scan({0, 0, 0}, true, 1), Eigen::Isometry3d::Identity());
  const af::DenseResult r = odometry.process(corridor_scan({1.0, 0, 0}, true, 2), at(0.7, 0.05, 0.0175));
  ASSERT_TRUE(r.registered) << r.warning;
  EXPECT_FALSE(r.degenerate);
  EXPECT_NEAR(r.T_world_lidar.translation().x(), 1.0, 0.01);
  EXPECT_NEAR(r.T_world_lidar.translation().y(), 0.0, 0.01);
  EXPECT_LT(arbor::rotation_angle_rad(r.T_world_lidar.linear()), 0.002);
}

TEST(DenseOdometry, RefusesBadInput) {
  af::DenseOdometry odometry;
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_THROW(odometry.process(arbor::PointCloud{}, bad), std::invalid_argument);
  const af::DenseResult empty = odometry.process(arbor::PointCloud{}, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(empty.registered);
  EXPECT_FALSE(empty.warning.empty());
  af::DenseConfig config;
  config.source_leaf_m = -1.0;
  EXPECT_THROW(af::DenseOdometry{config}, std::invalid_argument);
  EXPECT_THROW(af::DenseOdometry({}, 5.0, 1.0), std::invalid_argument);
}
