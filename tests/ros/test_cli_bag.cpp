// The CLI on ROS1 bags: `arbor info` on a real bag, `arbor simulate --format bag` then `arbor run`
// on the bag against the same run from the scan directory, and a wrong --topic as a one-line error.
#include <gtest/gtest.h>

#include <string>

#include "arbor/io/trajectory_io.hpp"
#include "cli_expect.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

const std::string kSimulate = " simulate --scene vineyard --route short --no-world --duration 4 ";

TEST(CliBag, InfoListsTopicsTypesCountsAndTheCloudFields) {
  const fs::path bag = test::data_dir() / "rosbag" / "luminar_pointcloud2.bag";
  const auto r = test::run_command(test::arbor_binary() + " info " + bag.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* expected :
       {"ROS1 bag: 3 topics, 15 messages", "/luminar_pointcloud  sensor_msgs/PointCloud2  5 messages",
        "/base_scan  sensor_msgs/LaserScan  5 messages", "time_sec uint32 @20", "laser_id uint16 @28",
        "point_step 32", "points 35707"})
    EXPECT_NE(r.out.find(expected), std::string::npos) << expected << "\n" << r.out;
}

TEST(CliBag, RunOnASimulatedBagMatchesTheRunOnTheScanDirectory) {
  const auto dir = test::scratch_dir("cli_bag_run");
  for (const char* format : {"bag", "pcd"}) {
    const auto r = test::run_command(test::arbor_binary() + kSimulate + "--format " + format + " --out " +
                                     (dir / format).string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  ASSERT_TRUE(fs::exists(dir / "bag" / "scans.bag"));
  EXPECT_FALSE(fs::exists(dir / "bag" / "velodyne"));
  EXPECT_FALSE(fs::exists(dir / "bag" / "pcd"));

  const auto bag_run =
      test::run_command(test::arbor_binary() + " run " + (dir / "bag" / "scans.bag").string() + " --out " +
                        (dir / "out_bag").string());
  ASSERT_EQ(bag_run.exit_code, 0) << bag_run.err;
  const auto dir_run = test::run_command(test::arbor_binary() + " run " + (dir / "pcd").string() + " --out " +
                                         (dir / "out_dir").string());
  ASSERT_EQ(dir_run.exit_code, 0) << dir_run.err;

  const Trajectory gt = io::read_kitti_trajectory(dir / "bag" / "poses.txt");
  const Trajectory from_bag = io::read_tum_trajectory(dir / "out_bag" / "trajectory_tum.txt");
  const Trajectory from_dir = io::read_tum_trajectory(dir / "out_dir" / "trajectory_tum.txt");
  ASSERT_EQ(from_bag.size(), gt.size());  // one pose per scan
  ASSERT_EQ(from_dir.size(), gt.size());
  double worst_m = 0.0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    EXPECT_NEAR(from_bag.stamps_s[i], from_dir.stamps_s[i], 1e-6);
    worst_m = std::max(worst_m, (from_bag.poses[i].translation() - from_dir.poses[i].translation()).norm());
  }
  EXPECT_LT(worst_m, 0.01);       // the same scans, only ns time quantisation in between
  EXPECT_GT(gt.length_m(), 1.0);  // the robot moved, so the comparison means something

  const auto compare = test::run_command(
      test::arbor_binary() + " compare " + (dir / "bag" / "scans.bag").string() + " --gt " +
      (dir / "bag" / "poses.txt").string() + " --modes loam --out " + (dir / "cmp").string());
  ASSERT_EQ(compare.exit_code, 0) << compare.err;
  EXPECT_NE(compare.out.find("| bag | loam |"), std::string::npos) << compare.out;  // the recording's folder
}

TEST(CliBag, WrongTopicOrNoBagIsOneLineExitTwoNothingWritten) {
  const auto dir = test::scratch_dir("cli_bag_bad");
  const fs::path bag = test::data_dir() / "rosbag" / "luminar_pointcloud2.bag";
  test::expect_bad_input(
      test::arbor_binary() + " run " + bag.string() + " --topic /nope --out " + (dir / "out").string(),
      "/luminar_pointcloud", dir / "out");
  test::expect_bad_input(
      test::arbor_binary() + " run " + bag.string() + " --topic /base_scan --out " + (dir / "out").string(),
      "sensor_msgs/LaserScan", dir / "out");
  test::write_text(dir / "notes.bag", "not a bag\n");
  test::expect_bad_input(
      test::arbor_binary() + " run " + (dir / "notes.bag").string() + " --out " + (dir / "out").string(),
      "notes.bag", dir / "out");
  test::expect_bad_input(test::arbor_binary() + " info " + (dir / "notes.bag").string(),
                         "not a readable ROS1 bag", dir / "out");
}

}  // namespace
}  // namespace arbor
