#include "arbor/core/voxel_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace arbor {
namespace {

// Voxel -> number, open addressing with linear probing: no allocation per voxel (a node-based map
// spends most of its time in malloc here). Grows at half load; clear() keeps the table.
class VoxelNumbering {
 public:
  /// Forgets every voxel and makes room for `expected` of them without growing.
  void clear(std::size_t expected) {
    for (const std::size_t s : used_) ids_[s] = kEmpty;
    used_.clear();
    std::size_t capacity = ids_.empty() ? 64 : ids_.size();
    while (capacity < 2 * expected && capacity < (std::size_t{1} << 20)) capacity *= 2;
    if (capacity != ids_.size()) rebuild(capacity);
  }

  std::uint32_t number(const VoxelIndex& v) {
    if (2 * (used_.size() + 1) > ids_.size()) rebuild(std::max<std::size_t>(64, 2 * ids_.size()));
    std::size_t s = slot(v);
    while (ids_[s] != kEmpty) {
      if (keys_[s] == v) return ids_[s];
      s = (s + 1) & (ids_.size() - 1);
    }
    keys_[s] = v;
    ids_[s] = static_cast<std::uint32_t>(used_.size());
    used_.push_back(s);
    return ids_[s];
  }

  std::size_t size() const { return used_.size(); }

 private:
  static constexpr std::uint32_t kEmpty = std::numeric_limits<std::uint32_t>::max();

  std::size_t slot(const VoxelIndex& v) const {
    // Teschner et al.'s spatial hash, then Fibonacci hashing to spread it over the top bits.
    const auto ux = static_cast<std::uint64_t>(static_cast<std::uint32_t>(v.x));
    const auto uy = static_cast<std::uint64_t>(static_cast<std::uint32_t>(v.y));
    const auto uz = static_cast<std::uint64_t>(static_cast<std::uint32_t>(v.z));
    const std::uint64_t h = (ux * 73856093ULL) ^ (uy * 19349663ULL) ^ (uz * 83492791ULL);
    return static_cast<std::size_t>((h * 0x9E3779B97F4A7C15ULL) >> shift_);
  }

  // A table of `capacity` (a power of two) slots holding the current voxels, numbers unchanged.
  void rebuild(std::size_t capacity) {
    std::vector<VoxelIndex> keys;
    keys.reserve(used_.size());
    for (const std::size_t s : used_) keys.push_back(keys_[s]);
    keys_.assign(capacity, VoxelIndex{});
    ids_.assign(capacity, kEmpty);
    shift_ = 64;
    for (std::size_t c = capacity; c > 1; c /= 2) --shift_;
    for (std::size_t n = 0; n < keys.size(); ++n) {
      std::size_t t = slot(keys[n]);
      while (ids_[t] != kEmpty) t = (t + 1) & (capacity - 1);
      keys_[t] = keys[n];
      ids_[t] = static_cast<std::uint32_t>(n);
      used_[n] = t;
    }
  }

  std::vector<VoxelIndex> keys_;
  std::vector<std::uint32_t> ids_;
  std::vector<std::size_t> used_;  ///< slot of voxel n, in number order
  int shift_ = 64;
};

void check_leaf(double leaf_m) {
  if (!(std::isfinite(leaf_m) && leaf_m > 0.0)) {
    throw std::invalid_argument("voxel grid: leaf_m must be positive and finite, got " +
                                std::to_string(leaf_m));
  }
}

// floor(v * inv_leaf) as int32, or false when it does not fit (or v is not finite). A product, not a
// quotient, and the floor by truncation: a division per axis and std::floor (a library call on
// baseline x86-64) were most of the cost of the whole grid.
bool axis_index(float v, double inv_leaf, std::int32_t& out) {
  const double q = static_cast<double>(v) * inv_leaf;
  constexpr double lo = -2147483648.0;     // -2^31
  constexpr double hi = 2147483648.0;      // 2^31: floor(q) <= 2^31 - 1 below it
  if (!(q >= lo && q < hi)) return false;  // also rejects NaN
  auto t = static_cast<std::int64_t>(q);
  if (static_cast<double>(t) > q) --t;
  out = static_cast<std::int32_t>(t);
  return true;
}

[[noreturn]] void throw_bad_point(const Eigen::Vector3f& p, double leaf_m, const std::string& what) {
  throw std::invalid_argument("voxel grid: " + what + " (" + std::to_string(p.x()) + ", " +
                              std::to_string(p.y()) + ", " + std::to_string(p.z()) +
                              ") is not finite or too far for leaf " + std::to_string(leaf_m) + " m");
}

bool try_index(const Eigen::Vector3f& p, double inv_leaf, VoxelIndex& v) {
  return axis_index(p.x(), inv_leaf, v.x) && axis_index(p.y(), inv_leaf, v.y) &&
         axis_index(p.z(), inv_leaf, v.z);
}

}  // namespace

struct VoxelGrid::Scratch {
  VoxelNumbering numbering;
  VoxelAssignment assignment;
  std::vector<Eigen::Vector3d> sum;  ///< per voxel, then its centroid
  std::vector<std::uint32_t> count;
  std::vector<double> best_d2;
  std::vector<Eigen::Vector3f> centroids;
  std::vector<std::size_t> representatives;
};

