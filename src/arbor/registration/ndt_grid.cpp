// The NDT target: points grouped into cubes (core's voxel assignment, which numbers cubes in the
// order of their first point, so the grid never depends on hashing), the paper's eq. 1-2 per cube
// with Magnusson's eigenvalue regularisation, and a find-only hash table from cube index to cube for
// the registration's per-point lookups.
#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "arbor/core/voxel_grid.hpp"
#include "arbor/registration/ndt.hpp"

namespace arbor::registration {
namespace {

// Cube indices are kept below 2^30 in magnitude so that a face neighbour (+-1) stays in int32.
constexpr double kMaxIndex = 1073741824.0;

// floor(v * inv_res) as core's voxel_index computes it (a product, floor by truncation), or false
// when v is not finite or too far.
bool axis_index(double v, double inv_res, std::int32_t& out) {
  const double q = v * inv_res;
  if (!(q > -kMaxIndex && q < kMaxIndex)) return false;  // also rejects NaN
  auto t = static_cast<std::int64_t>(q);
  if (static_cast<double>(t) > q) --t;
  out = static_cast<std::int32_t>(t);
  return true;
}

bool cube_of(const Eigen::Vector3d& p, double inv_res, VoxelIndex& v) {
  return axis_index(p.x(), inv_res, v.x) && axis_index(p.y(), inv_res, v.y) &&
         axis_index(p.z(), inv_res, v.z);
}

// Cube index -> cube number; built once from all keys, then only read (so concurrent lookups are
// safe). Open addressing with linear probing at most half full.
class CubeTable {
 public:
  void build(const std::vector<VoxelIndex>& keys) {
    std::size_t capacity = 16;
    while (capacity < 2 * keys.size()) capacity *= 2;
    mask_ = capacity - 1;
    keys_.assign(capacity, VoxelIndex{});
    ids_.assign(capacity, kNone);
    for (std::size_t n = 0; n < keys.size(); ++n) {
      std::size_t s = slot(keys[n]);
      while (ids_[s] != kNone) s = (s + 1) & mask_;
      keys_[s] = keys[n];
      ids_[s] = static_cast<std::uint32_t>(n);
    }
  }

  /// The number of cube v, or kNone.
  std::uint32_t find(const VoxelIndex& v) const {
    for (std::size_t s = slot(v);; s = (s + 1) & mask_) {
      if (ids_[s] == kNone || keys_[s] == v) return ids_[s];
    }
  }

  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

 private:
  std::size_t slot(const VoxelIndex& v) const {
    // The three indices packed into 63 bits, then a 64-bit finaliser (splitmix64's) so that the
    // neighbouring cubes of a scan spread over the whole table.
    std::uint64_t h = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(v.x) & 0x1FFFFFu) << 42) |
                      (static_cast<std::uint64_t>(static_cast<std::uint32_t>(v.y) & 0x1FFFFFu) << 21) |
                      static_cast<std::uint64_t>(static_cast<std::uint32_t>(v.z) & 0x1FFFFFu);
    h ^= h >> 30;
    h *= 0xBF58476D1CE4E5B9ULL;
    h ^= h >> 27;
    h *= 0x94D049BB133111EBULL;
    h ^= h >> 31;
    return static_cast<std::size_t>(h) & mask_;
  }

  std::vector<VoxelIndex> keys_;
  std::vector<std::uint32_t> ids_;
  std::size_t mask_ = 0;
};

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw std::invalid_argument(std::string("ndt.") + field + ": " + why);
}

// Magnusson 2009, sec. 6.2: eigenvalues below min_eigen_ratio * the largest are raised to it, so a
// flat or linear cube keeps a bounded inverse. False when the cube's points (nearly) coincide.
bool regularised_inverse(const Eigen::Matrix3d& covariance, double min_eigen_ratio, double resolution_m,
                         Eigen::Matrix3d& inverse) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(covariance);
  if (es.info() != Eigen::Success) return false;
  Eigen::Vector3d lambda = es.eigenvalues();  // ascending
  const double floor_spread = 1e-4 * resolution_m;
  if (!std::isfinite(lambda(2)) || !(lambda(2) > floor_spread * floor_spread)) return false;
  for (int i = 0; i < 2; ++i) lambda(i) = std::max(lambda(i), min_eigen_ratio * lambda(2));
  inverse = es.eigenvectors() * lambda.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
  return true;
}

}  // namespace

struct NdtGrid::Impl {
  double resolution_m = 1.0;
  double inv_resolution = 1.0;
  std::vector<NdtCell> cells;
  CubeTable table;
};

