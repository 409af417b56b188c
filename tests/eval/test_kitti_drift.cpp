#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/eval/kitti_drift.hpp"
#include "test_constants.hpp"

namespace arbor::eval {
namespace {

using Poses = std::vector<Eigen::Isometry3d>;
using ::arbor::test::kPi;

Poses random_drive(std::mt19937& rng, int n, double step_m) {
  std::normal_distribution<double> g(0.0, 1.0);
  Poses p{Eigen::Isometry3d::Identity()};
  for (int i = 1; i < n; ++i) {
    Eigen::Matrix<double, 6, 1> xi;
    xi << step_m * (1.0 + 0.1 * g(rng)), 0.02 * g(rng), 0.01 * g(rng), 0.002 * g(rng), 0.002 * g(rng),
        0.02 * g(rng);
    p.push_back(p.back() * se3_exp(xi));
  }
  return p;
}

// The devkit's calcSequenceErrors written out: linear scan for the last frame, acos of the trace.
KittiDrift devkit_reference(const Poses& gt, const Poses& est) {
  const std::vector<double> lengths = {100, 200, 300, 400, 500, 600, 700, 800};
  std::vector<double> dist{0.0};
  for (std::size_t i = 1; i < gt.size(); ++i)
    dist.push_back(dist.back() + (gt[i].translation() - gt[i - 1].translation()).norm());
  double t = 0.0;
  double r = 0.0;
  KittiDrift out;
  for (std::size_t first = 0; first < gt.size(); first += 10) {
    for (double len : lengths) {
      std::size_t last = gt.size();
      for (std::size_t i = first; i < dist.size(); ++i)
        if (dist[i] > dist[first] + len) {
          last = i;
          break;
        }
      if (last == gt.size()) continue;
      const Eigen::Isometry3d E =
          (est[first].inverse() * est[last]).inverse() * (gt[first].inverse() * gt[last]);
      t += E.translation().norm() / len;
      r += std::acos(std::clamp(0.5 * (E.linear().trace() - 1.0), -1.0, 1.0)) / len;
      ++out.segments;
    }
  }
  out.t_err_pct = 100.0 * t / static_cast<double>(out.segments);
  out.r_err_deg_per_100m = 100.0 * 180.0 / kPi * r / static_cast<double>(out.segments);
  return out;
}

TEST(KittiDrift, GroundTruthAgainstItselfIsZero) {
  std::mt19937 rng(1);
  const Poses gt = random_drive(rng, 1500, 1.0);
  const KittiDrift d = compute_kitti_drift(gt, gt);
  EXPECT_GT(d.segments, 0u);
  EXPECT_LT(d.t_err_pct, 1e-9);
  EXPECT_LT(d.r_err_deg_per_100m, 1e-6);
}

TEST(KittiDrift, MatchesDevkitReference) {
  std::mt19937 rng(2);
  const Poses gt = random_drive(rng, 2000, 1.0);
  // A noisy estimate: the same drive with perturbed steps, so the errors are far from zero.
  std::normal_distribution<double> g(0.0, 1.0);
  Poses est{gt.front()};
  for (std::size_t i = 1; i < gt.size(); ++i) {
    Eigen::Matrix<double, 6, 1> xi;
    xi << 0.01 * g(rng), 0.01 * g(rng), 0.005 * g(rng), 0.001 * g(rng), 0.001 * g(rng), 0.001 * g(rng);
    est.push_back(est.back() * (gt[i - 1].inverse() * gt[i]) * se3_exp(xi));
  }
  const KittiDrift ours = compute_kitti_drift(gt, est);
  const KittiDrift ref = devkit_reference(gt, est);
  EXPECT_EQ(ours.segments, ref.segments);
  EXPECT_NEAR(ours.t_err_pct, ref.t_err_pct, 1e-9);
  EXPECT_NEAR(ours.r_err_deg_per_100m, ref.r_err_deg_per_100m, 1e-6);
  EXPECT_GT(ours.t_err_pct, 0.1);
  EXPECT_GT(ours.r_err_deg_per_100m, 0.01);
  // The per-length averages recombine into the overall one.
  ASSERT_EQ(ours.per_length.size(), 8u);
  double weighted = 0.0;
  std::size_t n = 0;
  for (const auto& l : ours.per_length) {
    weighted += l.t_err_pct * static_cast<double>(l.segments);
    n += l.segments;
  }
  EXPECT_EQ(n, ours.segments);
  EXPECT_NEAR(weighted / static_cast<double>(n), ours.t_err_pct, 1e-9);
}

TEST(KittiDrift, ScaledStraightLineGivesKnownError) {
  // Truth: 1 m per frame along x; estimate: 1.01 m per frame. A segment of length L ends at the first
  // frame beyond L, L + 1 m away, so its error is 0.01 (L + 1) / L.
  Poses gt;
  Poses est;
  for (int i = 0; i < 1000; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = i;
    gt.push_back(T);
    T.translation().x() = 1.01 * i;
    est.push_back(T);
  }
  const KittiDrift d = compute_kitti_drift(gt, est);
  double sum = 0.0;
  std::size_t n = 0;
  for (int L = 100; L <= 800; L += 100) {
    for (int first = 0; first < 1000; first += 10) {
      if (first + L + 1 >= 1000) continue;
      sum += 0.01 * (L + 1) / L;
      ++n;
    }
  }
  EXPECT_EQ(d.segments, n);
  EXPECT_NEAR(d.t_err_pct, 100.0 * sum / static_cast<double>(n), 1e-9);
  EXPECT_EQ(d.r_err_deg_per_100m, 0.0);
  EXPECT_EQ(d.per_length[0].segments, 90u);  // first + 101 < 1000: first = 0..890
}

TEST(KittiDrift, ShortTrajectoryHasNoSegments) {
  std::mt19937 rng(3);
  const Poses gt = random_drive(rng, 90, 1.0);  // about 89 m
  const KittiDrift d = compute_kitti_drift(gt, gt);
  EXPECT_EQ(d.segments, 0u);
  EXPECT_EQ(d.t_err_pct, 0.0);
  EXPECT_FALSE(std::isnan(d.r_err_deg_per_100m));
  EXPECT_EQ(d.per_length.size(), 8u);
}

TEST(KittiDrift, DisplacementModeScoresNoRotation) {
  std::mt19937 rng(4);
  const Poses gt = random_drive(rng, 400, 1.0);
  Poses est = gt;
  for (auto& T : est) T.linear() = Eigen::Matrix3d::Identity();
  const KittiDrift d = compute_kitti_drift(gt, est, RelativeMotion::Displacement);
  EXPECT_FALSE(d.rotations_scored);
  EXPECT_GT(d.segments, 0u);
  EXPECT_LT(d.t_err_pct, 1e-9);
  EXPECT_EQ(d.r_err_deg_per_100m, 0.0);
}

TEST(KittiDrift, RejectsBadInput) {
  std::mt19937 rng(5);
  const Poses gt = random_drive(rng, 50, 1.0);
  const Poses shorter(gt.begin(), gt.end() - 1);
  EXPECT_THROW(compute_kitti_drift(gt, shorter), std::invalid_argument);
  KittiDriftConfig c;
  c.step_frames = 0;
  EXPECT_THROW(compute_kitti_drift(gt, gt, RelativeMotion::Pose, c), std::invalid_argument);
  c = KittiDriftConfig{};
  c.lengths_m = {100, -5};
  EXPECT_THROW(compute_kitti_drift(gt, gt, RelativeMotion::Pose, c), std::invalid_argument);
}

}  // namespace
}  // namespace arbor::eval
