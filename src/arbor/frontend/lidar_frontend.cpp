#include "arbor/frontend/lidar_frontend.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "arbor/core/se3.hpp"
#include "arbor/frontend/deskew.hpp"

namespace arbor::frontend {

namespace {

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double lap_ms() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - start_).count();
    start_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

std::size_t count_odometry_features(const FeatureSet& f) { return f.sharp.size() + f.flat.size(); }

// The constant-velocity motion over dt_s given the last increment over last_dt_s.
Eigen::Isometry3d scaled_motion(const Eigen::Isometry3d& increment, double last_dt_s, double dt_s) {
  if (!(last_dt_s > 0.0) || !(dt_s > 0.0) || std::abs(dt_s - last_dt_s) < 1e-6) return increment;
  return se3_exp(se3_log(increment) * (dt_s / last_dt_s));
}

// The heading and the motion in the sensor's horizontal plane; roll, pitch and height changes are
// dropped (they are chassis vibration, not a velocity that persists over the next sweep).
Eigen::Isometry3d planar_part(const Eigen::Isometry3d& T) {
  Vector6d x = params_from_pose(T);
  x[kRoll] = 0.0;
  x[kPitch] = 0.0;
  x[kTz] = 0.0;
  return pose_from_params(x);
}

}  // namespace

const char* to_string(FrontendKind kind) { return kind == FrontendKind::Dense ? "dense" : "lego"; }

FrontendKind frontend_kind_from_string(const std::string& name) {
  if (name == "lego") return FrontendKind::Lego;
  if (name == "dense") return FrontendKind::Dense;
  throw std::invalid_argument("frontend: \"" + name + "\" is not a front end (lego or dense)");
}

void LidarFrontendConfig::validate() const {
  sensor.validate();
  dense.validate();
  projection.validate();
  ground.validate();
  segmentation.validate();
  features.validate();
  odometry.validate();
  mapping.validate();
  recovery.validate();
  if (deskew_velocity_window < 1)
    throw std::invalid_argument("frontend.deskew_velocity_window: must be >= 1");
  if (!(std::isfinite(redeskew_gap_periods) && redeskew_gap_periods >= 0.0))
    throw std::invalid_argument("frontend.redeskew_gap_periods: must be finite and >= 0");
  if (min_odometry_features < 0) throw std::invalid_argument("frontend.min_odometry_features: must be >= 0");
  if (!(max_prediction_gap_s > 0.0))
    throw std::invalid_argument("frontend.max_prediction_gap_s: must be > 0");
  scan_check.validate();
}

LidarFrontend::LidarFrontend(const LidarFrontendConfig& config)
    : config_(config),
      projector_(std::make_unique<RangeProjector>(config.sensor, config.projection)),
      segmenter_(config.segmentation),
      extractor_(config.features),
      odometry_(config.odometry),
      mapping_(config.mapping),
      recovery_(config.recovery) {
  config_.validate();
  if (config_.kind == FrontendKind::Dense)
    dense_ = std::make_unique<DenseOdometry>(config_.dense, config_.sensor.min_range_m,
                                             config_.sensor.max_range_m);
}

LidarFrontend::~LidarFrontend() = default;
LidarFrontend::LidarFrontend(LidarFrontend&&) noexcept = default;
LidarFrontend& LidarFrontend::operator=(LidarFrontend&&) noexcept = default;

const PointCloud& LidarFrontend::deskewed(const PointCloud& scan, const Eigen::Isometry3d* given) {
  const bool azimuth_times = dense_ && config_.dense.azimuth_times && !scan.has_time();
  last_deskewed_ = config_.deskew && (scan.has_time() || azimuth_times) && scans_ > 0;
  if (!last_deskewed_) return scan;
  // Constant velocity over the sweep: the motion of one scan period at the last increment's rate.
  Eigen::Isometry3d sweep = given != nullptr ? *given : sweep_motion();
  if (config_.deskew_planar_only) sweep = planar_part(sweep);
  const double period = config_.sensor.scan_period_s();
  deskewed_ = deskew(azimuth_times ? with_azimuth_times(scan, period) : scan, sweep, period);
  if (azimuth_times) deskewed_.time_s.clear();  // the times were ours, not the recording's
  return deskewed_;
}

