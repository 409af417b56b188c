// `arbor run` on a simulated recording damaged the ways a field recording gets damaged: empty and
// near-empty scans, a stretch of ground-only scans, NaN points, a corrupt file, dropped frames, a
// repeated stamp, a clock jump and a scan from another sensor. The run must go on, skip what cannot
// be used (counted by reason in summary.json), and stay about as accurate as on the clean recording.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "arbor/eval/ape.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "json_support.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

constexpr double kJumpS = 30.0;  // the clock jump added to every stamp from kJumpAt on
constexpr std::size_t kJumpAt = 65;

// Simulated once for the whole suite: 8 s of the short route (80 OS1-64 scans) and 1 s of VLP-16.
const fs::path& recordings() {
  static const fs::path root = [] {
    const fs::path dir = test::scratch_dir("cli_run_degenerate_sim");
    for (const auto& [name, args] : {std::pair<std::string, std::string>{"os1", "--duration 8"},
                                     {"vlp", "--duration 1 --sensor vlp-16"}}) {
      const auto r =
          test::run_command(test::arbor_binary() + " simulate --route short --format pcd --no-world " + args +
                            " --out " + (dir / name).string());
      EXPECT_EQ(r.exit_code, 0) << r.err;
    }
    return dir;
  }();
  return root;
}

std::string scan_name(std::size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "%06zu.pcd", i);
  return name;
}

// Scan i of a simulator recording.
fs::path scan_file(const fs::path& rec, std::size_t i) { return rec / "pcd" / scan_name(i); }

PointCloud subset(const PointCloud& c, const std::vector<std::size_t>& keep) {
  PointCloud out;
  out.stamp_s = c.stamp_s;
  for (std::size_t i : keep) out.push_back_from(c, i);
  out.width = static_cast<std::uint32_t>(out.points.size());
  out.height = 1;
  return out;
}

// The ground under the sensor alone (mounted 1 m up): a scan with nothing to register x, y, yaw on.
PointCloud ground_only(const PointCloud& c) {
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c.points[i].z() < -0.8f) keep.push_back(i);
  return subset(c, keep);
}

struct Damaged {
  fs::path dir;
  std::vector<std::size_t> source;  ///< per scan of the damaged sequence, the clean scan it was
  std::vector<double> stamps_s;
};

// Scan number n of a plain scan directory (times.txt beside the scans).
void write_scan(const fs::path& dir, std::size_t n, const PointCloud& cloud) {
  io::write_pcd(dir / scan_name(n), cloud, io::PcdEncoding::BinaryCompressed);
}

Damaged damaged_sequence(const fs::path& out) {
  const fs::path os1 = recordings() / "os1";
  const std::vector<double> times = io::read_times(os1 / "times.txt");
  Damaged d{out, {}, {}};
  fs::create_directories(out);
  std::size_t n = 0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (i >= 50 && i < 55) continue;  // five dropped frames: a 0.6 s gap
    PointCloud scan = io::read_pcd(scan_file(os1, i));
    double stamp = times[i] + (i >= kJumpAt ? kJumpS : 0.0);
    if (i == 10) scan = subset(scan, {});                           // empty
    if (i == 20) scan = subset(scan, {0, 1, 2, 3, 4, 5, 6, 7, 8});  // too few points
    if (i >= 30 && i < 36) scan = ground_only(scan);                // featureless stretch
    if (i == 40)
      for (std::size_t k = 0; k < scan.size(); k += 7)
        scan.points[k].x() = std::numeric_limits<float>::quiet_NaN();
    if (i == 60) stamp = d.stamps_s.back();                                // repeated stamp
    if (i == 70) scan = io::read_pcd(scan_file(recordings() / "vlp", 5));  // another sensor
    if (i == 45) {
      test::write_text(out / scan_name(n), "# .PCD v0.7\nFIELDS x y\ngarbage\n");
    } else {
      write_scan(out, n, scan);
    }
    d.source.push_back(i);
    d.stamps_s.push_back(stamp);
    ++n;
  }
  io::write_times(out / "times.txt", d.stamps_s);
  return d;
}

using test::read_json;

// APE (SE3-aligned RMSE) of a run's trajectory against the simulator's ground truth, pairing each
// pose with the clean scan it came from (by stamp, undoing the clock jump).
double ape_rmse(const fs::path& run, const std::vector<double>& clean_times,
                const std::vector<double>& stamps, const std::vector<std::size_t>& source) {
  const Trajectory gt = io::read_tum_trajectory(recordings() / "os1" / "poses_tum.txt");
  const Trajectory est = io::read_tum_trajectory(run / "trajectory_tum.txt");
  std::map<long long, std::size_t> by_stamp;  // damaged stamp (µs) -> clean index
  for (std::size_t k = 0; k < stamps.size(); ++k) by_stamp[std::llround(stamps[k] * 1e6)] = source[k];
  std::vector<Eigen::Isometry3d> g, e;
  for (std::size_t k = 0; k < est.size(); ++k) {
    const auto it = by_stamp.find(std::llround(est.stamps_s[k] * 1e6));
    EXPECT_NE(it, by_stamp.end()) << "pose at " << est.stamps_s[k] << " s is not from a scan";
    if (it == by_stamp.end()) continue;
    EXPECT_NEAR(gt.stamps_s[it->second], clean_times[it->second], 1e-6);
    g.push_back(gt.poses[it->second]);
    e.push_back(est.poses[k]);
  }
  return eval::compute_ape(g, e, eval::Alignment::SE3).stats.rmse;
}

