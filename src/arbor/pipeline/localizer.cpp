#include "arbor/pipeline/localizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "arbor/core/se3.hpp"
#include "arbor/core/voxel_grid.hpp"
#include "arbor/frontend/deskew.hpp"
#include "arbor/loop/scan_context.hpp"
#include "arbor/pipeline/loop_closer.hpp"
#include "arbor/registration/ndt_icp.hpp"

namespace arbor::pipeline {

namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("localizer.") + field + ": " + why);
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

bool Localizer::small_step(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to) const {
  const Eigen::Isometry3d step = from.inverse() * to;
  return step.translation().norm() <= config_.max_correction_m &&
         rotation_angle_rad(step.linear()) <= config_.max_correction_rad;
}

const char* to_string(LocalizerStatus status) {
  switch (status) {
    case LocalizerStatus::Relocalising:
      return "relocalising";
    case LocalizerStatus::Tracking:
      return "tracking";
    case LocalizerStatus::Lost:
      return "lost";
  }
  return "?";
}

registration::NdtIcpConfig LocalizerConfig::relocalisation_defaults() {
  registration::NdtIcpConfig c = SlamConfig::default_ndt_icp();
  c.correlative.window_x_m = 2.5;
  c.correlative.window_y_m = 2.5;
  return c;
}

void LocalizerConfig::validate() const {
  relocalisation.validate();
  slam.validate();
  tracking.validate();
  require(ring_key_candidates >= 1, "ring_key_candidates", "must be >= 1");
  require(registered_candidates >= 1, "registered_candidates", "must be >= 1");
  require(max_context_distance > 0.0 && max_context_distance <= 1.0, "max_context_distance",
          "must be in (0, 1]");
  require(candidate_radius_m > 0.0 && std::isfinite(candidate_radius_m), "candidate_radius_m", "must be > 0");
  require(distinct_fix_m > 0.0 && std::isfinite(distinct_fix_m), "distinct_fix_m", "must be > 0");
  require(relocalise_every >= 1, "relocalise_every", "must be >= 1");
  require(max_fix_offset_m > 0.0 && std::isfinite(max_fix_offset_m), "max_fix_offset_m", "must be > 0");
  require(confirm_m > 0.0 && confirm_rad > 0.0, "confirm", "must be > 0");
  require(max_correction_m > 0.0 && max_correction_rad > 0.0, "max_correction", "must be > 0");
  require(min_score_ratio >= 0.0 && min_score_ratio < 1.0, "min_score_ratio", "must be in [0, 1)");
  require(lost_after >= 1, "lost_after", "must be >= 1");
  require(search_lost_after_s > 0.0, "search_lost_after_s", "must be > 0");
  require(min_fix_map_score >= 0.0 && min_fix_map_score < 1.0, "min_fix_map_score", "must be in [0, 1)");
  require(min_track_map_score >= 0.0 && min_track_map_score < 1.0, "min_track_map_score",
          "must be in [0, 1)");
}

Localizer::Localizer(const io::MapBundle& map, const LocalizerConfig& config)
    : config_(config), frontend_(config.slam.frontend) {
  config_.validate();
  if (map.keyframes.empty()) throw std::invalid_argument("Localizer: the map has no keyframes");
  tracker_ = std::make_unique<frontend::DenseOdometry>(
      config_.tracking, config_.slam.frontend.sensor.min_range_m, config_.slam.frontend.sensor.max_range_m);
  // The prior map: every keyframe at its optimised pose, thinned as the dense front end's map is.
  std::vector<Eigen::Vector3f> world;
  for (const io::BundleKeyframe& k : map.keyframes) {
    keyframe_poses_.push_back(k.T_map_lidar);
    contexts_.push_back(k.context);
    keyframe_clouds_.push_back(voxel_centroids(k.cloud.points, config_.slam.registration_leaf_m));
    const Eigen::Isometry3f T = k.T_map_lidar.cast<float>();
    for (const Eigen::Vector3f& p : k.cloud.points) world.push_back(T * p);
  }
  std::vector<Eigen::Vector3d> thinned;
  for (const Eigen::Vector3f& p : voxel_centroids(world, config_.tracking.map_leaf_m))
    thinned.push_back(p.cast<double>());
  tracker_->add_prior_map(thinned);
  // The map's own score: its keyframes' share on its upright surfaces at their poses (evenly
  // through the map), the reference a fix's score is judged against.
  std::vector<double> own;
  const std::size_t step = std::max<std::size_t>(1, map.keyframes.size() / 20);
  for (std::size_t k = 0; k < map.keyframes.size(); k += step) {
    const frontend::DenseResult d =
        tracker_->register_scan(map.keyframes[k].cloud, map.keyframes[k].T_map_lidar);
    if (d.registered) own.push_back(d.score);
  }
  map_score_ = median_of(own);
}
Localizer::~Localizer() = default;
Localizer::Localizer(Localizer&&) noexcept = default;
Localizer& Localizer::operator=(Localizer&&) noexcept = default;

