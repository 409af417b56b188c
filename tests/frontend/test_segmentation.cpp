// Segmentation: the BFS against brute-force connected components, the keep rules, the second pass,
// trunks and posts in simulated scans, and the real KITTI scans.
#include "arbor/frontend/segmentation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "arbor/frontend/ground.hpp"
#include "arbor/frontend/range_image.hpp"
#include "arbor/io/kitti_bin.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"
#include "test_constants.hpp"
#include "test_support.hpp"

namespace arbor::frontend {
namespace {

using ::arbor::test::kPi;

RangeImage blank_image(int rows, int cols, double beam_gap_deg) {
  RangeImage image;
  image.rows = rows;
  image.cols = cols;
  const std::size_t pixels = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  image.range_m.assign(pixels, 0.0f);
  image.point.assign(pixels, Eigen::Vector3f::Zero());
  image.intensity.assign(pixels, 0.0f);
  image.time_s.assign(pixels, 0.0f);
  image.source_index.assign(pixels, -1);
  for (int r = 0; r < rows; ++r)
    image.row_elevation_rad.push_back(static_cast<float>((r - rows / 2) * beam_gap_deg * kPi / 180.0));
  return image;
}

int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)];
  return x;
}

// LeGO-LOAM's test written out with atan2, as the reference for the BFS's range-ratio form.
bool brute_joins(float a, float b, double alpha, double theta_deg, double gap) {
  const double d1 = std::max(a, b), d2 = std::min(a, b);
  const double beta = std::atan2(d2 * std::sin(alpha), d1 - d2 * std::cos(alpha));
  return beta > theta_deg * kPi / 180.0 || d1 - d2 <= gap;
}

TEST(Segmentation, BfsEqualsBruteForceConnectedComponents) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    RangeImage image = blank_image(10, 40, 2.0);
    std::vector<std::uint8_t> ground(image.range_m.size(), 0);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const float base = 3.0f + 20.0f * u(rng);
    for (std::size_t k = 0; k < image.range_m.size(); ++k) {
      if (u(rng) < 0.15f) continue;  // empty
      // Smooth surfaces with steps, so that both outcomes of the test occur often.
      image.range_m[k] = base * (1.0f + 0.2f * std::floor(4.0f * u(rng)) / 4.0f) + 0.3f * u(rng);
      ground[k] = u(rng) < 0.1f ? 1 : 0;
    }
    const float gap = trial % 2 == 0 ? 0.0f : 0.1f;
    int count = 0;
    const std::vector<std::int32_t> label = label_components(image, ground, 60.0f, gap, &count);

    std::vector<int> parent(image.range_m.size());
    for (std::size_t k = 0; k < parent.size(); ++k) parent[k] = static_cast<int>(k);
    const auto member = [&](std::size_t k) { return image.range_m[k] > 0.0f && ground[k] == 0; };
    for (int r = 0; r < image.rows; ++r) {
      for (int c = 0; c < image.cols; ++c) {
        const std::size_t k = image.index(r, c);
        const std::size_t right = image.index(r, (c + 1) % image.cols);
        const double alpha_h = 2.0 * kPi / image.cols;
        if (member(k) && member(right) &&
            brute_joins(image.range_m[k], image.range_m[right], alpha_h, 60, gap)) {
          parent[static_cast<std::size_t>(find_root(parent, static_cast<int>(k)))] =
              find_root(parent, static_cast<int>(right));
        }
        if (r + 1 >= image.rows) continue;
        const std::size_t up = image.index(r + 1, c);
        const double alpha_v = image.row_elevation_rad[static_cast<std::size_t>(r) + 1] -
                               image.row_elevation_rad[static_cast<std::size_t>(r)];
        if (member(k) && member(up) && brute_joins(image.range_m[k], image.range_m[up], alpha_v, 60, gap)) {
          parent[static_cast<std::size_t>(find_root(parent, static_cast<int>(k)))] =
              find_root(parent, static_cast<int>(up));
        }
      }
    }
    std::map<int, std::int32_t> root_to_label;
    std::int32_t expected_next = 0;
    for (std::size_t k = 0; k < label.size(); ++k) {
      if (!member(k)) {
        ASSERT_EQ(label[k], -1);
        continue;
      }
      const int root = find_root(parent, static_cast<int>(k));
      const auto [it, first] = root_to_label.emplace(root, label[k]);
      if (first) {
        ASSERT_EQ(label[k], expected_next++) << "components are numbered by their first pixel";
      }
      ASSERT_EQ(it->second, label[k]) << "trial " << trial << " pixel " << k;
    }
    EXPECT_EQ(count, expected_next);
    EXPECT_GT(count, 5);
  }
}

