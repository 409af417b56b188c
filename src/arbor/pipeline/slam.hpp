#pragma once
// The SLAM pipeline: front end -> keyframes -> loop detection -> verification -> pose graph ->
// corrected poses and map. The front end runs in its own odometry frame and never sees a
// correction (its local map covers the last 50 m, which a loop closure does not reach); the pose
// graph holds the keyframes in the map frame, and the correction map <- odom of the latest keyframe
// carries every later frame (the map -> odom transform of a ROS system).
#include <Eigen/Geometry>

#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arbor/backend/pose_graph.hpp"
#include "arbor/core/point_cloud.hpp"
#include "arbor/core/trajectory.hpp"
#include "arbor/frontend/lidar_frontend.hpp"
#include "arbor/pipeline/loop_closer.hpp"
#include "arbor/pipeline/loop_worker.hpp"
#include "arbor/pipeline/slam_config.hpp"

namespace arbor::pipeline {

struct SlamFrameResult {
  frontend::FrontendResult frontend;
  /// Online: the correction applied so far x odometry. It lags loop closure by
  /// SlamConfig::schedule (the final trajectory() does not).
  Eigen::Isometry3d T_map_lidar = Eigen::Isometry3d::Identity();
  bool is_keyframe = false;
  /// The loop outcomes applied at this scan (the detector's proposal and the injected candidates
  /// of the keyframes whose loop closure finished), in keyframe order.
  std::vector<LoopRecord> loops;
  std::size_t applied_keyframes = 0;  ///< keyframes whose loop closure was applied at this scan
  double loop_ms = 0.0;               ///< detection + verification of those keyframes (on the loop thread)
  double optimization_ms = 0.0;       ///< the pose graph, when a loop was accepted (on the loop thread)
  double loop_wait_ms = 0.0;          ///< what this scan waited for loop closure (a late outcome)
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
  /// between carried from their keyframe by the relative odometry. Final after finish(); before,
  /// the keyframes whose loop closure is still running are carried by the latest correction.
  Trajectory trajectory() const;
  /// The odometry alone (the front end's output), for comparison.
  Trajectory odometry() const;
  /// The keyframe clouds merged at the optimised poses, voxel-downsampled to map_leaf_m (the
  /// keyframes applied so far).
  PointCloud map() const;
  /// The same map a tile at a time (32 m squares, in row order; their concatenation is map()), so
  /// that it can be written as it is built without ever being held whole. The tile passed to
  /// `visit` is valid during the call.
  void map_tiles(const std::function<void(const PointCloud& tile)>& visit) const;
  /// Whether map() carries intensities (every keyframe with points has them).
  bool map_has_intensity() const;

  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  std::size_t frames() const { return frames_.size(); }  ///< scans processed
  /// Loop closure's work over the outcomes applied so far (all after finish()), on its thread: the
  /// detection and verification, the pose graph, and the slowest keyframe (both together), ms.
  struct LoopTotals {
    double loop_ms = 0.0, optimization_ms = 0.0, slowest_keyframe_ms = 0.0;
  };
  const LoopTotals& loop_totals() const { return loop_totals_; }
  /// The loop records applied so far (all after finish()), in keyframe order.
  const std::vector<LoopRecord>& loops() const { return loops_; }
  /// Loop closure's graph and solve count: they wait for the loop thread to be idle.
  const backend::PoseGraph& graph() const;
  std::size_t optimizations() const;
  const SlamConfig& config() const { return config_; }

 private:
  struct Frame {
    double stamp_s;
    Eigen::Isometry3d T_odom_lidar;
    std::size_t keyframe;  ///< the last keyframe at or before the frame
  };
  void add_keyframe(const PointCloud& scan, std::size_t frame, const frontend::FrontendResult& r);
  std::vector<InjectedLoop> injections(std::size_t query) const;
  /// Applies every outcome due before keyframe `keyframe` is added (waiting for late ones), or, live,
  /// every outcome ready.
  void apply_outcomes(std::size_t keyframes_added, SlamFrameResult& out);
  void apply(LoopOutcome outcome, SlamFrameResult& out);
  /// T_map_keyframe: optimised when applied, else carried by the latest correction.
  Eigen::Isometry3d keyframe_pose(std::size_t k) const;
  Eigen::Isometry3d correction() const;  ///< T_map_odom of the newest applied keyframe

  SlamConfig config_;
  frontend::LidarFrontend frontend_;
  std::unique_ptr<LoopWorker> loop_worker_;
  std::vector<Keyframe> keyframes_;
  std::vector<Frame> frames_;
  std::vector<LoopRecord> loops_;
  std::vector<Eigen::Isometry3d> poses_;  ///< T_map_keyframe of the keyframes applied
  LoopTotals loop_totals_;
};

}  // namespace arbor::pipeline
