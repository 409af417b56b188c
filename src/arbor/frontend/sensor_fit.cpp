#include "arbor/frontend/sensor_fit.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace arbor::frontend {

namespace {

constexpr double kRadToDeg = 57.29577951308232;

double elevation_deg(const Eigen::Vector3f& p) {
  return std::atan2(static_cast<double>(p.z()),
                    std::hypot(static_cast<double>(p.x()), static_cast<double>(p.y()))) *
         kRadToDeg;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// The beams as the peaks of the elevation histogram: local maxima at least min_gap apart that hold
// peak_fraction of the median peak, each refined to the mean elevation of its bins within half a gap.
std::vector<float> beams_from_histogram(const std::vector<double>& elevations, const SensorFitOptions& o) {
  const double lo = -90.0;
  const auto bins = static_cast<std::size_t>(180.0 / o.bin_deg) + 1;
  std::vector<double> h(bins, 0.0);
  for (const double e : elevations) h[static_cast<std::size_t>((e - lo) / o.bin_deg)] += 1.0;
  const auto gap = static_cast<std::ptrdiff_t>(std::max(1.0, o.min_gap_deg / o.bin_deg));
  std::vector<std::size_t> peaks;
  for (std::size_t i = 0; i < bins; ++i) {
    if (h[i] <= 0.0) continue;
    bool top = true;  // the highest bin within a gap either side (ties: the first)
    for (std::ptrdiff_t d = -gap; d <= gap && top; ++d) {
      const std::ptrdiff_t j = static_cast<std::ptrdiff_t>(i) + d;
      if (d == 0 || j < 0 || j >= static_cast<std::ptrdiff_t>(bins)) continue;
      const double hj = h[static_cast<std::size_t>(j)];
      if (hj > h[i] || (hj == h[i] && d < 0)) top = false;
    }
    if (top) peaks.push_back(i);
  }
  std::vector<double> heights;
  for (const std::size_t i : peaks) heights.push_back(h[i]);
  const double floor = o.peak_fraction * median(heights);
  std::vector<float> beams;
  for (const std::size_t i : peaks) {
    if (h[i] < floor) continue;
    double sum = 0.0, weight = 0.0;
    for (std::ptrdiff_t d = -gap / 2; d <= gap / 2; ++d) {
      const std::ptrdiff_t j = static_cast<std::ptrdiff_t>(i) + d;
      if (j < 0 || j >= static_cast<std::ptrdiff_t>(bins)) continue;
      sum += h[static_cast<std::size_t>(j)] * (lo + (static_cast<double>(j) + 0.5) * o.bin_deg);
      weight += h[static_cast<std::size_t>(j)];
    }
    beams.push_back(static_cast<float>(sum / weight));
  }
  return beams;
}

// Index of the beam nearest e, and e's distance to it in units of the local beam spacing.
std::pair<std::size_t, double> nearest_beam(const std::vector<float>& beams, double e) {
  const auto it = std::lower_bound(beams.begin(), beams.end(), static_cast<float>(e));
  std::size_t k = static_cast<std::size_t>(it - beams.begin());
  if (k == beams.size() || (k > 0 && std::abs(e - beams[k - 1]) < std::abs(e - beams[k]))) --k;
  const double below = k > 0 ? beams[k] - beams[k - 1] : beams[k + 1] - beams[k];
  const double above = k + 1 < beams.size() ? beams[k + 1] - beams[k] : below;
  const double spacing = 0.5 * (below + above);
  return {k, std::abs(e - beams[k]) / spacing};
}

}  // namespace

SensorFit fit_sensor(const std::vector<PointCloud>& scans, const SensorFitOptions& o) {
  SensorFit fit;
  std::vector<double> elevations;
  std::map<int, std::vector<double>> by_ring;
  bool all_rings = true, all_times = true, any = false;
  for (const PointCloud& scan : scans) {
    if (scan.empty()) continue;
    any = true;
    all_rings = all_rings && scan.ring.size() == scan.size();
    all_times = all_times && scan.has_time();
  }
  if (!any) throw std::invalid_argument("no scan has points to fit a sensor to");
  fit.has_ring = all_rings;
  fit.has_time = all_times;
  for (const PointCloud& scan : scans) {
    if (scan.empty()) continue;
    ++fit.scans;
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const Eigen::Vector3f& p = scan.points[i];
      if (!p.allFinite() || p.norm() < o.min_range_m) continue;
      const double e = elevation_deg(p);
      elevations.push_back(e);
      if (fit.has_ring) by_ring[scan.ring[i]].push_back(e);
    }
  }
  fit.points = elevations.size();
  std::vector<float> beams;
  if (fit.has_ring) {
    // Ring r is beam r: rings without points (beams that saw only sky, or only the robot) are placed
    // by the spacing of their neighbours.
    const int rings = by_ring.empty() ? 0 : by_ring.rbegin()->first + 1;
    std::vector<double> e(static_cast<std::size_t>(rings), std::nan(""));
    for (auto& [ring, v] : by_ring) e[static_cast<std::size_t>(ring)] = median(v);
    std::vector<int> known;
    for (int r = 0; r < rings; ++r)
      if (std::isfinite(e[static_cast<std::size_t>(r)])) known.push_back(r);
    if (known.size() >= 2) {
      for (int r = 0; r < rings; ++r) {
        if (std::isfinite(e[static_cast<std::size_t>(r)])) continue;
        auto hi = std::upper_bound(known.begin(), known.end(), r);
        if (hi == known.begin()) ++hi;
        if (hi == known.end()) --hi;
        const int a = *(hi - 1), b = *hi;
        const double ea = e[static_cast<std::size_t>(a)], eb = e[static_cast<std::size_t>(b)];
        e[static_cast<std::size_t>(r)] = ea + (eb - ea) * (r - a) / static_cast<double>(b - a);
        ++fit.beams_placed;
      }
    }
    for (const double v : e)
      if (std::isfinite(v)) beams.push_back(static_cast<float>(v));
    std::sort(beams.begin(), beams.end());
  } else {
    beams = beams_from_histogram(elevations, o);
  }
  beams.erase(std::unique(beams.begin(), beams.end()), beams.end());
  if (beams.size() < 2)
    throw std::invalid_argument("fewer than two beams stand out in the scans' elevations");

