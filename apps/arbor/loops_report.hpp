#pragma once
// What `arbor loops` reports: the proposals and their verification, the scores per truth radius and
// the timings; printed as a table and written as loops.csv, pr_R<radius>.csv, pr.svg and
// summary.json.
#include <Eigen/Core>

#include <cstddef>
#include <filesystem>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "arbor/loop/drift_gate.hpp"
#include "arbor/loop/loop_evaluation.hpp"

namespace arbor::cli {

/// A verified loop whose transform is farther than this from the ground-truth relative pose would
/// pull the pose graph out of shape: it counts as a false loop even when its match is a revisit.
constexpr double kMaxLoopErrorM = 0.5;
constexpr double kMaxLoopErrorDeg = 2.0;

/// The drift gate and the registration on one proposal.
struct LoopVerification {
  /// Odometry against the descriptor's claim (loop::drift_disagreement_m), with --est.
  std::optional<double> drift_m;
  bool implausible = false;   ///< stopped by the drift gate: not registered, not accepted
  bool accepted = false;      ///< registration::accepted()
  bool transform_ok = false;  ///< within kMaxLoopErrorM / kMaxLoopErrorDeg of the ground truth
  double fitness = std::numeric_limits<double>::infinity();
  double alternative_fitness = std::numeric_limits<double>::infinity();
  double error_m = 0.0;  ///< translation of the transform's error against the ground truth
  double error_deg = 0.0;
  double ms = 0.0;  ///< wall time of the call
};

/// One keyframe's best match and what became of it.
struct LoopRow {
  loop::LoopCandidate candidate;
  double query_stamp_s = 0.0, match_stamp_s = 0.0;
  double gt_distance_m = 0.0;                    ///< between the two ground-truth positions
  std::vector<bool> true_loop;                   ///< per radius: the match lies within it and is old enough
  std::optional<LoopVerification> verification;  ///< when it was verified
};

struct RadiusScore {
  double radius_m = 0.0;
  /// score_loops(); its `verified` point counts an accepted loop true when its transform is right.
  loop::LoopScore score;
};

struct LoopsReport {
  std::string detector;       ///< "sc" or "euclidean"
  std::string distance_unit;  ///< of LoopCandidate::distance and of the thresholds
  bool oracle = false;        ///< the Euclidean detector searched the ground-truth positions
  bool verify = true;
  std::string verifier = "ndt-icp";  ///< "ndt-icp" or "icp" (LeGO-LOAM's)
  double threshold = 0.0;
  double uniqueness_ratio = 1.0;  ///< Scan Context's uniqueness test (>= 1: off)
  std::size_t not_unique = 0;     ///< best matches it dropped: no proposal for those keyframes
  double keyframe_m = 0.0;
  double min_age_s = 0.0;
  std::size_t scans = 0, keyframes = 0;
  std::vector<LoopRow> rows;  ///< the keyframes with a proposal, in keyframe order
  std::vector<RadiusScore> radii;
  std::size_t under_threshold = 0;                  ///< proposals with distance <= threshold
  std::optional<loop::DriftGateConfig> drift_gate;  ///< when it ran (Scan Context with --est)
  std::size_t implausible = 0;                      ///< of those, stopped by the drift gate
  std::size_t accepted = 0;                         ///< of those, accepted by the registration
  std::size_t wrong_transforms = 0;                 ///< of those, with the transform off (counted false)
  std::size_t registration_calls() const { return under_threshold - implausible; }
  double descriptor_ms_per_keyframe = 0.0;
  double query_ms_per_keyframe = 0.0;
  double verification_ms_per_call = 0.0;  ///< mean wall time of one call
  double verification_ms_median = 0.0;    ///< median (the upper middle one) and longest call
  double verification_ms_max = 0.0;
  double verification_wall_s = 0.0;  ///< of the whole stage, the clouds included
};

/// Fills report.rows, report.radii and the counts from the detector's proposal per keyframe and
/// its verification (nullopt: not verified), scored against the keyframes' ground-truth positions
/// with report.threshold and report.min_age_s. After verification an accepted loop is true when its
/// transform is within kMaxLoopErrorM / kMaxLoopErrorDeg of the ground truth, whatever its match.
void score_loops_report(const std::vector<Eigen::Vector3d>& positions, const std::vector<double>& stamps_s,
                        const std::vector<std::optional<loop::LoopCandidate>>& proposals,
                        const std::vector<std::optional<LoopVerification>>& verifications,
                        const std::vector<double>& radii_m, LoopsReport& report);

/// The compact table of the scores and timings.
void print_loops_report(const LoopsReport& report, std::ostream& out);

/// Writes loops.csv, pr_R<radius>.csv, pr.svg and summary.json into `dir` (created), each through
/// a temporary file and a rename; throws io::FileError.
void write_loops_report(const std::filesystem::path& dir, const LoopsReport& report);

}  // namespace arbor::cli
