// The reference transforms of the test pairs are right: with them, the source lands on the target.
#include <gtest/gtest.h>

#include "arbor/core/kdtree.hpp"
#include "registration_fixtures.hpp"

namespace fx = arbor::registration::fixtures;

namespace {

// Median distance from the transformed source points to their nearest target point.
double median_nn_distance(const fx::Pair& p, const Eigen::Isometry3d& T) {
  const arbor::KdTree3f tree(p.target);
  std::vector<double> d;
  const Eigen::Isometry3f Tf = T.cast<float>();
  for (std::size_t i = 0; i < p.source.size(); i += 7)
    d.push_back(std::sqrt(tree.knn(Tf * p.source[i], 1)[0].dist_sq));
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

}  // namespace

TEST(RegistrationFixtures, ReferenceTransformsAlignTheirPairs) {
  const fx::Pair real = fx::real_pair(0.1);
  EXPECT_GT(real.source.size(), 10000u);
  EXPECT_LT(median_nn_distance(real, real.T_target_source), 0.1);
  EXPECT_GT(median_nn_distance(real, Eigen::Isometry3d::Identity()),
            median_nn_distance(real, real.T_target_source));

  const fx::Pair kitti = fx::kitti_pair("05", 0, 3, 0.1);
  EXPECT_LT(median_nn_distance(kitti, kitti.T_target_source), 0.1);

  const fx::Pair vine = fx::vineyard_pair(fx::alley_pose(10, 60.0, 0.0), fx::alley_pose(10, 61.5, 0.1), 0.1);
  EXPECT_GT(vine.source.size(), 5000u);
  EXPECT_LT(median_nn_distance(vine, vine.T_target_source), 0.1);
  EXPECT_NEAR(vine.T_target_source.translation().norm(), 1.5, 1e-3);  // terrain height changes a little
}
