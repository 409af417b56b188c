#pragma once
// Whether a scan can be given to the front end at all: not empty, enough points, finite, and taken
// by the sensor the front end is configured for. A scan that fails is skipped by the caller (the
// front end would throw on it, or register garbage), and the reason is counted.
#include <cstddef>
#include <string>

#include "arbor/core/point_cloud.hpp"
#include "arbor/frontend/sensor_config.hpp"

namespace arbor::frontend {

enum class ScanProblem { None, Empty, TooFewPoints, NonFinite, WrongSensor };

/// "empty", "too_few_points", "non_finite", "wrong_sensor" ("" for None): summary.json's keys.
const char* to_string(ScanProblem problem);

struct ScanCheckConfig {
  int min_points = 100;  ///< fewer (finite) points than this: TooFewPoints (>= 0)
  /// The median distance of a point's elevation from its beam's (the ring's, or the nearest beam's
  /// without a ring channel), in beam spacings, above which the scan is from another sensor. A scan
  /// of the configured sensor sits at ~0; a VLP-16 scan read as OS1-64 sits at 0.5 (between beams)
  /// or, with rings, many spacings off.
  double max_beam_offset = 0.3;
  /// Fraction of points above or below the beam table (by more than one spacing) above which the
  /// scan is from another sensor (an OS1-64 scan read as a VLP-16).
  double max_outside_fraction = 0.1;
  /// Of the beams between the lowest and highest one the points fall nearest to, the fraction that
  /// has points, below which the scan is from a sparser sensor (a VLP-16 read as an OS1-64: ~0.4).
  double min_beams_hit = 0.6;
  /// Compare the points with the sensor's beam table (the three tests above). The dense front end,
  /// which needs no beam table, turns it off (it is not a key of the front-end YAML).
  bool beams = true;
  void validate() const;  ///< std::invalid_argument naming the field
};

struct ScanCheck {
  ScanProblem problem = ScanProblem::None;
  std::string message;                ///< why, for a warning (empty for None)
  std::size_t non_finite_points = 0;  ///< points with a NaN/Inf coordinate (dropped by drop_non_finite)
};

/// Checks `scan` against `sensor`. Non-finite points alone do not fail it (they are no-returns
/// that drop_non_finite removes); a non-finite stamp does (NonFinite).
ScanCheck check_scan(const PointCloud& scan, const SensorConfig& sensor, const ScanCheckConfig& config);

/// `scan` without its points that have a NaN/Inf coordinate (all channels kept aligned), unorganised.
PointCloud drop_non_finite(const PointCloud& scan);

}  // namespace arbor::frontend
