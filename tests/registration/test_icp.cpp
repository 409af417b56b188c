// ICP (the paper's fine registration, eq. 6) and the shared alignment score: known transforms
// recovered forward and inverse on real, KITTI, simulated vineyard and synthetic pairs, degenerate
// inputs, serial vs parallel, and the score's fitness / inlier ratio / information.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "arbor/core/se3.hpp"
#include "arbor/registration/icp.hpp"
#include "registration_fixtures.hpp"

namespace ar = arbor::registration;
namespace fx = arbor::registration::fixtures;

namespace {

using Cloud = std::vector<Eigen::Vector3f>;
using Clock = std::chrono::steady_clock;

const char* name(ar::IcpMethod m) {
  return m == ar::IcpMethod::PointToPoint ? "point-to-point" : "point-to-plane";
}

ar::IcpConfig config_for(ar::IcpMethod method) {
  ar::IcpConfig c;
  c.method = method;
  return c;
}

// Aligns, prints the error against the reference and returns it.
fx::PoseError run(const char* label, const Cloud& source, const Cloud& target, const Eigen::Isometry3d& guess,
                  const Eigen::Isometry3d& reference, const ar::IcpConfig& config,
                  ar::RegistrationResult* out = nullptr) {
  const auto t0 = Clock::now();
  const ar::RegistrationResult r = ar::icp_align(source, target, guess, config);
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  const fx::PoseError e = fx::pose_error(r.T_target_source, reference);
  const fx::PoseError e0 = fx::pose_error(guess, reference);
  std::printf(
      "[icp] %-34s %-14s guess %.2f deg %.3f m -> %.4f deg %.4f m, %s, %d it, fitness %.4f, ratio %.3f, %.0f "
      "ms %s\n",
      label, name(config.method), e0.rot_deg, e0.trans_m, e.rot_deg, e.trans_m,
      r.converged ? "converged" : "NOT converged", r.icp_iterations, r.fitness, r.inlier_ratio, ms,
      r.message.c_str());
  if (out) *out = r;
  return e;
}

// A synthetic 3-D scene of surfaces (ground, two walls, trunks, a ball) with ~0.2 m sampling.
Cloud synthetic_scene(unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Cloud pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(-10.0f + 20.0f * u(rng), -10.0f + 20.0f * u(rng), 0.0f);
  for (int i = 0; i < 1200; ++i) pts.emplace_back(8.0f, -6.0f + 12.0f * u(rng), 3.0f * u(rng));
  for (int i = 0; i < 1200; ++i) pts.emplace_back(-7.0f + 12.0f * u(rng), -8.0f, 3.0f * u(rng));
  const Eigen::Vector2f trunks[] = {{2.0f, 3.0f}, {-4.0f, 1.5f}, {3.5f, -4.0f}, {-2.0f, -5.0f}};
  for (const auto& c : trunks)
    for (int i = 0; i < 300; ++i) {
      const float a = 6.2831853f * u(rng);
      pts.emplace_back(c.x() + 0.3f * std::cos(a), c.y() + 0.3f * std::sin(a), 2.5f * u(rng));
    }
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector3f d(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f);
    if (d.norm() > 0.01f) pts.push_back(Eigen::Vector3f(-5.0f, 5.0f, 1.5f) + d.normalized());
  }
  return pts;
}

Cloud transformed(const Cloud& pts, const Eigen::Isometry3d& T) {
  Cloud out;
  for (const auto& p : pts) out.push_back((T * p.cast<double>()).cast<float>());
  return out;
}

// A 20 m x 20 m grid on one tilted plane.
Cloud single_plane() {
  Cloud pts;
  for (int i = 0; i < 80; ++i)
    for (int j = 0; j < 80; ++j) {
      const float x = -10.0f + 0.25f * static_cast<float>(i), y = -10.0f + 0.25f * static_cast<float>(j);
      pts.emplace_back(x, y, 0.1f * x + 0.2f * y + 1.0f);
    }
  return pts;
}

Eigen::Isometry3d known_motion() {
  return fx::perturbed(Eigen::Isometry3d::Identity(), {0.6, -0.3, 0.1}, 0.25, {0.3, -0.2, 1.0}, 4.0);
}

const Eigen::Vector3d kDir(1.0, 0.6, 0.2), kAxis(0.2, -0.3, 1.0);

