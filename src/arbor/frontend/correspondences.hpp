#pragma once
// Edge-to-line and plane-to-patch correspondences (LOAM, Zhang and Singh 2014, Sec. V-C; reused by
// LeGO-LOAM's odometry and mapping), their residuals and Jacobians w.r.t. a 6-DoF pose, and the LM
// problem that aligns a source scan's features with a target's over any subset of the pose.
#include <Eigen/Geometry>

#include <array>
#include <optional>
#include <vector>

#include "arbor/core/kdtree.hpp"
#include "arbor/frontend/lm_solver.hpp"

namespace arbor::frontend {

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Pose parameters x = (roll, pitch, yaw, tx, ty, tz), radians and metres:
///   T(x) = Trans(tx, ty, tz) * Rz(yaw) * Ry(pitch) * Rx(roll).
/// In this Z-Y-X order the height of a moved point, (Ry Rx p)_z + tz, does not depend on yaw, tx or
/// ty, which is what lets LeGO-LOAM solve (tz, roll, pitch) from the ground alone.
enum PoseParam : int { kRoll = 0, kPitch = 1, kYaw = 2, kTx = 3, kTy = 4, kTz = 5 };

Eigen::Isometry3d pose_from_params(const Vector6d& x);
/// The inverse of pose_from_params for pitch in (-pi/2, pi/2) (no gimbal lock in odometry).
Vector6d params_from_pose(const Eigen::Isometry3d& T);

/// q = T(x) p and dq/dx for many points at one x (the rotation derivatives are computed once):
///   dq/droll = Rz Ry dRx p,  dq/dpitch = Rz dRy Rx p,  dq/dyaw = dRz Ry Rx p,  dq/dt = I.
class PoseJacobian {
 public:
  explicit PoseJacobian(const Vector6d& x);
  Eigen::Vector3d transform(const Eigen::Vector3d& p) const { return R_ * p + t_; }
  Eigen::Matrix<double, 3, 6> jacobian(const Eigen::Vector3d& p) const;

 private:
  Eigen::Matrix3d R_, dR_droll_, dR_dpitch_, dR_dyaw_;
  Eigen::Vector3d t_;
};

/// A line through `point` along the unit `direction`.
struct Line {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
};

/// The plane normal . x + offset = 0, unit normal.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;
};

/// Most neighbours a line or plane is fitted to (they are gathered on the stack).
inline constexpr int kMaxNeighbours = 32;

