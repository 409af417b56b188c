// `arbor run`: the SLAM pipeline on a scan directory. Mode `loam` (issue 4): the LeGO-LOAM front
// end alone, writing the trajectory, the map, a summary with timings, CPU rate and memory, and the
// effective front-end config (config.yaml, which `--config` reads back to the same run).
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "arbor/core/voxel_grid.hpp"
#include "arbor/frontend/lidar_frontend.hpp"
#include "arbor/io/frontend_yaml.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/scan_sequence.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "commands.hpp"
#include "json_file.hpp"
#include "progress.hpp"
#include "resource_usage.hpp"

namespace arbor::cli {
namespace {

namespace fs = std::filesystem;

struct RunOptions {
  std::string input, mode = "loam", out, sensor = "os1-64", config_file;
  bool sensor_given = false;  ///< --sensor was on the command line (it then overrides the config's)
  double map_voxel_m = 0.2;
  std::size_t max_frames = 0;
};

/// The global map: keyframe scans in the world frame, kept voxel-downsampled so that memory is
/// bounded by the mapped volume, not by the number of scans.
class MapAccumulator {
 public:
  explicit MapAccumulator(double voxel_m) : voxel_m_(voxel_m) {}
  void add(const PointCloud& scan, const Eigen::Isometry3d& T_world_lidar) {
    const Eigen::Isometry3f T = T_world_lidar.cast<float>();
    for (std::size_t i = 0; i < scan.size(); ++i) {
      map_.points.push_back(T * scan.points[i]);
      if (scan.has_intensity()) map_.intensity.push_back(scan.intensity[i]);
    }
    if (!scan.has_intensity()) map_.intensity.clear();
    if (map_.size() > 2 * last_size_ + 200000) compact();
  }
  const PointCloud& finish() {
    compact();
    return map_;
  }

