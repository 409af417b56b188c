#pragma once
// A correlative search over planar poses (x, y, yaw) around a guess: the source's points above the
// ground, seen from above, scored against a smoothed occupancy grid of the target's, over the whole
// search window at once (Olson's real-time correlative scan matching, 2009; Cartographer's loop
// closure search does the same, with branch and bound). It gives registration its starts: a few
// distinct poses that score well, in place of a fixed set of offsets and yaws each registered from
// scratch, and says how many places along a row look alike.
//
// Two levels: every pose of a coarse lattice (cells pooled 3 x 3 by their maximum, so a coarse
// score bounds the fine scores beneath it), then the best coarse poses refined on the fine lattice.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <vector>

namespace arbor::registration {

struct CorrelativeSearchConfig {
  double cell_m = 0.2;    ///< fine grid cell and translation step, m
  double sigma_m = 0.2;   ///< a target point scores exp(-d^2 / 2 sigma^2) at distance d
  int coarse_factor = 3;  ///< coarse cell = this many fine cells (and translation step)
  /// The window, in the source's frame at the guess: +-x (along the track, where odometry drifts
  /// most), +-y, +-yaw.
  double window_x_m = 6.0;
  double window_y_m = 6.0;
  double window_yaw_rad = 0.26;
  double coarse_yaw_step_rad = 0.035;
  double fine_yaw_step_rad = 0.0087;
  /// Only points in this height band of each cloud's own frame (above the ground, below the tops).
  double band_low_m = -0.5;
  double band_high_m = 3.0;
  double max_range_m = 40.0;             ///< and within this distance of the cloud's origin, m
  double source_leaf_m = 0.4;            ///< the source is thinned to one point per cell of this side, m
  std::size_t max_source_points = 3000;  ///< and then evenly to at most this many (0: no limit)
  int coarse_peaks = 6;                  ///< coarse poses refined
  int peaks = 4;                         ///< distinct poses returned, best first
  double peak_separation_m = 0.5;        ///< poses closer than this (m, or a coarse yaw step) are one
  void validate() const;                 ///< throws std::invalid_argument("correlative.<field>: <why>")
};

struct PosePeak {
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  double score = 0.0;  ///< mean per source point, in [0, 1]
};

/// The best distinct poses of the window, best first (fewer when the window holds fewer, none
/// when either cloud has no point in the band). Each keeps the guess's roll, pitch and height.
/// Deterministic (serial).
std::vector<PosePeak> correlative_search(const std::vector<Eigen::Vector3f>& source,
                                         const std::vector<Eigen::Vector3f>& target,
                                         const Eigen::Isometry3d& guess,
                                         const CorrelativeSearchConfig& config);

}  // namespace arbor::registration