struct CorrespondenceConfig {
  int line_neighbours = 5;              ///< target points a line is fitted to (LOAM mapping: 5)
  double line_min_eigen_ratio = 3.0;    ///< largest / second eigenvalue of their scatter (LOAM: 3)
  int plane_neighbours = 5;             ///< target points a plane is fitted to (3 = plane through 3 points)
  double plane_max_point_dist_m = 0.2;  ///< every neighbour within this of the fitted plane (LOAM: 0.2 m)
  /// Second / largest eigenvalue of the neighbours' scatter: rejects neighbours that lie along one
  /// scan line, whose "plane" could be any plane through that line.
  double plane_min_spread_ratio = 0.02;
  double max_neighbour_dist_m = 1.0;  ///< farthest neighbour used (LOAM: 1 m mapping, 5 m odometry)
  /// At a re-association, a source point whose query moved at most this far since its last search
  /// keeps that search's line / plane (0: every point is searched again at every association).
  double reuse_within_m = 0.0;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

/// PCA line through >= 2 points; nullopt when they are not elongated enough (or coincide).
std::optional<Line> fit_line(const std::vector<Eigen::Vector3d>& points, double min_eigen_ratio);
/// PCA plane through >= 3 points; nullopt when a point is farther than max_point_dist_m from it or
/// the points do not spread in two directions (second / largest eigenvalue < min_spread_ratio).
std::optional<Plane> fit_plane(const std::vector<Eigen::Vector3d>& points, double max_point_dist_m,
                               double min_spread_ratio);

/// The target line / plane near q (q in the target frame), from q's nearest target points.
std::optional<Line> find_line(const KdTree3f& target, const Eigen::Vector3d& q,
                              const CorrespondenceConfig& config);
std::optional<Plane> find_plane(const KdTree3f& target, const Eigen::Vector3d& q,
                                const CorrespondenceConfig& config);

/// A source point matched to a target line. The residual is the 2-vector of q - line.point on two
/// unit vectors e1, e2 orthogonal to the line (its norm is the point-to-line distance of LOAM's
/// eq. 2); unlike the scalar distance it stays differentiable when q is on the line.
struct EdgeMatch {
  Eigen::Vector3d source;
  Line line;
  Eigen::Vector3d e1, e2;
  EdgeMatch(const Eigen::Vector3d& source_point, const Line& target_line);
  Eigen::Vector2d residual(const Eigen::Vector3d& q) const;
};

/// A source point matched to a target plane: residual n . q + offset (LOAM's eq. 3).
struct PlaneMatch {
  Eigen::Vector3d source;
  Plane plane;
  double residual(const Eigen::Vector3d& q) const { return plane.normal.dot(q) + plane.offset; }
};

/// Robust weighting of the alignment. The scale is re-estimated at each association as
/// scale_per_median * (median distance), clamped to [min_scale_m, max_scale_m]: wide while the
/// guess is poor, tight once it is good. (Tukey's 4.685 sigma with sigma = 1.4826 median would be
/// 6.95 x median; LiDAR edge matches carry many more outliers than that assumes.) Equal bounds fix
/// the scale (LOAM's weight 1 - 0.9 d is kernel Loam with both bounds 1 m).
struct RobustConfig {
  RobustKernel kernel = RobustKernel::Bisquare;
  double scale_per_median = 3.0;  ///< scale = this x the median correspondence distance, then clamped
  double min_scale_m = 0.1;       ///< scale never below this (the noise floor), m
  double max_scale_m = 2.0;       ///< scale never above this (ignored from the start beyond), m
  void validate() const;          ///< throws std::invalid_argument naming the field
};

/// The last search of each source point: where it was made and what it found.
template <class Target>
struct MatchCache {
  std::vector<Eigen::Vector3d> query;
  std::vector<std::optional<Target>> found;
};

/// Feature alignment for solve_lm: source edge points to target lines, source planar points to
/// target planes, over the active subset of x = (roll, pitch, yaw, tx, ty, tz); the other
/// parameters stay at their values in `x_full`. Either feature kind may be absent (empty source or
/// null tree). The trees and sources must outlive the problem. associate() searches the source points
/// with tbb::parallel_for in the caller's task arena (the caller sets the thread count); the matches
/// are the same for any thread count.
class FeatureAlignmentProblem : public LeastSquaresProblem {
 public:
  struct Inputs {
    const std::vector<Eigen::Vector3d>* edge_source = nullptr;
    const KdTree3f* edge_target = nullptr;
    const std::vector<Eigen::Vector3d>* plane_source = nullptr;
    const KdTree3f* plane_target = nullptr;
  };
  FeatureAlignmentProblem(const Inputs& inputs, const CorrespondenceConfig& edges,
                          const CorrespondenceConfig& planes, const RobustConfig& robust,
                          const Vector6d& x_full, std::vector<int> active);

  int dim() const override { return static_cast<int>(active_.size()); }
  int associate(const Eigen::VectorXd& x) override;
  double evaluate(const Eigen::VectorXd& x, NormalEquations* ne) const override;

  /// The full 6-vector with the active entries taken from x.
  Vector6d full(const Eigen::VectorXd& x) const;
  /// The active entries of the full vector.
  Eigen::VectorXd active_part(const Vector6d& x_full) const;
  const std::vector<EdgeMatch>& edge_matches() const { return edge_matches_; }
  const std::vector<PlaneMatch>& plane_matches() const { return plane_matches_; }
  double robust_scale_m() const { return loss_.scale_m; }
  /// Distances of every correspondence at x (edges then planes), for statistics.
  std::vector<double> distances(const Eigen::VectorXd& x) const;

 private:
  Inputs in_;
  CorrespondenceConfig edge_config_, plane_config_;
  RobustConfig robust_;
  Vector6d x_full_;
  std::vector<int> active_;
  RobustLoss loss_;
  std::vector<EdgeMatch> edge_matches_;
  std::vector<PlaneMatch> plane_matches_;
  MatchCache<Line> edge_cache_;
  MatchCache<Plane> plane_cache_;
};

}  // namespace arbor::frontend
