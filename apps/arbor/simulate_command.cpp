// `arbor simulate`: an orchard/vineyard LiDAR recording with exact ground truth, as a KITTI-style
// sequence (plus PCD scans with ring and time, or a ROS1 bag, GNSS, the world as PLY and a top-view
// picture).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "arbor/io/error.hpp"
#include "arbor/io/gnss.hpp"
#include "arbor/io/kitti_bin.hpp"
#include "arbor/io/kitti_calib.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/png.hpp"
#include "arbor/io/scene_yaml.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/ros2/bag2_writer.hpp"
#include "arbor/sim/gnss_sim.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"
#include "arbor/sim/top_view.hpp"
#include "arbor/sim/world_sample.hpp"
#include "commands.hpp"
#include "json_file.hpp"
#include "progress.hpp"
#ifdef ARBOR_HAVE_ROS
#include "arbor/ros/bag_writer.hpp"
#endif

namespace arbor::cli {
namespace {

namespace fs = std::filesystem;

struct SimulateOptions {
  std::string scene = "vineyard", route = "serpentine", sensor = "os1-64", out, format = "bin";
  std::string bag_layout = "ouster";  ///< PointCloud2 layout of --format bag
  std::string route_file, route_frame = "auto";
  double route_rate_hz = 10.0;
  float road_half_width_m = 2.5f;
  double duration_s = 0.0;
  std::uint64_t seed = 1;
  int session = 1;
  std::string first_route;  ///< --first-route: session 1's route (its first pose is the map frame)
  int threads = 0;
  std::size_t every = 1;
  bool force = false, no_world = false;
};

// A run never mixes its files with an earlier recording's: an existing sequence is kept unless
// --force says otherwise.
void prepare_output(const fs::path& out, bool force) {
  for (const char* marker : {"velodyne", "pcd", "scans.bag", "scans", "poses.txt", "times.txt"}) {
    if (fs::exists(out / marker) && !force)
      throw io::FileError(out, "",
                          std::string("already holds a recording (") + marker +
                              "); choose another --out or pass --force to replace it");
  }
  if (force) {
    for (const char* stale : {"velodyne", "pcd", "scans.bag", "scans"}) fs::remove_all(out / stale);
  }
  fs::create_directories(out);
}

void write_scan(const fs::path& out, const std::string& format, std::size_t index, const PointCloud& scan) {
  const std::string stem = fmt::format("{:06d}", index);
  if (format == "bin" || format == "both") io::write_kitti_bin(out / "velodyne" / (stem + ".bin"), scan);
  if (format == "pcd" || format == "both")
    io::write_pcd(out / "pcd" / (stem + ".pcd"), scan, io::PcdEncoding::BinaryCompressed);
}

void write_extras(const SimulateOptions& o, const fs::path& out, const sim::Scene& scene,
                  const sim::RobotPath& path, const Trajectory& gt) {
  const io::GeodeticFix origin{0.0, 37.07420, 117.91777, 20.0};  // the paper's vineyard (Zibo, Shandong)
  sim::GnssSimConfig gnss_config;
  gnss_config.seed = o.seed;
  io::write_gnss_csv(out / "gnss.csv", io::enu_to_gnss(sim::simulate_gnss(path, gnss_config), origin));
  sim::Overlay route;
  for (double t = 0.0; t <= path.duration_s(); t += 0.5)
    route.xy.push_back(path.pose(t).translation().head<2>());
  // 0.1 m a pixel, coarser for a large world (a picture at most 4,000 pixels across).
  const Eigen::Vector2f extent = scene.layout.plot_with_headland().sizes();
  const float pixel_m = std::max(0.1f, extent.maxCoeff() / 4000.0f);
  const sim::RgbImage picture = sim::render_top_view(scene.world, {route}, pixel_m);
  io::write_png_rgb(out / "top_view.png", picture.width, picture.height, picture.rgb);
  if (!o.no_world) {
    sim::WorldSampleConfig sample;
    sample.seed = o.seed;
    io::write_ply(out / "world.ply", sim::sample_world(scene.world, sample));
  }
  (void)gt;
}

#ifdef ARBOR_HAVE_ROS
/// --format bag: scans.bag, topic /points, lz4 chunks; committed once every scan is in.
std::unique_ptr<ros::BagWriter> open_bag_writer(const SimulateOptions& o, const fs::path& out) {
  if (o.format != "bag") return nullptr;
  const auto layout =
      o.bag_layout == "velodyne" ? ros::PointCloud2Layout::Velodyne : ros::PointCloud2Layout::Ouster;
  return std::make_unique<ros::BagWriter>(out / "scans.bag", "/points", layout, ros::BagCompression::Lz4);
}
#else
struct NoBagWriter {
  void write(const PointCloud&) {}
  void commit() {}
};
std::unique_ptr<NoBagWriter> open_bag_writer(const SimulateOptions& o, const fs::path&) {
  if (o.format == "bag") throw io::ConfigError("--format", "", "bag needs arbor built with ROS");
  return nullptr;
}
#endif

/// --format mcap|db3: a ROS 2 bag directory scans/ (rosbag2's layout), topic /points; MCAP in zstd
/// chunks. Its files appear once every scan is in.
std::unique_ptr<ros2::Bag2Writer> open_bag2_writer(const SimulateOptions& o, const fs::path& out) {
  if (o.format != "mcap" && o.format != "db3") return nullptr;
  ros2::Bag2WriterConfig config;
  config.storage = o.format == "mcap" ? ros2::Bag2Storage::Mcap : ros2::Bag2Storage::Sqlite3;
  config.layout =
      o.bag_layout == "velodyne" ? io::PointCloud2Layout::Velodyne : io::PointCloud2Layout::Ouster;
  return std::make_unique<ros2::Bag2Writer>(out / "scans", config);
}

// --route-file: the recorded drive, centred in the scene's plot, the plot grown to hold it with a
// margin, and a road cleared along it (the drive crosses rows wherever the recording turned).
struct RecordedRoute {
  std::vector<sim::TimedPlanarPose> drive;
  std::string description;
};

RecordedRoute fit_route_file(const SimulateOptions& o, sim::SceneConfig& scene) {
  const fs::path file = o.route_file;
  const Trajectory poses = io::detect_trajectory_format(file) == io::TrajectoryFormat::Tum
                               ? io::read_tum_trajectory(file)
                               : io::read_kitti_trajectory(file);
  const sim::PoseFrame frame =
      o.route_frame == "auto" ? sim::detect_pose_frame(poses) : sim::pose_frame_from_string(o.route_frame);
  RecordedRoute r;
  try {
    r.drive = sim::planar_drive(poses, frame, o.route_rate_hz);
  } catch (const std::invalid_argument& e) {
    throw io::FormatError(file, "", e.what());
  }
  Eigen::AlignedBox2d box;
  for (const auto& p : r.drive) box.extend(p.xy);
  constexpr double kMargin_m = 15.0;  // planted ground beyond the drive's extent on every side
  float& width =
      scene.kind == sim::SceneKind::Orchard ? scene.orchard.plot_width_m : scene.vineyard.plot_width_m;
  float& length =
      scene.kind == sim::SceneKind::Orchard ? scene.orchard.plot_length_m : scene.vineyard.plot_length_m;
  const bool grown = box.sizes().x() + 2 * kMargin_m > width || box.sizes().y() + 2 * kMargin_m > length;
  width = std::max(width, static_cast<float>(box.sizes().x() + 2 * kMargin_m));
  length = std::max(length, static_cast<float>(box.sizes().y() + 2 * kMargin_m));
  const Eigen::Vector2d shift = Eigen::Vector2d(0.5 * width, 0.5 * length) - box.center();
  for (auto& p : r.drive) {
    p.xy += shift;
    scene.clear_path.push_back(p.xy.cast<float>());
  }
  scene.clear_half_width_m = o.road_half_width_m;
  r.description = fmt::format("{} ({} poses, {} frame) through a {:.0f} m x {:.0f} m plot{}", file.string(),
                              poses.poses.size(), sim::to_string(frame), width, length,
                              grown ? " (grown to hold it)" : "");
  return r;
}

int run_simulate(const SimulateOptions& o) {
  const fs::path out = o.out;
  // Every input is checked before anything is written.
#ifndef ARBOR_HAVE_ROS
  open_bag_writer(o, out);
#endif
  sim::SceneConfig scene_config = io::load_scene(o.scene);
  scene_config.seed = o.seed;
  const sim::LidarModel model = sim::lidar_preset(o.sensor);
  if (o.session > 1 && !o.route_file.empty())
    throw io::ConfigError("--session", "",
                          "a --route-file drive has no other sessions: record it again instead");
  const RecordedRoute recorded = o.route_file.empty() ? RecordedRoute{} : fit_route_file(o, scene_config);
  scene_config.validate();
  prepare_output(out, o.force);
  if (!recorded.description.empty()) std::cout << "route: " << recorded.description << "\n";
  const sim::Scene scene = sim::build_scene(scene_config);
  sim::RouteConfig route_config;
  route_config.kind = sim::route_kind_from_string(o.route);
  route_config.max_duration_s = o.duration_s;
  // Session N: the same world (--seed), another drive over its ground with its own motion and
  // sensor noise, its ground truth in session 1's map frame (session 1's first pose).
  const std::uint64_t drive_seed = o.seed + 7919u * static_cast<std::uint64_t>(o.session - 1);
  const sim::RobotPath path =
      recorded.drive.empty()
          ? sim::RobotPath(
                sim::session_waypoints(sim::route_waypoints(route_config.kind, scene.layout), o.session),
                route_config, scene.world.terrain(), drive_seed)
          : sim::RobotPath(recorded.drive, route_config, scene.world.terrain(), drive_seed);
  Eigen::Isometry3d T_map_world = Eigen::Isometry3d::Identity();
  if (o.session > 1) {
    sim::RouteConfig first = route_config;
    first.kind = sim::route_kind_from_string(o.first_route.empty() ? o.route : o.first_route);
    first.max_duration_s = 0.0;
    T_map_world =
        sim::RobotPath(sim::route_waypoints(first.kind, scene.layout), first, scene.world.terrain(), o.seed)
            .pose(0.0)
            .inverse();
  }
  const sim::ScanSimulator simulator(scene.world, model, sim::ScanSimConfig{drive_seed, o.threads});

  const double period = model.scan_period_s();
  const auto sweeps = static_cast<std::size_t>(std::floor(path.duration_s() / period));
  const std::size_t scans = (sweeps + o.every - 1) / o.every;  // sweeps 0, every, 2 every, ...
  if (scans == 0) throw std::invalid_argument("the route is shorter than one scan period");
  if (o.format == "bin" || o.format == "both") fs::create_directories(out / "velodyne");
  if (o.format == "pcd" || o.format == "both") fs::create_directories(out / "pcd");
  const auto bag = open_bag_writer(o, out);
  const auto bag2 = open_bag2_writer(o, out);

  Trajectory gt;
  Progress progress("simulate", scans);
  std::size_t points = 0;
  for (std::size_t i = 0; i < scans; ++i) {
    const std::size_t sweep = i * o.every;  // the scan's noise is the sweep's: --every keeps a subset
    const double t = static_cast<double>(sweep) * period;
    const PointCloud scan = simulator.simulate(path, t, sweep);
    points += scan.size();
    write_scan(out, o.format, i, scan);
    if (bag) bag->write(scan);
    if (bag2) bag2->write(scan);
    gt.stamps_s.push_back(t);
    gt.poses.push_back(T_map_world * path.pose(t));
    progress.update(i + 1);
  }
  if (bag) bag->commit();
  if (bag2) bag2->close();
  const double sim_s = progress.elapsed_s();
  progress.finish();

  io::write_times(out / "times.txt", gt.stamps_s);
  if (o.format == "pcd" || o.format == "both") io::write_times(out / "pcd" / "times.txt", gt.stamps_s);
  io::write_kitti_trajectory(out / "poses.txt", gt);
  io::write_tum_trajectory(out / "poses_tum.txt", gt);
  io::write_kitti_calib(out / "calib.txt", Eigen::Isometry3d::Identity());
  write_extras(o, out, scene, path, gt);

  const double rate = static_cast<double>(scans) / sim_s;
  write_json_file(out / "simulation.json",
                  {{"scene", scene_config.name},
                   {"route", o.route_file.empty() ? o.route : o.route_file},
                   {"sensor", model.name},
                   {"seed", o.seed},
                   {"session", o.session},
                   {"poses_frame", o.session > 1 ? "session 1's map (its first pose)" : "world"},
                   {"scans", scans},
                   {"every", o.every},
                   {"points_per_scan_mean", static_cast<double>(points) / static_cast<double>(scans)},
                   {"duration_s", path.duration_s()},
                   {"length_m", gt.length_m()},
                   {"route_length_m", path.length_m()},
                   {"simulation_s", sim_s},
                   {"scans_per_s", rate}});
  std::cout << fmt::format(
      "{} scans ({:.0f} points each) of {} over {:.1f} m in {:.1f} s; {:.1f} scans/s -> {}\n", scans,
      static_cast<double>(points) / static_cast<double>(scans), scene_config.name, gt.length_m(),
      path.duration_s(), rate, out.string());
  return 0;
}

}  // namespace

Runner register_simulate(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  auto* sub =
      app.add_subcommand("simulate",
                         "Simulate a LiDAR recording in an orchard or vineyard, with exact ground truth, as "
                         "a KITTI-style sequence (velodyne/*.bin, times.txt, poses.txt, calib.txt)");
  sub->add_option("--scene", o->scene,
                  "Scene preset (vineyard, orchard) or a YAML scene file (config/scenes/)")
      ->capture_default_str();
  sub->add_option(
         "--route", o->route,
         "serpentine (the rows in turn, back to the start, ~1.7 km), perimeter, or short (60-120 s with "
         "revisits, for tests and the demo)")
      ->check(CLI::IsMember({"serpentine", "perimeter", "short"}))
      ->capture_default_str();
  sub->add_option(
         "--route-file", o->route_file,
         "Drive a recorded trajectory instead (KITTI or TUM poses): centred in the plot, which grows "
         "to hold it, with a road cleared along it; its own speed and timing")
      ->check(CLI::ExistingFile);
  sub->add_option("--route-frame", o->route_frame,
                  "Frame of --route-file: z-up, camera (KITTI's: x right, y down, z forward) or auto (the "
                  "axis that moves least is vertical)")
      ->check(CLI::IsMember({"auto", "z-up", "camera"}))
      ->capture_default_str();
  sub->add_option("--route-rate", o->route_rate_hz, "Pose rate of a --route-file without times (KITTI), Hz")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--road-half-width", o->road_half_width_m,
                  "Half width of the road cleared along a --route-file, m")
      ->check(CLI::Range(0.0, 50.0))
      ->capture_default_str();
  sub->add_option("--sensor", o->sensor,
                  "LiDAR preset: os1-64, os1-64-2048, hdl-64e, vlp-16, os0-32/64/128, os1-32/128, "
                  "os2-32/64/128, vlp-32c, hdl-32e, pandar-xt32, pandar-qt64")
      ->capture_default_str();
  sub->add_option("--out", o->out, "Output directory")->required();
  sub->add_option("--duration", o->duration_s, "Stop after this many seconds (0: the whole route)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "Seed of the world, the motion and the sensor noise")
      ->capture_default_str();
  sub->add_option(
         "--format", o->format,
         "Scans as bin (KITTI velodyne/), pcd (pcd/, binary_compressed with ring and time fields), both, "
         "bag (scans.bag: ROS 1 sensor_msgs/PointCloud2 on /points, lz4; needs a ROS build), or a ROS 2 "
         "bag directory scans/ with the same topic: mcap (zstd chunks) or db3 (SQLite)")
      ->check(CLI::IsMember({"bin", "pcd", "both", "bag", "mcap", "db3"}))
      ->capture_default_str();
  sub->add_option("--bag-layout", o->bag_layout,
                  "PointCloud2 field layout of --format bag, mcap or db3: ouster or velodyne")
      ->check(CLI::IsMember({"ouster", "velodyne"}))
      ->capture_default_str();
  sub->add_option(
         "--session", o->session,
         "Session N of the same world (same --seed): another drive over the route's ground (another "
         "start, the other way round on even sessions, its own motion and sensor noise), poses.txt in "
         "session 1's map frame")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option(
         "--first-route", o->first_route,
         "With --session > 1: session 1's route, whose first pose is the map frame (default: --route)")
      ->check(CLI::IsMember({"serpentine", "perimeter", "short"}));
  sub->add_option("--threads", o->threads, "Ray-casting threads (0: all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_option("--every", o->every,
                  "Keep every Nth sweep only (a keyframe-rate recording for loop-detection tests; the "
                  "front end needs every sweep)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_flag("--force", o->force, "Replace a recording already in --out");
  sub->add_flag("--no-world", o->no_world, "Do not write world.ply (the world's point sample)");
  return [o] { return run_simulate(*o); };
}

}  // namespace arbor::cli
