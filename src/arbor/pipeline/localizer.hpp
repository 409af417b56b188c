#pragma once
// Localisation in a saved map (io/map_bundle.hpp): `arbor localize`. The front end runs as in
// mapping (its odometry, in its own frame, is the motion prior); each scan is then registered
// against the prior map (the bundle's keyframes at their optimised poses, as the dense front end's
// voxel Gaussians) from the prediction map <- odom x odometry, and the correction map <- odom
// follows the registrations, as a localiser publishing map -> odom does.
//
// Without a pose (at the start, or when tracking is lost) it relocalises globally: the scan's Scan
// Context against every map keyframe's (the ring keys first, then the column-shift distance), then
// NDT-ICP of the scan onto the map around each of the best few candidates from the yaw the shift
// implies, accepted only when the paper's alignment score passes, the registration is not
// ambiguous (its best rival more than 0.5 m away scores clearly worse) and no other candidate place
// passes as well. A pose it is not confident in is never reported: a scan is `relocalising` until
// the first fix, `tracking` while the registrations against the map agree with it, and `lost` when
// they stop agreeing (and relocalisation runs again).
#include <Eigen/Geometry>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/frontend/dense_odometry.hpp"
#include "arbor/frontend/lidar_frontend.hpp"
#include "arbor/io/map_bundle.hpp"
#include "arbor/pipeline/slam_config.hpp"

namespace arbor::pipeline {

/// Relocalising: no pose yet, searching; tracking: a pose it is confident in; lost: tracking was
/// lost, or the search has found nothing for LocalizerConfig::search_lost_after_s (it goes on).
enum class LocalizerStatus { Relocalising, Tracking, Lost };
const char* to_string(LocalizerStatus status);

struct LocalizerConfig {
  /// The front end (its sensor from the bundle's config.yaml) and the relocalisation's shared parts:
  /// the descriptor search (scan_context), NDT-ICP (ndt_icp) and registration_leaf_m.
  SlamConfig slam = SlamConfig::for_mode("sc-ndt-icp");
  /// A candidate place's registration: the loop verifier's NDT-ICP with the correlative search's
  /// window narrowed to +-2.5 m. Keyframes lie a metre or less apart, so the nearest one is close;
  /// the loops' +-6 m let an orchard scan slide to the tree row 9 m on, which fitted better.
  registration::NdtIcpConfig relocalisation = relocalisation_defaults();
  static registration::NdtIcpConfig relocalisation_defaults();
  /// The registration against the prior map (the dense front end's, with its voxel map).
  frontend::DenseConfig tracking;
  /// Relocalisation: candidates by ring key, then by column distance at most this.
  int ring_key_candidates = 25;
  int registered_candidates = 5;
  double max_context_distance = 0.4;
  /// The map around a candidate: keyframes within this of it, m.
  double candidate_radius_m = 25.0;
  /// Two candidate fixes further apart than this are different places: both passing is ambiguous.
  double distinct_fix_m = 2.0;
  /// Relocalisation is tried at most every this many scans (each try costs NDT-ICP runs).
  int relocalise_every = 5;
  /// The best candidate place's share of points on the map's upright surfaces must be at least
  /// this times any other place's: else the scan fits two places and no fix is taken.
  double min_fix_score_ratio = 1.3;
  /// Against the map's own score (the median share of its keyframes on its upright surfaces, at
  /// their poses): a fix needs at least min_fix_map_score of it, a tracked scan min_track_map_score.
  /// In the simulated orchard and vineyard (short routes) the maps scored 0.187 / 0.157; sessions 2-4
  /// fixed at 0.93-0.94 / 0.86-0.97 of that and tracked at 0.92 / 0.88; wrong fixes that passed
  /// every other test scored 0.43 (orchard perimeter, outside the map), 0.56 (another vineyard
  /// alley: all alleys look alike up close) and 0.13 (the vineyard's scans in the orchard's map).
  double min_fix_map_score = 0.7;
  double min_track_map_score = 0.5;
  /// A fix must lie within this of the keyframe whose descriptor proposed it (xy, m): a
  /// registration that slid further has found another place that looks alike.
  double max_fix_offset_m = 3.0;
  /// A fix is taken only when a later try (relocalise_every scans on) finds the same correction
  /// map <- odom within these (two independent registrations of different scans agree).
  double confirm_m = 0.5;
  double confirm_rad = 0.035;
  /// Tracking: a registration that moves the prediction by more than this, or whose share of
  /// points on the map's upright surfaces falls below min_score_ratio of the recent median, does
  /// not count; after lost_after such scans in a row the localiser is lost.
  double max_correction_m = 1.0;
  double max_correction_rad = 0.1;
  double min_score_ratio = 0.6;
  int lost_after = 3;
  /// Relocalising for longer than this without a fix (from the start, or since tracking was lost):
  /// the scans are `lost`, the localiser's word for "not in this map as far as it can tell" (it keeps
  /// trying). The first fix is expected within it inside the mapped area.
  double search_lost_after_s = 5.0;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

struct LocalizerFrame {
  double stamp_s = 0.0;
  LocalizerStatus status = LocalizerStatus::Relocalising;
  /// The LiDAR's pose in the map frame: meaningful only when status is Tracking.
  Eigen::Isometry3d T_map_lidar = Eigen::Isometry3d::Identity();
  /// The front end's odometry at this scan (its own frame; map_from_odom() x this = T_map_lidar).
  Eigen::Isometry3d T_odom_lidar = Eigen::Isometry3d::Identity();
  bool fixed_here = false;   ///< a global relocalisation succeeded at this scan
  double score = 0.0;        ///< share of the scan on the map's upright surfaces (tracking)
  int relocalise_tries = 0;  ///< candidate registrations run at this scan
  double ms = 0.0;
  std::string note;  ///< why a fix was refused, or tracking was lost (empty otherwise)
};

class Localizer {
 public:
  /// Throws std::invalid_argument for a bundle without keyframes or an invalid config.
  Localizer(const io::MapBundle& map, const LocalizerConfig& config);
  ~Localizer();
  Localizer(Localizer&&) noexcept;
  Localizer& operator=(Localizer&&) noexcept;

