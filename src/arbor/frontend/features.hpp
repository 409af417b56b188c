#pragma once
// Edge and planar features by roughness c (LeGO-LOAM, Shan and Englot, IROS 2018, Sec. III-C; the
// paper's nF_e and nF_p), over each row of the segmented range image.
//
// Roughness. For point i of a row and its neighbours S (neighbours_per_side on each side, in the
// row's segmented cloud, i.e. column order over ground and kept-segment pixels only):
//
//     c_i = ( sum_{j in S} (r_j - r_i) )^2          [m^2]
//
// the squared-range-difference form that LeGO-LOAM's code uses, not the paper's normalised
// |sum (r_j - r_i)| / (|S| r_i). Why: the thresholds (0.1) are calibrated for it, and it compares
// the range's discrete Laplacian with a fixed length, which is how range noise behaves (a few cm
// whatever the range). Dividing by r_i instead inflates near-range noise: with 2 cm noise at 1.5 m
// (an orchard's trunks and posts) the normalised c of a flat surface exceeds that of a 45 deg
// corner at 64-beam resolution. Known limit of any c of this kind: a plane seen obliquely
// (15-25 deg between beam and surface) far away has a large c from the sampling geometry alone;
// below parallel_beam_deg the point is rejected, above it may become an edge.
//
// Selection follows LeGO-LOAM's featureAssociation: occluded points (the farther side of a depth
// jump) and points on surfaces nearly parallel to the beam are not selectable; per sub-region, the
// largest c above edge_threshold that are not ground become sharp (max_sharp) and less sharp
// (max_less_sharp, sharp included); the smallest c below surf_threshold *on the ground* become flat
// (max_flat); each selected point suppresses its neighbours; every other point of the sub-region
// (flat, occluded and parallel-beam points included) is less flat, voxel-downsampled per row.
#include <cstdint>
#include <memory>
#include <vector>

#include "arbor/frontend/scan_types.hpp"

namespace arbor::frontend {

struct FeatureConfig {
  int neighbours_per_side = 5;      ///< points each side of i in the roughness window (|S| = 2x this)
  int sub_regions = 6;              ///< per row, selected independently so features spread around the scan
  double edge_threshold = 0.1;      ///< m^2, c above this may be an edge point
  double surf_threshold = 0.1;      ///< m^2, c below this may be a flat point
  int max_sharp = 2;                ///< sharp points per sub-region
  int max_less_sharp = 20;          ///< less-sharp points per sub-region, the sharp ones included
  int max_flat = 4;                 ///< flat points per sub-region
  double less_flat_leaf_m = 0.2;    ///< voxel leaf for the less-flat points of a row; 0 keeps all
  int ground_column_stride = 5;     ///< ground pixels enter the cloud every this many columns (LeGO-LOAM: 5)
  double occlusion_jump_m = 0.3;    ///< range step between consecutive points that marks an occlusion
  int max_column_gap = 10;          ///< consecutive points farther apart (columns) are not adjacent
  double parallel_beam_deg = 10.0;  ///< rejected when both half-windows meet the beam below this angle
  int threads = 0;                  ///< rows in parallel; 0 = all cores. The result does not depend on it
  /// Throws std::invalid_argument("features.<field>: <why>").
  void validate() const;
};

/// What extraction made of a pixel.
enum class FeatureClass : std::uint8_t {
  Unused,        ///< not in the segmented cloud: empty, outlier, or a skipped ground column
  Border,        ///< among the first or last neighbours_per_side of its row: no full window
  Occluded,      ///< the farther side of a depth jump
  ParallelBeam,  ///< an edge or flat candidate on a surface nearly parallel to the beam
  Sharp,         ///< sharp (also in less_sharp)
  LessSharp,     ///< less sharp only
  Flat,          ///< flat (also a less-flat candidate)
  Plain,         ///< none of the above: a less-flat candidate
};

/// Features plus the per-pixel classification, for tests, debugging and visualisation.
struct FeatureExtraction {
  FeatureSet features;
  std::vector<FeatureClass> pixel_class;  ///< rows * cols, row-major like the image
  std::vector<float> pixel_curvature;     ///< rows * cols: c where computed, -1 elsewhere
};

/// Extracts features scan after scan, keeping its per-row buffers (and thread arena) between scans:
/// allocating them afresh costs about as much as the extraction. Validates the config
/// (std::invalid_argument). One call at a time per extractor.
class FeatureExtractor {
 public:
  explicit FeatureExtractor(FeatureConfig config = {});
  ~FeatureExtractor();
  FeatureExtractor(FeatureExtractor&&) noexcept;
  FeatureExtractor& operator=(FeatureExtractor&&) noexcept;
  FeatureExtractor(const FeatureExtractor&) = delete;
  FeatureExtractor& operator=(const FeatureExtractor&) = delete;

  /// Features of one segmented scan. Checks the scan's channel sizes (std::invalid_argument);
  /// ranges that are not finite and positive count as empty. Deterministic: features are in row
  /// order, then by sub-region and selection order (less-flat by voxel). stamp_s is left 0.
  FeatureSet extract(const SegmentedScan& scan);
  /// The same into `out`, reusing its storage.
  void extract(const SegmentedScan& scan, FeatureSet& out);
  /// The same, with the per-pixel classes and roughness.
  FeatureExtraction extract_classified(const SegmentedScan& scan);
  const FeatureConfig& config() const { return config_; }

 private:
  struct State;
  void run(const SegmentedScan& scan);
  FeatureConfig config_;
  std::unique_ptr<State> state_;
};

/// FeatureExtractor(config).extract(scan): for one scan; a stream of scans should keep an extractor.
FeatureSet extract_features(const SegmentedScan& scan, const FeatureConfig& config);

/// FeatureExtractor(config).extract_classified(scan).
FeatureExtraction extract_features_classified(const SegmentedScan& scan, const FeatureConfig& config);

}  // namespace arbor::frontend