void LidarFrontend::extract(const PointCloud& scan, FrontendResult& out, const Eigen::Isometry3d* sweep) {
  Stopwatch sw;
  const PointCloud* input = &deskewed(scan, sweep);
  out.timings.deskew_ms = sw.lap_ms();
  projector_->project(*input, projection_);
  out.timings.projection_ms = sw.lap_ms();
  ground_ = extract_ground(projection_.image, config_.sensor, config_.ground);
  out.timings.ground_ms = sw.lap_ms();
  // The segmented scan takes the image by swap, not copy; the projection reuses the buffer it
  // gets back on the next scan.
  std::swap(projection_.image, segmentation_.scan.image);
  segmenter_.label(segmentation_.scan.image, ground_, config_.sensor.ground_rows, segmentation_);
  out.timings.segmentation_ms = sw.lap_ms();
  extractor_.extract(segmentation_.scan, curr_features_);
  curr_features_.stamp_s = scan.stamp_s;
  out.timings.features_ms = sw.lap_ms();
}

Eigen::Isometry3d LidarFrontend::odometry_increment(const FeatureSet& curr, double dt_s, FrontendResult& out,
                                                    bool& predicted) {
  const Eigen::Isometry3d guess = scaled_motion(last_increment_, last_dt_s_, dt_s);
  predicted = true;
  const auto need = static_cast<std::size_t>(config_.min_odometry_features);
  if (count_odometry_features(curr) < need || count_odometry_features(prev_features_) < need) {
    out.warnings.push_back("odometry: too few features (" + std::to_string(count_odometry_features(curr)) +
                           " sharp + flat), constant-velocity prediction");
    return guess;
  }
  const OdometryResult odo = odometry_.register_scans(prev_features_, curr, guess);
  if (odo.degenerate) out.warnings.push_back("odometry: degenerate step, weak directions kept at the guess");
  if (!odo.T_prev_curr.matrix().allFinite()) {
    out.warnings.push_back("odometry: non-finite result, constant-velocity prediction");
    return guess;
  }
  predicted = false;
  return odo.T_prev_curr;
}

Eigen::Isometry3d LidarFrontend::sweep_motion() const {
  const double period = config_.sensor.scan_period_s();
  if (history_.size() < 2) return Eigen::Isometry3d::Identity();
  // Sparse scans: the last interval alone (the window would reach seconds back).
  const auto& from = sparse(history_.back().first - history_[history_.size() - 2].first)
                         ? history_[history_.size() - 2]
                         : history_.front();
  const double span_s = history_.back().first - from.first;
  if (!(span_s > 0.0)) return Eigen::Isometry3d::Identity();
  const Vector6d xi = se3_log(from.second.inverse() * history_.back().second) / span_s;
  return se3_exp(xi * period);
}

bool LidarFrontend::sparse(double dt_s) const {
  return config_.redeskew_gap_periods > 0.0 &&
         dt_s > config_.redeskew_gap_periods * config_.sensor.scan_period_s();
}

