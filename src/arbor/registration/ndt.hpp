#pragma once
// Normal Distributions Transform registration (Biber and Strasser 2003; Magnusson 2009, ch. 6), the
// paper's eq. 1-5: the target is cut into cubes, each cube with at least min_points_per_cell points
// gets the mean (eq. 1) and covariance (eq. 2) of its points, and the source pose maximises the sum
// over source points of the Gaussian-like score (eq. 3-5), by Newton's method with the analytic
// gradient and Hessian of Magnusson's formulation (the outlier-mixture constants d1, d2) and a
// backtracking line search (ndt.cpp says why not More-Thuente). Each Newton step is taken in
// increment parameters (tx, ty, tz, roll, pitch, yaw) applied on the left of the current pose.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <vector>

#include "arbor/registration/registration_result.hpp"

namespace arbor::registration {

enum class NdtNeighbours : std::uint8_t {
  One,    ///< only the cube holding the point
  Seven,  ///< that cube and its 6 face neighbours
};

struct NdtConfig {
  double resolution_m = 1.0;  ///< cube side of the final (finest) stage
  /// Coarser cube sides run first, coarsest first (e.g. {4.0, 2.0}); empty: one stage. Where the
  /// scene is uniform at their scale along some direction (a vineyard alley), coarse cubes follow
  /// the scans' sampling pattern there and can pull a good guess off (test_ndt.cpp measures it).
  std::vector<double> coarse_resolutions_m;
  int min_points_per_cell = 5;  ///< the paper: a cube is used only with at least 5 points
  NdtNeighbours neighbours = NdtNeighbours::Seven;
  double outlier_ratio = 0.55;  ///< Magnusson's mixture weight of the uniform outlier term (PCL: 0.55)
  /// Covariance regularisation for flat and linear cubes: eigenvalues below this fraction of the
  /// largest are raised to it (Magnusson: 0.01), so the inverse stays bounded.
  double min_eigen_ratio = 0.01;
  int max_iterations = 35;     ///< Newton iterations per stage
  double step_epsilon = 1e-4;  ///< converged when a step moves less than this (m and rad)
  double max_step = 0.1;       ///< longest line-search step (PCL's step size), m / rad
  /// Correspondence distance for the fitness and inlier ratio of the result, m.
  double max_correspondence_distance_m = 1.0;
  /// Measure the result's fitness and inlier ratio (a KD-tree over the target per call); false leaves
  /// them unset, for a caller that scores the result itself (NDT-ICP's starts).
  bool score_result = true;
  int threads = 0;        ///< 0: all cores, 1: serial; the result does not depend on it
  void validate() const;  ///< throws std::invalid_argument("ndt.<field>: <why>")
};

/// One usable cube of an NdtGrid.
struct NdtCell {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();                ///< eq. 1, m
  Eigen::Matrix3d inverse_covariance = Eigen::Matrix3d::Zero();  ///< of eq. 2, regularised, 1/m^2
};

/// The voxelised target at one resolution, reusable for many sources (a loop candidate is aligned
/// from several guesses). Points that are not finite are skipped.
class NdtGrid {
 public:
  /// Throws std::invalid_argument for parameters NdtConfig::validate() would reject. Cubes are
  /// floor(p / resolution_m) per axis; points more than 2^30 cubes from the origin are skipped too,
  /// and so are cubes whose points (nearly) coincide (no usable covariance).
  NdtGrid(const std::vector<Eigen::Vector3f>& target, double resolution_m, int min_points_per_cell,
          double min_eigen_ratio);
  ~NdtGrid();
  NdtGrid(NdtGrid&&) noexcept;
  NdtGrid& operator=(NdtGrid&&) noexcept;
  NdtGrid(const NdtGrid&) = delete;
  NdtGrid& operator=(const NdtGrid&) = delete;

  double resolution_m() const;
  std::size_t cells() const;  ///< cubes with enough points
  /// Mean and inverse covariance of the cube holding p, or false.
  bool cell_at(const Eigen::Vector3d& p, Eigen::Vector3d& mean, Eigen::Matrix3d& inverse_covariance) const;
  /// The usable cubes near p (`which`: its own, or it and its 6 face neighbours, in that order)
  /// into out[0..6]; returns how many. The hot lookup of the registration: no allocation.
  std::size_t neighbour_cells(const Eigen::Vector3d& p, NdtNeighbours which, const NdtCell* out[7]) const;

  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// NDT from `guess`. Degenerate input (fewer than 6 finite points in either cloud, either cloud
/// (nearly) on one plane or line, fewer than 3 usable cubes at the final resolution, no source
/// point in a cube, a singular Hessian or one that is not negative definite at the result, a
/// non-finite guess) or no convergence within
/// max_iterations of the final stage returns converged = false with a message; it never throws for
/// data, only for an invalid config (std::invalid_argument). ndt_score is Magnusson's score divided
/// by -d1 (a point on a cube's mean scores 1 per cube it is scored against) and by the finite
/// source points; fitness and inlier_ratio are measured against the finite target points.
RegistrationResult ndt_align(const std::vector<Eigen::Vector3f>& source,
                             const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& guess,
                             const NdtConfig& config = {});

/// The same against prepared grids (one per stage, coarsest first, the last at config.resolution_m).
/// The grids' own resolutions are used (config.resolution_m and coarse_resolutions_m are not);
/// `target` is the cloud they were built from, for the fitness. Throws std::invalid_argument for
/// no stages or a null one.
RegistrationResult ndt_align(const std::vector<Eigen::Vector3f>& source,
                             const std::vector<const NdtGrid*>& stages,
                             const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& guess,
                             const NdtConfig& config);

}  // namespace arbor::registration
