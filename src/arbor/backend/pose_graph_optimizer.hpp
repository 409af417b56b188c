#pragma once
// Pose-graph optimisation (the back end of the paper's pipeline): nonlinear least squares over all
// node poses, odometry edges as plain squares, loop edges under a robust loss. Ceres does the work
// but stays inside pose_graph_optimizer.cpp.
#include <string>

#include "arbor/backend/pose_graph.hpp"

namespace arbor::backend {

/// Robust loss rho(s) of a loop edge, s = squared whitened residual, a = loop_loss_scale (Ceres'
/// definitions): Cauchy a^2 log(1 + s / a^2); Huber s for s <= a^2, else 2 a sqrt(s) - a^2; None s.
enum class LossKind { Cauchy, Huber, None };

struct OptimizerConfig {
  int max_iterations = 100;               ///< Levenberg-Marquardt iterations, >= 1
  LossKind loop_loss = LossKind::Cauchy;  ///< robust loss on Loop edges (Odometry edges never get one)
  /// Scale a of the loss, in units of the whitened residual (1 = one standard deviation); > 0.
  double loop_loss_scale = 1.0;
  int threads = 0;                   ///< Ceres threads; 0 = std::thread::hardware_concurrency()
  double function_tolerance = 1e-9;  ///< stop when |cost change| / cost falls below this; > 0
  /// Without any fixed node the graph can slide freely as a whole (gauge freedom); when true the first
  /// node in insertion order is held constant in that case.
  bool fix_first_if_none_fixed = true;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

struct OptimizationSummary {
  double initial_cost = 0.0;  ///< pose_graph_cost() before optimising
  double final_cost = 0.0;    ///< and after
  int iterations = 0;         ///< solver iterations, successful and rejected steps together
  /// The solution is usable and the solver converged, or its last relative cost change was below
  /// function_tolerance (it had stopped improving when it ran out of iterations).
  bool converged = false;
  std::string message;  ///< the solver's report of why it stopped
  double time_s = 0.0;  ///< wall time of optimize(), seconds
};

/// Optimises every node reachable by an edge, starting from the current poses, and writes the
/// result back into `graph` (nodes without edges and fixed nodes keep their pose). A graph with no
/// edges returns converged with zero cost. The poses are written back only when the solution is
/// usable. With threads == 1 the result is reproducible bit for bit. With more threads Ceres 2.1 adds
/// up per-thread partial costs in an order that depends on scheduling, so the last bits may differ
/// between runs (serial and parallel agree to ~1e-9 m on the parking-garage graph). Throws
/// std::invalid_argument when the config is invalid.
OptimizationSummary optimize(PoseGraph& graph, const OptimizerConfig& config = {});

/// A local solve of the newest part of the graph, as loop closure runs it online: only the nodes
/// from position `first_free` of nodes() on move; the edges among the older nodes are left out and an
/// older node tied to a free one by an edge is held where it is. Its cost is that of the free part,
/// not of the whole graph. first_free = 0 is optimize().
OptimizationSummary optimize_recent(PoseGraph& graph, std::size_t first_free,
                                    const OptimizerConfig& config = {});

/// The cost optimize() minimises, at the current poses: 0.5 * sum over edges of rho(|S r|^2), with S
/// the square root of the edge's information (information_sqrt), r its residual (edge_residual) and
/// rho the loop loss of `config` on Loop edges and the identity on Odometry edges. Equals Ceres'
/// initial cost on the same graph.
double pose_graph_cost(const PoseGraph& graph, const OptimizerConfig& config = {});

}  // namespace arbor::backend
