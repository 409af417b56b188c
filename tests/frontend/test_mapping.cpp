// Scan-to-map mapping on a synthetic world of planes and poles, sampled into feature sets at known
// poses (fresh random samples each scan, so map and scan never share points).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/frontend/local_map.hpp"
#include "arbor/frontend/mapping.hpp"
#include "test_constants.hpp"

namespace af = arbor::frontend;

namespace {

using ::arbor::test::kPi;

struct Wall {
  Eigen::Vector2d a, b;  // footprint end points, from z = 0 to z = 4 m
};

struct World {
  std::vector<Wall> walls;
  std::vector<Eigen::Vector2d> poles;  // vertical, z = 0 .. 3 m
};

World world() {
  World w;
  w.walls = {{{-20, 8}, {40, 8}},  {{-20, -9}, {10, -9}}, {{14, -9}, {40, -14}},
             {{40, -14}, {40, 8}}, {{-20, -9}, {-20, 8}}, {{5, 3}, {8, 5}}};
  for (int i = 0; i < 12; ++i) w.poles.push_back({-15.0 + 4.5 * i, (i % 2 == 0) ? 6.0 : -7.0});
  return w;
}

Eigen::Isometry3d pose(double roll, double pitch, double yaw, double x, double y, double z) {
  af::Vector6d p;
  p << roll, pitch, yaw, x, y, z;
  return af::pose_from_params(p);
}

af::FeaturePoint in_lidar(const Eigen::Isometry3d& T_lidar_world, const Eigen::Vector3d& pw,
                          std::mt19937& rng, double noise_m) {
  std::normal_distribution<double> n(0.0, noise_m);
  af::FeaturePoint f;
  f.p = (T_lidar_world * pw + Eigen::Vector3d(n(rng), n(rng), n(rng))).cast<float>();
  return f;
}

// Points within 25 m of the sensor: ground and walls as less-flat, poles (and wall corners) as less-sharp.
af::FeatureSet sample(const World& w, const Eigen::Isometry3d& T_world_lidar, unsigned seed,
                      double noise_m = 0.003) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Isometry3d T_lw = T_world_lidar.inverse();
  const Eigen::Vector3d c = T_world_lidar.translation();
  af::FeatureSet f;
  auto near = [&](const Eigen::Vector3d& p) { return (p - c).head<2>().norm() < 25.0; };
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(c.x() + (u(rng) - 0.5) * 50.0, c.y() + (u(rng) - 0.5) * 50.0, 0.0);
    if (near(p)) f.less_flat.push_back(in_lidar(T_lw, p, rng, noise_m));
  }
  for (const Wall& wall : w.walls) {
    const double len = (wall.b - wall.a).norm();
    for (int i = 0; i < static_cast<int>(len * 15); ++i) {
      const Eigen::Vector2d q = wall.a + u(rng) * (wall.b - wall.a);
      const Eigen::Vector3d p(q.x(), q.y(), 4.0 * u(rng));
      if (near(p)) f.less_flat.push_back(in_lidar(T_lw, p, rng, noise_m));
    }
  }
  for (const Eigen::Vector2d& pole : w.poles) {
    for (int i = 0; i < 40; ++i) {
      const Eigen::Vector3d p(pole.x(), pole.y(), 3.0 * u(rng));
      if (near(p)) f.less_sharp.push_back(in_lidar(T_lw, p, rng, noise_m));
    }
  }
  return f;
}

double angle_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return arbor::rotation_angle_rad((a.inverse() * b).linear()) * 180.0 / kPi;
}

std::vector<Eigen::Isometry3d> route(int n) {
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < n; ++k) {
    const double s = 0.6 * k;
    poses.push_back(pose(0.01 * std::sin(0.7 * k), 0.015 * std::cos(0.5 * k), 0.04 * k, s,
                         0.5 * std::sin(0.2 * k), 1.0 + 0.05 * std::sin(0.3 * k)));
  }
  return poses;
}

}  // namespace

