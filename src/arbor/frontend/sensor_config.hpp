#pragma once
// The geometry of a spinning LiDAR as the front end needs it: the beam table that maps a point to a
// row of the range image, the number of columns, range limits, and where the ground is expected.
// The presets carry the same beam tables and columns as the simulator's (sim/lidar_model.cpp), so a
// simulated scan projects pixel for pixel; config/sensors/*.yaml hold the same values (io/sensor_yaml).
#include <string>
#include <vector>

namespace arbor::frontend {

struct SensorConfig {
  std::string name;                  ///< preset or file name, for messages
  std::vector<float> elevation_deg;  ///< per beam, ring 0 = lowest, strictly increasing, degrees
  int columns = 1024;                ///< firings per revolution = range image columns
  float rate_hz = 10.0f;             ///< revolutions per second (the scan period for deskewing)
  float min_range_m = 0.3f;          ///< nearer returns are dropped (the robot itself), m
  float max_range_m = 120.0f;        ///< farther returns are dropped, m
  float mount_height_m = 1.0f;       ///< sensor origin above the ground under it, m
  float mount_pitch_deg = 0.0f;      ///< nose-down tilt on the robot (about the sensor's y axis), deg
  float mount_roll_deg = 0.0f;       ///< left-side-up tilt on the robot (about the sensor's x axis), deg
  bool use_ring_field = true;        ///< take the row from the cloud's `ring` channel when it has one
  /// The cloud stores its rings one after another, each a revolution that starts at the same
  /// azimuth (KITTI's .bin files): rings are recovered from where the azimuth wraps around, which
  /// stays right where the elevation does not (KITTI's points are deskewed and its lasers sit 0.1 to
  /// 0.2 m above the origin, so a near point's elevation misses its beam by up to a few beams).
  /// Used only when exactly one run per beam is found; otherwise the elevation decides.
  bool ring_from_scan_order = false;
  int ground_rows = 28;  ///< ground is searched between rows 0 .. ground_rows (the lower beams)

  /// Throws std::invalid_argument("<field>: <why>") naming the first bad field.
  void validate() const;
  int rows() const { return static_cast<int>(elevation_deg.size()); }
  double scan_period_s() const { return 1.0 / static_cast<double>(rate_hz); }
};

/// "os1-64" (64 beams uniform over 45 deg, 1024 columns, 1 m above the ground as on the paper's
/// robot), "os1-64-2048", "hdl-64e" (the simulator's HDL-64E table, 2048 columns, mounted as on
/// KITTI's car: 1.73 m, rings from the scan order), "vlp-16", and from their datasheets (1 m up):
/// "os0-32", "os0-64", "os0-128", "os1-32", "os1-128", "os2-32", "os2-64", "os2-128", "vlp-32c",
/// "hdl-32e", "pandar-xt32", "pandar-qt64". Throws std::invalid_argument listing the presets for an unknown
/// name.
SensorConfig sensor_preset(const std::string& name);

/// The ground rows of a beam table that no preset gives them for: the beams at or below -3 deg (the
/// os1-64 preset's 28; at least 1).
int ground_rows_below_minus_3_deg(const std::vector<float>& elevation_deg);
std::vector<std::string> sensor_preset_names();

}  // namespace arbor::frontend
