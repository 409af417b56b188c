#pragma once
// Scoring a loop detector against ground truth, per keyframe: a keyframe revisits when a keyframe
// at least min_age_s older lies within radius_m of it; the detector proposes its best match with a
// distance (descriptor distance, or metres for the Euclidean baseline), and at threshold t the
// proposals with distance <= t are its loops. A loop is true when its match lies within radius_m.
// After verification what matters is the constraint: an accepted loop is true when its transform
// agrees with the ground truth (the caller decides, whatever the distance of the match), false
// otherwise; its recall counts the revisiting keyframes with a true accepted loop.
#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <vector>

#include "arbor/loop/scan_context_database.hpp"

namespace arbor::loop {

struct LoopTruthConfig {
  double radius_m = 3.0;    ///< a revisit: a past keyframe within this of the query
  double min_age_s = 30.0;  ///< and at least this much older (the detector's own exclusion)
};

/// One proposal per keyframe (nullopt: the detector had no candidate), and optionally what
/// verification made of it.
struct Proposal {
  std::optional<LoopCandidate> candidate;
  bool accepted = false;      ///< registration accepted it
  bool transform_ok = false;  ///< and its transform agrees with the ground truth
};

struct PrPoint {
  double threshold = 0.0;
  std::size_t true_positives = 0;
  std::size_t false_positives = 0;
  double precision = 1.0;  ///< 1 when nothing is proposed
  double recall = 0.0;
  double f1 = 0.0;
};

struct LoopScore {
  std::size_t keyframes = 0;
  std::size_t revisits = 0;         ///< keyframes with a ground-truth revisit
  std::size_t revisit_events = 0;   ///< maximal runs of consecutive revisiting keyframes
  std::vector<PrPoint> curve;       ///< over every distinct proposal distance, ascending
  PrPoint best_f1;                  ///< the curve's point of maximum F1
  PrPoint at_threshold;             ///< at the operating threshold, before verification
  PrPoint verified;                 ///< at the operating threshold, accepted proposals only
  std::size_t events_detected = 0;  ///< events with a true loop at the threshold, before verification
  std::size_t events_detected_verified = 0;
};

/// True when keyframe i has a ground-truth revisit (positions in a common world frame).
std::vector<bool> ground_truth_revisits(const std::vector<Eigen::Vector3d>& positions,
                                        const std::vector<double>& stamps_s, const LoopTruthConfig& truth);

/// The full score. positions / stamps / proposals are per keyframe (the same size: else
/// std::invalid_argument).
LoopScore score_loops(const std::vector<Eigen::Vector3d>& positions, const std::vector<double>& stamps_s,
                      const std::vector<Proposal>& proposals, const LoopTruthConfig& truth, double threshold);

}  // namespace arbor::loop
