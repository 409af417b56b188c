#pragma once
// The LiDAR front end (LeGO-LOAM): deskew -> range image -> ground -> segmentation -> features ->
// scan-to-scan odometry -> scan-to-map mapping, and the transform fusion that outputs a pose at the
// scan rate: the last mapped pose composed with the odometry since then (mapping runs on every
// scan here, so "since then" is the last increment until mapping refines it).
#include <Eigen/Geometry>

#include <deque>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/frontend/dense_odometry.hpp"
#include "arbor/frontend/features.hpp"
#include "arbor/frontend/ground.hpp"
#include "arbor/frontend/mapping.hpp"
#include "arbor/frontend/odometry.hpp"
#include "arbor/frontend/range_image.hpp"
#include "arbor/frontend/recovery.hpp"
#include "arbor/frontend/scan_check.hpp"
#include "arbor/frontend/segmentation.hpp"
#include "arbor/frontend/sensor_config.hpp"

namespace arbor::frontend {

/// Which front end registers the scans: LeGO-LOAM's (range image, features, two-step odometry,
/// scan-to-map mapping; the paper's) or the dense one (dense_odometry.hpp: any LiDAR, no beam table).
enum class FrontendKind { Lego, Dense };
const char* to_string(FrontendKind kind);
/// "lego" or "dense"; throws std::invalid_argument naming the accepted values.
FrontendKind frontend_kind_from_string(const std::string& name);

struct LidarFrontendConfig {
  FrontendKind kind = FrontendKind::Lego;
  SensorConfig sensor = sensor_preset("os1-64");
  /// `sensor: auto` (or `--sensor auto`): the run fits the sensor to its first scans before it
  /// starts (frontend::fit_sensor), and this is false again with `sensor` the fit.
  bool sensor_auto = false;
  ProjectionConfig projection;
  GroundConfig ground;
  SegmentationConfig segmentation;
  FeatureConfig features;
  OdometryConfig odometry;
  MappingConfig mapping;    ///< also the keyframe rule of the dense front end
  DenseConfig dense;        ///< the dense front end (kind Dense)
  RecoveryConfig recovery;  ///< retrying poor registrations from other starts (fast motion), both kinds
  /// Deskew scans that carry per-point times at constant velocity (see the two fields below;
  /// KITTI's scans have no times and are already deskewed).
  bool deskew = true;
  /// Deskew with the planar part of that motion only (x, y, yaw in the sensor frame). On a field
  /// robot the roll, pitch and height increments are chassis vibration (several Hz, reversing from
  /// one scan to the next), and deskewing with last scan's reversed one feeds the error back: on the
  /// simulated vineyard the full 6-DoF constant-velocity deskew oscillates in height and diverges.
  bool deskew_planar_only = true;
  /// The deskew velocity is the mean over this many past scans (the pose difference across them),
  /// not the last increment: an error in the increment skews the next scan, whose registration then
  /// errs the other way, and with the last increment alone (1) that loop diverges in the simulated
  /// vineyard (x oscillating scan to scan); averaging damps it.
  int deskew_velocity_window = 10;
  /// Scans further apart than this many sweep periods (a recording that kept one sweep in five, a
  /// stream that drops frames) are deskewed twice: the motion of past scans says little about a
  /// sweep half a second later (a sensor swung by hand reverses in that time), so once the scan is
  /// registered it is deskewed again with the motion registered over its own interval, and the
  /// registration refined from there (the dense front end also searches the sweep's yaw rate about
  /// that interval's mean: see redeskewed()). 0: never. The first deskew of such a scan takes the
  /// last interval's motion alone, not the window's. On a simulated 2 Hz walk in the orchard (yaw up
  /// to 88 deg/s) the dense front end had 149 of 179 frames more than 0.2 m or 2 deg off without it
  /// and without recovery, none with both.
  double redeskew_gap_periods = 1.5;
  /// Fewer sharp + flat points than this in the current or previous scan: the odometry keeps the
  /// constant-velocity guess and a warning is raised.
  int min_odometry_features = 20;
  /// A stamp gap longer than this (a clock jump, or a long dropout) is not extrapolated at constant
  /// velocity (a 30 s jump would predict 300 scans of motion): the prediction is the last scan's
  /// increment as it was, and the velocity window restarts. Dropped frames below it are scaled. s
  double max_prediction_gap_s = 1.0;
  /// What a scan must be to be processed at all (the caller skips the others: see check_scan).
  ScanCheckConfig scan_check;
  void validate() const;  ///< validates every stage config (std::invalid_argument)
};

/// Wall time of each stage, milliseconds.
struct FrontendTimings {
  double deskew_ms = 0.0;
  double projection_ms = 0.0;
  double ground_ms = 0.0;
  double segmentation_ms = 0.0;
  double features_ms = 0.0;
  double odometry_ms = 0.0;
  double mapping_ms = 0.0;
  double total_ms() const {
    return deskew_ms + projection_ms + ground_ms + segmentation_ms + features_ms + odometry_ms + mapping_ms;
  }
};

struct FrontendResult {
  double stamp_s = 0.0;
  Eigen::Isometry3d T_world_lidar = Eigen::Isometry3d::Identity();  ///< fused output pose
  Eigen::Isometry3d T_prev_curr = Eigen::Isometry3d::Identity();    ///< the odometry increment used
  bool is_keyframe = false;
  bool mapped = false;  ///< the pose was refined against the map (false: odometry / prediction only)
  /// Neither the odometry nor the mapping could register the scan: the pose is the constant-velocity
  /// prediction alone.
  bool predicted_only = false;
  FrontendTimings timings;
  std::size_t edge_features = 0;    ///< less-sharp points of the scan
  std::size_t surf_features = 0;    ///< less-flat points of the scan
  int mapping_iterations = 0;       ///< LM iterations of the scan-to-map registration
  int mapping_correspondences = 0;  ///< edge + plane matches at its last association
  /// The registration left some direction unconstrained (kept at the prediction there): a long
  /// row or a corridor.
  bool degenerate = false;
  /// The registration from the prediction was poor (recovery.hpp) and the scan was registered again
  /// from other starts; `recovered`: one of them scored better and is the result.
  bool retried = false;
  bool recovered = false;
  std::vector<std::string> warnings;
};

class LidarFrontend {
 public:
  explicit LidarFrontend(const LidarFrontendConfig& config = {});
  ~LidarFrontend();
  LidarFrontend(LidarFrontend&&) noexcept;
  LidarFrontend& operator=(LidarFrontend&&) noexcept;
  LidarFrontend(const LidarFrontend&) = delete;
  LidarFrontend& operator=(const LidarFrontend&) = delete;