void paint(RangeImage& image, int r0, int r1, int c0, int c1, float range) {
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c)
      image.range_m[image.index(r, ((c % image.cols) + image.cols) % image.cols)] = range;
  }
}

TEST(Segmentation, KeepsLargeClustersAndTallThinOnes) {
  RangeImage image = blank_image(16, 1024, 2.0);
  paint(image, 1, 6, 100, 105, 10.0f);     // 36 points: kept by size
  paint(image, 2, 6, 200, 200, 7.0f);      // 5 points over 5 rows: kept, a post
  paint(image, 2, 5, 300, 300, 7.0f);      // 4 points: rejected
  paint(image, 2, 3, 400, 402, 7.0f);      // 6 points over 2 rows: rejected
  paint(image, 8, 13, 1021, 1026, 15.0f);  // 36 points across the seam: one cluster
  const std::vector<std::uint8_t> ground(image.range_m.size(), 0);
  const Segmentation s = segment(image, ground, 4, SegmentationConfig{});
  EXPECT_EQ(s.scan.num_clusters, 3);
  EXPECT_EQ(s.stats.clusters, 5);
  EXPECT_EQ(s.stats.kept_by_size, 2);
  EXPECT_EQ(s.stats.kept_by_rows, 1);
  EXPECT_EQ(s.stats.outlier_points, 10u);
  const auto id = [&](int r, int c) { return s.scan.cluster_id[s.scan.image.index(r, c)]; };
  EXPECT_EQ(id(1, 100), 0);  // numbered by first pixel
  EXPECT_EQ(id(2, 200), 1);
  EXPECT_EQ(id(8, 1021), 2);
  EXPECT_EQ(id(13, 2), 2);
  EXPECT_EQ(s.scan.label[s.scan.image.index(3, 300)], PixelLabel::Outlier);
  EXPECT_EQ(s.scan.label[s.scan.image.index(3, 401)], PixelLabel::Outlier);
  EXPECT_EQ(s.scan.label[s.scan.image.index(0, 0)], PixelLabel::Empty);
  EXPECT_EQ(s.scan.ground_rows, 4);
}

TEST(Segmentation, SecondPassRegroupsBrokenPostsAndMergesFragments) {
  RangeImage image = blank_image(16, 1024, 2.0);
  paint(image, 2, 4, 50, 50, 8.0f);  // a post broken by a missing row: 3 + 2 points
  paint(image, 6, 7, 50, 50, 8.02f);
  paint(image, 8, 13, 20, 25, 12.0f);   // a kept cluster
  paint(image, 8, 9, 26, 26, 12.15f);   // beside it: refused by the BFS, close in range
  paint(image, 11, 12, 26, 26, 12.5f);  // beside it, far in range: stays an outlier
  std::vector<std::uint8_t> ground(image.range_m.size(), 0);
  const Segmentation on = segment(image, ground, 4, SegmentationConfig{});
  const auto label = [](const Segmentation& s, int r, int c) {
    return s.scan.label[s.scan.image.index(r, c)];
  };
  const auto id = [](const Segmentation& s, int r, int c) {
    return s.scan.cluster_id[s.scan.image.index(r, c)];
  };
  EXPECT_EQ(on.stats.kept_by_size, 1);
  EXPECT_EQ(on.stats.merged_clusters, 1);
  EXPECT_EQ(on.stats.merged_points, 2u);
  EXPECT_EQ(on.stats.regrouped_clusters, 1);
  EXPECT_EQ(on.stats.regrouped_points, 5u);
  EXPECT_EQ(on.scan.num_clusters, 2);
  EXPECT_EQ(label(on, 2, 50), PixelLabel::Segment);
  EXPECT_EQ(id(on, 2, 50), id(on, 7, 50));
  EXPECT_EQ(id(on, 8, 26), id(on, 8, 20));
  EXPECT_EQ(label(on, 11, 26), PixelLabel::Outlier);

  SegmentationConfig lego;
  lego.merge_leftovers = false;
  const Segmentation off = segment(image, ground, 4, lego);
  EXPECT_EQ(off.scan.num_clusters, 1);
  EXPECT_EQ(label(off, 2, 50), PixelLabel::Outlier);
  EXPECT_EQ(label(off, 8, 26), PixelLabel::Outlier);

  ground[image.index(8, 26)] = 1;  // ground and empty pixels are never segmented
  const Segmentation with_ground = segment(image, ground, 4, SegmentationConfig{});
  EXPECT_EQ(label(with_ground, 8, 26), PixelLabel::Ground);
  EXPECT_EQ(with_ground.stats.ground_points, 1u);
}

