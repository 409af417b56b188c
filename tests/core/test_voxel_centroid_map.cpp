// VoxelCentroidMap against voxel_centroids() of the union of what it holds.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

#include "arbor/core/voxel_centroid_map.hpp"
#include "arbor/core/voxel_grid.hpp"

namespace {

std::vector<Eigen::Vector3f> random_points(std::mt19937& rng, std::size_t n, float offset_x) {
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0; i < n; ++i) pts.emplace_back(u(rng) + offset_x, u(rng), 0.3f * u(rng));
  return pts;
}

std::vector<Eigen::Vector3f> sorted(std::vector<Eigen::Vector3f> v) {
  std::sort(v.begin(), v.end(), [](const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  return v;
}

void expect_same_centroids(const arbor::VoxelCentroidMap& map, const std::vector<Eigen::Vector3f>& all) {
  const auto expected = sorted(arbor::voxel_centroids(all, map.leaf_m()));
  const auto got = sorted(map.centroids());
  ASSERT_EQ(got.size(), expected.size());
  ASSERT_EQ(map.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_LT((got[i] - expected[i]).norm(), 1e-5f) << i;
}

}  // namespace

TEST(VoxelCentroidMap, SlidingWindowEqualsRevoxelisingTheWindow) {
  std::mt19937 rng(7);
  arbor::VoxelCentroidMap map(0.4);
  std::vector<std::vector<Eigen::Vector3f>> window;
  for (int k = 0; k < 30; ++k) {
    window.push_back(random_points(rng, 500, 0.5f * static_cast<float>(k)));
    map.add(window.back());
    if (window.size() > 8) {
      map.remove(window.front());
      window.erase(window.begin());
    }
    std::vector<Eigen::Vector3f> all;
    for (const auto& w : window) all.insert(all.end(), w.begin(), w.end());
    expect_same_centroids(map, all);
  }
}

TEST(VoxelCentroidMap, RemovingEverythingEmptiesItAndBadInputThrowsBeforeChangingIt) {
  std::mt19937 rng(3);
  arbor::VoxelCentroidMap map(0.2);
  const auto a = random_points(rng, 200, 0.0f);
  map.add(a);
  const std::size_t occupied = map.size();
  EXPECT_GT(occupied, 50u);
  EXPECT_THROW(map.add({Eigen::Vector3f(0.0f, std::nanf(""), 0.0f)}), std::invalid_argument);
  EXPECT_THROW(map.remove({Eigen::Vector3f(100.0f, 100.0f, 100.0f)}), std::invalid_argument);
  EXPECT_EQ(map.size(), occupied);
  expect_same_centroids(map, a);
  map.remove(a);
  EXPECT_EQ(map.size(), 0u);
  EXPECT_TRUE(map.centroids().empty());
  EXPECT_THROW(arbor::VoxelCentroidMap(0.0), std::invalid_argument);
}
