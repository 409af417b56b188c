#pragma once
// The local map of the mapping stage (LeGO-LOAM's mapOptimization, "surrounding keyframes"): the
// edge and surf features of the keyframes near the robot, in the world frame, voxel-downsampled,
// each set behind a KD-tree. Keyframes farther than radius_m from the newest one, and the oldest
// beyond max_keyframes, are dropped, so memory stays bounded along any route (the back end keeps
// its own copy of the keyframes for loop closure).
#include <Eigen/Geometry>

#include <cstddef>
#include <deque>
#include <future>
#include <memory>
#include <vector>

#include "arbor/core/kdtree.hpp"
#include "arbor/core/voxel_centroid_map.hpp"

namespace arbor::frontend {

struct LocalMapConfig {
  double radius_m = 50.0;    ///< keyframes within this of the newest one (LeGO-LOAM: 50 m)
  int max_keyframes = 50;    ///< and at most this many, newest first (LeGO-LOAM: 50 when no loop closure)
  double edge_leaf_m = 0.2;  ///< voxel leaf of the map's edge set (LeGO-LOAM: 0.2 m)
  double surf_leaf_m = 0.3;  ///< voxel leaf of the map's surf set (LeGO-LOAM: 0.4 m; see mapping.hpp)
  void validate() const;     ///< throws std::invalid_argument("local_map.<field>: ...")
};

/// A keyframe's features, already in the world frame.
struct MapKeyframe {
  Eigen::Isometry3d T_world_lidar = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3f> edges;
  std::vector<Eigen::Vector3f> surfs;
};

class LocalMap {
 public:
  explicit LocalMap(const LocalMapConfig& config = {});
  ~LocalMap();
  LocalMap(LocalMap&&) noexcept;
  LocalMap& operator=(LocalMap&&) noexcept;
  LocalMap(const LocalMap&) = delete;
  LocalMap& operator=(const LocalMap&) = delete;
  const LocalMapConfig& config() const { return config_; }

  /// Adds a keyframe, drops the ones now out of bounds and rebuilds both trees (the map changes
  /// only at keyframes, so a rebuild per keyframe is cheaper than an incremental tree per scan).
  /// Non-finite points are dropped. The trees are built on a thread of their own while the caller
  /// goes on (the next scan's projection, features and odometry need no map): edge_tree() and
  /// surf_tree() wait for them. They hold the same points whenever they are built, so the results
  /// do not depend on the timing.
  void add_keyframe(MapKeyframe keyframe);
  void clear();

  bool empty() const { return keyframes_.empty(); }
  std::size_t num_keyframes() const { return keyframes_.size(); }
  const std::deque<MapKeyframe>& keyframes() const { return keyframes_; }
  /// The trees of the keyframes added so far (waiting for their build when it is still running;
  /// call from the thread that adds keyframes).
  const KdTree3f& edge_tree() const { return trees().edge; }
  const KdTree3f& surf_tree() const { return trees().surf; }

 private:
  struct Trees {
    KdTree3f edge, surf;
  };
  void prune();
  void rebuild();
  const Trees& trees() const;

  LocalMapConfig config_;
  std::deque<MapKeyframe> keyframes_;  ///< oldest first
  /// The built trees, and the build under way (taken into trees_ by the first accessor after it).
  mutable std::unique_ptr<Trees> trees_;
  mutable std::future<std::unique_ptr<Trees>> building_;
  /// The centroids of the keyframes' points per voxel, kept as keyframes come and go (null: leaf
  /// 0, the trees hold every point).
  std::unique_ptr<VoxelCentroidMap> edge_voxels_, surf_voxels_;
};

}  // namespace arbor::frontend
