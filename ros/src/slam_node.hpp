#pragma once
// ArborSLAM as a ROS1 node: PointCloud2 scans in; odometry, the path, the throttled global map,
// the loop-closure markers and TF map -> odom -> base out; a ~save service (std_srvs/Trigger) that
// writes the map, the trajectory and a map bundle, which the node also does when it shuts down.
// With ~mode localize it localises in a saved bundle instead (pipeline/localizer.hpp): /initialpose
// (geometry_msgs/PoseWithCovarianceStamped) optional, map -> odom published once fixed, odometry in
// the map frame only while tracking.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "arbor/pipeline/localizer.hpp"
#include "arbor/pipeline/slam.hpp"
#include "node_params.hpp"

namespace arbor::ros_node {

class SlamNode {
 public:
  /// Reads the parameters and advertises everything; throws io errors for bad parameters.
  SlamNode(::ros::NodeHandle nh, ::ros::NodeHandle private_nh);

  /// Final optimisation and the outputs written into ~output_dir; returns the files written.
  std::vector<std::string> save();
  const NodeParams& params() const { return params_; }
  std::size_t scans() const { return scans_; }

 private:
  void on_cloud(const sensor_msgs::PointCloud2ConstPtr& msg);
  void on_cloud_localize(const PointCloud& scan, const ::ros::Time& stamp, double dt_s);
  void on_initial_pose(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg);
  bool on_save(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  void publish(const pipeline::SlamFrameResult& r, const ::ros::Time& stamp, double dt_s);
  void publish_map(const ::ros::Time& stamp);
  void write_stats(const std::filesystem::path& file) const;

  NodeParams params_;
  std::unique_ptr<pipeline::Slam> slam_;            ///< mapping modes
  std::unique_ptr<pipeline::Localizer> localizer_;  ///< ~mode localize
  Trajectory tracked_;                              ///< localize: the tracked scans' map poses
  std::size_t tracking_ = 0, fixes_ = 0;
  pipeline::LocalizerStatus status_ = pipeline::LocalizerStatus::Relocalising;
  Eigen::Isometry3d last_T_odom_lidar_ = Eigen::Isometry3d::Identity();
  ::ros::NodeHandle nh_, private_nh_;
  ::ros::Subscriber cloud_sub_, initial_pose_sub_;
  ::ros::Publisher odom_pub_, path_pub_, map_pub_, loops_pub_;
  ::ros::ServiceServer save_srv_;
  tf2_ros::TransformBroadcaster tf_;
  std::size_t scans_ = 0, skipped_ = 0, accepted_loops_ = 0;
  /// What the callbacks cost, for node_stats.json: their wall times, and the registered loops whose
  /// outcome was applied in the callback of their own keyframe's scan (it would have waited).
  std::vector<double> callback_ms_;
  std::size_t loops_registered_ = 0, loops_applied_with_their_scan_ = 0;
  double loop_wait_ms_ = 0.0;
  double last_stamp_s_ = 0.0;
  ::ros::WallTime last_map_, last_path_;
};

}  // namespace arbor::ros_node
