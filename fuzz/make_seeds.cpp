// Writes the seed corpus fuzz/corpus/<reader>/: small valid files made by the project's own
// writers (so the seeds follow the formats exactly as the readers expect them), a few hand-written
// text variants, and the YAML presets of config/. Run by `scripts/fuzz.sh --seeds`.
//
//     fuzz_make_seeds <corpus dir> <config dir>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "arbor/io/frontend_yaml.hpp"
#include "arbor/io/g2o.hpp"
#include "arbor/io/gnss.hpp"
#include "arbor/io/kitti_bin.hpp"
#include "arbor/io/kitti_calib.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/scene_yaml.hpp"
#include "arbor/io/sensor_yaml.hpp"
#include "arbor/io/trajectory_io.hpp"
#ifdef ARBOR_HAVE_ROS
#include "arbor/ros/bag_writer.hpp"
#endif

namespace fs = std::filesystem;
using namespace arbor;

namespace {

// A small cloud with every channel: 2 rings x 4 columns.
PointCloud small_cloud(bool organised) {
  PointCloud cloud;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 4; ++c) {
      cloud.points.emplace_back(1.0F + static_cast<float>(c), 0.5F * static_cast<float>(r), -0.25F);
      cloud.intensity.push_back(10.0F * static_cast<float>(c));
      cloud.ring.push_back(static_cast<std::uint16_t>(r));
      cloud.time_s.push_back(0.01F * static_cast<float>(c));
    }
  }
  cloud.width = organised ? 4 : 0;
  cloud.height = organised ? 2 : 1;
  cloud.stamp_s = 12.5;
  return cloud;
}

Trajectory small_trajectory() {
  Trajectory trajectory;
  for (int i = 0; i < 3; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.rotate(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ()));
    pose.translation() = Eigen::Vector3d(0.5 * i, 0.1 * i, 0.0);
    trajectory.poses.push_back(pose);
    trajectory.stamps_s.push_back(100.0 + 0.1 * i);
  }
  return trajectory;
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
}

// NMEA sentence with its checksum (XOR of the bytes between '$' and '*').
std::string nmea(const std::string& body) {
  unsigned sum = 0;
  for (const char c : body) sum ^= static_cast<unsigned char>(c);
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X\r\n", sum);
  return "$" + body + tail;
}

void point_cloud_seeds(const fs::path& corpus) {
  io::write_kitti_bin(corpus / "kitti_bin" / "small.bin", small_cloud(false));
  const std::vector<std::pair<io::PcdEncoding, std::string>> pcd = {
      {io::PcdEncoding::Ascii, "ascii"},
      {io::PcdEncoding::Binary, "binary"},
      {io::PcdEncoding::BinaryCompressed, "compressed"}};
  for (const auto& [encoding, name] : pcd) {
    io::write_pcd(corpus / "pcd" / (name + ".pcd"), small_cloud(false), encoding);
    io::write_pcd(corpus / "pcd" / (name + "_organised.pcd"), small_cloud(true), encoding);
  }
  const std::vector<std::pair<io::PlyEncoding, std::string>> ply = {
      {io::PlyEncoding::Ascii, "ascii"},
      {io::PlyEncoding::BinaryLittleEndian, "le"},
      {io::PlyEncoding::BinaryBigEndian, "be"}};
  for (const auto& [encoding, name] : ply)
    io::write_ply(corpus / "ply" / (name + ".ply"), small_cloud(false), encoding);
}

void trajectory_seeds(const fs::path& corpus) {
  const Trajectory trajectory = small_trajectory();
  io::write_kitti_trajectory(corpus / "kitti_trajectory" / "poses.txt", trajectory);
  io::write_tum_trajectory(corpus / "tum_trajectory" / "tum.txt", trajectory);
  write_text(corpus / "tum_trajectory" / "comments.txt", "# t x y z qx qy qz qw\n1.0 0 0 0 0 0 0 1\n");
  io::write_times(corpus / "times" / "times.txt", trajectory.stamps_s);
  Eigen::Isometry3d T_cam_lidar = Eigen::Isometry3d::Identity();
  T_cam_lidar.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  T_cam_lidar.translation() = Eigen::Vector3d(0.01, -0.07, -0.27);
  io::write_kitti_calib(corpus / "kitti_calib" / "calib.txt", T_cam_lidar);

  backend::PoseGraph graph;
  for (std::size_t i = 0; i < 3; ++i) graph.add_node(i, trajectory.poses[i], i == 0);
  graph.add_edge(0, 1, trajectory.poses[0].inverse() * trajectory.poses[1], backend::Matrix6d::Identity(),
                 backend::EdgeKind::Odometry);
  graph.add_edge(1, 2, trajectory.poses[1].inverse() * trajectory.poses[2], backend::Matrix6d::Identity(),
                 backend::EdgeKind::Odometry);
  graph.add_edge(0, 2, trajectory.poses[0].inverse() * trajectory.poses[2],
                 10.0 * backend::Matrix6d::Identity(), backend::EdgeKind::Loop);
  io::write_g2o(corpus / "g2o" / "graph.g2o", graph);
}

