#include "arbor/sim/route.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "arbor/sim/scene.hpp"

#include "test_constants.hpp"
#include "test_support.hpp"

namespace arbor::sim {
namespace {

using test::invalid_argument_of;

using ::arbor::test::kPi;

Terrain make_terrain(float amplitude_m, const Eigen::AlignedBox2f& extent) {
  TerrainConfig config;
  config.amplitude_m = amplitude_m;
  config.waves = amplitude_m > 0.0f ? 6 : 0;
  return Terrain(config, 7, extent, {});
}

// A small vineyard: 10 rows 3 m apart, 40 m long, 8 m headlands.
SceneLayout small_layout() {
  SceneLayout layout;
  layout.plot = Eigen::AlignedBox2f(Eigen::Vector2f(0.0f, 0.0f), Eigen::Vector2f(30.0f, 40.0f));
  for (int i = 0; i < 10; ++i) layout.row_x_m.push_back(1.5f + 3.0f * static_cast<float>(i));
  layout.row_y0_m = 0.0f;
  layout.row_y1_m = 40.0f;
  layout.headland_m = 8.0f;
  return layout;
}

// The paper's plot as the vineyard preset lays it out.
const SceneLayout& vineyard_layout() {
  static const SceneLayout layout = generate_vineyard(scene_preset("vineyard")).layout;
  return layout;
}

const Terrain& vineyard_terrain() {
  static const Terrain terrain = make_terrain(
      0.3f, Eigen::AlignedBox2f(Eigen::Vector2f(-40.0f, -40.0f), Eigen::Vector2f(180.0f, 190.0f)));
  return terrain;
}

double heading_of(const Eigen::Isometry3d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

double angle_between(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * kPi)); }

TEST(RouteConfig, ValidateNamesTheBadField) {
  struct Case {
    std::function<void(RouteConfig&)> spoil;
    const char* field;
  };
  const Case cases[] = {
      {[](RouteConfig& c) { c.speed_min_mps = 0.0f; }, "route.speed_min_mps"},
      {[](RouteConfig& c) { c.speed_max_mps = 0.4f; }, "route.speed_max_mps"},
      {[](RouteConfig& c) { c.turn_radius_m = -1.0f; }, "route.turn_radius_m"},
      {[](RouteConfig& c) { c.lidar_height_m = NAN; }, "route.lidar_height_m"},
      {[](RouteConfig& c) { c.track_length_m = 0.0f; }, "route.track_length_m"},
      {[](RouteConfig& c) { c.track_width_m = -0.8f; }, "route.track_width_m"},
      {[](RouteConfig& c) { c.vibration_deg = 20.0f; }, "route.vibration_deg"},
      {[](RouteConfig& c) { c.vibration_z_m = -0.1f; }, "route.vibration_z_m"},
      {[](RouteConfig& c) { c.alley_stride = 0; }, "route.alley_stride"},
      {[](RouteConfig& c) { c.max_duration_s = -1.0; }, "route.max_duration_s"},
  };
  for (const Case& c : cases) {
    RouteConfig config;
    c.spoil(config);
    EXPECT_CONTAINS(invalid_argument_of([&] { config.validate(); }), c.field);
  }
  EXPECT_NO_THROW(RouteConfig{}.validate());
}

TEST(RouteKind, NamesRoundTrip) {
  for (RouteKind kind : {RouteKind::Serpentine, RouteKind::Perimeter, RouteKind::Short}) {
    EXPECT_EQ(route_kind_from_string(to_string(kind)), kind);
  }
  EXPECT_CONTAINS(invalid_argument_of([] { route_kind_from_string("zigzag"); }), "zigzag");
}

TEST(RouteWaypoints, EveryRouteEndsWhereItBegins) {
  for (RouteKind kind : {RouteKind::Serpentine, RouteKind::Perimeter, RouteKind::Short}) {
    const auto w = route_waypoints(kind, small_layout());
    ASSERT_GE(w.size(), 3u) << to_string(kind);
    EXPECT_LT((w.front() - w.back()).norm(), 1e-9) << to_string(kind);
  }
}

TEST(RouteWaypoints, SerpentineDrivesEveryStrideThAlleyInAlternateDirections) {
  const SceneLayout layout = small_layout();  // 9 alleys at x = 3, 6, ..., 27
  RouteConfig config;
  config.alley_stride = 2;  // 0, 2, 4, 6, 8 -> an even count: 4 alleys, centred: 1, 3, 5, 7
  const auto w = route_waypoints(config, layout);
  std::vector<double> xs;
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    if (std::abs(w[i].x() - w[i + 1].x()) < 1e-9 && std::abs(w[i].y() - w[i + 1].y()) > 40.0) {
      xs.push_back(w[i].x());
      const bool north = xs.size() % 2 == 1;
      EXPECT_EQ(w[i + 1].y() > w[i].y(), north) << "alley " << xs.size();
    }
  }
  EXPECT_EQ(xs, (std::vector<double>{6.0, 12.0, 18.0, 24.0}));
  EXPECT_THROW(route_waypoints(RouteKind::Serpentine, SceneLayout{}), std::invalid_argument);
}

