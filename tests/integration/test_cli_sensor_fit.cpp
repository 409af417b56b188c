// `arbor sensor fit` end to end: a recording's own scans give a sensor file that `arbor run` then
// takes with --sensor, and every scan fits it; a cloud of no spinning LiDAR is said to fit poorly.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "arbor/io/sensor_yaml.hpp"
#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

TEST(CliSensorFit, AFittedSensorFileRunsTheRecordingItCameFrom) {
  const auto dir = test::scratch_dir("cli_sensor_fit");
  const auto rec = dir / "rec";
  const auto sim = test::run_command(test::arbor_binary() +
                                     " simulate --route short --duration 2 --sensor vlp-16 "
                                     "--format pcd --no-world --out " +
                                     rec.string());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const auto sensor = dir / "my-lidar.yaml";
  const auto fit =
      test::run_command(test::arbor_binary() + " sensor fit " + rec.string() + " --out " + sensor.string());
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  EXPECT_NE(fit.out.find("beams: 16"), std::string::npos) << fit.out;
  EXPECT_NE(fit.out.find("rate: 10.0 Hz"), std::string::npos) << fit.out;
  const frontend::SensorConfig s = io::load_sensor(sensor.string());
  EXPECT_EQ(s.name, "my-lidar");
  EXPECT_EQ(s.rows(), 16);
  EXPECT_EQ(s.columns, frontend::sensor_preset("vlp-16").columns);

  const auto run = test::run_command(test::arbor_binary() + " run " + rec.string() + " --sensor " +
                                     sensor.string() + " --out " + (dir / "run").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  std::ifstream in(dir / "run" / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["skipped"]["total"], 0) << summary.dump();

  const std::string bag = (test::data_dir() / "rosbag" / "luminar_pointcloud2.bag").string();
  const auto poor = test::run_command(test::arbor_binary() + " sensor fit " + bag);
  ASSERT_EQ(poor.exit_code, 0) << poor.err;
  EXPECT_NE(poor.out.find("a poor fit"), std::string::npos) << poor.out;
  EXPECT_NE(poor.out.find("--frontend dense"), std::string::npos) << poor.out;
  const auto missing = test::run_command(test::arbor_binary() + " sensor fit " + (dir / "nothing").string());
  EXPECT_NE(missing.exit_code, 0);
}

// `--sensor auto` fits the sensor at the start of a run and writes it into the run's config.yaml;
// on the Luminar bag, which fits no beam table, the run takes the dense front end and ends.
TEST(CliSensorFit, SensorAutoFitsAtTheStartOfARun) {
  const auto dir = test::scratch_dir("cli_sensor_auto");
  const std::string bag = (test::data_dir() / "rosbag" / "luminar_pointcloud2.bag").string();
  const auto r = test::run_command(test::arbor_binary() + " run " + bag + " --sensor auto --out " +
                                   (dir / "luminar").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("sensor auto: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the dense front end"), std::string::npos) << r.out;
  std::ifstream in(dir / "luminar" / "summary.json");
  const auto summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["frames"], 5);
  EXPECT_EQ(summary["frontend"], "dense");
  std::ifstream cfg(dir / "luminar" / "config.yaml");
  const std::string text((std::istreambuf_iterator<char>(cfg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("name: \"auto\""), std::string::npos) << text.substr(0, 300);

  // The same from a config file's `sensor: auto`; the run's config.yaml then holds the fit, which
  // runs the recording again as it is.
  const auto cfg_file = dir / "auto.yaml";
  test::write_text(cfg_file, "sensor: auto\nfrontend: dense\n");
  const auto from_file = test::run_command(test::arbor_binary() + " run " + bag + " --config " +
                                           cfg_file.string() + " --out " + (dir / "from_file").string());
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;
  EXPECT_NE(from_file.out.find("sensor auto: "), std::string::npos) << from_file.out;
  const auto again =
      test::run_command(test::arbor_binary() + " run " + bag + " --config " +
                        (dir / "from_file" / "config.yaml").string() + " --out " + (dir / "again").string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.out.find("sensor auto: "), std::string::npos) << again.out;  // no second fit
}

}  // namespace
}  // namespace arbor
