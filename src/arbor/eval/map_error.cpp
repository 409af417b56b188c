#include "arbor/eval/map_error.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "arbor/core/kdtree.hpp"

namespace arbor::eval {

MapError map_to_surface_error(const std::vector<Eigen::Vector3f>& map,
                              const std::vector<Eigen::Vector3f>& surface) {
  if (surface.empty()) throw std::invalid_argument("map_to_surface_error: the surface sample is empty");
  const KdTree3f tree(surface);
  std::vector<double> d(map.size(), -1.0);
  tbb::parallel_for(std::size_t{0}, map.size(), [&](std::size_t i) {
    if (!map[i].allFinite()) return;
    std::uint32_t index = 0;
    float dist_sq = 0.0f;
    if (tree.knn(map[i], 1, &index, &dist_sq) == 1) d[i] = std::sqrt(static_cast<double>(dist_sq));
  });
  d.erase(std::remove(d.begin(), d.end(), -1.0), d.end());
  MapError e;
  e.points = d.size();
  if (d.empty()) return e;
  double sum = 0.0;
  for (const double v : d) sum += v;
  e.mean_m = sum / static_cast<double>(d.size());
  auto at = [&](double q) {
    const auto k = static_cast<std::size_t>(q * static_cast<double>(d.size() - 1));
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    return d[k];
  };
  e.median_m = at(0.5);
  e.p90_m = at(0.9);
  return e;
}

}  // namespace arbor::eval