Eigen::Matrix<double, 6, 1> eigenvalues(const ar::Matrix6d& M) {
  return Eigen::SelfAdjointEigenSolver<ar::Matrix6d>(M).eigenvalues();
}

}  // namespace

// (1) The real 32-ring pair from 0.3 m / 3 deg off, both methods, forward and inverse (the source
// project accepts 2.5 deg / 0.2 m). With a 0.5 m correspondence cut every run ends within ~0.25 deg /
// 0.015 m of the reference (asserted at 0.5 deg / 0.05 m); with the default 1 m cut point-to-point
// forward stops in a local minimum ~1.0 deg off (asserted at 1.25 deg / 0.1 m, half the acceptance).
TEST(Icp, RealPairForwardAndInverse) {
  const fx::Pair p = fx::real_pair(0.25);
  const Eigen::Isometry3d fwd_ref = p.T_target_source, inv_ref = p.T_target_source.inverse();
  for (const auto method : {ar::IcpMethod::PointToPoint, ar::IcpMethod::PointToPlane}) {
    for (const double cut_m : {0.5, 1.0}) {
      ar::IcpConfig config = config_for(method);
      config.max_correspondence_distance_m = cut_m;
      const double max_deg = cut_m < 1.0 ? 0.5 : 1.25, max_m = cut_m < 1.0 ? 0.05 : 0.1;
      const std::string fwd = "real forward, cut " + std::to_string(cut_m).substr(0, 3) + " m";
      const std::string inv = "real inverse, cut " + std::to_string(cut_m).substr(0, 3) + " m";
      ar::RegistrationResult rf, ri;
      const fx::PoseError f = run(fwd.c_str(), p.source, p.target,
                                  fx::perturbed(fwd_ref, kDir, 0.3, kAxis, 3.0), fwd_ref, config, &rf);
      const fx::PoseError i = run(inv.c_str(), p.target, p.source,
                                  fx::perturbed(inv_ref, kDir, 0.3, kAxis, 3.0), inv_ref, config, &ri);
      EXPECT_TRUE(rf.converged) << fwd << ": " << rf.message;
      EXPECT_TRUE(ri.converged) << inv << ": " << ri.message;
      EXPECT_LT(f.rot_deg, max_deg) << fwd;
      EXPECT_LT(f.trans_m, max_m) << fwd;
      EXPECT_LT(i.rot_deg, max_deg) << inv;
      EXPECT_LT(i.trans_m, max_m) << inv;
    }
  }
}

// (2) KITTI 05, frame 3 onto frame 0 from identity (the car moved ~1.7 m) against the ground truth.
TEST(Icp, Kitti05Frames0To3FromIdentity) {
  const fx::Pair p = fx::kitti_pair("05", 0, 3, 0.25);
  for (const auto method : {ar::IcpMethod::PointToPoint, ar::IcpMethod::PointToPlane}) {
    ar::RegistrationResult r;
    const fx::PoseError e = run("kitti 05 0<-3 from identity", p.source, p.target,
                                Eigen::Isometry3d::Identity(), p.T_target_source, config_for(method), &r);
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_LT(e.rot_deg, 0.2);
    EXPECT_LT(e.trans_m, 0.1);
  }
}

// (3) Simulated vineyard, one alley, 1.5 m and 5 deg apart, from a guess 0.5 m / 5 deg off, with a
// 0.5 m cut and room for the slow slide along the row (the weakest direction: only posts, trunks
// and canopy edges hold it). Larger offsets are measured and printed only: ICP alone is not
// expected to survive a loop guess.
TEST(Icp, VineyardAlleyPair) {
  const fx::Pair p =
      fx::vineyard_pair(fx::alley_pose(10, 60.0, 0.0), fx::alley_pose(10, 61.5, 5.0 * M_PI / 180.0), 0.2);
  const Eigen::Isometry3d ref = p.T_target_source;
  for (const auto method : {ar::IcpMethod::PointToPoint, ar::IcpMethod::PointToPlane}) {
    ar::IcpConfig config = config_for(method);
    config.max_correspondence_distance_m = 0.5;
    config.max_iterations = 150;
    ar::RegistrationResult rf, ri;
    const fx::PoseError f = run("vineyard 0.5 m / 5 deg, cut 0.5 m", p.source, p.target,
                                fx::perturbed(ref, kDir, 0.5, kAxis, 5.0), ref, config, &rf);
    const fx::PoseError i =
        run("vineyard inverse, cut 0.5 m", p.target, p.source,
            fx::perturbed(ref.inverse(), kDir, 0.5, kAxis, 5.0), ref.inverse(), config, &ri);
    EXPECT_TRUE(rf.converged) << rf.message;
    EXPECT_TRUE(ri.converged) << ri.message;
    EXPECT_LT(f.rot_deg, 0.3);
    EXPECT_LT(f.trans_m, 0.15);
    EXPECT_LT(i.rot_deg, 0.3);
    EXPECT_LT(i.trans_m, 0.15);
    for (const double cut_m : {0.5, 1.0}) {
      config.max_correspondence_distance_m = cut_m;
      for (const auto& [m, deg] : {std::pair{1.0, 8.0}, {1.5, 10.0}, {2.0, 15.0}}) {
        const std::string label = "vineyard " + std::to_string(m).substr(0, 3) + " m / " +
                                  std::to_string(deg).substr(0, 4) + " deg, cut " +
                                  std::to_string(cut_m).substr(0, 3);
        run(label.c_str(), p.source, p.target, fx::perturbed(ref, kDir, m, kAxis, deg), ref, config);
      }
    }
  }
}

