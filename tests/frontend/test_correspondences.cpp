// Pose parameterisation, Jacobians against finite differences, line / plane fits, KD-tree matching,
// and the alignment problem's normal equations and 6-DoF solution (the mapping-stage use).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "arbor/core/se3.hpp"
#include "arbor/frontend/correspondences.hpp"
#include "test_constants.hpp"
#include "test_support.hpp"

namespace af = arbor::frontend;
using af::Vector6d;

namespace {

using ::arbor::test::kDeg;

Vector6d params(double roll_deg, double pitch_deg, double yaw_deg, double tx, double ty, double tz) {
  Vector6d x;
  x << roll_deg * kDeg, pitch_deg * kDeg, yaw_deg * kDeg, tx, ty, tz;
  return x;
}

std::vector<Eigen::Vector3f> to_float(const std::vector<Eigen::Vector3d>& pts) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : pts) out.push_back(p.cast<float>());
  return out;
}

// A small dense "map": ground z = 0, two walls, and vertical / horizontal edge lines, sampled on
// grids with noise, and sparser source points on the same surfaces.
struct Scene {
  std::vector<Eigen::Vector3d> map_planes, map_edges, src_planes, src_edges;
};

Scene make_scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.005);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto n = [&]() -> Eigen::Vector3d {
    const double dx = noise(rng), dy = noise(rng), dz = noise(rng);
    return {dx, dy, dz};
  };
  Scene s;
  for (double x = -15; x <= 15; x += 0.25)
    for (double y = -15; y <= 15; y += 0.25) s.map_planes.push_back(Eigen::Vector3d(x, y, 0) + n());
  for (double a = -15; a <= 15; a += 0.25)
    for (double z = 0; z <= 4; z += 0.25) {
      s.map_planes.push_back(Eigen::Vector3d(a, 8.0, z) + n());   // wall facing -y
      s.map_planes.push_back(Eigen::Vector3d(-9.0, a, z) + n());  // wall facing +x
    }
  const std::vector<Eigen::Vector2d> poles{{3, 2}, {-4, 5}, {6, -6}, {-7, -3}, {10, 4}};
  for (const auto& c : poles)
    for (double z = 0; z <= 4; z += 0.1) s.map_edges.push_back(Eigen::Vector3d(c.x(), c.y(), z) + n());
  for (double x = -12; x <= 12; x += 0.1) s.map_edges.push_back(Eigen::Vector3d(x, 8.0, 4.0) + n());
  for (int i = 0; i < 600; ++i) {
    const double a = 12 * u(rng), b = 12 * u(rng), z = 2 + 2 * u(rng);
    if (i % 3 == 0) s.src_planes.push_back(Eigen::Vector3d(a, b, 0) + n());
    if (i % 3 == 1) s.src_planes.push_back(Eigen::Vector3d(a, 8.0, z) + n());
    if (i % 3 == 2) s.src_planes.push_back(Eigen::Vector3d(-9.0, b, z) + n());
  }
  for (int i = 0; i < 200; ++i) {
    const auto& c = poles[static_cast<std::size_t>(i) % poles.size()];
    s.src_edges.push_back(Eigen::Vector3d(c.x(), c.y(), 2 + 1.9 * u(rng)) + n());
  }
  for (int i = 0; i < 40; ++i) s.src_edges.push_back(Eigen::Vector3d(11 * u(rng), 8.0, 4.0) + n());
  return s;
}

}  // namespace

