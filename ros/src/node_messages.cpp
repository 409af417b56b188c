#include "node_messages.hpp"

#include <cmath>

namespace arbor::ros_node {

geometry_msgs::Pose to_pose_msg(const Eigen::Isometry3d& T) {
  geometry_msgs::Pose p;
  const Eigen::Quaterniond q(T.linear());
  p.position.x = T.translation().x();
  p.position.y = T.translation().y();
  p.position.z = T.translation().z();
  p.orientation.x = q.x();
  p.orientation.y = q.y();
  p.orientation.z = q.z();
  p.orientation.w = q.w();
  return p;
}

geometry_msgs::TransformStamped to_transform_msg(const Eigen::Isometry3d& T, const ::ros::Time& stamp,
                                                 const std::string& parent, const std::string& child) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = stamp;
  m.header.frame_id = parent;
  m.child_frame_id = child;
  const geometry_msgs::Pose p = to_pose_msg(T);
  m.transform.translation.x = p.position.x;
  m.transform.translation.y = p.position.y;
  m.transform.translation.z = p.position.z;
  m.transform.rotation = p.orientation;
  return m;
}

nav_msgs::Odometry to_odometry_msg(const Eigen::Isometry3d& T_frame_base,
                                   const Eigen::Isometry3d& T_prev_curr, double dt_s,
                                   const ::ros::Time& stamp, const std::string& frame,
                                   const std::string& child) {
  nav_msgs::Odometry m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.child_frame_id = child;
  m.pose.pose = to_pose_msg(T_frame_base);
  if (dt_s > 0.0) {
    // Body-frame rates over the last scan interval.
    const Eigen::Vector3d v = T_prev_curr.translation() / dt_s;
    const Eigen::AngleAxisd aa(T_prev_curr.linear());
    const Eigen::Vector3d w = aa.axis() * (aa.angle() / dt_s);
    m.twist.twist.linear.x = v.x();
    m.twist.twist.linear.y = v.y();
    m.twist.twist.linear.z = v.z();
    m.twist.twist.angular.x = w.x();
    m.twist.twist.angular.y = w.y();
    m.twist.twist.angular.z = w.z();
  }
  return m;
}

nav_msgs::Path to_path_msg(const Trajectory& trajectory, const std::string& frame) {
  nav_msgs::Path path;
  path.header.frame_id = frame;
  path.poses.reserve(trajectory.poses.size());
  for (std::size_t i = 0; i < trajectory.poses.size(); ++i) {
    geometry_msgs::PoseStamped p;
    p.header.frame_id = frame;
    p.header.stamp = ::ros::Time(trajectory.stamps_s[i]);
    p.pose = to_pose_msg(trajectory.poses[i]);
    path.poses.push_back(p);
  }
  if (!trajectory.stamps_s.empty()) path.header.stamp = ::ros::Time(trajectory.stamps_s.back());
  return path;
}

namespace {

geometry_msgs::Point to_point(const Eigen::Vector3d& v) {
  geometry_msgs::Point p;
  p.x = v.x();
  p.y = v.y();
  p.z = v.z();
  return p;
}

visualization_msgs::Marker base_marker(const ::ros::Time& stamp, const std::string& frame, int id, int type) {
  visualization_msgs::Marker m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.ns = "arbor_loops";
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  return m;
}

}  // namespace

visualization_msgs::MarkerArray to_loop_markers(const pipeline::Slam& slam, const Trajectory& trajectory,
                                                const ::ros::Time& stamp, const std::string& frame) {
  visualization_msgs::Marker lines = base_marker(stamp, frame, 0, visualization_msgs::Marker::LINE_LIST);
  lines.scale.x = 0.15;
  lines.color.r = 1.0f;
  lines.color.g = 0.2f;
  lines.color.a = 1.0f;
  visualization_msgs::Marker ends = base_marker(stamp, frame, 1, visualization_msgs::Marker::SPHERE_LIST);
  ends.scale.x = ends.scale.y = ends.scale.z = 0.5;
  ends.color = lines.color;
  const auto& keyframes = slam.keyframes();
  for (const auto& loop : slam.loops()) {
    if (!loop.accepted || loop.query >= keyframes.size() || loop.match >= keyframes.size()) continue;
    const std::size_t a = keyframes[loop.query].frame, b = keyframes[loop.match].frame;
    if (a >= trajectory.poses.size() || b >= trajectory.poses.size()) continue;
    for (std::size_t f : {a, b}) {
      lines.points.push_back(to_point(trajectory.poses[f].translation()));
      ends.points.push_back(lines.points.back());
    }
  }
  visualization_msgs::MarkerArray array;
  array.markers = {lines, ends};
  return array;
}

}  // namespace arbor::ros_node
