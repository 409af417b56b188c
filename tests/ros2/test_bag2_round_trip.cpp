// Simulated scans written as ROS 2 bags (MCAP with zstd, lz4 or no chunk compression; SQLite; CDR
// in either byte order; both driver layouts) and read back as the same clouds; rosbag2's file and
// message compression; truncated and corrupt bags refused with the file named.
#include <gtest/gtest.h>

#include <fstream>

#include "arbor/io/error.hpp"
#include "arbor/ros2/bag2.hpp"
#include "arbor/ros2/bag2_scans.hpp"
#include "arbor/ros2/bag2_writer.hpp"
#include "arbor/ros2/compression.hpp"
#include "arbor/ros2/db3.hpp"
#include "arbor/ros2/point_cloud2_cdr.hpp"
#include "test_support.hpp"
#include "walled_scans.hpp"

namespace arbor::ros2 {
namespace {

namespace fs = std::filesystem;

const std::vector<PointCloud>& scans() {
  static const std::vector<PointCloud> s = test::simulated_scans(4, 1700000000.0);
  return s;
}

void write_bag(const fs::path& dir, const Bag2WriterConfig& config) {
  Bag2Writer w(dir, config);
  for (const PointCloud& c : scans()) w.write(c);
  w.close();
}

void expect_same_clouds(const Bag2Scans& read, io::PointCloud2Layout layout, const std::string& what) {
  ASSERT_EQ(read.size(), scans().size()) << what;
  for (std::size_t i = 0; i < read.size(); ++i) {
    const PointCloud& in = scans()[i];
    const PointCloud out = read.read(i);
    EXPECT_NEAR(read.stamp_s(i), in.stamp_s, 1e-6) << what;
    EXPECT_NEAR(out.stamp_s, in.stamp_s, 1e-6) << what;
    ASSERT_EQ(out.size(), in.size()) << what;
    EXPECT_EQ(out.points, in.points) << what;
    EXPECT_EQ(out.ring, in.ring) << what;
    EXPECT_EQ(out.intensity, in.intensity) << what;
    ASSERT_EQ(out.time_s.size(), in.time_s.size()) << what;
    // The Ouster layout keeps times as integer ns; the Velodyne one as float seconds.
    const float tol = layout == io::PointCloud2Layout::Ouster ? 1e-9f : 0.0f;
    for (std::size_t k = 0; k < in.size(); k += 97) EXPECT_NEAR(out.time_s[k], in.time_s[k], tol) << what;
  }
}

TEST(Bag2RoundTrip, EveryStorageCompressionByteOrderAndLayoutGivesTheCloudsBack) {
  const fs::path dir = test::scratch_dir("bag2_round_trip");
  struct Case {
    const char* name;
    Bag2Storage storage;
    Codec codec;
    bool little;
    io::PointCloud2Layout layout;
  };
  const Case cases[] = {
      {"mcap_zstd", Bag2Storage::Mcap, Codec::Zstd, true, io::PointCloud2Layout::Ouster},
      {"mcap_lz4", Bag2Storage::Mcap, Codec::Lz4, true, io::PointCloud2Layout::Velodyne},
      {"mcap_plain_be", Bag2Storage::Mcap, Codec::None, false, io::PointCloud2Layout::Ouster},
      {"db3", Bag2Storage::Sqlite3, Codec::None, true, io::PointCloud2Layout::Velodyne},
      {"db3_be", Bag2Storage::Sqlite3, Codec::None, false, io::PointCloud2Layout::Ouster},
  };
  for (const Case& c : cases) {
    Bag2WriterConfig config;
    config.storage = c.storage;
    config.chunk_compression = c.codec;
    config.cdr_little_endian = c.little;
    config.layout = c.layout;
    write_bag(dir / c.name, config);
    EXPECT_TRUE(fs::exists(dir / c.name / "metadata.yaml")) << c.name;
    EXPECT_TRUE(is_bag2(dir / c.name));
    const Bag2Scans read(dir / c.name);
    EXPECT_EQ(read.topic(), "/points");
    expect_same_clouds(read, c.layout, c.name);
    const std::string expected = c.storage == Bag2Storage::Sqlite3 ? "(sqlite3, none)"
                                 : c.codec == Codec::Zstd          ? "(mcap, zstd chunks)"
                                 : c.codec == Codec::Lz4           ? "(mcap, lz4 chunks)"
                                                                   : "(mcap, none)";
    EXPECT_NE(read.describe().find(expected), std::string::npos) << read.describe();
  }
  fs::remove_all(dir);
}

TEST(Bag2RoundTrip, PointCloud2InBigEndianDataDecodesTheSame) {
  // is_bigendian describes the point data, independently of the CDR encapsulation.
  io::PointCloud2Message msg = io::encode_point_cloud2(scans()[0], io::PointCloud2Layout::Velodyne, "lidar");
  io::PointCloud2Message swapped = msg;
  swapped.is_bigendian = !msg.is_bigendian;
  for (std::size_t p = 0; p < msg.width * msg.height; ++p) {
    for (const io::PointField& f : msg.fields) {
      const std::size_t size = f.datatype == io::kUint16 ? 2 : 4;
      std::uint8_t* at = swapped.data.data() + p * msg.point_step + f.offset;
      std::reverse(at, at + size);
    }
  }
  const auto bytes = write_point_cloud2(swapped, false);
  const PointCloud out = read_point_cloud2(bytes.data(), bytes.size(), "swapped", "");
  EXPECT_EQ(out.points, scans()[0].points);
  EXPECT_EQ(out.ring, scans()[0].ring);
  EXPECT_EQ(out.time_s, scans()[0].time_s);
}

// rosbag2's own compression (zstd): whole storage files (FILE) or each message's data (MESSAGE).
void write_metadata(const fs::path& dir, const std::string& file, const std::string& mode) {
  std::ofstream(dir / "metadata.yaml")
      << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
      << "  relative_file_paths:\n    - " << file << "\n"
      << "  compression_format: zstd\n  compression_mode: " << mode << "\n";
}

TEST(Bag2RoundTrip, RosbagFileAndMessageCompressionAreRead) {
  const fs::path dir = test::scratch_dir("bag2_rosbag_compression");
  fs::create_directories(dir / "message");
  {
    Db3Writer w(dir / "message" / "message_0.db3");
    const auto topic = w.add_topic("/points", kPointCloud2Type, "");
    for (const PointCloud& c : scans()) {
      const auto bytes =
          write_point_cloud2(io::encode_point_cloud2(c, io::PointCloud2Layout::Ouster, "lidar"));
      w.write(topic, static_cast<std::int64_t>(c.stamp_s * 1e9),
              compress(Codec::Zstd, bytes.data(), bytes.size()));
    }
    w.close();
  }
  write_metadata(dir / "message", "message_0.db3", "MESSAGE");
  const Bag2Scans message(dir / "message");
  expect_same_clouds(message, io::PointCloud2Layout::Ouster, "message");
  EXPECT_NE(message.describe().find("zstd messages"), std::string::npos) << message.describe();

  Bag2WriterConfig config;
  config.storage = Bag2Storage::Sqlite3;
  write_bag(dir / "plain", config);
  fs::create_directories(dir / "file");
  std::ifstream in(dir / "plain" / "plain_0.db3", std::ios::binary);
  const std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto packed = compress(Codec::Zstd, reinterpret_cast<const std::uint8_t*>(raw.data()), raw.size());
  std::ofstream(dir / "file" / "file_0.db3.zstd", std::ios::binary)
      .write(reinterpret_cast<const char*>(packed.data()), static_cast<std::streamsize>(packed.size()));
  write_metadata(dir / "file", "file_0.db3.zstd", "FILE");
  {
    const Bag2Scans file(dir / "file");
    expect_same_clouds(file, config.layout, "file");
    EXPECT_NE(file.describe().find("zstd files"), std::string::npos) << file.describe();
  }
  fs::remove_all(dir);
}

// A copy of `from` with `n` bytes, or with a byte flipped at `flip`.
fs::path damaged(const fs::path& from, const fs::path& to, std::size_t keep, std::ptrdiff_t flip = -1) {
  std::ifstream in(from, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bytes.resize(std::min(bytes.size(), keep));
  if (flip >= 0)
    bytes[static_cast<std::size_t>(flip)] = static_cast<char>(bytes[static_cast<std::size_t>(flip)] ^ 0x5A);
  std::ofstream(to, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return to;
}

TEST(Bag2RoundTrip, TruncatedOrCorruptBagsAreFormatErrorsNamingTheFile) {
  const fs::path dir = test::scratch_dir("bag2_corrupt");
  write_bag(dir / "good", {});
  const fs::path mcap = dir / "good" / "good_0.mcap";
  const std::size_t size = fs::file_size(mcap);
  for (const std::size_t keep : {std::size_t{0}, std::size_t{5}, std::size_t{100}, size / 2, size - 1}) {
    const fs::path cut = damaged(mcap, dir / ("cut" + std::to_string(keep) + ".mcap"), keep);
    try {
      const Bag2Scans s(cut);
      FAIL() << "a bag cut to " << keep << " bytes opened";
    } catch (const io::IoError& e) {
      EXPECT_NE(std::string(e.what()).find(cut.filename().string()), std::string::npos) << e.what();
    }
  }
  // A flipped byte inside the first chunk's compressed records: its CRC or zstd says so.
  const fs::path flipped = damaged(mcap, dir / "flipped.mcap", size, static_cast<std::ptrdiff_t>(size / 3));
  EXPECT_THROW(Bag2Scans{flipped}, io::FormatError);
  std::ofstream(dir / "junk.db3") << "this is not SQLite\n";
  EXPECT_THROW(Bag2Scans{dir / "junk.db3"}, io::FormatError);
  std::ofstream(dir / "junk.mcap") << "\x89MCAP0\r\n and then nothing";
  EXPECT_THROW(Bag2Scans{dir / "junk.mcap"}, io::FormatError);
  fs::create_directories(dir / "badmeta");
  std::ofstream(dir / "badmeta" / "metadata.yaml") << "rosbag2_bagfile_information:\n  version: [1\n";
  EXPECT_THROW(Bag2Scans{dir / "badmeta"}, io::FormatError);
  fs::remove_all(dir);
}

TEST(Bag2RoundTrip, TopicChoiceNamesTheCloudTopics) {
  const fs::path talker = test::data_dir() / "rosbag2" / "mcap" / "talker";
  try {
    const Bag2Scans s(talker);
    FAIL() << "a bag without clouds opened";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no sensor_msgs/msg/PointCloud2 topic"), std::string::npos)
        << e.what();
  }
  try {
    const Bag2Scans s(talker, "/topic");
    FAIL() << "a String topic opened as clouds";
  } catch (const io::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is std_msgs/msg/String"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace arbor::ros2
