// PointCloud2 decoding of the driver layouts (Ouster, Velodyne, Luminar, float64, big-endian,
// organised with NaNs), the encoder's round trip, and every malformed message as a FormatError.
#include "arbor/ros/point_cloud2.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "arbor/io/error.hpp"
#include "walled_scans.hpp"

namespace arbor::ros {
namespace {

using sensor_msgs::PointField;

// A message built field by field, values written little-endian at (point, field offset).
struct MessageBuilder {
  sensor_msgs::PointCloud2 msg;

  MessageBuilder(std::uint32_t width, std::uint32_t height, std::uint32_t point_step) {
    msg.width = width;
    msg.height = height;
    msg.point_step = point_step;
    msg.row_step = width * point_step;
    msg.data.assign(std::size_t{msg.row_step} * height, 0);
  }
  MessageBuilder& field(const std::string& name, std::uint8_t type, std::uint32_t offset) {
    PointField f;
    f.name = name;
    f.datatype = type;
    f.offset = offset;
    f.count = 1;
    msg.fields.push_back(f);
    return *this;
  }
  template <class T>
  void set(std::size_t point, std::uint32_t offset, T value) {
    std::memcpy(msg.data.data() + point * msg.point_step + offset, &value, sizeof(T));
  }
};

void expect_same_cloud(const PointCloud& a, const PointCloud& b, float time_tolerance_s) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.ring, b.ring);
  ASSERT_EQ(a.time_s.size(), b.time_s.size());
  float worst_time = 0.0f;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.points[i], b.points[i]) << i;
    worst_time = std::max(worst_time, std::abs(a.time_s[i] - b.time_s[i]));
  }
  EXPECT_LE(worst_time, time_tolerance_s);
  EXPECT_NEAR(a.stamp_s, b.stamp_s, 1e-6);
}

void expect_format_error(const sensor_msgs::PointCloud2& msg, const std::string& expected) {
  try {
    from_point_cloud2(msg, "scan.bag", "/points message 3");
    ADD_FAILURE() << "no error, expected one mentioning " << expected;
  } catch (const io::FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(expected), std::string::npos) << what;
    EXPECT_NE(what.find("scan.bag: /points message 3"), std::string::npos) << what;
  }
}

TEST(PointCloud2, SimulatedScanRoundTripsThroughBothDriverLayouts) {
  PointCloud scan = test::simulated_scans(1, 1234.5).front();
  ASSERT_GT(scan.size(), 10000u);
  ASSERT_TRUE(scan.has_intensity() && scan.has_ring() && scan.has_time());
  const auto ouster = to_point_cloud2(scan, PointCloud2Layout::Ouster, "os_sensor");
  EXPECT_EQ(ouster.point_step, 48u);
  EXPECT_EQ(ouster.header.frame_id, "os_sensor");
  EXPECT_EQ(ouster.header.stamp.sec, 1234u);
  const auto t =
      std::find_if(ouster.fields.begin(), ouster.fields.end(), [](const auto& f) { return f.name == "t"; });
  ASSERT_NE(t, ouster.fields.end());
  EXPECT_EQ(t->datatype, PointField::UINT32);
  // t is whole nanoseconds: half a nanosecond, plus float rounding of times up to 0.1 s.
  expect_same_cloud(from_point_cloud2(ouster, "ouster"), scan, 2e-8f);

  const auto velodyne = to_point_cloud2(scan, PointCloud2Layout::Velodyne, "velodyne");
  EXPECT_EQ(velodyne.point_step, 22u);
  expect_same_cloud(from_point_cloud2(velodyne, "velodyne"), scan, 0.0f);
}

TEST(PointCloud2, AbsentChannelsStayAbsent) {
  PointCloud scan;
  scan.points = {{1, 2, 3}, {4, 5, 6}};
  scan.stamp_s = 3.0;
  for (const auto layout : {PointCloud2Layout::Ouster, PointCloud2Layout::Velodyne}) {
    const PointCloud back = from_point_cloud2(to_point_cloud2(scan, layout, "l"), "m");
    EXPECT_EQ(back.points, scan.points);
    EXPECT_FALSE(back.has_intensity() || back.has_ring() || back.has_time());
  }
}