// Flat ground with trellis posts and vine trunks 5-10 m away in every direction.
struct Landmarks {
  std::vector<sim::VerticalCylinder> objects;
  sim::World world;
  static std::vector<sim::VerticalCylinder> place() {
    std::vector<sim::VerticalCylinder> c;
    for (int i = 0; i < 10; ++i) {
      const double a = 0.6 * i, d = 5.0 + 0.5 * i;
      const bool post = i % 2 == 0;
      c.push_back(sim::VerticalCylinder{
          Eigen::Vector3f(static_cast<float>(d * std::cos(a)), static_cast<float>(d * std::sin(a)), 0),
          post ? 0.05f : 0.04f, post ? 1.9f : 0.9f, sim::Material::Wood});
    }
    return c;
  }
  static sim::World build(const std::vector<sim::VerticalCylinder>& c) {
    sim::TerrainConfig flat;
    flat.amplitude_m = 0.0f;
    flat.waves = 0;
    sim::Solids s;
    s.cylinders = c;
    return sim::World(
        sim::Terrain(flat, 1, Eigen::AlignedBox2f(Eigen::Vector2f(-30, -30), Eigen::Vector2f(30, 30)), {}),
        std::move(s), 1.0f);
  }
  Landmarks() : objects(place()), world(build(objects)) {}
};

/// Fraction of the objects 5-10 m away that survive: >= 80 % of their non-ground returns are in
/// kept clusters and, when `own_cluster`, the cluster holding the most of them is their own (>= 70 %
/// of its pixels are on the object, not the background). A post may come in two clusters, split
/// where a row of mixed pixels between it and the ground behind it fell to the ground.
double kept_fraction(const std::vector<sim::VerticalCylinder>& objects, const PointCloud& cloud,
                     const std::function<Eigen::Isometry3d(float)>& pose_at, const SegmentationConfig& config,
                     const Eigen::Vector3d& sensor_xy, bool own_cluster, std::size_t& considered) {
  const SensorConfig sensor = sensor_preset("os1-64");
  RangeProjector projector(sensor);
  Projection p = projector.project(cloud);
  const std::vector<std::uint8_t> ground = extract_ground(p.image, sensor, GroundConfig{});
  const Segmentation s = segment(std::move(p.image), ground, sensor.ground_rows, config);
  std::map<std::int32_t, int> cluster_size;
  for (const std::int32_t id : s.scan.cluster_id) {
    if (id >= 0) ++cluster_size[id];
  }
  std::vector<Eigen::Vector3d> world(s.scan.label.size(), Eigen::Vector3d::Zero());
  for (std::size_t k = 0; k < world.size(); ++k) {
    const std::int32_t i = s.scan.image.source_index[k];
    if (i < 0) continue;
    const auto idx = static_cast<std::size_t>(i);
    world[k] = pose_at(cloud.time_s[idx]) * cloud.points[idx].cast<double>();
  }
  std::size_t kept = 0;
  considered = 0;
  for (const sim::VerticalCylinder& o : objects) {
    const Eigen::Vector2d axis = o.base.cast<double>().head<2>();
    const double d = (axis - sensor_xy.head<2>()).norm();
    if (d < 5.0 || d > 10.0) continue;
    std::map<std::int32_t, int> clusters;
    int returns = 0, segment_returns = 0;
    for (std::size_t k = 0; k < s.scan.label.size(); ++k) {
      if (s.scan.image.source_index[k] < 0 || s.scan.label[k] == PixelLabel::Ground) continue;
      const Eigen::Vector3d& w = world[k];
      if ((w.head<2>() - axis).norm() > o.radius_m + 0.03) continue;
      if (w.z() < o.base.z() + 0.1 || w.z() > o.base.z() + o.height_m) continue;
      ++returns;
      if (s.scan.label[k] != PixelLabel::Segment) continue;
      ++segment_returns;
      ++clusters[s.scan.cluster_id[k]];
    }
    if (returns < 5) continue;
    ++considered;
    std::pair<std::int32_t, int> best{-1, 0};
    for (const auto& [id, n] : clusters) {
      if (n > best.second) best = {id, n};
    }
    const bool own = !own_cluster || (best.first >= 0 && best.second >= 0.7 * cluster_size[best.first]);
    kept += segment_returns >= 0.8 * returns && own ? 1 : 0;
  }
  return considered == 0 ? 0.0 : static_cast<double>(kept) / static_cast<double>(considered);
}

