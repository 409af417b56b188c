// NDT registration: known transforms recovered forward and inverse (real, KITTI and simulated
// vineyard pairs), the grid against brute force, serial = parallel bit for bit, degenerate inputs
// failing cleanly, and config validation. Errors and timings are printed for the report.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "arbor/registration/ndt.hpp"
#include "registration_fixtures.hpp"

namespace fx = arbor::registration::fixtures;
using arbor::registration::ndt_align;
using arbor::registration::NdtCell;
using arbor::registration::NdtConfig;
using arbor::registration::NdtGrid;
using arbor::registration::NdtNeighbours;
using arbor::registration::RegistrationResult;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const float kNaNf = std::numeric_limits<float>::quiet_NaN();

// The NDT input leaf: NDT models the cloud per cube, so a 0.25 m leaf loses nothing at 1 m cubes.
constexpr double kLeaf = 0.25;

const fx::Pair& real() {
  static const fx::Pair p = fx::real_pair(kLeaf);
  return p;
}

struct Timed {
  RegistrationResult r;
  double ms = 0.0;
};

Timed timed_align(const std::vector<Eigen::Vector3f>& source, const std::vector<Eigen::Vector3f>& target,
                  const Eigen::Isometry3d& guess, const NdtConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  Timed t{ndt_align(source, target, guess, config), 0.0};
  t.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return t;
}

fx::PoseError report(const char* what, const Timed& t, const Eigen::Isometry3d& reference) {
  const fx::PoseError e = fx::pose_error(t.r.T_target_source, reference);
  std::printf(
      "[ndt] %-34s rot %.4f deg  trans %.4f m  iters %2d  score %.3f  fitness %.4f  inliers %.3f  %.1f "
      "ms%s\n",
      what, e.rot_deg, e.trans_m, t.r.ndt_iterations, t.r.ndt_score, t.r.fitness, t.r.inlier_ratio, t.ms,
      t.r.converged ? "" : ("  NOT CONVERGED: " + t.r.message).c_str());
  return e;
}

NdtConfig coarse_to_fine() {
  NdtConfig c;
  c.coarse_resolutions_m = {4.0, 2.0};
  return c;
}

// A fixed cloud on three orthogonal planes and a blob: registrable, small, fast.
std::vector<Eigen::Vector3f> box_corner(int n) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i) {
    const float u = static_cast<float>((i * 37) % 101) * 0.1f, v = static_cast<float>((i * 53) % 97) * 0.1f;
    pts.emplace_back(u, v, 0.0f);
    pts.emplace_back(u, 0.0f, v);
    pts.emplace_back(0.0f, u, v);
  }
  return pts;
}

}  // namespace

TEST(Ndt, RealPairFromIdentityAndPerturbed) {
  const fx::Pair& p = real();
  const NdtConfig config;
  const Timed id = timed_align(p.source, p.target, Eigen::Isometry3d::Identity(), config);
  const fx::PoseError e = report("real pair, identity guess", id, p.T_target_source);
  EXPECT_TRUE(id.r.converged) << id.r.message;
  EXPECT_LT(e.rot_deg, 0.5);
  EXPECT_LT(e.trans_m, 0.05);
  EXPECT_GT(id.r.inlier_ratio, 0.8);
  EXPECT_EQ(id.r.iterations, id.r.ndt_iterations);
  EXPECT_GT(id.r.ndt_iterations, 0);
  EXPECT_EQ(id.r.icp_iterations, 0);
  EXPECT_TRUE(id.r.information.isZero());

  const Eigen::Isometry3d guess =
      fx::perturbed(p.T_target_source, Eigen::Vector3d(1, -2, 0.3), 0.4, Eigen::Vector3d(0.2, 0.1, 1), 4.0);
  const Timed pert = timed_align(p.source, p.target, guess, config);
  const fx::PoseError ep = report("real pair, 0.4 m / 4 deg off", pert, p.T_target_source);
  EXPECT_TRUE(pert.r.converged) << pert.r.message;
  EXPECT_LT(ep.rot_deg, 0.5);
  EXPECT_LT(ep.trans_m, 0.05);
}

TEST(Ndt, RealPairInverse) {
  const fx::Pair& p = real();
  const Timed inv = timed_align(p.target, p.source, Eigen::Isometry3d::Identity(), NdtConfig{});
  const fx::PoseError e = report("real pair inverse, identity guess", inv, p.T_target_source.inverse());
  EXPECT_TRUE(inv.r.converged) << inv.r.message;
  EXPECT_LT(e.rot_deg, 0.5);
  EXPECT_LT(e.trans_m, 0.05);
}

