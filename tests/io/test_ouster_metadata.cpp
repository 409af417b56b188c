// Ouster sensor metadata, on the real files of ../shared/data/ouster/ (firmware 2.1.2 in the legacy
// and the current layout, a 128-beam sensor on firmware 3.0.1, and a malformed file the Ouster SDK's
// own tests refuse), and on broken copies of them.
#include "arbor/io/ouster_metadata.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include "arbor/io/error.hpp"
#include "arbor/io/sensor_yaml.hpp"
#include "test_support.hpp"

namespace arbor::io {
namespace {

std::filesystem::path ouster_file(const std::string& name) { return test::data_dir() / "ouster" / name; }

std::string text_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The FormatError message of reading `text` as a metadata file, or "" when it reads.
std::string error_of(const std::string& text) {
  const auto file = test::scratch_dir("ouster_metadata_bad") / "meta.json";
  test::write_text(file, text);
  try {
    read_ouster_metadata(file);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(OusterMetadata, TheLegacyAndTheCurrentLayoutOfOneSensorReadTheSame) {
  const OusterMetadata current = read_ouster_metadata(ouster_file("2_1_2_os1-991913000010-64.json"));
  const OusterMetadata legacy = read_ouster_metadata(ouster_file("2_1_2_os1-991913000010-64_legacy.json"));
  EXPECT_FALSE(current.legacy_layout);
  EXPECT_TRUE(legacy.legacy_layout);
  for (const OusterMetadata* m : {&current, &legacy}) {
    EXPECT_EQ(m->product_line, "OS-1-64");
    EXPECT_EQ(m->columns, 1024);
    EXPECT_EQ(m->rate_hz, 10);
    ASSERT_EQ(m->altitude_deg.size(), 64u);
    EXPECT_DOUBLE_EQ(m->altitude_deg.front(), 16.729);  // beam 0 is the highest
    EXPECT_DOUBLE_EQ(*std::min_element(m->altitude_deg.begin(), m->altitude_deg.end()), -16.679);
    EXPECT_EQ(m->azimuth_deg.size(), 64u);
    EXPECT_DOUBLE_EQ(m->azimuth_deg.front(), 3.073);
    EXPECT_DOUBLE_EQ(m->beam_origin_offset_mm, 12.163);
    EXPECT_DOUBLE_EQ(m->imu_to_sensor(0, 3), 6.253);
    EXPECT_DOUBLE_EQ(m->imu_to_sensor(1, 3), -11.775);
    EXPECT_DOUBLE_EQ(m->lidar_to_sensor(2, 3), 36.18);
    EXPECT_DOUBLE_EQ(m->lidar_to_sensor(0, 0), -1.0);
  }
  EXPECT_EQ(current.altitude_deg, legacy.altitude_deg);
  EXPECT_EQ(current.serial, "991913000010");
  EXPECT_EQ(legacy.serial, "991913000010");
  EXPECT_EQ(current.firmware, "v2.1.2");

  const frontend::SensorConfig a = sensor_from_ouster(current, "a"), b = sensor_from_ouster(legacy, "a");
  EXPECT_EQ(sensor_config_differences(a, b), std::vector<std::string>{});
  ASSERT_EQ(a.rows(), 64);
  EXPECT_FLOAT_EQ(a.elevation_deg.front(), -16.679f);  // ring 0 = lowest
  EXPECT_FLOAT_EQ(a.elevation_deg.back(), 16.729f);
  EXPECT_TRUE(std::is_sorted(a.elevation_deg.begin(), a.elevation_deg.end()));
  EXPECT_EQ(a.columns, 1024);
  EXPECT_FLOAT_EQ(a.rate_hz, 10.0f);
  EXPECT_FLOAT_EQ(a.max_range_m, 120.0f);
  EXPECT_FALSE(a.use_ring_field);  // an Ouster driver's ring counts from the top
  EXPECT_EQ(a.ground_rows, 26);    // the beams at or below -3 deg
}

TEST(OusterMetadata, A128BeamSensorOnFirmware3) {
  const OusterMetadata m = read_ouster_metadata(ouster_file("3_0_1_os-122246000293-128.json"));
  EXPECT_EQ(m.product_line, "OS-1-128");
  EXPECT_EQ(m.altitude_deg.size(), 128u);
  EXPECT_EQ(m.columns, 1024);
  const frontend::SensorConfig s = load_sensor(ouster_file("3_0_1_os-122246000293-128.json").string());
  EXPECT_EQ(s.name, "3_0_1_os-122246000293-128");
  EXPECT_EQ(s.rows(), 128);
  EXPECT_FLOAT_EQ(s.elevation_deg.front(), -21.95f);
  EXPECT_FLOAT_EQ(s.elevation_deg.back(), 20.47f);
}

TEST(OusterMetadata, AMalformedFileIsRefusedInOneLine) {
  try {
    read_ouster_metadata(ouster_file("incomplete_no_sensor_info_nonlegacy.json"));
    FAIL() << "read";
  } catch (const FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("incomplete_no_sensor_info_nonlegacy.json: key sensor_info: missing"),
              std::string::npos)
        << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_THROW(read_ouster_metadata(ouster_file("no_such_file.json")), FileError);

  const std::string good = text_of(ouster_file("2_1_2_os1-991913000010-64_legacy.json"));
  EXPECT_EQ(error_of(good), "");
  // A broken copy each, and what its one line must say.
  const std::pair<std::string, std::string> cases[] = {
      {good.substr(0, good.size() / 2), "not JSON"},
      {"[1, 2]", "the top level is not an object"},
      {"{\"x\": 1}", "neither beam_altitude_angles"},
      {replaced(good, "\"1024x10\"", "\"1024x7\""), "key lidar_mode: \"1024x7\": the rate"},
      {replaced(good, "\"1024x10\"", "\"fast\""), "is not a lidar mode"},
      {replaced(good, "\"1024x10\"", "1024"), "key lidar_mode: must be a string"},
      {replaced(good, "16.729", "16.118"), "two beams at the same altitude"},
      {replaced(good, "16.729,", ""), "63 beams, but data_format.pixels_per_column is 64"},
      {replaced(good, "16.729", "\"up\""), "must hold finite numbers only"},
      {replaced(good, "\"prod_line\"", "\"product\""), "key prod_line: missing"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string what = error_of(text);
    EXPECT_NE(what.find(expected), std::string::npos) << "expected \"" << expected << "\", got: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace arbor::io
