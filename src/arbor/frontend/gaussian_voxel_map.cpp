#include "arbor/frontend/gaussian_voxel_map.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace arbor::frontend {

namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("dense.map.") + field + ": " + why);
}

constexpr double kPlaneEigen = 1e-3;  ///< generalised ICP's ratio of the in-plane to the normal weight

}  // namespace

void GaussianVoxelMapConfig::validate() const {
  require(std::isfinite(voxel_m) && voxel_m > 0.0, "voxel_m", "must be finite and > 0");
  require(max_points >= 3, "max_points", "must be >= 3");
  require(min_points >= 3 && min_points <= max_points, "min_points", "must be in [3, max_points]");
  require(std::isfinite(radius_m) && radius_m > voxel_m, "radius_m", "must be finite and > voxel_m");
  require(std::isfinite(max_age_m) && max_age_m >= 0.0, "max_age_m", "must be finite and >= 0");
}

GaussianVoxelMap::GaussianVoxelMap(const GaussianVoxelMapConfig& config)
    : config_(config), inv_voxel_(1.0 / config.voxel_m) {
  config_.validate();
}

bool GaussianVoxelMap::index_of(const Eigen::Vector3d& p, VoxelIndex& v) const {
  const Eigen::Vector3d q = p * inv_voxel_;
  constexpr double kLimit = 2.0e9;
  if (!q.allFinite() || (q.array().abs() > kLimit).any()) return false;
  v.x = static_cast<std::int32_t>(std::floor(q.x()));
  v.y = static_cast<std::int32_t>(std::floor(q.y()));
  v.z = static_cast<std::int32_t>(std::floor(q.z()));
  return true;
}

std::int32_t GaussianVoxelMap::find(const VoxelIndex& key) const {
  if (table_.empty()) return -1;
  const std::size_t mask = table_.size() - 1;
  for (std::size_t i = VoxelIndexHash{}(key)&mask;; i = (i + 1) & mask) {
    const Slot& slot = table_[i];
    if (slot.index < 0) return -1;
    if (slot.key == key) return slot.index;
  }
}

std::int32_t GaussianVoxelMap::find_or_insert(const VoxelIndex& key) {
  if (2 * (moments_.size() + 1) > table_.size())
    rebuild_table(std::max<std::size_t>(1024, 2 * table_.size()));
  const std::size_t mask = table_.size() - 1;
  for (std::size_t i = VoxelIndexHash{}(key)&mask;; i = (i + 1) & mask) {
    Slot& slot = table_[i];
    if (slot.index >= 0) {
      if (slot.key == key) return slot.index;
      continue;
    }
    slot.key = key;
    slot.index = static_cast<std::int32_t>(moments_.size());
    moments_.emplace_back().key = key;
    shapes_.emplace_back();
    usable_.push_back(0);
    return slot.index;
  }
}

void GaussianVoxelMap::rebuild_table(std::size_t capacity) {
  table_.assign(capacity, Slot{});
  const std::size_t mask = capacity - 1;
  for (std::size_t v = 0; v < moments_.size(); ++v) {
    std::size_t i = VoxelIndexHash{}(moments_[v].key) & mask;
    while (table_[i].index >= 0) i = (i + 1) & mask;
    table_[i] = Slot{moments_[v].key, static_cast<std::int32_t>(v)};
  }
}

void GaussianVoxelMap::refresh(std::size_t index) {
  const Moments& voxel = moments_[index];
  usable_[index] = voxel.count >= static_cast<std::uint32_t>(config_.min_points);
  if (!usable_[index]) return;
  const double n = static_cast<double>(voxel.count);
  const Eigen::Vector3d mean = voxel.sum / n;
  const Eigen::Matrix3d covariance = (voxel.outer - n * mean * mean.transpose()) / (n - 1.0);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(covariance);
  const Eigen::Matrix3d& V = eig.eigenvectors();  // columns, eigenvalues ascending
  VoxelShape& shape = shapes_[index];
  shape.mean = mean;
  shape.normal = V.col(0);
  shape.information = V * Eigen::Vector3d(1.0, kPlaneEigen, kPlaneEigen).asDiagonal() * V.transpose();
}

void GaussianVoxelMap::add(const std::vector<Eigen::Vector3d>& points, double odometer_m) {
  ++epoch_;
  std::vector<std::int32_t> touched;
  touched.reserve(points.size() / 4);
  const auto cap = static_cast<std::uint32_t>(config_.max_points);
  for (const Eigen::Vector3d& p : points) {
    VoxelIndex v;
    if (!index_of(p, v)) continue;
    const std::int32_t index = find_or_insert(v);
    Moments& voxel = moments_[static_cast<std::size_t>(index)];
    voxel.seen_m = odometer_m;
    if (voxel.count >= cap) continue;
    if (voxel.epoch != epoch_) {
      voxel.epoch = epoch_;
      touched.push_back(index);
    }
    ++voxel.count;
    voxel.sum += p;
    voxel.outer.noalias() += p * p.transpose();
  }
  for (const std::int32_t index : touched) refresh(static_cast<std::size_t>(index));
}

