#include "arbor/frontend/dense_odometry.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <utility>

#include "arbor/core/se3.hpp"
#include "arbor/frontend/correspondences.hpp"

namespace arbor::frontend {

namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("dense.") + field + ": " + why);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

// A correspondence with its voxel's mean and information copied in: evaluate() runs two or three
// times per association and then streams through one array instead of chasing voxels.
struct DenseMatch {
  Eigen::Vector3d source;  ///< in world axes about the sensor (see rotated_source)
  Eigen::Vector3d mean;
  Eigen::Matrix3d information;
};

// Point-to-distribution least squares over the voxel map: r = T p - mean, whitened by the voxel's
// information, a Tukey weight on its norm (a point-to-plane distance, in metres).
class DenseAlignmentProblem : public LeastSquaresProblem {
 public:
  DenseAlignmentProblem(const std::vector<Eigen::Vector3d>& source, const GaussianVoxelMap& map,
                        double gate_m, const RobustConfig& robust)
      : source_(source), map_(map), gate_m_(gate_m), robust_(robust), candidates_(source.size()) {
    loss_.kernel = robust.kernel;
    loss_.scale_m = robust.max_scale_m;
  }
  int dim() const override { return 6; }

  int associate(const Eigen::VectorXd& x) override {
    const Eigen::Isometry3d T = pose_from_params(x);
    found_.assign(source_.size(), nullptr);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, source_.size(), 256), [&](const auto& range) {
      for (std::size_t i = range.begin(); i != range.end(); ++i)
        found_[i] = map_.nearest(T * source_[i], gate_m_, candidates_[i]);
    });
    matches_.clear();
    for (std::size_t i = 0; i < source_.size(); ++i)
      if (found_[i]) matches_.push_back({source_[i], found_[i]->mean, found_[i]->information});
    rescale(x);
    return static_cast<int>(matches_.size());
  }

  /// Fixed at the widest scale (the first stage), or re-estimated at each search (the second).
  void set_adaptive(bool adaptive) {
    adaptive_ = adaptive;
    if (!adaptive) loss_.scale_m = robust_.max_scale_m;
  }

  // The kernel's scale from the median point-to-plane distance at x, clamped.
  void rescale(const Eigen::VectorXd& x) {
    if (matches_.empty() || !adaptive_) return;
    const PoseJacobian pose(x);
    distances_.resize(matches_.size());
    for (std::size_t i = 0; i < matches_.size(); ++i) {
      const Eigen::Vector3d r = pose.transform(matches_[i].source) - matches_[i].mean;
      distances_[i] = std::sqrt(std::max(0.0, r.dot(matches_[i].information * r)));
    }
    const auto mid = distances_.begin() + static_cast<std::ptrdiff_t>(distances_.size() / 2);
    std::nth_element(distances_.begin(), mid, distances_.end());
    loss_.scale_m = std::clamp(robust_.scale_per_median * *mid, robust_.min_scale_m, robust_.max_scale_m);
  }

  double evaluate(const Eigen::VectorXd& x, NormalEquations* ne) const override {
    const PoseJacobian pose(x);
    constexpr std::size_t kBlock = 512;  // fixed blocks summed in order: the same sums on any thread count
    const std::size_t blocks = (matches_.size() + kBlock - 1) / kBlock;
    std::vector<PoseNormalSum> parts(blocks);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1), [&](const auto& range) {
      for (std::size_t b = range.begin(); b != range.end(); ++b) {
        PoseNormalSum& part = parts[b];
        const std::size_t end = std::min(matches_.size(), (b + 1) * kBlock);
        for (std::size_t i = b * kBlock; i < end; ++i) {
          const DenseMatch& m = matches_[i];
          const Eigen::Vector3d r = pose.transform(m.source) - m.mean;
          const Eigen::Vector3d Wr = m.information * r;
          const double d = std::sqrt(std::max(0.0, r.dot(Wr)));
          part.cost += loss_.cost(d);
          if (!ne) continue;
          const double w = loss_.weight(d);
          if (!(w > 0.0)) continue;
          // J = [Jr | I]: the blocks of J^T W J and J^T W r without multiplying by the identity (the
          // lower-left block is the upper-right's transpose, filled once at the end).
          const Eigen::Matrix3d Jr = pose.jacobian(m.source).leftCols<3>();
          const Eigen::Matrix3d& W = m.information;
          const Eigen::Matrix3d WJr = W * Jr;
          part.H.topLeftCorner<3, 3>().noalias() += w * (Jr.transpose() * WJr);
          part.H.topRightCorner<3, 3>().noalias() += w * WJr.transpose();
          part.H.bottomRightCorner<3, 3>().noalias() += w * W;
          part.g.head<3>().noalias() += w * (Jr.transpose() * Wr);
          part.g.tail<3>().noalias() += w * Wr;
          ++part.residuals;
        }
      }
    });
    PoseNormalSum total;
    for (const PoseNormalSum& p : parts) total += p;
    total.H.bottomLeftCorner<3, 3>() = total.H.topRightCorner<3, 3>().transpose();
    if (ne) {
      ne->reset(6);
      ne->H = total.H;
      ne->g = total.g;
      ne->cost = total.cost;
      ne->residuals = total.residuals;
    }
    return total.cost;
  }

 private:
  const std::vector<Eigen::Vector3d>& source_;
  const GaussianVoxelMap& map_;
  double gate_m_;
  RobustConfig robust_;
  RobustLoss loss_;
  std::vector<double> distances_;
  bool adaptive_ = false;
  std::vector<VoxelCandidates> candidates_;  ///< per source point, valid while the map is not changed
  std::vector<const VoxelShape*> found_;
  std::vector<DenseMatch> matches_;
};

}  // namespace

