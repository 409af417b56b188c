// arbor_node: ArborSLAM on a live PointCloud2 topic (see docs/guide/node.md and slam_node.hpp).
#include <ros/ros.h>

#include <exception>

#include "slam_node.hpp"

int main(int argc, char** argv) {
  ros::init(argc, argv, "arbor");
  ros::NodeHandle nh, private_nh("~");
  try {
    arbor::ros_node::SlamNode node(nh, private_nh);
    ros::spin();  // one thread: scans in arrival order, ~save between two scans
    if (node.params().save_on_exit) node.save();
  } catch (const std::exception& e) {
    ROS_FATAL("arbor_node: %s", e.what());
    return 2;
  }
  return 0;
}
