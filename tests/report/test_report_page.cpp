// The report page built from hand-made run directories: every section is there, the figures draw
// what the files hold (aligned onto the ground truth), Table 1 comes from table1.json or is
// computed, and the 3D viewer embeds the thinned map with three.js inlined.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <optional>
#include <string>

#include "arbor/io/error.hpp"
#include "report/base64.hpp"
#include "report/map_viewer.hpp"
#include "report/report.hpp"
#include "report/report_model.hpp"
#include "report_fixture.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

TEST(ReportPage, SingleRunHasEverySectionAndInlinesThreeJs) {
  const fs::path dir = test::scratch_dir("report_single") / "run";
  test::write_run_dir(dir, "sc-ndt-icp");
  const fs::path gt = dir.parent_path() / "gt.txt";
  io::write_tum_trajectory(gt, test::moved(test::ellipse_trajectory(), test::some_transform()));
  const fs::path html = report::write_report_for_dir(dir, gt);
  ASSERT_EQ(html, dir / "report.html");
  const std::string page = test::read_text(html);
  for (const char* id : {"id=\"top-view-svg\"", "id=\"error-svg\"", "id=\"timing-svg\"", "id=\"viewer\"",
                         "id=\"js-errors\"", "id=\"table1\""})
    EXPECT_EQ(test::count_of(page, id), 1u) << id;
  EXPECT_EQ(test::count_of(page, "<svg "), 3u);
  EXPECT_EQ(test::count_of(page, "<script src"), 0u);           // nothing loaded from anywhere: opens offline
  EXPECT_NE(page.find("REVISION=\"111\""), std::string::npos);  // three.min.js itself
  EXPECT_NE(page.find("exports.OrbitControls = OrbitControls"), std::string::npos);
  EXPECT_NE(page.find("window.onerror"), std::string::npos);
  EXPECT_NE(page.find("document.body.dataset.viewer = 'ready'"), std::string::npos);
  // One accepted loop of the two proposals; one computed Table 1 row named by the summary's mode.
  EXPECT_EQ(test::count_of(page, "class=\"loop\""), 1u);
  EXPECT_EQ(test::count_of(page, "class=\"table1-row\" data-algorithm=\"sc-ndt-icp\""), 1u);
  EXPECT_NE(page.find("<td>orchard_a</td><td>sc-ndt-icp</td><td>25.5</td><td>3.2</td><td>150</td>"),
            std::string::npos);
  // The estimate is the ground truth moved rigidly: aligned, its error is zero.
  EXPECT_NE(page.find("<td>0.000</td><td>0.000</td><td>1</td>"), std::string::npos);
  EXPECT_NE(page.find("2000 of 2000 points"), std::string::npos);
}

TEST(ReportModel, AlignsTrajectoriesAndLoopsOntoTheGroundTruth) {
  const fs::path dir = test::scratch_dir("report_model") / "lego";
  const Trajectory est = test::ellipse_trajectory();
  test::write_run_dir(dir, "lego", est);
  const Trajectory gt = test::moved(est, test::some_transform());
  io::write_tum_trajectory(dir.parent_path() / "gt.txt", gt);
  report::ReportInput in;
  in.run_dirs = {dir};
  in.ground_truth = dir.parent_path() / "gt.txt";
  const report::ReportModel m = report::build_model(in);
  ASSERT_EQ(m.runs.size(), 1u);
  const report::ScoredRun& s = m.runs[0];
  ASSERT_EQ(s.positions.size(), gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i)
    EXPECT_LT((s.positions[i] - gt.poses[i].translation()).norm(), 1e-5) << i;
  // The accepted loop joins keyframes 7 and 1, the poses 35 and 5, in the ground truth's frame.
  ASSERT_EQ(s.loops.size(), 1u);
  EXPECT_LT((s.loops[0].first - gt.poses[35].translation()).norm(), 1e-5);
  EXPECT_LT((s.loops[0].second - gt.poses[5].translation()).norm(), 1e-5);
  // The error curve runs along the ground truth's distance.
  const std::vector<double> along = gt.cumulative_distance_m();
  ASSERT_EQ(s.error_curve.size(), gt.size());
  EXPECT_NEAR(s.error_curve.back().x(), along.back(), 1e-9);
  for (const auto& e : s.error_curve) EXPECT_LT(e.y(), 1e-5);
}

