#include "arbor/io/sensor_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <stdexcept>
#include <variant>

#include "arbor/io/detail/yaml_fields.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/ouster_metadata.hpp"

namespace arbor::io {
namespace {

using frontend::SensorConfig;
using SensorField = detail::BoundField<std::variant<std::string*, int*, float*, bool*, std::vector<float>*>>;

// The key is the member's own name, so the file and the struct cannot drift apart by a typo.
#define ARBOR_SENSOR_FIELD(member) \
  SensorField { section, #member, &config.member }

/// Every field of SensorConfig in file order; a field missing here cannot be set from a file.
std::vector<SensorField> bind_fields(SensorConfig& config, const std::string& section = "") {
  return {ARBOR_SENSOR_FIELD(name),
          ARBOR_SENSOR_FIELD(columns),
          ARBOR_SENSOR_FIELD(rate_hz),
          ARBOR_SENSOR_FIELD(min_range_m),
          ARBOR_SENSOR_FIELD(max_range_m),
          ARBOR_SENSOR_FIELD(mount_height_m),
          ARBOR_SENSOR_FIELD(mount_pitch_deg),
          ARBOR_SENSOR_FIELD(mount_roll_deg),
          ARBOR_SENSOR_FIELD(use_ring_field),
          ARBOR_SENSOR_FIELD(ring_from_scan_order),
          ARBOR_SENSOR_FIELD(ground_rows),
          ARBOR_SENSOR_FIELD(elevation_deg)};
}
#undef ARBOR_SENSOR_FIELD

/// The starting point: the named preset, or the defaults named `default_name`.
SensorConfig starting_config(const std::filesystem::path& file, const YAML::Node& map,
                             const std::string& prefix, const std::string& default_name) {
  const YAML::Node preset = map["preset"];
  if (!preset) {
    SensorConfig config;
    config.name = default_name;
    return config;
  }
  std::string name;
  detail::ValueParser(file, prefix + "preset", preset.Mark())(&name, preset);
  try {
    return frontend::sensor_preset(name);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(file, detail::where_of(prefix + "preset", preset.Mark()), e.what());
  }
}

}  // namespace

namespace detail {

frontend::SensorConfig read_sensor_map(const std::filesystem::path& file, const YAML::Node& map,
                                       const std::string& section, const std::string& default_name) {
  const std::string prefix = section.empty() ? "" : section + ".";
  SensorConfig config = starting_config(file, map, prefix, default_name);
  std::vector<SensorField> fields = bind_fields(config, section);
  const auto read = [](const ValueParser& parser, auto* target, const YAML::Node& node) {
    parser(target, node);
  };
  MapApplier applier = make_applier(file, fields, {prefix + "preset"}, read, "[-15, -13, ..., 15]");
  applier.apply(map, section);
  if (!applier.has(prefix + "preset")) {
    for (const char* required : {"elevation_deg", "columns"}) {
      if (!applier.has(prefix + required)) {
        throw ConfigError(file, "key " + prefix + required,
                          section.empty() ? "missing (a file without a preset must give it)"
                                          : "missing (a sensor without a preset must give it)");
      }
    }
  }
  try {
    config.validate();
  } catch (const std::invalid_argument& e) {
    applier.rethrow_invalid(e, prefix);
  }
  return config;
}

}  // namespace detail

frontend::SensorConfig read_sensor_config(const std::filesystem::path& file) {
  const YAML::Node root = detail::load_yaml_file(file, "sensor");
  detail::require_top_map(file, root, "empty sensor file; expected at least elevation_deg and columns");
  return detail::read_sensor_map(file, root, "", file.stem().string());
}

frontend::SensorConfig load_sensor(const std::string& name_or_path) {
  for (const std::string& preset : frontend::sensor_preset_names()) {
    if (name_or_path == preset) return frontend::sensor_preset(preset);
  }
  std::error_code ec;
  if (!std::filesystem::exists(name_or_path, ec)) {
    std::string list;
    for (const auto& n : frontend::sensor_preset_names()) list += (list.empty() ? "" : ", ") + n;
    throw FileError(name_or_path, "", "no such sensor file, and not a sensor preset (" + list + ")");
  }
  const std::filesystem::path path(name_or_path);
  if (path.extension() == ".json")
    return sensor_from_ouster(read_ouster_metadata(path), path.stem().string());
  return read_sensor_config(name_or_path);
}

std::string sensor_config_to_yaml(const frontend::SensorConfig& config) {
  SensorConfig copy = config;
  const auto text = [](const auto* v) { return detail::value_text(*v); };
  return "# ArborSLAM sensor: every key of frontend::SensorConfig (see sensor_config.hpp)\n" +
         detail::keys_to_yaml(detail::key_texts(bind_fields(copy), text));
}

void write_sensor_config(const std::filesystem::path& file, const frontend::SensorConfig& config) {
  detail::write_config_file(file, sensor_config_to_yaml(config));
}

std::vector<std::string> sensor_config_differences(const frontend::SensorConfig& a,
                                                   const frontend::SensorConfig& b) {
  SensorConfig ca = a, cb = b;
  return detail::differing_keys(bind_fields(ca), bind_fields(cb));
}

}  // namespace arbor::io
