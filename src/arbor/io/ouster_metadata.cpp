#include "arbor/io/ouster_metadata.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "arbor/io/error.hpp"

namespace arbor::io {

namespace {

using nlohmann::json;

class Reader {
 public:
  Reader(const std::filesystem::path& file, const json& root) : file_(file), root_(root) {}

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw FormatError(file_, key.empty() ? "" : "key " + key, why);
  }

  // The value at a dotted path ("config_params.lidar_mode"), or nullptr.
  const json* find(const std::string& path) const {
    const json* node = &root_;
    std::size_t start = 0;
    while (start <= path.size()) {
      const std::size_t dot = path.find('.', start);
      const std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      if (!node->is_object()) return nullptr;
      const auto it = node->find(part);
      if (it == node->end()) return nullptr;
      node = &*it;
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    return node;
  }
  const json& need(const std::string& path) const {
    const json* v = find(path);
    if (!v) fail(path, "missing");
    return *v;
  }
  std::string text(const std::string& path, bool required) const {
    const json* v = required ? &need(path) : find(path);
    if (!v) return "";
    if (!v->is_string()) fail(path, "must be a string");
    return v->get<std::string>();
  }
  double number(const std::string& path) const {
    const json& v = need(path);
    if (!v.is_number() || !std::isfinite(v.get<double>())) fail(path, "must be a finite number");
    return v.get<double>();
  }
  std::vector<double> numbers(const std::string& path, bool required) const {
    const json* v = required ? &need(path) : find(path);
    if (!v) return {};
    if (!v->is_array()) fail(path, "must be an array of numbers");
    std::vector<double> out;
    for (const json& x : *v) {
      if (!x.is_number() || !std::isfinite(x.get<double>())) fail(path, "must hold finite numbers only");
      out.push_back(x.get<double>());
    }
    return out;
  }
  Eigen::Matrix4d transform(const std::string& path) const {
    const std::vector<double> v = numbers(path, false);
    if (v.empty()) return Eigen::Matrix4d::Identity();
    if (v.size() != 16)
      fail(path, "must be 16 numbers (a 4x4 matrix, row by row), not " + std::to_string(v.size()));
    Eigen::Matrix4d T;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) T(r, c) = v[static_cast<std::size_t>(4 * r + c)];
    return T;
  }

 private:
  const std::filesystem::path& file_;
  const json& root_;
};

double max_range_of(const std::string& product_line) {
  if (product_line.rfind("OS-0", 0) == 0 || product_line.rfind("OS0", 0) == 0) return 50.0;
  if (product_line.rfind("OS-2", 0) == 0 || product_line.rfind("OS2", 0) == 0) return 240.0;
  return 120.0;
}

}  // namespace

