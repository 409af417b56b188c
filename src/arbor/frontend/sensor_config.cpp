#include "arbor/frontend/sensor_config.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "arbor/core/beam_tables.hpp"

namespace arbor::frontend {
namespace {

// Ouster OS1-64 as on the paper's robot (1 m above the ground). Ground rows: the beams below
// -2.5 deg, which meet level ground within about 18 m.
SensorConfig os1_64(int columns) {
  SensorConfig c;
  c.name = columns == 1024 ? "os1-64" : "os1-64-" + std::to_string(columns);
  c.elevation_deg = os1_64_elevation_deg();
  c.columns = columns;
  c.min_range_m = 0.3f;
  c.max_range_m = 120.0f;
  c.mount_height_m = 1.0f;
  c.ground_rows = 28;
  return c;
}

// HDL-64E on KITTI's car (1.73 m), with the simulator's beam table (core/beam_tables.cpp: the
// University of Texas unit's calibration as the ROS velodyne driver ships it). KITTI's own unit
// differs from it by up to half a beam, which is why KITTI scans take their rings from the scan
// order (see SensorConfig). Ground rows: the beams below -2.5 deg (ground within about
// 40 m), close to the 50 that LeGO-LOAM's authors suggest for this sensor.
SensorConfig hdl_64e() {
  SensorConfig c;
  c.name = "hdl-64e";
  c.elevation_deg = hdl_64e_elevation_deg();
  c.columns = 2048;
  c.min_range_m = 0.9f;
  c.max_range_m = 120.0f;
  c.mount_height_m = 1.73f;
  c.ring_from_scan_order = true;
  c.ground_rows = 50;
  return c;
}

// VLP-16: 16 beams 2 deg apart. Ground rows: the 8 beams below the horizon, as LeGO-LOAM's
// groundScanInd = 7 (pairs 0-1 .. 6-7).
SensorConfig vlp_16() {
  SensorConfig c;
  c.name = "vlp-16";
  c.elevation_deg = vlp_16_elevation_deg();
  c.columns = 1800;
  c.min_range_m = 0.5f;
  c.max_range_m = 100.0f;
  c.mount_height_m = 0.6f;
  c.ground_rows = 8;
  return c;
}

// The other common sensors, as the simulator's models of them (sim/lidar_model.cpp: the beams of
// core/beam_tables.cpp, the columns and range limits of their datasheets), 1 m above the ground as
// on the paper's robot, the ground rows the beams at or below -3 deg. Ouster's and Hesai's drivers
// number their rings from the top beam, so those take the row from the elevation; Velodyne's driver
// numbers them from the bottom, as ArborSLAM does.
SensorConfig datasheet_preset(const std::string& name) {
  SensorConfig c;
  c.name = name;
  c.mount_height_m = 1.0f;
  if (name == "vlp-32c") {
    c.elevation_deg = vlp_32c_elevation_deg();
    c.columns = 1800;
    c.min_range_m = 0.5f;
    c.max_range_m = 200.0f;
  } else if (name == "hdl-32e") {
    c.elevation_deg = hdl_32e_elevation_deg();
    c.columns = 2170;
    c.min_range_m = 1.0f;
    c.max_range_m = 100.0f;
  } else if (name == "pandar-xt32") {
    c.elevation_deg = pandar_xt32_elevation_deg();
    c.columns = 2000;
    c.min_range_m = 0.05f;
    c.max_range_m = 120.0f;
    c.use_ring_field = false;
  } else if (name == "pandar-qt64") {
    c.elevation_deg = pandar_qt64_elevation_deg();
    c.columns = 600;
    c.min_range_m = 0.1f;
    c.max_range_m = 60.0f;
    c.use_ring_field = false;
  } else {  // osL-N
    const int line = name[2] - '0';
    c.elevation_deg = ouster_uniform_elevation_deg(line, std::stoi(name.substr(4)));
    c.columns = 1024;
    c.min_range_m = line == 2 ? 0.8f : 0.3f;
    c.max_range_m = line == 0 ? 50.0f : line == 2 ? 240.0f : 120.0f;
    c.use_ring_field = false;
  }
  c.ground_rows = ground_rows_below_minus_3_deg(c.elevation_deg);
  return c;
}

[[noreturn]] void invalid(const std::string& field, const std::string& why) {
  throw std::invalid_argument(field + ": " + why);
}

std::string str(double v) {
  std::string s = std::to_string(v);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

void check_elevations(const std::vector<float>& elevation_deg) {
  if (elevation_deg.size() < 2) invalid("elevation_deg", "needs at least two beams");
  if (elevation_deg.size() > 65535) invalid("elevation_deg", "more beams than a uint16 ring holds");
  for (std::size_t i = 0; i < elevation_deg.size(); ++i) {
    const float e = elevation_deg[i];
    if (!(e > -90.0f && e < 90.0f)) {
      invalid("elevation_deg",
              "beam " + std::to_string(i) + " must be in (-90, 90) deg (got " + str(e) + ")");
    }
    if (i > 0 && !(e > elevation_deg[i - 1])) {
      invalid("elevation_deg", "must increase strictly from ring 0 (the lowest beam); beam " +
                                   std::to_string(i) + " does not");
    }
  }
}

void check_finite_in(const std::string& field, float v, float lo, float hi) {
  if (!(std::isfinite(v) && v >= lo && v <= hi)) {
    invalid(field, "must be in [" + str(lo) + ", " + str(hi) + "] (got " + str(v) + ")");
  }
}

}  // namespace

void SensorConfig::validate() const {
  if (name.empty()) invalid("name", "must not be empty");
  check_elevations(elevation_deg);
  if (columns < 8 || columns > 1 << 16) {
    invalid("columns", "must be in [8, 65536] (got " + std::to_string(columns) + ")");
  }
  if (!(rate_hz > 0.0f && std::isfinite(rate_hz)))
    invalid("rate_hz", "must be > 0 (got " + str(rate_hz) + ")");
  if (!(min_range_m >= 0.0f && std::isfinite(min_range_m))) {
    invalid("min_range_m", "must be >= 0 (got " + str(min_range_m) + ")");
  }
  if (!(max_range_m > min_range_m && std::isfinite(max_range_m))) {
    invalid("max_range_m", "must be finite and greater than min_range_m (got " + str(max_range_m) + ")");
  }
  check_finite_in("mount_height_m", mount_height_m, 0.0f, 100.0f);
  check_finite_in("mount_pitch_deg", mount_pitch_deg, -45.0f, 45.0f);
  check_finite_in("mount_roll_deg", mount_roll_deg, -45.0f, 45.0f);
  if (ground_rows < 0 || ground_rows > rows()) {
    invalid("ground_rows", "must be in [0, " + std::to_string(rows()) + "] (the number of beams; got " +
                               std::to_string(ground_rows) + ")");
  }
}

std::vector<std::string> sensor_preset_names() {
  return {"os1-64",  "os1-64-2048", "hdl-64e", "vlp-16",  "os0-32",  "os0-64",  "os0-128",     "os1-32",
          "os1-128", "os2-32",      "os2-64",  "os2-128", "vlp-32c", "hdl-32e", "pandar-xt32", "pandar-qt64"};
}

SensorConfig sensor_preset(const std::string& name) {
  if (name == "os1-64") return os1_64(1024);
  if (name == "os1-64-2048") return os1_64(2048);
  if (name == "hdl-64e") return hdl_64e();
  if (name == "vlp-16") return vlp_16();
  if (name.rfind("os", 0) == 0 || name == "vlp-32c" || name == "hdl-32e" || name == "pandar-xt32" ||
      name == "pandar-qt64") {
    for (const std::string& n : sensor_preset_names())
      if (n == name) return datasheet_preset(name);
  }
  std::string list;
  for (const auto& n : sensor_preset_names()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown sensor preset '" + name + "' (presets: " + list + ")");
}

int ground_rows_below_minus_3_deg(const std::vector<float>& elevation_deg) {
  const auto n =
      std::count_if(elevation_deg.begin(), elevation_deg.end(), [](float e) { return e <= -3.0f; });
  return std::max(1, static_cast<int>(n));
}

}  // namespace arbor::frontend
