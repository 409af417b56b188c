#include "arbor/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "arbor/sim/scene_detail.hpp"

namespace arbor::sim {

std::vector<float> SceneLayout::alley_x_m() const {
  std::vector<float> alleys;
  for (std::size_t i = 1; i < row_x_m.size(); ++i) alleys.push_back(0.5f * (row_x_m[i - 1] + row_x_m[i]));
  return alleys;
}

Eigen::AlignedBox2f SceneLayout::plot_with_headland() const {
  const Eigen::Vector2f grow(headland_m, headland_m);
  return Eigen::AlignedBox2f(plot.min() - grow, plot.max() + grow);
}

SceneParts generate_scene_parts(const SceneConfig& config) {
  return config.kind == SceneKind::Orchard ? generate_orchard(config) : generate_vineyard(config);
}

namespace {

// Cells of a planar grid within a distance of a polyline, for quick "is this near the road" tests.
class RoadMask {
 public:
  RoadMask(const std::vector<Eigen::Vector2f>& path, float half_width_m) : half_(half_width_m) {
    for (const auto& p : path) box_.extend(p);
    box_.min().array() -= half_ + kCell;
    box_.max().array() += half_ + kCell;
    nx_ = static_cast<int>(std::ceil(box_.sizes().x() / kCell)) + 1;
    ny_ = static_cast<int>(std::ceil(box_.sizes().y() / kCell)) + 1;
    near_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), 0);
    const float reach = half_ + kCell * 0.71f;  // a cell counts when any of it is within half_
    for (std::size_t i = 0; i + 1 < std::max<std::size_t>(path.size(), 2); ++i) {
      const Eigen::Vector2f a = path[i];
      const Eigen::Vector2f b = path.size() > 1 ? path[i + 1] : path[i];
      const Eigen::Vector2f lo = a.cwiseMin(b).array() - reach;
      const Eigen::Vector2f hi = a.cwiseMax(b).array() + reach;
      for (int cy = cell_y(lo.y()); cy <= cell_y(hi.y()); ++cy)
        for (int cx = cell_x(lo.x()); cx <= cell_x(hi.x()); ++cx) {
          const Eigen::Vector2f c = box_.min() + Eigen::Vector2f((cx + 0.5f) * kCell, (cy + 0.5f) * kCell);
          if (segment_distance(c, a, b) <= reach) near_[index(cx, cy)] = 1;
        }
    }
  }
  /// True when a disc of `radius` at `xy` may reach the road (cell-accurate, never misses).
  bool touches(const Eigen::Vector2f& xy, float radius) const {
    const int steps = static_cast<int>(std::ceil(radius / kCell));
    for (int dy = -steps; dy <= steps; ++dy)
      for (int dx = -steps; dx <= steps; ++dx) {
        const int cx = cell_x(xy.x()) + dx, cy = cell_y(xy.y()) + dy;
        if (cx >= 0 && cy >= 0 && cx < nx_ && cy < ny_ && near_[index(cx, cy)]) return true;
      }
    return false;
  }

 private:
  static constexpr float kCell = 0.5f;
  static float segment_distance(const Eigen::Vector2f& c, const Eigen::Vector2f& a,
                                const Eigen::Vector2f& b) {
    const Eigen::Vector2f ab = b - a;
    const float len2 = ab.squaredNorm();
    const float u = len2 > 0.0f ? std::clamp((c - a).dot(ab) / len2, 0.0f, 1.0f) : 0.0f;
    return (a + u * ab - c).norm();
  }
  int cell_x(float x) const { return static_cast<int>(std::floor((x - box_.min().x()) / kCell)); }
  int cell_y(float y) const { return static_cast<int>(std::floor((y - box_.min().y()) / kCell)); }
  std::size_t index(int cx, int cy) const {
    return static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(cx);
  }
  float half_;
  Eigen::AlignedBox2f box_;
  int nx_ = 0, ny_ = 0;
  std::vector<std::uint8_t> near_;
};

template <class T, class Touches>
void drop_if(std::vector<T>& v, const Touches& touches) {
  v.erase(std::remove_if(v.begin(), v.end(), touches), v.end());
}

}  // namespace

