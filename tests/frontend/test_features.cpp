// Feature extraction on synthetic segmented scans (features_fixtures.hpp): the row cloud and its
// roughness, the points that may not be selected (occluded, parallel to the beam, borders), and the
// extractor's contract (inputs, config, threads, reuse). Selection: test_features_selection.cpp;
// real and simulated scans: test_features_real.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "arbor/frontend/features.hpp"
#include "features_fixtures.hpp"
#include "test_support.hpp"

namespace arbor::frontend {
namespace {

using namespace features_fixtures;

TEST(Features, OccludedSideOfADepthJumpIsNotSelected) {
  const SegmentedScan scan = occlusion_scan();
  const RangeImage& im = scan.image;
  const FeatureConfig cfg;
  const FeatureExtraction fx = extract_features_classified(scan, cfg);
  for (int r = 0; r < im.rows; ++r) {
    const std::vector<std::size_t> cloud = row_cloud(fx, im, r);
    int near_edges = 0;
    for (std::size_t i = 0; i + 1 < cloud.size(); ++i) {
      const float a = im.range_m[cloud[i]], b = im.range_m[cloud[i + 1]];
      if (std::abs(a - b) < 1.0f) continue;
      // The far (wall) side: its neighbours_per_side points nearest the jump are occluded.
      for (int l = 0; l < cfg.neighbours_per_side; ++l) {
        const std::size_t far =
            a > b ? cloud[i - static_cast<std::size_t>(l)] : cloud[i + 1 + static_cast<std::size_t>(l)];
        EXPECT_EQ(fx.pixel_class[far], FeatureClass::Occluded) << "row " << r << " l " << l;
      }
      // The near (pole) side is a true edge and is taken.
      const std::size_t near = a > b ? cloud[i + 1] : cloud[i];
      near_edges += fx.pixel_class[near] == FeatureClass::Sharp;
    }
    EXPECT_EQ(near_edges, 2) << "row " << r;
  }
  for (const FeaturePoint& f : fx.features.less_sharp) EXPECT_LT(f.p.x(), 7.0f) << "a wall point was taken";

  // Without the occlusion test those wall points are edge candidates: their window spans the jump.
  FeatureConfig off = cfg;
  off.occlusion_jump_m = 1e6;
  const FeatureExtraction fx_off = extract_features_classified(scan, off);
  std::size_t candidates = 0;
  for (std::size_t i = 0; i < fx.pixel_class.size(); ++i) {
    if (fx.pixel_class[i] != FeatureClass::Occluded) continue;
    EXPECT_NE(fx_off.pixel_class[i], FeatureClass::Occluded);
    candidates += fx_off.pixel_curvature[i] > off.edge_threshold;
  }
  EXPECT_GT(candidates, static_cast<std::size_t>(im.rows * 4));
}

TEST(Features, PlaneAtAGrazingAngleIsRejected) {
  // A long wall 1.5 m to the left, along x: far along it the beam grazes it.
  Scene scene;
  scene.ground = false;
  scene.boxes.push_back({{-60.0, 1.5, -10.0}, {60.0, 1.6, 10.0}});
  Lidar lidar;
  lidar.elevation_deg = degrees(-3.0, 3.0, 1.0);
  const SegmentedScan scan = render(scene, lidar);
  const FeatureConfig cfg;
  const FeatureExtraction fx = extract_features_classified(scan, cfg);
  const auto beam_wall_deg = [](const Eigen::Vector3f& p) {
    const double az = std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x())) * 180.0 / kPi;
    return std::min(az, 180.0 - az);
  };
  std::size_t grazing = 0;
  for (std::size_t i = 0; i < fx.pixel_class.size(); ++i) {
    const FeatureClass c = fx.pixel_class[i];
    if (c == FeatureClass::Unused || c == FeatureClass::Border) continue;
    const double angle = beam_wall_deg(scan.image.point[i]);
    // Far along the wall consecutive ranges also jump by more than occlusion_jump_m: either
    // rejection will do.
    if (angle < 9.0) {
      EXPECT_TRUE(c == FeatureClass::ParallelBeam || c == FeatureClass::Occluded) << angle;
      grazing += c == FeatureClass::ParallelBeam;
    }
    if (angle > 11.0) {
      EXPECT_NE(c, FeatureClass::ParallelBeam) << angle;
    }
  }
  EXPECT_GT(grazing, 100u);
  for (const FeaturePoint& f : fx.features.less_sharp) EXPECT_GT(beam_wall_deg(f.p), cfg.parallel_beam_deg);

