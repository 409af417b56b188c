#include "arbor/sim/route.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "arbor/sim/rng.hpp"

namespace arbor::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTableStep_m = 0.05;    ///< arc-length step of the time table
constexpr double kSlowdown_m = 2.0;      ///< the robot slows down over this distance before a turn
constexpr double kTurnSpeedShare = 0.3;  ///< share of the speed range left in the tightest turns

// Stream tags of the path's random draws.
enum : std::uint64_t { kSpeedStream = 1, kRollStream, kPitchStream, kZStream };

[[noreturn]] void invalid(const std::string& field, const std::string& why, double value) {
  throw std::invalid_argument("route." + field + ": " + why + " (got " + std::to_string(value) + ")");
}

void require_positive(const std::string& field, double value) {
  if (!(value > 0.0 && std::isfinite(value))) invalid(field, "must be a positive number", value);
}

void require_non_negative(const std::string& field, double value) {
  if (!(value >= 0.0 && std::isfinite(value))) invalid(field, "must be >= 0", value);
}

// `count` sinusoids with random frequencies in [f_lo, f_hi] and phases, scaled so that their sum
// has standard deviation `sigma` (each contributes a^2 / 2 to the variance).
std::vector<Eigen::Vector3d> random_waves(std::uint64_t key, int count, double f_lo, double f_hi,
                                          double sigma) {
  CounterRng rng(key);
  std::vector<Eigen::Vector3d> waves;
  const double amplitude = sigma * std::sqrt(2.0 / count);
  for (int k = 0; k < count; ++k) {
    const double f = f_lo + rng.uniform() * (f_hi - f_lo);
    const double phase = 2.0 * kPi * rng.uniform();
    waves.emplace_back(f, phase, amplitude);
  }
  return waves;
}

double wave_sum(const std::vector<Eigen::Vector3d>& waves, double x) {
  double sum = 0.0;
  for (const auto& w : waves) sum += w.z() * std::sin(2.0 * kPi * w.x() * x + w.y());
  return sum;
}

