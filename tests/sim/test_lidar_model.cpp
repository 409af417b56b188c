#include "arbor/sim/lidar_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "test_support.hpp"

namespace arbor::sim {
namespace {

using test::invalid_argument_of;

TEST(LidarModel, EveryPresetIsValidAndNamed) {
  for (const auto& name : lidar_preset_names()) {
    const LidarModel m = lidar_preset(name);
    EXPECT_EQ(m.name, name);
    EXPECT_NO_THROW(m.validate()) << name;
    EXPECT_DOUBLE_EQ(m.scan_period_s(), 0.1) << name;
  }
}

TEST(LidarModel, Os164IsUniformOver45Degrees) {
  for (const char* name : {"os1-64", "os1-64-2048"}) {
    const LidarModel m = lidar_preset(name);
    ASSERT_EQ(m.rings(), 64u);
    EXPECT_FLOAT_EQ(m.elevation_deg.front(), -22.5f);
    EXPECT_FLOAT_EQ(m.elevation_deg.back(), 22.5f);
    for (std::size_t i = 1; i < m.rings(); ++i) {
      EXPECT_NEAR(m.elevation_deg[i] - m.elevation_deg[i - 1], 45.0 / 63.0, 1e-4);
    }
    EXPECT_FLOAT_EQ(m.min_range_m, 0.3f);
    EXPECT_FLOAT_EQ(m.max_range_m, 120.0f);
    EXPECT_FLOAT_EQ(m.range_noise_sigma_m, 0.025f);
  }
  EXPECT_EQ(lidar_preset("os1-64").columns, 1024);
  EXPECT_EQ(lidar_preset("os1-64-2048").columns, 2048);
}

TEST(LidarModel, Hdl64eHasTwoBlocksOfKittiBeams) {
  const LidarModel m = lidar_preset("hdl-64e");
  ASSERT_EQ(m.rings(), 64u);
  EXPECT_EQ(m.columns, 2048);
  EXPECT_NEAR(m.elevation_deg.back(), 2.0, 0.1);
  EXPECT_NEAR(m.elevation_deg.front(), -24.8, 0.15);
  // Lower block (rings 0-31) about 1/2 deg apart, upper block (32-63) about 1/3 deg apart.
  for (std::size_t i = 1; i < 32; ++i)
    EXPECT_NEAR(m.elevation_deg[i] - m.elevation_deg[i - 1], 0.5, 0.11) << i;
  for (std::size_t i = 33; i < 64; ++i)
    EXPECT_NEAR(m.elevation_deg[i] - m.elevation_deg[i - 1], 1.0 / 3.0, 0.02) << i;
}

TEST(LidarModel, Vlp16Is16BeamsTwoDegreesApart) {
  const LidarModel m = lidar_preset("vlp-16");
  ASSERT_EQ(m.rings(), 16u);
  for (std::size_t i = 0; i < 16; ++i)
    EXPECT_NEAR(m.elevation_deg[i], -15.0 + 2.0 * static_cast<double>(i), 1e-5);
  EXPECT_EQ(m.columns, 1800);
  EXPECT_FLOAT_EQ(m.max_range_m, 100.0f);
}

TEST(LidarModel, UnknownPresetListsThePresets) {
  const std::string what = invalid_argument_of([] { lidar_preset("os3-128"); });
  EXPECT_CONTAINS(what, "os3-128");
  for (const auto& name : lidar_preset_names()) EXPECT_CONTAINS(what, name);
}

TEST(LidarModel, ColumnsTurnClockwiseFromBehind) {
  const LidarModel m = lidar_preset("os1-64");
  const double pi = 3.14159265358979323846;
  EXPECT_NEAR(m.column_azimuth_rad(0), pi, 1e-12);                  // backwards
  EXPECT_NEAR(m.column_azimuth_rad(m.columns / 4), pi / 2, 1e-12);  // left
  EXPECT_NEAR(m.column_azimuth_rad(m.columns / 2), 0.0, 1e-12);     // forwards
  EXPECT_LT(m.column_azimuth_rad(1), m.column_azimuth_rad(0));
}

TEST(LidarModel, ValidateNamesTheBadField) {
  struct Case {
    std::function<void(LidarModel&)> spoil;
    const char* field;
  };
  const Case cases[] = {
      {[](LidarModel& m) { m.name.clear(); }, "lidar.name"},
      {[](LidarModel& m) { m.elevation_deg.clear(); }, "lidar.elevation_deg"},
      {[](LidarModel& m) { std::swap(m.elevation_deg[3], m.elevation_deg[4]); }, "lidar.elevation_deg"},
      {[](LidarModel& m) { m.elevation_deg[0] = NAN; }, "lidar.elevation_deg"},
      {[](LidarModel& m) { m.elevation_deg[0] = -95.0f; }, "lidar.elevation_deg"},
      {[](LidarModel& m) { m.columns = 0; }, "lidar.columns"},
      {[](LidarModel& m) { m.rate_hz = 0.0f; }, "lidar.rate_hz"},
      {[](LidarModel& m) { m.rate_hz = INFINITY; }, "lidar.rate_hz"},
      {[](LidarModel& m) { m.min_range_m = -1.0f; }, "lidar.min_range_m"},
      {[](LidarModel& m) { m.max_range_m = 0.2f; }, "lidar.max_range_m"},
      {[](LidarModel& m) { m.range_noise_sigma_m = -0.01f; }, "lidar.range_noise_sigma_m"},
      {[](LidarModel& m) { m.leaf_return_probability = 1.5f; }, "lidar.leaf_return_probability"},
      {[](LidarModel& m) { m.grass_return_probability = -0.1f; }, "lidar.grass_return_probability"},
      {[](LidarModel& m) { m.mixed_pixel_probability = NAN; }, "lidar.mixed_pixel_probability"},
      {[](LidarModel& m) { m.dropout_probability = 2.0f; }, "lidar.dropout_probability"},
      {[](LidarModel& m) { m.mixed_pixel_min_jump_m = 0.0f; }, "lidar.mixed_pixel_min_jump_m"},
      {[](LidarModel& m) { m.intensity_noise_sigma = -1.0f; }, "lidar.intensity_noise_sigma"},
  };
  for (const Case& c : cases) {
    LidarModel m = lidar_preset("os1-64");
    c.spoil(m);
    EXPECT_CONTAINS(invalid_argument_of([&] { m.validate(); }), c.field);
  }
}

}  // namespace
}  // namespace arbor::sim
