// `arbor run --frontend dense` end to end on a real recording that no beam table fits: the Luminar
// bag (35,707 points a cloud, no preset for it), which the LeGO front end skips scan by scan.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "arbor/io/trajectory_io.hpp"
#include "cli_expect.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

TEST(CliRunDense, ALidarWithNoBeamTableRunsEndToEnd) {
  const auto dir = test::scratch_dir("cli_run_dense");
  const std::string bag = (test::data_dir() / "rosbag" / "luminar_pointcloud2.bag").string();
  const auto lego =
      test::run_command(test::arbor_binary() + " run " + bag + " --out " + (dir / "lego").string());
  EXPECT_EQ(lego.exit_code, 2);  // every cloud is "another sensor's" for the LeGO front end
  EXPECT_NE(lego.err.find("no usable scan"), std::string::npos) << lego.err;

  const auto out = dir / "dense";
  const auto r =
      test::run_command(test::arbor_binary() + " run " + bag + " --frontend dense --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Trajectory t = io::read_tum_trajectory(out / "trajectory_tum.txt");
  ASSERT_EQ(t.size(), 5u);
  std::ifstream in(out / "summary.json");
  const auto s = nlohmann::json::parse(in);
  EXPECT_EQ(s["frontend"], "dense");
  EXPECT_EQ(s["skipped"]["total"], 0);
  EXPECT_EQ(s["predicted_only"], 0);
  // A truck at highway speed: 2.1-3.2 m from one cloud to the next (0.1 s) as measured; none stood
  // still or jumped.
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double step = (t.poses[k].translation() - t.poses[k - 1].translation()).norm();
    EXPECT_GT(step, 1.0) << k;
    EXPECT_LT(step, 5.0) << k;
  }
  // The front end is written into the run's config, which reads back to the same run.
  std::ifstream cfg(out / "config.yaml");
  const std::string text((std::istreambuf_iterator<char>(cfg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("frontend: dense"), std::string::npos);
}

}  // namespace
}  // namespace arbor