TEST(CliRunDegenerate, SkipsBadScansCountsThemAndStaysAccurate) {
  const fs::path root = test::scratch_dir("cli_run_degenerate");
  const fs::path os1 = recordings() / "os1";
  const std::vector<double> clean_times = io::read_times(os1 / "times.txt");
  const auto clean = test::run_command(test::arbor_binary() + " run " + os1.string() + " --mode loam --out " +
                                       (root / "clean").string());
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_EQ(clean.out.find("skipped"), std::string::npos) << clean.out;

  const Damaged d = damaged_sequence(root / "seq");
  const auto r = test::run_command(test::arbor_binary() + " run " + d.dir.string() + " --mode loam --out " +
                                   (root / "damaged").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("5 skipped"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find(scan_name(45) + ":"), std::string::npos) << "the corrupt file is named: " << r.err;

  const auto s = read_json(root / "damaged" / "summary.json");
  const auto& k = s["skipped"];
  EXPECT_EQ(k["empty"], 1) << s.dump();
  EXPECT_EQ(k["too_few_points"], 1);
  EXPECT_EQ(k["unreadable"], 1);
  EXPECT_EQ(k["stamp_not_increasing"], 1);
  EXPECT_EQ(k["wrong_sensor"], 1);
  EXPECT_EQ(k["non_finite"], 0);
  EXPECT_EQ(k["total"], 5);
  EXPECT_FALSE(s["interrupted"].get<bool>());
  // Skipped scans get no pose: one per scan that was processed.
  const std::size_t kept = d.source.size() - 5;
  EXPECT_EQ(s["frames"], kept);
  const Trajectory est = io::read_tum_trajectory(root / "damaged" / "trajectory_tum.txt");
  ASSERT_EQ(est.size(), kept);
  for (const auto& T : est.poses) ASSERT_TRUE(T.matrix().allFinite());

  // The skipped scans leave no pose behind: the repeated stamp's pose is the one of scan 59.
  std::vector<double> stamps;
  std::vector<std::size_t> source;
  for (std::size_t j = 0; j < d.source.size(); ++j) {
    const std::size_t i = d.source[j];
    if (i == 10 || i == 20 || i == 45 || i == 60 || i == 70) continue;
    stamps.push_back(d.stamps_s[j]);
    source.push_back(i);
  }
  const double clean_ape = ape_rmse(root / "clean", clean_times, clean_times, [&] {
    std::vector<std::size_t> all(clean_times.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    return all;
  }());
  const double damaged_ape = ape_rmse(root / "damaged", clean_times, stamps, source);
  std::cout << "APE RMSE clean " << clean_ape << " m, damaged " << damaged_ape << " m\n";
  EXPECT_LT(damaged_ape, 1.5 * clean_ape + 0.01);  // measured: 0.015 m clean, 0.019 m damaged
}

// Warnings are one line per distinct problem, not one per scan: 30 empty scans give a handful.
TEST(CliRunDegenerate, WarningsAreRateLimited) {
  const fs::path root = test::scratch_dir("cli_run_degenerate_warn");
  const fs::path os1 = recordings() / "os1";
  const std::vector<double> times = io::read_times(os1 / "times.txt");
  const fs::path seq = root / "seq";
  fs::create_directories(seq);
  std::vector<double> stamps;
  for (std::size_t i = 0; i < 40; ++i) {
    PointCloud scan = io::read_pcd(scan_file(os1, i));
    if (i >= 5 && i < 35) scan = subset(scan, {});
    write_scan(seq, i, scan);
    stamps.push_back(times[i]);
  }
  io::write_times(seq / "times.txt", stamps);
  const auto r = test::run_command(test::arbor_binary() + " run " + seq.string() + " --mode loam --out " +
                                   (root / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_json(root / "out" / "summary.json")["skipped"]["empty"], 30);
  std::size_t lines = 0, empty_lines = 0;
  for (std::size_t p = 0, q; (q = r.err.find('\n', p)) != std::string::npos; p = q + 1) {
    ++lines;
    if (r.err.substr(p, q - p).find("empty") != std::string::npos) ++empty_lines;
  }
  EXPECT_GE(empty_lines, 1u) << r.err;
  EXPECT_LE(empty_lines, 4u) << r.err;
  EXPECT_LT(lines, 12u) << r.err;
}

// The totals line of a held-back warning carries its last message whole: its figures and the
// digits of the sensor's name, not the message with every digit taken out (issue 18).
TEST(CliRunDegenerate, TheTotalsOfAHeldBackWarningKeepItsFigures) {
  const fs::path root = test::scratch_dir("cli_run_degenerate_totals");
  const auto r = test::run_command(test::arbor_binary() + " run " + (recordings() / "os1").string() +
                                   " --sensor hdl-64e --max-frames 15 --out " + (root / "out").string());
  EXPECT_NE(r.exit_code, 0);  // no scan fits: nothing to run
  const std::size_t at = r.err.find("times in all, the last at frame ");
  ASSERT_NE(at, std::string::npos) << r.err;
  const std::string line = r.err.substr(at, r.err.find('\n', at) - at);
  EXPECT_NE(line.find("not a hdl-64e scan"), std::string::npos) << line;
  EXPECT_NE(line.find("arbor sensor fit"), std::string::npos) << line;  // and how to get a sensor that fits
  EXPECT_NE(line.find_first_of("0123456789", line.find("scan: ")), std::string::npos) << line;
}

}  // namespace
}  // namespace arbor
