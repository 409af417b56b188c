// The vineyard of the paper: ridge-planted rows along y, trellis posts and wires, one trunk per vine
// with cordon arms, a canopy of many small leaf spheres with per-plant variation, bare stretches and
// missing vines, grass in the alleys and weeds under the vines, border objects beyond the headlands.
#include <algorithm>
#include <cmath>
#include <vector>

#include "arbor/sim/row_planting.hpp"
#include "arbor/sim/scene.hpp"
#include "arbor/sim/scene_detail.hpp"

namespace arbor::sim {
namespace {

using detail::stream_key;
using detail::Tag;

/// Bare stretches of canopy are decided per metre of row, independently of the plants.
constexpr float kGapStretch_m = 1.0f;

SceneLayout vineyard_layout(const VineyardConfig& v) {
  SceneLayout layout;
  layout.kind = SceneKind::Vineyard;
  layout.plot =
      Eigen::AlignedBox2f(Eigen::Vector2f(0.0f, 0.0f), Eigen::Vector2f(v.plot_width_m, v.plot_length_m));
  layout.row_x_m = detail::row_positions(v.plot_width_m, v.row_spacing_m);
  layout.row_y0_m = 0.0f;
  layout.row_y1_m = v.plot_length_m;
  layout.headland_m = v.headland_m;
  return layout;
}

struct RowContext {
  const VineyardConfig& v;
  const Terrain& terrain;
  std::uint64_t seed;
  std::uint64_t row;
  float x;
  float y0, y1;
};

void add_trellis(const RowContext& c, Solids& solids) {
  CounterRng rng(stream_key(c.seed, Tag::Posts, c.row));
  const std::vector<float> ys =
      detail::spaced_positions(c.y0, c.y1, c.v.post_spacing_min_m, c.v.post_spacing_max_m, rng);
  std::vector<Eigen::Vector3f> bases;
  for (float y : ys) {
    bases.emplace_back(c.x, y, c.terrain.height(c.x, y));
    solids.cylinders.push_back(
        VerticalCylinder{bases.back(), c.v.post_radius_m, c.v.post_height_m, Material::Wood});
  }
  for (std::size_t i = 1; i < bases.size(); ++i) {
    for (float h : c.v.wire_heights_m) {
      const Eigen::Vector3f up(0.0f, 0.0f, h);
      solids.capsules.push_back(Capsule{bases[i - 1] + up, bases[i] + up, c.v.wire_radius_m, Material::Wire});
    }
  }
}

bool is_bare(const RowContext& c, float y) {
  const auto stretch = static_cast<std::uint64_t>(std::max(0.0f, (y - c.y0) / kGapStretch_m));
  return to_unit(stream_key(c.seed, Tag::CanopyGaps, c.row, stretch)) < c.v.canopy_gap_probability;
}

/// Leaves of one vine over [ya, yb] of the row, with this plant's density, width and height.
void add_vine_canopy(const RowContext& c, float ya, float yb, CounterRng& rng, Solids& solids) {
  const VineyardConfig& v = c.v;
  const float density = v.leaf_density_per_m3 * rng.uniform(0.6f, 1.4f);
  const float half_width = v.canopy_half_width_m * rng.uniform(0.75f, 1.25f);
  const float bottom = v.canopy_bottom_m + rng.uniform(-0.05f, 0.1f);
  const float top = std::max(bottom + 0.1f, v.canopy_top_m + rng.uniform(-0.2f, 0.1f));
  const float centre_x = c.x + rng.uniform(-0.04f, 0.04f);
  const float mid = 0.5f * (top + bottom);
  const float half_height = 0.5f * (top - bottom);
  const double box_volume = 2.0 * half_width * (yb - ya) * (top - bottom);
  const std::uint64_t trials = rng.stochastic_round(density * box_volume);
  for (std::uint64_t i = 0; i < trials; ++i) {
    const float u = rng.uniform(-1.0f, 1.0f);
    const float w = rng.uniform(-1.0f, 1.0f);
    const float y = rng.uniform(ya, yb);
    const float r = v.leaf_radius_m * rng.uniform(0.7f, 1.3f);
    // Cross-section |u|^4 + |w|^4 <= 1: a rounded rectangle, as a trimmed hedge looks end-on.
    if (u * u * u * u + w * w * w * w > 1.0f || is_bare(c, y)) continue;
    const float z = c.terrain.height(c.x, y) + mid + w * half_height;
    solids.spheres.push_back(Sphere{Eigen::Vector3f(centre_x + u * half_width, y, z), r, Material::Leaf});
  }
}

/// Trunks, cordon arms and canopies. Each vine owns the stretch of row around its nominal place,
/// so a missing vine leaves a gap of one vine spacing.
void add_vines(const RowContext& c, Solids& solids) {
  const VineyardConfig& v = c.v;
  const float length = c.y1 - c.y0;
  const int plants = std::max(1, static_cast<int>(std::floor(length / v.vine_spacing_m + 1e-4f)));
  const float spacing = length / static_cast<float>(plants);
  for (int k = 0; k < plants; ++k) {
    CounterRng rng(stream_key(c.seed, Tag::Vines, c.row, k));
    if (rng.bernoulli(v.missing_plant_probability)) continue;
    const float ya = c.y0 + static_cast<float>(k) * spacing;
    const float yb = ya + spacing;
    const float y = 0.5f * (ya + yb) + rng.uniform(-0.1f, 0.1f) * spacing;
    const float x = c.x + rng.uniform(-0.03f, 0.03f);
    const float radius = v.trunk_radius_m * rng.uniform(0.8f, 1.2f);
    const float height = v.trunk_height_m * rng.uniform(0.95f, 1.05f);
    const Eigen::Vector3f base(x, y, c.terrain.height(x, y));
    solids.cylinders.push_back(VerticalCylinder{base, radius, height, Material::Wood});
    const Eigen::Vector3f top = base + Eigen::Vector3f(0.0f, 0.0f, height);
    for (float end_y : {std::max(c.y0, y - 0.45f * spacing), std::min(c.y1, y + 0.45f * spacing)}) {
      const Eigen::Vector3f end(c.x, end_y, c.terrain.height(c.x, end_y) + v.trunk_height_m);
      solids.capsules.push_back(Capsule{top, end, 0.6f * radius, Material::Wood});
    }
    add_vine_canopy(c, ya, yb, rng, solids);
  }
}

void add_ground_cover(const VineyardConfig& v, const SceneLayout& layout, const Terrain& terrain,
                      std::uint64_t seed, Solids& solids) {
  detail::add_grass(layout.plot_with_headland(), v.grass_density_per_m2, v.grass_tuft_radius_m, terrain,
                    stream_key(seed, Tag::Grass), solids);
  for (std::size_t row = 0; row < layout.row_x_m.size(); ++row) {
    const float x = layout.row_x_m[row];
    const Eigen::AlignedBox2f strip(Eigen::Vector2f(x - v.canopy_half_width_m, layout.row_y0_m),
                                    Eigen::Vector2f(x + v.canopy_half_width_m, layout.row_y1_m));
    detail::add_grass(strip, v.weed_density_per_m2, v.grass_tuft_radius_m, terrain,
                      stream_key(seed, Tag::Weeds, row), solids);
  }
}

}  // namespace

SceneParts generate_vineyard(const SceneConfig& config) {
  config.validate();
  const VineyardConfig& v = config.vineyard;
  detail::RowPlanting planting;
  planting.plant_row = [&](const detail::PlantRow& row, const Terrain& terrain, Solids& solids) {
    const RowContext c{v, terrain, config.seed, row.index, row.x_m, row.y0_m, row.y1_m};
    add_trellis(c, solids);
    add_vines(c, solids);
  };
  planting.ground_cover = [&](const SceneLayout& layout, const Terrain& terrain, Solids& solids) {
    add_ground_cover(v, layout, terrain, config.seed, solids);
  };
  return detail::plant_rows(config, vineyard_layout(v), planting);
}

}  // namespace arbor::sim
