# ArborSLAM scene: every key (see config/scenes/*.yaml for what they mean)
name: "vineyard"
kind: vineyard
seed: 1
grid_cell_m: 0.5
vineyard:
  plot_width_m: 132
  plot_length_m: 144
  row_spacing_m: 3
  post_spacing_min_m: 5
  post_spacing_max_m: 6
  post_height_m: 1.9
  post_radius_m: 0.05
  wire_heights_m: [0.8, 1.3, 1.7]
  wire_radius_m: 0.01
  vine_spacing_m: 1.2
  trunk_radius_m: 0.04
  trunk_height_m: 0.9
  canopy_bottom_m: 0.9
  canopy_top_m: 1.9
  canopy_half_width_m: 0.35
  leaf_radius_m: 0.08
  leaf_density_per_m3: 280
  missing_plant_probability: 0.04
  canopy_gap_probability: 0.05
  grass_density_per_m2: 1.5
  weed_density_per_m2: 3
  grass_tuft_radius_m: 0.08
  headland_m: 8
orchard:
  plot_width_m: 100
  plot_length_m: 120
  row_spacing_m: 5
  tree_spacing_min_m: 4
  tree_spacing_max_m: 5
  trunk_radius_m: 0.12
  trunk_height_m: 1.2
  canopy_radius_min_m: 1.3
  canopy_radius_max_m: 2
  leaf_radius_m: 0.1
  leaf_density_per_m3: 140
  missing_tree_probability: 0.03
  grass_density_per_m2: 1
  grass_tuft_radius_m: 0.08
  headland_m: 10
border:
  shed: true
  water_tank: true
  tree_line: true
  vehicle: true
terrain:
  amplitude_m: 0.3
  wavelength_min_m: 20
  wavelength_max_m: 80
  waves: 6
  ridge_height_m: 0.15
  ridge_width_m: 1.2
  raster_m: 0.05
