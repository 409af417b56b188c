#pragma once
// sensor_msgs/PointCloud2 (ROS 1's message type) <-> arbor::PointCloud, through the ROS-free codec of
// io/point_cloud2.hpp: the same field layouts, byte orders and checks as the ROS 2 reader.
#include <sensor_msgs/PointCloud2.h>
#include <cstdint>
#include <filesystem>
#include <string>

#include "arbor/core/point_cloud.hpp"
#include "arbor/io/point_cloud2.hpp"

namespace arbor::ros {

using io::point_field_type_name;
using io::PointCloud2Layout;

/// io::decode_point_cloud2 of the message (its data is not copied).
PointCloud from_point_cloud2(const sensor_msgs::PointCloud2& msg, const std::filesystem::path& file,
                             const std::string& where);
/// The same, with `where` alone naming the message in errors (e.g. "scan.bag: /points #3").
PointCloud from_point_cloud2(const sensor_msgs::PointCloud2& msg, const std::string& where);

/// io::encode_point_cloud2 as a ROS 1 message. Throws std::invalid_argument as it does.
sensor_msgs::PointCloud2 to_point_cloud2(const PointCloud& cloud, PointCloud2Layout layout,
                                         const std::string& frame_id);

}  // namespace arbor::ros
