#pragma once
// Recovery from fast motion. A constant-velocity prediction is a good start for a robot at 10 Hz,
// and a bad one for a sensor swung by hand at 2 Hz (tens of degrees between scans, reversing), where
// registration from it can converge on the wrong alignment; that scan then joins the map and every
// later one follows it. So each registration is scored by how much of the scan lies on the map's
// surfaces; a score well below the recent ones, or a step no platform makes, marks the solution as
// poor, and the scan is registered again from other starts (the last pose, i.e. no motion, and the
// prediction, each also turned about the sensor's vertical axis by a ladder of yaw offsets); the
// best-scoring solution is kept and the scan counted. Both front ends use it.
#include <Eigen/Geometry>

#include <cstddef>
#include <deque>
#include <vector>

namespace arbor::frontend {

struct RecoveryConfig {
  bool enabled = true;
  /// A solution is poor when its score (the share of the scan's points on the map's surfaces) is
  /// below this fraction of the median score of the last `window` scans ...
  double min_relative_score = 0.75;
  int window = 20;
  /// ... or below this in any case (a share),
  double min_score = 0.02;
  /// ... or it implies a speed or a turn rate since the last scan beyond these (m/s, deg/s).
  double max_speed_mps = 40.0;
  double max_turn_rate_dps = 360.0;
  /// Another start's solution replaces the one from the prediction only when it scores at least
  /// this many times as high and `min_gain` more: where little of the map is in view, every
  /// solution scores low, and a slightly higher one elsewhere is as likely an alias (a tree row one
  /// spacing along) as the truth.
  double min_gain_factor = 1.5;
  double min_gain = 0.02;
  void validate() const;  ///< throws std::invalid_argument("recovery.<field>: ...")
};

/// The recent scores and the poor-solution test.
class RecoveryMonitor {
 public:
  explicit RecoveryMonitor(const RecoveryConfig& config = {});
  const RecoveryConfig& config() const { return config_; }

  /// True when a solution of `score` that moved by `step` over `dt_s` should be retried.
  bool poor(double score, const Eigen::Isometry3d& step, double dt_s) const;
  /// The score of the solution kept, into the window.
  void accept(double score);
  /// The score another solution must exceed to replace one of `score` (see min_gain_factor).
  double better_than(double score) const { return score * config_.min_gain_factor + config_.min_gain; }
  /// The median of the window (0 while it is empty).
  double median_score() const;

  /// The starts to retry from: `predicted` and `last` (no motion), each turned about its own z axis
  /// by 0, +-15, +-30, +-45, +-60, +-90, +-135 and 180 deg; the first is `predicted` itself, which the
  /// caller has tried. (Every 30 deg instead: 109 of 179 frames off on the 2 Hz walk, against 4: the
  /// coarse registration's basin is about +-10 deg in the orchard.)
  std::vector<Eigen::Isometry3d> starts(const Eigen::Isometry3d& predicted,
                                        const Eigen::Isometry3d& last) const;

 private:
  RecoveryConfig config_;
  std::deque<double> scores_;
};

/// What a registration stage needs to retry a poor solution: the monitor, the pose of the last scan
/// (the no-motion start) and the time since it.
struct RetryContext {
  RecoveryMonitor* monitor = nullptr;
  Eigen::Isometry3d last_pose = Eigen::Isometry3d::Identity();
  double dt_s = 0.0;
};

}  // namespace arbor::frontend