DenseResult LidarFrontend::redeskewed(const PointCloud& scan, const DenseResult& first, double dt_s) {
  // The sweep's yaw rate is searched about the interval's mean (a sensor turned by hand changes its
  // rate within the interval; the mean alone left 2-4 deg on a look-around at 88 deg/s), the best
  // scoring kept; then one refinement at the rate of the interval to that result, the same offset.
  // A continuous-time registration (CT-ICP) would estimate the rate with the pose; this is that
  // estimate by a search over one parameter. On the 2 Hz walks (90 s / 62 s), frames beyond 0.2 m or
  // 2 deg: 4 / 6 with the mean rate refined twice, 0 / 1 with these five rates, 4 / 0 with nine
  // (0.25 rad/s apart to 1 rad/s) at twice the time.
  constexpr double kRateOffsets[] = {0.0, 0.35, -0.35, 0.7, -0.7};  // rad/s
  const double period = config_.sensor.scan_period_s();
  auto sweep_at = [&](const Eigen::Isometry3d& T, double offset) {
    Vector6d xi = se3_log(last_pose_.inverse() * T) / dt_s;
    xi(5) += offset;
    return se3_exp(xi * period);
  };
  DenseResult best = first;
  double best_offset = 0.0, best_score = -1.0;
  for (const double offset : kRateOffsets) {
    const Eigen::Isometry3d sweep = sweep_at(first.T_world_lidar, offset);
    DenseResult c = dense_->register_scan(deskewed(scan, &sweep), first.T_world_lidar, nullptr);
    if (c.registered && c.score > best_score) {
      best_score = c.score;
      best_offset = offset;
      best = std::move(c);
    }
  }
  const Eigen::Isometry3d sweep = sweep_at(best.T_world_lidar, best_offset);
  DenseResult again = dense_->register_scan(deskewed(scan, &sweep), best.T_world_lidar, nullptr);
  if (!again.registered) {  // the committed scan must be the one registered last
    const Eigen::Isometry3d chosen = sweep_at(first.T_world_lidar, best_offset);
    again = dense_->register_scan(deskewed(scan, &chosen), first.T_world_lidar, nullptr);
  }
  if (!again.registered) again = first;
  again.retried = first.retried;
  again.recovered = first.recovered;
  if (again.warning.empty()) again.warning = first.warning;
  return again;
}

Eigen::Isometry3d LidarFrontend::interval_sweep(const Eigen::Isometry3d& T_world_lidar, double dt_s) const {
  if (!(dt_s > 0.0)) return Eigen::Isometry3d::Identity();
  const Vector6d xi = se3_log(last_pose_.inverse() * T_world_lidar) / dt_s;
  return se3_exp(xi * config_.sensor.scan_period_s());
}

double LidarFrontend::prediction_dt(double stamp_s, FrontendResult& out) {
  const double dt_s = stamp_s - last_stamp_s_;
  if (dt_s <= config_.max_prediction_gap_s) return dt_s;
  out.warnings.push_back("stamp gap of " + std::to_string(dt_s) + " s (> max_prediction_gap_s " +
                         std::to_string(config_.max_prediction_gap_s) + "): predicted as one scan's motion");
  // The deskew velocity over a window across the gap would be near zero: start it afresh.
  const std::pair<double, Eigen::Isometry3d> last = history_.back();
  history_.clear();
  history_.push_back(last);
  return last_dt_s_ > 0.0 ? last_dt_s_ : config_.sensor.scan_period_s();
}

FrontendResult LidarFrontend::process(const PointCloud& scan) {
  if (!std::isfinite(scan.stamp_s)) throw std::invalid_argument("LidarFrontend: non-finite scan stamp");
  if (scans_ > 0 && scan.stamp_s < last_stamp_s_)
    throw std::invalid_argument("LidarFrontend: scan stamp goes back in time");
  if (dense_) return process_dense(scan);
  FrontendResult out;
  out.stamp_s = scan.stamp_s;
  extract(scan, out);
  const FeatureSet& features = curr_features_;
  out.edge_features = features.less_sharp.size();
  out.surf_features = features.less_flat.size();

  Stopwatch sw;
  const double dt_s = scans_ == 0 ? 0.0 : prediction_dt(scan.stamp_s, out);
  Eigen::Isometry3d increment = Eigen::Isometry3d::Identity();
  bool odometry_predicted = false;
  if (scans_ > 0) increment = odometry_increment(features, dt_s, out, odometry_predicted);
  out.timings.odometry_ms = sw.lap_ms();

  // Transform fusion: the last mapped pose composed with the odometry since then.
  const Eigen::Isometry3d predicted = scans_ == 0 ? Eigen::Isometry3d::Identity() : last_pose_ * increment;
  RetryContext retry{&recovery_, last_pose_, dt_s};
  MappingResult mapped = mapping_.register_scan(features, predicted, scans_ > 0 ? &retry : nullptr);
  if (scans_ > 0 && mapped.registered && last_deskewed_ && sparse(dt_s)) {
    // Deskewed again with this interval's motion, and refined from the result.
    const Eigen::Isometry3d sweep = interval_sweep(mapped.T_world_lidar, dt_s);
    FrontendResult scratch;
    extract(scan, scratch, &sweep);
    MappingResult again = mapping_.register_scan(curr_features_, mapped.T_world_lidar, nullptr);
    if (again.registered) {
      again.retried = mapped.retried;
      again.recovered = mapped.recovered;
      if (again.warning.empty()) again.warning = mapped.warning;
      mapped = again;
    }
  }
  mapping_.commit(mapped, scans_ > 0 ? &recovery_ : nullptr);
  out.timings.mapping_ms = sw.lap_ms();
  if (!mapped.warning.empty()) out.warnings.push_back(mapped.warning);

  out.T_world_lidar = mapped.T_world_lidar;
  out.mapped = mapped.registered && scans_ > 0;
  out.predicted_only = odometry_predicted && !mapped.registered;
  out.is_keyframe = mapped.is_keyframe;
  out.mapping_iterations = mapped.iterations;
  out.mapping_correspondences = mapped.correspondences;
  out.degenerate = mapped.degenerate;
  out.retried = mapped.retried;
  out.recovered = mapped.recovered;
  advance(out.T_world_lidar, scan.stamp_s, dt_s, out);
  std::swap(prev_features_, curr_features_);
  return out;
}

