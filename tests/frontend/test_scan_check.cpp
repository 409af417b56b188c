// check_scan against synthetic scans: points on each beam of a preset, at 10 m all around.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "arbor/frontend/scan_check.hpp"

namespace arbor::frontend {
namespace {

PointCloud beam_scan(const SensorConfig& s, bool with_ring) {
  PointCloud c;
  for (int r = 0; r < s.rows(); ++r) {
    const double el = s.elevation_deg[static_cast<std::size_t>(r)] * M_PI / 180.0;
    for (int k = 0; k < 360; ++k) {
      const double az = k * M_PI / 180.0;
      c.points.emplace_back(static_cast<float>(10 * std::cos(el) * std::cos(az)),
                            static_cast<float>(10 * std::cos(el) * std::sin(az)),
                            static_cast<float>(10 * std::sin(el)));
      if (with_ring) c.ring.push_back(static_cast<std::uint16_t>(r));
    }
  }
  c.width = static_cast<std::uint32_t>(c.points.size());
  return c;
}

TEST(ScanCheck, AcceptsTheConfiguredSensorAndRejectsAnother) {
  const SensorConfig os1 = sensor_preset("os1-64"), vlp = sensor_preset("vlp-16");
  const ScanCheckConfig config;
  for (bool ring : {false, true}) {
    EXPECT_EQ(check_scan(beam_scan(os1, ring), os1, config).problem, ScanProblem::None) << ring;
    EXPECT_EQ(check_scan(beam_scan(vlp, ring), vlp, config).problem, ScanProblem::None) << ring;
    EXPECT_EQ(check_scan(beam_scan(vlp, ring), os1, config).problem, ScanProblem::WrongSensor) << ring;
    EXPECT_EQ(check_scan(beam_scan(os1, ring), vlp, config).problem, ScanProblem::WrongSensor) << ring;
  }
  EXPECT_NE(check_scan(beam_scan(os1, true), vlp, config).message.find("ring 16"), std::string::npos);
}

TEST(ScanCheck, EmptyFewAndNonFinite) {
  const SensorConfig os1 = sensor_preset("os1-64");
  const ScanCheckConfig config;
  PointCloud c = beam_scan(os1, true);
  const std::size_t n = c.size();
  EXPECT_EQ(check_scan(PointCloud{}, os1, config).problem, ScanProblem::Empty);
  PointCloud few = c;
  few.points.resize(static_cast<std::size_t>(config.min_points - 1));
  few.ring.resize(static_cast<std::size_t>(config.min_points - 1));
  EXPECT_EQ(check_scan(few, os1, config).problem, ScanProblem::TooFewPoints);
  for (std::size_t i = 0; i < n; i += 3) c.points[i].y() = std::numeric_limits<float>::quiet_NaN();
  const ScanCheck nan = check_scan(c, os1, config);
  EXPECT_EQ(nan.problem, ScanProblem::None);
  EXPECT_EQ(nan.non_finite_points, (n + 2) / 3);
  const PointCloud clean = drop_non_finite(c);
  EXPECT_EQ(clean.size(), n - nan.non_finite_points);
  EXPECT_EQ(clean.ring.size(), clean.size());
  for (const auto& p : clean.points) EXPECT_TRUE(p.allFinite());
  c.stamp_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(check_scan(c, os1, config).problem, ScanProblem::NonFinite);
  ScanCheckConfig bad;
  bad.max_outside_fraction = 2.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace arbor::frontend
