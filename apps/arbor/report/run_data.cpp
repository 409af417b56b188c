#include "run_data.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "arbor/io/error.hpp"
#include "arbor/io/g2o.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/text_parse.hpp"
#include "arbor/io/trajectory_io.hpp"

namespace arbor::report {
namespace {

namespace fs = std::filesystem;

std::size_t column_of(const std::map<std::string, std::size_t>& columns, const std::string& name,
                      const fs::path& file) {
  const auto it = columns.find(name);
  if (it == columns.end())
    throw io::FormatError(file, io::at_line(1), "the header has no '" + name + "' column");
  return it->second;
}

std::size_t parse_id(std::string_view token, const fs::path& file, std::size_t line, const char* what) {
  const double v = io::parse_finite_double(token, file, line, what);
  if (v < 0.0 || v != std::floor(v) || v > 1e15)
    throw io::FormatError(file, io::at_line(line), std::string("expected a keyframe id for ") + what);
  return static_cast<std::size_t>(v);
}

/// Checks the fields the report reads, so that a corrupt summary fails here with its key named.
void check_summary(const nlohmann::json& s, const fs::path& file) {
  if (!s.is_object()) throw io::FormatError(file, "", "expected a JSON object");
  for (const char* key : {"/length_m", "/wall_time_s", "/cpu_percent"}) json_number(s, key, file);
  json_count(s, "/loops/accepted", file);
  if (!s.contains("stage_ms_mean") || !s["stage_ms_mean"].is_object() || s["stage_ms_mean"].empty())
    throw io::FormatError(file, "stage_ms_mean", "expected an object of per-stage milliseconds");
  for (const auto& [stage, ms] : s["stage_ms_mean"].items()) json_number(s, "/stage_ms_mean/" + stage, file);
}

/// Position of the trajectory pose nearest in time to `stamp_s` (within 50 ms).
std::optional<Eigen::Vector3d> position_at_stamp(const Trajectory& t, double stamp_s) {
  std::optional<Eigen::Vector3d> best;
  double best_dt = 0.05;
  for (std::size_t i = 0; i < t.stamps_s.size(); ++i) {
    const double dt = std::abs(t.stamps_s[i] - stamp_s);
    if (dt <= best_dt) {
      best_dt = dt;
      best = t.poses[i].translation();
    }
  }
  return best;
}

/// The accepted loops' end points: the pose graph's keyframe poses by id when graph.g2o is there
/// (exact), otherwise the trajectory's poses at the keyframes' stamps.
std::vector<LoopSegment> loop_segments(const RunData& run) {
  std::vector<LoopSegment> segments;
  const fs::path graph_file = run.dir / "graph.g2o";
  const bool has_graph = fs::exists(graph_file);
  backend::PoseGraph graph;
  if (has_graph) graph = io::read_g2o(graph_file);
  for (const LoopRow& l : run.loops) {
    if (!l.accepted) continue;
    if (has_graph) {
      if (!graph.contains(l.query) || !graph.contains(l.match))
        throw io::FormatError(run.dir / "loops.csv", "",
                              "loop " + std::to_string(l.query) + " -> " + std::to_string(l.match) +
                                  " names a keyframe that graph.g2o does not have");
      segments.emplace_back(graph.node(l.query).pose.translation(), graph.node(l.match).pose.translation());
      continue;
    }
    const auto q = position_at_stamp(run.trajectory, l.query_stamp_s);
    const auto m = position_at_stamp(run.trajectory, l.match_stamp_s);
    if (q && m) segments.emplace_back(*q, *m);
  }
  return segments;
}

}  // namespace

nlohmann::json read_json_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw io::FileError(file, "", "cannot open for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return nlohmann::json::parse(ss.str());
  } catch (const nlohmann::json::parse_error& e) {
    throw io::FormatError(file, "byte " + std::to_string(e.byte), "not valid JSON");
  }
}

double json_number(const nlohmann::json& j, const std::string& pointer, const fs::path& file) {
  const nlohmann::json::json_pointer p(pointer);
  const std::string key = pointer.substr(1);
  if (!j.is_object() || !j.contains(p)) throw io::FormatError(file, key, "missing");
  const nlohmann::json& v = j.at(p);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    throw io::FormatError(file, key, "expected a finite number, found " + v.dump());
  return v.get<double>();
}

std::size_t json_count(const nlohmann::json& j, const std::string& pointer, const fs::path& file) {
  const double v = json_number(j, pointer, file);
  if (v < 0.0 || v != std::floor(v) || v > 1e15)
    throw io::FormatError(file, pointer.substr(1),
                          "expected a whole number >= 0, found " + std::to_string(v));
  return static_cast<std::size_t>(v);
}

