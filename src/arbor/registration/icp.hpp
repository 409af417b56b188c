#pragma once
// Iterative Closest Point (Besl and McKay 1992), the paper's eq. 6: nearest neighbours in the target
// (a nanoflann KD-tree), correspondences farther than max_correspondence_distance_m rejected, the
// closed-form SVD step (Arun, Huang and Blostein 1987; Umeyama 1991) for point-to-point, or a
// Gauss-Newton step on target normals for point-to-plane (Chen and Medioni 1991); stopped when the
// mean correspondence distance stops changing (the paper's criterion), the step is negligible, or
// the pose is back where it was two iterations before (correspondences flipping at the cut).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "arbor/registration/registration_result.hpp"

namespace arbor::registration {

enum class IcpMethod : std::uint8_t { PointToPoint, PointToPlane };

struct IcpConfig {
  IcpMethod method = IcpMethod::PointToPoint;
  double max_correspondence_distance_m = 1.0;
  int max_iterations = 50;
  /// Converged when the mean correspondence distance changes by less than this between iterations, m.
  double mean_distance_epsilon_m = 1e-5;
  double step_epsilon = 1e-6;  ///< or when a step moves less than this (m and rad)
  /// Target points a normal is fitted to, >= 3 (an IcpTarget passed in keeps its own).
  int normal_neighbours = 10;
  /// Fewer matches than this (point-to-plane: matches on planar target points) stop ICP unconverged.
  int min_correspondences = 10;
  int threads = 0;        ///< 0: all cores, 1: serial; the result does not depend on it
  void validate() const;  ///< throws std::invalid_argument("icp.<field>: <why>")
};

/// The target prepared once (its KD-tree and, for point-to-plane and the score, its normals),
/// reusable. Only the finite points are kept; indices below refer to them. Normals are fitted at
/// construction, in parallel in the calling task arena; a point whose neighbourhood is not planar
/// (smallest covariance eigenvalue not well below the middle one: a line, a blob, duplicates) is
/// flagged and left out of point-to-plane terms. normal_neighbours < 3 throws std::invalid_argument.
class IcpTarget {
 public:
  explicit IcpTarget(const std::vector<Eigen::Vector3f>& target, int normal_neighbours = 10);
  ~IcpTarget();
  IcpTarget(IcpTarget&&) noexcept;
  IcpTarget& operator=(IcpTarget&&) noexcept;
  IcpTarget(const IcpTarget&) = delete;
  IcpTarget& operator=(const IcpTarget&) = delete;

  std::size_t size() const;  ///< finite target points
  int normal_neighbours() const;
  /// The nearest target point to `query`; false when the target is empty or `query` is not finite.
  bool nearest(const Eigen::Vector3f& query, std::uint32_t& index, float& dist_sq) const;
  const Eigen::Vector3f& point(std::uint32_t index) const;
  /// Unit normal by PCA of the point's normal_neighbours nearest; meaningful only when planar().
  const Eigen::Vector3f& normal(std::uint32_t index) const;
  bool planar(std::uint32_t index) const;
  std::size_t planar_count() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// ICP from `guess`. Non-finite source points are skipped. Degenerate input (no finite points, a
/// non-finite guess, fewer than min_correspondences matches, geometry that leaves a direction of
/// the pose unconstrained, e.g. a single plane) returns converged = false with a message; it never
/// throws for data, only for an invalid config (std::invalid_argument). Point-to-plane steps leave
/// unconstrained directions where they are rather than dividing by ~0. The result's fitness,
/// inlier ratio and information are score_alignment()'s at the final transform, with
/// max_correspondence_distance_m; the information is zeroed when not converged. The result does not
/// depend on config.threads (fixed blocks summed in block order).
RegistrationResult icp_align(const std::vector<Eigen::Vector3f>& source,
                             const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& guess,
                             const IcpConfig& config = {});
RegistrationResult icp_align(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                             const Eigen::Isometry3d& guess, const IcpConfig& config = {});

/// Fitness, inlier ratio and information of T_target_source on `target`: the squared distances to
/// the nearest target points within max_distance_m, and the 6x6 information of the point-to-plane
/// residuals of those inliers (target normals), scaled by 1 / their variance. Used by every stage to
/// score its result the same way. Sets result.fitness (infinity without inliers), inlier_ratio
/// (over finite source points) and information: sum of J^T J / sigma^2 over inliers on planar target
/// points, J the derivative of n . (T Exp(delta) p - q) in the right perturbation delta =
/// (translation, rotation), sigma^2 their mean squared residual floored at (0.01 m)^2; zero with
/// fewer than 6 such inliers. Runs in parallel in the calling task arena, deterministically.
void score_alignment(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                     const Eigen::Isometry3d& T_target_source, double max_distance_m,
                     RegistrationResult& result);

namespace detail {
/// Source points per accumulation block of ICP and the score: fixed, so that sums taken block by
/// block and added in block order are the same whatever the number of threads.
inline constexpr std::size_t kIcpBlockSize = 512;
inline std::size_t icp_block_count(std::size_t n) { return (n + kIcpBlockSize - 1) / kIcpBlockSize; }

/// Called for each finite source point i whose transformed position x = T * source[i] has its
/// nearest target point (index j) within the distance; `block` is i's accumulation block.
using IcpMatchFn = std::function<void(std::size_t block, std::size_t i, const Eigen::Vector3d& x,
                                      std::uint32_t j, float dist_sq)>;
/// Matches every source point, blocks in parallel in the calling task arena (points in order within
/// a block), so per-block sums added in block order are deterministic.
void for_each_icp_match(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                        const Eigen::Isometry3d& T_target_source, double max_distance_m,
                        const IcpMatchFn& fn);
}  // namespace detail

}  // namespace arbor::registration
