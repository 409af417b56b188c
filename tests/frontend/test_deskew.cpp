// Deskewing: a scan simulated while moving, deskewed with the motion, lies on the surfaces of the
// same scan simulated at rest at the stamp pose (ScanSimulator::simulate_at).
#include "arbor/frontend/deskew.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/frontend/range_image.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "test_support.hpp"

namespace arbor::frontend {
namespace {

// Flat ground in a box of walls, and a pillar: planar surfaces all round, so that the distance of a
// point to the local plane of the rest scan measures the deskewing error, not the sampling.
sim::World box_world() {
  sim::TerrainConfig flat;
  flat.amplitude_m = 0.0f;
  flat.waves = 0;
  sim::Terrain terrain(flat, 1, Eigen::AlignedBox2f(Eigen::Vector2f(-60, -60), Eigen::Vector2f(60, 60)), {});
  sim::Solids s;
  const auto box = [](float cx, float cy, float hx, float hy, float yaw) {
    return sim::Box{Eigen::Vector3f(cx, cy, 10.0f), Eigen::Vector3f(hx, hy, 12.0f), yaw,
                    sim::Material::Concrete};
  };
  s.boxes = {box(20.5f, 0, 0.5f, 21, 0), box(-20.5f, 0, 0.5f, 21, 0), box(0, 20.5f, 21, 0.5f, 0),
             box(0, -20.5f, 21, 0.5f, 0), box(6, 7, 1, 1, 0.5f)};
  return sim::World(std::move(terrain), std::move(s), 1.0f);
}

sim::LidarModel noise_free_os1() {
  sim::LidarModel m = sim::lidar_preset("os1-64");
  m.range_noise_sigma_m = 0.0f;
  m.dropout_probability = 0.0f;
  m.mixed_pixel_probability = 0.0f;
  return m;
}

struct MovingScan {
  sim::World world = box_world();
  sim::RouteConfig route = [] {
    sim::RouteConfig r;
    r.vibration_deg = 0.0f;  // the constant-velocity test needs a smooth motion over 0.1 s
    r.vibration_z_m = 0.0f;
    r.turn_radius_m = 3.0f;
    return r;
  }();
  // A turn during the sweep, so that rotation matters as well as translation.
  sim::RobotPath path{{{-12, -10}, {0, -2}, {10, -8}}, route, world.terrain(), 9};
  sim::ScanSimulator simulator{world, noise_free_os1(), sim::ScanSimConfig{3, 0}};
  double t0 = 0.0;
  PointCloud moving, rest;

  MovingScan() {
    // The moment of fastest yaw: the middle of the turn.
    double best = 0.0;
    for (double t = 1.0; t < path.duration_s() - 1.0; t += 0.05) {
      const double yaw_rate = rotation_angle_rad((path.pose(t).inverse() * path.pose(t + 0.1)).linear());
      if (yaw_rate > best) {
        best = yaw_rate;
        t0 = t;
      }
    }
    moving = simulator.simulate(path, t0, 1);
    rest = simulator.simulate_at(path.pose(t0), t0, 1);
  }
  Eigen::Isometry3d T_start_at(double t) const { return path.pose(t0).inverse() * path.pose(t0 + t); }
};

const MovingScan& scene() {
  static const MovingScan s;
  return s;
}

/// Distance of each point to the plane through its pixel's 3 x 3 neighbourhood in the rest scan
/// (points whose neighbourhood is not planar, at edges and corners, are left out).
std::vector<double> distances_to_rest_scan(const PointCloud& cloud, const PointCloud& rest) {
  RangeProjector projector(sensor_preset("os1-64"), ProjectionConfig{1});
  const RangeImage image = projector.project(rest).image;
  std::vector<double> out;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    const int row = cloud.ring[i];
    const int col = projector.column_of_azimuth(std::atan2(p.y(), p.x()));
    if (row < 1 || row + 1 >= image.rows) continue;
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int n = 0;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        const std::size_t k = image.index(row + dr, (col + dc + image.cols) % image.cols);
        if (!(image.range_m[k] > 0.0f)) continue;
        const Eigen::Vector3d q = image.point[k].cast<double>();
        mean += q;
        scatter += q * q.transpose();
        ++n;
      }
    }
    if (n < 9) continue;
    mean /= n;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter / n - mean * mean.transpose());
    if (eig.eigenvalues()(0) > 1e-6 * eig.eigenvalues()(1)) continue;  // not a plane
    out.push_back(std::abs(eig.eigenvectors().col(0).dot(p.cast<double>() - mean)));
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST(Deskew, ExactMotionRecoversTheScanAtRest) {
  const MovingScan& s = scene();
  const PointCloud deskewed = deskew(s.moving, [&s](double t) { return s.T_start_at(t); });
  const std::vector<double> raw = distances_to_rest_scan(s.moving, s.rest);
  const std::vector<double> fixed = distances_to_rest_scan(deskewed, s.rest);
  ASSERT_GT(fixed.size(), s.moving.size() / 2);
  EXPECT_LT(quantile(fixed, 0.5), 0.001);
  EXPECT_LT(quantile(fixed, 0.95), 0.003);
  EXPECT_GT(quantile(raw, 0.95), 0.03);  // the skew the test would miss otherwise
  EXPECT_EQ(deskewed.time_s, s.moving.time_s);
  EXPECT_EQ(deskewed.ring, s.moving.ring);
}

