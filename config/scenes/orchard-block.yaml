# A large orchard block, for long recorded drives (`arbor simulate --scene config/scenes/orchard-block.yaml
# --route-file POSES`): the trees of the `orchard` preset over 600 m x 600 m, room for the 3.7 km of
# KITTI 00 (564 m x 496 m of ground) with its revisits. A road is cleared along the drive.
# Leaves are fewer and larger than the preset's, with the same n pi r^2 (22.4 x 0.25^2 = 140 x 0.1^2,
# so the same rate of returns per metre of crown crossed): a block of 14,000 trees would otherwise
# hold over 15 M leaf spheres.

name: orchard-block
kind: orchard
seed: 1
grid_cell_m: 0.5

orchard:
  plot_width_m: 600
  plot_length_m: 600
  leaf_radius_m: 0.25
  leaf_density_per_m3: 22.4

terrain:
  raster_m: 0.2         # the preset's 0.05 m would be 2^27 nodes over this extent