std::vector<LoopRow> read_loops_csv(const fs::path& file) {
  io::LineReader reader(file);
  std::string_view line;
  if (!reader.next(line)) throw io::FormatError(file, io::at_line(1), "empty file: expected a header");
  std::map<std::string, std::size_t> columns;
  const auto header = io::split_fields(io::trim(line), ',');
  for (std::size_t i = 0; i < header.size(); ++i) columns[std::string(io::trim(header[i]))] = i;
  const std::size_t c_query = column_of(columns, "query", file), c_match = column_of(columns, "match", file);
  const std::size_t c_qs = column_of(columns, "query_stamp_s", file);
  const std::size_t c_ms = column_of(columns, "match_stamp_s", file);
  const std::size_t c_acc = column_of(columns, "accepted", file);
  std::vector<LoopRow> rows;
  while (reader.next(line)) {
    if (io::is_blank(line)) continue;
    const std::size_t n = reader.line_number();
    const auto f = io::split_fields(io::trim(line), ',');
    if (f.size() != header.size())
      throw io::FormatError(
          file, io::at_line(n),
          "expected " + std::to_string(header.size()) + " fields, found " + std::to_string(f.size()));
    LoopRow r;
    r.query = parse_id(f[c_query], file, n, "query");
    r.match = parse_id(f[c_match], file, n, "match");
    r.query_stamp_s = io::parse_finite_double(f[c_qs], file, n, "query_stamp_s");
    r.match_stamp_s = io::parse_finite_double(f[c_ms], file, n, "match_stamp_s");
    const std::string_view acc = io::trim(f[c_acc]);
    if (acc != "0" && acc != "1" && !acc.empty())
      throw io::FormatError(file, io::at_line(n),
                            "expected 0 or 1 for accepted, found '" + std::string(acc) + "'");
    r.accepted = acc == "1";
    rows.push_back(r);
  }
  return rows;
}

Trajectory read_ground_truth(const fs::path& file, const std::optional<fs::path>& times,
                             const std::vector<fs::path>& fallback_times) {
  if (!fs::is_regular_file(file)) throw io::FileError(file, "", "no such ground-truth file");
  if (io::detect_trajectory_format(file) == io::TrajectoryFormat::Tum) return io::read_tum_trajectory(file);
  if (times) return io::read_kitti_trajectory(file, *times);  // a count mismatch is an error here
  Trajectory gt = io::read_kitti_trajectory(file);
  std::vector<fs::path> candidates = {file.parent_path() / "times.txt"};
  candidates.insert(candidates.end(), fallback_times.begin(), fallback_times.end());
  for (const fs::path& t : candidates) {
    if (!fs::is_regular_file(t)) continue;
    std::vector<double> stamps = io::read_times(t);
    if (stamps.size() != gt.size()) continue;
    gt.stamps_s = std::move(stamps);
    break;
  }
  return gt;
}

RunData load_run_dir(const fs::path& dir) {
  RunData run;
  run.dir = dir;
  if (!fs::is_directory(dir)) throw io::FileError(dir, "", "not a run directory (no such directory)");
  const fs::path summary_file = dir / "summary.json";
  if (!fs::exists(summary_file))
    throw io::FileError(summary_file, "", "missing: not a complete run directory (arbor run writes it last)");
  run.summary = read_json_file(summary_file);
  check_summary(run.summary, summary_file);
  run.mode = run.summary.contains("mode") && run.summary["mode"].is_string()
                 ? run.summary["mode"].get<std::string>()
                 : dir.filename().string();
  if (fs::exists(dir / "trajectory_tum.txt")) {
    run.trajectory_file = dir / "trajectory_tum.txt";
    run.trajectory = io::read_tum_trajectory(run.trajectory_file);
  } else if (fs::exists(dir / "trajectory.txt")) {
    run.trajectory_file = dir / "trajectory.txt";
    run.trajectory = io::read_kitti_trajectory(run.trajectory_file);
  } else {
    throw io::FileError(dir / "trajectory_tum.txt", "", "missing, and no trajectory.txt either");
  }
  if (run.trajectory.size() < 2) throw io::FormatError(run.trajectory_file, "", "fewer than 2 poses");
  if (fs::exists(dir / "loops.csv")) run.loops = read_loops_csv(dir / "loops.csv");
  run.loop_segments = loop_segments(run);
  if (fs::exists(dir / "map.pcd")) {
    run.map = io::read_pcd(dir / "map.pcd");
    run.has_map = true;
  } else if (fs::exists(dir / "map.ply")) {
    run.map = io::read_ply(dir / "map.ply");
    run.has_map = true;
  }
  return run;
}

}  // namespace arbor::report
