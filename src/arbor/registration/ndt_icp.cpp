#include "arbor/registration/ndt_icp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "arbor/core/voxel_grid.hpp"

namespace arbor::registration {

namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("ndt_icp.") + field + ": " + why);
}

// The finite points, one centroid per voxel (all finite points when leaf_m is 0).
std::vector<Eigen::Vector3f> reduced(const std::vector<Eigen::Vector3f>& points, double leaf_m) {
  std::vector<Eigen::Vector3f> finite;
  finite.reserve(points.size());
  for (const auto& p : points)
    if (p.allFinite()) finite.push_back(p);
  if (leaf_m <= 0.0 || finite.empty()) return finite;
  return voxel_centroids(finite, leaf_m);
}

}  // namespace

std::vector<Eigen::Vector3f> evenly_thinned(const std::vector<Eigen::Vector3f>& points,
                                            std::size_t max_points) {
  std::vector<Eigen::Vector3f> finite;
  finite.reserve(points.size());
  for (const auto& p : points)
    if (p.allFinite()) finite.push_back(p);
  if (max_points == 0 || finite.size() <= max_points) return finite;
  std::vector<Eigen::Vector3f> out;
  out.reserve(max_points);
  for (const std::size_t i : evenly_spaced(finite.size(), max_points)) out.push_back(finite[i]);
  return out;
}

NdtConfig NdtIcpConfig::coarse_ndt() {
  NdtConfig c;
  c.resolution_m = 1.0;
  return c;
}

IcpConfig NdtIcpConfig::fine_icp() {
  IcpConfig c;
  c.max_correspondence_distance_m = 0.5;
  // Stop once the mean distance changes by < 0.1 mm or a step is < 0.1 mm / 0.006 deg: a loop
  // constraint is good to centimetres, and point-to-point ICP spends half its iterations below this
  // (on the `arbor loops` candidates: median 181 -> 127 ms a candidate, the same decisions).
  c.mean_distance_epsilon_m = 1e-4;
  c.step_epsilon = 1e-4;
  return c;
}

void NdtIcpConfig::validate() const {
  ndt.validate();
  icp.validate();
  require(std::isfinite(ndt_leaf_m) && ndt_leaf_m >= 0.0, "ndt_leaf_m", "must be finite and >= 0");
  require(std::isfinite(max_fitness) && max_fitness > 0.0, "max_fitness", "must be finite and > 0");
  require(min_inlier_ratio >= 0.0 && min_inlier_ratio <= 1.0, "min_inlier_ratio", "must be in [0, 1]");
  require(max_alternative_ratio > 0.0 && max_alternative_ratio <= 1.0, "max_alternative_ratio",
          "must be in (0, 1]");
  correlative.validate();
  require(same_landing_m >= 0.0 && same_landing_rad >= 0.0, "same_landing", "must be >= 0");
  for (const auto& o : start_offsets_m) require(o.allFinite(), "start_offsets_m", "must be finite");
  for (const double y : start_yaws_rad) require(std::isfinite(y), "start_yaws_rad", "must be finite");
}

std::vector<Eigen::Vector3d> along_track_offsets(double reach_m, double step_m) {
  if (!(step_m > 0.0) || !(reach_m >= 0.0) || !std::isfinite(reach_m))
    throw std::invalid_argument("along_track_offsets: step_m > 0 and a finite reach_m >= 0 expected");
  std::vector<Eigen::Vector3d> out;
  for (double d = step_m; d <= reach_m + 1e-9; d += step_m) {
    out.emplace_back(d, 0.0, 0.0);
    out.emplace_back(-d, 0.0, 0.0);
  }
  return out;
}

namespace {

// Where NDT takes a start: its pose whenever it moved at all and stayed finite (it often stops at
// the iteration cap while already well inside ICP's basin), else the start itself (note says why).
struct Landing {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  RegistrationResult ndt;
  std::string note;  ///< why NDT's pose was not taken; empty when it was
};

Landing ndt_landing(const std::vector<Eigen::Vector3f>& ndt_source, const std::vector<const NdtGrid*>& grids,
                    const std::vector<Eigen::Vector3f>& ndt_target, const Eigen::Isometry3d& start,
                    const NdtConfig& ndt) {
  Landing l;
  if (!grids.empty()) l.ndt = ndt_align(ndt_source, grids, ndt_target, start, ndt);
  const bool moved = l.ndt.T_target_source.matrix().allFinite() && l.ndt.ndt_iterations > 0;
  l.T = moved ? l.ndt.T_target_source : start;
  if (!moved) l.note = "ndt: " + (grids.empty() ? std::string("too few target cubes") : l.ndt.message);
  return l;
}

// ICP on the clouds as given from a landing, NDT's figures carried over.
RegistrationResult refine(const std::vector<Eigen::Vector3f>& source, const IcpTarget& icp_target,
                          const Landing& l, const NdtIcpConfig& config) {
  RegistrationResult r = icp_align(source, icp_target, l.T, config.icp);
  r.ndt_iterations = l.ndt.ndt_iterations;
  r.iterations = l.ndt.ndt_iterations + r.icp_iterations;
  r.ndt_score = l.ndt.ndt_score;
  if (!l.note.empty()) r.message = l.note + (r.message.empty() ? "" : "; icp: " + r.message);
  return r;
}

// The converged result with the lowest fitness, and the best fitness among the converged results
// more than 0.5 m from it (the ambiguity test's rival).
RegistrationResult best_of(const std::vector<RegistrationResult>& results) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < results.size(); ++i)
    if (results[i].converged && (!results[best].converged || results[i].fitness < results[best].fitness))
      best = i;
  RegistrationResult r = results[best];
  r.starts = static_cast<int>(results.size());
  r.alternative_fitness = std::numeric_limits<double>::infinity();
  for (const RegistrationResult& other : results) {
    const double apart = (other.T_target_source.translation() - r.T_target_source.translation()).norm();
    if (other.converged && apart > 0.5)
      r.alternative_fitness = std::min(r.alternative_fitness, other.fitness);
  }
  return r;
}

}  // namespace