  /// Starts tracking from a given pose (an operator's /initialpose) at the next scan instead of
  /// relocalising; it is checked like any other fix.
  void set_initial_pose(const Eigen::Isometry3d& T_map_lidar);
  /// One scan, in time order.
  LocalizerFrame process(const PointCloud& scan);
  /// The same with the odometry given (T_odom_lidar from a front end of the same configuration that
  /// already ran on this scan, as a mapping run extending the map has): the localiser's own front
  /// end is then not run. Use one form or the other for a whole recording.
  LocalizerFrame process(const PointCloud& scan, const Eigen::Isometry3d& T_odom_lidar);
  /// T_map_odom: the correction of the front end's odometry (map -> odom).
  const Eigen::Isometry3d& map_from_odom() const { return T_map_odom_; }

 private:
  struct Candidate;
  bool relocalise(const PointCloud& scan, const Eigen::Isometry3d& T_odom_lidar, LocalizerFrame& out);
  bool track(const PointCloud& scan, const Eigen::Isometry3d& T_odom_lidar, LocalizerFrame& out);
  std::vector<Eigen::Vector3f> map_around(const Eigen::Vector3d& centre) const;
  /// A registration from `from` that ended at `to` moved by at most max_correction_m / _rad.
  bool small_step(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to) const;

  LocalizerConfig config_;
  std::vector<Eigen::Isometry3d> keyframe_poses_;
  std::vector<std::vector<Eigen::Vector3f>> keyframe_clouds_;  ///< LiDAR frame, registration_leaf_m
  std::vector<loop::ScanContext> contexts_;
  frontend::LidarFrontend frontend_;
  std::unique_ptr<frontend::DenseOdometry> tracker_;  ///< holds the prior map
  Eigen::Isometry3d T_map_odom_ = Eigen::Isometry3d::Identity();
  bool have_pose_ = false, initial_pose_ = false;
  Eigen::Isometry3d initial_T_map_lidar_ = Eigen::Isometry3d::Identity();
  std::vector<double> recent_scores_;
  double map_score_ = 0.0;  ///< the median score of the map's own keyframes on it
  std::optional<Eigen::Isometry3d> pending_T_map_odom_;  ///< a fix waiting for its confirmation
  int poor_ = 0;
  double search_since_s_ = 0.0;  ///< stamp at which the present search began
  bool searching_ = false;
  std::size_t scans_ = 0, last_try_ = 0;
  bool tried_ = false;
};

}  // namespace arbor::pipeline