void Localizer::set_initial_pose(const Eigen::Isometry3d& T_map_lidar) {
  initial_pose_ = true;
  initial_T_map_lidar_ = T_map_lidar;
}

std::vector<Eigen::Vector3f> Localizer::map_around(const Eigen::Vector3d& centre) const {
  std::vector<Eigen::Vector3f> merged;
  const double r2 = config_.candidate_radius_m * config_.candidate_radius_m;
  for (std::size_t k = 0; k < keyframe_poses_.size(); ++k) {
    if ((keyframe_poses_[k].translation() - centre).head<2>().squaredNorm() > r2) continue;
    const Eigen::Isometry3f T = keyframe_poses_[k].cast<float>();
    for (const Eigen::Vector3f& p : keyframe_clouds_[k]) merged.push_back(T * p);
  }
  return voxel_centroids(merged, config_.slam.registration_leaf_m);
}

bool Localizer::relocalise(const PointCloud& scan, const Eigen::Isometry3d& T_odom_lidar,
                           LocalizerFrame& out) {
  const loop::ScanContext query = loop::make_scan_context(scan.points, config_.slam.scan_context.descriptor);
  // Stage 1: the nearest ring keys (ties: the lower id), then every column shift (a relocalising
  // robot may face any way).
  std::vector<std::pair<double, std::size_t>> by_ring;
  for (std::size_t k = 0; k < contexts_.size(); ++k)
    if (contexts_[k].ring_key.size() == query.ring_key.size())
      by_ring.emplace_back((contexts_[k].ring_key - query.ring_key).squaredNorm(), k);
  const std::size_t n =
      std::min<std::size_t>(by_ring.size(), static_cast<std::size_t>(config_.ring_key_candidates));
  std::partial_sort(by_ring.begin(), by_ring.begin() + static_cast<std::ptrdiff_t>(n), by_ring.end());
  struct Proposal {
    double distance;
    std::size_t keyframe;
    double yaw_rad;
  };
  std::vector<Proposal> proposals;
  for (std::size_t i = 0; i < n; ++i) {
    const loop::ScanContextMatch m = loop::match_scan_contexts(query, contexts_[by_ring[i].second], 0.5);
    if (m.distance <= config_.max_context_distance)
      proposals.push_back({m.distance, by_ring[i].second, m.yaw_rad});
  }
  std::stable_sort(proposals.begin(), proposals.end(),
                   [](const Proposal& a, const Proposal& b) { return a.distance < b.distance; });
  if (proposals.empty()) {
    out.note = "no map keyframe looks like this scan";
    return false;
  }
  const std::vector<Eigen::Vector3f> source = keyframe_cloud(scan, config_.slam.registration_leaf_m).points;
  // Stage 2: each distinct candidate place registered (NDT-ICP from the descriptor's yaw, then on
  // the whole prior map), scored by the share of the scan on the map's upright surfaces. The
  // registration's own fitness does not tell a row's aliases apart (in the orchard a place 10 m
  // along a row scored 0.033 m^2 against the true one's 0.044); that share does (0.09 against 0.17).
  struct Fix {
    double score;
    Eigen::Isometry3d T_map_lidar;
  };
  std::vector<Fix> fixes;
  std::vector<Eigen::Vector3d> tried;
  for (const Proposal& p : proposals) {
    if (static_cast<int>(tried.size()) >= config_.registered_candidates) break;
    const Eigen::Vector3d at = keyframe_poses_[p.keyframe].translation();
    bool near_tried = false;
    for (const Eigen::Vector3d& t : tried)
      near_tried = near_tried || (t - at).norm() < config_.distinct_fix_m;
    if (near_tried) continue;
    tried.push_back(at);
    const Eigen::Isometry3d guess = keyframe_poses_[p.keyframe] *
                                    Eigen::Isometry3d(Eigen::AngleAxisd(p.yaw_rad, Eigen::Vector3d::UnitZ()));
    const registration::RegistrationResult r =
        registration::ndt_icp_align(source, map_around(at), guess, config_.relocalisation);
    ++out.relocalise_tries;
    const bool near_keyframe =
        (r.T_target_source.translation() - at).head<2>().norm() <= config_.max_fix_offset_m;
    if (!registration::accepted(r, config_.relocalisation) || !near_keyframe) continue;
    const frontend::DenseResult d = tracker_->register_scan(scan, r.T_target_source);
    if (!d.registered) continue;
    if (!small_step(r.T_target_source, d.T_world_lidar)) continue;
    if (d.score < config_.min_fix_map_score * map_score_) continue;
    fixes.push_back({d.score, d.T_world_lidar});
  }
  if (fixes.empty()) {
    out.note = "no candidate place registers and fits the map well enough";
    return false;
  }
  std::stable_sort(fixes.begin(), fixes.end(), [](const Fix& a, const Fix& b) { return a.score > b.score; });
  for (std::size_t i = 1; i < fixes.size(); ++i)
    if ((fixes[i].T_map_lidar.translation() - fixes[0].T_map_lidar.translation()).norm() >
            config_.distinct_fix_m &&
        fixes[0].score < config_.min_fix_score_ratio * fixes[i].score) {
      out.note = "ambiguous: two places fit the scan about as well";
      return false;
    }
  // Taken when an earlier try found the same correction; else it waits for the next try.
  const Eigen::Isometry3d T_map_odom = fixes[0].T_map_lidar * T_odom_lidar.inverse();
  bool confirmed = false;
  if (pending_T_map_odom_) {
    const Eigen::Isometry3d diff = pending_T_map_odom_->inverse() * T_map_odom;
    confirmed = diff.translation().norm() <= config_.confirm_m &&
                rotation_angle_rad(diff.linear()) <= config_.confirm_rad;
  }
  pending_T_map_odom_ = T_map_odom;
  if (!confirmed) {
    out.note = "a fix, waiting for the next try to confirm it";
    return false;
  }
  pending_T_map_odom_.reset();
  T_map_odom_ = T_map_odom;
  recent_scores_.assign(1, fixes[0].score);
  out.T_map_lidar = fixes[0].T_map_lidar;
  out.score = fixes[0].score;
  out.fixed_here = true;
  return true;
}

