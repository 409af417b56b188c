#pragma once
// The sensor_msgs/PointCloud2 messages of one topic of a ROS1 bag as a scan source: indexed once
// on open (ordered by header stamp), then read one at a time. Chunks may be uncompressed, lz4 or
// bz2 (rosbag decompresses them).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/io/scan_source.hpp"

namespace arbor::ros {

/// The message type BagScans reads.
inline constexpr const char* kPointCloud2Type = "sensor_msgs/PointCloud2";

class BagScans : public io::ScanSource {
 public:
  /// Opens `bag_file` and indexes `topic`; with an empty topic, the bag's only PointCloud2 topic.
  /// Throws io::FileError when the file is missing or unreadable, io::FormatError (naming the file)
  /// when it is not a ROS1 bag, is truncated or corrupt, or the topic has no messages,
  /// io::ConfigError listing the bag's PointCloud2 topics when `topic` is not in the bag, is not
  /// a PointCloud2 topic, or is empty while the bag has none or several.
  explicit BagScans(const std::filesystem::path& bag_file, const std::string& topic = "");
  ~BagScans() override;
  BagScans(BagScans&&) noexcept;
  BagScans& operator=(BagScans&&) noexcept;
  BagScans(const BagScans&) = delete;
  BagScans& operator=(const BagScans&) = delete;

  std::size_t size() const override;
  /// header.stamp of message i (after ordering by it). Throws std::out_of_range.
  double stamp_s(std::size_t i) const override;
  bool has_times() const override { return true; }
  /// Decodes message i with from_point_cloud2. Throws std::out_of_range, io::FormatError naming
  /// the file, topic and message index. Serialised internally: safe to call from several threads.
  PointCloud read(std::size_t i) const override;
  /// "<file>:<topic>".
  std::string name() const override;
  /// "ROS1 bag: N PointCloud2 messages on <topic>, <t0> .. <t1> s".
  std::string describe() const override;

  const std::filesystem::path& file() const;
  const std::string& topic() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arbor::ros
