#include "ros_test_scans.hpp"

#include <Eigen/Geometry>

#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/terrain.hpp"
#include "arbor/sim/world.hpp"

namespace arbor::test {

namespace {

sim::Box wall(float cx, float cy, float half_x, float half_y) {
  return sim::Box{Eigen::Vector3f(cx, cy, 15.0f), Eigen::Vector3f(half_x, half_y, 20.0f), 0.0f,
                  sim::Material::Concrete};
}

sim::World walled_world() {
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

}  // namespace

std::vector<PointCloud> simulated_scans(std::size_t count, double t0_s) {
  const sim::World world = walled_world();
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
