// The whole front end on real KITTI scans (sequence 05, frames 0-9) and on a simulated vineyard run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/frontend/lidar_frontend.hpp"
#include "arbor/io/kitti_bin.hpp"
#include "arbor/io/kitti_calib.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"
#include "test_support.hpp"

namespace af = arbor::frontend;

namespace {

constexpr double kRadToDeg = 57.29577951308232;

struct RunErrors {
  double median_rpe_m = 0.0;
  double median_rpe_deg = 0.0;
  double max_rpe_m = 0.0;
  double drift_percent = 0.0;  ///< end-point translation error over the distance travelled
  double distance_m = 0.0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Both trajectories are expressed relative to their first pose.
RunErrors errors(const std::vector<Eigen::Isometry3d>& gt, const std::vector<Eigen::Isometry3d>& est) {
  RunErrors e;
  std::vector<double> dt, dr;
  for (std::size_t k = 1; k < gt.size(); ++k) {
    const Eigen::Isometry3d rel_gt = gt[k - 1].inverse() * gt[k];
    const Eigen::Isometry3d rel_est = est[k - 1].inverse() * est[k];
    const Eigen::Isometry3d err = rel_gt.inverse() * rel_est;
    dt.push_back(err.translation().norm());
    dr.push_back(arbor::rotation_angle_rad(err.linear()) * kRadToDeg);
    e.distance_m += rel_gt.translation().norm();
  }
  e.median_rpe_m = median(dt);
  e.median_rpe_deg = median(dr);
  e.max_rpe_m = *std::max_element(dt.begin(), dt.end());
  const Eigen::Isometry3d end_gt = gt.front().inverse() * gt.back();
  const Eigen::Isometry3d end_est = est.front().inverse() * est.back();
  e.drift_percent = 100.0 * (end_gt.translation() - end_est.translation()).norm() / e.distance_m;
  return e;
}

// The first ten frames of a KITTI sequence through the front end, against `poses_file`.
RunErrors run_kitti(const std::string& sequence, const std::string& poses_file,
                    af::FrontendKind kind = af::FrontendKind::Lego) {
  const auto seq = arbor::test::data_dir() / "kitti" / "sequences" / sequence;
  const Eigen::Isometry3d Tr = arbor::io::read_kitti_calib_tr(seq / "calib.txt");
  const arbor::Trajectory gt = arbor::io::camera_poses_to_lidar(
      arbor::io::read_kitti_trajectory(arbor::test::data_dir() / "kitti" / "poses" / poses_file), Tr);
  EXPECT_GE(gt.size(), 10u);
  const std::vector<double> stamps = arbor::io::read_times(seq / "times.txt");

  af::LidarFrontendConfig config;
  config.sensor = af::sensor_preset("hdl-64e");
  config.kind = kind;
  config.dense.azimuth_times = false;  // KITTI's scans are motion-compensated (config/frontend/kitti.yaml)
  af::LidarFrontend frontend(config);
  std::vector<Eigen::Isometry3d> est, truth;
  for (int k = 0; k < 10 && static_cast<std::size_t>(k) < gt.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.bin", k);
    arbor::PointCloud scan = arbor::io::read_kitti_bin(seq / "velodyne" / name);
    scan.stamp_s = stamps.at(static_cast<std::size_t>(k));
    const af::FrontendResult r = frontend.process(scan);
    for (const auto& w : r.warnings) std::printf("%s frame %d: %s\n", sequence.c_str(), k, w.c_str());
    if (k > 0) {
      EXPECT_TRUE(r.mapped) << sequence << " " << k;
    }
    EXPECT_GT(r.timings.total_ms(), 0.0);
    est.push_back(r.T_world_lidar);
    truth.push_back(gt.poses[static_cast<std::size_t>(k)]);
  }
  const RunErrors e = errors(truth, est);
  std::printf(
      "KITTI %s 0-9 (%s): median RPE %.1f mm %.3f deg, max %.1f mm, end point %.1f mm = %.2f %% of %.2f m\n",
      sequence.c_str(), af::to_string(kind), e.median_rpe_m * 1e3, e.median_rpe_deg, e.max_rpe_m * 1e3,
      e.drift_percent * e.distance_m * 10.0, e.drift_percent, e.distance_m);
  return e;
}

}  // namespace

TEST(LidarFrontend, Kitti05FirstTenFramesMatchTheGroundTruth) {
  const RunErrors e = run_kitti("05", "05.txt");
  // Measured: 9.9 mm, 0.018 deg, 0.89 % (the GT itself agrees with the scans to about 1 %).
  EXPECT_LT(e.median_rpe_m, 0.02);
  EXPECT_LT(e.median_rpe_deg, 0.06);
  EXPECT_LT(e.drift_percent, 1.5);
}

// Sequence 00 against SemanticKITTI's poses (the official GT is wrong for these frames), 07 by its
// absolute end-point error (it travels 1.09 m). Measured: 00 7.0 mm, 0.046 deg, 0.65 %; 07 4.5 mm,
// 0.007 deg, end point 32.5 mm.
TEST(LidarFrontend, Kitti00And07FirstTenFrames) {
  const RunErrors e00 = run_kitti("00", "00_semantickitti.txt");
  EXPECT_LT(e00.median_rpe_m, 0.03);
  EXPECT_LT(e00.median_rpe_deg, 0.1);
  EXPECT_LT(e00.drift_percent, 1.5);
  const RunErrors e07 = run_kitti("07", "07.txt");
  EXPECT_LT(e07.median_rpe_m, 0.02);
  EXPECT_LT(e07.drift_percent * e07.distance_m / 100.0, 0.05);
}

// The dense front end on the same scans, with no ring and no beam table: the points alone. Measured:
// 05 7.7 mm, 0.94 %; 00 8.0 mm, 0.64 %; 07 4.0 mm, end point 31.7 mm (issue 17's targets: a median
// per-frame error of 2 cm at most and 1 % end drift; 05's own ground truth agrees with the scans to
// about 1 %).
TEST(DenseFrontend, KittiFirstTenFramesMeetTheTargets) {
  const RunErrors e05 = run_kitti("05", "05.txt", af::FrontendKind::Dense);
  EXPECT_LT(e05.median_rpe_m, 0.02);
  EXPECT_LT(e05.drift_percent, 1.0);
  const RunErrors e00 = run_kitti("00", "00_semantickitti.txt", af::FrontendKind::Dense);
  EXPECT_LT(e00.median_rpe_m, 0.02);
  EXPECT_LT(e00.drift_percent, 1.0);
  const RunErrors e07 = run_kitti("07", "07.txt", af::FrontendKind::Dense);
  EXPECT_LT(e07.median_rpe_m, 0.02);
  EXPECT_LT(e07.drift_percent * e07.distance_m / 100.0, 0.05);
}

TEST(LidarFrontend, SimulatedVineyardShortRouteDriftsLittle) {
  const arbor::sim::Scene scene = arbor::sim::build_scene(arbor::sim::scene_preset("vineyard"));
  arbor::sim::RouteConfig route;
  route.kind = arbor::sim::RouteKind::Short;
  const arbor::sim::RobotPath path(arbor::sim::route_waypoints(route.kind, scene.layout), route,
                                   scene.world.terrain(), 3);
  const arbor::sim::ScanSimulator simulator(scene.world, arbor::sim::lidar_preset("os1-64"), {});

  af::LidarFrontendConfig config;
  config.sensor = af::sensor_preset("os1-64");
  af::LidarFrontend frontend(config);
  const double period = config.sensor.scan_period_s();
  constexpr int kScans = 100;
  std::vector<Eigen::Isometry3d> est, truth;
  af::FrontendTimings sum;
  int warnings = 0;
  for (int k = 0; k < kScans; ++k) {
    const double t = k * period;
    const af::FrontendResult r = frontend.process(simulator.simulate(path, t, static_cast<std::uint64_t>(k)));
    warnings += static_cast<int>(r.warnings.size());
    for (const auto& w : r.warnings) std::printf("scan %d: %s\n", k, w.c_str());
    sum.projection_ms += r.timings.projection_ms;
    sum.ground_ms += r.timings.ground_ms;
    sum.segmentation_ms += r.timings.segmentation_ms;
    sum.features_ms += r.timings.features_ms;
    sum.odometry_ms += r.timings.odometry_ms;
    sum.mapping_ms += r.timings.mapping_ms;
    sum.deskew_ms += r.timings.deskew_ms;
    est.push_back(r.T_world_lidar);
    truth.push_back(path.pose(t));
  }
  const RunErrors e = errors(truth, est);
  double ape_sq = 0.0;  // APE with the first poses aligned: both trajectories start at identity
  for (std::size_t k = 0; k < est.size(); ++k)
    ape_sq += ((truth.front().inverse() * truth[k]).translation() - est[k].translation()).squaredNorm();
  const double ape_rmse_m = std::sqrt(ape_sq / static_cast<double>(est.size()));
  std::printf("vineyard short, APE rmse %.1f mm (first poses aligned)\n", ape_rmse_m * 1e3);
  std::printf("vineyard short, %d scans: median RPE %.1f mm %.3f deg, max %.1f mm, drift %.2f %% of %.1f m\n",
              kScans, e.median_rpe_m * 1e3, e.median_rpe_deg, e.max_rpe_m * 1e3, e.drift_percent,
              e.distance_m);
  std::printf(
      "mean ms: deskew %.1f projection %.1f ground %.1f segmentation %.1f features %.1f odometry %.1f "
      "mapping %.1f\n",
      sum.deskew_ms / kScans, sum.projection_ms / kScans, sum.ground_ms / kScans,
      sum.segmentation_ms / kScans, sum.features_ms / kScans, sum.odometry_ms / kScans,
      sum.mapping_ms / kScans);
  // Measured: 0.66 % of 7.6 m, median RPE 17 mm / 0.43 deg (the per-frame rotation error is the
  // chassis vibration inside a sweep, which a constant-velocity deskew cannot model; deskewing with
  // the simulator's exact motion gives 13 mm / 0.04 deg and 0.66 %).
  EXPECT_LT(e.drift_percent, 1.5);
  EXPECT_LT(ape_rmse_m, 0.1);  // measured 38.6 mm
  EXPECT_LT(e.median_rpe_m, 0.04);
  EXPECT_LT(e.median_rpe_deg, 0.8);
  EXPECT_LE(warnings, kScans / 10);
}

// Issue 17's canopy bias: along the first alley of the serpentine (43 m in 60 s, scans with their
// per-point times), LeGO-LOAM's planar features fall behind the truth at about 0.6 % of the
// distance; the dense front end must fall behind clearly less, and drift no more across the row.
TEST(DenseFrontend, FallsBehindAlongAVineyardRowLessThanTheLegoFrontEnd) {
  const arbor::sim::Scene scene = arbor::sim::build_scene(arbor::sim::scene_preset("vineyard"));
  arbor::sim::RouteConfig route;
  route.kind = arbor::sim::RouteKind::Serpentine;
  route.max_duration_s = 60.0;
  const arbor::sim::RobotPath path(arbor::sim::route_waypoints(route.kind, scene.layout), route,
                                   scene.world.terrain(), 1);
  const arbor::sim::ScanSimulator simulator(scene.world, arbor::sim::lidar_preset("os1-64"), {1, 0});
  af::LidarFrontendConfig lego;
  lego.sensor = af::sensor_preset("os1-64");
  af::LidarFrontendConfig dense = lego;
  dense.kind = af::FrontendKind::Dense;
  af::LidarFrontend lego_frontend(lego), dense_frontend(dense);
  const double period = lego.sensor.scan_period_s();
  const auto scans = static_cast<int>(path.duration_s() / period);
  const Eigen::Isometry3d start = path.pose(0.0);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity(), lego_pose = truth, dense_pose = truth;
  for (int k = 0; k < scans; ++k) {
    const double t = k * period;
    const arbor::PointCloud scan = simulator.simulate(path, t, static_cast<std::uint64_t>(k));
    lego_pose = lego_frontend.process(scan).T_world_lidar;
    dense_pose = dense_frontend.process(scan).T_world_lidar;
    truth = start.inverse() * path.pose(t);
  }
  // Along the alley (its direction from the start to the end, horizontal) and across it.
  Eigen::Vector2d along = truth.translation().head<2>();
  const double distance = along.norm();
  along /= distance;
  const Eigen::Vector2d across(-along.y(), along.x());
  const auto split = [&](const Eigen::Isometry3d& est) {
    const Eigen::Vector2d e = (est.translation() - truth.translation()).head<2>();
    return Eigen::Vector2d(e.dot(along), e.dot(across));
  };
  const Eigen::Vector2d e_lego = split(lego_pose), e_dense = split(dense_pose);
  std::printf(
      "first alley, %.1f m in %d scans: along-row lego %+.3f m (%+.2f %%), dense %+.3f m (%+.2f %%); "
      "across-row lego %+.3f m, dense %+.3f m\n",
      distance, scans, e_lego.x(), 100.0 * e_lego.x() / distance, e_dense.x(), 100.0 * e_dense.x() / distance,
      e_lego.y(), e_dense.y());
  ASSERT_GT(distance, 40.0);
  // Measured: lego -0.268 m (-0.62 %), dense -0.117 m (-0.27 %); across -0.132 and -0.031 m.
  EXPECT_LT(std::abs(e_dense.x()), 0.6 * std::abs(e_lego.x()));
  EXPECT_LT(std::abs(e_dense.x()) / distance, 0.0035);
  EXPECT_LE(std::abs(e_dense.y()), std::abs(e_lego.y()) + 0.02);
}

TEST(LidarFrontend, AScanWithoutFeaturesGivesTheConstantVelocityPredictionAndWarnings) {
  const auto seq = arbor::test::data_dir() / "kitti" / "sequences" / "05";
  af::LidarFrontendConfig config;
  config.sensor = af::sensor_preset("hdl-64e");
  af::LidarFrontend frontend(config);
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < 3; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.bin", k);
    arbor::PointCloud scan = arbor::io::read_kitti_bin(seq / "velodyne" / name);
    scan.stamp_s = 0.1 * k;
    const af::FrontendResult r = frontend.process(scan);
    EXPECT_TRUE(r.warnings.empty()) << k;
    poses.push_back(r.T_world_lidar);
  }
  arbor::PointCloud empty;
  empty.stamp_s = 0.3;
  const af::FrontendResult r = frontend.process(empty);
  ASSERT_GE(r.warnings.size(), 2u);
  EXPECT_NE(r.warnings[0].find("odometry: too few features"), std::string::npos) << r.warnings[0];
  EXPECT_NE(r.warnings[1].find("mapping: too few features"), std::string::npos) << r.warnings[1];
  EXPECT_FALSE(r.mapped);
  EXPECT_FALSE(r.is_keyframe);
  const Eigen::Isometry3d expected = poses[2] * (poses[1].inverse() * poses[2]);
  EXPECT_LT((r.T_world_lidar.translation() - expected.translation()).norm(), 1e-9);
  EXPECT_LT(arbor::rotation_angle_rad((r.T_world_lidar.inverse() * expected).linear()), 1e-9);
  EXPECT_GT((r.T_world_lidar.translation() - poses[2].translation()).norm(), 0.3);  // it moved on
}

TEST(LidarFrontend, RejectsStampsGoingBackAndBadConfigs) {
  af::LidarFrontend frontend;
  arbor::PointCloud scan;
  scan.stamp_s = 1.0;
  frontend.process(scan);
  scan.stamp_s = 0.5;
  EXPECT_THROW(frontend.process(scan), std::invalid_argument);
  scan.stamp_s = NAN;
  EXPECT_THROW(frontend.process(scan), std::invalid_argument);
  EXPECT_EQ(frontend.scans_processed(), 1u);

  af::LidarFrontendConfig config;
  config.deskew_velocity_window = 0;
  EXPECT_THROW(af::LidarFrontend{config}, std::invalid_argument);
  config = af::LidarFrontendConfig{};
  config.mapping.keyframe_angle_rad = -1.0;
  EXPECT_THROW(af::LidarFrontend{config}, std::invalid_argument);
  config = af::LidarFrontendConfig{};
  config.features.sub_regions = 0;
  EXPECT_THROW(af::LidarFrontend{config}, std::invalid_argument);
}
