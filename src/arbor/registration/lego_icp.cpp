#include "arbor/registration/lego_icp.hpp"

#include <cmath>
#include <stdexcept>

namespace arbor::registration {

IcpConfig LegoIcpConfig::lego_icp() {
  IcpConfig c;
  c.method = IcpMethod::PointToPoint;
  c.max_correspondence_distance_m = 100.0;
  c.max_iterations = 100;
  c.mean_distance_epsilon_m = 1e-6;
  c.step_epsilon = 1e-6;
  return c;
}

void LegoIcpConfig::validate() const {
  icp.validate();
  if (!(std::isfinite(max_fitness) && max_fitness > 0.0))
    throw std::invalid_argument("lego_icp.max_fitness: must be finite and > 0");
}

RegistrationResult lego_icp_align(const std::vector<Eigen::Vector3f>& source,
                                  const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& guess,
                                  const LegoIcpConfig& config) {
  config.validate();
  return icp_align(source, target, guess, config.icp);
}

bool accepted(const RegistrationResult& result, const LegoIcpConfig& config) {
  return result.converged && result.fitness <= config.max_fitness;
}

}  // namespace arbor::registration
