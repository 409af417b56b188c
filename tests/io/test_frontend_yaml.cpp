// Front-end config files: round trips of every field, the shipped files, the three ways to give the
// sensor, and errors that name the key and the line.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "arbor/io/error.hpp"
#include "arbor/io/frontend_yaml.hpp"
#include "arbor/io/sensor_yaml.hpp"
#include "test_support.hpp"

namespace arbor::io {
namespace {

namespace fs = std::filesystem;
using frontend::LidarFrontendConfig;

fs::path frontend_configs_dir() {
  return fs::path(__FILE__).parent_path().parent_path().parent_path() / "config" / "frontend";
}

using test::join;

/// The dotted path of every "key: value" line of a YAML text in block style (nesting by indent).
std::set<std::string> key_paths(const std::string& text) {
  std::set<std::string> keys;
  std::vector<std::string> open;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const std::size_t indent = line.find_first_not_of(' ');
    if (indent == std::string::npos || line[indent] == '#') continue;
    const std::size_t colon = line.find(':');
    const std::string name = line.substr(indent, colon - indent);
    open.resize(indent / 2);
    std::string path;
    for (const std::string& o : open) path += o + ".";
    const std::size_t value = line.find_first_not_of(' ', colon + 1);
    if (value == std::string::npos || line[value] == '#') {
      open.push_back(name);  // a section
    } else {
      keys.insert(path + name);
    }
  }
  return keys;
}

const frontend::CorrespondenceConfig kChangedMatching{7, 4.25, 6, 0.15, 0.035, 4.5, 0.05};
const frontend::LmConfig kChangedLm{17, 3, 12, 3.3e-5, 2.5e7, 0.0125};

frontend::SensorConfig changed_sensor() {
  return {"a \"custom\" sensor: with\ttab",
          {-10.125f, -3.3f, 0.0f, 4.0625f, 11.1f},
          900,
          12.5f,
          0.55f,
          81.3f,
          0.77f,
          1.5f,
          -2.2f,
          false,
          true,
          3};
}

/// Every field differs from its default (and the result is still valid).
LidarFrontendConfig every_field_changed() {
  LidarFrontendConfig c;
  c.sensor = changed_sensor();
  c.projection.threads = 3;
  c.ground = {10.5f, 31.0f, 17.5f, 0.065f, 0.27f, 0.11f};
  c.segmentation = {51.5f, 0.07f, 24, 4, 2, false, 3, 2, 0.13f, 0.015f};
  c.features = {4, 7, 0.12, 0.085, 3, 17, 6, 0.25, 4, 0.35, 9, 12.5, 2};
  c.odometry.planar = kChangedMatching;
  c.odometry.edge = kChangedMatching;
  c.odometry.edge.max_neighbour_dist_m = 2.5;
  c.odometry.robust = {frontend::RobustKernel::Loam, 2.75, 0.15, 1.65};
  c.odometry.lm = kChangedLm;
  c.odometry.step_tolerance_rad = 2.5e-4;
  c.odometry.step_tolerance_m = 3e-4;
  c.odometry.passes = 3;
  c.odometry.edge_step_plane_stride = 4;
  c.odometry.threads = 1;
  c.mapping.edge = kChangedMatching;
  c.mapping.planar = kChangedMatching;
  c.mapping.planar.plane_neighbours = 8;
  c.mapping.robust = {frontend::RobustKernel::None, 2.5, 0.2, 1.5};
  c.mapping.lm = kChangedLm;
  c.mapping.lm.max_iterations = 23;
  c.mapping.step_tolerance_rad = 7e-6;
  c.mapping.step_tolerance_m = 2e-4;
  c.mapping.scan_edge_leaf_m = 0.3;
  c.mapping.scan_surf_leaf_m = 0.45;
  c.mapping.min_features = 80;
  c.mapping.keyframe_distance_m = 1.25;
  c.mapping.keyframe_angle_rad = 0.15;
  c.mapping.local_map = {42.5, 33, 0.22, 0.35};
  c.deskew = false;
  c.deskew_planar_only = false;
  c.deskew_velocity_window = 4;
  c.min_odometry_features = 35;
  c.max_prediction_gap_s = 2.5;
  c.scan_check = {50, 0.4, 0.2, 0.5};
  c.kind = frontend::FrontendKind::Dense;
  c.dense.map = {0.75, 25, 6, 80.0, 60.0};
  c.dense.source_leaf_m = 0.6;
  c.dense.map_leaf_m = 0.2;
  c.dense.initial_threshold_m = 1.5;
  c.dense.min_threshold_m = 0.15;
  c.dense.min_motion_m = 0.05;
  c.dense.robust = {frontend::RobustKernel::Loam, 2.5, 0.15, 1.5};
  c.dense.min_correspondences = 60;
  c.dense.azimuth_times = false;
  c.dense.step_tolerance_rad = 2e-5;
  c.dense.step_tolerance_m = 3e-4;
  c.dense.lm = {19, 2, 14, 2.5e-4, 5e6, 0.02};
  c.redeskew_gap_periods = 2.5;
  c.recovery = {false, 0.6, 12, 0.05, 20.0, 200.0, 2.0, 0.05};
  return c;
}

/// The config that `text`, written to a file named `name` in a fresh directory, reads as.
LidarFrontendConfig read_text(const std::string& text, const std::string& name = "front.yaml") {
  const fs::path file = test::scratch_dir("frontend_yaml_read") / name;
  test::write_text(file, text);
  return read_frontend_config(file);
}

struct Failure {
  std::string kind, where, what;
};

Failure failure_of(const std::string& text) {
  try {
    read_text(text, "bad.yaml");
  } catch (const IoError& e) {
    const bool config = dynamic_cast<const ConfigError*>(&e) != nullptr;
    return {config ? "config" : dynamic_cast<const FormatError*>(&e) ? "format" : "io", e.where(), e.what()};
  }
  return {"none", "", ""};
}

TEST(FrontendYaml, EveryFieldChangedReadsBackEqual) {
  const LidarFrontendConfig changed = every_field_changed();
  ASSERT_NO_THROW(changed.validate());
  // The test config really changes every key that the file format has.
  const std::set<std::string> keys = key_paths(frontend_config_to_yaml(LidarFrontendConfig{}));
  const std::vector<std::string> differ = frontend_config_differences(LidarFrontendConfig{}, changed);
  EXPECT_EQ(std::set<std::string>(differ.begin(), differ.end()), keys);
  EXPECT_EQ(keys.size(), 149u) << "a field was added: bind it in frontend_yaml.cpp and change it here";

  const fs::path file = test::scratch_dir("frontend_yaml_round_trip") / "changed.yaml";
  write_frontend_config(file, changed);
  const LidarFrontendConfig back = read_frontend_config(file);
  EXPECT_EQ(join(frontend_config_differences(back, changed)), "");
  EXPECT_EQ(back.mapping.robust.kernel, frontend::RobustKernel::None);
  EXPECT_EQ(back.odometry.robust.kernel, frontend::RobustKernel::Loam);
  EXPECT_EQ(back.sensor.name, changed.sensor.name);
  EXPECT_EQ(frontend_config_to_yaml(back), frontend_config_to_yaml(changed));

  EXPECT_EQ(join(frontend_config_differences(read_text(frontend_config_to_yaml({})), {})), "");
}

// C++ cannot list a struct's fields, so a field added to a config but not to the table in
// frontend_yaml.cpp would silently keep its default in every file. The sizes are a tripwire for that
// (LP64 layout; a field that fits into padding slips through).
TEST(FrontendYaml, ConfigStructsHaveOnlyTheFieldsTheFileKnows) {
  if (sizeof(void*) != 8) GTEST_SKIP() << "sizes are of the LP64 layout";
  const std::string hint =
      ": a field was added? bind it in io/frontend_yaml.cpp, config/frontend/default.yaml and here";
  EXPECT_EQ(sizeof(frontend::SensorConfig), 96u) << "SensorConfig (io/sensor_yaml.cpp)" << hint;
  EXPECT_EQ(sizeof(frontend::ProjectionConfig), 4u) << "ProjectionConfig" << hint;
  EXPECT_EQ(sizeof(frontend::GroundConfig), 24u) << "GroundConfig" << hint;
  EXPECT_EQ(sizeof(frontend::SegmentationConfig), 40u) << "SegmentationConfig" << hint;
  EXPECT_EQ(sizeof(frontend::FeatureConfig), 88u) << "FeatureConfig" << hint;
  EXPECT_EQ(sizeof(frontend::CorrespondenceConfig), 56u) << "CorrespondenceConfig" << hint;
  EXPECT_EQ(sizeof(frontend::RobustConfig), 32u) << "RobustConfig" << hint;
  EXPECT_EQ(sizeof(frontend::LmConfig), 40u) << "LmConfig" << hint;
  EXPECT_EQ(sizeof(frontend::OdometryConfig), 216u) << "OdometryConfig" << hint;
  EXPECT_EQ(sizeof(frontend::LocalMapConfig), 32u) << "LocalMapConfig" << hint;
  EXPECT_EQ(sizeof(frontend::MappingConfig), 272u) << "MappingConfig" << hint;
  // ScanCheckConfig::beams is set from the front end's kind, not read from the file.
  EXPECT_EQ(sizeof(frontend::ScanCheckConfig), 40u) << "ScanCheckConfig" << hint;
  EXPECT_EQ(sizeof(frontend::GaussianVoxelMapConfig), 32u) << "GaussianVoxelMapConfig" << hint;
  EXPECT_EQ(sizeof(frontend::DenseConfig), 168u) << "DenseConfig" << hint;
  EXPECT_EQ(sizeof(frontend::RecoveryConfig), 64u) << "RecoveryConfig" << hint;
  EXPECT_EQ(sizeof(frontend::LidarFrontendConfig), 1056u) << "LidarFrontendConfig" << hint;
}

TEST(FrontendYaml, ShippedDefaultFileEqualsTheDefaultsAndListsEveryKey) {
  const fs::path file = frontend_configs_dir() / "default.yaml";
  ASSERT_TRUE(fs::exists(file)) << file;
  EXPECT_EQ(join(frontend_config_differences(read_frontend_config(file), LidarFrontendConfig{})), "");

  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  std::set<std::string> listed = key_paths(text.str());
  std::set<std::string> expected;
  for (const std::string& k : key_paths(frontend_config_to_yaml({})))
    if (k.rfind("sensor.", 0) != 0) expected.insert(k);
  expected.insert("sensor");  // as the preset name
  EXPECT_EQ(join({listed.begin(), listed.end()}), join({expected.begin(), expected.end()}));
}

TEST(FrontendYaml, ShippedKittiFileIsTheHdl64eWithDefaults) {
  LidarFrontendConfig expected;
  expected.sensor = frontend::sensor_preset("hdl-64e");
  expected.dense.azimuth_times = false;  // KITTI's scans are motion-compensated
  EXPECT_EQ(join(frontend_config_differences(read_frontend_config(frontend_configs_dir() / "kitti.yaml"),
                                             expected)),
            "");
}

// `sensor: auto` leaves the sensor to be fitted by the run; any other sensor value is read at once.
TEST(FrontendYaml, SensorAutoIsLeftToTheRun) {
  const LidarFrontendConfig c = read_text("sensor: auto\n");
  EXPECT_TRUE(c.sensor_auto);
  EXPECT_EQ(join(frontend_config_differences(c, {})), "sensor (auto) ");  // join ends each key with a space
  EXPECT_FALSE(read_text("sensor: vlp-32c\n").sensor_auto);
  EXPECT_EQ(read_text("sensor: vlp-32c\n").sensor.rows(), 32);
}

TEST(FrontendYaml, KeysLeftOutKeepTheirDefaults) {
  EXPECT_EQ(join(frontend_config_differences(read_text(""), {})), "");
  EXPECT_EQ(join(frontend_config_differences(read_text("# only a comment\n"), {})), "");
  const LidarFrontendConfig c =
      read_text("mapping:\n  lm:\n    max_iterations: 12\nground:\n  max_grade: 0.2\n");
  EXPECT_EQ(join(frontend_config_differences(c, {})), "ground.max_grade mapping.lm.max_iterations ");
  EXPECT_EQ(c.mapping.lm.max_iterations, 12);
  EXPECT_EQ(c.odometry.lm.max_iterations, LidarFrontendConfig{}.odometry.lm.max_iterations);
  EXPECT_FLOAT_EQ(c.ground.max_grade, 0.2f);
}

TEST(FrontendYaml, SensorAsPresetRelativePathOrInlineMap) {
  EXPECT_EQ(join(sensor_config_differences(read_text("sensor: vlp-16\n").sensor,
                                           frontend::sensor_preset("vlp-16"))),
            "");

  // A sensor file next to the config, named relative to the config's directory (not the cwd).
  const fs::path dir = test::scratch_dir("frontend_yaml_sensor_path");
  test::write_text(dir / "sensors" / "mine.yaml", "preset: vlp-16\nname: mine\nground_rows: 4\n");
  test::write_text(dir / "configs" / "front.yaml", "sensor: ../sensors/mine.yaml\n");
  const frontend::SensorConfig from_file = read_frontend_config(dir / "configs" / "front.yaml").sensor;
  EXPECT_EQ(from_file.name, "mine");
  EXPECT_EQ(from_file.ground_rows, 4);
  EXPECT_EQ(from_file.rows(), 16);

  const frontend::SensorConfig tuned =
      read_text("sensor:\n  preset: hdl-64e\n  mount_height_m: 2.5\n").sensor;
  frontend::SensorConfig expected = frontend::sensor_preset("hdl-64e");
  expected.mount_height_m = 2.5f;
  EXPECT_EQ(join(sensor_config_differences(tuned, expected)), "");

  const frontend::SensorConfig own =
      read_text("sensor:\n  elevation_deg: [-10, 0, 10]\n  columns: 512\n  ground_rows: 1\n", "rig.yaml")
          .sensor;
  EXPECT_EQ(own.name, "rig") << "named after the config file, as a sensor file is";
  EXPECT_EQ(own.rows(), 3);
  EXPECT_EQ(own.columns, 512);
}

/// A bad file, the where of its ConfigError (the key and its line) and a part of the message.
struct ErrorCase {
  std::string text, where, message;
};

void expect_config_errors(const std::vector<ErrorCase>& cases) {
  for (const ErrorCase& c : cases) {
    const Failure f = failure_of(c.text);
    EXPECT_EQ(f.kind, "config") << c.text;
    EXPECT_EQ(f.where, c.where) << c.text;
    EXPECT_CONTAINS(f.what, "bad.yaml: " + c.where + ": ");
    EXPECT_CONTAINS(f.what, c.message);
  }
}

TEST(FrontendYaml, UnknownKeysNameTheKeyAndLine) {
  expect_config_errors({
      {"mapping:\n  lm:\n    max_iteration: 3\n", "key mapping.lm.max_iteration (line 3)",
       "unknown key; expected one of: max_iterations, reassociate_every, min_residuals"},
      {"deskew: true\nodometri:\n  passes: 2\n", "key odometri (line 2)",
       "expected one of: sensor, frontend, deskew, deskew_planar_only, deskew_velocity_window, "
       "redeskew_gap_periods, min_odometry_features, max_prediction_gap_s, scan_check, projection, ground, "
       "segmentation, features, odometry, mapping, dense, recovery"},
      {"mapping:\n  local_map:\n    radius: 3\n", "key mapping.local_map.radius (line 3)",
       "expected one of: radius_m, max_keyframes"},
      {"mapping:\n  min_feature: 3\n", "key mapping.min_feature (line 2)",
       "keyframe_angle_rad, edge, planar, robust, lm, local_map"},
      {"sensor:\n  preset: vlp-16\n  colums: 3\n", "key sensor.colums (line 3)",
       "expected one of: preset, name"},
  });
}

TEST(FrontendYaml, WrongTypesNameTheKeyAndLine) {
  expect_config_errors({
      {"mapping:\n  lm:\n    max_iterations: 2.5\n", "key mapping.lm.max_iterations (line 3)",
       "expected an integer, got '2.5'"},
      {"ground:\n  max_grade: steep\n", "key ground.max_grade (line 2)",
       "expected a finite number, got 'steep'"},
      {"odometry:\n  step_tolerance_m: .inf\n", "key odometry.step_tolerance_m (line 2)", "a finite number"},
      {"deskew: maybe\n", "key deskew (line 1)", "expected true or false"},
      {"odometry:\n  robust:\n    kernel: huber\n", "key odometry.robust.kernel (line 3)",
       "expected none, loam or bisquare, got 'huber'"},
      {"odometry:\n  robust:\n    kernel: Loam\n", "key odometry.robust.kernel (line 3)", "got 'Loam'"},
      {"mapping: 3\n", "key mapping (line 1)", "expected a map of keys, got '3'"},
      {"features:\n  threads: [1]\n", "key features.threads (line 2)", "expected an integer, got a list"},
      {"sensor: [1, 2]\n", "key sensor (line 1)", "expected a sensor preset"},
      {"sensor:\n  preset: vlp-16\n  rate_hz: fast\n", "key sensor.rate_hz (line 3)", "a finite number"},
  });
}

TEST(FrontendYaml, DuplicateKeysNameTheKeyAndBothLines) {
  expect_config_errors({
      {"ground:\n  max_grade: 0.1\n  max_grade: 0.2\n", "key ground.max_grade (line 3)",
       "duplicate key (first on line 2)"},
      {"mapping:\n  min_features: 5\nmapping:\n  min_features: 6\n", "key mapping (line 3)",
       "duplicate key (first on line 1)"},
      {"sensor: os1-64\nsensor: vlp-16\n", "key sensor (line 2)", "duplicate key (first on line 1)"},
  });
}

TEST(FrontendYaml, ValuesTheConfigsRejectNameTheKeyAndLine) {
  expect_config_errors({
      {"mapping:\n  lm:\n    max_iterations: 0\n", "key mapping.lm.max_iterations (line 3)",
       "max_iterations must be >= 1"},
      // The same struct type in another section is named by that section.
      {"odometry:\n  lm:\n    max_iterations: 0\n", "key odometry.lm.max_iterations (line 3)",
       "must be >= 1"},
      {"odometry:\n  passes: 0\n", "key odometry.passes (line 2)", "must be >= 1"},
      {"odometry:\n  edge:\n    line_neighbours: 1\n", "key odometry.edge.line_neighbours (line 3)",
       "line_neighbours must be"},
      {"ground:\n  max_angle_deg: 95\n", "key ground.max_angle_deg (line 2)", "must be in"},
      {"projection:\n  threads: -1\n", "key projection.threads (line 2)", "must be >= 0"},
      {"segmentation:\n  theta_deg: 0\n", "key segmentation.theta_deg (line 2)", "(0, 90)"},
      {"mapping:\n  local_map:\n    max_keyframes: 0\n", "key mapping.local_map.max_keyframes (line 3)",
       ">= 1"},
      {"mapping:\n  min_features: -1\n", "key mapping.min_features (line 2)", "must be >= 0"},
      {"\ndeskew_velocity_window: 0\n", "key deskew_velocity_window (line 2)", "must be >= 1"},
      // A rule between two keys names the one it rejects, without a line when the file leaves it out.
      {"features:\n  max_sharp: 30\n", "key features.max_less_sharp", "must be >= max_sharp"},
      {"mapping:\n  robust:\n    min_scale_m: 3\n", "key mapping.robust.max_scale_m", ">= min_scale_m"},
      {"sensor:\n  preset: vlp-16\n  ground_rows: 17\n", "key sensor.ground_rows (line 3)",
       "must be in [0, 16]"},
      {"sensor:\n  columns: 512\n", "key sensor.elevation_deg", "missing"},
      {"sensor:\n  preset: hdl-32\n", "key sensor.preset (line 2)", "unknown sensor preset 'hdl-32'"},
  });
}

TEST(FrontendYaml, BadSensorFilesAndSyntaxErrors) {
  const Failure missing = failure_of("sensor: nowhere.yaml\n");
  EXPECT_EQ(missing.where, "key sensor (line 1)");
  EXPECT_CONTAINS(missing.what, "not a sensor preset (os1-64, os1-64-2048, hdl-64e, vlp-16, os0-32,");
  EXPECT_CONTAINS(missing.what, "nowhere.yaml");

  const fs::path dir = test::scratch_dir("frontend_yaml_bad_sensor");
  test::write_text(dir / "broken_sensor.yaml", "preset: vlp-16\ncolumns: many\n");
  test::write_text(dir / "front.yaml", "sensor: broken_sensor.yaml\n");
  try {
    read_frontend_config(dir / "front.yaml");
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "broken_sensor.yaml: key columns (line 2)");
  }

  EXPECT_CONTAINS(failure_of("- 1\n").what, "bad.yaml: expected a map of keys at the top level, got a list");
  const Failure syntax = failure_of("mapping:\n  lm: [1\n");
  EXPECT_EQ(syntax.kind, "format");
  EXPECT_EQ(syntax.where.rfind("line ", 0), 0u) << syntax.what;
  EXPECT_THROW(read_frontend_config(test::scratch_dir("frontend_yaml_none") / "absent.yaml"), FileError);
}

}  // namespace
}  // namespace arbor::io
