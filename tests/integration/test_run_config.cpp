// `arbor run --config`: the run writes the config it used (config.yaml) and reads back to the same
// config; --sensor overrides the file's sensor; a bad config fails with one line before writing.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "arbor/io/frontend_yaml.hpp"
#include "arbor/io/sensor_yaml.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

std::string join(const std::vector<std::string>& keys) {
  std::string s;
  for (const std::string& k : keys) s += k + " ";
  return s;
}

fs::path kitti05() { return test::data_dir() / "kitti/sequences/05"; }

const char* const kTunedConfig =
    "sensor: hdl-64e\n"
    "deskew: false\n"
    "ground:\n"
    "  max_angle_deg: 11\n"
    "mapping:\n"
    "  lm:\n"
    "    max_iterations: 20\n"
    "  local_map:\n"
    "    max_keyframes: 30\n";

struct TunedRun {
  fs::path config, out;
  test::CommandResult result;
};

/// `arbor run` on KITTI 05 with kTunedConfig and `args`, in a fresh directory named `name`.
TunedRun run_tuned(const std::string& name, const std::string& args) {
  const fs::path dir = test::scratch_dir(name);
  TunedRun run{dir / "tuned.yaml", dir / "run", {}};
  test::write_text(run.config, kTunedConfig);
  run.result = test::run_command(test::arbor_binary() + " run " + kitti05().string() + " --config " +
                                 run.config.string() + " " + args + " --out " + run.out.string());
  return run;
}

TEST(CliRunConfig, RunWritesTheConfigItRanWith) {
  const TunedRun run = run_tuned("cli_run_config", "--max-frames 2");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  ASSERT_TRUE(fs::exists(run.out / "summary.json"));
  ASSERT_TRUE(fs::exists(run.out / "config.yaml"));
  const frontend::LidarFrontendConfig written = io::read_frontend_config(run.out / "config.yaml");
  EXPECT_EQ(join(io::frontend_config_differences(written, io::read_frontend_config(run.config))), "");
  EXPECT_EQ(written.mapping.lm.max_iterations, 20);
  EXPECT_EQ(written.sensor.name, "hdl-64e");
}

TEST(CliRunConfig, ExplicitSensorOverridesTheFilesSensorOnly) {
  const TunedRun run = run_tuned("cli_run_config_sensor", "--sensor os1-64 --max-frames 1");
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  frontend::LidarFrontendConfig expected = io::read_frontend_config(run.config);
  expected.sensor = frontend::sensor_preset("os1-64");
  const frontend::LidarFrontendConfig written = io::read_frontend_config(run.out / "config.yaml");
  EXPECT_EQ(join(io::frontend_config_differences(written, expected)), "");
}

TEST(CliRunConfig, WithoutConfigTheDefaultsAreWritten) {
  const fs::path out = test::scratch_dir("cli_run_config_defaults") / "run";
  const auto r = test::run_command(test::arbor_binary() + " run " + kitti05().string() +
                                   " --sensor hdl-64e --max-frames 1 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  frontend::LidarFrontendConfig expected;
  expected.sensor = frontend::sensor_preset("hdl-64e");
  EXPECT_EQ(join(io::frontend_config_differences(io::read_frontend_config(out / "config.yaml"), expected)),
            "");
}

TEST(CliRunConfig, BadConfigFailsWithOneLineAndWritesNothing) {
  const fs::path dir = test::scratch_dir("cli_run_config_bad");
  struct Case {
    std::string text, key;
  };
  const std::vector<Case> cases{
      {"mapping:\n  lm:\n    max_iterations: 0\n", "key mapping.lm.max_iterations (line 3)"},
      {"ground:\n  max_angel_deg: 11\n", "key ground.max_angel_deg (line 2)"},
      {"deskew: true\ndeskew: false\n", "key deskew (line 2)"},
      {"sensor: no_such_sensor.yaml\n", "key sensor (line 1)"}};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const fs::path config = dir / ("bad" + std::to_string(i) + ".yaml");
    test::write_text(config, cases[i].text);
    const fs::path out = dir / ("run" + std::to_string(i));
    const auto r = test::run_command(test::arbor_binary() + " run " + kitti05().string() + " --config " +
                                     config.string() + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_CONTAINS(r.err, config.string() + ": " + cases[i].key);
    EXPECT_FALSE(fs::exists(out)) << "nothing is written for a bad config";
  }
  const fs::path out = dir / "run_missing";
  const auto r = test::run_command(test::arbor_binary() + " run " + kitti05().string() + " --config " +
                                   (dir / "absent.yaml").string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_CONTAINS(r.err, "absent.yaml");
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace arbor
