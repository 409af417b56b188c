// End-to-end tests of `arbor eval`: the numbers it prints and writes, and how it fails on bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "arbor/core/se3.hpp"
#include "arbor/io/gnss.hpp"
#include "arbor/io/kitti_calib.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "json_support.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

std::string traj(const std::string& name) { return (test::data_dir() / "trajectories" / name).string(); }

using test::count_lines;

TEST(CliEval, KittiOrbPrintsEveryFigureAndWritesJson) {
  const auto dir = test::scratch_dir("cli_eval_json");
  const auto json_path = dir / "out.json";
  const auto r = test::run_command(test::arbor_binary() + " eval --gt " + traj("KITTI_00_gt.txt") +
                                   " --est " + traj("KITTI_00_ORB.txt") + " --json " + json_path.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* word : {"APE", "RPE", "KITTI drift", "RMSE", "STD", "length"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word << "\n" << r.out;

  std::ifstream in(json_path);
  const auto j = nlohmann::json::parse(in);
  for (const char* k : {"rmse", "mean", "median", "std", "min", "max", "sse"})
    EXPECT_TRUE(j["ape"].contains(k)) << k;
  for (const char* k : {"rmse", "mean", "median", "std", "min", "max", "delta", "unit", "pairs"})
    EXPECT_TRUE(j["rpe"].contains(k)) << k;
  for (const char* k : {"t_err_pct", "r_err_deg_per_100m", "segments"})
    EXPECT_TRUE(j["kitti"].contains(k)) << k;
  EXPECT_TRUE(j["paper"].contains("rmse_m"));
  EXPECT_TRUE(j["paper"].contains("std_m"));
  EXPECT_EQ(j["poses"]["gt"], 4541);
  EXPECT_EQ(j["poses"]["matched"], 4541);
  EXPECT_EQ(j["align"], "se3");
  EXPECT_GT(j["kitti"]["segments"].get<int>(), 0);
  // Length of KITTI 00 is about 3.72 km (the paper's Table 1 gives 3724.187 m).
  EXPECT_NEAR(j["length_m"]["gt"].get<double>(), 3724.2, 1.0);
  // APE rmse after SE(3) alignment is a few metres for ORB-SLAM2 on 00, far below the unaligned one.
  EXPECT_GT(j["ape"]["rmse"].get<double>(), 0.5);
  EXPECT_LT(j["ape"]["rmse"].get<double>(), 20.0);
}

TEST(CliEval, AlignNoneGivesLargerErrorThanSe3) {
  const auto dir = test::scratch_dir("cli_eval_none");
  const std::string base = test::arbor_binary() + " eval --gt " + traj("KITTI_00_gt.txt") + " --est " +
                           traj("KITTI_00_SPTAM.txt") + " --json ";
  ASSERT_EQ(test::run_command(base + (dir / "se3.json").string()).exit_code, 0);
  ASSERT_EQ(test::run_command(base + (dir / "none.json").string() + " --align none").exit_code, 0);
  std::ifstream a(dir / "se3.json"), b(dir / "none.json");
  const auto se3 = nlohmann::json::parse(a), none = nlohmann::json::parse(b);
  EXPECT_LT(se3["ape"]["rmse"].get<double>(), none["ape"]["rmse"].get<double>());
  EXPECT_EQ(none["align"], "none");
}

TEST(CliEval, CorruptTrajectoryFailsWithOneLineNamingFileAndLine) {
  const auto dir = test::scratch_dir("cli_eval_bad");
  const auto bad = dir / "bad.txt";
  test::write_text(bad, "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
  const auto json_path = dir / "keep.json";
  test::write_text(json_path, "{\"previous\": true}\n");
  const auto r = test::run_command(test::arbor_binary() + " eval --format kitti --gt " + bad.string() +
                                   " --est " + bad.string() + " --json " + json_path.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("bad.txt"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 2"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  // The earlier result file is untouched.
  std::ifstream in(json_path);
  EXPECT_EQ(nlohmann::json::parse(in)["previous"], true);
}

TEST(CliEval, MismatchedCountsWithoutStampsFailCleanly) {
  const auto dir = test::scratch_dir("cli_eval_counts");
  const auto a = dir / "a.txt", b = dir / "b.txt";
  test::write_text(a, "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n1 0 0 2 0 1 0 0 0 0 1 0\n");
  test::write_text(b, "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n");
  const auto r =
      test::run_command(test::arbor_binary() + " eval --gt " + a.string() + " --est " + b.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
}

using test::read_json;

// GNSS ground truth, as the paper scored against GNSS-RTK: the KITTI 00 ground-truth positions
// written as lat/lon/alt around the paper's vineyard must score the same trajectory (as a TUM
// estimate in the local ENU frame) at APE ~0 with no alignment.
TEST(CliEval, GnssGroundTruthRoundTripScoresZero) {
  const auto dir = test::scratch_dir("cli_eval_gnss");
  Trajectory gt = io::read_kitti_trajectory(traj("KITTI_00_gt.txt"), traj("KITTI_00_gt_times.txt"));
  const io::GeodeticFix origin{0.0, 37.07420, 117.91777, 30.0};
  io::write_gnss_csv(dir / "gnss.csv", io::enu_to_gnss(gt, origin));
  io::write_tum_trajectory(dir / "est.tum", gt);
  const auto r = test::run_command(test::arbor_binary() + " eval --format gnss --align none --gt " +
                                   (dir / "gnss.csv").string() + " --est " + (dir / "est.tum").string() +
                                   " --json " + (dir / "out.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = read_json(dir / "out.json");
  EXPECT_EQ(j["poses"]["matched"], 4541);
  EXPECT_LT(j["ape"]["max"].get<double>(), 0.01);  // within 1 cm everywhere, 3.7 km of route
  EXPECT_EQ(j["rotations_scored"], false);
}

// --gt-calib: camera-frame ground truth against the same motion given in the LiDAR frame.
TEST(CliEval, GtCalibExpressesCameraGroundTruthInLidarFrame) {
  const auto dir = test::scratch_dir("cli_eval_calib");
  const auto seq = test::data_dir() / "kitti";
  const auto cam = seq / "poses" / "05.txt";
  const auto calib = seq / "sequences" / "05" / "calib.txt";
  io::write_kitti_trajectory(dir / "lidar.txt", io::camera_poses_to_lidar(io::read_kitti_trajectory(cam),
                                                                          io::read_kitti_calib_tr(calib)));
  const std::string base = test::arbor_binary() + " eval --align none --gt " + cam.string() + " --est " +
                           (dir / "lidar.txt").string() + " --json ";
  ASSERT_EQ(
      test::run_command(base + (dir / "with.json").string() + " --gt-calib " + calib.string()).exit_code, 0);
  ASSERT_EQ(test::run_command(base + (dir / "without.json").string()).exit_code, 0);
  EXPECT_LT(read_json(dir / "with.json")["ape"]["max"].get<double>(), 1e-6);
  // Without the calibration the frames differ: the camera's z axis is the LiDAR's x axis.
  EXPECT_GT(read_json(dir / "without.json")["ape"]["max"].get<double>(), 0.5);
}

TEST(CliEval, MissingFileIsRejected) {
  const auto r =
      test::run_command(test::arbor_binary() + " eval --gt /nonexistent/gt.txt --est /nonexistent/e.txt");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("gt.txt"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace arbor
