#include "arbor/frontend/local_map.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "arbor/core/voxel_grid.hpp"

namespace arbor::frontend {

namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("local_map.") + field + ": " + why);
}

void drop_non_finite(std::vector<Eigen::Vector3f>& points) {
  std::vector<Eigen::Vector3f> kept;
  kept.reserve(points.size());
  for (const auto& p : points)
    if (p.allFinite()) kept.push_back(p);
  points = std::move(kept);
}

}  // namespace

void LocalMapConfig::validate() const {
  require(std::isfinite(radius_m) && radius_m > 0.0, "radius_m", "must be finite and > 0");
  require(max_keyframes >= 1, "max_keyframes", "must be >= 1");
  require(std::isfinite(edge_leaf_m) && edge_leaf_m >= 0.0, "edge_leaf_m",
          "must be finite and >= 0 (0 keeps all)");
  require(std::isfinite(surf_leaf_m) && surf_leaf_m >= 0.0, "surf_leaf_m",
          "must be finite and >= 0 (0 keeps all)");
}

LocalMap::LocalMap(const LocalMapConfig& config) : config_(config) {
  config_.validate();
  if (config_.edge_leaf_m > 0.0) edge_grid_ = std::make_unique<VoxelGrid>(config_.edge_leaf_m);
  if (config_.surf_leaf_m > 0.0) surf_grid_ = std::make_unique<VoxelGrid>(config_.surf_leaf_m);
}

LocalMap::~LocalMap() = default;
LocalMap::LocalMap(LocalMap&&) noexcept = default;
LocalMap& LocalMap::operator=(LocalMap&&) noexcept = default;

void LocalMap::add_keyframe(MapKeyframe keyframe) {
  if (!keyframe.T_world_lidar.matrix().allFinite())
    throw std::invalid_argument("LocalMap::add_keyframe: non-finite keyframe pose");
  drop_non_finite(keyframe.edges);
  drop_non_finite(keyframe.surfs);
  keyframes_.push_back(std::move(keyframe));
  prune();
  rebuild();
}

void LocalMap::clear() {
  keyframes_.clear();
  rebuild();
}

void LocalMap::prune() {
  const Eigen::Vector3d newest = keyframes_.back().T_world_lidar.translation();
  std::deque<MapKeyframe> kept;
  for (auto& k : keyframes_)
    if ((k.T_world_lidar.translation() - newest).norm() <= config_.radius_m) kept.push_back(std::move(k));
  while (kept.size() > static_cast<std::size_t>(config_.max_keyframes)) kept.pop_front();
  keyframes_ = std::move(kept);
}

namespace {

// The points of every keyframe, averaged per voxel of `grid` (all of them without a grid).
template <class Member>
std::vector<Eigen::Vector3f> gathered(const std::deque<MapKeyframe>& keyframes, Member member,
                                      VoxelGrid* grid, std::vector<Eigen::Vector3f>& scratch) {
  scratch.clear();
  for (const auto& k : keyframes) scratch.insert(scratch.end(), (k.*member).begin(), (k.*member).end());
  if (!grid || scratch.empty()) return scratch;
  return grid->centroids(scratch);
}

}  // namespace

void LocalMap::rebuild() {
  edge_tree_ = KdTree3f(gathered(keyframes_, &MapKeyframe::edges, edge_grid_.get(), scratch_));
  surf_tree_ = KdTree3f(gathered(keyframes_, &MapKeyframe::surfs, surf_grid_.get(), scratch_));
}

}  // namespace arbor::frontend
