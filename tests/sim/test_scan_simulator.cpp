#include "arbor/sim/scan_simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>
#include <vector>
#include "test_constants.hpp"

namespace arbor::sim {
namespace {

using ::arbor::test::kPi;

Terrain flat_terrain_no_waves() {
  TerrainConfig config;
  config.amplitude_m = 0.0f;
  config.waves = 0;
  return Terrain(config, 1, Eigen::AlignedBox2f(Eigen::Vector2f(-60, -60), Eigen::Vector2f(60, 60)), {});
}

Box wall(float cx, float cy, float half_x, float half_y, Material material = Material::Concrete) {
  return Box{Eigen::Vector3f(cx, cy, 15.0f), Eigen::Vector3f(half_x, half_y, 20.0f), 0.0f, material};
}

// Flat ground closed by four 35 m high walls whose inner faces are 30 m from the origin.
Solids enclosure() {
  Solids s;
  s.boxes = {wall(30.5f, 0, 0.5f, 31), wall(-30.5f, 0, 0.5f, 31), wall(0, 30.5f, 31, 0.5f),
             wall(0, -30.5f, 31, 0.5f)};
  return s;
}

LidarModel noise_free(const std::string& preset) {
  LidarModel m = lidar_preset(preset);
  m.range_noise_sigma_m = 0.0f;
  m.intensity_noise_sigma = 0.0f;
  m.dropout_probability = 0.0f;
  m.mixed_pixel_probability = 0.0f;
  return m;
}

Eigen::Isometry3d lidar_at(double x, double y, double z, double yaw = 0.0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << x, y, z;
  return T;
}

int column_of(const PointCloud& cloud, std::size_t i, const LidarModel& m) {
  return static_cast<int>(std::lround(cloud.time_s[i] * m.rate_hz * static_cast<float>(m.columns)));
}

double elevation_deg(const Eigen::Vector3f& p) {
  return std::atan2(static_cast<double>(p.z()), std::hypot(p.x(), p.y())) * 180.0 / kPi;
}

TEST(ScanSimulator, BeamPatternMatchesEveryPreset) {
  const World world(flat_terrain_no_waves(), enclosure());
  for (const auto& name : lidar_preset_names()) {
    const LidarModel m = noise_free(name);
    const ScanSimulator sim(world, m, ScanSimConfig{});
    const PointCloud cloud = sim.simulate_at(lidar_at(0.3, -0.2, 1.0), 0.0, 0);
    ASSERT_TRUE(cloud.channels_consistent());
    // Every pixel returns, but those of beams that look up over the enclosure's walls (OS0's, up to
    // 45 deg).
    const auto low_rings = static_cast<std::size_t>(
        std::count_if(m.elevation_deg.begin(), m.elevation_deg.end(), [](float e) { return e <= 22.5f; }));
    ASSERT_GE(cloud.size(), low_rings * static_cast<std::size_t>(m.columns)) << name;
    if (low_rings == m.rings()) {
      ASSERT_EQ(cloud.size(), m.rings() * static_cast<std::size_t>(m.columns)) << name;
    }
    std::vector<double> sum(m.rings(), 0.0), worst(m.rings(), 0.0);
    std::vector<int> count(m.rings(), 0);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const std::uint16_t r = cloud.ring[i];
      ASSERT_LT(r, m.rings());
      const double e = elevation_deg(cloud.points[i]);
      sum[r] += e;
      ++count[r];
      worst[r] = std::max(worst[r], std::abs(e - static_cast<double>(m.elevation_deg[r])));
    }
    for (std::size_t r = 0; r < m.rings(); ++r) {
      if (m.elevation_deg[r] <= 22.5f) {
        EXPECT_EQ(count[r], m.columns) << name << " ring " << r;
      }
      if (count[r] == 0) continue;
      EXPECT_NEAR(sum[r] / count[r], m.elevation_deg[r], 0.01) << name << " ring " << r;
      EXPECT_LT(worst[r], 0.01) << name << " ring " << r;
    }
  }
}

TEST(ScanSimulator, ColumnsAreInFiringOrderClockwiseFromBehind) {
  const World world(flat_terrain_no_waves(), enclosure());
  const LidarModel m = noise_free("vlp-16");
  const ScanSimulator sim(world, m, ScanSimConfig{});
  const PointCloud cloud = sim.simulate_at(lidar_at(0, 0, 1.0), 12.5, 0);
  EXPECT_DOUBLE_EQ(cloud.stamp_s, 12.5);
  EXPECT_EQ(cloud.height, 1u);
  EXPECT_EQ(cloud.width, cloud.size());
  for (std::size_t i = 1; i < cloud.size(); ++i) {
    ASSERT_GE(cloud.time_s[i], cloud.time_s[i - 1]);
    if (cloud.time_s[i] == cloud.time_s[i - 1]) {
      ASSERT_GT(cloud.ring[i], cloud.ring[i - 1]);
    }
  }
  EXPECT_GE(cloud.time_s.front(), 0.0f);
  EXPECT_LT(cloud.time_s.back(), 0.1f);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int c = column_of(cloud, i, m);
    const double azimuth = std::atan2(cloud.points[i].y(), cloud.points[i].x());
    EXPECT_NEAR(std::remainder(azimuth - m.column_azimuth_rad(c), 2.0 * kPi), 0.0, 1e-4) << c;
  }
}

