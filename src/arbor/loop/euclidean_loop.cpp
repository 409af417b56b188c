#include "arbor/loop/euclidean_loop.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace arbor::loop {

void EuclideanLoopConfig::validate() const {
  auto require = [](bool ok, const char* field, const char* why) {
    if (!ok) throw std::invalid_argument(std::string("euclidean_loop.") + field + ": " + why);
  };
  require(std::isfinite(radius_m) && radius_m > 0.0, "radius_m", "must be finite and > 0");
  require(std::isfinite(min_age_s) && min_age_s >= 0.0, "min_age_s", "must be finite and >= 0");
  require(rebuild_every >= 1, "rebuild_every", "must be >= 1");
}

EuclideanLoopDetector::EuclideanLoopDetector(const EuclideanLoopConfig& config) : config_(config) {
  config_.validate();
}

std::size_t EuclideanLoopDetector::add(const Eigen::Vector3d& position, double stamp_s) {
  if (!position.allFinite() || !std::isfinite(stamp_s))
    throw std::invalid_argument("EuclideanLoopDetector::add: non-finite position or stamp");
  if (!stamps_.empty() && stamp_s < stamps_.back())
    throw std::invalid_argument("EuclideanLoopDetector::add: stamp goes back in time");
  positions_.push_back(position);
  stamps_.push_back(stamp_s);
  if (positions_.size() % static_cast<std::size_t>(config_.rebuild_every) == 0) {
    std::vector<Eigen::Vector3f> pts;
    pts.reserve(positions_.size());
    for (const auto& p : positions_) pts.push_back(p.cast<float>());
    tree_ = KdTree3f(std::move(pts));
  }
  return positions_.size() - 1;
}

std::optional<LoopCandidate> EuclideanLoopDetector::best_match(std::size_t id, double radius_m) const {
  if (id >= positions_.size()) throw std::out_of_range("EuclideanLoopDetector: no keyframe with this id");
  const double radius = radius_m < 0.0 ? config_.radius_m : radius_m;
  const double latest = stamps_[id] - config_.min_age_s;
  std::optional<LoopCandidate> best;
  auto consider = [&](std::size_t i) {
    if (i >= id || stamps_[i] > latest) return;
    const double d = (positions_[i] - positions_[id]).norm();
    if (d > radius) return;
    if (!best || d < best->distance || (d == best->distance && i < best->match))
      best = LoopCandidate{id, i, d, 0, 0.0};
  };
  for (const Neighbour& n :
       tree_.radius_search(positions_[id].cast<float>(), static_cast<float>(radius) + 1e-3f))
    consider(n.index);
  for (std::size_t i = tree_.size(); i < positions_.size(); ++i) consider(i);
  return best;
}

}  // namespace arbor::loop
