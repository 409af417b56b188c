# ArborSLAM front end (LeGO-LOAM): every key of frontend::LidarFrontendConfig with its default.
# `arbor run --config FILE` reads a file like this one; every key is optional (a key left out keeps
# the default shown here), so a config only needs the keys it changes. Keys are the C++ field names
# (src/arbor/frontend/*.hpp say more about each); every run writes its effective config as
# config.yaml next to summary.json, which reads back to the same run.

# A preset (os1-64, os1-64-2048, hdl-64e, vlp-16, os0/os1/os2-32/64/128, vlp-32c, hdl-32e,
# pandar-xt32, pandar-qt64), the path of a sensor file (relative to this file, see config/sensors/) or of an
# Ouster metadata JSON, an inline map of sensor keys, or auto (fitted to the recording's first
# scans when the run starts; see `arbor sensor fit`). `arbor run --sensor` overrides it.
sensor: os1-64

frontend: lego                # lego (LeGO-LOAM, the paper's; needs the beam table) or dense (any LiDAR: see dense below)
deskew: true                  # deskew scans that carry per-point times at constant velocity
deskew_planar_only: true      # deskew with the planar motion only (x, y, yaw): roll, pitch, z are vibration
deskew_velocity_window: 10    # deskew velocity = mean over this many past scans (>= 1)
redeskew_gap_periods: 1.5     # scans further apart than this many sweeps are deskewed again with their own interval's motion (0: never)
min_odometry_features: 20     # fewer sharp + flat points: keep the constant-velocity guess, warn
max_prediction_gap_s: 1       # a longer stamp gap (clock jump, dropout) is not extrapolated, s

scan_check:                   # a scan failing these is skipped with a warning (counted in summary.json)
  min_points: 100             # fewer finite points: too_few_points
  max_beam_offset: 0.3        # median elevation offset from the sensor's beams, in beam spacings: wrong_sensor
  max_outside_fraction: 0.1   # fraction of points outside the beam table: wrong_sensor
  min_beams_hit: 0.6          # fraction of the spanned beams with points, below it: wrong_sensor

projection:
  threads: 0                  # range-image projection: 0 = all cores, 1 = serial, n = n threads

ground:
  max_angle_deg: 12           # step between vertical neighbours within this of the ground plane is ground, deg
  max_slope_deg: 35           # a steeper step up to this is ground where the ground bends (ridges, hills), deg
  max_turn_deg: 20            # ... if the slope turns by at most this from the pair below, deg
  min_bend_step_m: 0.08       # ... and the step is at least this long, m
  max_height_offset_m: 0.3    # ground lies within this of the plane under the sensor, m
  max_grade: 0.15             # ... plus this fraction of the horizontal distance (0.15 = 15 % grade)

segmentation:
  theta_deg: 60               # neighbours join when the angle beta exceeds this (LeGO-LOAM: 60), deg
  join_range_gap_m: 0.1       # neighbours whose ranges differ by at most this join whatever beta, m
  min_cluster_points: 30      # a cluster this large is kept
  min_line_points: 5          # a smaller cluster with this many points ...
  min_rows: 3                 # ... over this many rows is kept too (trunks, posts)
  merge_leftovers: true       # second pass: re-cluster rejected points by row, column and range
  merge_window_rows: 2        # rows either side searched by the second pass
  merge_window_cols: 1        # columns either side searched by the second pass
  merge_range_m: 0.1          # range difference allowed in the second pass, m ...
  merge_range_fraction: 0.01  # ... plus this fraction of the range

features:
  neighbours_per_side: 5      # points each side in the roughness window
  sub_regions: 6              # per row, selected independently so features spread around the scan
  edge_threshold: 0.1         # roughness c above this may be an edge point, m^2
  surf_threshold: 0.1         # roughness c below this may be a flat point, m^2
  max_sharp: 2                # sharp points per sub-region
  max_less_sharp: 20          # less-sharp points per sub-region, the sharp ones included
  max_flat: 4                 # flat points per sub-region
  less_flat_leaf_m: 0.2       # voxel leaf of a row's less-flat points (0 keeps all), m
  ground_column_stride: 5     # ground pixels enter the cloud every this many columns
  occlusion_jump_m: 0.3       # range step between consecutive points that marks an occlusion, m
  max_column_gap: 10          # consecutive points farther apart than this many columns are not adjacent
  parallel_beam_deg: 10       # rejected when both half-windows meet the beam below this angle, deg
  threads: 0                  # rows in parallel: 0 = all cores (same result)

odometry:                     # scan-to-scan, two-step LM: planar (tz, roll, pitch) then edge (tx, ty, yaw)
  step_tolerance_rad: 0.0001  # converged when every angle increment is below this, rad
  step_tolerance_m: 0.0001    # ... and every translation increment below this, m
  passes: 2                   # planar-then-edge passes
  edge_step_plane_stride: 0   # 0: edges only in step 2; n: also every n-th non-ground flat point
  threads: 0                  # correspondence search: 0 = all cores, 1 = serial (same result)
  planar:                     # step 1 matching: flat points to planes of the previous scan
    line_neighbours: 5        # points a line is fitted to
    line_min_eigen_ratio: 3   # largest / second eigenvalue of their scatter
    plane_neighbours: 5       # points a plane is fitted to
    plane_max_point_dist_m: 0.2   # every neighbour within this of the fitted plane, m
    plane_min_spread_ratio: 0.02  # second / largest eigenvalue: rejects points along one scan line
    max_neighbour_dist_m: 3   # farthest neighbour used, m
    reuse_within_m: 0.03      # a query that moved at most this far keeps its last match (0: search again), m
  edge:                       # step 2 matching: sharp points to lines of the previous scan
    line_neighbours: 5
    line_min_eigen_ratio: 3
    plane_neighbours: 5
    plane_max_point_dist_m: 0.2   # m
    plane_min_spread_ratio: 0.02
    max_neighbour_dist_m: 2   # m
    reuse_within_m: 0.03      # m
  robust:
    kernel: bisquare          # none | loam | bisquare (Tukey)
    scale_per_median: 3       # kernel scale = this x the median correspondence distance ...
    min_scale_m: 0.1          # ... clamped to at least this, m
    max_scale_m: 2            # ... and at most this, m
  lm:                         # per step
    max_iterations: 30        # linearisations (accepted or rejected steps)
    reassociate_every: 5      # re-search correspondences every this many iterations
    min_residuals: 10         # fewer correspondences: stop, not converged
    initial_lambda: 0.0001    # damping relative to diag(H)
    max_lambda: 1000000       # give up when the damping grows past this without descent
    degenerate_eigenvalue: 0.01   # eigenvalue of H / residuals below this is unconstrained, (rad or m)^2

