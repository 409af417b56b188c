#pragma once
// LeGO-LOAM's loop verification, the baseline the paper compares against: one point-to-point ICP
// from the odometry's relative pose with correspondences out to 100 m, accepted when converged and
// PCL's fitness score (the mean squared nearest-neighbour distance over every source point) is at
// most 0.3 m^2. The numbers are LeGO-LOAM's (mapOptmization.cpp and utility.h:
// setMaxCorrespondenceDistance(100), setMaximumIterations(100), epsilons 1e-6,
// historyKeyframeFitnessScore 0.3).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

#include "arbor/registration/icp.hpp"
#include "arbor/registration/registration_result.hpp"

namespace arbor::registration {

struct LegoIcpConfig {
  IcpConfig icp = lego_icp();
  double max_fitness = 0.3;  ///< m^2 (historyKeyframeFitnessScore)
  void validate() const;     ///< throws std::invalid_argument naming the field

  static IcpConfig lego_icp();
};

/// icp_align with config.icp; the result's fitness is over every finite source point (the 100 m
/// correspondence cut keeps them all in practice), as PCL's getFitnessScore() computes it.
RegistrationResult lego_icp_align(const std::vector<Eigen::Vector3f>& source,
                                  const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& guess,
                                  const LegoIcpConfig& config = {});

/// Converged and fitness <= config.max_fitness.
bool accepted(const RegistrationResult& result, const LegoIcpConfig& config);

}  // namespace arbor::registration
