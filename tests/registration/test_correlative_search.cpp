// The correlative search over (x, y, yaw): finds a loop-sized offset on simulated vineyard submaps
// (where a vine row repeats every plant), returns distinct poses best first, and refuses nothing
// it cannot score (no points in the band) or an invalid window.
#include "arbor/registration/correlative_search.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "registration_fixtures.hpp"

namespace ar = arbor::registration;
namespace fx = arbor::registration::fixtures;

namespace {

constexpr double kDeg = M_PI / 180.0;

// The source 2 m further along the alley and turned 6 deg (a Scan Context sector) from the guess.
TEST(CorrelativeSearch, FindsALoopSizedOffsetInAVineyardAlley) {
  const Eigen::Isometry3d target_pose = fx::alley_pose(3, 40.0, 0.0);
  const Eigen::Isometry3d source_pose =
      fx::alley_pose(3, 42.0, 0.0) * Eigen::AngleAxisd(6.0 * kDeg, Eigen::Vector3d::UnitZ());
  const fx::Pair p = fx::vineyard_submap_pair(target_pose, source_pose, 1.0, 0.3);
  const Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();  // the query at the match's place
  const std::vector<ar::PosePeak> peaks = ar::correlative_search(p.source, p.target, guess, {});
  ASSERT_GE(peaks.size(), 2u);
  const fx::PoseError e = fx::pose_error(peaks.front().T_target_source, p.T_target_source);
  EXPECT_LT(e.trans_m, 0.3);
  EXPECT_LT(e.rot_deg, 1.0);
  for (std::size_t i = 1; i < peaks.size(); ++i) {
    EXPECT_LE(peaks[i].score, peaks[i - 1].score);
    const double apart =
        (peaks[i].T_target_source.translation() - peaks.front().T_target_source.translation()).norm();
    const double turned = Eigen::AngleAxisd(peaks[i].T_target_source.linear() *
                                            peaks.front().T_target_source.linear().transpose())
                              .angle();
    EXPECT_TRUE(apart >= 0.5 || turned >= 0.06) << i;  // a distinct pose
  }
  EXPECT_GT(peaks.front().score, 0.3);
  EXPECT_LE(peaks.front().score, 1.0);
  // The guess's height, roll and pitch are kept.
  EXPECT_NEAR(peaks.front().T_target_source.translation().z(), guess.translation().z(), 1e-12);
}

TEST(CorrelativeSearch, NothingInTheBandGivesNoPoseAndABadWindowThrows) {
  const std::vector<Eigen::Vector3f> ground{{1.0f, 0.0f, -1.0f}, {2.0f, 1.0f, -1.0f}};
  EXPECT_TRUE(ar::correlative_search(ground, ground, Eigen::Isometry3d::Identity(), {}).empty());
  ar::CorrelativeSearchConfig bad;
  bad.band_high_m = bad.band_low_m;
  EXPECT_THROW(ar::correlative_search(ground, ground, Eigen::Isometry3d::Identity(), bad),
               std::invalid_argument);
  bad = {};
  bad.cell_m = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
