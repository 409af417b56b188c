#include "arbor/ros2/bag2_writer.hpp"

#include <cmath>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

#include "arbor/io/atomic_file.hpp"
#include "arbor/io/error.hpp"
#include "arbor/ros2/db3.hpp"
#include "arbor/ros2/mcap.hpp"
#include "arbor/ros2/point_cloud2_cdr.hpp"

namespace arbor::ros2 {
namespace fs = std::filesystem;
namespace {

// What a recorder offers for a sensor topic: reliable, volatile, keep-last (rosbag2's YAML form).
constexpr const char* kQos =
    "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 0\n    nsec: 0\n"
    "  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: 1\n  liveliness_lease_duration:\n    sec: 0\n"
    "    nsec: 0\n  avoid_ros_namespace_conventions: false";

std::string yaml_quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace

const std::string& point_cloud2_definition() {
  static const std::string text =
      "std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n"
      "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n"
      "================================================================================\n"
      "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"
      "================================================================================\n"
      "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
      "================================================================================\n"
      "MSG: sensor_msgs/PointField\nuint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\n"
      "uint8 UINT16  = 4\nuint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n"
      "string name\nuint32 offset\nuint8  datatype\nuint32 count\n";
  return text;
}

struct Bag2Writer::Impl {
  fs::path dir, storage_file;
  Bag2WriterConfig config;
  std::unique_ptr<McapWriter> mcap;
  std::unique_ptr<Db3Writer> db3;
  std::uint16_t channel = 0;
  std::int64_t topic_id = 0;
  std::int64_t first_ns = 0, last_ns = -1;
  std::uint64_t count = 0;
  bool closed = false;

  std::string metadata() const {
    const bool mcap_storage = config.storage == Bag2Storage::Mcap;
    const std::int64_t start = count > 0 ? first_ns : 0;
    const std::int64_t duration = count > 0 ? last_ns - first_ns : 0;
    return fmt::format(
        "rosbag2_bagfile_information:\n"
        "  version: 5\n"
        "  storage_identifier: {0}\n"
        "  duration:\n    nanoseconds: {1}\n"
        "  starting_time:\n    nanoseconds_since_epoch: {2}\n"
        "  message_count: {3}\n"
        "  topics_with_message_count:\n"
        "    - topic_metadata:\n"
        "        name: {4}\n        type: {5}\n        serialization_format: cdr\n"
        "        offered_qos_profiles: {6}\n"
        "      message_count: {3}\n"
        "  compression_format: \"\"\n  compression_mode: \"\"\n"
        "  relative_file_paths:\n    - {7}\n"
        "  files:\n    - path: {7}\n      starting_time:\n        nanoseconds_since_epoch: {2}\n"
        "      duration:\n        nanoseconds: {1}\n      message_count: {3}\n",
        mcap_storage ? "mcap" : "sqlite3", duration, start, count, config.topic, kPointCloud2Type,
        yaml_quoted(kQos), storage_file.filename().string());
  }
};

Bag2Writer::Bag2Writer(const fs::path& dir, Bag2WriterConfig config) : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.dir = dir;
  w.config = std::move(config);
  std::error_code ec;
  if (fs::exists(dir / "metadata.yaml", ec))
    throw io::FileError(dir, "", "already holds a ROS 2 bag (metadata.yaml)");
  fs::create_directories(dir, ec);
  if (ec) throw io::FileError(dir, "", "cannot be created: " + ec.message());
  const std::string name =
      dir.filename().empty() ? dir.parent_path().filename().string() : dir.filename().string();
  const bool mcap_storage = w.config.storage == Bag2Storage::Mcap;
  w.storage_file = dir / (name + (mcap_storage ? "_0.mcap" : "_0.db3"));
  if (mcap_storage) {
    McapWriterConfig mc;
    mc.compression = w.config.chunk_compression;
    w.mcap = std::make_unique<McapWriter>(w.storage_file, mc);
    const std::uint16_t schema = w.mcap->add_schema(kPointCloud2Type, "ros2msg", point_cloud2_definition());
    w.channel = w.mcap->add_channel(schema, w.config.topic, "cdr");
  } else {
    w.db3 = std::make_unique<Db3Writer>(w.storage_file);
    w.topic_id = w.db3->add_topic(w.config.topic, kPointCloud2Type, kQos);
  }
}

Bag2Writer::~Bag2Writer() = default;

void Bag2Writer::write(const PointCloud& cloud) {
  Impl& w = *impl_;
  const io::PointCloud2Message msg = io::encode_point_cloud2(cloud, w.config.layout, w.config.frame_id);
  const std::vector<std::uint8_t> bytes = write_point_cloud2(msg, w.config.cdr_little_endian);
  const std::int64_t t = msg.stamp_sec * 1000000000LL + msg.stamp_nsec;
  if (w.count > 0 && t < w.last_ns) throw std::invalid_argument("Bag2Writer: stamps go backwards");
  if (w.count == 0) w.first_ns = t;
  w.last_ns = t;
  ++w.count;
  if (w.mcap) {
    w.mcap->write(w.channel, static_cast<std::uint64_t>(t), static_cast<std::uint64_t>(t), bytes);
  } else {
    w.db3->write(w.topic_id, t, bytes);
  }
}

void Bag2Writer::close() {
  Impl& w = *impl_;
  if (w.closed) return;
  if (w.mcap) w.mcap->close();
  if (w.db3) w.db3->close();
  io::write_file_atomically(w.dir / "metadata.yaml", w.metadata());
  w.closed = true;
}

}  // namespace arbor::ros2