TEST(Deskew, ConstantVelocityFromTheScanMotionRecoversTheScanAtRest) {
  const MovingScan& s = scene();
  const double period = 0.1;
  const PointCloud deskewed = deskew(s.moving, s.T_start_at(period), period);
  const std::vector<double> fixed = distances_to_rest_scan(deskewed, s.rest);
  EXPECT_LT(quantile(fixed, 0.5), 0.002);
  EXPECT_LT(quantile(fixed, 0.95), 0.005);
}

// A sweep's times from its azimuths alone (a .bin file keeps none): the simulator fires column c of
// its 1024 at azimuth pi - 2 pi c / 1024 at time c / 1024 of the period, so the times come back to
// within a column, and deskewing with them recovers the scan at rest as the recorded times do.
TEST(Deskew, AzimuthTimesOfASweepAreItsFiringTimes) {
  const MovingScan& s = scene();
  const double period = 0.1;
  PointCloud untimed = s.moving;
  untimed.time_s.clear();
  const PointCloud timed = with_azimuth_times(untimed, period);
  ASSERT_EQ(timed.time_s.size(), s.moving.time_s.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < timed.size(); ++i) {
    double d = std::abs(timed.time_s[i] - s.moving.time_s[i]);
    d = std::min(d, period - d);  // the seam behind the sensor
    worst = std::max(worst, d);
  }
  EXPECT_LT(worst, 2.0 * period / 1024.0);
  const std::vector<double> fixed =
      distances_to_rest_scan(deskew(timed, s.T_start_at(period), period), s.rest);
  EXPECT_LT(quantile(fixed, 0.5), 0.002);
  EXPECT_LT(quantile(fixed, 0.95), 0.005);
  EXPECT_EQ(with_azimuth_times(s.moving, period).time_s, s.moving.time_s);  // recorded times are kept
  EXPECT_THROW(with_azimuth_times(untimed, 0.0), std::invalid_argument);
}

TEST(Deskew, ConstantVelocityEqualsTheExponentialAtEveryPoint) {
  PointCloud cloud;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> coord(-40.0f, 40.0f), time(0.0f, 0.1f);
  for (int i = 0; i < 5000; ++i) {
    cloud.points.emplace_back(coord(rng), coord(rng), coord(rng) * 0.1f);
    cloud.time_s.push_back(time(rng));
  }
  Eigen::Matrix<double, 6, 1> xi;
  xi << 1.5, -0.4, 0.1, 0.02, -0.03, 0.6;  // 1.5 m/s and 35 deg/s over the 0.1 s sweep
  const Eigen::Isometry3d T_start_end = se3_exp(xi * 0.1);
  const PointCloud fast = deskew(cloud, T_start_end, 0.1);
  const PointCloud exact = deskew(cloud, [&](double t) { return se3_exp(xi * t); });
  double worst = 0.0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    worst = std::max(worst, static_cast<double>((fast.points[i] - exact.points[i]).norm()));
  }
  EXPECT_LT(worst, 2e-5);  // float rounding of 40 m coordinates
  const PointCloud still = deskew(cloud, Eigen::Isometry3d::Identity(), 0.1);
  for (std::size_t i = 0; i < cloud.size(); ++i) ASSERT_LT((still.points[i] - cloud.points[i]).norm(), 1e-5f);
}

TEST(Deskew, CloudsWithoutTimesAreUnchangedAndBadInputThrows) {
  PointCloud cloud;
  cloud.points = {{1, 2, 3}, {4, 5, 6}};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 1, 0, 0;
  EXPECT_EQ(deskew(cloud, T, 0.1).points, cloud.points);
  EXPECT_EQ(deskew(cloud, [&](double) { return T; }).points, cloud.points);
  cloud.time_s = {0.0f, std::nanf("")};
  EXPECT_CONTAINS(test::invalid_argument_of([&] { deskew(cloud, T, 0.1); }), "point 1 has a non-finite time");
  cloud.time_s = {0.0f};
  EXPECT_CONTAINS(test::invalid_argument_of([&] { deskew(cloud, T, 0.1); }), "channels");
  cloud.time_s = {0.0f, 0.05f};
  EXPECT_CONTAINS(test::invalid_argument_of([&] { deskew(cloud, T, 0.0); }), "period");
  EXPECT_CONTAINS(test::invalid_argument_of([&] { deskew(cloud, MotionAt{}); }), "no motion");
}

}  // namespace
}  // namespace arbor::frontend
