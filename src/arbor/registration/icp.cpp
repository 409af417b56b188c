#include "arbor/registration/icp.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "arbor/core/kdtree.hpp"
#include "arbor/core/se3.hpp"

namespace arbor::registration {

using Vector6d = Eigen::Matrix<double, 6, 1>;

namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("icp.") + field + ": " + why);
}

// A neighbourhood is planar when its thinnest spread is clearly below the next one (variance
// ratio 1 : 3 or flatter): only then is the normal defined. A line (two small eigenvalues) or a
// blob (three similar ones) is not. Stricter ratios drop the noisy canopy surfaces of a vineyard,
// the main constraint along its rows (at 1/9 half the canopy was out and ICP slid along the row).
constexpr double kPlanarEigenRatio = 1.0 / 3.0;
// A middle eigenvalue below this (m^2) is a cluster of (near) duplicates, whatever the ratio.
constexpr double kMinSpreadSq = 1e-12;
// Directions of a 6x6 normal or information matrix whose eigenvalue is below this fraction of the
// largest count as unconstrained. A single exact plane gives ~1e-16; real scans give > 1e-4.
constexpr double kRankTolerance = 1e-6;

// Runs body(block, begin, end) over the fixed blocks of [0, n).
template <class Body>
void for_each_block(std::size_t n, const Body& body) {
  const std::size_t blocks = detail::icp_block_count(n);
  const auto run = [&](std::size_t b) {
    const std::size_t begin = b * detail::kIcpBlockSize;
    body(b, begin, std::min(n, begin + detail::kIcpBlockSize));
  };
  if (blocks <= 1) {
    for (std::size_t b = 0; b < blocks; ++b) run(b);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks, 1),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      for (std::size_t b = r.begin(); b < r.end(); ++b) run(b);
                    });
}

template <class F>
auto in_arena(int threads, const F& f) {
  int concurrency = tbb::task_arena::automatic;  // a copy: the constant has no out-of-class definition
  if (threads > 0) concurrency = threads;
  tbb::task_arena arena(concurrency);
  return arena.execute(f);
}

}  // namespace

void IcpConfig::validate() const {
  require(method == IcpMethod::PointToPoint || method == IcpMethod::PointToPlane, "method",
          "must be PointToPoint or PointToPlane");
  require(std::isfinite(max_correspondence_distance_m) && max_correspondence_distance_m > 0.0,
          "max_correspondence_distance_m", "must be finite and > 0");
  require(max_iterations >= 1, "max_iterations", "must be >= 1");
  require(std::isfinite(mean_distance_epsilon_m) && mean_distance_epsilon_m >= 0.0, "mean_distance_epsilon_m",
          "must be finite and >= 0 (0: criterion off)");
  require(std::isfinite(step_epsilon) && step_epsilon >= 0.0, "step_epsilon",
          "must be finite and >= 0 (0: criterion off)");
  require(normal_neighbours >= 3, "normal_neighbours", "must be >= 3 (a plane needs three points)");
  require(min_correspondences >= 3, "min_correspondences", "must be >= 3 (a rigid fit needs three points)");
  require(threads >= 0, "threads", "must be >= 0 (0 = all cores)");
}

// ---------------------------------------------------------------------------------------------
// The prepared target.

struct IcpTarget::Impl {
  Impl(std::vector<Eigen::Vector3f> points, int k) : tree(std::move(points)), normal_neighbours(k) {}
  KdTree3f tree;
  std::vector<Eigen::Vector3f> normals;
  std::vector<std::uint8_t> planar;
  std::size_t planar_count = 0;
  int normal_neighbours;
};

namespace {

// PCA of the k nearest points (the point itself included): the normal is the eigenvector of the
// smallest eigenvalue of their covariance. Offsets from the query point keep float inputs far from
// the origin accurate.
void fit_normal(const KdTree3f& tree, std::size_t i, std::size_t k, std::uint32_t* idx, float* dist,
                Eigen::Vector3f& normal, std::uint8_t& planar) {
  const Eigen::Vector3f& centre = tree.points()[i];
  const std::size_t found = tree.knn(centre, k, idx, dist);
  normal = Eigen::Vector3f::UnitZ();
  planar = 0;
  if (found < 3) return;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (std::size_t n = 0; n < found; ++n) {
    const Eigen::Vector3d d = (tree.points()[idx[n]] - centre).cast<double>();
    mean += d;
    second += d * d.transpose();
  }
  const double count = static_cast<double>(found);
  mean /= count;
  const Eigen::Matrix3d covariance = second / count - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  const Eigen::Vector3d& lambda = eigen.eigenvalues();  // ascending
  normal = eigen.eigenvectors().col(0).cast<float>().normalized();
  planar = lambda(1) > kMinSpreadSq && lambda(0) <= kPlanarEigenRatio * lambda(1) ? 1 : 0;
}

}  // namespace

