#include "arbor/frontend/correspondences.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace arbor::frontend {

namespace {

Eigen::Matrix3d rot_x(double a) {
  Eigen::Matrix3d R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Eigen::Matrix3d rot_y(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Eigen::Matrix3d rot_z(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}
// Derivatives of the elementary rotations w.r.t. their angle.
Eigen::Matrix3d d_rot_x(double a) {
  Eigen::Matrix3d D;
  D << 0, 0, 0, 0, -std::sin(a), -std::cos(a), 0, std::cos(a), -std::sin(a);
  return D;
}
Eigen::Matrix3d d_rot_y(double a) {
  Eigen::Matrix3d D;
  D << -std::sin(a), 0, std::cos(a), 0, 0, 0, -std::cos(a), 0, -std::sin(a);
  return D;
}
Eigen::Matrix3d d_rot_z(double a) {
  Eigen::Matrix3d D;
  D << -std::sin(a), -std::cos(a), 0, std::cos(a), -std::sin(a), 0, 0, 0, 0;
  return D;
}

struct Scatter {
  Eigen::Vector3d mean;
  Eigen::Vector3d eigenvalues;   // ascending
  Eigen::Matrix3d eigenvectors;  // columns, matching eigenvalues
};

Scatter scatter_of(const Eigen::Vector3d* points, int n) {
  Scatter s;
  s.mean = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) s.mean += points[i];
  s.mean /= static_cast<double>(n);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i) C.noalias() += (points[i] - s.mean) * (points[i] - s.mean).transpose();
  C /= static_cast<double>(n);
  // The closed-form 3x3 solver: several times faster than the iterative one, and its accuracy
  // (relative 1e-10 in double) is far below the eigenvalue ratios tested on the result.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(C);
  s.eigenvalues = eig.eigenvalues();
  s.eigenvectors = eig.eigenvectors();
  return s;
}

std::optional<Line> line_through(const Eigen::Vector3d* points, int n, double min_eigen_ratio) {
  if (n < 2) return std::nullopt;
  const Scatter s = scatter_of(points, n);
  if (!(s.eigenvalues[2] > 0.0) || s.eigenvalues[2] < min_eigen_ratio * s.eigenvalues[1]) return std::nullopt;
  return Line{s.mean, s.eigenvectors.col(2).normalized()};
}

std::optional<Plane> plane_through(const Eigen::Vector3d* points, int n, double max_point_dist_m,
                                   double min_spread_ratio) {
  if (n < 3) return std::nullopt;
  const Scatter s = scatter_of(points, n);
  if (!(s.eigenvalues[2] > 0.0) || s.eigenvalues[1] < min_spread_ratio * s.eigenvalues[2])
    return std::nullopt;
  // Three points define their plane exactly; the spread test above is then the collinearity test.
  if (s.eigenvalues[1] <= 1e-12 * s.eigenvalues[2]) return std::nullopt;
  const Eigen::Vector3d normal = s.eigenvectors.col(0).normalized();
  const Plane plane{normal, -normal.dot(s.mean)};
  for (int i = 0; i < n; ++i)
    if (std::abs(plane.normal.dot(points[i]) + plane.offset) > max_point_dist_m) return std::nullopt;
  return plane;
}

// The k nearest target points of q, on the stack (a matcher runs this for every source point at
// every association, on every thread: no allocation). n = 0 when the tree holds fewer than k or
// the farthest is too far.
struct NeighbourSet {
  std::array<Eigen::Vector3d, kMaxNeighbours> points;
  int n = 0;
};

NeighbourSet neighbours(const KdTree3f& target, const Eigen::Vector3d& q, int k, double max_dist_m) {
  NeighbourSet out;
  const auto kk = static_cast<std::size_t>(k);
  if (target.size() < kk) return out;
  std::array<std::uint32_t, kMaxNeighbours> idx{};
  std::array<float, kMaxNeighbours> dist{};
  const std::size_t found = target.knn(q.cast<float>(), kk, idx.data(), dist.data());
  if (found != kk || dist[kk - 1] > max_dist_m * max_dist_m) return out;
  for (std::size_t i = 0; i < kk; ++i) out.points[i] = target.points()[idx[i]].cast<double>();
  out.n = k;
  return out;
}

void fail_if(bool bad, const std::string& what) {
  if (bad) throw std::invalid_argument(what);
}

}  // namespace

Eigen::Isometry3d pose_from_params(const Vector6d& x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = rot_z(x[kYaw]) * rot_y(x[kPitch]) * rot_x(x[kRoll]);
  T.translation() = x.tail<3>();
  return T;
}

