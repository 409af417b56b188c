// `arbor loops` end to end on a simulated keyframe-rate vineyard recording: Scan Context with
// NDT-ICP verification on drifting-odometry submaps, the Euclidean baseline with and without an
// estimate, the files it writes and their consistency, and bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "arbor/io/trajectory_io.hpp"
#include "cli_expect.hpp"
#include "json_support.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;
using Table = std::vector<std::vector<std::string>>;

std::string simulate_recording(const fs::path& out, const std::string& extra) {
  return test::arbor_binary() + " simulate --scene vineyard --route short --every 10 --no-world --out " +
         out.string() + " " + extra;
}

std::string loops(const fs::path& seq, const std::string& extra) {
  return test::arbor_binary() + " loops --gt " + (seq / "poses.txt").string() + " --scans " + seq.string() +
         " " + extra;
}

/// Odometry-like drift on the ground truth: 2 % scale and 0.5 deg of yaw per metre travelled.
void write_drifted_estimate(const fs::path& gt_file, const fs::path& est_file) {
  const Trajectory gt = io::read_kitti_trajectory(gt_file);
  Trajectory est = gt;
  for (std::size_t i = 1; i < gt.size(); ++i) {
    Eigen::Isometry3d step = gt.poses[i - 1].inverse() * gt.poses[i];
    const double metres = step.translation().norm();
    step.translation() *= 1.02;
    est.poses[i] =
        est.poses[i - 1] * step * Eigen::AngleAxisd(0.5 * M_PI / 180.0 * metres, Eigen::Vector3d::UnitZ());
  }
  io::write_kitti_trajectory(est_file, est);
}

Table read_table(const fs::path& file) {
  std::ifstream in(file);
  Table rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();  // getline drops a last empty cell
    rows.push_back(cells);
  }
  return rows;
}

using test::read_json;

