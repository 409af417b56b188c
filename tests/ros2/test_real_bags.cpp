// The real ROS 2 bags of ../shared/data/rosbag2 (as `ros2 bag record` wrote them, from rosbag2's
// own test resources): both storages, MCAP's zstd chunks, the topic listing, and CDR strings,
// primitives and arrays decoded field by field.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "arbor/ros2/bag2.hpp"
#include "arbor/ros2/cdr.hpp"
#include "test_support.hpp"

namespace arbor::ros2 {
namespace {

namespace fs = std::filesystem;

fs::path bag_dir(const std::string& storage, const std::string& name) {
  return test::data_dir() / "rosbag2" / storage / name;
}

const Bag2Topic* find_topic(const std::vector<Bag2Topic>& topics, const std::string& name) {
  for (const Bag2Topic& t : topics) {
    if (t.name == name) return &t;
  }
  return nullptr;
}

std::vector<std::vector<std::uint8_t>> all_messages(const Bag2& bag, const std::string& topic) {
  std::vector<std::vector<std::uint8_t>> out;
  for (const Bag2MessageRef& m : bag.messages(topic)) out.push_back(bag.read(m));
  return out;
}

TEST(Bag2RealFiles, TalkerTopicsTypesAndCountsInBothStorages) {
  for (const char* storage : {"mcap", "sqlite3"}) {
    const Bag2 bag(bag_dir(storage, "talker"));
    EXPECT_EQ(bag.storage(), storage);
    EXPECT_EQ(bag.compression(), std::string(storage) == "mcap" ? "zstd chunks" : "none") << storage;
    EXPECT_EQ(bag.message_count(), 20u) << storage;
    const auto topics = bag.topics();
    const Bag2Topic* chatter = find_topic(topics, "/topic");
    const Bag2Topic* rosout = find_topic(topics, "/rosout");
    ASSERT_NE(chatter, nullptr) << storage;
    ASSERT_NE(rosout, nullptr) << storage;
    EXPECT_EQ(chatter->type, "std_msgs/msg/String");
    EXPECT_EQ(chatter->messages, 10u);
    EXPECT_EQ(chatter->serialization_format, "cdr");
    EXPECT_EQ(rosout->type, "rcl_interfaces/msg/Log");
    EXPECT_EQ(rosout->messages, 10u);
    EXPECT_NEAR(bag.end_s() - bag.start_s(), 4.531096768, 1e-6) << storage;  // metadata.yaml's duration
  }
}

TEST(Bag2RealFiles, TalkerStringsDecodeInOrderAndBothStoragesHoldTheSameBytes) {
  const Bag2 mcap(bag_dir("mcap", "talker"));
  const Bag2 db3(bag_dir("sqlite3", "talker"));
  const auto from_mcap = all_messages(mcap, "/topic");
  ASSERT_EQ(from_mcap.size(), 10u);
  EXPECT_EQ(from_mcap, all_messages(db3, "/topic"));
  EXPECT_EQ(all_messages(mcap, "/rosout"), all_messages(db3, "/rosout"));
  for (std::size_t i = 0; i < from_mcap.size(); ++i) {
    CdrReader r(from_mcap[i].data(), from_mcap[i].size(), "talker", "/topic");
    EXPECT_TRUE(r.little_endian());
    EXPECT_EQ(r.read_string(), "Hello, world! " + std::to_string(i));
    EXPECT_EQ(r.remaining(), 0u);
  }
}

TEST(Bag2RealFiles, RosoutLogsDecodeWithTheirAlignment) {
  const Bag2 bag(bag_dir("mcap", "talker"));
  const auto logs = all_messages(bag, "/rosout");
  ASSERT_EQ(logs.size(), 10u);
  for (std::size_t i = 0; i < logs.size(); ++i) {
    // rcl_interfaces/msg/Log: stamp {int32, uint32}, uint8 level, string name, msg, file, function,
    // uint32 line. The strings after the level byte start at the next multiple of 4.
    CdrReader r(logs[i].data(), logs[i].size(), "talker", "/rosout");
    const auto sec = r.read<std::int32_t>();
    const auto nsec = r.read<std::uint32_t>();
    EXPECT_EQ(sec, 1585866235 + static_cast<std::int32_t>(i) / 2) << i;
    EXPECT_LT(nsec, 1000000000u);
    EXPECT_EQ(r.read<std::uint8_t>(), 20u);  // INFO
    EXPECT_EQ(r.read_string(), "minimal_publisher");
    EXPECT_EQ(r.read_string(), "Publishing: 'Hello, world! " + std::to_string(i) + "'");
    EXPECT_FALSE(r.read_string().empty());   // the source file
    EXPECT_FALSE(r.read_string().empty());   // the function
    EXPECT_GT(r.read<std::uint32_t>(), 0u);  // the line
    EXPECT_EQ(r.remaining(), 0u);
  }
}

// test_msgs/msg/BasicTypes: bool, byte, char, float32, float64, int8, uint8, int16, uint16, int32,
// uint32, int64, uint64, each aligned to its size.
struct Basic {
  bool b = false;
  std::uint8_t byte = 0, chr = 0;
  float f32 = 0;
  double f64 = 0;
  std::int8_t i8 = 0;
  std::uint8_t u8 = 0;
  std::int16_t i16 = 0;
  std::uint16_t u16 = 0;
  std::int32_t i32 = 0;
  std::uint32_t u32 = 0;
  std::int64_t i64 = 0;
  std::uint64_t u64 = 0;
};

Basic read_basic(CdrReader& r) {
  Basic v;
  v.b = r.read_bool();
  v.byte = r.read<std::uint8_t>();
  v.chr = r.read<std::uint8_t>();
  v.f32 = r.read<float>();
  v.f64 = r.read<double>();
  v.i8 = r.read<std::int8_t>();
  v.u8 = r.read<std::uint8_t>();
  v.i16 = r.read<std::int16_t>();
  v.u16 = r.read<std::uint16_t>();
  v.i32 = r.read<std::int32_t>();
  v.u32 = r.read<std::uint32_t>();
  v.i64 = r.read<std::int64_t>();
  v.u64 = r.read<std::uint64_t>();
  return v;
}

template <class T>
std::vector<T> read_array(CdrReader& r, int n) {
  std::vector<T> out;
  for (int i = 0; i < n; ++i) out.push_back(r.read<T>());
  return out;
}

TEST(Bag2RealFiles, CdrTestBasicTypesAndArraysDecodeToTheirDeclaredDefaults) {
  for (const char* storage : {"mcap", "sqlite3"}) {
    const Bag2 bag(bag_dir(storage, "cdr_test"));
    EXPECT_EQ(bag.compression(), "none") << storage;
    const auto basics = all_messages(bag, "/test_topic");
    const auto arrays = all_messages(bag, "/array_topic");
    ASSERT_EQ(basics.size(), 3u) << storage;
    ASSERT_EQ(arrays.size(), 4u) << storage;
    for (const auto& bytes : basics) {
      CdrReader r(bytes.data(), bytes.size(), storage, "/test_topic");
      read_basic(r);
      EXPECT_EQ(r.remaining(), 0u) << storage;  // 13 fields with their padding: the whole message
    }
    for (const auto& bytes : arrays) {
      CdrReader r(bytes.data(), bytes.size(), storage, "/array_topic");
      for (int i = 0; i < 3; ++i) r.read_bool();
      read_array<std::uint8_t>(r, 3);  // byte
      read_array<std::uint8_t>(r, 3);  // char
      read_array<float>(r, 3);
      read_array<double>(r, 3);
      read_array<std::int8_t>(r, 3);
      read_array<std::uint8_t>(r, 3);
      read_array<std::int16_t>(r, 3);
      read_array<std::uint16_t>(r, 3);
      read_array<std::int32_t>(r, 3);
      read_array<std::uint32_t>(r, 3);
      read_array<std::int64_t>(r, 3);
      read_array<std::uint64_t>(r, 3);
      for (int i = 0; i < 3; ++i) r.read_string();
      for (int i = 0; i < 3; ++i) read_basic(r);
      for (int i = 0; i < 3; ++i) r.read<std::uint8_t>();  // Constants: only its placeholder byte
      for (int i = 0; i < 3; ++i) {                        // Defaults, as declared in the schema
        const Basic d = read_basic(r);
        EXPECT_TRUE(d.b);
        EXPECT_EQ(d.byte, 50);
        EXPECT_EQ(d.chr, 100);
        EXPECT_EQ(d.f32, 1.125f);
        EXPECT_EQ(d.f64, 1.125);
        EXPECT_EQ(d.i8, -50);
        EXPECT_EQ(d.u8, 200);
        EXPECT_EQ(d.i16, -1000);
        EXPECT_EQ(d.u16, 2000);
        EXPECT_EQ(d.i32, -30000);
        EXPECT_EQ(d.u32, 60000u);
        EXPECT_EQ(d.i64, -40000000);
        EXPECT_EQ(d.u64, 50000000u);
      }
      // The *_default arrays, with the values the definition gives them.
      std::vector<bool> flags;
      for (int i = 0; i < 3; ++i) flags.push_back(r.read_bool());
      EXPECT_EQ(flags, (std::vector<bool>{false, true, false}));
      EXPECT_EQ(read_array<std::uint8_t>(r, 3), (std::vector<std::uint8_t>{0, 1, 255}));
      EXPECT_EQ(read_array<std::uint8_t>(r, 3), (std::vector<std::uint8_t>{0, 1, 127}));
      EXPECT_EQ(read_array<float>(r, 3), (std::vector<float>{1.125f, 0.0f, -1.125f}));
      EXPECT_EQ(read_array<double>(r, 3), (std::vector<double>{3.1415, 0.0, -3.1415}));
      EXPECT_EQ(read_array<std::int8_t>(r, 3), (std::vector<std::int8_t>{0, 127, -128}));
      EXPECT_EQ(read_array<std::uint8_t>(r, 3), (std::vector<std::uint8_t>{0, 1, 255}));
      EXPECT_EQ(read_array<std::int16_t>(r, 3), (std::vector<std::int16_t>{0, 32767, -32768}));
      EXPECT_EQ(read_array<std::uint16_t>(r, 3), (std::vector<std::uint16_t>{0, 1, 65535}));
      EXPECT_EQ(read_array<std::int32_t>(r, 3), (std::vector<std::int32_t>{0, 2147483647, -2147483647 - 1}));
      EXPECT_EQ(read_array<std::uint32_t>(r, 3), (std::vector<std::uint32_t>{0, 1, 4294967295u}));
      EXPECT_EQ(read_array<std::int64_t>(r, 3),
                (std::vector<std::int64_t>{0, 9223372036854775807LL, -9223372036854775807LL - 1}));
      EXPECT_EQ(read_array<std::uint64_t>(r, 3), (std::vector<std::uint64_t>{0, 1, 18446744073709551615ULL}));
      EXPECT_EQ(r.read_string(), "");
      EXPECT_EQ(r.read_string(), "max value");
      EXPECT_EQ(r.read_string(), "min value");
      r.read<std::int32_t>();  // alignment_check
      EXPECT_EQ(r.remaining(), 0u) << storage;
    }
  }
}

TEST(Bag2RealFiles, AFileAloneOpensWithoutItsMetadata) {
  const Bag2 mcap(bag_dir("mcap", "talker") / "talker.mcap");
  const Bag2 db3(bag_dir("sqlite3", "talker") / "talker.db3");
  EXPECT_EQ(mcap.message_count(), 20u);
  EXPECT_EQ(db3.message_count(), 20u);
  EXPECT_EQ(all_messages(mcap, "/topic"), all_messages(db3, "/topic"));
}

}  // namespace
}  // namespace arbor::ros2
