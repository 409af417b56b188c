// `arbor compare` end to end on the simulated short vineyard route: the three modes of the paper's
// Table 1 on one recording, their outputs, and the loops each accepted checked against the ground
// truth: a loop whose transform is off would bend the map, and none may be.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "arbor/backend/pose_graph.hpp"
#include "arbor/io/g2o.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "cli_expect.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

std::vector<std::map<std::string, std::string>> read_csv(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) header.push_back(cell);
  }
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size(); ++i) std::getline(ss, row[header[i]], ',');
    rows.push_back(row);
  }
  return rows;
}

std::vector<double> read_times(const fs::path& file) {
  std::ifstream in(file);
  std::vector<double> t;
  for (double v; in >> v;) t.push_back(v);
  return t;
}

std::size_t frame_at(const std::vector<double>& times, double stamp) {
  for (std::size_t i = 0; i < times.size(); ++i)
    if (std::abs(times[i] - stamp) < 1e-4) return i;
  ADD_FAILURE() << "no frame at " << stamp;
  return 0;
}

struct LoopCheck {
  int accepted = 0, wrong = 0;
  double worst_m = 0.0, worst_deg = 0.0;
};

// Every accepted loop's transform against the ground-truth relative pose of its two scans.
LoopCheck check_loops(const fs::path& dir, const Trajectory& gt, const std::vector<double>& times) {
  LoopCheck c;
  for (const auto& row : read_csv(dir / "loops.csv")) {
    if (row.at("accepted") != "1") continue;
    ++c.accepted;
    const std::size_t q = frame_at(times, std::stod(row.at("query_stamp_s")));
    const std::size_t m = frame_at(times, std::stod(row.at("match_stamp_s")));
    const Eigen::Isometry3d truth = gt.poses[m].inverse() * gt.poses[q];
    const Eigen::Vector3d t(std::stod(row.at("x")), std::stod(row.at("y")), std::stod(row.at("z")));
    const double yaw = std::stod(row.at("yaw_deg")) * M_PI / 180.0;
    const double truth_yaw = std::atan2(truth.linear()(1, 0), truth.linear()(0, 0));
    const double err_m = (t - truth.translation()).norm();
    const double err_deg = std::abs(std::remainder(yaw - truth_yaw, 2.0 * M_PI)) * 180.0 / M_PI;
    c.worst_m = std::max(c.worst_m, err_m);
    c.worst_deg = std::max(c.worst_deg, err_deg);
    c.wrong += err_m > 0.5 || err_deg > 2.0;
  }
  return c;
}

