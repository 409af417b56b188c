#include "arbor/pipeline/slam_config.hpp"

#include <cmath>
#include <stdexcept>

namespace arbor::pipeline {

namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("slam.") + field + ": " + why);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

LoopDetectorKind parse_loop_detector(const std::string& name) {
  if (name == "none") return LoopDetectorKind::None;
  if (name == "euclidean") return LoopDetectorKind::Euclidean;
  if (name == "sc") return LoopDetectorKind::ScanContext;
  throw std::invalid_argument("unknown loop detector '" + name + "' (none, euclidean, sc)");
}

LoopVerifierKind parse_loop_verifier(const std::string& name) {
  if (name == "icp") return LoopVerifierKind::LegoIcp;
  if (name == "ndt-icp") return LoopVerifierKind::NdtIcp;
  throw std::invalid_argument("unknown loop verifier '" + name + "' (icp, ndt-icp)");
}

std::string to_string(LoopDetectorKind kind) {
  switch (kind) {
    case LoopDetectorKind::None:
      return "none";
    case LoopDetectorKind::Euclidean:
      return "euclidean";
    case LoopDetectorKind::ScanContext:
      return "sc";
  }
  return "none";
}

std::string to_string(LoopVerifierKind kind) { return kind == LoopVerifierKind::LegoIcp ? "icp" : "ndt-icp"; }

registration::NdtIcpConfig SlamConfig::default_ndt_icp() {
  registration::NdtIcpConfig c;
  c.start_offsets_m = registration::along_track_offsets(2.4, 1.2);
  c.start_yaws_rad = {-0.14, 0.14};
  return c;
}

void SlamConfig::validate() const {
  frontend.validate();
  scan_context.validate();
  drift_gate.validate();
  ndt_icp.validate();
  lego_icp.validate();
  optimizer.validate();
  inject.validate();
  require(positive(euclidean_radius_m), "euclidean_radius_m", "must be > 0");
  require(std::isfinite(min_loop_age_s) && min_loop_age_s >= 0.0, "min_loop_age_s", "must be >= 0");
  require(ndt_submap_keyframes >= 0, "ndt_submap_keyframes", "must be >= 0");
  require(lego_submap_keyframes >= 0, "lego_submap_keyframes", "must be >= 0");
  require(positive(keyframe_leaf_m), "keyframe_leaf_m", "must be > 0");
  require(positive(registration_leaf_m), "registration_leaf_m", "must be > 0");
  require(positive(odometry_sigma_m) && positive(odometry_sigma_rad), "odometry_sigma", "must be > 0");
  require(positive(loop_sigma_m) && positive(loop_sigma_rad), "loop_sigma", "must be > 0");
  require(positive(map_leaf_m), "map_leaf_m", "must be > 0");
  require(online_window_keyframes >= 0, "online_window_keyframes", "must be >= 0 (0: the whole graph)");
  require(positive(online_function_tolerance), "online_function_tolerance", "must be > 0");
  require(online_max_iterations >= 1, "online_max_iterations", "must be >= 1");
  require(schedule.background_threads >= 0, "schedule.background_threads", "must be >= 0 (0: all cores)");
  require(schedule.apply_delay_keyframes >= 0, "schedule.apply_delay_keyframes", "must be >= 0");
}

backend::OptimizerConfig SlamConfig::online_optimizer() const {
  backend::OptimizerConfig c = optimizer;
  c.function_tolerance = online_function_tolerance;
  c.max_iterations = online_max_iterations;
  return c;
}

const std::vector<std::string>& slam_modes() {
  static const std::vector<std::string> modes{"loam", "lego", "sc-ndt-icp"};
  return modes;
}

SlamConfig SlamConfig::for_mode(const std::string& mode) {
  SlamConfig c;
  if (mode == "loam") {
    c.detector = LoopDetectorKind::None;
  } else if (mode == "lego") {
    c.detector = LoopDetectorKind::Euclidean;
    c.verifier = LoopVerifierKind::LegoIcp;
    // LeGO-LOAM's graph: a plain between-factor, its variance the ICP fitness, no robust kernel.
    c.loop_variance_from_fitness = true;
    c.optimizer.loop_loss = backend::LossKind::None;
  } else if (mode == "sc-ndt-icp") {
    c.detector = LoopDetectorKind::ScanContext;
    c.verifier = LoopVerifierKind::NdtIcp;
  } else {
    throw std::invalid_argument("unknown mode '" + mode + "' (loam, lego, sc-ndt-icp)");
  }
  return c;
}

}  // namespace arbor::pipeline
