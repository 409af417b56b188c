#include "arbor/frontend/recovery.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "arbor/core/se3.hpp"

namespace arbor::frontend {
namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("recovery.") + field + ": " + why);
}

constexpr double kDeg = 3.14159265358979323846 / 180.0;

}  // namespace

void RecoveryConfig::validate() const {
  require(std::isfinite(min_relative_score) && min_relative_score >= 0.0 && min_relative_score <= 1.0,
          "min_relative_score", "must be in [0, 1]");
  require(window >= 1, "window", "must be >= 1");
  require(std::isfinite(min_score) && min_score >= 0.0 && min_score <= 1.0, "min_score", "must be in [0, 1]");
  require(max_speed_mps > 0.0, "max_speed_mps", "must be > 0");
  require(max_turn_rate_dps > 0.0, "max_turn_rate_dps", "must be > 0");
  require(std::isfinite(min_gain_factor) && min_gain_factor >= 1.0, "min_gain_factor", "must be >= 1");
  require(std::isfinite(min_gain) && min_gain >= 0.0, "min_gain", "must be >= 0");
}

RecoveryMonitor::RecoveryMonitor(const RecoveryConfig& config) : config_(config) { config_.validate(); }

double RecoveryMonitor::median_score() const {
  if (scores_.empty()) return 0.0;
  std::vector<double> s(scores_.begin(), scores_.end());
  const auto mid = s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2);
  std::nth_element(s.begin(), mid, s.end());
  return *mid;
}

bool RecoveryMonitor::poor(double score, const Eigen::Isometry3d& step, double dt_s) const {
  if (!config_.enabled) return false;
  if (!(score >= config_.min_score)) return true;
  if (!scores_.empty() && score < config_.min_relative_score * median_score()) return true;
  if (dt_s > 0.0) {
    if (step.translation().norm() / dt_s > config_.max_speed_mps) return true;
    if (rotation_angle_rad(step.linear()) / kDeg / dt_s > config_.max_turn_rate_dps) return true;
  }
  return false;
}

void RecoveryMonitor::accept(double score) {
  scores_.push_back(score);
  while (scores_.size() > static_cast<std::size_t>(config_.window)) scores_.pop_front();
}

std::vector<Eigen::Isometry3d> RecoveryMonitor::starts(const Eigen::Isometry3d& predicted,
                                                       const Eigen::Isometry3d& last) const {
  std::vector<Eigen::Isometry3d> out;
  static constexpr double kYawOffsetsDeg[] = {0, 15, -15, 30, -30, 45, -45, 60, -60, 90, -90, 135, -135, 180};
  for (const Eigen::Isometry3d* base : {&predicted, &last}) {
    for (const double deg : kYawOffsetsDeg) {
      Eigen::Isometry3d s = *base;
      s.linear() =
          base->linear() * Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      out.push_back(s);
    }
  }
  // The prediction itself first.
  std::stable_partition(out.begin(), out.end(),
                        [&](const Eigen::Isometry3d& s) { return s.isApprox(predicted); });
  return out;
}

}  // namespace arbor::frontend
