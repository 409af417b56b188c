#pragma once
// Point-cloud pairs with known transforms for the registration tests: the real pair of
// ../shared/data/registration (small_gicp's test data), consecutive KITTI scans against the
// official ground truth, and simulated vineyard scans taken near one another.
#include <Eigen/Geometry>

#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "arbor/core/voxel_grid.hpp"
#include "arbor/io/kitti_bin.hpp"
#include "arbor/io/kitti_calib.hpp"
#include "arbor/io/ply.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"
#include "test_support.hpp"

namespace arbor::registration::fixtures {

struct Pair {
  std::vector<Eigen::Vector3f> source, target;
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();  ///< the reference
};

inline std::vector<Eigen::Vector3f> downsampled(const std::vector<Eigen::Vector3f>& pts, double leaf_m) {
  return leaf_m > 0.0 ? voxel_centroids(pts, leaf_m) : pts;
}

/// The real 32-ring pair and its reference transform (the source project accepts 2.5 deg / 0.2 m).
inline Pair real_pair(double leaf_m = 0.0) {
  const auto dir = test::data_dir() / "registration";
  Pair p;
  p.source = downsampled(io::read_ply(dir / "source.ply").points, leaf_m);
  p.target = downsampled(io::read_ply(dir / "target.ply").points, leaf_m);
  std::ifstream in(dir / "T_target_source.txt");
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      if (!(in >> M(r, c))) throw std::runtime_error("T_target_source.txt: expected 16 numbers");
  p.T_target_source.matrix() = M;
  return p;
}

/// KITTI scans `target_frame` and `source_frame` of a sequence in ../shared/data/kitti, with the
/// ground-truth transform between them in the LiDAR frame (05 and 07 agree with their GT; for 00
/// the data README says the first frames' GT is wrong).
inline Pair kitti_pair(const std::string& sequence, int target_frame, int source_frame, double leaf_m = 0.0) {
  const auto seq = test::data_dir() / "kitti" / "sequences" / sequence;
  const Eigen::Isometry3d Tr = io::read_kitti_calib_tr(seq / "calib.txt");
  const Trajectory gt = io::camera_poses_to_lidar(
      io::read_kitti_trajectory(test::data_dir() / "kitti" / "poses" / (sequence + ".txt")), Tr);
  auto scan = [&](int k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.bin", k);
    return downsampled(io::read_kitti_bin(seq / "velodyne" / name).points, leaf_m);
  };
  Pair p;
  p.target = scan(target_frame);
  p.source = scan(source_frame);
  p.T_target_source = gt.poses.at(static_cast<std::size_t>(target_frame)).inverse() *
                      gt.poses.at(static_cast<std::size_t>(source_frame));
  return p;
}

/// The vineyard scene, built once per test process (a few seconds).
inline const sim::Scene& vineyard() {
  static const sim::Scene scene = sim::build_scene(sim::scene_preset("vineyard"));
  return scene;
}

/// A sensor pose 1 m above the ground in alley `alley` at `y_m` along it, heading `yaw_rad`
/// (0 = along +y).
inline Eigen::Isometry3d alley_pose(std::size_t alley, double y_m, double yaw_rad) {
  const sim::Scene& scene = vineyard();
  const double x = scene.layout.alley_x_m().at(alley);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2 + yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(
      x, y_m,
      static_cast<double>(scene.world.terrain().height(static_cast<float>(x), static_cast<float>(y_m))) +
          1.0);
  return T;
}

/// Simulated OS1-64 scans from two sensor poses (world frame), static sweeps; the reference is the
/// exact relative pose.
inline Pair vineyard_pair(const Eigen::Isometry3d& T_world_target, const Eigen::Isometry3d& T_world_source,
                          double leaf_m = 0.0) {
  const sim::ScanSimulator simulator(vineyard().world, sim::lidar_preset("os1-64"), {});
  Pair p;
  p.target = downsampled(simulator.simulate_at(T_world_target, 0.0, 1).points, leaf_m);
  p.source = downsampled(simulator.simulate_at(T_world_source, 0.0, 2).points, leaf_m);
  p.T_target_source = T_world_target.inverse() * T_world_source;
  return p;
}

/// As vineyard_pair, each cloud a local submap: the scans from the pose and from each offset before
/// or after it along its x axis, merged in the pose's frame (the loop pipeline registers keyframe
/// submaps, as LeGO-LOAM does: one scan of a vine row repeats every vine).
inline Pair vineyard_submap_pair(const Eigen::Isometry3d& T_world_target,
                                 const Eigen::Isometry3d& T_world_source,
                                 const std::vector<double>& target_dx_m,
                                 const std::vector<double>& source_dx_m, double leaf_m) {
  const sim::ScanSimulator simulator(vineyard().world, sim::lidar_preset("os1-64"), {});
  std::uint64_t seed = 10;
  auto submap = [&](const Eigen::Isometry3d& centre, const std::vector<double>& offsets) {
    std::vector<Eigen::Vector3f> merged;
    for (const double dx : offsets) {
      const Eigen::Isometry3d T = centre * Eigen::Translation3d(dx, 0.0, 0.0);
      const Eigen::Isometry3f T_centre_scan = (centre.inverse() * T).cast<float>();
      for (const auto& p : simulator.simulate_at(T, 0.0, seed++).points) merged.push_back(T_centre_scan * p);
    }
    return downsampled(merged, leaf_m);
  };
  Pair p;
  p.target = submap(T_world_target, target_dx_m);
  p.source = submap(T_world_source, source_dx_m);
  p.T_target_source = T_world_target.inverse() * T_world_source;
  return p;
}

/// Both clouds the scans from the pose and span_m before and after it.
inline Pair vineyard_submap_pair(const Eigen::Isometry3d& T_world_target,
                                 const Eigen::Isometry3d& T_world_source, double span_m, double leaf_m) {
  return vineyard_submap_pair(T_world_target, T_world_source, {-span_m, 0.0, span_m}, {-span_m, 0.0, span_m},
                              leaf_m);
}

/// Rotation angle (deg) and translation (m) of the error between two transforms.
struct PoseError {
  double rot_deg = 0.0;
  double trans_m = 0.0;
};
inline PoseError pose_error(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& reference) {
  const Eigen::Isometry3d E = reference.inverse() * estimate;
  return {Eigen::AngleAxisd(E.linear()).angle() * 180.0 / M_PI, E.translation().norm()};
}

/// `T` moved by `trans_m` along a fixed direction and rotated by `rot_deg` about a fixed axis
/// (both given), for initial-guess perturbations.
inline Eigen::Isometry3d perturbed(const Eigen::Isometry3d& T, const Eigen::Vector3d& dir, double trans_m,
                                   const Eigen::Vector3d& axis, double rot_deg) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = Eigen::AngleAxisd(rot_deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  D.translation() = dir.normalized() * trans_m;
  return T * D;
}

}  // namespace arbor::registration::fixtures