LmConfig DenseConfig::dense_lm_defaults() {
  LmConfig lm;
  lm.max_iterations = 30;
  lm.reassociate_every = 1;  // a lookup is a few hash probes: re-search at every step, as ICP does
  lm.min_residuals = 10;
  return lm;
}

RobustConfig DenseConfig::dense_robust_defaults() {
  RobustConfig r;
  r.kernel = RobustKernel::Bisquare;
  r.scale_per_median = 3.0;
  r.min_scale_m = 0.1;
  r.max_scale_m = 2.0;
  return r;
}

GaussianVoxelMapConfig DenseConfig::dense_map_defaults() {
  GaussianVoxelMapConfig m;
  m.voxel_m = 0.5;
  return m;
}

void DenseConfig::validate() const {
  map.validate();
  lm.validate();
  require(positive(source_leaf_m), "source_leaf_m", "must be finite and > 0");
  require(positive(map_leaf_m) && 3.0 * map_leaf_m <= map.voxel_m, "map_leaf_m",
          "must be finite, > 0 and at most a third of map.voxel_m (a voxel on a surface must be able to take "
          "min_points points)");
  require(positive(initial_threshold_m), "initial_threshold_m", "must be finite and > 0");
  require(positive(min_threshold_m), "min_threshold_m", "must be finite and > 0");
  require(std::isfinite(min_motion_m) && min_motion_m >= 0.0, "min_motion_m", "must be finite and >= 0");
  try {
    robust.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("dense.robust: ") + e.what());
  }
  require(min_correspondences >= 6, "min_correspondences", "must be >= 6");
  require(positive(step_tolerance_rad), "step_tolerance_rad", "must be finite and > 0");
  require(positive(step_tolerance_m), "step_tolerance_m", "must be finite and > 0");
}

