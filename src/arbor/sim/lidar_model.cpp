#include "arbor/sim/lidar_model.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "arbor/core/beam_tables.hpp"

namespace arbor::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Ouster OS1-64: 64 beams uniform over 45 deg, 0.3-120 m, about 2.5 cm range noise.
LidarModel os1_64(int columns) {
  LidarModel m;
  m.name = columns == 1024 ? "os1-64" : "os1-64-" + std::to_string(columns);
  m.elevation_deg = os1_64_elevation_deg();
  m.columns = columns;
  m.rate_hz = 10.0f;
  m.min_range_m = 0.3f;
  m.max_range_m = 120.0f;
  m.range_noise_sigma_m = 0.025f;
  return m;
}

// Velodyne HDL-64E as KITTI recorded it (core/beam_tables.cpp says where its table comes from).
LidarModel hdl_64e() {
  LidarModel m;
  m.name = "hdl-64e";
  m.elevation_deg = hdl_64e_elevation_deg();
  m.columns = 2048;  // KITTI scans hold about 2000 returns per ring at 10 Hz
  m.rate_hz = 10.0f;
  m.min_range_m = 0.9f;
  m.max_range_m = 120.0f;
  m.range_noise_sigma_m = 0.02f;  // the S2 data sheet's "< 2 cm"
  return m;
}

// Velodyne VLP-16: 16 beams 2 deg apart over +-15 deg, 0.2 deg azimuth steps at 10 Hz, 100 m.
LidarModel vlp_16() {
  LidarModel m;
  m.name = "vlp-16";
  m.elevation_deg = vlp_16_elevation_deg();
  m.columns = 1800;
  m.rate_hz = 10.0f;
  m.min_range_m = 0.5f;
  m.max_range_m = 100.0f;
  m.range_noise_sigma_m = 0.03f;  // the data sheet's "+-3 cm"
  return m;
}

[[noreturn]] void invalid(const std::string& field, const std::string& why) {
  throw std::invalid_argument("lidar." + field + ": " + why);
}

void check_probability(const std::string& field, float p) {
  if (!(p >= 0.0f && p <= 1.0f)) invalid(field, "must be in [0, 1] (got " + std::to_string(p) + ")");
}

void check_elevations(const std::vector<float>& elevation_deg) {
  if (elevation_deg.empty()) invalid("elevation_deg", "needs at least one beam");
  if (elevation_deg.size() > 65535) invalid("elevation_deg", "more beams than a uint16 ring index holds");
  for (std::size_t i = 0; i < elevation_deg.size(); ++i) {
    const float e = elevation_deg[i];
    if (!(e > -90.0f && e < 90.0f)) {
      invalid("elevation_deg",
              "beam " + std::to_string(i) + " must be in (-90, 90) deg (got " + std::to_string(e) + ")");
    }
    if (i > 0 && !(e > elevation_deg[i - 1])) {
      invalid("elevation_deg", "must increase strictly from ring 0 (the lowest beam); beam " +
                                   std::to_string(i) + " does not");
    }
  }
}

}  // namespace

void LidarModel::validate() const {
  if (name.empty()) invalid("name", "must not be empty");
  check_elevations(elevation_deg);
  if (columns < 1) invalid("columns", "must be >= 1 (got " + std::to_string(columns) + ")");
  if (!(rate_hz > 0.0f && std::isfinite(rate_hz))) {
    invalid("rate_hz", "must be a positive number (got " + std::to_string(rate_hz) + ")");
  }
  if (!(min_range_m >= 0.0f && std::isfinite(min_range_m))) {
    invalid("min_range_m", "must be >= 0 (got " + std::to_string(min_range_m) + ")");
  }
  if (!(max_range_m > min_range_m && std::isfinite(max_range_m))) {
    invalid("max_range_m",
            "must be finite and greater than min_range_m (got " + std::to_string(max_range_m) + ")");
  }
  if (!(range_noise_sigma_m >= 0.0f && std::isfinite(range_noise_sigma_m))) {
    invalid("range_noise_sigma_m", "must be >= 0 (got " + std::to_string(range_noise_sigma_m) + ")");
  }
  check_probability("leaf_return_probability", leaf_return_probability);
  check_probability("grass_return_probability", grass_return_probability);
  check_probability("mixed_pixel_probability", mixed_pixel_probability);
  check_probability("dropout_probability", dropout_probability);
  if (!(mixed_pixel_min_jump_m > 0.0f && std::isfinite(mixed_pixel_min_jump_m))) {
    invalid("mixed_pixel_min_jump_m", "must be > 0 (got " + std::to_string(mixed_pixel_min_jump_m) + ")");
  }
  if (!(intensity_noise_sigma >= 0.0f && std::isfinite(intensity_noise_sigma))) {
    invalid("intensity_noise_sigma", "must be >= 0 (got " + std::to_string(intensity_noise_sigma) + ")");
  }
}

