#pragma once
// What every registration in this module returns: the transform and how far to trust it.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <limits>
#include <string>

namespace arbor::registration {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct RegistrationResult {
  /// Maps source points into the target frame: p_target = T_target_source * p_source.
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  bool converged = false;
  int iterations = 0;      ///< all stages together
  int ndt_iterations = 0;  ///< Newton iterations of NDT (0 when NDT did not run)
  int icp_iterations = 0;  ///< ICP iterations (0 when ICP did not run)
  /// Mean squared distance (m^2) from the transformed source points to their nearest target point,
  /// over the inliers (nearest within the correspondence distance): PCL's fitness score, the
  /// paper's "alignment score" (lower is better). Infinity when there are no inliers.
  double fitness = std::numeric_limits<double>::infinity();
  double inlier_ratio = 0.0;  ///< inliers / finite source points
  /// NDT's score at the result, normalised per source point (in [0, 1]-ish, higher is better);
  /// NaN when NDT did not run.
  double ndt_score = std::numeric_limits<double>::quiet_NaN();
  /// Information (inverse covariance) of the result for a pose-graph edge, in the tangent space of
  /// a right perturbation T_target_source * Exp(delta), delta = (translation m, rotation rad), the
  /// order of g2o's EDGE_SE3:QUAT. Zero when not converged.
  Matrix6d information = Matrix6d::Zero();
  /// With several starts (NdtIcpConfig: the correlative poses or the fixed offsets): the best fitness among
  /// the converged solutions more than 0.5 m away from this one (infinity: none). Close to `fitness` means
  /// the scene repeats (a vineyard row shifted by one vine) and the solution is ambiguous.
  double alternative_fitness = std::numeric_limits<double>::infinity();
  int starts = 1;       ///< initial guesses tried
  std::string message;  ///< why it did not converge (empty when it did)
};

}  // namespace arbor::registration
