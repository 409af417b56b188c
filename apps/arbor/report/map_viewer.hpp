#pragma once
// The report's 3D viewer: the map as a point cloud and the trajectories as lines, drawn by three.js
// (Debian's libjs-three, r111, non-module scripts) inlined into the page so that it opens offline.
#include <Eigen/Core>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "arbor/core/point_cloud.hpp"

namespace arbor::report {

struct ViewerTrack {
  std::string name, color;                 ///< legend label, CSS colour
  std::vector<Eigen::Vector3d> positions;  ///< in the map's frame
};

struct ViewerInput {
  const PointCloud* map = nullptr;  ///< may be null or empty: the trajectories alone
  std::string map_label;            ///< which run the map is from
  std::vector<ViewerTrack> tracks;
  std::size_t max_points = 300000;  ///< the map is thinned (every k-th point) to this many
  std::filesystem::path three_dir;  ///< holds three.min.js and examples/js/controls/OrbitControls.js
};

/// Where three.js is looked for: $ARBOR_THREE_JS_DIR, else the ARBOR_THREE_JS_DIR the build was
/// configured with, else /usr/share/javascript/three.
std::filesystem::path default_three_js_dir();

/// The viewer's section body: a canvas host, a colour toggle (height / intensity), the data as base64
/// Float32Array / Uint8Array and the scripts. When three.js is not found, a note saying what is
/// missing instead (the rest of the report does not depend on it). When it ran, the page sets
/// document.body.dataset.viewer to "ready" (or "no-webgl").
std::string viewer_html(const ViewerInput& in);

/// `text` made safe to place inside a <script> element: every "</" is written "<\/".
std::string script_safe(std::string text);

}  // namespace arbor::report
