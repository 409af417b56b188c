// The key table of scene files and the writer / comparison built on it.
#include "arbor/io/detail/scene_fields.hpp"
#include "arbor/io/error.hpp"
#include "arbor/io/scene_yaml.hpp"

namespace arbor::io {
namespace detail {
namespace {

// The key is the member's own name, so the file and the struct cannot drift apart by a typo.
#define ARBOR_SCENE_FIELD(member) \
  SceneField { section, #member, &object.member }

void bind_top(sim::SceneConfig& object, std::vector<SceneField>& out) {
  const std::string section = "";
  out.push_back(ARBOR_SCENE_FIELD(name));
  out.push_back(ARBOR_SCENE_FIELD(kind));
  out.push_back(ARBOR_SCENE_FIELD(seed));
  out.push_back(ARBOR_SCENE_FIELD(grid_cell_m));
}

void bind_vineyard(sim::VineyardConfig& object, std::vector<SceneField>& out) {
  const std::string section = "vineyard";
  out.push_back(ARBOR_SCENE_FIELD(plot_width_m));
  out.push_back(ARBOR_SCENE_FIELD(plot_length_m));
  out.push_back(ARBOR_SCENE_FIELD(row_spacing_m));
  out.push_back(ARBOR_SCENE_FIELD(post_spacing_min_m));
  out.push_back(ARBOR_SCENE_FIELD(post_spacing_max_m));
  out.push_back(ARBOR_SCENE_FIELD(post_height_m));
  out.push_back(ARBOR_SCENE_FIELD(post_radius_m));
  out.push_back(ARBOR_SCENE_FIELD(wire_heights_m));
  out.push_back(ARBOR_SCENE_FIELD(wire_radius_m));
  out.push_back(ARBOR_SCENE_FIELD(vine_spacing_m));
  out.push_back(ARBOR_SCENE_FIELD(trunk_radius_m));
  out.push_back(ARBOR_SCENE_FIELD(trunk_height_m));
  out.push_back(ARBOR_SCENE_FIELD(canopy_bottom_m));
  out.push_back(ARBOR_SCENE_FIELD(canopy_top_m));
  out.push_back(ARBOR_SCENE_FIELD(canopy_half_width_m));
  out.push_back(ARBOR_SCENE_FIELD(leaf_radius_m));
  out.push_back(ARBOR_SCENE_FIELD(leaf_density_per_m3));
  out.push_back(ARBOR_SCENE_FIELD(missing_plant_probability));
  out.push_back(ARBOR_SCENE_FIELD(canopy_gap_probability));
  out.push_back(ARBOR_SCENE_FIELD(grass_density_per_m2));
  out.push_back(ARBOR_SCENE_FIELD(weed_density_per_m2));
  out.push_back(ARBOR_SCENE_FIELD(grass_tuft_radius_m));
  out.push_back(ARBOR_SCENE_FIELD(headland_m));
}

void bind_orchard(sim::OrchardConfig& object, std::vector<SceneField>& out) {
  const std::string section = "orchard";
  out.push_back(ARBOR_SCENE_FIELD(plot_width_m));
  out.push_back(ARBOR_SCENE_FIELD(plot_length_m));
  out.push_back(ARBOR_SCENE_FIELD(row_spacing_m));
  out.push_back(ARBOR_SCENE_FIELD(tree_spacing_min_m));
  out.push_back(ARBOR_SCENE_FIELD(tree_spacing_max_m));
  out.push_back(ARBOR_SCENE_FIELD(trunk_radius_m));
  out.push_back(ARBOR_SCENE_FIELD(trunk_height_m));
  out.push_back(ARBOR_SCENE_FIELD(canopy_radius_min_m));
  out.push_back(ARBOR_SCENE_FIELD(canopy_radius_max_m));
  out.push_back(ARBOR_SCENE_FIELD(leaf_radius_m));
  out.push_back(ARBOR_SCENE_FIELD(leaf_density_per_m3));
  out.push_back(ARBOR_SCENE_FIELD(missing_tree_probability));
  out.push_back(ARBOR_SCENE_FIELD(grass_density_per_m2));
  out.push_back(ARBOR_SCENE_FIELD(grass_tuft_radius_m));
  out.push_back(ARBOR_SCENE_FIELD(headland_m));
}

void bind_border(sim::BorderConfig& object, std::vector<SceneField>& out) {
  const std::string section = "border";
  out.push_back(ARBOR_SCENE_FIELD(shed));
  out.push_back(ARBOR_SCENE_FIELD(water_tank));
  out.push_back(ARBOR_SCENE_FIELD(tree_line));
  out.push_back(ARBOR_SCENE_FIELD(vehicle));
}

void bind_terrain(sim::TerrainConfig& object, std::vector<SceneField>& out) {
  const std::string section = "terrain";
  out.push_back(ARBOR_SCENE_FIELD(amplitude_m));
  out.push_back(ARBOR_SCENE_FIELD(wavelength_min_m));
  out.push_back(ARBOR_SCENE_FIELD(wavelength_max_m));
  out.push_back(ARBOR_SCENE_FIELD(waves));
  out.push_back(ARBOR_SCENE_FIELD(ridge_height_m));
  out.push_back(ARBOR_SCENE_FIELD(ridge_width_m));
  out.push_back(ARBOR_SCENE_FIELD(raster_m));
}

#undef ARBOR_SCENE_FIELD

}  // namespace

std::vector<SceneField> bind_scene_fields(sim::SceneConfig& config) {
  std::vector<SceneField> fields;
  bind_top(config, fields);
  bind_vineyard(config.vineyard, fields);
  bind_orchard(config.orchard, fields);
  bind_border(config.border, fields);
  bind_terrain(config.terrain, fields);
  return fields;
}

}  // namespace detail

namespace {

/// A value as YAML text.
struct Formatter {
  template <class T>
  std::string operator()(const T* v) const {
    return detail::value_text(*v);
  }
  std::string operator()(const sim::SceneKind* v) const { return sim::to_string(*v); }
};

}  // namespace

std::string scene_config_to_yaml(const sim::SceneConfig& config) {
  sim::SceneConfig copy = config;
  return "# ArborSLAM scene: every key (see config/scenes/*.yaml for what they mean)\n" +
         detail::keys_to_yaml(detail::key_texts(detail::bind_scene_fields(copy), Formatter{}));
}

void write_scene_config(const std::filesystem::path& file, const sim::SceneConfig& config) {
  detail::write_config_file(file, scene_config_to_yaml(config));
}

std::vector<std::string> scene_config_differences(const sim::SceneConfig& a, const sim::SceneConfig& b) {
  sim::SceneConfig copy_a = a;
  sim::SceneConfig copy_b = b;
  return detail::differing_keys(detail::bind_scene_fields(copy_a), detail::bind_scene_fields(copy_b));
}

}  // namespace arbor::io