// (4) A synthetic scene moved by a known transform comes back to 1e-6, forward and inverse.
TEST(Icp, SyntheticKnownTransformTo1e6) {
  const Cloud source = synthetic_scene();
  const Eigen::Isometry3d T = known_motion();
  const Cloud target = transformed(source, T);
  for (const auto method : {ar::IcpMethod::PointToPoint, ar::IcpMethod::PointToPlane}) {
    ar::IcpConfig config = config_for(method);
    config.mean_distance_epsilon_m = 0.0;
    config.step_epsilon = 1e-10;
    config.max_iterations = 100;
    ar::RegistrationResult rf, ri;
    const fx::PoseError f =
        run("synthetic forward", source, target, Eigen::Isometry3d::Identity(), T, config, &rf);
    const fx::PoseError i =
        run("synthetic inverse", target, source, Eigen::Isometry3d::Identity(), T.inverse(), config, &ri);
    const double f_rad = f.rot_deg * M_PI / 180.0, i_rad = i.rot_deg * M_PI / 180.0;
    std::printf("[icp] synthetic %s errors: forward %.2e rad %.2e m, inverse %.2e rad %.2e m\n", name(method),
                f_rad, f.trans_m, i_rad, i.trans_m);
    EXPECT_TRUE(rf.converged) << rf.message;
    EXPECT_TRUE(ri.converged) << ri.message;
    EXPECT_LT(f_rad, 1e-6);
    EXPECT_LT(f.trans_m, 1e-6);
    EXPECT_LT(i_rad, 1e-6);
    EXPECT_LT(i.trans_m, 1e-6);
  }
}

// (5) Degenerate inputs: no throw, no NaN, converged = false with a message.
TEST(Icp, DegenerateInputsReportNotConverged) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Cloud scene = synthetic_scene(), empty, one{{1.0f, 2.0f, 3.0f}},
              all_nan(50, Eigen::Vector3f(nan, 0.0f, 0.0f));
  const Cloud plane = single_plane();
  Eigen::Isometry3d bad_guess = Eigen::Isometry3d::Identity();
  bad_guess.translation().x() = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Isometry3d shift =
      fx::perturbed(Eigen::Isometry3d::Identity(), {1, 1, 0}, 0.3, {0, 0, 1}, 2.0);
  struct Case {
    const char* label;
    const Cloud& source;
    const Cloud& target;
    Eigen::Isometry3d guess;
  };
  const Case cases[] = {{"empty source", empty, scene, Eigen::Isometry3d::Identity()},
                        {"empty target", scene, empty, Eigen::Isometry3d::Identity()},
                        {"both empty", empty, empty, Eigen::Isometry3d::Identity()},
                        {"one point each", one, one, Eigen::Isometry3d::Identity()},
                        {"all-NaN source", all_nan, scene, Eigen::Isometry3d::Identity()},
                        {"all-NaN target", scene, all_nan, Eigen::Isometry3d::Identity()},
                        {"NaN guess", scene, scene, bad_guess},
                        {"single plane", transformed(plane, shift), plane, Eigen::Isometry3d::Identity()}};
  for (const auto method : {ar::IcpMethod::PointToPoint, ar::IcpMethod::PointToPlane}) {
    for (const Case& c : cases) {
      ar::RegistrationResult r;
      ASSERT_NO_THROW(r = ar::icp_align(c.source, c.target, c.guess, config_for(method))) << c.label;
      std::printf("[icp] degenerate %-16s %-14s converged %d: %s\n", c.label, name(method), r.converged,
                  r.message.c_str());
      EXPECT_FALSE(r.converged) << c.label;
      EXPECT_FALSE(r.message.empty()) << c.label;
      EXPECT_TRUE(r.information.isZero()) << c.label;
      if (c.guess.matrix().allFinite()) {
        EXPECT_TRUE(r.T_target_source.matrix().allFinite()) << c.label;
      }
    }
  }
}

