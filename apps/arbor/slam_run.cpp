#include "slam_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "arbor/core/voxel_grid.hpp"
#include "arbor/frontend/scan_check.hpp"
#include "arbor/frontend/sensor_fit.hpp"
#include "arbor/io/cloud_stream.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/frontend_yaml.hpp"
#include "arbor/io/g2o.hpp"
#include "arbor/io/map_bundle.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/sensor_yaml.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/pipeline/localizer.hpp"
#include "arbor/pipeline/map_session.hpp"
#include "arbor/pipeline/slam.hpp"
#include "json_file.hpp"
#include "progress.hpp"
#include "resource_usage.hpp"
#include "scan_feed.hpp"

namespace arbor::cli {
namespace {

namespace fs = std::filesystem;

struct FrameStats {
  std::vector<double> ms;
  frontend::FrontendTimings stage_sum;
  double loop_wait_ms = 0.0, max_loop_wait_ms = 0.0;
  std::size_t keyframes = 0, warnings = 0, degenerate = 0, retried = 0, recovered = 0;
  void add(const pipeline::SlamFrameResult& r, double ms_frame) {
    ms.push_back(ms_frame);
    const auto& t = r.frontend.timings;
    stage_sum.deskew_ms += t.deskew_ms;
    stage_sum.projection_ms += t.projection_ms;
    stage_sum.ground_ms += t.ground_ms;
    stage_sum.segmentation_ms += t.segmentation_ms;
    stage_sum.features_ms += t.features_ms;
    stage_sum.odometry_ms += t.odometry_ms;
    stage_sum.mapping_ms += t.mapping_ms;
    loop_wait_ms += r.loop_wait_ms;
    max_loop_wait_ms = std::max(max_loop_wait_ms, r.loop_wait_ms);
    keyframes += r.is_keyframe;
    degenerate += r.frontend.degenerate;
    retried += r.frontend.retried;
    recovered += r.frontend.recovered;
    warnings += r.frontend.warnings.size();
  }
  double percentile(double q) const {
    if (ms.empty()) return 0.0;
    std::vector<double> s = ms;
    std::sort(s.begin(), s.end());
    const auto k = static_cast<std::size_t>(q * static_cast<double>(s.size() - 1) + 0.5);
    return s[std::min(k, s.size() - 1)];
  }
};

// One row per proposal; the registration's columns stay empty when it did not run (gated).
std::string loops_csv(const std::vector<pipeline::LoopRecord>& loops) {
  // injected / forced: candidates put in on purpose (pipeline/loop_injection.hpp), forced ones
  // accepted without registration.
  std::string s =
      "query,match,query_stamp_s,match_stamp_s,distance,gated,registered,fitness,alternative_fitness,"
      "accepted,x,y,z,yaw_deg,registration_ms,injected,forced\n";
  for (const auto& l : loops) {
    s += fmt::format("{},{},{:.6f},{:.6f},{:.6f},{},{},", l.query, l.match, l.query_stamp_s, l.match_stamp_s,
                     l.distance, l.gated ? 1 : 0, l.registered ? 1 : 0);
    if (!l.registered) {
      s += fmt::format(",,{},,,,,,{},{}\n", l.accepted ? 1 : 0, l.injected ? 1 : 0, l.forced ? 1 : 0);
      continue;
    }
    const Eigen::Vector3d t = l.T_match_query.translation();
    const double yaw = std::atan2(l.T_match_query.linear()(1, 0), l.T_match_query.linear()(0, 0));
    s += fmt::format("{:.6g},{:.6g},{},{:.4f},{:.4f},{:.4f},{:.3f},{:.1f},{},{}\n", l.fitness,
                     l.alternative_fitness, l.accepted ? 1 : 0, t.x(), t.y(), t.z(), yaw * 180.0 / M_PI,
                     l.registration_ms, l.injected ? 1 : 0, l.forced ? 1 : 0);
  }
  return s;
}

nlohmann::json summary_json(const SlamRunOptions& o, const pipeline::Slam& slam, const FrameStats& f,
                            const Trajectory& traj, double wall_s, double cpu_percent, const fs::path& input,
                            const SkipCounts& skips, bool interrupted) {
  const double n = std::max<double>(1.0, static_cast<double>(f.ms.size()));
  double mean = 0.0;
  for (double m : f.ms) mean += m;
  const auto& s = f.stage_sum;
  std::size_t gated = 0, registered = 0, accepted = 0, injected = 0;
  for (const auto& l : slam.loops()) {
    injected += l.injected;
    gated += l.gated;
    registered += l.registered;
    accepted += l.accepted;
  }
  const double duration_s = traj.stamps_s.empty() ? 0.0 : traj.stamps_s.back() - traj.stamps_s.front();
  const pipeline::SlamConfig& c = slam.config();
  return {{"mode", o.mode},
          {"frontend", frontend::to_string(c.frontend.kind)},
          {"detector", pipeline::to_string(c.detector)},
          {"verifier", c.detector == pipeline::LoopDetectorKind::None ? "" : pipeline::to_string(c.verifier)},
          {"input", input.string()},
          {"frames", f.ms.size()},
          {"keyframes", f.keyframes},
          {"degenerate_scans", f.degenerate},
          {"retried_scans", f.retried},      // a poor registration, tried again from other starts
          {"recovered_scans", f.recovered},  // ... where another start scored better and was kept
          {"length_m", traj.length_m()},
          {"duration_s", duration_s},
          {"wall_time_s", wall_s},
          {"real_time_factor", wall_s > 0.0 ? duration_s / wall_s : 0.0},
          {"cpu_percent", cpu_percent},
          {"peak_memory_mib", peak_memory_mib()},
          {"ms_per_frame",
           {{"mean", mean / n},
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
            {"mapping", s.mapping_ms / n},
            {"loop_closure", slam.loop_totals().loop_ms / n},
            {"optimization", slam.loop_totals().optimization_ms / n},
            {"loop_wait", f.loop_wait_ms / n}}},
          {"loops",
           {{"proposed", slam.loops().size()},
            {"injected", injected},
            {"gated", gated},
            {"registered", registered},
            {"accepted", accepted},
            {"optimizations", slam.optimizations()},
            {"slowest_keyframe_ms", slam.loop_totals().slowest_keyframe_ms},
            {"longest_wait_ms", f.max_loop_wait_ms},
            {"background", c.schedule.background},
            {"apply_delay_keyframes", c.schedule.apply_delay_keyframes}}},
          {"warnings", f.warnings},
          {"skipped", skips.json()},
          {"predicted_only", skips.predicted_only},
          {"non_finite_points_dropped", skips.non_finite_points},
          {"interrupted", interrupted}};
}

}  // namespace

void check_output_dir(const std::string& flag, const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw io::ConfigError(flag, "", dir.string() + " exists and is not a directory");
}

frontend::LidarFrontendConfig frontend_config_from_flags(const std::string& config_file,
                                                         const std::string& sensor, bool sensor_given,
                                                         const std::string& frontend_kind) {
  frontend::LidarFrontendConfig config;
  if (!config_file.empty()) config = io::read_frontend_config(config_file);
  if (!frontend_kind.empty()) config.kind = frontend::frontend_kind_from_string(frontend_kind);
  if (sensor_given) config.sensor_auto = sensor == "auto";
  if (config_file.empty() || sensor_given) {
    // A name that is no file is a preset (an unknown one is refused listing them); a file is a
    // sensor file or an Ouster metadata file (io::load_sensor).
    std::error_code ec;
    try {
      // "auto" stands for the preset until fit_auto_sensor has the scans.
      config.sensor = sensor == "auto"         ? frontend::sensor_preset("os1-64")
                      : fs::exists(sensor, ec) ? io::load_sensor(sensor)
                                               : frontend::sensor_preset(sensor);
    } catch (const std::invalid_argument& e) {
      throw io::ConfigError("--sensor", "", e.what());
    }
  }
  return config;
}

void fit_auto_sensor(frontend::LidarFrontendConfig& config, io::ScanSource& source,
                     const std::string& frontend_kind) {
  std::vector<PointCloud> scans;
  for (std::size_t i = 0; i < std::min<std::size_t>(20, source.size()); ++i) scans.push_back(source.read(i));
  frontend::SensorFit fit;
  try {
    fit = frontend::fit_sensor(scans);
  } catch (const std::invalid_argument& e) {
    throw io::ConfigError("--sensor auto", "", e.what());
  }
  config.sensor = fit.sensor;
  config.sensor.name = "auto";
  config.sensor_auto = false;
  const bool poor = fit.within_fraction < 0.8;
  if (poor && frontend_kind.empty()) config.kind = frontend::FrontendKind::Dense;
  std::cout << fmt::format(
      "sensor auto: {} beams ({:.2f} .. {:.2f} deg), {} columns, {:.1f} Hz, {:.2f} m up; {:.0f} % of the "
      "points "
      "within 0.3 beam spacings{}\n",
      config.sensor.rows(), config.sensor.elevation_deg.front(), config.sensor.elevation_deg.back(),
      config.sensor.columns, config.sensor.rate_hz, config.sensor.mount_height_m, 100.0 * fit.within_fraction,
      poor ? (frontend_kind.empty() ? ": no beam table fits, so the dense front end, which needs none"
                                    : ": no beam table fits (the LeGO front end will skip such scans)")
           : "");
}

std::function<bool()> add_sensor_flags(CLI::App& sub, std::string& sensor, const std::string& help) {
  auto metadata = std::make_shared<std::string>();
  CLI::Option* preset = sub.add_option("--sensor", sensor, help)->capture_default_str();
  CLI::Option* file =
      sub.add_option("--sensor-metadata", *metadata,
                     "Ouster metadata JSON (as the sensor and the Ouster SDK write it): the sensor's beams, "
                     "columns and rate from it (instead of --sensor)")
          ->check(CLI::ExistingFile)
          ->excludes(preset);
  return [&sensor, metadata, preset, file] {
    if (file->count() > 0) sensor = *metadata;
    return preset->count() > 0 || file->count() > 0;
  };
}

void LoopFlags::add_to(CLI::App& sub) {
  sub.add_option("--robust-loops", robust,
                 "Cauchy kernel on loop edges: on (sc-ndt-icp's default) or off (lego's: LeGO-LOAM's plain "
                 "between-factor)")
      ->check(CLI::IsMember({"on", "off"}));
  sub.add_option("--loop-closure", threading,
                 "background (default: a thread beside the front end) or inline (on the scan thread); the "
                 "outputs are the same")
      ->check(CLI::IsMember({"background", "inline"}));
  sub.add_option(
         "--loop-delay", apply_delay,
         "Keyframes after which a loop's correction reaches the online pose (default 100; 0: at once)")
      ->check(CLI::NonNegativeNumber);
}

void LoopFlags::apply(pipeline::SlamConfig& config) const {
  if (!robust.empty())
    config.optimizer.loop_loss = robust == "on" ? backend::LossKind::Cauchy : backend::LossKind::None;
  if (!threading.empty()) config.schedule.background = threading == "background";
  if (apply_delay >= 0) config.schedule.apply_delay_keyframes = apply_delay;
}

namespace {

// The map streamed into map.pcd and map.ply tile by tile (io::CloudStreamWriter), so that a long
// run's map is never held whole; `keep` also collects it.
void write_map(const pipeline::Slam& slam, const fs::path& out, PointCloud* keep) {
  using W = io::CloudStreamWriter;
  return_free_memory();  // what the run freed (scans, registration scratch) before the map's tiles
  const bool intensity = slam.map_has_intensity();
  W writer({{out / "map.pcd", W::Format::PcdCompressed}, {out / "map.ply", W::Format::PlyBinary}}, intensity);
  slam.map_tiles([&](const PointCloud& tile) {
    writer.append(tile);
    if (!keep) return;
    keep->points.insert(keep->points.end(), tile.points.begin(), tile.points.end());
    keep->intensity.insert(keep->intensity.end(), tile.intensity.begin(), tile.intensity.end());
  });
  writer.commit();
  if (!keep) return;
  keep->width = static_cast<std::uint32_t>(keep->points.size());
  keep->height = 1;
}

// The run as a map bundle (pipeline::make_map_bundle), the global map streamed into it.
void save_map_bundle(const pipeline::Slam& slam, const Trajectory& trajectory, const fs::path& dir) {
  io::MapBundle b = pipeline::make_map_bundle(slam, trajectory);
  b.written_by = "arbor " ARBOR_VERSION_STRING;
  io::write_map_bundle(dir, b, [&](const fs::path& map_pcd) {
    using W = io::CloudStreamWriter;
    W writer({{map_pcd, W::Format::PcdCompressed}}, slam.map_has_intensity());
    slam.map_tiles([&](const PointCloud& tile) { writer.append(tile); });
    writer.commit();
  });
}

// A new session added to the bundle it was localised in; the global map rebuilt from every
// session's keyframes at their optimised poses.
nlohmann::json save_extended_bundle(const pipeline::Slam& slam, const Trajectory& trajectory,
                                    const SlamRunOptions& o,
                                    const std::vector<std::optional<Eigen::Isometry3d>>& located) {
  pipeline::ExtendedMap e;
  try {
    e = pipeline::extend_map_bundle(*o.extend, slam, trajectory, located);
  } catch (const std::runtime_error& failed) {
    throw io::FormatError(o.save_map, "", std::string("not extended: ") + failed.what());
  }
  e.bundle.written_by = "arbor " ARBOR_VERSION_STRING;
  const double leaf = slam.config().map_leaf_m;
  io::write_map_bundle(o.save_map, e.bundle, [&](const fs::path& map_pcd) {
    std::vector<Eigen::Vector3f> world;
    for (const io::BundleKeyframe& k : e.bundle.keyframes) {
      const Eigen::Isometry3f T = k.T_map_lidar.cast<float>();
      for (const Eigen::Vector3f& p : k.cloud.points) world.push_back(T * p);
    }
    PointCloud map;
    map.points = voxel_centroids(world, leaf);
    map.width = static_cast<std::uint32_t>(map.points.size());
    map.height = 1;
    io::write_pcd(map_pcd, map, io::PcdEncoding::BinaryCompressed);
  });
  return {{"sessions", e.bundle.sessions},
          {"keyframes", e.bundle.keyframes.size()},
          {"links", e.links},
          {"optimised", e.optimised}};
}

}  // namespace

SlamRunResult run_slam(const io::ScanSource& seq, const pipeline::SlamConfig& config, const fs::path& out,
                       const SlamRunOptions& o) {
  std::error_code failed;
  fs::create_directories(out, failed);
  if (failed) throw io::FileError(out, "", "cannot create the output directory: " + failed.message());
  return_free_memory();  // a previous run's (compare runs the modes one after another)
  reset_peak_memory();
  pipeline::Slam slam(config);
  FrameStats stats;
  const std::size_t frames = o.max_frames > 0 ? std::min(o.max_frames, seq.size()) : seq.size();
  Progress progress(o.mode, frames);
  const CpuMeter meter;
  SkipCounts skips;
  WarningLog log;
  std::optional<double> last_stamp_s;
  bool interrupted = false;
  // Extending a map: the same scans localised in it, each frame's map pose where it tracked.
  std::unique_ptr<pipeline::Localizer> localizer;
  std::vector<std::optional<Eigen::Isometry3d>> located;
  if (o.extend) {
    pipeline::LocalizerConfig lc;
    lc.slam.frontend = config.frontend;
    lc.slam.scan_context.descriptor = o.extend->scan_context;
    localizer = std::make_unique<pipeline::Localizer>(*o.extend, lc);
  }
  for (std::size_t i = 0; i < frames; ++i) {
    if (o.stop && *o.stop) {
      interrupted = true;
      break;
    }
    const std::optional<PointCloud> scan = usable_scan(seq, i, last_stamp_s, config.frontend, skips, log);
    if (o.progress) progress.update(i + 1);
    if (!scan) continue;
    const CpuMeter frame_clock;
    const pipeline::SlamFrameResult r = slam.process(*scan);
    if (localizer) {
      // The mapping run's odometry is the localiser's motion prior: one front end, not two.
      const pipeline::LocalizerFrame f = localizer->process(*scan, r.frontend.T_world_lidar);
      located.push_back(f.status == pipeline::LocalizerStatus::Tracking ? std::optional(f.T_map_lidar)
                                                                        : std::nullopt);
    }
    last_stamp_s = scan->stamp_s;
    stats.add(r, 1e3 * frame_clock.wall_s());
    skips.predicted_only += r.frontend.predicted_only;
    for (const auto& w : r.frontend.warnings) log.warn(i, w);
  }
  log.flush();
  if (stats.ms.empty())
    throw io::FormatError(
        seq.name(), "",
        interrupted ? std::string("interrupted before the first scan was processed")
                    : fmt::format("no usable scan: all {} were skipped (see the warnings)", skips.total));
  slam.finish();
  const double wall_s = meter.wall_s(), cpu = meter.cpu_percent();
  if (o.progress) progress.finish();

  SlamRunResult result;
  result.trajectory = slam.trajectory();
  io::write_kitti_trajectory(out / "trajectory.txt", result.trajectory);
  io::write_tum_trajectory(out / "trajectory_tum.txt", result.trajectory);
  io::write_kitti_trajectory(out / "odometry.txt", slam.odometry());
  write_map(slam, out, o.keep_map ? &result.map : nullptr);
  io::write_g2o(out / "graph.g2o", slam.graph());
  write_text_file(out / "loops.csv", loops_csv(slam.loops()));
  io::write_frontend_config(out / "config.yaml", config.frontend);
  nlohmann::json extended;
  if (o.extend)
    extended = save_extended_bundle(slam, result.trajectory, o, located);
  else if (!o.save_map.empty())
    save_map_bundle(slam, result.trajectory, o.save_map);
  result.summary =
      summary_json(o, slam, stats, result.trajectory, wall_s, cpu, seq.name(), skips, interrupted);
  if (o.extend) result.summary["extended_map"] = extended;
  write_json_file(out / "summary.json", result.summary);
  return result;
}

}  // namespace arbor::cli
