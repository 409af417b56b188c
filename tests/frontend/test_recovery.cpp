// Recovery from fast motion: the poor-solution test, the ladder of starts, and the coarsened voxel
// map the retries align on first.
#include <gtest/gtest.h>

#include <random>

#include "arbor/core/se3.hpp"
#include "arbor/frontend/gaussian_voxel_map.hpp"
#include "arbor/frontend/recovery.hpp"

namespace arbor::frontend {
namespace {

TEST(Recovery, PoorMeansLowAgainstTheRecentScoresOrAnImpossibleStep) {
  RecoveryMonitor m;
  const Eigen::Isometry3d still = Eigen::Isometry3d::Identity();
  EXPECT_FALSE(m.poor(0.1, still, 0.1));  // nothing to compare with yet, above min_score
  EXPECT_TRUE(m.poor(0.01, still, 0.1));  // below min_score
  for (int i = 0; i < 20; ++i) m.accept(0.2 + 0.001 * i);
  EXPECT_NEAR(m.median_score(), 0.21, 1e-9);
  EXPECT_FALSE(m.poor(0.16, still, 0.1));  // 0.75 of the median is 0.1575
  EXPECT_TRUE(m.poor(0.15, still, 0.1));
  Eigen::Isometry3d jump = Eigen::Isometry3d::Identity();
  jump.translation() << 5.0, 0, 0;  // 50 m/s
  EXPECT_TRUE(m.poor(0.3, jump, 0.1));
  EXPECT_FALSE(m.poor(0.3, jump, 0.5));                                            // 10 m/s
  const Eigen::Isometry3d spin(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));  // 57 deg
  EXPECT_TRUE(m.poor(0.3, spin, 0.1));
  EXPECT_FALSE(m.poor(0.3, spin, 0.5));
  EXPECT_NEAR(m.better_than(0.1), 0.17, 1e-12);
  RecoveryConfig off;
  off.enabled = false;
  EXPECT_FALSE(RecoveryMonitor(off).poor(0.0, jump, 0.1));
  RecoveryConfig bad;
  bad.window = 0;
  EXPECT_THROW(RecoveryMonitor{bad}, std::invalid_argument);
}

TEST(Recovery, StartsAreBothBasesTurnedAboutTheirOwnVerticalThePredictionFirst) {
  Eigen::Isometry3d predicted(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));
  predicted.translation() << 1, 2, 0.5;
  Eigen::Isometry3d last = Eigen::Isometry3d::Identity();
  last.translation() << 0.5, 2, 0.5;
  const RecoveryMonitor m;
  const auto starts = m.starts(predicted, last);
  ASSERT_EQ(starts.size(), 28u);
  EXPECT_TRUE(starts.front().isApprox(predicted));
  int at_last = 0;
  for (const Eigen::Isometry3d& s : starts) {
    const Eigen::Isometry3d& base =
        (s.translation() - predicted.translation()).norm() < 1e-9 ? predicted : last;
    at_last += &base == &last;
    const Eigen::Matrix3d turn = base.linear().transpose() * s.linear();  // a rotation about the base's z
    EXPECT_NEAR(turn(2, 2), 1.0, 1e-12);
  }
  EXPECT_EQ(at_last, 14);
}

TEST(GaussianVoxelMap, ACoarsenedMapHoldsTheExactMomentsOfItsFineVoxels) {
  GaussianVoxelMapConfig c;
  c.voxel_m = 0.5;
  c.max_points = 1000;
  GaussianVoxelMap fine(c);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 2.0);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 2000; ++i) points.emplace_back(u(rng), u(rng), 0.05 * u(rng));  // a 2 m plate
  fine.add(points);
  const GaussianVoxelMap coarse = fine.coarsened(2.0, Eigen::Vector3d(1, 1, 0), 50.0);
  EXPECT_EQ(coarse.size(), 1u);
  const VoxelShape* v = coarse.nearest(Eigen::Vector3d(1, 1, 0.05), 2.0);
  ASSERT_NE(v, nullptr);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  EXPECT_LT((v->mean - mean).norm(), 1e-9);
  EXPECT_GT(std::abs(v->normal.z()), 0.999);                                      // the plate's normal
  EXPECT_EQ(fine.coarsened(2.0, Eigen::Vector3d(100, 100, 0), 10.0).size(), 0u);  // nothing near
}

}  // namespace
}  // namespace arbor::frontend
