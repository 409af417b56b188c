#include "arbor/io/trajectory_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include "arbor/core/se3.hpp"
#include "arbor/io/error.hpp"
#include "test_support.hpp"

namespace arbor::io {
namespace {

namespace fs = std::filesystem;

fs::path trajectories_dir() { return test::data_dir() / "trajectories"; }

using test::write_file;

// Runs `fn`, expects an exception of type E whose message contains every fragment.
template <typename E, typename Fn>
void expect_error(Fn&& fn, std::initializer_list<std::string> fragments) {
  try {
    fn();
    ADD_FAILURE() << "no exception thrown";
  } catch (const E& e) {
    const std::string what = e.what();
    for (const std::string& f : fragments)
      EXPECT_NE(what.find(f), std::string::npos) << "'" << f << "' not in: " << what;
  }
}

std::string kitti_line(const std::string& last = "3") { return "1 0 0 1 0 1 0 2 0 0 1 " + last + "\n"; }

Trajectory random_trajectory(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Trajectory t;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Matrix<double, 6, 1> xi;
    for (int k = 0; k < 6; ++k) xi[k] = u(rng) * (k < 3 ? 2000.0 : 3.0);
    t.poses.push_back(se3_exp(xi));
    t.stamps_s.push_back(1.3e9 + 0.1 * static_cast<double>(i) + 1e-6 * u(rng));
  }
  return t;
}

void expect_poses_near(const Trajectory& a, const Trajectory& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LT((a.poses[i].matrix() - b.poses[i].matrix()).cwiseAbs().maxCoeff(), tol) << "pose " << i;
  }
}

