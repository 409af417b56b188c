#include "arbor/frontend/lm_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace arbor::frontend {

double RobustLoss::weight(double d) const {
  d = std::abs(d);
  switch (kernel) {
    case RobustKernel::None:
      return 1.0;
    case RobustKernel::Loam:
      return std::max(0.0, 1.0 - 0.9 * d / scale_m);
    case RobustKernel::Bisquare: {
      if (d >= scale_m) return 0.0;
      const double u = 1.0 - (d / scale_m) * (d / scale_m);
      return u * u;
    }
  }
  return 1.0;
}

double RobustLoss::cost(double d) const {
  d = std::abs(d);
  switch (kernel) {
    case RobustKernel::None:
      return 0.5 * d * d;
    case RobustKernel::Loam: {
      const double zero = scale_m / 0.9;  // where the weight reaches 0; rho is flat beyond
      const double e = std::min(d, zero);
      return 0.5 * e * e - 0.3 * e * e * e / scale_m;
    }
    case RobustKernel::Bisquare: {
      const double c2 = scale_m * scale_m;
      if (d >= scale_m) return c2 / 6.0;
      const double u = 1.0 - d * d / c2;
      return c2 / 6.0 * (1.0 - u * u * u);
    }
  }
  return 0.5 * d * d;
}

const char* to_string(RobustKernel kernel) {
  switch (kernel) {
    case RobustKernel::None:
      return "none";
    case RobustKernel::Loam:
      return "loam";
    case RobustKernel::Bisquare:
      return "bisquare";
  }
  return "none";
}

RobustKernel robust_kernel_from_string(const std::string& name) {
  if (name == "none") return RobustKernel::None;
  if (name == "loam") return RobustKernel::Loam;
  if (name == "bisquare") return RobustKernel::Bisquare;
  throw std::invalid_argument("robust kernel '" + name + "': expected none, loam or bisquare");
}

void LmConfig::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("LmConfig: " + what); };
  if (max_iterations < 1) fail("max_iterations must be >= 1");
  if (reassociate_every < 1) fail("reassociate_every must be >= 1");
  if (min_residuals < 1) fail("min_residuals must be >= 1");
  if (!(initial_lambda > 0.0) || !std::isfinite(initial_lambda))
    fail("initial_lambda must be > 0 and finite");
  if (!(max_lambda > initial_lambda) || !std::isfinite(max_lambda))
    fail("max_lambda must exceed initial_lambda");
  if (!(degenerate_eigenvalue >= 0.0) || !std::isfinite(degenerate_eigenvalue))
    fail("degenerate_eigenvalue must be >= 0 and finite");
}

namespace {

// Zhang's remapping: the projector onto the eigenvectors of H whose eigenvalue (per residual) is
// at least the threshold. LOAM builds it as V^-1 V' with V' = V minus the weak rows; for the
// symmetric H (orthogonal V) that is this projector.
struct Conditioning {
  Eigen::VectorXd eigenvalues;
  Eigen::MatrixXd projector;
  bool degenerate = false;
};

Conditioning condition(const NormalEquations& ne, double threshold) {
  const int n = static_cast<int>(ne.g.size());
  Conditioning c;
  const Eigen::MatrixXd Hn = ne.H / std::max(1, ne.residuals);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Hn);
  c.eigenvalues = eig.eigenvalues();
  c.projector = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    if (c.eigenvalues[i] < threshold) {
      c.degenerate = true;
      continue;
    }
    const Eigen::VectorXd v = eig.eigenvectors().col(i);
    c.projector += v * v.transpose();
  }
  return c;
}

// The damped step, restricted to the well-conditioned subspace: the weak directions get a stiff
// penalty (so the solve stays well posed) and are then projected out exactly.
Eigen::VectorXd damped_step(const NormalEquations& ne, const Conditioning& c, double lambda) {
  const int n = static_cast<int>(ne.g.size());
  const double max_diag = std::max(ne.H.diagonal().maxCoeff(), 1e-12);
  const Eigen::VectorXd diag = ne.H.diagonal().cwiseMax(1e-9 * max_diag);
  Eigen::MatrixXd A = ne.H;
  A.diagonal() += lambda * diag;
  A += max_diag * (Eigen::MatrixXd::Identity(n, n) - c.projector);
  const Eigen::VectorXd delta = A.ldlt().solve(-c.projector * ne.g);
  return c.projector * delta;
}

bool is_small(const Eigen::VectorXd& delta, const Eigen::VectorXd& tolerance) {
  return (delta.cwiseAbs().array() < tolerance.array()).all();
}

}  // namespace