TEST(ScanSimulator, RangeNoiseHasTheModelsSigma) {
  Solids s = enclosure();
  s.boxes.push_back(wall(10.5f, 0, 0.5f, 8));  // a flat wall, its face at x = 10
  const World world(flat_terrain_no_waves(), s);
  LidarModel m = noise_free("os1-64");
  m.range_noise_sigma_m = 0.025f;
  const ScanSimulator sim(world, m, ScanSimConfig{});
  const PointCloud cloud = sim.simulate_at(lidar_at(0, 0, 1.0), 0.0, 3);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (const auto& p : cloud.points) {
    const Eigen::Vector3d d = p.cast<double>().normalized();
    if (d.x() < 0.8 || std::abs(p.x() - 10.0f) > 0.3f || std::abs(p.y()) > 7.0f || p.z() < -0.5f) continue;
    const double residual = p.cast<double>().norm() - 10.0 / d.x();
    sum += residual;
    sum2 += residual * residual;
    ++n;
  }
  ASSERT_GT(n, 1000);
  const double mean = sum / n;
  const double sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sigma, 0.025, 0.2 * 0.025);
  EXPECT_NEAR(mean, 0.0, 4.0 * 0.025 / std::sqrt(n));
}

TEST(ScanSimulator, DropoutsLoseTheirShareOfReturns) {
  const World world(flat_terrain_no_waves(), enclosure());
  LidarModel m = noise_free("os1-64");
  m.dropout_probability = 0.2f;
  const ScanSimulator sim(world, m, ScanSimConfig{});
  const PointCloud cloud = sim.simulate_at(lidar_at(0, 0, 1.0), 0.0, 0);
  const double kept = static_cast<double>(cloud.size()) / (64.0 * 1024.0);
  EXPECT_NEAR(kept, 0.8, 0.01);
}

