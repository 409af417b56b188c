#include "arbor/frontend/mapping.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "arbor/core/se3.hpp"
#include "arbor/core/voxel_grid.hpp"

namespace arbor::frontend {

namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("mapping.") + field + ": " + why);
}

// The finite features, one per voxel of `grid` (all of them without a grid).
void finite_downsampled(const std::vector<FeaturePoint>& features, VoxelGrid* grid,
                        std::vector<Eigen::Vector3f>& finite, std::vector<Eigen::Vector3f>& out) {
  finite.clear();
  for (const auto& f : features)
    if (f.p.allFinite()) finite.push_back(f.p);
  out.clear();
  if (!grid || finite.empty()) {
    out.swap(finite);
    return;
  }
  for (std::size_t i : grid->representatives(finite)) out.push_back(finite[i]);
}

// The scan's points rotated into world axes but still centred on the sensor: the problem then
// solves a small rotation about the sensor plus the world position, far from any gimbal lock
// whatever the heading, and the rotation does not swing points about the world origin.
std::vector<Eigen::Vector3d> rotated(const std::vector<Eigen::Vector3f>& pts, const Eigen::Matrix3d& R) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(R * p.cast<double>());
  return out;
}

std::vector<Eigen::Vector3f> to_world(const std::vector<Eigen::Vector3f>& pts, const Eigen::Isometry3d& T) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(pts.size());
  const Eigen::Isometry3f Tf = T.cast<float>();
  for (const auto& p : pts) out.push_back(Tf * p);
  return out;
}

// The map's voxels are 0.2 m (edges) and 0.4 m (surfs): a query that moved 3 cm since its last
// search almost always has the same 5 nearest map points, and LM steps after the first association
// are millimetres to centimetres. Reusing those searches removes most of the later ones.
constexpr double kMapMatchReuseM = 0.03;

}  // namespace

CorrespondenceConfig scan_to_map_edges() {
  CorrespondenceConfig c;
  c.line_neighbours = 5;
  c.line_min_eigen_ratio = 3.0;
  c.max_neighbour_dist_m = 1.0;
  c.reuse_within_m = kMapMatchReuseM;
  return c;
}

CorrespondenceConfig scan_to_map_planes() {
  CorrespondenceConfig c;
  c.plane_neighbours = 5;
  c.plane_max_point_dist_m = 0.2;
  c.plane_min_spread_ratio = 0.02;
  c.max_neighbour_dist_m = 1.0;
  c.reuse_within_m = kMapMatchReuseM;
  return c;
}

void MappingConfig::validate() const {
  edge.validate();
  planar.validate();
  robust.validate();
  lm.validate();
  local_map.validate();
  require(step_tolerance_rad > 0.0, "step_tolerance_rad", "must be > 0");
  require(step_tolerance_m > 0.0, "step_tolerance_m", "must be > 0");
  require(std::isfinite(scan_edge_leaf_m) && scan_edge_leaf_m >= 0.0, "scan_edge_leaf_m",
          "must be finite and >= 0");
  require(std::isfinite(scan_surf_leaf_m) && scan_surf_leaf_m >= 0.0, "scan_surf_leaf_m",
          "must be finite and >= 0");
  require(min_features >= 0, "min_features", "must be >= 0");
  require(std::isfinite(keyframe_distance_m) && keyframe_distance_m >= 0.0, "keyframe_distance_m",
          "must be finite and >= 0");
  require(std::isfinite(keyframe_angle_rad) && keyframe_angle_rad >= 0.0, "keyframe_angle_rad",
          "must be finite and >= 0");
}

ScanToMapMapping::ScanToMapMapping(const MappingConfig& config) : config_(config), map_(config.local_map) {
  config_.validate();
  if (config_.scan_edge_leaf_m > 0.0) edge_grid_ = std::make_unique<VoxelGrid>(config_.scan_edge_leaf_m);
  if (config_.scan_surf_leaf_m > 0.0) surf_grid_ = std::make_unique<VoxelGrid>(config_.scan_surf_leaf_m);
}

ScanToMapMapping::~ScanToMapMapping() = default;
ScanToMapMapping::ScanToMapMapping(ScanToMapMapping&&) noexcept = default;
ScanToMapMapping& ScanToMapMapping::operator=(ScanToMapMapping&&) noexcept = default;

void ScanToMapMapping::reset() {
  map_.clear();
  has_keyframe_ = false;
  last_keyframe_ = Eigen::Isometry3d::Identity();
}

bool MappingConfig::is_keyframe_step(const Eigen::Isometry3d& since_last) const {
  return since_last.translation().norm() > keyframe_distance_m ||
         rotation_angle_rad(since_last.linear()) > keyframe_angle_rad;
}

bool ScanToMapMapping::is_new_keyframe(const Eigen::Isometry3d& T) const {
  return !has_keyframe_ || config_.is_keyframe_step(last_keyframe_.inverse() * T);
}

void ScanToMapMapping::add_keyframe(const Eigen::Isometry3d& T) {
  MapKeyframe k;
  k.T_world_lidar = T;
  k.edges = to_world(scan_edges_, T);
  k.surfs = to_world(scan_surfs_, T);
  map_.add_keyframe(std::move(k));
  has_keyframe_ = true;
  last_keyframe_ = T;
}

