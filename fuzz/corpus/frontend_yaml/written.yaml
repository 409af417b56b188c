# ArborSLAM front end: every key of frontend::LidarFrontendConfig
# (config/frontend/default.yaml says what each one does)
sensor:
  name: "os1-64"
  columns: 1024
  rate_hz: 10
  min_range_m: 0.3
  max_range_m: 120
  mount_height_m: 1
  mount_pitch_deg: 0
  mount_roll_deg: 0
  use_ring_field: true
  ring_from_scan_order: false
  ground_rows: 28
  elevation_deg: [-22.5, -21.785715, -21.071428, -20.357143, -19.642857, -18.928572, -18.214285, -17.5, -16.785715, -16.071428, -15.357142, -14.642858, -13.928572, -13.214286, -12.5, -11.785714, -11.071428, -10.357142, -9.642858, -8.928572, -8.214286, -7.5, -6.785714, -6.071429, -5.357143, -4.642857, -3.9285715, -3.2142856, -2.5, -1.7857143, -1.0714285, -0.35714287, 0.35714287, 1.0714285, 1.7857143, 2.5, 3.2142856, 3.9285715, 4.642857, 5.357143, 6.071429, 6.785714, 7.5, 8.214286, 8.928572, 9.642858, 10.357142, 11.071428, 11.785714, 12.5, 13.214286, 13.928572, 14.642858, 15.357142, 16.071428, 16.785715, 17.5, 18.214285, 18.928572, 19.642857, 20.357143, 21.071428, 21.785715, 22.5]
deskew: true
deskew_planar_only: true
deskew_velocity_window: 10
min_odometry_features: 20
projection:
  threads: 0
ground:
  max_angle_deg: 12
  max_slope_deg: 35
  max_turn_deg: 20
  min_bend_step_m: 0.08
  max_height_offset_m: 0.3
  max_grade: 0.15
segmentation:
  theta_deg: 60
  join_range_gap_m: 0.1
  min_cluster_points: 30
  min_line_points: 5
  min_rows: 3
  merge_leftovers: true
  merge_window_rows: 2
  merge_window_cols: 1
  merge_range_m: 0.1
  merge_range_fraction: 0.01
features:
  neighbours_per_side: 5
  sub_regions: 6
  edge_threshold: 0.1
  surf_threshold: 0.1
  max_sharp: 2
  max_less_sharp: 20
  max_flat: 4
  less_flat_leaf_m: 0.2
  ground_column_stride: 5
  occlusion_jump_m: 0.3
  max_column_gap: 10
  parallel_beam_deg: 10
  threads: 0
odometry:
  step_tolerance_rad: 1e-04
  step_tolerance_m: 1e-04
  passes: 2
  edge_step_plane_stride: 0
  threads: 0
  edge:
    line_neighbours: 5
    line_min_eigen_ratio: 3
    plane_neighbours: 5
    plane_max_point_dist_m: 0.2
    plane_min_spread_ratio: 0.02
    max_neighbour_dist_m: 2
    reuse_within_m: 0.03
  planar:
    line_neighbours: 5
    line_min_eigen_ratio: 3
    plane_neighbours: 5
    plane_max_point_dist_m: 0.2
    plane_min_spread_ratio: 0.02
    max_neighbour_dist_m: 3
    reuse_within_m: 0.03
  robust:
    kernel: bisquare
    scale_per_median: 3
    min_scale_m: 0.1
    max_scale_m: 2
  lm:
    max_iterations: 30
    reassociate_every: 5
    min_residuals: 10
    initial_lambda: 1e-04
    max_lambda: 1e+06
    degenerate_eigenvalue: 0.01
mapping:
  step_tolerance_rad: 1e-05
  step_tolerance_m: 1e-04
  scan_edge_leaf_m: 0.2
  scan_surf_leaf_m: 0.3
  min_features: 100
  keyframe_distance_m: 1
  keyframe_angle_rad: 0.2
  edge:
    line_neighbours: 5
    line_min_eigen_ratio: 3
    plane_neighbours: 5
    plane_max_point_dist_m: 0.2
    plane_min_spread_ratio: 0.02
    max_neighbour_dist_m: 1
    reuse_within_m: 0.03
  planar:
    line_neighbours: 5
    line_min_eigen_ratio: 3
    plane_neighbours: 5
    plane_max_point_dist_m: 0.2
    plane_min_spread_ratio: 0.02
    max_neighbour_dist_m: 1
    reuse_within_m: 0.03
  robust:
    kernel: bisquare
    scale_per_median: 3
    min_scale_m: 0.1
    max_scale_m: 2
  lm:
    max_iterations: 30
    reassociate_every: 5
    min_residuals: 10
    initial_lambda: 1e-04
    max_lambda: 1e+06
    degenerate_eigenvalue: 0.01
  local_map:
    radius_m: 50
    max_keyframes: 50
    edge_leaf_m: 0.2
    surf_leaf_m: 0.3
