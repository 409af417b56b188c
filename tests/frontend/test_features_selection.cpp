// Feature selection on synthetic segmented scans (features_fixtures.hpp): sharp points at corners,
// flat points on the ground, the per-sub-region quotas, neighbour suppression and the less-flat
// points one per voxel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <tuple>
#include <vector>

#include "arbor/core/voxel_grid.hpp"
#include "arbor/frontend/features.hpp"
#include "features_fixtures.hpp"

namespace arbor::frontend {
namespace {

using namespace features_fixtures;

bool near_any(int col, const std::vector<int>& cols, int tolerance) {
  return std::any_of(cols.begin(), cols.end(), [&](int c) { return std::abs(col - c) <= tolerance; });
}

int column_at_azimuth(double az_rad, int cols) {
  return static_cast<int>(std::floor((az_rad + kPi) / (2.0 * kPi) * cols));
}

TEST(Features, BoxCornersGiveSharpPointsAtTheCornerColumns) {
  Scene scene;
  scene.boxes.push_back({{5.0, 3.0, -1.7}, {9.0, 7.0, 3.0}});
  Lidar lidar;
  lidar.elevation_deg = degrees(-10.0, 10.0, 1.25);
  const SegmentedScan scan = render(scene, lidar);
  const FeatureExtraction fx = extract_features_classified(scan, FeatureConfig{});
  const int corner = column_at_azimuth(std::atan2(3.0, 5.0), lidar.cols);
  // The two silhouette edges are vertical edges of the box too (seen against the ground).
  const std::vector<int> edges = {corner, column_at_azimuth(std::atan2(3.0, 9.0), lidar.cols),
                                  column_at_azimuth(std::atan2(7.0, 5.0), lidar.cols)};
  ASSERT_FALSE(fx.features.sharp.empty());
  for (const FeaturePoint& f : fx.features.less_sharp) {
    EXPECT_TRUE(near_any(column_of(f.p, lidar.cols), edges, 1)) << f.p.transpose();
    EXPECT_FALSE(f.ground);
    EXPECT_GT(f.curvature, 0.1f);
  }
  for (int r = 0; r < scan.image.rows; ++r) {
    bool corner_found = false;
    for (int c = corner - 1; c <= corner + 1; ++c) {
      corner_found |= fx.pixel_class[scan.image.index(r, c)] == FeatureClass::Sharp;
    }
    EXPECT_TRUE(corner_found) << "row " << r;
  }
  EXPECT_EQ(fx.features.sharp.size(), count_class(fx, FeatureClass::Sharp));
}

TEST(Features, NoisyBoxCornerIsStillFoundInMostRows) {
  Scene scene;
  scene.ground = false;
  scene.boxes.push_back({{5.0, 3.0, -5.0}, {9.0, 7.0, 5.0}});
  Lidar lidar;
  lidar.elevation_deg = degrees(-10.0, 10.0, 1.0);
  lidar.noise_m = 0.01;
  const SegmentedScan scan = render(scene, lidar);
  const FeatureExtraction fx = extract_features_classified(scan, FeatureConfig{});
  const int corner = column_at_azimuth(std::atan2(3.0, 5.0), lidar.cols);
  int rows_with_corner = 0;
  for (int r = 0; r < scan.image.rows; ++r) {
    for (int c = corner - 2; c <= corner + 2; ++c) {
      if (fx.pixel_class[scan.image.index(r, c)] == FeatureClass::Sharp) {
        ++rows_with_corner;
        break;
      }
    }
  }
  EXPECT_GE(rows_with_corner, scan.image.rows * 9 / 10);
}

TEST(Features, PlanesGiveFlatGroundPointsAndNoEdges) {
  Scene scene;
  scene.ground_slope = 0.03;
  scene.boxes.push_back({{20.0, -20.0, -10.0}, {21.0, 20.0, 10.0}});  // a wall, seen by the upper rows
  Lidar lidar;
  lidar.elevation_deg = degrees(-15.0, -6.0, 1.0);  // ground only: never reach the wall
  const std::vector<double> upper = degrees(1.0, 8.0, 1.0);
  lidar.elevation_deg.insert(lidar.elevation_deg.end(), upper.begin(), upper.end());
  const SegmentedScan scan = render(scene, lidar);
  const FeatureConfig cfg;
  const FeatureSet f = extract_features(scan, cfg);
  EXPECT_TRUE(f.sharp.empty());
  EXPECT_TRUE(f.less_sharp.empty());
  // Every sub-region of the 10 ground rows fills its quota; the wall gives none (not ground).
  EXPECT_EQ(f.flat.size(), 10u * static_cast<std::size_t>(cfg.sub_regions * cfg.max_flat));
  for (const FeaturePoint& p : f.flat) {
    EXPECT_TRUE(p.ground);
    EXPECT_LT(p.curvature, cfg.surf_threshold);
  }
  const auto wall = std::count_if(f.less_flat.begin(), f.less_flat.end(),
                                  [](const FeaturePoint& p) { return !p.ground && p.p.x() > 19.0f; });
  EXPECT_GT(wall, 100);
}

// Per row and sub-region, the classes of its points.
std::vector<std::map<FeatureClass, int>> sub_region_counts(const FeatureExtraction& fx, const RangeImage& im,
                                                           const FeatureConfig& cfg) {
  std::vector<std::map<FeatureClass, int>> out;
  const auto k = static_cast<std::size_t>(cfg.neighbours_per_side);
  const auto parts = static_cast<std::size_t>(cfg.sub_regions);
  for (int r = 0; r < im.rows; ++r) {
    const std::vector<std::size_t> cloud = row_cloud(fx, im, r);
    if (cloud.size() <= 2 * k) continue;
    const std::size_t m = cloud.size() - 2 * k;
    for (std::size_t s = 0; s < parts; ++s) {
      std::map<FeatureClass, int> counts;
      for (std::size_t i = k + m * s / parts; i < k + m * (s + 1) / parts; ++i)
        ++counts[fx.pixel_class[cloud[i]]];
      out.push_back(counts);
    }
  }
  return out;
}

TEST(Features, CountsPerSubRegionRespectTheLimits) {
  const SegmentedScan scan = room_scan(0.04);
  FeatureConfig small;
  small.sub_regions = 3;
  small.max_sharp = 1;
  small.max_less_sharp = 7;
  small.max_flat = 2;
  for (const FeatureConfig& cfg : {FeatureConfig{}, small}) {
    const FeatureExtraction fx = extract_features_classified(scan, cfg);
    int most_sharp = 0, most_less = 0, most_flat = 0;
    for (auto& counts : sub_region_counts(fx, scan.image, cfg)) {
      const int sharp = counts[FeatureClass::Sharp];
      const int less = sharp + counts[FeatureClass::LessSharp];
      EXPECT_LE(sharp, cfg.max_sharp);
      EXPECT_LE(less, cfg.max_less_sharp);
      EXPECT_LE(counts[FeatureClass::Flat], cfg.max_flat);
      most_sharp = std::max(most_sharp, sharp);
      most_less = std::max(most_less, less);
      most_flat = std::max(most_flat, counts[FeatureClass::Flat]);
    }
    // The noisy room fills every quota somewhere, so the limits are what stopped the selection.
    EXPECT_EQ(most_sharp, cfg.max_sharp);
    EXPECT_EQ(most_less, cfg.max_less_sharp);
    EXPECT_EQ(most_flat, cfg.max_flat);
    EXPECT_EQ(fx.features.sharp.size(), count_class(fx, FeatureClass::Sharp));
    EXPECT_EQ(fx.features.less_sharp.size(),
              count_class(fx, FeatureClass::Sharp) + count_class(fx, FeatureClass::LessSharp));
    EXPECT_EQ(fx.features.flat.size(), count_class(fx, FeatureClass::Flat));
  }
}

TEST(Features, SelectedPointsSuppressTheirNeighbours) {
  const SegmentedScan scan = room_scan(0.04);
  const FeatureConfig cfg;
  const FeatureExtraction fx = extract_features_classified(scan, cfg);
  const auto selected = [](FeatureClass c) {
    return c == FeatureClass::Sharp || c == FeatureClass::LessSharp || c == FeatureClass::Flat;
  };
  for (int r = 0; r < scan.image.rows; ++r) {
    const std::vector<std::size_t> cloud = row_cloud(fx, scan.image, r);
    std::size_t last = std::numeric_limits<std::size_t>::max();
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      if (!selected(fx.pixel_class[cloud[i]])) continue;
      // The room has no column gaps wider than max_column_gap, so suppression always applies.
      if (last != std::numeric_limits<std::size_t>::max()) {
        EXPECT_GT(i - last, static_cast<std::size_t>(cfg.neighbours_per_side)) << "row " << r;
      }
      last = i;
    }
  }
}

TEST(Features, FlatPointsComeFromTheGroundOnly) {
  const FeatureSet f = extract_features(occlusion_scan(), FeatureConfig{});
  EXPECT_TRUE(f.flat.empty());
  EXPECT_GT(f.less_flat.size(), 100u);  // walls are less-flat points all the same
}

TEST(Features, LessFlatIsEveryNonEdgePointOnePerVoxelPerRow) {
  const SegmentedScan scan = room_scan(0.02);
  FeatureConfig keep_all;
  keep_all.less_flat_leaf_m = 0.0;
  const FeatureExtraction fx = extract_features_classified(scan, keep_all);
  const std::size_t candidates = count_class(fx, FeatureClass::Plain) + count_class(fx, FeatureClass::Flat) +
                                 count_class(fx, FeatureClass::Occluded) +
                                 count_class(fx, FeatureClass::ParallelBeam);
  EXPECT_EQ(fx.features.less_flat.size(), candidates);

  const FeatureConfig cfg;
  const FeatureSet f = extract_features(scan, cfg);
  EXPECT_LT(f.less_flat.size(), candidates / 2);
  // Rows are 2.5 deg apart: a point's row is its elevation's nearest beam.
  std::map<int, std::vector<VoxelIndex>> per_row;
  for (const FeaturePoint& p : f.less_flat) {
    const double e =
        std::atan2(static_cast<double>(p.p.z()), p.p.head<2>().cast<double>().norm()) * 180.0 / kPi;
    per_row[static_cast<int>(std::lround((e + 40.0) / 2.5))].push_back(
        voxel_index(p.p, cfg.less_flat_leaf_m));
  }
  for (auto& [row, voxels] : per_row) {
    const std::size_t n = voxels.size();
    std::sort(voxels.begin(), voxels.end(), [](const VoxelIndex& a, const VoxelIndex& b) {
      return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    });
    EXPECT_EQ(std::unique(voxels.begin(), voxels.end()) - voxels.begin(), static_cast<std::ptrdiff_t>(n))
        << "row " << row;
  }
}

TEST(Features, FeaturePointsCarryTimeAndCurvature) {
  const SegmentedScan scan = room_scan(0.02);
  const FeatureExtraction fx = extract_features_classified(scan, FeatureConfig{});
  for (const FeaturePoint& f : fx.features.sharp) {
    const int col = column_of(f.p, scan.image.cols);
    EXPECT_NEAR(f.time_s, 0.1f * (static_cast<float>(col) + 0.0f) / static_cast<float>(scan.image.cols),
                1e-4f);
    EXPECT_GT(f.curvature, 0.1f);
  }
}

}  // namespace
}  // namespace arbor::frontend