bool ScanToMapMapping::align(const Eigen::Isometry3d& predicted, MappingResult& r) const {
  const Eigen::Matrix3d R_pred = predicted.linear();
  const auto edge_source = rotated(scan_edges_, R_pred);
  const auto surf_source = rotated(scan_surfs_, R_pred);
  FeatureAlignmentProblem::Inputs in;
  in.edge_source = &edge_source;
  in.edge_target = &map_.edge_tree();
  in.plane_source = &surf_source;
  in.plane_target = &map_.surf_tree();
  Vector6d x0 = Vector6d::Zero();
  x0.tail<3>() = predicted.translation();
  FeatureAlignmentProblem problem(in, config_.edge, config_.planar, config_.robust, x0, {0, 1, 2, 3, 4, 5});
  Eigen::VectorXd x = problem.active_part(x0);
  const LmResult lm = solve_lm(
      problem, x, pose_step_tolerance(config_.step_tolerance_rad, config_.step_tolerance_m), config_.lm);

  r.iterations = lm.iterations;
  r.correspondences = lm.residuals;
  r.edge_matches = static_cast<int>(problem.edge_matches().size());
  r.plane_matches = static_cast<int>(problem.plane_matches().size());
  const std::size_t scan_points = scan_edges_.size() + scan_surfs_.size();
  r.score = scan_points == 0
                ? 0.0
                : static_cast<double>(r.edge_matches + r.plane_matches) / static_cast<double>(scan_points);
  r.degenerate = lm.degenerate;
  if (lm.residuals < config_.lm.min_residuals || lm.residuals < config_.min_features / 2 || !x.allFinite()) {
    r.warning = "mapping: " + std::to_string(lm.residuals) + " map correspondences (" + lm.stop_reason +
                "), kept the prediction";
    return false;
  }
  const Eigen::Isometry3d delta = pose_from_params(problem.full(x));
  r.T_world_lidar.linear() = orthonormalise(delta.linear() * R_pred);
  r.T_world_lidar.translation() = delta.translation();
  r.registered = true;
  r.converged = lm.converged;
  if (r.degenerate)
    r.warning = "mapping: degenerate scan-to-map geometry, weak directions kept at the prediction";
  return true;
}

MappingResult ScanToMapMapping::register_scan(const FeatureSet& features, const Eigen::Isometry3d& predicted,
                                              RetryContext* retry) {
  if (!predicted.matrix().allFinite()) throw std::invalid_argument("ScanToMapMapping: non-finite prediction");
  finite_downsampled(features.less_sharp, edge_grid_.get(), finite_, scan_edges_);
  finite_downsampled(features.less_flat, surf_grid_.get(), finite_, scan_surfs_);

  MappingResult r;
  r.T_world_lidar = predicted;
  const int scan_points = static_cast<int>(scan_edges_.size() + scan_surfs_.size());
  if (!has_keyframe_) {
    r.registered = scan_points >= config_.min_features;
    r.converged = r.registered;
    if (!r.registered) r.warning = "mapping: too few features for the first keyframe";
    return r;
  }
  if (scan_points < config_.min_features) {
    r.warning = "mapping: too few features (" + std::to_string(scan_points) + " < " +
                std::to_string(config_.min_features) + "), kept the prediction";
    return r;
  }
  const bool ok = align(predicted, r);
  const bool poor =
      retry != nullptr && retry->monitor != nullptr &&
      (!ok || retry->monitor->poor(r.score, retry->last_pose.inverse() * r.T_world_lidar, retry->dt_s));
  if (!poor) return r;
  r.retried = true;
  const std::vector<Eigen::Isometry3d> starts = retry->monitor->starts(predicted, retry->last_pose);
  double bar = r.registered ? retry->monitor->better_than(r.score) : 0.0;
  for (std::size_t k = 1; k < starts.size(); ++k) {
    MappingResult c;
    c.T_world_lidar = starts[k];
    if (align(starts[k], c) && c.score > bar && (!r.registered || c.score > r.score)) {
      bar = c.score;
      r = c;
      r.retried = true;
      r.recovered = true;
    }
  }
  if (r.recovered)
    r.warning = "mapping: a poor solution from the prediction; another start scored better (fast motion?)";
  return r;
}

void ScanToMapMapping::commit(MappingResult& r, RecoveryMonitor* monitor) {
  const std::size_t scan_points = scan_edges_.size() + scan_surfs_.size();
  if (!has_keyframe_) {
    if (scan_points > 0) {
      add_keyframe(r.T_world_lidar);
      r.is_keyframe = true;
    }
    return;
  }
  if (!r.registered) return;
  if (monitor != nullptr) monitor->accept(r.score);
  if (is_new_keyframe(r.T_world_lidar)) {
    add_keyframe(r.T_world_lidar);
    r.is_keyframe = true;
  }
}

MappingResult ScanToMapMapping::process(const FeatureSet& features, const Eigen::Isometry3d& predicted,
                                        RetryContext* retry) {
  MappingResult r = register_scan(features, predicted, retry);
  commit(r, retry != nullptr ? retry->monitor : nullptr);
  return r;
}

}  // namespace arbor::frontend
