// Scan-to-scan odometry on real scans: the front end up to the odometry on KITTI's HDL-64E frames,
// chained frame to frame and compared with the ground truth. (test_odometry.cpp has the synthetic
// street.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/frontend/features.hpp"
#include "arbor/frontend/ground.hpp"
#include "arbor/frontend/odometry.hpp"
#include "arbor/frontend/range_image.hpp"
#include "arbor/frontend/segmentation.hpp"
#include "arbor/io/kitti_bin.hpp"
#include "arbor/io/kitti_calib.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "test_constants.hpp"
#include "test_support.hpp"

namespace af = arbor::frontend;

namespace {

using ::arbor::test::kDeg;

struct KittiOdometryRun {
  std::vector<double> translation_error_m;  ///< per frame pair, |t| of inv(gt) * est
  std::vector<double> rotation_error_deg;
  double end_point_error_m = 0.0;  ///< of the chained odometry after the last frame
  double distance_m = 0.0;         ///< travelled according to the ground truth
  int converged = 0;
};

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// The front end up to the odometry on real HDL-64E scans: projection, ground, segmentation,
// features (the other stages' defaults), then scan-to-scan odometry chained frame to frame with the
// previous increment as the guess (constant velocity; identity for the first pair).
KittiOdometryRun run_kitti(const std::string& sequence, const std::string& poses_file,
                           const af::OdometryConfig& config) {
  const auto root = arbor::test::data_dir() / "kitti";
  const af::SensorConfig sensor = af::sensor_preset("hdl-64e");
  af::RangeProjector projector(sensor);
  std::vector<af::FeatureSet> features;
  for (int i = 0; i < 10; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.bin", i);
    const auto cloud = arbor::io::read_kitti_bin(root / "sequences" / sequence / "velodyne" / name);
    const auto projection = projector.project(cloud);
    const auto ground = af::extract_ground(projection.image, sensor, af::GroundConfig{});
    const auto segmentation =
        af::segment(projection.image, ground, sensor.ground_rows, af::SegmentationConfig{});
    features.push_back(af::extract_features(segmentation.scan, af::FeatureConfig{}));
  }
  const auto T_cam_lidar = arbor::io::read_kitti_calib_tr(root / "sequences" / sequence / "calib.txt");
  const auto gt = arbor::io::camera_poses_to_lidar(
      arbor::io::read_kitti_trajectory(root / "poses" / poses_file), T_cam_lidar);
  EXPECT_GE(gt.poses.size(), 10u);
  const af::ScanToScanOdometry odom(config);
  KittiOdometryRun run;
  Eigen::Isometry3d guess = Eigen::Isometry3d::Identity(), chained = Eigen::Isometry3d::Identity();
  for (std::size_t i = 1; i < features.size(); ++i) {
    const auto r = odom.register_scans(features[i - 1], features[i], guess);
    run.converged += r.converged ? 1 : 0;
    const Eigen::Isometry3d truth = gt.poses[i - 1].inverse() * gt.poses[i];
    const Eigen::Isometry3d err = truth.inverse() * r.T_prev_curr;
    run.translation_error_m.push_back(err.translation().norm());
    run.rotation_error_deg.push_back(arbor::rotation_angle_rad(err.linear()) / kDeg);
    run.distance_m += truth.translation().norm();
    guess = r.T_prev_curr;
    chained = chained * r.T_prev_curr;
  }
  const Eigen::Isometry3d gt_end = gt.poses.front().inverse() * gt.poses[features.size() - 1];
  run.end_point_error_m = (gt_end.translation() - chained.translation()).norm();
  return run;
}

void report(const char* what, const KittiOdometryRun& run) {
  std::printf(
      "[ odometry ] %s: median %.1f mm %.3f deg, max %.1f mm %.3f deg, end point %.1f mm over %.2f m "
      "(%.2f %%), %d/9 converged\n",
      what, 1000 * median(run.translation_error_m), median(run.rotation_error_deg),
      1000 * *std::max_element(run.translation_error_m.begin(), run.translation_error_m.end()),
      *std::max_element(run.rotation_error_deg.begin(), run.rotation_error_deg.end()),
      1000 * run.end_point_error_m, run.distance_m, 100 * run.end_point_error_m / run.distance_m,
      run.converged);
}

}  // namespace

// Odometry alone (no mapping) on KITTI 05 frames 0-9 against the official ground truth (which agrees
// with the scans to about 1 % here). Measured while the other stages were being tuned: median
// 12-14 mm and 0.04-0.06 deg per frame, end-point drift 1.7-2.1 % of the 5.15 m travelled. Asserted with
// about 50 % margin: the stages before the odometry are tuned by others and the figures move by a few mm when
// they change. (The 3 cm / 0.1 deg / 1.5 % are for the output after mapping.)
TEST(ScanToScanOdometryKitti, Sequence05RelativePoses) {
  const auto run = run_kitti("05", "05.txt", af::OdometryConfig{});
  report("KITTI 05", run);
  EXPECT_LT(median(run.translation_error_m), 0.020);
  EXPECT_LT(median(run.rotation_error_deg), 0.09);
  EXPECT_LT(*std::max_element(run.translation_error_m.begin(), run.translation_error_m.end()), 0.04);
  EXPECT_LT(*std::max_element(run.rotation_error_deg.begin(), run.rotation_error_deg.end()), 0.2);
  EXPECT_LT(run.end_point_error_m / run.distance_m, 0.03);
  EXPECT_GE(run.converged, 7);
}

// Sequence 00 against SemanticKITTI's poses (the official ground truth is wrong for these frames,
// see data/README.md), and 07 (nearly stopped: judged by absolute errors). Measured: 00 median
// 9-12 mm, 0.04-0.06 deg, end point 54-67 mm over 6.7 m; 07 median 4-6 mm, 0.013-0.016 deg, end
// point 32-45 mm over 1.1 m.
TEST(ScanToScanOdometryKitti, Sequences00And07RelativePoses) {
  const auto run00 = run_kitti("00", "00_semantickitti.txt", af::OdometryConfig{});
  report("KITTI 00", run00);
  EXPECT_LT(median(run00.translation_error_m), 0.020);
  EXPECT_LT(median(run00.rotation_error_deg), 0.09);
  EXPECT_LT(run00.end_point_error_m / run00.distance_m, 0.02);
  const auto run07 = run_kitti("07", "07.txt", af::OdometryConfig{});
  report("KITTI 07", run07);
  EXPECT_LT(median(run07.translation_error_m), 0.012);
  EXPECT_LT(median(run07.rotation_error_deg), 0.04);
  EXPECT_LT(run07.end_point_error_m, 0.08);
}

// Step 2 with the walls as well (edge_step_plane_stride): not LeGO-LOAM's rule, measured here
// because it halves the drift. Measured on 05: median 7-8 mm, 0.02-0.025 deg, end point 0.6-1.0 %.
TEST(ScanToScanOdometryKitti, Sequence05WithPlanesInTheEdgeStep) {
  af::OdometryConfig config;
  config.edge_step_plane_stride = 20;
  const auto run = run_kitti("05", "05.txt", config);
  report("KITTI 05, planes in step 2", run);
  EXPECT_LT(median(run.translation_error_m), 0.012);
  EXPECT_LT(median(run.rotation_error_deg), 0.05);
  EXPECT_LT(run.end_point_error_m / run.distance_m, 0.015);
}