TEST(ScanToMapMapping, RecoversPosesOfASyntheticRunBelowOneCentimetre) {
  const World w = world();
  const auto truth = route(25);
  af::ScanToMapMapping mapping;
  double worst_m = 0.0, worst_deg = 0.0;
  int keyframes = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    // The prediction is off by 15 cm and about 1.5 deg, worse than odometry would be.
    const Eigen::Isometry3d predicted =
        k == 0 ? truth[0] : truth[k] * pose(0.01, -0.01, 0.02, 0.1, -0.08, 0.07);
    const af::MappingResult r =
        mapping.process(sample(w, truth[k], 100 + static_cast<unsigned>(k)), predicted);
    keyframes += r.is_keyframe ? 1 : 0;
    if (k == 0) continue;
    EXPECT_TRUE(r.registered) << k;
    EXPECT_TRUE(r.warning.empty()) << k << ": " << r.warning;
    worst_m = std::max(worst_m, (r.T_world_lidar.translation() - truth[k].translation()).norm());
    worst_deg = std::max(worst_deg, angle_deg(r.T_world_lidar, truth[k]));
  }
  EXPECT_LT(worst_m, 0.01);
  EXPECT_LT(worst_deg, 0.05);
  std::printf("synthetic mapping: worst %.2f mm, %.4f deg\n", worst_m * 1e3, worst_deg);
  // 0.6 m per scan with a 1 m threshold: about every second scan is a keyframe.
  EXPECT_GE(keyframes, 10);
  EXPECT_LE(keyframes, 16);
}

TEST(ScanToMapMapping, KeyframeRuleUsesDistanceAndAngle) {
  const World w = world();
  af::MappingConfig config;
  config.keyframe_distance_m = 1.0;
  config.keyframe_angle_rad = 0.2;
  af::ScanToMapMapping mapping(config);
  EXPECT_TRUE(mapping.process(sample(w, pose(0, 0, 0, 0, 0, 1), 1), pose(0, 0, 0, 0, 0, 1)).is_keyframe);
  EXPECT_FALSE(mapping.process(sample(w, pose(0, 0, 0, 0.5, 0, 1), 2), pose(0, 0, 0, 0.5, 0, 1)).is_keyframe);
  EXPECT_TRUE(mapping.process(sample(w, pose(0, 0, 0, 1.2, 0, 1), 3), pose(0, 0, 0, 1.2, 0, 1)).is_keyframe);
  EXPECT_FALSE(
      mapping.process(sample(w, pose(0, 0, 0.1, 1.2, 0, 1), 4), pose(0, 0, 0.1, 1.2, 0, 1)).is_keyframe);
  EXPECT_TRUE(
      mapping.process(sample(w, pose(0, 0, 0.25, 1.2, 0, 1), 5), pose(0, 0, 0.25, 1.2, 0, 1)).is_keyframe);
  EXPECT_EQ(mapping.local_map().num_keyframes(), 3u);
}

TEST(ScanToMapMapping, TooFewFeaturesKeepThePredictionWithAWarning) {
  const World w = world();
  af::ScanToMapMapping mapping;
  mapping.process(sample(w, pose(0, 0, 0, 0, 0, 1), 1), pose(0, 0, 0, 0, 0, 1));
  af::FeatureSet sparse;
  for (int i = 0; i < 10; ++i) sparse.less_flat.push_back({Eigen::Vector3f(i, 0, -1), 0.0f, 0.0f, true});
  const Eigen::Isometry3d predicted = pose(0, 0, 0.05, 0.3, 0.1, 1);
  const af::MappingResult r = mapping.process(sparse, predicted);
  EXPECT_FALSE(r.registered);
  EXPECT_FALSE(r.is_keyframe);
  EXPECT_NE(r.warning.find("too few features"), std::string::npos) << r.warning;
  EXPECT_TRUE(r.T_world_lidar.isApprox(predicted));
}

TEST(ScanToMapMapping, IgnoresNonFinitePointsAndRejectsANonFinitePrediction) {
  const World w = world();
  af::ScanToMapMapping mapping;
  af::FeatureSet f = sample(w, pose(0, 0, 0, 0, 0, 1), 1);
  f.less_flat.push_back({Eigen::Vector3f(NAN, 0, 0), 0.0f, 0.0f, false});
  f.less_sharp.push_back({Eigen::Vector3f(0, INFINITY, 0), 0.0f, 0.0f, false});
  mapping.process(f, pose(0, 0, 0, 0, 0, 1));
  for (const auto& p : mapping.local_map().surf_tree().points()) ASSERT_TRUE(p.allFinite());
  for (const auto& p : mapping.local_map().edge_tree().points()) ASSERT_TRUE(p.allFinite());
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = NAN;
  EXPECT_THROW(mapping.process(f, bad), std::invalid_argument);
}