std::size_t column(const Table& t, const std::string& name) {
  for (std::size_t i = 0; i < t.at(0).size(); ++i)
    if (t[0][i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// What holds for any run: the counts of the summary, the table of loops and the curves agree.
void expect_consistent(const fs::path& out, const nlohmann::json& s) {
  const Table rows = read_table(out / "loops.csv");
  ASSERT_EQ(rows.size(), s["proposals"].get<std::size_t>() + 1);
  for (const auto& row : rows) ASSERT_EQ(row.size(), rows[0].size());
  const double threshold = s["threshold"];
  std::size_t under = 0, verified = 0, accepted = 0, wrong = 0, gated = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const bool is_under = std::stod(rows[i][column(rows, "distance")]) <= threshold;
    under += is_under;
    const std::string& v = rows[i][column(rows, "verified")];
    verified += !v.empty();
    // The drift gate's verdict: measured and not registered.
    gated += is_under && v.empty() && !rows[i][column(rows, "drift_m")].empty();
    accepted += v == "1";
    wrong += v == "1" && rows[i][column(rows, "transform_ok")] == "0";
  }
  EXPECT_EQ(under, s["under_threshold"].get<std::size_t>());
  const std::size_t stopped = s["drift_gate"].is_null() ? 0 : s["drift_gate"]["stopped"].get<std::size_t>();
  EXPECT_EQ(gated, s["verification"].get<bool>() ? stopped : 0u);
  EXPECT_EQ(verified, s["verification"].get<bool>() ? under - stopped : 0u);
  if (s["verification"].get<bool>()) {
    EXPECT_EQ(s["timings"]["verification_calls"].get<std::size_t>(), under - stopped);
  }
  EXPECT_EQ(accepted, s["accepted"].get<std::size_t>());
  EXPECT_EQ(wrong, s["wrong_transforms"].get<std::size_t>());
  EXPECT_EQ(s["radii"].size(), 2u);
  for (const auto& r : s["radii"]) {
    const auto& before = r["before_verification"];
    EXPECT_GT(r["revisits"].get<int>(), 0);  // the short route comes back to its start
    EXPECT_EQ(r["keyframes"], s["keyframes"]);
    EXPECT_EQ(before["tp"].get<std::size_t>() + before["fp"].get<std::size_t>(), under);
    EXPECT_GE(before["precision"].get<double>(), 0.0);
    EXPECT_LE(before["precision"].get<double>(), 1.0);
    EXPECT_LE(before["events_detected"].get<int>(), r["revisit_events"].get<int>());
    EXPECT_LE(r["best_f1"]["f1"].get<double>(), 1.0);
    if (s["verification"].get<bool>()) {
      const auto& after = r["after_verification"];
      EXPECT_LE(after["tp"].get<int>(), before["tp"].get<int>());
      EXPECT_EQ(after["tp"].get<std::size_t>() + after["fp"].get<std::size_t>(), accepted);
      EXPECT_LE(after["events_detected"].get<int>(), before["events_detected"].get<int>());
    } else {
      EXPECT_TRUE(r["after_verification"].is_null());
    }
    // The curve counts one more proposal per step, up to all of them.
    const Table pr = read_table(out / ("pr_R" + std::to_string(r["radius_m"].get<int>()) + ".csv"));
    ASSERT_GE(pr.size(), 2u);
    for (std::size_t i = 1; i < pr.size(); ++i) {
      EXPECT_GE(std::stod(pr[i][3]), 0.0);
      EXPECT_LE(std::stod(pr[i][3]), 1.0);
    }
    EXPECT_EQ(std::stoul(pr.back()[1]) + std::stoul(pr.back()[2]), s["proposals"].get<std::size_t>());
  }
  std::ifstream svg(out / "pr.svg");
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.rfind("<svg", 0), 0u);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
  EXPECT_NE(text.find("recall"), std::string::npos);
  EXPECT_NE(text.find("precision"), std::string::npos);
}

TEST(CliLoops, ScanContextAndEuclideanOnTheShortVineyardRoute) {
  const auto root = test::scratch_dir("cli_loops");
  const auto seq = root / "seq";
  ASSERT_EQ(test::run_command(simulate_recording(seq, "")).exit_code, 0);
  write_drifted_estimate(seq / "poses.txt", root / "est.txt");
  const std::string est = " --est " + (root / "est.txt").string();

  const auto sc = test::run_command(loops(seq, est + " --out " + (root / "sc").string()));
  ASSERT_EQ(sc.exit_code, 0) << sc.err;
  std::printf("%s", sc.out.c_str());
  EXPECT_NE(sc.out.find("at threshold 0.3"), std::string::npos) << sc.out;
  const nlohmann::json s = read_json(root / "sc" / "summary.json");
  expect_consistent(root / "sc", s);
  EXPECT_EQ(s["detector"], "sc");
  EXPECT_FALSE(s["oracle"].get<bool>());
  EXPECT_EQ(s["verifier"], "ndt-icp");
  EXPECT_FALSE(s["drift_gate"].is_null());  // Scan Context with an estimate
  // Measured (seed 1, 46 keyframes): 13 proposals under 0.3, 10 true revisits within 3 m, 4
  // accepted by NDT-ICP, all with transforms within 0.5 m and 2 deg.
  const auto& r3 = s["radii"][0];
  EXPECT_GE(r3["before_verification"]["tp"].get<int>(), 2);
  EXPECT_GE(r3["before_verification"]["events_detected"].get<int>(), 1);
  EXPECT_GE(r3["after_verification"]["tp"].get<int>(), 1);
  EXPECT_EQ(r3["after_verification"]["fp"].get<int>(), 0);
  EXPECT_GT(s["timings"]["descriptor_ms_per_keyframe"].get<double>(), 0.0);
  EXPECT_GT(s["timings"]["verification_ms_per_call"].get<double>(), 0.0);

  // The baseline on the drifting estimate (2 % and 0.5 deg/m: up to 6.7 m off here) and on the
  // ground truth, where it is an oracle and says so.
  const auto eu =
      test::run_command(loops(seq, est + " --detector euclidean --out " + (root / "eu").string()));
  ASSERT_EQ(eu.exit_code, 0) << eu.err;
  std::printf("%s", eu.out.c_str());
  const nlohmann::json e = read_json(root / "eu" / "summary.json");
  expect_consistent(root / "eu", e);
  EXPECT_EQ(e["threshold"].get<double>(), 7.0);
  EXPECT_EQ(e["distance_unit"], "m");
  EXPECT_EQ(e["verifier"], "icp");         // LeGO-LOAM's
  EXPECT_TRUE(e["drift_gate"].is_null());  // its radius is its gate
  // Measured: 20 proposals, 15 true within 3 m; the route is too short for drift to hide it.
  EXPECT_GE(e["radii"][0]["before_verification"]["tp"].get<int>(), 10);
  EXPECT_EQ(eu.err.find("oracle"), std::string::npos) << eu.err;

  const auto oracle =
      test::run_command(loops(seq, "--detector euclidean --no-verify --out " + (root / "oracle").string()));
  ASSERT_EQ(oracle.exit_code, 0) << oracle.err;
  EXPECT_NE(oracle.err.find("oracle"), std::string::npos) << oracle.err;
  EXPECT_TRUE(read_json(root / "oracle" / "summary.json")["oracle"].get<bool>());
}

TEST(CliLoops, BadInputIsOneLineNamingTheFileOrFlagAndWritesNothing) {
  const auto root = test::scratch_dir("cli_loops_bad");
  const auto seq = root / "seq";
  ASSERT_EQ(test::run_command(simulate_recording(seq, "--duration 3")).exit_code, 0);  // 3 scans
  std::ifstream in(seq / "poses.txt");
  std::string first, second;
  std::getline(in, first);
  std::getline(in, second);
  test::write_text(root / "two.txt", first + "\n" + second + "\n");
  const auto out = root / "out";

  // The same command without the fault works: every scan a keyframe, no revisit in 3 s.
  const auto ok = test::run_command(loops(seq, "--keyframe-m 0 --no-verify --out " + out.string()));
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(read_json(out / "summary.json")["keyframes"], 3);
  fs::remove_all(out);

  const std::string scans = " --scans " + seq.string() + " --out " + out.string();
  const std::string gt = test::arbor_binary() + " loops --gt " + (seq / "poses.txt").string();
  const struct {
    std::string command, expected;
  } cases[] = {
      {test::arbor_binary() + " loops --gt " + (root / "two.txt").string() + scans, "2 poses for 3 scans"},
      {gt + scans + " --est " + (root / "two.txt").string(), "two.txt"},
      {test::arbor_binary() + " loops --gt " + (root / "missing.txt").string() + scans, "missing.txt"},
      {gt + " --scans " + (root / "nowhere").string() + " --out " + out.string(), "nowhere"},
      {gt + scans + " --keyframe-m -1", "--keyframe-m"},
      {gt + scans + " --radius 3,,5", "--radius"},
      {gt + scans + " --radius 3,3", "--radius"},
      {gt + scans + " --radius 3,-5", "--radius"},
      {gt + scans + " --threshold nan", "--threshold"},
      {gt + scans + " --uniqueness-ratio 0", "--uniqueness-ratio"},
      {gt + scans + " --candidates 0", "--candidates"},
      {gt + scans + " --verify gicp", "--verify"},
  };
  for (const auto& c : cases) test::expect_bad_input(c.command, c.expected, out);
}

}  // namespace
}  // namespace arbor
