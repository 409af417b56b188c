# The vineyard of the paper: a 132 m x 144 m plot in Huantai County (N37.07420 E117.91777),
# ridge-planted rows 3 m apart running north-south (along +y). `arbor simulate --scene vineyard`
# uses exactly these values (they equal the built-in preset); copy this file to change them.
# Every key is optional except `kind`: a key left out keeps the preset's value.
# Units: metres, world frame x east, y north, z up; the plot spans [0, 132] x [0, 144].

name: vineyard
kind: vineyard          # vineyard | orchard: the preset this file starts from
seed: 1                 # the same seed gives the same world, bit for bit
grid_cell_m: 0.5        # ray-casting grid cell; a cell in a canopy holds ~50 leaf spheres

vineyard:
  plot_width_m: 132     # across the rows (x): 44 rows, the outer ones 1.5 m inside the edge
  plot_length_m: 144    # along the rows (y)
  row_spacing_m: 3
  headland_m: 8         # free strip beyond both row ends, for turning

  # Trellis: posts every 5-6 m (random, both row ends have one), wires between neighbouring posts.
  post_spacing_min_m: 5
  post_spacing_max_m: 6
  post_height_m: 1.9
  post_radius_m: 0.05
  wire_heights_m: [0.8, 1.3, 1.7]   # 1-4 wires, above the ground at the posts
  wire_radius_m: 0.01   # ~3x a real wire: a beam is a few cm wide at 10 m

  # Vines: a trunk per plant, cordon arms along the row at the trunk's top.
  vine_spacing_m: 1.2
  trunk_radius_m: 0.04
  trunk_height_m: 0.9
  missing_plant_probability: 0.04   # no trunk and no canopy: a 1.2 m hole in the row

  # Canopy: a band of many small leaf spheres (material Leaf), not a solid box. Each vine varies
  # its leaf density (x0.6-1.4), width (x0.75-1.25), top (-0.2..+0.1 m) and bottom (-0.05..+0.1 m);
  # the cross-section is a rounded rectangle (|u|^4 + |w|^4 <= 1).
  canopy_bottom_m: 0.9
  canopy_top_m: 1.9
  canopy_half_width_m: 0.35
  canopy_gap_probability: 0.05      # per 1 m stretch of row: bare
  #
  # Leaf size and density: a beam crossing leaf spheres of radius r at n per m^3 meets one every
  # 1 / (n pi r^2) metres, and a leaf returns it with LidarModel::leaf_return_probability (0.55),
  # so returns are exponential in depth with rate mu = 0.55 n pi r^2. With r = 0.08 m (mean
  # r^2 is 1.03 r^2 for the +-30 % spread) and n = 280: n pi r^2 = 5.8 /m, mu = 3.2 /m, so about
  # 80 % of returns come from the outer 0.5 m and ~10 % of the beams cross the 0.7 m band without a
  # return (more through thin plants and gaps). Measured by brute force on this canopy (test
  # Vineyard.CanopyIsSemiOpaque): 87 % of the beams that meet leaves return, 98 % of those within
  # 0.5 m of the first leaf, 13 % pass through. The same opacity with smaller leaves needs n ~ 1/r^2
  # more of them, and the count is what costs memory and ray-casting time: the plot holds 44 rows x
  # 144 m x 0.7 m x 0.93 m (mean height) x 0.93 (cross-section) x 0.91 (missing vines, gaps)
  # ~ 3,500 m^3 of canopy, i.e. ~0.97 M leaves here (plus ~75 k in the tree line, ~23 MB of solids
  # in all), while r = 0.05 m would need ~2.5 M. Keep the total below ~1.5 M.
  leaf_radius_m: 0.08
  leaf_density_per_m3: 280

  # Ground cover: tufts of 1-3 small Grass spheres, partly sunk into the ground (at most ~0.3 m
  # tall), over the alleys and headlands, and denser weeds in the strip under the vines.
  grass_density_per_m2: 1.5
  weed_density_per_m2: 3
  grass_tuft_radius_m: 0.08

# The orchard section is used only with kind: orchard (see orchard.yaml); it is checked anyway.

# Recognisable objects beyond the headlands, 3 m clear of plot + headland.
border:
  shed: true            # concrete walls, metal roof, north of the plot
  water_tank: true      # metal cylinder, east of the plot
  tree_line: true       # big trees along the west side
  vehicle: true         # parked vehicle, south of the plot

# Ground: random plane waves (centimetres to ~0.3 m over tens of metres) plus a ridge under every row.
terrain:
  amplitude_m: 0.3
  wavelength_min_m: 20
  wavelength_max_m: 80
  waves: 6
  ridge_height_m: 0.15
  ridge_width_m: 1.2
  raster_m: 0.05        # height raster (bilinear)