double smoothstep(double x) {
  const double c = std::clamp(x, 0.0, 1.0);
  return c * c * (3.0 - 2.0 * c);
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

void RouteConfig::validate() const {
  require_positive("speed_min_mps", speed_min_mps);
  if (!(speed_max_mps >= speed_min_mps && std::isfinite(speed_max_mps))) {
    invalid("speed_max_mps", "must be finite and >= speed_min_mps", speed_max_mps);
  }
  require_non_negative("turn_radius_m", turn_radius_m);
  require_positive("lidar_height_m", lidar_height_m);
  require_positive("track_length_m", track_length_m);
  require_positive("track_width_m", track_width_m);
  require_non_negative("vibration_deg", vibration_deg);
  if (vibration_deg > 10.0f) invalid("vibration_deg", "must be <= 10 deg", vibration_deg);
  require_non_negative("vibration_z_m", vibration_z_m);
  if (alley_stride < 1) invalid("alley_stride", "must be >= 1", alley_stride);
  require_non_negative("max_duration_s", max_duration_s);
}

RouteKind route_kind_from_string(const std::string& name) {
  if (name == "serpentine") return RouteKind::Serpentine;
  if (name == "perimeter") return RouteKind::Perimeter;
  if (name == "short") return RouteKind::Short;
  throw std::invalid_argument("unknown route '" + name + "' (routes: serpentine, perimeter, short)");
}

std::string to_string(RouteKind kind) {
  switch (kind) {
    case RouteKind::Serpentine:
      return "serpentine";
    case RouteKind::Perimeter:
      return "perimeter";
    case RouteKind::Short:
      return "short";
  }
  return "serpentine";
}

RobotPath::RobotPath(std::vector<Eigen::Vector2d> waypoints, const RouteConfig& config,
                     const Terrain& terrain, std::uint64_t seed)
    : waypoints_(std::move(waypoints)), config_(config), terrain_(&terrain), seed_(seed) {
  config_.validate();
  for (std::size_t i = 0; i < waypoints_.size(); ++i) {
    if (!waypoints_[i].allFinite()) {
      throw std::invalid_argument("route waypoint " + std::to_string(i) + ": not a finite position");
    }
  }
  build_pieces();
  init_waves();
  build_time_table();
}

RobotPath::RobotPath(std::vector<TimedPlanarPose> drive, const RouteConfig& config, const Terrain& terrain,
                     std::uint64_t seed)
    : config_(config), terrain_(&terrain), seed_(seed), drive_(std::move(drive)) {
  config_.validate();
  if (drive_.size() < 2) throw std::invalid_argument("recorded drive: at least two poses expected");
  drive_s_.assign(drive_.size(), 0.0);
  for (std::size_t i = 0; i < drive_.size(); ++i) {
    const TimedPlanarPose& p = drive_[i];
    if (!std::isfinite(p.t_s) || !p.xy.allFinite() || !std::isfinite(p.yaw_rad))
      throw std::invalid_argument("recorded drive: pose " + std::to_string(i) + " is not finite");
    if (i > 0 && !(p.t_s > drive_[i - 1].t_s))
      throw std::invalid_argument("recorded drive: pose " + std::to_string(i) + "'s time does not increase");
    if (i > 0) drive_s_[i] = drive_s_[i - 1] + (p.xy - drive_[i - 1].xy).norm();
    waypoints_.push_back(p.xy);
  }
  init_waves();
  length_total_m_ = drive_s_.back();
  duration_s_ = drive_.back().t_s - drive_.front().t_s;
  if (config_.max_duration_s > 0.0) duration_s_ = std::min(duration_s_, config_.max_duration_s);
}

void RobotPath::init_waves() {
  const double deg = kPi / 180.0;
  speed_waves_ = random_waves(hash_key(seed_, kSpeedStream), 3, 1.0 / 60.0, 1.0 / 15.0, 1.0);
  roll_waves_ = random_waves(hash_key(seed_, kRollStream), 4, 1.5, 6.0, config_.vibration_deg * deg);
  pitch_waves_ = random_waves(hash_key(seed_, kPitchStream), 4, 1.5, 6.0, config_.vibration_deg * deg);
  z_waves_ = random_waves(hash_key(seed_, kZStream), 4, 1.5, 6.0, config_.vibration_z_m);
}

// Rounds every corner with a tangent arc. The tangent length r tan(|turn| / 2) is limited to half
// of each neighbouring segment (all of the first and the last, which have no arc at their outer
// end), and the radius shrinks to fit.
void RobotPath::build_pieces() {
  std::vector<Eigen::Vector2d> p;
  for (const auto& w : waypoints_) {
    if (p.empty() || (w - p.back()).norm() > 1e-6) p.push_back(w);
  }
  if (p.size() < 2) throw std::invalid_argument("route: needs at least two distinct waypoints");
  const std::size_t n = p.size();
  std::vector<double> seg(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) seg[i] = (p[i + 1] - p[i]).norm();
  auto room = [&](std::size_t segment) {
    return segment == 0 || segment == n - 2 ? seg[segment] : 0.5 * seg[segment];
  };

  Eigen::Vector2d cursor = p[0];
  double s = 0.0;
  auto add_line = [&](const Eigen::Vector2d& to) {
    const double len = (to - cursor).norm();
    if (len > 1e-9) {
      Piece line;
      line.s0 = s;
      line.length = len;
      line.start = cursor;
      line.dir = (to - cursor) / len;
      pieces_.push_back(line);
      s += len;
    }
    cursor = to;
  };
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Eigen::Vector2d d_in = (p[i] - p[i - 1]) / seg[i - 1];
    const Eigen::Vector2d d_out = (p[i + 1] - p[i]) / seg[i];
    const double turn = std::atan2(cross2(d_in, d_out), d_in.dot(d_out));
    if (std::abs(turn) > kPi - 1e-3) {
      throw std::invalid_argument("route waypoint " + std::to_string(i) + ": the route reverses on itself");
    }
    const double half_tan = std::tan(0.5 * std::abs(turn));
    const double tangent = std::min({config_.turn_radius_m * half_tan, room(i - 1), room(i)});
    if (half_tan < 1e-9 || tangent < 1e-9) {
      add_line(p[i]);
      continue;
    }
    add_line(p[i] - d_in * tangent);
    Piece arc;
    arc.turn = turn > 0.0 ? 1 : -1;
    arc.radius = tangent / half_tan;
    arc.s0 = s;
    arc.length = arc.radius * std::abs(turn);
    const Eigen::Vector2d left(-d_in.y(), d_in.x());
    arc.centre = cursor + left * (arc.turn * arc.radius);
    const Eigen::Vector2d from_centre = cursor - arc.centre;
    arc.phi0 = std::atan2(from_centre.y(), from_centre.x());
    pieces_.push_back(arc);
    arcs_.emplace_back(arc.s0, arc.s0 + arc.length);
    s += arc.length;
    cursor = p[i] + d_out * tangent;
  }
  add_line(p[n - 1]);
  length_total_m_ = s;
}

