// Scan Context: the descriptor, its rotation invariance, the two-stage search against brute force.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "arbor/loop/scan_context.hpp"
#include "arbor/loop/scan_context_database.hpp"

namespace al = arbor::loop;

namespace {

constexpr double kPi = 3.141592653589793;

// A scene around the sensor with structure at every azimuth: poles, walls and ground.
std::vector<Eigen::Vector3f> scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Eigen::Vector3f> pts;
  for (int pole = 0; pole < 40; ++pole) {
    const float r = 3.0f + 30.0f * u(rng), a = 6.2831853f * u(rng), h = 0.5f + 4.0f * u(rng);
    for (int k = 0; k < 20; ++k) pts.emplace_back(r * std::cos(a), r * std::sin(a), -1.0f + h * k / 19.0f);
  }
  for (int g = 0; g < 2000; ++g) {
    const float r = 1.0f + 38.0f * u(rng), a = 6.2831853f * u(rng);
    pts.emplace_back(r * std::cos(a), r * std::sin(a), -1.0f + 0.05f * u(rng));
  }
  return pts;
}

std::vector<Eigen::Vector3f> rotated(const std::vector<Eigen::Vector3f>& pts, double yaw) {
  const Eigen::Matrix3f R =
      Eigen::AngleAxisf(static_cast<float>(yaw), Eigen::Vector3f::UnitZ()).toRotationMatrix();
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : pts) out.push_back(R * p);
  return out;
}

}  // namespace

TEST(ScanContext, DescriptorHoldsTheMaxHeightPerBinOffsetBySensorHeight) {
  al::ScanContextConfig c;
  c.max_range_m = 20.0;
  c.rings = 4;
  c.sectors = 4;
  c.sensor_height_m = 1.0;
  // Ring 1 (5-10 m), sector 0 (azimuth 0-90 deg): two points, max height 0.5 -> 1.5.
  const std::vector<Eigen::Vector3f> pts{{6.0f, 1.0f, 0.2f},
                                         {6.5f, 1.0f, 0.5f},
                                         {-6.0f, -1.0f, -3.0f},  // below the ground: clamps at 0
                                         {30.0f, 0.0f, 1.0f},    // beyond max range
                                         {std::nanf(""), 0.0f, 0.0f}};
  const al::ScanContext sc = al::make_scan_context(pts, c);
  EXPECT_FLOAT_EQ(sc.descriptor(1, 0), 1.5f);
  EXPECT_FLOAT_EQ(sc.descriptor.sum(), 1.5f);
  EXPECT_FLOAT_EQ(sc.ring_key[1], 1.5f / 4.0f);
  EXPECT_FLOAT_EQ(sc.sector_key[0], 1.5f / 4.0f);
  c.rings = 0;
  EXPECT_THROW(al::make_scan_context(pts, c), std::invalid_argument);
}

TEST(ScanContext, AYawRotatedCopyHasTheSameRingKeyAndIsFoundAtTheRightShift) {
  const al::ScanContextConfig c;
  const auto pts = scene(1);
  const al::ScanContext a = al::make_scan_context(pts, c);
  for (int k : {0, 7, 30, 45, 59}) {
    const double yaw = k * 2.0 * kPi / c.sectors;
    // Rotating the sensor by +yaw rotates the points by -yaw in its frame.
    const al::ScanContext q = al::make_scan_context(rotated(pts, -yaw + 1e-4), c);
    EXPECT_LT((q.ring_key - a.ring_key).norm(), 1e-5f * a.ring_key.norm()) << k;
    const al::ScanContextMatch m = al::match_scan_contexts(q, a, 0.1);
    EXPECT_LT(m.distance, 1e-4) << k;
    EXPECT_EQ(m.shift, k) << k;
    EXPECT_NEAR(std::remainder(m.yaw_rad - yaw, 2.0 * kPi), 0.0, 1e-9) << k;
  }
  // Another place is far in descriptor distance.
  const al::ScanContext other = al::make_scan_context(scene(2), c);
  EXPECT_GT(al::match_scan_contexts(other, a, 0.5).distance, 0.2);
}