VoxelGrid::VoxelGrid(double leaf_m) : leaf_m_(leaf_m), scratch_(std::make_unique<Scratch>()) {
  check_leaf(leaf_m);
}
VoxelGrid::~VoxelGrid() = default;
VoxelGrid::VoxelGrid(VoxelGrid&&) noexcept = default;
VoxelGrid& VoxelGrid::operator=(VoxelGrid&&) noexcept = default;

const VoxelAssignment& VoxelGrid::assign(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument("voxel grid: more than 2^32 - 1 points");
  }
  Scratch& s = *scratch_;
  s.numbering.clear(points.size());
  s.assignment.voxel_of_point.resize(points.size());
  const double inv_leaf = 1.0 / leaf_m_;
  VoxelIndex previous;
  std::uint32_t previous_number = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    VoxelIndex v;
    if (!try_index(points[i], inv_leaf, v)) throw_bad_point(points[i], leaf_m_, "point " + std::to_string(i));
    // Scans and rows come in sensor order, so a point often shares the voxel of the one before.
    if (i == 0 || v != previous) {
      previous = v;
      previous_number = s.numbering.number(v);
    }
    s.assignment.voxel_of_point[i] = previous_number;
  }
  s.assignment.num_voxels = s.numbering.size();
  return s.assignment;
}

// Voxel centroids into scratch_->sum, in double (sums of many floats).
void VoxelGrid::accumulate(const std::vector<Eigen::Vector3f>& points) {
  const VoxelAssignment& a = assign(points);
  Scratch& s = *scratch_;
  s.sum.assign(a.num_voxels, Eigen::Vector3d::Zero());
  s.count.assign(a.num_voxels, 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    s.sum[a.voxel_of_point[i]] += points[i].cast<double>();
    ++s.count[a.voxel_of_point[i]];
  }
  for (std::size_t v = 0; v < a.num_voxels; ++v) s.sum[v] /= static_cast<double>(s.count[v]);
}

const std::vector<Eigen::Vector3f>& VoxelGrid::centroids(const std::vector<Eigen::Vector3f>& points) {
  accumulate(points);
  Scratch& s = *scratch_;
  s.centroids.resize(s.sum.size());
  for (std::size_t v = 0; v < s.sum.size(); ++v) s.centroids[v] = s.sum[v].cast<float>();
  return s.centroids;
}

const std::vector<std::size_t>& VoxelGrid::representatives(const std::vector<Eigen::Vector3f>& points) {
  accumulate(points);
  Scratch& s = *scratch_;
  const VoxelAssignment& a = s.assignment;
  s.representatives.assign(a.num_voxels, 0);
  s.best_d2.assign(a.num_voxels, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::uint32_t v = a.voxel_of_point[i];
    const double d2 = (points[i].cast<double>() - s.sum[v]).squaredNorm();
    if (d2 < s.best_d2[v]) {  // strict: the first (lowest index) of equally near points wins
      s.best_d2[v] = d2;
      s.representatives[v] = i;
    }
  }
  return s.representatives;
}

VoxelIndex voxel_index(const Eigen::Vector3f& p, double leaf_m) {
  check_leaf(leaf_m);
  VoxelIndex v;
  if (!try_index(p, 1.0 / leaf_m, v)) throw_bad_point(p, leaf_m, "point");
  return v;
}

VoxelAssignment assign_voxels(const std::vector<Eigen::Vector3f>& points, double leaf_m) {
  return VoxelGrid(leaf_m).assign(points);
}

std::vector<Eigen::Vector3f> voxel_centroids(const std::vector<Eigen::Vector3f>& points, double leaf_m) {
  return VoxelGrid(leaf_m).centroids(points);
}

std::vector<std::size_t> voxel_representatives(const std::vector<Eigen::Vector3f>& points, double leaf_m) {
  return VoxelGrid(leaf_m).representatives(points);
}

std::vector<std::size_t> evenly_spaced(std::size_t n, std::size_t max_points) {
  const std::size_t count = max_points == 0 ? n : std::min(n, max_points);
  std::vector<std::size_t> out(count);
  for (std::size_t i = 0; i < count; ++i) out[i] = count == n ? i : i * n / count;
  return out;
}

PointCloud voxel_downsample(const PointCloud& cloud, double leaf_m) {
  if (!cloud.channels_consistent()) {
    throw std::invalid_argument("voxel grid: the cloud's channels are not as long as its points");
  }
  PointCloud out;
  out.stamp_s = cloud.stamp_s;
  const std::vector<std::size_t> keep = voxel_representatives(cloud.points, leaf_m);
  out.points.reserve(keep.size());
  if (cloud.has_intensity()) out.intensity.reserve(keep.size());
  if (cloud.has_ring()) out.ring.reserve(keep.size());
  if (cloud.has_time()) out.time_s.reserve(keep.size());
  for (const std::size_t i : keep) out.push_back_from(cloud, i);
  out.width = static_cast<std::uint32_t>(out.points.size());
  out.height = 1;
  return out;
}

}  // namespace arbor