  // Without the test, the range curvature of the grazing wall makes edge points of it.
  FeatureConfig off = cfg;
  off.parallel_beam_deg = 0.0;
  const FeatureSet f_off = extract_features(scan, off);
  const auto taken = std::count_if(f_off.sharp.begin(), f_off.sharp.end(),
                                   [&](const FeaturePoint& f) { return beam_wall_deg(f.p) < 9.0; });
  EXPECT_GT(taken, 0);
}

bool same(const std::vector<FeaturePoint>& a, const std::vector<FeaturePoint>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].p != b[i].p || a[i].time_s != b[i].time_s || a[i].curvature != b[i].curvature ||
        a[i].ground != b[i].ground) {
      return false;
    }
  }
  return true;
}

bool same(const FeatureSet& a, const FeatureSet& b) {
  return same(a.sharp, b.sharp) && same(a.less_sharp, b.less_sharp) && same(a.flat, b.flat) &&
         same(a.less_flat, b.less_flat);
}

TEST(Features, DeterministicAndIndependentOfThreads) {
  const SegmentedScan scan = room_scan(0.03);
  FeatureConfig serial;
  serial.threads = 1;
  FeatureConfig parallel;
  parallel.threads = 0;
  const FeatureSet a = extract_features(scan, serial);
  EXPECT_TRUE(same(a, extract_features(scan, serial)));
  EXPECT_TRUE(same(a, extract_features(scan, parallel)));
  parallel.threads = 2;
  EXPECT_TRUE(same(a, extract_features(scan, parallel)));
  EXPECT_FALSE(a.sharp.empty());
  EXPECT_FALSE(a.less_flat.empty());
}

TEST(Features, ReusedExtractorMatchesFreshExtraction) {
  // Scans of different sizes and contents through one extractor: its kept buffers must not leak.
  const std::vector<SegmentedScan> scans = {room_scan(0.03), occlusion_scan(), room_scan(0.01),
                                            SegmentedScan{}, occlusion_scan()};
  for (const int threads : {1, 2}) {
    FeatureConfig cfg;
    cfg.threads = threads;
    FeatureExtractor extractor(cfg);
    FeatureSet reused;
    for (const SegmentedScan& scan : scans) {
      extractor.extract(scan, reused);
      EXPECT_TRUE(same(reused, extract_features(scan, FeatureConfig{})));
      const FeatureExtraction fx = extractor.extract_classified(scan);
      EXPECT_EQ(fx.pixel_class, extract_features_classified(scan, FeatureConfig{}).pixel_class);
    }
  }
}

TEST(Features, RoughnessIsTheSquaredRangeLaplacian) {
  std::vector<float> r(40);
  for (std::size_t c = 0; c < r.size(); ++c) r[c] = 10.0f + 0.01f * static_cast<float>(c * c % 7);
  r[20] = 10.2f;
  r[30] = 0.0f;  // empty: skipped, the cloud closes up over it
  const SegmentedScan scan = single_row(r, PixelLabel::Segment);
  const FeatureExtraction fx = extract_features_classified(scan, FeatureConfig{});
  std::vector<float> cloud_r;
  std::vector<std::size_t> cloud_px;
  for (std::size_t c = 0; c < r.size(); ++c) {
    if (r[c] > 0.0f) cloud_r.push_back(r[c]), cloud_px.push_back(c);
  }
  for (std::size_t i = 0; i < cloud_r.size(); ++i) {
    const float got = fx.pixel_curvature[cloud_px[i]];
    if (i < 5 || i + 5 >= cloud_r.size()) {
      EXPECT_EQ(got, -1.0f);
      EXPECT_EQ(fx.pixel_class[cloud_px[i]], FeatureClass::Border);
      continue;
    }
    double sum = 0.0;
    for (std::size_t j = i - 5; j <= i + 5; ++j) sum += cloud_r[j] - cloud_r[i];
    EXPECT_NEAR(got, sum * sum, 1e-5) << i;
  }
  EXPECT_EQ(fx.pixel_class[30], FeatureClass::Unused);
  EXPECT_GT(fx.pixel_curvature[20], 1.0f);  // (10 * 0.2)^2 about 4
}

