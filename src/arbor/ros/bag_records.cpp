// A walk over the record layout of a ROS1 bag (format 2.0) before rosbag sees it. rosbag trusts
// the lengths in the file: a corrupt header or data length, or a chunk's uncompressed size, makes
// it allocate that many bytes (gigabytes) before noticing the file is shorter. Every record is
//
//     uint32 header_len | header: fields (uint32 len | name=value) | uint32 data_len | data
//
// and a chunk's records (when uncompressed) follow the same layout inside its data. A connection
// record's data is a header as well; ros::Header::parse reads past it when a field overruns it.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <set>
#include <string>
#include <system_error>
#include <vector>

#include "arbor/io/error.hpp"
#include "arbor/ros/bag_open.hpp"

namespace arbor::ros::detail {
namespace {

namespace fs = std::filesystem;

constexpr std::uint8_t kOpBagHeader = 0x03;
constexpr std::uint8_t kOpChunk = 0x05;
constexpr std::uint8_t kOpChunkInfo = 0x06;
constexpr std::uint8_t kOpConnection = 0x07;
// Far above rosbag's default chunk (768 KiB), far below what would exhaust memory.
constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;

std::uint32_t little_u32(const char* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

std::uint64_t little_u64(const char* p) { return (std::uint64_t{little_u32(p + 4)} << 32) | little_u32(p); }

// Reads lengths and headers only (seeking over data), so a bag of many gigabytes costs little.
class Walker {
 public:
  Walker(const fs::path& file, std::ifstream& in) : file_(file), in_(in) {}

  // Checks every record in [begin, end); chunks only at the top level.
  void walk(std::uint64_t begin, std::uint64_t end, bool top_level) {
    for (std::uint64_t pos = begin; pos < end;) {
      const std::uint64_t record = pos;
      const std::uint32_t header_len = u32(pos, end);
      pos += 4;
      if (header_len > end - pos) fail(record, "record header longer than the rest of the file");
      const std::string header = read(pos, header_len);
      pos += header_len;
      const std::uint32_t data_len = u32(pos, end);
      pos += 4;
      if (data_len > end - pos) fail(record, "record data longer than the rest of the file");
      const std::string op = field(header, record, "op");
      const int code = op.size() == 1 ? static_cast<std::uint8_t>(op[0]) : -1;
      if (code == kOpConnection) {
        (void)field(read(pos, data_len), record, "topic");  // its data is a header too (ros::Header::parse)
      }
      if (top_level) {
        records_.insert(record);
        if (code == kOpChunk) {
          chunks_.insert(record);
          check_chunk(header, record, pos, data_len);
        } else if (code == kOpBagHeader || code == kOpChunkInfo) {
          // rosbag seeks to these without checking that a record starts there.
          const std::string target = field(header, record, code == kOpBagHeader ? "index_pos" : "chunk_pos");
          if (target.size() != 8) fail(record, "record without an 8-byte position field");
          targets_.push_back({record, little_u64(target.data()), code == kOpChunkInfo});
        }
      }
      pos += data_len;
    }
  }

  // Every position a bag header or chunk info names must start a record (a chunk, for chunk infos).
  void check_targets() const {
    for (const Target& t : targets_) {
      const bool ok = t.must_be_chunk ? chunks_.count(t.position) != 0
                                      : t.position == 0 || records_.count(t.position) != 0;
      if (!ok) fail(t.record, "position " + std::to_string(t.position) + " is not the start of a record");
    }
  }

 private:
  struct Target {
    std::uint64_t record;    ///< the record holding the position
    std::uint64_t position;  ///< where it points
    bool must_be_chunk;
  };

  [[noreturn]] void fail(std::uint64_t offset, const std::string& message) const {
    throw io::FormatError(file_, io::at_byte(offset), "corrupt ROS1 bag: " + message);
  }

  std::string read(std::uint64_t offset, std::size_t size) {
    std::string out(size, '\0');
    in_.seekg(static_cast<std::streamoff>(offset));
    in_.read(out.data(), static_cast<std::streamsize>(size));
    if (!in_) throw io::FileError(file_, io::at_byte(offset), "read failed");
    return out;
  }

  std::uint32_t u32(std::uint64_t offset, std::uint64_t end) {
    if (end - offset < 4) fail(offset, "record cut short");
    return little_u32(read(offset, 4).data());
  }

  // The value of field `name` in `header` (of the record at `record`), or empty.
  std::string field(const std::string& header, std::uint64_t record, const std::string& name) const {
    std::string value;
    for (std::size_t pos = 0; pos < header.size();) {
      if (header.size() - pos < 4) fail(record, "record header cut short");
      const std::uint32_t len = little_u32(header.data() + pos);
      pos += 4;
      if (len > header.size() - pos) fail(record, "header field longer than its header");
      if (header.compare(pos, name.size() + 1, name + "=") == 0 && len > name.size()) {
        value = header.substr(pos + name.size() + 1, len - name.size() - 1);
      }
      pos += len;
    }
    return value;
  }

  void check_chunk(const std::string& header, std::uint64_t record, std::uint64_t data,
                   std::uint32_t data_len) {
    const std::string size_field = field(header, record, "size");
    if (size_field.size() != 4) fail(record, "chunk header without a 4-byte size");
    const std::uint32_t size = little_u32(size_field.data());
    if (size > kMaxChunkBytes) fail(record, "chunk claims " + std::to_string(size) + " uncompressed bytes");
    if (field(header, record, "compression") == "none") {
      if (size != data_len) fail(record, "uncompressed chunk size differs from its data length");
      walk(data, data + data_len, false);
    }
  }

  const fs::path& file_;
  std::ifstream& in_;
  std::set<std::uint64_t> records_;  ///< offsets of the top-level records
  std::set<std::uint64_t> chunks_;   ///< offsets of the chunk records
  std::vector<Target> targets_;
};

}  // namespace

void check_bag_records(const fs::path& file) {
  std::error_code ec;
  const std::uint64_t size = fs::file_size(file, ec);
  std::ifstream in(file, std::ios::binary);
  // rosbag takes any first line matching "#ROS%s V%d.%d" as the version line.
  std::string line;
  if (ec || !std::getline(in, line) || line.size() > 1024) return;  // rosbag's own message names the problem
  int major = 0;
  int minor = 0;
  if (std::sscanf(line.c_str(), "#ROS%*s V%d.%d", &major, &minor) != 2 || major != 2 || minor != 0) {
    return;  // not format 2.0: rosbag reads or refuses it itself
  }
  Walker walker(file, in);
  walker.walk(line.size() + 1, size, true);
  walker.check_targets();
}

}  // namespace arbor::ros::detail
