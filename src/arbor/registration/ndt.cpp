// NDT registration (the paper's eq. 3-5 in Magnusson's 2009 formulation, ch. 6): Newton's method on
// the score with its analytic gradient and Hessian, coarse to fine over cube sizes.
#include "arbor/registration/ndt.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "arbor/core/kdtree.hpp"
#include "arbor/core/se3.hpp"

namespace arbor::registration {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// Points per block of the parallel sums. Blocks are fixed by the point count alone and summed in
// block order, so the result does not depend on the thread count or on scheduling.
constexpr std::size_t kBlock = 512;
constexpr std::size_t kMinPoints = 6;  // six parameters
constexpr std::size_t kMinCells = 3;
// A cloud whose smallest principal variance is below this share of the largest is (nearly) one
// plane or line: thinner than 1 % of its extent. The translation along it is then unobservable.
constexpr double kFlatRatio = 1e-4;
constexpr double kArmijo = 1e-4;  // sufficient-decrease constant of the line search

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw std::invalid_argument(std::string("ndt.") + field + ": " + why);
}

// Magnusson 2009, eq. 6.8-6.9: a point at Mahalanobis distance q from a cube scores
// -d1 exp(-d2 q / 2), the Gaussian part of a Gaussian + uniform mixture fitted to a Gaussian with
// outlier_ratio weight on the uniform part (c1, c2 normalised over one cube).
struct ScoreConstants {
  double d1 = 0.0;  // < 0
  double d2 = 0.0;  // > 0
};

ScoreConstants score_constants(double outlier_ratio, double resolution_m) {
  const double c1 = 10.0 * (1.0 - outlier_ratio);
  const double c2 = outlier_ratio / (resolution_m * resolution_m * resolution_m);
  const double d3 = -std::log(c2);
  ScoreConstants k;
  k.d1 = -std::log(c1 + c2) - d3;
  k.d2 = -2.0 * std::log((-std::log(c1 * std::exp(-0.5) + c2) - d3) / k.d1);
  return k;
}

// Score s = sum of -d1 exp(-d2 q / 2) (eq. 5 with Magnusson's constants) and its derivatives in the
// increment parameters p = (tx, ty, tz, roll, pitch, yaw) at p = 0.
struct Derivatives {
  double score = 0.0;
  Vector6d gradient = Vector6d::Zero();
  Matrix6d hessian = Matrix6d::Zero();
  std::size_t hits = 0;  ///< points scored against at least one cube

  void add(const Derivatives& o) {
    score += o.score;
    gradient += o.gradient;
    hessian += o.hessian;
    hits += o.hits;
  }
};

// One source point y (already in the target frame by the current pose) against its cubes.
// The increment moves it to y(p) = Rz(yaw) Ry(pitch) Rx(roll) y + t, so at p = 0 (Magnusson's
// eq. 6.19-6.21 with all angles zero, a few cross products):
//   dy/dp = J = [ I | e_x x y, e_y x y, e_z x y ] = [ I | S ],  S = -[y]x,
//   d2y/dp_a dp_b = G_a G_b y for rotations a, b with a the outer factor (G_a y = e_a x y), else 0.
// With x = y - mean, C = inverse covariance, b = C x, e = exp(-d2 x'b / 2), w = d1 d2 e
// (eq. 6.12-6.13):
//   ds/dp = w J'b,
//   d2s/dp dp' = w (J'(C - d2 b b')J + [b' d2y/dp_i dp_j]).
// J is the point's, so the cubes are summed first (u = sum w b, P = sum w (C - d2 b b')) and J
// applied once: s gets J'u and J'P J + [u' d2y/dp_i dp_j], linear in u.
void add_point(const Eigen::Vector3d& y, const NdtCell* const* cells, std::size_t n, const ScoreConstants& k,
               Derivatives& d) {
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  bool any = false;
  for (std::size_t c = 0; c < n; ++c) {
    const Eigen::Vector3d x = y - cells[c]->mean;
    const Eigen::Matrix3d& C = cells[c]->inverse_covariance;
    const Eigen::Vector3d b = C * x;
    const double e = std::exp(-0.5 * k.d2 * x.dot(b));
    if (!(e > 0.0)) continue;  // too far to matter (or not finite)
    const double w = k.d1 * k.d2 * e;
    d.score -= k.d1 * e;
    u += w * b;
    P += w * (C - k.d2 * b * b.transpose());
    any = true;
  }
  if (n > 0) ++d.hits;
  if (!any) return;
  Eigen::Matrix3d S;
  S << 0.0, y.z(), -y.y(), -y.z(), 0.0, y.x(), y.y(), -y.x(), 0.0;
  d.gradient.head<3>() += u;
  d.gradient.tail<3>() += S.transpose() * u;
  const Eigen::Matrix3d PS = P * S;
  Eigen::Matrix3d second;  // u' d2y/dp_a dp_b over (roll, pitch, yaw)
  second(0, 0) = -u.y() * y.y() - u.z() * y.z();
  second(1, 1) = -u.x() * y.x() - u.z() * y.z();
  second(2, 2) = -u.x() * y.x() - u.y() * y.y();
  second(1, 0) = second(0, 1) = u.x() * y.y();
  second(2, 0) = second(0, 2) = u.x() * y.z();
  second(2, 1) = second(1, 2) = u.y() * y.z();
  d.hessian.topLeftCorner<3, 3>() += P;
  d.hessian.topRightCorner<3, 3>() += PS;
  d.hessian.bottomLeftCorner<3, 3>() += PS.transpose();
  d.hessian.bottomRightCorner<3, 3>() += S.transpose() * PS + second;
}

