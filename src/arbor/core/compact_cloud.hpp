#pragma once
// A cloud kept for a long time in little memory, as the pipeline keeps every keyframe's cloud for
// loop verification and the final map: positions as 16-bit integers of a 1 cm step about the
// cloud's own origin (+-327 m, beyond any LiDAR's range), intensities as the upper 16 bits of their
// float (8 bits of exponent, 7 of mantissa: 0.4 % relative). 8 bytes a point instead of 16, each
// coordinate within 5 mm of the original.
#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "arbor/core/point_cloud.hpp"

namespace arbor {

class CompactCloud {
 public:
  static constexpr float kStepM = 0.01f;  ///< position step, m
  /// Largest coordinate kept, m; a point beyond it on any axis is dropped (dropped() counts them).
  static constexpr float kReachM = 32767.0f * kStepM;

  CompactCloud() = default;
  /// The finite points of `cloud` (and their intensities, when it has them).
  explicit CompactCloud(const PointCloud& cloud);

  std::size_t size() const { return xyz_.size(); }
  bool empty() const { return xyz_.empty(); }
  bool has_intensity() const { return !intensity_.empty(); }
  std::size_t dropped() const { return dropped_; }
  Eigen::Vector3f point(std::size_t i) const {
    const std::array<std::int16_t, 3>& q = xyz_[i];
    return Eigen::Vector3f(q[0], q[1], q[2]) * kStepM;
  }
  float intensity(std::size_t i) const;
  /// Bytes held by the points and intensities.
  std::size_t bytes() const {
    return xyz_.capacity() * sizeof(xyz_[0]) + intensity_.capacity() * sizeof(std::uint16_t);
  }

 private:
  std::vector<std::array<std::int16_t, 3>> xyz_;
  std::vector<std::uint16_t> intensity_;  ///< upper half of the float's bits, rounded
  std::size_t dropped_ = 0;
};

}  // namespace arbor
