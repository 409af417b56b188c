#include "arbor/backend/pose_graph_optimizer.hpp"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <thread>
#include <vector>

namespace arbor::backend {
namespace {

// Residual of one edge for Ceres, on positions p and unit quaternions q (Eigen's x, y, z, w storage,
// the layout ceres::EigenQuaternionManifold expects):
//
//     T_from^-1 T_to :  q_rel = q_a^* q_b,        p_rel = q_a^* (p_b - p_a)
//     E = T_m^-1 (.) :  q_e   = q_m^* q_rel,      p_e   = q_m^* (p_rel - p_m)
//     residual       =  S * (p_e, 2 vec(q_e)),    S^T S = information
//
// This is edge_residual() of pose_graph.hpp except that q_e is not sign-normalised: the squared norm
// is the same for q_e and -q_e, and a branch on the sign would make the cost non-smooth for autodiff.
class EdgeCost {
 public:
  EdgeCost(const Eigen::Isometry3d& T_from_to, const Matrix6d& sqrt_information)
      : p_m_(T_from_to.translation()),
        q_m_inverse_(Eigen::Quaterniond(T_from_to.rotation()).conjugate()),
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* p_a_ptr, const T* q_a_ptr, const T* p_b_ptr, const T* q_b_ptr, T* out) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_a(p_a_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q_a(q_a_ptr);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> p_b(p_b_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> q_b(q_b_ptr);
    const Eigen::Quaternion<T> q_a_inverse = q_a.conjugate();
    const Eigen::Quaternion<T> q_m_inverse = q_m_inverse_.cast<T>();
    const Eigen::Matrix<T, 3, 1> p_rel = q_a_inverse * (p_b - p_a);
    const Eigen::Quaternion<T> q_e = q_m_inverse * (q_a_inverse * q_b);
    Eigen::Matrix<T, 6, 1> r;
    r.template head<3>() = q_m_inverse * (p_rel - p_m_.cast<T>());
    r.template tail<3>() = T(2.0) * q_e.vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> residual(out);
    residual = sqrt_information_.cast<T>() * r;
    return true;
  }

 private:
  Eigen::Vector3d p_m_;
  Eigen::Quaterniond q_m_inverse_;
  Matrix6d sqrt_information_;
};

std::unique_ptr<ceres::LossFunction> make_loop_loss(const OptimizerConfig& config) {
  switch (config.loop_loss) {
    case LossKind::Cauchy:
      return std::make_unique<ceres::CauchyLoss>(config.loop_loss_scale);
    case LossKind::Huber:
      return std::make_unique<ceres::HuberLoss>(config.loop_loss_scale);
    case LossKind::None:
      break;
  }
  return nullptr;
}

// The parameter blocks: one position and one quaternion per node, in nodes() order.
struct PoseBlocks {
  std::vector<std::array<double, 3>> positions;
  std::vector<std::array<double, 4>> quaternions;  ///< x, y, z, w

  explicit PoseBlocks(const PoseGraph& graph) {
    positions.reserve(graph.size());
    quaternions.reserve(graph.size());
    for (const PoseNode& node : graph.nodes()) {
      const Eigen::Vector3d t = node.pose.translation();
      const Eigen::Quaterniond q = Eigen::Quaterniond(node.pose.rotation()).normalized();
      positions.push_back({t.x(), t.y(), t.z()});
      quaternions.push_back({q.x(), q.y(), q.z(), q.w()});
    }
  }

  Eigen::Isometry3d pose(std::size_t index) const {
    const std::array<double, 3>& p = positions[index];
    const std::array<double, 4>& q = quaternions[index];
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    return T;
  }
};

// Holds the losses and the manifold itself so the Problem may share one instance among many blocks.
struct ProblemParts {
  std::unique_ptr<ceres::LossFunction> loop_loss;
  ceres::EigenQuaternionManifold quaternion_manifold;
};

ceres::Problem::Options problem_options() {
  ceres::Problem::Options options;
  options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return options;
}

void build_problem(const PoseGraph& graph, const OptimizerConfig& config, std::size_t first_free,
                   PoseBlocks& blocks, ProblemParts& parts, ceres::Problem& problem) {
  parts.loop_loss = make_loop_loss(config);
  for (const PoseEdge& edge : graph.edges()) {
    const std::size_t a = graph.index_of(edge.from);
    const std::size_t b = graph.index_of(edge.to);
    if (a < first_free && b < first_free) continue;  // both held: the edge cannot change anything
    auto* cost = new ceres::AutoDiffCostFunction<EdgeCost, 6, 3, 4, 3, 4>(
        new EdgeCost(edge.T_from_to, information_sqrt(edge.information)));
    ceres::LossFunction* loss = edge.kind == EdgeKind::Loop ? parts.loop_loss.get() : nullptr;
    problem.AddResidualBlock(cost, loss, blocks.positions[a].data(), blocks.quaternions[a].data(),
                             blocks.positions[b].data(), blocks.quaternions[b].data());
  }
  const std::vector<PoseNode>& nodes = graph.nodes();
  const bool any_fixed = std::any_of(nodes.begin(), nodes.end(), [](const PoseNode& n) { return n.fixed; });
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    double* q = blocks.quaternions[i].data();
    if (!problem.HasParameterBlock(q)) continue;  // a node without edges is not part of the problem
    problem.SetManifold(q, &parts.quaternion_manifold);
    if (nodes[i].fixed || i < first_free || (i == 0 && !any_fixed && config.fix_first_if_none_fixed)) {
      problem.SetParameterBlockConstant(blocks.positions[i].data());
      problem.SetParameterBlockConstant(q);
    }
  }
}

// SuiteSparse's supernodal Cholesky is the fastest for pose graphs; Eigen's sparse Cholesky is the
// portable fallback; conjugate gradients on the normal equations needs no sparse library at all.
void choose_linear_solver(ceres::Solver::Options& options) {
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)) {
    options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  } else if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) {
    options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
    options.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  } else {
    options.linear_solver_type = ceres::CGNR;
    options.preconditioner_type = ceres::JACOBI;
  }
}

