#include "arbor/frontend/ground.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace arbor::frontend {
namespace {

constexpr float kDegPerRad = 57.29577951308232f;

void check(const std::string& field, float v, float lo, float hi) {
  if (!(std::isfinite(v) && v >= lo && v <= hi)) {
    throw std::invalid_argument("ground." + field + ": must be in [" + std::to_string(lo) + ", " +
                                std::to_string(hi) + "] (got " + std::to_string(v) + ")");
  }
}

/// The step a -> b from a point to the one above it in its column: its rise along `up`, its
/// horizontal run, and whether it leads away from the sensor, as steps along the ground do.
struct Step {
  float rise;
  float run;
  bool outwards;
};

Step step_between(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& up) {
  const Eigen::Vector3f d = b - a;
  const float rise = d.dot(up);
  const Eigen::Vector3f run = d - rise * up;
  const Eigen::Vector3f out = a - a.dot(up) * up;  // horizontal direction from the sensor to a
  return Step{rise, run.norm(), run.dot(out) > 0.0f};
}

float angle_deg(const Step& s) { return std::atan2(s.rise, s.run) * kDegPerRad; }

struct HeightGate {
  Eigen::Vector3f up;
  float mount_height_m;
  float offset_m;
  float grade;
  bool pass(const Eigen::Vector3f& p) const {
    const float above_foot = p.dot(up) + mount_height_m;
    const float horizontal = (p - p.dot(up) * up).norm();
    return std::abs(above_foot) <= offset_m + grade * horizontal;
  }
};

}  // namespace

void GroundConfig::validate() const {
  check("max_angle_deg", max_angle_deg, 0.0f, 89.0f);
  check("max_slope_deg", max_slope_deg, max_angle_deg, 89.0f);
  check("max_turn_deg", max_turn_deg, 0.0f, 90.0f);
  check("min_bend_step_m", min_bend_step_m, 0.0f, 100.0f);
  check("max_height_offset_m", max_height_offset_m, 0.0f, 1000.0f);
  check("max_grade", max_grade, 0.0f, 100.0f);
}

Eigen::Vector3f mount_up_vector(const SensorConfig& sensor) {
  // The sensor sits at R = Ry(pitch) Rx(roll) on a level robot (a positive pitch turns its x axis
  // below the horizon, a positive roll lifts its y axis), so up in its frame is R^T e_z.
  const float pitch = sensor.mount_pitch_deg / kDegPerRad;
  const float roll = sensor.mount_roll_deg / kDegPerRad;
  return Eigen::Vector3f(-std::sin(pitch), std::cos(pitch) * std::sin(roll),
                         std::cos(pitch) * std::cos(roll));
}

namespace {

/// The tests of extract_ground with the angles as tangents, so that the common case needs no atan2.
struct ColumnLabeller {
  const RangeImage& image;
  const GroundConfig& config;
  Eigen::Vector3f up;
  HeightGate gate;
  float tan_flat, tan_slope, min_step_sq;

  void label(int c, int last_pair_row, std::vector<std::uint8_t>& ground) const {
    bool below_is_ground = false;  // the pair (r - 1, r) passed
    bool below_steep = false;      // the pair (r - 1, r) rises steeper than any ground or turns back
    Step below{0.0f, 1.0f, true};  // the last pair that passed
    for (int r = 0; r <= last_pair_row; ++r) {
      const std::size_t lo = image.index(r, c), hi = image.index(r + 1, c);
      if (!(image.range_m[lo] > 0.0f && image.range_m[hi] > 0.0f)) {
        below_is_ground = false;
        below_steep = false;
        continue;
      }
      const Eigen::Vector3f& a = image.point[lo];
      const Eigen::Vector3f& b = image.point[hi];
      const Step step = step_between(a, b, up);
      const float rise = std::abs(step.rise);
      const bool flat = rise <= tan_flat * step.run;
      const bool steep = rise > tan_slope * step.run;
      const bool bending = !flat && !steep && below_is_ground && (b - a).squaredNorm() >= min_step_sq &&
                           std::abs(angle_deg(step) - angle_deg(below)) <= config.max_turn_deg;
      // A step back towards the sensor is an overhang or a mixed pixel between an object and what
      // is behind it, never ground.
      const bool pass = step.outwards && (flat || bending) && gate.pass(a) && gate.pass(b);
      // A trunk or a box seen against the ground far behind it makes a flat step from its face to
      // that ground: the lower point of a pair is not ground when it tops a steep step.
      if (pass && !below_steep) ground[lo] = 1;
      if (pass) ground[hi] = 1;
      below_is_ground = pass;
      below_steep = !step.outwards || steep;
      if (pass) below = step;
    }
  }
};

}  // namespace

std::vector<std::uint8_t> extract_ground(const RangeImage& image, int ground_rows, const GroundConfig& config,
                                         const Eigen::Vector3f& up, float mount_height_m) {
  config.validate();
  if (!(up.allFinite() && up.norm() > 0.5f)) {
    throw std::invalid_argument("extract_ground: up must be a unit vector");
  }
  if (image.range_m.size() != image.point.size() ||
      image.range_m.size() != static_cast<std::size_t>(image.rows) * static_cast<std::size_t>(image.cols)) {
    throw std::invalid_argument("extract_ground: the image's channels do not hold rows x cols pixels");
  }
  const Eigen::Vector3f u = up.normalized();
  const ColumnLabeller labeller{image,
                                config,
                                u,
                                HeightGate{u, mount_height_m, config.max_height_offset_m, config.max_grade},
                                std::tan(config.max_angle_deg / kDegPerRad),
                                std::tan(config.max_slope_deg / kDegPerRad),
                                config.min_bend_step_m * config.min_bend_step_m};
  std::vector<std::uint8_t> ground(image.range_m.size(), 0);
  const int last_pair_row = std::min(ground_rows, image.rows) - 2;
  // Columns are independent and each writes only its own pixels: the same labels on any thread count.
  tbb::parallel_for(tbb::blocked_range<int>(0, image.cols, 128), [&](const tbb::blocked_range<int>& cols) {
    for (int c = cols.begin(); c != cols.end(); ++c) labeller.label(c, last_pair_row, ground);
  });
  return ground;
}

std::vector<std::uint8_t> extract_ground(const RangeImage& image, const SensorConfig& sensor,
                                         const GroundConfig& config) {
  return extract_ground(image, sensor.ground_rows, config, mount_up_vector(sensor), sensor.mount_height_m);
}

}  // namespace arbor::frontend
