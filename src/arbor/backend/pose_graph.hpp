#pragma once
// The pose graph: keyframe poses (nodes) tied by relative-pose measurements (odometry and loop edges).
// Plain data with validation; the optimiser lives in pose_graph_optimizer.hpp so that no caller of
// these types sees Ceres.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <unordered_map>
#include <vector>

namespace arbor::backend {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// One pose to estimate, T_world_node. `id` is the caller's (keyframe index, g2o vertex id), not a
/// position in the graph: ids may be sparse and in any order.
struct PoseNode {
  std::size_t id = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< T_world_node
  bool fixed = false;                                      ///< held constant by the optimiser
};

/// Odometry edges chain consecutive keyframes; loop edges come from loop closure and are the ones the
/// optimiser guards with a robust loss, since a false loop is the failure that wrecks a map.
enum class EdgeKind { Odometry, Loop };

/// A measurement of the pose of node `to` in the frame of node `from`.
///
/// Error and information convention (the one of g2o's EDGE_SE3:QUAT and of
/// registration::RegistrationResult::information):
///
///     E = T_from_to^-1 * (T_world_from^-1 * T_world_to)          (identity when the poses agree)
///     r = ( translation(E) [m],  2 * vec(quaternion(E)) [rad] )    (6-vector, translation first)
///     cost = 0.5 * r^T * information * r
///
/// 2 * vec(q) equals the rotation vector of E to first order, so `information` is the inverse
/// covariance of a right perturbation T_from_to * Exp(delta), delta = (translation m, rotation rad).
struct PoseEdge {
  std::size_t from = 0;
  std::size_t to = 0;
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();
  Matrix6d information = Matrix6d::Identity();
  EdgeKind kind = EdgeKind::Odometry;
};

/// Nodes and edges, with every invariant the optimiser relies on checked on the way in, so that a
/// bad measurement fails where it is added rather than as a NaN cost deep inside the solver.
class PoseGraph {
 public:
  /// Throws std::invalid_argument when `id` is already present, or the pose is not finite or its
  /// rotation block is not orthonormal.
  void add_node(std::size_t id, const Eigen::Isometry3d& pose, bool fixed = false);

  /// Throws std::invalid_argument when `from` or `to` is not a node, from == to, the measurement is
  /// not finite or not a rigid transform, or the information is not finite, not symmetric, not
  /// positive semi-definite (all within a relative 1e-9) or all zero. A singular but non-zero
  /// information (a direction without information, e.g. along a corridor) is accepted: the
  /// optimiser weights with a square root that leaves that direction unconstrained.
  void add_edge(const PoseEdge& edge);

  /// Convenience form of add_edge(PoseEdge).
  void add_edge(std::size_t from, std::size_t to, const Eigen::Isometry3d& T_from_to,
                const Matrix6d& information, EdgeKind kind);

  /// Replaces the pose of node `id` (same checks as add_node; std::invalid_argument when unknown).
  void set_pose(std::size_t id, const Eigen::Isometry3d& pose);
  /// Marks node `id` fixed or free (std::invalid_argument when unknown).
  void set_fixed(std::size_t id, bool fixed);

  bool contains(std::size_t id) const { return index_.count(id) != 0; }
  /// Position of node `id` in nodes(); std::invalid_argument when unknown.
  std::size_t index_of(std::size_t id) const;
  /// The node with this id; std::invalid_argument when unknown.
  const PoseNode& node(std::size_t id) const { return nodes_[index_of(id)]; }

  /// Nodes in insertion order.
  const std::vector<PoseNode>& nodes() const { return nodes_; }
  /// Edges in insertion order.
  const std::vector<PoseEdge>& edges() const { return edges_; }
  std::size_t size() const { return nodes_.size(); }
  bool empty() const { return nodes_.empty(); }

 private:
  std::vector<PoseNode> nodes_;
  std::vector<PoseEdge> edges_;
  std::unordered_map<std::size_t, std::size_t> index_;  ///< id -> position in nodes_
};

/// The residual r of the convention above for `edge` at poses T_world_from and T_world_to (the
/// quaternion of E taken with w >= 0 so that r is the short way round).
Eigen::Matrix<double, 6, 1> edge_residual(const PoseEdge& edge, const Eigen::Isometry3d& T_world_from,
                                          const Eigen::Isometry3d& T_world_to);

/// Square root S of an information matrix, S^T * S = information, from its LLT when it is positive
/// definite and from its eigen decomposition (negative round-off clamped to 0) when it is singular.
Matrix6d information_sqrt(const Matrix6d& information);

}  // namespace arbor::backend
