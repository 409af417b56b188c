#include "node_params.hpp"

#include <algorithm>
#include <filesystem>

#include "arbor/frontend/sensor_config.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/frontend_yaml.hpp"

namespace arbor::ros_node {

namespace {

void require(bool ok, const std::string& param, const std::string& why) {
  if (!ok) throw io::ConfigError("~" + param, "", why);
}

}  // namespace

NodeParams read_params(const ros::NodeHandle& nh) {
  NodeParams p;
  nh.param<std::string>("config", p.config_file, p.config_file);
  nh.param<std::string>("sensor", p.sensor, p.sensor);
  nh.param<std::string>("frontend", p.frontend, p.frontend);
  nh.param<std::string>("mode", p.mode, p.mode);
  nh.param<std::string>("map_dir", p.map_dir, p.map_dir);
  nh.param<std::string>("output_dir", p.output_dir, p.output_dir);
  nh.param<std::string>("map_frame", p.map_frame, p.map_frame);
  nh.param<std::string>("odom_frame", p.odom_frame, p.odom_frame);
  nh.param<std::string>("base_frame", p.base_frame, p.base_frame);
  nh.param("map_publish_period_s", p.map_period_s, p.map_period_s);
  nh.param("path_publish_period_s", p.path_period_s, p.path_period_s);
  nh.param("queue_size", p.queue_size, p.queue_size);
  nh.param("save_on_exit", p.save_on_exit, p.save_on_exit);
  nh.param("min_loop_age_s", p.min_loop_age_s, p.min_loop_age_s);
  const auto& modes = pipeline::slam_modes();
  require(p.mode == "localize" || std::find(modes.begin(), modes.end(), p.mode) != modes.end(), "mode",
          "unknown mode '" + p.mode + "' (loam, lego, sc-ndt-icp, localize)");
  require(p.mode != "localize" || !p.map_dir.empty(), "map_dir",
          "~mode localize needs ~map_dir (a map bundle from arbor run --save-map or the node's ~save)");
  require(p.frontend.empty() || p.frontend == "lego" || p.frontend == "dense", "frontend",
          "unknown front end '" + p.frontend + "' (lego, dense)");
  require(!p.output_dir.empty(), "output_dir", "must not be empty");
  require(p.map_period_s > 0.0, "map_publish_period_s", "must be > 0");
  require(p.path_period_s > 0.0, "path_publish_period_s", "must be > 0");
  require(p.queue_size >= 1, "queue_size", "must be >= 1");
  for (const auto* frame : {&p.map_frame, &p.odom_frame, &p.base_frame})
    require(!frame->empty(), "map_frame/odom_frame/base_frame", "frame ids must not be empty");
  return p;
}

bool localizing(const NodeParams& p) { return p.mode == "localize"; }

pipeline::SlamConfig slam_config_of(const NodeParams& p) {
  pipeline::SlamConfig config = pipeline::SlamConfig::for_mode(localizing(p) ? "sc-ndt-icp" : p.mode);
  if (!p.config_file.empty())
    config.frontend = io::read_frontend_config(p.config_file);
  else if (localizing(p))
    config.frontend = io::read_frontend_config(std::filesystem::path(p.map_dir) / "config.yaml");
  if (!p.sensor.empty()) {
    try {
      config.frontend.sensor = frontend::sensor_preset(p.sensor);
    } catch (const std::invalid_argument& e) {
      throw io::ConfigError("~sensor", "", e.what());
    }
  }
  if (!p.frontend.empty()) config.frontend.kind = frontend::frontend_kind_from_string(p.frontend);
  if (config.frontend.sensor_auto && p.sensor.empty())
    throw io::ConfigError(
        p.config_file, "key sensor",
        "auto is for recordings (arbor run): fit the sensor once with `arbor sensor fit` and give "
        "the node that file");
  // A live topic: loop closure on its own thread, each correction applied as soon as it is ready;
  // a callback never waits for it.
  config.schedule.live = true;
  config.schedule.background_threads = 1;  // the other cores stay with the scan callbacks
  if (p.min_loop_age_s >= 0.0) config.min_loop_age_s = p.min_loop_age_s;
  return config;
}

}  // namespace arbor::ros_node
