#include "arbor/ros2/point_cloud2_cdr.hpp"

#include <limits>
#include <stdexcept>

#include "arbor/ros2/cdr.hpp"

namespace arbor::ros2 {
namespace {

// builtin_interfaces/Time, as the header holds it.
void read_stamp(CdrReader& r, io::PointCloud2View& v) {
  v.stamp_sec = r.read<std::int32_t>();
  v.stamp_nsec = r.read<std::uint32_t>();
  if (v.stamp_nsec >= 1000000000u)
    r.fail("header.stamp.nanosec " + std::to_string(v.stamp_nsec) + " is not below 1e9");
}

}  // namespace

io::PointCloud2View parse_point_cloud2(const std::uint8_t* bytes, std::size_t size,
                                       const std::filesystem::path& file, const std::string& where,
                                       std::string* frame_id) {
  CdrReader r(bytes, size, file, where);
  io::PointCloud2View v;
  read_stamp(r, v);
  std::string frame = r.read_string();
  if (frame_id != nullptr) *frame_id = std::move(frame);
  v.height = r.read<std::uint32_t>();
  v.width = r.read<std::uint32_t>();
  // A field is at least a 4-byte name length, an offset, a datatype and a count: 13 bytes.
  const std::uint32_t n_fields = r.read_length(13);
  v.fields.reserve(n_fields);
  for (std::uint32_t i = 0; i < n_fields; ++i) {
    io::PointField f;
    f.name = r.read_string();
    f.offset = r.read<std::uint32_t>();
    f.datatype = r.read<std::uint8_t>();
    f.count = r.read<std::uint32_t>();
    v.fields.push_back(std::move(f));
  }
  v.is_bigendian = r.read_bool();
  v.point_step = r.read<std::uint32_t>();
  v.row_step = r.read<std::uint32_t>();
  const std::uint32_t n_data = r.read_length(1);
  v.data = r.read_bytes(n_data);
  v.data_size = n_data;
  v.is_dense = r.remaining() > 0 ? r.read_bool() : false;  // the last byte: tolerate writers that cut it
  return v;
}

double point_cloud2_stamp_s(const std::uint8_t* bytes, std::size_t size, const std::filesystem::path& file,
                            const std::string& where) {
  CdrReader r(bytes, size, file, where);
  io::PointCloud2View v;
  read_stamp(r, v);
  return v.stamp_s();
}

PointCloud read_point_cloud2(const std::uint8_t* bytes, std::size_t size, const std::filesystem::path& file,
                             const std::string& where) {
  return io::decode_point_cloud2(parse_point_cloud2(bytes, size, file, where), file, where);
}

std::vector<std::uint8_t> write_point_cloud2(const io::PointCloud2Message& msg, bool little_endian) {
  if (msg.stamp_sec < std::numeric_limits<std::int32_t>::min() ||
      msg.stamp_sec > std::numeric_limits<std::int32_t>::max()) {
    throw std::invalid_argument("write_point_cloud2: stamp beyond int32 seconds");
  }
  CdrWriter w(little_endian);
  w.write<std::int32_t>(static_cast<std::int32_t>(msg.stamp_sec));
  w.write<std::uint32_t>(msg.stamp_nsec);
  w.write_string(msg.frame_id);
  w.write<std::uint32_t>(msg.height);
  w.write<std::uint32_t>(msg.width);
  w.write_length(msg.fields.size());
  for (const io::PointField& f : msg.fields) {
    w.write_string(f.name);
    w.write<std::uint32_t>(f.offset);
    w.write<std::uint8_t>(f.datatype);
    w.write<std::uint32_t>(f.count);
  }
  w.write_bool(msg.is_bigendian);
  w.write<std::uint32_t>(msg.point_step);
  w.write<std::uint32_t>(msg.row_step);
  w.write_length(msg.data.size());
  w.write_bytes(msg.data.data(), msg.data.size());
  w.write_bool(msg.is_dense);
  return w.take();
}

}  // namespace arbor::ros2
