// ROS1 bags: the real Luminar bag, write_bag -> BagScans round trips with lz4 and bz2 chunks, the
// topic choice, and bad bags as typed errors naming the file.
#include "arbor/ros/bag_reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include <rosbag/bag.h>
#include <std_msgs/Header.h>

#include "arbor/io/error.hpp"
#include "arbor/ros/bag_info.hpp"
#include "arbor/ros/bag_writer.hpp"
#include "test_support.hpp"
#include "walled_scans.hpp"

namespace arbor::ros {
namespace {

namespace fs = std::filesystem;

fs::path luminar_bag() { return test::data_dir() / "rosbag" / "luminar_pointcloud2.bag"; }

template <class Error>
void expect_error(const fs::path& file, const std::string& topic, const std::string& expected) {
  try {
    BagScans scans(file, topic);
    ADD_FAILURE() << "no error for " << file << " topic '" << topic << "'";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    EXPECT_NE(what.find(expected), std::string::npos) << what;
  }
}

TEST(BagScans, ReadsEveryCloudOfTheRealLuminarBag) {
  const BagScans scans(luminar_bag());  // its only PointCloud2 topic, without naming it
  EXPECT_EQ(scans.topic(), "/luminar_pointcloud");
  ASSERT_EQ(scans.size(), 5u);
  EXPECT_TRUE(scans.has_times());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const PointCloud c = scans.read(i);
    // The data README says 35,707 points each; that is the first cloud, the others have a few
    // hundred more (36,055 .. 36,457; width x 1, all finite, as rosbag's Python reader shows).
    if (i == 0) {
      EXPECT_EQ(c.size(), 35707u);
    }
    EXPECT_GT(c.size(), 35000u) << i;
    EXPECT_LT(c.size(), 37000u) << i;
    EXPECT_DOUBLE_EQ(c.stamp_s, scans.stamp_s(i));
    if (i > 0) {
      EXPECT_GT(scans.stamp_s(i), scans.stamp_s(i - 1));
    }
    EXPECT_GT(c.stamp_s, 1.5e9);  // real wall-clock stamps
    ASSERT_TRUE(c.has_intensity() && c.has_ring() && c.has_time());
    for (const auto& p : c.points) ASSERT_TRUE(p.allFinite());
    // Per-point times relative to the stamp and within one sweep, not absolute seconds.
    const auto [lo, hi] = std::minmax_element(c.time_s.begin(), c.time_s.end());
    EXPECT_LT(*hi - *lo, 0.2f);
    EXPECT_LT(std::max(std::abs(*lo), std::abs(*hi)), 0.2f);
    EXPECT_GT(*hi - *lo, 0.01f);  // and not all the same
  }
  EXPECT_THROW(scans.stamp_s(5), std::out_of_range);
  EXPECT_THROW(scans.read(5), std::out_of_range);
}

TEST(BagInfo, ListsTopicsTypesCountsAndTheCloudLayout) {
  const BagInfo info = read_bag_info(luminar_bag());
  ASSERT_EQ(info.topics.size(), 3u);
  EXPECT_EQ(info.messages, 15u);
  EXPECT_GT(info.end_s, info.start_s);
  EXPECT_EQ(point_cloud2_topics(info), "/luminar_pointcloud");
  for (const BagTopicInfo& t : info.topics) {
    EXPECT_EQ(t.messages, 5u) << t.topic;
    if (t.topic != "/luminar_pointcloud") {
      EXPECT_TRUE(t.fields.empty());
      continue;
    }
    EXPECT_EQ(t.point_step, 32u);
    EXPECT_EQ(t.width * t.height, 35707u);
    std::string names;
    for (const auto& f : t.fields) names += f.name + " ";
    EXPECT_EQ(names, "x y z intensity time_sec time_nsec laser_id ");
  }
}

TEST(BagScans, WrittenBagsRoundTripWithLz4AndBz2Chunks) {
  const auto dir = test::scratch_dir("bag_round_trip");
  const std::vector<PointCloud> scans = test::simulated_scans(3);
  for (const auto compression : {BagCompression::Lz4, BagCompression::Bz2, BagCompression::None}) {
    for (const auto layout : {PointCloud2Layout::Ouster, PointCloud2Layout::Velodyne}) {
      const fs::path bag = dir / ("scans_" + std::to_string(static_cast<int>(compression)) + "_" +
                                  std::to_string(static_cast<int>(layout)) + ".bag");
      write_bag(bag, "/points", scans, layout, compression);
      const BagScans back(bag, "/points");
      ASSERT_EQ(back.size(), scans.size());
      for (std::size_t i = 0; i < scans.size(); ++i) {
        const PointCloud c = back.read(i);
        EXPECT_NEAR(back.stamp_s(i), scans[i].stamp_s, 1e-9);
        ASSERT_EQ(c.size(), scans[i].size());
        EXPECT_EQ(c.points, scans[i].points);
        EXPECT_EQ(c.ring, scans[i].ring);
        EXPECT_EQ(c.intensity, scans[i].intensity);
        ASSERT_EQ(c.time_s.size(), scans[i].time_s.size());
        for (std::size_t k = 0; k < c.size(); ++k) ASSERT_NEAR(c.time_s[k], scans[i].time_s[k], 2e-8) << k;
      }
    }
  }
  // Compression shows in the file size: simulated clouds compress well.
  EXPECT_LT(fs::file_size(dir / "scans_1_0.bag"), fs::file_size(dir / "scans_0_0.bag"));
  for (const auto& entry : fs::directory_iterator(dir))  // no temporaries left behind
    EXPECT_EQ(entry.path().extension(), ".bag") << entry.path();
}

TEST(BagScans, TopicChoiceErrorsListThePointCloud2Topics) {
  expect_error<io::ConfigError>(luminar_bag(), "/nope", "PointCloud2 topics: /luminar_pointcloud");
  expect_error<io::ConfigError>(luminar_bag(), "/base_scan", "is sensor_msgs/LaserScan, expected");

  const auto dir = test::scratch_dir("bag_topics");
  const PointCloud scan = test::simulated_scans(1, 5.0).front();
  {
    rosbag::Bag bag(dir.string() + "/two.bag", rosbag::bagmode::Write);
    bag.write("/front", ::ros::Time(5.0), to_point_cloud2(scan, PointCloud2Layout::Ouster, "front"));
    bag.write("/rear", ::ros::Time(5.0), to_point_cloud2(scan, PointCloud2Layout::Velodyne, "rear"));
  }
  expect_error<io::ConfigError>(dir / "two.bag", "",
                                "2 PointCloud2 topics (/front, /rear): choose one with --topic");
  EXPECT_EQ(BagScans(dir / "two.bag", "/rear").read(0).points, scan.points);
  expect_error<io::ConfigError>(dir / "two.bag", "/points", "PointCloud2 topics: /front, /rear");
  {
    rosbag::Bag bag(dir.string() + "/none.bag", rosbag::bagmode::Write);
    std_msgs::Header header;
    bag.write("/header", ::ros::Time(5.0), header);
  }
  expect_error<io::ConfigError>(dir / "none.bag", "", "no sensor_msgs/PointCloud2 topic");
}

TEST(BagScans, BadFilesAreTypedErrorsNamingTheFile) {
  const auto dir = test::scratch_dir("bag_bad");
  expect_error<io::FileError>(dir / "missing.bag", "", "does not exist");
  test::write_text(dir / "notes.bag", "this is not a bag\n");
  expect_error<io::FormatError>(dir / "notes.bag", "", "not a readable ROS1 bag");
  test::write_text(dir / "empty.bag", "");
  expect_error<io::FormatError>(dir / "empty.bag", "", "ROS1 bag");

  write_bag(dir / "whole.bag", "/points", test::simulated_scans(2), PointCloud2Layout::Ouster,
            BagCompression::Lz4);
  std::ifstream in(dir / "whole.bag", std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  for (const double keep : {0.3, 0.9}) {
    const fs::path cut = dir / ("cut_" + std::to_string(static_cast<int>(keep * 10)) + ".bag");
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, static_cast<std::size_t>(keep * bytes.size()));
    expect_error<io::FormatError>(cut, "", "ROS1 bag");
  }
}

}  // namespace
}  // namespace arbor::ros
