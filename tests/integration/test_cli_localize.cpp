// Map once, localise every day: `arbor run --save-map` on a simulated vineyard drive, `arbor info`
// on the bundle, then `arbor localize` of a second session (`arbor simulate --session 2`: the same
// alley from another start, the other way round, other motion and sensor noise) with no initial
// pose, against its ground truth in the map's frame with no alignment; the same drive against an
// orchard's map is never fixed; bad bundles and flags are one line, exit 2.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <map>

#include "arbor/io/trajectory_io.hpp"
#include "json_support.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

std::string arbor(const std::string& args) { return test::arbor_binary() + " " + args; }

// RMSE of the estimate's positions against the ground truth at the same stamps (no alignment).
double rmse_at_stamps(const fs::path& recording, const Trajectory& est) {
  const Trajectory gt = io::read_kitti_trajectory(recording / "poses.txt");
  const std::vector<double> stamps = io::read_times(recording / "times.txt");
  std::map<long, Eigen::Vector3d> truth;
  for (std::size_t i = 0; i < gt.size(); ++i)
    truth[std::lround(stamps[i] * 1000)] = gt.poses[i].translation();
  double sum = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    const auto it = truth.find(std::lround(est.stamps_s[i] * 1000));
    EXPECT_NE(it, truth.end()) << est.stamps_s[i];
    if (it != truth.end()) sum += (est.poses[i].translation() - it->second).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(est.size()));
}

TEST(CliLocalize, ASecondSessionIsLocalisedInTheFirstSessionsMapAndAnotherScenesMapNeverFixesIt) {
  const fs::path dir = test::scratch_dir("cli_localize");
  const auto ok = [](const test::CommandResult& r) { ASSERT_EQ(r.exit_code, 0) << r.out << r.err; };
  ok(test::run_command(
      arbor("simulate --scene vineyard --route short --no-world --out " + (dir / "s1").string())));
  ok(test::run_command(arbor("run " + (dir / "s1").string() + " --mode sc-ndt-icp --save-map " +
                             (dir / "map").string() + " --out " + (dir / "run").string())));
  const auto info = test::run_command(arbor("info " + (dir / "map").string()));
  ok(info);
  EXPECT_NE(info.out.find("map bundle, format version 1"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("1 session(s)"), std::string::npos) << info.out;
  ok(test::run_command(
      arbor("simulate --scene vineyard --route short --session 2 --every 2 --no-world --out " +
            (dir / "s2").string())));
  const auto loc = test::run_command(arbor("localize --map " + (dir / "map").string() + " " +
                                           (dir / "s2").string() + " --out " + (dir / "loc").string()));
  ok(loc);
  std::cout << loc.out;
  const auto summary = test::read_json(dir / "loc" / "summary.json");
  const Trajectory est = io::read_tum_trajectory(dir / "loc" / "trajectory_tum.txt");
  const double rmse = rmse_at_stamps(dir / "s2", est);
  std::cout << "session 2 in session 1's map: RMSE " << rmse << " m over " << est.size()
            << " tracked scans\n";
  // Measured: 0.093 m (the map's own error in its frame is 0.081 m), first fix after 2 s, 98 % tracked.
  EXPECT_LE(rmse, 0.10);
  ASSERT_FALSE(summary["time_to_first_fix_s"].is_null());
  EXPECT_LE(summary["time_to_first_fix_s"].get<double>(), 5.0);
  EXPECT_GE(summary["fraction_tracked"].get<double>(), 0.9);
  EXPECT_EQ(summary["lost"].get<int>(), 0);
  {  // every scan has a status line; a pose only while tracking
    std::ifstream in(dir / "loc" / "status.csv");
    std::string line;
    std::getline(in, line);
    std::size_t rows = 0, tracking = 0;
    while (std::getline(in, line)) {
      ++rows;
      tracking += line.find(",tracking,") != std::string::npos;
    }
    EXPECT_EQ(rows, summary["frames"].get<std::size_t>());
    EXPECT_EQ(tracking, est.size());
  }

  // The orchard's map: the vineyard's scans are never placed in it.
  ok(test::run_command(
      arbor("simulate --scene orchard --route short --duration 40 --every 2 --no-world --out " +
            (dir / "o1").string())));
  ok(test::run_command(arbor("run " + (dir / "o1").string() + " --mode sc-ndt-icp --save-map " +
                             (dir / "orchard_map").string() + " --out " + (dir / "orun").string())));
  ok(test::run_command(arbor("localize --map " + (dir / "orchard_map").string() + " " +
                             (dir / "s2").string() + " --out " + (dir / "wrong").string())));
  const auto wrong = test::read_json(dir / "wrong" / "summary.json");
  EXPECT_EQ(wrong["tracking"].get<int>(), 0);
  // Relocalising for the first 5 s, then `lost` (not in this map, as far as it can tell).
  EXPECT_GT(wrong["lost"].get<int>(), 100);
  EXPECT_LE(wrong["relocalising"].get<int>(), 26);
  EXPECT_TRUE(wrong["time_to_first_fix_s"].is_null());
  fs::remove_all(dir);
}

TEST(CliLocalize, ABadBundleOrPoseIsOneLineExitTwoAndWritesNothing) {
  const fs::path dir = test::scratch_dir("cli_localize_bad");
  ASSERT_EQ(test::run_command(arbor("simulate --scene vineyard --route short --duration 8 --no-world --out " +
                                    (dir / "s").string()))
                .exit_code,
            0);
  ASSERT_EQ(test::run_command(arbor("run " + (dir / "s").string() + " --save-map " + (dir / "map").string() +
                                    " --out " + (dir / "run").string()))
                .exit_code,
            0);
  struct Case {
    std::string what, args, expect;
  };
  fs::create_directories(dir / "newer");
  fs::copy(dir / "map", dir / "newer", fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  std::ofstream(dir / "newer" / "manifest.json")
      << R"({"format": "arbor-map", "version": 2, "written_by": "arbor 9"})";
  fs::create_directories(dir / "half");
  fs::copy(dir / "map", dir / "half", fs::copy_options::recursive);
  fs::remove(dir / "half" / "manifest.json");
  const std::string scans = (dir / "s").string();
  const Case cases[] = {
      {"newer", "--map " + (dir / "newer").string() + " " + scans, "use a newer arbor"},
      {"no manifest", "--map " + (dir / "half").string() + " " + scans, "no manifest.json"},
      {"a recording as the map", "--map " + scans + " " + scans, "no manifest.json"},
      {"bad pose", "--map " + (dir / "map").string() + " " + scans + " --initial-pose 1,2,x", "x,y,z,yaw"},
  };
  for (const Case& c : cases) {
    const fs::path out = dir / "out";
    const auto r = test::run_command(arbor("localize " + c.args + " --out " + out.string()));
    EXPECT_EQ(r.exit_code, 2) << c.what;
    EXPECT_EQ(test::count_lines(r.err), 1u) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.what << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.what;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace arbor