NdtGrid::NdtGrid(const std::vector<Eigen::Vector3f>& target, double resolution_m, int min_points_per_cell,
                 double min_eigen_ratio)
    : impl_(std::make_unique<Impl>()) {
  require(std::isfinite(resolution_m) && resolution_m > 0.0, "resolution_m", "must be positive and finite");
  require(min_points_per_cell >= 3, "min_points_per_cell", "must be at least 3");
  require(min_eigen_ratio > 0.0 && min_eigen_ratio <= 1.0, "min_eigen_ratio", "must be in (0, 1]");
  Impl& g = *impl_;
  g.resolution_m = resolution_m;
  g.inv_resolution = 1.0 / resolution_m;

  std::vector<Eigen::Vector3f> usable;  // finite and near enough for an int32 cube index
  usable.reserve(target.size());
  for (const Eigen::Vector3f& p : target) {
    VoxelIndex v;
    if (cube_of(p.cast<double>(), g.inv_resolution, v)) usable.push_back(p);
  }
  const VoxelAssignment a = assign_voxels(usable, resolution_m);
  std::vector<Eigen::Vector3d> mean(a.num_voxels, Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> scatter(a.num_voxels, Eigen::Matrix3d::Zero());
  std::vector<std::size_t> count(a.num_voxels, 0);
  std::vector<std::size_t> first(a.num_voxels, usable.size());
  for (std::size_t i = 0; i < usable.size(); ++i) {
    const std::uint32_t v = a.voxel_of_point[i];
    mean[v] += usable[i].cast<double>();
    if (count[v]++ == 0) first[v] = i;
  }
  for (std::size_t v = 0; v < a.num_voxels; ++v) mean[v] /= static_cast<double>(count[v]);
  // Two passes (mean, then scatter about it): the one-pass sum of squares loses the covariance of
  // a small cube far from the origin to cancellation.
  for (std::size_t i = 0; i < usable.size(); ++i) {
    const std::uint32_t v = a.voxel_of_point[i];
    const Eigen::Vector3d d = usable[i].cast<double>() - mean[v];
    scatter[v] += d * d.transpose();
  }

  std::vector<VoxelIndex> keys;
  for (std::size_t v = 0; v < a.num_voxels; ++v) {
    if (count[v] < static_cast<std::size_t>(min_points_per_cell)) continue;
    NdtCell cell;
    cell.mean = mean[v];
    const Eigen::Matrix3d covariance = scatter[v] / static_cast<double>(count[v] - 1);  // eq. 2
    if (!regularised_inverse(covariance, min_eigen_ratio, resolution_m, cell.inverse_covariance)) continue;
    VoxelIndex key;
    cube_of(usable[first[v]].cast<double>(), g.inv_resolution, key);
    keys.push_back(key);
    g.cells.push_back(cell);
  }
  g.table.build(keys);
}

NdtGrid::~NdtGrid() = default;
NdtGrid::NdtGrid(NdtGrid&&) noexcept = default;
NdtGrid& NdtGrid::operator=(NdtGrid&&) noexcept = default;

double NdtGrid::resolution_m() const { return impl_->resolution_m; }
std::size_t NdtGrid::cells() const { return impl_->cells.size(); }

bool NdtGrid::cell_at(const Eigen::Vector3d& p, Eigen::Vector3d& mean,
                      Eigen::Matrix3d& inverse_covariance) const {
  const NdtCell* found[7];
  if (neighbour_cells(p, NdtNeighbours::One, found) == 0) return false;
  mean = found[0]->mean;
  inverse_covariance = found[0]->inverse_covariance;
  return true;
}

std::size_t NdtGrid::neighbour_cells(const Eigen::Vector3d& p, NdtNeighbours which,
                                     const NdtCell* out[7]) const {
  const Impl& g = *impl_;
  VoxelIndex v;
  if (g.cells.empty() || !cube_of(p, g.inv_resolution, v)) return 0;
  std::size_t n = 0;
  const auto visit = [&](const VoxelIndex& key) {
    const std::uint32_t id = g.table.find(key);
    if (id != CubeTable::kNone) out[n++] = &g.cells[id];
  };
  visit(v);
  if (which == NdtNeighbours::Seven) {
    visit({v.x - 1, v.y, v.z});
    visit({v.x + 1, v.y, v.z});
    visit({v.x, v.y - 1, v.z});
    visit({v.x, v.y + 1, v.z});
    visit({v.x, v.y, v.z - 1});
    visit({v.x, v.y, v.z + 1});
  }
  return n;
}

}  // namespace arbor::registration
