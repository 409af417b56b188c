// Fitting a sensor to its own scans (`arbor sensor fit`): simulated sweeps of sensors whose tables
// are known (HDL-64E's uneven beams, with and without the ring channel), and clouds of no spinning
// LiDAR at all.
#include "arbor/frontend/sensor_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "arbor/frontend/scan_check.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"

namespace arbor::frontend {
namespace {

// `n` sweeps of `sensor` driving the orchard's short route.
std::vector<PointCloud> orchard_sweeps(const std::string& sensor, int n = 5) {
  static const sim::Scene scene = sim::build_scene(sim::scene_preset("orchard"));
  sim::RouteConfig route;
  route.kind = sim::RouteKind::Short;
  const sim::RobotPath path(sim::route_waypoints(route.kind, scene.layout), route, scene.world.terrain(), 1);
  const sim::ScanSimulator simulator(scene.world, sim::lidar_preset(sensor), {1, 0});
  std::vector<PointCloud> scans;
  for (int k = 0; k < n; ++k)
    scans.push_back(simulator.simulate(path, 0.1 * k, static_cast<std::uint64_t>(k)));
  return scans;
}

// Each fitted beam lies within `tolerance` of a beam of the preset, distinct beams on distinct ones.
void expect_beams_of(const SensorFit& fit, const SensorConfig& truth, double tolerance) {
  std::vector<int> used(truth.elevation_deg.size(), 0);
  for (const float e : fit.sensor.elevation_deg) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < truth.elevation_deg.size(); ++k)
      if (std::abs(truth.elevation_deg[k] - e) < std::abs(truth.elevation_deg[best] - e)) best = k;
    EXPECT_NEAR(e, truth.elevation_deg[best], tolerance);
    EXPECT_EQ(used[best]++, 0) << "two fitted beams on beam " << best;
  }
}

TEST(SensorFit, RingsGiveTheBeamTableColumnsRateAndHeight) {
  const SensorConfig truth = sensor_preset("hdl-64e");
  const SensorFit fit = fit_sensor(orchard_sweeps("hdl-64e"));
  EXPECT_TRUE(fit.has_ring);
  EXPECT_TRUE(fit.has_time);
  // The highest beams of HDL-64E look up to +2 deg: some see only sky, and cannot be measured.
  EXPECT_GE(fit.sensor.rows(), 56);
  EXPECT_LE(fit.sensor.rows(), 64);
  expect_beams_of(fit, truth, 0.01);
  EXPECT_EQ(fit.sensor.columns, truth.columns);
  EXPECT_TRUE(fit.rate_from_stamps);
  EXPECT_FLOAT_EQ(fit.sensor.rate_hz, 10.0f);
  EXPECT_TRUE(fit.height_from_ground);
  EXPECT_NEAR(fit.sensor.mount_height_m, 1.0, 0.05);  // the simulator's robot carries it 1 m up
  EXPECT_GT(fit.within_fraction, 0.95);
}

TEST(SensorFit, WithoutRingsTheBeamsAreThePeaksOfTheElevations) {
  const SensorConfig truth = sensor_preset("hdl-64e");
  std::vector<PointCloud> scans = orchard_sweeps("hdl-64e");
  for (PointCloud& s : scans) s.ring.clear();
  const SensorFit fit = fit_sensor(scans);
  EXPECT_FALSE(fit.has_ring);
  EXPECT_GE(fit.sensor.rows(), 50);
  expect_beams_of(fit, truth, 0.05);
  EXPECT_GT(fit.within_fraction, 0.9);
  EXPECT_FALSE(fit.sensor.use_ring_field);
}

// Every preset (the datasheet ones too) is the simulator's model of the same name: its sweep passes
// the scan check as its own sensor's and as no other table's of a different beam count.
TEST(SensorFit, EveryPresetsSweepIsItsOwnSensorsScan) {
  for (const std::string& name : sensor_preset_names()) {
    const SensorConfig sensor = sensor_preset(name);
    const PointCloud sweep = orchard_sweeps(name, 1).front();
    EXPECT_EQ(check_scan(sweep, sensor, ScanCheckConfig{}).problem, ScanProblem::None) << name;
    const SensorConfig other = sensor_preset(sensor.rows() == 64 ? "vlp-16" : "os1-64");
    EXPECT_EQ(check_scan(sweep, other, ScanCheckConfig{}).problem, ScanProblem::WrongSensor) << name;
  }
}

TEST(SensorFit, CloudsOfNoSpinningLidarFitPoorlyAndEmptyOnesAreRefused) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f);
  std::vector<PointCloud> scans(3);
  for (std::size_t k = 0; k < scans.size(); ++k) {
    scans[k].stamp_s = 0.1 * static_cast<double>(k);
    for (int i = 0; i < 20000; ++i) scans[k].points.push_back({u(rng), u(rng), 0.2f * u(rng)});
  }
  const SensorFit fit = fit_sensor(scans);
  EXPECT_LT(fit.within_fraction, 0.8);
  EXPECT_THROW(fit_sensor({PointCloud{}, PointCloud{}}), std::invalid_argument);
}

}  // namespace
}  // namespace arbor::frontend
