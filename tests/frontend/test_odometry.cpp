// Scan-to-scan odometry on synthetic features: a scanner with 32 beams looks at a street (ground,
// building walls with corners, poles) from two poses; features are the ray hits, with noise. The
// sampling is per beam, so the two scans see different points of the same surfaces, as a LiDAR does.
// (test_odometry_kitti.cpp runs the odometry on real scans.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/frontend/features.hpp"
#include "arbor/frontend/odometry.hpp"
#include "test_constants.hpp"
#include "test_support.hpp"

namespace af = arbor::frontend;

namespace {

using ::arbor::test::kDeg;

struct StreetWall {
  Eigen::Vector2d a, b;  // footprint end points; the wall spans z in [0, height]
  double height = 6.0;
};

struct StreetWorld {
  std::vector<StreetWall> walls;
  std::vector<Eigen::Vector2d> poles;   // vertical lines, z in [0, 4]
  std::vector<Eigen::Vector2d> hlines;  // horizontal lines along x at (y, z)
};

StreetWorld street() {
  StreetWorld w;
  for (double x0 : {-40.0, -8.0, 22.0}) {
    w.walls.push_back({{x0, 12.0}, {x0 + 26.0, 12.0}});
    w.walls.push_back({{x0 + 5.0, -11.0}, {x0 + 27.0, -11.0}});
  }
  w.poles = {{3, 4}, {-6, -5}, {9, -7}, {-14, 6}, {16, 3}, {24, -4}, {-22, -7}, {30, 8}, {-30, 2}, {6, 9}};
  return w;
}

Eigen::Isometry3d motion(double roll_deg, double pitch_deg, double yaw_deg, double tx, double ty, double tz) {
  af::Vector6d x;
  x << roll_deg * kDeg, pitch_deg * kDeg, yaw_deg * kDeg, tx, ty, tz;
  return af::pose_from_params(x);
}

// Ray parameter of the hit with a vertical wall, or infinity.
double hit_wall(const StreetWall& wall, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector2d e = wall.b - wall.a;
  const Eigen::Vector2d n(-e.y(), e.x());
  const double denom = n.dot(d.head<2>());
  if (std::abs(denom) < 1e-12) return INFINITY;
  const double t = n.dot(wall.a - o.head<2>()) / denom;
  if (t <= 0) return INFINITY;
  const Eigen::Vector3d p = o + t * d;
  const double s = (p.head<2>() - wall.a).dot(e) / e.squaredNorm();
  return (s >= 0 && s <= 1 && p.z() >= 0 && p.z() <= wall.height) ? t : INFINITY;
}

// The point of the vertical line at (x, y), z in [0, h], seen at elevation `elev` from the sensor.
bool vertical_line_point(const Eigen::Isometry3d& T_ws, const Eigen::Vector2d& c, double h, double elev,
                         Eigen::Vector3d& p_s) {
  const Eigen::Isometry3d T_sw = T_ws.inverse();
  auto elevation = [&](double z) {
    const Eigen::Vector3d p = T_sw * Eigen::Vector3d(c.x(), c.y(), z);
    return std::atan2(p.z(), p.head<2>().norm());
  };
  double lo = 0.0, hi = h;
  if (elevation(lo) > elev || elevation(hi) < elev) return false;
  for (int i = 0; i < 60; ++i) (elevation(0.5 * (lo + hi)) < elev ? lo : hi) = 0.5 * (lo + hi);
  p_s = T_sw * Eigen::Vector3d(c.x(), c.y(), 0.5 * (lo + hi));
  return true;
}

af::FeaturePoint feature(const Eigen::Vector3d& p, bool ground) {
  af::FeaturePoint f;
  f.p = p.cast<float>();
  f.ground = ground;
  return f;
}

af::FeatureSet scan(const StreetWorld& world, const Eigen::Isometry3d& T_ws, unsigned seed,
                    double noise_m = 0.01) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, noise_m);
  auto noisy = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    const double dx = gauss(rng), dy = gauss(rng), dz = gauss(rng);
    return p + Eigen::Vector3d(dx, dy, dz);
  };
  af::FeatureSet fs;
  const int beams = 32;
  const Eigen::Vector3d o = T_ws.translation();
  for (int b = 0; b < beams; ++b) {
    const double elev = (-24.8 + (26.8 * b) / (beams - 1)) * kDeg;
    for (int a = 0; a < 900; ++a) {
      const double az = a * 0.4 * kDeg;
      const Eigen::Vector3d d_s(std::cos(elev) * std::cos(az), std::cos(elev) * std::sin(az), std::sin(elev));
      const Eigen::Vector3d d = T_ws.linear() * d_s;
      const double t_ground = d.z() < 0 ? -o.z() / d.z() : INFINITY;
      double t_wall = INFINITY;
      for (const auto& w : world.walls) t_wall = std::min(t_wall, hit_wall(w, o, d));
      const double t = std::min(t_ground, t_wall);
      if (t > 60.0) continue;
      const Eigen::Vector3d p = noisy(t * d_s);
      if (t_ground < t_wall) {
        if (a % 2 == 0) fs.less_flat.push_back(feature(p, true));
        if (a % 8 == 0) fs.flat.push_back(feature(p, true));
      } else if (a % 4 == 0) {
        fs.less_flat.push_back(feature(p, false));
      }
    }
    std::vector<std::pair<Eigen::Vector2d, double>> lines;
    for (const auto& c : world.poles) lines.push_back({c, 4.0});
    for (const auto& w : world.walls) {
      lines.push_back({w.a, w.height});
      lines.push_back({w.b, w.height});
    }
    for (const auto& [c, h] : lines) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      if (!vertical_line_point(T_ws, c, h, elev, p) || p.norm() > 60.0) continue;
      fs.less_sharp.push_back(feature(noisy(p), false));
      if (b % 2 == 0) fs.sharp.push_back(fs.less_sharp.back());
    }
  }
  std::uniform_real_distribution<double> offset(0.0, 0.15);
  for (const auto& yz : world.hlines) {
    const double x0 = offset(rng);
    for (int k = -200; k <= 200; ++k) {
      const Eigen::Vector3d p_s = T_ws.inverse() * Eigen::Vector3d(x0 + 0.15 * k, yz.x(), yz.y());
      if (p_s.norm() > 30.0) continue;
      fs.less_sharp.push_back(feature(noisy(p_s), false));
      if (k % 2 == 0) fs.sharp.push_back(fs.less_sharp.back());
    }
  }
  return fs;
}

