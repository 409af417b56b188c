// NDT coarse + ICP fine: recovers loop-sized initial errors that ICP alone does not, on simulated
// vineyard pairs, and scores its result for loop acceptance.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "arbor/registration/ndt_icp.hpp"
#include "registration_fixtures.hpp"

namespace ar = arbor::registration;
namespace fx = arbor::registration::fixtures;

namespace {

bool success(const ar::RegistrationResult& r, const Eigen::Isometry3d& reference) {
  const fx::PoseError e = fx::pose_error(r.T_target_source, reference);
  return e.trans_m < 0.1 && e.rot_deg < 1.0;
}

// Perturbations of `reference` in deterministic random directions, the magnitudes spread over
// (half, full]: up to along_m along the source's x axis (the direction of travel, where odometry
// drifts), up to across_m across it, up to rot_deg mostly in yaw (as a loop guess errs). Across a
// vineyard row, an error beyond half the 3 m row spacing is another alley for any local method.
std::vector<Eigen::Isometry3d> guesses(const Eigen::Isometry3d& reference, int n, double along_m,
                                       double across_m, double rot_deg) {
  std::mt19937 rng(42);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.5, 1.0), s(-1.0, 1.0);
  std::vector<Eigen::Isometry3d> out;
  for (int i = 0; i < n; ++i) {
    const double sign = i % 2 ? 1.0 : -1.0;
    const Eigen::Vector3d offset(sign * along_m * u(rng), across_m * s(rng), 0.1 * s(rng));
    const Eigen::Vector3d axis(0.1 * g(rng), 0.1 * g(rng), 1.0);
    out.push_back(fx::perturbed(reference, offset, offset.norm(), axis, rot_deg * u(rng) * sign));
  }
  return out;
}

struct Rates {
  int ndt_icp = 0, icp = 0;
};

}  // namespace

TEST(NdtIcp, RecoversLargeInitialErrorsOnSimulatedVineyardPairs) {
  const fx::Pair pair =
      fx::vineyard_submap_pair(fx::alley_pose(12, 70.0, 0.0), fx::alley_pose(12, 71.5, 0.09), 3.0, 0.3);
  ar::NdtIcpConfig config;
  config.start_offsets_m = ar::along_track_offsets(2.4, 1.2);
  config.start_yaws_rad = {-0.14, 0.14};
  ar::IcpConfig icp_only = config.icp;
  ar::NdtIcpConfig every_icp = config;  // no start shares another's ICP
  every_icp.same_landing_m = every_icp.same_landing_rad = 0.0;
  const auto starts = guesses(pair.T_target_source, 8, 2.0, 0.5, 15.0);
  Rates ok;
  double ms = 0.0;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    const Eigen::Isometry3d& guess = starts[i];
    const auto t0 = std::chrono::steady_clock::now();
    const ar::RegistrationResult r = ar::ndt_icp_align(pair.source, pair.target, guess, config);
    ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ok.ndt_icp += success(r, pair.T_target_source) && ar::accepted(r, config);
    ok.icp += success(ar::icp_align(pair.source, pair.target, guess, icp_only), pair.T_target_source);
    if (i >= 3) continue;
    // Starts that NDT brings to the same pose share one ICP: the verdict and the transform stay
    // (checked on the first three guesses).
    const ar::RegistrationResult unshared = ar::ndt_icp_align(pair.source, pair.target, guess, every_icp);
    EXPECT_EQ(ar::accepted(r, config), ar::accepted(unshared, config));
    const fx::PoseError apart = fx::pose_error(r.T_target_source, unshared.T_target_source);
    EXPECT_LT(apart.trans_m, 0.01);
    EXPECT_LT(apart.rot_deg, 0.1);
  }
  std::printf(
      "vineyard pair, %zu guesses within 2 m / 15 deg: NDT-ICP %d ok (%.0f ms each), ICP alone %d ok\n",
      starts.size(), ok.ndt_icp, ms / static_cast<double>(starts.size()), ok.icp);
  // Measured: 8 of 8 (ICP alone: 0). One start alone (no offsets or yaws) got 7 of 12 on single
  // scans; the submaps and the starts are what make a vine row's repeats tell apart.
  EXPECT_GE(ok.ndt_icp, static_cast<int>(starts.size()) - 1);
  EXPECT_GE(ok.ndt_icp, ok.icp);
}

