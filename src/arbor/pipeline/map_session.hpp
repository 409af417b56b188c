#pragma once
// What a mapping run leaves for later days: the finished Slam as a map bundle (io/map_bundle.hpp).
#include <optional>
#include <vector>

#include "arbor/core/trajectory.hpp"
#include "arbor/io/map_bundle.hpp"
#include "arbor/pipeline/slam.hpp"

namespace arbor::pipeline {

/// Every keyframe at its pose in `trajectory` (Slam::trajectory() after finish(): the optimised
/// map frame), with its cloud and Scan Context descriptor, session 1; the pose graph, the
/// descriptor's settings and the front end's config. written_by is left to the caller.
io::MapBundle make_map_bundle(const Slam& slam, const Trajectory& trajectory);

}  // namespace arbor::pipeline

namespace arbor::pipeline {

struct SessionLinkConfig {
  /// Each new keyframe the localiser tracked is tied to the nearest keyframe of the map by this
  /// edge's sigmas (the localiser registers on the map to a few centimetres).
  double sigma_m = 0.05;
  double sigma_rad = 0.005;
  int min_links = 3;  ///< fewer tracked keyframes: the session does not overlap the map
};

struct ExtendedMap {
  io::MapBundle bundle;
  std::size_t links = 0;  ///< inter-session edges added
  bool optimised = false;
};

/// Multi-session mapping: the finished Slam of a new session added to `map` as session
/// map.sessions + 1. `located` holds, per frame of the new run (Slam's frame order), its pose in the
/// map frame where a Localizer over the same scans was tracking (else nullopt). Every new keyframe
/// so located is tied to the map's nearest keyframe by an edge; the new session's keyframes start at
/// their poses carried into the map by the first link, and the joint graph (the map's edges, the new
/// session's odometry and loop edges, the links) is optimised with the map's first keyframe fixed.
/// std::runtime_error when fewer than min_links keyframes were located.
ExtendedMap extend_map_bundle(const io::MapBundle& map, const Slam& slam, const Trajectory& trajectory,
                              const std::vector<std::optional<Eigen::Isometry3d>>& located,
                              const SessionLinkConfig& config = {});

}  // namespace arbor::pipeline
