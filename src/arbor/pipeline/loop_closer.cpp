#include "arbor/pipeline/loop_closer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <utility>

#include "arbor/backend/pose_graph_optimizer.hpp"
#include "arbor/core/voxel_grid.hpp"
#include "arbor/loop/scan_context.hpp"
#include "arbor/loop/scan_context_database.hpp"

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

Eigen::Isometry3d yaw_rotation(double yaw_rad) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

}  // namespace

PointCloud keyframe_cloud(const PointCloud& scan, double leaf_m, std::size_t max_points) {
  // One grid per thread, kept between calls: a fresh one spent three quarters of its time faulting
  // in new pages for its tables (15 ms instead of 3.5 for a 64-beam scan).
  thread_local std::unique_ptr<VoxelGrid> grid;
  if (!grid || grid->leaf_m() != leaf_m) grid = std::make_unique<VoxelGrid>(leaf_m);
  const PointCloud* in = &scan;
  PointCloud finite;
  const auto is_finite = [](const Eigen::Vector3f& p) { return p.allFinite(); };
  if (!std::all_of(scan.points.begin(), scan.points.end(), is_finite)) {
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (scan.points[i].allFinite()) finite.push_back_from(scan, i);
    in = &finite;
  }
  // One point per voxel, then at most max_points of them evenly through the voxels' order (the
  // order the scan first met them: its sweep).
  const std::vector<std::size_t>& voxels = grid->representatives(in->points);
  PointCloud kept;
  kept.stamp_s = scan.stamp_s;
  const std::vector<std::size_t> pick = evenly_spaced(voxels.size(), max_points);
  kept.points.reserve(pick.size());
  if (in->has_intensity()) kept.intensity.reserve(pick.size());
  for (const std::size_t i : pick) kept.push_back_from(*in, voxels[i]);
  kept.width = static_cast<std::uint32_t>(kept.size());
  kept.height = 1;
  return kept;
}

struct LoopCloser::Detectors {
  explicit Detectors(const loop::ScanContextSearchConfig& c) : scan_context(c) {}
  loop::ScanContextDatabase scan_context;
};

LoopCloser::LoopCloser(const SlamConfig& config) : config_(config) {
  config_.validate();
  // The pose graph is solved on this thread alone: Ceres sums per-thread costs in an order that
  // depends on scheduling, and loop closure must give the same graph on every run.
  config_.optimizer.threads = 1;
  online_optimizer_ = config_.online_optimizer();
  loop::ScanContextSearchConfig sc = config_.scan_context;
  sc.exclude_recent_s = std::max(sc.exclude_recent_s, config_.min_loop_age_s);
  detectors_ = std::make_unique<Detectors>(sc);
}
LoopCloser::~LoopCloser() = default;
LoopCloser::LoopCloser(LoopCloser&&) noexcept = default;
LoopCloser& LoopCloser::operator=(LoopCloser&&) noexcept = default;

void LoopCloser::prepare(LoopJob& job) const {
  if (job.cloud) return;
  if (!job.scan) throw std::invalid_argument("LoopCloser: a job without its scan");
  const auto start = std::chrono::steady_clock::now();
  job.cloud = std::make_shared<const CompactCloud>(
      keyframe_cloud(*job.scan, config_.keyframe_leaf_m, config_.keyframe_max_points));
  // Every mode: the descriptor is also what a map bundle keeps for relocalisation.
  job.context = loop::make_scan_context(job.scan->points, detectors_->scan_context.config().descriptor);
  job.scan.reset();
  job.prepare_ms = ms_since(start);
}

LoopOutcome LoopCloser::process(LoopJob job) {
  const std::size_t k = keyframes_.size();
  if (job.keyframe != k) throw std::invalid_argument("LoopCloser: keyframes out of order");
  prepare(job);
  const auto start = std::chrono::steady_clock::now();
  LoopOutcome out;
  out.keyframe = k;
  const Eigen::Isometry3d T_map_odom = correction();
  Keyframe kf;
  kf.stamp_s = job.stamp_s;
  kf.T_odom_lidar = job.T_odom_lidar;
  kf.path_m = job.path_m;
  kf.cloud = job.cloud;
  out.cloud = kf.cloud;
  graph_.add_node(k, T_map_odom * kf.T_odom_lidar, k == 0);
  if (k > 0) {
    graph_.add_edge(k - 1, k, keyframes_.back().T_odom_lidar.inverse() * kf.T_odom_lidar,
                    diagonal_information(config_.odometry_sigma_m, config_.odometry_sigma_rad),
                    backend::EdgeKind::Odometry);
  }
  keyframes_.push_back(std::move(kf));

  if (!job.context) job.context = loop::ScanContext{};
  out.context = std::make_shared<const loop::ScanContext>(*job.context);
  if (config_.detector == LoopDetectorKind::ScanContext)
    detectors_->scan_context.add(std::move(*job.context), job.stamp_s);
  std::optional<Proposal> p;
  if (config_.detector != LoopDetectorKind::None) p = propose_loop(k);
  if (p && !p->record.gated) verify_loop(p->record, p->guess);
  if (p) out.loops.push_back(p->record);
  // Injected after the detector's, each on the graph as it stood before this keyframe's loops.
  for (const InjectedLoop& injection : job.injections) out.loops.push_back(injected_loop(injection));
  out.loop_ms = job.prepare_ms + ms_since(start);

  bool added = false;
  const auto add = [&](const LoopRecord& loop) {
    if (!loop.accepted) return;
    graph_.add_edge(loop.match, loop.query, loop.T_match_query, loop_information(loop),
                    backend::EdgeKind::Loop);
    added = true;
  };
  for (const LoopRecord& loop : out.loops) add(loop);
  if (added) {
    dirty_ = true;
    const auto opt_start = std::chrono::steady_clock::now();
    if (optimize_graph(out.warnings, true))
      for (const backend::PoseNode& n : graph_.nodes()) out.poses.push_back(n.pose);
    out.optimization_ms = ms_since(opt_start);
  }
  out.T_map_lidar = graph_.node(k).pose;
  return out;
}

