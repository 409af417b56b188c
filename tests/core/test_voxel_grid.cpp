#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "arbor/core/voxel_grid.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

using Points = std::vector<Eigen::Vector3f>;

Points random_points(std::size_t n, float half_extent, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-half_extent, half_extent);
  Points pts;
  if (n == 0) return pts;
  for (std::size_t i = 0; i < n; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  // Exact duplicates and points on voxel faces, where floor-vs-truncate and ties show.
  for (std::size_t i = 0; i < n / 10; ++i) pts.push_back(pts[i * 7 % n]);
  pts.emplace_back(0.0f, 0.0f, 0.0f);
  pts.emplace_back(-0.5f, 0.5f, -1.0f);
  pts.emplace_back(0.5f, -0.5f, 1.0f);
  return pts;
}

// The brute-force reference: voxels found by a linear search over the voxels seen so far (with the
// documented index floor(p * (1 / leaf))).
struct Reference {
  std::vector<VoxelIndex> voxels;
  std::vector<std::uint32_t> voxel_of_point;
  std::vector<Eigen::Vector3d> centroid;
  std::vector<std::size_t> representative;
};

Reference brute_force(const Points& pts, double leaf) {
  Reference r;
  const double inv = 1.0 / leaf;
  for (const Eigen::Vector3f& p : pts) {
    const VoxelIndex v{static_cast<std::int32_t>(std::floor(p.x() * inv)),
                       static_cast<std::int32_t>(std::floor(p.y() * inv)),
                       static_cast<std::int32_t>(std::floor(p.z() * inv))};
    std::size_t k = 0;
    while (k < r.voxels.size() && r.voxels[k] != v) ++k;
    if (k == r.voxels.size()) r.voxels.push_back(v);
    r.voxel_of_point.push_back(static_cast<std::uint32_t>(k));
  }
  for (std::size_t k = 0; k < r.voxels.size(); ++k) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (r.voxel_of_point[i] == k) {
        sum += pts[i].cast<double>();
        ++n;
      }
    }
    const Eigen::Vector3d c = sum / n;
    r.centroid.push_back(c);
    std::size_t best = pts.size();
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (r.voxel_of_point[i] != k) continue;
      if (best == pts.size() || (pts[i].cast<double>() - c).norm() < (pts[best].cast<double>() - c).norm()) {
        best = i;
      }
    }
    r.representative.push_back(best);
  }
  return r;
}

TEST(VoxelGrid, IndexFloorsTowardsMinusInfinity) {
  const double leaf = 0.25;  // exact in binary, so the faces below are exact too
  EXPECT_EQ(voxel_index({0.0f, 0.1f, 0.2499f}, leaf), (VoxelIndex{0, 0, 0}));
  EXPECT_EQ(voxel_index({0.25f, 0.5f, 0.74f}, leaf), (VoxelIndex{1, 2, 2}));
  EXPECT_EQ(voxel_index({-0.01f, -0.25f, -0.26f}, leaf), (VoxelIndex{-1, -1, -2}));
  EXPECT_EQ(voxel_index({-1000.0f, 1000.0f, -0.0f}, leaf), (VoxelIndex{-4000, 4000, 0}));
}

TEST(VoxelGrid, AssignmentMatchesBruteForce) {
  for (const double leaf : {0.5, 0.2, 1.7}) {
    const Points pts = random_points(1500, 3.0f, 11);
    const Reference ref = brute_force(pts, leaf);
    const VoxelAssignment a = assign_voxels(pts, leaf);
    EXPECT_EQ(a.num_voxels, ref.voxels.size()) << leaf;
    EXPECT_EQ(a.voxel_of_point, ref.voxel_of_point) << leaf;
    EXPECT_LT(a.num_voxels, pts.size());  // the test really merges points
  }
}

TEST(VoxelGrid, CentroidsMatchBruteForce) {
  const Points pts = random_points(1500, 2.0f, 5);
  const Reference ref = brute_force(pts, 0.5);
  const Points c = voxel_centroids(pts, 0.5);
  ASSERT_EQ(c.size(), ref.centroid.size());
  for (std::size_t k = 0; k < c.size(); ++k) {
    EXPECT_LT((c[k].cast<double>() - ref.centroid[k]).norm(), 1e-6) << k;
  }
}

TEST(VoxelGrid, RepresentativesMatchBruteForce) {
  const Points pts = random_points(1500, 2.0f, 9);
  const Reference ref = brute_force(pts, 0.5);
  const std::vector<std::size_t> rep = voxel_representatives(pts, 0.5);
  EXPECT_EQ(rep, ref.representative);
  for (std::size_t k = 0; k < rep.size(); ++k) EXPECT_EQ(voxel_index(pts[rep[k]], 0.5), ref.voxels[k]);
}

TEST(VoxelGrid, TiesGoToTheLowestIndex) {
  // Two points symmetric about their centroid: equally near, the first one wins.
  const Points pts = {{0.1f, 0.1f, 0.1f}, {0.3f, 0.3f, 0.3f}, {1.2f, 1.2f, 1.2f}};
  EXPECT_EQ(voxel_representatives(pts, 1.0), (std::vector<std::size_t>{0, 2}));
  // All three in one voxel: the centroid is nearest the middle point.
  EXPECT_EQ(voxel_representatives(pts, 2.0), (std::vector<std::size_t>{1}));
}