TEST(RobotPath, RejectsBadWaypoints) {
  const Terrain terrain =
      make_terrain(0.0f, Eigen::AlignedBox2f(Eigen::Vector2f(-50, -50), Eigen::Vector2f(50, 50)));
  const RouteConfig config;
  EXPECT_THROW(RobotPath({{0, 0}}, config, terrain, 1), std::invalid_argument);
  EXPECT_THROW(RobotPath({{0, 0}, {0, 0}}, config, terrain, 1), std::invalid_argument);
  EXPECT_THROW(RobotPath({{0, 0}, {NAN, 1}}, config, terrain, 1), std::invalid_argument);
  EXPECT_CONTAINS(invalid_argument_of([&] {
                    RobotPath({{0, 0}, {10, 0}, {0, 0}}, config, terrain, 1);
                  }),
                  "reverses");
  RouteConfig bad;
  bad.speed_min_mps = -1.0f;
  EXPECT_CONTAINS(invalid_argument_of([&] {
                    RobotPath({{0, 0}, {10, 0}}, bad, terrain, 1);
                  }),
                  "route.speed_min_mps");
}

// Poses sampled every dt over a path.
std::vector<Eigen::Isometry3d> sample_poses(const RobotPath& path, double dt) {
  std::vector<Eigen::Isometry3d> poses;
  for (double t = 0.0; t <= path.duration_s(); t += dt) poses.push_back(path.pose(t));
  return poses;
}

TEST(RobotPath, SpeedStaysInRangeAndMatchesThePoses) {
  const auto waypoints = route_waypoints(RouteKind::Perimeter, small_layout());
  const Terrain terrain =
      make_terrain(0.3f, Eigen::AlignedBox2f(Eigen::Vector2f(-20, -20), Eigen::Vector2f(60, 70)));
  const RobotPath path(waypoints, RouteConfig{}, terrain, 3);
  const double dt = 0.05;
  const auto poses = sample_poses(path, dt);
  ASSERT_GT(poses.size(), 1000u);
  double v_min = 1e9, v_max = 0.0;
  for (std::size_t i = 1; i < poses.size(); ++i) {
    const double t = dt * static_cast<double>(i);
    const double v = (poses[i].translation() - poses[i - 1].translation()).head<2>().norm() / dt;
    v_min = std::min(v_min, v);
    v_max = std::max(v_max, v);
    EXPECT_NEAR(v, path.speed(t - 0.5 * dt), 0.01) << t;
    // Continuity: the LiDAR never jumps or spins between samples (vibration adds up to about
    // 0.5 m/s vertically and 0.5 rad/s, the turns 0.7 rad/s).
    EXPECT_LT((poses[i].translation() - poses[i - 1].translation()).norm(), 1.6 * dt);
    EXPECT_LT(Eigen::AngleAxisd(poses[i].linear() * poses[i - 1].linear().transpose()).angle(), 0.1);
  }
  EXPECT_GE(v_min, 0.5 - 1e-3);
  EXPECT_LE(v_max, 1.0 + 1e-3);
  EXPECT_LT(v_min, 0.65);  // slows in the turns
  EXPECT_GT(v_max, 0.85);
  // length = integral of v dt
  double integral = 0.0;
  for (double t = 0.0; t < path.duration_s(); t += 0.01) integral += path.speed(t + 0.005) * 0.01;
  EXPECT_NEAR(integral, path.length_m(), 0.002 * path.length_m());
}

