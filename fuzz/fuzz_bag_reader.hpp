#pragma once
// The ROS1 bag reader as the bag fuzzer drives it: open, index, decode every scan. Shared with
// tests/ros/test_bag_fuzz_regressions.cpp.
#include <filesystem>

#include "arbor/ros/bag_reader.hpp"

namespace arbor::fuzz {

/// Opens `file` as a bag (its only PointCloud2 topic) and decodes every message. Typed io errors
/// propagate.
inline void read_bag(const std::filesystem::path& file) {
  const ros::BagScans scans(file);
  (void)scans.describe();
  for (std::size_t i = 0; i < scans.size(); ++i) {
    (void)scans.stamp_s(i);
    (void)scans.read(i);
  }
}

}  // namespace arbor::fuzz