DenseOdometry::DenseOdometry(const DenseConfig& config, double min_range_m, double max_range_m)
    : config_(config), min_range_m_(min_range_m), max_range_m_(max_range_m), map_(config.map) {
  config_.validate();
  if (!(std::isfinite(min_range_m) && min_range_m >= 0.0 && std::isfinite(max_range_m) &&
        max_range_m > min_range_m))
    throw std::invalid_argument("DenseOdometry: the range must be finite with 0 <= min < max");
  source_grid_ = std::make_unique<VoxelGrid>(config_.source_leaf_m);
  map_grid_ = std::make_unique<VoxelGrid>(config_.map_leaf_m);
}
DenseOdometry::~DenseOdometry() = default;
DenseOdometry::DenseOdometry(DenseOdometry&&) noexcept = default;
DenseOdometry& DenseOdometry::operator=(DenseOdometry&&) noexcept = default;

double DenseOdometry::threshold_m() const {
  if (deviations_ == 0) return config_.initial_threshold_m;
  return std::max(config_.min_threshold_m, 3.0 * std::sqrt(deviation_sq_sum_ / deviations_));
}

void DenseOdometry::update_threshold(const Eigen::Isometry3d& predicted,
                                     const Eigen::Isometry3d& registered) {
  // KISS-ICP: how far a point at the far end of the range would have been misplaced by trusting the
  // prediction, over the scans that moved.
  const Eigen::Isometry3d deviation = predicted.inverse() * registered;
  const double theta = rotation_angle_rad(deviation.linear());
  const double error = 2.0 * max_range_m_ * std::sin(theta / 2.0) + deviation.translation().norm();
  deviation_sq_sum_ += error * error;
  ++deviations_;
}

void DenseOdometry::add_to_map(const std::vector<Eigen::Vector3f>& points, const Eigen::Isometry3d& T) {
  std::vector<Eigen::Vector3d> world;
  const std::vector<std::size_t>& keep = map_grid_->representatives(points);
  world.reserve(keep.size());
  for (const std::size_t i : keep) world.push_back(T * points[i].cast<double>());
  map_.add(world, odometer_m_);
  // Dropping far voxels walks the whole map: every 10 scans is plenty at any speed a robot drives.
  if (scans_ % 10 == 0) map_.remove_far(T.translation(), odometer_m_);
}

void DenseOdometry::add_prior_map(const std::vector<Eigen::Vector3d>& world) { map_.add(world, odometer_m_); }

// The share of the thinned scan within 0.1 m of an upright surface of the map (a voxel whose normal
// is within 45 deg of horizontal: trunks, canopy faces, walls). The ground agrees with any yaw and
// any position along it, so counting it too scored a scan registered 15 deg off within 10 % of the
// right one in the orchard; the upright surfaces are what a wrong yaw misses.
double DenseOdometry::score(const Eigen::Isometry3d& T) const {
  if (thinned_.empty()) return 0.0;
  constexpr double kOnSurfaceM = 0.1;
  constexpr double kUprightNormalZ = 0.7;
  std::size_t on = 0;
  for (const Eigen::Vector3f& p : thinned_) {
    const Eigen::Vector3d q = T * p.cast<double>();
    const VoxelShape* v = map_.nearest(q, map_.config().voxel_m);
    if (v != nullptr && std::abs(v->normal.z()) < kUprightNormalZ &&
        std::abs(v->normal.dot(q - v->mean)) < kOnSurfaceM)
      ++on;
  }
  return static_cast<double>(on) / static_cast<double>(thinned_.size());
}

DenseOdometry::Solution DenseOdometry::solve(const Eigen::Isometry3d& start, double gate_m) const {
  Solution s = solve_on(map_, thinned_, start, gate_m);
  if (s.ok) s.score = score(s.T);
  return s;
}