void gnss_seeds(const fs::path& corpus) {
  const std::vector<io::GeodeticFix> fixes = {{0.0, 48.1, 11.5, 520.0}, {1.0, 48.10001, 11.50002, 520.5}};
  io::write_gnss_csv(corpus / "gnss_csv" / "fixes.csv", fixes);
  write_text(corpus / "gnss_csv" / "reordered.csv",
             "alt,lon,extra,t,lat\n520,11.5,x,0,48.1\n521,11.6,y,1,48.2\n");
  write_text(corpus / "nmea" / "gga.nmea",
             nmea("GPGGA,235959.00,4806.0000,N,01130.0000,E,1,08,0.9,520.0,M,47.0,M,,") +
                 nmea("GPRMC,000000.00,A,4806.0000,N,01130.0000,E,0.0,0.0,010120,,,A") +
                 nmea("GNGGA,000000.50,4806.0010,S,01130.0020,W,4,12,0.7,521.0,M,,M,1.0,0001"));
  write_text(corpus / "nmea" / "no_checksum.nmea",
             "$GPGGA,120000,4806.0,N,01130.0,E,1,08,0.9,520.0,M,47.0,M,,\n");
}

void yaml_seeds(const fs::path& corpus, const fs::path& config) {
  io::write_frontend_config(corpus / "frontend_yaml" / "written.yaml", frontend::LidarFrontendConfig{});
  io::write_scene_config(corpus / "scene_yaml" / "written.yaml", io::load_scene("vineyard"));
  io::write_sensor_config(corpus / "sensor_yaml" / "written.yaml", frontend::sensor_preset("vlp-16"));
  const std::vector<std::pair<std::string, std::string>> dirs = {
      {"frontend", "frontend_yaml"}, {"scenes", "scene_yaml"}, {"sensors", "sensor_yaml"}};
  for (const auto& [from, to] : dirs) {
    for (const auto& entry : fs::directory_iterator(config / from)) {
      fs::copy_file(entry.path(), corpus / to / ("preset_" + entry.path().filename().string()),
                    fs::copy_options::overwrite_existing);
    }
  }
}

#ifdef ARBOR_HAVE_ROS
void bag_seeds(const fs::path& corpus) {
  std::vector<PointCloud> clouds = {small_cloud(false), small_cloud(false)};
  clouds[1].stamp_s = 12.6;
  arbor::ros::write_bag(corpus / "bag" / "velodyne_none.bag", "/points", clouds,
                        arbor::ros::PointCloud2Layout::Velodyne, arbor::ros::BagCompression::None);
  arbor::ros::write_bag(corpus / "bag" / "ouster_lz4.bag", "/points", clouds,
                        arbor::ros::PointCloud2Layout::Ouster, arbor::ros::BagCompression::Lz4);
  arbor::ros::write_bag(corpus / "bag" / "velodyne_bz2.bag", "/points", clouds,
                        arbor::ros::PointCloud2Layout::Velodyne, arbor::ros::BagCompression::Bz2);
}
#endif

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fuzz_make_seeds <corpus dir> <config dir>\n";
    return 2;
  }
  const fs::path corpus = argv[1];
  for (const char* reader :
       {"kitti_bin", "pcd", "ply", "kitti_trajectory", "tum_trajectory", "times", "kitti_calib", "g2o",
        "gnss_csv", "nmea", "frontend_yaml", "scene_yaml", "sensor_yaml", "bag"}) {
    fs::create_directories(corpus / reader);
  }
  point_cloud_seeds(corpus);
  trajectory_seeds(corpus);
  gnss_seeds(corpus);
  yaml_seeds(corpus, argv[2]);
#ifdef ARBOR_HAVE_ROS
  bag_seeds(corpus);
#endif
  return 0;
}
