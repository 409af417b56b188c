// Scene files: the shipped presets, round trips, overrides, and errors that name the key and line.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

#include "arbor/io/error.hpp"
#include "arbor/io/scene_yaml.hpp"
#include "test_support.hpp"

namespace arbor::io {
namespace {

std::filesystem::path scenes_dir() {
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "config" / "scenes";
}

using test::join;

TEST(SceneYaml, ShippedFilesEqualThePresets) {
  for (const std::string name : {"vineyard", "orchard"}) {
    const std::filesystem::path file = scenes_dir() / (name + ".yaml");
    ASSERT_TRUE(std::filesystem::exists(file)) << file;
    const sim::SceneConfig from_file = read_scene_config(file);
    const std::vector<std::string> diff = scene_config_differences(from_file, sim::scene_preset(name));
    EXPECT_TRUE(diff.empty()) << name << ": " << join(diff);
    EXPECT_TRUE(scene_config_differences(load_scene(file.string()), load_scene(name)).empty());
  }
  EXPECT_FALSE(scene_config_differences(sim::scene_preset("vineyard"), sim::scene_preset("orchard")).empty());
}

TEST(SceneYaml, WrittenConfigReadsBackEqual) {
  sim::SceneConfig c = sim::scene_preset("orchard");
  c.name = "a \"quoted\" name\\ with: colon";
  c.seed = std::numeric_limits<std::uint64_t>::max();
  c.orchard.row_spacing_m = 4.25f;
  c.orchard.leaf_density_per_m3 = 123.456f;
  c.vineyard.wire_heights_m = {0.7f, 1.45f};
  c.border.vehicle = false;
  c.terrain.waves = 3;
  c.terrain.amplitude_m = 1e-3f;
  const auto file = test::scratch_dir("scene_yaml_round_trip") / "scene.yaml";
  write_scene_config(file, c);
  const sim::SceneConfig back = read_scene_config(file);
  EXPECT_TRUE(scene_config_differences(back, c).empty()) << join(scene_config_differences(back, c));
  EXPECT_EQ(back.name, c.name);
  EXPECT_EQ(back.seed, c.seed);
  EXPECT_EQ(back.vineyard.wire_heights_m, c.vineyard.wire_heights_m);
  // The differences list really looks at the fields.
  sim::SceneConfig other = c;
  other.vineyard.wire_heights_m.push_back(1.8f);
  other.border.shed = false;
  EXPECT_EQ(join(scene_config_differences(other, c)), "vineyard.wire_heights_m border.shed ");
}

TEST(SceneYaml, KeysOverrideThePresetOfTheKind) {
  const auto file = test::scratch_dir("scene_yaml_override") / "s.yaml";
  test::write_text(file,
                   "kind: orchard\nseed: 7\norchard:\n  row_spacing_m: 4.5\n  tree_spacing_max_m: +4.8\n"
                   "border: {shed: false}\nterrain:\n  waves: 2\n");
  const sim::SceneConfig c = read_scene_config(file);
  EXPECT_EQ(c.kind, sim::SceneKind::Orchard);
  EXPECT_EQ(c.name, "orchard");
  EXPECT_EQ(c.seed, 7u);
  EXPECT_FLOAT_EQ(c.orchard.row_spacing_m, 4.5f);
  EXPECT_FLOAT_EQ(c.orchard.tree_spacing_max_m, 4.8f);
  EXPECT_FALSE(c.border.shed);
  EXPECT_TRUE(c.border.tree_line);
  EXPECT_EQ(c.terrain.waves, 2);
  EXPECT_EQ(join(scene_config_differences(c, sim::scene_preset("orchard"))),
            "seed orchard.row_spacing_m orchard.tree_spacing_max_m border.shed terrain.waves ");
}

/// The ConfigError (or other IoError) that reading `text` throws.
struct Failure {
  std::string type;
  std::string where;
  std::string what;
};

Failure read_failure(const std::string& text, const std::string& test_name) {
  const auto file = test::scratch_dir("scene_yaml_" + test_name) / "bad.yaml";
  test::write_text(file, text);
  try {
    read_scene_config(file);
  } catch (const ConfigError& e) {
    return {"config", e.where(), e.what()};
  } catch (const FormatError& e) {
    return {"format", e.where(), e.what()};
  } catch (const IoError& e) {
    return {"io", e.where(), e.what()};
  }
  return {"none", "", ""};
}

TEST(SceneYaml, BadValueNamesTheKeyAndLine) {
  const Failure f = read_failure("kind: vineyard\nvineyard:\n  row_spacing_m: -3\n", "negative");
  EXPECT_EQ(f.type, "config");
  EXPECT_EQ(f.where, "key vineyard.row_spacing_m (line 3)");
  EXPECT_NE(f.what.find("bad.yaml: key vineyard.row_spacing_m (line 3): must be > 0, got -3"),
            std::string::npos)
      << f.what;

  const Failure cross = read_failure("kind: vineyard\nvineyard:\n  post_spacing_min_m: 7\n", "cross");
  EXPECT_EQ(cross.type, "config");
  EXPECT_EQ(cross.where, "key vineyard.post_spacing_max_m") << "the file does not set it: no line";
  EXPECT_NE(cross.what.find("post_spacing_min_m (7)"), std::string::npos) << cross.what;

  const Failure wire = read_failure("kind: vineyard\nvineyard:\n  wire_heights_m: [0.8, 3.5]\n", "wire");
  EXPECT_EQ(wire.where, "key vineyard.wire_heights_m[1] (line 3)");

  const Failure terrain = read_failure("kind: orchard\nterrain:\n  amplitude_m: -1\n", "terrain");
  EXPECT_EQ(terrain.type, "config");
  EXPECT_EQ(terrain.where, "key terrain.amplitude_m (line 3)");
}

TEST(SceneYaml, WrongTypesNameTheKey) {
  struct Case {
    const char* text;
    const char* where;
    const char* expected;
  };
  const Case cases[] = {
      {"kind: vineyard\nvineyard:\n  row_spacing_m: three\n", "key vineyard.row_spacing_m (line 3)",
       "finite number"},
      {"kind: vineyard\nvineyard:\n  row_spacing_m: '3'\n", "key vineyard.row_spacing_m (line 3)", "quoted"},
      {"kind: vineyard\nvineyard:\n  row_spacing_m: .nan\n", "key vineyard.row_spacing_m (line 3)", "finite"},
      {"kind: vineyard\nvineyard:\n  row_spacing_m:\n", "key vineyard.row_spacing_m (line 3)", "no value"},
      {"kind: vineyard\nvineyard:\n  row_spacing_m: [3]\n", "key vineyard.row_spacing_m (line 3)", "a list"},
      {"kind: vineyard\nvineyard:\n  wire_heights_m: 0.8\n", "key vineyard.wire_heights_m (line 3)", "list"},
      {"kind: vineyard\nvineyard:\n  wire_heights_m: [0.8, x]\n", "key vineyard.wire_heights_m[1] (line 3)",
       "finite"},
      {"kind: vineyard\nseed: -1\n", "key seed (line 2)", "non-negative integer"},
      {"kind: vineyard\nterrain:\n  waves: 2.5\n", "key terrain.waves (line 3)", "integer"},
      {"kind: vineyard\nborder:\n  shed: maybe\n", "key border.shed (line 3)", "true or false"},
      {"kind: vineyard\nvineyard: 3\n", "key vineyard (line 2)", "map"},
      {"kind: forest\n", "key kind (line 1)", "vineyard or orchard"},
      {"seed: 3\n", "key kind", "missing"},
  };
  for (const Case& c : cases) {
    const Failure f = read_failure(c.text, "types");
    EXPECT_EQ(f.type, "config") << c.text;
    EXPECT_EQ(f.where, c.where) << c.text;
    EXPECT_NE(f.what.find(c.expected), std::string::npos) << f.what;
  }
}

TEST(SceneYaml, UnknownAndDuplicateKeys) {
  const Failure unknown = read_failure("kind: vineyard\nvineyard:\n  row_spacing: 3\n", "unknown");
  EXPECT_EQ(unknown.type, "config");
  EXPECT_EQ(unknown.where, "key vineyard.row_spacing (line 3)");
  EXPECT_NE(unknown.what.find("unknown key; expected one of: plot_width_m, "), std::string::npos)
      << unknown.what;

  const Failure section = read_failure("kind: vineyard\nforest:\n  trees: 3\n", "unknown_section");
  EXPECT_EQ(section.where, "key forest (line 2)");
  EXPECT_NE(section.what.find("vineyard, orchard, border, terrain"), std::string::npos) << section.what;

  const Failure dup = read_failure("kind: vineyard\nseed: 1\nseed: 2\n", "duplicate");
  EXPECT_EQ(dup.where, "key seed (line 3)");
  EXPECT_NE(dup.what.find("duplicate key (first on line 2)"), std::string::npos) << dup.what;
}

TEST(SceneYaml, MalformedFiles) {
  const Failure syntax = read_failure("kind: vineyard\nvineyard: [1, 2\nseed: 3\n", "syntax");
  EXPECT_EQ(syntax.type, "format");
  EXPECT_EQ(syntax.where.rfind("line ", 0), 0u) << syntax.what;

  const Failure empty = read_failure("", "empty");
  EXPECT_EQ(empty.type, "config");
  EXPECT_NE(empty.what.find("empty scene file"), std::string::npos);

  const Failure list = read_failure("- kind\n- vineyard\n", "list");
  EXPECT_EQ(list.type, "config");
  EXPECT_NE(list.what.find("top level"), std::string::npos);

  EXPECT_THROW(read_scene_config(test::scratch_dir("scene_yaml_missing") / "none.yaml"), FileError);
  EXPECT_THROW(read_scene_config(test::scratch_dir("scene_yaml_dir")), FileError);
  EXPECT_THROW(load_scene("no-such-scene"), FileError);
  EXPECT_TRUE(scene_config_differences(load_scene("orchard"), sim::scene_preset("orchard")).empty());
}

}  // namespace
}  // namespace arbor::io