void clear_along(Solids& solids, const std::vector<Eigen::Vector2f>& path, float half_width_m) {
  if (path.empty()) return;
  const RoadMask road(path, half_width_m);
  drop_if(solids.cylinders,
          [&](const VerticalCylinder& c) { return road.touches(c.base.head<2>(), c.radius_m); });
  drop_if(solids.spheres, [&](const Sphere& s) { return road.touches(s.centre.head<2>(), s.radius_m); });
  drop_if(solids.boxes,
          [&](const Box& b) { return road.touches(b.centre.head<2>(), b.half_extent_m.head<2>().norm()); });
  drop_if(solids.capsules, [&](const Capsule& c) {
    const Eigen::Vector2f a = c.a.head<2>(), b = c.b.head<2>();
    const int steps = 1 + static_cast<int>((b - a).norm() / 0.25f);
    for (int i = 0; i <= steps; ++i)
      if (road.touches(a + (b - a) * (static_cast<float>(i) / static_cast<float>(steps)), c.radius_m))
        return true;
    return false;
  });
}

Scene build_scene(const SceneConfig& config) {
  SceneParts parts = generate_scene_parts(config);
  clear_along(parts.solids, config.clear_path, config.clear_half_width_m);
  return Scene{World(std::move(parts.terrain), std::move(parts.solids), config.grid_cell_m),
               std::move(parts.layout)};
}

SceneKind scene_kind_from_string(const std::string& name) {
  if (name == "vineyard") return SceneKind::Vineyard;
  if (name == "orchard") return SceneKind::Orchard;
  throw std::invalid_argument("unknown scene kind '" + name + "', expected vineyard or orchard");
}

std::string to_string(SceneKind kind) { return kind == SceneKind::Orchard ? "orchard" : "vineyard"; }