  SensorConfig& s = fit.sensor;
  s.name = "fitted";
  s.elevation_deg = beams;
  s.use_ring_field = fit.has_ring;
  s.ring_from_scan_order = false;
  s.ground_rows = ground_rows_below_minus_3_deg(beams);

  // Columns: 360 deg over the median azimuth step between neighbouring returns of one beam in one
  // sweep (a dropped return doubles one step, which the median ignores); the fit's quality on the way.
  std::vector<double> offsets, steps_deg;
  offsets.reserve(elevations.size());
  std::size_t within = 0;
  for (const PointCloud& scan : scans) {
    std::vector<std::vector<double>> azimuths(beams.size());
    for (std::size_t i = 0; i < scan.size(); ++i) {
      const Eigen::Vector3f& p = scan.points[i];
      if (!p.allFinite() || p.norm() < o.min_range_m) continue;
      const auto [k, offset] = nearest_beam(beams, elevation_deg(p));
      offsets.push_back(offset);
      within += offset <= 0.3;
      azimuths[k].push_back(std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x())) * kRadToDeg);
    }
    for (std::vector<double>& a : azimuths) {
      std::sort(a.begin(), a.end());
      for (std::size_t j = 1; j < a.size(); ++j)
        if (a[j] - a[j - 1] > 1e-4) steps_deg.push_back(a[j] - a[j - 1]);
    }
  }
  const double step_deg = median(steps_deg);
  // (Clamped to what a range image can be: a cloud of no spinning sensor has no step to speak of.)
  if (step_deg > 0.0) s.columns = static_cast<int>(std::clamp(std::lround(360.0 / step_deg), 8L, 65536L));
  fit.median_offset = median(offsets);
  fit.within_fraction =
      offsets.empty() ? 0.0 : static_cast<double>(within) / static_cast<double>(offsets.size());

  // Rate: the median step between stamps.
  std::vector<double> steps;
  for (std::size_t k = 1; k < scans.size(); ++k) steps.push_back(scans[k].stamp_s - scans[k - 1].stamp_s);
  const double step = median(steps);
  if (std::isfinite(step) && step > 0.0 && step < 2.0) {
    s.rate_hz = static_cast<float>(std::round(10.0 / step) / 10.0);
    fit.rate_from_stamps = true;
  }

  // Mount height: the mode of the heights of the points 2-15 m out and below the sensor, in 2 cm bins.
  std::map<long, std::size_t> heights;
  for (const PointCloud& scan : scans)
    for (const Eigen::Vector3f& p : scan.points) {
      const double r = std::hypot(static_cast<double>(p.x()), static_cast<double>(p.y()));
      if (p.allFinite() && r >= 2.0 && r <= 15.0 && p.z() < -0.1f) ++heights[std::lround(p.z() / 0.02)];
    }
  long mode = 0;
  std::size_t count = 0;
  for (const auto& [bin, n] : heights)
    if (n > count) {
      count = n;
      mode = bin;
    }
  if (count >= 100 && -0.02 * static_cast<double>(mode) <= 10.0) {
    s.mount_height_m = static_cast<float>(-0.02 * static_cast<double>(mode));
    fit.height_from_ground = true;
  }
  s.validate();
  return fit;
}

}  // namespace arbor::frontend