TEST(PoseParams, RoundTripAndZyxOrder) {
  const Vector6d x = params(3, -7, 40, 1.5, -2, 0.3);
  const Eigen::Isometry3d T = af::pose_from_params(x);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(x[af::kYaw], Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(x[af::kPitch], Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(x[af::kRoll], Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  EXPECT_TRUE(T.linear().isApprox(R, 1e-12));
  EXPECT_TRUE(T.translation().isApprox(Eigen::Vector3d(1.5, -2, 0.3)));
  EXPECT_TRUE(af::params_from_pose(T).isApprox(x, 1e-12));
  const Vector6d y = params(-170, 80, -179, 0, 0, 0);
  EXPECT_TRUE(af::params_from_pose(af::pose_from_params(y)).isApprox(y, 1e-9));
}

TEST(PoseJacobian, MatchesFiniteDifferences) {
  const Vector6d x = params(4, -3, 25, 0.7, -0.2, 0.05);
  const af::PoseJacobian pj(x);
  const Eigen::Vector3d p(12.0, -5.0, 1.5);
  EXPECT_TRUE(pj.transform(p).isApprox(af::pose_from_params(x) * p, 1e-12));
  const Eigen::Matrix<double, 3, 6> J = pj.jacobian(p);
  for (int k = 0; k < 6; ++k) {
    Vector6d xp = x, xm = x;
    xp[k] += 1e-6;
    xm[k] -= 1e-6;
    const Eigen::Vector3d num = (af::pose_from_params(xp) * p - af::pose_from_params(xm) * p) / 2e-6;
    EXPECT_TRUE(J.col(k).isApprox(num, 1e-6))
        << "parameter " << k << ": " << J.col(k).transpose() << " vs " << num.transpose();
  }
}

TEST(PoseJacobian, HeightDoesNotDependOnYawOrHorizontalTranslation) {
  // The decoupling LeGO-LOAM's first step relies on: dz/d(yaw, tx, ty) = 0 at any pose.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const af::PoseJacobian pj(params(10 * u(rng), 10 * u(rng), 180 * u(rng), u(rng), u(rng), u(rng)));
    const Eigen::Matrix<double, 3, 6> J = pj.jacobian(Eigen::Vector3d(20 * u(rng), 20 * u(rng), 2 * u(rng)));
    EXPECT_NEAR(J(2, af::kYaw), 0.0, 1e-12);
    EXPECT_EQ(J(2, af::kTx), 0.0);
    EXPECT_EQ(J(2, af::kTy), 0.0);
    EXPECT_NE(J(2, af::kRoll), 0.0);
  }
}

TEST(FitLine, RecoversDirectionAndRejectsBlobs) {
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 2, 5).normalized();
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 5; ++i)
    pts.push_back(Eigen::Vector3d(1, 1, 1) + 0.1 * i * dir + 0.002 * Eigen::Vector3d::Random());
  const auto line = af::fit_line(pts, 3.0);
  ASSERT_TRUE(line);
  EXPECT_GT(std::abs(line->direction.dot(dir)), 0.999);
  EXPECT_NEAR(line->direction.norm(), 1.0, 1e-12);
  const std::vector<Eigen::Vector3d> blob{{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}, {0.1, 0.1, 0.1}};
  EXPECT_FALSE(af::fit_line(blob, 3.0));
  EXPECT_FALSE(af::fit_line(std::vector<Eigen::Vector3d>(4, Eigen::Vector3d(1, 2, 3)), 3.0));
  EXPECT_FALSE(af::fit_line({Eigen::Vector3d(1, 2, 3)}, 3.0));
}

TEST(FitPlane, RecoversPlaneAndRejectsLinesArcsAndClutter) {
  const std::vector<Eigen::Vector3d> tri{{0, 0, 2}, {1, 0, 2}, {0, 1, 2}};
  const auto plane = af::fit_plane(tri, 0.2, 0.02);
  ASSERT_TRUE(plane);
  EXPECT_NEAR(std::abs(plane->normal.z()), 1.0, 1e-12);
  EXPECT_NEAR(plane->normal.dot(Eigen::Vector3d(5, 5, 2)) + plane->offset, 0.0, 1e-12);
  EXPECT_FALSE(af::fit_plane({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, 0.2, 0.0));  // collinear
  // Five ground points on one ring of radius 10 m: an arc, nearly a line.
  std::vector<Eigen::Vector3d> arc;
  for (int i = 0; i < 5; ++i)
    arc.push_back(Eigen::Vector3d(10 * std::cos(0.01 * i), 10 * std::sin(0.01 * i), -1.7));
  EXPECT_FALSE(af::fit_plane(arc, 0.2, 0.02));
  EXPECT_TRUE(af::fit_plane(arc, 0.2, 0.0));
  const std::vector<Eigen::Vector3d> clutter{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.5, 1.0}};
  EXPECT_FALSE(af::fit_plane(clutter, 0.2, 0.02));
}