TEST(CliCompare, ThreeModesOnTheShortVineyardRoute) {
  const auto root = test::scratch_dir("cli_compare");
  const auto seq = root / "seq";
  // With world.ply, which compare scores each map against.
  ASSERT_EQ(test::run_command(test::arbor_binary() + " simulate --scene vineyard --route short --out " +
                              seq.string())
                .exit_code,
            0);
  const auto out = root / "out";
  const auto r = test::run_command(test::arbor_binary() + " compare " + seq.string() + " --gt " +
                                   (seq / "poses.txt").string() + " --out " + out.string() + " --report");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::printf("%s", r.out.c_str());
  // --report: the page of all three modes (its content is tested in tests/report).
  EXPECT_NE(r.out.find("report: " + (out / "report.html").string()), std::string::npos);
  {
    std::ifstream page(out / "report.html");
    const std::string html((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
    for (const char* mode : {"loam", "lego", "sc-ndt-icp"}) EXPECT_NE(html.find(mode), std::string::npos);
    EXPECT_NE(html.find("data-viewer"), std::string::npos);
  }
  EXPECT_NE(r.out.find("| Scene | Algorithm | Length (m) | Time (s) | CPU Rate (%) | RMSE (m) | STD (m)"),
            std::string::npos);

  std::ifstream in(out / "table1.json");
  const nlohmann::json table = nlohmann::json::parse(in);
  ASSERT_EQ(table["rows"].size(), 3u);
  const Trajectory gt = io::read_kitti_trajectory(seq / "poses.txt");
  const std::vector<double> times = read_times(seq / "times.txt");
  std::map<std::string, nlohmann::json> rows;
  for (const auto& row : table["rows"]) rows[row["algorithm"].get<std::string>()] = row;
  for (const std::string mode : {"loam", "lego", "sc-ndt-icp"}) {
    ASSERT_TRUE(rows.count(mode)) << mode;
    const nlohmann::json& row = rows[mode];
    const auto dir = out / mode;
    for (const char* f : {"trajectory.txt", "trajectory_tum.txt", "odometry.txt", "map.pcd", "map.ply",
                          "graph.g2o", "loops.csv", "summary.json", "config.yaml"})
      EXPECT_TRUE(fs::exists(dir / f)) << mode << " " << f;
    EXPECT_EQ(io::read_kitti_trajectory(dir / "trajectory.txt").size(), gt.size()) << mode;
    // The length is the estimate's path, close to the ground truth's 60 m.
    EXPECT_NEAR(row["length_m"].get<double>(), gt.length_m(), 0.1 * gt.length_m()) << mode;
    EXPECT_GT(row["time_s"].get<double>(), 0.0);
    EXPECT_GT(row["cpu_percent"].get<double>(), 0.0);
    // Measured: 5.5-6.1 cm in every mode; the short route drifts too little for loops to matter
    // much, so this only guards against a loop that wrecks the trajectory.
    EXPECT_LT(row["rmse_m"].get<double>(), 0.15) << mode;
    // Measured: 0.25 m in every mode, mostly the spacing of the world sample and the map's voxels.
    ASSERT_TRUE(row["map_error_m"].is_object()) << mode;
    EXPECT_GT(row["map_error_m"]["mean"].get<double>(), 0.0);
    EXPECT_LT(row["map_error_m"]["mean"].get<double>(), 0.5) << mode;
    EXPECT_GT(row["map_error_m"]["points"].get<std::size_t>(), 10000u);
    const backend::PoseGraph graph = io::read_g2o(dir / "graph.g2o");
    EXPECT_EQ(graph.size(), row["summary"]["keyframes"].get<std::size_t>()) << mode;
    const LoopCheck loops = check_loops(dir, gt, times);
    std::printf("%s: %d loops accepted, %d wrong, worst %.3f m / %.2f deg\n", mode.c_str(), loops.accepted,
                loops.wrong, loops.worst_m, loops.worst_deg);
    EXPECT_EQ(loops.accepted, row["loops_accepted"].get<int>()) << mode;
    std::size_t loop_edges = 0;
    for (const auto& e : graph.edges()) loop_edges += e.kind == backend::EdgeKind::Loop;
    EXPECT_EQ(loop_edges, static_cast<std::size_t>(loops.accepted)) << mode;
    if (mode == "loam") {
      EXPECT_EQ(loops.accepted, 0);
    }
    if (mode == "sc-ndt-icp") {
      EXPECT_GE(loops.accepted, 1);
      EXPECT_EQ(loops.wrong, 0);
    }
  }
}

TEST(CliCompare, SceneNameFromADirectoryWithATrailingSlash) {
  const auto root = test::scratch_dir("cli_compare_scene");
  const auto seq = root / "vineyard_seq";
  ASSERT_EQ(test::run_command(test::arbor_binary() +
                              " simulate --route short --duration 1 --no-world --out " + seq.string())
                .exit_code,
            0);
  const auto r =
      test::run_command(test::arbor_binary() + " compare " + seq.string() + "/ --gt " +
                        (seq / "poses.txt").string() + " --modes loam --out " + (root / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| vineyard_seq | loam |"), std::string::npos) << r.out;
}

TEST(CliCompare, BadInputIsOneLineAndRunsNothing) {
  const auto root = test::scratch_dir("cli_compare_bad");
  const auto seq = root / "seq";
  ASSERT_EQ(test::run_command(test::arbor_binary() +
                              " simulate --route short --duration 1 --no-world --out " + seq.string())
                .exit_code,
            0);
  const auto out = root / "out";
  // The ground truth 1000 s later than the scans, as TUM.
  std::string late;
  const Trajectory gt = io::read_kitti_trajectory(seq / "poses.txt");
  for (std::size_t i = 0; i < gt.size(); ++i) late += std::to_string(1000.0 + 0.1 * i) + " 0 0 0 0 0 0 1\n";
  test::write_text(root / "late.txt", late);
  test::write_text(root / "empty.ply",
                   "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty "
                   "float z\nend_header\n");
  const std::string base = test::arbor_binary() + " compare " + seq.string() + " --out " + out.string();
  const struct {
    std::string args, expected;
  } cases[] = {
      {" --gt " + (root / "missing.txt").string(), "missing.txt"},
      {" --gt " + (seq / "poses.txt").string() + " --modes loam,slam", "slam"},
      {" --gt " + (seq / "poses.txt").string() + " --modes loam,loam", "twice"},
      {" --gt " + (seq / "poses.txt").string() + " --max-frames 2", "3 needed"},
      {" --gt " + (root / "late.txt").string(), "3 needed"},  // stamps in another time base
      {" --gt " + (seq / "poses.txt").string() + " --world " + (root / "empty.ply").string(), "no points"},
  };
  for (const auto& c : cases) test::expect_bad_input(base + c.args, c.expected, out);
}

}  // namespace
}  // namespace arbor
