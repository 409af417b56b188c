// Directory-of-scans sequences, natural file-name order and format dispatch by extension.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "arbor/io/error.hpp"
#include "arbor/io/natural_sort.hpp"
#include "arbor/io/point_cloud_io.hpp"
#include "arbor/io/scan_sequence.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using arbor::PointCloud;
using arbor::io::FileError;
using arbor::io::FormatError;
using arbor::io::natural_less;
using arbor::io::ScanSequence;

void expect_contains(const std::string& text, const std::string& fragment) {
  EXPECT_NE(text.find(fragment), std::string::npos) << "no '" << fragment << "' in: " << text;
}

template <typename Error>
std::string sequence_error(const fs::path& dir) {
  try {
    ScanSequence sequence(dir);
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return "";
  }
  ADD_FAILURE() << "nothing was thrown for " << dir;
  return "";
}

// A small cloud whose first x tells which scan it is.
PointCloud tagged_cloud(float tag) {
  PointCloud cloud;
  for (int i = 0; i < 5; ++i) cloud.points.emplace_back(tag, static_cast<float>(i), 1.0f);
  cloud.intensity.assign(5, 0.5f);
  return cloud;
}

TEST(NaturalSort, NumbersCompareByValue) {
  EXPECT_TRUE(natural_less("scan2", "scan10"));
  EXPECT_FALSE(natural_less("scan10", "scan2"));
  EXPECT_TRUE(natural_less("scan002", "scan10"));
  EXPECT_TRUE(natural_less("000009.bin", "000010.bin"));
  EXPECT_TRUE(natural_less("x1y9", "x1y10"));
  EXPECT_FALSE(natural_less("f123456789012345678901234567890", "f99"));  // longer than any integer type
  EXPECT_TRUE(natural_less("a", "B"));                                   // case-insensitive first
  EXPECT_TRUE(natural_less("A", "a"));                                   // then plain
  EXPECT_FALSE(natural_less("a", "A"));
  EXPECT_TRUE(natural_less("scan01", "scan1"));  // same value: plain comparison decides
  EXPECT_FALSE(natural_less("scan1", "scan01"));
  EXPECT_FALSE(natural_less("scan1", "scan1"));
  EXPECT_TRUE(natural_less("scan", "scan0"));
}

TEST(NaturalSort, IsAStrictWeakOrderThatSortsScanNames) {
  std::vector<std::string> names = {"scan10.pcd", "scan2.pcd", "Scan3.pcd",  "scan1.pcd",
                                    "scan02.pcd", "scan.pcd",  "scan_1.pcd", "scan-1.pcd",
                                    "10",         "9",         "09",         "a10b",
                                    "a10B",       "a9b",       "",           "z"};
  for (const std::string& a : names) {
    EXPECT_FALSE(natural_less(a, a)) << a;
    for (const std::string& b : names) {
      EXPECT_FALSE(natural_less(a, b) && natural_less(b, a)) << a << " " << b;
      for (const std::string& c : names) {
        if (natural_less(a, b) && natural_less(b, c)) {
          EXPECT_TRUE(natural_less(a, c)) << a << " " << b << " " << c;
        }
      }
    }
  }
  std::vector<std::string> scans = {"scan10.pcd", "scan2.pcd", "Scan3.pcd", "scan1.pcd"};
  std::sort(scans.begin(), scans.end(), natural_less);
  EXPECT_EQ(scans, (std::vector<std::string>{"scan1.pcd", "scan2.pcd", "Scan3.pcd", "scan10.pcd"}));
}

TEST(PointCloudIo, DispatchesByExtensionCaseInsensitively) {
  const fs::path dir = arbor::test::scratch_dir("point_cloud_io_dispatch");
  const PointCloud cloud = tagged_cloud(2.5f);
  for (const char* name : {"a.bin", "b.BIN", "c.ply", "d.Ply", "e.pcd", "f.PCD"}) {
    arbor::io::write_point_cloud(dir / name, cloud);
    const PointCloud back = arbor::io::read_point_cloud(dir / name);
    EXPECT_EQ(back.points, cloud.points) << name;
    EXPECT_EQ(back.intensity, cloud.intensity) << name;
  }
  // The bytes really are the named format.
  EXPECT_EQ(fs::file_size(dir / "a.bin"), 5u * 16u);
  EXPECT_EQ(arbor::io::read_point_cloud(dir / "c.ply").size(), 5u);
  std::ifstream ply(dir / "d.Ply");
  std::string magic;
  std::getline(ply, magic);
  EXPECT_EQ(magic, "ply");
}