TEST(Features, GroundEntersTheCloudEveryStrideColumns) {
  const SegmentedScan scan = single_row(std::vector<float>(60, 8.0f), PixelLabel::Ground);
  FeatureConfig cfg;
  cfg.ground_column_stride = 5;
  const FeatureExtraction fx = extract_features_classified(scan, cfg);
  for (int c = 0; c < 60; ++c) {
    EXPECT_EQ(fx.pixel_class[static_cast<std::size_t>(c)] == FeatureClass::Unused, c % 5 != 0) << c;
  }
  cfg.ground_column_stride = 1;
  const FeatureExtraction all = extract_features_classified(scan, cfg);
  EXPECT_EQ(count_class(all, FeatureClass::Unused), 0u);
  EXPECT_FALSE(all.features.flat.empty());
  for (const FeaturePoint& f : all.features.flat) EXPECT_TRUE(f.ground);
}

TEST(Features, ShortRowsAndEmptyScansGiveNothing) {
  EXPECT_TRUE(extract_features(SegmentedScan{}, FeatureConfig{}).less_flat.empty());
  const SegmentedScan scan = single_row(std::vector<float>(10, 5.0f), PixelLabel::Segment);  // < 2k + 1
  const FeatureExtraction fx = extract_features_classified(scan, FeatureConfig{});
  EXPECT_EQ(count_class(fx, FeatureClass::Border), 10u);
  EXPECT_TRUE(fx.features.less_flat.empty());
}

TEST(Features, RejectsInconsistentScans) {
  SegmentedScan scan = room_scan(0.0);
  scan.label.pop_back();
  EXPECT_CONTAINS(test::invalid_argument_of([&] { extract_features(scan, FeatureConfig{}); }), "label");
  scan = room_scan(0.0);
  scan.image.point.resize(3);
  EXPECT_CONTAINS(test::invalid_argument_of([&] { extract_features(scan, FeatureConfig{}); }), "image.point");
  scan = room_scan(0.0);
  scan.image.time_s.clear();  // absent times are allowed
  EXPECT_NO_THROW(extract_features(scan, FeatureConfig{}));
  scan.image.range_m[scan.image.index(3, 7)] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NO_THROW(extract_features(scan, FeatureConfig{}));
}

TEST(Features, ConfigValidationNamesTheField) {
  const auto message = [](auto edit) {
    FeatureConfig c;
    edit(c);
    return test::invalid_argument_of([&] { c.validate(); });
  };
  EXPECT_EQ(message([](FeatureConfig&) {}), "<no invalid_argument>");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.neighbours_per_side = 0; }),
                  "features.neighbours_per_side");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.sub_regions = 0; }), "features.sub_regions");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.edge_threshold = std::nan(""); }),
                  "features.edge_threshold");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.surf_threshold = -1.0; }), "features.surf_threshold");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.max_sharp = -1; }), "features.max_sharp");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.max_less_sharp = 1; }), "features.max_less_sharp");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.max_flat = -2; }), "features.max_flat");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.less_flat_leaf_m = -0.1; }), "features.less_flat_leaf_m");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.ground_column_stride = 0; }),
                  "features.ground_column_stride");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.occlusion_jump_m = 0.0; }), "features.occlusion_jump_m");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.max_column_gap = 0; }), "features.max_column_gap");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.parallel_beam_deg = 90.0; }),
                  "features.parallel_beam_deg");
  EXPECT_CONTAINS(message([](FeatureConfig& c) { c.threads = -1; }), "features.threads");
  FeatureConfig bad;
  bad.max_flat = -1;
  EXPECT_CONTAINS(test::invalid_argument_of([&] { extract_features(room_scan(0.0), bad); }), "max_flat");
}

}  // namespace
}  // namespace arbor::frontend