TEST(Ndt, NeighbourModesBothAlign) {
  const fx::Pair& p = real();
  NdtConfig one;
  one.neighbours = NdtNeighbours::One;
  const Timed t = timed_align(p.source, p.target, Eigen::Isometry3d::Identity(), one);
  const fx::PoseError e = report("real pair, One neighbour", t, p.T_target_source);
  EXPECT_TRUE(t.r.converged) << t.r.message;
  EXPECT_LT(e.rot_deg, 0.5);
  EXPECT_LT(e.trans_m, 0.05);
}

TEST(Ndt, Kitti05Frames0To3) {
  const fx::Pair p = fx::kitti_pair("05", 0, 3, kLeaf);
  for (const bool inverse : {false, true}) {
    const Eigen::Isometry3d reference = inverse ? p.T_target_source.inverse() : p.T_target_source;
    const Timed t = inverse ? timed_align(p.target, p.source, Eigen::Isometry3d::Identity(), NdtConfig{})
                            : timed_align(p.source, p.target, Eigen::Isometry3d::Identity(), NdtConfig{});
    const fx::PoseError e =
        report(inverse ? "KITTI 05 3->0, identity guess" : "KITTI 05 0->3, identity guess", t, reference);
    EXPECT_TRUE(t.r.converged) << t.r.message;  // measured: 0.03 deg, 0.016 m both ways
    EXPECT_LT(e.rot_deg, 0.1);
    EXPECT_LT(e.trans_m, 0.05);
  }
}

namespace {

// Initial-guess errors of up to 2 m and 15 deg, in the source frame.
using Offset = std::tuple<Eigen::Vector3d, double, Eigen::Vector3d, double>;  // dir, m, axis, deg
const Offset kPoorGuesses[] = {
    {{1, 0, 0}, 2.0, {0, 0, 1}, 0.0},        {{0, 1, 0}, 2.0, {0, 0, 1}, 10.0},
    {{1, 1, 0}, 1.0, {0, 0, 1}, -15.0},      {{-1, 0.5, 0}, 1.5, {0, 0, 1}, 15.0},
    {{0, -1, 0.2}, 2.0, {0.1, 0, 1}, -10.0}, {{-1, 0, 0}, 2.0, {0, 0, 1}, 15.0},
    {{-1, -1, 0}, 1.4, {0, 0, 1}, -5.0},     {{0.3, 1, 0}, 2.0, {0, 0, 1}, -15.0},
};
// Up to 1 m across the alley (the sensor's y) but at most 0.5 m along it (x), and 10 deg.
const Offset kFairGuesses[] = {
    {{1, 0, 0}, 0.4, {0, 0, 1}, 0.0},       {{0, 1, 0}, 1.0, {0, 0, 1}, 5.0},
    {{1, 1, 0}, 0.5, {0, 0, 1}, -5.0},      {{-1, 0.5, 0}, 0.5, {0, 0, 1}, 8.0},
    {{0, -1, 0.2}, 1.0, {0.1, 0, 1}, -5.0}, {{-1, 0, 0}, 0.4, {0, 0, 1}, 5.0},
    {{-0.4, -1, 0}, 1.0, {0, 0, 1}, -8.0},  {{0.3, 1, 0}, 1.0, {0, 0, 1}, -10.0},
};

// Successes (converged, within 1 deg and 0.1 m) from each guess.
template <std::size_t N>
int vineyard_successes(const char* name, const fx::Pair& p, const Offset (&guesses)[N],
                       const NdtConfig& config) {
  int successes = 0;
  double slowest_ms = 0.0;
  for (const auto& [dir, trans_m, axis, rot_deg] : guesses) {
    const Timed t = timed_align(p.source, p.target,
                                fx::perturbed(p.T_target_source, dir, trans_m, axis, rot_deg), config);
    char what[96];
    std::snprintf(what, sizeof what, "%s, %.1f m %+.0f deg off", name, trans_m, rot_deg);
    const fx::PoseError e = report(what, t, p.T_target_source);
    if (t.r.converged && e.rot_deg < 1.0 && e.trans_m < 0.1) ++successes;
    slowest_ms = std::max(slowest_ms, t.ms);
  }
  std::printf("[ndt] %s: %d / %zu within 1 deg / 0.1 m, slowest %.1f ms\n", name, successes, N, slowest_ms);
  return successes;
}

}  // namespace

