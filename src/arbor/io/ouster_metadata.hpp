#pragma once
// Ouster sensor metadata (the JSON the sensor serves and the Ouster SDK and drivers save beside a
// recording) -> the sensor's beam table and the rest of frontend::SensorConfig. Both layouts are
// read: the legacy flat one of firmware up to 2.x (`beam_altitude_angles`, `lidar_mode`,
// `prod_line` at the top level) and the current one (`beam_intrinsics`, `config_params`,
// `lidar_data_format`, `sensor_info`, ...), which must have its `sensor_info`, as the SDK requires.
//
// Ouster lists its beams from the top (beam 0 is the highest); SensorConfig's ring 0 is the lowest,
// so the altitudes are sorted. An Ouster driver's `ring` channel counts rows from the top too, so the
// sensor takes each point's row from its elevation, not from that channel (use_ring_field false).
#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

#include "arbor/frontend/sensor_config.hpp"

namespace arbor::io {

struct OusterMetadata {
  std::string product_line;            ///< "OS-1-64", "OS-0-128", ...
  std::string serial;                  ///< prod_sn, empty when absent
  std::string firmware;                ///< build_rev, empty when absent
  bool legacy_layout = false;          ///< the flat layout of firmware up to 2.x
  int columns = 0;                     ///< from lidar_mode, e.g. 1024 of "1024x10"
  int rate_hz = 0;                     ///< from lidar_mode, e.g. 10 of "1024x10"
  std::vector<double> altitude_deg;    ///< per beam, as listed (beam 0 the highest)
  std::vector<double> azimuth_deg;     ///< per beam: its azimuth offset, deg (empty when absent)
  double beam_origin_offset_mm = 0.0;  ///< lidar_origin_to_beam_origin_mm
  Eigen::Matrix4d lidar_to_sensor = Eigen::Matrix4d::Identity();  ///< translation in mm, as Ouster writes it
  Eigen::Matrix4d imu_to_sensor = Eigen::Matrix4d::Identity();    ///< translation in mm
};

/// Reads and checks a metadata file. Throws FileError (cannot read) or FormatError naming the key
/// and what is wrong (not JSON, a key missing or of the wrong type, a bad lidar_mode, altitudes that
/// are not finite, not distinct, or not as many as pixels_per_column).
OusterMetadata read_ouster_metadata(const std::filesystem::path& file);

/// The sensor of that metadata: its beams, columns and rate; the maximum range of its product line
/// (OS0 50 m, OS1 120 m, OS2 240 m, as Ouster's datasheets rate them; 120 m otherwise), ground rows
/// the beams at or below -3 deg (as the presets: 28 of os1-64's), rows from the elevation. The
/// mount (height, pitch, roll) is the robot's, not the sensor's: it keeps SensorConfig's defaults.
frontend::SensorConfig sensor_from_ouster(const OusterMetadata& metadata, const std::string& name);

}  // namespace arbor::io
