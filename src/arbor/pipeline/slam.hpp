#pragma once
// The SLAM pipeline: front end -> keyframes -> loop detection -> verification -> pose graph ->
// corrected poses and map. The front end runs in its own odometry frame and never sees a
// correction (its local map covers the last 50 m, which a loop closure does not reach); the pose
// graph holds the keyframes in the map frame, and the correction map <- odom of the latest keyframe
// carries every later frame (the map -> odom transform of a ROS system).
#include <Eigen/Geometry>

#include <cstddef>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arbor/backend/pose_graph.hpp"
#include "arbor/core/point_cloud.hpp"
#include "arbor/core/trajectory.hpp"
#include "arbor/frontend/lidar_frontend.hpp"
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
  bool injected = false;  ///< from SlamConfig::inject, not the detector
  bool forced = false;    ///< injected with force_accept: accepted without the gate or a registration
};

struct SlamFrameResult {
  frontend::FrontendResult frontend;
  Eigen::Isometry3d T_map_lidar = Eigen::Isometry3d::Identity();  ///< online: correction x odometry
  bool is_keyframe = false;
  std::optional<LoopRecord> loop;    ///< the keyframe's loop proposal, when there was one
  std::vector<LoopRecord> injected;  ///< the keyframe's injected candidates (SlamConfig::inject)
  double loop_ms = 0.0;              ///< detection + verification of this keyframe
  double optimization_ms = 0.0;      ///< the pose graph, when a loop was accepted
};

struct Keyframe {
  std::size_t frame = 0;  ///< index of its scan
  double stamp_s = 0.0;
  Eigen::Isometry3d T_odom_lidar = Eigen::Isometry3d::Identity();
  double path_m = 0.0;  ///< odometry path from the first keyframe
  PointCloud cloud;     ///< in its LiDAR frame, voxel-downsampled (keyframe_leaf_m)
};

class Slam {
 public:
  explicit Slam(const SlamConfig& config);
  ~Slam();
  Slam(Slam&&) noexcept;
  Slam& operator=(Slam&&) noexcept;
  Slam(const Slam&) = delete;
  Slam& operator=(const Slam&) = delete;

  /// One scan, in time order (the front end's contract).
  SlamFrameResult process(const PointCloud& scan);
  /// The final optimisation (warm-started) when the graph has a loop; then the trajectory and the
  /// map below are final. Further scans may still be processed after it.
  void finish();

  /// Every frame processed, in the map frame: keyframes at their optimised poses, the frames
  /// between carried from their keyframe by the relative odometry.
  Trajectory trajectory() const;
  /// The odometry alone (the front end's output), for comparison.
  Trajectory odometry() const;
  /// The keyframe clouds merged at the optimised poses, voxel-downsampled to map_leaf_m.
  PointCloud map() const;

  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  const std::vector<LoopRecord>& loops() const { return loops_; }
  const backend::PoseGraph& graph() const { return graph_; }
  const SlamConfig& config() const { return config_; }
  std::size_t optimizations() const { return optimizations_; }

 private:
  struct Frame {
    double stamp_s;
    Eigen::Isometry3d T_odom_lidar;
    std::size_t keyframe;  ///< the last keyframe at or before the frame
  };
  void add_keyframe(const PointCloud& scan, std::size_t frame, const frontend::FrontendResult& r,
                    SlamFrameResult& out);
  /// Detection, verification and the graph's loop edges for the keyframe just added.
  void close_loops(const PointCloud& scan, std::size_t query, SlamFrameResult& out);
  /// A loop to verify and the registration's initial guess of T_match_query.
  struct Proposal {
    LoopRecord record;
    Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
  };
  std::optional<Proposal> propose_loop(std::size_t query);
  /// The pair's Scan Context distance, yaw guess and drift gate (ScanContext detector).
  void score_scan_context(Proposal& p, double distance, double yaw_rad) const;
  LoopRecord injected_loop(const InjectedLoop& injection) const;
  std::vector<InjectedLoop> injections(std::size_t query) const;
  void verify_loop(LoopRecord& loop, const Eigen::Isometry3d& guess) const;
  void optimize_graph(SlamFrameResult& out);
  /// Keyframes [first, last] merged in keyframe `centre`'s frame by the odometry, at
  /// registration_leaf_m.
  std::vector<Eigen::Vector3f> submap(std::size_t centre, std::size_t first, std::size_t last) const;
  Eigen::Isometry3d correction() const;  ///< T_map_odom of the newest keyframe

  SlamConfig config_;
  frontend::LidarFrontend frontend_;
  struct Detectors;
  std::unique_ptr<Detectors> detectors_;
  std::vector<Keyframe> keyframes_;
  std::vector<Frame> frames_;
  std::vector<LoopRecord> loops_;
  backend::PoseGraph graph_;
  bool dirty_ = false;  ///< the graph has a loop edge: finish() optimises once more
  std::size_t optimizations_ = 0;
};

}  // namespace arbor::pipeline