Vector6d params_from_pose(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  Vector6d x;
  x[kRoll] = std::atan2(R(2, 1), R(2, 2));
  x[kPitch] = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  x[kYaw] = std::atan2(R(1, 0), R(0, 0));
  x.tail<3>() = T.translation();
  return x;
}

PoseJacobian::PoseJacobian(const Vector6d& x) {
  const Eigen::Matrix3d Rx = rot_x(x[kRoll]), Ry = rot_y(x[kPitch]), Rz = rot_z(x[kYaw]);
  R_ = Rz * Ry * Rx;
  dR_droll_ = Rz * Ry * d_rot_x(x[kRoll]);
  dR_dpitch_ = Rz * d_rot_y(x[kPitch]) * Rx;
  dR_dyaw_ = d_rot_z(x[kYaw]) * Ry * Rx;
  t_ = x.tail<3>();
}

Eigen::Matrix<double, 3, 6> PoseJacobian::jacobian(const Eigen::Vector3d& p) const {
  Eigen::Matrix<double, 3, 6> J;
  J.col(kRoll) = dR_droll_ * p;
  J.col(kPitch) = dR_dpitch_ * p;
  J.col(kYaw) = dR_dyaw_ * p;
  J.rightCols<3>().setIdentity();
  return J;
}

void CorrespondenceConfig::validate() const {
  fail_if(line_neighbours < 2 || line_neighbours > kMaxNeighbours,
          "CorrespondenceConfig: line_neighbours must be in [2, " + std::to_string(kMaxNeighbours) + "]");
  fail_if(!(line_min_eigen_ratio >= 1.0), "CorrespondenceConfig: line_min_eigen_ratio must be >= 1");
  fail_if(plane_neighbours < 3 || plane_neighbours > kMaxNeighbours,
          "CorrespondenceConfig: plane_neighbours must be in [3, " + std::to_string(kMaxNeighbours) + "]");
  fail_if(!(plane_max_point_dist_m > 0.0), "CorrespondenceConfig: plane_max_point_dist_m must be > 0");
  fail_if(!(plane_min_spread_ratio >= 0.0 && plane_min_spread_ratio <= 1.0),
          "CorrespondenceConfig: plane_min_spread_ratio must be in [0, 1]");
  fail_if(!(max_neighbour_dist_m > 0.0) || !std::isfinite(max_neighbour_dist_m),
          "CorrespondenceConfig: max_neighbour_dist_m must be > 0 and finite");
  fail_if(!(reuse_within_m >= 0.0) || !std::isfinite(reuse_within_m),
          "CorrespondenceConfig: reuse_within_m must be >= 0 and finite");
}

void RobustConfig::validate() const {
  fail_if(!(scale_per_median > 0.0) || !std::isfinite(scale_per_median),
          "RobustConfig: scale_per_median must be > 0 and finite");
  fail_if(!(min_scale_m > 0.0) || !std::isfinite(min_scale_m), "RobustConfig: min_scale_m must be > 0");
  fail_if(!(max_scale_m >= min_scale_m) || !std::isfinite(max_scale_m),
          "RobustConfig: max_scale_m must be >= min_scale_m and finite");
}

std::optional<Line> fit_line(const std::vector<Eigen::Vector3d>& points, double min_eigen_ratio) {
  return line_through(points.data(), static_cast<int>(points.size()), min_eigen_ratio);
}

std::optional<Plane> fit_plane(const std::vector<Eigen::Vector3d>& points, double max_point_dist_m,
                               double min_spread_ratio) {
  return plane_through(points.data(), static_cast<int>(points.size()), max_point_dist_m, min_spread_ratio);
}

std::optional<Line> find_line(const KdTree3f& target, const Eigen::Vector3d& q,
                              const CorrespondenceConfig& config) {
  const NeighbourSet nb = neighbours(target, q, config.line_neighbours, config.max_neighbour_dist_m);
  if (nb.n == 0) return std::nullopt;
  return line_through(nb.points.data(), nb.n, config.line_min_eigen_ratio);
}

std::optional<Plane> find_plane(const KdTree3f& target, const Eigen::Vector3d& q,
                                const CorrespondenceConfig& config) {
  const NeighbourSet nb = neighbours(target, q, config.plane_neighbours, config.max_neighbour_dist_m);
  if (nb.n == 0) return std::nullopt;
  return plane_through(nb.points.data(), nb.n, config.plane_max_point_dist_m, config.plane_min_spread_ratio);
}

