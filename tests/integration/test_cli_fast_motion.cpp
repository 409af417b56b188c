// Fast motion: a handheld-like walk recorded at 2 Hz (one sweep in five of a 10 Hz OS1-64), the
// sensor swung about its heading and turned to look around at up to 88 deg/s, through the orchard.
// Between scans the sensor turns by 7.5 deg (median) and up to 50 deg, often the other way than the
// last time. The dense front end with recovery (recovery.hpp: other starts on a coarse map when the
// solution from the prediction scores poorly) and the second deskew of sparse scans
// (redeskew_gap_periods) against the same front end with both off.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>

#include "arbor/core/se3.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "json_support.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;
constexpr double kPiFm = 3.14159265358979323846;

// A 30 m x 14 m loop with rounded corners (radius 3 m) at 1 m/s, counter-clockwise: planar pose at
// distance d along it.
Eigen::Vector3d loop_point(double d) {
  const double w = 30.0, h = 14.0, r = 3.0, arc = kPiFm * r / 2.0;
  const double lengths[8] = {w - 2 * r, arc, h - 2 * r, arc, w - 2 * r, arc, h - 2 * r, arc};
  const Eigen::Vector2d corners[4] = {{w - r, r}, {w - r, h - r}, {r, h - r}, {r, r}};
  const Eigen::Vector2d starts[4] = {{r, 0}, {w, r}, {w - r, h}, {0, h - r}};
  for (int i = 0; i < 8; ++i) {
    if (d > lengths[i]) {
      d -= lengths[i];
      continue;
    }
    const int side = i / 2;
    const double heading = side * kPiFm / 2.0;
    if (i % 2 == 0) {
      const Eigen::Vector2d p = starts[side] + d * Eigen::Vector2d(std::cos(heading), std::sin(heading));
      return {p.x(), p.y(), heading};
    }
    const double a = heading - kPiFm / 2.0 + d / r;
    const Eigen::Vector2d p = corners[side] + r * Eigen::Vector2d(std::cos(a), std::sin(a));
    return {p.x(), p.y(), a + kPiFm / 2.0};
  }
  return {r, 0.0, 0.0};
}

// Looking around: 90 deg to one side in 1.6 s (a peak of 88 deg/s), held 1 s, back in 1.6 s.
double look_yaw(double t) {
  const double looks[4][2] = {{12.0, 1}, {31.0, -1}, {52.0, 1}, {70.0, -1}};
  constexpr double kTurn = 1.6;
  double yaw = 0.0;
  for (const auto& [t0, side] : looks) {
    const double u = t - t0, full = side * kPiFm / 2.0;
    if (u >= 0 && u < kTurn) yaw += full * (0.5 - 0.5 * std::cos(kPiFm * u / kTurn));
    if (u >= kTurn && u < kTurn + 1) yaw += full;
    if (u >= kTurn + 1 && u < 2 * kTurn + 1)
      yaw += full * (0.5 + 0.5 * std::cos(kPiFm * (u - kTurn - 1) / kTurn));
  }
  return yaw;
}

void write_walk(const fs::path& file, double duration_s) {
  std::ofstream out(file);
  for (int k = 0; k * 0.02 <= duration_s; ++k) {
    const double t = 0.02 * k;
    const Eigen::Vector3d p = loop_point(t);
    const double yaw = p.z() + 20.0 * kPiFm / 180.0 * std::sin(2 * kPiFm * 0.2 * t) + look_yaw(t);
    out << t << " " << p.x() << " " << p.y() << " 0 0 0 " << std::sin(yaw / 2) << " " << std::cos(yaw / 2)
        << "\n";
  }
}

struct FrameErrors {
  std::size_t frames = 0, beyond = 0;  ///< beyond: more than 0.2 m or 2 deg off
  double worst_m = 0.0, worst_deg = 0.0;
};

FrameErrors frame_errors(const Trajectory& gt, const Trajectory& est) {
  FrameErrors e;
  for (std::size_t i = 0; i + 1 < std::min(gt.size(), est.size()); ++i) {
    const Eigen::Isometry3d d =
        (gt.poses[i].inverse() * gt.poses[i + 1]).inverse() * (est.poses[i].inverse() * est.poses[i + 1]);
    const double m = d.translation().norm(), deg = rotation_angle_rad(d.linear()) * 180.0 / kPiFm;
    ++e.frames;
    e.beyond += m > 0.2 || deg > 2.0;
    e.worst_m = std::max(e.worst_m, m);
    e.worst_deg = std::max(e.worst_deg, deg);
  }
  return e;
}

TEST(CliFastMotion, ATwoHertzHandheldWalkIsTrackedWhereTheMotionModelAloneLosesIt) {
  const fs::path dir = test::scratch_dir("cli_fast_motion");
  write_walk(dir / "walk_tum.txt", 62.0);
  const auto sim = test::run_command(test::arbor_binary() + " simulate --scene orchard --route-file " +
                                     (dir / "walk_tum.txt").string() +
                                     " --every 5 --format pcd --no-world --out " + (dir / "rec").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  std::ofstream(dir / "off.yaml") << "redeskew_gap_periods: 0\nrecovery:\n  enabled: false\n";
  const Trajectory gt = io::read_kitti_trajectory(dir / "rec" / "poses.txt");
  FrameErrors with, without;
  for (const bool on : {true, false}) {
    const fs::path out = dir / (on ? "on" : "off");
    const auto run = test::run_command(
        test::arbor_binary() + " run " + (dir / "rec" / "pcd").string() + " --mode loam --frontend dense " +
        (on ? std::string() : "--config " + (dir / "off.yaml").string()) + " --out " + out.string());
    ASSERT_EQ(run.exit_code, 0) << run.err;
    const Trajectory est = io::read_tum_trajectory(out / "trajectory_tum.txt");
    ASSERT_EQ(est.size(), gt.size());
    (on ? with : without) = frame_errors(gt, est);
    const auto summary = test::read_json(out / "summary.json");
    if (on) {
      EXPECT_GT(summary["retried_scans"].get<int>(), 10);
      EXPECT_GT(summary["recovered_scans"].get<int>(), 10);
    } else {
      EXPECT_EQ(summary["retried_scans"].get<int>(), 0);
    }
  }
  std::cout << "frames of " << with.frames << " beyond 0.2 m / 2 deg: " << with.beyond
            << " with recovery (worst " << with.worst_m << " m, " << with.worst_deg << " deg), "
            << without.beyond << " without (worst " << without.worst_m << " m, " << without.worst_deg
            << " deg)\n";
  ASSERT_EQ(with.frames, 123u);
  // Without: the first look-around loses the map and it never comes back.
  EXPECT_GT(without.beyond, 60u) << without.worst_m << " m, " << without.worst_deg << " deg";
  // With (measured: 1 of 123, at most 0.18 m and 2.3 deg, where a look turns back and the sweep's
  // rate is least like the interval's): none beyond 0.2 m or 3 deg.
  EXPECT_LE(with.beyond, 2u) << with.worst_m << " m, " << with.worst_deg << " deg";
  EXPECT_LT(with.worst_m, 0.2);
  EXPECT_LT(with.worst_deg, 3.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace arbor