void RobotPath::build_time_table() {
  const auto steps = static_cast<std::size_t>(std::ceil(length_total_m_ / kTableStep_m));
  table_s_.resize(steps + 1);
  table_t_.resize(steps + 1);
  double t = 0.0;
  double inv_v_prev = 1.0 / speed_at(0.0);
  table_s_[0] = 0.0;
  table_t_[0] = 0.0;
  for (std::size_t i = 1; i <= steps; ++i) {
    const double s = std::min(length_total_m_, static_cast<double>(i) * kTableStep_m);
    const double inv_v = 1.0 / speed_at(s);
    t += 0.5 * (s - table_s_[i - 1]) * (inv_v_prev + inv_v);  // trapezoid rule for integral ds / v
    table_s_[i] = s;
    table_t_[i] = t;
    inv_v_prev = inv_v;
  }
  duration_s_ = t;
  if (config_.max_duration_s > 0.0) duration_s_ = std::min(duration_s_, config_.max_duration_s);
}

RobotPath::Planar RobotPath::planar(double s) const {
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), s,
                             [](double value, const Piece& piece) { return value < piece.s0; });
  const Piece& piece = it == pieces_.begin() ? pieces_.front() : *std::prev(it);
  const double u = std::clamp(s - piece.s0, 0.0, piece.length);
  if (piece.turn == 0) return {piece.start + piece.dir * u, std::atan2(piece.dir.y(), piece.dir.x())};
  const double phi = piece.phi0 + piece.turn * u / piece.radius;
  const Eigen::Vector2d xy = piece.centre + piece.radius * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  return {xy, phi + piece.turn * 0.5 * kPi};
}

// Smooth random speed in [min, max], pulled towards min inside the arcs and kSlowdown_m around them.
double RobotPath::speed_at(double s) const {
  double gap = kSlowdown_m;
  auto it = std::lower_bound(arcs_.begin(), arcs_.end(), s,
                             [](const Eigen::Vector2d& arc, double value) { return arc.y() < value; });
  if (it != arcs_.end()) gap = std::min(gap, std::max(0.0, it->x() - s));
  if (it != arcs_.begin()) gap = std::min(gap, std::max(0.0, s - std::prev(it)->y()));
  const double amplitude = std::abs(speed_waves_[0].z()) * static_cast<double>(speed_waves_.size());
  const double w = 0.5 + 0.5 * wave_sum(speed_waves_, s) / amplitude;  // in [0, 1]
  const double share = kTurnSpeedShare + (1.0 - kTurnSpeedShare) * smoothstep(gap / kSlowdown_m);
  const double range = static_cast<double>(config_.speed_max_mps) - config_.speed_min_mps;
  return config_.speed_min_mps + range * std::clamp(w, 0.0, 1.0) * share;
}

