// `arbor compare`: the paper's Table 1. Runs the pipeline in each mode on the same recording, scores
// each trajectory against the ground truth (SE(3)-aligned APE: the paper's RMSE and STD, eq. 7-8),
// and prints and writes the table with the reductions against LeGO-LOAM.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "arbor/eval/association.hpp"
#include "arbor/eval/evaluate.hpp"
#include "arbor/eval/map_error.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/pipeline/slam_config.hpp"
#include "commands.hpp"
#include "json_file.hpp"
#include "report/report.hpp"
#include "scan_input.hpp"
#include "slam_run.hpp"

namespace arbor::cli {
namespace {

namespace fs = std::filesystem;

struct CompareOptions {
  std::string input, topic, gt, gt_times, out, modes = "loam,lego,sc-ndt-icp", sensor = "os1-64", config_file;
  bool report = false;
  std::string scene;  ///< the table's Scene column; default: the recording folder's name
  std::string world;  ///< a dense sample of the true surfaces; default: INPUT/world.ply when present
  bool sensor_given = false;
  std::string frontend;  ///< --frontend: lego or dense (empty: the config's)
  std::size_t max_frames = 0;
  LoopFlags loops;
};

struct Row {
  std::string mode;
  double length_m = 0.0, time_s = 0.0, cpu_percent = 0.0, rmse_m = 0.0, std_m = 0.0;
  std::size_t loops_accepted = 0;
  std::optional<eval::MapError> map_error;  ///< of the map against the true surfaces
};

std::vector<std::string> parse_modes(const std::string& text) {
  std::vector<std::string> modes;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string m = text.substr(start, comma == std::string::npos ? comma : comma - start);
    const auto& known = pipeline::slam_modes();
    if (std::find(known.begin(), known.end(), m) == known.end())
      throw io::ConfigError("--modes", "", "unknown mode '" + m + "' (loam, lego, sc-ndt-icp)");
    if (std::find(modes.begin(), modes.end(), m) != modes.end())
      throw io::ConfigError("--modes", "", "mode '" + m + "' is given twice");
    modes.push_back(m);
    if (comma == std::string::npos) return modes;
    start = comma + 1;
  }
}

/// The ground truth with one stamp per pose: TUM files carry theirs, KITTI files take --gt-times or
/// the recording's times.txt.
Trajectory read_ground_truth(const CompareOptions& o, const io::ScanSource& seq) {
  if (io::detect_trajectory_format(o.gt) == io::TrajectoryFormat::Tum) return io::read_tum_trajectory(o.gt);
  if (!o.gt_times.empty()) return io::read_kitti_trajectory(o.gt, fs::path(o.gt_times));
  Trajectory gt = io::read_kitti_trajectory(o.gt);
  if (!seq.has_times())
    throw io::ConfigError(
        "--gt-times", "",
        "the KITTI ground truth has no stamps and " + seq.name() + " no times.txt: give --gt-times");
  if (gt.size() != seq.size())
    throw io::FormatError(o.gt, "",
                          fmt::format("{} poses for {} scans in {}", gt.size(), seq.size(), seq.name()));
  gt.stamps_s.clear();
  for (std::size_t i = 0; i < seq.size(); ++i) gt.stamps_s.push_back(seq.stamp_s(i));
  return gt;
}

std::string reduction(double value, const std::optional<Row>& lego, double Row::*field) {
  if (!lego) return "";
  const double base = (*lego).*field;
  if (!(base > 0.0)) return "";
  return fmt::format("{:+.1f} %", 100.0 * (value - base) / base);
}

std::string markdown_table(const std::string& scene, const std::vector<Row>& rows) {
  std::optional<Row> lego;
  for (const Row& r : rows)
    if (r.mode == "lego") lego = r;
  std::string s =
      "| Scene | Algorithm | Length (m) | Time (s) | CPU Rate (%) | RMSE (m) | STD (m) | loops | RMSE vs "
      "lego "
      "| STD vs lego | map error (m) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows)
    s += fmt::format("| {} | {} | {:.1f} | {:.1f} | {:.0f} | {:.3f} | {:.3f} | {} | {} | {} | {} |\n", scene,
                     r.mode, r.length_m, r.time_s, r.cpu_percent, r.rmse_m, r.std_m, r.loops_accepted,
                     reduction(r.rmse_m, lego, &Row::rmse_m), reduction(r.std_m, lego, &Row::std_m),
                     r.map_error ? fmt::format("{:.3f}", r.map_error->mean_m) : std::string("-"));
  return s;
}

/// The scans to be run must be scorable: at least 3 of their stamps within 10 ms of a ground-truth
/// pose (what evaluate() pairs), the first one among them (the map's anchor). Checked before any
/// mode runs.
void check_stamps_overlap(const CompareOptions& o, const io::ScanSource& seq, const Trajectory& gt) {
  const std::size_t frames = o.max_frames > 0 ? std::min(o.max_frames, seq.size()) : seq.size();
  Trajectory scans;
  for (std::size_t i = 0; i < frames; ++i) {
    scans.stamps_s.push_back(seq.stamp_s(i));
    scans.poses.push_back(Eigen::Isometry3d::Identity());
  }
  const auto pairs = eval::associate_trajectories(gt, scans);
  if (pairs.size() < 3)
    throw io::ConfigError(
        "--gt", o.gt,
        fmt::format("only {} of the {} scans to run have a ground-truth pose within 10 ms (3 "
                    "needed): another time base, or the wrong --gt-times?",
                    pairs.size(), frames));
  bool first_found = false;
  for (const auto& p : pairs) first_found = first_found || p.second == 0;
  if (!first_found)
    throw io::ConfigError("--gt", o.gt, "has no pose at the first scan's time, which anchors the maps");
}

/// The run's map placed in the ground truth's frame by the ground-truth pose of the first scan (the
/// map's frame), against the world sample.
eval::MapError map_error(const SlamRunResult& r, const Trajectory& gt,
                         const std::vector<Eigen::Vector3f>& world) {
  // The ground-truth pose paired with the first scan (check_stamps_overlap made sure there is one).
  std::size_t first = 0;
  for (const auto& p : eval::associate_trajectories(gt, r.trajectory))
    if (p.second == 0) first = p.first;
  const Eigen::Isometry3f T = gt.poses.at(first).cast<float>();
  std::vector<Eigen::Vector3f> placed;
  placed.reserve(r.map.size());
  for (const auto& p : r.map.points) placed.push_back(T * p);
  return eval::map_to_surface_error(placed, world);
}

int run_compare(const CompareOptions& o) {
  // Everything is read and checked before the first mode runs.
  const std::vector<std::string> modes = parse_modes(o.modes);
  const std::unique_ptr<io::ScanSource> scans = open_scan_input(o.input, o.topic);
  const io::ScanSource& seq = *scans;
  const Trajectory gt = read_ground_truth(o, seq);
  frontend::LidarFrontendConfig front =
      frontend_config_from_flags(o.config_file, o.sensor, o.sensor_given, o.frontend);
  if (front.sensor_auto) fit_auto_sensor(front, *scans, o.frontend);
  check_output_dir("--out", o.out);
  check_stamps_overlap(o, seq, gt);
  fs::path input_dir = fs::absolute(recording_dir(o.input)).lexically_normal();
  if (input_dir.filename().empty()) input_dir = input_dir.parent_path();  // a trailing slash
  const std::string scene = o.scene.empty() ? input_dir.filename().string() : o.scene;
  const fs::path out = o.out;
  fs::path world_file = o.world;
  if (world_file.empty() && fs::exists(recording_dir(o.input) / "world.ply"))
    world_file = recording_dir(o.input) / "world.ply";
  std::vector<Eigen::Vector3f> world;
  if (!world_file.empty()) world = io::read_ply(world_file).points;
  if (!world_file.empty() && world.empty())
    throw io::FormatError(world_file, "", "has no points to score maps against");

  std::vector<Row> rows;
  nlohmann::json json_rows = nlohmann::json::array();
  for (const std::string& mode : modes) {
    pipeline::SlamConfig config = pipeline::SlamConfig::for_mode(mode);
    config.frontend = front;
    o.loops.apply(config);
    SlamRunOptions run;
    run.mode = mode;
    run.max_frames = o.max_frames;
    run.keep_map = !world.empty();  // to score it
    const SlamRunResult r = run_slam(seq, config, out / mode, run);
    const eval::EvalReport e = eval::evaluate(gt, r.trajectory);
    Row row{mode,
            r.summary["length_m"].get<double>(),
            r.summary["wall_time_s"].get<double>(),
            r.summary["cpu_percent"].get<double>(),
            e.paper.rmse_m,
            e.paper.std_m,
            r.summary["loops"]["accepted"].get<std::size_t>(),
            world.empty() ? std::nullopt : std::optional<eval::MapError>(map_error(r, gt, world))};
    std::cout << fmt::format("{}: RMSE {:.3f} m, STD {:.3f} m, {:.1f} s, {} loops accepted\n", mode,
                             row.rmse_m, row.std_m, row.time_s, row.loops_accepted);
    rows.push_back(row);
    json_rows.push_back({{"scene", scene},
                         {"algorithm", mode},
                         {"length_m", row.length_m},
                         {"time_s", row.time_s},
                         {"cpu_percent", row.cpu_percent},
                         {"rmse_m", row.rmse_m},
                         {"std_m", row.std_m},
                         {"matched_poses", e.matched},
                         {"loops_accepted", row.loops_accepted},
                         {"map_error_m", row.map_error ? nlohmann::json{{"mean", row.map_error->mean_m},
                                                                        {"median", row.map_error->median_m},
                                                                        {"p90", row.map_error->p90_m},
                                                                        {"points", row.map_error->points}}
                                                       : nlohmann::json()},
                         {"summary", r.summary}});
  }
  const std::string table = markdown_table(scene, rows);
  std::cout << "\n" << table;
  write_text_file(out / "table1.md", table);
  write_json_file(out / "table1.json", {{"scene", scene}, {"ground_truth", o.gt}, {"rows", json_rows}});
  if (o.report)
    std::cout << "report: " << report::write_report_for_dir(out, o.gt, {}, o.gt_times).string() << "\n";
  std::cout << "outputs: " << out.string() << "\n";
  return 0;
}

}  // namespace

