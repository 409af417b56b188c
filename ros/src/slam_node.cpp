#include "slam_node.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <fstream>

#include "arbor/io/cloud_stream.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/g2o.hpp"
#include "arbor/io/map_bundle.hpp"
#include "arbor/io/pcd.hpp"
#include "arbor/io/text_parse.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "arbor/pipeline/map_session.hpp"
#include "arbor/ros/point_cloud2.hpp"
#include "node_messages.hpp"

namespace arbor::ros_node {

namespace fs = std::filesystem;

SlamNode::SlamNode(::ros::NodeHandle nh, ::ros::NodeHandle private_nh)
    : params_(read_params(private_nh)), nh_(nh), private_nh_(private_nh) {
  if (localizing(params_)) {
    pipeline::LocalizerConfig config;
    config.slam = slam_config_of(params_);
    const io::MapBundle bundle = io::read_map_bundle(params_.map_dir);
    config.slam.scan_context.descriptor = bundle.scan_context;
    localizer_ = std::make_unique<pipeline::Localizer>(bundle, config);
    initial_pose_sub_ = nh_.subscribe("initialpose", 1, &SlamNode::on_initial_pose, this);
  } else {
    slam_ = std::make_unique<pipeline::Slam>(slam_config_of(params_));
  }
  // Scans arrive on the relative name `points` (remap it: points:=/os_cloud_node/points).
  cloud_sub_ =
      nh_.subscribe("points", static_cast<std::uint32_t>(params_.queue_size), &SlamNode::on_cloud, this);
  odom_pub_ = private_nh_.advertise<nav_msgs::Odometry>("odometry", 100);
  path_pub_ = private_nh_.advertise<nav_msgs::Path>("path", 1, true);
  map_pub_ = private_nh_.advertise<sensor_msgs::PointCloud2>("map", 1, true);
  loops_pub_ = private_nh_.advertise<visualization_msgs::MarkerArray>("loops", 1, true);
  save_srv_ = private_nh_.advertiseService("save", &SlamNode::on_save, this);
  last_map_ = last_path_ = ::ros::WallTime::now();
  ROS_INFO("arbor_node: mode %s%s%s, listening on %s, outputs to %s", params_.mode.c_str(),
           localizer_ ? " in " : "", localizer_ ? params_.map_dir.c_str() : "", cloud_sub_.getTopic().c_str(),
           params_.output_dir.c_str());
}

void SlamNode::on_cloud(const sensor_msgs::PointCloud2ConstPtr& msg) {
  pipeline::SlamFrameResult r;
  const auto start = std::chrono::steady_clock::now();
  try {
    const PointCloud scan = arbor::ros::from_point_cloud2(*msg, cloud_sub_.getTopic());
    if (localizer_) {
      const double dt_s = scans_ == 0 ? 0.0 : msg->header.stamp.toSec() - last_stamp_s_;
      on_cloud_localize(scan, msg->header.stamp, dt_s);
      callback_ms_.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      last_stamp_s_ = msg->header.stamp.toSec();
      ++scans_;
      return;
    }
    r = slam_->process(scan);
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
  const std::size_t frame = slam_->frames() - 1;
  for (const auto& loop : r.loops) {
    if (!loop.registered) continue;
    ++loops_registered_;
    loops_applied_with_their_scan_ += slam_->keyframes()[loop.query].frame == frame ? 1 : 0;
  }
  loop_wait_ms_ += r.loop_wait_ms;
  const double dt_s = scans_ == 0 ? 0.0 : msg->header.stamp.toSec() - last_stamp_s_;
  last_stamp_s_ = msg->header.stamp.toSec();
  ++scans_;
  publish(r, msg->header.stamp, dt_s);
}

void SlamNode::on_cloud_localize(const PointCloud& scan, const ::ros::Time& stamp, double dt_s) {
  const pipeline::LocalizerFrame f = localizer_->process(scan);
  if (f.status != status_)
    ROS_INFO("arbor_node: %s at %.3f%s%s", pipeline::to_string(f.status), stamp.toSec(),
             f.note.empty() ? "" : ": ", f.note.c_str());
  status_ = f.status;
  fixes_ += f.fixed_here ? 1 : 0;
  // odom -> base always (the front end's odometry); map -> odom once there has been a fix (the last
  // correction while lost, as a localiser keeps publishing it); the map-frame odometry only while
  // tracking: no pose the localiser is not confident in.
  tf_.sendTransform(to_transform_msg(f.T_odom_lidar, stamp, params_.odom_frame, params_.base_frame));
  if (fixes_ > 0)
    tf_.sendTransform(
        to_transform_msg(localizer_->map_from_odom(), stamp, params_.map_frame, params_.odom_frame));
  if (f.status == pipeline::LocalizerStatus::Tracking) {
    ++tracking_;
    tracked_.stamps_s.push_back(stamp.toSec());
    tracked_.poses.push_back(f.T_map_lidar);
    odom_pub_.publish(to_odometry_msg(f.T_map_lidar, last_T_odom_lidar_.inverse() * f.T_odom_lidar, dt_s,
                                      stamp, params_.map_frame, params_.base_frame));
  }
  last_T_odom_lidar_ = f.T_odom_lidar;
}

void SlamNode::on_initial_pose(const geometry_msgs::PoseWithCovarianceStampedConstPtr& msg) {
  const auto& p = msg->pose.pose;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  T.linear() = Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z)
                   .normalized()
                   .toRotationMatrix();
  localizer_->set_initial_pose(T);
  ROS_INFO("arbor_node: initial pose %.2f %.2f %.2f, checked at the next scan", p.position.x, p.position.y,
           p.position.z);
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
    const Trajectory trajectory = slam_->trajectory();
    path_pub_.publish(to_path_msg(trajectory, params_.map_frame));
    loops_pub_.publish(to_loop_markers(*slam_, trajectory, stamp, params_.map_frame));
    last_path_ = now;
  }
  if ((now - last_map_).toSec() >= params_.map_period_s && map_pub_.getNumSubscribers() > 0) {
    publish_map(stamp);
    last_map_ = now;
  }
}

