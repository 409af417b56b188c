#include "slam_node.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>

#include "arbor/io/cloud_stream.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/g2o.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/ros/point_cloud2.hpp"
#include "node_messages.hpp"

namespace arbor::ros_node {

namespace fs = std::filesystem;

SlamNode::SlamNode(::ros::NodeHandle nh, ::ros::NodeHandle private_nh)
    : params_(read_params(private_nh)), slam_(slam_config_of(params_)), nh_(nh), private_nh_(private_nh) {
  // Scans arrive on the relative name `points` (remap it: points:=/os_cloud_node/points).
  cloud_sub_ =
      nh_.subscribe("points", static_cast<std::uint32_t>(params_.queue_size), &SlamNode::on_cloud, this);
  odom_pub_ = private_nh_.advertise<nav_msgs::Odometry>("odometry", 100);
  path_pub_ = private_nh_.advertise<nav_msgs::Path>("path", 1, true);
  map_pub_ = private_nh_.advertise<sensor_msgs::PointCloud2>("map", 1, true);
  loops_pub_ = private_nh_.advertise<visualization_msgs::MarkerArray>("loops", 1, true);
  save_srv_ = private_nh_.advertiseService("save", &SlamNode::on_save, this);
  last_map_ = last_path_ = ::ros::WallTime::now();
  ROS_INFO("arbor_node: mode %s, listening on %s, outputs to %s", params_.mode.c_str(),
           cloud_sub_.getTopic().c_str(), params_.output_dir.c_str());
}

void SlamNode::on_cloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
  pipeline::SlamFrameResult r;
  const auto start = std::chrono::steady_clock::now();
  try {
    const PointCloud scan = arbor::ros::from_point_cloud2(*msg, cloud_sub_.getTopic());
    r = slam_.process(scan);
    callback_ms_.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  } catch (const std::exception& e) {
    // A bad scan (an unreadable layout, a stamp from the past) costs that scan only.
    ++skipped_;
    ROS_WARN_THROTTLE(5.0, "arbor_node: scan at %.3f skipped (%zu so far): %s", msg->header.stamp.toSec(),
                      skipped_, e.what());
    return;
  }
  for (const auto& w : r.frontend.warnings) ROS_WARN_THROTTLE(5.0, "arbor_node: %s", w.c_str());
  const std::size_t frame = slam_.frames() - 1;
  for (const auto& loop : r.loops) {
    if (!loop.registered) continue;
    ++loops_registered_;
    loops_applied_with_their_scan_ += slam_.keyframes()[loop.query].frame == frame ? 1 : 0;
  }
  loop_wait_ms_ += r.loop_wait_ms;
  const double dt_s = scans_ == 0 ? 0.0 : msg->header.stamp.toSec() - last_stamp_s_;
  last_stamp_s_ = msg->header.stamp.toSec();
  ++scans_;
  publish(r, msg->header.stamp, dt_s);
}

void SlamNode::publish(const pipeline::SlamFrameResult& r, const ::ros::Time& stamp, double dt_s) {
  const Eigen::Isometry3d T_map_odom = r.T_map_lidar * r.frontend.T_world_lidar.inverse();
  tf_.sendTransform(to_transform_msg(T_map_odom, stamp, params_.map_frame, params_.odom_frame));
  tf_.sendTransform(
      to_transform_msg(r.frontend.T_world_lidar, stamp, params_.odom_frame, params_.base_frame));
  odom_pub_.publish(to_odometry_msg(r.T_map_lidar, r.frontend.T_prev_curr, dt_s, stamp, params_.map_frame,
                                    params_.base_frame));
  std::size_t accepted = 0;
  for (const auto& loop : r.loops) accepted += loop.accepted ? 1 : 0;
  const bool new_loop = accepted > 0;
  accepted_loops_ += accepted;
  const ::ros::WallTime now = ::ros::WallTime::now();
  if (new_loop || (now - last_path_).toSec() >= params_.path_period_s) {
    const Trajectory trajectory = slam_.trajectory();
    path_pub_.publish(to_path_msg(trajectory, params_.map_frame));
    loops_pub_.publish(to_loop_markers(slam_, trajectory, stamp, params_.map_frame));
    last_path_ = now;
  }
  if ((now - last_map_).toSec() >= params_.map_period_s && map_pub_.getNumSubscribers() > 0) {
    publish_map(stamp);
    last_map_ = now;
  }
}

void SlamNode::publish_map(const ::ros::Time& stamp) {
  sensor_msgs::PointCloud2 msg =
      arbor::ros::to_point_cloud2(slam_.map(), arbor::ros::PointCloud2Layout::Velodyne, params_.map_frame);
  msg.header.stamp = stamp;
  map_pub_.publish(msg);
}

std::vector<std::string> SlamNode::save() {
  slam_.finish();
  const fs::path dir = params_.output_dir;
  fs::create_directories(dir);
  const Trajectory trajectory = slam_.trajectory();
  std::vector<std::string> written;
  const auto note = [&written](const fs::path& p) { written.push_back(p.string()); };
  io::write_kitti_trajectory(dir / "trajectory.txt", trajectory);
  note(dir / "trajectory.txt");
  io::write_tum_trajectory(dir / "trajectory_tum.txt", trajectory);
  note(dir / "trajectory_tum.txt");
  io::write_tum_trajectory(dir / "odometry_tum.txt", slam_.odometry());
  note(dir / "odometry_tum.txt");
  {  // streamed tile by tile: a long session's map is never held whole
    io::CloudStreamWriter map({{dir / "map.pcd", io::CloudStreamWriter::Format::PcdCompressed}},
                              slam_.map_has_intensity());
    slam_.map_tiles([&map](const arbor::PointCloud& tile) { map.append(tile); });
    map.commit();
  }
  note(dir / "map.pcd");
  io::write_g2o(dir / "graph.g2o", slam_.graph());
  note(dir / "graph.g2o");
  write_stats(dir / "node_stats.json");
  note(dir / "node_stats.json");
  ROS_INFO("arbor_node: %zu scans (%zu skipped), %zu loops accepted, saved to %s", scans_, skipped_,
           accepted_loops_, dir.string().c_str());
  return written;
}

void SlamNode::write_stats(const fs::path& file) const {
  std::vector<double> ms = callback_ms_;
  std::sort(ms.begin(), ms.end());
  const double median = ms.empty() ? 0.0 : ms[ms.size() / 2], max = ms.empty() ? 0.0 : ms.back();
  std::ofstream out(file);
  out << "{\"scans\": " << scans_ << ", \"skipped\": " << skipped_
      << ", \"loops_accepted\": " << accepted_loops_ << ", \"loops_registered\": " << loops_registered_
      << ", \"loops_applied_with_their_scan\": " << loops_applied_with_their_scan_
      << ", \"loop_wait_ms\": " << loop_wait_ms_ << ", \"callback_ms\": {\"median\": " << median
      << ", \"max\": " << max << "}}\n";
  if (!out) throw io::FileError(file, "", "cannot write");
}

bool SlamNode::on_save(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  try {
    std::string files;
    for (const auto& f : save()) files += (files.empty() ? "" : " ") + f;
    response.success = true;
    response.message = files;
  } catch (const std::exception& e) {
    response.success = false;
    response.message = e.what();
  }
  // Publish the final state too, so a viewer shows what was saved.
  const Trajectory trajectory = slam_.trajectory();
  path_pub_.publish(to_path_msg(trajectory, params_.map_frame));
  return true;
}

}  // namespace arbor::ros_node