IcpTarget::IcpTarget(const std::vector<Eigen::Vector3f>& target, int normal_neighbours) {
  require(normal_neighbours >= 3, "normal_neighbours", "must be >= 3 (a plane needs three points)");
  std::vector<Eigen::Vector3f> finite;
  finite.reserve(target.size());
  for (const auto& p : target)
    if (p.allFinite()) finite.push_back(p);
  impl_ = std::make_unique<Impl>(std::move(finite), normal_neighbours);
  Impl& m = *impl_;
  const std::size_t n = m.tree.size();
  const auto k = static_cast<std::size_t>(normal_neighbours);
  m.normals.resize(n);
  m.planar.resize(n);
  // Each point's normal depends on the tree alone, so the parallel fit is the serial one.
  for_each_block(n, [&](std::size_t, std::size_t begin, std::size_t end) {
    std::vector<std::uint32_t> idx(k);
    std::vector<float> dist(k);
    for (std::size_t i = begin; i < end; ++i)
      fit_normal(m.tree, i, k, idx.data(), dist.data(), m.normals[i], m.planar[i]);
  });
  m.planar_count = static_cast<std::size_t>(std::count(m.planar.begin(), m.planar.end(), std::uint8_t{1}));
}

IcpTarget::~IcpTarget() = default;
IcpTarget::IcpTarget(IcpTarget&&) noexcept = default;
IcpTarget& IcpTarget::operator=(IcpTarget&&) noexcept = default;

std::size_t IcpTarget::size() const { return impl_->tree.size(); }
int IcpTarget::normal_neighbours() const { return impl_->normal_neighbours; }
const Eigen::Vector3f& IcpTarget::point(std::uint32_t index) const { return impl_->tree.points()[index]; }
const Eigen::Vector3f& IcpTarget::normal(std::uint32_t index) const { return impl_->normals[index]; }
bool IcpTarget::planar(std::uint32_t index) const { return impl_->planar[index] != 0; }
std::size_t IcpTarget::planar_count() const { return impl_->planar_count; }

bool IcpTarget::nearest(const Eigen::Vector3f& query, std::uint32_t& index, float& dist_sq) const {
  if (!query.allFinite()) return false;
  return impl_->tree.knn(query, 1, &index, &dist_sq) == 1;
}

void detail::for_each_icp_match(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                                const Eigen::Isometry3d& T_target_source, double max_distance_m,
                                const IcpMatchFn& fn) {
  const auto max_sq = static_cast<float>(max_distance_m * max_distance_m);
  for_each_block(source.size(), [&](std::size_t block, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      if (!source[i].allFinite()) continue;
      const Eigen::Vector3d x = T_target_source * source[i].cast<double>();
      std::uint32_t j = 0;
      float dist_sq = 0.0f;
      if (target.nearest(x.cast<float>(), j, dist_sq) && dist_sq <= max_sq) fn(block, i, x, j, dist_sq);
    }
  });
}

// ---------------------------------------------------------------------------------------------
// The iterations.