const Eigen::Isometry3d kPrevPose = motion(0, 0, 10, 2.0, -1.0, 1.73);  // sensor 1.73 m above level ground

struct Case {
  Eigen::Isometry3d T_prev_curr;
  const char* name;
};

void expect_close(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth, double max_m, double max_deg,
                  const std::string& what) {
  const Eigen::Isometry3d err = truth.inverse() * est;
  EXPECT_LT(err.translation().norm(), max_m)
      << what << ": translation error " << err.translation().transpose();
  EXPECT_LT(arbor::rotation_angle_rad(err.linear()) / kDeg, max_deg)
      << what << ": rotation error " << arbor::rotation_angle_rad(err.linear()) / kDeg << " deg";
}

std::vector<Case> motions() {
  return {{motion(0.8, -0.6, 5.0, 1.0, 0.05, 0.03), "1 m forward, 5 deg yaw"},
          {motion(-0.5, 1.0, 2.0, 0.5, -0.02, -0.02), "0.5 m forward, 2 deg yaw"},
          {motion(0.3, 0.2, -3.5, 0.8, 0.1, 0.01), "0.8 m forward, -3.5 deg yaw"}};
}

}  // namespace

TEST(ScanToScanOdometry, RecoversKnownMotionsFromIdentity) {
  const StreetWorld world = street();
  const af::ScanToScanOdometry odom;
  unsigned seed = 10;
  for (const auto& c : motions()) {
    const auto prev = scan(world, kPrevPose, seed++);
    const auto curr = scan(world, kPrevPose * c.T_prev_curr, seed++);
    const auto r = odom.register_scans(prev, curr, Eigen::Isometry3d::Identity());
    EXPECT_TRUE(r.converged) << c.name << ": " << r.planar.stop_reason << " / " << r.edge.stop_reason;
    EXPECT_FALSE(r.degenerate) << c.name;
    expect_close(r.T_prev_curr, c.T_prev_curr, 0.01, 0.05, c.name);
    EXPECT_GT(r.planar.correspondences, 200) << c.name;
    EXPECT_GT(r.edge.correspondences, 50) << c.name;
    EXPECT_LT(r.planar.rms_m, 0.03) << c.name;
    EXPECT_LT(r.edge.rms_m, 0.03) << c.name;
    EXPECT_GT(r.iterations_planar, 0);
    EXPECT_GT(r.iterations_edge, 0);
  }
}

TEST(ScanToScanOdometry, RecoversTheInverseMotion) {
  const StreetWorld world = street();
  const af::ScanToScanOdometry odom;
  unsigned seed = 20;
  for (const auto& c : motions()) {
    const auto prev = scan(world, kPrevPose, seed++);
    const auto curr = scan(world, kPrevPose * c.T_prev_curr, seed++);
    // The current scan is not level, so its ground plane is tilted: the decoupling is approximate
    // and the second pass matters.
    const auto r = odom.register_scans(curr, prev, Eigen::Isometry3d::Identity());
    EXPECT_TRUE(r.converged) << c.name;
    expect_close(r.T_prev_curr, c.T_prev_curr.inverse(), 0.01, 0.05, std::string(c.name) + " (inverse)");
  }
}