// Scattered NaN points are skipped, not fatal.
TEST(Icp, ScatteredNanPointsAreSkipped) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Cloud source = synthetic_scene();
  const Eigen::Isometry3d T = known_motion();
  Cloud target = transformed(source, T);
  for (std::size_t i = 0; i < source.size(); i += 97) source[i].y() = nan;
  for (std::size_t i = 5; i < target.size(); i += 89) target[i].z() = std::numeric_limits<float>::infinity();
  for (const auto method : {ar::IcpMethod::PointToPoint, ar::IcpMethod::PointToPlane}) {
    ar::RegistrationResult r;
    const fx::PoseError e = run("synthetic with NaN/Inf points", source, target,
                                Eigen::Isometry3d::Identity(), T, config_for(method), &r);
    EXPECT_TRUE(r.converged) << r.message;
    EXPECT_LT(e.rot_deg, 0.01);
    EXPECT_LT(e.trans_m, 0.001);
    EXPECT_TRUE(r.T_target_source.matrix().allFinite());
  }
}

// (6) The result does not depend on the thread count, to the bit.
TEST(Icp, SerialAndParallelAreBitIdentical) {
  const fx::Pair p = fx::real_pair(0.25);
  const Eigen::Isometry3d guess = fx::perturbed(p.T_target_source, kDir, 0.3, kAxis, 3.0);
  for (const auto method : {ar::IcpMethod::PointToPoint, ar::IcpMethod::PointToPlane}) {
    ar::IcpConfig serial = config_for(method), parallel = serial;
    serial.threads = 1;
    parallel.threads = 0;
    const ar::RegistrationResult a = ar::icp_align(p.source, p.target, guess, serial);
    const ar::RegistrationResult b = ar::icp_align(p.source, p.target, guess, parallel);
    EXPECT_TRUE(a.T_target_source.matrix() == b.T_target_source.matrix()) << name(method);
    EXPECT_EQ(a.icp_iterations, b.icp_iterations);
    EXPECT_EQ(a.fitness, b.fitness);
    EXPECT_EQ(a.inlier_ratio, b.inlier_ratio);
    EXPECT_TRUE(a.information == b.information);
    EXPECT_GT(a.icp_iterations, 1);
  }
}