ceres::Solver::Options solver_options(const OptimizerConfig& config) {
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  choose_linear_solver(options);
  options.max_num_iterations = config.max_iterations;
  options.function_tolerance = config.function_tolerance;
  const unsigned hardware = std::max(1U, std::thread::hardware_concurrency());
  options.num_threads = config.threads == 0 ? static_cast<int>(hardware) : config.threads;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  return options;
}

bool has_converged(const ceres::Solver::Summary& summary, double function_tolerance) {
  if (!summary.IsSolutionUsable()) return false;
  if (summary.termination_type == ceres::CONVERGENCE) return true;
  if (summary.iterations.empty()) return false;
  const ceres::IterationSummary& last = summary.iterations.back();
  return std::abs(last.cost_change) <= function_tolerance * std::max(last.cost, 1e-300);
}

}  // namespace

void OptimizerConfig::validate() const {
  if (max_iterations < 1) throw std::invalid_argument("OptimizerConfig: max_iterations must be >= 1");
  if (!(std::isfinite(loop_loss_scale) && loop_loss_scale > 0.0)) {
    throw std::invalid_argument("OptimizerConfig: loop_loss_scale must be finite and > 0");
  }
  if (threads < 0) throw std::invalid_argument("OptimizerConfig: threads must be >= 0 (0 = all cores)");
  if (!(std::isfinite(function_tolerance) && function_tolerance > 0.0)) {
    throw std::invalid_argument("OptimizerConfig: function_tolerance must be finite and > 0");
  }
}

OptimizationSummary optimize(PoseGraph& graph, const OptimizerConfig& config) {
  return optimize_recent(graph, 0, config);
}

OptimizationSummary optimize_recent(PoseGraph& graph, std::size_t first_free, const OptimizerConfig& config) {
  config.validate();
  const auto start = std::chrono::steady_clock::now();
  OptimizationSummary result;
  if (graph.edges().empty()) {
    result.converged = true;
    result.message = "no edges, nothing to optimise";
    result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }
  PoseBlocks blocks(graph);
  ProblemParts parts;
  ceres::Problem problem(problem_options());
  build_problem(graph, config, first_free, blocks, parts, problem);
  if (problem.NumResidualBlocks() == 0) {
    result.converged = true;
    result.message = "no edge reaches a free node, nothing to optimise";
    result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }

  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(config), &problem, &summary);

  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.converged = has_converged(summary, config.function_tolerance);
  result.message = summary.message;
  if (summary.IsSolutionUsable()) {
    for (std::size_t i = 0; i < graph.size(); ++i) {
      const double* q = blocks.quaternions[i].data();
      if (problem.HasParameterBlock(q) && !problem.IsParameterBlockConstant(q)) {
        graph.set_pose(graph.nodes()[i].id, blocks.pose(i));
      }
    }
  }
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

double pose_graph_cost(const PoseGraph& graph, const OptimizerConfig& config) {
  config.validate();
  const std::unique_ptr<ceres::LossFunction> loop_loss = make_loop_loss(config);
  double cost = 0.0;
  for (const PoseEdge& edge : graph.edges()) {
    const Eigen::Matrix<double, 6, 1> r =
        information_sqrt(edge.information) *
        edge_residual(edge, graph.node(edge.from).pose, graph.node(edge.to).pose);
    const double s = r.squaredNorm();
    double rho[3] = {s, 1.0, 0.0};
    if (edge.kind == EdgeKind::Loop && loop_loss) loop_loss->Evaluate(s, rho);
    cost += 0.5 * rho[0];
  }
  return cost;
}

}  // namespace arbor::backend
