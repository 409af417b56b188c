#pragma once
// Small run directories written by the tests themselves, in the layout `arbor run` writes: a
// trajectory (TUM and KITTI), a pose graph whose nodes are the keyframes, loops.csv, a map and
// summary.json. Known geometry, so that what the report draws can be checked.
#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "arbor/backend/pose_graph.hpp"
#include "arbor/io/g2o.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "test_support.hpp"

namespace arbor::test {

/// A 40-pose loop around a 10 m x 6 m rectangle-ish ellipse, 0.1 s apart, T_world_body.
inline Trajectory ellipse_trajectory(std::size_t n = 40) {
  Trajectory t;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * static_cast<double>(i) / static_cast<double>(n);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(5.0 * std::sin(a), 3.0 - 3.0 * std::cos(a), 0.1 * std::sin(3 * a));
    T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t.poses.push_back(T);
    t.stamps_s.push_back(0.1 * static_cast<double>(i));
  }
  return t;
}

/// A map of `n` points on a slope (z grows with x) with intensity growing with y.
inline PointCloud slope_map(std::size_t n = 2000) {
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    const float x = -8.0f + 16.0f * static_cast<float>(i % 50) / 49.0f;
    const float y = -2.0f + 10.0f * static_cast<float>(i / 50) / static_cast<float>(n / 50);
    c.points.emplace_back(x, y, 0.2f * x);
    c.intensity.push_back(10.0f * y + 30.0f);
  }
  c.width = static_cast<std::uint32_t>(n);
  return c;
}

inline nlohmann::json summary_for(const std::string& mode, std::size_t accepted) {
  return {{"mode", mode},
          {"input", "/data/orchard_a"},
          {"length_m", 25.5},
          {"wall_time_s", 3.24},
          {"cpu_percent", 150.0},
          {"ms_per_frame", {{"mean", 20.0}, {"median", 18.0}, {"p95", 30.0}, {"max", 40.0}}},
          {"stage_ms_mean",
           {{"deskew", 0.5}, {"projection", 1.0}, {"ground", 0.7}, {"mapping", 6.0}, {"loop_closure", 4.5}}},
          {"loops", {{"proposed", 2}, {"accepted", accepted}}}};
}

/// Writes a run directory for `mode`: keyframes are every 5th pose (graph node k = pose 5k); loops.csv
/// holds an accepted loop 7 -> 1 and a rejected one 6 -> 0.
inline void write_run_dir(const std::filesystem::path& dir, const std::string& mode,
                          const Trajectory& t = ellipse_trajectory()) {
  std::filesystem::create_directories(dir);
  io::write_tum_trajectory(dir / "trajectory_tum.txt", t);
  io::write_kitti_trajectory(dir / "trajectory.txt", t);
  backend::PoseGraph g;
  for (std::size_t k = 0; 5 * k < t.size(); ++k) g.add_node(k, t.poses[5 * k], k == 0);
  io::write_g2o(dir / "graph.g2o", g);
  write_text(dir / "loops.csv",
             "query,match,query_stamp_s,match_stamp_s,distance,gated,registered,fitness,alternative_fitness,"
             "accepted,x,y,z,yaw_deg,registration_ms\n"
             "6,0,3.000000,0.000000,0.3,0,1,0.2,0.3,0,0,0,0,0,10.0\n"
             "7,1,3.500000,0.500000,0.1,0,1,0.05,0.2,1,0.1,0,0,1.0,12.0\n");
  io::write_pcd(dir / "map.pcd", slope_map(), io::PcdEncoding::BinaryCompressed);
  write_text(dir / "summary.json", summary_for(mode, 1).dump(2));
}

/// `t` moved by a rigid transform: what a ground truth in another world frame looks like.
inline Trajectory moved(const Trajectory& t, const Eigen::Isometry3d& T_new_world) {
  Trajectory m = t;
  m.transform(T_new_world);
  return m;
}

inline Eigen::Isometry3d some_transform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(58.0, -4.0, 1.0);
  return T;
}

inline std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t i = text.find(what); i != std::string::npos; i = text.find(what, i + what.size())) ++n;
  return n;
}

}  // namespace arbor::test
