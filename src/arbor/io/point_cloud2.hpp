#pragma once
// sensor_msgs/PointCloud2 as ROS 1 and ROS 2 both define it, without either installed: the message
// (header stamp, frame, shape, fields, data) and its conversion to and from arbor::PointCloud. The
// ROS 1 bag reader and the ROS 2 bag reader (CDR) both decode through here, so they take the same
// field layouts. The decoder reads any layout the common drivers publish (Ouster, Velodyne,
// Luminar, Hesai-style `timestamp`), in either byte order, organised or not; the encoder writes the
// Ouster or Velodyne driver layout.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "arbor/core/point_cloud.hpp"

namespace arbor::io {

/// sensor_msgs/PointField's datatype constants.
enum PointFieldType : std::uint8_t {
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8,
};

struct PointField {
  std::string name;
  std::uint32_t offset = 0;   ///< bytes from the start of a point
  std::uint8_t datatype = 0;  ///< a PointFieldType
  std::uint32_t count = 1;    ///< elements
};

/// The fields of a PointCloud2 message but its data, which a view points at (a ROS 1 message, a
/// CDR buffer or a PointCloud2Message keep it).
struct PointCloud2View {
  std::int64_t stamp_sec = 0;    ///< header.stamp: ROS 1 uint32 secs, ROS 2 int32 sec
  std::uint32_t stamp_nsec = 0;  ///< header.stamp nanoseconds, < 1e9
  std::uint32_t height = 0, width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;
  const std::uint8_t* data = nullptr;
  std::size_t data_size = 0;
  bool is_dense = false;

  double stamp_s() const { return static_cast<double>(stamp_sec) + static_cast<double>(stamp_nsec) * 1e-9; }
};

/// A whole message with its data, as the encoder writes it.
struct PointCloud2Message {
  std::int64_t stamp_sec = 0;
  std::uint32_t stamp_nsec = 0;
  std::string frame_id;
  std::uint32_t height = 0, width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = false;

  PointCloud2View view() const;
};

/// The driver layouts encode_point_cloud2 writes (offsets as the drivers publish them).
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
PointCloud decode_point_cloud2(const PointCloud2View& msg, const std::filesystem::path& file,
                               const std::string& where);

/// "float32", "uint16", ... for a datatype; "unknown type N" otherwise.
std::string point_field_type_name(std::uint8_t datatype);

/// Encodes a cloud in a driver layout, in the host's byte order, header.stamp = cloud.stamp_s.
/// Channels the cloud lacks are left out of `fields` (the decoder then gives empty channels back).
/// Organised clouds (height > 1, width * height = size) keep their shape. Throws
/// std::invalid_argument for inconsistent channels, a negative or non-finite stamp or one beyond
/// 2^32 s, and for the Ouster layout a time_s outside [0, 4.29 s) (t is unsigned ns).
PointCloud2Message encode_point_cloud2(const PointCloud& cloud, PointCloud2Layout layout,
                                       const std::string& frame_id);

}  // namespace arbor::io
