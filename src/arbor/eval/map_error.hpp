#pragma once
// How sharp a map is: the distance from each map point to the nearest point of a dense sample of
// the true surfaces (the simulator's world.ply). A map built from drifting poses smears each vine
// and post over the places it was seen from; a corrected one puts them back on the surface.
#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace arbor::eval {

struct MapError {
  std::size_t points = 0;  ///< map points scored
  double mean_m = 0.0;
  double median_m = 0.0;
  double p90_m = 0.0;
};

/// Both clouds in one frame; non-finite map points are skipped. Throws std::invalid_argument when
/// the surface sample is empty. Runs in parallel, deterministically.
MapError map_to_surface_error(const std::vector<Eigen::Vector3f>& map,
                              const std::vector<Eigen::Vector3f>& surface);

}  // namespace arbor::eval
