// The compact keyframe cloud: every coordinate within half a step of the original, intensities
// within 0.4 %, non-finite points left out, points out of reach dropped and counted, 8 bytes a point.
#include "arbor/core/compact_cloud.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace arbor {
namespace {

TEST(CompactCloud, RoundTripsWithinHalfAStepAndHalvesTheMemory) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> coordinate(-120.0f, 120.0f), reflectance(0.0f, 65535.0f);
  PointCloud cloud;
  for (int i = 0; i < 5000; ++i) {
    cloud.points.emplace_back(coordinate(rng), coordinate(rng), 0.05f * coordinate(rng));
    cloud.intensity.push_back(i == 0 ? 0.0f : reflectance(rng));
  }
  cloud.points.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f);  // left out
  cloud.intensity.push_back(1.0f);
  cloud.points.emplace_back(400.0f, 0.0f, 0.0f);  // beyond +-327 m: dropped
  cloud.intensity.push_back(1.0f);
  const CompactCloud c(cloud);
  ASSERT_EQ(c.size(), 5000u);
  EXPECT_EQ(c.dropped(), 1u);
  ASSERT_TRUE(c.has_intensity());
  for (std::size_t i = 0; i < c.size(); ++i) {
    ASSERT_LE((c.point(i) - cloud.points[i]).cwiseAbs().maxCoeff(), 0.5f * CompactCloud::kStepM + 1e-5f) << i;
    ASSERT_LE(std::abs(c.intensity(i) - cloud.intensity[i]), 0.004f * cloud.intensity[i]) << i;
  }
  EXPECT_EQ(c.intensity(0), 0.0f);
  EXPECT_EQ(c.bytes(), 8u * c.size());

  PointCloud bare;  // no intensity channel
  bare.points.emplace_back(1.0f, 2.0f, 3.0f);
  const CompactCloud b(bare);
  EXPECT_FALSE(b.has_intensity());
  EXPECT_EQ(b.bytes(), 6u);
  EXPECT_TRUE(CompactCloud(PointCloud{}).empty());
}

}  // namespace
}  // namespace arbor