double RobotPath::s_at(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  auto it = std::upper_bound(table_t_.begin(), table_t_.end(), t);
  if (it == table_t_.end()) return table_s_.back();
  const auto i = static_cast<std::size_t>(std::distance(table_t_.begin(), it));  // table_t_[i] > t, i >= 1
  const double f = (t - table_t_[i - 1]) / (table_t_[i] - table_t_[i - 1]);
  return table_s_[i - 1] + f * (table_s_[i] - table_s_[i - 1]);
}

// The footprint's mean ground height, roll (left side up) and pitch (nose down), from the mean
// ground height along each edge of the track footprint.
Eigen::Vector3d RobotPath::attitude(const Planar& p) const {
  const Eigen::Vector2d fwd(std::cos(p.yaw), std::sin(p.yaw));
  const Eigen::Vector2d left(-fwd.y(), fwd.x());
  const double half_l = 0.5 * config_.track_length_m;
  const double half_w = 0.5 * config_.track_width_m;
  auto h = [&](const Eigen::Vector2d& q) {
    return static_cast<double>(terrain_->height(static_cast<float>(q.x()), static_cast<float>(q.y())));
  };
  auto edge = [&](const Eigen::Vector2d& mid, const Eigen::Vector2d& along, double half) {
    return (h(mid - along * half) + h(mid) + h(mid + along * half)) / 3.0;
  };
  const double front = edge(p.xy + fwd * half_l, left, half_w);
  const double back = edge(p.xy - fwd * half_l, left, half_w);
  const double lside = edge(p.xy + left * half_w, fwd, half_l);
  const double rside = edge(p.xy - left * half_w, fwd, half_l);
  const double roll = std::atan2(lside - rside, config_.track_width_m);
  const double pitch = -std::atan2(front - back, config_.track_length_m);
  return {0.25 * (front + back + lside + rside), roll, pitch};
}

namespace {

// The recorded samples around time t: index i with t in [t_i, t_i+1], and the share f of the way.
std::pair<std::size_t, double> drive_segment(const std::vector<TimedPlanarPose>& drive, double t) {
  const double t0 = drive.front().t_s;
  auto it = std::upper_bound(drive.begin(), drive.end(), t0 + t,
                             [](double value, const TimedPlanarPose& p) { return value < p.t_s; });
  std::size_t i = it == drive.begin() ? 0 : static_cast<std::size_t>(std::distance(drive.begin(), it)) - 1;
  i = std::min(i, drive.size() - 2);
  const double f = (t0 + t - drive[i].t_s) / (drive[i + 1].t_s - drive[i].t_s);
  return {i, std::clamp(f, 0.0, 1.0)};
}

}  // namespace

RobotPath::Planar RobotPath::planar_at(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  if (drive_.empty()) return planar(s_at(t));
  const auto [i, f] = drive_segment(drive_, t);
  const TimedPlanarPose& a = drive_[i];
  const TimedPlanarPose& b = drive_[i + 1];
  const double turn = std::remainder(b.yaw_rad - a.yaw_rad, 2.0 * kPi);
  return {a.xy + f * (b.xy - a.xy), a.yaw_rad + f * turn};
}