 private:
  void compact() {
    map_ = voxel_downsample(map_, voxel_m_);
    last_size_ = map_.size();
  }
  double voxel_m_;
  PointCloud map_;
  std::size_t last_size_ = 0;
};

struct FrameStats {
  std::vector<double> ms;
  frontend::FrontendTimings stage_sum;
  std::size_t keyframes = 0, warnings = 0;
  void add(const frontend::FrontendResult& r, double ms_frame) {
    ms.push_back(ms_frame);
    const auto& t = r.timings;
    stage_sum.deskew_ms += t.deskew_ms;
    stage_sum.projection_ms += t.projection_ms;
    stage_sum.ground_ms += t.ground_ms;
    stage_sum.segmentation_ms += t.segmentation_ms;
    stage_sum.features_ms += t.features_ms;
    stage_sum.odometry_ms += t.odometry_ms;
    stage_sum.mapping_ms += t.mapping_ms;
    keyframes += r.is_keyframe;
    warnings += r.warnings.size();
  }
  double percentile(double q) const {
    std::vector<double> s = ms;
    std::sort(s.begin(), s.end());
    const auto k = static_cast<std::size_t>(q * static_cast<double>(s.size() - 1) + 0.5);
    return s[std::min(k, s.size() - 1)];
  }
};

nlohmann::json summary_json(const RunOptions& o, const FrameStats& f, const Trajectory& traj, double wall_s,
                            double cpu_percent) {
  double mean = 0.0;
  for (double m : f.ms) mean += m;
  mean /= static_cast<double>(f.ms.size());
  const double n = static_cast<double>(f.ms.size());
  const auto& s = f.stage_sum;
  return {{"mode", o.mode},
          {"input", o.input},
          {"frames", f.ms.size()},
          {"keyframes", f.keyframes},
          {"length_m", traj.length_m()},
          {"wall_time_s", wall_s},
          {"cpu_percent", cpu_percent},
          {"peak_memory_mib", peak_memory_mib()},
          {"ms_per_frame",
           {{"mean", mean},
            {"median", f.percentile(0.5)},
            {"p95", f.percentile(0.95)},
            {"max", f.percentile(1.0)}}},
          {"stage_ms_mean",
           {{"deskew", s.deskew_ms / n},
            {"projection", s.projection_ms / n},
            {"ground", s.ground_ms / n},
            {"segmentation", s.segmentation_ms / n},
            {"features", s.features_ms / n},
            {"odometry", s.odometry_ms / n},
            {"mapping", s.mapping_ms / n}}},
          {"warnings", f.warnings}};
}

/// The defaults or the --config file's, with an explicit --sensor on top. Read before anything is
/// written, so that a bad config leaves --out untouched.
frontend::LidarFrontendConfig frontend_config(const RunOptions& o) {
  frontend::LidarFrontendConfig config;
  if (!o.config_file.empty()) config = io::read_frontend_config(o.config_file);
  if (o.config_file.empty() || o.sensor_given) config.sensor = frontend::sensor_preset(o.sensor);
  config.validate();
  return config;
}

int run_pipeline(const RunOptions& o) {
  if (o.mode != "loam")
    throw std::invalid_argument("mode '" + o.mode + "' needs loop closure, not built yet");
  const io::ScanSequence seq(o.input);
  const frontend::LidarFrontendConfig config = frontend_config(o);
  const fs::path out = o.out;
  fs::create_directories(out);
  // Written first: a run that fails half-way still says how it was configured.
  io::write_frontend_config(out / "config.yaml", config);

  frontend::LidarFrontend front(config);
  MapAccumulator map(o.map_voxel_m);
  FrameStats stats;
  Trajectory traj;
  const std::size_t frames = o.max_frames > 0 ? std::min(o.max_frames, seq.size()) : seq.size();
  Progress progress("run", frames);
  const CpuMeter meter;
  for (std::size_t i = 0; i < frames; ++i) {
    const PointCloud scan = seq.read(i);
    const CpuMeter frame_clock;
    const frontend::FrontendResult r = front.process(scan);
    stats.add(r, 1e3 * frame_clock.wall_s());
    for (const auto& w : r.warnings) std::cerr << fmt::format("arbor: warning: frame {}: {}\n", i, w);
    traj.stamps_s.push_back(scan.stamp_s);
    traj.poses.push_back(r.T_world_lidar);
    if (r.is_keyframe || i == 0) map.add(scan, r.T_world_lidar);
    progress.update(i + 1);
  }
  const double wall_s = meter.wall_s(), cpu = meter.cpu_percent();
  progress.finish();

  io::write_kitti_trajectory(out / "trajectory.txt", traj);
  io::write_tum_trajectory(out / "trajectory_tum.txt", traj);
  const PointCloud& global_map = map.finish();
  io::write_pcd(out / "map.pcd", global_map, io::PcdEncoding::BinaryCompressed);
  io::write_ply(out / "map.ply", global_map);
  const auto summary = summary_json(o, stats, traj, wall_s, cpu);
  write_json_file(out / "summary.json", summary);
  std::cout << fmt::format(
      "{} frames, {:.1f} m, {:.1f} ms/frame median ({:.1f} p95), CPU {:.0f} %, peak {:.0f} MiB -> {}\n",
      frames, traj.length_m(), stats.percentile(0.5), stats.percentile(0.95), cpu, peak_memory_mib(),
      out.string());
  return 0;
}

}  // namespace

Runner register_run(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  auto* sub = app.add_subcommand(
      "run", "Run SLAM on a KITTI sequence directory or a directory of PCD/PLY/.bin scans");
  sub->add_option("input", o->input,
                  "Scan directory (KITTI sequence with velodyne/, or .bin/.pcd/.ply files)")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--mode", o->mode, "loam (front end only, no loop closure)")
      ->check(CLI::IsMember({"loam", "lego", "sc-ndt-icp"}))
      ->capture_default_str();
  sub->add_option("--out", o->out, "Output directory")->required();
  sub->add_option("--config", o->config_file,
                  "Front-end config (YAML, see config/frontend/default.yaml); without it, the defaults");
  CLI::Option* sensor =
      sub->add_option("--sensor", o->sensor,
                      "Sensor preset: os1-64, hdl-64e, vlp-16 (overrides the --config file's)")
          ->capture_default_str();
  sub->add_option("--map-voxel", o->map_voxel_m, "Voxel size of the written map, m")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--max-frames", o->max_frames, "Process only the first N frames (0: all)")
      ->capture_default_str();
  return [o, sensor] {
    o->sensor_given = sensor->count() > 0;
    return run_pipeline(*o);
  };
}

}  // namespace arbor::cli
