// Feature extraction end to end: real (KITTI) and simulated (vineyard) scans through the stages
// upstream of the features.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>

#include "arbor/frontend/features.hpp"
#include "arbor/frontend/ground.hpp"
#include "arbor/frontend/range_image.hpp"
#include "arbor/frontend/segmentation.hpp"
#include "arbor/io/kitti_bin.hpp"
#include "arbor/io/kitti_calib.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/sim/route.hpp"
#include "arbor/sim/scan_simulator.hpp"
#include "arbor/sim/scene.hpp"
#include "test_support.hpp"

namespace arbor::frontend {
namespace {

SegmentedScan segmented(const PointCloud& cloud, const SensorConfig& sensor) {
  RangeProjector projector(sensor);
  const Projection projection = projector.project(cloud);
  const auto ground = extract_ground(projection.image, sensor, GroundConfig{});
  return segment(projection.image, ground, sensor.ground_rows, SegmentationConfig{}).scan;
}

// Fraction of `points` within tol_m of some point of `targets`.
double fraction_near(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& targets,
                     float tol_m) {
  std::size_t near = 0;
  for (const Eigen::Vector3f& q : points) {
    near += std::any_of(targets.begin(), targets.end(),
                        [&](const Eigen::Vector3f& t) { return (t - q).squaredNorm() < tol_m * tol_m; });
  }
  return points.empty() ? 0.0 : static_cast<double>(near) / static_cast<double>(points.size());
}

std::vector<Eigen::Vector3f> mapped(const std::vector<FeaturePoint>& f, const Eigen::Isometry3f& T) {
  std::vector<Eigen::Vector3f> out;
  for (const FeaturePoint& p : f) out.push_back(T * p.p);
  return out;
}

// Median distance of the points to the plane through their 5 nearest ground points of `ref`.
double median_plane_distance(const std::vector<Eigen::Vector3f>& points,
                             const std::vector<FeaturePoint>& ref) {
  std::vector<double> d;
  for (const Eigen::Vector3f& x : points) {
    std::vector<std::pair<float, std::size_t>> nn;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      if (ref[i].ground) nn.emplace_back((ref[i].p - x).squaredNorm(), i);
    }
    if (nn.size() < 5) continue;
    std::partial_sort(nn.begin(), nn.begin() + 5, nn.end());
    if (nn[4].first > 1.0f) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int k = 0; k < 5; ++k) mean += ref[nn[static_cast<std::size_t>(k)].second].p.cast<double>() / 5.0;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d e = ref[nn[static_cast<std::size_t>(k)].second].p.cast<double>() - mean;
      cov += e * e.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    d.push_back(std::abs(eig.eigenvectors().col(0).dot(x.cast<double>() - mean)));
  }
  if (d.size() < points.size() / 2) return std::numeric_limits<double>::infinity();
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

TEST(FeaturesEndToEnd, KittiScanGivesRepeatableEdgesAndGroundPlanes) {
  const auto seq = test::data_dir() / "kitti" / "sequences" / "05";
  const Eigen::Isometry3d Tr = io::read_kitti_calib_tr(seq / "calib.txt");
  const Trajectory gt = io::camera_poses_to_lidar(
      io::read_kitti_trajectory(test::data_dir() / "kitti" / "poses" / "05.txt", seq / "times.txt"), Tr);
  const SensorConfig hdl = sensor_preset("hdl-64e");
  const FeatureConfig cfg;
  const FeatureSet f0 =
      extract_features(segmented(io::read_kitti_bin(seq / "velodyne" / "000000.bin"), hdl), cfg);
  const FeatureSet f1 =
      extract_features(segmented(io::read_kitti_bin(seq / "velodyne" / "000001.bin"), hdl), cfg);
  const std::size_t sub_regions = 64u * static_cast<std::size_t>(cfg.sub_regions);
  for (const FeatureSet* f : {&f0, &f1}) {
    EXPECT_GT(f->sharp.size(), 200u);
    EXPECT_LE(f->sharp.size(), sub_regions * static_cast<std::size_t>(cfg.max_sharp));
    EXPECT_LE(f->less_sharp.size(), sub_regions * static_cast<std::size_t>(cfg.max_less_sharp));
    EXPECT_GT(f->flat.size(), 300u);
    EXPECT_LE(f->flat.size(), sub_regions * static_cast<std::size_t>(cfg.max_flat));
    EXPECT_GT(f->less_flat.size(), 5000u);
    for (const FeaturePoint& p : f->less_sharp) EXPECT_FALSE(p.ground);
    for (const FeaturePoint& p : f->flat) EXPECT_TRUE(p.ground);
  }
  // The road is about 1.73 m below KITTI's LiDAR.
  std::vector<float> z;
  for (const FeaturePoint& p : f0.flat) {
    if (p.p.head<2>().norm() < 20.0f) z.push_back(p.p.z());
  }
  ASSERT_GT(z.size(), 100u);
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  EXPECT_NEAR(z[z.size() / 2], -1.73f, 0.15f);

  // Mapped by the ground truth, the edges of frame 1 fall on edges of frame 0 (measured: 90 % within
  // 0.3 m), and do not once the pose is off by 0.5 m (17 %).
  const Eigen::Isometry3f T01 = (gt.poses[0].inverse() * gt.poses[1]).cast<float>();
  Eigen::Isometry3f off = T01;
  off.translation() += Eigen::Vector3f(0.5f, 0.5f, 0.0f);
  const std::vector<Eigen::Vector3f> edges0 = mapped(f0.less_sharp, Eigen::Isometry3f::Identity());
  EXPECT_GT(fraction_near(mapped(f1.sharp, T01), edges0, 0.3f), 0.8);
  EXPECT_LT(fraction_near(mapped(f1.sharp, off), edges0, 0.3f), 0.35);
  // Flat points of frame 1 lie on the ground planes of frame 0 (measured: median 9 mm; 0.19 m 0.2 m up).
  Eigen::Isometry3f up = T01;
  up.translation().z() += 0.2f;
  EXPECT_LT(median_plane_distance(mapped(f1.flat, T01), f0.less_flat), 0.03);
  EXPECT_GT(median_plane_distance(mapped(f1.flat, up), f0.less_flat), 0.1);
}

TEST(FeaturesEndToEnd, SimulatedVineyardFeaturesMatchTheWorld) {
  const sim::Scene scene = sim::build_scene(sim::scene_preset("vineyard"));
  sim::RouteConfig route;
  route.kind = sim::RouteKind::Short;
  const sim::RobotPath path(sim::route_waypoints(route.kind, scene.layout), route, scene.world.terrain(), 3);
  const sim::ScanSimulator simulator(scene.world, sim::lidar_preset("os1-64"), {});
  const SensorConfig os1 = sensor_preset("os1-64");
  const double t0 = 20.0, t1 = 20.5;
  const FeatureSet a = extract_features(segmented(simulator.simulate(path, t0, 100), os1), FeatureConfig{});
  const FeatureSet b = extract_features(segmented(simulator.simulate(path, t1, 105), os1), FeatureConfig{});
  // Skewed scans: each point is in the LiDAR frame of its own firing time.
  const auto world = [&](const FeaturePoint& f, double t) {
    return (path.pose(t + f.time_s).cast<float>() * f.p).eval();
  };
  const auto above_ground = [&](const Eigen::Vector3f& w) {
    return w.z() - scene.world.terrain().height(w.x(), w.y());
  };

  ASSERT_GT(a.flat.size(), 200u);
  std::vector<float> h;
  for (const FeaturePoint& f : a.flat) {
    EXPECT_TRUE(f.ground);
    h.push_back(std::abs(above_ground(world(f, t0))));
  }
  std::sort(h.begin(), h.end());
  EXPECT_LT(h[h.size() * 95 / 100], 0.05f);  // measured 9 mm

  // Edges stand above the ground, and trunks and posts are among them (measured: 60 % higher than
  // 0.15 m; 42 on a trunk or post).
  ASSERT_GT(a.sharp.size(), 150u);
  std::size_t high = 0, on_wood = 0;
  for (const FeaturePoint& f : a.sharp) {
    EXPECT_FALSE(f.ground);
    EXPECT_GE(f.time_s, 0.0f);
    EXPECT_LT(f.time_s, 0.1f);
    const Eigen::Vector3f w = world(f, t0);
    high += above_ground(w) > 0.15f;
    on_wood += std::any_of(scene.world.solids().cylinders.begin(), scene.world.solids().cylinders.end(),
                           [&](const sim::VerticalCylinder& c) {
                             const float off_surface = (w.head<2>() - c.base.head<2>()).norm() - c.radius_m;
                             return std::abs(off_surface) < 0.06f && w.z() > c.base.z() - 0.05f &&
                                    w.z() < c.base.z() + c.height_m + 0.05f;
                           });
  }
  EXPECT_GT(static_cast<double>(high), 0.45 * static_cast<double>(a.sharp.size()));
  EXPECT_GE(on_wood, 20u);

  // Half a second later (0.3 m on), edges are found again in the world (measured 72 %); without the
  // motion they are not (33 %).
  std::vector<Eigen::Vector3f> edges_a, sharp_b, sharp_b_unmoved;
  for (const FeaturePoint& f : a.less_sharp) edges_a.push_back(world(f, t0));
  for (const FeaturePoint& f : b.sharp) {
    sharp_b.push_back(world(f, t1));
    sharp_b_unmoved.push_back(world(f, t0));
  }
  const double repeat = fraction_near(sharp_b, edges_a, 0.2f);
  EXPECT_GT(repeat, 0.55);
  EXPECT_GT(repeat, fraction_near(sharp_b_unmoved, edges_a, 0.2f) + 0.2);
}

}  // namespace
}  // namespace arbor::frontend
