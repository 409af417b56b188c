#pragma once
// Writes clouds as sensor_msgs/PointCloud2 messages of one topic into a new ROS1 bag: for tests,
// and `arbor simulate --format bag`. The bag appears under its name only when commit() succeeds.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/ros/point_cloud2.hpp"

namespace arbor::ros {

enum class BagCompression { None, Lz4, Bz2 };

class BagWriter {
 public:
  /// Opens a temporary bag beside `bag_file`; throws io::FileError when it cannot.
  BagWriter(const std::filesystem::path& bag_file, std::string topic, PointCloud2Layout layout,
            BagCompression compression, std::string frame_id = "lidar");
  /// Removes the temporary bag unless committed.
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// Appends one message, stamped cloud.stamp_s (the bag time is at least ros::TIME_MIN). Throws
  /// std::invalid_argument for clouds to_point_cloud2 refuses or stamps going backwards,
  /// io::FileError when writing fails.
  void write(const PointCloud& cloud);
  /// Closes the bag and renames it over `bag_file`; throws io::FileError.
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// All of `clouds` through a BagWriter.
void write_bag(const std::filesystem::path& bag_file, const std::string& topic,
               const std::vector<PointCloud>& clouds, PointCloud2Layout layout, BagCompression compression);

}  // namespace arbor::ros
