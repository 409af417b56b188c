#pragma once
// Voxel-grid downsampling: cubes of side leaf_m anchored at the origin of the cloud's frame (not at
// the cloud's bounding box, as PCL's VoxelGrid is), so two clouds in one frame share their voxels.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "arbor/core/point_cloud.hpp"

namespace arbor {

/// Integer coordinates of a voxel: floor(p * (1 / leaf_m)) per axis, in double.
struct VoxelIndex {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t z = 0;
  bool operator==(const VoxelIndex& o) const { return x == o.x && y == o.y && z == o.z; }
  bool operator!=(const VoxelIndex& o) const { return !(*this == o); }
};

/// A hash of a voxel for unordered containers keyed by VoxelIndex: Teschner et al.'s spatial hash,
/// then Fibonacci hashing to spread it over all the bits.
struct VoxelIndexHash {
  std::size_t operator()(const VoxelIndex& v) const {
    const auto ux = static_cast<std::uint64_t>(static_cast<std::uint32_t>(v.x));
    const auto uy = static_cast<std::uint64_t>(static_cast<std::uint32_t>(v.y));
    const auto uz = static_cast<std::uint64_t>(static_cast<std::uint32_t>(v.z));
    const std::uint64_t h = (ux * 73856093ULL) ^ (uy * 19349663ULL) ^ (uz * 83492791ULL);
    return static_cast<std::size_t>(h * 0x9E3779B97F4A7C15ULL);
  }
};

/// The voxel holding p. Throws std::invalid_argument when p is not finite, leaf_m is not positive
/// and finite, or p / leaf_m leaves the int32 range.
VoxelIndex voxel_index(const Eigen::Vector3f& p, double leaf_m);

/// Points grouped by voxel. Voxels are numbered 0, 1, ... in the order of their first point, so the
/// grouping depends only on the input order, never on hashing.
struct VoxelAssignment {
  std::vector<std::uint32_t> voxel_of_point;  ///< per input point, its voxel number
  std::size_t num_voxels = 0;
};

/// A voxel grid that keeps its hash table and buffers between calls, so that downsampling many
/// clouds (the rows of a scan, a stream of scans) does not allocate. Same results as the free
/// functions below, which use a temporary one. Not thread-safe: one per thread. A moved-from grid
/// may only be assigned to or destroyed.
class VoxelGrid {
 public:
  /// Throws std::invalid_argument when leaf_m is not positive and finite.
  explicit VoxelGrid(double leaf_m);
  ~VoxelGrid();
  VoxelGrid(VoxelGrid&&) noexcept;
  VoxelGrid& operator=(VoxelGrid&&) noexcept;
  VoxelGrid(const VoxelGrid&) = delete;
  VoxelGrid& operator=(const VoxelGrid&) = delete;

  double leaf_m() const { return leaf_m_; }
  /// See assign_voxels. The result is valid until the next call.
  const VoxelAssignment& assign(const std::vector<Eigen::Vector3f>& points);
  /// See voxel_centroids. The result is valid until the next call.
  const std::vector<Eigen::Vector3f>& centroids(const std::vector<Eigen::Vector3f>& points);
  /// See voxel_representatives. The result is valid until the next call.
  const std::vector<std::size_t>& representatives(const std::vector<Eigen::Vector3f>& points);

 private:
  struct Scratch;
  void accumulate(const std::vector<Eigen::Vector3f>& points);
  double leaf_m_;
  std::unique_ptr<Scratch> scratch_;
};

/// Assigns every point to its voxel (throws as voxel_index does; the message names the point).
VoxelAssignment assign_voxels(const std::vector<Eigen::Vector3f>& points, double leaf_m);

/// The centroid of every occupied voxel, in voxel-number order (PCL VoxelGrid's output, ordered).
std::vector<Eigen::Vector3f> voxel_centroids(const std::vector<Eigen::Vector3f>& points, double leaf_m);

/// One measured point per occupied voxel: the one nearest the voxel's centroid (ties: the lowest
/// index), in voxel-number order. Keeps real returns and lets callers carry per-point attributes.
std::vector<std::size_t> voxel_representatives(const std::vector<Eigen::Vector3f>& points, double leaf_m);

/// Indices of at most max_points of n items spread evenly through their order: the i-th is
/// floor(i n / max_points). All n (0, 1, ..., n - 1) when n <= max_points or max_points is 0.
std::vector<std::size_t> evenly_spaced(std::size_t n, std::size_t max_points);

/// The cloud reduced to its voxel representatives, with every channel it has; stamp_s kept,
/// unorganised. Throws std::invalid_argument when the cloud's channels are not consistent.
PointCloud voxel_downsample(const PointCloud& cloud, double leaf_m);

}  // namespace arbor
