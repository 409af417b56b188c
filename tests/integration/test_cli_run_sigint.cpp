// Ctrl-C during `arbor run`: the run stops after the current scan, still writes every output for
// the scans it processed (summary.json says so), and exits 130.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "arbor/io/pcd.hpp"
#include "arbor/io/trajectory_io.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

// 3 s of simulated scans repeated into a 60 s plain scan directory (600 scans): long enough that a
// run is still going after a few seconds, quick to make. The motion jumps back at each repeat,
// which does not matter here.
fs::path long_sequence(const fs::path& root) {
  const fs::path rec = root / "rec";
  const auto r = test::run_command(test::arbor_binary() +
                                   " simulate --route short --duration 3 --no-world --out " + rec.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const fs::path seq = root / "seq";
  fs::create_directories(seq);
  std::vector<double> stamps;
  for (std::size_t k = 0; k < 600; ++k) {
    char src[32], dst[32];
    std::snprintf(src, sizeof src, "%06zu.bin", k % 30);
    std::snprintf(dst, sizeof dst, "%06zu.bin", k);
    fs::create_symlink(rec / "velodyne" / src, seq / dst);
    stamps.push_back(0.1 * static_cast<double>(k));
  }
  io::write_times(seq / "times.txt", stamps);
  return seq;
}

TEST(CliRunSigint, FirstSigintStopsAfterTheScanAndWritesEverything) {
  const fs::path root = test::scratch_dir("cli_run_sigint");
  const fs::path seq = long_sequence(root);
  const fs::path out = root / "out";
  const std::string binary = test::arbor_binary();
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(binary.c_str(), binary.c_str(), "run", seq.c_str(), "--mode", "loam", "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  std::this_thread::sleep_for(std::chrono::seconds(3));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130);

  std::ifstream in(out / "summary.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_TRUE(s["interrupted"].get<bool>());
  const std::size_t frames = s["frames"].get<std::size_t>();
  EXPECT_GT(frames, 0u);
  EXPECT_LT(frames, 600u);
  EXPECT_EQ(io::read_kitti_trajectory(out / "trajectory.txt").size(), frames);
  EXPECT_EQ(io::read_tum_trajectory(out / "trajectory_tum.txt").size(), frames);
  EXPECT_GT(io::read_pcd(out / "map.pcd").size(), 1000u);
  for (const char* f : {"odometry.txt", "map.ply", "graph.g2o", "loops.csv", "config.yaml"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  for (const auto& e : fs::directory_iterator(out))  // no temporary left behind
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace arbor
