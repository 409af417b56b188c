// Sensor presets and the range image projection: simulated scans (with and without rings), the
// real KITTI scans (rings from the scan order), pixel conflicts, and parallel = serial.
#include "arbor/frontend/range_image.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "arbor/io/kitti_bin.hpp"
#include "arbor/sim/lidar_model.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "test_constants.hpp"
#include "test_support.hpp"

namespace arbor::frontend {
namespace {

using ::arbor::test::kPi;

std::filesystem::path kitti_scan(const std::string& seq, int frame) {
  char name[16];
  std::snprintf(name, sizeof name, "%06d.bin", frame);
  return test::data_dir() / "kitti" / "sequences" / seq / "velodyne" / name;
}

// Flat ground closed by walls 30 m away: every ray of a sensor 1 m up returns.
sim::World enclosure() {
  sim::TerrainConfig flat;
  flat.amplitude_m = 0.0f;
  flat.waves = 0;
  sim::Terrain terrain(flat, 1, Eigen::AlignedBox2f(Eigen::Vector2f(-60, -60), Eigen::Vector2f(60, 60)), {});
  sim::Solids s;
  const auto wall = [](float cx, float cy, float hx, float hy) {
    return sim::Box{Eigen::Vector3f(cx, cy, 15.0f), Eigen::Vector3f(hx, hy, 20.0f), 0.0f,
                    sim::Material::Concrete};
  };
  s.boxes = {wall(30.5f, 0, 0.5f, 31), wall(-30.5f, 0, 0.5f, 31), wall(0, 30.5f, 31, 0.5f),
             wall(0, -30.5f, 31, 0.5f)};
  s.cylinders = {sim::VerticalCylinder{Eigen::Vector3f(6, 2, 0), 0.1f, 2.0f, sim::Material::Wood}};
  return sim::World(std::move(terrain), std::move(s), 1.0f);
}

Eigen::Isometry3d lidar_at(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() << x, y, z;
  return T;
}

PointCloud simulated_scan(const std::string& preset, bool moving) {
  static const sim::World world = enclosure();
  const sim::ScanSimulator simulator(world, sim::lidar_preset(preset), sim::ScanSimConfig{7, 0});
  if (!moving) return simulator.simulate_at(lidar_at(0.3, -0.2, 1.0, 0.4), 0.0, 3);
  const sim::RobotPath path({{-10, -8}, {10, 9}}, sim::RouteConfig{}, world.terrain(), 5);
  return simulator.simulate(path, 2.0, 3);
}

void expect_same_image(const Projection& a, const Projection& b) {
  ASSERT_EQ(a.image.range_m.size(), b.image.range_m.size());
  EXPECT_EQ(a.image.range_m, b.image.range_m);
  EXPECT_EQ(a.image.source_index, b.image.source_index);
  EXPECT_EQ(a.image.intensity, b.image.intensity);
  EXPECT_EQ(a.image.time_s, b.image.time_s);
  EXPECT_TRUE(std::equal(a.image.point.begin(), a.image.point.end(), b.image.point.begin()));
  EXPECT_EQ(a.stats.projected, b.stats.projected);
  EXPECT_EQ(a.stats.collisions, b.stats.collisions);
}

TEST(SensorConfig, PresetsCarryTheSimulatorsBeamTables) {
  for (const std::string& name : sim::lidar_preset_names()) {
    const sim::LidarModel lidar = sim::lidar_preset(name);
    const SensorConfig sensor = sensor_preset(name);
    EXPECT_NO_THROW(sensor.validate());
    EXPECT_EQ(sensor.name, lidar.name);
    EXPECT_EQ(sensor.elevation_deg, lidar.elevation_deg) << name;  // bit for bit
    EXPECT_EQ(sensor.columns, lidar.columns) << name;
    EXPECT_EQ(sensor.rate_hz, lidar.rate_hz) << name;
    EXPECT_EQ(sensor.min_range_m, lidar.min_range_m) << name;
    EXPECT_EQ(sensor.max_range_m, lidar.max_range_m) << name;
  }
  EXPECT_EQ(sensor_preset_names().size(), sim::lidar_preset_names().size());
  EXPECT_CONTAINS(test::invalid_argument_of([] { sensor_preset("hdl-32"); }), "presets: os1-64");
}

TEST(SensorConfig, ValidateNamesTheBadField) {
  SensorConfig c = sensor_preset("vlp-16");
  c.elevation_deg[3] = c.elevation_deg[2];
  EXPECT_CONTAINS(test::invalid_argument_of([&] { c.validate(); }), "elevation_deg: must increase strictly");
  c = sensor_preset("vlp-16");
  c.ground_rows = 17;
  EXPECT_CONTAINS(test::invalid_argument_of([&] { c.validate(); }), "ground_rows: must be in [0, 16]");
  c = sensor_preset("vlp-16");
  c.max_range_m = 0.2f;
  EXPECT_CONTAINS(test::invalid_argument_of([&] { c.validate(); }), "max_range_m:");
  c = sensor_preset("vlp-16");
  c.rate_hz = std::nanf("");
  EXPECT_CONTAINS(test::invalid_argument_of([&] { c.validate(); }), "rate_hz:");
}

TEST(RangeProjector, RowIsTheNearestBeamOfAnUnevenTable) {
  const SensorConfig sensor = sensor_preset("hdl-64e");
  const RangeProjector projector(sensor);
  std::vector<double> e;
  for (float deg : sensor.elevation_deg) e.push_back(static_cast<double>(deg) * kPi / 180.0);
  for (std::size_t r = 0; r < e.size(); ++r) EXPECT_EQ(projector.row_of_elevation(e[r]), static_cast<int>(r));
  std::vector<double> bounds = {e[0] - 0.5 * (e[1] - e[0]), e[63] + 0.5 * (e[63] - e[62])};
  for (std::size_t r = 1; r < e.size(); ++r) bounds.push_back(0.5 * (e[r - 1] + e[r]));
  int checked = 0;
  for (double x = bounds[0] - 0.01; x < bounds[1] + 0.01; x += 1e-5) {  // brute force: the nearest beam
    const bool on_bound =
        std::any_of(bounds.begin(), bounds.end(), [x](double b) { return std::abs(x - b) < 1e-7; });
    if (on_bound) continue;
    std::size_t nearest = 0;
    for (std::size_t r = 1; r < e.size(); ++r)
      nearest = std::abs(x - e[r]) < std::abs(x - e[nearest]) ? r : nearest;
    const bool inside = x > bounds[0] && x < bounds[1];
    ASSERT_EQ(projector.row_of_elevation(x), inside ? static_cast<int>(nearest) : -1) << x;
    ++checked;
  }
  EXPECT_GT(checked, 40000);
  EXPECT_EQ(projector.row_of_elevation(std::nan("")), -1);
}

TEST(RangeProjector, ColumnIsTheNearestAzimuthWrappingAround) {
  const RangeProjector projector(sensor_preset("os1-64"));
  for (int c = 0; c < 1024; ++c) {
    const double azimuth = kPi - 2.0 * kPi * c / 1024.0;
    EXPECT_EQ(projector.column_of_azimuth(azimuth), c);
    EXPECT_EQ(projector.column_of_azimuth(azimuth + 0.49 * 2.0 * kPi / 1024.0), c);
    EXPECT_EQ(projector.column_of_azimuth(azimuth + 4.0 * kPi), c);
  }
  EXPECT_EQ(projector.column_of_azimuth(-kPi + 1e-9), 0);
  EXPECT_EQ(projector.column_of_azimuth(std::nan("")), -1);
}

TEST(RangeProjector, SimulatedOs1ScanWithRingsProjectsEveryPointToItsRing) {
  for (const bool moving : {false, true}) {
    const PointCloud cloud = simulated_scan("os1-64", moving);
    ASSERT_TRUE(cloud.has_ring());
    RangeProjector projector(sensor_preset("os1-64"));
    const Projection p = projector.project(cloud);
    EXPECT_EQ(p.stats.row_source, RowSource::RingField);
    EXPECT_EQ(p.stats.projected, cloud.size()) << "moving " << moving;  // one pixel per firing
    for (std::size_t k = 0; k < p.image.source_index.size(); ++k) {
      const std::int32_t i = p.image.source_index[k];
      if (i < 0) continue;
      ASSERT_EQ(static_cast<int>(k) / p.image.cols, cloud.ring[static_cast<std::size_t>(i)]);
      const int firing =
          static_cast<int>(std::lround(cloud.time_s[static_cast<std::size_t>(i)] * 10.0f * 1024.0f));
      ASSERT_EQ(static_cast<int>(k) % p.image.cols, firing % 1024);  // the column of its firing
      ASSERT_EQ(p.image.point[k], cloud.points[static_cast<std::size_t>(i)]);
    }
  }
}

TEST(RangeProjector, SimulatedHdl64ScanWithoutRingsProjectsByElevation) {
  for (const bool moving : {false, true}) {
    PointCloud cloud = simulated_scan("hdl-64e", moving);
    const std::vector<std::uint16_t> truth = cloud.ring;
    cloud.ring.clear();
    RangeProjector projector(sensor_preset("hdl-64e"));
    const Projection p = projector.project(cloud);
    EXPECT_EQ(p.stats.row_source, RowSource::Elevation);  // firing order: no runs of rings to use
    std::size_t on_ring = 0;
    for (std::size_t k = 0; k < p.image.source_index.size(); ++k) {
      const std::int32_t i = p.image.source_index[k];
      on_ring += i >= 0 && static_cast<int>(k) / p.image.cols == truth[static_cast<std::size_t>(i)] ? 1 : 0;
    }
    EXPECT_GE(static_cast<double>(on_ring), 0.99 * static_cast<double>(cloud.size())) << "moving " << moving;
  }
}

TEST(RangeProjector, KittiScansTakeTheirRowsFromTheScanOrder) {
  RangeProjector projector(sensor_preset("hdl-64e"));
  SensorConfig by_elevation = sensor_preset("hdl-64e");
  by_elevation.ring_from_scan_order = false;
  RangeProjector elevation_projector(by_elevation);
  for (const std::string seq : {"00", "05", "07"}) {
    for (int frame = 0; frame < 10; frame += 3) {
      const PointCloud cloud = io::read_kitti_bin(kitti_scan(seq, frame));
      const Projection p = projector.project(cloud);
      ASSERT_EQ(p.stats.row_source, RowSource::ScanOrder) << seq << "/" << frame;
      // Measured 0.903-0.922: the rest are returns of one laser closer than a column apart.
      EXPECT_GT(p.stats.projected_fraction(), 0.89) << seq << "/" << frame;
      EXPECT_EQ(p.stats.out_of_range + p.stats.no_beam, 0u);
      std::vector<int> per_row(64, 0);
      std::vector<std::vector<float>> tangent(64);
      for (std::size_t k = 0; k < p.image.range_m.size(); ++k) {
        if (p.image.range_m[k] <= 0.0f) continue;
        const auto row = k / static_cast<std::size_t>(p.image.cols);
        ++per_row[row];
        const Eigen::Vector3f& q = p.image.point[k];
        tangent[row].push_back(q.z() / q.head<2>().norm());
      }
      for (int r = 0; r < 64; ++r) {  // every ring is used, none overfull (measured 1000-2000)
        EXPECT_GT(per_row[static_cast<std::size_t>(r)], 700) << seq << "/" << frame << " row " << r;
        EXPECT_LE(per_row[static_cast<std::size_t>(r)], 2048);
      }
      std::vector<float> median;
      for (auto& t : tangent) {
        std::nth_element(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(t.size() / 2), t.end());
        median.push_back(t[t.size() / 2]);
      }
      EXPECT_TRUE(std::is_sorted(median.begin(), median.end())) << seq << "/" << frame;  // row 0 lowest
      // The elevation alone misplaces them (LeGO-LOAM's issue #151): the lowest rows stay nearly empty.
      const Projection e = elevation_projector.project(cloud);
      int lowest = 0;
      for (int c = 0; c < e.image.cols; ++c) lowest += e.image.valid(0, c) ? 1 : 0;
      EXPECT_LT(lowest, per_row[0] / 4) << seq << "/" << frame;
      EXPECT_LT(e.stats.projected, p.stats.projected);
    }
  }
}

TEST(RingsFromScanOrder, RecoversRingsStoredTopFirstAndRefusesBrokenOrders) {
  const SensorConfig sensor = sensor_preset("vlp-16");
  PointCloud cloud;
  std::vector<int> truth;
  for (int ring = 15; ring >= 0; --ring) {  // top ring first, as KITTI stores them
    const double e = sensor.elevation_deg[static_cast<std::size_t>(ring)] * kPi / 180.0;
    for (int c = 0; c < 900; ++c) {
      const double a = 0.001 + 2.0 * kPi * c / 900.0;
      cloud.points.emplace_back(10 * std::cos(e) * std::cos(a), 10 * std::cos(e) * std::sin(a),
                                10 * std::sin(e));
      truth.push_back(ring);
    }
  }
  const std::vector<std::int32_t> rows = rings_from_scan_order(cloud, 16);
  ASSERT_EQ(rows.size(), cloud.size());
  for (std::size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i], truth[i]);
  EXPECT_TRUE(rings_from_scan_order(cloud, 32).empty());  // 16 runs, not 32
  PointCloud fewer = cloud;
  fewer.points.resize(15 * 900);  // a ring short
  EXPECT_TRUE(rings_from_scan_order(fewer, 16).empty());
  RangeProjector projector(sensor);  // no scan order configured: the elevation decides
  EXPECT_EQ(projector.project(cloud).stats.row_source, RowSource::Elevation);
}

TEST(RangeProjector, NearerPointKeepsThePixelAndBadPointsAreCounted) {
  RangeProjector projector(sensor_preset("vlp-16"));
  PointCloud cloud;
  cloud.points = {{10, 0, 0.1f}, {5, 0, 0.05f},         {5, 0, 0.05f}, {0.1f, 0, 0},
                  {200, 0, 0},   {std::nanf(""), 0, 0}, {1, 0, 5}};
  const Projection p = projector.project(cloud);
  const int row = projector.row_of_elevation(std::atan2(0.01, 1.0));
  const int col = projector.column_of_azimuth(0.0);
  EXPECT_EQ(p.image.source_index[p.image.index(row, col)], 1);  // the nearer, lower index of the tie
  EXPECT_FLOAT_EQ(p.image.range_m[p.image.index(row, col)], std::hypot(5.0f, 0.05f));
  EXPECT_EQ(p.stats.projected, 1u);
  EXPECT_EQ(p.stats.collisions, 2u);
  EXPECT_EQ(p.stats.out_of_range, 3u);  // too near, too far, NaN
  EXPECT_EQ(p.stats.no_beam, 1u);       // 79 deg up
}

TEST(RangeProjector, RejectsRingsOfAnotherSensorAndInconsistentClouds) {
  RangeProjector projector(sensor_preset("vlp-16"));
  PointCloud cloud;
  cloud.points = {{10, 0, 0}, {10, 1, 0}};
  cloud.ring = {3, 16};
  EXPECT_CONTAINS(test::invalid_argument_of([&] { projector.project(cloud); }), "point 1 has ring 16");
  cloud.ring = {3};
  EXPECT_CONTAINS(test::invalid_argument_of([&] { projector.project(cloud); }), "channels");
  EXPECT_CONTAINS(
      test::invalid_argument_of([] { RangeProjector(sensor_preset("vlp-16"), ProjectionConfig{-1}); }),
      "projection.threads");
}

TEST(RangeProjector, ParallelProjectionEqualsSerialAndReusesItsBuffers) {
  const std::vector<std::pair<std::string, PointCloud>> scans = {
      {"hdl-64e", io::read_kitti_bin(kitti_scan("05", 4))}, {"os1-64", simulated_scan("os1-64", true)}};
  for (const auto& [name, cloud] : scans) {
    RangeProjector serial(sensor_preset(name), ProjectionConfig{1});
    const Projection reference = serial.project(cloud);
    for (const int threads : {0, 2}) {
      RangeProjector parallel(sensor_preset(name), ProjectionConfig{threads});
      expect_same_image(parallel.project(cloud), reference);
    }
    Projection reused = serial.project(scans[0].second);  // a different cloud first
    serial.project(cloud, reused);
    expect_same_image(reused, reference);
  }
}

}  // namespace
}  // namespace arbor::frontend
