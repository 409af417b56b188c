#pragma once
// A map bundle: what `arbor run --save-map DIR` writes so that a later run can localise in the map
// (`arbor localize`) or add a session to it (`arbor run --map DIR --extend`). A folder, versioned:
//
//   manifest.json     format "arbor-map", version, what wrote it, counts, the descriptor's settings
//                     (written last: a folder without it is not a bundle, a killed save never looks whole)
//   keyframes.csv     id, session, stamp, optimised pose in the map frame (x y z qx qy qz qw)
//   keyframes/N.pcd   each keyframe's cloud in its LiDAR frame, as loop verification keeps it
//   scan_context.bin  each keyframe's Scan Context descriptor, ring key and sector key
//   graph.g2o         the pose graph (odometry and loop edges, every session)
//   config.yaml       the front end's configuration (the sensor among it) of the first session
//   map.pcd           the global map at the optimised poses
//
// The map frame is the first session's first scan's LiDAR frame. io/ owns the format; pipeline/
// (map_bundle use in localizer.hpp, slam extension) owns what it means.
#include <Eigen/Geometry>

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "arbor/backend/pose_graph.hpp"
#include "arbor/core/point_cloud.hpp"
#include "arbor/loop/scan_context.hpp"

namespace arbor::io {

/// The format version this arbor writes and the newest it reads.
inline constexpr int kMapBundleVersion = 1;

struct BundleKeyframe {
  int session = 1;  ///< 1, 2, ...: the recording it came from
  double stamp_s = 0.0;
  Eigen::Isometry3d T_map_lidar = Eigen::Isometry3d::Identity();
  PointCloud cloud;           ///< LiDAR frame
  loop::ScanContext context;  ///< of the scan as registered (SlamConfig::scan_context's descriptor)
};

struct MapBundle {
  int version = kMapBundleVersion;
  std::string written_by;  ///< "arbor 0.1.0"
  int sessions = 1;
  loop::ScanContextConfig scan_context;  ///< the descriptors' settings (a query must use the same)
  double keyframe_leaf_m = 0.2;
  std::string frontend_yaml;  ///< config.yaml's text
  std::vector<BundleKeyframe> keyframes;
  backend::PoseGraph graph;
};

/// What manifest.json says, without reading the rest (arbor info).
struct MapManifest {
  int version = 0;
  std::string written_by;
  int sessions = 0;
  std::size_t keyframes = 0;
  std::size_t map_points = 0;
  double extent_m[2] = {0.0, 0.0};  ///< the keyframes' x and y span in the map frame, m
  double path_m = 0.0;              ///< keyframe to keyframe, every session
};

/// True when `dir` is a folder holding a manifest.json (a bundle, or a damaged one).
bool is_map_bundle(const std::filesystem::path& dir);

/// Writes the bundle into `dir` (created; a bundle already there is replaced file by file, the
/// manifest last). `write_map` writes the global map into the path it is given (map.pcd).
/// Throws FileError when a file cannot be written.
void write_map_bundle(const std::filesystem::path& dir, const MapBundle& bundle,
                      const std::function<void(const std::filesystem::path& map_pcd)>& write_map);

/// Reads manifest.json. FormatError (naming the file) when it is not an arbor map, was written by
/// a newer format version than kMapBundleVersion ("use a newer arbor"), or is malformed; FileError
/// when missing.
MapManifest read_map_manifest(const std::filesystem::path& dir);

/// Reads the whole bundle (not map.pcd: the keyframes are the map). Every file is checked against
/// the manifest (counts, descriptor sizes); a missing, truncated or inconsistent file is a
/// FormatError or FileError naming it.
MapBundle read_map_bundle(const std::filesystem::path& dir);

}  // namespace arbor::io
