// `arbor simulate` end to end: the files of a KITTI-style sequence, determinism, refusal to
// overwrite, bad scene files, and the GNSS ground truth through `arbor eval`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "arbor/io/gnss.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/scan_sequence.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

std::string simulate(const fs::path& out, const std::string& duration_s, const std::string& extra = "") {
  return test::arbor_binary() + " simulate --scene vineyard --route short --no-world --duration " +
         duration_s + " --out " + out.string() + " " + extra;
}

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(CliSimulate, WritesAConsistentKittiSequenceWithPcdAndGnss) {
  const auto dir = test::scratch_dir("cli_sim_files") / "seq";
  const auto r = test::run_command(simulate(dir, "2", "--format both"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("scans/s"), std::string::npos) << r.out;
  for (const char* f : {"times.txt", "poses.txt", "poses_tum.txt", "calib.txt", "gnss.csv", "top_view.png",
                        "simulation.json"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "world.ply"));  // --no-world

  const io::ScanSequence seq(dir);  // the KITTI layout: velodyne/ + times.txt
  EXPECT_EQ(seq.size(), 20u);       // 2 s at 10 Hz
  EXPECT_TRUE(seq.has_times());
  const Trajectory gt = io::read_kitti_trajectory(dir / "poses.txt", dir / "times.txt");
  const Trajectory tum = io::read_tum_trajectory(dir / "poses_tum.txt");
  ASSERT_EQ(gt.size(), seq.size());
  ASSERT_EQ(tum.size(), seq.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    EXPECT_NEAR(gt.stamps_s[i], 0.1 * static_cast<double>(i), 1e-9);
    EXPECT_LT((gt.poses[i].matrix() - tum.poses[i].matrix()).norm(), 1e-6);
  }
  // The robot drives at 0.5-1 m/s.
  const double speed = gt.length_m() / (gt.stamps_s.back() - gt.stamps_s.front());
  EXPECT_GT(speed, 0.45);
  EXPECT_LT(speed, 1.05);

  // PCD scans carry ring and per-point time, which KITTI .bin cannot.
  const PointCloud pcd = io::read_pcd(dir / "pcd" / "000005.pcd");
  const PointCloud bin = seq.read(5);
  ASSERT_EQ(pcd.size(), bin.size());
  ASSERT_TRUE(pcd.has_ring() && pcd.has_time());
  EXPECT_GT(pcd.size(), 10000u);
  for (float t : pcd.time_s) {
    EXPECT_GE(t, 0.0f);
    EXPECT_LT(t, 0.1f);
  }
  EXPECT_EQ(io::read_gnss_csv(dir / "gnss.csv").size(), 21u);  // 10 Hz over [0, 2] s
  std::ifstream in(dir / "simulation.json");
  EXPECT_EQ(nlohmann::json::parse(in)["scans"], 20);
}

TEST(CliSimulate, SameSeedSameBytesOtherSeedOtherWorld) {
  const auto root = test::scratch_dir("cli_sim_seed");
  ASSERT_EQ(test::run_command(simulate(root / "a", "0.5", "--seed 7")).exit_code, 0);
  ASSERT_EQ(test::run_command(simulate(root / "b", "0.5", "--seed 7 --threads 1")).exit_code, 0);
  ASSERT_EQ(test::run_command(simulate(root / "c", "0.5", "--seed 8")).exit_code, 0);
  for (const char* f : {"velodyne/000003.bin", "poses.txt", "gnss.csv"}) {
    EXPECT_EQ(bytes_of(root / "a" / f), bytes_of(root / "b" / f)) << f;
    EXPECT_NE(bytes_of(root / "a" / f), bytes_of(root / "c" / f)) << f;
  }
}

TEST(CliSimulate, KeepsAnEarlierRecordingUnlessForced) {
  const auto dir = test::scratch_dir("cli_sim_force") / "seq";
  ASSERT_EQ(test::run_command(simulate(dir, "0.3")).exit_code, 0);
  const std::string before = bytes_of(dir / "poses.txt");
  const auto again = test::run_command(simulate(dir, "0.5"));
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_EQ(bytes_of(dir / "poses.txt"), before);
  ASSERT_EQ(test::run_command(simulate(dir, "0.5", "--force")).exit_code, 0);
  EXPECT_EQ(io::ScanSequence(dir).size(), 5u);
}

TEST(CliSimulate, BadSceneFileNamesTheKeyAndWritesNothing) {
  const auto root = test::scratch_dir("cli_sim_bad_scene");
  test::write_text(root / "bad.yaml", "kind: vineyard\nvineyard:\n  row_spacing_m: -3\n");
  const auto out = root / "seq";
  const auto r = test::run_command(test::arbor_binary() + " simulate --scene " +
                                   (root / "bad.yaml").string() + " --route short --out " + out.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("row_spacing_m"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bad.yaml"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// The paper scores against GNSS-RTK: the simulated fixes (2 cm RTK-like noise), converted to lat/lon
// and back by the evaluator, must match the exact ground truth to within a few centimetres.
TEST(CliSimulate, GnssGroundTruthScoresTheExactPosesAtRtkNoise) {
  const auto dir = test::scratch_dir("cli_sim_gnss") / "seq";
  ASSERT_EQ(test::run_command(simulate(dir, "4")).exit_code, 0);
  const auto json = dir / "eval.json";
  const auto r =
      test::run_command(test::arbor_binary() + " eval --format gnss --gt " + (dir / "gnss.csv").string() +
                        " --est " + (dir / "poses_tum.txt").string() + " --json " + json.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(json);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["poses"]["matched"], 40);
  EXPECT_LT(j["ape"]["rmse"].get<double>(), 0.05);
  EXPECT_GT(j["ape"]["rmse"].get<double>(), 0.002);  // the noise is really there
}

TEST(CliSimulate, EveryKeepsEveryNthSweepWithItsTrueTimeAndPose) {
  const auto all = test::scratch_dir("cli_sim_every") / "all";
  const auto some = test::scratch_dir("cli_sim_every") / "some";
  ASSERT_EQ(test::run_command(simulate(all, "2", "")).exit_code, 0);
  ASSERT_EQ(test::run_command(simulate(some, "2", "--every 5")).exit_code, 0);
  const auto t_all = io::read_times(all / "times.txt");
  const auto t_some = io::read_times(some / "times.txt");
  ASSERT_EQ(t_some.size(), (t_all.size() + 4) / 5);
  const Trajectory p_all = io::read_kitti_trajectory(all / "poses.txt");
  const Trajectory p_some = io::read_kitti_trajectory(some / "poses.txt");
  for (std::size_t i = 0; i < t_some.size(); ++i) {
    EXPECT_DOUBLE_EQ(t_some[i], t_all[5 * i]);
    EXPECT_TRUE(p_some.poses[i].isApprox(p_all.poses[5 * i], 1e-9));
  }
  // Scan i of the subset is sweep 5 i of the full recording, noise included.
  EXPECT_EQ(bytes_of(some / "velodyne" / "000001.bin"), bytes_of(all / "velodyne" / "000005.bin"));
  EXPECT_NE(test::run_command(simulate(some, "2", "--every 0 --force")).exit_code, 0);
}
// --route-file: 4 s of a real drive (KITTI 00's ground truth, in its camera frame) through the
// orchard, at the recording's own 10 Hz and speed. The simulated poses repeat the drive's planar
// steps and turns (the drive is shifted into the plot; height and tilt follow the terrain).
TEST(CliSimulate, RouteFileDrivesARecordedTrajectory) {
  const auto dir = test::scratch_dir("cli_sim_route_file");
  const Trajectory kitti = io::read_kitti_trajectory(test::data_dir() / "kitti/poses/00_full.txt");
  Trajectory clip;
  for (std::size_t i = 300; i < 341; ++i) clip.poses.push_back(kitti.poses[i]);
  io::write_kitti_trajectory(dir / "drive.txt", clip);
  const auto r =
      test::run_command(test::arbor_binary() + " simulate --scene orchard --no-world --sensor vlp-16 " +
                        "--route-file " + (dir / "drive.txt").string() + " --out " + (dir / "seq").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("camera frame"), std::string::npos) << r.out;
  const Trajectory gt = io::read_kitti_trajectory(dir / "seq" / "poses.txt", dir / "seq" / "times.txt");
  ASSERT_EQ(gt.size(), 40u);  // 4 s at 10 Hz
  for (std::size_t i = 1; i < gt.size(); ++i) {
    // KITTI's camera: forward z, left -x.
    const Eigen::Vector3d a = clip.poses[i - 1].translation(), b = clip.poses[i].translation();
    const double step = std::hypot(b.x() - a.x(), b.z() - a.z());
    const Eigen::Vector3d d = gt.poses[i].translation() - gt.poses[i - 1].translation();
    EXPECT_NEAR(d.head<2>().norm(), step, 1e-3) << i;
    const Eigen::Vector3d fa = clip.poses[i - 1].linear().col(2), fb = clip.poses[i].linear().col(2);
    const double turn = std::remainder(std::atan2(-fb.x(), fb.z()) - std::atan2(-fa.x(), fa.z()), 2 * M_PI);
    const Eigen::Vector3d ga = gt.poses[i - 1].linear().col(0), gb = gt.poses[i].linear().col(0);
    const double sim_turn = std::remainder(std::atan2(gb.y(), gb.x()) - std::atan2(ga.y(), ga.x()), 2 * M_PI);
    EXPECT_NEAR(sim_turn, turn, 0.01) << i;  // roll and pitch from the terrain tilt the x axis a little
  }
  EXPECT_GT(gt.length_m(), 20.0);  // a car's speed, not the robot's 0.5-1 m/s

  // A file that is not a trajectory: one line naming it, exit 2, nothing written.
  {
    std::ofstream bad(dir / "bad.txt");
    bad << "1 2 3 4 5\n";
  }
  const auto b = test::run_command(test::arbor_binary() + " simulate --scene orchard --route-file " +
                                   (dir / "bad.txt").string() + " --out " + (dir / "bad_seq").string());
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find("bad.txt"), std::string::npos) << b.err;
  EXPECT_EQ(test::count_lines(b.err), 1u) << b.err;
  EXPECT_FALSE(fs::exists(dir / "bad_seq"));
}

}  // namespace
}  // namespace arbor