TEST(PointCloud2, Float64XyzSmallIntegerChannelsAndAbsoluteTimestamps) {
  MessageBuilder b(3, 1, 40);
  b.field("x", PointField::FLOAT64, 0).field("y", PointField::FLOAT64, 8).field("z", PointField::FLOAT64, 16);
  b.field("intensity", PointField::UINT8, 24).field("ring", PointField::UINT8, 25);
  b.field("timestamp", PointField::FLOAT64, 32);
  b.msg.header.stamp = ::ros::Time(1600000000, 500000000);
  for (std::size_t i = 0; i < 3; ++i) {
    b.set<double>(i, 0, 10.25 + static_cast<double>(i));
    b.set<double>(i, 8, -2.5);
    b.set<double>(i, 16, 0.125 * static_cast<double>(i));
    b.set<std::uint8_t>(i, 24, static_cast<std::uint8_t>(200 + i));
    b.set<std::uint8_t>(i, 25, static_cast<std::uint8_t>(i * 7));
    b.set<double>(i, 32, 1600000000.5 + 0.01 * static_cast<double>(i));
  }
  const PointCloud c = from_point_cloud2(b.msg, "float64");
  ASSERT_EQ(c.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(c.points[i],
              Eigen::Vector3f(10.25f + static_cast<float>(i), -2.5f, 0.125f * static_cast<float>(i)));
    EXPECT_EQ(c.intensity[i], static_cast<float>(200 + i));
    EXPECT_EQ(c.ring[i], i * 7);
    EXPECT_NEAR(c.time_s[i], 0.01 * static_cast<double>(i), 1e-6);  // relative to the stamp
  }
  EXPECT_NEAR(c.stamp_s, 1600000000.5, 1e-6);
}

TEST(PointCloud2, LuminarSecondsAndNanosecondsBecomeTimesRelativeToTheStamp) {
  MessageBuilder b(3, 1, 32);
  b.field("x", PointField::FLOAT32, 0).field("y", PointField::FLOAT32, 4).field("z", PointField::FLOAT32, 8);
  b.field("time_sec", PointField::UINT32, 20).field("time_nsec", PointField::UINT32, 24);
  b.field("laser_id", PointField::UINT16, 28);
  b.msg.header.stamp = ::ros::Time(1583971570, 900000000);
  const std::uint32_t sec[] = {1583971570, 1583971570, 1583971571};
  const std::uint32_t nsec[] = {800000000, 950000000, 10000000};
  for (std::size_t i = 0; i < 3; ++i) {
    b.set<float>(i, 0, 1.0f);
    b.set<std::uint32_t>(i, 20, sec[i]);
    b.set<std::uint32_t>(i, 24, nsec[i]);
    b.set<std::uint16_t>(i, 28, static_cast<std::uint16_t>(i + 1));
  }
  const PointCloud c = from_point_cloud2(b.msg, "luminar");
  ASSERT_EQ(c.time_s.size(), 3u);
  EXPECT_NEAR(c.time_s[0], -0.1, 1e-7);
  EXPECT_NEAR(c.time_s[1], 0.05, 1e-7);
  EXPECT_NEAR(c.time_s[2], 0.11, 1e-7);
  EXPECT_EQ(c.ring, (std::vector<std::uint16_t>{1, 2, 3}));  // laser_id serves as ring
  EXPECT_FALSE(c.has_intensity());
}

TEST(PointCloud2, OrganisedCloudDropsNoReturnPointsAndKeepsItsShapeOnlyWithoutThem) {
  PointCloud grid;
  grid.width = 4;
  grid.height = 3;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) {
      grid.points.emplace_back(static_cast<float>(c), static_cast<float>(r), 1.0f);
      grid.ring.push_back(static_cast<std::uint16_t>(r));
      grid.time_s.push_back(0.01f * static_cast<float>(c));
    }
  const PointCloud full = from_point_cloud2(to_point_cloud2(grid, PointCloud2Layout::Ouster, "l"), "full");
  EXPECT_TRUE(full.is_organised());
  EXPECT_EQ(full.width, 4u);
  EXPECT_EQ(full.height, 3u);

  const float nan = std::numeric_limits<float>::quiet_NaN();
  grid.points[1].x() = nan;
  grid.points[6] = Eigen::Vector3f::Constant(nan);
  grid.points[11].z() = std::numeric_limits<float>::infinity();
  const auto msg = to_point_cloud2(grid, PointCloud2Layout::Ouster, "l");
  EXPECT_EQ(msg.height, 3u);
  EXPECT_FALSE(msg.is_dense);
  const PointCloud holes = from_point_cloud2(msg, "holes");
  ASSERT_EQ(holes.size(), 9u);
  EXPECT_FALSE(holes.is_organised());
  EXPECT_EQ(holes.width, 9u);
  for (const auto& p : holes.points) EXPECT_TRUE(p.allFinite());
  EXPECT_EQ(holes.ring.size(), 9u);
  EXPECT_EQ(holes.points[1], Eigen::Vector3f(2, 0, 1));  // point 1 was dropped
}