EdgeMatch::EdgeMatch(const Eigen::Vector3d& source_point, const Line& target_line)
    : source(source_point), line(target_line) {
  const Eigen::Vector3d& u = line.direction;
  // Cross with the axis least aligned with u, so e1 is never near zero.
  Eigen::Index axis = 0;
  u.cwiseAbs().minCoeff(&axis);
  e1 = u.cross(Eigen::Vector3d::Unit(axis)).normalized();
  e2 = u.cross(e1);
}

Eigen::Vector2d EdgeMatch::residual(const Eigen::Vector3d& q) const {
  const Eigen::Vector3d d = q - line.point;
  return {e1.dot(d), e2.dot(d)};
}

FeatureAlignmentProblem::FeatureAlignmentProblem(const Inputs& inputs, const CorrespondenceConfig& edges,
                                                 const CorrespondenceConfig& planes,
                                                 const RobustConfig& robust, const Vector6d& x_full,
                                                 std::vector<int> active)
    : in_(inputs),
      edge_config_(edges),
      plane_config_(planes),
      robust_(robust),
      x_full_(x_full),
      active_(std::move(active)) {
  edges.validate();
  planes.validate();
  robust.validate();
  fail_if(active_.empty() || active_.size() > 6,
          "FeatureAlignmentProblem: 1 to 6 active parameters expected");
  std::array<bool, 6> seen{};
  for (int a : active_) {
    fail_if(a < 0 || a > 5, "FeatureAlignmentProblem: active parameter index out of [0, 5]");
    fail_if(seen[static_cast<std::size_t>(a)], "FeatureAlignmentProblem: active parameter repeated");
    seen[static_cast<std::size_t>(a)] = true;
  }
  fail_if(!x_full_.allFinite(), "FeatureAlignmentProblem: non-finite pose parameters");
  loss_.kernel = robust_.kernel;
  loss_.scale_m = robust_.max_scale_m;
}

Vector6d FeatureAlignmentProblem::full(const Eigen::VectorXd& x) const {
  Vector6d xf = x_full_;
  for (std::size_t i = 0; i < active_.size(); ++i) xf[active_[i]] = x[static_cast<Eigen::Index>(i)];
  return xf;
}

Eigen::VectorXd FeatureAlignmentProblem::active_part(const Vector6d& x_full) const {
  Eigen::VectorXd x(dim());
  for (std::size_t i = 0; i < active_.size(); ++i) x[static_cast<Eigen::Index>(i)] = x_full[active_[i]];
  return x;
}

namespace {

// Searches every source point in parallel into its own slot, then keeps the found ones in source
// order: the matches do not depend on the thread count. A point whose query moved no more than
// `reuse_m` since its last search keeps that search's result (the LM steps after the first
// association are millimetres: the same neighbours would be found again).
template <class Match, class Target, class Find>
void match_all(const std::vector<Eigen::Vector3d>& source, const Eigen::Isometry3d& T, const Find& find,
               double reuse_m, MatchCache<Target>& cache, std::vector<Match>& out) {
  const bool warm = cache.query.size() == source.size() && reuse_m > 0.0;
  if (!warm) {
    cache.query.assign(source.size(), Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
    cache.found.assign(source.size(), std::nullopt);
  }
  const double reuse_sq = reuse_m * reuse_m;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, source.size(), 64), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      const Eigen::Vector3d q = T * source[i];
      if (warm && (q - cache.query[i]).squaredNorm() <= reuse_sq) continue;
      cache.query[i] = q;
      cache.found[i] = find(q);
    }
  });
  for (std::size_t i = 0; i < source.size(); ++i)
    if (cache.found[i]) out.push_back(Match{source[i], *cache.found[i]});
}

}  // namespace

int FeatureAlignmentProblem::associate(const Eigen::VectorXd& x) {
  const Eigen::Isometry3d T = pose_from_params(full(x));
  edge_matches_.clear();
  plane_matches_.clear();
  if (in_.edge_source && in_.edge_target && !in_.edge_target->empty()) {
    match_all(
        *in_.edge_source, T,
        [&](const Eigen::Vector3d& q) { return find_line(*in_.edge_target, q, edge_config_); },
        edge_config_.reuse_within_m, edge_cache_, edge_matches_);
  }
  if (in_.plane_source && in_.plane_target && !in_.plane_target->empty()) {
    match_all(
        *in_.plane_source, T,
        [&](const Eigen::Vector3d& q) { return find_plane(*in_.plane_target, q, plane_config_); },
        plane_config_.reuse_within_m, plane_cache_, plane_matches_);
  }
  std::vector<double> d = distances(x);
  if (!d.empty()) {
    const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
    std::nth_element(d.begin(), mid, d.end());
    loss_.scale_m = std::clamp(robust_.scale_per_median * *mid, robust_.min_scale_m, robust_.max_scale_m);
  }
  return static_cast<int>(edge_matches_.size() + plane_matches_.size());
}

