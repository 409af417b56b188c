#pragma once
// Simulated LiDAR scans for the bag tests (ROS 1 and ROS 2): an OS1-64 (with its noise, dropouts and
// mixed pixels) inside four walls on flat ground, so clouds have every channel and realistic sizes.
// Header-only: a test executable that includes it links arbor::sim.
#include <Eigen/Geometry>
#include <cstddef>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/terrain.hpp"
#include "arbor/sim/world.hpp"

namespace arbor::test {

namespace walled_detail {

inline sim::Box wall(float cx, float cy, float half_x, float half_y) {
  return sim::Box{Eigen::Vector3f(cx, cy, 15.0f), Eigen::Vector3f(half_x, half_y, 20.0f), 0.0f,
                  sim::Material::Concrete};
}

inline sim::World walled_world() {
  sim::TerrainConfig terrain;
  terrain.amplitude_m = 0.0f;
  terrain.waves = 0;
  sim::Solids solids;
  solids.boxes = {wall(30.5f, 0, 0.5f, 31), wall(-30.5f, 0, 0.5f, 31), wall(0, 30.5f, 31, 0.5f),
                  wall(0, -30.5f, 31, 0.5f)};
  return sim::World(
      sim::Terrain(terrain, 1, Eigen::AlignedBox2f(Eigen::Vector2f(-60, -60), Eigen::Vector2f(60, 60)), {}),
      solids);
}

}  // namespace walled_detail

/// `count` sweeps 0.1 s apart from stamp `t0_s`, the sensor moving 0.3 m along x per sweep.
inline std::vector<PointCloud> simulated_scans(std::size_t count, double t0_s = 0.0) {
  const sim::World world = walled_detail::walled_world();
  const sim::ScanSimulator simulator(world, sim::lidar_preset("os1-64"), sim::ScanSimConfig{7, 2});
  std::vector<PointCloud> scans;
  for (std::size_t i = 0; i < count; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() << 0.3 * static_cast<double>(i), 0.0, 1.5;
    scans.push_back(simulator.simulate_at(T, t0_s + 0.1 * static_cast<double>(i), i));
  }
  return scans;
}

}  // namespace arbor::test
