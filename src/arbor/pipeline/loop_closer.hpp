#pragma once
// Loop closure for one keyframe at a time: Scan Context (or LeGO-LOAM's radius search), the drift
// gate, the verifying registration, the pose graph and its optimisation. It owns everything it
// reads (its own keyframe store, the descriptors, the graph), so that it can run on a thread of its
// own beside the front end (loop_worker.hpp), and its outputs depend on the sequence of jobs only:
// the same jobs give the same outcomes bit for bit, on any thread and with any thread count.
#include <Eigen/Geometry>

#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arbor/backend/pose_graph.hpp"
#include "arbor/backend/pose_graph_optimizer.hpp"
#include "arbor/core/compact_cloud.hpp"
#include "arbor/core/point_cloud.hpp"
#include "arbor/loop/scan_context.hpp"
#include "arbor/pipeline/loop_injection.hpp"
#include "arbor/pipeline/slam_config.hpp"

namespace arbor::pipeline {

/// One loop the detector proposed (or SlamConfig::inject put in) and what became of it.
struct LoopRecord {
  std::size_t query = 0, match = 0;  ///< keyframe ids
  double query_stamp_s = 0.0, match_stamp_s = 0.0;
  double distance = 0.0;  ///< the detector's (Scan Context distance, or metres)
  bool gated = false;     ///< stopped by the drift gate, not registered
  bool registered = false;
  /// The registration's scores; NaN when it did not run.
  double fitness = std::numeric_limits<double>::quiet_NaN();
  double alternative_fitness = std::numeric_limits<double>::quiet_NaN();
  bool accepted = false;                                            ///< added to the pose graph
  Eigen::Isometry3d T_match_query = Eigen::Isometry3d::Identity();  ///< the registration's
  double registration_ms = 0.0;
  int starts = 0;         ///< registration starts tried (1 unless the first was ambiguous)
  bool injected = false;  ///< from SlamConfig::inject, not the detector
  bool forced = false;    ///< injected with force_accept: accepted without the gate or a registration
};

/// A keyframe as the pipeline and loop closure keep it.
struct Keyframe {
  std::size_t frame = 0;  ///< index of its scan (Slam's; loop closure does not need it)
  double stamp_s = 0.0;
  Eigen::Isometry3d T_odom_lidar = Eigen::Isometry3d::Identity();
  double path_m = 0.0;  ///< odometry path from the first keyframe
  /// In its LiDAR frame, voxel-downsampled (keyframe_leaf_m), stored compact (core/compact_cloud.hpp:
  /// 8 bytes a point). In Slam::keyframes() null until the keyframe's loop outcome is applied (always
  /// set after finish()).
  std::shared_ptr<const CompactCloud> cloud;
  /// Its Scan Context descriptor (SlamConfig::scan_context's, made in every mode: a map bundle
  /// keeps it); set with the cloud.
  std::shared_ptr<const loop::ScanContext> context;
};

/// A new keyframe handed to loop closure.
struct LoopJob {
  std::size_t keyframe = 0;  ///< 0, 1, 2, ... in order
  double stamp_s = 0.0;
  Eigen::Isometry3d T_odom_lidar = Eigen::Isometry3d::Identity();
  double path_m = 0.0;                     ///< odometry path from the first keyframe
  std::shared_ptr<const PointCloud> scan;  ///< as the front end registered it (deskewed when it was)
  std::vector<InjectedLoop> injections;    ///< SlamConfig::inject's candidates for this keyframe
  /// What LoopCloser::prepare makes of the scan (then released): the cloud kept, the descriptor.
  std::shared_ptr<const CompactCloud> cloud;
  std::optional<loop::ScanContext> context;
  double prepare_ms = 0.0;
};

/// What loop closure made of a job.
struct LoopOutcome {
  std::size_t keyframe = 0;
  /// The scan's finite points voxel-downsampled (SlamConfig::keyframe_leaf_m), kept for the map.
  std::shared_ptr<const CompactCloud> cloud;
  std::shared_ptr<const loop::ScanContext> context;  ///< the keyframe's descriptor
  /// The detector's proposal, when there was one, then the injected candidates (LoopRecord::injected).
  std::vector<LoopRecord> loops;
  /// Every keyframe's pose in the map frame (0 .. keyframe) when the graph was optimised; else empty
  /// and only T_map_lidar is new.
  std::vector<Eigen::Isometry3d> poses;
  Eigen::Isometry3d T_map_lidar = Eigen::Isometry3d::Identity();  ///< the keyframe's pose after the job
  double loop_ms = 0.0;                                           ///< detection + verification
  double optimization_ms = 0.0;  ///< the pose graph, when a loop was accepted
  std::vector<std::string> warnings;
};

class LoopCloser {
 public:
  explicit LoopCloser(const SlamConfig& config);
  ~LoopCloser();
  LoopCloser(LoopCloser&&) noexcept;
  LoopCloser& operator=(LoopCloser&&) noexcept;

  /// The part of a job that depends on its scan alone (the keyframe cloud, the Scan Context
  /// descriptor), done ahead so that a queued job need not hold the whole scan; releases job.scan.
  /// Reads the config only: safe on another thread than process().
  void prepare(LoopJob& job) const;
  /// Adds the keyframe to the graph, closes its loops and optimises when one was accepted (preparing
  /// the job first if it was not). Jobs come in keyframe order (std::invalid_argument otherwise).
  LoopOutcome process(LoopJob job);
  /// The final optimisation (warm-started) when the graph has a loop edge; every keyframe's pose
  /// afterwards, or empty when nothing was optimised.
  std::vector<Eigen::Isometry3d> finish(std::vector<std::string>& warnings);

  const backend::PoseGraph& graph() const { return graph_; }
  std::size_t optimizations() const { return optimizations_; }
  std::size_t size() const { return keyframes_.size(); }

 private:
  struct Proposal {
    LoopRecord record;
    Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();  ///< of T_match_query
  };
  std::optional<Proposal> propose_loop(std::size_t query);
  void score_scan_context(Proposal& p, double distance, double yaw_rad) const;
  LoopRecord injected_loop(const InjectedLoop& injection) const;
  void verify_loop(LoopRecord& loop, const Eigen::Isometry3d& guess) const;
  /// The loop's edge information: fixed sigmas, or LeGO-LOAM's fitness as the variance on every axis.
  backend::Matrix6d loop_information(const LoopRecord& loop) const;
  /// Online (at an accepted loop) or the final solve; true when the poses may have changed.
  bool optimize_graph(std::vector<std::string>& warnings, bool online);
  /// Keyframes [first, last] merged in keyframe `centre`'s frame by the odometry, at
  /// registration_leaf_m.
  std::vector<Eigen::Vector3f> submap(std::size_t centre, std::size_t first, std::size_t last) const;
  Eigen::Isometry3d correction() const;  ///< T_map_odom of the newest keyframe

  SlamConfig config_;
  backend::OptimizerConfig online_optimizer_;
  struct Detectors;
  std::unique_ptr<Detectors> detectors_;
  std::vector<Keyframe> keyframes_;
  backend::PoseGraph graph_;
  bool dirty_ = false;  ///< the graph has a loop edge: finish() optimises once more
  std::size_t optimizations_ = 0;
};

/// The scan's finite points (and their intensities), voxel-downsampled, then at most max_points of
/// the voxels taken evenly through their order (0: all).
PointCloud keyframe_cloud(const PointCloud& scan, double leaf_m, std::size_t max_points = 0);

}  // namespace arbor::pipeline