double LidarModel::column_azimuth_rad(int column) const {
  return kPi - 2.0 * kPi * static_cast<double>(column) / static_cast<double>(columns);
}

namespace {

// The other common sensors, from their datasheets: beams (core/beam_tables.cpp), columns at 10 Hz,
// range limits and range noise.
LidarModel datasheet(const std::string& name, std::vector<float> elevation, int columns, float min_m,
                     float max_m, float noise_m) {
  LidarModel m;
  m.name = name;
  m.elevation_deg = std::move(elevation);
  m.columns = columns;
  m.rate_hz = 10.0f;
  m.min_range_m = min_m;
  m.max_range_m = max_m;
  m.range_noise_sigma_m = noise_m;
  return m;
}

// Ouster OSn-beams other than OS1-64: 1024 columns (the default lidar_mode 1024x10), OS0 to 50 m,
// OS1 to 120 m, OS2 from 0.8 to 240 m; Ouster rates their precision at 1-5 cm: 2.5 cm as the OS1's.
LidarModel ouster(int line, int beams) {
  const float max_m = line == 0 ? 50.0f : line == 2 ? 240.0f : 120.0f;
  return datasheet("os" + std::to_string(line) + "-" + std::to_string(beams),
                   ouster_uniform_elevation_deg(line, beams), 1024, line == 2 ? 0.8f : 0.3f, max_m, 0.025f);
}

}  // namespace

std::vector<std::string> lidar_preset_names() {
  return {"os1-64",  "os1-64-2048", "hdl-64e", "vlp-16",  "os0-32",  "os0-64",  "os0-128",     "os1-32",
          "os1-128", "os2-32",      "os2-64",  "os2-128", "vlp-32c", "hdl-32e", "pandar-xt32", "pandar-qt64"};
}

LidarModel lidar_preset(const std::string& name) {
  if (name == "os1-64") return os1_64(1024);
  if (name == "os1-64-2048") return os1_64(2048);
  if (name == "hdl-64e") return hdl_64e();
  if (name == "vlp-16") return vlp_16();
  for (const int line : {0, 1, 2})
    for (const int beams : {32, 64, 128})
      if (name == "os" + std::to_string(line) + "-" + std::to_string(beams) && name != "os1-64")
        return ouster(line, beams);
  // VLP-32C: 0.2 deg steps at 10 Hz, 200 m, +-3 cm; HDL-32E: about 2,170 firings a turn at 10 Hz,
  // 100 m, < 2 cm; PandarXT32: 0.18 deg steps at 10 Hz, 0.05-120 m, +-1 cm; PandarQT64: 0.6 deg
  // steps at 10 Hz, 0.1-60 m (20 m at 10 % reflectivity), +-3 cm.
  if (name == "vlp-32c") return datasheet(name, vlp_32c_elevation_deg(), 1800, 0.5f, 200.0f, 0.03f);
  if (name == "hdl-32e") return datasheet(name, hdl_32e_elevation_deg(), 2170, 1.0f, 100.0f, 0.02f);
  if (name == "pandar-xt32") return datasheet(name, pandar_xt32_elevation_deg(), 2000, 0.05f, 120.0f, 0.01f);
  if (name == "pandar-qt64") return datasheet(name, pandar_qt64_elevation_deg(), 600, 0.1f, 60.0f, 0.03f);
  std::string list;
  for (const auto& n : lidar_preset_names()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown LiDAR preset '" + name + "' (presets: " + list + ")");
}

}  // namespace arbor::sim
