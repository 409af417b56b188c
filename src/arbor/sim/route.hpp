#pragma once
// Routes through a scene and the continuous-time motion of the robot on them.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "arbor/core/trajectory.hpp"
#include "arbor/sim/scene.hpp"

namespace arbor::sim {

/// A recorded drive (`arbor simulate --route-file`): the planar position and heading at increasing
/// times, the first at t = 0.
struct TimedPlanarPose {
  double t_s = 0.0;
  Eigen::Vector2d xy{0.0, 0.0};  ///< m
  double yaw_rad = 0.0;          ///< heading of the vehicle's forward axis from +x, counter-clockwise
};

/// The frame a recorded trajectory is written in: z up with x forward (ArborSLAM's, TUM files from
/// most robots), or KITTI's left camera (x right, y down, z forward: the ground is the x-z plane).
enum class PoseFrame { ZUp, Camera };

/// The frame whose vertical axis moves least along the trajectory: KITTI's camera frame when the y
/// coordinate varies less than z, z up otherwise.
PoseFrame detect_pose_frame(const Trajectory& poses);
PoseFrame pose_frame_from_string(const std::string& name);  ///< "z-up" | "camera", else throws
std::string to_string(PoseFrame frame);

/// The planar drive of a recorded trajectory in a z-up frame: positions projected on the ground
/// plane, the heading of the forward axis (x in a z-up frame, z in the camera frame), times from the
/// trajectory's stamps (shifted to start at 0) or, without stamps, at `rate_hz`. Throws
/// std::invalid_argument for fewer than two poses, a non-finite pose or time, times that do not
/// increase, or a rate <= 0 when one is needed.
std::vector<TimedPlanarPose> planar_drive(const Trajectory& poses, PoseFrame frame, double rate_hz);

enum class RouteKind {
  Serpentine,  ///< every alley_stride-th alley in turn, turning at the headlands, back to the start
  Perimeter,   ///< once around the plot along the centre lines of the headlands
  Short,       ///< 60-120 s with at least two revisits >30 s apart, one in the opposite direction
};

struct RouteConfig {
  RouteKind kind = RouteKind::Serpentine;
  float speed_min_mps = 0.5f;  ///< the robot drives at 0.5-1 m/s (slowest in the turns)
  float speed_max_mps = 1.0f;  ///< m/s
  float turn_radius_m = 1.5f;  ///< corners are rounded with arcs of this radius (less where there is no room)
  float lidar_height_m = 1.0f;   ///< LiDAR centre above the ground
  float track_length_m = 1.0f;   ///< footprint used for roll/pitch from the terrain, m
  float track_width_m = 0.8f;    ///< m
  float vibration_deg = 0.15f;   ///< chassis vibration (roll/pitch), 1 sigma
  float vibration_z_m = 0.005f;  ///< vertical chassis vibration, 1 sigma
  /// Serpentine: drive every alley_stride-th alley. The paper's route is 1707.6 m long; the
  /// 132 m x 144 m plot has 43 alleys, and driving (an even number of) them all is about 6.6 km, so
  /// the default 4 drives 10 alleys, centred in the plot, for about 1.73 km (see route_waypoints).
  int alley_stride = 4;
  double max_duration_s = 0.0;  ///< 0: the whole route; else stop there, s
  /// Throws std::invalid_argument("route.<field>: <why>").
  void validate() const;
};

/// The LiDAR's pose as a smooth function of time. Frame: x forward, y left, z up.
///
/// The waypoint polyline is rounded at every corner with a tangent arc (fillet) of the turn radius,
/// and parametrised by arc length s. The forward speed v(s) is a seeded smooth function within
/// [speed_min, speed_max] that slows towards speed_min in and just before the turns; time is
/// t(s) = integral of ds / v. The LiDAR stands lidar_height above the footprint's mean ground
/// height, right above the path; roll and pitch follow the terrain under the track footprint, and
/// a seeded smooth vibration (a few sinusoids of 1.5-6 Hz, not white noise) is added to roll, pitch
/// and height, so that poses are differentiable in time.
class RobotPath {
 public:
  /// `terrain` must outlive the path. Throws std::invalid_argument for an invalid config, fewer
  /// than two distinct or non-finite waypoints, or a waypoint where the route reverses on itself.
  RobotPath(std::vector<Eigen::Vector2d> waypoints, const RouteConfig& config, const Terrain& terrain,
            std::uint64_t seed);
  /// A recorded drive instead of waypoints: position and heading interpolated linearly in time
  /// between the samples (constant velocity within each), at the drive's own speed (the config's
  /// speeds and turn radius are not used); height, roll, pitch and vibration as above. The waypoints
  /// are the samples' positions. Throws std::invalid_argument for fewer than two samples, non-finite
  /// values or times that do not increase.
  RobotPath(std::vector<TimedPlanarPose> drive, const RouteConfig& config, const Terrain& terrain,
            std::uint64_t seed);