struct Problem {
  const std::vector<Eigen::Vector3d>& source;  ///< finite points
  NdtNeighbours neighbours;
  tbb::task_arena& arena;
};

Derivatives evaluate(const Problem& pb, const NdtGrid& grid, const ScoreConstants& k,
                     const Eigen::Isometry3d& T) {
  const std::size_t blocks = (pb.source.size() + kBlock - 1) / kBlock;
  std::vector<Derivatives> partial(blocks);
  pb.arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        const NdtCell* cells[7];
                        for (std::size_t b = r.begin(); b != r.end(); ++b) {
                          const std::size_t end = std::min(pb.source.size(), (b + 1) * kBlock);
                          for (std::size_t i = b * kBlock; i < end; ++i) {
                            const Eigen::Vector3d y = T * pb.source[i];
                            add_point(y, cells, grid.neighbour_cells(y, pb.neighbours, cells), k, partial[b]);
                          }
                        }
                      });
  });
  Derivatives total;
  for (const Derivatives& p : partial) total.add(p);
  return total;
}

// The Newton step for minimising f = -s: solve H_f step = -g_f. Far from the optimum many points
// sit in the concave tails of their Gaussians and H_f is indefinite, where a plain Newton step
// heads for a saddle or a maximum of f; taking the eigenvalues' magnitudes (floored at 1e-6 of the
// largest) keeps it a descent direction with Newton's scaling wherever the model is convex.
// False when the Hessian is zero or not finite.
bool newton_step(const Derivatives& d, double max_step, Vector6d& step) {
  if (!d.hessian.allFinite() || !d.gradient.allFinite()) return false;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(-d.hessian);
  if (es.info() != Eigen::Success) return false;
  const Vector6d lambda = es.eigenvalues().cwiseAbs();
  const double largest = lambda.maxCoeff();
  if (!(largest > 0.0)) return false;
  const Vector6d inv = lambda.cwiseMax(1e-6 * largest).cwiseInverse();
  step = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose() * d.gradient;
  const double norm = step.norm();
  if (norm > max_step) step *= max_step / norm;
  return step.allFinite();
}

// A converged pose should be a strict local maximum of the score; where it is not, some direction
// is unconstrained by the scene and the pose along it is arbitrary.
bool at_a_maximum(const Derivatives& d) {
  if (!d.hessian.allFinite()) return false;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> es(-d.hessian, Eigen::EigenvaluesOnly);
  return es.info() == Eigen::Success && es.eigenvalues()(0) > 1e-12 * es.eigenvalues()(5);
}

