#pragma once
// The dense front end's local map: points in the world frame hashed into cubic voxels, each voxel
// keeping the running moments of the points it received (count, sum, sum of outer products), from
// which its Gaussian follows. It is the voxel map of VGICP and small_gicp's incremental voxel map,
// but with the moments kept instead of the points: adding a scan costs one hash lookup per point,
// no tree is ever rebuilt, and a lookup is one hash probe per voxel visited. The hash is a flat
// open-addressing table of (voxel, index) pairs over arrays of moments and shapes: a probe reads one
// 16-byte slot, with no node to chase and no division by a prime bucket count, and the voxels are
// visited in the order they were made (deterministic dropping and counting). A voxel stops taking
// points once it holds max_points (KISS-ICP's cap: a place seen for a long time does not keep
// moving its mean with the drift of later scans); voxels beyond radius_m from the robot are dropped,
// and so are voxels no scan has seen over the last max_age_m of travel: a place seen again after a
// long way round (a headland after two alleys) is then registered against what the robot sees now,
// not against voxels mapped with the drift of long ago beside new ones (a doubled wall).
#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "arbor/core/voxel_grid.hpp"

namespace arbor::frontend {

struct GaussianVoxelMapConfig {
  double voxel_m = 1.0;      ///< voxel side, m
  int max_points = 20;       ///< a voxel takes no more points than this
  int min_points = 5;        ///< fewer, and the voxel has no usable shape: it is never matched
  double radius_m = 100.0;   ///< voxels whose centre is farther than this from the robot are dropped, m
  double max_age_m = 100.0;  ///< ... and voxels not seen over this much travel (0: kept however old), m
  void validate() const;     ///< throws std::invalid_argument("dense.map.<field>: ...")
};

/// A voxel's shape, as registration uses it: the mean and the information of its points, with the
/// covariance regularised as generalised ICP does (Segal et al. 2009: its eigenvalues replaced by
/// 1, 1 and 1e-3 along the direction of least spread, a plane), scaled so that the weight along the
/// normal is 1: sqrt(r^T information r) is then the point-to-plane distance in metres, and a point
/// is pulled onto the voxel's surface a thousand times harder than along it.
struct VoxelShape {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< direction of least spread
};

/// The usable voxels among a voxel and its six face neighbours, in the order nearest() visits them:
/// what nearest() chooses from for any point in `key`. Registration keeps one per source point and
/// gathers it again only when the point moves into another voxel, so that the hash is probed once
/// per point and voxel change instead of seven times per iteration.
struct VoxelCandidates {
  VoxelIndex key;
  int count = -1;  ///< -1: not gathered yet
  std::array<const VoxelShape*, 7> shapes{};
};

class GaussianVoxelMap {
 public:
  explicit GaussianVoxelMap(const GaussianVoxelMapConfig& config = {});
  const GaussianVoxelMapConfig& config() const { return config_; }

  /// Adds world points (non-finite ones are skipped), then refreshes the shape of every voxel that
  /// took a point.
  void add(const std::vector<Eigen::Vector3d>& points) { add(points, 0.0); }
  /// The same, the scan seen after `odometer_m` of travel: every voxel a point falls in (full or not)
  /// is marked as seen there.
  void add(const std::vector<Eigen::Vector3d>& points, double odometer_m);
  /// Drops the voxels whose centre is farther than radius_m from `centre`, and, when max_age_m > 0,
  /// those last seen more than max_age_m of travel before `odometer_m`.
  void remove_far(const Eigen::Vector3d& centre, double odometer_m = 0.0);
  void clear();

  /// The usable voxel nearest q: of q's voxel and its six face neighbours, the one whose mean is
  /// closest to q, if that is within max_distance_m; nullptr otherwise.
  const VoxelShape* nearest(const Eigen::Vector3d& q, double max_distance_m) const;
  /// nearest() through a cache: `cache` is regathered when q lies in another voxel than the one it
  /// holds, then the same choice is made from it.
  const VoxelShape* nearest(const Eigen::Vector3d& q, double max_distance_m, VoxelCandidates& cache) const;
  /// The voxel holding p; false when p is not finite or out of the index range.
  bool index_of(const Eigen::Vector3d& p, VoxelIndex& v) const;
  void gather(const VoxelIndex& key, VoxelCandidates& out) const;

  /// The map at a coarser voxel `voxel_m` (a multiple of this one's, so its voxels nest), of the
  /// voxels within `radius_m` of `centre`: each coarse voxel the exact moments of the points of the
  /// fine ones in it. A registration on it has a wider basin (a start metres or tens of degrees off
  /// still finds the surfaces); recovery from fast motion starts there.
  GaussianVoxelMap coarsened(double voxel_m, const Eigen::Vector3d& centre, double radius_m) const;

  std::size_t size() const { return moments_.size(); }  ///< voxels held
  std::size_t usable() const;                           ///< voxels with min_points or more
  bool empty() const { return moments_.empty(); }

 private:
  struct Moments {
    VoxelIndex key;
    std::uint32_t count = 0;
    std::uint64_t epoch = 0;  ///< the last add() that gave it a point
    double seen_m = 0.0;      ///< the odometer when a point last fell in it, m
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();  ///< sum of p p^T
  };
  struct Slot {
    VoxelIndex key;
    std::int32_t index = -1;  ///< into moments_ and shapes_; -1: empty
  };
  std::int32_t find(const VoxelIndex& key) const;  ///< -1 when absent
  std::int32_t find_or_insert(const VoxelIndex& key);
  void rebuild_table(std::size_t capacity);
  void refresh(std::size_t index);

  GaussianVoxelMapConfig config_;
  double inv_voxel_;
  std::uint64_t epoch_ = 0;
  std::vector<Moments> moments_;
  std::vector<VoxelShape> shapes_;    ///< the same voxels' shapes, apart: registration reads only these
  std::vector<std::uint8_t> usable_;  ///< 1: min_points or more (a small array a lookup reads first)
  std::vector<Slot> table_;           ///< power-of-two size, at most half full
};

}  // namespace arbor::frontend
