// `arbor report` at the command line: the default output, and bad inputs rejected with one line,
// exit status 2 and no report written.
#include <gtest/gtest.h>

#include "cli_expect.hpp"
#include "report_fixture.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

std::string report_cmd(const fs::path& dir, const std::string& extra = "") {
  return test::arbor_binary() + " report " + dir.string() + extra;
}

TEST(ReportCli, WritesReportHtmlIntoTheRunDirectory) {
  const fs::path dir = test::scratch_dir("report_cli_ok") / "run";
  test::write_run_dir(dir, "lego");
  const auto r = test::run_command(report_cmd(dir));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("report.html"), std::string::npos) << r.out;
  EXPECT_GT(fs::file_size(dir / "report.html"), 800000u);  // three.js alone is 850 kB
  const auto o = test::run_command(report_cmd(dir, " --out " + (dir / "elsewhere.html").string()));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_TRUE(fs::exists(dir / "elsewhere.html"));
}

TEST(ReportCli, RejectsBadRunDirectoriesWithOneLineAndWritesNothing) {
  const fs::path root = test::scratch_dir("report_cli_bad");
  const fs::path empty = root / "empty";
  fs::create_directories(empty);
  test::expect_bad_input(report_cmd(empty), "neither a run directory", empty / "report.html");
  test::expect_bad_input(report_cmd(root / "absent"), "no such directory", root / "absent" / "report.html");

  const fs::path no_traj = root / "no_traj";
  test::write_run_dir(no_traj, "loam");
  fs::remove(no_traj / "trajectory_tum.txt");
  fs::remove(no_traj / "trajectory.txt");
  test::expect_bad_input(report_cmd(no_traj), "trajectory_tum.txt: missing", no_traj / "report.html");

  const fs::path corrupt = root / "corrupt";
  test::write_run_dir(corrupt, "loam");
  test::write_text(corrupt / "summary.json", "{\"mode\": \"loam\", \"length_m\": 3");
  test::expect_bad_input(report_cmd(corrupt), "summary.json: byte", corrupt / "report.html");

  const fs::path field = root / "field";
  test::write_run_dir(field, "loam");
  nlohmann::json s = test::summary_for("loam", 1);
  s["stage_ms_mean"]["mapping"] = "slow";
  test::write_text(field / "summary.json", s.dump());
  test::expect_bad_input(report_cmd(field), "stage_ms_mean/mapping: expected a finite number",
                         field / "report.html");

  const fs::path count = root / "count";
  test::write_run_dir(count, "loam");
  test::write_text(count / "summary.json", test::summary_for("loam", 1).dump());
  nlohmann::json negative = test::summary_for("loam", 1);
  negative["loops"]["accepted"] = -3;
  test::write_text(count / "summary.json", negative.dump());
  test::expect_bad_input(report_cmd(count), "loops/accepted: expected a whole number", count / "report.html");

  const fs::path loops = root / "loops";
  test::write_run_dir(loops, "loam");
  test::write_text(loops / "loops.csv", "query,match,query_stamp_s,match_stamp_s,accepted\n7,x,1,2,1\n");
  test::expect_bad_input(report_cmd(loops), "loops.csv: line 2", loops / "report.html");

  const fs::path bad_gt = root / "bad_gt";
  test::write_run_dir(bad_gt, "loam");
  test::expect_bad_input(report_cmd(bad_gt, " --gt " + (root / "none.txt").string()),
                         "no such ground-truth file", bad_gt / "report.html");
  test::write_text(root / "short_gt.txt", "0 0 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n");
  test::expect_bad_input(report_cmd(bad_gt, " --gt " + (root / "short_gt.txt").string()), "cannot be scored",
                         bad_gt / "report.html");
}

TEST(ReportCli, ABadFileKeepsAnOlderReportUntouched) {
  const fs::path dir = test::scratch_dir("report_cli_keep") / "run";
  test::write_run_dir(dir, "loam");
  test::write_text(dir / "report.html", "old");
  test::write_text(dir / "map.pcd", "VERSION 0.7\nFIELDS x y\n");
  const auto r = test::run_command(report_cmd(dir));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("map.pcd"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_text(dir / "report.html"), "old");
}

}  // namespace
}  // namespace arbor