DenseOdometry::Solution DenseOdometry::solve_on(const GaussianVoxelMap& map,
                                                const std::vector<Eigen::Vector3f>& points,
                                                const Eigen::Isometry3d& start, double gate_m) const {
  const Eigen::Matrix3d R_start = start.linear();
  std::vector<Eigen::Vector3d> source;
  source.reserve(points.size());
  for (const Eigen::Vector3f& p : points) source.push_back(R_start * p.cast<double>());
  Vector6d x0 = Vector6d::Zero();
  x0.tail<3>() = start.translation();
  DenseAlignmentProblem problem(source, map, gate_m, config_.robust);
  Eigen::VectorXd x = x0;
  // Two stages. From a prediction that is off, the points that say so are often the few (a wall
  // across a corridor, posts along a row) while the many agree with it at any position (the floor,
  // the row's sides): a kernel scaled to the median residual would call the few outliers. So the
  // first stage weighs every match within the widest scale, to a tolerance ten times coarser, and
  // the second refines from there with the kernel following the residuals.
  problem.set_adaptive(false);
  const LmResult coarse = solve_lm(
      problem, x, pose_step_tolerance(10.0 * config_.step_tolerance_rad, 10.0 * config_.step_tolerance_m),
      config_.lm);
  problem.set_adaptive(true);
  const bool refine = coarse.residuals >= config_.min_correspondences && x.allFinite();
  const LmResult lm =
      refine ? solve_lm(problem, x, pose_step_tolerance(config_.step_tolerance_rad, config_.step_tolerance_m),
                        config_.lm)
             : coarse;
  Solution s;
  s.iterations = coarse.iterations + (refine ? lm.iterations : 0);
  s.correspondences = lm.residuals;
  s.degenerate = lm.degenerate;
  s.stop_reason = lm.stop_reason;
  s.ok = lm.residuals >= config_.min_correspondences && x.allFinite();
  if (!s.ok) return s;
  const Eigen::Isometry3d delta = pose_from_params(x);
  s.T.linear() = orthonormalise(delta.linear() * R_start);
  s.T.translation() = delta.translation();
  s.converged = lm.converged;
  return s;
}

