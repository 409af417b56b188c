// `--sensor-metadata ouster.json` on `arbor run`: the sensor read from Ouster's metadata into the
// run (and its config.yaml); a malformed file is one line and exit 2, before anything is written.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <string>

#include "test_support.hpp"

namespace arbor {
namespace {

namespace fs = std::filesystem;

TEST(CliSensorMetadata, TheRunTakesItsSensorFromOustersMetadata) {
  const auto dir = test::scratch_dir("cli_sensor_metadata");
  const std::string bag = (test::data_dir() / "rosbag" / "luminar_pointcloud2.bag").string();
  const std::string meta = (test::data_dir() / "ouster" / "2_1_2_os1-991913000010-64.json").string();
  const auto out = dir / "run";
  const auto r = test::run_command(test::arbor_binary() + " run " + bag +
                                   " --frontend dense --sensor-metadata " + meta + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream cfg(out / "config.yaml");
  const std::string text((std::istreambuf_iterator<char>(cfg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("2_1_2_os1-991913000010-64"), std::string::npos) << text.substr(0, 400);
  EXPECT_NE(text.find("16.729"), std::string::npos);   // its top beam
  EXPECT_NE(text.find("-16.679"), std::string::npos);  // its bottom one

  const std::string bad = (test::data_dir() / "ouster" / "incomplete_no_sensor_info_nonlegacy.json").string();
  const auto refused = test::run_command(test::arbor_binary() + " run " + bag + " --sensor-metadata " + bad +
                                         " --out " + (dir / "refused").string());
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("incomplete_no_sensor_info_nonlegacy.json: key sensor_info: missing"),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  EXPECT_FALSE(fs::exists(dir / "refused"));

  const auto both =
      test::run_command(test::arbor_binary() + " run " + bag + " --sensor os1-64 --sensor-metadata " + meta +
                        " --out " + (dir / "both").string());
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.err.find("excludes"), std::string::npos) << both.err;
}

}  // namespace
}  // namespace arbor
