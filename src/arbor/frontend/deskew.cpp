#include "arbor/frontend/deskew.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "arbor/core/se3.hpp"

namespace arbor::frontend {
namespace {

constexpr int kKnots = 512;

void check_times(const PointCloud& cloud) {
  if (!cloud.channels_consistent()) {
    throw std::invalid_argument("deskew: the cloud's channels differ in length from its points");
  }
  for (std::size_t i = 0; i < cloud.time_s.size(); ++i) {
    if (!std::isfinite(cloud.time_s[i])) {
      throw std::invalid_argument("deskew: point " + std::to_string(i) + " has a non-finite time");
    }
  }
}

Eigen::Vector3f apply(const Eigen::Isometry3d& T, const Eigen::Vector3f& p) {
  return (T * p.cast<double>()).cast<float>();
}

}  // namespace

PointCloud with_azimuth_times(PointCloud cloud, double scan_period_s) {
  if (!(scan_period_s > 0.0) || !std::isfinite(scan_period_s))
    throw std::invalid_argument("with_azimuth_times: the scan period must be finite and > 0");
  if (cloud.has_time()) return cloud;
  constexpr double kPi = 3.14159265358979323846;
  cloud.time_s.resize(cloud.points.size());
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    const double azimuth = std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x()));  // (-pi, pi]
    const double turned = std::isfinite(azimuth) ? (kPi - azimuth) / (2.0 * kPi) : 0.0;         // [0, 1)
    cloud.time_s[i] = static_cast<float>(scan_period_s * std::min(turned, 1.0 - 1e-9));
  }
  return cloud;
}

PointCloud deskew(PointCloud cloud, const Eigen::Isometry3d& T_start_end, double scan_period_s) {
  if (!(scan_period_s > 0.0 && std::isfinite(scan_period_s))) {
    throw std::invalid_argument("deskew: the scan period must be a positive number of seconds");
  }
  check_times(cloud);
  if (!cloud.has_time() || cloud.empty()) return cloud;

  const Eigen::Matrix<double, 6, 1> xi = se3_log(T_start_end) / scan_period_s;  // per second
  const Eigen::Vector3d v = xi.head<3>();
  const Eigen::Vector3d w = xi.tail<3>();
  const auto [lo, hi] = std::minmax_element(cloud.time_s.begin(), cloud.time_s.end());
  const double t0 = *lo;
  const double step = std::max(static_cast<double>(*hi) - t0, 1e-9) / kKnots;
  std::vector<Eigen::Isometry3d> knots(kKnots + 1);
  for (int k = 0; k <= kKnots; ++k) knots[static_cast<std::size_t>(k)] = se3_exp((t0 + k * step) * xi);

  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double u = (static_cast<double>(cloud.time_s[i]) - t0) / step;
    const int k = std::clamp(static_cast<int>(u + 0.5), 0, kKnots);
    const double d = (u - k) * step;
    const Eigen::Vector3d p = cloud.points[i].cast<double>();
    // exp(d xi) p = p + d (w x p + v) to first order in d.
    const Eigen::Vector3d q = p + d * (w.cross(p) + v);
    cloud.points[i] = (knots[static_cast<std::size_t>(k)] * q).cast<float>();
  }
  return cloud;
}

PointCloud deskew(PointCloud cloud, const MotionAt& T_start_at) {
  if (!T_start_at) throw std::invalid_argument("deskew: no motion given");
  check_times(cloud);
  if (!cloud.has_time()) return cloud;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (i == 0 || cloud.time_s[i] != cloud.time_s[i - 1])
      T = T_start_at(static_cast<double>(cloud.time_s[i]));
    cloud.points[i] = apply(T, cloud.points[i]);
  }
  return cloud;
}

}  // namespace arbor::frontend
