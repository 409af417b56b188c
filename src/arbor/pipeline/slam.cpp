#include "arbor/pipeline/slam.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

#include "arbor/core/voxel_grid.hpp"

namespace arbor::pipeline {

namespace {

constexpr double kMapTile_m = 32.0;  ///< side of the tiles the map is built in (Slam::map_tiles)

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Slam::Slam(const SlamConfig& config) : config_(config), frontend_((config.validate(), config.frontend)) {
  loop_worker_ = std::make_unique<LoopWorker>(config_, config_.schedule.background);
}
Slam::~Slam() = default;
Slam::Slam(Slam&&) noexcept = default;
Slam& Slam::operator=(Slam&&) noexcept = default;

SlamFrameResult Slam::process(const PointCloud& scan) {
  SlamFrameResult out;
  out.frontend = frontend_.process(scan);
  const std::size_t frame = frames_.size();
  out.is_keyframe = out.frontend.is_keyframe || keyframes_.empty();
  // The keyframe keeps the scan as the front end registered it (deskewed when it was): its pose
  // refers to that cloud.
  if (out.is_keyframe) add_keyframe(frontend_.last_scan(scan), frame, out.frontend);
  apply_outcomes(keyframes_.size(), out);
  frames_.push_back({out.frontend.stamp_s, out.frontend.T_world_lidar, keyframes_.size() - 1});
  out.T_map_lidar = correction() * out.frontend.T_world_lidar;
  return out;
}

void Slam::add_keyframe(const PointCloud& scan, std::size_t frame, const frontend::FrontendResult& r) {
  const std::size_t k = keyframes_.size();
  Keyframe kf;
  kf.frame = frame;
  kf.stamp_s = r.stamp_s;
  kf.T_odom_lidar = r.T_world_lidar;
  if (k > 0) {
    const Keyframe& prev = keyframes_.back();
    kf.path_m = prev.path_m + (prev.T_odom_lidar.translation() - kf.T_odom_lidar.translation()).norm();
  }
  keyframes_.push_back(kf);
  LoopJob job;
  job.keyframe = k;
  job.stamp_s = kf.stamp_s;
  job.T_odom_lidar = kf.T_odom_lidar;
  job.path_m = kf.path_m;
  job.scan = std::make_shared<const PointCloud>(scan);
  // On this thread: the generator may read keyframes().
  job.injections = injections(k);
  loop_worker_->submit(std::move(job));
}

void Slam::apply_outcomes(std::size_t keyframes_added, SlamFrameResult& out) {
  const auto delay = static_cast<std::size_t>(config_.schedule.apply_delay_keyframes);
  if (config_.schedule.live) {
    while (std::optional<LoopOutcome> o = loop_worker_->poll()) apply(std::move(*o), out);
    return;
  }
  // Keyframe j's outcome is due once keyframe j + delay is in, whatever the timing.
  while (poses_.size() + delay < keyframes_added) {
    if (std::optional<LoopOutcome> o = loop_worker_->poll()) {
      apply(std::move(*o), out);
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    LoopOutcome late = loop_worker_->next();
    out.loop_wait_ms += ms_since(start);
    apply(std::move(late), out);
  }
}

void Slam::apply(LoopOutcome o, SlamFrameResult& out) {
  const std::size_t k = o.keyframe;
  if (k != poses_.size()) throw std::logic_error("Slam: loop outcomes out of order");
  keyframes_[k].cloud = std::move(o.cloud);
  keyframes_[k].context = std::move(o.context);
  if (!o.poses.empty()) poses_.assign(o.poses.begin(), o.poses.begin() + static_cast<std::ptrdiff_t>(k));
  poses_.push_back(o.T_map_lidar);
  for (LoopRecord& l : o.loops) {
    loops_.push_back(l);
    out.loops.push_back(std::move(l));
  }
  ++out.applied_keyframes;
  out.loop_ms += o.loop_ms;
  out.optimization_ms += o.optimization_ms;
  loop_totals_.loop_ms += o.loop_ms;
  loop_totals_.optimization_ms += o.optimization_ms;
  loop_totals_.slowest_keyframe_ms =
      std::max(loop_totals_.slowest_keyframe_ms, o.loop_ms + o.optimization_ms);
  for (std::string& w : o.warnings) out.frontend.warnings.push_back(std::move(w));
}

std::vector<InjectedLoop> Slam::injections(std::size_t query) const {
  std::vector<InjectedLoop> out = fixed_injections(config_.inject, query);
  if (config_.inject.generator) {
    for (const InjectedLoop& l : config_.inject.generator(*this, query)) {
      // The generator's pairs are checked as the fixed ones are when the config is validated.
      LoopInjectionConfig check;
      check.loops = {l};
      check.validate();
      if (l.query != query)
        throw std::invalid_argument("slam.inject.generator: a candidate for another keyframe");
      out.push_back(l);
    }
  }
  if (config_.inject.random_every == 0) return out;
  const Keyframe& q = keyframes_[query];
  std::vector<bool> eligible(query, false);
  for (std::size_t j = 0; j < query; ++j) {
    const Keyframe& m = keyframes_[j];
    eligible[j] = m.stamp_s <= q.stamp_s - config_.min_loop_age_s &&
                  (m.T_odom_lidar.translation() - q.T_odom_lidar.translation()).norm() >=
                      config_.inject.random_min_distance_m;
  }
  for (const InjectedLoop& l : random_injection(config_.inject, query, eligible)) out.push_back(l);
  return out;
}

void Slam::finish() {
  SlamFrameResult ignored;
  while (loop_worker_->pending() > 0) apply(loop_worker_->next(), ignored);
  std::vector<std::string> warnings;
  const std::vector<Eigen::Isometry3d> poses = loop_worker_->finish(warnings);
  if (!poses.empty()) poses_ = poses;
}

const backend::PoseGraph& Slam::graph() const { return loop_worker_->graph(); }
std::size_t Slam::optimizations() const { return loop_worker_->optimizations(); }

Eigen::Isometry3d Slam::keyframe_pose(std::size_t k) const {
  return k < poses_.size() ? poses_[k] : correction() * keyframes_[k].T_odom_lidar;
}

Eigen::Isometry3d Slam::correction() const {
  if (poses_.empty()) return Eigen::Isometry3d::Identity();
  const std::size_t k = poses_.size() - 1;
  return poses_[k] * keyframes_[k].T_odom_lidar.inverse();
}

Trajectory Slam::trajectory() const {
  Trajectory t;
  for (const Frame& f : frames_) {
    const Keyframe& kf = keyframes_[f.keyframe];
    t.stamps_s.push_back(f.stamp_s);
    t.poses.push_back(keyframe_pose(f.keyframe) * (kf.T_odom_lidar.inverse() * f.T_odom_lidar));
  }
  return t;
}

Trajectory Slam::odometry() const {
  Trajectory t;
  for (const Frame& f : frames_) {
    t.stamps_s.push_back(f.stamp_s);
    t.poses.push_back(f.T_odom_lidar);
  }
  return t;
}

bool Slam::map_has_intensity() const {
  // Intensity when every keyframe with points has it (an empty keyframe says nothing).
  bool intensity = false;
  for (std::size_t k = 0; k < poses_.size(); ++k) {
    const Keyframe& kf = keyframes_[k];
    if (!kf.cloud || kf.cloud->empty()) continue;
    if (!kf.cloud->has_intensity()) return false;
    intensity = true;
  }
  return intensity;
}

void Slam::map_tiles(const std::function<void(const PointCloud& tile)>& visit) const {
  // Built tile by tile: a tile (a whole number of voxels from the origin, so every voxel lies in
  // one) gathers the points of every keyframe that reaches it and is voxelised on its own. Only one
  // tile's points are ever held, where merging every keyframe first held them all (3 GB of working
  // set for the 33 M points of a 3.7 km orchard drive). The voxels are those of one voxel grid over
  // all the points, in tile order.
  const bool intensity = map_has_intensity();
  const double leaf = config_.map_leaf_m;
  const double tile = leaf * std::max(1.0, std::round(kMapTile_m / leaf));
  using TileKey = std::pair<long long, long long>;  // (y, x): row by row
  const auto tile_of = [tile](const Eigen::Vector3f& p) {
    return TileKey{static_cast<long long>(std::floor(p.y() / tile)),
                   static_cast<long long>(std::floor(p.x() / tile))};
  };
  std::map<TileKey, std::vector<std::size_t>> reach;  // tile -> the keyframes with points in it
  for (std::size_t k = 0; k < poses_.size(); ++k) {
    if (!keyframes_[k].cloud || keyframes_[k].cloud->empty()) continue;
    const Eigen::Isometry3f T = poses_[k].cast<float>();
    const CompactCloud& c = *keyframes_[k].cloud;
    TileKey lo = tile_of(T * c.point(0)), hi = lo;  // the tiles of its bounding rectangle
    for (std::size_t i = 1; i < c.size(); ++i) {
      const TileKey t = tile_of(T * c.point(i));
      lo = {std::min(lo.first, t.first), std::min(lo.second, t.second)};
      hi = {std::max(hi.first, t.first), std::max(hi.second, t.second)};
    }
    for (long long y = lo.first; y <= hi.first; ++y)
      for (long long x = lo.second; x <= hi.second; ++x) reach[{y, x}].push_back(k);
  }
  PointCloud part;
  for (const auto& [key, frames] : reach) {
    part.points.clear();
    part.intensity.clear();
    for (const std::size_t k : frames) {
      const Eigen::Isometry3f T = poses_[k].cast<float>();
      const CompactCloud& c = *keyframes_[k].cloud;
      for (std::size_t i = 0; i < c.size(); ++i) {
        const Eigen::Vector3f p = T * c.point(i);
        if (tile_of(p) != key) continue;
        part.points.push_back(p);
        if (intensity) part.intensity.push_back(c.intensity(i));
      }
    }
    if (part.points.empty()) continue;
    PointCloud voxels = voxel_downsample(part, leaf);
    voxels.width = static_cast<std::uint32_t>(voxels.size());
    voxels.height = 1;
    visit(voxels);
  }
}

PointCloud Slam::map() const {
  PointCloud merged;
  map_tiles([&merged](const PointCloud& tile) {
    merged.points.insert(merged.points.end(), tile.points.begin(), tile.points.end());
    merged.intensity.insert(merged.intensity.end(), tile.intensity.begin(), tile.intensity.end());
  });
  merged.width = static_cast<std::uint32_t>(merged.points.size());
  merged.height = 1;
  return merged;
}

}  // namespace arbor::pipeline