TEST(ScanToMapMapping, GroundOnlyIsDegenerateAndKeepsThePlanarDofAtThePrediction) {
  World flat;  // no walls, no poles: x, y and yaw are unobservable
  af::ScanToMapMapping mapping;
  mapping.process(sample(flat, pose(0, 0, 0, 0, 0, 1), 1), pose(0, 0, 0, 0, 0, 1));
  const Eigen::Isometry3d truth = pose(0.01, -0.01, 0.0, 0.4, 0.0, 1.05);
  const Eigen::Isometry3d predicted = pose(0.0, 0.0, 0.03, 0.5, 0.1, 1.0);
  const af::MappingResult r = mapping.process(sample(flat, truth, 2), predicted);
  EXPECT_TRUE(r.registered);
  EXPECT_TRUE(r.degenerate);
  EXPECT_NE(r.warning.find("degenerate"), std::string::npos) << r.warning;
  const af::Vector6d x = af::params_from_pose(r.T_world_lidar);
  EXPECT_NEAR(x[af::kTz], 1.05, 0.005);  // observed
  EXPECT_NEAR(x[af::kRoll], 0.01, 0.001);
  EXPECT_NEAR(x[af::kPitch], -0.01, 0.001);
  EXPECT_NEAR(x[af::kTx], 0.5, 0.02);  // kept
  EXPECT_NEAR(x[af::kTy], 0.1, 0.02);
  EXPECT_NEAR(x[af::kYaw], 0.03, 0.005);
}

TEST(LocalMap, StaysBoundedByKeyframeCountAndRadius) {
  af::LocalMapConfig config;
  config.max_keyframes = 5;
  config.radius_m = 12.0;
  af::LocalMap map(config);
  for (int k = 0; k < 20; ++k) {
    af::MapKeyframe kf;
    kf.T_world_lidar.translation() = Eigen::Vector3d(2.0 * k, 0, 0);
    for (int i = 0; i < 100; ++i) kf.surfs.push_back(Eigen::Vector3f(2.0f * k + 0.01f * i, 1.0f, 0.0f));
    kf.edges.push_back(Eigen::Vector3f(2.0f * k, 0.0f, 0.0f));
    map.add_keyframe(std::move(kf));
    EXPECT_LE(map.num_keyframes(), 5u);
  }
  EXPECT_EQ(map.num_keyframes(), 5u);
  EXPECT_DOUBLE_EQ(map.keyframes().front().T_world_lidar.translation().x(), 30.0);
  EXPECT_EQ(map.edge_tree().size(), 5u);
  // Far keyframes go even when the count allows them.
  af::MapKeyframe far;
  far.T_world_lidar.translation() = Eigen::Vector3d(100, 0, 0);
  far.edges.push_back(Eigen::Vector3f(100, 0, 0));
  map.add_keyframe(std::move(far));
  EXPECT_EQ(map.num_keyframes(), 1u);
  EXPECT_EQ(map.edge_tree().size(), 1u);
  map.clear();
  EXPECT_TRUE(map.empty());
  EXPECT_TRUE(map.surf_tree().empty());
}

TEST(LocalMap, DownsamplesWithTheLeaf) {
  af::LocalMapConfig config;
  config.surf_leaf_m = 0.5;
  af::LocalMap map(config);
  af::MapKeyframe kf;
  for (int i = 0; i < 1000; ++i)
    kf.surfs.push_back(Eigen::Vector3f(0.0003f * i + 0.1f, 0.1f, 0.1f));  // one voxel
  map.add_keyframe(std::move(kf));
  EXPECT_EQ(map.surf_tree().size(), 1u);
}

TEST(MappingConfig, ValidatesItsFields) {
  af::MappingConfig c;
  EXPECT_NO_THROW(c.validate());
  c.keyframe_distance_m = -1.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = af::MappingConfig{};
  c.scan_surf_leaf_m = NAN;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = af::MappingConfig{};
  c.local_map.max_keyframes = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  EXPECT_THROW(af::ScanToMapMapping{c}, std::invalid_argument);
  c = af::MappingConfig{};
  c.edge.line_neighbours = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}
