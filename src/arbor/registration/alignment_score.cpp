// The one score every registration stage reports: fitness, inlier ratio and information.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "arbor/registration/icp.hpp"

namespace arbor::registration {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// Floor of the residual standard deviation, m: a near-perfect fit (identical clouds, simulated
// scans) must not turn into an information of ~1 / 0.
constexpr double kMinSigmaM = 0.01;

struct ScoreSums {
  double inliers = 0.0, dist_sq = 0.0, planes = 0.0, residual_sq = 0.0;
  Matrix6d JtJ = Matrix6d::Zero();
  void add(const ScoreSums& o) {
    inliers += o.inliers;
    dist_sq += o.dist_sq;
    planes += o.planes;
    residual_sq += o.residual_sq;
    JtJ += o.JtJ;
  }
};

}  // namespace

// Information of the point-to-plane residual r = n . (T Exp(delta) p - q) in the right perturbation
// delta = (rho, phi): T Exp(delta) p ~ R (p + phi x p + rho) + t, so with m = R^T n
//   dr/drho = m^T,   dr/dphi = n^T R [phi]x p / phi = (p x m)^T,   J = [m^T, (p x m)^T],
// and information = sum J^T J / sigma^2 (Gauss-Newton's approximation of the inverse covariance).
void score_alignment(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                     const Eigen::Isometry3d& T_target_source, double max_distance_m,
                     RegistrationResult& result) {
  if (!(std::isfinite(max_distance_m) && max_distance_m > 0.0))
    throw std::invalid_argument("score_alignment: max_distance_m must be finite and > 0");
  const Eigen::Matrix3d Rt = T_target_source.linear().transpose();
  std::vector<ScoreSums> parts(detail::icp_block_count(source.size()));
  detail::for_each_icp_match(
      source, target, T_target_source, max_distance_m,
      [&](std::size_t b, std::size_t i, const Eigen::Vector3d& x, std::uint32_t j, float d2) {
        ScoreSums& s = parts[b];
        s.inliers += 1.0;
        s.dist_sq += static_cast<double>(d2);
        if (!target.planar(j)) return;
        const Eigen::Vector3d n = target.normal(j).cast<double>();
        const Eigen::Vector3d m = Rt * n;
        const double r = n.dot(x - target.point(j).cast<double>());
        Vector6d J;
        J << m, source[i].cast<double>().cross(m);
        s.JtJ.noalias() += J * J.transpose();
        s.residual_sq += r * r;
        s.planes += 1.0;
      });
  ScoreSums sum;
  for (const ScoreSums& part : parts) sum.add(part);

  const auto finite = static_cast<double>(
      std::count_if(source.begin(), source.end(), [](const Eigen::Vector3f& p) { return p.allFinite(); }));
  result.fitness = sum.inliers > 0.0 ? sum.dist_sq / sum.inliers : std::numeric_limits<double>::infinity();
  result.inlier_ratio = finite > 0.0 ? sum.inliers / finite : 0.0;
  result.information.setZero();
  if (sum.planes < 6.0) return;
  const double sigma_sq = std::max(sum.residual_sq / sum.planes, kMinSigmaM * kMinSigmaM);
  result.information = sum.JtJ / sigma_sq;
}

}  // namespace arbor::registration