RegistrationResult ndt_icp_align(const std::vector<Eigen::Vector3f>& source_in,
                                 const std::vector<Eigen::Vector3f>& target, const Eigen::Isometry3d& guess,
                                 const NdtIcpConfig& config) {
  config.validate();
  const std::vector<Eigen::Vector3f> source = evenly_thinned(source_in, config.max_source_points);
  if (!guess.matrix().allFinite()) {
    RegistrationResult r;
    r.T_target_source = guess;
    r.message = "ndt-icp: non-finite initial guess";
    return r;
  }
  const auto ndt_source = reduced(source, config.ndt_leaf_m);
  const auto ndt_target = reduced(target, config.ndt_leaf_m);
  // The target is prepared once for every start: NDT's cubes per stage and ICP's tree and normals.
  std::vector<NdtGrid> grids;
  std::vector<const NdtGrid*> stages;
  std::vector<double> sides = config.ndt.coarse_resolutions_m;
  sides.push_back(config.ndt.resolution_m);
  for (double side : sides) {
    grids.emplace_back(ndt_target, side, config.ndt.min_points_per_cell, config.ndt.min_eigen_ratio);
  }
  for (const NdtGrid& g : grids)
    if (g.cells() > 0) stages.push_back(&g);
  if (!stages.empty() && stages.back() != &grids.back()) stages.clear();  // the final stage must be usable
  const IcpTarget icp_target(target, config.icp.normal_neighbours);
  NdtConfig ndt = config.ndt;
  ndt.score_result = false;  // ICP scores every result
  // Starts that NDT brings to the same pose share one ICP (it would repeat itself).
  std::vector<std::pair<Eigen::Isometry3d, RegistrationResult>> refined;
  const auto from = [&](const Eigen::Isometry3d& start) {
    const Landing l = ndt_landing(ndt_source, stages, ndt_target, start, ndt);
    for (const auto& [T, r] : refined) {
      const Eigen::Isometry3d d = T.inverse() * l.T;
      if (d.translation().norm() <= config.same_landing_m &&
          Eigen::AngleAxisd(d.linear()).angle() <= config.same_landing_rad)
        return r;
    }
    refined.emplace_back(l.T, refine(source, icp_target, l, config));
    return refined.back().second;
  };

  std::vector<Eigen::Vector3d> offsets{Eigen::Vector3d::Zero()};
  offsets.insert(offsets.end(), config.start_offsets_m.begin(), config.start_offsets_m.end());
  std::vector<double> yaws{0.0};
  yaws.insert(yaws.end(), config.start_yaws_rad.begin(), config.start_yaws_rad.end());
  const auto start_at = [&](double yaw, const Eigen::Vector3d& offset) {
    return guess * Eigen::Translation3d(offset) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  };
  std::vector<RegistrationResult> results;
  const auto every_start = [&] {
    for (const double yaw : yaws)
      for (const Eigen::Vector3d& offset : offsets) results.push_back(from(start_at(yaw, offset)));
  };
  if (config.search == StartSearch::Every) {
    every_start();
    return best_of(results);
  }
  if (config.search == StartSearch::Correlative) {
    const std::vector<PosePeak> peaks = correlative_search(source, target, guess, config.correlative);
    if (peaks.empty()) {
      every_start();
      return best_of(results);
    }
    // NDT then ICP from the best pose; the others, already within a cell and a fine yaw step of
    // their basin, go straight to ICP: they are the ambiguity test's rivals (or the solution).
    results.push_back(from(peaks.front().T_target_source));
    for (std::size_t i = 1; i < peaks.size(); ++i) {
      Landing l;
      l.T = peaks[i].T_target_source;
      results.push_back(refine(source, icp_target, l, config));
    }
    return best_of(results);
  }
  every_start();
  return best_of(results);
}

bool accepted(const RegistrationResult& result, const NdtIcpConfig& config) {
  return result.converged && result.fitness <= config.max_fitness &&
         result.inlier_ratio >= config.min_inlier_ratio &&
         result.fitness <= config.max_alternative_ratio * result.alternative_fitness;
}

}  // namespace arbor::registration