OusterMetadata read_ouster_metadata(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FileError(file, "", "cannot open the Ouster metadata file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  json root;
  try {
    root = json::parse(buffer.str());
  } catch (const json::parse_error& e) {
    throw FormatError(file, at_byte(e.byte), "not JSON (" + std::string(e.what()).substr(0, 120) + ")");
  }
  const Reader r(file, root);
  if (!root.is_object()) r.fail("", "not an Ouster metadata file: the top level is not an object");

  OusterMetadata m;
  m.legacy_layout = r.find("beam_altitude_angles") != nullptr;
  if (!m.legacy_layout && !r.find("beam_intrinsics"))
    r.fail("",
           "not an Ouster metadata file: neither beam_altitude_angles (legacy layout) nor beam_intrinsics");
  const std::string beams = m.legacy_layout ? "" : "beam_intrinsics.";
  const std::string info = m.legacy_layout ? "" : "sensor_info.";
  const std::string format = m.legacy_layout ? "data_format." : "lidar_data_format.";
  if (!m.legacy_layout && !r.find("sensor_info"))
    r.fail("sensor_info", "missing (the current layout has it; the Ouster SDK refuses a file without it)");

  m.product_line = r.text(info + "prod_line", true);
  m.serial = r.text(info + "prod_sn", false);
  m.firmware = r.text(info + "build_rev", false);
  m.altitude_deg = r.numbers(beams + "beam_altitude_angles", true);
  m.azimuth_deg = r.numbers(beams + "beam_azimuth_angles", false);
  if (r.find(beams + "lidar_origin_to_beam_origin_mm"))
    m.beam_origin_offset_mm = r.number(beams + "lidar_origin_to_beam_origin_mm");
  const std::string lidar = m.legacy_layout ? "" : "lidar_intrinsics.";
  const std::string imu = m.legacy_layout ? "" : "imu_intrinsics.";
  m.lidar_to_sensor = r.transform(lidar + "lidar_to_sensor_transform");
  m.imu_to_sensor = r.transform(imu + "imu_to_sensor_transform");

  const std::string mode_key = m.legacy_layout ? "lidar_mode" : "config_params.lidar_mode";
  const std::string mode = r.text(mode_key, true);
  const std::size_t x = mode.find('x');
  try {
    if (x == std::string::npos) throw std::invalid_argument("no x");
    std::size_t used = 0;
    m.columns = std::stoi(mode.substr(0, x), &used);
    if (used != x) throw std::invalid_argument("columns");
    m.rate_hz = std::stoi(mode.substr(x + 1), &used);
    if (used != mode.size() - x - 1) throw std::invalid_argument("rate");
  } catch (const std::exception&) {
    r.fail(mode_key, "\"" + mode + "\" is not a lidar mode (columns x rate, e.g. 1024x10)");
  }
  if (m.columns != 512 && m.columns != 1024 && m.columns != 2048 && m.columns != 4096)
    r.fail(mode_key, "\"" + mode + "\": the columns must be 512, 1024, 2048 or 4096");
  if (m.rate_hz != 5 && m.rate_hz != 10 && m.rate_hz != 20)
    r.fail(mode_key, "\"" + mode + "\": the rate must be 5, 10 or 20 Hz");

  const std::string beams_key = beams + "beam_altitude_angles";
  if (m.altitude_deg.size() < 2) r.fail(beams_key, "must list at least 2 beams");
  if (r.find(format + "pixels_per_column")) {
    const double rows = r.number(format + "pixels_per_column");
    if (rows != static_cast<double>(m.altitude_deg.size()))
      r.fail(beams_key, std::to_string(m.altitude_deg.size()) + " beams, but " + format +
                            "pixels_per_column is " + std::to_string(static_cast<long long>(rows)));
  }
  if (!m.azimuth_deg.empty() && m.azimuth_deg.size() != m.altitude_deg.size())
    r.fail(beams + "beam_azimuth_angles", std::to_string(m.azimuth_deg.size()) + " values for " +
                                              std::to_string(m.altitude_deg.size()) + " beams");
  for (const double a : m.altitude_deg)
    if (std::abs(a) >= 90.0) r.fail(beams_key, "an altitude of " + std::to_string(a) + " deg is not one");
  std::vector<double> sorted = m.altitude_deg;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    r.fail(beams_key, "two beams at the same altitude");
  return m;
}

frontend::SensorConfig sensor_from_ouster(const OusterMetadata& m, const std::string& name) {
  frontend::SensorConfig s;
  s.name = name;
  std::vector<double> sorted = m.altitude_deg;
  std::sort(sorted.begin(), sorted.end());
  s.elevation_deg.assign(sorted.begin(), sorted.end());
  s.columns = m.columns;
  s.rate_hz = static_cast<float>(m.rate_hz);
  s.max_range_m = static_cast<float>(max_range_of(m.product_line));
  s.use_ring_field = false;
  s.ring_from_scan_order = false;
  s.ground_rows = frontend::ground_rows_below_minus_3_deg(s.elevation_deg);
  s.validate();
  return s;
}

}  // namespace arbor::io