TEST(Segmentation, PostsAndTrunksFiveToTenMetresAwaySurvive) {
  static const Landmarks scene;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0, 0, 1;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {  // range noise, dropouts and mixed pixels differ
    const sim::ScanSimulator simulator(scene.world, sim::lidar_preset("os1-64"), sim::ScanSimConfig{seed, 0});
    const PointCloud cloud = simulator.simulate_at(T, 0.0, seed);
    std::size_t considered = 0;
    const double kept = kept_fraction(
        scene.objects, cloud, [&T](float) { return T; }, SegmentationConfig{}, T.translation(), true,
        considered);
    EXPECT_GE(considered, 9u);  // the trunk at 9.5 m may show fewer than 5 returns
    EXPECT_GE(kept, 0.9) << "seed " << seed;
  }
}

TEST(Segmentation, VineyardPostsAndTrunksSurviveBetterWithTheSecondPass) {
  const sim::Scene scene = sim::build_scene(sim::scene_preset("vineyard"));
  sim::RouteConfig route;
  const sim::RobotPath path(sim::route_waypoints(route.kind, scene.layout), route, scene.world.terrain(), 3);
  const sim::ScanSimulator simulator(scene.world, sim::lidar_preset("os1-64"), sim::ScanSimConfig{1, 0});
  std::vector<sim::VerticalCylinder> objects;
  for (const auto& c : scene.world.solids().cylinders) {
    if (c.radius_m < 0.06f && c.height_m > 0.8f) objects.push_back(c);  // trunks and posts
  }
  SegmentationConfig lego;
  lego.merge_leftovers = false;
  double ours = 0.0, theirs = 0.0;
  std::size_t total = 0;
  for (const double t : {40.0, 120.0, 330.0}) {
    const PointCloud cloud = simulator.simulate(path, t, static_cast<std::uint64_t>(t));
    const auto pose_at = [&](float dt) { return path.pose(t + static_cast<double>(dt)); };
    std::size_t n = 0;
    ours +=
        kept_fraction(objects, cloud, pose_at, SegmentationConfig{}, path.pose(t).translation(), false, n) *
        static_cast<double>(n);
    theirs += kept_fraction(objects, cloud, pose_at, lego, path.pose(t).translation(), false, n) *
              static_cast<double>(n);
    total += n;
  }
  ASSERT_GT(total, 60u);
  // Measured: 95 % of these 166 posts and trunks survive with the second pass, 50 % without
  // (canopy, weeds and mixed pixels break a trunk into pieces of 2-3 points).
  EXPECT_GT(ours / static_cast<double>(total), 0.85);
  EXPECT_LT(theirs, ours - 0.2 * static_cast<double>(total));
}

