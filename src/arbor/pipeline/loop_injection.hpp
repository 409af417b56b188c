#pragma once
// Loop candidates put into the pipeline from outside, for tests and robustness experiments: a
// candidate the detector did not propose, run through the same drift gate and registration as a
// detected one, or forced into the pose graph past them to load the robust kernel on its own.
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace arbor::pipeline {

class Slam;

struct InjectedLoop {
  std::size_t query = 0;  ///< keyframe index; proposed when that keyframe is added
  std::size_t match = 0;  ///< an older keyframe index, < query
  /// Skip the drift gate and the registration: the edge T_match_query goes into the graph as it is.
  bool force_accept = false;
  /// The forced edge's measurement. Identity says "the query is where the match is", the claim of
  /// a place recognition that mistook one place for the other.
  Eigen::Isometry3d T_match_query = Eigen::Isometry3d::Identity();
};

struct LoopInjectionConfig {
  /// Fixed pairs; those whose query keyframe is never reached are never proposed.
  std::vector<InjectedLoop> loops;
  /// Called for every keyframe once it is in slam.keyframes() (its index `query`), before its loops
  /// are closed; returns that keyframe's candidates (each with .query == query). For pairs chosen
  /// on the fly, e.g. against a ground truth.
  std::function<std::vector<InjectedLoop>(const Slam& slam, std::size_t query)> generator;
  /// A random candidate at every random_every-th keyframe (0: none), its match drawn (seeded, the
  /// same for the same keyframes) among the keyframes older than SlamConfig::min_loop_age_s whose
  /// odometry position is at least random_min_distance_m from the query's: a false loop, unless the
  /// odometry has drifted that far.
  int random_every = 0;
  double random_min_distance_m = 20.0;  ///< m
  std::uint64_t random_seed = 1;
  bool random_force_accept = false;  ///< the random candidates bypass verification (identity edge)

  bool empty() const { return loops.empty() && !generator && random_every == 0; }
  void validate() const;  ///< throws std::invalid_argument("slam.inject.<field>: ...")
};

/// The fixed pairs of keyframe `query`, in the order configured.
std::vector<InjectedLoop> fixed_injections(const LoopInjectionConfig& config, std::size_t query);

/// The random candidate of keyframe `query` (none when it is not a random_every-th keyframe or no
/// keyframe qualifies): eligible[i] says whether keyframe i may be its match.
std::vector<InjectedLoop> random_injection(const LoopInjectionConfig& config, std::size_t query,
                                           const std::vector<bool>& eligible);

}  // namespace arbor::pipeline
