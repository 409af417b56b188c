#include "arbor/frontend/local_map.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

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

LocalMap::LocalMap(const LocalMapConfig& config) : config_(config), trees_(std::make_unique<Trees>()) {
  config_.validate();
  if (config_.edge_leaf_m > 0.0) edge_voxels_ = std::make_unique<VoxelCentroidMap>(config_.edge_leaf_m);
  if (config_.surf_leaf_m > 0.0) surf_voxels_ = std::make_unique<VoxelCentroidMap>(config_.surf_leaf_m);
}

LocalMap::~LocalMap() = default;
LocalMap::LocalMap(LocalMap&&) noexcept = default;
LocalMap& LocalMap::operator=(LocalMap&&) noexcept = default;

void LocalMap::add_keyframe(MapKeyframe keyframe) {
  if (!keyframe.T_world_lidar.matrix().allFinite())
    throw std::invalid_argument("LocalMap::add_keyframe: non-finite keyframe pose");
  drop_non_finite(keyframe.edges);
  drop_non_finite(keyframe.surfs);
  // Voxelise first: a point beyond the voxel index range throws here, with the map unchanged.
  if (edge_voxels_) edge_voxels_->add(keyframe.edges);
  if (surf_voxels_) surf_voxels_->add(keyframe.surfs);
  keyframes_.push_back(std::move(keyframe));
  prune();
  rebuild();
}

void LocalMap::clear() {
  if (building_.valid()) building_.wait();
  keyframes_.clear();
  if (edge_voxels_) edge_voxels_->clear();
  if (surf_voxels_) surf_voxels_->clear();
  rebuild();
}

void LocalMap::prune() {
  const Eigen::Vector3d newest = keyframes_.back().T_world_lidar.translation();
  std::deque<MapKeyframe> kept;
  std::size_t beyond_cap = 0;
  for (auto& k : keyframes_)
    if ((k.T_world_lidar.translation() - newest).norm() <= config_.radius_m) ++beyond_cap;
  beyond_cap = beyond_cap > static_cast<std::size_t>(config_.max_keyframes)
                   ? beyond_cap - static_cast<std::size_t>(config_.max_keyframes)
                   : 0;
  for (auto& k : keyframes_) {
    const bool near = (k.T_world_lidar.translation() - newest).norm() <= config_.radius_m;
    if (near && beyond_cap == 0) {
      kept.push_back(std::move(k));
      continue;
    }
    if (near) --beyond_cap;  // the oldest of the near ones go first
    if (edge_voxels_) edge_voxels_->remove(k.edges);
    if (surf_voxels_) surf_voxels_->remove(k.surfs);
  }
  keyframes_ = std::move(kept);
}

namespace {

// The map's points: the voxel centroids, or every keyframe point when the leaf is 0.
template <class Member>
std::vector<Eigen::Vector3f> map_points(const std::deque<MapKeyframe>& keyframes, Member member,
                                        const VoxelCentroidMap* voxels) {
  if (voxels) return voxels->centroids();
  std::vector<Eigen::Vector3f> all;
  for (const auto& k : keyframes) all.insert(all.end(), (k.*member).begin(), (k.*member).end());
  return all;
}

}  // namespace

void LocalMap::rebuild() {
  // The points are taken now (the voxels change with the next keyframe); only the trees are built
  // on the side. A build still running is waited for first: one at a time, in keyframe order.
  if (building_.valid()) building_.wait();
  auto edges = map_points(keyframes_, &MapKeyframe::edges, edge_voxels_.get());
  auto surfs = map_points(keyframes_, &MapKeyframe::surfs, surf_voxels_.get());
  building_ = std::async(std::launch::async, [edges = std::move(edges), surfs = std::move(surfs)]() mutable {
    auto built = std::make_unique<Trees>();
    built->edge = KdTree3f(std::move(edges));
    built->surf = KdTree3f(std::move(surfs));
    return built;
  });
}

const LocalMap::Trees& LocalMap::trees() const {
  if (building_.valid()) trees_ = building_.get();  // rethrows what the build threw
  return *trees_;
}

}  // namespace arbor::frontend