  /// T_world_lidar at time t (clamped to [0, duration]).
  Eigen::Isometry3d pose(double t_s) const;
  /// The path point on the ground under the robot at time t (footprint mean height, no vibration).
  Eigen::Vector3d ground_point(double t_s) const;
  /// Forward (planar) speed at time t, m/s.
  double speed(double t_s) const;
  /// Time to drive the route, or max_duration_s when that is shorter, s.
  double duration_s() const;
  /// Planar path length driven in duration_s(), m.
  double length_m() const;
  const std::vector<Eigen::Vector2d>& waypoints() const;
  const RouteConfig& config() const { return config_; }

 private:
  /// A line (turn = 0) or a tangent arc (turn = +1 left, -1 right) of the rounded polyline.
  struct Piece {
    double s0 = 0.0, length = 0.0;
    Eigen::Vector2d start{0.0, 0.0};   ///< line start
    Eigen::Vector2d dir{1.0, 0.0};     ///< line direction
    Eigen::Vector2d centre{0.0, 0.0};  ///< arc centre
    double radius = 0.0;
    double phi0 = 0.0;  ///< arc: angle of the start point seen from the centre
    int turn = 0;
  };
  struct Planar {
    Eigen::Vector2d xy;
    double yaw;
  };
  /// Sinusoids (frequency, phase, amplitude) summed into a smooth random signal.
  using Waves = std::vector<Eigen::Vector3d>;

  void build_pieces();
  void build_time_table();
  Planar planar(double s) const;
  /// The planar state at time t: on the rounded polyline, or interpolated in the recorded drive.
  Planar planar_at(double t_s) const;
  void init_waves();
  double speed_at(double s) const;
  double s_at(double t_s) const;
  /// Footprint mean ground height, roll and pitch at a planar state.
  Eigen::Vector3d attitude(const Planar& p) const;

  std::vector<Eigen::Vector2d> waypoints_;
  RouteConfig config_;
  const Terrain* terrain_;
  std::uint64_t seed_;
  std::vector<Piece> pieces_;
  std::vector<Eigen::Vector2d> arcs_;  ///< [s0, s1] of every arc, increasing
  Waves speed_waves_, roll_waves_, pitch_waves_, z_waves_;
  std::vector<double> table_s_, table_t_;  ///< dense arc-length / time table
  std::vector<TimedPlanarPose> drive_;     ///< a recorded drive (empty for a waypoint route)
  std::vector<double> drive_s_;            ///< its planar path length at every sample, m
  double length_total_m_ = 0.0;
  double duration_s_ = 0.0;
};

/// Waypoints of a route through the layout (x, y in metres), starting and ending at the same place,
/// on alley centre lines and in the headlands (plot_with_headland()):
///  - Serpentine: from the south end of the first driven alley north up it, across the north
///    headland on its centre line, south down the next driven alley, ..., an even number of alleys
///    (every alley_stride-th, centred across the plot), then back west along the outer half of the
///    south headland and north to the start. With the vineyard preset: 1727 m, about 2380 s at
///    0.5-1 m/s (the paper's 1166 s for 1707.6 m is a mean of 1.46 m/s, beyond the 0.5-1 m/s it
///    states; a speed range of 1.2-1.75 m/s reproduces that duration).
///  - Perimeter: round the plot on the centre lines of the four headlands, counter-clockwise.
///  - Short: about 60 m (about 90 s) in the south headland: east along its centre line, a loop
///    that turns back onto it, west past the start, a loop at the west end and east again to the
///    start, heading as at the start. The line is driven eastwards and then westwards (its western
///    half more than 30 m of driving later, so more than 30 s at <= 1 m/s), and the start is passed
///    a third time, heading east, at the end.
/// Throws std::invalid_argument when the layout has no room for the route.
std::vector<Eigen::Vector2d> route_waypoints(const RouteConfig& config, const SceneLayout& layout);
/// The same with the default RouteConfig of `kind`.
std::vector<Eigen::Vector2d> route_waypoints(RouteKind kind, const SceneLayout& layout);

/// Session `session` (1, 2, ...) of a drive over the same ground (`arbor simulate --session`): 1 is
/// the route as given; a closed route (back at its start) then starts in the middle of another
/// segment, a third of the way further on per session, and even sessions drive it the other way
/// round (an open route is only reversed on even sessions). std::invalid_argument for session < 1.
std::vector<Eigen::Vector2d> session_waypoints(std::vector<Eigen::Vector2d> waypoints, int session);

RouteKind route_kind_from_string(const std::string& name);  ///< throws std::invalid_argument
std::string to_string(RouteKind kind);

}  // namespace arbor::sim
