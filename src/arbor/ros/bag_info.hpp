#pragma once
// What is in a ROS1 bag: its topics, their message types and counts, its time span, and for each
// sensor_msgs/PointCloud2 topic the layout of its first message (for `arbor info`).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace arbor::ros {

/// One field of a PointCloud2 message.
struct PointFieldInfo {
  std::string name;
  std::uint32_t offset = 0;
  std::string type;  ///< "float32", "uint16", ...
  std::uint32_t count = 1;
};

/// A topic of the bag; `fields` .. `point_step` are filled for PointCloud2 topics only.
struct BagTopicInfo {
  std::string topic;
  std::string type;  ///< message type, e.g. "sensor_msgs/PointCloud2"
  std::size_t messages = 0;
  std::vector<PointFieldInfo> fields;  ///< of the first message
  std::uint32_t width = 0, height = 0, point_step = 0;
};

struct BagInfo {
  std::vector<BagTopicInfo> topics;  ///< sorted by name
  double start_s = 0.0;              ///< first message time (bag receive time)
  double end_s = 0.0;                ///< last message time
  std::size_t messages = 0;          ///< all topics
};

/// Reads the bag's index (and the first message of each PointCloud2 topic). Throws io::FileError
/// for a missing file, io::FormatError naming the file when it is not a readable ROS1 bag.
BagInfo read_bag_info(const std::filesystem::path& bag_file);

/// The names of the PointCloud2 topics of `info`, comma-separated ("none" when there is none).
std::string point_cloud2_topics(const BagInfo& info);

}  // namespace arbor::ros
