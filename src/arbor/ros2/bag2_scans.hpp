#pragma once
// The sensor_msgs/msg/PointCloud2 messages of one topic of a ROS 2 bag (MCAP or SQLite, any
// compression rosbag2 writes) as a scan source: indexed once on open (ordered by header stamp, as
// the ROS 1 reader orders them), then read one at a time.
#include <filesystem>
#include <memory>
#include <string>

#include "arbor/core/point_cloud.hpp"
#include "arbor/io/scan_source.hpp"

namespace arbor::ros2 {

class Bag2Scans : public io::ScanSource {
 public:
  /// Opens the bag (see Bag2) and indexes `topic`; with an empty topic, the bag's only PointCloud2
  /// topic. Throws what Bag2 throws, io::ConfigError listing the bag's PointCloud2 topics when
  /// `topic` is not in it, is not a PointCloud2 topic or is empty while the bag has none or several,
  /// io::FormatError when the topic is not CDR or has no messages or a header that cannot be read.
  explicit Bag2Scans(const std::filesystem::path& bag, const std::string& topic = "");
  ~Bag2Scans() override;
  Bag2Scans(Bag2Scans&&) noexcept;
  Bag2Scans& operator=(Bag2Scans&&) noexcept;

  std::size_t size() const override;
  double stamp_s(std::size_t i) const override;
  bool has_times() const override { return true; }
  /// Decodes message i. Throws std::out_of_range, io::FormatError naming the file, topic and index.
  /// Safe to call from several threads.
  PointCloud read(std::size_t i) const override;
  /// "<bag>:<topic>".
  std::string name() const override;
  /// "ROS 2 bag (mcap, zstd chunks): N PointCloud2 messages on <topic>, stamps <t0> .. <t1> s".
  std::string describe() const override;

  const std::string& topic() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace arbor::ros2