bool Localizer::track(const PointCloud& scan, const Eigen::Isometry3d& T_odom_lidar, LocalizerFrame& out) {
  const Eigen::Isometry3d predicted = T_map_odom_ * T_odom_lidar;
  const frontend::DenseResult d = tracker_->register_scan(scan, predicted);
  const double usual = median_of(recent_scores_);
  out.score = d.score;
  if (!d.registered) {
    out.note = "the scan does not register on the map";
    return false;
  }
  if (!small_step(predicted, d.T_world_lidar)) {
    out.note = "the map registration disagrees with the odometry";
    return false;
  }
  if (d.score < config_.min_score_ratio * usual || d.score < config_.min_track_map_score * map_score_) {
    out.note = "the scan no longer fits the map";
    return false;
  }
  T_map_odom_ = d.T_world_lidar * T_odom_lidar.inverse();
  recent_scores_.push_back(d.score);
  if (recent_scores_.size() > 20) recent_scores_.erase(recent_scores_.begin());
  out.T_map_lidar = d.T_world_lidar;
  return true;
}

LocalizerFrame Localizer::process(const PointCloud& scan) {
  const auto start = std::chrono::steady_clock::now();
  // The front end's odometry: the motion prior in its own frame.
  LocalizerFrame out = process(scan, frontend_.process(scan).T_world_lidar);
  out.ms = ms_since(start);
  return out;
}

LocalizerFrame Localizer::process(const PointCloud& scan, const Eigen::Isometry3d& T_odom_lidar) {
  const auto start = std::chrono::steady_clock::now();
  LocalizerFrame out;
  out.stamp_s = scan.stamp_s;
  out.T_odom_lidar = T_odom_lidar;
  const std::size_t index = scans_++;
  if (have_pose_) {
    if (track(scan, T_odom_lidar, out)) {
      poor_ = 0;
      out.status = LocalizerStatus::Tracking;
    } else {
      out.status = LocalizerStatus::Lost;
      if (++poor_ >= config_.lost_after) {
        have_pose_ = false;
        tried_ = false;
      }
    }
    out.ms = ms_since(start);
    return out;
  }
  if (!searching_) {
    searching_ = true;
    search_since_s_ = scan.stamp_s;
  }
  const bool long_search = scan.stamp_s - search_since_s_ >= config_.search_lost_after_s;
  out.status = poor_ > 0 || long_search ? LocalizerStatus::Lost : LocalizerStatus::Relocalising;
  if (initial_pose_) {
    initial_pose_ = false;
    T_map_odom_ = initial_T_map_lidar_ * T_odom_lidar.inverse();
    recent_scores_.clear();
    const frontend::DenseResult d = tracker_->register_scan(scan, initial_T_map_lidar_);
    if (d.registered && small_step(initial_T_map_lidar_, d.T_world_lidar) &&
        d.score >= config_.min_fix_map_score * map_score_) {
      T_map_odom_ = d.T_world_lidar * T_odom_lidar.inverse();
      recent_scores_.assign(1, d.score);
      have_pose_ = true;
      searching_ = false;
      poor_ = 0;
      out.status = LocalizerStatus::Tracking;
      out.T_map_lidar = d.T_world_lidar;
      out.score = d.score;
      out.fixed_here = true;
      out.ms = ms_since(start);
      return out;
    }
    out.note = "the initial pose does not register on the map";
  }
  const bool due = !tried_ || index - last_try_ >= static_cast<std::size_t>(config_.relocalise_every);
  if (due) {
    tried_ = true;
    last_try_ = index;
    if (relocalise(scan, T_odom_lidar, out)) {
      have_pose_ = true;
      searching_ = false;
      poor_ = 0;
      out.status = LocalizerStatus::Tracking;
    }
  }
  out.ms = ms_since(start);
  return out;
}

}  // namespace arbor::pipeline
