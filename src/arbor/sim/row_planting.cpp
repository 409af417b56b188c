#include "arbor/sim/row_planting.hpp"

#include <utility>

#include "arbor/sim/scene_detail.hpp"

namespace arbor::sim::detail {

SceneParts plant_rows(const SceneConfig& config, SceneLayout layout, const RowPlanting& planting) {
  Terrain terrain(config.terrain, config.seed, terrain_extent(layout), row_ridges(layout));
  Solids solids;
  for (std::size_t row = 0; row < layout.row_x_m.size(); ++row) {
    planting.plant_row(PlantRow{row, layout.row_x_m[row], layout.row_y0_m, layout.row_y1_m}, terrain, solids);
  }
  planting.ground_cover(layout, terrain, solids);
  // Border objects last: they never change the rest of the scene.
  add_border_objects(config.border, terrain, config.seed, layout, solids);
  return SceneParts{std::move(terrain), std::move(solids), std::move(layout)};
}

}  // namespace arbor::sim::detail
