#pragma once
// Front-end config files (config/frontend/*.yaml) <-> frontend::LidarFrontendConfig. Every key is
// optional (a key left out keeps the C++ default) and is named like its field; nested structs are
// nested maps:
//
//   sensor: hdl-64e            # a preset, a sensor file (relative to this file) or a map of keys
//   deskew: true
//   ground:
//     max_angle_deg: 12
//   mapping:
//     lm:
//       max_iterations: 30
//     robust:
//       kernel: bisquare       # none | loam | bisquare
//
// Keys are named by their path in errors ("mapping.lm.max_iterations"). Unknown keys, values of
// the wrong type, duplicates and values that the configs' validate() rejects throw ConfigError with
// where = "key <path> (line N)"; YAML syntax errors throw FormatError with the line. An inline
// sensor map is read like a sensor file (io/sensor_yaml.hpp), with its keys under "sensor.".
#include <filesystem>
#include <string>
#include <vector>

#include "arbor/frontend/lidar_frontend.hpp"

namespace arbor::io {

/// Reads a front-end config file. Throws FileError (cannot read the file or its sensor file),
/// FormatError (not YAML), ConfigError (a bad key or value).
frontend::LidarFrontendConfig read_frontend_config(const std::filesystem::path& file);

/// Every field as YAML that read_frontend_config reads back to an equal config; the sensor is
/// written as an inline map, so the file does not depend on the presets of the build that reads it.
std::string frontend_config_to_yaml(const frontend::LidarFrontendConfig& config);
/// Writes frontend_config_to_yaml(config); throws FileError.
void write_frontend_config(const std::filesystem::path& file, const frontend::LidarFrontendConfig& config);

/// Keys whose values differ between a and b ("mapping.lm.max_iterations", "sensor.columns");
/// empty when the configs are equal.
std::vector<std::string> frontend_config_differences(const frontend::LidarFrontendConfig& a,
                                                     const frontend::LidarFrontendConfig& b);

}  // namespace arbor::io
