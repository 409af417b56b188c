#pragma once
// A spinning LiDAR's sensor description estimated from its own scans, for a team whose sensor has no
// preset: the beam elevations (from the `ring` channel when the clouds have one, else from the peaks
// of a histogram of the points' elevations), the columns (the most points one beam returns in one
// sweep), the rate (the scans' stamps), the mount height (the ground's height under the sensor: the
// mode of the near points' heights below it), and how well the scans fit the result.
#include <string>
#include <vector>

#include "arbor/core/point_cloud.hpp"
#include "arbor/frontend/sensor_config.hpp"

namespace arbor::frontend {

struct SensorFitOptions {
  double min_range_m = 1.0;     ///< nearer points are left out (the robot; beam origins off the centre)
  double bin_deg = 0.02;        ///< elevation histogram bin
  double min_gap_deg = 0.2;     ///< two beams are at least this far apart in elevation
  double peak_fraction = 0.05;  ///< a histogram peak counts when it holds this fraction of the median peak
};

struct SensorFit {
  SensorConfig sensor;    ///< name "fitted", the rest as estimated (SensorConfig's defaults otherwise)
  bool has_ring = false;  ///< the clouds carry a ring channel (elevations per ring)
  bool has_time = false;  ///< the clouds carry per-point times
  bool rate_from_stamps = false;      ///< false: the stamps did not give a rate, 10 Hz assumed
  bool height_from_ground = false;    ///< false: no ground found under the sensor, the default height kept
  std::size_t scans = 0, points = 0;  ///< used
  int beams_placed = 0;               ///< rings with no point, placed between (or beyond) their neighbours
  double median_offset = 0.0;    ///< median distance of a point's elevation to its beam, in beam spacings
  double within_fraction = 0.0;  ///< points within 0.3 beam spacings of a beam
};

/// Fits the sensor to `scans` (sensor frame, in order; stamp_s set). Throws std::invalid_argument
/// when no scan has points or fewer than two beams stand out.
SensorFit fit_sensor(const std::vector<PointCloud>& scans, const SensorFitOptions& options = {});

}  // namespace arbor::frontend