// (7) The score: zero fitness and full inlier ratio on identical clouds; the information is positive
// definite for a 3-D scene, rank-deficient for one plane, and its quadratic form is the squared
// point-to-plane residual change under a right perturbation (translation, rotation).
TEST(AlignmentScore, FitnessRatioAndInformation) {
  const Cloud scene = synthetic_scene();
  const ar::IcpTarget target(scene);
  ar::RegistrationResult r;
  ar::score_alignment(scene, target, Eigen::Isometry3d::Identity(), 1.0, r);
  EXPECT_EQ(r.fitness, 0.0);
  EXPECT_EQ(r.inlier_ratio, 1.0);
  const auto scene_eig = eigenvalues(r.information);
  std::printf("[score] scene information eigenvalues %.3g .. %.3g, planar %zu / %zu\n", scene_eig(0),
              scene_eig(5), target.planar_count(), target.size());
  EXPECT_GT(scene_eig(0), 1e-4 * scene_eig(5));

  const Cloud plane = single_plane();
  ar::RegistrationResult rp;
  ar::score_alignment(plane, ar::IcpTarget(plane), Eigen::Isometry3d::Identity(), 1.0, rp);
  const auto plane_eig = eigenvalues(rp.information);
  std::printf("[score] plane information eigenvalues %.3g %.3g %.3g %.3g %.3g %.3g\n", plane_eig(0),
              plane_eig(1), plane_eig(2), plane_eig(3), plane_eig(4), plane_eig(5));
  EXPECT_GT(plane_eig(5), 0.0);
  EXPECT_LT(plane_eig(2), 1e-9 * plane_eig(5));  // three directions unconstrained
  EXPECT_GT(plane_eig(3), 1e-3 * plane_eig(5));

  // source = T^-1 target exactly, so each source point's match is its own image and the residuals
  // are ~0: sigma^2 is the (0.01 m)^2 floor.
  const Eigen::Isometry3d T = known_motion();
  const Cloud source = transformed(scene, T.inverse());
  ar::RegistrationResult rt;
  ar::score_alignment(source, target, T, 0.5, rt);
  Eigen::Matrix<double, 6, 1> delta;
  delta << 2e-4, -1e-4, 3e-4, -2e-4, 1e-4, 1.5e-4;
  const Eigen::Isometry3d Td = T * arbor::se3_exp(delta);
  double sum = 0.0;
  for (std::size_t i = 0; i < source.size(); ++i) {
    std::uint32_t j = 0;
    float d2 = 0.0f;
    ASSERT_TRUE(target.nearest((T * source[i].cast<double>()).cast<float>(), j, d2));
    if (!target.planar(j)) continue;
    const double res =
        target.normal(j).cast<double>().dot(Td * source[i].cast<double>() - target.point(j).cast<double>());
    sum += res * res / 1e-4;
  }
  const double quad = delta.dot(rt.information * delta);
  std::printf("[score] delta^T I delta %.6g vs finite residual sum %.6g\n", quad, sum);
  EXPECT_NEAR(quad, sum, 0.01 * sum);

  const Cloud with_nan = {
      scene[0], Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0, 0), {100, 100, 100}};
  ar::RegistrationResult rn;
  ar::score_alignment(with_nan, target, Eigen::Isometry3d::Identity(), 1.0, rn);
  EXPECT_EQ(rn.inlier_ratio, 0.5);       // the NaN point is not counted, the far point is an outlier
  EXPECT_TRUE(rn.information.isZero());  // fewer than 6 inliers
  ar::RegistrationResult none;
  ar::score_alignment(Cloud{{100, 100, 100}}, target, Eigen::Isometry3d::Identity(), 1.0, none);
  EXPECT_TRUE(std::isinf(none.fitness));
  EXPECT_EQ(none.inlier_ratio, 0.0);
}

// (8) Every config field is checked and named.
TEST(Icp, ValidateNamesTheField) {
  const auto throws_naming = [](const ar::IcpConfig& c, const std::string& field) {
    try {
      c.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("icp." + field + ": ", 0), 0u) << e.what();
    }
  };
  EXPECT_NO_THROW(ar::IcpConfig{}.validate());
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const std::pair<const char*, std::function<void(ar::IcpConfig&)>> bad[] = {
      {"max_correspondence_distance_m", [](ar::IcpConfig& c) { c.max_correspondence_distance_m = 0.0; }},
      {"max_correspondence_distance_m", [&](ar::IcpConfig& c) { c.max_correspondence_distance_m = inf; }},
      {"max_iterations", [](ar::IcpConfig& c) { c.max_iterations = 0; }},
      {"mean_distance_epsilon_m", [](ar::IcpConfig& c) { c.mean_distance_epsilon_m = -1.0; }},
      {"step_epsilon", [&](ar::IcpConfig& c) { c.step_epsilon = nan; }},
      {"normal_neighbours", [](ar::IcpConfig& c) { c.normal_neighbours = 2; }},
      {"min_correspondences", [](ar::IcpConfig& c) { c.min_correspondences = 2; }},
      {"threads", [](ar::IcpConfig& c) { c.threads = -1; }},
      {"method", [](ar::IcpConfig& c) { c.method = static_cast<ar::IcpMethod>(7); }},
  };
  for (const auto& [field, spoil] : bad) {
    ar::IcpConfig c;
    spoil(c);
    throws_naming(c, field);
  }
  ar::IcpConfig c;
  c.max_iterations = -3;
  EXPECT_THROW(ar::icp_align(Cloud{}, Cloud{}, Eigen::Isometry3d::Identity(), c), std::invalid_argument);
  EXPECT_THROW(ar::IcpTarget(Cloud{}, 2), std::invalid_argument);
  ar::RegistrationResult r;
  EXPECT_THROW(ar::score_alignment(Cloud{}, ar::IcpTarget(Cloud{}), Eigen::Isometry3d::Identity(), 0.0, r),
               std::invalid_argument);
}
