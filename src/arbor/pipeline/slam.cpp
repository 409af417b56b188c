#include "arbor/pipeline/slam.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "arbor/backend/pose_graph_optimizer.hpp"
#include "arbor/core/voxel_grid.hpp"
#include "arbor/loop/scan_context.hpp"

namespace arbor::pipeline {

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

backend::Matrix6d diagonal_information(double sigma_m, double sigma_rad) {
  backend::Matrix6d info = backend::Matrix6d::Zero();
  info.diagonal() << Eigen::Vector3d::Constant(1.0 / (sigma_m * sigma_m)),
      Eigen::Vector3d::Constant(1.0 / (sigma_rad * sigma_rad));
  return info;
}

// The scan's finite points (and their intensities), voxel-downsampled.
PointCloud keyframe_cloud(const PointCloud& scan, double leaf_m) {
  PointCloud finite;
  const bool intensity = scan.has_intensity();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (!scan.points[i].allFinite()) continue;
    finite.points.push_back(scan.points[i]);
    if (intensity) finite.intensity.push_back(scan.intensity[i]);
  }
  return voxel_downsample(finite, leaf_m);
}

Eigen::Isometry3d yaw_rotation(double yaw_rad) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

}  // namespace

struct Slam::Detectors {
  explicit Detectors(const loop::ScanContextSearchConfig& c) : scan_context(c) {}
  loop::ScanContextDatabase scan_context;
};

Slam::Slam(const SlamConfig& config) : config_(config), frontend_((config.validate(), config.frontend)) {
  loop::ScanContextSearchConfig sc = config_.scan_context;
  sc.exclude_recent_s = std::max(sc.exclude_recent_s, config_.min_loop_age_s);
  detectors_ = std::make_unique<Detectors>(sc);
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
  if (out.is_keyframe) add_keyframe(frontend_.last_scan(scan), frame, out.frontend, out);
  frames_.push_back({out.frontend.stamp_s, out.frontend.T_world_lidar, keyframes_.size() - 1});
  out.T_map_lidar = correction() * out.frontend.T_world_lidar;
  return out;
}

void Slam::add_keyframe(const PointCloud& scan, std::size_t frame, const frontend::FrontendResult& r,
                        SlamFrameResult& out) {
  const std::size_t k = keyframes_.size();
  const Eigen::Isometry3d T_map_odom = correction();
  Keyframe kf;
  kf.frame = frame;
  kf.stamp_s = r.stamp_s;
  kf.T_odom_lidar = r.T_world_lidar;
  kf.cloud = keyframe_cloud(scan, config_.keyframe_leaf_m);
  if (k > 0) {
    const Keyframe& prev = keyframes_.back();
    kf.path_m = prev.path_m + (prev.T_odom_lidar.translation() - kf.T_odom_lidar.translation()).norm();
  }
  graph_.add_node(k, T_map_odom * kf.T_odom_lidar, k == 0);
  if (k > 0) {
    graph_.add_edge(k - 1, k, keyframes_.back().T_odom_lidar.inverse() * kf.T_odom_lidar,
                    diagonal_information(config_.odometry_sigma_m, config_.odometry_sigma_rad),
                    backend::EdgeKind::Odometry);
  }
  keyframes_.push_back(std::move(kf));
  if (config_.detector == LoopDetectorKind::None && config_.inject.empty()) return;
  close_loops(scan, k, out);
}

void Slam::close_loops(const PointCloud& scan, std::size_t query, SlamFrameResult& out) {
  const auto start = std::chrono::steady_clock::now();
  if (config_.detector == LoopDetectorKind::ScanContext)
    detectors_->scan_context.add(scan.points, keyframes_[query].stamp_s);
  std::optional<Proposal> p;
  if (config_.detector != LoopDetectorKind::None) p = propose_loop(query);
  if (p && !p->record.gated) verify_loop(p->record, p->guess);
  if (p) out.loop = p->record;
  // Injected after the detector's, each on the graph as it stood before this keyframe's loops.
  for (const InjectedLoop& injection : injections(query)) out.injected.push_back(injected_loop(injection));
  out.loop_ms = ms_since(start);

  bool added = false;
  const auto add = [&](const LoopRecord& loop) {
    loops_.push_back(loop);
    if (!loop.accepted) return;
    graph_.add_edge(loop.match, loop.query, loop.T_match_query,
                    diagonal_information(config_.loop_sigma_m, config_.loop_sigma_rad),
                    backend::EdgeKind::Loop);
    added = true;
  };
  if (out.loop) add(*out.loop);
  for (const LoopRecord& loop : out.injected) add(loop);
  if (!added) return;
  dirty_ = true;
  const auto opt_start = std::chrono::steady_clock::now();
  optimize_graph(out);
  out.optimization_ms = ms_since(opt_start);
}

