#pragma once
// The drift gate (ours): a loop claims where the query keyframe is relative to its match; the
// odometry claims it too. Odometry drifts, but by a bounded share of the path it travelled between
// the two: a loop that puts the query 100 m from where 260 m of odometry put it is not a loop. A
// place descriptor is blind to this (that is its point: it does not trust the odometry's position),
// so the gate runs after it, before the registration, and costs nothing. LeGO-LOAM's Euclidean
// search is the same idea with a fixed 7 m: here the bound grows with the path, so a large drift
// after a long run is still closed.
#include <Eigen/Geometry>

namespace arbor::loop {

struct DriftGateConfig {
  /// The bound: min_m + fraction x the odometry path between the two keyframes. LiDAR odometry
  /// drifts 0.5-2 % of its path (KITTI, the simulated vineyard): 10 % is a wide margin.
  double fraction = 0.10;
  double min_m = 5.0;
  bool enabled = true;
  void validate() const;  ///< throws std::invalid_argument("drift_gate.<field>: ...")
};

/// The bound for a path of path_m between the two keyframes.
double drift_bound_m(double path_m, const DriftGateConfig& config);

/// How far apart the odometry and the loop put the query in its match's frame: the translation of
/// odometry_match_query^-1 * loop_match_query, m.
double drift_disagreement_m(const Eigen::Isometry3d& odometry_match_query,
                            const Eigen::Isometry3d& loop_match_query);

/// True when the gate is off or the disagreement is within the bound. A non-finite input fails.
bool plausible_loop(const Eigen::Isometry3d& odometry_match_query, const Eigen::Isometry3d& loop_match_query,
                    double path_m, const DriftGateConfig& config);

}  // namespace arbor::loop
