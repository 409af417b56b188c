#pragma once
// Synthetic segmented scans for the feature tests (test_features*.cpp), rendered by casting rays
// into boxes and a ground plane, so that those tests depend on nothing upstream of the features.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "arbor/frontend/features.hpp"
#include "arbor/frontend/scan_types.hpp"
#include "test_constants.hpp"

namespace arbor::frontend::features_fixtures {

using ::arbor::test::kPi;

struct Box {
  Eigen::Vector3d lo, hi;
};

struct Scene {
  bool ground = true;
  double ground_z = -1.7;     ///< ground height under the sensor
  double ground_slope = 0.0;  ///< dz/dx of the ground plane
  std::vector<Box> boxes;     ///< a box around the sensor is seen from inside (a room)
};

struct Lidar {
  std::vector<double> elevation_deg;
  int cols = 1800;
  double noise_m = 0.0;
  unsigned seed = 1;
};

inline std::vector<double> degrees(double from, double to, double step) {
  std::vector<double> v;
  for (double e = from; e <= to + 1e-9; e += step) v.push_back(e);
  return v;
}

inline double column_azimuth(int col, int cols) { return -kPi + 2.0 * kPi * (col + 0.5) / cols; }

inline int column_of(const Eigen::Vector3f& p, int cols) {
  const double az = std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x()));
  return static_cast<int>(std::floor((az + kPi) / (2.0 * kPi) * cols));
}

// Nearest positive hit of the ray o + t d on a box (from outside or inside), or infinity.
inline double hit_box(const Box& b, const Eigen::Vector3d& d) {
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (b.lo[a] > 0.0 || b.hi[a] < 0.0) return std::numeric_limits<double>::infinity();
      continue;
    }
    const double ta = b.lo[a] / d[a], tb = b.hi[a] / d[a];
    t0 = std::max(t0, std::min(ta, tb));
    t1 = std::min(t1, std::max(ta, tb));
  }
  if (t0 > t1 || t1 <= 0.0) return std::numeric_limits<double>::infinity();
  return t0 > 0.0 ? t0 : t1;
}

inline SegmentedScan render(const Scene& scene, const Lidar& lidar) {
  SegmentedScan s;
  RangeImage& im = s.image;
  im.rows = static_cast<int>(lidar.elevation_deg.size());
  im.cols = lidar.cols;
  const std::size_t n = static_cast<std::size_t>(im.rows) * static_cast<std::size_t>(im.cols);
  im.range_m.assign(n, 0.0f);
  im.point.assign(n, Eigen::Vector3f::Zero());
  im.intensity.assign(n, 0.0f);
  im.time_s.assign(n, 0.0f);
  s.label.assign(n, PixelLabel::Empty);
  s.cluster_id.assign(n, -1);
  std::mt19937 rng(lidar.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int r = 0; r < im.rows; ++r) {
    const double e = lidar.elevation_deg[static_cast<std::size_t>(r)] * kPi / 180.0;
    if (e < 0.0) s.ground_rows = r + 1;
    for (int c = 0; c < im.cols; ++c) {
      const double az = column_azimuth(c, im.cols);
      const Eigen::Vector3d d(std::cos(e) * std::cos(az), std::cos(e) * std::sin(az), std::sin(e));
      double t = std::numeric_limits<double>::infinity();
      int what = -1;  // -1 none, 0 ground, 1 + box index
      const double denom = d.z() - scene.ground_slope * d.x();
      if (scene.ground && denom < 0.0) t = scene.ground_z / denom, what = 0;
      for (std::size_t b = 0; b < scene.boxes.size(); ++b) {
        const double tb = hit_box(scene.boxes[b], d);
        if (tb < t) t = tb, what = 1 + static_cast<int>(b);
      }
      if (what < 0 || t > 100.0) continue;
      const double range = t + lidar.noise_m * noise(rng);
      const std::size_t i = im.index(r, c);
      im.range_m[i] = static_cast<float>(range);
      im.point[i] = (range * d).cast<float>();
      im.time_s[i] = 0.1f * static_cast<float>(c) / static_cast<float>(im.cols);
      s.label[i] = what == 0 ? PixelLabel::Ground : PixelLabel::Segment;
      s.cluster_id[i] = what == 0 ? -1 : what;
    }
  }
  return s;
}

// A room of 8 m x 6 m around the sensor with pillars and crates: walls, corners and occlusions in
// every row, noisy ranges.
inline SegmentedScan room_scan(double noise_m) {
  Scene scene;
  scene.boxes.push_back({{-4.0, -3.0, -1.7}, {4.0, 3.0, 1.5}});
  scene.boxes.push_back({{1.5, 1.0, -1.7}, {2.0, 1.5, 1.5}});
  scene.boxes.push_back({{-2.5, -2.0, -1.7}, {-1.5, -1.0, 0.0}});
  scene.boxes.push_back({{2.5, -2.5, -1.7}, {3.5, -1.2, 0.5}});
  Lidar lidar;
  lidar.elevation_deg = degrees(-40.0, 10.0, 2.5);  // steep enough to see the floor
  lidar.noise_m = noise_m;
  return render(scene, lidar);
}

// A pole 5 m away in front of a wall 15 m away.
inline SegmentedScan occlusion_scan() {
  Scene scene;
  scene.ground = false;
  scene.boxes.push_back({{15.0, -15.0, -10.0}, {16.0, 15.0, 10.0}});
  scene.boxes.push_back({{5.0, -0.5, -10.0}, {6.0, 0.5, 10.0}});
  Lidar lidar;
  lidar.elevation_deg = degrees(-5.0, 5.0, 1.0);
  return render(scene, lidar);
}

// One row, every pixel a segment point at the given ranges, straight ahead.
inline SegmentedScan single_row(const std::vector<float>& ranges, PixelLabel label) {
  SegmentedScan s;
  s.image.rows = 1;
  s.image.cols = static_cast<int>(ranges.size());
  for (int c = 0; c < s.image.cols; ++c) {
    const double az = 0.01 * (c - s.image.cols / 2);
    const float r = ranges[static_cast<std::size_t>(c)];
    s.image.range_m.push_back(r);
    s.image.point.emplace_back(r * static_cast<float>(std::cos(az)), r * static_cast<float>(std::sin(az)),
                               -1.0f);
    s.image.time_s.push_back(0.001f * static_cast<float>(c));
    s.label.push_back(r > 0.0f ? label : PixelLabel::Empty);
    s.cluster_id.push_back(label == PixelLabel::Segment ? 1 : -1);
  }
  s.image.intensity.assign(ranges.size(), 0.0f);
  return s;
}

// The pixels of one row that enter the segmented cloud, in column order (pixel_class != Unused).
inline std::vector<std::size_t> row_cloud(const FeatureExtraction& fx, const RangeImage& im, int row) {
  std::vector<std::size_t> out;
  for (int c = 0; c < im.cols; ++c) {
    if (fx.pixel_class[im.index(row, c)] != FeatureClass::Unused) out.push_back(im.index(row, c));
  }
  return out;
}

inline std::size_t count_class(const FeatureExtraction& fx, FeatureClass c) {
  return static_cast<std::size_t>(std::count(fx.pixel_class.begin(), fx.pixel_class.end(), c));
}

}  // namespace arbor::frontend::features_fixtures
