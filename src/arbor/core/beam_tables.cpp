#include "arbor/core/beam_tables.hpp"

#include <cstddef>
#include <iterator>

namespace arbor {
namespace {

// Velodyne HDL-64E vertical correction angles (the driver's `vert_correction`, converted from
// radians to degrees and sorted bottom to top) from the University of Texas calibration that the
// ROS velodyne driver ships: velodyne_pointcloud/params/64e_utexas.yaml in ros-drivers/velodyne.
// It spans +2.02 to -24.71 deg, with the upper block of 32 lasers 0.34 deg apart and the lower
// block of 32 lasers 0.51 deg apart, which is KITTI's sensor as its data shows it (about +2 to
// -24.8 deg). KITTI publishes no per-laser calibration, so this unit's table stands in for it.
const float kHdl64eElevationDeg[64] = {
    -24.7110f, -24.2763f, -23.7630f, -23.2502f, -22.7379f, -22.2261f, -21.7147f, -21.2037f,
    -20.6930f, -20.1827f, -19.6726f, -19.1627f, -18.5578f, -18.1435f, -17.6341f, -17.1247f,
    -16.6153f, -16.1059f, -15.5965f, -15.0870f, -14.5773f, -14.0674f, -13.5573f, -13.0470f,
    -12.5363f, -12.0253f, -11.5139f, -11.0021f, -10.4898f, -9.9770f,  -9.4637f,  -8.9497f,
    -8.5208f,  -8.1799f,  -7.8391f,  -7.4986f,  -7.1581f,  -6.8178f,  -6.4777f,  -6.1376f,
    -5.7976f,  -5.4578f,  -5.1180f,  -4.7783f,  -4.4386f,  -4.0990f,  -3.7594f,  -3.4198f,
    -3.0802f,  -2.7406f,  -2.4010f,  -2.0614f,  -1.7217f,  -1.3820f,  -1.0422f,  -0.7024f,
    -0.3624f,  -0.0223f,  0.3178f,   0.6581f,   0.9986f,   1.3391f,   1.6799f,   2.0208f,
};

// Beams evenly spread from lowest_deg to highest_deg, both ends included, each the float of a double
// expression. config/sensors/*.yaml spell out these floats and io's tests compare the files with the
// presets bit for bit, so computing them another way (in float, say) would break that.
std::vector<float> uniform_beams(int count, float lowest_deg, float highest_deg) {
  std::vector<float> elevation(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(count - 1);
    elevation[static_cast<std::size_t>(i)] = static_cast<float>(lowest_deg + f * (highest_deg - lowest_deg));
  }
  return elevation;
}

}  // namespace

std::vector<float> os1_64_elevation_deg() { return uniform_beams(64, -22.5f, 22.5f); }

std::vector<float> hdl_64e_elevation_deg() {
  return std::vector<float>(std::begin(kHdl64eElevationDeg), std::end(kHdl64eElevationDeg));
}

std::vector<float> vlp_16_elevation_deg() { return uniform_beams(16, -15.0f, 15.0f); }

std::vector<float> ouster_uniform_elevation_deg(int product_line, int beams) {
  const float half = product_line == 0 ? 45.0f : product_line == 2 ? 11.25f : 22.5f;
  return uniform_beams(beams, -half, half);
}

std::vector<float> vlp_32c_elevation_deg() {
  // Velodyne's VLP-32C user manual, the vertical angle of each laser, sorted bottom to top.
  return {-25.0f, -15.639f, -11.31f, -8.843f, -7.254f, -6.148f, -5.333f, -4.667f, -4.0f,   -3.667f, -3.333f,
          -3.0f,  -2.667f,  -2.333f, -2.0f,   -1.667f, -1.333f, -1.0f,   -0.667f, -0.333f, 0.0f,    0.333f,
          0.667f, 1.0f,     1.333f,  1.667f,  2.333f,  3.333f,  4.667f,  7.0f,    10.333f, 15.0f};
}

std::vector<float> hdl_32e_elevation_deg() { return uniform_beams(32, -30.67f, 10.67f); }

std::vector<float> pandar_xt32_elevation_deg() { return uniform_beams(32, -16.0f, 15.0f); }

std::vector<float> pandar_qt64_elevation_deg() {
  // Hesai's ROS driver (HesaiLidar_General_ROS), its PandarQT elevation table, bottom to top: 64
  // uneven angles over 104.25 deg, 2.3 deg apart at the ends and 1.45 deg at the horizon.
  return {-52.121f, -49.785f, -47.577f, -45.477f, -43.465f, -41.528f, -39.653f, -37.831f, -36.055f, -34.320f,
          -32.619f, -30.950f, -29.308f, -27.690f, -26.094f, -24.517f, -22.964f, -21.420f, -19.889f, -18.372f,
          -16.865f, -15.368f, -13.880f, -12.399f, -10.925f, -9.457f,  -7.994f,  -6.535f,  -5.079f,  -3.626f,
          -2.175f,  -0.725f,  0.725f,   2.175f,   3.626f,   5.079f,   6.534f,   7.993f,   9.456f,   10.923f,
          12.397f,  13.877f,  15.365f,  16.861f,  18.368f,  19.885f,  21.415f,  22.959f,  24.524f,  26.101f,
          27.697f,  29.315f,  30.957f,  32.627f,  34.328f,  36.064f,  37.840f,  39.662f,  41.537f,  43.475f,
          45.487f,  47.587f,  49.795f,  52.133f};
}

}  // namespace arbor
