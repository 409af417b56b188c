#pragma once
// Which topic of a bag (ROS 1 or ROS 2) the scans come from: the one the user named, checked to be
// a point cloud topic, or the bag's only point cloud topic.
#include <filesystem>
#include <map>
#include <string>

namespace arbor::io {

/// `topic` when it is in `types` (topic -> message type) with type `cloud_type`; with an empty
/// `topic`, the only topic of that type. Throws io::ConfigError naming `bag` that lists the bag's
/// cloud topics when `topic` is missing or of another type, or none or several qualify.
std::string choose_cloud_topic(const std::filesystem::path& bag,
                               const std::map<std::string, std::string>& types, const std::string& topic,
                               const std::string& cloud_type);

}  // namespace arbor::io
