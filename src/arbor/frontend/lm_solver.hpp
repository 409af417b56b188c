#pragma once
// A small dense Levenberg-Marquardt solver for a handful of parameters (the 3 of each LeGO-LOAM
// odometry step, the 6 of scan-to-map mapping), with robust (IRLS) weights, periodic re-search of
// correspondences and Zhang's degeneracy remapping.
#include <Eigen/Core>

#include <string>

namespace arbor::frontend {

/// Robust loss rho(d) on a non-negative residual distance d, with the IRLS weight w = rho'(d) / d.
///   None:     rho = d^2 / 2,                                         w = 1
///   Loam:     rho = d^2 / 2 - 0.3 d^3 / c   (d < c / 0.9),           w = 1 - 0.9 d / c
///             (LOAM's weight 1 - 0.9 |d| with c = 1 m; constant beyond its zero)
///   Bisquare: rho = c^2/6 (1 - (1 - (d/c)^2)^3)   (d < c),           w = (1 - (d/c)^2)^2
///             (Tukey; constant c^2/6 beyond c)
enum class RobustKernel { None, Loam, Bisquare };

struct RobustLoss {
  RobustKernel kernel = RobustKernel::Bisquare;
  double scale_m = 1.0;  ///< c above, metres
  double weight(double d) const;
  double cost(double d) const;
};

const char* to_string(RobustKernel kernel);
/// Parses "none", "loam", "bisquare"; throws std::invalid_argument naming the accepted values.
RobustKernel robust_kernel_from_string(const std::string& name);

/// Weighted Gauss-Newton normal equations H = sum w J^T J, g = sum w J^T r, over the active
/// parameters, and the robust cost sum rho(d) of the same residuals.
struct NormalEquations {
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
  double cost = 0.0;
  int residuals = 0;  ///< correspondences that contributed (a 2-D edge residual counts once)

  explicit NormalEquations(int dim = 0) { reset(dim); }
  void reset(int dim) {
    H.setZero(dim, dim);
    g.setZero(dim);
    cost = 0.0;
    residuals = 0;
  }
};

/// The normal equations of a 6-parameter pose problem over one block of residuals. Problems sum
/// their blocks in a fixed order, so that a parallel evaluation gives the same sums on any thread count.
struct PoseNormalSum {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  double cost = 0.0;
  int residuals = 0;
  PoseNormalSum& operator+=(const PoseNormalSum& o) {
    H += o.H;
    g += o.g;
    cost += o.cost;
    residuals += o.residuals;
    return *this;
  }
};

/// What the solver minimises. Implementations hold correspondences that `associate` re-searches
/// and `evaluate` keeps fixed, so that LM's accept/reject test compares like with like.
class LeastSquaresProblem {
 public:
  virtual ~LeastSquaresProblem() = default;
  virtual int dim() const = 0;
  /// Re-searches correspondences at x and re-estimates any robust scale; returns how many there are.
  virtual int associate(const Eigen::VectorXd& x) = 0;
  /// Robust cost at x over the current correspondences; also fills `ne` (linearised at x) if given.
  virtual double evaluate(const Eigen::VectorXd& x, NormalEquations* ne) const = 0;
};

struct LmConfig {
  int max_iterations = 30;       ///< linearisations (accepted or rejected steps)
  int reassociate_every = 5;     ///< re-search correspondences every this many iterations
  int min_residuals = 10;        ///< fewer correspondences than this: stop, not converged
  double initial_lambda = 1e-4;  ///< damping, relative to diag(H) (Marquardt scaling)
  double max_lambda = 1e6;       ///< give up when damping grows past this without descent
  /// Degeneracy (Zhang, Kaess and Singh, ICRA 2016): an eigenvalue of H / residuals below this is a
  /// direction the data do not constrain; steps are projected off it (LOAM's matP remapping).
  /// Units are those of the parameters (rad, m) squared per residual.
  double degenerate_eigenvalue = 0.01;
  void validate() const;  ///< throws std::invalid_argument naming the field
};

struct LmResult {
  bool converged = false;   ///< stopped on a small step right after a fresh association
  bool degenerate = false;  ///< some direction was below LmConfig::degenerate_eigenvalue
  int iterations = 0;
  int associations = 0;
  int residuals = 0;            ///< correspondences at the last association
  double initial_cost = 0.0;    ///< robust cost at the first association
  double final_cost = 0.0;      ///< robust cost at the solution, last correspondences
  Eigen::VectorXd eigenvalues;  ///< of H / residuals at the last association, ascending
  std::string stop_reason;      ///< "small step", "max iterations", "too few correspondences", "no descent"
};

/// The step tolerance of a 6-parameter pose (roll, pitch, yaw, x, y, z): rad for the angles, m for
/// the translation.
Eigen::VectorXd pose_step_tolerance(double rad, double m);

/// Minimises `problem` from x (updated in place). Converges when every |delta_i| <
/// step_tolerance[i] on the first step after a re-association (so the final correspondences are
/// the ones of the solution, not of the starting guess).
LmResult solve_lm(LeastSquaresProblem& problem, Eigen::VectorXd& x, const Eigen::VectorXd& step_tolerance,
                  const LmConfig& config);

}  // namespace arbor::frontend
