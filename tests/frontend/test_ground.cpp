// Ground extraction: ridges and mount tilt on a controlled terrain, the simulated vineyard against
// its terrain, and the real KITTI road.
#include "arbor/frontend/ground.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "arbor/frontend/range_image.hpp"
#include "arbor/io/kitti_bin.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"
#include "test_constants.hpp"
#include "test_support.hpp"

namespace arbor::frontend {
namespace {

using ::arbor::test::kPi;

struct Score {
  std::size_t tp = 0, fp = 0, fn = 0, tn = 0;
  double precision() const { return static_cast<double>(tp) / static_cast<double>(tp + fp); }
  double recall() const { return static_cast<double>(tp) / static_cast<double>(tp + fn); }
};

/// Scores the ground labels of a projected simulator scan against its terrain: a return is ground
/// when its world point is within 5 cm of the terrain height. `keep(world point)` selects pixels.
template <class Pose, class Keep>
void score(const PointCloud& cloud, const Projection& p, const std::vector<std::uint8_t>& ground,
           int ground_rows, const sim::Terrain& terrain, const Pose& pose_at, const Keep& keep, Score& s) {
  for (std::size_t k = 0; k < ground.size(); ++k) {
    const std::int32_t i = p.image.source_index[k];
    if (i < 0 || static_cast<int>(k) / p.image.cols >= ground_rows) continue;
    const auto idx = static_cast<std::size_t>(i);
    const Eigen::Vector3d w = pose_at(cloud.time_s[idx]) * cloud.points[idx].cast<double>();
    if (!keep(w)) continue;
    const bool truth =
        std::abs(w.z() - terrain.height(static_cast<float>(w.x()), static_cast<float>(w.y()))) < 0.05;
    s.tp += truth && ground[k] ? 1 : 0;
    s.fp += !truth && ground[k] ? 1 : 0;
    s.fn += truth && !ground[k] ? 1 : 0;
    s.tn += !truth && !ground[k] ? 1 : 0;
  }
}

/// Flat terrain with one planting ridge along y at x = 5 (0.15 m high, 1.2 m wide: its flanks slope
/// up to 21 deg) and a wall at x = 12.
sim::World ridge_world() {
  sim::TerrainConfig config;
  config.amplitude_m = 0.0f;
  config.waves = 0;
  config.ridge_height_m = 0.15f;
  config.ridge_width_m = 1.2f;
  sim::Terrain terrain(config, 1, Eigen::AlignedBox2f(Eigen::Vector2f(-40, -40), Eigen::Vector2f(40, 40)),
                       {sim::Ridge{5.0f, -30.0f, 30.0f}});
  sim::Solids s;
  s.boxes = {
      sim::Box{Eigen::Vector3f(12.5f, 0, 2), Eigen::Vector3f(0.5f, 3, 2), 0.0f, sim::Material::Concrete}};
  return sim::World(std::move(terrain), std::move(s), 1.0f);
}

Score ridge_score(const GroundConfig& config, double pitch_deg, float mount_pitch_deg) {
  static const sim::World world = ridge_world();
  sim::LidarModel model = sim::lidar_preset("os1-64");
  model.dropout_probability = 0.0f;
  const sim::ScanSimulator simulator(world, model, sim::ScanSimConfig{5, 0});
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(pitch_deg * kPi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() << 0, 0, 1;
  const PointCloud cloud = simulator.simulate_at(T, 0.0, 1);
  SensorConfig sensor = sensor_preset("os1-64");
  sensor.mount_pitch_deg = mount_pitch_deg;
  if (pitch_deg != 0.0) sensor.ground_rows = 50;  // looking down, the sensor sees the ground higher up
  RangeProjector projector(sensor);
  const Projection p = projector.project(cloud);
  const std::vector<std::uint8_t> ground = extract_ground(p.image, sensor, config);
  Score s;
  const auto on_ridge = [](const Eigen::Vector3d& w) {
    return std::abs(w.x() - 5.0) < 0.6 && std::abs(w.y()) < 8;
  };
  score(
      cloud, p, ground, sensor.ground_rows, world.terrain(), [&T](float) { return T; }, on_ridge, s);
  Score wall;
  const auto on_wall = [](const Eigen::Vector3d& w) { return w.x() > 11.9 && w.z() > 0.05; };
  score(
      cloud, p, ground, sensor.ground_rows, world.terrain(), [&T](float) { return T; }, on_wall, wall);
  if (pitch_deg == 0.0) {
    EXPECT_GT(wall.fp + wall.tn, 100u);
    EXPECT_LE(wall.fp, 2u);  // the wall's foot at most, never its face
  }
  return s;
}

GroundConfig lego_loam() {
  GroundConfig c;
  c.max_angle_deg = 10.0f;
  c.max_slope_deg = 10.0f;  // no bending
  c.max_height_offset_m = 100.0f;
  return c;
}

TEST(Ground, FollowsTheFlanksOfARidge) {
  const Score ours = ridge_score(GroundConfig{}, 0.0, 0.0f);
  const Score lego = ridge_score(lego_loam(), 0.0, 0.0f);
  EXPECT_GT(ours.tp + ours.fn, 500u);
  EXPECT_GT(ours.recall(), 0.9);  // measured 0.93 (LeGO-LOAM's test: 0.40)
  EXPECT_GT(ours.precision(), 0.95);
  EXPECT_LT(lego.recall(), ours.recall() - 0.3);  // the angle test alone cuts the flanks
}

TEST(Ground, IsMeasuredAgainstTheExpectedMountTilt) {
  // A sensor pitched 15 deg nose down sees level ground sloping by up to 15 deg.
  const Score told = ridge_score(GroundConfig{}, 15.0, 15.0f);
  const Score not_told = ridge_score(GroundConfig{}, 15.0, 0.0f);
  EXPECT_GT(told.recall(), 0.88);  // measured 0.92, as level (0.93)
  EXPECT_LT(not_told.recall(), 0.7);
  const Eigen::Vector3f up = mount_up_vector(sensor_preset("os1-64"));
  EXPECT_LT((up - Eigen::Vector3f::UnitZ()).norm(), 1e-6f);
  SensorConfig tilted = sensor_preset("os1-64");
  tilted.mount_pitch_deg = 15.0f;
  const float s = std::sin(15.0f * static_cast<float>(kPi) / 180.0f);
  EXPECT_LT((mount_up_vector(tilted) - Eigen::Vector3f(-s, 0, std::sqrt(1 - s * s))).norm(), 1e-6f);
  tilted.mount_pitch_deg = 0.0f;
  tilted.mount_roll_deg = 15.0f;  // left side up: up leans to +y
  EXPECT_LT((mount_up_vector(tilted) - Eigen::Vector3f(0, s, std::sqrt(1 - s * s))).norm(), 1e-6f);
}

TEST(Ground, AgreesWithTheSimulatedVineyardTerrain) {
  const sim::Scene scene = sim::build_scene(sim::scene_preset("vineyard"));
  const SensorConfig sensor = sensor_preset("os1-64");
  RangeProjector projector(sensor);
  const sim::ScanSimulator simulator(scene.world, sim::lidar_preset("os1-64"), sim::ScanSimConfig{2, 0});
  Score alleys, headland;
  for (const sim::RouteKind kind : {sim::RouteKind::Serpentine, sim::RouteKind::Short}) {
    sim::RouteConfig route;
    route.kind = kind;
    const sim::RobotPath path(sim::route_waypoints(kind, scene.layout), route, scene.world.terrain(), 3);
    // Serpentine: inside the first two alleys, between the ridges; Short: in the south headland.
    const std::vector<double> times = kind == sim::RouteKind::Serpentine
                                          ? std::vector<double>{30, 110, 190, 330}
                                          : std::vector<double>{5, 35, 65};
    for (const double t : times) {
      const PointCloud cloud = simulator.simulate(path, t, static_cast<std::uint64_t>(t));
      const Projection p = projector.project(cloud);
      const std::vector<std::uint8_t> ground = extract_ground(p.image, sensor, GroundConfig{});
      const auto pose_at = [&](float dt) { return path.pose(t + static_cast<double>(dt)); };
      score(
          cloud, p, ground, sensor.ground_rows, scene.world.terrain(), pose_at,
          [](const auto&) { return true; }, kind == sim::RouteKind::Serpentine ? alleys : headland);
    }
  }
  // Measured 0.94 / 0.94 in the alleys (grass tufts 5-15 cm high are most of the false ground) and
  // 0.96 / 0.97 in the headland; LeGO-LOAM's test gives 0.92 / 0.91 in the alleys.
  EXPECT_GT(alleys.precision(), 0.91);
  EXPECT_GT(alleys.recall(), 0.91);
  EXPECT_GT(headland.precision(), 0.93);
  EXPECT_GT(headland.recall(), 0.93);
}

TEST(Ground, FindsTheRoadInKittiScans) {
  const SensorConfig sensor = sensor_preset("hdl-64e");
  RangeProjector projector(sensor);
  for (const std::string seq : {"00", "05", "07"}) {
    for (int frame = 0; frame < 10; frame += 3) {
      char name[16];
      std::snprintf(name, sizeof name, "%06d.bin", frame);
      const Projection p = projector.project(
          io::read_kitti_bin(test::data_dir() / "kitti" / "sequences" / seq / "velodyne" / name));
      const std::vector<std::uint8_t> ground = extract_ground(p.image, sensor, GroundConfig{});
      std::size_t labelled = 0, low = 0, lower_rows = 0;
      std::vector<float> z;
      for (std::size_t k = 0; k < ground.size(); ++k) {
        if (!p.image.valid(static_cast<int>(k) / p.image.cols, static_cast<int>(k) % p.image.cols)) continue;
        const bool lower = static_cast<int>(k) / p.image.cols < sensor.ground_rows;
        lower_rows += lower ? 1 : 0;
        if (!ground[k]) continue;
        ASSERT_TRUE(lower) << "ground above the ground rows";
        ++labelled;
        low += p.image.point[k].z() < -1.5f ? 1 : 0;
        z.push_back(p.image.point[k].z());
      }
      std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
      const std::string at = seq + "/" + std::to_string(frame);
      // Measured: 87-91 % below -1.5 m (the sensor is 1.73 m up), 60-77 % of the lower rows' returns.
      EXPECT_GT(static_cast<double>(low) / static_cast<double>(labelled), 0.8) << at;
      EXPECT_GT(static_cast<double>(labelled) / static_cast<double>(lower_rows), 0.45) << at;
      EXPECT_LT(static_cast<double>(labelled) / static_cast<double>(lower_rows), 0.9) << at;
      EXPECT_NEAR(z[z.size() / 2], -1.73f, 0.15f) << at;
    }
  }
}

TEST(Ground, ConfigAndInputsAreChecked) {
  GroundConfig c;
  c.max_slope_deg = 5.0f;
  EXPECT_CONTAINS(test::invalid_argument_of([&] { c.validate(); }), "ground.max_slope_deg");
  c = GroundConfig{};
  c.max_height_offset_m = std::nanf("");
  EXPECT_CONTAINS(test::invalid_argument_of([&] { c.validate(); }), "ground.max_height_offset_m");
  RangeImage empty;
  EXPECT_CONTAINS(test::invalid_argument_of(
                      [&] { extract_ground(empty, 4, GroundConfig{}, Eigen::Vector3f::Zero(), 1.0f); }),
                  "up");
}

}  // namespace
}  // namespace arbor::frontend