std::vector<Eigen::Isometry3d> LoopCloser::finish(std::vector<std::string>& warnings) {
  // Once more at the end, warm-started: cheap when the last solve converged, a retry when not.
  std::vector<Eigen::Isometry3d> poses;
  if (!dirty_) return poses;
  if (optimize_graph(warnings, false))
    for (const backend::PoseNode& n : graph_.nodes()) poses.push_back(n.pose);
  dirty_ = false;
  return poses;
}

std::optional<LoopCloser::Proposal> LoopCloser::propose_loop(std::size_t query) {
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

void LoopCloser::score_scan_context(Proposal& p, double distance, double yaw_rad) const {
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

// The detector's path for a pair it did not propose: its score and guess, the drift gate, the
// registration; or, forced, straight to the graph.
LoopRecord LoopCloser::injected_loop(const InjectedLoop& injection) const {
  if (injection.query != keyframes_.size() - 1 || injection.match >= injection.query)
    throw std::invalid_argument("slam.inject: a candidate for another keyframe, or a match not older");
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

void LoopCloser::verify_loop(LoopRecord& loop, const Eigen::Isometry3d& guess) const {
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
  loop.starts = r.starts;
  loop.T_match_query = r.T_target_source;
  loop.registration_ms = ms_since(start);
}

backend::Matrix6d LoopCloser::loop_information(const LoopRecord& loop) const {
  // LeGO-LOAM (mapOptimization.cpp): the constraint's noise is Variances(fitness) on all six axes.
  // A forced edge has no registration, hence no fitness: it gets the fixed sigmas.
  if (config_.loop_variance_from_fitness && loop.registered && std::isfinite(loop.fitness) &&
      loop.fitness > 0.0)
    return backend::Matrix6d::Identity() / loop.fitness;
  return diagonal_information(config_.loop_sigma_m, config_.loop_sigma_rad);
}

std::vector<Eigen::Vector3f> LoopCloser::submap(std::size_t centre, std::size_t first,
                                                std::size_t last) const {
  std::vector<Eigen::Vector3f> merged;
  const Eigen::Isometry3d T_centre_odom = keyframes_[centre].T_odom_lidar.inverse();
  for (std::size_t j = first; j <= last; ++j) {
    const Eigen::Isometry3f T = (T_centre_odom * keyframes_[j].T_odom_lidar).cast<float>();
    const CompactCloud& c = *keyframes_[j].cloud;
    for (std::size_t i = 0; i < c.size(); ++i) merged.push_back(T * c.point(i));
  }
  return voxel_centroids(merged, config_.registration_leaf_m);
}

bool LoopCloser::optimize_graph(std::vector<std::string>& warnings, bool online) {
  // Online, the newest keyframes only, to a looser tolerance: what the correction of the newest
  // keyframe needs. The nodes are in keyframe order, so position = keyframe index.
  const auto window = static_cast<std::size_t>(config_.online_window_keyframes);
  const std::size_t n = graph_.size();
  const std::size_t first_free = online && window > 0 && n > window ? n - window : 0;
  const backend::OptimizationSummary s =
      backend::optimize_recent(graph_, first_free, online ? online_optimizer_ : config_.optimizer);
  ++optimizations_;
  // Online, running out of iterations is not worth a warning: the final solve finishes the job.
  if (!s.converged && !online) warnings.push_back("pose graph: " + s.message);
  return true;
}

Eigen::Isometry3d LoopCloser::correction() const {
  if (keyframes_.empty()) return Eigen::Isometry3d::Identity();
  const std::size_t k = keyframes_.size() - 1;
  return graph_.node(k).pose * keyframes_[k].T_odom_lidar.inverse();
}

}  // namespace arbor::pipeline