TEST(PointCloudIo, UnknownExtensionIsFormatError) {
  const fs::path dir = arbor::test::scratch_dir("point_cloud_io_unknown");
  arbor::test::write_text(dir / "scan.xyz", "1 2 3\n");
  for (const fs::path& file : {dir / "scan.xyz", dir / "scan"}) {
    try {
      arbor::io::read_point_cloud(file);
      ADD_FAILURE() << "no exception for " << file;
    } catch (const FormatError& e) {
      expect_contains(e.what(), file.string());
      expect_contains(e.what(), "expected .bin (KITTI), .pcd or .ply");
    }
  }
  EXPECT_THROW(arbor::io::write_point_cloud(dir / "out.las", tagged_cloud(0)), FormatError);
  EXPECT_FALSE(fs::exists(dir / "out.las"));
}

TEST(ScanSequence, KittiSequence00) {
  const fs::path dir = arbor::test::data_dir() / "kitti/sequences/00";
  const ScanSequence sequence(dir);
  ASSERT_EQ(sequence.size(), 10u);
  EXPECT_TRUE(sequence.has_times());
  EXPECT_EQ(sequence.root(), dir);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(sequence.path(i).filename().string(), "00000" + std::to_string(i) + ".bin");
    EXPECT_EQ(sequence.path(i).parent_path().filename(), "velodyne");
  }
  EXPECT_DOUBLE_EQ(sequence.stamp_s(0), 0.0);
  EXPECT_DOUBLE_EQ(sequence.stamp_s(1), 0.1037359);
  for (std::size_t i = 1; i < 10; ++i) EXPECT_GT(sequence.stamp_s(i), sequence.stamp_s(i - 1));
  const PointCloud scan = sequence.read(3);
  EXPECT_GT(scan.size(), 100000u);
  EXPECT_DOUBLE_EQ(scan.stamp_s, sequence.stamp_s(3));
  EXPECT_THROW(sequence.path(10), std::out_of_range);
  EXPECT_THROW(sequence.stamp_s(10), std::out_of_range);
  EXPECT_THROW(sequence.read(10), std::out_of_range);
}

TEST(ScanSequence, BinDirectoryInNaturalOrderWithoutTimes) {
  const fs::path dir = arbor::test::scratch_dir("scan_sequence_bin");
  for (int n : {10, 1, 2}) arbor::io::write_point_cloud(dir / (std::to_string(n) + ".bin"), tagged_cloud(n));
  arbor::test::write_text(dir / "README.txt", "not a scan\n");
  const ScanSequence sequence(dir);
  ASSERT_EQ(sequence.size(), 3u);
  EXPECT_FALSE(sequence.has_times());
  const float expected_tags[] = {1, 2, 10};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(sequence.stamp_s(i), 0.1 * static_cast<double>(i));
    const PointCloud scan = sequence.read(i);
    EXPECT_EQ(scan.points[0].x(), expected_tags[i]);
    EXPECT_DOUBLE_EQ(scan.stamp_s, 0.1 * static_cast<double>(i));
  }
}

TEST(ScanSequence, PcdDirectoryWithTimesInside) {
  const fs::path dir = arbor::test::scratch_dir("scan_sequence_pcd");
  for (int n : {2, 10, 1})
    arbor::io::write_point_cloud(dir / ("scan" + std::to_string(n) + ".pcd"), tagged_cloud(n));
  arbor::test::write_text(dir / "times.txt", "100.5\n100.6\n100.75\n");
  const ScanSequence sequence(dir);
  ASSERT_EQ(sequence.size(), 3u);
  EXPECT_TRUE(sequence.has_times());
  EXPECT_EQ(sequence.path(0).filename(), "scan1.pcd");
  EXPECT_EQ(sequence.path(1).filename(), "scan2.pcd");
  EXPECT_EQ(sequence.path(2).filename(), "scan10.pcd");
  EXPECT_DOUBLE_EQ(sequence.stamp_s(2), 100.75);
  const PointCloud scan = sequence.read(2);
  EXPECT_EQ(scan.points[0].x(), 10.0f);
  EXPECT_DOUBLE_EQ(scan.stamp_s, 100.75);
}

