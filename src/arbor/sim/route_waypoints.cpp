// Route waypoints through a scene layout (see route.hpp for the shape of each route).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "arbor/sim/route.hpp"

namespace arbor::sim {
namespace {

using Points = std::vector<Eigen::Vector2d>;

// Centre lines of the four headlands.
struct Headlands {
  double south, north, west, east;
};

Headlands headland_lines(const SceneLayout& layout) {
  const double half = 0.5 * layout.headland_m;
  return {layout.row_y0_m - half, layout.row_y1_m + half, layout.plot.min().x() - half,
          layout.plot.max().x() + half};
}

void check_layout(const SceneLayout& layout) {
  if (!(std::isfinite(layout.row_y0_m) && std::isfinite(layout.row_y1_m) &&
        layout.row_y1_m > layout.row_y0_m)) {
    throw std::invalid_argument("route: layout rows must run from row_y0_m to a greater row_y1_m");
  }
  if (!(layout.headland_m > 0.0f && std::isfinite(layout.headland_m))) {
    throw std::invalid_argument("route: layout headland_m must be > 0");
  }
  if (layout.plot.isEmpty() || !layout.plot.min().allFinite() || !layout.plot.max().allFinite()) {
    throw std::invalid_argument("route: layout plot must be a finite, non-empty box");
  }
}

// Alleys 0, k, 2k, ... shifted to the middle of the plot, an even number of them so that the last
// one ends at the south headland like the first one starts. With fewer than two of them the two
// outer alleys are driven.
std::vector<double> serpentine_alleys(const std::vector<float>& alleys, int stride) {
  const int n = static_cast<int>(alleys.size());
  if (n < 2) throw std::invalid_argument("route: the serpentine needs at least two alleys (three rows)");
  int count = (n - 1) / stride + 1;
  count -= count % 2;
  if (count < 2) return {alleys.front(), alleys.back()};
  const int offset = (n - 1 - (count - 1) * stride) / 2;
  std::vector<double> xs;
  for (int i = 0; i < count; ++i) xs.push_back(alleys[static_cast<std::size_t>(offset + i * stride)]);
  return xs;
}

// Up and down the alleys with the transfers on the headland centre lines, then back along the outer
// half of the south headland (a quarter of its width further out) and north to the start.
Points serpentine(const RouteConfig& config, const SceneLayout& layout) {
  const Headlands h = headland_lines(layout);
  const std::vector<double> xs = serpentine_alleys(layout.alley_x_m(), config.alley_stride);
  const double y_return = h.south - 0.25 * layout.headland_m;
  Points p;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const bool north = i % 2 == 0;
    p.emplace_back(xs[i], north ? h.south : h.north);
    p.emplace_back(xs[i], north ? h.north : h.south);
  }
  p.back().y() = y_return;
  p.emplace_back(xs.front(), y_return);
  p.emplace_back(xs.front(), h.south);
  return p;
}

// Counter-clockwise on the four headland centre lines, from the middle of the south one.
Points perimeter(const SceneLayout& layout) {
  const Headlands h = headland_lines(layout);
  const double x_mid = 0.5 * (h.west + h.east);
  return {{x_mid, h.south},  {h.east, h.south}, {h.east, h.north},
          {h.west, h.north}, {h.west, h.south}, {x_mid, h.south}};
}

// A diamond-shaped loop of half-diagonal b that leaves the line y = y0 at (x0, y0) heading `dir`
// (+1 east, -1 west), turns clockwise (dir > 0) or counter-clockwise, and comes back to (x0, y0)
// heading the other way. Its sides are b sqrt(2) long: with b = 2.24 m there is room for the
// 1.5 m turn radius at the 90-degree corners (less room gives tighter arcs).
void add_turnaround_loop(Points& p, double x0, double y0, double dir, double b) {
  p.emplace_back(x0 + dir * b, y0 + dir * b);
  p.emplace_back(x0 + dir * 2.0 * b, y0);
  p.emplace_back(x0 + dir * b, y0 - dir * b);
  p.emplace_back(x0, y0);
}

// In the south headland, centred across the plot (about 60 m with the defaults):
//   start (x_c - 8, y) heading east -> (x_c + 8, y) -> loop -> west along y past the start to
//   (x_c - 11, y) -> loop -> east to the start.
// A place u metres east of the start is passed eastwards at s = u and westwards at about
// s = 44 - u (the loop is about 12 m), so the western half of the line is revisited in the
// opposite direction more than 30 m (30 s at the top speed) later.
Points short_route(const SceneLayout& layout) {
  const Headlands h = headland_lines(layout);
  const double x_c = 0.5 * (layout.plot.min().x() + layout.plot.max().x());
  const double y = h.south;
  const double b = std::min(2.25, 0.28 * static_cast<double>(layout.headland_m));
  const double half_line = 8.0;
  const double west_end = x_c - half_line - 3.0;
  Points p{{x_c - half_line, y}, {x_c + half_line, y}};
  add_turnaround_loop(p, x_c + half_line, y, 1.0, b);
  p.emplace_back(west_end, y);
  add_turnaround_loop(p, west_end, y, -1.0, b);
  p.emplace_back(x_c - half_line, y);
  return p;
}

}  // namespace

std::vector<Eigen::Vector2d> route_waypoints(const RouteConfig& config, const SceneLayout& layout) {
  config.validate();
  check_layout(layout);
  switch (config.kind) {
    case RouteKind::Serpentine:
      return serpentine(config, layout);
    case RouteKind::Perimeter:
      return perimeter(layout);
    case RouteKind::Short:
      return short_route(layout);
  }
  throw std::invalid_argument("route: unknown route kind");
}

std::vector<Eigen::Vector2d> session_waypoints(std::vector<Eigen::Vector2d> waypoints, int session) {
  if (session < 1) throw std::invalid_argument("route: the session must be >= 1");
  if (session == 1 || waypoints.size() < 2) return waypoints;
  const bool closed = (waypoints.front() - waypoints.back()).norm() < 1e-6;
  if (closed && waypoints.size() >= 3) {
    // Start in the middle of another segment, a third of the route further on per session.
    waypoints.pop_back();
    const std::size_t n = waypoints.size();
    const std::size_t k = (static_cast<std::size_t>(session - 1) * n / 3 + n / 6) % n;
    const Eigen::Vector2d start = 0.5 * (waypoints[k] + waypoints[(k + 1) % n]);
    std::vector<Eigen::Vector2d> turned{start};
    for (std::size_t i = 1; i <= n; ++i) turned.push_back(waypoints[(k + i) % n]);
    turned.push_back(start);
    waypoints = std::move(turned);
  }
  if (session % 2 == 0) std::reverse(waypoints.begin(), waypoints.end());
  return waypoints;
}

std::vector<Eigen::Vector2d> route_waypoints(RouteKind kind, const SceneLayout& layout) {
  RouteConfig config;
  config.kind = kind;
  return route_waypoints(config, layout);
}

}  // namespace arbor::sim
