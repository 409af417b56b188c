// `arbor info` reads every format fully, so it is where each reader's bad-input behaviour is seen from
// the command line: one line naming the file and the problem, a non-zero exit, nothing on stdout.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_support.hpp"

namespace arbor {
namespace {

using test::count_lines;

struct BadFile {
  std::string name;
  std::string content;
  std::string expected;  ///< a fragment the error line must contain (the position)
  std::string extra_flags;
};

TEST(CliInfo, EveryReaderRejectsACorruptFileWithOneLine) {
  const auto dir = test::scratch_dir("cli_info_bad");
  const std::vector<BadFile> cases = {
      {"scan.bin", std::string(17, '\0'), "17", ""},
      {"scan.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA "
       "binary\n" +
           std::string(12, '\0'),
       "byte", ""},
      {"header.pcd",
       "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n0 0 0\n", "line 3",
       ""},
      {"scan.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nend_header\n",
       "line", ""},
      {"traj.tum", "# t x y z qx qy qz qw\n0 0 0 0 0 0 0 1\n1 0 0 0 0 0 1\n", "line 3", ""},
      {"traj.kitti", "1 0 0 0 0 1 0 0 0 0 1 nan\n", "line 1", ""},
      {"gnss.csv", "t,lat,lon,alt\n0,37.0,117.9,10\n1,137.0,117.9,10\n", "line 3", "--kind gnss"},
  };
  for (const auto& c : cases) {
    const auto file = dir / c.name;
    test::write_text(file, c.content);
    const auto r = test::run_command(test::arbor_binary() + " info " + c.extra_flags + " " + file.string());
    EXPECT_NE(r.exit_code, 0) << c.name;
    EXPECT_EQ(count_lines(r.err), 1u) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.name), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.name << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.name << ": " << r.out;
  }
}

TEST(CliInfo, ScanDirectoryWithWrongTimesCountIsRejected) {
  const auto dir = test::scratch_dir("cli_info_seq");
  for (const char* n : {"0.bin", "1.bin", "2.bin"}) test::write_text(dir / n, std::string(32, '\0'));
  test::write_text(dir / "times.txt", "0.0\n0.1\n");
  const auto r = test::run_command(test::arbor_binary() + " info " + dir.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("times.txt"), std::string::npos) << r.err;
}

TEST(CliInfo, DescribesRealKittiScan) {
  const auto r = test::run_command(test::arbor_binary() + " info " +
                                   (test::data_dir() / "kitti/sequences/07/velodyne/000000.bin").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("points "), std::string::npos);
  EXPECT_NE(r.out.find("intensity"), std::string::npos);
}

}  // namespace
}  // namespace arbor
