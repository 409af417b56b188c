#pragma once
// A voxel map that keeps the centroid of every occupied voxel under additions and removals of point
// sets: a sliding window of keyframes (the local map) changes by one keyframe in and a few out, and
// re-voxelising the whole window at every keyframe costs more than registering a scan against it.
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "arbor/core/voxel_grid.hpp"

namespace arbor {

class VoxelCentroidMap {
 public:
  /// Throws std::invalid_argument when leaf_m is not positive and finite.
  explicit VoxelCentroidMap(double leaf_m);

  /// Adds the points (all finite: voxel_index throws otherwise, before anything is added).
  void add(const std::vector<Eigen::Vector3f>& points);
  /// Removes points added before (the same values); a voxel whose count drops to zero is freed.
  /// Throws std::invalid_argument, before anything is removed, for a point in no occupied voxel.
  void remove(const std::vector<Eigen::Vector3f>& points);
  void clear();

  /// The centroid of every occupied voxel: the same points as voxel_centroids() of the union of
  /// what is in the map, up to rounding, in an order fixed by the history of calls.
  std::vector<Eigen::Vector3f> centroids() const;
  std::size_t size() const { return occupied_; }  ///< occupied voxels
  double leaf_m() const { return leaf_m_; }

 private:
  struct Cell {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::uint32_t count = 0;
  };
  std::vector<VoxelIndex> indices_of(const std::vector<Eigen::Vector3f>& points) const;

  double leaf_m_;
  std::unordered_map<VoxelIndex, std::uint32_t, VoxelIndexHash> slot_of_;
  std::vector<Cell> cells_;
  std::vector<std::uint32_t> free_;
  std::size_t occupied_ = 0;
};

}  // namespace arbor
