#pragma once
// Scan Context (Kim and Kim, IROS 2018): a scan as a polar image around the sensor, rings x
// sectors, each bin the maximum height of its points; a rotation of the sensor about its vertical
// axis is a column shift of the image. The ring key (one value per ring, the row mean) does not
// change with that rotation and indexes the database; the sector key (one value per sector, the
// column mean) gives a fast first guess of the shift.
#include <Eigen/Core>

#include <vector>

namespace arbor::loop {

struct ScanContextConfig {
  int rings = 20;    ///< radial bins (the paper: 20)
  int sectors = 60;  ///< angular bins (the paper: 60, 6 deg each)
  /// Radius of the descriptor, m: Scan Context's 80 m, kept for the vineyard as well. Inside a row
  /// the vines hide everything beyond a few metres at any radius; the places a vineyard robot can
  /// recognise are on the headlands, and there it is the far view (the plot's border, the trees
  /// and buildings around it, the far row ends) that tells them apart. On the simulated vineyard's
  /// serpentine route the true match of a headland revisit was the best of all past keyframes for
  /// 5 of 42 revisits at 20 m, 13 at 40 m, 27 at 60 m, 31 at 80 m and 28-29 at 100-120 m
  /// (docs/results.md, "Loop detection").
  double max_range_m = 80.0;
  /// Added to every point's height so that occupied bins are positive and empty ones 0: the
  /// sensor's height above the ground (the robot's LiDAR: 1 m; Scan Context's KITTI default: 2 m).
  double sensor_height_m = 1.0;
  void validate() const;  ///< throws std::invalid_argument("scan_context.<field>: ...")
};

struct ScanContext {
  Eigen::MatrixXf descriptor;  ///< rings x sectors, max height + sensor_height_m, 0 = empty
  Eigen::VectorXf ring_key;    ///< per ring, the mean of its row
  Eigen::VectorXf sector_key;  ///< per sector, the mean of its column
};

/// The descriptor of a scan in its sensor frame (x forward, z up). Points beyond max_range_m, at
/// the origin or not finite are ignored; a bin's value is clamped at 0 from below.
/// Sector s covers azimuths [s, s + 1) * 2 pi / sectors from the +x axis, counter-clockwise.
ScanContext make_scan_context(const std::vector<Eigen::Vector3f>& points, const ScanContextConfig& config);

/// Mean over the column pairs with at least one non-empty side of (1 - cosine similarity), with
/// b's columns shifted by `shift` (column j of a against column (j + shift) mod sectors of b); an
/// empty column against a non-empty one counts as 1. 0 = identical, 1 = unrelated. 1 when both are
/// empty everywhere.
double column_distance(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b, int shift);

/// The shift minimising the L1 distance between sector key a and b shifted (same convention).
int sector_key_shift(const Eigen::VectorXf& a, const Eigen::VectorXf& b);

struct ScanContextMatch {
  double distance = 1.0;  ///< column_distance at the best shift
  int shift = 0;          ///< b's columns shifted by this match a's
  /// The yaw of the query's sensor in the candidate's frame implied by the shift (rad, in
  /// (-pi, pi]): the registration's initial rotation.
  double yaw_rad = 0.0;
};

/// Stage 2 of the search: the sector key's shift, then every shift within
/// +-round(search_ratio * sectors) of it (search_ratio >= 0.5 tries them all).
ScanContextMatch match_scan_contexts(const ScanContext& query, const ScanContext& candidate,
                                     double search_ratio);

}  // namespace arbor::loop
