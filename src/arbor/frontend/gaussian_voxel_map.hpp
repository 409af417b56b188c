#pragma once
// The dense front end's local map: points in the world frame hashed into cubic voxels, each voxel
// keeping the running moments of the points it received (count, sum, sum of outer products), from
// which its Gaussian follows. It is the voxel map of VGICP and small_gicp's incremental voxel map,
// but with the moments kept instead of the points: adding a scan costs one hash lookup per point,
// no tree is ever rebuilt, and a lookup is one hash probe per voxel visited. A voxel stops taking
// points once it holds max_points (KISS-ICP's cap: a place seen for a long time does not keep
// moving its mean with the drift of later scans); voxels beyond radius_m from the robot are dropped.
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "arbor/core/voxel_grid.hpp"

namespace arbor::frontend {

struct GaussianVoxelMapConfig {
  double voxel_m = 1.0;     ///< voxel side, m
  int max_points = 20;      ///< a voxel takes no more points than this
  int min_points = 5;       ///< fewer, and the voxel has no usable shape: it is never matched
  double radius_m = 100.0;  ///< voxels whose centre is farther than this from the robot are dropped, m
  void validate() const;    ///< throws std::invalid_argument("dense.map.<field>: ...")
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

class GaussianVoxelMap {
 public:
  explicit GaussianVoxelMap(const GaussianVoxelMapConfig& config = {});
  const GaussianVoxelMapConfig& config() const { return config_; }

  /// Adds world points (non-finite ones are skipped), then refreshes the shape of every voxel that
  /// took a point.
  void add(const std::vector<Eigen::Vector3d>& points);
  /// Drops the voxels whose centre is farther than radius_m from `centre`.
  void remove_far(const Eigen::Vector3d& centre);
  void clear();

  /// The usable voxel nearest q: of q's voxel and its six face neighbours, the one whose mean is
  /// closest to q, if that is within max_distance_m; nullptr otherwise.
  const VoxelShape* nearest(const Eigen::Vector3d& q, double max_distance_m) const;

  std::size_t size() const { return voxels_.size(); }  ///< voxels held
  std::size_t usable() const;                          ///< voxels with min_points or more
  bool empty() const { return voxels_.empty(); }

 private:
  struct Voxel {
    std::uint32_t count = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();  ///< sum of p p^T
    bool usable = false;
    std::uint64_t epoch = 0;  ///< the last add() that gave it a point
    VoxelShape shape;
  };
  bool index_of(const Eigen::Vector3d& p, VoxelIndex& v) const;
  void refresh(Voxel& voxel) const;

  GaussianVoxelMapConfig config_;
  double inv_voxel_;
  std::uint64_t epoch_ = 0;
  std::unordered_map<VoxelIndex, Voxel, VoxelIndexHash> voxels_;
};

}  // namespace arbor::frontend
