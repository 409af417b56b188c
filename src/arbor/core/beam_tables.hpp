#pragma once
// Beam elevation tables of the spinning LiDARs that have presets, shared by the simulator's models
// (sim/lidar_model.cpp) and the front end's sensor configs (frontend/sensor_config.cpp), so that a
// simulated scan projects onto the front end's range image pixel for pixel. config/sensors/*.yaml
// carry the same numbers. Every table is in degrees, one entry per beam, ring 0 = the lowest beam,
// strictly increasing.
#include <vector>

namespace arbor {

/// Ouster OS1-64 (both the 1024- and the 2048-column modes): 64 beams uniform over 45 deg,
/// -22.5 + 45 k / 63 deg.
std::vector<float> os1_64_elevation_deg();

/// Velodyne HDL-64E, KITTI's sensor: 64 measured angles from +2.02 down to -24.71 deg (see the .cpp
/// for the calibration they come from).
std::vector<float> hdl_64e_elevation_deg();

/// Velodyne VLP-16: 16 beams 2 deg apart over +-15 deg.
std::vector<float> vlp_16_elevation_deg();

/// Ouster's uniform beam spacing over the vertical field of view of its product line, as its
/// datasheets give it (rev 6 / rev 7): OS0 90 deg, OS1 45 deg, OS2 22.5 deg, centred on the horizon;
/// `beams` is 32, 64 or 128. (OS1 with 64 beams is os1_64_elevation_deg.)
std::vector<float> ouster_uniform_elevation_deg(int product_line, int beams);

/// Velodyne VLP-32C (Ultra Puck): 32 uneven angles from -25 to +15 deg, dense near the horizon
/// (its user manual's table of laser angles).
std::vector<float> vlp_32c_elevation_deg();

/// Velodyne HDL-32E: 32 beams 4/3 deg apart from -30.67 to +10.67 deg (its user manual).
std::vector<float> hdl_32e_elevation_deg();

/// Hesai PandarXT32: 32 beams 1 deg apart from -16 to +15 deg (its user manual).
std::vector<float> pandar_xt32_elevation_deg();

/// Hesai PandarQT64 (a short-range, wide-view sensor for robots): 64 uneven beams from -52.1 to
/// +52.1 deg (Hesai's ROS driver's table).
std::vector<float> pandar_qt64_elevation_deg();

}  // namespace arbor