namespace {

// The solver's state between iterations; one method per phase keeps solve_lm readable.
class LmRun {
 public:
  LmRun(LeastSquaresProblem& problem, Eigen::VectorXd& x, const Eigen::VectorXd& tolerance,
        const LmConfig& config)
      : problem_(problem),
        x_(x),
        tolerance_(tolerance),
        config_(config),
        ne_(problem.dim()),
        trial_(problem.dim()) {
    lambda_ = config.initial_lambda;
    result_.stop_reason = "max iterations";
  }

  LmResult run() {
    for (int it = 0; it < config_.max_iterations; ++it) {
      if (need_association_ || since_association_ >= config_.reassociate_every) {
        if (!associate()) return result_;
      }
      if (step()) break;
    }
    result_.final_cost = cost_;
    return result_;
  }

 private:
  // Fresh correspondences at x; false when there are too few to go on.
  bool associate() {
    result_.residuals = problem_.associate(x_);
    ++result_.associations;
    if (result_.residuals < config_.min_residuals) {
      result_.stop_reason = "too few correspondences";
      result_.converged = false;
      return false;
    }
    cost_ = problem_.evaluate(x_, &ne_);
    if (result_.associations == 1) result_.initial_cost = cost_;
    cond_ = condition(ne_, config_.degenerate_eigenvalue);
    result_.eigenvalues = cond_.eigenvalues;
    result_.degenerate = result_.degenerate || cond_.degenerate;
    need_association_ = false;
    moved_since_association_ = false;
    since_association_ = 0;
    // The damping carries over: new correspondences rarely change how far the model can be trusted.
    return true;
  }

  // One damped step, accepted when it lowers the cost; true when the solver should stop.
  bool step() {
    ++result_.iterations;
    ++since_association_;
    const Eigen::VectorXd delta = damped_step(ne_, cond_, lambda_);
    const bool small = is_small(delta, tolerance_);
    const Eigen::VectorXd x_new = x_ + delta;
    // When the next iteration searches correspondences afresh, the trial's normal equations would
    // be thrown away unread: then only its cost is computed.
    const bool reassociate_next = since_association_ >= config_.reassociate_every;
    const double new_cost = problem_.evaluate(x_new, reassociate_next ? nullptr : &trial_);
    if (new_cost < cost_) {
      x_ = x_new;
      cost_ = new_cost;
      if (!reassociate_next) std::swap(ne_, trial_);
      moved_since_association_ = true;
      lambda_ = std::max(lambda_ / 3.0, 1e-12);
      nu_ = 2.0;
    } else if (!small) {
      lambda_ *= nu_;
      nu_ *= 2.0;
      if (lambda_ <= config_.max_lambda) return false;
      // No descent at any damping: the correspondences, not the step, are the problem.
      if (!moved_since_association_) {
        result_.stop_reason = "no descent";
        return true;
      }
      lambda_ = config_.initial_lambda;
      nu_ = 2.0;
      need_association_ = true;
      return false;
    }
    if (!small) return false;
    // Converged only when the correspondences in use were searched at (about) this x.
    if (!moved_since_association_ || since_association_ == 1) {
      result_.converged = true;
      result_.stop_reason = "small step";
      return true;
    }
    need_association_ = true;
    return false;
  }

  LeastSquaresProblem& problem_;
  Eigen::VectorXd& x_;
  const Eigen::VectorXd& tolerance_;
  const LmConfig& config_;
  LmResult result_;
  NormalEquations ne_, trial_;
  Conditioning cond_;
  double cost_ = 0.0;
  double lambda_ = 0.0;
  double nu_ = 2.0;
  bool need_association_ = true;
  bool moved_since_association_ = false;
  int since_association_ = 0;
};

}  // namespace

Eigen::VectorXd pose_step_tolerance(double rad, double m) {
  Eigen::VectorXd tolerance(6);
  tolerance << Eigen::Vector3d::Constant(rad), Eigen::Vector3d::Constant(m);
  return tolerance;
}

LmResult solve_lm(LeastSquaresProblem& problem, Eigen::VectorXd& x, const Eigen::VectorXd& step_tolerance,
                  const LmConfig& config) {
  config.validate();
  const int n = problem.dim();
  if (n < 1 || x.size() != n || step_tolerance.size() != n)
    throw std::invalid_argument(
        "solve_lm: x, step_tolerance and the problem must have the same dimension >= 1");
  return LmRun(problem, x, step_tolerance, config).run();
}

}  // namespace arbor::frontend