namespace detail {

std::vector<float> row_positions(float width_m, float spacing_m) {
  const int n = std::max(1, static_cast<int>(std::floor(width_m / spacing_m + 1e-4f)));
  const float x0 = 0.5f * (width_m - static_cast<float>(n - 1) * spacing_m);
  std::vector<float> xs(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) xs[static_cast<std::size_t>(i)] = x0 + static_cast<float>(i) * spacing_m;
  return xs;
}

std::vector<float> spaced_positions(float y0_m, float y1_m, float gap_min_m, float gap_max_m,
                                    CounterRng& rng) {
  const double length = static_cast<double>(y1_m) - y0_m;
  if (length <= 0.0) return {y0_m};
  const double mid = 0.5 * (static_cast<double>(gap_min_m) + gap_max_m);
  const int n_lo = std::max(1, static_cast<int>(std::ceil(length / gap_max_m - 1e-6)));
  const int n_hi = static_cast<int>(std::floor(length / gap_min_m + 1e-6));
  const int n = n_lo <= n_hi ? std::clamp(static_cast<int>(std::lround(length / mid)), n_lo, n_hi)
                             : std::max(1, static_cast<int>(std::lround(length / mid)));
  const double mean_gap = length / n;
  const double span = static_cast<double>(gap_max_m) - gap_min_m;
  std::vector<double> w(static_cast<std::size_t>(n), 0.0);
  if (n_lo <= n_hi && span > 0.0) {
    // Random gaps in [min, max] that sum to the length: centre uniform draws on the mean gap and
    // shrink their spread just enough that none leaves the interval.
    const double t = std::clamp((mean_gap - gap_min_m) / span, 0.0, 1.0);
    std::vector<double> u(w.size());
    for (double& v : u) v = rng.uniform();
    const double u_mean = std::accumulate(u.begin(), u.end(), 0.0) / n;
    const auto [u_min, u_max] = std::minmax_element(u.begin(), u.end());
    double k = 1.0;
    if (u_mean - *u_min > 0.0) k = std::min(k, t / (u_mean - *u_min));
    if (*u_max - u_mean > 0.0) k = std::min(k, (1.0 - t) / (*u_max - u_mean));
    for (std::size_t i = 0; i < w.size(); ++i) w[i] = gap_min_m + span * (t + k * (u[i] - u_mean)) - mean_gap;
  }
  std::vector<float> ys{y0_m};
  double y = y0_m;
  for (int i = 0; i + 1 < n; ++i) {
    y += mean_gap + w[static_cast<std::size_t>(i)];
    ys.push_back(static_cast<float>(y));
  }
  ys.push_back(y1_m);
  return ys;
}

Eigen::AlignedBox2f terrain_extent(const SceneLayout& layout) {
  const Eigen::AlignedBox2f inner = layout.plot_with_headland();
  const Eigen::Vector2f band(kBorderBand_m, kBorderBand_m);
  return Eigen::AlignedBox2f(inner.min() - band, inner.max() + band);
}

std::vector<Ridge> row_ridges(const SceneLayout& layout) {
  std::vector<Ridge> ridges;
  for (float x : layout.row_x_m) ridges.push_back(Ridge{x, layout.row_y0_m - 1.0f, layout.row_y1_m + 1.0f});
  return ridges;
}

void add_grass(const Eigen::AlignedBox2f& region, float density_per_m2, float tuft_radius_m,
               const Terrain& terrain, std::uint64_t key, Solids& solids) {
  CounterRng rng(key);
  const Eigen::Vector2f size = region.sizes();
  const std::uint64_t tufts = rng.stochastic_round(static_cast<double>(density_per_m2) * size.x() * size.y());
  for (std::uint64_t i = 0; i < tufts; ++i) {
    const float x = region.min().x() + rng.uniform(0.0f, size.x());
    const float y = region.min().y() + rng.uniform(0.0f, size.y());
    const int elements = rng.uniform_int(1, 3);
    for (int e = 0; e < elements; ++e) {
      const float r = tuft_radius_m * rng.uniform(0.5f, 1.5f);
      const float ex = x + rng.uniform(-tuft_radius_m, tuft_radius_m);
      const float ey = y + rng.uniform(-tuft_radius_m, tuft_radius_m);
      // Centres near the ground: a tuft shows as a low, rounded bump, never floats.
      const float ez = terrain.height(ex, ey) + r * rng.uniform(-0.4f, 0.3f);
      solids.spheres.push_back(Sphere{Eigen::Vector3f(ex, ey, ez), r, Material::Grass});
    }
  }
}

void add_leaf_blobs(const std::vector<Blob>& blobs, float density_per_m3, float leaf_radius_m, float shell_m,
                    CounterRng& rng, Solids& solids) {
  if (blobs.empty()) return;
  Eigen::AlignedBox3f box;
  for (const Blob& b : blobs) {
    box.extend(b.centre - Eigen::Vector3f::Constant(b.radius_m));
    box.extend(b.centre + Eigen::Vector3f::Constant(b.radius_m));
  }
  // Rejection sampling at the target density over the bounding box gives exactly that density
  // inside the union, whatever its shape.
  const Eigen::Vector3f size = box.sizes();
  const std::uint64_t trials =
      rng.stochastic_round(static_cast<double>(density_per_m3) * size.x() * size.y() * size.z());
  for (std::uint64_t i = 0; i < trials; ++i) {
    // One draw per statement: C++ leaves the order in which a call's arguments are evaluated to
    // the compiler, and GCC takes them last-first on x86-64 but first-last on aarch64, so draws
    // inside one constructor call put the same leaves elsewhere on the robot's ARM computer. The
    // order here is x86-64's, the one every generated world so far was made with.
    const float z = box.min().z() + rng.uniform(0.0f, size.z());
    const float y = box.min().y() + rng.uniform(0.0f, size.y());
    const Eigen::Vector3f p(box.min().x() + rng.uniform(0.0f, size.x()), y, z);
    const float r = leaf_radius_m * rng.uniform(0.7f, 1.3f);
    float depth = -1.0f;  // how far inside the deepest blob
    for (const Blob& b : blobs) depth = std::max(depth, b.radius_m - (p - b.centre).norm());
    if (depth < 0.0f || (shell_m > 0.0f && depth > shell_m)) continue;
    solids.spheres.push_back(Sphere{p, r, Material::Leaf});
  }
}

float min_ground(const Terrain& terrain, const Eigen::Vector2f& centre, const Eigen::Vector2f& half_extent,
                 float yaw_rad) {
  const Eigen::Rotation2Df rotation(yaw_rad);
  float lowest = terrain.height(centre.x(), centre.y());
  for (int i = -2; i <= 2; ++i) {
    for (int j = -2; j <= 2; ++j) {
      const Eigen::Vector2f local(0.5f * static_cast<float>(i) * half_extent.x(),
                                  0.5f * static_cast<float>(j) * half_extent.y());
      const Eigen::Vector2f p = centre + rotation * local;
      lowest = std::min(lowest, terrain.height(p.x(), p.y()));
    }
  }
  return lowest;
}

}  // namespace detail
}  // namespace arbor::sim
