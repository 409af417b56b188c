// The drift gate: a loop must agree with the odometry within a bound that grows with the path.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "arbor/loop/drift_gate.hpp"

namespace al = arbor::loop;

namespace {

Eigen::Isometry3d at(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

}  // namespace

TEST(DriftGate, BoundGrowsWithThePath) {
  const al::DriftGateConfig c;  // 5 m + 10 %
  EXPECT_DOUBLE_EQ(al::drift_bound_m(0.0, c), 5.0);
  EXPECT_DOUBLE_EQ(al::drift_bound_m(260.0, c), 31.0);
  // The odometry puts the query 12 m from its match after 260 m; the loop says "here, turned
  // round": 12 m of drift is plausible after 260 m, 108 m is not.
  const Eigen::Isometry3d loop = at(0.0, 0.0, M_PI);
  EXPECT_NEAR(al::drift_disagreement_m(at(12.0, 0.0, M_PI), loop), 12.0, 1e-12);
  EXPECT_TRUE(al::plausible_loop(at(12.0, 0.0, M_PI), loop, 260.0, c));
  EXPECT_FALSE(al::plausible_loop(at(108.0, 0.0, M_PI), loop, 260.0, c));
  EXPECT_FALSE(al::plausible_loop(at(12.0, 0.0, M_PI), loop, 50.0, c));  // 10 m bound
  // The disagreement is measured in the query's place, whatever the rotation.
  EXPECT_NEAR(al::drift_disagreement_m(at(0.0, 3.0, 0.5), at(0.0, 3.0, -0.5)), 0.0, 1e-12);
}

TEST(DriftGate, OffNonFiniteAndBadConfig) {
  al::DriftGateConfig c;
  c.enabled = false;
  EXPECT_TRUE(al::plausible_loop(at(1e4, 0.0, 0.0), at(0.0, 0.0, 0.0), 10.0, c));
  c.enabled = true;
  EXPECT_FALSE(al::plausible_loop(at(std::nan(""), 0.0, 0.0), at(0.0, 0.0, 0.0), 10.0, c));
  EXPECT_FALSE(
      al::plausible_loop(at(0.0, 0.0, 0.0), at(0.0, 0.0, 0.0), std::numeric_limits<double>::infinity(), c));
  c.fraction = -0.1;
  EXPECT_THROW(al::drift_bound_m(1.0, c), std::invalid_argument);
  c.fraction = 0.1;
  c.min_m = std::nan("");
  EXPECT_THROW(c.validate(), std::invalid_argument);
}
