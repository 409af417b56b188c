#include "arbor/core/voxel_centroid_map.hpp"

#include <cmath>
#include <stdexcept>

namespace arbor {

VoxelCentroidMap::VoxelCentroidMap(double leaf_m) : leaf_m_(leaf_m) {
  if (!(leaf_m > 0.0) || !std::isfinite(leaf_m))
    throw std::invalid_argument("VoxelCentroidMap: leaf_m must be positive and finite");
}

std::vector<VoxelIndex> VoxelCentroidMap::indices_of(const std::vector<Eigen::Vector3f>& points) const {
  std::vector<VoxelIndex> idx;
  idx.reserve(points.size());
  for (const auto& p : points) idx.push_back(voxel_index(p, leaf_m_));
  return idx;
}

void VoxelCentroidMap::add(const std::vector<Eigen::Vector3f>& points) {
  const std::vector<VoxelIndex> idx = indices_of(points);
  for (std::size_t i = 0; i < points.size(); ++i) {
    auto [it, inserted] = slot_of_.try_emplace(idx[i], 0);
    if (inserted) {
      if (free_.empty()) {
        it->second = static_cast<std::uint32_t>(cells_.size());
        cells_.emplace_back();
      } else {
        it->second = free_.back();
        free_.pop_back();
      }
      ++occupied_;
    }
    Cell& cell = cells_[it->second];
    cell.sum += points[i].cast<double>();
    ++cell.count;
  }
}

void VoxelCentroidMap::remove(const std::vector<Eigen::Vector3f>& points) {
  const std::vector<VoxelIndex> idx = indices_of(points);
  for (const auto& v : idx)
    if (slot_of_.find(v) == slot_of_.end())
      throw std::invalid_argument("VoxelCentroidMap::remove: a point in no occupied voxel");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto it = slot_of_.find(idx[i]);
    if (it == slot_of_.end()) continue;  // the voxel emptied earlier in this call: more removed than added
    Cell& cell = cells_[it->second];
    cell.sum -= points[i].cast<double>();
    if (--cell.count == 0) {
      cell = Cell{};  // no rounding residue carried into the voxel's next life
      free_.push_back(it->second);
      slot_of_.erase(it);
      --occupied_;
    }
  }
}

void VoxelCentroidMap::clear() {
  slot_of_.clear();
  cells_.clear();
  free_.clear();
  occupied_ = 0;
}

std::vector<Eigen::Vector3f> VoxelCentroidMap::centroids() const {
  std::vector<Eigen::Vector3f> out;
  out.reserve(occupied_);
  for (const Cell& c : cells_)
    if (c.count > 0) out.push_back((c.sum / static_cast<double>(c.count)).cast<float>());
  return out;
}

}  // namespace arbor
