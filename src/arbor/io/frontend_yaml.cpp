#include "arbor/io/frontend_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <variant>

#include "arbor/io/detail/yaml_fields.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/sensor_yaml.hpp"
#include "arbor/io/text_parse.hpp"

namespace arbor::io {
namespace {

using frontend::FrontendKind;
using frontend::LidarFrontendConfig;
using frontend::RobustKernel;
using FrontendField =
    detail::BoundField<std::variant<float*, double*, int*, bool*, RobustKernel*, FrontendKind*>>;
using Fields = std::vector<FrontendField>;

// The key is the member's own name, so the file and the struct cannot drift apart by a typo.
#define ARBOR_FIELD(object, member) \
  FrontendField { section, #member, &(object).member }

/// The matching and solver settings that odometry and mapping both have, under `stage`.
void bind_solver(const std::string& stage, frontend::CorrespondenceConfig& edge,
                 frontend::CorrespondenceConfig& planar, frontend::RobustConfig& robust,
                 frontend::LmConfig& lm, Fields& out) {
  for (const auto& [name, m] : {std::pair{"edge", &edge}, std::pair{"planar", &planar}}) {
    const std::string section = stage + "." + name;
    out.insert(out.end(), {ARBOR_FIELD(*m, line_neighbours), ARBOR_FIELD(*m, line_min_eigen_ratio),
                           ARBOR_FIELD(*m, plane_neighbours), ARBOR_FIELD(*m, plane_max_point_dist_m),
                           ARBOR_FIELD(*m, plane_min_spread_ratio), ARBOR_FIELD(*m, max_neighbour_dist_m),
                           ARBOR_FIELD(*m, reuse_within_m)});
  }
  std::string section = stage + ".robust";
  out.insert(out.end(), {ARBOR_FIELD(robust, kernel), ARBOR_FIELD(robust, scale_per_median),
                         ARBOR_FIELD(robust, min_scale_m), ARBOR_FIELD(robust, max_scale_m)});
  section = stage + ".lm";
  out.insert(out.end(), {ARBOR_FIELD(lm, max_iterations), ARBOR_FIELD(lm, reassociate_every),
                         ARBOR_FIELD(lm, min_residuals), ARBOR_FIELD(lm, initial_lambda),
                         ARBOR_FIELD(lm, max_lambda), ARBOR_FIELD(lm, degenerate_eigenvalue)});
}

/// The top-level keys and the stages before odometry.
void bind_stages(LidarFrontendConfig& c, Fields& out) {
  std::string section;
  out.push_back(FrontendField{section, "frontend", &c.kind});
  out.insert(out.end(), {ARBOR_FIELD(c, deskew), ARBOR_FIELD(c, deskew_planar_only),
                         ARBOR_FIELD(c, deskew_velocity_window), ARBOR_FIELD(c, redeskew_gap_periods),
                         ARBOR_FIELD(c, min_odometry_features), ARBOR_FIELD(c, max_prediction_gap_s)});
  section = "scan_check";
  auto& k = c.scan_check;
  out.insert(out.end(), {ARBOR_FIELD(k, min_points), ARBOR_FIELD(k, max_beam_offset),
                         ARBOR_FIELD(k, max_outside_fraction), ARBOR_FIELD(k, min_beams_hit)});
  section = "projection";
  out.push_back(ARBOR_FIELD(c.projection, threads));
  section = "ground";
  auto& g = c.ground;
  out.insert(out.end(), {ARBOR_FIELD(g, max_angle_deg), ARBOR_FIELD(g, max_slope_deg),
                         ARBOR_FIELD(g, max_turn_deg), ARBOR_FIELD(g, min_bend_step_m),
                         ARBOR_FIELD(g, max_height_offset_m), ARBOR_FIELD(g, max_grade)});
  section = "segmentation";
  auto& s = c.segmentation;
  out.insert(out.end(),
             {ARBOR_FIELD(s, theta_deg), ARBOR_FIELD(s, join_range_gap_m), ARBOR_FIELD(s, min_cluster_points),
              ARBOR_FIELD(s, min_line_points), ARBOR_FIELD(s, min_rows), ARBOR_FIELD(s, merge_leftovers),
              ARBOR_FIELD(s, merge_window_rows), ARBOR_FIELD(s, merge_window_cols),
              ARBOR_FIELD(s, merge_range_m), ARBOR_FIELD(s, merge_range_fraction)});
  section = "features";
  auto& f = c.features;
  out.insert(out.end(),
             {ARBOR_FIELD(f, neighbours_per_side), ARBOR_FIELD(f, sub_regions),
              ARBOR_FIELD(f, edge_threshold), ARBOR_FIELD(f, surf_threshold), ARBOR_FIELD(f, max_sharp),
              ARBOR_FIELD(f, max_less_sharp), ARBOR_FIELD(f, max_flat), ARBOR_FIELD(f, less_flat_leaf_m),
              ARBOR_FIELD(f, ground_column_stride), ARBOR_FIELD(f, occlusion_jump_m),
              ARBOR_FIELD(f, max_column_gap), ARBOR_FIELD(f, parallel_beam_deg), ARBOR_FIELD(f, threads)});
}

/// Every field except the sensor, in file order; a field missing here cannot be set from a file,
/// so keep the table complete when a config grows.
Fields bind_fields(LidarFrontendConfig& c) {
  Fields out;
  bind_stages(c, out);
  std::string section = "odometry";
  auto& o = c.odometry;
  out.insert(out.end(),
             {ARBOR_FIELD(o, step_tolerance_rad), ARBOR_FIELD(o, step_tolerance_m), ARBOR_FIELD(o, passes),
              ARBOR_FIELD(o, edge_step_plane_stride), ARBOR_FIELD(o, threads)});
  bind_solver(section, o.edge, o.planar, o.robust, o.lm, out);
  section = "mapping";
  auto& m = c.mapping;
  out.insert(out.end(), {ARBOR_FIELD(m, step_tolerance_rad), ARBOR_FIELD(m, step_tolerance_m),
                         ARBOR_FIELD(m, scan_edge_leaf_m), ARBOR_FIELD(m, scan_surf_leaf_m),
                         ARBOR_FIELD(m, min_features), ARBOR_FIELD(m, keyframe_distance_m),
                         ARBOR_FIELD(m, keyframe_angle_rad)});
  bind_solver(section, m.edge, m.planar, m.robust, m.lm, out);
  section = "mapping.local_map";
  auto& l = c.mapping.local_map;
  out.insert(out.end(), {ARBOR_FIELD(l, radius_m), ARBOR_FIELD(l, max_keyframes), ARBOR_FIELD(l, edge_leaf_m),
                         ARBOR_FIELD(l, surf_leaf_m)});
  section = "dense";
  auto& d = c.dense;
  out.insert(
      out.end(),
      {ARBOR_FIELD(d, source_leaf_m), ARBOR_FIELD(d, map_leaf_m), ARBOR_FIELD(d, initial_threshold_m),
       ARBOR_FIELD(d, min_threshold_m), ARBOR_FIELD(d, min_motion_m), ARBOR_FIELD(d, min_correspondences),
       ARBOR_FIELD(d, azimuth_times), ARBOR_FIELD(d, step_tolerance_rad), ARBOR_FIELD(d, step_tolerance_m)});
  section = "dense.map";
  out.insert(out.end(),
             {ARBOR_FIELD(d.map, voxel_m), ARBOR_FIELD(d.map, max_points), ARBOR_FIELD(d.map, min_points),
              ARBOR_FIELD(d.map, radius_m), ARBOR_FIELD(d.map, max_age_m)});
  section = "dense.robust";
  out.insert(out.end(), {ARBOR_FIELD(d.robust, kernel), ARBOR_FIELD(d.robust, scale_per_median),
                         ARBOR_FIELD(d.robust, min_scale_m), ARBOR_FIELD(d.robust, max_scale_m)});
  section = "dense.lm";
  out.insert(out.end(), {ARBOR_FIELD(d.lm, max_iterations), ARBOR_FIELD(d.lm, reassociate_every),
                         ARBOR_FIELD(d.lm, min_residuals), ARBOR_FIELD(d.lm, initial_lambda),
                         ARBOR_FIELD(d.lm, max_lambda), ARBOR_FIELD(d.lm, degenerate_eigenvalue)});
  section = "recovery";
  auto& r = c.recovery;
  out.insert(out.end(),
             {ARBOR_FIELD(r, enabled), ARBOR_FIELD(r, min_relative_score), ARBOR_FIELD(r, window),
              ARBOR_FIELD(r, min_score), ARBOR_FIELD(r, max_speed_mps), ARBOR_FIELD(r, max_turn_rate_dps),
              ARBOR_FIELD(r, min_gain_factor), ARBOR_FIELD(r, min_gain)});
  return out;
}
#undef ARBOR_FIELD

std::vector<std::string> kernel_names() {
  return {to_string(RobustKernel::None), to_string(RobustKernel::Loam), to_string(RobustKernel::Bisquare)};
}

struct ReadValue {
  template <class T>
  void operator()(const detail::ValueParser& parser, T* target, const YAML::Node& node) const {
    parser(target, node);
  }
  void operator()(const detail::ValueParser& parser, RobustKernel* target, const YAML::Node& node) const {
    *target = frontend::robust_kernel_from_string(parser.choice(node, kernel_names()));
  }
  void operator()(const detail::ValueParser& parser, FrontendKind* target, const YAML::Node& node) const {
    *target = frontend::frontend_kind_from_string(parser.choice(node, {"lego", "dense"}));
  }
};

struct ValueText {
  template <class T>
  std::string operator()(const T* v) const {
    return detail::value_text(*v);
  }
  std::string operator()(const RobustKernel* v) const { return to_string(*v); }
  std::string operator()(const FrontendKind* v) const { return to_string(*v); }
};

/// The `sensor` value: a preset name, a sensor file relative to the config file, or a map.
frontend::SensorConfig read_sensor(const std::filesystem::path& file, const YAML::Node& node,
                                   const YAML::Mark& mark) {
  std::string presets;
  for (const std::string& n : frontend::sensor_preset_names()) presets += (presets.empty() ? "" : ", ") + n;
  if (node.IsMap()) return detail::read_sensor_map(file, node, "sensor", file.stem().string());
  if (!node.IsScalar()) {
    throw ConfigError(file, detail::where_of("sensor", mark),
                      "expected a sensor preset (" + presets +
                          "), the path of a sensor file or a map of sensor keys, got " +
                          detail::describe(node));
  }
  const std::string& value = node.Scalar();
  for (const std::string& n : frontend::sensor_preset_names()) {
    if (value == n) return frontend::sensor_preset(n);
  }
  std::filesystem::path path = value;
  if (path.is_relative()) path = file.parent_path() / path;
  std::error_code ec;
  if (value.empty() || !std::filesystem::exists(path, ec)) {
    throw ConfigError(file, detail::where_of("sensor", mark),
                      "not a sensor preset (" + presets + ") and no such sensor file: " + path.string());
  }
  return load_sensor(path.string());  // a sensor file, or an Ouster metadata file (.json)
}

/// The identifier of `names` that `text` mentions first as a whole word, or "" for none.
std::string first_mentioned(const std::string& text, const std::vector<std::string>& names) {
  const auto is_word = [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'; };
  std::string best;
  std::size_t best_pos = std::string::npos;
  for (const std::string& name : names) {
    for (std::size_t pos = text.find(name); pos != std::string::npos; pos = text.find(name, pos + 1)) {
      const std::size_t end = pos + name.size();
      if ((pos > 0 && is_word(text[pos - 1])) || (end < text.size() && is_word(text[end]))) continue;
      if (pos < best_pos) {
        best = name;
        best_pos = pos;
      }
      break;
    }
  }
  return best;
}

/// Validates the configs innermost first, so that the first failure comes from the one struct
/// whose fields are at `section`; its field is the first field name that the message mentions
/// (the configs word their messages differently: "LmConfig: max_iterations must be ...",
/// "mapping.min_features: must be ...").
void validate(const LidarFrontendConfig& c, const Fields& fields, const detail::MapApplier& applier,
              const std::filesystem::path& file) {
  const std::vector<std::pair<std::string, std::function<void()>>> stages{
      {"projection", [&] { c.projection.validate(); }},
      {"ground", [&] { c.ground.validate(); }},
      {"segmentation", [&] { c.segmentation.validate(); }},
      {"features", [&] { c.features.validate(); }},
      {"odometry.planar", [&] { c.odometry.planar.validate(); }},
      {"odometry.edge", [&] { c.odometry.edge.validate(); }},
      {"odometry.robust", [&] { c.odometry.robust.validate(); }},
      {"odometry.lm", [&] { c.odometry.lm.validate(); }},
      {"odometry", [&] { c.odometry.validate(); }},
      {"mapping.edge", [&] { c.mapping.edge.validate(); }},
      {"mapping.planar", [&] { c.mapping.planar.validate(); }},
      {"mapping.robust", [&] { c.mapping.robust.validate(); }},
      {"mapping.lm", [&] { c.mapping.lm.validate(); }},
      {"mapping.local_map", [&] { c.mapping.local_map.validate(); }},
      {"mapping", [&] { c.mapping.validate(); }},
      {"dense.map", [&] { c.dense.map.validate(); }},
      {"dense.lm", [&] { c.dense.lm.validate(); }},
      {"dense", [&] { c.dense.validate(); }},
      {"recovery", [&] { c.recovery.validate(); }},
      {"", [&] { c.validate(); }}};
  for (const auto& [section, check] : stages) {
    try {
      check();
    } catch (const std::invalid_argument& e) {
      std::vector<std::string> names;
      // (Not the key `frontend`: the top-level messages start "frontend.<field>: ...".)
      for (const FrontendField& f : fields)
        if (f.section == section && f.name != std::string("frontend")) names.push_back(f.name);
      std::string message = e.what();
      const std::size_t colon = message.find(": ");
      if (colon != std::string::npos && message.find(' ') > colon) message = message.substr(colon + 2);
      const std::string name = first_mentioned(e.what(), names);
      if (name.empty() && section.empty()) throw ConfigError(file, "", e.what());
      const std::string key = name.empty() ? section : section.empty() ? name : section + "." + name;
      throw ConfigError(file, detail::where_of(key, applier.mark_of(key)), name.empty() ? e.what() : message);
    }
  }
}

}  // namespace

frontend::LidarFrontendConfig read_frontend_config(const std::filesystem::path& file) {
  const YAML::Node root = detail::load_yaml_file(file, "front-end config");
  LidarFrontendConfig config;
  if (root.IsNull()) return config;  // every key is optional, so an empty file is the defaults
  detail::require_top_map(file, root, "");
  Fields fields = bind_fields(config);
  detail::MapApplier applier = detail::make_applier(file, fields, {"sensor"}, ReadValue{});
  applier.apply(root, "");
  if (applier.has("sensor")) {
    const YAML::Node node = root["sensor"];
    if (node.IsScalar() && node.Scalar() == "auto")
      config.sensor_auto = true;
    else
      config.sensor = read_sensor(file, node, applier.mark_of("sensor"));
  }
  validate(config, fields, applier, file);
  return config;
}

std::string frontend_config_to_yaml(const frontend::LidarFrontendConfig& config) {
  std::string out =
      "# ArborSLAM front end: every key of frontend::LidarFrontendConfig\n"
      "# (config/frontend/default.yaml says what each one does)\nsensor:\n";
  std::istringstream sensor(sensor_config_to_yaml(config.sensor));
  for (std::string line; std::getline(sensor, line);) {
    if (!line.empty() && line[0] != '#') out += "  " + line + "\n";
  }
  LidarFrontendConfig copy = config;
  return out + detail::keys_to_yaml(detail::key_texts(bind_fields(copy), ValueText{}));
}

void write_frontend_config(const std::filesystem::path& file, const frontend::LidarFrontendConfig& config) {
  write_text_file(file, frontend_config_to_yaml(config));
}

std::vector<std::string> frontend_config_differences(const frontend::LidarFrontendConfig& a,
                                                     const frontend::LidarFrontendConfig& b) {
  std::vector<std::string> keys;
  if (a.sensor_auto != b.sensor_auto) keys.push_back("sensor (auto)");
  for (const std::string& k : sensor_config_differences(a.sensor, b.sensor)) keys.push_back("sensor." + k);
  LidarFrontendConfig ca = a, cb = b;
  for (const std::string& k : detail::differing_keys(bind_fields(ca), bind_fields(cb))) keys.push_back(k);
  return keys;
}

}  // namespace arbor::io
