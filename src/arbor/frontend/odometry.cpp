#include "arbor/frontend/odometry.hpp"

#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace arbor::frontend {

namespace {

enum class Pick { All, Ground, NonGround };

std::vector<Eigen::Vector3d> positions(const std::vector<FeaturePoint>& features, Pick pick) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(features.size());
  for (const auto& f : features) {
    if (pick == Pick::Ground && !f.ground) continue;
    if (pick == Pick::NonGround && f.ground) continue;
    if (!f.p.allFinite()) continue;
    out.push_back(f.p.cast<double>());
  }
  return out;
}

KdTree3f tree_of(const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(points.size());
  for (const auto& p : points) pts.push_back(p.cast<float>());
  return KdTree3f(std::move(pts));
}

struct StepInput {
  FeatureAlignmentProblem::Inputs inputs;
  std::vector<int> active;
};

// One LM step over `active`, starting (and, when degenerate, staying along the weak directions) at x.
OdometryStepStats run_step(const StepInput& step, const OdometryConfig& config, Vector6d& x) {
  FeatureAlignmentProblem problem(step.inputs, config.edge, config.planar, config.robust, x, step.active);
  Eigen::VectorXd xa = problem.active_part(x);
  Eigen::VectorXd tolerance(xa.size());
  for (std::size_t i = 0; i < step.active.size(); ++i) {
    const bool angle = step.active[i] <= kYaw;
    tolerance[static_cast<Eigen::Index>(i)] = angle ? config.step_tolerance_rad : config.step_tolerance_m;
  }
  const LmResult lm = solve_lm(problem, xa, tolerance, config.lm);

  OdometryStepStats s;
  s.converged = lm.converged;
  s.degenerate = lm.degenerate || lm.residuals < config.lm.min_residuals;
  s.iterations = lm.iterations;
  s.correspondences = lm.residuals;
  s.stop_reason = lm.stop_reason;
  s.robust_scale_m = problem.robust_scale_m();
  if (lm.eigenvalues.size() == 3) s.eigenvalues = lm.eigenvalues;
  if (lm.residuals < config.lm.min_residuals) return s;  // x stays the guess

  x = problem.full(xa);
  std::vector<double> d = problem.distances(xa);
  RobustLoss loss{config.robust.kernel, problem.robust_scale_m()};
  double sum_sq = 0.0;
  for (double di : d) {
    if (loss.weight(di) <= 0.0) continue;
    ++s.inliers;
    sum_sq += di * di;
  }
  s.rms_m = s.inliers > 0 ? std::sqrt(sum_sq / s.inliers) : 0.0;
  if (!d.empty()) {
    const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
    std::nth_element(d.begin(), mid, d.end());
    s.median_m = *mid;
  }
  return s;
}

}  // namespace

namespace {
// As in mapping (kMapMatchReuseM): the previous scan's features are sparser than a map, so a query
// that moved 3 cm almost always finds the same neighbours again.
constexpr double kScanMatchReuseM = 0.03;
}  // namespace

CorrespondenceConfig scan_to_scan_planes() {
  CorrespondenceConfig c;
  c.plane_neighbours = 5;
  c.plane_max_point_dist_m = 0.2;
  c.plane_min_spread_ratio = 0.02;
  c.max_neighbour_dist_m = 3.0;
  c.reuse_within_m = kScanMatchReuseM;
  return c;
}

CorrespondenceConfig scan_to_scan_edges() {
  CorrespondenceConfig c;
  c.line_neighbours = 5;
  c.line_min_eigen_ratio = 3.0;
  c.max_neighbour_dist_m = 2.0;
  c.reuse_within_m = kScanMatchReuseM;
  return c;
}

void OdometryConfig::validate() const {
  planar.validate();
  edge.validate();
  robust.validate();
  lm.validate();
  if (!(step_tolerance_rad > 0.0))
    throw std::invalid_argument("OdometryConfig: step_tolerance_rad must be > 0");
  if (!(step_tolerance_m > 0.0)) throw std::invalid_argument("OdometryConfig: step_tolerance_m must be > 0");
  if (passes < 1) throw std::invalid_argument("OdometryConfig: passes must be >= 1");
  if (edge_step_plane_stride < 0)
    throw std::invalid_argument("OdometryConfig: edge_step_plane_stride must be >= 0");
  if (threads < 0) throw std::invalid_argument("OdometryConfig: threads must be >= 0 (0 = all cores)");
}

struct ScanToScanOdometry::Arena {
  explicit Arena(int threads) : arena(threads == 0 ? tbb::task_arena::automatic : threads) {}
  tbb::task_arena arena;
};

ScanToScanOdometry::ScanToScanOdometry(const OdometryConfig& config) : config_(config) {
  config_.validate();
  arena_ = std::make_unique<Arena>(config_.threads);
}
ScanToScanOdometry::~ScanToScanOdometry() = default;
ScanToScanOdometry::ScanToScanOdometry(ScanToScanOdometry&&) noexcept = default;
ScanToScanOdometry& ScanToScanOdometry::operator=(ScanToScanOdometry&&) noexcept = default;

OdometryResult ScanToScanOdometry::register_scans(const FeatureSet& prev, const FeatureSet& curr,
                                                  const Eigen::Isometry3d& guess) const {
  if (!guess.matrix().allFinite()) throw std::invalid_argument("ScanToScanOdometry: non-finite guess");
  return arena_->arena.execute([&] { return register_in_arena(prev, curr, guess); });
}

OdometryResult ScanToScanOdometry::register_in_arena(const FeatureSet& prev, const FeatureSet& curr,
                                                     const Eigen::Isometry3d& guess) const {
  const auto ground_source = positions(curr.flat, Pick::Ground);
  const KdTree3f ground_target = tree_of(positions(prev.less_flat, Pick::Ground));
  const auto edge_source = positions(curr.sharp, Pick::All);
  const KdTree3f edge_target = tree_of(positions(prev.less_sharp, Pick::All));

  StepInput planar_step;
  planar_step.inputs.plane_source = &ground_source;
  planar_step.inputs.plane_target = &ground_target;
  planar_step.active = {kRoll, kPitch, kTz};
  StepInput edge_step;
  edge_step.inputs.edge_source = &edge_source;
  edge_step.inputs.edge_target = &edge_target;
  edge_step.active = {kYaw, kTx, kTy};
  std::vector<Eigen::Vector3d> wall_source;
  KdTree3f wall_target;
  if (config_.edge_step_plane_stride > 0) {
    const auto all = positions(curr.less_flat, Pick::NonGround);
    for (std::size_t i = 0; i < all.size(); i += static_cast<std::size_t>(config_.edge_step_plane_stride))
      wall_source.push_back(all[i]);
    wall_target = tree_of(positions(prev.less_flat, Pick::NonGround));
    edge_step.inputs.plane_source = &wall_source;
    edge_step.inputs.plane_target = &wall_target;
  }

  OdometryResult result;
  Vector6d x = params_from_pose(guess);
  for (int pass = 0; pass < config_.passes; ++pass) {
    result.planar = run_step(planar_step, config_, x);
    result.edge = run_step(edge_step, config_, x);
    result.iterations_planar += result.planar.iterations;
    result.iterations_edge += result.edge.iterations;
  }
  result.T_prev_curr = pose_from_params(x);
  result.converged = result.planar.converged && result.edge.converged;
  result.degenerate = result.planar.degenerate || result.edge.degenerate;
  return result;
}

}  // namespace arbor::frontend
