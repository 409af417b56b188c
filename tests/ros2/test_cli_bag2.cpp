// The CLI on ROS 2 bags: `arbor info` on the real bags, `arbor simulate --format mcap|db3` then
// `run`, `compare` and `loops` on the bag against the same recording as a scan directory, and bad
// bags as one line, exit 2, nothing written.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "arbor/io/trajectory_io.hpp"
#include "cli_expect.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

const std::string kSimulate2 = " simulate --scene vineyard --route short --no-world --duration 4 ";

TEST(CliBag2, InfoListsStorageTopicsTypesAndCounts) {
  const fs::path bag = test::data_dir() / "rosbag2" / "mcap" / "talker";
  const auto r = test::run_command(test::arbor_binary() + " info " + bag.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* expected : {"ROS 2 bag (mcap, zstd chunks): 1 file, 3 topics, 20 messages",
                               "/topic  std_msgs/msg/String  10 messages (cdr)",
                               "/rosout  rcl_interfaces/msg/Log  10 messages (cdr)"})
    EXPECT_NE(r.out.find(expected), std::string::npos) << expected << "\n" << r.out;
  const auto db3 =
      test::run_command(test::arbor_binary() + " info " +
                        (test::data_dir() / "rosbag2" / "sqlite3" / "cdr_test" / "cdr_test_0.db3").string());
  ASSERT_EQ(db3.exit_code, 0) << db3.err;
  EXPECT_NE(db3.out.find("/array_topic  test_msgs/msg/Arrays  4 messages (cdr)"), std::string::npos)
      << db3.out;
}

TEST(CliBag2, RunCompareAndLoopsOnSimulatedBagsMatchTheScanDirectory) {
  const auto dir = test::scratch_dir("cli_bag2_run");
  for (const char* format : {"mcap", "db3", "pcd"}) {
    const auto r = test::run_command(test::arbor_binary() + kSimulate2 + "--format " + format + " --out " +
                                     (dir / format).string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  ASSERT_TRUE(fs::exists(dir / "mcap" / "scans" / "scans_0.mcap"));
  ASSERT_TRUE(fs::exists(dir / "db3" / "scans" / "scans_0.db3"));
  ASSERT_TRUE(fs::exists(dir / "mcap" / "scans" / "metadata.yaml"));
  EXPECT_FALSE(fs::exists(dir / "mcap" / "velodyne"));

  const auto info = test::run_command(test::arbor_binary() + " info " + (dir / "mcap" / "scans").string());
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_NE(info.out.find("/points  sensor_msgs/msg/PointCloud2"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("t uint32 @20"), std::string::npos) << info.out;

  const Trajectory gt = io::read_kitti_trajectory(dir / "pcd" / "poses.txt");
  const auto dir_run = test::run_command(test::arbor_binary() + " run " + (dir / "pcd").string() + " --out " +
                                         (dir / "out_dir").string());
  ASSERT_EQ(dir_run.exit_code, 0) << dir_run.err;
  const Trajectory from_dir = io::read_tum_trajectory(dir / "out_dir" / "trajectory_tum.txt");
  ASSERT_EQ(from_dir.size(), gt.size());
  for (const char* format : {"mcap", "db3"}) {
    const fs::path bag = dir / format / "scans";
    const fs::path out = dir / (std::string("out_") + format);
    const auto run =
        test::run_command(test::arbor_binary() + " run " + bag.string() + " --out " + out.string());
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const Trajectory from_bag = io::read_tum_trajectory(out / "trajectory_tum.txt");
    ASSERT_EQ(from_bag.size(), gt.size()) << format;
    double worst_m = 0.0;
    for (std::size_t i = 0; i < gt.size(); ++i) {
      EXPECT_NEAR(from_bag.stamps_s[i], from_dir.stamps_s[i], 1e-6) << format;
      worst_m = std::max(worst_m, (from_bag.poses[i].translation() - from_dir.poses[i].translation()).norm());
    }
    EXPECT_LT(worst_m, 0.01) << format;  // the same scans, only ns time quantisation in between
  }
  EXPECT_GT(gt.length_m(), 1.0);

  // compare finds the ground truth beside the bag directory; loops reads the bag's scans.
  const auto compare = test::run_command(
      test::arbor_binary() + " compare " + (dir / "mcap" / "scans").string() + " --gt " +
      (dir / "mcap" / "poses.txt").string() + " --modes loam --out " + (dir / "cmp").string());
  ASSERT_EQ(compare.exit_code, 0) << compare.err;
  const auto loops = test::run_command(
      test::arbor_binary() + " loops --gt " + (dir / "db3" / "poses.txt").string() + " --scans " +
      (dir / "db3" / "scans").string() + " --out " + (dir / "loops").string());
  ASSERT_EQ(loops.exit_code, 0) << loops.err;
  EXPECT_TRUE(fs::exists(dir / "loops" / "loops.csv"));
  fs::remove_all(dir);
}

TEST(CliBag2, CorruptTruncatedOrCloudlessBagsAreOneLineExitTwoNothingWritten) {
  const auto dir = test::scratch_dir("cli_bag2_bad");
  const auto sim = test::run_command(
      test::arbor_binary() +
      " simulate --scene vineyard --route short --no-world --duration 1 --format mcap --out " +
      (dir / "rec").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const fs::path mcap = dir / "rec" / "scans" / "scans_0.mcap";
  std::ifstream in(mcap, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bytes.resize(bytes.size() / 2);
  std::ofstream(dir / "cut.mcap", std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  test::expect_bad_input(
      test::arbor_binary() + " run " + (dir / "cut.mcap").string() + " --out " + (dir / "out").string(),
      "cut.mcap", dir / "out");
  test::expect_bad_input(test::arbor_binary() + " info " + (dir / "cut.mcap").string(), "truncated",
                         dir / "out");
  std::ofstream(dir / "junk.db3") << "not SQLite at all\n";
  test::expect_bad_input(
      test::arbor_binary() + " run " + (dir / "junk.db3").string() + " --out " + (dir / "out").string(),
      "junk.db3", dir / "out");
  const fs::path talker = test::data_dir() / "rosbag2" / "sqlite3" / "talker";
  test::expect_bad_input(
      test::arbor_binary() + " run " + talker.string() + " --out " + (dir / "out").string(),
      "no sensor_msgs/msg/PointCloud2 topic", dir / "out");
  test::expect_bad_input(
      test::arbor_binary() + " run " + talker.string() + " --topic /rosout --out " + (dir / "out").string(),
      "is rcl_interfaces/msg/Log", dir / "out");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace arbor