void SlamNode::publish_map(const ::ros::Time& stamp) {
  sensor_msgs::PointCloud2 msg =
      arbor::ros::to_point_cloud2(slam_->map(), arbor::ros::PointCloud2Layout::Velodyne, params_.map_frame);
  msg.header.stamp = stamp;
  map_pub_.publish(msg);
}

std::vector<std::string> SlamNode::save() {
  const fs::path dir = params_.output_dir;
  fs::create_directories(dir);
  if (localizer_) {  // what was tracked, in the map's frame
    if (tracked_.empty())
      io::write_text_file(dir / "trajectory_tum.txt", "# no scan was tracked: no pose is reported\n");
    else
      io::write_tum_trajectory(dir / "trajectory_tum.txt", tracked_);
    write_stats(dir / "node_stats.json");
    ROS_INFO("arbor_node: %zu scans, %zu tracked, saved to %s", scans_, tracking_, dir.string().c_str());
    return {(dir / "trajectory_tum.txt").string(), (dir / "node_stats.json").string()};
  }
  slam_->finish();
  const Trajectory trajectory = slam_->trajectory();
  std::vector<std::string> written;
  const auto note = [&written](const fs::path& p) { written.push_back(p.string()); };
  io::write_kitti_trajectory(dir / "trajectory.txt", trajectory);
  note(dir / "trajectory.txt");
  io::write_tum_trajectory(dir / "trajectory_tum.txt", trajectory);
  note(dir / "trajectory_tum.txt");
  io::write_tum_trajectory(dir / "odometry_tum.txt", slam_->odometry());
  note(dir / "odometry_tum.txt");
  {  // streamed tile by tile: a long session's map is never held whole
    io::CloudStreamWriter map({{dir / "map.pcd", io::CloudStreamWriter::Format::PcdCompressed}},
                              slam_->map_has_intensity());
    slam_->map_tiles([&map](const arbor::PointCloud& tile) { map.append(tile); });
    map.commit();
  }
  note(dir / "map.pcd");
  io::write_g2o(dir / "graph.g2o", slam_->graph());
  note(dir / "graph.g2o");
  {  // the map bundle, for ~mode localize and arbor localize on later days
    io::MapBundle bundle = pipeline::make_map_bundle(*slam_, trajectory);
    bundle.written_by = "arbor_node";
    io::write_map_bundle(dir / "map", bundle, [&](const fs::path& map_pcd) {
      fs::copy_file(dir / "map.pcd", map_pcd, fs::copy_options::overwrite_existing);
    });
  }
  note(dir / "map");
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
  if (localizer_) {
    out << "{\"scans\": " << scans_ << ", \"skipped\": " << skipped_ << ", \"tracking\": " << tracking_
        << ", \"fixes\": " << fixes_ << ", \"callback_ms\": {\"median\": " << median << ", \"max\": " << max
        << "}}\n";
    if (!out) throw io::FileError(file, "", "cannot write");
    return;
  }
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
  path_pub_.publish(to_path_msg(slam_ ? slam_->trajectory() : tracked_, params_.map_frame));
  return true;
}

}  // namespace arbor::ros_node
