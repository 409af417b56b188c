#include "arbor/ros/point_cloud2.hpp"

#include <utility>

namespace arbor::ros {
namespace {

io::PointCloud2View view_of(const sensor_msgs::PointCloud2& msg) {
  io::PointCloud2View v;
  v.stamp_sec = msg.header.stamp.sec;
  v.stamp_nsec = msg.header.stamp.nsec;
  v.height = msg.height;
  v.width = msg.width;
  v.fields.reserve(msg.fields.size());
  for (const sensor_msgs::PointField& f : msg.fields)
    v.fields.push_back({f.name, f.offset, f.datatype, f.count});
  v.is_bigendian = msg.is_bigendian != 0;
  v.point_step = msg.point_step;
  v.row_step = msg.row_step;
  v.data = msg.data.data();
  v.data_size = msg.data.size();
  v.is_dense = msg.is_dense != 0;
  return v;
}

}  // namespace

PointCloud from_point_cloud2(const sensor_msgs::PointCloud2& msg, const std::filesystem::path& file,
                             const std::string& where) {
  return io::decode_point_cloud2(view_of(msg), file, where);
}

PointCloud from_point_cloud2(const sensor_msgs::PointCloud2& msg, const std::string& where) {
  return io::decode_point_cloud2(view_of(msg), where, "");
}

sensor_msgs::PointCloud2 to_point_cloud2(const PointCloud& cloud, PointCloud2Layout layout,
                                         const std::string& frame_id) {
  io::PointCloud2Message m = io::encode_point_cloud2(cloud, layout, frame_id);
  sensor_msgs::PointCloud2 msg;
  msg.header.frame_id = frame_id;
  msg.header.stamp.sec = static_cast<std::uint32_t>(m.stamp_sec);
  msg.header.stamp.nsec = m.stamp_nsec;
  msg.height = m.height;
  msg.width = m.width;
  for (const io::PointField& f : m.fields) {
    sensor_msgs::PointField field;
    field.name = f.name;
    field.offset = f.offset;
    field.datatype = f.datatype;
    field.count = f.count;
    msg.fields.push_back(field);
  }
  msg.is_bigendian = m.is_bigendian;
  msg.point_step = m.point_step;
  msg.row_step = m.row_step;
  msg.data = std::move(m.data);
  msg.is_dense = m.is_dense;
  return msg;
}

}  // namespace arbor::ros
