// Sensor files: the shipped presets, round trips, preset overrides, and errors that name the key
// and the line.
#include <gtest/gtest.h>

#include <string>

#include "arbor/io/error.hpp"
#include "arbor/io/sensor_yaml.hpp"
#include "test_support.hpp"

namespace arbor::io {
namespace {

std::filesystem::path sensors_dir() {
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "config" / "sensors";
}

using test::join;

/// what() of the ConfigError that reading `text` as a sensor file throws.
std::string config_error_of(const std::string& text, const std::string& file_name = "bad.yaml") {
  const auto file = test::scratch_dir("sensor_yaml_errors") / file_name;
  test::write_text(file, text);
  try {
    read_sensor_config(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no ConfigError>";
}

const std::string kTable = "elevation_deg: [-15, -5, 5, 15]\n";

TEST(SensorYaml, ShippedFilesEqualThePresets) {
  for (const std::string name : {"os1-64", "hdl-64e", "vlp-16"}) {
    const std::filesystem::path file = sensors_dir() / (name + ".yaml");
    ASSERT_TRUE(std::filesystem::exists(file)) << file;
    const frontend::SensorConfig from_file = read_sensor_config(file);
    const std::vector<std::string> diff = sensor_config_differences(from_file, frontend::sensor_preset(name));
    EXPECT_TRUE(diff.empty()) << name << ": " << join(diff);
    EXPECT_TRUE(sensor_config_differences(load_sensor(file.string()), load_sensor(name)).empty());
  }
  EXPECT_EQ(
      join(sensor_config_differences(frontend::sensor_preset("os1-64"), frontend::sensor_preset("os1-64"))),
      "");
  EXPECT_FALSE(sensor_config_differences(frontend::sensor_preset("os1-64"), frontend::sensor_preset("vlp-16"))
                   .empty());
}

TEST(SensorYaml, WrittenConfigReadsBackEqual) {
  frontend::SensorConfig c = frontend::sensor_preset("hdl-64e");
  c.name = "a \"quoted\" name\\ with: colon\tand tab";
  c.mount_pitch_deg = 1.2345678f;
  c.mount_roll_deg = -0.1f;
  c.use_ring_field = false;
  c.ground_rows = 64;
  c.elevation_deg.back() = 2.0208001f;
  const auto file = test::scratch_dir("sensor_yaml_roundtrip") / "sensor.yaml";
  write_sensor_config(file, c);
  const frontend::SensorConfig back = read_sensor_config(file);
  EXPECT_TRUE(sensor_config_differences(back, c).empty()) << join(sensor_config_differences(back, c));
  EXPECT_EQ(back.name, c.name);
}

TEST(SensorYaml, PresetFileOverridesItsKeys) {
  const auto file = test::scratch_dir("sensor_yaml_preset") / "kitti.yaml";
  test::write_text(file, "preset: hdl-64e\nground_rows: 40\nname: kitti\n");
  const frontend::SensorConfig c = read_sensor_config(file);
  EXPECT_EQ(join(sensor_config_differences(c, frontend::sensor_preset("hdl-64e"))), "name ground_rows ");
  EXPECT_EQ(c.ground_rows, 40);
  EXPECT_EQ(c.name, "kitti");
}

TEST(SensorYaml, FileWithoutPresetDefaultsTheRest) {
  const auto file = test::scratch_dir("sensor_yaml_minimal") / "four-beam.yaml";
  test::write_text(file, kTable + "columns: 360\nground_rows: 2\n");
  const frontend::SensorConfig c = read_sensor_config(file);
  EXPECT_EQ(c.name, "four-beam");
  EXPECT_EQ(c.columns, 360);
  EXPECT_EQ(c.rows(), 4);
  EXPECT_EQ(c.max_range_m, frontend::SensorConfig{}.max_range_m);
}

TEST(SensorYaml, MissingOrUnreadableFilesAreFileErrors) {
  const auto dir = test::scratch_dir("sensor_yaml_missing");
  EXPECT_THROW(read_sensor_config(dir / "nope.yaml"), FileError);
  EXPECT_THROW(read_sensor_config(dir), FileError);
  try {
    load_sensor("os1-256");
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_CONTAINS(e.what(), "not a sensor preset (os1-64, os1-64-2048, hdl-64e, vlp-16, os0-32,");
  }
}

TEST(SensorYaml, SyntaxErrorsAreFormatErrorsWithTheLine) {
  const auto file = test::scratch_dir("sensor_yaml_syntax") / "broken.yaml";
  test::write_text(file, "columns: 1024\nelevation_deg: [1, 2\nname: x\n");
  try {
    read_sensor_config(file);
    FAIL() << "no error";
  } catch (const FormatError& e) {
    EXPECT_CONTAINS(e.what(), "broken.yaml: line");
    EXPECT_CONTAINS(e.what(), "not valid YAML");
  }
}

TEST(SensorYaml, BadKeysAndValuesNameTheKeyAndLine) {
  EXPECT_CONTAINS(config_error_of(kTable + "colums: 1024\n"),
                  "bad.yaml: key colums (line 2): unknown key; expected one of: preset, name, columns");
  EXPECT_CONTAINS(config_error_of(kTable + "columns: 10.5\n"),
                  "key columns (line 2): expected an integer, got '10.5'");
  EXPECT_CONTAINS(config_error_of(kTable + "columns: 360\nrate_hz: .nan\n"),
                  "key rate_hz (line 3): expected a finite number");
  EXPECT_CONTAINS(config_error_of(kTable + "columns: 360\nuse_ring_field: yes please\n"),
                  "key use_ring_field (line 3): expected true or false");
  EXPECT_CONTAINS(config_error_of("elevation_deg: [-15, -5, x, 15]\ncolumns: 360\n"),
                  "key elevation_deg[2] (line 1): expected a finite number, got 'x'");
  EXPECT_CONTAINS(config_error_of("elevation_deg: 5\ncolumns: 360\n"),
                  "key elevation_deg (line 1): expected a list");
  EXPECT_CONTAINS(config_error_of(kTable + "columns: 360\ncolumns: 720\n"),
                  "key columns (line 3): duplicate key (first on line 2)");
  EXPECT_CONTAINS(config_error_of("columns: 360\n"), "key elevation_deg: missing");
  EXPECT_CONTAINS(config_error_of(kTable), "key columns: missing");
  EXPECT_CONTAINS(config_error_of("preset: hdl-32\n"), "key preset (line 1): unknown sensor preset 'hdl-32'");
  EXPECT_CONTAINS(config_error_of(""), "empty sensor file");
  EXPECT_CONTAINS(config_error_of("- 1\n- 2\n"), "expected a map of keys at the top level");
}

TEST(SensorYaml, ValuesTheConfigRejectsNameTheKeyAndLine) {
  EXPECT_CONTAINS(config_error_of("columns: 360\nelevation_deg: [-15, 5, -5, 15]\n"),
                  "key elevation_deg (line 2): must increase strictly");
  EXPECT_CONTAINS(config_error_of(kTable + "columns: 360\nground_rows: 5\n"),
                  "key ground_rows (line 3): must be in [0, 4]");
  EXPECT_CONTAINS(config_error_of(kTable + "columns: 360\nmax_range_m: 0.1\n"), "key max_range_m (line 3)");
  EXPECT_CONTAINS(config_error_of(kTable + "columns: 4\n"), "key columns (line 2): must be in [8, 65536]");
  EXPECT_CONTAINS(config_error_of("preset: vlp-16\nground_rows: 17\n"),
                  "key ground_rows (line 2): must be in [0, 16]");
  // A value the preset brings, not the file: the key is named without a line.
  EXPECT_CONTAINS(config_error_of("preset: vlp-16\nmin_range_m: 200\n"),
                  "key max_range_m: must be finite and greater than min_range_m");
}

}  // namespace
}  // namespace arbor::io