TEST(FindFeatures, UsesNearestNeighboursWithinTheRadius) {
  const Scene s = make_scene(1);
  const arbor::KdTree3f planes(to_float(s.map_planes)), edges(to_float(s.map_edges));
  af::CorrespondenceConfig config;
  const auto plane = af::find_plane(planes, Eigen::Vector3d(1.1, -2.3, 0.05), config);
  ASSERT_TRUE(plane);
  EXPECT_GT(std::abs(plane->normal.z()), 0.99);
  EXPECT_NEAR(plane->normal.dot(Eigen::Vector3d(1.1, -2.3, 0.0)) + plane->offset, 0.0, 0.01);
  const auto wall = af::find_plane(planes, Eigen::Vector3d(2.0, 7.9, 2.0), config);
  ASSERT_TRUE(wall);
  EXPECT_GT(std::abs(wall->normal.y()), 0.99);
  const auto pole = af::find_line(edges, Eigen::Vector3d(3.05, 2.0, 1.0), config);
  ASSERT_TRUE(pole);
  EXPECT_GT(std::abs(pole->direction.z()), 0.99);
  EXPECT_FALSE(af::find_line(edges, Eigen::Vector3d(0, -10, 1), config));      // nothing within 1 m
  EXPECT_FALSE(af::find_plane(planes, Eigen::Vector3d(0.1, 0.1, 3), config));  // ground 3 m below
  config.max_neighbour_dist_m = 100.0;
  EXPECT_TRUE(af::find_plane(planes, Eigen::Vector3d(0.1, 0.1, 3), config));
  const arbor::KdTree3f tiny(std::vector<Eigen::Vector3f>{{0, 0, 0}, {1, 0, 0}});
  EXPECT_FALSE(af::find_plane(tiny, Eigen::Vector3d::Zero(), config));
}

TEST(EdgeMatch, ResidualNormIsPointToLineDistance) {
  const af::Line line{Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(0.3, -0.4, 0.866).normalized()};
  const af::EdgeMatch m(Eigen::Vector3d::Zero(), line);
  EXPECT_NEAR(m.e1.dot(line.direction), 0.0, 1e-12);
  EXPECT_NEAR(m.e2.dot(line.direction), 0.0, 1e-12);
  EXPECT_NEAR(m.e1.dot(m.e2), 0.0, 1e-12);
  EXPECT_NEAR(m.e1.norm(), 1.0, 1e-12);
  const Eigen::Vector3d q(4, -1, 0.5);
  const double dist = (q - line.point).cross(line.direction).norm();
  EXPECT_NEAR(m.residual(q).norm(), dist, 1e-12);
  EXPECT_NEAR(m.residual(line.point + 7.0 * line.direction).norm(), 0.0, 1e-12);
}

TEST(FeatureAlignment, GradientMatchesFiniteDifferencesOfTheCost) {
  const Scene s = make_scene(2);
  const arbor::KdTree3f planes(to_float(s.map_planes)), edges(to_float(s.map_edges));
  af::RobustConfig robust;
  robust.kernel = af::RobustKernel::None;
  const Vector6d x0 = params(0.5, -0.4, 2, 0.1, -0.05, 0.03);
  af::FeatureAlignmentProblem problem({&s.src_edges, &edges, &s.src_planes, &planes},
                                      af::CorrespondenceConfig{}, af::CorrespondenceConfig{}, robust, x0,
                                      {0, 1, 2, 3, 4, 5});
  Eigen::VectorXd x = problem.active_part(x0);
  ASSERT_GT(problem.associate(x), 500);
  af::NormalEquations ne;
  const double cost = problem.evaluate(x, &ne);
  EXPECT_DOUBLE_EQ(cost, ne.cost);
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd xp = x, xm = x;
    xp[k] += 1e-6;
    xm[k] -= 1e-6;
    const double num = (problem.evaluate(xp, nullptr) - problem.evaluate(xm, nullptr)) / 2e-6;
    EXPECT_NEAR(ne.g[k], num, 1e-4 * (1.0 + std::abs(num))) << "parameter " << k;
  }
}

