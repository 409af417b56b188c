// LeGO-LOAM's Euclidean loop detection: nearest old-enough keyframe within the radius.
#include <gtest/gtest.h>

#include <stdexcept>

#include "arbor/loop/euclidean_loop.hpp"

namespace al = arbor::loop;

TEST(EuclideanLoop, NearestOldEnoughKeyframeWithinTheRadius) {
  al::EuclideanLoopConfig c;
  c.rebuild_every = 4;
  al::EuclideanLoopDetector d(c);
  // Out along x for 60 s at 1 m/s, then back along y = 2.
  for (int i = 0; i <= 60; ++i) d.add(Eigen::Vector3d(i, 0.0, 0.0), i);
  for (int i = 0; i <= 60; ++i) d.add(Eigen::Vector3d(60 - i, 2.0, 0.0), 61 + i);
  // Back at x = 10 at t = 111: the keyframe at x = 10 (t = 10) is 2 m away and old enough.
  const auto m = d.best_match(61 + 50);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->match, 10u);
  EXPECT_NEAR(m->distance, 2.0, 1e-12);
  // At the turn (t = 61, x = 60) the nearby keyframes are all younger than 30 s.
  EXPECT_FALSE(d.best_match(61).has_value());
  // A smaller radius than the offset finds nothing.
  EXPECT_FALSE(d.best_match(111, 1.5).has_value());
  EXPECT_THROW(d.add(Eigen::Vector3d::Zero(), 0.0), std::invalid_argument);
  EXPECT_THROW(d.best_match(1000), std::out_of_range);
  c.radius_m = 0.0;
  EXPECT_THROW(al::EuclideanLoopDetector{c}, std::invalid_argument);
}