TEST(RobotPath, RoundsTheCornersWithTheTurnRadius) {
  const Terrain terrain =
      make_terrain(0.0f, Eigen::AlignedBox2f(Eigen::Vector2f(-50, -50), Eigen::Vector2f(50, 50)));
  RouteConfig config;
  config.vibration_deg = 0.0f;
  config.vibration_z_m = 0.0f;
  const RobotPath path({{0, 0}, {20, 0}, {20, 20}}, config, terrain, 1);
  // A 90-degree fillet of radius r shortens the path by r (2 - pi / 2).
  EXPECT_NEAR(path.length_m(), 40.0 - 1.5 * (2.0 - kPi / 2.0), 1e-6);
  // The arc's midpoint lies r (sqrt 2 - 1) inside the corner.
  double closest = 1e9;
  for (double t = 0.0; t <= path.duration_s(); t += 0.002) {
    closest = std::min(closest, (path.pose(t).translation().head<2>() - Eigen::Vector2d(20, 0)).norm());
  }
  EXPECT_NEAR(closest, 1.5 * (std::sqrt(2.0) - 1.0), 2e-3);
  EXPECT_NEAR(heading_of(path.pose(0.0)), 0.0, 1e-9);
  EXPECT_NEAR(heading_of(path.pose(path.duration_s())), kPi / 2.0, 1e-9);
  EXPECT_NEAR(path.pose(0.0).translation().z(), 1.0, 1e-9);  // flat ground, LiDAR 1 m up
  EXPECT_NEAR((path.pose(path.duration_s()).translation().head<2>() - Eigen::Vector2d(20, 20)).norm(), 0.0,
              1e-9);
}

TEST(RobotPath, FollowsTheTerrainWithTheLidarOneMetreUp) {
  const auto waypoints = route_waypoints(RouteKind::Perimeter, small_layout());
  const Terrain terrain =
      make_terrain(0.5f, Eigen::AlignedBox2f(Eigen::Vector2f(-20, -20), Eigen::Vector2f(60, 70)));
  RouteConfig config;
  config.vibration_deg = 0.0f;
  config.vibration_z_m = 0.0f;
  const RobotPath path(waypoints, config, terrain, 5);
  double max_tilt = 0.0;
  for (double t = 0.0; t <= path.duration_s(); t += 0.5) {
    const Eigen::Isometry3d T = path.pose(t);
    const Eigen::Vector3d p = T.translation();
    const auto ground =
        static_cast<double>(terrain.height(static_cast<float>(p.x()), static_cast<float>(p.y())));
    EXPECT_NEAR(p.z() - ground, 1.0, 0.02) << t;
    EXPECT_NEAR((path.ground_point(t) - (p - Eigen::Vector3d(0, 0, 1))).norm(), 0.0, 1e-9);
    const Eigen::Vector3d up = T.linear().col(2);
    const Eigen::Vector3d normal =
        terrain.normal(static_cast<float>(p.x()), static_cast<float>(p.y())).cast<double>().normalized();
    EXPECT_LT(std::acos(std::clamp(up.dot(normal), -1.0, 1.0)), 0.5 * kPi / 180.0) << t;
    max_tilt = std::max(max_tilt, std::acos(std::clamp(up.z(), -1.0, 1.0)));
  }
  EXPECT_GT(max_tilt, 0.5 * kPi / 180.0);  // the terrain does tilt the robot
}