TEST(ScanSimulator, LeavesReturnWithTheirProbability) {
  Solids s = enclosure();
  s.spheres.push_back(Sphere{Eigen::Vector3f(8, 0, 1), 3.0f, Material::Leaf});
  const World world(flat_terrain_no_waves(), s);
  LidarModel m = noise_free("os1-64");
  m.leaf_return_probability = 0.55f;
  const ScanSimulator sim(world, m, ScanSimConfig{});
  const PointCloud cloud = sim.simulate_at(lidar_at(0, 0, 1.0), 0.0, 0);
  int on_leaf = 0, through = 0;
  for (const auto& p : cloud.points) {
    const Eigen::Vector3d d = p.cast<double>().normalized();
    // Level or rising rays (they cannot meet the ground) whose line meets the sphere well inside
    // its outline (its centre is 8 m ahead at sensor height).
    const Eigen::Vector3d c(8, 0, 0);
    if ((c - d * c.dot(d)).norm() > 2.8 || d.x() < 0.0 || d.z() < 0.0) continue;
    (p.norm() < 11.5f ? on_leaf : through) += 1;
  }
  ASSERT_GT(on_leaf + through, 1000);
  EXPECT_NEAR(static_cast<double>(on_leaf) / (on_leaf + through), 0.55, 0.04);
}

// A post 6 m ahead in front of the far wall: with mixed pixels on, the post's edge pixels have
// ranges between post and wall.
int count_mixed(float probability) {
  Solids s = enclosure();
  s.cylinders.push_back(VerticalCylinder{Eigen::Vector3f(6, 0, 0), 0.3f, 3.0f, Material::Wood});
  const World world(flat_terrain_no_waves(), s);
  LidarModel m = noise_free("os1-64");
  m.mixed_pixel_probability = probability;
  const ScanSimulator sim(world, m, ScanSimConfig{});
  const PointCloud cloud = sim.simulate_at(lidar_at(0, 0, 1.0), 0.0, 0);
  int between = 0;
  for (const auto& p : cloud.points) {
    if (p.x() > 6.5f && p.x() < 29.5f && std::abs(p.y()) < 1.0f && p.z() > -0.9f) ++between;
  }
  return between;
}

TEST(ScanSimulator, MixedPixelsAppearAtDepthEdgesOnly) {
  EXPECT_EQ(count_mixed(0.0f), 0);
  const int all = count_mixed(1.0f);
  EXPECT_GT(all, 20);   // both sides of the post, over the rings that see it
  EXPECT_LT(all, 200);  // edges only, not the post's face
  const int some = count_mixed(0.3f);
  EXPECT_GT(some, 0);
  EXPECT_LT(some, all);
}

TEST(ScanSimulator, IntensityDependsOnTheMaterial) {
  Solids s = enclosure();
  s.boxes[0].material = Material::Metal;  // the wall at +x
  const World world(flat_terrain_no_waves(), s);
  const LidarModel m = noise_free("os1-64");
  const ScanSimulator sim(world, m, ScanSimConfig{});
  const PointCloud cloud = sim.simulate_at(lidar_at(0, 0, 1.0), 0.0, 0);
  double metal = 0.0, ground = 0.0;
  int n_metal = 0, n_ground = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    EXPECT_GE(cloud.intensity[i], 0.0f);
    EXPECT_LE(cloud.intensity[i], 1.0f);
    if (p.x() > 29.9f) {
      metal += cloud.intensity[i];
      ++n_metal;
    } else if (p.z() < -0.99f) {
      ground += cloud.intensity[i];
      ++n_ground;
    }
  }
  ASSERT_GT(n_metal, 100);
  ASSERT_GT(n_ground, 100);
  EXPECT_GT(metal / n_metal, 2.0 * ground / n_ground);
}

