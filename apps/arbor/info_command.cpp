// `arbor info`: what a point cloud, a scan directory, a ROS 1 or ROS 2 bag or a trajectory file holds.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>

#include "arbor/io/error.hpp"
#include "arbor/io/frontend_yaml.hpp"
#include "arbor/io/gnss.hpp"
#include "arbor/io/map_bundle.hpp"
#include "arbor/io/point_cloud_io.hpp"
#include "arbor/io/scan_sequence.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/ros2/bag2.hpp"
#include "arbor/ros2/bag2_scans.hpp"
#include "arbor/ros2/point_cloud2_cdr.hpp"
#include "commands.hpp"
#include "scan_input.hpp"
#ifdef ARBOR_HAVE_ROS
#include "arbor/ros/bag_info.hpp"
#include "arbor/ros/bag_reader.hpp"
#endif

namespace arbor::cli {
namespace {

std::string describe_cloud(const PointCloud& c) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f hi = -lo;
  float max_range = 0.0f;
  for (const auto& p : c.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    max_range = std::max(max_range, p.norm());
  }
  std::string s = fmt::format("points {}", c.size());
  if (c.is_organised()) s += fmt::format(" (organised {} x {})", c.height, c.width);
  s += fmt::format("\nchannels: xyz{}{}{}\n", c.has_intensity() ? " intensity" : "",
                   c.has_ring() ? " ring" : "", c.has_time() ? " time" : "");
  if (!c.empty()) {
    s += fmt::format(
        "bounds: x [{:.2f}, {:.2f}]  y [{:.2f}, {:.2f}]  z [{:.2f}, {:.2f}] m, max range {:.2f} m\n", lo.x(),
        hi.x(), lo.y(), hi.y(), lo.z(), hi.z(), max_range);
  }
  if (c.has_ring()) {
    const auto [rmin, rmax] = std::minmax_element(c.ring.begin(), c.ring.end());
    s += fmt::format("rings: {} .. {}\n", *rmin, *rmax);
  }
  if (c.has_time()) {
    const auto [tmin, tmax] = std::minmax_element(c.time_s.begin(), c.time_s.end());
    s += fmt::format("point times: {:.6f} .. {:.6f} s\n", *tmin, *tmax);
  }
  return s;
}

std::string describe_trajectory(const Trajectory& t) {
  std::string s = fmt::format("poses {}  length {:.3f} m", t.size(), t.length_m());
  if (t.has_stamps() && !t.empty())
    s += fmt::format("  time {:.3f} .. {:.3f} s ({:.3f} s)", t.stamps_s.front(), t.stamps_s.back(),
                     t.stamps_s.back() - t.stamps_s.front());
  return s + (t.has_orientation ? "\n" : "  (positions only)\n");
}

// "x float32 @0, ...; point_step 48, 64 x 1024" of a PointCloud2 layout (ROS 1's or ROS 2's fields).
template <class Fields, class TypeName>
std::string describe_fields(const Fields& fields, TypeName type_name, std::uint32_t point_step,
                            std::uint32_t height, std::uint32_t width) {
  std::string s;
  for (const auto& f : fields)
    s += fmt::format("{}{} {}{} @{}", s.empty() ? "" : ", ", f.name, type_name(f),
                     f.count > 1 ? fmt::format("[{}]", f.count) : std::string(), f.offset);
  return fmt::format("    fields: {}; point_step {}, {} x {}\n", s, point_step, height, width);
}

// The bag's storage, compression, topics, types and counts; for a PointCloud2 topic the first
// message's layout, and the first cloud of the first of them decoded.
std::string describe_bag2(const std::string& path) {
  const ros2::Bag2 bag(path);
  const std::vector<ros2::Bag2Topic> topics = bag.topics();
  const auto plural = [](std::size_t n, const char* word) {
    return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s");
  };
  std::string s = fmt::format("ROS 2 bag ({}, {}): {}, {}, {}, {:.3f} .. {:.3f} s ({:.3f} s)\n",
                              bag.storage(), bag.compression(), plural(bag.files().size(), "file"),
                              plural(topics.size(), "topic"), plural(bag.message_count(), "message"),
                              bag.start_s(), bag.end_s(), bag.end_s() - bag.start_s());
  std::string first_cloud_topic;
  for (const ros2::Bag2Topic& t : topics) {
    s += fmt::format("  {}  {}  {} messages ({})\n", t.name, t.type, t.messages, t.serialization_format);
    if (t.type != ros2::kPointCloud2Type || t.messages == 0) continue;
    if (first_cloud_topic.empty()) first_cloud_topic = t.name;
    const ros2::Bag2MessageRef first = bag.messages(t.name).front();
    const std::vector<std::uint8_t> bytes = bag.read(first);
    const io::PointCloud2View v =
        ros2::parse_point_cloud2(bytes.data(), bytes.size(), bag.file_of(first), t.name);
    s += describe_fields(
        v.fields, [](const io::PointField& f) { return io::point_field_type_name(f.datatype); }, v.point_step,
        v.height, v.width);
  }
  if (!first_cloud_topic.empty()) {
    const ros2::Bag2Scans scans(path, first_cloud_topic);
    s += scans.describe() + "\n";
    s += "first scan of " + first_cloud_topic + ": " + describe_cloud(scans.read(0));
  }
  return s;
}

#ifdef ARBOR_HAVE_ROS
// Topics, types and counts from the index; for PointCloud2 topics the first message's layout, and
// the first cloud of the first of them decoded (which checks the layout is one arbor reads).
std::string describe_bag(const std::string& path) {
  const ros::BagInfo info = ros::read_bag_info(path);
  std::string s =
      fmt::format("ROS1 bag: {} topics, {} messages, {:.3f} .. {:.3f} s ({:.3f} s)\n", info.topics.size(),
                  info.messages, info.start_s, info.end_s, info.end_s - info.start_s);
  std::string first_cloud_topic;
  for (const ros::BagTopicInfo& t : info.topics) {
    s += fmt::format("  {}  {}  {} messages\n", t.topic, t.type, t.messages);
    if (t.type != ros::kPointCloud2Type || t.fields.empty()) continue;
    if (first_cloud_topic.empty()) first_cloud_topic = t.topic;
    s += describe_fields(
        t.fields, [](const ros::PointFieldInfo& f) { return f.type; }, t.point_step, t.height, t.width);
  }
  if (!first_cloud_topic.empty()) {
    const ros::BagScans scans(path, first_cloud_topic);
    s += scans.describe() + "\n";
    s += "first scan of " + first_cloud_topic + ": " + describe_cloud(scans.read(0));
  }
  return s;
}
#endif

// A map bundle, read whole (every file checked against the manifest).
std::string describe_map_bundle(const std::string& path) {
  const io::MapBundle b = io::read_map_bundle(path);
  const io::MapManifest m = io::read_map_manifest(path);
  std::size_t loops = 0;
  for (const backend::PoseEdge& e : b.graph.edges()) loops += e.kind == backend::EdgeKind::Loop;
  std::string per_session;
  for (int s = 1; s <= b.sessions; ++s) {
    const auto n = std::count_if(b.keyframes.begin(), b.keyframes.end(),
                                 [s](const io::BundleKeyframe& k) { return k.session == s; });
    per_session += fmt::format("{}{}", s > 1 ? ", " : "", n);
  }
  std::size_t points = 0;
  for (const io::BundleKeyframe& k : b.keyframes) points += k.cloud.size();
  const frontend::LidarFrontendConfig fe =
      io::read_frontend_config(std::filesystem::path(path) / "config.yaml");
  return fmt::format(
      "map bundle, format version {} ({})\n"
      "{} keyframes in {} session(s) ({}), {} keyframe points; {} odometry and {} loop edges\n"
      "extent {:.1f} m x {:.1f} m, keyframe path {:.1f} m; map.pcd: {} points\n"
      "sensor {}, front end {}; Scan Context {} x {} to {:.0f} m\n",
      b.version, b.written_by.empty() ? "writer unknown" : b.written_by, b.keyframes.size(), b.sessions,
      per_session, points, b.graph.edges().size() - loops, loops, m.extent_m[0], m.extent_m[1], m.path_m,
      m.map_points, fe.sensor.name, frontend::to_string(fe.kind), b.scan_context.rings,
      b.scan_context.sectors, b.scan_context.max_range_m);
}

int run_info(const std::string& path, const std::string& kind) {
  namespace fs = std::filesystem;
  std::string out = path + "\n";
  if (io::is_map_bundle(path)) {
    out += describe_map_bundle(path);
  } else if (ros2::is_bag2(path)) {
    out += describe_bag2(path);
  } else if (fs::is_directory(path)) {
    const io::ScanSequence seq(path);
    out += fmt::format("scan sequence: {} scans, {} .. {}\n", seq.size(), seq.path(0).filename().string(),
                       seq.path(seq.size() - 1).filename().string());
    out += seq.has_times() ? fmt::format("stamps from times.txt: {:.3f} .. {:.3f} s\n", seq.stamp_s(0),
                                         seq.stamp_s(seq.size() - 1))
                           : "no times.txt: stamps assumed 0.1 s apart\n";
    out += "first scan: " + describe_cloud(seq.read(0));
  } else if (is_bag_file(path)) {
#ifdef ARBOR_HAVE_ROS
    out += describe_bag(path);
#else
    throw io::FileError(path, "", "is a ROS1 bag, but arbor was built without ROS");
#endif
  } else if (kind == "gnss") {
    out += "GNSS, local ENU: " + describe_trajectory(io::read_gnss_trajectory(path));
  } else if (io::is_point_cloud_file(path)) {
    out += describe_cloud(io::read_point_cloud(path));
  } else {
    const auto format = io::detect_trajectory_format(path);
    const Trajectory t = format == io::TrajectoryFormat::Kitti ? io::read_kitti_trajectory(path)
                                                               : io::read_tum_trajectory(path);
    out += (format == io::TrajectoryFormat::Kitti ? "KITTI trajectory: " : "TUM trajectory: ") +
           describe_trajectory(t);
  }
  std::cout << out;
  return 0;
}

}  // namespace

Runner register_info(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto kind = std::make_shared<std::string>("auto");
  auto* sub = app.add_subcommand(
      "info",
      "Describe a point cloud (.bin/.pcd/.ply), a scan directory, a ROS 1 or ROS 2 bag, a map bundle, or a "
      "trajectory (KITTI/TUM) or GNSS file; validates it fully");
  sub->add_option("path", *path, "File or directory")->required()->check(CLI::ExistingPath);
  sub->add_option("--kind", *kind, "auto, or gnss for a GNSS CSV / NMEA log")
      ->check(CLI::IsMember({"auto", "gnss"}))
      ->capture_default_str();
  return [path, kind] { return run_info(*path, *kind); };
}

}  // namespace arbor::cli