TEST(RobotPath, VibrationIsSmallAndSmooth) {
  const Terrain terrain =
      make_terrain(0.0f, Eigen::AlignedBox2f(Eigen::Vector2f(-10, -10), Eigen::Vector2f(300, 10)));
  const RouteConfig config;
  const RobotPath path({{0, 0}, {250, 0}}, config, terrain, 9);
  double sum2 = 0.0, max_rate = 0.0;
  int n = 0;
  const double dt = 1e-3;
  for (double t = 0.0; t + dt <= path.duration_s(); t += 0.0123) {
    const Eigen::Matrix3d R0 = path.pose(t).linear(), R1 = path.pose(t + dt).linear();
    const double roll = std::atan2(R0(2, 1), R0(2, 2));
    sum2 += roll * roll;
    ++n;
    max_rate = std::max(max_rate, Eigen::AngleAxisd(R1 * R0.transpose()).angle() / dt);
  }
  const double sigma = config.vibration_deg * kPi / 180.0;
  EXPECT_NEAR(std::sqrt(sum2 / n), sigma, 0.3 * sigma);
  // Four sinusoids of <= 6 Hz on roll and pitch bound the rate: not white noise.
  EXPECT_LT(max_rate, 2.0 * 4.0 * 2.0 * kPi * 6.0 * sigma * std::sqrt(0.5));
}

TEST(RobotPath, DeterministicInTheSeed) {
  const auto waypoints = route_waypoints(RouteKind::Short, small_layout());
  const Terrain terrain =
      make_terrain(0.3f, Eigen::AlignedBox2f(Eigen::Vector2f(-20, -20), Eigen::Vector2f(60, 70)));
  const RobotPath a(waypoints, RouteConfig{}, terrain, 11), b(waypoints, RouteConfig{}, terrain, 11);
  const RobotPath c(waypoints, RouteConfig{}, terrain, 12);
  EXPECT_EQ(a.duration_s(), b.duration_s());
  EXPECT_NE(a.duration_s(), c.duration_s());
  for (double t = 0.0; t < a.duration_s(); t += 1.7) EXPECT_TRUE(a.pose(t).isApprox(b.pose(t), 0.0));
}

TEST(RobotPath, MaxDurationCutsTheRoute) {
  const Terrain terrain =
      make_terrain(0.0f, Eigen::AlignedBox2f(Eigen::Vector2f(-10, -10), Eigen::Vector2f(110, 10)));
  RouteConfig config;
  config.max_duration_s = 20.0;
  const RobotPath path({{0, 0}, {100, 0}}, config, terrain, 1);
  EXPECT_DOUBLE_EQ(path.duration_s(), 20.0);
  EXPECT_GT(path.length_m(), 10.0 - 1e-9);
  EXPECT_LT(path.length_m(), 20.0 + 1e-9);
  EXPECT_TRUE(path.pose(25.0).isApprox(path.pose(20.0)));
}

// Revisits of the short route: pairs of poses > 30 s apart within 3 m, by heading difference.
struct Revisits {
  bool same_direction = false;
  bool opposite_direction = false;
};

Revisits find_revisits(const RobotPath& path) {
  const auto poses = sample_poses(path, 0.5);
  Revisits r;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    for (std::size_t j = i + 61; j < poses.size(); ++j) {  // > 30 s later
      if ((poses[i].translation() - poses[j].translation()).head<2>().norm() > 3.0) continue;
      const double dh = angle_between(heading_of(poses[i]), heading_of(poses[j]));
      r.same_direction |= dh < 30.0 * kPi / 180.0;
      r.opposite_direction |= dh > 150.0 * kPi / 180.0;
    }
  }
  return r;
}

