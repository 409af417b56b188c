#pragma once
// LeGO-LOAM's mapping stage (Shan and Englot, IROS 2018, Sec. III-E; LOAM's scan-to-map matching):
// the scan's less-sharp and less-flat features, voxel-downsampled, are registered against the
// local map by 6-DoF Levenberg-Marquardt with edge-to-line (PCA of the 5 nearest map edge points,
// largest eigenvalue > 3x the second) and plane-to-patch (plane through the 5 nearest map surf
// points, each within 0.2 m of it) residuals and robust weights. A scan that moved far enough from
// the last keyframe becomes a keyframe and its features enter the map.
//
// Keyframe rule: LeGO-LOAM's saveKeyFramesAndFactor adds a keyframe when the pose moved > 0.3 m
// from the last one and has no rotation test (LIO-SAM later added 0.2 rad). The defaults here are
// 1 m or 0.2 rad: at 0.3 m a slow field robot adds a keyframe every few scans and the map window of
// max_keyframes covers only a few metres behind it.
#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

#include "arbor/core/voxel_grid.hpp"
#include "arbor/frontend/correspondences.hpp"
#include "arbor/frontend/lm_solver.hpp"
#include "arbor/frontend/local_map.hpp"
#include "arbor/frontend/recovery.hpp"
#include "arbor/frontend/scan_types.hpp"

namespace arbor::frontend {

/// Map edges: the 5 nearest map edge points, all within 1 m, PCA line with ratio 3 (LOAM / LeGO-LOAM).
CorrespondenceConfig scan_to_map_edges();
/// Map planes: the 5 nearest map surf points, all within 1 m, each within 0.2 m of the plane.
CorrespondenceConfig scan_to_map_planes();

struct MappingConfig {
  CorrespondenceConfig edge = scan_to_map_edges();
  CorrespondenceConfig planar = scan_to_map_planes();
  RobustConfig robust;  ///< Tukey bisquare, scale from the median distance
  LmConfig lm;          ///< 30 iterations, re-search every 5 (LeGO-LOAM: 10 iterations, search each)
  double step_tolerance_rad = 1e-5;
  double step_tolerance_m = 1e-4;
  double scan_edge_leaf_m = 0.2;  ///< voxel leaf of the scan's less-sharp points (LeGO-LOAM: 0.2 m)
  /// Voxel leaf of the scan's less-flat points (LeGO-LOAM: 0.4 m). Along a vine row the canopy's
  /// faces are what fixes the position along the row, and coarse voxels blur them: over the first
  /// 120 s of the serpentine route (two seeds) the estimate fell behind the truth by 0.58 / 0.48 m
  /// after 78 m with 0.5 m here and 0.4 m in the map, and by 0.34 / 0.34 m with 0.3 m in both, at
  /// 6 % more time per scan.
  double scan_surf_leaf_m = 0.3;
  /// Fewer (edge + surf) scan points than this, or fewer matched, and the scan is not registered:
  /// the prediction is kept and a warning is raised (LeGO-LOAM: 10 edges and 100 surfs).
  int min_features = 100;
  double keyframe_distance_m = 1.0;  ///< see the header comment (LeGO-LOAM: 0.3 m)
  double keyframe_angle_rad = 0.2;   ///< see the header comment (LeGO-LOAM: none)
  LocalMapConfig local_map;
  void validate() const;  ///< throws std::invalid_argument("mapping.<field>: ...")
  /// The keyframe rule: `since_last` (the pose relative to the last keyframe) moved more than
  /// keyframe_distance_m or turned more than keyframe_angle_rad. The dense front end keeps it too.
  bool is_keyframe_step(const Eigen::Isometry3d& since_last) const;
};

struct MappingResult {
  Eigen::Isometry3d T_world_lidar = Eigen::Isometry3d::Identity();
  bool registered = false;  ///< LM ran on enough correspondences (false: the prediction is returned)
  bool converged = false;
  bool degenerate = false;  ///< some direction was unconstrained (kept at the prediction)
  bool is_keyframe = false;
  int iterations = 0;
  int correspondences = 0;
  int edge_matches = 0;
  int plane_matches = 0;
  /// The share of the scan's (downsampled) features matched to the map at the result: the score
  /// recovery.hpp judges a solution by.
  double score = 0.0;
  bool retried = false;    ///< the solution from the prediction was poor: other starts were tried
  bool recovered = false;  ///< ... and one of them scored better and was kept
  std::string warning;     ///< empty when all went well
};

class ScanToMapMapping {
 public:
  explicit ScanToMapMapping(const MappingConfig& config = {});
  ~ScanToMapMapping();
  ScanToMapMapping(ScanToMapMapping&&) noexcept;
  ScanToMapMapping& operator=(ScanToMapMapping&&) noexcept;
  ScanToMapMapping(const ScanToMapMapping&) = delete;
  ScanToMapMapping& operator=(const ScanToMapMapping&) = delete;
  const MappingConfig& config() const { return config_; }

  /// Registers `features` (LiDAR frame, deskewed to the scan stamp) starting from the predicted
  /// pose. The first scan is taken at the prediction and becomes the first keyframe. With `retry`,
  /// a poor solution is registered again from the monitor's other starts and the best kept
  /// (recovery.hpp). A non-finite prediction throws std::invalid_argument.
  MappingResult process(const FeatureSet& features, const Eigen::Isometry3d& T_world_lidar_predicted,
                        RetryContext* retry = nullptr);
  /// process() in two steps: register without changing the map (again, with other features of
  /// the same scan, as often as needed: the last call's features are the scan's), then commit the
  /// result (the keyframe decision; its score into `monitor`).
  MappingResult register_scan(const FeatureSet& features, const Eigen::Isometry3d& T_world_lidar_predicted,
                              RetryContext* retry = nullptr);
  void commit(MappingResult& result, RecoveryMonitor* monitor = nullptr);

  const LocalMap& local_map() const { return map_; }
  bool has_keyframe() const { return has_keyframe_; }
  const Eigen::Isometry3d& last_keyframe_pose() const { return last_keyframe_; }
  void reset();

 private:
  /// LM from the prediction; fills r and returns false (r keeps the prediction) on too few matches.
  bool align(const Eigen::Isometry3d& predicted, MappingResult& r) const;
  bool is_new_keyframe(const Eigen::Isometry3d& T_world_lidar) const;
  void add_keyframe(const Eigen::Isometry3d& T_world_lidar);

  MappingConfig config_;
  LocalMap map_;
  bool has_keyframe_ = false;
  Eigen::Isometry3d last_keyframe_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3f> scan_edges_, scan_surfs_;  ///< of the last processed scan, LiDAR frame
  std::unique_ptr<VoxelGrid> edge_grid_, surf_grid_;      ///< the scan's leaves (null: leaf 0, keep all)
  std::vector<Eigen::Vector3f> finite_;                   ///< scratch
};

}  // namespace arbor::frontend
