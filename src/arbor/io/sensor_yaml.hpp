#pragma once
// Sensor files (config/sensors/*.yaml) <-> frontend::SensorConfig. Every key is a field of
// SensorConfig under its own name:
//
//   name: os1-64
//   columns: 1024
//   elevation_deg: [-22.5, -21.785715, ..., 22.5]   # ring 0 = lowest beam
//   ground_rows: 28
//
// A file either names a preset to start from (`preset: hdl-64e`) and overrides the keys it has,
// or gives at least `elevation_deg` and `columns` (the other keys then default as in SensorConfig,
// `name` to the file's stem). Unknown keys, values of the wrong type, duplicates, missing keys and
// values that SensorConfig::validate rejects throw ConfigError with where = "key <name> (line N)";
// YAML syntax errors throw FormatError with the line.
#include <filesystem>
#include <string>
#include <vector>

#include "arbor/frontend/sensor_config.hpp"

namespace arbor::io {

/// Reads a sensor file. Throws FileError (cannot read), FormatError (not YAML), ConfigError.
frontend::SensorConfig read_sensor_config(const std::filesystem::path& file);

/// A preset name (frontend::sensor_preset_names()), the path of a sensor file, or the path of an
/// Ouster metadata file (`.json`, see ouster_metadata.hpp; named after the file's stem).
frontend::SensorConfig load_sensor(const std::string& name_or_path);

/// Every field as YAML that read_sensor_config reads back to an equal config (floats are written
/// in their shortest exact form).
std::string sensor_config_to_yaml(const frontend::SensorConfig& config);
/// Writes sensor_config_to_yaml(config); throws FileError.
void write_sensor_config(const std::filesystem::path& file, const frontend::SensorConfig& config);

/// Fields whose values differ between a and b (empty when the configs are equal).
std::vector<std::string> sensor_config_differences(const frontend::SensorConfig& a,
                                                   const frontend::SensorConfig& b);

}  // namespace arbor::io