TEST(ShortRoute, LastsOneToTwoMinutesWithRevisitsBothWays) {
  const Terrain& terrain = vineyard_terrain();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const RobotPath path(route_waypoints(RouteKind::Short, vineyard_layout()), RouteConfig{}, terrain, seed);
    EXPECT_GE(path.duration_s(), 60.0) << seed;
    EXPECT_LE(path.duration_s(), 120.0) << seed;
    const Revisits r = find_revisits(path);
    EXPECT_TRUE(r.same_direction) << seed;
    EXPECT_TRUE(r.opposite_direction) << seed;
  }
}

TEST(ShortRoute, StaysInTheHeadlandClearOfTheRows) {
  const SceneLayout& layout = vineyard_layout();
  const RobotPath path(route_waypoints(RouteKind::Short, layout), RouteConfig{}, vineyard_terrain(), 1);
  for (double t = 0.0; t <= path.duration_s(); t += 0.25) {
    const Eigen::Vector3d p = path.pose(t).translation();
    EXPECT_LT(p.y(), layout.row_y0_m - 1.5) << t;  // the ridges end 1 m before the first plant
    EXPECT_GT(p.y(), layout.row_y0_m - layout.headland_m + 1.0) << t;
  }
}

TEST(SerpentineRoute, IsAboutThePapersLength) {
  const RobotPath path(route_waypoints(RouteKind::Serpentine, vineyard_layout()), RouteConfig{},
                       vineyard_terrain(), 1);
  EXPECT_NEAR(path.length_m(), 1707.6, 0.1 * 1707.6);
  // At 0.5-1 m/s (mean about 0.74 m/s with the turns) it takes about 2300 s.
  EXPECT_GT(path.duration_s(), path.length_m() / 1.0);
  EXPECT_LT(path.duration_s(), path.length_m() / 0.5);
  EXPECT_NEAR(path.duration_s(), path.length_m() / 0.74, 0.1 * path.length_m() / 0.74);
  // The paper drove its 1707.6 m in 1166.3 s (1.46 m/s); that speed range gives its duration.
  RouteConfig paper_speed;
  paper_speed.speed_min_mps = 1.2f;
  paper_speed.speed_max_mps = 1.75f;
  const RobotPath fast(route_waypoints(paper_speed, vineyard_layout()), paper_speed, vineyard_terrain(), 1);
  EXPECT_NEAR(fast.duration_s(), 1166.3, 0.1 * 1166.3);
}

TEST(SerpentineRoute, StrideOneDrivesEveryAlley) {
  RouteConfig config;
  config.alley_stride = 1;
  const auto w = route_waypoints(config, vineyard_layout());
  const RobotPath path(w, config, vineyard_terrain(), 1);
  const std::size_t alleys = vineyard_layout().alley_x_m().size();
  const double passes = static_cast<double>(alleys - alleys % 2);
  EXPECT_NEAR(path.length_m(), passes * (144.0 + 8.0), 0.08 * passes * 152.0);
}

// A recorded drive: 10 Hz samples of a 40 m straight east at 4 m/s, a quarter turn left, then
// north. Poses at the sample times are the samples; in between they move at constant velocity.
std::vector<TimedPlanarPose> recorded_l_drive() {
  std::vector<TimedPlanarPose> drive;
  for (int i = 0; i <= 100; ++i) drive.push_back({0.1 * i, Eigen::Vector2d(0.4 * i, 0.0), 0.0});
  for (int i = 1; i <= 10; ++i)  // the turn, in place
    drive.push_back({10.0 + 0.1 * i, Eigen::Vector2d(40.0, 0.0), 0.5 * kPi * i / 10.0});
  for (int i = 1; i <= 50; ++i) drive.push_back({11.0 + 0.1 * i, Eigen::Vector2d(40.0, 0.2 * i), 0.5 * kPi});
  return drive;
}

