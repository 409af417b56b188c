#pragma once
// Simulated LiDAR scans for the ROS tests: an OS1-64 (with its noise, dropouts and mixed pixels)
// inside four walls on flat ground, so clouds have every channel and realistic sizes.
#include <cstddef>
#include <vector>

#include "arbor/core/point_cloud.hpp"

namespace arbor::test {

/// `count` sweeps 0.1 s apart from stamp `t0_s`, the sensor moving 0.3 m along x per sweep.
std::vector<PointCloud> simulated_scans(std::size_t count, double t0_s = 0.0);

}  // namespace arbor::test