TEST(ScanToScanOdometry, RecoversFromAPerturbedGuess) {
  const StreetWorld world = street();
  const af::ScanToScanOdometry odom;
  const auto c = motions()[0];
  const auto prev = scan(world, kPrevPose, 30);
  const auto curr = scan(world, kPrevPose * c.T_prev_curr, 31);
  for (const auto& perturbation :
       {motion(1, -1, 1.5, 0.2, -0.15, 0.1), motion(-1, 0.5, -1.5, -0.25, 0.2, -0.1)}) {
    const auto r = odom.register_scans(prev, curr, c.T_prev_curr * perturbation);
    EXPECT_TRUE(r.converged);
    expect_close(r.T_prev_curr, c.T_prev_curr, 0.01, 0.05, "perturbed guess");
  }
}

TEST(ScanToScanOdometry, GroundOnlyFixesThePlanarDofAndFlagsTheEdgeStep) {
  const StreetWorld empty_world;
  const af::ScanToScanOdometry odom;
  const Eigen::Isometry3d truth = motion(0.7, -0.9, 4.0, 1.0, 0.2, 0.04);
  const auto prev = scan(empty_world, kPrevPose, 40);
  const auto curr = scan(empty_world, kPrevPose * truth, 41);
  ASSERT_TRUE(curr.sharp.empty());
  const auto r = odom.register_scans(prev, curr, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(r.planar.converged);
  EXPECT_FALSE(r.planar.degenerate);
  EXPECT_TRUE(r.edge.degenerate);
  EXPECT_FALSE(r.edge.converged);
  EXPECT_EQ(r.edge.stop_reason, "too few correspondences");
  EXPECT_TRUE(r.degenerate);
  EXPECT_FALSE(r.converged);
  const af::Vector6d est = af::params_from_pose(r.T_prev_curr), ref = af::params_from_pose(truth);
  EXPECT_NEAR(est[af::kRoll], ref[af::kRoll], 0.02 * kDeg);
  EXPECT_NEAR(est[af::kPitch], ref[af::kPitch], 0.02 * kDeg);
  EXPECT_NEAR(est[af::kTz], ref[af::kTz], 0.005);
  EXPECT_NEAR(est[af::kYaw], 0.0, 1e-12);  // the unobservable ones stay at the guess
  EXPECT_NEAR(est[af::kTx], 0.0, 1e-12);
  EXPECT_NEAR(est[af::kTy], 0.0, 1e-12);
}

TEST(ScanToScanOdometry, EdgesAlongOneDirectionAreDetectedAsDegenerate) {
  // Ground plus horizontal edges along x (a corridor of kerbs and eaves): tx is unobservable.
  StreetWorld corridor;
  corridor.hlines = {{6.0, 0.0}, {-5.0, 0.0}, {7.0, 4.0}, {-6.0, 3.0}};
  const af::ScanToScanOdometry odom;
  const Eigen::Isometry3d truth = motion(0.4, -0.3, 3.0, 0.8, 0.15, 0.02);
  const Eigen::Isometry3d guess = motion(0, 0, 0, 0.5, 0, 0);
  const auto prev = scan(corridor, motion(0, 0, 0, 0, 0, 1.73), 50);
  const auto curr = scan(corridor, motion(0, 0, 0, 0, 0, 1.73) * truth, 51);
  const auto r = odom.register_scans(prev, curr, guess);
  EXPECT_TRUE(r.edge.degenerate);
  EXPECT_FALSE(r.planar.degenerate);
  EXPECT_LT(r.edge.eigenvalues[0], odom.config().lm.degenerate_eigenvalue);
  EXPECT_GT(r.edge.eigenvalues[1], odom.config().lm.degenerate_eigenvalue);
  const af::Vector6d est = af::params_from_pose(r.T_prev_curr), ref = af::params_from_pose(truth);
  EXPECT_NEAR(est[af::kYaw], ref[af::kYaw], 0.05 * kDeg);
  EXPECT_NEAR(est[af::kTy], ref[af::kTy], 0.01);
  EXPECT_NEAR(est[af::kTx], 0.5, 0.02);  // stays near the guess instead of sliding along the edges
  EXPECT_NEAR(est[af::kTz], ref[af::kTz], 0.005);
}

TEST(ScanToScanOdometry, EmptyInputIsNotConvergedAndKeepsTheGuess) {
  const af::ScanToScanOdometry odom;
  const Eigen::Isometry3d guess = motion(0.1, 0.2, 1.0, 0.4, 0.0, 0.0);
  const af::FeatureSet empty;
  const auto full = scan(street(), kPrevPose, 60);
  for (const auto& [prev, curr] :
       {std::pair{&empty, &empty}, std::pair{&empty, &full}, std::pair{&full, &empty}}) {
    const auto r = odom.register_scans(*prev, *curr, guess);
    EXPECT_FALSE(r.converged);
    EXPECT_TRUE(r.degenerate);
    EXPECT_EQ(r.planar.correspondences, 0);
    EXPECT_TRUE(r.T_prev_curr.isApprox(guess, 1e-12));
  }
}

TEST(ScanToScanOdometry, IgnoresNonFinitePointsAndRejectsANonFiniteGuess) {
  const StreetWorld world = street();
  const af::ScanToScanOdometry odom;
  const auto c = motions()[1];
  const auto prev = scan(world, kPrevPose, 70);
  auto curr = scan(world, kPrevPose * c.T_prev_curr, 71);
  const float nan = std::nanf("");
  curr.flat[3].p.x() = nan;
  curr.sharp[1].p.z() = INFINITY;
  auto prev_bad = prev;
  prev_bad.less_flat[5].p.y() = nan;
  const auto r = odom.register_scans(prev_bad, curr, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(r.converged);
  expect_close(r.T_prev_curr, c.T_prev_curr, 0.01, 0.05, "with NaN points");
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = nan;
  EXPECT_CONTAINS(arbor::test::invalid_argument_of([&] { odom.register_scans(prev, curr, bad); }),
                  "non-finite guess");
}

TEST(ScanToScanOdometry, ParallelSearchGivesTheSerialResult) {
  const StreetWorld world = street();
  const auto c = motions()[0];
  const auto prev = scan(world, kPrevPose, 80);
  const auto curr = scan(world, kPrevPose * c.T_prev_curr, 81);
  af::OdometryConfig serial_config, parallel_config;
  serial_config.threads = 1;
  parallel_config.threads = 2;
  const auto serial =
      af::ScanToScanOdometry(serial_config).register_scans(prev, curr, Eigen::Isometry3d::Identity());
  const auto parallel =
      af::ScanToScanOdometry(parallel_config).register_scans(prev, curr, Eigen::Isometry3d::Identity());
  EXPECT_EQ(serial.T_prev_curr.matrix(), parallel.T_prev_curr.matrix());
  EXPECT_EQ(serial.iterations_edge, parallel.iterations_edge);
  EXPECT_EQ(serial.planar.correspondences, parallel.planar.correspondences);
}

TEST(ScanToScanOdometry, PlanesInTheEdgeStepStillRecoverTheMotion) {
  const StreetWorld world = street();
  af::OdometryConfig config;
  config.edge_step_plane_stride = 3;
  const af::ScanToScanOdometry odom(config);
  const auto c = motions()[0];
  const auto prev = scan(world, kPrevPose, 90);
  const auto curr = scan(world, kPrevPose * c.T_prev_curr, 91);
  const auto r = odom.register_scans(prev, curr, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.edge.correspondences, 200);  // the wall points joined the ~100 edge matches
  expect_close(r.T_prev_curr, c.T_prev_curr, 0.01, 0.05, "planes in step 2");
}

TEST(ScanToScanOdometry, ValidatesItsConfig) {
  auto bad = [](auto edit) {
    af::OdometryConfig c;
    edit(c);
    return arbor::test::invalid_argument_of([&] { af::ScanToScanOdometry odom(c); });
  };
  EXPECT_CONTAINS(bad([](af::OdometryConfig& c) { c.passes = 0; }), "passes");
  EXPECT_CONTAINS(bad([](af::OdometryConfig& c) { c.step_tolerance_m = 0; }), "step_tolerance_m");
  EXPECT_CONTAINS(bad([](af::OdometryConfig& c) { c.planar.max_neighbour_dist_m = -1; }),
                  "max_neighbour_dist_m");
  EXPECT_CONTAINS(bad([](af::OdometryConfig& c) { c.lm.min_residuals = 0; }), "min_residuals");
  EXPECT_CONTAINS(bad([](af::OdometryConfig& c) { c.robust.min_scale_m = 0; }), "min_scale_m");
  EXPECT_CONTAINS(bad([](af::OdometryConfig& c) { c.threads = -1; }), "threads");
  EXPECT_CONTAINS(bad([](af::OdometryConfig& c) { c.edge_step_plane_stride = -1; }),
                  "edge_step_plane_stride");
}