TEST(RobotPath, DrivesARecordedDriveAtItsOwnTiming) {
  const Terrain terrain =
      make_terrain(0.5f, Eigen::AlignedBox2f(Eigen::Vector2f(-20, -20), Eigen::Vector2f(80, 80)));
  RouteConfig config;
  config.vibration_deg = 0.0f;
  config.vibration_z_m = 0.0f;
  const auto drive = recorded_l_drive();
  const RobotPath path(drive, config, terrain, 3);
  EXPECT_NEAR(path.duration_s(), 16.0, 1e-9);
  EXPECT_NEAR(path.length_m(), 50.0, 1e-9);
  for (const TimedPlanarPose& p : drive) {
    const Eigen::Isometry3d T = path.pose(p.t_s);
    EXPECT_NEAR((T.translation().head<2>() - p.xy).norm(), 0.0, 1e-9) << p.t_s;
    EXPECT_LT(angle_between(heading_of(T), p.yaw_rad), 1e-6) << p.t_s;
    const auto ground =
        static_cast<double>(terrain.height(static_cast<float>(p.xy.x()), static_cast<float>(p.xy.y())));
    EXPECT_NEAR(T.translation().z() - ground, 1.0, 0.02) << p.t_s;
  }
  // Halfway between samples: halfway between their positions and headings.
  EXPECT_NEAR((path.pose(5.05).translation().head<2>() - Eigen::Vector2d(20.2, 0.0)).norm(), 0.0, 1e-9);
  EXPECT_LT(angle_between(heading_of(path.pose(10.05)), 0.5 * kPi * 0.05), 1e-6);
  EXPECT_NEAR(path.speed(3.0), 4.0, 1e-9);
  EXPECT_NEAR(path.speed(10.5), 0.0, 1e-9);
  EXPECT_NEAR(path.speed(13.0), 2.0, 1e-9);
  // --duration stops the drive early.
  RouteConfig shorter = config;
  shorter.max_duration_s = 5.0;
  const RobotPath clipped(drive, shorter, terrain, 3);
  EXPECT_NEAR(clipped.duration_s(), 5.0, 1e-12);
  EXPECT_NEAR(clipped.length_m(), 20.0, 1e-9);
}

TEST(RobotPath, RejectsABadRecordedDrive) {
  const Terrain terrain =
      make_terrain(0.0f, Eigen::AlignedBox2f(Eigen::Vector2f(-5, -5), Eigen::Vector2f(50, 50)));
  auto drive = recorded_l_drive();
  EXPECT_THROW(RobotPath({drive.front()}, RouteConfig{}, terrain, 1), std::invalid_argument);
  auto stalled = drive;
  stalled[5].t_s = stalled[4].t_s;
  EXPECT_EQ(invalid_argument_of([&] { RobotPath(stalled, RouteConfig{}, terrain, 1); }),
            "recorded drive: pose 5's time does not increase");
  auto nan = drive;
  nan[7].xy.x() = std::nan("");
  EXPECT_EQ(invalid_argument_of([&] { RobotPath(nan, RouteConfig{}, terrain, 1); }),
            "recorded drive: pose 7 is not finite");
}

// KITTI's poses are the left camera's (x right, y down, z forward). A car driving forward and
// turning left drives +x and turns counter-clockwise in the z-up frame.
Trajectory kitti_camera_drive() {
  Trajectory t;
  for (int i = 0; i < 50; ++i) {
    const double yaw = 0.01 * i;  // left turn: about the camera's -y axis (y points down)
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, -Eigen::Vector3d::UnitY()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(-std::sin(yaw) * i * 0.5, 0.01 * i, std::cos(yaw) * i * 0.5);
    t.poses.push_back(T);
  }
  return t;
}

TEST(PlanarDrive, ReadsKittisCameraFrameAsZUp) {
  const Trajectory cam = kitti_camera_drive();
  EXPECT_EQ(detect_pose_frame(cam), PoseFrame::Camera);
  const auto drive = planar_drive(cam, PoseFrame::Camera, 10.0);
  ASSERT_EQ(drive.size(), 50u);
  for (std::size_t i = 0; i < drive.size(); ++i) {
    const double yaw = 0.01 * static_cast<double>(i);
    const double r = 0.5 * static_cast<double>(i);
    EXPECT_NEAR(drive[i].t_s, 0.1 * static_cast<double>(i), 1e-12);
    EXPECT_NEAR(drive[i].xy.x(), std::cos(yaw) * r, 1e-9);
    EXPECT_NEAR(drive[i].xy.y(), std::sin(yaw) * r, 1e-9);  // left of forward is +y
    EXPECT_NEAR(drive[i].yaw_rad, yaw, 1e-9);
  }
}