// The sensor turned 5 deg in place: coarse cubes pull guesses metres and 15 deg off back in.
TEST(Ndt, VineyardCoarseToFineFromPoorGuesses) {
  const fx::Pair p =
      fx::vineyard_pair(fx::alley_pose(10, 60.0, 0.0), fx::alley_pose(10, 60.0, 5.0 * M_PI / 180.0), kLeaf);
  EXPECT_GE(vineyard_successes("vine 5 deg apart, 4-2-1 m", p, kPoorGuesses, coarse_to_fine()), 7);
}

// The sensor moved 1.5 m along the alley. Along the rows a vineyard repeats every vine (1.2 m) and
// is uniform at the scale of coarse cubes, whose optimum there follows the sampling pattern of the
// scans (both sensors' occlusions and ring footprints), not the scene: from the exact pose the 4 m
// and 2 m stages drift about 1 m back towards the source sensor, and the 1 m stage then settles on
// the next vine. So this pair is aligned at the fine resolution from guesses within half a vine
// along the alley; the coarse-to-fine drift is measured and printed, not asserted.
TEST(Ndt, VineyardAlongTheAlley) {
  const fx::Pair p = fx::vineyard_pair(fx::alley_pose(10, 60.0, 0.0), fx::alley_pose(10, 61.5, 0.0), kLeaf);
  EXPECT_GE(vineyard_successes("vine 1.5 m apart, 1 m", p, kFairGuesses, NdtConfig{}), 7);
  NdtConfig coarse;
  coarse.resolution_m = 4.0;
  const Timed t = timed_align(p.source, p.target, p.T_target_source, coarse);
  report("vine 1.5 m apart, 4 m from truth", t, p.T_target_source);
  report("vine 1.5 m apart, 4-2-1 m from truth",
         timed_align(p.source, p.target, p.T_target_source, coarse_to_fine()), p.T_target_source);
}

TEST(Ndt, ThreadsDoNotChangeTheResult) {
  const fx::Pair& p = real();
  NdtConfig serial = coarse_to_fine();
  serial.threads = 1;
  NdtConfig parallel = serial;
  parallel.threads = 0;
  const Eigen::Isometry3d guess =
      fx::perturbed(p.T_target_source, Eigen::Vector3d(0, 1, 0), 0.8, Eigen::Vector3d(0, 0, 1), 6.0);
  const Timed a = timed_align(p.source, p.target, guess, serial);
  const Timed b = timed_align(p.source, p.target, guess, parallel);
  report("real pair, threads = 1", a, p.T_target_source);
  report("real pair, threads = 0", b, p.T_target_source);
  EXPECT_TRUE(a.r.converged) << a.r.message;
  EXPECT_EQ(a.r.T_target_source.matrix(), b.r.T_target_source.matrix());
  EXPECT_EQ(a.r.ndt_iterations, b.r.ndt_iterations);
  EXPECT_EQ(a.r.ndt_score, b.r.ndt_score);
  EXPECT_EQ(a.r.fitness, b.r.fitness);
  EXPECT_EQ(a.r.inlier_ratio, b.r.inlier_ratio);
}

TEST(Ndt, PreparedGridsGiveTheSameResult) {
  const fx::Pair& p = real();
  const NdtConfig config = coarse_to_fine();
  const NdtGrid g4(p.target, 4.0, config.min_points_per_cell, config.min_eigen_ratio);
  const NdtGrid g2(p.target, 2.0, config.min_points_per_cell, config.min_eigen_ratio);
  const NdtGrid g1(p.target, 1.0, config.min_points_per_cell, config.min_eigen_ratio);
  const RegistrationResult direct = ndt_align(p.source, p.target, Eigen::Isometry3d::Identity(), config);
  const RegistrationResult prepared =
      ndt_align(p.source, {&g4, &g2, &g1}, p.target, Eigen::Isometry3d::Identity(), config);
  EXPECT_TRUE(direct.converged) << direct.message;
  EXPECT_EQ(direct.T_target_source.matrix(), prepared.T_target_source.matrix());
  EXPECT_EQ(direct.ndt_iterations, prepared.ndt_iterations);
  // The same grid serves from another guess (a loop candidate tried from several).
  const RegistrationResult again =
      ndt_align(p.source, {&g4, &g2, &g1}, p.target, direct.T_target_source, config);
  EXPECT_TRUE(again.converged) << again.message;
  EXPECT_LT(fx::pose_error(again.T_target_source, direct.T_target_source).trans_m, 0.01);
}