Eigen::Isometry3d increment(const Vector6d& p) {
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() =
      (Eigen::AngleAxisd(p(5), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p(4), Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(p(3), Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  D.translation() = p.head<3>();
  return D;
}

struct Stage {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Derivatives at_end;  ///< at T
  int iterations = 0;
  bool converged = false;
  std::string failure;  ///< why it stopped early
};

// Newton iterations on one grid. The line search is a backtracking (Armijo) one rather than
// More-Thuente: each trial evaluates the score, gradient and Hessian in one pass, so an accepted
// trial's derivatives serve the next iteration, and a Newton step capped at max_step is accepted
// at full length almost always; More-Thuente's interval updates would add evaluations for
// nothing. The score is only piecewise smooth (points change cubes), which sufficient decrease
// tolerates. Halving until the trial step is below step_epsilon bounds the trials per iteration;
// when none decreases the score the pose is stationary to within step_epsilon: converged.
Stage run_stage(const Problem& pb, const NdtGrid& grid, const NdtConfig& config,
                const Eigen::Isometry3d& T0) {
  const ScoreConstants k = score_constants(config.outlier_ratio, grid.resolution_m());
  Stage st;
  st.T = T0;
  st.at_end = evaluate(pb, grid, k, st.T);
  if (st.at_end.hits == 0) {
    st.failure = "no source point falls in or next to a target cube";
    return st;
  }
  while (st.iterations < config.max_iterations) {
    ++st.iterations;
    Vector6d step;
    if (!newton_step(st.at_end, config.max_step, step)) {
      st.failure = "singular Hessian";
      return st;
    }
    const double slope = -st.at_end.gradient.dot(step);  // df/dalpha at 0, < 0
    bool moved = false;
    for (double alpha = 1.0; alpha * step.norm() >= config.step_epsilon && !moved; alpha *= 0.5) {
      const Eigen::Isometry3d T_try = increment(alpha * step) * st.T;
      const Derivatives trial = evaluate(pb, grid, k, T_try);
      if (-trial.score <= -st.at_end.score + kArmijo * alpha * slope) {
        st.T = T_try;
        st.at_end = trial;
        moved = true;
      }
    }
    if (!moved) {
      st.converged = true;
      return st;
    }
  }
  st.failure = "no convergence in " + std::to_string(config.max_iterations) + " iterations";
  return st;
}

std::vector<Eigen::Vector3d> finite_points(const std::vector<Eigen::Vector3f>& pts) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(pts.size());
  for (const Eigen::Vector3f& p : pts)
    if (p.allFinite()) out.push_back(p.cast<double>());
  return out;
}

bool flat(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : pts) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d lambda = es.eigenvalues();
  return !(lambda(0) > kFlatRatio * lambda(2));
}

// Fitness (mean squared distance to the nearest target point over the inliers) and inlier ratio,
// as registration_result.hpp defines them. A local twin of icp.cpp's score_alignment until the two
// are unified; the NN queries run in the same fixed blocks as the NDT sums.
void score_fitness(const std::vector<Eigen::Vector3d>& source, const std::vector<Eigen::Vector3f>& target,
                   const Eigen::Isometry3d& T, double max_distance_m, tbb::task_arena& arena,
                   RegistrationResult& result) {
  std::vector<Eigen::Vector3f> finite_target;
  finite_target.reserve(target.size());
  for (const Eigen::Vector3f& p : target)
    if (p.allFinite()) finite_target.push_back(p);
  const KdTree3f tree(std::move(finite_target));
  const std::size_t blocks = (source.size() + kBlock - 1) / kBlock;
  std::vector<double> sum(blocks, 0.0);
  std::vector<std::size_t> inliers(blocks, 0);
  const double max_sq = max_distance_m * max_distance_m;
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t b = r.begin(); b != r.end(); ++b) {
                          const std::size_t end = std::min(source.size(), (b + 1) * kBlock);
                          for (std::size_t i = b * kBlock; i < end; ++i) {
                            std::uint32_t idx = 0;
                            float d2 = 0.0f;
                            if (tree.knn((T * source[i]).cast<float>(), 1, &idx, &d2) == 1 && d2 <= max_sq) {
                              sum[b] += d2;
                              ++inliers[b];
                            }
                          }
                        }
                      });
  });
  double total = 0.0;
  std::size_t count = 0;
  for (std::size_t b = 0; b < blocks; ++b) {
    total += sum[b];
    count += inliers[b];
  }
  result.fitness = count > 0 ? total / static_cast<double>(count) : std::numeric_limits<double>::infinity();
  result.inlier_ratio =
      source.empty() ? 0.0 : static_cast<double>(count) / static_cast<double>(source.size());
}

// Why the inputs cannot be registered, or empty.
std::string input_problem(const std::vector<Eigen::Vector3d>& source,
                          const std::vector<Eigen::Vector3d>& target, const Eigen::Isometry3d& guess) {
  if (!guess.matrix().allFinite()) return "the guess is not finite";
  if (source.size() < kMinPoints || target.size() < kMinPoints)
    return "fewer than " + std::to_string(kMinPoints) + " finite points (source " +
           std::to_string(source.size()) + ", target " + std::to_string(target.size()) + ")";
  if (flat(source)) return "the source points lie (nearly) on one plane or line";
  if (flat(target)) return "the target points lie (nearly) on one plane or line";
  return {};
}

