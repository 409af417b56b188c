#pragma once
// Internals of feature extraction shared by features.cpp (the extractor, the row clouds and their
// roughness) and features_selection.cpp (picking edge, flat and less-flat points by roughness).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "arbor/core/voxel_grid.hpp"
#include "arbor/frontend/features.hpp"
#include "arbor/frontend/scan_types.hpp"

namespace arbor::frontend::detail {

/// One row of LeGO-LOAM's segmented cloud, in column order, and the working state of extraction.
/// Kept by the extractor between scans, so that a scan allocates nothing.
struct RowCloud {
  std::vector<std::size_t> pixel;
  std::vector<int> col;
  std::vector<float> range;
  std::vector<std::uint8_t> ground;
  std::vector<float> c;              ///< roughness, -1 at the borders
  std::vector<std::uint8_t> picked;  ///< not selectable (border, occluded, parallel, suppressed)
  std::vector<FeatureClass> cls;
  FeatureSet features;  ///< of this row
  std::size_t size() const { return pixel.size(); }
};

/// Scratch of one thread, reused row after row so that it stays in cache (the voxel grid's hash
/// table in particular: one per row went cold between scans and cost a cache miss per voxel).
struct Worker {
  std::vector<std::uint64_t> order;           ///< sort keys of a sub-region's candidates
  std::vector<std::size_t> less_flat;         ///< less-flat candidates (cloud indices)
  std::vector<Eigen::Vector3f> less_flat_pt;  ///< and their points
  std::optional<VoxelGrid> grid;
};

/// Roughness above the edge threshold off the ground: may become a sharp or less-sharp point.
inline bool edge_candidate(const FeatureConfig& cfg, const RowCloud& rc, std::size_t i) {
  return !rc.ground[i] && rc.c[i] > cfg.edge_threshold;
}

/// Roughness below the surface threshold on the ground: may become a flat point.
inline bool flat_candidate(const FeatureConfig& cfg, const RowCloud& rc, std::size_t i) {
  return rc.ground[i] && rc.c[i] < cfg.surf_threshold;
}

/// Picks the features of one row whose roughness and unselectable points are marked: per sub-region
/// the sharp, less-sharp and flat points, then the row's less-flat points. Appends to `out`.
void select_row(const SegmentedScan& scan, const FeatureConfig& cfg, RowCloud& rc, Worker& w,
                FeatureSet& out);

}  // namespace arbor::frontend::detail
