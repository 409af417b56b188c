#pragma once
// The node's parameters (private namespace ~), read and checked once at start-up. The front end's
// settings come from the same YAML file `arbor run --config` reads, so a tuning found offline on a
// recording carries over to the robot unchanged.
#include <ros/node_handle.h>

#include <string>

#include "arbor/pipeline/slam_config.hpp"

namespace arbor::ros_node {

struct NodeParams {
  std::string config_file;          ///< ~config: front-end YAML (empty: defaults)
  std::string sensor;               ///< ~sensor: preset, overrides the file's sensor when set
  std::string frontend;             ///< ~frontend: lego or dense, overrides the file's when set
  std::string mode = "sc-ndt-icp";  ///< ~mode: loam | lego | sc-ndt-icp | localize
  std::string map_dir;              ///< ~map_dir: the map bundle ~mode localize localises in
  std::string output_dir =
      "arbor-out";  ///< ~output_dir: where ~save and shutdown write (a map bundle in map/)
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";  ///< the LiDAR frame (the node assumes base = LiDAR)
  double map_period_s = 5.0;             ///< ~map_publish_period_s: the global map at most this often
  double path_period_s = 1.0;            ///< ~path_publish_period_s
  int queue_size = 200;                  ///< ~queue_size: scans buffered while one is processed
  bool save_on_exit = true;              ///< ~save_on_exit: write the outputs when the node shuts down
  /// ~min_loop_age_s: a loop's match is at least this much older than the query (LeGO-LOAM's
  /// historyKeyframeSearchTimeDiff; the pipeline's default when < 0).
  double min_loop_age_s = -1.0;
};

/// Reads ~ parameters. Throws io::ConfigError naming the parameter for a bad value.
NodeParams read_params(const ::ros::NodeHandle& private_nh);

bool localizing(const NodeParams& params);  ///< ~mode localize

/// The pipeline configuration of `params` (reads the YAML file; in localize mode the bundle's
/// config.yaml unless ~config is given). Throws io errors.
pipeline::SlamConfig slam_config_of(const NodeParams& params);

}  // namespace arbor::ros_node