TEST(ReportModel, ErrorCurveShowsAnOffsetOfPartOfTheRun) {
  const fs::path dir = test::scratch_dir("report_offset") / "loam";
  Trajectory est = test::ellipse_trajectory();
  test::write_run_dir(dir, "loam", est);
  Trajectory gt = est;
  for (std::size_t i = 20; i < 24; ++i) gt.poses[i].translation().x() += 1.0;  // four poses off by 1 m
  io::write_tum_trajectory(dir.parent_path() / "gt.txt", gt);
  report::ReportInput in;
  in.run_dirs = {dir};
  in.ground_truth = dir.parent_path() / "gt.txt";
  const report::ReportModel m = report::build_model(in);
  const auto& curve = m.runs[0].error_curve;
  std::size_t worst = 0;
  for (std::size_t i = 0; i < curve.size(); ++i)
    if (curve[i].y() > curve[worst].y()) worst = i;
  EXPECT_GE(worst, 20u);
  EXPECT_LT(worst, 24u);
  EXPECT_GT(curve[worst].y(), 0.5);
  ASSERT_TRUE(m.table[0].rmse_m.has_value());
  EXPECT_NEAR(*m.table[0].rmse_m, m.runs[0].eval->paper.rmse_m, 1e-12);
  EXPECT_GT(*m.table[0].rmse_m, 0.1);
}

TEST(ReportModel, KittiGroundTruthIsStampedByTheRunsInputLikeCompareDoes) {
  // A run of the first 36 of 40 scans (compare --max-frames 36) against the whole KITTI ground truth,
  // which has no times.txt beside it: the input sequence's times.txt stamps it.
  const fs::path root = test::scratch_dir("report_kitti_gt");
  const Trajectory full = test::ellipse_trajectory(40);
  Trajectory first = full;
  first.poses.resize(36);
  first.stamps_s.resize(36);
  test::write_run_dir(root / "run", "loam", first);
  nlohmann::json s = test::summary_for("loam", 1);
  s["input"] = (root / "seq").string();
  test::write_text(root / "run" / "summary.json", s.dump());
  fs::create_directories(root / "seq");
  io::write_times(root / "seq" / "times.txt", full.stamps_s);
  fs::create_directories(root / "gt");
  io::write_kitti_trajectory(root / "gt" / "poses.txt", test::moved(full, test::some_transform()));
  report::ReportInput in;
  in.run_dirs = {root / "run"};
  in.ground_truth = root / "gt" / "poses.txt";
  const report::ReportModel m = report::build_model(in);
  ASSERT_TRUE(m.runs[0].eval.has_value());
  EXPECT_EQ(m.runs[0].eval->matched, 36u);
  EXPECT_LT(m.runs[0].eval->ape.max, 1e-5);

  // Without the input's stamps the two cannot be paired (36 poses against 40, untimed) ...
  s["input"] = (root / "elsewhere").string();
  test::write_text(root / "run" / "summary.json", s.dump());
  EXPECT_THROW(report::build_model(in), io::FormatError);
  // ... unless the stamps are given, as compare's --gt-times.
  in.ground_truth_times = root / "seq" / "times.txt";
  EXPECT_EQ(report::build_model(in).runs[0].eval->matched, 36u);
}

TEST(ReportPage, CompareDirTakesModesAndGroundTruthFromTable1) {
  const fs::path root = test::scratch_dir("report_compare");
  const Trajectory est = test::ellipse_trajectory();
  test::write_run_dir(root / "lego", "lego", est);
  test::write_run_dir(root / "sc-ndt-icp", "sc-ndt-icp", est);
  io::write_tum_trajectory(root / "gt.txt", test::moved(est, test::some_transform()));
  const auto row = [](const std::string& mode, double rmse, double std_m) {
    return nlohmann::json{
        {"scene", "vineyard_b"}, {"algorithm", mode},    {"length_m", 61.24},
        {"time_s", 19.9},        {"cpu_percent", 162.0}, {"rmse_m", rmse},
        {"std_m", std_m},        {"loops_accepted", 47}, {"map_error_m", {{"mean", 0.249}}}};
  };
  const nlohmann::json table = {{"scene", "vineyard_b"},
                                {"ground_truth", (root / "gt.txt").string()},
                                {"rows", {row("sc-ndt-icp", 0.1, 0.03), row("lego", 0.2, 0.04)}}};
  test::write_text(root / "table1.json", table.dump());
  const report::ReportInput in = report::report_input_for_dir(root);
  ASSERT_EQ(in.run_dirs.size(), 2u);
  EXPECT_EQ(in.run_dirs[0].filename(), "sc-ndt-icp");  // table1.json's order
  ASSERT_TRUE(in.ground_truth.has_value());
  EXPECT_EQ(*in.ground_truth, root / "gt.txt");
  const fs::path html = report::write_report_for_dir(root, {}, root / "out.html");
  const std::string page = test::read_text(html);
  EXPECT_EQ(test::count_of(page, "class=\"table1-row\""), 2u);
  EXPECT_NE(
      page.find("<td>vineyard_b</td><td>sc-ndt-icp</td><td>61.2</td><td>19.9</td><td>162</td><td>0.100</td>"
                "<td>0.030</td><td>47</td><td>-50.0 %</td><td>-25.0 %</td><td>0.249</td>"),
      std::string::npos);
  EXPECT_EQ(test::count_of(page, "class=\"loop\""), 2u);  // one per mode
  EXPECT_EQ(test::count_of(page, "class=\"trajectory\""), 2u);
  EXPECT_EQ(test::count_of(page, "class=\"gt\""), 1u);
}

