// LeGO-LOAM's loop verification (the baseline): one ICP from the guess, PCL's fitness <= 0.3.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "arbor/registration/lego_icp.hpp"
#include "registration_fixtures.hpp"

namespace ar = arbor::registration;
namespace fx = arbor::registration::fixtures;

namespace {

// What LeGO-LOAM registers: the query keyframe's scan onto a submap of keyframes around the match
// (its historyKeyframeSearchNum = 25 keyframes either side; here scans 3 m apart over +-9 m).
fx::Pair lego_pair(const Eigen::Isometry3d& T_world_target, const Eigen::Isometry3d& T_world_source) {
  return fx::vineyard_submap_pair(T_world_target, T_world_source, {-9.0, -6.0, -3.0, 0.0, 3.0, 6.0, 9.0},
                                  {0.0}, 0.3);
}

}  // namespace

TEST(LegoIcp, AcceptsATrueRevisitFromAGoodGuess) {
  // A row driven the other way, 0.3 m across and 0.5 m along from the match, the guess 0.3 m off.
  const fx::Pair pair = lego_pair(fx::alley_pose(10, 60.0, 0.0), fx::alley_pose(10, 60.5, M_PI));
  const ar::LegoIcpConfig config;
  const Eigen::Isometry3d guess =
      fx::perturbed(pair.T_target_source, {1.0, 1.0, 0.0}, 0.3, {0.0, 0.0, 1.0}, 1.0);
  const ar::RegistrationResult r = ar::lego_icp_align(pair.source, pair.target, guess, config);
  const fx::PoseError e = fx::pose_error(r.T_target_source, pair.T_target_source);
  std::printf("vineyard row revisited the other way: fitness %.4f, %.3f m / %.3f deg off\n", r.fitness,
              e.trans_m, e.rot_deg);
  // Usable as a loop constraint by `arbor loops`' bound (0.5 m, 2 deg). Measured: fitness 0.094,
  // 0.15 m / 0.08 deg off; point-to-point correspondences out to 100 m pull it along the row.
  EXPECT_TRUE(ar::accepted(r, config));
  EXPECT_LT(e.trans_m, 0.5);
  EXPECT_LT(e.rot_deg, 2.0);
  EXPECT_NEAR(r.inlier_ratio, 1.0, 1e-9);  // PCL's score: every source point counts
}

TEST(LegoIcp, AcceptsAScanFromAnotherRowWhereNdtIcpDoesNot) {
  // The weakness the paper's method removes: alleys 10 and 12 of the vineyard (6 m apart) at the
  // same y look alike, and a fitness of at most 0.3 m^2 over every point cannot tell them apart.
  // test_ndt_icp's AScanFromAnotherRowIsNotAcceptedAsTheSamePlace rejects these same pairs.
  const ar::LegoIcpConfig config;
  int accepted_wrong = 0;
  for (const double y : {40.0, 75.0, 110.0}) {
    const fx::Pair pair = lego_pair(fx::alley_pose(10, y, 0.0), fx::alley_pose(12, y, 0.0));
    const ar::RegistrationResult r =
        ar::lego_icp_align(pair.source, pair.target, Eigen::Isometry3d::Identity(), config);
    const fx::PoseError e = fx::pose_error(r.T_target_source, pair.T_target_source);
    std::printf("alleys 10 / 12 at y = %.0f: %s, fitness %.4f, %.2f m off the truth\n", y,
                ar::accepted(r, config) ? "ACCEPTED" : "rejected", r.fitness, e.trans_m);
    accepted_wrong += ar::accepted(r, config) && e.trans_m > 1.0;
  }
  // Measured: all three accepted at fitness 0.13-0.17, 6 m off (the true revisit above: 0.094).
  EXPECT_GE(accepted_wrong, 2);
}

TEST(LegoIcp, DegenerateInputAndBadConfig) {
  const std::vector<Eigen::Vector3f> empty, one{{1.0f, 2.0f, 3.0f}};
  const ar::LegoIcpConfig config;
  EXPECT_FALSE(ar::accepted(ar::lego_icp_align(empty, one, Eigen::Isometry3d::Identity(), config), config));
  EXPECT_FALSE(ar::accepted(ar::lego_icp_align(one, one, Eigen::Isometry3d::Identity(), config), config));
  ar::LegoIcpConfig wrong;
  wrong.max_fitness = std::nan("");
  EXPECT_THROW(wrong.validate(), std::invalid_argument);
  EXPECT_THROW(ar::lego_icp_align(one, one, Eigen::Isometry3d::Identity(), wrong), std::invalid_argument);
}
