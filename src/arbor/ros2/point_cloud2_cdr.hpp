#pragma once
// sensor_msgs/msg/PointCloud2, ROS 2's point cloud message, in CDR: read into the ROS-free message
// of io/point_cloud2.hpp (so the ROS 1 and ROS 2 readers decode the same field layouts), and
// written from it.
//
//   std_msgs/Header header   builtin_interfaces/Time stamp {int32 sec, uint32 nanosec}, string frame_id
//   uint32 height, uint32 width
//   PointField[] fields      {string name, uint32 offset, uint8 datatype, uint32 count}
//   bool is_bigendian, uint32 point_step, uint32 row_step, uint8[] data, bool is_dense
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/io/point_cloud2.hpp"

namespace arbor::ros2 {

/// The ROS 2 type name of the message the bag readers take.
inline constexpr const char* kPointCloud2Type = "sensor_msgs/msg/PointCloud2";

/// Parses a CDR-encoded PointCloud2; the view's data points into `bytes`, which must outlive it.
/// `frame_id` (may be null) receives header.frame_id. Throws io::FormatError(file, where) for a
/// message that is cut, has lengths running past its end, or a stamp's nanoseconds >= 1e9.
io::PointCloud2View parse_point_cloud2(const std::uint8_t* bytes, std::size_t size,
                                       const std::filesystem::path& file, const std::string& where,
                                       std::string* frame_id = nullptr);
/// header.stamp in seconds, from the message's first bytes (what a bag index needs).
double point_cloud2_stamp_s(const std::uint8_t* bytes, std::size_t size, const std::filesystem::path& file,
                            const std::string& where);
/// parse_point_cloud2, then io::decode_point_cloud2.
PointCloud read_point_cloud2(const std::uint8_t* bytes, std::size_t size, const std::filesystem::path& file,
                             const std::string& where);

/// The message in CDR (`little_endian` picks CDR_LE or CDR_BE). Throws std::invalid_argument for a
/// stamp outside int32 seconds.
std::vector<std::uint8_t> write_point_cloud2(const io::PointCloud2Message& msg, bool little_endian = true);

}  // namespace arbor::ros2
