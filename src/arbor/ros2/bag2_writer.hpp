#pragma once
// Writes clouds as sensor_msgs/msg/PointCloud2 (CDR) on one topic into a new ROS 2 bag directory,
// as `ros2 bag record` lays it out: `<dir>/<name>_0.mcap` or `.db3`, and metadata.yaml. For tests
// and `arbor simulate --format mcap|db3`. The files appear under their names only on close().
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/io/point_cloud2.hpp"
#include "arbor/ros2/compression.hpp"

namespace arbor::ros2 {

enum class Bag2Storage { Mcap, Sqlite3 };

struct Bag2WriterConfig {
  Bag2Storage storage = Bag2Storage::Mcap;
  Codec chunk_compression = Codec::Zstd;  ///< MCAP only
  bool cdr_little_endian = true;          ///< CDR_LE (every common rmw) or CDR_BE
  io::PointCloud2Layout layout = io::PointCloud2Layout::Ouster;
  std::string topic = "/points";
  std::string frame_id = "lidar";
};

class Bag2Writer {
 public:
  /// Creates `dir` (which must not hold a bag already). Throws io::FileError.
  Bag2Writer(const std::filesystem::path& dir, Bag2WriterConfig config = {});
  ~Bag2Writer();
  Bag2Writer(const Bag2Writer&) = delete;
  Bag2Writer& operator=(const Bag2Writer&) = delete;

  /// Appends a message stamped (header and log time) cloud.stamp_s. Throws std::invalid_argument
  /// for clouds io::encode_point_cloud2 refuses and stamps going backwards.
  void write(const PointCloud& cloud);
  /// Closes the storage file and writes metadata.yaml. Throws io::FileError.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The message definition MCAP's schema record carries for PointCloud2 (ros2msg, its dependencies
/// appended as `ros2 bag record` does).
const std::string& point_cloud2_definition();

}  // namespace arbor::ros2
