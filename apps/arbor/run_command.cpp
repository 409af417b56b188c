// `arbor run`: the SLAM pipeline on a recording, in one of the paper's three modes (or a mix of
// detector and verifier for ablations), its outputs in one folder.
#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "arbor/io/error.hpp"
#include "arbor/io/map_bundle.hpp"
#include "arbor/pipeline/slam_config.hpp"
#include "commands.hpp"
#include "report/report.hpp"
#include "resource_usage.hpp"
#include "scan_input.hpp"
#include "slam_run.hpp"

namespace arbor::cli {
namespace {

namespace fs = std::filesystem;

// Exit status of a run stopped by SIGINT (128 + SIGINT, as a shell reports it): its outputs are
// whole and valid but cover only part of the input, which a script should not take for success.
constexpr int kInterruptedExit = 130;

volatile std::sig_atomic_t g_stop = 0;

// The first SIGINT asks the scan loop to stop after the current scan (it polls g_stop); the second
// leaves at once. Only async-signal-safe calls here: the outputs are written by the loop's thread,
// each through a temp file + rename, so leaving mid-write leaves at most a stray temp file.
extern "C" void on_sigint(int) {
  if (g_stop) _exit(kInterruptedExit);
  g_stop = 1;
}

struct RunOptions {
  std::string input, topic, mode = "loam", out, sensor = "os1-64", config_file, loop, verify, gt, frontend;
  std::string save_map;  ///< --save-map DIR
  std::string map;       ///< --map DIR (with --extend)
  bool extend = false;
  bool report = false;
  bool sensor_given = false;  ///< --sensor was on the command line (it then overrides the config's)
  double map_voxel_m = 0.2;
  std::size_t max_frames = 0;
  LoopFlags loops;
};

pipeline::SlamConfig slam_config(const RunOptions& o) {
  pipeline::SlamConfig config = pipeline::SlamConfig::for_mode(o.mode);
  config.frontend = frontend_config_from_flags(o.config_file, o.sensor, o.sensor_given, o.frontend);
  if (!(std::isfinite(o.map_voxel_m) && o.map_voxel_m > 0.0))
    throw io::ConfigError("--map-voxel", "",
                          fmt::format("must be a finite size > 0 m, got {}", o.map_voxel_m));
  if (!o.loop.empty()) config.detector = pipeline::parse_loop_detector(o.loop);
  if (!o.verify.empty()) config.verifier = pipeline::parse_loop_verifier(o.verify);
  o.loops.apply(config);
  config.map_leaf_m = o.map_voxel_m;
  config.keyframe_leaf_m = std::min(config.keyframe_leaf_m, o.map_voxel_m);
  config.validate();
  return config;
}

int run_command(const RunOptions& o) {
  check_output_dir("--out", o.out);
  if (!o.save_map.empty()) check_output_dir("--save-map", o.save_map);
  if (!o.map.empty() && !o.extend)
    throw io::ConfigError("--map", "",
                          "needs --extend (to localise without mapping, use arbor localize --map)");
  std::optional<io::MapBundle> bundle;
  if (o.extend) bundle = io::read_map_bundle(o.map);
  const std::unique_ptr<io::ScanSource> seq = open_scan_input(o.input, o.topic);
  RunOptions effective = o;
  // A new session is mapped with the bundle's front end and sensor unless the command line says otherwise.
  if (bundle && o.config_file.empty() && !o.sensor_given)
    effective.config_file = (fs::path(o.map) / "config.yaml").string();
  pipeline::SlamConfig config = slam_config(effective);
  if (bundle) config.scan_context.descriptor = bundle->scan_context;
  if (config.frontend.sensor_auto) {
    fit_auto_sensor(config.frontend, *seq, o.frontend);
    config.validate();
  }
  SlamRunOptions run;
  run.mode = o.mode;
  if (!o.loop.empty() || !o.verify.empty())
    run.mode += fmt::format(" (loop {}, verify {})", pipeline::to_string(config.detector),
                            pipeline::to_string(config.verifier));
  run.max_frames = o.max_frames;
  run.stop = &g_stop;
  run.save_map = o.extend && o.save_map.empty() ? o.map : o.save_map;
  run.extend = bundle ? &*bundle : nullptr;
  struct sigaction action {};
  action.sa_handler = on_sigint;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  const SlamRunResult r = run_slam(*seq, config, o.out, run);
  const auto& s = r.summary;
  const std::size_t skipped = s["skipped"]["total"].get<std::size_t>();
  const bool interrupted = s["interrupted"].get<bool>();
  std::cout << fmt::format(
      "{} frames, {:.1f} m in {:.1f} s ({:.1f}x real time), {:.1f} ms/frame median ({:.1f} p95), CPU {:.0f} "
      "%, "
      "peak {:.0f} MiB; loops: {} proposed, {} accepted{}{} -> {}\n",
      s["frames"].get<std::size_t>(), s["length_m"].get<double>(), s["wall_time_s"].get<double>(),
      s["real_time_factor"].get<double>(), s["ms_per_frame"]["median"].get<double>(),
      s["ms_per_frame"]["p95"].get<double>(), s["cpu_percent"].get<double>(),
      s["peak_memory_mib"].get<double>(), s["loops"]["proposed"].get<std::size_t>(),
      s["loops"]["accepted"].get<std::size_t>(),
      skipped > 0 ? fmt::format("; {} skipped, {} by prediction only", skipped,
                                s["predicted_only"].get<std::size_t>())
                  : "",
      interrupted ? "; interrupted" : "", o.out);
  if (o.extend)
    std::cout << fmt::format(
        "map bundle: session {} added ({} keyframes linked to the map), {} keyframes -> {}\n",
        s["extended_map"]["sessions"].get<int>(), s["extended_map"]["links"].get<std::size_t>(),
        s["extended_map"]["keyframes"].get<std::size_t>(), run.save_map);
  else if (!o.save_map.empty())
    std::cout << fmt::format("map bundle: {} keyframes -> {}\n", s["keyframes"].get<std::size_t>(),
                             o.save_map);
  if (o.report) std::cout << "report: " << report::write_report_for_dir(o.out, o.gt).string() << "\n";
  return interrupted ? kInterruptedExit : 0;
}

}  // namespace

Runner register_run(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  auto* sub = app.add_subcommand(
      "run", "Run SLAM on a KITTI sequence directory, a directory of PCD/PLY/.bin scans, or a ROS1 bag");
  sub->add_option("input", o->input,
                  "Scan directory (KITTI sequence with velodyne/, or .bin/.pcd/.ply files) or ROS1 bag")
      ->required()
      ->check(CLI::ExistingPath);
  sub->add_option("--topic", o->topic,
                  "PointCloud2 topic of a bag input (default: the bag's only PointCloud2 topic)");
  sub->add_option("--mode", o->mode,
                  "loam (no loop closure), lego (LeGO-LOAM's Euclidean search + ICP), sc-ndt-icp (the "
                  "paper's Scan Context + NDT-ICP)")
      ->check(CLI::IsMember({"loam", "lego", "sc-ndt-icp"}))
      ->capture_default_str();
  sub->add_option("--out", o->out, "Output directory")->required();
  sub->add_option("--config", o->config_file,
                  "Front-end config (YAML, see config/frontend/default.yaml); without it, the defaults");
  const auto sensor_given =
      add_sensor_flags(*sub, o->sensor,
                       "Sensor preset (os1-64, hdl-64e, vlp-16, os0/os1/os2-32/64/128, vlp-32c, hdl-32e, "
                       "pandar-xt32, pandar-qt64), sensor file, Ouster metadata "
                       "JSON, or auto (fitted to the first scans; overrides the --config file's)");
  sub->add_option(
         "--frontend", o->frontend,
         "Front end: lego (LeGO-LOAM, the paper's; the default) or dense (any LiDAR, no beam table); "
         "overrides the --config file's")
      ->check(CLI::IsMember({"lego", "dense"}));
  sub->add_option("--loop", o->loop, "Override the mode's loop detector: none, euclidean, sc")
      ->check(CLI::IsMember({"none", "euclidean", "sc"}));
  sub->add_option("--verify", o->verify, "Override the mode's loop verifier: icp (LeGO-LOAM's), ndt-icp")
      ->check(CLI::IsMember({"icp", "ndt-icp"}));
  o->loops.add_to(*sub);
  sub->add_option("--save-map", o->save_map,
                  "Also write a map bundle into DIR (keyframes, descriptors, pose graph, config, map.pcd) "
                  "for `arbor localize --map DIR`");
  auto* map_opt = sub->add_option("--map", o->map, "With --extend: the map bundle to add this recording to");
  sub->add_flag(
         "--extend", o->extend,
         "Add the recording to the --map bundle as a new session: localised in it as it is mapped, tied "
         "to it where it overlaps, the joint graph optimised, written back (or to --save-map)")
      ->needs(map_opt);
  sub->add_option("--map-voxel", o->map_voxel_m, "Voxel size of the written map, m")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI::Option* report_flag = sub->add_flag(
      "--report", o->report, "Also write DIR/report.html (plots, Table 1, timing, 3D map viewer)");
  sub->add_option("--gt", o->gt,
                  "Ground-truth poses for the report's error plots (TUM, or KITTI + times.txt)")
      ->check(CLI::ExistingFile)
      ->needs(report_flag);
  sub->add_option("--max-frames", o->max_frames, "Process only the first N frames (0: all)")
      ->capture_default_str();
  sub->footer(
      "Unusable scans (unreadable, empty, too few points, another sensor's, a stamp not after the last) "
      "are skipped with a warning and get no pose; summary.json counts them under \"skipped\".\n"
      "Ctrl-C (SIGINT) stops after the current scan, writes every output for the scans so far "
      "(summary.json: \"interrupted\": true) and exits 130; a second Ctrl-C exits at once.");
  return [o, sensor_given] {
    o->sensor_given = sensor_given();
    return run_command(*o);
  };
}

}  // namespace arbor::cli