TEST(Segmentation, KittiScansGiveAPlausibleNumberOfClusters) {
  const SensorConfig sensor = sensor_preset("hdl-64e");
  RangeProjector projector(sensor);
  for (const std::string seq : {"00", "05", "07"}) {
    for (int frame = 0; frame < 10; frame += 3) {
      char name[16];
      std::snprintf(name, sizeof name, "%06d.bin", frame);
      Projection p = projector.project(
          io::read_kitti_bin(test::data_dir() / "kitti" / "sequences" / seq / "velodyne" / name));
      const std::vector<std::uint8_t> ground = extract_ground(p.image, sensor, GroundConfig{});
      const Segmentation s = segment(std::move(p.image), ground, sensor.ground_rows, SegmentationConfig{});
      std::map<std::int32_t, int> size;
      for (const std::int32_t id : s.scan.cluster_id) {
        if (id >= 0) ++size[id];
      }
      const auto large =
          std::count_if(size.begin(), size.end(), [](const auto& e) { return e.second >= 30; });
      const double non_ground = static_cast<double>(s.stats.segment_points + s.stats.outlier_points);
      const std::string at = seq + "/" + std::to_string(frame);
      // Measured: 580-870 clusters, 100-170 of them with >= 30 points, 90-95 % of the non-ground
      // points in clusters.
      EXPECT_EQ(static_cast<int>(size.size()), s.scan.num_clusters) << at;
      EXPECT_GT(s.scan.num_clusters, 300) << at;
      EXPECT_LT(s.scan.num_clusters, 1500) << at;
      EXPECT_GT(large, 60) << at;
      EXPECT_GT(static_cast<double>(s.stats.segment_points) / non_ground, 0.8) << at;
      EXPECT_EQ(s.stats.ground_points + s.stats.segment_points + s.stats.outlier_points, p.stats.projected);
    }
  }
}

TEST(Segmentation, ReusedSegmenterEqualsAFreshSegmentation) {
  const SensorConfig sensor = sensor_preset("hdl-64e");
  RangeProjector projector(sensor);
  Segmenter segmenter;
  Segmentation reused;
  for (const std::string seq : {"00", "07"}) {  // the second scan reuses the first one's buffers
    const Projection p = projector.project(
        io::read_kitti_bin(test::data_dir() / "kitti" / "sequences" / seq / "velodyne" / "000004.bin"));
    const std::vector<std::uint8_t> ground = extract_ground(p.image, sensor, GroundConfig{});
    segmenter.segment(p.image, ground, sensor.ground_rows, reused);
    const Segmentation fresh = segment(p.image, ground, sensor.ground_rows, SegmentationConfig{});
    EXPECT_EQ(reused.scan.label, fresh.scan.label) << seq;
    EXPECT_EQ(reused.scan.cluster_id, fresh.scan.cluster_id) << seq;
    EXPECT_EQ(reused.scan.num_clusters, fresh.scan.num_clusters) << seq;
    EXPECT_EQ(reused.scan.image.range_m, p.image.range_m) << seq;
    EXPECT_EQ(reused.stats.merged_points, fresh.stats.merged_points) << seq;
    EXPECT_EQ(reused.stats.outlier_points, fresh.stats.outlier_points) << seq;
  }
}

TEST(Segmentation, ConfigAndInputsAreChecked) {
  SegmentationConfig c;
  c.theta_deg = 90.0f;
  EXPECT_CONTAINS(test::invalid_argument_of([&] { c.validate(); }), "segmentation.theta_deg");
  c = SegmentationConfig{};
  c.merge_window_cols = -1;
  EXPECT_CONTAINS(test::invalid_argument_of([&] { c.validate(); }), "segmentation.merge_window_cols");
  RangeImage image = blank_image(4, 16, 2.0);
  EXPECT_CONTAINS(test::invalid_argument_of([&] { segment(image, std::vector<std::uint8_t>(3, 0), 2, {}); }),
                  "one ground flag per pixel");
  image.row_elevation_rad.clear();
  EXPECT_CONTAINS(test::invalid_argument_of([&] { segment(image, std::vector<std::uint8_t>(64, 0), 2, {}); }),
                  "row_elevation_rad");
}

}  // namespace
}  // namespace arbor::frontend
