# Velodyne VLP-16: 16 beams 2 deg apart over +-15 deg, 1800 columns (0.2 deg) at 10 Hz. Keys:
# frontend::SensorConfig (sensor_config.hpp); equal to the built-in preset "vlp-16" and to the
# simulator's beam table (sim/lidar_model.cpp).
name: vlp-16
columns: 1800
rate_hz: 10
min_range_m: 0.5             # m
max_range_m: 100             # m
mount_height_m: 0.6          # m
mount_pitch_deg: 0           # deg
mount_roll_deg: 0            # deg
use_ring_field: true         # the ROS driver's `ring` field
ring_from_scan_order: false
ground_rows: 8               # the 8 beams below the horizon (LeGO-LOAM's groundScanInd = 7)
# Beam elevations, ring 0 = lowest, deg.
elevation_deg: [-15, -13, -11, -9, -7, -5, -3, -1, 1, 3, 5, 7, 9, 11, 13, 15]
