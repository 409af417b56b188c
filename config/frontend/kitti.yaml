# ArborSLAM front end on KITTI's odometry sequences: the HDL-64E as on KITTI's car (1.73 m above the
# road, rings from the scan order of the .bin files; see config/sensors/hdl-64e.yaml). Every other
# key keeps its default (config/frontend/default.yaml lists them all). KITTI's scans carry no
# per-point times and are already deskewed, so `deskew` has nothing to do on them, and the dense
# front end must not time them from their azimuths (that deskews them twice: 4.5 % end drift on
# the first ten scans of 05 instead of 0.94 %).
sensor: hdl-64e
dense:
  azimuth_times: false