GaussianVoxelMap GaussianVoxelMap::coarsened(double voxel_m, const Eigen::Vector3d& centre,
                                             double radius_m) const {
  GaussianVoxelMapConfig c = config_;
  c.voxel_m = voxel_m;
  c.max_points = std::numeric_limits<int>::max();
  GaussianVoxelMap coarse(c);
  const double r2 = radius_m * radius_m;
  std::vector<std::int32_t> touched;
  for (const Moments& fine : moments_) {
    if (fine.count == 0) continue;
    const Eigen::Vector3d mean = fine.sum / static_cast<double>(fine.count);
    if ((mean - centre).squaredNorm() > r2) continue;
    VoxelIndex v;
    if (!coarse.index_of(mean, v)) continue;
    const std::int32_t index = coarse.find_or_insert(v);
    Moments& m = coarse.moments_[static_cast<std::size_t>(index)];
    if (m.count == 0) touched.push_back(index);
    m.count += fine.count;
    m.sum += fine.sum;
    m.outer += fine.outer;
  }
  for (const std::int32_t index : touched) coarse.refresh(static_cast<std::size_t>(index));
  return coarse;
}

void GaussianVoxelMap::remove_far(const Eigen::Vector3d& centre, double odometer_m) {
  const double r2 = config_.radius_m * config_.radius_m;
  const bool aging = config_.max_age_m > 0.0;
  std::size_t kept = 0;
  for (std::size_t v = 0; v < moments_.size(); ++v) {
    const VoxelIndex& k = moments_[v].key;
    const Eigen::Vector3d c =
        (Eigen::Vector3d(k.x, k.y, k.z) + Eigen::Vector3d::Constant(0.5)) * config_.voxel_m;
    if ((c - centre).squaredNorm() > r2) continue;
    if (aging && odometer_m - moments_[v].seen_m > config_.max_age_m) continue;
    if (kept != v) {
      moments_[kept] = moments_[v];
      shapes_[kept] = shapes_[v];
      usable_[kept] = usable_[v];
    }
    ++kept;
  }
  if (kept == moments_.size()) return;
  moments_.resize(kept);
  shapes_.resize(kept);
  usable_.resize(kept);
  std::size_t capacity = 1024;
  while (capacity < 2 * kept) capacity *= 2;
  rebuild_table(capacity);
}

void GaussianVoxelMap::clear() {
  moments_.clear();
  shapes_.clear();
  usable_.clear();
  table_.clear();
}

std::size_t GaussianVoxelMap::usable() const {
  std::size_t n = 0;
  for (const std::uint8_t u : usable_) n += u;
  return n;
}

void GaussianVoxelMap::gather(const VoxelIndex& key, VoxelCandidates& out) const {
  static constexpr int kOffsets[7][3] = {{0, 0, 0},  {1, 0, 0}, {-1, 0, 0}, {0, 1, 0},
                                         {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  out.key = key;
  out.count = 0;
  if (table_.empty()) return;
  // The seven slots are fetched together (each is a cache miss in a large map), then probed.
  std::array<VoxelIndex, 7> keys;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    keys[k] = VoxelIndex{key.x + kOffsets[k][0], key.y + kOffsets[k][1], key.z + kOffsets[k][2]};
    __builtin_prefetch(&table_[VoxelIndexHash{}(keys[k]) & (table_.size() - 1)]);
  }
  std::array<std::int32_t, 7> found;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    found[k] = find(keys[k]);
    if (found[k] >= 0) __builtin_prefetch(&usable_[static_cast<std::size_t>(found[k])]);
  }
  for (const std::int32_t index : found)
    if (index >= 0 && usable_[static_cast<std::size_t>(index)])
      out.shapes[static_cast<std::size_t>(out.count++)] = &shapes_[static_cast<std::size_t>(index)];
}

const VoxelShape* GaussianVoxelMap::nearest(const Eigen::Vector3d& q, double max_distance_m,
                                            VoxelCandidates& cache) const {
  VoxelIndex c;
  if (!index_of(q, c)) return nullptr;
  if (cache.count < 0 || cache.key != c) gather(c, cache);
  const VoxelShape* best = nullptr;
  double best_d2 = max_distance_m * max_distance_m;
  for (int k = 0; k < cache.count; ++k) {
    const VoxelShape* shape = cache.shapes[static_cast<std::size_t>(k)];
    const double d2 = (shape->mean - q).squaredNorm();
    if (d2 < best_d2 || (!best && d2 <= best_d2)) {  // ties: the first in offset order
      best_d2 = d2;
      best = shape;
    }
  }
  return best;
}

const VoxelShape* GaussianVoxelMap::nearest(const Eigen::Vector3d& q, double max_distance_m) const {
  VoxelCandidates cache;
  return nearest(q, max_distance_m, cache);
}

}  // namespace arbor::frontend