std::optional<Slam::Proposal> Slam::propose_loop(std::size_t query) {
  const Keyframe& q = keyframes_[query];
  Proposal p;
  LoopRecord& loop = p.record;
  loop.query = query;
  loop.query_stamp_s = q.stamp_s;
  if (config_.detector == LoopDetectorKind::ScanContext) {
    const std::optional<loop::LoopCandidate> best = detectors_->scan_context.best_match(query);
    if (!best || !detectors_->scan_context.is_loop(*best)) return std::nullopt;
    loop.match = best->match;
    score_scan_context(p, best->distance, best->yaw_rad);
  } else {
    // LeGO-LOAM: the nearest old-enough keyframe to the current estimate of the query's position.
    const Eigen::Vector3d here = graph_.node(query).pose.translation();
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < query; ++j) {
      if (keyframes_[j].stamp_s > q.stamp_s - config_.min_loop_age_s) break;
      const double d = (graph_.node(j).pose.translation() - here).norm();
      if (d < best) {
        best = d;
        loop.match = j;
      }
    }
    if (!(best <= config_.euclidean_radius_m)) return std::nullopt;
    loop.distance = best;
    p.guess = graph_.node(loop.match).pose.inverse() * graph_.node(query).pose;
  }
  loop.match_stamp_s = keyframes_[loop.match].stamp_s;
  return p;
}