std::vector<double> FeatureAlignmentProblem::distances(const Eigen::VectorXd& x) const {
  const Eigen::Isometry3d T = pose_from_params(full(x));
  std::vector<double> d;
  d.reserve(edge_matches_.size() + plane_matches_.size());
  for (const auto& m : edge_matches_) d.push_back(m.residual(T * m.source).norm());
  for (const auto& m : plane_matches_) d.push_back(std::abs(m.residual(T * m.source)));
  return d;
}

namespace {

// One block's share of the normal equations, over all six parameters.
struct Accumulator : PoseNormalSum {
  template <int Rows>
  void add(const RobustLoss& loss, const Eigen::Matrix<double, Rows, 6>& J,
           const Eigen::Matrix<double, Rows, 1>& r, double d, bool want_normal_equations) {
    cost += loss.cost(d);
    if (!want_normal_equations) return;
    const double w = loss.weight(d);
    if (!(w > 0.0)) return;
    H.noalias() += w * J.transpose() * J;
    g.noalias() += w * J.transpose() * r;
    ++residuals;
  }
};

// Correspondences per accumulation block. The blocks are fixed by the match counts alone and
// summed in order, so the normal equations do not depend on the thread count.
constexpr std::size_t kBlock = 512;

}  // namespace

// Each correspondence adds rho(d) to the cost and, linearised with its IRLS weight w(d),
//   H += w J^T J,  g += w J^T r,   J = dr/dx = [e1; e2]^T dq/dx  (edges)  or  n^T dq/dx  (planes),
// accumulated over all six parameters (fixed-size, cheap) and cut down to the active ones at the end.
double FeatureAlignmentProblem::evaluate(const Eigen::VectorXd& x, NormalEquations* ne) const {
  const PoseJacobian pose(full(x));
  const bool want = ne != nullptr;
  const std::size_t edge_blocks = (edge_matches_.size() + kBlock - 1) / kBlock;
  const std::size_t plane_blocks = (plane_matches_.size() + kBlock - 1) / kBlock;
  std::vector<Accumulator> parts(edge_blocks + plane_blocks);
  auto edge_block = [&](std::size_t b, Accumulator& acc) {
    const std::size_t end = std::min(edge_matches_.size(), (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) {
      const EdgeMatch& m = edge_matches_[i];
      const Eigen::Vector2d r = m.residual(pose.transform(m.source));
      Eigen::Matrix<double, 2, 3> E;
      E.row(0) = m.e1.transpose();
      E.row(1) = m.e2.transpose();
      const Eigen::Matrix<double, 2, 6> J = E * pose.jacobian(m.source);
      acc.add<2>(loss_, J, r, r.norm(), want);
    }
  };
  auto plane_block = [&](std::size_t b, Accumulator& acc) {
    const std::size_t end = std::min(plane_matches_.size(), (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) {
      const PlaneMatch& m = plane_matches_[i];
      const Eigen::Matrix<double, 1, 1> r(m.residual(pose.transform(m.source)));
      const Eigen::Matrix<double, 1, 6> J = m.plane.normal.transpose() * pose.jacobian(m.source);
      acc.add<1>(loss_, J, r, std::abs(r[0]), want);
    }
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, parts.size(), 1), [&](const auto& range) {
    for (std::size_t b = range.begin(); b != range.end(); ++b) {
      if (b < edge_blocks)
        edge_block(b, parts[b]);
      else
        plane_block(b - edge_blocks, parts[b]);
    }
  });
  PoseNormalSum total;
  for (const Accumulator& p : parts) total += p;
  if (ne) {
    const int n = dim();
    ne->reset(n);
    for (int i = 0; i < n; ++i) {
      const int ai = active_[static_cast<std::size_t>(i)];
      ne->g[i] = total.g[ai];
      for (int j = 0; j < n; ++j) ne->H(i, j) = total.H(ai, active_[static_cast<std::size_t>(j)]);
    }
    ne->residuals = total.residuals;
    ne->cost = total.cost;
  }
  return total.cost;
}

}  // namespace arbor::frontend
