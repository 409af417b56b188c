# ArborSLAM sensor: every key of frontend::SensorConfig (see sensor_config.hpp)
name: "vlp-16"
columns: 1800
rate_hz: 10
min_range_m: 0.5
max_range_m: 100
mount_height_m: 0.6
mount_pitch_deg: 0
mount_roll_deg: 0
use_ring_field: true
ring_from_scan_order: false
ground_rows: 8
elevation_deg: [-15, -13, -11, -9, -7, -5, -3, -1, 1, 3, 5, 7, 9, 11, 13, 15]
