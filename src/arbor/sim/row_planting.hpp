#pragma once
// The frame that the row-planted scene generators (vineyard.cpp, orchard.cpp) share: the terrain
// under the layout with a ridge along every row, one planting pass per row, the ground cover, and
// the border objects last. The order is part of the scene: it fixes the order of the solids.
#include <cstddef>
#include <functional>

#include "arbor/sim/scene.hpp"
#include "arbor/sim/terrain.hpp"
#include "arbor/sim/world.hpp"

namespace arbor::sim::detail {

/// One plant row of a layout as its planting pass sees it.
struct PlantRow {
  std::size_t index;  ///< position in layout.row_x_m; keys the row's random streams
  float x_m;          ///< centre line, m
  float y0_m;         ///< first plant position along the row, m
  float y1_m;         ///< last plant position along the row, m
};

/// What a row-planted scene puts on its terrain.
struct RowPlanting {
  /// Plants one row: trees, or trellis and vines. Called for every row in order of x.
  std::function<void(const PlantRow& row, const Terrain& terrain, Solids& solids)> plant_row;
  /// Ground cover, after all rows: grass in the alleys and headlands, weeds under the plants.
  std::function<void(const SceneLayout& layout, const Terrain& terrain, Solids& solids)> ground_cover;
};

/// The scene of `layout` with `planting` on it; uses config.terrain, config.seed and config.border,
/// which the caller has validated.
SceneParts plant_rows(const SceneConfig& config, SceneLayout layout, const RowPlanting& planting);

}  // namespace arbor::sim::detail