mapping:                      # scan-to-map, 6-DoF LM against the local map of keyframes
  step_tolerance_rad: 0.00001 # converged when every angle increment is below this, rad
  step_tolerance_m: 0.0001    # ... and every translation increment below this, m
  scan_edge_leaf_m: 0.2       # voxel leaf of the scan's less-sharp points, m
  scan_surf_leaf_m: 0.3       # voxel leaf of the scan's less-flat points, m
  min_features: 100           # fewer scan points or matches: keep the prediction, warn
  keyframe_distance_m: 1      # a new keyframe after moving this far, m ...
  keyframe_angle_rad: 0.2     # ... or turning this much, rad
  edge:                       # scan edges to lines of the map's edge points
    line_neighbours: 5
    line_min_eigen_ratio: 3
    plane_neighbours: 5
    plane_max_point_dist_m: 0.2   # m
    plane_min_spread_ratio: 0.02
    max_neighbour_dist_m: 1   # m
    reuse_within_m: 0.03      # m
  planar:                     # scan flat points to planes of the map's surf points
    line_neighbours: 5
    line_min_eigen_ratio: 3
    plane_neighbours: 5
    plane_max_point_dist_m: 0.2   # m
    plane_min_spread_ratio: 0.02
    max_neighbour_dist_m: 1   # m
    reuse_within_m: 0.03      # m
  robust:
    kernel: bisquare          # none | loam | bisquare
    scale_per_median: 3
    min_scale_m: 0.1          # m
    max_scale_m: 2            # m
  lm:
    max_iterations: 30
    reassociate_every: 5
    min_residuals: 10
    initial_lambda: 0.0001
    max_lambda: 1000000
    degenerate_eigenvalue: 0.01
  local_map:
    radius_m: 50              # keyframes within this of the newest one, m
    max_keyframes: 50         # ... and at most this many, newest first
    edge_leaf_m: 0.2          # voxel leaf of the map's edge points, m
    surf_leaf_m: 0.3          # voxel leaf of the map's surf points, m

dense:                        # the dense front end (frontend: dense): scans registered to voxel Gaussians of raw points
  source_leaf_m: 0.5          # the scan is registered with one point per voxel of this, m
  map_leaf_m: 0.15            # ... and joins the map with one point per voxel of this (<= map.voxel_m / 3), m
  initial_threshold_m: 2      # correspondence gate until the motion model has been measured, m
  min_threshold_m: 0.1        # the adaptive gate (3 sigma of the prediction's error) never closes below this, m
  min_motion_m: 0.1           # scans that moved less do not update the gate, m
  min_correspondences: 50     # fewer, and the scan keeps the prediction (with a warning)
  azimuth_times: true         # a scan without per-point times is timed from its azimuths (a spinning
                              # sensor's sweep from behind, clockwise) and deskewed; false for clouds
                              # already motion-compensated (KITTI's: config/frontend/kitti.yaml)
  step_tolerance_rad: 1e-04   # converged when a step after a fresh search is below these (1e-5 rad and
  step_tolerance_m: 1e-03     # 0.1 mm took 22 steps a scan for the same poses within a millimetre)
  map:
    voxel_m: 0.5              # side of the map's voxels (each a Gaussian of its points), m
    max_points: 20            # a voxel takes no more points than this
    min_points: 5             # a voxel with fewer points is never matched
    radius_m: 100             # voxels farther than this from the robot are dropped, m
    max_age_m: 100            # ... and voxels not seen over this much travel (0: never), m
  robust:                     # the kernel's scale: scale_per_median x the median point-to-plane distance
    kernel: bisquare          # of each search, clamped to [min_scale_m, max_scale_m]
    scale_per_median: 3
    min_scale_m: 0.1          # m
    max_scale_m: 2            # m
  lm:
    max_iterations: 30
    reassociate_every: 1      # correspondences re-searched at every step (a lookup is a few hash probes)
    min_residuals: 10
    initial_lambda: 1e-04
    max_lambda: 1e+06
    degenerate_eigenvalue: 0.01  # an eigenvalue of H per residual below this is a direction kept at the prediction
recovery:                     # poor registrations (fast motion) tried again from other starts, both front ends
  enabled: true
  min_relative_score: 0.75    # poor below this fraction of the median score of the last `window` scans
  window: 20
  min_score: 0.02             # ... or below this share in any case
  max_speed_mps: 40           # ... or a step faster than this
  max_turn_rate_dps: 360      # ... or turning faster than this
  min_gain_factor: 1.5        # another start's solution wins only with this many times the score
  min_gain: 0.02              # ... and this much more