namespace {

// One iteration's outcome: the increment applied on the left (T <- delta * T), or why there is none.
struct Step {
  bool ok = false;
  std::string why;
  Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
  double mean_distance_m = 0.0;  ///< over the correspondences found at the current T
  int unconstrained = 0;         ///< directions the step left alone (point-to-plane)
};

std::string number(double v) {
  std::ostringstream out;
  out << std::setprecision(3) << v;
  return out.str();
}

std::string too_few(double found, const IcpConfig& config, const char* what) {
  return "only " + number(found) + " " + what + " within " + number(config.max_correspondence_distance_m) +
         " m, need " + std::to_string(config.min_correspondences);
}

// What one pass over the correspondences gathers; each method fills its own part.
struct MatchSums {
  double count = 0.0, distance_m = 0.0, planes = 0.0;
  Eigen::Vector3d x = Eigen::Vector3d::Zero(), q = Eigen::Vector3d::Zero();  ///< point-to-point
  Eigen::Matrix3d xq = Eigen::Matrix3d::Zero();                              ///< sum of x q^T
  Matrix6d H = Matrix6d::Zero();                                             ///< point-to-plane
  Vector6d g = Vector6d::Zero();
  void add(const MatchSums& o) {
    count += o.count;
    distance_m += o.distance_m;
    planes += o.planes;
    x += o.x;
    q += o.q;
    xq += o.xq;
    H += o.H;
    g += o.g;
  }
};

// Point-to-plane terms (Chen and Medioni 1991), linearised for a small left increment (v, w) of the
// transformed point x: x' = x + w x x + v, so
//   r = n . (x' - q) = n . (x - q) + n . v + (x x n) . w,   J = [n^T, (x x n)^T],
// and Gauss-Newton solves (sum J^T J) (v, w) = -sum J^T r.
MatchSums match(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                const Eigen::Isometry3d& T, const IcpConfig& config) {
  const bool to_plane = config.method == IcpMethod::PointToPlane;
  std::vector<MatchSums> parts(detail::icp_block_count(source.size()));
  detail::for_each_icp_match(
      source, target, T, config.max_correspondence_distance_m,
      [&](std::size_t b, std::size_t, const Eigen::Vector3d& x, std::uint32_t j, float d2) {
        MatchSums& s = parts[b];
        const Eigen::Vector3d q = target.point(j).cast<double>();
        s.count += 1.0;
        s.distance_m += std::sqrt(static_cast<double>(d2));
        if (!to_plane) {
          s.x += x;
          s.q += q;
          s.xq += x * q.transpose();
        } else if (target.planar(j)) {
          const Eigen::Vector3d n = target.normal(j).cast<double>();
          Vector6d J;
          J << n, x.cross(n);
          s.H.noalias() += J * J.transpose();
          s.g += J * n.dot(x - q);
          s.planes += 1.0;
        }
      });
  MatchSums total;
  for (const MatchSums& part : parts) total.add(part);
  return total;
}

// Point-to-point, eq. 6: min sum |q_i - (R x_i + t)|^2 over matched pairs has the closed form
//   H = 1/n sum (x_i - mu_x)(q_i - mu_q)^T = U S V^T,  R = V diag(1, 1, d) U^T,  t = mu_q - R mu_x
// with d = det(V U^T) = +-1 turning a reflection into the nearest rotation (Arun 1987, Umeyama 1991).
void solve_point_to_point(const MatchSums& sum, Step& step) {
  const Eigen::Vector3d mu_x = sum.x / sum.count;
  const Eigen::Vector3d mu_q = sum.q / sum.count;
  const Eigen::Matrix3d H = sum.xq / sum.count - mu_x * mu_q.transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& sv = svd.singularValues();
  if (!(sv(0) > 0.0) || sv(1) <= 1e-12 * sv(0)) {
    step.why = "the correspondences are collinear or coincident, the rotation is undetermined";
    return;
  }
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  step.delta.linear() = R;
  step.delta.translation() = mu_q - R * mu_x;
  step.ok = true;
}

// The Gauss-Newton step keeps only the eigen-directions of J^T J above kRankTolerance of the
// largest: a direction no plane constrains (a single plane leaves three) stays where it is instead
// of being divided by ~0.
void solve_point_to_plane(const MatchSums& sum, Step& step) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(sum.H);
  const Vector6d& lambda = eigen.eigenvalues();  // ascending
  if (!(lambda(5) > 0.0)) {
    step.why = "the point-to-plane normal equations are zero";
    return;
  }
  Vector6d x = Vector6d::Zero();
  for (int k = 0; k < 6; ++k) {
    if (lambda(k) <= kRankTolerance * lambda(5)) {
      ++step.unconstrained;
      continue;
    }
    const Vector6d v = eigen.eigenvectors().col(k);
    x -= v * (v.dot(sum.g) / lambda(k));
  }
  const Eigen::Vector3d w = x.tail<3>();
  const double angle = w.norm();
  if (angle > 0.0) step.delta.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  step.delta.translation() = x.head<3>();
  step.ok = true;
}

Step icp_step(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target, const Eigen::Isometry3d& T,
              const IcpConfig& config) {
  const MatchSums sum = match(source, target, T, config);
  Step step;
  if (config.method == IcpMethod::PointToPoint) {
    if (sum.count < config.min_correspondences)
      step.why = too_few(sum.count, config, "correspondences");
    else
      solve_point_to_point(sum, step);
  } else {
    if (sum.planes < config.min_correspondences)
      step.why = too_few(sum.planes, config, "correspondences on planar target points");
    else
      solve_point_to_plane(sum, step);
  }
  if (step.ok) step.mean_distance_m = sum.distance_m / sum.count;
  return step;
}

double step_size(const Eigen::Isometry3d& delta) {
  return std::max(delta.translation().norm(), rotation_angle_rad(delta.linear()));
}