TEST(Ndt, NonFinitePointsAreSkipped) {
  const fx::Pair& p = real();
  std::vector<Eigen::Vector3f> source = p.source, target = p.target;
  for (std::size_t i = 0; i < source.size(); i += 97)
    source.insert(source.begin() + static_cast<long>(i), {kNaNf, 0, 0});
  for (std::size_t i = 0; i < target.size(); i += 89)
    target.insert(target.begin() + static_cast<long>(i), {0, std::numeric_limits<float>::infinity(), 0});
  const RegistrationResult clean = ndt_align(p.source, p.target, Eigen::Isometry3d::Identity());
  const RegistrationResult dirty = ndt_align(source, target, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(dirty.converged) << dirty.message;
  EXPECT_EQ(clean.T_target_source.matrix(), dirty.T_target_source.matrix());
  EXPECT_EQ(clean.ndt_score, dirty.ndt_score);
  EXPECT_EQ(clean.fitness, dirty.fitness);
}

TEST(Ndt, DegenerateInputsFailCleanly) {
  const std::vector<Eigen::Vector3f> good = box_corner(2000);
  std::vector<Eigen::Vector3f> plane, line, nan_cloud(500, Eigen::Vector3f(kNaNf, kNaNf, kNaNf)), sparse;
  for (int i = 0; i < 2000; ++i) {
    const float u = static_cast<float>(i % 50) * 0.2f, v = static_cast<float>(i / 50) * 0.2f;
    plane.emplace_back(u, v, 0.3f * u - 0.1f * v + 0.001f * static_cast<float>(i % 3));  // a tilted plane
    line.emplace_back(u, 0.5f * u, 0.0f);
  }
  for (int i = 0; i < 40; ++i)  // 3 m apart: no cube of 1 m (or 4 m) holds 5 of them
    sparse.emplace_back(static_cast<float>(i % 4) * 3.0f, static_cast<float>(i / 4) * 3.0f,
                        static_cast<float>(i % 3) * 3.0f);
  const std::vector<Eigen::Vector3f> empty, one{Eigen::Vector3f(1, 2, 3)};
  Eigen::Isometry3d nan_guess = Eigen::Isometry3d::Identity();
  nan_guess.translation().x() = kNaN;

  struct Case {
    const char* name;
    const std::vector<Eigen::Vector3f>& source;
    const std::vector<Eigen::Vector3f>& target;
    Eigen::Isometry3d guess;
  };
  const Case cases[] = {
      {"empty source", empty, good, Eigen::Isometry3d::Identity()},
      {"empty target", good, empty, Eigen::Isometry3d::Identity()},
      {"one point", one, one, Eigen::Isometry3d::Identity()},
      {"all NaN", nan_cloud, good, Eigen::Isometry3d::Identity()},
      {"plane", plane, plane, Eigen::Isometry3d::Identity()},
      {"plane source", plane, good, Eigen::Isometry3d::Identity()},
      {"line", line, line, Eigen::Isometry3d::Identity()},
      {"too few cubes", good, sparse, Eigen::Isometry3d::Identity()},
      {"NaN guess", good, good, nan_guess},
      {"far guess", good, good,
       fx::perturbed(Eigen::Isometry3d::Identity(), {1, 0, 0}, 500.0, {0, 0, 1}, 0.0)},
  };
  for (const Case& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    RegistrationResult r;
    EXPECT_NO_THROW(r = ndt_align(c.source, c.target, c.guess, coarse_to_fine())) << c.name;
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[ndt] degenerate %-14s converged %d  %.2f ms  \"%s\"\n", c.name, r.converged, ms,
                r.message.c_str());
    EXPECT_FALSE(r.converged) << c.name;
    EXPECT_NE(r.message.find("ndt: "), std::string::npos) << c.name;
    EXPECT_LT(ms, 2000.0) << c.name;
  }
  // The well-posed version of the same small scene does converge: the failures above are the inputs'.
  const RegistrationResult ok = ndt_align(good, good, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(ok.converged) << ok.message;
}

// Each usable cube's mean and inverse covariance against a direct computation over its points.
TEST(NdtGrid, CellsMatchBruteForce) {
  const fx::Pair& p = real();
  const double res = 2.0;  // 1 / res is exact, so floor(p / res) here is the grid's floor(p * (1 / res))
  const NdtGrid grid(p.target, res, 5, 0.01);
  std::map<std::tuple<int, int, int>, std::vector<Eigen::Vector3d>> cubes;
  for (const Eigen::Vector3f& q : p.target) {
    const Eigen::Vector3d d = q.cast<double>();
    cubes[{static_cast<int>(std::floor(d.x() / res)), static_cast<int>(std::floor(d.y() / res)),
           static_cast<int>(std::floor(d.z() / res))}]
        .push_back(d);
  }
  std::size_t usable = 0, checked = 0;
  for (const auto& [key, pts] : cubes) {
    if (pts.size() < 5) continue;
    ++usable;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& q : pts) mean += q;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& q : pts) cov += (q - mean) * (q - mean).transpose();
    cov /= static_cast<double>(pts.size() - 1);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const Eigen::Vector3d lambda = es.eigenvalues().cwiseMax(0.01 * es.eigenvalues()(2));
    const Eigen::Matrix3d inv =
        es.eigenvectors() * lambda.cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    Eigen::Vector3d m;
    Eigen::Matrix3d ic;
    ASSERT_TRUE(grid.cell_at(pts.front(), m, ic));
    EXPECT_LT((m - mean).norm(), 1e-9);
    EXPECT_LT((ic - inv).norm(), 1e-6 * inv.norm());
    ++checked;
  }
  EXPECT_EQ(grid.cells(), usable);
  EXPECT_GT(checked, 50u);
  Eigen::Vector3d m;
  Eigen::Matrix3d ic;
  EXPECT_FALSE(grid.cell_at(Eigen::Vector3d(1e6, 0, 0), m, ic));
  EXPECT_FALSE(grid.cell_at(Eigen::Vector3d(kNaN, 0, 0), m, ic));
}

