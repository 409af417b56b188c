#pragma once
// LeGO-LOAM's loop detection, the baseline of the paper's Table 1: the nearest past keyframe within
// a radius of the current position estimate (LeGO-LOAM: historyKeyframeSearchRadius 7 m) and older
// than a time gap (30 s), later verified by ICP's fitness. It trusts the drifting odometry to say
// where the robot is, which is what the paper replaces with Scan Context.
#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <vector>

#include "arbor/core/kdtree.hpp"
#include "arbor/loop/scan_context_database.hpp"

namespace arbor::loop {

struct EuclideanLoopConfig {
  double radius_m = 7.0;
  double min_age_s = 30.0;
  int rebuild_every = 50;  ///< keyframes between KD-tree rebuilds (newer ones are checked one by one)
  void validate() const;   ///< throws std::invalid_argument("euclidean_loop.<field>: ...")
};

class EuclideanLoopDetector {
 public:
  explicit EuclideanLoopDetector(const EuclideanLoopConfig& config = {});

  /// Adds a keyframe at its estimated position; ids 0, 1, ...; stamps must not go back.
  std::size_t add(const Eigen::Vector3d& position, double stamp_s);
  /// The nearest keyframe at least min_age_s older than keyframe `id` and within radius_m of it
  /// (LoopCandidate::distance in metres, shift 0, yaw 0: the baseline has no yaw guess); nullopt
  /// when there is none. `radius_m` < 0 uses the config's.
  std::optional<LoopCandidate> best_match(std::size_t id, double radius_m = -1.0) const;
  std::size_t size() const { return positions_.size(); }
  const EuclideanLoopConfig& config() const { return config_; }

 private:
  EuclideanLoopConfig config_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<double> stamps_;
  KdTree3f tree_;  ///< over ids [0, tree_.size())
};

}  // namespace arbor::loop