// What `arbor simulate --format pcd|both` writes: pcd/ and/or velodyne/ beside times.txt. The PCD
// scans carry ring and per-point times (for deskewing), so they are preferred.
TEST(ScanSequence, SimulatorLayoutPrefersPcdOverVelodyne) {
  const fs::path dir = arbor::test::scratch_dir("scan_sequence_sim");
  fs::create_directories(dir / "pcd");
  fs::create_directories(dir / "velodyne");
  for (int n : {0, 1}) {
    arbor::io::write_point_cloud(dir / "pcd" / (std::to_string(n) + ".pcd"), tagged_cloud(n + 20));
    arbor::io::write_point_cloud(dir / "velodyne" / (std::to_string(n) + ".bin"), tagged_cloud(n + 40));
  }
  arbor::test::write_text(dir / "times.txt", "0\n0.1\n");
  const ScanSequence both(dir);
  ASSERT_EQ(both.size(), 2u);
  EXPECT_EQ(both.path(1).extension(), ".pcd");
  EXPECT_EQ(both.read(1).points[0].x(), 21.0f);
  fs::remove_all(dir / "pcd");
  const ScanSequence bin_only(dir);
  EXPECT_EQ(bin_only.read(1).points[0].x(), 41.0f);
}

TEST(ScanSequence, BadTimesFileNamesItAndTheProblem) {
  const fs::path dir = arbor::test::scratch_dir("scan_sequence_times");
  for (int n : {1, 2, 3}) arbor::io::write_point_cloud(dir / (std::to_string(n) + ".ply"), tagged_cloud(n));
  arbor::test::write_text(dir / "times.txt", "0.0\n0.1\n");
  std::string message = sequence_error<FormatError>(dir);
  expect_contains(message, (dir / "times.txt").string());
  expect_contains(message, "has 2 time stamps");
  expect_contains(message, "has 3 scans");
  arbor::test::write_text(dir / "times.txt", "0.0\nabc\n0.2\n");
  message = sequence_error<FormatError>(dir);
  expect_contains(message, (dir / "times.txt").string());
  expect_contains(message, "line 2:");
  arbor::test::write_text(dir / "times.txt", "0.0\n\n0.1\n0.2\n");
  expect_contains(sequence_error<FormatError>(dir), "line 2:");
  arbor::test::write_text(dir / "times.txt", "0.0\n0.2\n0.1\n");  // time running backwards
  message = sequence_error<FormatError>(dir);
  expect_contains(message, "line 3:");
  expect_contains(message, "before the previous one");
}

TEST(ScanSequence, EmptyMissingAndMixedDirectories) {
  const fs::path empty = arbor::test::scratch_dir("scan_sequence_empty");
  expect_contains(sequence_error<FileError>(empty), empty.string());
  arbor::test::write_text(empty / "notes.txt", "x");
  arbor::test::write_text(empty / "times.txt", "0.0\n");
  expect_contains(sequence_error<FileError>(empty), "no scans");
  expect_contains(sequence_error<FileError>(empty / "missing"), (empty / "missing").string());
  expect_contains(sequence_error<FileError>(empty / "notes.txt"), "not a directory");

  const fs::path kitti = arbor::test::scratch_dir("scan_sequence_empty_velodyne");
  fs::create_directories(kitti / "velodyne");
  expect_contains(sequence_error<FileError>(kitti), (kitti / "velodyne").string());

  const fs::path mixed = arbor::test::scratch_dir("scan_sequence_mixed");
  arbor::io::write_point_cloud(mixed / "1.bin", tagged_cloud(1));
  arbor::io::write_point_cloud(mixed / "2.bin", tagged_cloud(2));
  arbor::io::write_point_cloud(mixed / "3.PLY", tagged_cloud(3));
  const std::string message = sequence_error<FormatError>(mixed);
  expect_contains(message, mixed.string());
  expect_contains(message, "2 .bin");
  expect_contains(message, "1 .ply");
}

}  // namespace
