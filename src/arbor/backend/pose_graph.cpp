#include "arbor/backend/pose_graph.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace arbor::backend {
namespace {

// Composed poses drift from orthonormality by ~1e-15 per product; 1e-6 admits any honest pose and
// still rejects a matrix that is not a rotation at all (a scale, a shear, garbage).
constexpr double kOrthonormalTolerance = 1e-6;
// Relative to the largest entry: information from a sum of J^T J is symmetric only up to round-off.
constexpr double kInformationTolerance = 1e-9;

void require_rigid(const Eigen::Isometry3d& T, const std::string& what) {
  if (!T.matrix().allFinite()) throw std::invalid_argument(what + " is not finite");
  const Eigen::Matrix3d R = T.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > kOrthonormalTolerance ||
      R.determinant() <= 0.0) {
    throw std::invalid_argument(what + " has a rotation block that is not a rotation");
  }
  if (T.matrix().row(3) != Eigen::RowVector4d(0.0, 0.0, 0.0, 1.0)) {
    throw std::invalid_argument(what + " is not an affine transform (last row is not 0 0 0 1)");
  }
}

void require_information(const Matrix6d& information, const std::string& what) {
  if (!information.allFinite()) throw std::invalid_argument(what + ": information is not finite");
  const double scale = information.cwiseAbs().maxCoeff();
  if (scale == 0.0) {
    throw std::invalid_argument(what + ": information is all zero (the edge would constrain nothing)");
  }
  const double tolerance = kInformationTolerance * scale;
  if ((information - information.transpose()).cwiseAbs().maxCoeff() > tolerance) {
    throw std::invalid_argument(what + ": information is not symmetric");
  }
  const Matrix6d symmetric = 0.5 * (information + information.transpose());
  const double min_eigenvalue = Eigen::SelfAdjointEigenSolver<Matrix6d>(symmetric).eigenvalues()(0);
  if (min_eigenvalue < -tolerance) {
    throw std::invalid_argument(what + ": information is not positive semi-definite (eigenvalue " +
                                std::to_string(min_eigenvalue) + ")");
  }
}

std::string edge_name(std::size_t from, std::size_t to) {
  return "edge " + std::to_string(from) + " -> " + std::to_string(to);
}

}  // namespace

void PoseGraph::add_node(std::size_t id, const Eigen::Isometry3d& pose, bool fixed) {
  if (contains(id)) throw std::invalid_argument("node " + std::to_string(id) + " already exists");
  require_rigid(pose, "pose of node " + std::to_string(id));
  index_.emplace(id, nodes_.size());
  nodes_.push_back(PoseNode{id, pose, fixed});
}

void PoseGraph::add_edge(const PoseEdge& edge) {
  const std::string name = edge_name(edge.from, edge.to);
  if (!contains(edge.from)) throw std::invalid_argument(name + ": unknown node " + std::to_string(edge.from));
  if (!contains(edge.to)) throw std::invalid_argument(name + ": unknown node " + std::to_string(edge.to));
  if (edge.from == edge.to) throw std::invalid_argument(name + ": an edge must join two different nodes");
  require_rigid(edge.T_from_to, name + ": measurement");
  require_information(edge.information, name);
  PoseEdge stored = edge;
  // Exactly symmetric from here on, so LLT and g2o's upper triangle see the same matrix.
  stored.information = 0.5 * (edge.information + edge.information.transpose());
  edges_.push_back(stored);
}

void PoseGraph::add_edge(std::size_t from, std::size_t to, const Eigen::Isometry3d& T_from_to,
                         const Matrix6d& information, EdgeKind kind) {
  add_edge(PoseEdge{from, to, T_from_to, information, kind});
}

void PoseGraph::set_pose(std::size_t id, const Eigen::Isometry3d& pose) {
  const std::size_t index = index_of(id);
  require_rigid(pose, "pose of node " + std::to_string(id));
  nodes_[index].pose = pose;
}

void PoseGraph::set_fixed(std::size_t id, bool fixed) { nodes_[index_of(id)].fixed = fixed; }

std::size_t PoseGraph::index_of(std::size_t id) const {
  const auto it = index_.find(id);
  if (it == index_.end()) throw std::invalid_argument("unknown node " + std::to_string(id));
  return it->second;
}

Eigen::Matrix<double, 6, 1> edge_residual(const PoseEdge& edge, const Eigen::Isometry3d& T_world_from,
                                          const Eigen::Isometry3d& T_world_to) {
  const Eigen::Isometry3d E = edge.T_from_to.inverse() * (T_world_from.inverse() * T_world_to);
  Eigen::Quaterniond q(E.rotation());
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  Eigen::Matrix<double, 6, 1> r;
  r.head<3>() = E.translation();
  r.tail<3>() = 2.0 * q.vec();
  return r;
}

Matrix6d information_sqrt(const Matrix6d& information) {
  const Eigen::LLT<Matrix6d> llt(information);
  if (llt.info() == Eigen::Success) {
    // information = L L^T, so S = L^T gives S^T S = information.
    return llt.matrixU();
  }
  // information = V D V^T; S = D^1/2 V^T. Directions with zero eigenvalue get a zero row of S.
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(information);
  const Eigen::Matrix<double, 6, 1> root = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return root.asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace arbor::backend
