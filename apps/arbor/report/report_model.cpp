#include "report_model.hpp"

#include <fmt/format.h>

#include <map>
#include <stdexcept>

#include "arbor/io/error.hpp"

namespace arbor::report {
namespace {

namespace fs = std::filesystem;

std::string mode_color(const std::string& mode, std::size_t index) {
  static const std::map<std::string, std::string> known = {
      {"loam", "#d62728"}, {"lego", "#1f77b4"}, {"sc-ndt-icp", "#2ca02c"}};
  static const char* const palette[] = {"#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
  const auto it = known.find(mode);
  return it != known.end() ? it->second : palette[index % 6];
}

/// Scores the run against the ground truth as `arbor eval` and `arbor compare` do (SE(3) Umeyama
/// alignment, APE), and places its poses and loops in the ground truth's frame.
void score(ScoredRun& s, const Trajectory& gt, const std::string& gt_label) {
  Trajectory est = s.run.trajectory;
  Trajectory ref = gt;
  if (!est.has_stamps() || !ref.has_stamps()) {  // one untimed: pair by index, as evaluate() does
    est.stamps_s.clear();
    ref.stamps_s.clear();
  }
  try {
    s.eval = eval::evaluate(ref, est);
  } catch (const std::invalid_argument& e) {
    throw io::FormatError(s.run.trajectory_file, "",
                          "cannot be scored against " + gt_label + ": " + e.what());
  }
  const eval::Similarity& a = s.eval->alignment;
  s.positions.clear();
  for (const auto& T : s.run.trajectory.poses) s.positions.push_back(a.apply(T.translation()));
  for (auto& [q, m] : s.loops) {
    q = a.apply(q);
    m = a.apply(m);
  }
  const std::vector<double> along = gt.cumulative_distance_m();
  for (std::size_t k = 0; k < s.eval->matches.size(); ++k)
    s.error_curve.emplace_back(along[s.eval->matches[k].first], s.eval->ape_errors[k]);
}

std::vector<TableRow> rows_from_table1(const fs::path& file) {
  const nlohmann::json j = read_json_file(file);
  if (!j.is_object() || !j.contains("rows") || !j["rows"].is_array() || j["rows"].empty())
    throw io::FormatError(file, "rows", "expected a non-empty array of Table 1 rows");
  std::vector<TableRow> rows;
  for (std::size_t i = 0; i < j["rows"].size(); ++i) {
    const nlohmann::json& r = j["rows"][i];
    const std::string at = "/rows/" + std::to_string(i);
    if (!r.is_object() || !r.contains("algorithm") || !r["algorithm"].is_string())
      throw io::FormatError(file, at.substr(1) + "/algorithm", "missing or not a string");
    TableRow row;
    row.algorithm = r["algorithm"].get<std::string>();
    row.scene = r.contains("scene") && r["scene"].is_string() ? r["scene"].get<std::string>() : "";
    row.length_m = json_number(j, at + "/length_m", file);
    row.time_s = json_number(j, at + "/time_s", file);
    row.cpu_percent = json_number(j, at + "/cpu_percent", file);
    row.rmse_m = json_number(j, at + "/rmse_m", file);
    row.std_m = json_number(j, at + "/std_m", file);
    row.loops_accepted = json_count(j, at + "/loops_accepted", file);
    if (r.contains("map_error_m") && !r["map_error_m"].is_null())
      row.map_error_m = json_number(j, at + "/map_error_m/mean", file);
    rows.push_back(row);
  }
  return rows;
}

TableRow row_from_run(const ScoredRun& s) {
  const nlohmann::json& sum = s.run.summary;
  const fs::path file = s.run.dir / "summary.json";
  TableRow row;
  fs::path input = sum.contains("input") && sum["input"].is_string() ? sum["input"].get<std::string>() : "";
  if (input.filename().empty()) input = input.parent_path();
  row.scene = input.filename().string();
  row.algorithm = s.run.mode;
  row.length_m = json_number(sum, "/length_m", file);
  row.time_s = json_number(sum, "/wall_time_s", file);
  row.cpu_percent = json_number(sum, "/cpu_percent", file);
  row.loops_accepted = json_count(sum, "/loops/accepted", file);
  if (s.eval) {
    row.rmse_m = s.eval->paper.rmse_m;
    row.std_m = s.eval->paper.std_m;
  }
  return row;
}

/// The times.txt of the runs' input sequences (summary.json's "input"), which stamp a KITTI ground
/// truth that has no times.txt of its own, as `arbor compare` stamps it.
std::vector<fs::path> input_times(const std::vector<fs::path>& run_dirs) {
  std::vector<fs::path> out;
  for (const fs::path& dir : run_dirs) {
    if (!fs::is_regular_file(dir / "summary.json")) continue;  // load_run_dir reports it
    const nlohmann::json s = read_json_file(dir / "summary.json");
    if (s.is_object() && s.contains("input") && s["input"].is_string())
      out.push_back(fs::path(s["input"].get<std::string>()) / "times.txt");
  }
  return out;
}

}  // namespace

ReportModel build_model(const ReportInput& in) {
  if (in.run_dirs.empty()) throw io::ConfigError("report", "", "no run directory to report on");
  ReportModel m;
  m.title = in.title;
  if (in.ground_truth) {
    m.gt = read_ground_truth(*in.ground_truth, in.ground_truth_times, input_times(in.run_dirs));
    m.gt_label = in.ground_truth->string();
  } else {
    m.notes.push_back(
        "No ground truth: the trajectories are drawn as estimated (frame of the first scan), with no error "
        "plot and no RMSE / STD. Give --gt.");
  }
  for (std::size_t i = 0; i < in.run_dirs.size(); ++i) {
    ScoredRun s;
    s.run = load_run_dir(in.run_dirs[i]);
    s.color = mode_color(s.run.mode, i);
    s.loops = s.run.loop_segments;
    for (const auto& T : s.run.trajectory.poses) s.positions.push_back(T.translation());
    if (m.gt) score(s, *m.gt, m.gt_label);
    m.runs.push_back(std::move(s));
  }
  if (in.table1_json) {
    m.table = rows_from_table1(*in.table1_json);
    m.table_source = in.table1_json->string();
  } else {
    for (const auto& s : m.runs) m.table.push_back(row_from_run(s));
    m.table_source = m.gt ? "summary.json of each run, scored against " + m.gt_label + " (SE(3)-aligned APE)"
                          : "summary.json of each run";
  }
  return m;
}

}  // namespace arbor::report