void LidarFrontend::advance(const Eigen::Isometry3d& T_world_lidar, double stamp_s, double dt_s,
                            FrontendResult& out) {
  // The increment actually travelled (mapping's correction included) drives the next prediction.
  out.T_prev_curr = scans_ == 0 ? Eigen::Isometry3d::Identity() : last_pose_.inverse() * T_world_lidar;
  if (scans_ > 0) {
    last_increment_ = out.T_prev_curr;
    last_dt_s_ = dt_s;
  }
  last_pose_ = T_world_lidar;
  history_.emplace_back(stamp_s, T_world_lidar);
  while (history_.size() > static_cast<std::size_t>(config_.deskew_velocity_window) + 1) history_.pop_front();
  last_stamp_s_ = stamp_s;
  ++scans_;
}

FrontendResult LidarFrontend::process_dense(const PointCloud& scan) {
  FrontendResult out;
  out.stamp_s = scan.stamp_s;
  Stopwatch sw;
  const PointCloud& input = deskewed(scan);
  out.timings.deskew_ms = sw.lap_ms();
  const double dt_s = scans_ == 0 ? 0.0 : prediction_dt(scan.stamp_s, out);
  const Eigen::Isometry3d predicted = scans_ == 0
                                          ? Eigen::Isometry3d::Identity()
                                          : last_pose_ * scaled_motion(last_increment_, last_dt_s_, dt_s);
  RetryContext retry{&recovery_, last_pose_, dt_s};
  DenseResult d = dense_->register_scan(input, predicted, scans_ > 0 ? &retry : nullptr);
  if (scans_ > 0 && d.registered && last_deskewed_ && sparse(dt_s)) d = redeskewed(scan, d, dt_s);
  dense_->commit(d, predicted, scans_ > 0 ? &recovery_ : nullptr);
  out.timings.mapping_ms = sw.lap_ms();
  if (!d.warning.empty()) out.warnings.push_back(d.warning);
  out.T_world_lidar = d.T_world_lidar;
  out.mapped = d.registered && scans_ > 0;
  out.predicted_only = !d.registered && scans_ > 0;
  out.degenerate = d.degenerate;
  out.retried = d.retried;
  out.recovered = d.recovered;
  out.mapping_iterations = d.iterations;
  out.mapping_correspondences = d.correspondences;
  out.surf_features = static_cast<std::size_t>(d.source_points);
  // Keyframes by the mapping stage's rule: moved or turned enough since the last one.
  out.is_keyframe =
      scans_ == 0 || config_.mapping.is_keyframe_step(last_keyframe_.inverse() * d.T_world_lidar);
  if (out.is_keyframe) last_keyframe_ = d.T_world_lidar;
  advance(out.T_world_lidar, scan.stamp_s, dt_s, out);
  return out;
}

}  // namespace arbor::frontend
