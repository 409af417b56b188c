# An orchard: trees 4-5 m apart in rows 5 m apart (rows along +y), trunks and irregular round
# crowns. `arbor simulate --scene orchard` uses exactly these values (they equal the built-in
# preset). Every key is optional except `kind`: a key left out keeps the preset's value.
# Units: metres, world frame x east, y north, z up; the plot spans [0, 100] x [0, 120].

name: orchard
kind: orchard           # vineyard | orchard: the preset this file starts from
seed: 1                 # the same seed gives the same world, bit for bit
grid_cell_m: 0.5        # ray-casting grid cell

orchard:
  plot_width_m: 100     # across the rows (x): 20 rows, the outer ones half a spacing inside
  plot_length_m: 120    # along the rows (y); the end trees stand a crown radius inside
  row_spacing_m: 5      # 4-6 m in real orchards; must exceed canopy_radius_max_m
  headland_m: 10        # free strip beyond both row ends, for turning
  tree_spacing_min_m: 4 # random spacing along a row, both row ends have a tree
  tree_spacing_max_m: 5
  missing_tree_probability: 0.03

  # A tree: a trunk (radius x0.85-1.15, height x0.9-1.1), a crown of radius 1.3-2.0 m made of a
  # main blob and 2-5 smaller overlapping ones, a branch (Wood capsule) from the trunk top to each.
  trunk_radius_m: 0.12
  trunk_height_m: 1.2
  canopy_radius_min_m: 1.3
  canopy_radius_max_m: 2

  # Leaves fill the outer 1 m of each crown (deeper ones are never seen). A beam crossing leaf
  # spheres of radius r at n per m^3 returns at rate mu = 0.55 n pi r^2 per metre (0.55 is
  # LidarModel::leaf_return_probability). r = 0.1 m, n = 140: n pi r^2 = 4.5 /m, mu = 2.5 /m:
  # by brute force over these crowns, 96 % of the beams that meet leaves return, 88 % of them
  # within 0.5 m of the first leaf, 4 % pass through. The 20 rows x 27 trees hold ~0.6 M leaves.
  leaf_radius_m: 0.1
  leaf_density_per_m3: 140

  # Ground cover: tufts of 1-3 small Grass spheres over the alleys and headlands.
  grass_density_per_m2: 1
  grass_tuft_radius_m: 0.08

# Recognisable objects beyond the headlands, 3 m clear of plot + headland.
border:
  shed: true            # concrete walls, metal roof, north of the plot
  water_tank: true      # metal cylinder, east of the plot
  tree_line: true       # big trees along the west side
  vehicle: true         # parked vehicle, south of the plot

# Ground: random plane waves plus a low, broad berm under every tree row.
terrain:
  amplitude_m: 0.3
  wavelength_min_m: 20
  wavelength_max_m: 80
  waves: 6
  ridge_height_m: 0.1
  ridge_width_m: 1.6
  raster_m: 0.05        # height raster (bilinear)
