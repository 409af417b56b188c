#include "arbor/frontend/gaussian_voxel_map.hpp"

#include <Eigen/Eigenvalues>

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

void GaussianVoxelMap::refresh(Voxel& voxel) const {
  voxel.usable = voxel.count >= static_cast<std::uint32_t>(config_.min_points);
  if (!voxel.usable) return;
  const double n = static_cast<double>(voxel.count);
  const Eigen::Vector3d mean = voxel.sum / n;
  const Eigen::Matrix3d covariance = (voxel.outer - n * mean * mean.transpose()) / (n - 1.0);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(covariance);
  const Eigen::Matrix3d& V = eig.eigenvectors();  // columns, eigenvalues ascending
  voxel.shape.mean = mean;
  voxel.shape.normal = V.col(0);
  voxel.shape.information = V * Eigen::Vector3d(1.0, kPlaneEigen, kPlaneEigen).asDiagonal() * V.transpose();
}

void GaussianVoxelMap::add(const std::vector<Eigen::Vector3d>& points) {
  ++epoch_;
  std::vector<Voxel*> touched;  // pointers into an unordered_map survive later insertions
  touched.reserve(points.size() / 4);
  const auto cap = static_cast<std::uint32_t>(config_.max_points);
  for (const Eigen::Vector3d& p : points) {
    VoxelIndex v;
    if (!index_of(p, v)) continue;
    Voxel& voxel = voxels_[v];
    if (voxel.count >= cap) continue;
    if (voxel.epoch != epoch_) {
      voxel.epoch = epoch_;
      touched.push_back(&voxel);
    }
    ++voxel.count;
    voxel.sum += p;
    voxel.outer.noalias() += p * p.transpose();
  }
  for (Voxel* voxel : touched) refresh(*voxel);
}

void GaussianVoxelMap::remove_far(const Eigen::Vector3d& centre) {
  const double r2 = config_.radius_m * config_.radius_m;
  for (auto it = voxels_.begin(); it != voxels_.end();) {
    const Eigen::Vector3d c =
        (Eigen::Vector3d(it->first.x, it->first.y, it->first.z) + Eigen::Vector3d::Constant(0.5)) *
        config_.voxel_m;
    if ((c - centre).squaredNorm() > r2)
      it = voxels_.erase(it);
    else
      ++it;
  }
}

void GaussianVoxelMap::clear() { voxels_.clear(); }

std::size_t GaussianVoxelMap::usable() const {
  std::size_t n = 0;
  for (const auto& [key, voxel] : voxels_) n += voxel.usable;
  return n;
}

const VoxelShape* GaussianVoxelMap::nearest(const Eigen::Vector3d& q, double max_distance_m) const {
  VoxelIndex c;
  if (!index_of(q, c)) return nullptr;
  static constexpr int kOffsets[7][3] = {{0, 0, 0},  {1, 0, 0}, {-1, 0, 0}, {0, 1, 0},
                                         {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const VoxelShape* best = nullptr;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (const auto& o : kOffsets) {
    const auto it = voxels_.find(VoxelIndex{c.x + o[0], c.y + o[1], c.z + o[2]});
    if (it == voxels_.end() || !it->second.usable) continue;
    const double d2 = (it->second.shape.mean - q).squaredNorm();
    if (d2 < best_d2 && d2 <= max_distance_m * max_distance_m) {  // ties: the first in offset order
      best_d2 = d2;
      best = &it->second.shape;
    }
  }
  return best;
}

}  // namespace arbor::frontend
