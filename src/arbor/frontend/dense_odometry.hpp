#pragma once
// The dense front end (`frontend: dense`): every scan registered against a local map of raw points,
// with no range image, ring or beam table, so that it runs on any LiDAR (spinning, solid-state,
// merged clouds). A scan is thinned to one point per source voxel and registered to the map's voxel
// Gaussians (gaussian_voxel_map.hpp) by generalised-ICP-style point-to-distribution least squares:
// each point is pulled onto the nearest voxel's surface (in-plane pull 1e-3 of the normal one), a
// Tukey kernel on that distance, and correspondences gated by a threshold that adapts to how far
// the motion model has been wrong so far (KISS-ICP's adaptive threshold: 3 sigma of the deviation
// between the constant-velocity prediction and the registered pose, Vizzo et al. 2023); the kernel's
// scale follows the median residual of each search. Directions
// the scan does not constrain (a long row, a corridor) are detected from the normal equations and
// kept at the prediction (Zhang et al. 2016). The registered scan's points then join the map.
#include <Eigen/Geometry>

#include <memory>
#include <string>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/core/voxel_grid.hpp"
#include "arbor/frontend/correspondences.hpp"
#include "arbor/frontend/gaussian_voxel_map.hpp"
#include "arbor/frontend/lm_solver.hpp"
#include "arbor/frontend/recovery.hpp"

namespace arbor::frontend {

struct DenseConfig {
  GaussianVoxelMapConfig map = dense_map_defaults();  ///< 0.5 m voxels of at most 20 points, within 100 m
  double source_leaf_m = 0.5;        ///< the scan is registered with one point per voxel of this, m
  double map_leaf_m = 0.15;          ///< and joins the map with one point per voxel of this, m
  double initial_threshold_m = 2.0;  ///< correspondence gate until the motion model has been measured, m
  double min_threshold_m = 0.1;      ///< the gate never closes below this, m
  double min_motion_m = 0.1;         ///< scans that moved less do not update the threshold, m
  int min_correspondences = 50;      ///< fewer, and the scan keeps the prediction (with a warning)
  /// A scan without per-point times is timed from its points' azimuths (a spinning sensor's sweep,
  /// see with_azimuth_times) and deskewed at constant velocity. Off for clouds that are already
  /// motion-compensated.
  bool azimuth_times = true;
  /// Converged when a step right after a fresh search is below these. 1e-5 rad and 0.1 mm took 22
  /// steps a scan on 64-beam scans through an orchard, these 15, for 1.40 % drift either way over
  /// 600 scans (31 against 45 ms a scan), and the KITTI clips within 0.7 mm per frame.
  double step_tolerance_rad = 1e-4;
  double step_tolerance_m = 1e-3;
  /// The kernel's scale, re-estimated at each search from the median point-to-plane distance (as
  /// the LeGO mapping stage does). Tying it to the gate instead (a fraction of the adaptive
  /// threshold, as KISS-ICP does) left it at 3.3 m in the vineyard, where the chassis' vibration
  /// inflates the threshold through its 120 m lever, and the canopy's scatter then weighed fully.
  RobustConfig robust = dense_robust_defaults();
  LmConfig lm = dense_lm_defaults();
  static RobustConfig dense_robust_defaults();
  static LmConfig dense_lm_defaults();  ///< 30 iterations, correspondences re-searched every one
  /// 0.5 m voxels: on the first ten scans of KITTI 00, 05 and 07, 1 m voxels (KISS-ICP's size for
  /// this range) gave a median per-scan error of 9-13 mm and 0.6-1.0 % end drift, 0.5 m 6-8 mm and
  /// 0.8-0.9 % (the smaller voxels mix fewer surfaces: a corner voxel's plane is no surface's).
  static GaussianVoxelMapConfig dense_map_defaults();
  void validate() const;  ///< throws std::invalid_argument("dense.<field>: ...")
};

struct DenseResult {
  Eigen::Isometry3d T_world_lidar = Eigen::Isometry3d::Identity();
  bool registered = false;  ///< false: the prediction was kept (see warning)
  bool converged = false;
  bool degenerate = false;  ///< some direction was unconstrained and kept at the prediction
  int iterations = 0;
  int correspondences = 0;
  int source_points = 0;
  double threshold_m = 0.0;  ///< the correspondence gate used
  /// The share of the scan's thinned points on the map's surfaces at the result (within 0.1 m of a
  /// voxel's plane): the score recovery.hpp judges a solution by.
  double score = 0.0;
  bool retried = false;    ///< the solution from the prediction was poor: other starts were tried
  bool recovered = false;  ///< ... and one of them scored better and was kept
  std::string warning;
};

class DenseOdometry {
 public:
  /// Points nearer than min_range_m or farther than max_range_m are dropped (the sensor's range;
  /// max_range_m is also the lever of the adaptive threshold).
  explicit DenseOdometry(const DenseConfig& config = {}, double min_range_m = 0.5,
                         double max_range_m = 100.0);
  ~DenseOdometry();
  DenseOdometry(DenseOdometry&&) noexcept;
  DenseOdometry& operator=(DenseOdometry&&) noexcept;
  const DenseConfig& config() const { return config_; }