// The loop: the paper stops when the mean distance stops changing; a negligible step also stops it.
// Leaves the last pose in result and returns the unconstrained directions of the last step.
int iterate(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target, const IcpConfig& config,
            RegistrationResult& result) {
  Eigen::Isometry3d T = result.T_target_source, T_before = T;
  double previous_m = std::numeric_limits<double>::quiet_NaN();
  int unconstrained = 0;
  double change_m = std::numeric_limits<double>::quiet_NaN(), last_step = change_m;
  for (int it = 0; it < config.max_iterations; ++it) {
    const Step step = icp_step(source, target, T, config);
    if (!step.ok) {
      result.message = "icp: " + step.why + " (iteration " + std::to_string(it + 1) + ")";
      break;
    }
    const Eigen::Isometry3d T_two_back = T_before;
    T_before = T;
    T = step.delta * T;
    T.linear() = orthonormalise(T.linear());  // keeps products of many increments a rotation
    ++result.icp_iterations;
    // A few correspondences flipping in and out of the distance cut can make point-to-plane
    // alternate between two poses for ever; back where it was two steps ago counts as a fixed point.
    const bool cycle = it >= 1 && step_size(T * T_two_back.inverse()) < config.step_epsilon;
    unconstrained = step.unconstrained;
    change_m = std::abs(step.mean_distance_m - previous_m);  // NaN on the first iteration: not converged
    previous_m = step.mean_distance_m;
    last_step = step_size(step.delta);
    if (change_m < config.mean_distance_epsilon_m || last_step < config.step_epsilon || cycle) {
      result.converged = true;
      break;
    }
  }
  if (!result.converged && result.message.empty())
    result.message = "icp: not converged after " + std::to_string(config.max_iterations) +
                     " iterations (last mean-distance change " + number(change_m) + " m, step " +
                     number(last_step) + ")";
  result.T_target_source = T;
  result.iterations = result.icp_iterations;
  return unconstrained;
}

// How many of the 6 pose directions the information leaves (almost) unconstrained.
int rank_deficiency(const Matrix6d& information) {
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(information);
  const Vector6d& lambda = eigen.eigenvalues();
  if (!(lambda(5) > 0.0)) return 6;
  int deficient = 0;
  for (int k = 0; k < 6; ++k) deficient += lambda(k) <= kRankTolerance * lambda(5) ? 1 : 0;
  return deficient;
}

RegistrationResult align_in_arena(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                                  const Eigen::Isometry3d& guess, const IcpConfig& config) {
  RegistrationResult result;
  result.T_target_source = guess;
  const int unconstrained = iterate(source, target, config, result);
  score_alignment(source, target, result.T_target_source, config.max_correspondence_distance_m, result);
  if (result.converged) {
    const int deficient = std::max(unconstrained, rank_deficiency(result.information));
    if (deficient > 0) {
      result.converged = false;
      result.message = "icp: degenerate geometry, " + std::to_string(deficient) +
                       " of 6 pose directions are unconstrained by the target's planes (e.g. a single "
                       "plane), the pose is not determined along them";
    }
  }
  if (!result.converged) result.information.setZero();
  return result;
}

// Why the input cannot be aligned at all, or empty.
std::string unusable(const std::vector<Eigen::Vector3f>& source, std::size_t target_size,
                     const Eigen::Isometry3d& guess) {
  if (!guess.matrix().allFinite()) return "icp: the initial guess is not finite";
  if (std::none_of(source.begin(), source.end(), [](const Eigen::Vector3f& p) { return p.allFinite(); }))
    return "icp: the source has no finite points";
  if (target_size == 0) return "icp: the target has no finite points";
  return {};
}

}  // namespace

RegistrationResult icp_align(const std::vector<Eigen::Vector3f>& source, const IcpTarget& target,
                             const Eigen::Isometry3d& guess, const IcpConfig& config) {
  config.validate();
  const std::string why = unusable(source, target.size(), guess);
  if (!why.empty()) {
    RegistrationResult result;
    result.T_target_source = guess;
    result.message = why;
    score_alignment(source, target, guess, config.max_correspondence_distance_m, result);
    result.information.setZero();
    return result;
  }
  return in_arena(config.threads, [&] { return align_in_arena(source, target, guess, config); });
}

RegistrationResult icp_align(const std::vector<Eigen::Vector3f>& source,
                             const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& guess,
                             const IcpConfig& config) {
  config.validate();
  return in_arena(config.threads, [&] {
    const IcpTarget prepared(target, config.normal_neighbours);
    return icp_align(source, prepared, guess, config);
  });
}

}  // namespace arbor::registration