TEST(PlanarDrive, ReadsAZUpTrajectoryWithItsStamps) {
  Trajectory t;
  for (int i = 0; i < 20; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(2.0 * i, 1.0 * i, 0.05 * (i % 2));
    t.poses.push_back(T);
    t.stamps_s.push_back(1000.0 + 0.2 * i);
  }
  EXPECT_EQ(detect_pose_frame(t), PoseFrame::ZUp);
  const auto drive = planar_drive(t, PoseFrame::ZUp, 0.0);  // stamped: no rate needed
  EXPECT_NEAR(drive.front().t_s, 0.0, 1e-12);
  EXPECT_NEAR(drive.back().t_s, 3.8, 1e-9);
  EXPECT_NEAR(drive[3].xy.x(), 6.0, 1e-12);
  EXPECT_NEAR(drive[3].yaw_rad, 0.3, 1e-12);
  t.stamps_s.clear();
  EXPECT_EQ(invalid_argument_of([&] { planar_drive(t, PoseFrame::ZUp, 0.0); }),
            "the route file has no times: a rate > 0 is needed");
  EXPECT_EQ(pose_frame_from_string(to_string(PoseFrame::Camera)), PoseFrame::Camera);
  EXPECT_THROW(pose_frame_from_string("ned"), std::invalid_argument);
}

}  // namespace
}  // namespace arbor::sim

namespace arbor::sim {
namespace {

// Sessions: the same ground from another start, the other way round on even sessions; every
// session's drive covers the waypoints of the first and is drivable.
TEST(SessionWaypoints, SameGroundAnotherStartAndTheOtherWayOnEvenSessions) {
  for (const RouteKind kind : {RouteKind::Short, RouteKind::Serpentine, RouteKind::Perimeter}) {
    const std::vector<Eigen::Vector2d> first = route_waypoints(kind, small_layout());
    EXPECT_EQ(session_waypoints(first, 1), first);
    for (int session = 2; session <= 4; ++session) {
      const std::vector<Eigen::Vector2d> w = session_waypoints(first, session);
      ASSERT_GE(w.size(), first.size()) << to_string(kind);
      EXPECT_LT((w.front() - w.back()).norm(), 1e-9) << "a closed route stays closed";
      EXPECT_GT((w.front() - first.front()).norm(), 1.0) << to_string(kind) << " session " << session;
      for (const Eigen::Vector2d& p : first) {  // every corner of the first drive is on this one
        bool found = false;
        for (const Eigen::Vector2d& q : w) found = found || (p - q).norm() < 1e-9;
        EXPECT_TRUE(found) << to_string(kind) << " session " << session;
      }
      // Even sessions drive it the other way round: the corner after the start's next is, on the
      // first drive, the one before it (a corner may be passed twice: any pass will do).
      const std::size_t n = first.size() - 1;  // distinct corners of the closed route
      bool forward = false, backward = false;
      for (std::size_t i = 0; i < n; ++i) {
        if ((first[i] - w[1]).norm() > 1e-9) continue;
        forward = forward || (first[(i + 1) % n] - w[2]).norm() < 1e-9;
        backward = backward || (first[(i + n - 1) % n] - w[2]).norm() < 1e-9;
      }
      EXPECT_TRUE(session % 2 == 0 ? backward : forward) << to_string(kind) << " session " << session;
      EXPECT_NO_THROW(RobotPath(w, RouteConfig{}, vineyard_terrain(), 3));
    }
  }
  EXPECT_THROW(session_waypoints(route_waypoints(RouteKind::Short, small_layout()), 0),
               std::invalid_argument);
}

}  // namespace
}  // namespace arbor::sim
