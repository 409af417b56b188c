#include "arbor/loop/drift_gate.hpp"

#include <cmath>
#include <stdexcept>

namespace arbor::loop {

void DriftGateConfig::validate() const {
  if (!(std::isfinite(fraction) && fraction >= 0.0))
    throw std::invalid_argument("drift_gate.fraction: must be finite and >= 0");
  if (!(std::isfinite(min_m) && min_m >= 0.0))
    throw std::invalid_argument("drift_gate.min_m: must be finite and >= 0");
}

double drift_bound_m(double path_m, const DriftGateConfig& config) {
  config.validate();
  return config.min_m + config.fraction * std::abs(path_m);
}

double drift_disagreement_m(const Eigen::Isometry3d& odometry_match_query,
                            const Eigen::Isometry3d& loop_match_query) {
  return (odometry_match_query.inverse() * loop_match_query).translation().norm();
}

bool plausible_loop(const Eigen::Isometry3d& odometry_match_query, const Eigen::Isometry3d& loop_match_query,
                    double path_m, const DriftGateConfig& config) {
  if (!config.enabled) return true;
  const double disagreement = drift_disagreement_m(odometry_match_query, loop_match_query);
  return std::isfinite(disagreement) && std::isfinite(path_m) &&
         disagreement <= drift_bound_m(path_m, config);
}

}  // namespace arbor::loop