TEST(KittiTrajectory, ReadsEvoGroundTruthWithTimes) {
  const Trajectory gt = read_kitti_trajectory(trajectories_dir() / "KITTI_00_gt.txt",
                                              trajectories_dir() / "KITTI_00_gt_times.txt");
  ASSERT_EQ(gt.size(), 4541u);
  ASSERT_EQ(gt.stamps_s.size(), 4541u);
  EXPECT_TRUE(gt.has_orientation);
  EXPECT_NEAR(gt.stamps_s[1], 1.037359e-01, 1e-12);
  EXPECT_NEAR(gt.stamps_s.back(), 470.5816, 1e-9);
  EXPECT_TRUE(
      gt.poses[1].translation().isApprox(Eigen::Vector3d(-4.690294e-02, -2.839928e-02, 8.586941e-01), 1e-9));
  EXPECT_TRUE(gt.poses.back().translation().isApprox(Eigen::Vector3d(-5.583931, -3.562758, 96.96153), 1e-9));
  EXPECT_NEAR(gt.poses.back().linear()(0, 0), 9.989093e-01, 1e-6);
  EXPECT_NEAR(gt.poses.back().linear()(2, 0), 4.588779e-02, 1e-6);
  // Orthonormalised: rounding of the 7-digit file is gone.
  for (const auto& T : gt.poses)
    ASSERT_LT((T.linear().transpose() * T.linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(KittiTrajectory, ReadsEstimatesAndOfficialPoses) {
  EXPECT_EQ(read_kitti_trajectory(trajectories_dir() / "KITTI_00_ORB.txt").size(), 4541u);
  const Trajectory sptam = read_kitti_trajectory(trajectories_dir() / "KITTI_00_SPTAM.txt");
  ASSERT_EQ(sptam.size(), 4541u);
  EXPECT_FALSE(sptam.has_stamps());
  EXPECT_NEAR(sptam.poses[1].translation().z(), 6.965334221212915455e-01, 1e-12);
  const Trajectory seq05 = read_kitti_trajectory(test::data_dir() / "kitti/poses/05.txt");
  ASSERT_EQ(seq05.size(), 10u);
  EXPECT_NEAR(seq05.poses[9].translation().z(), 5.150463, 1e-9);
  EXPECT_EQ(read_kitti_trajectory(test::data_dir() / "kitti/poses/00_full.txt").size(), 4541u);
}

TEST(KittiTrajectory, TimesCountMismatchNamesBothFiles) {
  const fs::path poses = trajectories_dir() / "KITTI_00_gt.txt";
  const fs::path times = test::data_dir() / "kitti/sequences/00/times.txt";
  expect_error<FormatError>([&] { read_kitti_trajectory(poses, times); },
                            {"times.txt", "KITTI_00_gt.txt", "10 time stamps", "4541 poses"});
}

TEST(KittiTrajectory, RejectsWrongColumnCountWithLineNumber) {
  const fs::path dir = test::scratch_dir("kitti_columns");
  const fs::path f = write_file(dir, "p.txt", kitti_line() + "1 0 0 1 0 1 0 2 0 0 1\n");
  expect_error<FormatError>([&] { read_kitti_trajectory(f); },
                            {"p.txt", "line 2", "expected 12 columns, found 11"});
}

TEST(KittiTrajectory, RejectsNonOrthonormalRotation) {
  const fs::path dir = test::scratch_dir("kitti_ortho");
  const fs::path f = write_file(dir, "p.txt", kitti_line() + "1.01 0 0 1 0 1 0 2 0 0 1 3\n");
  expect_error<FormatError>([&] { read_kitti_trajectory(f); }, {"line 2", "rotation is not orthonormal"});
  const fs::path mirror = write_file(dir, "m.txt", "-1 0 0 1 0 1 0 2 0 0 1 3\n");
  expect_error<FormatError>([&] { read_kitti_trajectory(mirror); },
                            {"line 1", "rotation is not orthonormal"});
}

TEST(KittiTrajectory, OrthonormalisesNearlyOrthonormalRotation) {
  const fs::path dir = test::scratch_dir("kitti_near_ortho");
  const fs::path f = write_file(dir, "p.txt", "1.0001 0 0 1 0 0.9999 0 2 0 0 1 3\n");
  const Trajectory t = read_kitti_trajectory(f);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_LT((t.poses[0].linear() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_TRUE(t.poses[0].translation().isApprox(Eigen::Vector3d(1, 2, 3)));
}

TEST(KittiTrajectory, RejectsNanInfAndGarbage) {
  const fs::path dir = test::scratch_dir("kitti_nan");
  expect_error<FormatError>([&] { read_kitti_trajectory(write_file(dir, "a.txt", kitti_line("nan"))); },
                            {"line 1", "column 12", "'nan'"});
  expect_error<FormatError>(
      [&] { read_kitti_trajectory(write_file(dir, "b.txt", kitti_line() + kitti_line("inf"))); },
      {"line 2", "finite"});
  expect_error<FormatError>([&] { read_kitti_trajectory(write_file(dir, "c.txt", kitti_line("3x"))); },
                            {"'3x'"});
  expect_error<FormatError>([&] { read_kitti_trajectory(write_file(dir, "d.txt", kitti_line("1e999"))); },
                            {"'1e999'"});
}

TEST(KittiTrajectory, AcceptsCrlfAndTrailingBlankLinesOnly) {
  const fs::path dir = test::scratch_dir("kitti_blank");
  const Trajectory t = read_kitti_trajectory(
      write_file(dir, "a.txt", "1 0 0 1 0 1 0 2 0 0 1 3\r\n" + kitti_line() + "\n  \n"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_DOUBLE_EQ(t.poses[0].translation().z(), 3.0);
  expect_error<FormatError>(
      [&] { read_kitti_trajectory(write_file(dir, "b.txt", kitti_line() + "\n" + kitti_line())); },
      {"line 2", "blank line"});
}

TEST(KittiTrajectory, MissingOrEmptyFileThrows) {
  const fs::path dir = test::scratch_dir("kitti_missing");
  expect_error<FileError>([&] { read_kitti_trajectory(dir / "nope.txt"); }, {"nope.txt", "cannot open"});
  expect_error<FileError>([&] { read_kitti_trajectory(dir); }, {"directory"});
  expect_error<FormatError>([&] { read_kitti_trajectory(write_file(dir, "e.txt", "")); },
                            {"e.txt", "no poses"});
}

TEST(KittiTrajectory, RoundTripIsExact) {
  const fs::path dir = test::scratch_dir("kitti_round_trip");
  Trajectory t = random_trajectory(200, 7);
  t.stamps_s.clear();
  write_kitti_trajectory(dir / "p.txt", t);
  expect_poses_near(read_kitti_trajectory(dir / "p.txt"), t, 1e-9);
  // Real file: read, write, read again gives the same poses.
  const Trajectory gt = read_kitti_trajectory(trajectories_dir() / "KITTI_00_gt.txt");
  write_kitti_trajectory(dir / "gt.txt", gt);
  expect_poses_near(read_kitti_trajectory(dir / "gt.txt"), gt, 1e-12);
}

TEST(KittiTrajectory, WriterRejectsNonFinitePoseAndUnwritablePath) {
  Trajectory t = random_trajectory(2, 3);
  t.poses[1].translation().x() = std::nan("");
  const fs::path dir = test::scratch_dir("kitti_write_bad");
  EXPECT_THROW(write_kitti_trajectory(dir / "p.txt", t), std::invalid_argument);
  expect_error<FileError>([&] { write_kitti_trajectory(dir / "no_dir" / "p.txt", random_trajectory(1, 1)); },
                          {"no_dir", "cannot open for writing"});
}

TEST(TumTrajectory, ReadsFr2DeskGroundTruth) {
  const Trajectory gt = read_tum_trajectory(trajectories_dir() / "fr2_desk_groundtruth.txt");
  ASSERT_EQ(gt.size(), 20957u);  // 20960 lines minus 3 comment lines
  ASSERT_EQ(gt.stamps_s.size(), gt.size());
  EXPECT_DOUBLE_EQ(gt.stamps_s[0], 1311868163.8697);
  EXPECT_DOUBLE_EQ(gt.stamps_s.back(), 1311868263.2342);
  EXPECT_TRUE(gt.poses[0].translation().isApprox(Eigen::Vector3d(-0.1357, -1.4217, 1.4764), 1e-12));
  const Eigen::Quaterniond q = Eigen::Quaterniond(-0.4101, 0.6453, -0.5498, 0.3363).normalized();
  EXPECT_LT((gt.poses[0].linear() - q.toRotationMatrix()).norm(), 1e-12);
  EXPECT_LT((gt.poses[0].linear().transpose() * gt.poses[0].linear() - Eigen::Matrix3d::Identity()).norm(),
            1e-12);
  const Trajectory orb = read_tum_trajectory(trajectories_dir() / "fr2_desk_ORB.txt");
  ASSERT_EQ(orb.size(), 2893u);
  EXPECT_DOUBLE_EQ(orb.stamps_s.back(), 1311868263.185529);
  EXPECT_TRUE(orb.poses.back().translation().isApprox(Eigen::Vector3d(0.947602868, -0.427447319, 0.490753531),
                                                      1e-12));
}

TEST(TumTrajectory, RejectsBadLines) {
  const fs::path dir = test::scratch_dir("tum_bad");
  const std::string good = "1.5 1 2 3 0 0 0 1\n";
  expect_error<FormatError>([&] { read_tum_trajectory(write_file(dir, "a.txt", good + "2 1 2 3 0 0 1\n")); },
                            {"a.txt", "line 2", "expected 8 columns, found 7"});
  expect_error<FormatError>(
      [&] { read_tum_trajectory(write_file(dir, "b.txt", "# c\n" + good + "2 1 2 3 0 0 0 0\n")); },
      {"line 3", "zero norm"});
  expect_error<FormatError>([&] { read_tum_trajectory(write_file(dir, "c.txt", "2 1 2 NaN 0 0 0 1\n")); },
                            {"line 1", "column 4"});
  expect_error<FormatError>([&] { read_tum_trajectory(write_file(dir, "d.txt", "# only a comment\n\n")); },
                            {"no poses"});
}

TEST(TumTrajectory, CommentsBlankLinesCrlfAndNormalisation) {
  const fs::path dir = test::scratch_dir("tum_comments");
  const Trajectory t = read_tum_trajectory(
      write_file(dir, "a.txt", "# header\r\n1 1 2 3 0 0 0 2\r\n\r\n  # mid\r\n2 0 0 0 0 0 1 1\r\n"));
  ASSERT_EQ(t.size(), 2u);
  EXPECT_TRUE(t.poses[0].linear().isApprox(Eigen::Matrix3d::Identity()));
  const Eigen::Matrix3d yaw90 = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT((t.poses[1].linear() - yaw90).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(t.stamps_s[1], 2.0);
}

TEST(TumTrajectory, RoundTrip) {
  const fs::path dir = test::scratch_dir("tum_round_trip");
  const Trajectory t = random_trajectory(300, 11);
  write_tum_trajectory(dir / "t.txt", t);
  const Trajectory back = read_tum_trajectory(dir / "t.txt");
  expect_poses_near(back, t, 1e-9);
  ASSERT_EQ(back.stamps_s.size(), t.stamps_s.size());
  for (std::size_t i = 0; i < t.size(); ++i) ASSERT_NEAR(back.stamps_s[i], t.stamps_s[i], 1e-9);
}

TEST(TumTrajectory, WriterRequiresStamps) {
  const fs::path dir = test::scratch_dir("tum_no_stamps");
  Trajectory t = random_trajectory(3, 5);
  t.stamps_s.clear();
  EXPECT_THROW(write_tum_trajectory(dir / "t.txt", t), std::invalid_argument);
  t.stamps_s = {1.0, 2.0};
  EXPECT_THROW(write_tum_trajectory(dir / "t.txt", t), std::invalid_argument);
}

TEST(TrajectoryFormat, DetectsByColumnCount) {
  EXPECT_EQ(detect_trajectory_format(trajectories_dir() / "KITTI_00_gt.txt"), TrajectoryFormat::Kitti);
  EXPECT_EQ(detect_trajectory_format(trajectories_dir() / "fr2_desk_groundtruth.txt"), TrajectoryFormat::Tum);
  EXPECT_EQ(detect_trajectory_format(trajectories_dir() / "fr2_desk_ORB.txt"), TrajectoryFormat::Tum);
  const fs::path dir = test::scratch_dir("detect_format");
  expect_error<FormatError>([&] { detect_trajectory_format(write_file(dir, "a.txt", "# x\n1 2 3 4 5\n")); },
                            {"line 2", "found 5"});
  expect_error<FormatError>([&] { detect_trajectory_format(write_file(dir, "b.txt", "\n# x\n")); },
                            {"no data line"});
}

TEST(Times, ReadWriteRoundTripAndErrors) {
  const fs::path dir = test::scratch_dir("times");
  const std::vector<double> stamps = {0.0, 0.1037359, 1.0 / 3.0, 1311868163.8697};
  write_times(dir / "t.txt", stamps);
  EXPECT_EQ(read_times(dir / "t.txt"), stamps);
  const std::vector<double> kitti = read_times(test::data_dir() / "kitti/sequences/00/times.txt");
  ASSERT_EQ(kitti.size(), 10u);
  EXPECT_NEAR(kitti[1], 0.1037359, 1e-12);
  expect_error<FormatError>([&] { read_times(write_file(dir, "a.txt", "1\n\n2\n")); },
                            {"line 2", "blank line"});
  expect_error<FormatError>([&] { read_times(write_file(dir, "b.txt", "1\n2 3\n")); },
                            {"line 2", "expected 1 column, found 2"});
  expect_error<FormatError>([&] { read_times(write_file(dir, "c.txt", "1\n-inf\n")); }, {"line 2", "'-inf'"});
  EXPECT_THROW(write_times(dir / "d.txt", {1.0, std::nan("")}), std::invalid_argument);
}

}  // namespace
}  // namespace arbor::io