TEST(ScanContext, KdTreeCandidatesEqualABruteForceSearch) {
  al::ScanContextSearchConfig c;
  c.exclude_recent = 5;
  c.exclude_recent_s = 0.0;
  c.rebuild_every = 7;  // many rebuilds and a tail searched one by one
  al::ScanContextDatabase db(c);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 120; ++i) {
    al::ScanContext sc;
    sc.descriptor = Eigen::MatrixXf::NullaryExpr(20, 60, [&] { return 3.0f * u(rng); });
    sc.ring_key = sc.descriptor.rowwise().mean();
    sc.sector_key = sc.descriptor.colwise().mean().transpose();
    db.add(std::move(sc), 0.1 * i);
  }
  for (std::size_t id = 0; id < db.size(); ++id)
    EXPECT_EQ(db.ring_key_candidates(id), db.ring_key_candidates_brute_force(id)) << id;
  EXPECT_TRUE(db.ring_key_candidates(3).empty());  // nothing old enough yet
  EXPECT_FALSE(db.best_match(3).has_value());
  EXPECT_EQ(db.ring_key_candidates(6).size(), 1u);  // only id 0
}

TEST(ScanContext, SearchFindsTheRevisitAndExcludesRecentKeyframes) {
  al::ScanContextSearchConfig c;
  c.exclude_recent = 3;
  c.exclude_recent_s = 5.0;
  al::ScanContextDatabase db(c);
  for (unsigned s = 0; s < 20; ++s) db.add(scene(100 + s), s * 1.0);
  // Back at place 4, turned around.
  const std::size_t q = db.add(rotated(scene(104), kPi), 20.0);
  const auto m = db.best_match(q);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->match, 4u);
  EXPECT_LT(m->distance, c.threshold);
  EXPECT_NEAR(std::abs(m->yaw_rad), kPi, 0.06);
  // Stamps are checked.
  EXPECT_THROW(db.add(scene(1), 1.0), std::invalid_argument);
}

namespace {

al::ScanContext random_context(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.0f, 3.0f);
  al::ScanContext sc;
  sc.descriptor = Eigen::MatrixXf::NullaryExpr(20, 60, [&] { return u(rng); });
  sc.ring_key = sc.descriptor.rowwise().mean();
  sc.sector_key = sc.descriptor.colwise().mean().transpose();
  return sc;
}

// Keyframes 0..29 of unrelated places, with place 0 seen again as keyframe `again` when given;
// then a query at place 0.
std::optional<al::LoopCandidate> query_place_zero(int again, double uniqueness_ratio) {
  al::ScanContextSearchConfig c;
  c.exclude_recent = 0;
  c.exclude_recent_s = 0.5;
  c.uniqueness_ratio = uniqueness_ratio;
  c.tree_candidates = 40;
  al::ScanContextDatabase db(c);
  std::mt19937 rng(5);
  const al::ScanContext place = random_context(rng);
  for (int i = 0; i < 30; ++i) db.add(i == 0 || i == again ? place : random_context(rng), i);
  return db.best_match(db.add(place, 30.0));
}

}  // namespace

TEST(ScanContext, AMatchThatAnotherPlaceMatchesAsWellIsNotUnique) {
  const auto alone = query_place_zero(-1, 0.85);
  ASSERT_TRUE(alone.has_value());
  EXPECT_EQ(alone->match, 0u);
  EXPECT_LT(alone->distance, 1e-6);
  EXPECT_GT(alone->runner_up_distance, 0.1);  // unrelated places
  EXPECT_TRUE(alone->unique);

  // The same view at keyframe 20, 20 keyframes from 0 (>= uniqueness_gap): another place that
  // matches as well, as every row of a vineyard does.
  const auto twice = query_place_zero(20, 0.85);
  ASSERT_TRUE(twice.has_value());
  EXPECT_LT(twice->distance, 1e-6);
  EXPECT_LT(twice->runner_up_distance, 1e-6);
  EXPECT_FALSE(twice->unique);
  EXPECT_TRUE(query_place_zero(20, 1.0)->unique);  // the test turned off

  // Within uniqueness_gap of the best it is the same stretch of the route, not another place.
  EXPECT_TRUE(query_place_zero(5, 0.85)->unique);
}