TEST(NdtIcp, RealPairAndKittiFromIdentityAreAcceptedAndAccurate) {
  const ar::NdtIcpConfig config;
  for (const fx::Pair& pair : {fx::real_pair(0.1), fx::kitti_pair("05", 0, 3, 0.1)}) {
    const ar::RegistrationResult r =
        ar::ndt_icp_align(pair.source, pair.target, Eigen::Isometry3d::Identity(), config);
    const fx::PoseError e = fx::pose_error(r.T_target_source, pair.T_target_source);
    std::printf(
        "from identity: %.3f deg, %.3f m, fitness %.4f m^2, inliers %.2f, NDT %d + ICP %d iterations\n",
        e.rot_deg, e.trans_m, r.fitness, r.inlier_ratio, r.ndt_iterations, r.icp_iterations);
    EXPECT_TRUE(ar::accepted(r, config)) << r.message;
    EXPECT_LT(e.rot_deg, 0.5);
    EXPECT_LT(e.trans_m, 0.1);
    // The information of a 3-D scene constrains all six directions.
    const Eigen::SelfAdjointEigenSolver<ar::Matrix6d> eig(r.information);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  }
}

TEST(NdtIcp, DegenerateInputIsNotAcceptedAndBadConfigsThrow) {
  const ar::NdtIcpConfig config;
  const std::vector<Eigen::Vector3f> none;
  const std::vector<Eigen::Vector3f> one{Eigen::Vector3f(1.0f, 2.0f, 3.0f)};
  const std::vector<Eigen::Vector3f> nan_cloud(100, Eigen::Vector3f::Constant(std::nanf("")));
  for (const auto* cloud : {&none, &one, &nan_cloud}) {
    const ar::RegistrationResult r = ar::ndt_icp_align(*cloud, *cloud, Eigen::Isometry3d::Identity(), config);
    EXPECT_FALSE(ar::accepted(r, config));
    EXPECT_FALSE(r.converged);
    EXPECT_FALSE(r.message.empty());
  }
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_FALSE(ar::ndt_icp_align(one, one, bad, config).converged);
  ar::NdtIcpConfig wrong = config;
  wrong.max_fitness = -1.0;
  EXPECT_THROW(ar::ndt_icp_align(one, one, Eigen::Isometry3d::Identity(), wrong), std::invalid_argument);
  wrong = config;
  wrong.min_inlier_ratio = 2.0;
  EXPECT_THROW(wrong.validate(), std::invalid_argument);
}

TEST(NdtIcp, AScanFromAnotherRowIsNotAcceptedAsTheSamePlace) {
  // What a wrong-row Scan Context match hands to verification: the same y in alleys 10 and 12
  // (6 m apart), the guess "same place" (identity) with the loop pipeline's starts.
  ar::NdtIcpConfig config;
  config.start_offsets_m = ar::along_track_offsets(2.4, 1.2);
  config.start_yaws_rad = {-0.14, 0.14};
  int accepted_wrong = 0;
  for (const double y : {40.0, 75.0, 110.0}) {
    const fx::Pair pair =
        fx::vineyard_submap_pair(fx::alley_pose(10, y, 0.0), fx::alley_pose(12, y, 0.0), 3.0, 0.3);
    const ar::RegistrationResult r =
        ar::ndt_icp_align(pair.source, pair.target, Eigen::Isometry3d::Identity(), config);
    const fx::PoseError e = fx::pose_error(r.T_target_source, pair.T_target_source);
    std::printf(
        "alleys 10 / 12 at y = %.0f: %s, fitness %.4f, rival %.4f, inliers %.2f, %.2f m off the truth\n", y,
        ar::accepted(r, config) ? "ACCEPTED" : "rejected", r.fitness, r.alternative_fitness, r.inlier_ratio,
        e.trans_m);
    // Accepting is only harmless when the transform found is the true one (6 m across).
    accepted_wrong += ar::accepted(r, config) && !success(r, pair.T_target_source);
  }
  // Measured: all three rejected by the ambiguity test (fitness 0.044-0.048 within 2-4 % of the
  // best start 0.5 m or more away); by fitness alone (<= 0.1) all three would have been accepted.
  EXPECT_EQ(accepted_wrong, 0);
}
