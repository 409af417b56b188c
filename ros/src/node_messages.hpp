#pragma once
// ArborSLAM's results as ROS messages: poses, odometry, the path, the loop-closure markers and the
// transforms of REP 105 (map -> odom -> base).
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "arbor/core/trajectory.hpp"
#include "arbor/pipeline/slam.hpp"

namespace arbor::ros_node {

geometry_msgs::Pose to_pose_msg(const Eigen::Isometry3d& T);
geometry_msgs::TransformStamped to_transform_msg(const Eigen::Isometry3d& T_parent_child,
                                                 const ::ros::Time& stamp, const std::string& parent,
                                                 const std::string& child);

/// The pose in `frame` with the twist of `T_prev_curr` over `dt_s`, in the child (LiDAR) frame.
nav_msgs::Odometry to_odometry_msg(const Eigen::Isometry3d& T_frame_base,
                                   const Eigen::Isometry3d& T_prev_curr, double dt_s,
                                   const ::ros::Time& stamp, const std::string& frame,
                                   const std::string& child);

nav_msgs::Path to_path_msg(const Trajectory& trajectory, const std::string& frame);

/// One LINE_LIST between the optimised positions of every accepted loop's two keyframes, and a
/// sphere list at the keyframes (so an empty graph still clears old markers).
visualization_msgs::MarkerArray to_loop_markers(const pipeline::Slam& slam, const Trajectory& trajectory,
                                                const ::ros::Time& stamp, const std::string& frame);

}  // namespace arbor::ros_node