  /// One scan, in time order. The world frame is the LiDAR frame of the first scan. Throws
  /// std::invalid_argument for inconsistent channels (from the stages) or a stamp that goes back;
  /// callers check scans with check_scan first (an empty or near-empty scan is registered by
  /// prediction, but a scan from another sensor can throw or register garbage).
  FrontendResult process(const PointCloud& scan);

  const LidarFrontendConfig& config() const { return config_; }
  /// The last scan as the front end registered it: deskewed to its stamp when it was deskewed
  /// (per-point times and deskew on), else the scan given to process(). Valid until the next call.
  const PointCloud& last_scan(const PointCloud& given) const { return last_deskewed_ ? deskewed_ : given; }
  const ScanToMapMapping& mapping() const { return mapping_; }
  std::size_t scans_processed() const { return scans_; }
  const RecoveryMonitor& recovery() const { return recovery_; }

 private:
  /// The scan's features into curr_features_ (deskewed by `sweep` when given, else by sweep_motion()).
  void extract(const PointCloud& scan, FrontendResult& out, const Eigen::Isometry3d* sweep = nullptr);
  Eigen::Isometry3d sweep_motion() const;
  /// True when the scan of `dt_s` after the last is a sparse one (see redeskew_gap_periods).
  bool sparse(double dt_s) const;
  /// The sweep's motion at the rate registered between the last scan and `T_world_lidar`.
  Eigen::Isometry3d interval_sweep(const Eigen::Isometry3d& T_world_lidar, double dt_s) const;
  Eigen::Isometry3d odometry_increment(const FeatureSet& curr, double dt_s, FrontendResult& out,
                                       bool& predicted);
  /// The time since the last scan that the prediction extrapolates over (see max_prediction_gap_s).
  double prediction_dt(double stamp_s, FrontendResult& out);
  /// `scan`, deskewed at constant velocity when it has times (into deskewed_), else itself; by
  /// `sweep` when given, else by sweep_motion().
  const PointCloud& deskewed(const PointCloud& scan, const Eigen::Isometry3d* sweep = nullptr);
  FrontendResult process_dense(const PointCloud& scan);
  /// A sparse scan registered again, deskewed at rates about its own interval's (redeskew_gap_periods).
  DenseResult redeskewed(const PointCloud& scan, const DenseResult& first, double dt_s);
  /// The pose registered for the scan of `stamp_s`: the motion state for the next prediction.
  void advance(const Eigen::Isometry3d& T_world_lidar, double stamp_s, double dt_s, FrontendResult& out);

  LidarFrontendConfig config_;
  // Each stage keeps its buffers from scan to scan: the images, labels and feature lists of a
  // 64-beam scan are megabytes, and allocating them afresh costs more in page faults than the work.
  std::unique_ptr<RangeProjector> projector_;
  Segmenter segmenter_;
  FeatureExtractor extractor_;
  Projection projection_;
  std::vector<std::uint8_t> ground_;
  Segmentation segmentation_;
  FeatureSet curr_features_;
  ScanToScanOdometry odometry_;
  ScanToMapMapping mapping_;
  std::unique_ptr<DenseOdometry> dense_;  ///< kind Dense only
  RecoveryMonitor recovery_;
  Eigen::Isometry3d last_keyframe_ = Eigen::Isometry3d::Identity();  ///< the dense front end's
  std::size_t scans_ = 0;
  PointCloud deskewed_;  ///< the last scan, deskewed (when last_deskewed_)
  bool last_deskewed_ = false;
  double last_stamp_s_ = 0.0;
  FeatureSet prev_features_;
  Eigen::Isometry3d last_pose_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d last_increment_ = Eigen::Isometry3d::Identity();
  double last_dt_s_ = 0.0;
  std::deque<std::pair<double, Eigen::Isometry3d>> history_;  ///< (stamp, output pose), oldest first
};

}  // namespace arbor::frontend
