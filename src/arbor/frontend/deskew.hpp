#pragma once
// Motion compensation of a sweep: a spinning LiDAR fires each column from where it is at that
// moment, so a moving sensor's scan is skewed. With each point's time and the sensor's motion over
// the sweep, every point is moved into the sensor frame at the scan stamp (the start of the sweep).
#include <Eigen/Geometry>
#include <functional>

#include "arbor/core/point_cloud.hpp"

namespace arbor::frontend {

/// The pose of the sensor at time t (seconds after the stamp) in the sensor frame at the stamp.
using MotionAt = std::function<Eigen::Isometry3d(double t_s)>;

/// Constant velocity over the sweep: the sensor moves by T_start_end (its pose at stamp + period
/// in the frame at the stamp; with a constant-velocity guess, the last scan pair's T_prev_curr)
/// at a constant twist xi = log(T_start_end) / period, so a point of time t is mapped by
/// exp(t xi). Exact to well under a micrometre: exp is evaluated at 512 knots over the cloud's time
/// span and continued to first order from the nearest one, T(t_k + d) = T(t_k) (I + d xi^), whose
/// error d^2 |xi|^2 r / 2 is below 1e-6 m for d < 0.1 ms, rates below 1 rad/s and r < 100 m.
/// A cloud without times is returned unchanged. Throws std::invalid_argument for a non-positive
/// period, a non-finite time or inconsistent channels.
PointCloud deskew(PointCloud cloud, const Eigen::Isometry3d& T_start_end, double scan_period_s);

/// Each point's time in a sweep of a spinning sensor that starts behind it (azimuth pi) and turns
/// clockwise seen from above (azimuth decreasing), as Ouster and Velodyne sensors do: t = period *
/// (pi - azimuth) / (2 pi), in [0, period). For clouds recorded without times (KITTI-style .bin
/// files of a raw sensor); a cloud that has times keeps them. Throws std::invalid_argument for a
/// non-positive period.
PointCloud with_azimuth_times(PointCloud cloud, double scan_period_s);

/// Any motion: T_start_at(t) for each point; evaluated once per run of equal times (a column of a
/// spinning sensor fires at one time), so give it clouds in firing order. Same errors as above.
PointCloud deskew(PointCloud cloud, const MotionAt& T_start_at);

}  // namespace arbor::frontend