TEST(ReportPage, CompareDirWithoutTable1FindsModeFoldersInThePapersOrder) {
  const fs::path root = test::scratch_dir("report_modes");
  for (const char* mode : {"sc-ndt-icp", "custom", "loam", "lego"}) test::write_run_dir(root / mode, mode);
  const report::ReportInput in = report::report_input_for_dir(root);
  ASSERT_EQ(in.run_dirs.size(), 4u);
  EXPECT_EQ(in.run_dirs[0].filename(), "loam");
  EXPECT_EQ(in.run_dirs[1].filename(), "lego");
  EXPECT_EQ(in.run_dirs[2].filename(), "sc-ndt-icp");
  EXPECT_EQ(in.run_dirs[3].filename(), "custom");
  EXPECT_FALSE(in.ground_truth.has_value());
  const std::string page = report::build_report_html(in);
  EXPECT_EQ(test::count_of(page, "class=\"table1-row\""), 4u);
  EXPECT_EQ(test::count_of(page, "<td>-</td><td>-</td>"), 4u);  // no ground truth: no RMSE, STD
  EXPECT_NE(page.find("No ground truth"), std::string::npos);
}

// The base64 text of the page's JSON string field "key", when it is one. (Not std::regex: libstdc++
// matches a repetition by recursion, one stack frame per character, and a map of a few thousand
// points overflowed the stack under AddressSanitizer.)
std::optional<std::string> base64_field(const std::string& html, const std::string& key) {
  const std::string open = "\"" + key + "\":\"";
  const std::size_t start = html.find(open);
  if (start == std::string::npos) return std::nullopt;
  const std::size_t first = start + open.size(), end = html.find('"', first);
  if (end == std::string::npos) return std::nullopt;
  std::string text = html.substr(first, end - first);
  const bool base64 = std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/' || c == '=';
  });
  if (!base64) return std::nullopt;
  return text;
}

TEST(ReportViewer, EmbedsTheThinnedMapAsBase64Floats) {
  const PointCloud map = test::slope_map(2000);
  report::ViewerInput v;
  v.map = &map;
  v.map_label = "lego";
  v.max_points = 500;
  v.three_dir = report::default_three_js_dir();
  v.tracks.push_back({"lego", "#1f77b4", {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()}});
  const std::string html = report::viewer_html(v);
  EXPECT_NE(html.find("500 of 2000 points"), std::string::npos);
  const std::optional<std::string> points = base64_field(html, "points");
  ASSERT_TRUE(points);
  EXPECT_EQ(points->size(), 4 * ((500 * 12 + 2) / 3));  // 500 x, y, z float32
  const std::optional<std::string> intensity = base64_field(html, "intensity");
  ASSERT_TRUE(intensity);
  EXPECT_EQ(intensity->size(), 4 * ((500 + 2) / 3));  // one byte per point
}

TEST(ReportViewer, WithoutThreeJsThePageSaysSoInsteadOfAViewer) {
  const fs::path dir = test::scratch_dir("report_no_three") / "run";
  test::write_run_dir(dir, "loam");
  report::ReportInput in = report::report_input_for_dir(dir);
  in.three_js_dir = dir / "nowhere";
  report::write_report(in, dir / "r.html");
  const std::string page = test::read_text(dir / "r.html");
  EXPECT_NE(page.find("No 3D viewer: three.js was not found"), std::string::npos);
  EXPECT_EQ(page.find("REVISION"), std::string::npos);
  EXPECT_EQ(test::count_of(page, "<svg "), 2u);  // no ground truth: top view and timing
}

TEST(ReportEncoding, Base64MatchesRfc4648Vectors) {
  const auto b64 = [](const std::string& s) { return report::base64_encode(s.data(), s.size()); };
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("foob"), "Zm9vYg==");
  EXPECT_EQ(b64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
  const unsigned char high[] = {0xff, 0xfe, 0x00};
  EXPECT_EQ(report::base64_encode(high, 3), "//4A");
}

TEST(ReportEncoding, ScriptSafeBreaksEveryClosingScriptTag) {
  EXPECT_EQ(report::script_safe("a=\"</script>\";b=\"</SCRIPT \";c=1</2"),
            "a=\"<\\/script>\";b=\"<\\/SCRIPT \";c=1</2");
}

}  // namespace
}  // namespace arbor