Eigen::Isometry3d RobotPath::pose(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  const Planar p = planar_at(t);
  const Eigen::Vector3d a = attitude(p);
  const double roll = a.y() + wave_sum(roll_waves_, t);
  const double pitch = a.z() + wave_sum(pitch_waves_, t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      (Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) *
       Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  T.translation() << p.xy.x(), p.xy.y(), a.x() + config_.lidar_height_m + wave_sum(z_waves_, t);
  return T;
}

Eigen::Vector3d RobotPath::ground_point(double t_s) const {
  const Planar p = planar_at(t_s);
  return {p.xy.x(), p.xy.y(), attitude(p).x()};
}

double RobotPath::speed(double t_s) const {
  if (drive_.empty()) return speed_at(s_at(t_s));
  const auto [i, f] = drive_segment(drive_, std::clamp(t_s, 0.0, duration_s_));
  (void)f;
  return (drive_s_[i + 1] - drive_s_[i]) / (drive_[i + 1].t_s - drive_[i].t_s);
}

double RobotPath::duration_s() const { return duration_s_; }

double RobotPath::length_m() const {
  if (drive_.empty()) return s_at(duration_s_);
  const auto [i, f] = drive_segment(drive_, duration_s_);
  return drive_s_[i] + f * (drive_s_[i + 1] - drive_s_[i]);
}

const std::vector<Eigen::Vector2d>& RobotPath::waypoints() const { return waypoints_; }

PoseFrame detect_pose_frame(const Trajectory& poses) {
  double y_lo = 0.0, y_hi = 0.0, z_lo = 0.0, z_hi = 0.0;
  for (std::size_t i = 0; i < poses.poses.size(); ++i) {
    const Eigen::Vector3d t = poses.poses[i].translation();
    y_lo = i == 0 ? t.y() : std::min(y_lo, t.y());
    y_hi = i == 0 ? t.y() : std::max(y_hi, t.y());
    z_lo = i == 0 ? t.z() : std::min(z_lo, t.z());
    z_hi = i == 0 ? t.z() : std::max(z_hi, t.z());
  }
  return y_hi - y_lo < z_hi - z_lo ? PoseFrame::Camera : PoseFrame::ZUp;
}

PoseFrame pose_frame_from_string(const std::string& name) {
  if (name == "z-up") return PoseFrame::ZUp;
  if (name == "camera") return PoseFrame::Camera;
  throw std::invalid_argument("unknown pose frame '" + name + "' (frames: z-up, camera)");
}

std::string to_string(PoseFrame frame) { return frame == PoseFrame::Camera ? "camera" : "z-up"; }

std::vector<TimedPlanarPose> planar_drive(const Trajectory& poses, PoseFrame frame, double rate_hz) {
  const std::size_t n = poses.poses.size();
  if (n < 2) throw std::invalid_argument("a route file needs at least two poses");
  const bool stamped = poses.stamps_s.size() == n;
  if (!stamped && !(rate_hz > 0.0 && std::isfinite(rate_hz)))
    throw std::invalid_argument("the route file has no times: a rate > 0 is needed");
  std::vector<TimedPlanarPose> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Isometry3d& T = poses.poses[i];
    if (!T.matrix().allFinite())
      throw std::invalid_argument("route pose " + std::to_string(i) + " is not finite");
    // Camera frame (x right, y down, z forward) to z up: x = z_cam, y = -x_cam, z = -y_cam.
    const Eigen::Vector3d p = T.translation();
    const Eigen::Vector3d fwd = frame == PoseFrame::Camera ? T.linear().col(2) : T.linear().col(0);
    out[i].xy = frame == PoseFrame::Camera ? Eigen::Vector2d(p.z(), -p.x()) : p.head<2>();
    out[i].yaw_rad =
        frame == PoseFrame::Camera ? std::atan2(-fwd.x(), fwd.z()) : std::atan2(fwd.y(), fwd.x());
    out[i].t_s = stamped ? poses.stamps_s[i] - poses.stamps_s[0] : static_cast<double>(i) / rate_hz;
    if (!std::isfinite(out[i].t_s))
      throw std::invalid_argument("route pose " + std::to_string(i) + "'s time is not finite");
    if (i > 0 && !(out[i].t_s > out[i - 1].t_s))
      throw std::invalid_argument("route pose " + std::to_string(i) + "'s time does not increase");
  }
  return out;
}

}  // namespace arbor::sim