TEST(NdtGrid, SevenNeighboursAreTheFaceNeighbours) {
  const fx::Pair& p = real();
  const NdtGrid grid(p.target, 1.0, 5, 0.01);
  const NdtCell* cells[7];
  std::size_t points_with_all_seven = 0;
  for (std::size_t i = 0; i < p.target.size(); i += 13) {
    const Eigen::Vector3d q = p.target[i].cast<double>();
    const std::size_t n = grid.neighbour_cells(q, NdtNeighbours::Seven, cells);
    std::size_t expected = 0;
    Eigen::Vector3d m;
    Eigen::Matrix3d ic;
    const Eigen::Vector3d offsets[] = {{0, 0, 0}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0},
                                       {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    for (const Eigen::Vector3d& o : offsets) expected += grid.cell_at(q + o, m, ic) ? 1 : 0;
    EXPECT_EQ(n, expected);
    EXPECT_EQ(grid.neighbour_cells(q, NdtNeighbours::One, cells), grid.cell_at(q, m, ic) ? 1u : 0u);
    if (n == 7) ++points_with_all_seven;
  }
  EXPECT_GT(points_with_all_seven, 0u);
}

TEST(Ndt, ValidateRejectsBadConfigs) {
  EXPECT_NO_THROW(NdtConfig{}.validate());
  EXPECT_NO_THROW(coarse_to_fine().validate());
  const auto rejects = [](void (*edit)(NdtConfig&), const std::string& field) {
    NdtConfig c;
    edit(c);
    try {
      c.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("ndt." + field + ": ", 0), 0u) << e.what();
    }
  };
  rejects([](NdtConfig& c) { c.resolution_m = 0.0; }, "resolution_m");
  rejects([](NdtConfig& c) { c.resolution_m = kNaN; }, "resolution_m");
  rejects([](NdtConfig& c) { c.coarse_resolutions_m = {2.0, 4.0}; }, "coarse_resolutions_m");
  rejects([](NdtConfig& c) { c.coarse_resolutions_m = {0.5}; }, "coarse_resolutions_m");
  rejects([](NdtConfig& c) { c.min_points_per_cell = 2; }, "min_points_per_cell");
  rejects([](NdtConfig& c) { c.outlier_ratio = 1.0; }, "outlier_ratio");
  rejects([](NdtConfig& c) { c.outlier_ratio = 0.0; }, "outlier_ratio");
  rejects([](NdtConfig& c) { c.min_eigen_ratio = 0.0; }, "min_eigen_ratio");
  rejects([](NdtConfig& c) { c.max_iterations = 0; }, "max_iterations");
  rejects([](NdtConfig& c) { c.step_epsilon = -1.0; }, "step_epsilon");
  rejects([](NdtConfig& c) { c.max_step = std::numeric_limits<double>::infinity(); }, "max_step");
  rejects([](NdtConfig& c) { c.max_correspondence_distance_m = 0.0; }, "max_correspondence_distance_m");
  rejects([](NdtConfig& c) { c.threads = -1; }, "threads");

  NdtConfig bad;
  bad.resolution_m = -1.0;
  EXPECT_THROW(ndt_align(box_corner(10), box_corner(10), Eigen::Isometry3d::Identity(), bad),
               std::invalid_argument);
  EXPECT_THROW(NdtGrid(box_corner(10), 1.0, 2, 0.01), std::invalid_argument);
  EXPECT_THROW(ndt_align(box_corner(10), {}, box_corner(10), Eigen::Isometry3d::Identity(), NdtConfig{}),
               std::invalid_argument);
}
