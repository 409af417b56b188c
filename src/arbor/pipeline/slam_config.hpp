#pragma once
// The SLAM pipeline's configuration: the front end, which loop detector and which verifier, the
// pose graph's noise model and the optimiser. The paper's three methods are three presets of it
// (SlamConfig::for_mode), and the detector and the verifier can be mixed for ablations.
#include <Eigen/Core>

#include <string>
#include <vector>

#include "arbor/backend/pose_graph_optimizer.hpp"
#include "arbor/frontend/lidar_frontend.hpp"
#include "arbor/loop/drift_gate.hpp"
#include "arbor/loop/scan_context_database.hpp"
#include "arbor/pipeline/loop_injection.hpp"
#include "arbor/registration/lego_icp.hpp"
#include "arbor/registration/ndt_icp.hpp"

namespace arbor::pipeline {

enum class LoopDetectorKind { None, Euclidean, ScanContext };
enum class LoopVerifierKind { LegoIcp, NdtIcp };

/// Where and when loop closure runs (pipeline/loop_worker.hpp). Whatever is chosen here, a
/// recording gives the same final trajectory, graph, loops and map; `live` only changes when the
/// online pose (SlamFrameResult::T_map_lidar) sees a correction.
struct LoopSchedule {
  /// On a thread of its own beside the front end; false: inline, on the scan thread.
  bool background = true;
  /// Keyframe k's loop outcome is applied to the online pose when keyframe k + apply_delay_keyframes
  /// is added, and the scan thread waits for it only if it is not ready by then: every output is
  /// then the same on every run. 0: at once (the scan waits for its own loop closure). 100 keyframes
  /// (about 100 m) cover a verification burst at a revisit: with 10, scans on the short route waited
  /// up to 0.96 s for a late outcome; with 100, never (bench_realtime.sh).
  int apply_delay_keyframes = 100;
  /// A live topic: each outcome applied as soon as it is ready, the scan thread never waits (the
  /// online poses then depend on timing; the final ones do not).
  bool live = false;
  /// Threads of loop closure's registrations when it runs in the background (0: all cores); the
  /// results do not depend on it. All cores finish a recording soonest; one keeps the other cores for
  /// the front end (the ROS node's choice). Short route, 2 cores: wall 1.56x / 2.05x loam's, time per
  /// scan p95 1.57x / 1.46x loam's (bench_realtime.sh).
  int background_threads = 0;
};

/// "none" | "euclidean" | "sc", and "icp" | "ndt-icp"; std::invalid_argument otherwise.
LoopDetectorKind parse_loop_detector(const std::string& name);
LoopVerifierKind parse_loop_verifier(const std::string& name);
std::string to_string(LoopDetectorKind kind);
std::string to_string(LoopVerifierKind kind);

struct SlamConfig {
  frontend::LidarFrontendConfig frontend;
  LoopDetectorKind detector = LoopDetectorKind::ScanContext;
  LoopVerifierKind verifier = LoopVerifierKind::NdtIcp;

  /// Scan Context (the paper's detector, with our uniqueness test) and the drift gate in front of
  /// its registration.
  loop::ScanContextSearchConfig scan_context;
  loop::DriftGateConfig drift_gate;
  /// LeGO-LOAM's search: the nearest keyframe within this radius of the current (corrected)
  /// position estimate and older than min_loop_age_s (historyKeyframeSearchRadius).
  double euclidean_radius_m = 7.0;
  /// A loop's match is at least this much older than the query (LeGO-LOAM, Scan Context: 30 s).
  double min_loop_age_s = 30.0;

  registration::NdtIcpConfig ndt_icp = default_ndt_icp();
  registration::LegoIcpConfig lego_icp;
  /// Keyframes merged into the verification clouds: NDT-ICP registers the query and its
  /// 2 x ndt_submap_keyframes predecessors (online there is nothing after it) onto the match and
  /// ndt_submap_keyframes either side of it; LeGO-LOAM the query's scan alone onto
  /// lego_submap_keyframes either side of the match.
  int ndt_submap_keyframes = 1;
  int lego_submap_keyframes = 25;
  /// Voxel leaf of the keyframe clouds kept for verification and the map, m.
  double keyframe_leaf_m = 0.2;
  /// And at most this many points each (0: no limit), taken evenly through the voxels: every
  /// keyframe stays in memory to the end. An OS1-64 vineyard keyframe holds about 14 k voxels, a
  /// 64-beam KITTI-like scan in the orchard block 33 k (3.7 km, 2,726 keyframes: 720 MB at 8 bytes a
  /// point, 350 MB at this bound); the registration thins its source to 10 k anyway.
  std::size_t keyframe_max_points = 16000;
  /// And of the clouds handed to the registration, m.
  double registration_leaf_m = 0.3;

  /// Standard deviations of the edges, per axis: odometry between consecutive keyframes (about
  /// 1 m apart) and loops. Translation in m, rotation in rad.
  double odometry_sigma_m = 0.02;
  double odometry_sigma_rad = 0.002;
  double loop_sigma_m = 0.05;
  double loop_sigma_rad = 0.005;
  /// LeGO-LOAM's loop edge: the registration's fitness (m^2) as the variance of every axis, instead
  /// of loop_sigma_m / loop_sigma_rad (mapOptimization.cpp: Variances(noiseScore)).
  bool loop_variance_from_fitness = false;
  /// optimizer.loop_loss is the robust kernel on loop edges: Cauchy for sc-ndt-icp (SC-LeGO-LOAM's
  /// choice), None for lego (LeGO-LOAM's plain between-factor).
  backend::OptimizerConfig optimizer;
  /// The pose graph online, at each accepted loop: only the newest online_window_keyframes keyframes
  /// move (0: all; backend::optimize_recent), warm-started from the last solution, and the solve
  /// stops at online_function_tolerance or online_max_iterations. finish() then solves the whole
  /// graph with `optimizer`, so the final trajectory is the full solution.
  int online_window_keyframes = 300;
  double online_function_tolerance = 1e-6;
  int online_max_iterations = 20;
  /// `optimizer` with the online stopping rule.
  backend::OptimizerConfig online_optimizer() const;
  LoopSchedule schedule;

  /// Voxel leaf of the global map rebuilt from the corrected keyframes, m.
  double map_leaf_m = 0.2;

  /// Loop candidates from outside (tests, robustness experiments); none by default. They are
  /// proposed in every mode, also "loam" (with its verifier setting).
  LoopInjectionConfig inject;

  void validate() const;  ///< throws std::invalid_argument naming the field

  /// The paper's Table 1 methods: "loam" (no loop closure), "lego" (Euclidean + LeGO-LOAM's ICP),
  /// "sc-ndt-icp" (Scan Context + NDT-ICP); std::invalid_argument otherwise. The front end is
  /// left at its defaults.
  static SlamConfig for_mode(const std::string& mode);
  /// The registration the loop verification uses: starts along the direction of travel and in yaw.
  static registration::NdtIcpConfig default_ndt_icp();
};

/// The mode names for_mode() accepts, in the paper's order.
const std::vector<std::string>& slam_modes();

}  // namespace arbor::pipeline