TEST(PointCloud2, BigEndianMessageDecodesLikeTheLittleEndianOne) {
  const PointCloud scan = test::simulated_scans(1).front();
  sensor_msgs::PointCloud2 msg = to_point_cloud2(scan, PointCloud2Layout::Velodyne, "l");
  ASSERT_FALSE(msg.is_bigendian);
  for (std::size_t i = 0; i < std::size_t{msg.width} * msg.height; ++i) {
    for (const auto& f : msg.fields) {
      const std::size_t size = f.datatype == PointField::UINT16 ? 2 : 4;
      std::uint8_t* p = msg.data.data() + i * msg.point_step + f.offset;
      std::reverse(p, p + size);
    }
  }
  msg.is_bigendian = true;
  expect_same_cloud(from_point_cloud2(msg, "big"), scan, 0.0f);
}

TEST(PointCloud2, MalformedMessagesAreFormatErrorsNamingTheMessage) {
  const PointCloud scan = test::simulated_scans(1).front();
  const auto good = to_point_cloud2(scan, PointCloud2Layout::Ouster, "l");

  auto missing_x = good;
  missing_x.fields.erase(missing_x.fields.begin());
  expect_format_error(missing_x, "no field x");

  auto int_y = good;
  int_y.fields[1].datatype = PointField::UINT16;
  expect_format_error(int_y, "field y is uint16");

  auto bad_type = good;
  bad_type.fields[2].datatype = 9;
  expect_format_error(bad_type, "field z has unknown type 9");

  auto short_data = good;
  short_data.data.resize(short_data.data.size() - 48);
  expect_format_error(short_data, "expected row_step");

  auto long_data = good;
  long_data.data.push_back(0);
  expect_format_error(long_data, "bytes, expected");

  auto narrow_rows = good;
  narrow_rows.row_step = narrow_rows.point_step * narrow_rows.width - 1;
  expect_format_error(narrow_rows, "row_step");

  auto outside = good;
  outside.fields.back().offset = 47;  // ring (uint16) would end at byte 49 of a 48-byte point
  expect_format_error(outside, "ends beyond point_step");

  auto float_ring = good;
  for (auto& f : float_ring.fields)
    if (f.name == "ring") f.datatype = PointField::FLOAT32;
  expect_format_error(float_ring, "field ring is float32");

  auto nan_intensity = good;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan_intensity.data.data() + 16, &nan, 4);
  expect_format_error(nan_intensity, "point 0: intensity");
}

TEST(PointCloud2, EncoderRefusesWhatItCannotWrite) {
  PointCloud scan = test::simulated_scans(1).front();
  scan.time_s[3] = -0.01f;  // Ouster's t is unsigned
  EXPECT_THROW(to_point_cloud2(scan, PointCloud2Layout::Ouster, "l"), std::invalid_argument);
  EXPECT_NO_THROW(to_point_cloud2(scan, PointCloud2Layout::Velodyne, "l"));
  scan.stamp_s = -1.0;
  EXPECT_THROW(to_point_cloud2(scan, PointCloud2Layout::Velodyne, "l"), std::invalid_argument);
  scan.stamp_s = 1.0;
  scan.ring.pop_back();
  EXPECT_THROW(to_point_cloud2(scan, PointCloud2Layout::Velodyne, "l"), std::invalid_argument);
}

}  // namespace
}  // namespace arbor::ros