  /// Registers `scan` (LiDAR frame, deskewed) from the predicted pose, then adds it to the map at
  /// the registered pose. The first scan is taken at the prediction. With `retry`, a poor solution
  /// is registered again from the monitor's other starts and the best kept (recovery.hpp). Throws
  /// std::invalid_argument for a non-finite prediction.
  DenseResult process(const PointCloud& scan, const Eigen::Isometry3d& predicted,
                      RetryContext* retry = nullptr);
  /// process() in two steps: register without changing the map (again, with another deskew of the
  /// same scan, as often as needed: the last call's scan is the one committed), then commit the
  /// result: the map, the adaptive gate (against `predicted`, the motion model's guess) and the
  /// result's score into `monitor`.
  DenseResult register_scan(const PointCloud& scan, const Eigen::Isometry3d& predicted,
                            RetryContext* retry = nullptr);
  void commit(const DenseResult& result, const Eigen::Isometry3d& predicted,
              RecoveryMonitor* monitor = nullptr);
  /// A prior map: `world` points added to the map as they are (a saved map to localise in, at its
  /// map_leaf_m). register_scan() then aligns scans against it; commit() is not meant to follow
  /// (it would add the scan and drop voxels far from it).
  void add_prior_map(const std::vector<Eigen::Vector3d>& world);
  const GaussianVoxelMap& map() const { return map_; }
  double threshold_m() const;  ///< the gate the next scan will use

 private:
  /// One registration of the thinned scan from `start`.
  struct Solution {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    bool ok = false;  ///< enough correspondences and a finite result
    bool converged = false, degenerate = false;
    int iterations = 0, correspondences = 0;
    std::string stop_reason;
    double score = 0.0;
  };
  Solution solve(const Eigen::Isometry3d& start, double gate_m) const;
  Solution solve_on(const GaussianVoxelMap& map, const std::vector<Eigen::Vector3f>& points,
                    const Eigen::Isometry3d& start, double gate_m) const;
  /// The best few distinct solutions from `starts` on a coarsened map (the retry's first step).
  std::vector<Eigen::Isometry3d> coarse_solutions(const std::vector<Eigen::Isometry3d>& starts) const;
  double score(const Eigen::Isometry3d& T) const;
  void update_threshold(const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& registered);
  void add_to_map(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& T);

  DenseConfig config_;
  double min_range_m_, max_range_m_;
  GaussianVoxelMap map_;
  std::unique_ptr<VoxelGrid> source_grid_, map_grid_;
  std::vector<Eigen::Vector3f> in_range_;
  std::vector<Eigen::Vector3f> thinned_;  ///< in_range_, one point per source voxel
  double deviation_sq_sum_ = 0.0;         ///< sum of the squared model deviations, m^2
  int deviations_ = 0;
  Eigen::Vector3d last_translation_ = Eigen::Vector3d::Zero();
  double odometer_m_ = 0.0;  ///< distance travelled, registered scan to registered scan, m
  std::size_t scans_ = 0;
};

}  // namespace arbor::frontend
