#include "arbor/frontend/scan_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace arbor::frontend {

namespace {

constexpr std::size_t kSamples = 2000;  // points looked at for the sensor test (evenly spaced)
constexpr double kRadToDeg = 180.0 / M_PI;

double elevation_deg(const Eigen::Vector3f& p) {
  return kRadToDeg * std::atan2(static_cast<double>(p.z()), std::hypot(static_cast<double>(p.x()), p.y()));
}

// Distance in beam spacings from the elevation of `p` to its beam: the ring's when given, else
// the nearest one's. `outside` is set when the elevation is beyond the table by more than a spacing;
// `beam` to the nearest beam.
double beam_offset(const std::vector<float>& table, double spacing, double elevation, int ring, bool& outside,
                   std::size_t& beam) {
  outside = elevation < table.front() - spacing || elevation > table.back() + spacing;
  const auto it = std::lower_bound(table.begin(), table.end(), static_cast<float>(elevation));
  double best = std::numeric_limits<double>::infinity();
  beam = 0;
  if (it != table.end()) {
    best = std::abs(*it - elevation);
    beam = static_cast<std::size_t>(it - table.begin());
  }
  if (it != table.begin() && std::abs(*(it - 1) - elevation) < best) {
    best = std::abs(*(it - 1) - elevation);
    beam = static_cast<std::size_t>(it - table.begin()) - 1;
  }
  if (ring >= 0) return std::abs(elevation - table[static_cast<std::size_t>(ring)]) / spacing;
  return best / spacing;
}

// Of the beams between the lowest and the highest one hit, the fraction hit at all: ~1 for a scan of
// the configured sensor, low for a sparser sensor's (a VLP-16 read as an OS1-64 hits one in three).
double occupied_fraction(const std::vector<bool>& hit) {
  const auto first = std::find(hit.begin(), hit.end(), true);
  const auto last = std::find(hit.rbegin(), hit.rend(), true).base();
  if (first >= last) return 1.0;
  return static_cast<double>(std::count(first, last, true)) / static_cast<double>(last - first);
}

// Empty message: the scan looks like one from `sensor`.
std::string sensor_mismatch(const PointCloud& scan, const SensorConfig& sensor,
                            const ScanCheckConfig& config) {
  const std::vector<float>& table = sensor.elevation_deg;
  if (table.size() < 2) return {};
  const auto rows = static_cast<std::size_t>(sensor.rows());
  const bool use_ring = sensor.use_ring_field && scan.has_ring();
  const std::size_t step = std::max<std::size_t>(1, scan.size() / kSamples);
  const double spacing = (table.back() - table.front()) / static_cast<double>(table.size() - 1);
  std::vector<double> offsets;
  std::vector<bool> hit(rows, false);
  std::size_t outside = 0;
  for (std::size_t i = 0; i < scan.size(); i += step) {
    const Eigen::Vector3f& p = scan.points[i];
    if (!p.allFinite() || p.head<2>().squaredNorm() < 1e-6f) continue;
    if (use_ring && scan.ring[i] >= rows)
      return "ring " + std::to_string(scan.ring[i]) + " but sensor " + sensor.name + " has " +
             std::to_string(rows) + " beams";
    bool out = false;
    std::size_t beam = 0;
    offsets.push_back(beam_offset(table, spacing, elevation_deg(p), use_ring ? scan.ring[i] : -1, out, beam));
    outside += out;
    hit[beam] = true;
  }
  if (offsets.empty()) return {};
  const auto mid = offsets.begin() + static_cast<std::ptrdiff_t>(offsets.size() / 2);
  std::nth_element(offsets.begin(), mid, offsets.end());
  const double outside_fraction = static_cast<double>(outside) / static_cast<double>(offsets.size());
  if (outside_fraction > config.max_outside_fraction)
    return std::to_string(static_cast<int>(100.0 * outside_fraction)) + " % of the points are beyond " +
           sensor.name + "'s beams";
  // Too few samples to expect every beam in the span hit: no verdict from the occupancy.
  const double occupied = offsets.size() >= 8 * rows ? occupied_fraction(hit) : 1.0;
  if (occupied < config.min_beams_hit)
    return "only " + std::to_string(static_cast<int>(100.0 * occupied)) + " % of " + sensor.name +
           "'s beams in the scan's elevation span have points";
  if (*mid > config.max_beam_offset)
    return "points lie " + std::to_string(*mid).substr(0, 4) + " beam spacings (median) off " + sensor.name +
           "'s beams";
  return {};
}

}  // namespace

const char* to_string(ScanProblem problem) {
  switch (problem) {
    case ScanProblem::None:
      return "";
    case ScanProblem::Empty:
      return "empty";
    case ScanProblem::TooFewPoints:
      return "too_few_points";
    case ScanProblem::NonFinite:
      return "non_finite";
    case ScanProblem::WrongSensor:
      return "wrong_sensor";
  }
  return "";
}

void ScanCheckConfig::validate() const {
  if (min_points < 0) throw std::invalid_argument("scan_check.min_points: must be >= 0");
  if (!(max_beam_offset > 0.0)) throw std::invalid_argument("scan_check.max_beam_offset: must be > 0");
  if (!(max_outside_fraction >= 0.0 && max_outside_fraction <= 1.0))
    throw std::invalid_argument("scan_check.max_outside_fraction: must be in [0, 1]");
  if (!(min_beams_hit >= 0.0 && min_beams_hit <= 1.0))
    throw std::invalid_argument("scan_check.min_beams_hit: must be in [0, 1]");
}

ScanCheck check_scan(const PointCloud& scan, const SensorConfig& sensor, const ScanCheckConfig& config) {
  ScanCheck c;
  if (!std::isfinite(scan.stamp_s)) {
    c.problem = ScanProblem::NonFinite;
    c.message = "non-finite stamp";
    return c;
  }
  if (!scan.channels_consistent()) {
    c.problem = ScanProblem::NonFinite;
    c.message = "channels differ in length from the points";
    return c;
  }
  for (const Eigen::Vector3f& p : scan.points) c.non_finite_points += !p.allFinite();
  const std::size_t finite = scan.size() - c.non_finite_points;
  if (finite == 0) {
    c.problem = ScanProblem::Empty;
    c.message = "no points";
  } else if (finite < static_cast<std::size_t>(config.min_points)) {
    c.problem = ScanProblem::TooFewPoints;
    c.message = std::to_string(finite) + " points (< " + std::to_string(config.min_points) + ")";
  } else if (std::string why = config.beams ? sensor_mismatch(scan, sensor, config) : std::string();
             !why.empty()) {
    c.problem = ScanProblem::WrongSensor;
    c.message = "not a " + sensor.name + " scan: " + why +
                " (`arbor sensor fit RECORDING --out sensor.yaml` fits a sensor to the recording; "
                "`--frontend dense` needs none)";
  }
  return c;
}

PointCloud drop_non_finite(const PointCloud& scan) {
  PointCloud out;
  out.stamp_s = scan.stamp_s;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    if (scan.points[i].allFinite()) out.push_back_from(scan, i);
  }
  out.width = static_cast<std::uint32_t>(out.points.size());
  out.height = 1;
  return out;
}

}  // namespace arbor::frontend
