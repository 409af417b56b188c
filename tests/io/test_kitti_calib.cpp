#include "arbor/io/kitti_calib.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <string>

#include "arbor/io/error.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "test_support.hpp"

namespace arbor::io {
namespace {

namespace fs = std::filesystem;

using test::write_file;

std::string what_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const FormatError& e) {
    return e.what();
  }
  return "<no FormatError>";
}

TEST(KittiCalib, ReadsSequence00Tr) {
  const Eigen::Isometry3d Tr = read_kitti_calib_tr(test::data_dir() / "kitti/sequences/00/calib.txt");
  // The printed rotation is orthonormal only to about 5e-8; projecting it onto SO(3) moves it that much.
  EXPECT_NEAR(Tr.linear()(0, 0), 4.276802385584e-04, 1e-7);
  EXPECT_NEAR(Tr.linear()(0, 1), -9.999672484946e-01, 1e-7);
  EXPECT_NEAR(Tr.linear()(0, 2), -8.084491683471e-03, 1e-7);
  EXPECT_NEAR(Tr.linear()(2, 0), 9.999738645903e-01, 1e-7);
  EXPECT_NEAR(Tr.translation().x(), -1.198459927713e-02, 1e-15);
  EXPECT_NEAR(Tr.translation().y(), -5.403984729748e-02, 1e-15);
  EXPECT_NEAR(Tr.translation().z(), -2.921968648686e-01, 1e-15);
  // LiDAR forward (+x) is camera forward (+z).
  EXPECT_GT((Tr.linear() * Eigen::Vector3d::UnitX()).z(), 0.999);
}

TEST(KittiCalib, AcceptsRawKeyAndCrlf) {
  const fs::path dir = test::scratch_dir("calib_raw_key");
  const fs::path f = write_file(dir, "calib.txt",
                                "calib_time: 15-Mar-2012 11:37:16\r\nR: 1 0 0 0 1 0 0 0 1\r\n"
                                "Tr_velo_to_cam: 0 -1 0 0.1 0 0 -1 0.2 1 0 0 0.3\r\n");
  const Eigen::Isometry3d Tr = read_kitti_calib_tr(f);
  EXPECT_TRUE(Tr.translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_DOUBLE_EQ(Tr.linear()(2, 0), 1.0);
}

TEST(KittiCalib, RejectsMissingDuplicateAndMalformedTr) {
  const fs::path dir = test::scratch_dir("calib_bad");
  const std::string p0 = "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n";
  const std::string tr = "Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n";
  const std::string missing = what_of([&] { read_kitti_calib_tr(write_file(dir, "a.txt", p0)); });
  EXPECT_NE(missing.find("a.txt"), std::string::npos) << missing;
  EXPECT_NE(missing.find("'Tr:'"), std::string::npos) << missing;
  const std::string twice = what_of([&] { read_kitti_calib_tr(write_file(dir, "b.txt", tr + p0 + tr)); });
  EXPECT_NE(twice.find("line 3"), std::string::npos) << twice;
  const std::string short_line =
      what_of([&] { read_kitti_calib_tr(write_file(dir, "c.txt", p0 + "Tr: 1 0 0\n")); });
  EXPECT_NE(short_line.find("line 2: expected 12 columns, found 3"), std::string::npos) << short_line;
  const std::string nan =
      what_of([&] { read_kitti_calib_tr(write_file(dir, "d.txt", "Tr: 1 0 0 nan 0 1 0 0 0 0 1 0\n")); });
  EXPECT_NE(nan.find("'nan'"), std::string::npos) << nan;
  const std::string skew =
      what_of([&] { read_kitti_calib_tr(write_file(dir, "e.txt", "Tr: 1 1 0 0 0 1 0 0 0 0 1 0\n")); });
  EXPECT_NE(skew.find("rotation is not orthonormal"), std::string::npos) << skew;
  EXPECT_THROW(read_kitti_calib_tr(dir / "missing.txt"), FileError);
}

TEST(KittiCalib, ConvertsSequence05GroundTruthToForwardMovingLidar) {
  const fs::path kitti = test::data_dir() / "kitti";
  const Eigen::Isometry3d Tr = read_kitti_calib_tr(kitti / "sequences/05/calib.txt");
  const Trajectory cam = read_kitti_trajectory(kitti / "poses/05.txt");
  const Trajectory lidar = camera_poses_to_lidar(cam, Tr);
  ASSERT_EQ(lidar.size(), cam.size());
  EXPECT_TRUE(lidar.poses[0].isApprox(Eigen::Isometry3d::Identity(), 1e-8));
  // The car drives forward: each step is along the LiDAR's own +x, and the road is flat.
  for (std::size_t i = 1; i < lidar.size(); ++i) {
    const Eigen::Vector3d step = (lidar.poses[i - 1].inverse() * lidar.poses[i]).translation();
    EXPECT_GT(step.x(), 0.98 * step.norm()) << "step " << i << ": " << step.transpose();
    EXPECT_GT(step.x(), 0.3);
  }
  const double distance = lidar.length_m();
  EXPECT_GT(distance, 4.0);
  // The road climbs gently (the camera GT rises 0.16 m too): a few percent, not a frame mix-up.
  for (const auto& T : lidar.poses) EXPECT_LT(std::abs(T.translation().z()), 0.03 * distance);
  // Camera and LiDAR travel the same distance (to the lever arm between them).
  EXPECT_NEAR(distance, cam.length_m(), 0.05);
  // Converting back recovers the camera poses.
  const Trajectory back = camera_poses_to_lidar(lidar, Tr.inverse());
  for (std::size_t i = 0; i < cam.size(); ++i) EXPECT_TRUE(back.poses[i].isApprox(cam.poses[i], 1e-12));
}

}  // namespace
}  // namespace arbor::io
