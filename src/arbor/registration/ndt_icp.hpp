#pragma once
// The paper's loop-constraint registration: NDT coarse alignment from the initial guess (robust to
// a poor guess, cheap), then ICP fine alignment from NDT's result (accurate), then one score for
// the result that decides whether the loop is accepted (fitness below a threshold).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "arbor/registration/correlative_search.hpp"
#include "arbor/registration/icp.hpp"
#include "arbor/registration/ndt.hpp"
#include "arbor/registration/registration_result.hpp"

namespace arbor::registration {

/// How the starts of NdtIcpConfig are spent.
///  - Every: NDT then ICP from each start (offset x yaw), the best kept: the cost of a registration
///    times the starts (15 by default), wherever the solution is plain.
///  - Correlative: the starts come from a correlative search over (x, y, yaw) around the guess
///    (correlative_search.hpp): NDT then ICP from its best pose, ICP alone from each of the next
///    distinct ones; the best kept, the rest the ambiguity test's rivals. Every when the search
///    finds nothing.
enum class StartSearch : std::uint8_t { Every, Correlative };

struct NdtIcpConfig {
  StartSearch search = StartSearch::Correlative;
  CorrelativeSearchConfig correlative;
  NdtConfig ndt = coarse_ndt();
  IcpConfig icp = fine_icp();
  /// Voxel leaf the source and target are reduced to before NDT (0: as given), m. ICP uses the
  /// clouds as given.
  double ndt_leaf_m = 0.25;
  /// The source is thinned evenly to at most this many points before anything else (0: all):
  /// every stage's cost grows with it, and the fitness is a mean that a uniform share of the points
  /// estimates as well. A 64-beam KITTI-like submap holds 50-60 k points at 0.3 m, a vineyard one
  /// about 18 k.
  std::size_t max_source_points = 10000;
  /// The loop is accepted when converged and fitness <= this, m^2 (the paper's alignment-score
  /// threshold). LeGO-LOAM's 0.3 (historyKeyframeFitnessScore) cannot reject anything once the
  /// correspondences are cut at 0.5 m (fitness <= 0.25). Measured true alignments: 0.017-0.030
  /// (real pair, KITTI, vineyard submaps), 0.048-0.050 (a vineyard headland seen the other way);
  /// wrong ones from 0.055: fitness alone cannot tell them apart, the ambiguity test below does
  /// most of the work and this bound rejects the gross failures.
  double max_fitness = 0.1;
  double min_inlier_ratio = 0.3;  ///< and at least this share of the source has a target point near
  /// Further starts: the guess with the source moved by each offset (source frame, m). A row of
  /// vines repeats every metre or so, and a registration started more than half a vine off settles
  /// one vine off with a fitness nearly as good; trying starts along the direction of travel (where
  /// odometry drifts) and keeping the best tells the two apart, and says when they cannot be.
  std::vector<Eigen::Vector3d> start_offsets_m;
  /// And each of those starts also turned by each of these yaws (about the source's z axis, rad):
  /// NDT's 1-2 m cubes pull in a yaw error of about 8 deg, not 15.
  std::vector<double> start_yaws_rad;
  /// Accepted only when fitness <= this x alternative_fitness (an unambiguous solution). The rivals
  /// of the correlative search are the places that really look alike, and come closer than those
  /// a fixed set of starts happens to reach: on the `arbor loops` candidates of the simulated
  /// serpentines, wrong alignments scored >= 0.952 (orchard) and >= 0.965 (vineyard) of their
  /// rival, 19 of the vineyard's 25 right ones below 0.93. With StartSearch::Every 0.9 was used.
  double max_alternative_ratio = 0.93;
  /// Two starts whose NDT landings are this close share one ICP (m, rad): ICP from the same pose
  /// would find the same solution again (0: an ICP for every start).
  double same_landing_m = 0.02;
  double same_landing_rad = 0.002;
  void validate() const;  ///< throws std::invalid_argument naming the field

  /// ICP from NDT's result: correspondences within 0.5 m (1 m lets a vine row slide by one plant).
  static IcpConfig fine_icp();
  /// NDT for loop verification: 1 m cubes only. Coarser cubes see a vineyard row as uniform along
  /// its length and drift along it (test_ndt: 0.8 m from the true pose at 4 m cubes); a guess far
  /// off is handled by start_offsets_m instead.
  static NdtConfig coarse_ndt();
};

/// The finite points of `points`, at most max_points of them (0: no limit) taken evenly through
/// the cloud's order (the i-th kept is the floor(i n / max_points)-th).
std::vector<Eigen::Vector3f> evenly_thinned(const std::vector<Eigen::Vector3f>& points,
                                            std::size_t max_points);

/// Starts along the source's x axis (its direction of travel) every step_m out to +-reach_m.
std::vector<Eigen::Vector3d> along_track_offsets(double reach_m, double step_m);

/// NDT then ICP, from the guess and from each start offset, keeping the lowest fitness. The result's
/// ndt_iterations / icp_iterations are per stage, converged is ICP's (NDT failing is reported in message, and
/// ICP then starts from the guess), fitness, inlier ratio and information are score_alignment()'s at the
/// final transform.
RegistrationResult ndt_icp_align(const std::vector<Eigen::Vector3f>& source,
                                 const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& guess,
                                 const NdtIcpConfig& config = {});

/// True when the result passes the config's acceptance test (converged, fitness, inlier ratio).
bool accepted(const RegistrationResult& result, const NdtIcpConfig& config);

}  // namespace arbor::registration