Runner register_compare(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  auto* sub =
      app.add_subcommand("compare",
                         "The paper's Table 1: run SLAM in each mode on one recording and compare the "
                         "trajectories against ground truth");
  sub->add_option("input", o->input,
                  "Scan directory (KITTI sequence, or .bin/.pcd/.ply files with times.txt) or ROS1 bag")
      ->required()
      ->check(CLI::ExistingPath);
  sub->add_option("--topic", o->topic,
                  "PointCloud2 topic of a bag input (default: the bag's only PointCloud2 topic)");
  sub->add_option("--gt", o->gt, "Ground-truth poses: TUM, or KITTI (stamped by --gt-times or times.txt)")
      ->required();
  sub->add_option("--gt-times", o->gt_times,
                  "Stamps of a KITTI ground truth (default: the input's times.txt)");
  sub->add_option("--out", o->out, "Output directory: one folder per mode, table1.md, table1.json")
      ->required();
  sub->add_option("--modes", o->modes, "Comma-separated modes")->capture_default_str();
  sub->add_option("--scene", o->scene,
                  "Scene name for the table (default: the recording folder's name; a bag's folder)");
  sub->add_option(
      "--world", o->world,
      "Dense sample of the true surfaces (PLY) to score each map against (default: world.ply in the "
      "recording folder when present, as `arbor simulate` writes it)");
  sub->add_option("--config", o->config_file, "Front-end config (YAML), the same for every mode");
  const auto sensor_given =
      add_sensor_flags(*sub, o->sensor, "Sensor preset, sensor file, Ouster metadata JSON, or auto (fitted)");
  sub->add_option("--frontend", o->frontend, "Front end for every mode: lego (the default) or dense")
      ->check(CLI::IsMember({"lego", "dense"}));
  o->loops.add_to(*sub);
  sub->add_option("--max-frames", o->max_frames, "Process only the first N frames (0: all)")
      ->capture_default_str();
  sub->add_flag("--report", o->report, "Also write OUT/report.html (plots, Table 1, timing, 3D map viewer)");
  return [o, sensor_given] {
    o->sensor_given = sensor_given();
    return run_compare(*o);
  };
}

}  // namespace arbor::cli
