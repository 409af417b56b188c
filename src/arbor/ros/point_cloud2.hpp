#pragma once
// sensor_msgs/PointCloud2 <-> arbor::PointCloud. The decoder reads any field layout the common
// drivers publish (Ouster, Velodyne, Luminar, Hesai-style `timestamp`), in either byte order,
// organised or not; the encoder writes the Ouster or Velodyne driver layout.
#include <sensor_msgs/PointCloud2.h>
#include <cstdint>
#include <filesystem>
#include <string>

#include "arbor/core/point_cloud.hpp"

namespace arbor::ros {

/// The driver layouts to_point_cloud2 writes (offsets as the drivers publish them).
enum class PointCloud2Layout {
  Ouster,    ///< x y z f32 @0/4/8, intensity f32 @16, t u32 ns @20, ring u16 @26; point_step 48
  Velodyne,  ///< x y z intensity f32 @0/4/8/12, ring u16 @16, time f32 s @18; point_step 22
};

/// Decodes a cloud. Channels:
///   x, y, z      float32 or float64, required
///   intensity    any numeric type (absent -> empty channel)
///   ring         `ring`, else `laser_id`; any integer type with values in 0..65535 (absent -> empty)
///   time         `t` (integer ns after the stamp, Ouster), else `time` (float s after the stamp,
///                Velodyne), else `time_sec` + `time_nsec` (absolute, Luminar), else `timestamp`
///                (float s; absolute when >= 1e6, else taken as relative); time_s is seconds
///                relative to stamp_s = header.stamp (absent -> empty)
/// Points with a non-finite x, y or z (an organised cloud's "no return") are dropped; the result
/// keeps width x height only when none was. Throws io::FormatError naming `file` and `where` for a
/// missing or mistyped x/y/z, a field outside point_step, row_step < width * point_step, a data
/// size other than row_step * height, a non-finite intensity or time, a ring outside 0..65535.
PointCloud from_point_cloud2(const sensor_msgs::PointCloud2& msg, const std::filesystem::path& file,
                             const std::string& where);
/// The same, with `where` alone naming the message in errors (e.g. "scan.bag: /points #3").
PointCloud from_point_cloud2(const sensor_msgs::PointCloud2& msg, const std::string& where);

/// "float32", "uint16", ... for a sensor_msgs/PointField datatype; "unknown type N" otherwise.
std::string point_field_type_name(std::uint8_t datatype);

/// Encodes a cloud in a driver layout, little-endian, header.stamp = cloud.stamp_s. Channels the
/// cloud lacks are left out of `fields` (the decoder then gives empty channels back). Organised
/// clouds (height > 1, width * height = size) keep their shape. Throws std::invalid_argument for
/// inconsistent channels, a negative or non-finite stamp, and for the Ouster layout a time_s
/// outside [0, 4.29 s) (t is unsigned ns).
sensor_msgs::PointCloud2 to_point_cloud2(const PointCloud& cloud, PointCloud2Layout layout,
                                         const std::string& frame_id);

}  // namespace arbor::ros
