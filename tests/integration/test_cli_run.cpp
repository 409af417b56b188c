// `arbor run --mode loam` end to end on real KITTI scans: the files it writes, the summary, and the
// trajectory scored by `arbor eval` against the official ground truth.
#include <gtest/gtest.h>

#include <algorithm>

#include <fstream>
#include <nlohmann/json.hpp>

#include "arbor/io/pcd.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "cli_expect.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

TEST(CliRun, LoamOnKitti05WritesTrajectoryMapAndSummary) {
  const auto out = test::scratch_dir("cli_run_kitti05") / "run";
  const auto seq = test::data_dir() / "kitti/sequences/05";
  const auto r = test::run_command(test::arbor_binary() + " run " + seq.string() +
                                   " --mode loam --sensor hdl-64e --report --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "report.html"));
  EXPECT_NE(r.out.find("report: "), std::string::npos);
  const Trajectory kitti = io::read_kitti_trajectory(out / "trajectory.txt");
  const Trajectory tum = io::read_tum_trajectory(out / "trajectory_tum.txt");
  ASSERT_EQ(kitti.size(), 10u);
  ASSERT_EQ(tum.size(), 10u);
  EXPECT_GT(io::read_pcd(out / "map.pcd").size(), 10000u);
  EXPECT_EQ(io::read_ply(out / "map.ply").size(), io::read_pcd(out / "map.pcd").size());

  std::ifstream in(out / "summary.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_EQ(s["frames"], 10);
  for (const char* k : {"mean", "median", "p95", "max"})
    EXPECT_GT(s["ms_per_frame"][k].get<double>(), 0.0) << k;
  for (const char* k : {"wall_time_s", "cpu_percent", "peak_memory_mib"})
    EXPECT_GT(s[k].get<double>(), 0.0) << k;

  // Scored by the evaluator against the official ground truth in the LiDAR frame, no alignment:
  // the end point within 1.5 % of the 5.15 m travelled (sequence 05 agrees with its GT to ~1 %).
  const auto json = out / "eval.json";
  const auto e = test::run_command(
      test::arbor_binary() + " eval --align none --gt " + (test::data_dir() / "kitti/poses/05.txt").string() +
      " --gt-calib " + (seq / "calib.txt").string() + " --est " + (out / "trajectory.txt").string() +
      " --rpe-delta 1 --rpe-unit frames --json " + json.string());
  ASSERT_EQ(e.exit_code, 0) << e.err;
  std::ifstream ej(json);
  const auto j = nlohmann::json::parse(ej);
  EXPECT_LT(j["ape"]["max"].get<double>(), 0.015 * 5.15);
  EXPECT_LT(j["rpe"]["median"].get<double>(), 0.03);  // per frame
}

TEST(CliRun, RejectsADirectoryWithoutScans) {
  const auto dir = test::scratch_dir("cli_run_bad");
  const auto r =
      test::run_command(test::arbor_binary() + " run " + dir.string() + " --out " + (dir / "o").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(dir.filename().string()), std::string::npos) << r.err;
}

// Bad flags and paths: one line naming the flag, exit 2, nothing written, before any scan is read.
TEST(CliRun, BadFlagsAreOneLineAndWriteNothing) {
  const auto root = test::scratch_dir("cli_run_flags");
  const auto seq = test::data_dir() / "kitti/sequences/05";
  const auto out = root / "out";
  test::write_text(root / "a_file", "not a directory\n");
  const std::string base = test::arbor_binary() + " run " + seq.string();
  const struct {
    std::string args, expected;
  } cases[] = {
      {" --out " + out.string() + " --sensor hdl-99", "--sensor"},
      {" --out " + out.string() + " --map-voxel nan", "--map-voxel"},
      {" --out " + (root / "a_file").string(), "--out"},
      {" --out " + out.string() + " --mode slam", "--mode"},
      {" --out " + out.string() + " --gt " + (test::data_dir() / "kitti/poses/05.txt").string(), "--report"},
      {" --out " + out.string() + " --loop orb", "--loop"},
  };
  for (const auto& c : cases) test::expect_bad_input(base + c.args, c.expected, out);
}

}  // namespace
}  // namespace arbor