std::unique_ptr<tbb::task_arena> make_arena(int threads) {
  return std::make_unique<tbb::task_arena>(threads > 0 ? threads : int{tbb::task_arena::automatic});
}

}  // namespace

void NdtConfig::validate() const {
  require(std::isfinite(resolution_m) && resolution_m > 0.0, "resolution_m", "must be positive and finite");
  double previous = std::numeric_limits<double>::infinity();
  for (const double r : coarse_resolutions_m) {
    require(std::isfinite(r) && r > resolution_m && r < previous, "coarse_resolutions_m",
            "must be finite, decreasing (coarsest first) and above resolution_m");
    previous = r;
  }
  require(min_points_per_cell >= 3, "min_points_per_cell", "must be at least 3 (a covariance needs them)");
  require(outlier_ratio > 0.0 && outlier_ratio < 1.0, "outlier_ratio", "must be in (0, 1)");
  require(min_eigen_ratio > 0.0 && min_eigen_ratio <= 1.0, "min_eigen_ratio", "must be in (0, 1]");
  require(max_iterations >= 1, "max_iterations", "must be at least 1");
  require(std::isfinite(step_epsilon) && step_epsilon > 0.0, "step_epsilon", "must be positive and finite");
  require(std::isfinite(max_step) && max_step > 0.0, "max_step", "must be positive and finite");
  require(std::isfinite(max_correspondence_distance_m) && max_correspondence_distance_m > 0.0,
          "max_correspondence_distance_m", "must be positive and finite");
  require(threads >= 0, "threads", "must be 0 (all cores) or positive");
}

RegistrationResult ndt_align(const std::vector<Eigen::Vector3f>& source,
                             const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& guess,
                             const NdtConfig& config) {
  config.validate();
  std::vector<NdtGrid> grids;
  std::vector<const NdtGrid*> stages;
  grids.reserve(config.coarse_resolutions_m.size() + 1);
  for (const double r : config.coarse_resolutions_m)
    grids.emplace_back(target, r, config.min_points_per_cell, config.min_eigen_ratio);
  grids.emplace_back(target, config.resolution_m, config.min_points_per_cell, config.min_eigen_ratio);
  for (const NdtGrid& g : grids) stages.push_back(&g);
  return ndt_align(source, stages, target, guess, config);
}

RegistrationResult ndt_align(const std::vector<Eigen::Vector3f>& source,
                             const std::vector<const NdtGrid*>& stages,
                             const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& guess,
                             const NdtConfig& config) {
  config.validate();
  require(!stages.empty(), "stages", "at least one grid is needed");
  for (const NdtGrid* g : stages) require(g != nullptr, "stages", "a grid is null");
  RegistrationResult result;
  result.T_target_source = guess;
  const std::vector<Eigen::Vector3d> src = finite_points(source);
  std::string problem = input_problem(src, finite_points(target), guess);
  const NdtGrid& last = *stages.back();
  if (problem.empty() && last.cells() < kMinCells)
    problem = "only " + std::to_string(last.cells()) + " target cubes of " +
              std::to_string(last.resolution_m()) + " m with enough points (need " +
              std::to_string(kMinCells) + ")";
  if (!problem.empty()) {
    result.message = "ndt: " + problem;
    return result;
  }
  const std::unique_ptr<tbb::task_arena> arena = make_arena(config.threads);
  const Problem pb{src, config.neighbours, *arena};
  Eigen::Isometry3d T = guess;
  Stage st;
  for (std::size_t s = 0; s < stages.size(); ++s) {
    // A coarse stage that fails (too few cubes, nothing in reach) leaves the pose to the next one.
    if (s + 1 < stages.size() && stages[s]->cells() < kMinCells) continue;
    st = run_stage(pb, *stages[s], config, T);
    result.iterations += st.iterations;
    if (st.at_end.hits > 0) T = st.T;
  }
  result.ndt_iterations = result.iterations;
  T.linear() = orthonormalise(T.linear());
  result.T_target_source = T;
  const ScoreConstants k = score_constants(config.outlier_ratio, last.resolution_m());
  result.ndt_score = st.at_end.score / (-k.d1 * static_cast<double>(src.size()));
  if (config.score_result)
    score_fitness(src, target, T, config.max_correspondence_distance_m, *arena, result);
  if (st.converged && !at_a_maximum(st.at_end)) {
    st.converged = false;
    st.failure = "the score's Hessian at the result is not negative definite (degenerate geometry)";
  }
  result.converged = st.converged;
  if (!st.converged) result.message = "ndt: " + st.failure;
  return result;
}

}  // namespace arbor::registration
