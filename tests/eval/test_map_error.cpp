// Map sharpness: distance of map points to a dense sample of the true surface.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "arbor/eval/map_error.hpp"

namespace ae = arbor::eval;

namespace {

// A wall x = 0 sampled every 5 cm over 10 m x 2 m.
std::vector<Eigen::Vector3f> wall() {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j <= 40; ++j)
      pts.emplace_back(0.0f, 0.05f * static_cast<float>(i), 0.05f * static_cast<float>(j));
  return pts;
}

}  // namespace

TEST(MapError, MeasuresHowFarTheMapLiesOffTheSurface) {
  const std::vector<Eigen::Vector3f> surface = wall();
  std::vector<Eigen::Vector3f> sharp, blurred;
  for (int i = 0; i < 100; ++i) {
    const float y = 0.1f * static_cast<float>(i), z = 1.0f;
    sharp.emplace_back(0.0f, y, z);
    blurred.emplace_back(i % 2 ? 0.3f : -0.1f, y, z);  // half 0.3 m off, half 0.1 m
  }
  blurred.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f);
  const ae::MapError s = ae::map_to_surface_error(sharp, surface);
  const ae::MapError b = ae::map_to_surface_error(blurred, surface);
  EXPECT_EQ(s.points, 100u);
  EXPECT_LT(s.mean_m, 1e-6);
  EXPECT_EQ(b.points, 100u);  // the NaN is skipped
  EXPECT_NEAR(b.mean_m, 0.2, 1e-6);
  EXPECT_NEAR(b.p90_m, 0.3, 1e-6);
  EXPECT_THROW(ae::map_to_surface_error(sharp, {}), std::invalid_argument);
  EXPECT_EQ(ae::map_to_surface_error({}, surface).points, 0u);
}