PointCloud moving_scan(const World& world, const RobotPath& path, int threads, std::uint64_t seed,
                       std::uint64_t scan) {
  ScanSimConfig config;
  config.threads = threads;
  config.seed = seed;
  return ScanSimulator(world, lidar_preset("os1-64"), config).simulate(path, 3.0, scan);
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

TEST(ScanSimulator, SameSeedSameBytesWhateverTheThreadCount) {
  Solids s = enclosure();
  for (int i = 0; i < 400; ++i) {  // a leafy clump, a post and grass: every random effect in play
    const float a = 0.1f * static_cast<float>(i);
    s.spheres.push_back(
        Sphere{Eigen::Vector3f(5.0f + std::cos(a), 2.0f + std::sin(1.3f * a), 1.0f + 0.002f * i), 0.08f,
               i % 3 == 0 ? Material::Grass : Material::Leaf});
  }
  s.cylinders.push_back(VerticalCylinder{Eigen::Vector3f(-4, 1, 0), 0.05f, 1.9f, Material::Wood});
  const World world(flat_terrain_no_waves(), s);
  const RobotPath path({{-10, -10}, {10, 10}}, RouteConfig{}, world.terrain(), 4);
  const PointCloud one = moving_scan(world, path, 1, 7, 5);
  const PointCloud two = moving_scan(world, path, 2, 7, 5);
  ASSERT_GT(one.size(), 30000u);
  EXPECT_TRUE(same_bytes(one.points, two.points));
  EXPECT_TRUE(same_bytes(one.intensity, two.intensity));
  EXPECT_TRUE(same_bytes(one.ring, two.ring));
  EXPECT_TRUE(same_bytes(one.time_s, two.time_s));
  EXPECT_FALSE(same_bytes(one.points, moving_scan(world, path, 2, 8, 5).points));  // another seed
  EXPECT_FALSE(same_bytes(one.points, moving_scan(world, path, 2, 7, 6).points));  // another scan
}

TEST(ScanSimulator, MotionSkewsTheSweep) {
  const World world(flat_terrain_no_waves(), enclosure());
  RouteConfig config;
  config.vibration_deg = 0.0f;
  config.vibration_z_m = 0.0f;
  const RobotPath path({{0, -20}, {0, 20}}, config, world.terrain(), 2);  // north along x = 0
  const LidarModel m = noise_free("os1-64");
  const ScanSimulator sim(world, m, ScanSimConfig{});
  const double t0 = 10.0;
  const PointCloud moving = sim.simulate(path, t0, 0);
  const PointCloud rest = sim.simulate_at(path.pose(t0), t0, 0);
  ASSERT_EQ(moving.size(), rest.size());
  const int last = m.columns - 1;
  const Eigen::Isometry3d T_last = path.pose(t0 + m.scan_period_s() * last / m.columns);
  const double travelled = T_last.translation().y() - path.pose(t0).translation().y();
  EXPECT_GT(travelled, 0.5 * 0.0999 - 1e-6);
  int checked = 0;
  for (std::size_t i = 0; i < moving.size(); ++i) {
    const int c = column_of(moving, i, m);
    const Eigen::Vector3f& p = moving.points[i];
    ASSERT_EQ(moving.ring[i], rest.ring[i]);
    if (c == 0) {
      EXPECT_TRUE(p.isApprox(rest.points[i], 1e-6f));
    }
    if (c != last || m.elevation_deg[moving.ring[i]] < 0.0f) continue;
    // The last column looks (nearly) backwards at the south wall, which is now `travelled` farther.
    const Eigen::Vector3d d = p.cast<double>().normalized();
    const double expected_shift = travelled / std::abs((T_last.linear() * d).y());
    EXPECT_NEAR(p.norm() - rest.points[i].norm(), expected_shift, 1e-3);
    EXPECT_NEAR((T_last * p.cast<double>()).y(), -30.0, 2e-3);  // the point, deskewed, is on the wall
    ++checked;
  }
  EXPECT_EQ(checked, 32);
}

TEST(ScanSimulator, RejectsABadModelOrThreadCount) {
  const World world(flat_terrain_no_waves(), enclosure());
  LidarModel m = lidar_preset("os1-64");
  m.columns = 0;
  EXPECT_THROW(ScanSimulator(world, m, ScanSimConfig{}), std::invalid_argument);
  ScanSimConfig config;
  config.threads = -2;
  EXPECT_THROW(ScanSimulator(world, lidar_preset("os1-64"), config), std::invalid_argument);
}

}  // namespace
}  // namespace arbor::sim
