// `arbor localize`: a recording localised in a saved map (a bundle of `arbor run --save-map`),
// with no initial pose (global relocalisation) or from --initial-pose, then tracked scan by scan.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "arbor/core/se3.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/frontend_yaml.hpp"
#include "arbor/io/map_bundle.hpp"
#include "arbor/io/text_parse.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/pipeline/localizer.hpp"
#include "commands.hpp"
#include "json_file.hpp"
#include "progress.hpp"
#include "resource_usage.hpp"
#include "scan_feed.hpp"
#include "scan_input.hpp"
#include "slam_run.hpp"

namespace arbor::cli {
namespace {

namespace fs = std::filesystem;

struct LocalizeOptions {
  std::string map, input, topic, out, initial_pose;
  std::size_t max_frames = 0;
};

// "x,y,z,yaw" (m, m, m, deg) as T_map_lidar.
Eigen::Isometry3d parse_initial_pose(const std::string& text) {
  std::vector<double> v;
  for (const std::string_view field : io::split_fields(text, ',')) {
    try {
      v.push_back(io::parse_finite_double(io::trim(field), "--initial-pose", 0, "a coordinate"));
    } catch (const io::FormatError&) {
      throw io::ConfigError("--initial-pose", "", fmt::format("'{}' is not x,y,z,yaw (m, m, m, deg)", text));
    }
  }
  if (v.size() != 4)
    throw io::ConfigError("--initial-pose", "", fmt::format("'{}' is not x,y,z,yaw (m, m, m, deg)", text));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(v[3] * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return T;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
}

int localize_command(const LocalizeOptions& o) {
  check_output_dir("--out", o.out);
  std::optional<Eigen::Isometry3d> initial;
  if (!o.initial_pose.empty()) initial = parse_initial_pose(o.initial_pose);
  const io::MapBundle bundle = io::read_map_bundle(o.map);
  if (bundle.keyframes.empty())
    throw io::FormatError(fs::path(o.map) / "manifest.json", "", "the map has no keyframes");
  pipeline::LocalizerConfig config;
  config.slam.frontend = io::read_frontend_config(fs::path(o.map) / "config.yaml");
  config.slam.scan_context.descriptor = bundle.scan_context;
  config.validate();
  const std::unique_ptr<io::ScanSource> seq = open_scan_input(o.input, o.topic);
  fs::create_directories(o.out);

  pipeline::Localizer localizer(bundle, config);
  if (initial) localizer.set_initial_pose(*initial);
  const std::size_t frames = o.max_frames > 0 ? std::min(o.max_frames, seq->size()) : seq->size();
  Progress progress("localize", frames);
  SkipCounts skips;
  WarningLog log;
  const CpuMeter meter;
  std::optional<double> last_stamp_s, first_stamp_s, first_fix_s;
  Trajectory tracked;
  std::vector<double> ms;
  std::size_t counts[3] = {0, 0, 0}, fixes = 0, losses = 0;
  pipeline::LocalizerStatus previous = pipeline::LocalizerStatus::Relocalising;
  std::string status_csv = "frame,stamp_s,status,fix,score,ms,x,y,z,yaw_deg,note\n";
  for (std::size_t i = 0; i < frames; ++i) {
    const std::optional<PointCloud> scan =
        usable_scan(*seq, i, last_stamp_s, config.slam.frontend, skips, log);
    progress.update(i + 1);
    if (!scan) continue;
    last_stamp_s = scan->stamp_s;
    if (!first_stamp_s) first_stamp_s = scan->stamp_s;
    const pipeline::LocalizerFrame f = localizer.process(*scan);
    ms.push_back(f.ms);
    ++counts[static_cast<int>(f.status)];
    fixes += f.fixed_here;
    losses +=
        previous == pipeline::LocalizerStatus::Tracking && f.status != pipeline::LocalizerStatus::Tracking;
    previous = f.status;
    const bool tracking = f.status == pipeline::LocalizerStatus::Tracking;
    if (tracking && !first_fix_s) first_fix_s = f.stamp_s - *first_stamp_s;
    std::string pose = ",,,";
    if (tracking) {
      tracked.stamps_s.push_back(f.stamp_s);
      tracked.poses.push_back(f.T_map_lidar);
      const Eigen::Vector3d t = f.T_map_lidar.translation();
      const Eigen::Matrix3d& R = f.T_map_lidar.linear();
      pose = fmt::format("{:.4f},{:.4f},{:.4f},{:.3f}", t.x(), t.y(), t.z(),
                         std::atan2(R(1, 0), R(0, 0)) * 180.0 / M_PI);
    }
    status_csv +=
        fmt::format("{},{:.6f},{},{},{:.4f},{:.2f},{},{}\n", i, f.stamp_s, pipeline::to_string(f.status),
                    f.fixed_here ? 1 : 0, f.score, f.ms, pose, f.note);
  }
  log.flush();
  progress.finish();
  if (ms.empty())
    throw io::FormatError(seq->name(), "", fmt::format("no usable scan: all {} were skipped", skips.total));
  const double wall_s = meter.wall_s();
  const double duration_s = *last_stamp_s - *first_stamp_s;
  const std::size_t processed = ms.size();
  if (tracked.empty()) {  // never confident anywhere: empty trajectories, said so in the TUM file
    write_text_file(fs::path(o.out) / "trajectory_tum.txt", "# no scan was tracked: no pose is reported\n");
    write_text_file(fs::path(o.out) / "trajectory.txt", "");
    write_text_file(fs::path(o.out) / "times.txt", "");
  } else {
    io::write_tum_trajectory(fs::path(o.out) / "trajectory_tum.txt", tracked);
    io::write_kitti_trajectory(fs::path(o.out) / "trajectory.txt", tracked);
    io::write_times(fs::path(o.out) / "times.txt", tracked.stamps_s);
  }
  write_text_file(fs::path(o.out) / "status.csv", status_csv);
  const double tracked_fraction = static_cast<double>(counts[1]) / static_cast<double>(processed);
  nlohmann::json summary = {
      {"map", o.map},
      {"input", seq->name()},
      {"frames", processed},
      {"tracking", counts[1]},
      {"relocalising", counts[0]},
      {"lost", counts[2]},
      {"fraction_tracked", tracked_fraction},
      {"fixes", fixes},
      {"losses", losses},
      {"time_to_first_fix_s", first_fix_s ? nlohmann::json(*first_fix_s) : nlohmann::json(nullptr)},
      {"initial_pose", initial.has_value()},
      {"duration_s", duration_s},
      {"wall_time_s", wall_s},
      {"real_time_factor", wall_s > 0.0 ? duration_s / wall_s : 0.0},
      {"cpu_percent", meter.cpu_percent()},
      {"ms_per_frame",
       {{"median", percentile(ms, 0.5)}, {"p95", percentile(ms, 0.95)}, {"max", percentile(ms, 1.0)}}},
      {"skipped", skips.json()}};
  write_json_file(fs::path(o.out) / "summary.json", summary);
  std::cout << fmt::format(
      "{} frames: {} tracking ({:.1f} %), {} relocalising, {} lost; first fix {}; {:.1f} ms/frame median, "
      "{:.1f}x real time -> {}\n",
      processed, counts[1], 100.0 * tracked_fraction, counts[0], counts[2],
      first_fix_s ? fmt::format("after {:.1f} s", *first_fix_s) : std::string("never (not in this map?)"),
      percentile(ms, 0.5), wall_s > 0.0 ? duration_s / wall_s : 0.0, o.out);
  return 0;
}

}  // namespace

Runner register_localize(CLI::App& app) {
  auto o = std::make_shared<LocalizeOptions>();
  auto* sub = app.add_subcommand("localize", "Localise a recording in a saved map (arbor run --save-map)");
  sub->add_option("--map", o->map, "Map bundle folder written by arbor run --save-map")->required();
  sub->add_option("input", o->input, "Scan directory or bag (as arbor run takes)")
      ->required()
      ->check(CLI::ExistingPath);
  sub->add_option("--topic", o->topic, "PointCloud2 topic of a bag input");
  sub->add_option("--out", o->out, "Output directory")->required();
  sub->add_option(
      "--initial-pose", o->initial_pose,
      "x,y,z,yaw (m, m, m, deg) of the first scan in the map's frame; without it, global relocalisation");
  sub->add_option("--max-frames", o->max_frames, "Process only the first N frames (0: all)");
  sub->footer(
      "Writes trajectory_tum.txt / trajectory.txt (the tracked scans only, in the map's frame), status.csv "
      "(every "
      "scan: relocalising, tracking or lost) and summary.json. A pose is reported only while tracking.");
  return [o] { return localize_command(*o); };
}

}  // namespace arbor::cli