void Slam::score_scan_context(Proposal& p, double distance, double yaw_rad) const {
  LoopRecord& loop = p.record;
  loop.distance = distance;
  // The guess: Scan Context's yaw at the match's place.
  p.guess = yaw_rotation(yaw_rad);
  // The drift gate: the odometry against Scan Context's claim (the query at the match, turned).
  const Keyframe& q = keyframes_[loop.query];
  const Keyframe& m = keyframes_[loop.match];
  loop.gated = !loop::plausible_loop(m.T_odom_lidar.inverse() * q.T_odom_lidar, p.guess, q.path_m - m.path_m,
                                     config_.drift_gate);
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

// The detector's path for a pair it did not propose: its score and guess, the drift gate, the
// registration; or, forced, straight to the graph.
LoopRecord Slam::injected_loop(const InjectedLoop& injection) const {
  Proposal p;
  LoopRecord& loop = p.record;
  loop.query = injection.query;
  loop.match = injection.match;
  loop.query_stamp_s = keyframes_[loop.query].stamp_s;
  loop.match_stamp_s = keyframes_[loop.match].stamp_s;
  loop.injected = true;
  if (injection.force_accept) {
    loop.forced = true;
    loop.accepted = true;
    loop.T_match_query = injection.T_match_query;
    return loop;
  }
  if (config_.detector == LoopDetectorKind::ScanContext) {
    const loop::ScanContextDatabase& db = detectors_->scan_context;
    const loop::ScanContextMatch m =
        loop::match_scan_contexts(db.context(loop.query), db.context(loop.match), db.config().search_ratio);
    score_scan_context(p, m.distance, m.yaw_rad);
  } else {
    const Eigen::Isometry3d& T_map_query = graph_.node(loop.query).pose;
    const Eigen::Isometry3d& T_map_match = graph_.node(loop.match).pose;
    loop.distance = (T_map_query.translation() - T_map_match.translation()).norm();
    p.guess = T_map_match.inverse() * T_map_query;
  }
  if (!loop.gated) verify_loop(loop, p.guess);
  return loop;
}

void Slam::verify_loop(LoopRecord& loop, const Eigen::Isometry3d& guess) const {
  const auto start = std::chrono::steady_clock::now();
  const std::size_t q = loop.query, m = loop.match;
  registration::RegistrationResult r;
  if (config_.verifier == LoopVerifierKind::NdtIcp) {
    const auto span = static_cast<std::size_t>(config_.ndt_submap_keyframes);
    // Online the query has no keyframes after it: its submap reaches back twice as far.
    const auto source = submap(q, q - std::min(q, 2 * span), q);
    const auto target = submap(m, m - std::min(m, span), std::min(m + span, q - 1));
    r = registration::ndt_icp_align(source, target, guess, config_.ndt_icp);
    loop.accepted = registration::accepted(r, config_.ndt_icp);
  } else {
    const auto span = static_cast<std::size_t>(config_.lego_submap_keyframes);
    const auto source = submap(q, q, q);
    const auto target = submap(m, m - std::min(m, span), std::min(m + span, q - 1));
    r = registration::lego_icp_align(source, target, guess, config_.lego_icp);
    loop.accepted = registration::accepted(r, config_.lego_icp);
  }
  loop.registered = true;
  loop.fitness = r.fitness;
  loop.alternative_fitness = r.alternative_fitness;
  loop.T_match_query = r.T_target_source;
  loop.registration_ms = ms_since(start);
}

std::vector<Eigen::Vector3f> Slam::submap(std::size_t centre, std::size_t first, std::size_t last) const {
  std::vector<Eigen::Vector3f> merged;
  const Eigen::Isometry3d T_centre_odom = keyframes_[centre].T_odom_lidar.inverse();
  for (std::size_t j = first; j <= last; ++j) {
    const Eigen::Isometry3f T = (T_centre_odom * keyframes_[j].T_odom_lidar).cast<float>();
    for (const auto& p : keyframes_[j].cloud.points) merged.push_back(T * p);
  }
  return voxel_centroids(merged, config_.registration_leaf_m);
}

void Slam::optimize_graph(SlamFrameResult& out) {
  const backend::OptimizationSummary s = backend::optimize(graph_, config_.optimizer);
  ++optimizations_;
  if (!s.converged) out.frontend.warnings.push_back("pose graph: " + s.message);
}

void Slam::finish() {
  // Once more at the end, warm-started: cheap when the last solve converged, a retry when not.
  if (!dirty_) return;
  SlamFrameResult ignored;
  optimize_graph(ignored);
}

Eigen::Isometry3d Slam::correction() const {
  if (keyframes_.empty()) return Eigen::Isometry3d::Identity();
  const std::size_t k = keyframes_.size() - 1;
  return graph_.node(k).pose * keyframes_[k].T_odom_lidar.inverse();
}

Trajectory Slam::trajectory() const {
  Trajectory t;
  for (const Frame& f : frames_) {
    const Keyframe& kf = keyframes_[f.keyframe];
    t.stamps_s.push_back(f.stamp_s);
    t.poses.push_back(graph_.node(f.keyframe).pose * (kf.T_odom_lidar.inverse() * f.T_odom_lidar));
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

PointCloud Slam::map() const {
  PointCloud merged;
  std::size_t compacted = 0;
  // Intensity when every keyframe with points has it (an empty keyframe says nothing).
  bool intensity = false;
  for (const Keyframe& kf : keyframes_) {
    if (kf.cloud.empty()) continue;
    if (!kf.cloud.has_intensity()) {
      intensity = false;
      break;
    }
    intensity = true;
  }
  for (std::size_t k = 0; k < keyframes_.size(); ++k) {
    const Eigen::Isometry3f T = graph_.node(k).pose.cast<float>();
    const PointCloud& c = keyframes_[k].cloud;
    for (std::size_t i = 0; i < c.size(); ++i) {
      merged.points.push_back(T * c.points[i]);
      if (intensity) merged.intensity.push_back(c.intensity[i]);
    }
    // Keep the working set bounded on long runs: downsample whenever it has doubled.
    if (merged.size() > 2 * compacted + 500000) {
      merged = voxel_downsample(merged, config_.map_leaf_m);
      compacted = merged.size();
    }
  }
  return voxel_downsample(merged, config_.map_leaf_m);
}

}  // namespace arbor::pipeline
