// The serialised layout of a sensor_msgs/PointCloud2, checked before roscpp deserialises it:
// roscpp resizes each array to the length prefix it reads (PointField[] and uint8[] data) before it
// checks that the bytes are there, so one corrupt prefix allocates up to 4 G elements.
#include <cstdint>
#include <string>
#include <vector>

#include <ros/serialization.h>

#include "arbor/io/error.hpp"
#include "arbor/ros/bag_open.hpp"

namespace arbor::ros::detail {
namespace {

class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  // Skips `n` bytes; false when fewer are left.
  bool skip(std::size_t n) {
    if (n > size_ - pos_) return false;
    pos_ += n;
    return true;
  }
  bool u32(std::uint32_t& v) {
    if (size_ - pos_ < 4) return false;
    v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | data_[pos_ + static_cast<std::size_t>(i)];
    pos_ += 4;
    return true;
  }
  // A length-prefixed run of `element_bytes`-sized elements (a string or uint8[] when 1).
  bool array(std::size_t element_bytes) {
    std::uint32_t n = 0;
    return u32(n) && std::size_t{n} <= (size_ - pos_) / element_bytes && skip(std::size_t{n} * element_bytes);
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

std::string check_layout(const std::uint8_t* data, std::size_t size) {
  Cursor c(data, size);
  // header: seq, stamp (sec, nsec), frame_id; then height, width
  if (!c.skip(12) || !c.array(1) || !c.skip(8)) return "header or size cut short";
  std::uint32_t fields = 0;
  // Each PointField takes at least 13 bytes: name length, offset, datatype, count.
  if (!c.u32(fields) || fields > size / 13) return "field count larger than the message";
  for (std::uint32_t f = 0; f < fields; ++f) {
    if (!c.array(1) || !c.skip(9)) return "field " + std::to_string(f) + " cut short";
  }
  // is_bigendian, point_step, row_step, data[], is_dense
  if (!c.skip(9) || !c.array(1) || !c.skip(1)) return "data array longer than the message";
  return "";
}

}  // namespace

void check_point_cloud2_message(const rosbag::MessageInstance& m, const std::filesystem::path& file,
                                const std::string& where) {
  if (m.getDataType() != "sensor_msgs/PointCloud2") return;  // instantiate refuses it by md5
  std::vector<std::uint8_t> bytes(m.size());
  ::ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(out);
  const std::string problem = check_layout(bytes.data(), bytes.size());
  if (!problem.empty()) throw io::FormatError(file, where, "corrupt PointCloud2 message: " + problem);
}

}  // namespace arbor::ros::detail
