# Velodyne HDL-64E as on KITTI's car (1.73 m above the road), 2048 columns at 10 Hz. Keys:
# frontend::SensorConfig (sensor_config.hpp); equal to the built-in preset "hdl-64e" and to the
# simulator's beam table (sim/lidar_model.cpp).
#
# The beams are not evenly spaced: an upper block of 32 lasers about 0.34 deg apart and a lower block
# about 0.51 deg apart (the University of Texas unit's calibration that the ROS velodyne driver ships).
# KITTI's own unit differs from this table by up to half a beam, its lasers sit 0.1-0.2 m above the
# origin, and its points are deskewed, so a point's elevation does not give its ring: by the nearest
# beam of this table, 4 % of KITTI's points land on their ring (most one to three rows too high, the
# lowest rows stay empty), and even a table fitted to KITTI gets only about half right. That is the
# projection bug of upstream LeGO-LOAM (its issue #151). KITTI's .bin files store the rings one
# after another, so the rows come from the scan order instead (ring_from_scan_order), which is exact.
name: hdl-64e
columns: 2048                # KITTI holds about 2000-2170 returns per ring
rate_hz: 10
min_range_m: 0.9             # m
max_range_m: 120             # m
mount_height_m: 1.73         # m
mount_pitch_deg: 0           # deg
mount_roll_deg: 0            # deg
use_ring_field: true         # a ring channel, when present, wins
ring_from_scan_order: true   # rings from where the azimuth wraps around (KITTI); else the elevation
ground_rows: 50              # beams below -2.5 deg: level ground within about 40 m
# Beam elevations, ring 0 = lowest, deg.
elevation_deg: [-24.711, -24.2763, -23.763, -23.2502, -22.7379, -22.2261, -21.7147, -21.2037,
                -20.693, -20.1827, -19.6726, -19.1627, -18.5578, -18.1435, -17.6341, -17.1247,
                -16.6153, -16.1059, -15.5965, -15.087, -14.5773, -14.0674, -13.5573, -13.047,
                -12.5363, -12.0253, -11.5139, -11.0021, -10.4898, -9.977, -9.4637, -8.9497,
                -8.5208, -8.1799, -7.8391, -7.4986, -7.1581, -6.8178, -6.4777, -6.1376,
                -5.7976, -5.4578, -5.118, -4.7783, -4.4386, -4.099, -3.7594, -3.4198,
                -3.0802, -2.7406, -2.401, -2.0614, -1.7217, -1.382, -1.0422, -0.7024,
                -0.3624, -0.0223, 0.3178, 0.6581, 0.9986, 1.3391, 1.6799, 2.0208]
