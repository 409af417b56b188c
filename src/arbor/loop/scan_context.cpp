#include "arbor/loop/scan_context.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace arbor::loop {

namespace {

constexpr double kTwoPi = 6.283185307179586;

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("scan_context.") + field + ": " + why);
}

int wrap(int i, int n) { return ((i % n) + n) % n; }

}  // namespace

void ScanContextConfig::validate() const {
  require(rings >= 1 && rings <= 1000, "rings", "must be in [1, 1000]");
  require(sectors >= 2 && sectors <= 3600, "sectors", "must be in [2, 3600]");
  require(std::isfinite(max_range_m) && max_range_m > 0.0, "max_range_m", "must be finite and > 0");
  require(std::isfinite(sensor_height_m), "sensor_height_m", "must be finite");
}

ScanContext make_scan_context(const std::vector<Eigen::Vector3f>& points, const ScanContextConfig& config) {
  config.validate();
  ScanContext sc;
  sc.descriptor = Eigen::MatrixXf::Zero(config.rings, config.sectors);
  const double ring_per_m = config.rings / config.max_range_m;
  const double sector_per_rad = config.sectors / kTwoPi;
  const auto height_offset = static_cast<float>(config.sensor_height_m);
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const double r = std::hypot(static_cast<double>(p.x()), static_cast<double>(p.y()));
    if (!(r > 0.0) || r >= config.max_range_m) continue;
    double azimuth = std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x()));
    if (azimuth < 0.0) azimuth += kTwoPi;
    const int ring = std::min(config.rings - 1, static_cast<int>(r * ring_per_m));
    const int sector = std::min(config.sectors - 1, static_cast<int>(azimuth * sector_per_rad));
    float& bin = sc.descriptor(ring, sector);
    bin = std::max(bin, p.z() + height_offset);  // bins start at 0: heights below the ground clamp
  }
  sc.ring_key = sc.descriptor.rowwise().mean();
  sc.sector_key = sc.descriptor.colwise().mean().transpose();
  return sc;
}

double column_distance(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b, int shift) {
  if (a.rows() != b.rows() || a.cols() != b.cols())
    throw std::invalid_argument("column_distance: descriptors of different sizes");
  const auto n = static_cast<int>(a.cols());
  double sum = 0.0;
  int counted = 0;
  for (int j = 0; j < n; ++j) {
    const auto ca = a.col(j);
    const auto cb = b.col(wrap(j + shift, n));
    const double na = ca.norm(), nb = cb.norm();
    if (na == 0.0 && nb == 0.0) continue;
    ++counted;
    // Clamped: rounding can put the cosine of identical columns a hair above 1.
    sum += (na == 0.0 || nb == 0.0) ? 1.0 : std::max(0.0, 1.0 - static_cast<double>(ca.dot(cb)) / (na * nb));
  }
  return counted == 0 ? 1.0 : sum / counted;
}

int sector_key_shift(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
  if (a.size() != b.size()) throw std::invalid_argument("sector_key_shift: keys of different sizes");
  const auto n = static_cast<int>(a.size());
  int best_shift = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int s = 0; s < n; ++s) {
    double d = 0.0;
    for (int j = 0; j < n; ++j) d += std::abs(static_cast<double>(a[j] - b[wrap(j + s, n)]));
    if (d < best) {
      best = d;
      best_shift = s;
    }
  }
  return best_shift;
}

ScanContextMatch match_scan_contexts(const ScanContext& query, const ScanContext& candidate,
                                     double search_ratio) {
  if (!(search_ratio >= 0.0)) throw std::invalid_argument("match_scan_contexts: search_ratio must be >= 0");
  const auto n = static_cast<int>(query.descriptor.cols());
  const int centre = sector_key_shift(query.sector_key, candidate.sector_key);
  const int half = search_ratio >= 0.5 ? n / 2 : static_cast<int>(std::lround(search_ratio * n));
  ScanContextMatch best;
  best.distance = std::numeric_limits<double>::infinity();
  // Offsets in the order 0, -1, +1, -2, ... so that ties keep the shift nearest the sector key's.
  for (int k = 0; k <= 2 * half; ++k) {
    const int offset = (k % 2 == 0 ? 1 : -1) * ((k + 1) / 2);
    if (offset == half && half > 0 && (2 * half) % n == 0) continue;  // the same shift as -half
    const int shift = wrap(centre + offset, n);
    const double d = column_distance(query.descriptor, candidate.descriptor, shift);
    if (d < best.distance) {
      best.distance = d;
      best.shift = shift;
    }
  }
  double yaw = best.shift * kTwoPi / n;
  if (yaw > kTwoPi / 2) yaw -= kTwoPi;
  best.yaw_rad = yaw;
  return best;
}

}  // namespace arbor::loop
