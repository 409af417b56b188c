#pragma once
// One SLAM run over a scan source, shared by `arbor run` and `arbor compare`: the pipeline in one
// mode, its outputs written into a folder, and the figures the paper's Table 1 reports.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "arbor/core/point_cloud.hpp"
#include "arbor/core/trajectory.hpp"
#include "arbor/frontend/lidar_frontend.hpp"
#include "arbor/io/map_bundle.hpp"
#include "arbor/io/scan_source.hpp"
#include "arbor/pipeline/slam_config.hpp"

namespace arbor::cli {

struct SlamRunOptions {
  std::string mode;            ///< the name recorded in the outputs (loam, lego, sc-ndt-icp, or custom)
  std::size_t max_frames = 0;  ///< 0: all
  bool progress = true;
  /// Set (by a signal handler) to stop after the current scan: the run then finishes as if the
  /// source had ended there, and summary.json says "interrupted": true. nullptr: never.
  const volatile std::sig_atomic_t* stop = nullptr;
  /// Also return the map in SlamRunResult::map (to score it); otherwise it is only streamed into
  /// map.pcd / map.ply, tile by tile, and never held whole.
  bool keep_map = false;
  /// Also write a map bundle (io/map_bundle.hpp) into this folder; empty: none.
  std::string save_map;
  /// Multi-session mapping: the run is localised in this bundle as it goes and added to it as a new
  /// session (pipeline::extend_map_bundle), written to save_map. nullptr: a map of its own.
  const io::MapBundle* extend = nullptr;
};

struct SlamRunResult {
  Trajectory trajectory;  ///< corrected, one pose per frame
  /// Rebuilt from the corrected keyframes, in the frame of the first scan; empty unless
  /// SlamRunOptions::keep_map.
  PointCloud map;
  nlohmann::json summary;  ///< what summary.json holds
};

/// Throws io::ConfigError naming `flag` when `dir` exists and is not a directory (checked before a
/// run starts, so that a bad --out costs nothing).
void check_output_dir(const std::string& flag, const std::filesystem::path& dir);

/// The front end's config from --config (a YAML file; empty: the defaults) and --sensor (a preset
/// name, a sensor file or an Ouster metadata file; it overrides the file's sensor when given on the
/// command line, and is the sensor when there is no file) and --frontend (lego or dense; empty: the
/// file's, else lego). io::ConfigError for an unknown preset, io errors for a bad file.
frontend::LidarFrontendConfig frontend_config_from_flags(const std::string& config_file,
                                                         const std::string& sensor, bool sensor_given,
                                                         const std::string& frontend_kind = "");

/// `--sensor auto` or `sensor: auto` (config.sensor_auto): the front end's sensor fitted to the first
/// 20 scans of `source`
/// (frontend::fit_sensor), named "auto"; when they fit no spinning sensor's beams and `frontend_kind`
/// is empty (the user chose no front end), the dense front end, which needs none. Prints what it
/// found in one line.
void fit_auto_sensor(frontend::LidarFrontendConfig& config, io::ScanSource& source,
                     const std::string& frontend_kind);

/// Adds --sensor (into `sensor`) and --sensor-metadata (an Ouster metadata JSON, the sensor then
/// read from it; the two exclude each other). Call the returned function in the command's callback:
/// it puts the metadata file into `sensor` when it was given, and says whether either flag was.
std::function<bool()> add_sensor_flags(CLI::App& sub, std::string& sensor, const std::string& help);

/// The loop-closure flags of `run` and `compare`, applied over a mode's preset.
struct LoopFlags {
  std::string robust;     ///< --robust-loops on|off; empty: the mode's (on for sc-ndt-icp, off for lego)
  std::string threading;  ///< --loop-closure background|inline; empty: background
  int apply_delay = -1;   ///< --loop-delay N keyframes; < 0: the default
  void add_to(CLI::App& sub);
  void apply(pipeline::SlamConfig& config) const;
};

/// Runs the pipeline over `seq` (a scan directory or a bag topic) and writes into `out` (created):
/// trajectory.txt / trajectory_tum.txt (corrected), odometry.txt (the front end alone), map.pcd / map.ply,
/// graph.g2o, loops.csv, config.yaml (the front end's), the map bundle of options.save_map and
/// summary.json (last), each through an
/// io::AtomicFile (a kill never leaves half a file).
/// A scan that cannot be used is skipped with a warning and gets no pose: unreadable (an io error,
/// the message names the file), a stamp that is non-finite or not after the last processed one, or
/// one that fails frontend::check_scan (empty, too few points, another sensor). Non-finite points
/// are dropped. summary.json counts them under "skipped" by reason; "predicted_only" counts the
/// scans the front end could not register (pose = constant-velocity prediction). Warnings are
/// rate-limited per kind. Throws io::FormatError naming the source when no scan was usable.
SlamRunResult run_slam(const io::ScanSource& seq, const pipeline::SlamConfig& config,
                       const std::filesystem::path& out, const SlamRunOptions& options);

}  // namespace arbor::cli