TEST(VoxelGrid, ResultDoesNotDependOnInputOrderBeyondNumbering) {
  Points pts = random_points(800, 2.0f, 3);
  Points a = voxel_centroids(pts, 0.4);
  std::reverse(pts.begin(), pts.end());
  Points b = voxel_centroids(pts, 0.4);
  const auto less = [](const Eigen::Vector3f& l, const Eigen::Vector3f& r) {
    return std::tie(l.x(), l.y(), l.z()) < std::tie(r.x(), r.y(), r.z());
  };
  ASSERT_EQ(a.size(), b.size());
  std::sort(a.begin(), a.end(), less);
  std::sort(b.begin(), b.end(), less);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_LT((a[k] - b[k]).norm(), 1e-5f);
}

TEST(VoxelGrid, DownsampleKeepsChannelsOfRepresentatives) {
  PointCloud cloud;
  cloud.stamp_s = 12.5;
  for (int i = 0; i < 40; ++i) {
    cloud.points.emplace_back(0.05f * static_cast<float>(i), 0.0f, 0.0f);
    cloud.intensity.push_back(static_cast<float>(i));
    cloud.ring.push_back(static_cast<std::uint16_t>(i % 3));
    cloud.time_s.push_back(0.001f * static_cast<float>(i));
  }
  const PointCloud out = voxel_downsample(cloud, 0.5);
  const std::vector<std::size_t> rep = voxel_representatives(cloud.points, 0.5);
  ASSERT_EQ(out.size(), rep.size());
  EXPECT_EQ(out.size(), 4u);  // x spans [0, 1.95]
  EXPECT_TRUE(out.channels_consistent());
  EXPECT_EQ(out.stamp_s, 12.5);
  EXPECT_EQ(out.width, out.size());
  for (std::size_t k = 0; k < rep.size(); ++k) {
    EXPECT_EQ(out.points[k], cloud.points[rep[k]]);
    EXPECT_EQ(out.intensity[k], cloud.intensity[rep[k]]);
    EXPECT_EQ(out.ring[k], cloud.ring[rep[k]]);
    EXPECT_EQ(out.time_s[k], cloud.time_s[rep[k]]);
  }
}

TEST(VoxelGrid, ReusedGridMatchesFreshOnes) {
  // Clouds of very different sizes through one grid: the table is cleared, grown and reused.
  VoxelGrid grid(0.3);
  for (const std::size_t n : {2000u, 10u, 0u, 5000u, 300u}) {
    const Points pts = random_points(n, 2.0f + static_cast<float>(n % 7), static_cast<unsigned>(n + 1));
    const Reference ref = brute_force(pts, 0.3);
    EXPECT_EQ(grid.assign(pts).voxel_of_point, ref.voxel_of_point) << n;
    EXPECT_EQ(grid.representatives(pts), ref.representative) << n;
    const Points& c = grid.centroids(pts);
    ASSERT_EQ(c.size(), ref.centroid.size());
    for (std::size_t k = 0; k < c.size(); ++k)
      EXPECT_LT((c[k].cast<double>() - ref.centroid[k]).norm(), 1e-6);
  }
  EXPECT_CONTAINS(test::invalid_argument_of([] { VoxelGrid bad(-1.0); }), "leaf_m");
}

TEST(VoxelGrid, EmptyInputGivesEmptyOutput) {
  EXPECT_TRUE(voxel_centroids({}, 0.2).empty());
  EXPECT_TRUE(voxel_representatives({}, 0.2).empty());
  EXPECT_TRUE(voxel_downsample(PointCloud{}, 0.2).empty());
}

TEST(VoxelGrid, RejectsBadInput) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (const double leaf : {0.0, -0.1, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_CONTAINS(test::invalid_argument_of([&] { voxel_centroids({{0, 0, 0}}, leaf); }), "leaf_m");
  }
  const Points bad_nan = {{0, 0, 0}, {1, nan, 0}};
  EXPECT_CONTAINS(test::invalid_argument_of([&] { assign_voxels(bad_nan, 0.2); }), "point 1");
  const Points bad_inf = {{inf, 0, 0}};
  EXPECT_CONTAINS(test::invalid_argument_of([&] { voxel_representatives(bad_inf, 0.2); }), "point 0");
  const Points far = {{0, 0, 0}, {0, 0, 0}, {0, 0, 1e12f}};
  EXPECT_CONTAINS(test::invalid_argument_of([&] { assign_voxels(far, 1e-3); }), "too far");
  PointCloud ragged;
  ragged.points = {{0, 0, 0}, {1, 1, 1}};
  ragged.intensity = {1.0f};
  EXPECT_CONTAINS(test::invalid_argument_of([&] { voxel_downsample(ragged, 0.2); }), "channels");
}

}  // namespace
TEST(EvenlySpaced, KeepsAtMostTheBoundSpreadThroughTheOrder) {
  EXPECT_EQ(evenly_spaced(4, 0), (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_EQ(evenly_spaced(3, 5), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(evenly_spaced(10, 4), (std::vector<std::size_t>{0, 2, 5, 7}));
  EXPECT_TRUE(evenly_spaced(0, 3).empty());
}

}  // namespace arbor
