#include "arbor/core/compact_cloud.hpp"

#include <cmath>
#include <cstring>

namespace arbor {

namespace {

// Round to nearest, ties to even, on the 16 bits kept; NaN stays NaN.
std::uint16_t upper_half(float f) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, sizeof bits);
  if (std::isnan(f)) return static_cast<std::uint16_t>((bits >> 16) | 0x40U);
  bits += 0x7FFFU + ((bits >> 16) & 1U);
  return static_cast<std::uint16_t>(bits >> 16);
}

}  // namespace

CompactCloud::CompactCloud(const PointCloud& cloud) {
  const bool intensity = cloud.has_intensity();
  xyz_.reserve(cloud.size());
  if (intensity) intensity_.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3f& p = cloud.points[i];
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kReachM) {
      dropped_ += p.allFinite() ? 1 : 0;
      continue;
    }
    const Eigen::Vector3f q = (p / kStepM).array().round();
    xyz_.push_back({static_cast<std::int16_t>(q.x()), static_cast<std::int16_t>(q.y()),
                    static_cast<std::int16_t>(q.z())});
    if (intensity) intensity_.push_back(upper_half(cloud.intensity[i]));
  }
  xyz_.shrink_to_fit();
  intensity_.shrink_to_fit();
}

float CompactCloud::intensity(std::size_t i) const {
  const std::uint32_t bits = static_cast<std::uint32_t>(intensity_[i]) << 16;
  float f = 0.0f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

}  // namespace arbor
