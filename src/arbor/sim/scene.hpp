#pragma once
// Procedural orchard and vineyard scenes: the world (terrain + solids) and its layout (rows,
// headlands), deterministic in the seed. The YAML scene files in config/scenes/ map onto SceneConfig
// (io/scene_yaml.hpp).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "arbor/sim/terrain.hpp"
#include "arbor/sim/world.hpp"

namespace arbor::sim {

enum class SceneKind { Vineyard, Orchard };

/// A recognisable object at the border of the scene.
struct Landmark {
  std::string name;               ///< "shed", "water_tank", "tree_line", "vehicle"
  Eigen::AlignedBox2f footprint;  ///< x/y extent of all its solids, m
};

/// Where the robot can drive: rows run along +y at the given x, between y0 and y1; the drivable
/// alleys lie halfway between neighbouring rows; headlands are the strips beyond y0 and y1.
struct SceneLayout {
  SceneKind kind = SceneKind::Vineyard;
  Eigen::AlignedBox2f plot;    ///< the planted rectangle, m
  std::vector<float> row_x_m;  ///< plant row centre lines, increasing
  float row_y0_m = 0.0f;       ///< start of every row (its first post or tree)
  float row_y1_m = 0.0f;       ///< end of every row (its last post or tree)
  float headland_m = 8.0f;     ///< width of the headland beyond each row end
  /// The distinct objects at the border (outside plot + headland), for pictures and place tests.
  std::vector<Landmark> landmarks;
  /// Alley centre lines between rows i and i + 1 (size = rows - 1), m.
  std::vector<float> alley_x_m() const;
  /// The plot grown by the headland width on every side: nothing but grass stands in it outside the
  /// plot, and every border object lies outside it.
  Eigen::AlignedBox2f plot_with_headland() const;
};

/// Vineyard parameters (defaults: the paper's plot, 132 m x 144 m, rows 3 m apart). The rows are
/// centred across the plot, which spans [0, plot_width_m] x [0, plot_length_m].
struct VineyardConfig {
  float plot_width_m = 132.0f;                             ///< across the rows (x), m
  float plot_length_m = 144.0f;                            ///< along the rows (y), m
  float row_spacing_m = 3.0f;                              ///< row to row, m
  float post_spacing_min_m = 5.0f;                         ///< trellis posts every 5-6 m along a row, m
  float post_spacing_max_m = 6.0f;                         ///< m
  float post_height_m = 1.9f;                              ///< above the ground, m
  float post_radius_m = 0.05f;                             ///< m
  std::vector<float> wire_heights_m = {0.8f, 1.3f, 1.7f};  ///< trellis wires above the ground (1-4), m
  float wire_radius_m = 0.01f;                             ///< inflated a little for beam divergence, m
  float vine_spacing_m = 1.2f;                             ///< one trunk per vine, m
  float trunk_radius_m = 0.04f;                            ///< m (each vine varies by +-20 %)
  float trunk_height_m = 0.9f;                             ///< where the cordon arms run along the row, m
  float canopy_bottom_m = 0.9f;                            ///< canopy band above the ground, m
  float canopy_top_m = 1.9f;                               ///< m
  float canopy_half_width_m = 0.35f;                       ///< across the row, m
  float leaf_radius_m = 0.08f;              ///< mean leaf-element radius (each varies by +-30 %), m
  float leaf_density_per_m3 = 280.0f;       ///< leaf elements per cubic metre of canopy
  float missing_plant_probability = 0.04f;  ///< a vine (trunk and canopy) is absent
  float canopy_gap_probability = 0.05f;     ///< chance that a 1 m stretch of canopy is bare
  float grass_density_per_m2 = 1.5f;        ///< tufts near the ground in the alleys and headlands
  float weed_density_per_m2 = 3.0f;         ///< tufts in the strip under the vines (canopy width)
  float grass_tuft_radius_m = 0.08f;        ///< mean tuft element radius (each varies by +-50 %), m
  float headland_m = 8.0f;                  ///< free strip beyond each row end, m
};

/// Orchard parameters: trees 4-5 m apart in rows 4-6 m apart, within [0, width] x [0, length].
struct OrchardConfig {
  float plot_width_m = 100.0f;         ///< across the rows (x), m
  float plot_length_m = 120.0f;        ///< along the rows (y), m
  float row_spacing_m = 5.0f;          ///< m
  float tree_spacing_min_m = 4.0f;     ///< m
  float tree_spacing_max_m = 5.0f;     ///< m
  float trunk_radius_m = 0.12f;        ///< m (each tree varies by +-15 %)
  float trunk_height_m = 1.2f;         ///< to the canopy, m (each tree varies by +-10 %)
  float canopy_radius_min_m = 1.3f;    ///< radius of the whole canopy, m
  float canopy_radius_max_m = 2.0f;    ///< m
  float leaf_radius_m = 0.1f;          ///< mean leaf-element radius (each varies by +-30 %), m
  float leaf_density_per_m3 = 140.0f;  ///< leaf elements per cubic metre of canopy
  float missing_tree_probability = 0.03f;
  float grass_density_per_m2 = 1.0f;  ///< tufts in the alleys and headlands
  float grass_tuft_radius_m = 0.08f;  ///< m
  float headland_m = 10.0f;           ///< free strip beyond each row end, m
};

/// Distinct objects at the border, so that some places are recognisable.
struct BorderConfig {
  bool shed = true;        ///< concrete walls and a metal roof, north of the plot
  bool water_tank = true;  ///< metal cylinder, east of the plot
  bool tree_line = true;   ///< trees along the west side
  bool vehicle = true;     ///< parked vehicle, south of the plot
};

struct SceneConfig {
  std::string name = "vineyard";
  SceneKind kind = SceneKind::Vineyard;
  std::uint64_t seed = 1;
  VineyardConfig vineyard;  ///< used when kind == Vineyard
  OrchardConfig orchard;    ///< used when kind == Orchard
  BorderConfig border;
  TerrainConfig terrain;
  float grid_cell_m = 0.5f;  ///< ray-casting grid cell size, m
  /// Ground kept free, a road for a recorded drive (`arbor simulate --route-file`): every solid
  /// (tree, vine, leaf, post, wire, border object) reaching within clear_half_width_m of this
  /// polyline is left out of the world. Empty: nothing is cleared. Not read from YAML.
  std::vector<Eigen::Vector2f> clear_path;
  float clear_half_width_m = 2.5f;  ///< m
  /// Throws std::invalid_argument("<section>.<field>: <why>") for an out-of-range value; top-level
  /// fields have no section ("grid_cell_m: ..."), terrain fields are reported as "terrain.<field>".
  void validate() const;
};

struct Scene {
  World world;
  SceneLayout layout;
};

/// The pieces of a scene before the ray-casting structure is built: the terrain (with a ridge along
/// every row; its extent covers the plot, the headlands and the border objects), the solids and
/// the layout. Every solid stands on this terrain.
struct SceneParts {
  Terrain terrain;
  Solids solids;
  SceneLayout layout;
};

/// The generators behind build_scene (validate the config first; they ignore config.kind).
SceneParts generate_vineyard(const SceneConfig& config);
SceneParts generate_orchard(const SceneConfig& config);
/// Dispatches on config.kind.
SceneParts generate_scene_parts(const SceneConfig& config);

/// Removes every solid reaching within half_width_m of the polyline `path` (see SceneConfig).
void clear_along(Solids& solids, const std::vector<Eigen::Vector2f>& path, float half_width_m);

/// Builds the world of `config` (validated first). Same config and seed give the same world.
Scene build_scene(const SceneConfig& config);

/// Built-in defaults for "vineyard" and "orchard" (equal to config/scenes/<name>.yaml); throws
/// std::invalid_argument otherwise.
SceneConfig scene_preset(const std::string& name);
std::vector<std::string> scene_preset_names();

SceneKind scene_kind_from_string(const std::string& name);  ///< "vineyard" | "orchard", else throws
std::string to_string(SceneKind kind);

}  // namespace arbor::sim