TEST(FeatureAlignment, SolvesAllSixDegreesOfFreedomForwardAndInverse) {
  const Scene s = make_scene(3);
  const arbor::KdTree3f planes(to_float(s.map_planes)), edges(to_float(s.map_edges));
  const Eigen::Isometry3d T_map_src = af::pose_from_params(params(1.5, -1, 6, 0.6, -0.4, 0.08));
  for (const bool inverse : {false, true}) {
    const Eigen::Isometry3d T_true = inverse ? T_map_src.inverse() : T_map_src;
    // Source points as seen from the source frame: p_src = T_true^-1 p_map.
    std::vector<Eigen::Vector3d> src_planes, src_edges;
    for (const auto& p : s.src_planes) src_planes.push_back(T_true.inverse() * p);
    for (const auto& p : s.src_edges) src_edges.push_back(T_true.inverse() * p);
    const Vector6d guess = Vector6d::Zero();
    af::FeatureAlignmentProblem problem({&src_edges, &edges, &src_planes, &planes},
                                        af::CorrespondenceConfig{}, af::CorrespondenceConfig{},
                                        af::RobustConfig{}, guess, {0, 1, 2, 3, 4, 5});
    Eigen::VectorXd x = problem.active_part(guess);
    af::LmConfig lm;
    lm.max_iterations = 60;
    const auto r = af::solve_lm(problem, x, Eigen::VectorXd::Constant(6, 1e-6), lm);
    EXPECT_TRUE(r.converged) << r.stop_reason;
    EXPECT_FALSE(r.degenerate);
    const Eigen::Isometry3d err = T_true.inverse() * af::pose_from_params(problem.full(x));
    EXPECT_LT(err.translation().norm(), 0.005) << "inverse=" << inverse;
    EXPECT_LT(arbor::rotation_angle_rad(err.linear()) / kDeg, 0.02) << "inverse=" << inverse;
  }
}

TEST(FeatureAlignment, ValidatesItsInputs) {
  const std::vector<Eigen::Vector3d> none;
  const af::FeatureAlignmentProblem::Inputs in{&none, nullptr, &none, nullptr};
  auto make = [&](std::vector<int> active, Vector6d x = Vector6d::Zero()) {
    return arbor::test::invalid_argument_of([&] {
      af::FeatureAlignmentProblem p(in, af::CorrespondenceConfig{}, af::CorrespondenceConfig{},
                                    af::RobustConfig{}, x, active);
    });
  };
  EXPECT_CONTAINS(make({}), "1 to 6 active");
  EXPECT_CONTAINS(make({0, 0}), "repeated");
  EXPECT_CONTAINS(make({6}), "out of [0, 5]");
  EXPECT_CONTAINS(make({0}, Vector6d::Constant(std::nan(""))), "non-finite");
  af::FeatureAlignmentProblem empty(in, af::CorrespondenceConfig{}, af::CorrespondenceConfig{},
                                    af::RobustConfig{}, Vector6d::Zero(), {0, 1, 2});
  EXPECT_EQ(empty.associate(Eigen::Vector3d::Zero()), 0);
  EXPECT_DOUBLE_EQ(empty.evaluate(Eigen::Vector3d::Zero(), nullptr), 0.0);
  af::CorrespondenceConfig c;
  c.plane_neighbours = 2;
  EXPECT_CONTAINS(arbor::test::invalid_argument_of([&] { c.validate(); }), "plane_neighbours");
  af::RobustConfig rc;
  rc.max_scale_m = 0.01;
  EXPECT_CONTAINS(arbor::test::invalid_argument_of([&] { rc.validate(); }), "max_scale_m");
}
