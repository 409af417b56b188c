// The orchard: trees 4-5 m apart in rows along y, a trunk and an irregular round crown of leaf
// spheres (a few overlapping blobs, with a branch to each), missing trees, grass, border objects.
#include <algorithm>
#include <cmath>
#include <vector>

#include "arbor/sim/row_planting.hpp"
#include "arbor/sim/scene.hpp"
#include "arbor/sim/scene_detail.hpp"

namespace arbor::sim {
namespace {

using detail::Blob;
using detail::stream_key;
using detail::Tag;

SceneLayout orchard_layout(const OrchardConfig& o) {
  SceneLayout layout;
  layout.kind = SceneKind::Orchard;
  layout.plot =
      Eigen::AlignedBox2f(Eigen::Vector2f(0.0f, 0.0f), Eigen::Vector2f(o.plot_width_m, o.plot_length_m));
  layout.row_x_m = detail::row_positions(o.plot_width_m, o.row_spacing_m);
  // The first and last trees stand a crown radius inside the plot, so no crown reaches the headland.
  const float inset = std::min(o.canopy_radius_max_m, 0.5f * o.plot_length_m);
  layout.row_y0_m = inset;
  layout.row_y1_m = o.plot_length_m - inset;
  layout.headland_m = o.headland_m;
  return layout;
}

/// A crown of radius R centred above the trunk: a main blob and 2-5 smaller ones around it, all
/// within R of the crown centre horizontally and none lower than the trunk's upper part.
std::vector<Blob> crown_blobs(const Eigen::Vector3f& trunk_top, float trunk_height_m, float crown_radius_m,
                              CounterRng& rng) {
  const float R = crown_radius_m;
  const Eigen::Vector3f centre = trunk_top + Eigen::Vector3f(0.0f, 0.0f, 0.8f * R);
  std::vector<Blob> blobs{Blob{centre, 0.7f * R}};
  const int extra = rng.uniform_int(2, 5);
  const float lowest = trunk_top.z() - 0.2f * trunk_height_m;
  for (int i = 0; i < extra; ++i) {
    const float azimuth = rng.uniform(0.0f, 6.2831853f);
    const float elevation = rng.uniform(-0.3f, 0.7f);
    const float distance = R * rng.uniform(0.25f, 0.45f);
    const float radius = R * rng.uniform(0.4f, 0.55f);
    Eigen::Vector3f c =
        centre + distance * Eigen::Vector3f(std::cos(elevation) * std::cos(azimuth),
                                            std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
    c.z() = std::max(c.z(), lowest + radius);
    blobs.push_back(Blob{c, radius});
  }
  return blobs;
}

void add_tree(const OrchardConfig& o, const Terrain& terrain, float x, float y, CounterRng& rng,
              Solids& solids) {
  const float tx = x + rng.uniform(-0.1f, 0.1f);
  const float ty = y + rng.uniform(-0.1f, 0.1f);
  const float radius = o.trunk_radius_m * rng.uniform(0.85f, 1.15f);
  const float height = o.trunk_height_m * rng.uniform(0.9f, 1.1f);
  const Eigen::Vector3f base(tx, ty, terrain.height(tx, ty));
  solids.cylinders.push_back(VerticalCylinder{base, radius, height, Material::Wood});
  const Eigen::Vector3f top = base + Eigen::Vector3f(0.0f, 0.0f, height);
  const float crown = rng.uniform(o.canopy_radius_min_m, o.canopy_radius_max_m);
  const std::vector<Blob> blobs = crown_blobs(top, height, crown, rng);
  for (const Blob& b : blobs)
    solids.capsules.push_back(Capsule{top, b.centre, 0.4f * radius, Material::Wood});
  detail::add_leaf_blobs(blobs, o.leaf_density_per_m3, o.leaf_radius_m, detail::kOrchardShell_m, rng, solids);
}

}  // namespace

SceneParts generate_orchard(const SceneConfig& config) {
  config.validate();
  const OrchardConfig& o = config.orchard;
  detail::RowPlanting planting;
  planting.plant_row = [&](const detail::PlantRow& row, const Terrain& terrain, Solids& solids) {
    CounterRng row_rng(stream_key(config.seed, Tag::Trees, row.index));
    const std::vector<float> ys =
        detail::spaced_positions(row.y0_m, row.y1_m, o.tree_spacing_min_m, o.tree_spacing_max_m, row_rng);
    for (std::size_t k = 0; k < ys.size(); ++k) {
      CounterRng rng(stream_key(config.seed, Tag::Trees, row.index, k));
      if (rng.bernoulli(o.missing_tree_probability)) continue;
      add_tree(o, terrain, row.x_m, ys[k], rng, solids);
    }
  };
  planting.ground_cover = [&](const SceneLayout& layout, const Terrain& terrain, Solids& solids) {
    detail::add_grass(layout.plot_with_headland(), o.grass_density_per_m2, o.grass_tuft_radius_m, terrain,
                      stream_key(config.seed, Tag::Grass), solids);
  };
  return detail::plant_rows(config, orchard_layout(o), planting);
}

}  // namespace arbor::sim
