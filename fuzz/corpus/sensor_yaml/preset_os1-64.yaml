# Ouster OS1-64 as on the paper's orchard robot: 64 beams uniform over 45 deg, 1024 columns at
# 10 Hz, the sensor 1 m above the ground. Keys: frontend::SensorConfig (sensor_config.hpp); equal
# to the built-in preset "os1-64" and to the simulator's beam table (sim/lidar_model.cpp).
name: os1-64
columns: 1024                # firings per revolution = range image columns
rate_hz: 10                  # revolutions per second
min_range_m: 0.3             # nearer returns are dropped (the robot itself), m
max_range_m: 120             # m
mount_height_m: 1            # sensor origin above the ground, m
mount_pitch_deg: 0           # nose-down tilt on the robot, deg
mount_roll_deg: 0            # left-side-up tilt on the robot, deg
use_ring_field: true         # rows from the cloud's ring channel when it has one
ring_from_scan_order: false  # Ouster clouds are organised, not stored ring after ring
ground_rows: 28              # beams below -2.5 deg: level ground within about 18 m
# Beam elevations, ring 0 = lowest, deg: -22.5 + 45 k / 63.
elevation_deg: [-22.5, -21.785715, -21.071428, -20.357143, -19.642857, -18.928572, -18.214285, -17.5,
                -16.785715, -16.071428, -15.357142, -14.642858, -13.928572, -13.214286, -12.5, -11.785714,
                -11.071428, -10.357142, -9.642858, -8.928572, -8.214286, -7.5, -6.785714, -6.071429,
                -5.357143, -4.642857, -3.9285715, -3.2142856, -2.5, -1.7857143, -1.0714285, -0.35714287,
                0.35714287, 1.0714285, 1.7857143, 2.5, 3.2142856, 3.9285715, 4.642857, 5.357143,
                6.071429, 6.785714, 7.5, 8.214286, 8.928572, 9.642858, 10.357142, 11.071428,
                11.785714, 12.5, 13.214286, 13.928572, 14.642858, 15.357142, 16.071428, 16.785715,
                17.5, 18.214285, 18.928572, 19.642857, 20.357143, 21.071428, 21.785715, 22.5]