std::vector<Eigen::Isometry3d> DenseOdometry::coarse_solutions(
    const std::vector<Eigen::Isometry3d>& starts) const {
  // A pyramid: the map at four and at two times the voxel (2 m and 1 m by default), the scan at
  // twice the source leaf. Each start is aligned on the coarsest, where a start tens of degrees off
  // still reaches the surfaces, and the distinct best of those on the middle one.
  const Eigen::Vector3d centre = starts.front().translation();
  const GaussianVoxelMap coarse = map_.coarsened(4.0 * config_.map.voxel_m, centre, 0.5 * max_range_m_);
  const GaussianVoxelMap middle = map_.coarsened(2.0 * config_.map.voxel_m, centre, 0.5 * max_range_m_);
  VoxelGrid grid(2.0 * config_.source_leaf_m);
  std::vector<Eigen::Vector3f> points;
  for (const std::size_t i : grid.representatives(thinned_)) points.push_back(thinned_[i]);
  auto best_distinct = [this](std::vector<std::pair<double, Eigen::Isometry3d>> found, std::size_t n) {
    std::stable_sort(found.begin(), found.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<Eigen::Isometry3d> out;
    for (const auto& [sc, T] : found) {
      bool seen = false;
      for (const Eigen::Isometry3d& o : out) {
        const Eigen::Isometry3d d = o.inverse() * T;
        seen = seen || (d.translation().norm() < 0.3 && rotation_angle_rad(d.linear()) < 0.05);
      }
      if (!seen) out.push_back(T);
      if (out.size() == n) break;
    }
    return out;
  };
  // The starts in parallel, each into its own slot: the same result with any thread count.
  std::vector<std::optional<std::pair<double, Eigen::Isometry3d>>> slots(starts.size());
  tbb::parallel_for(std::size_t{0}, starts.size(), [&](std::size_t k) {
    const Solution s = solve_on(coarse, points, starts[k], 6.0 * config_.map.voxel_m);
    if (s.ok) slots[k] = std::make_pair(score(s.T), s.T);
  });
  std::vector<std::pair<double, Eigen::Isometry3d>> found;
  for (const auto& slot : slots)
    if (slot) found.push_back(*slot);
  std::vector<std::pair<double, Eigen::Isometry3d>> refined;
  for (const Eigen::Isometry3d& T : best_distinct(found, 6)) {
    const Solution s = solve_on(middle, points, T, 3.0 * config_.map.voxel_m);
    if (s.ok) refined.emplace_back(score(s.T), s.T);
  }
  return best_distinct(refined, 3);
}

DenseResult DenseOdometry::register_scan(const PointCloud& scan, const Eigen::Isometry3d& predicted,
                                         RetryContext* retry) {
  if (!predicted.matrix().allFinite()) throw std::invalid_argument("DenseOdometry: non-finite prediction");
  const double lo2 = min_range_m_ * min_range_m_, hi2 = max_range_m_ * max_range_m_;
  in_range_.clear();
  for (const Eigen::Vector3f& p : scan.points) {
    const double r2 = p.cast<double>().squaredNorm();
    if (p.allFinite() && r2 >= lo2 && r2 <= hi2) in_range_.push_back(p);
  }
  DenseResult r;
  r.T_world_lidar = predicted;
  r.threshold_m = threshold_m();
  if (in_range_.empty()) {
    r.warning = "dense: no point within range, kept the prediction";
    return r;
  }
  if (map_.empty()) {  // the first scan is the map's start
    r.registered = true;
    r.converged = true;
    return r;
  }
  thinned_.clear();
  for (const std::size_t i : source_grid_->representatives(in_range_)) thinned_.push_back(in_range_[i]);
  r.source_points = static_cast<int>(thinned_.size());
  Solution best = solve(predicted, r.threshold_m);
  if (retry != nullptr && retry->monitor != nullptr &&
      (!best.ok || retry->monitor->poor(best.score, retry->last_pose.inverse() * best.T, retry->dt_s))) {
    r.retried = true;
    const std::vector<Eigen::Isometry3d> starts = retry->monitor->starts(predicted, retry->last_pose);
    const double first = best.ok ? best.score : 0.0;
    double bar = best.ok ? retry->monitor->better_than(first) : 0.0;
    const std::vector<Eigen::Isometry3d> refined = coarse_solutions(starts);
    for (std::size_t k = 0; k < refined.size(); ++k) {
      Solution s = solve(refined[k], std::max(r.threshold_m, config_.min_threshold_m));
      if (s.ok && s.score > bar && (!best.ok || s.score > best.score)) {
        bar = s.score;
        best = std::move(s);
        r.recovered = true;
      }
    }
  }
  r.iterations = best.iterations;
  r.correspondences = best.correspondences;
  r.degenerate = best.degenerate;
  if (!best.ok) {
    r.warning = "dense: " + std::to_string(best.correspondences) + " correspondences (" + best.stop_reason +
                "), kept the prediction";
    return r;
  }
  r.T_world_lidar = best.T;
  r.score = best.score;
  r.registered = true;
  r.converged = best.converged;
  if (r.degenerate) r.warning = "dense: degenerate geometry, weak directions kept at the prediction";
  if (r.recovered)
    r.warning = "dense: a poor solution from the prediction; another start scored better (fast motion?)";
  return r;
}

void DenseOdometry::commit(const DenseResult& r, const Eigen::Isometry3d& predicted,
                           RecoveryMonitor* monitor) {
  ++scans_;
  if (in_range_.empty()) return;
  if (map_.empty() || !r.registered) {
    add_to_map(in_range_, r.T_world_lidar);
    return;
  }
  if (monitor != nullptr) monitor->accept(r.score);
  if ((r.T_world_lidar.translation() - last_translation_).norm() >= config_.min_motion_m)
    update_threshold(predicted, r.T_world_lidar);
  odometer_m_ += (r.T_world_lidar.translation() - last_translation_).norm();
  last_translation_ = r.T_world_lidar.translation();
  add_to_map(in_range_, r.T_world_lidar);
}

DenseResult DenseOdometry::process(const PointCloud& scan, const Eigen::Isometry3d& predicted,
                                   RetryContext* retry) {
  DenseResult r = register_scan(scan, predicted, retry);
  commit(r, predicted, retry != nullptr ? retry->monitor : nullptr);
  return r;
}

}  // namespace arbor::frontend
