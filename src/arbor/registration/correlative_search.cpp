#include "arbor/registration/correlative_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "arbor/core/voxel_grid.hpp"

namespace arbor::registration {

namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("correlative.") + field + ": " + why);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

// The points of a cloud in its own band and range, as given.
std::vector<Eigen::Vector3f> in_band(const std::vector<Eigen::Vector3f>& cloud,
                                     const CorrelativeSearchConfig& c) {
  std::vector<Eigen::Vector3f> out;
  const auto r2 = static_cast<float>(c.max_range_m * c.max_range_m);
  for (const Eigen::Vector3f& p : cloud) {
    if (!p.allFinite() || p.z() < c.band_low_m || p.z() > c.band_high_m) continue;
    if (p.head<2>().squaredNorm() > r2) continue;
    out.push_back(p);
  }
  return out;
}

// The target seen from above: every cell holds the best exp(-d^2 / 2 sigma^2) of a target point
// (d from the point's cell centre), and a pooled copy holds, per cell, the maximum of the
// coarse_factor x coarse_factor block that starts there.
struct ScoreGrid {
  Eigen::Vector2d origin{0.0, 0.0};
  double cell = 0.2;
  int nx = 0, ny = 0;
  std::vector<float> fine, pooled;

  float at(const std::vector<float>& g, int x, int y) const {
    if (x < 0 || y < 0 || x >= nx || y >= ny) return 0.0f;
    return g[static_cast<std::size_t>(y) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(x)];
  }
};

ScoreGrid score_grid(const std::vector<Eigen::Vector3f>& target, const CorrelativeSearchConfig& c) {
  ScoreGrid g;
  g.cell = c.cell_m;
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector3f& p : target) box.extend(p.head<2>().cast<double>());
  const int reach = static_cast<int>(std::ceil(3.0 * c.sigma_m / c.cell_m));
  const double pad = (reach + 1) * c.cell_m;
  g.origin = box.min() - Eigen::Vector2d(pad, pad);
  g.nx = static_cast<int>(std::ceil((box.sizes().x() + 2 * pad) / c.cell_m)) + 1;
  g.ny = static_cast<int>(std::ceil((box.sizes().y() + 2 * pad) / c.cell_m)) + 1;
  const auto cells = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  g.fine.assign(cells, 0.0f);
  std::vector<float> kernel;
  for (int dy = -reach; dy <= reach; ++dy)
    for (int dx = -reach; dx <= reach; ++dx) {
      const double d2 = (dx * dx + dy * dy) * c.cell_m * c.cell_m;
      kernel.push_back(static_cast<float>(std::exp(-0.5 * d2 / (c.sigma_m * c.sigma_m))));
    }
  for (const Eigen::Vector3f& p : target) {
    const int x = static_cast<int>(std::floor((p.x() - g.origin.x()) / c.cell_m));
    const int y = static_cast<int>(std::floor((p.y() - g.origin.y()) / c.cell_m));
    std::size_t k = 0;
    for (int dy = -reach; dy <= reach; ++dy)
      for (int dx = -reach; dx <= reach; ++dx, ++k) {
        float& cell = g.fine[static_cast<std::size_t>(y + dy) * static_cast<std::size_t>(g.nx) +
                             static_cast<std::size_t>(x + dx)];
        cell = std::max(cell, kernel[k]);
      }
  }
  // Pooled: a running maximum along x, then along y, over the block starting at each cell.
  const int f = c.coarse_factor;
  std::vector<float> rows(cells, 0.0f);
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      float m = 0.0f;
      for (int k = 0; k < f; ++k) m = std::max(m, g.at(g.fine, x + k, y));
      rows[static_cast<std::size_t>(y) * static_cast<std::size_t>(g.nx) + static_cast<std::size_t>(x)] = m;
    }
  g.pooled.assign(cells, 0.0f);
  for (int y = 0; y < g.ny; ++y)
    for (int x = 0; x < g.nx; ++x) {
      float m = 0.0f;
      for (int k = 0; k < f; ++k) m = std::max(m, g.at(rows, x, y + k));
      g.pooled[static_cast<std::size_t>(y) * static_cast<std::size_t>(g.nx) + static_cast<std::size_t>(x)] =
          m;
    }
  return g;
}

struct Candidate {
  double yaw = 0.0;
  int sx = 0, sy = 0;  ///< translation in fine cells, target frame
  double score = 0.0;
};

// The source's cells at a yaw (guess * Rz(yaw), no shift).
void source_cells(const std::vector<Eigen::Vector3f>& source, const Eigen::Isometry3d& guess, double yaw,
                  const ScoreGrid& g, std::vector<Eigen::Vector2i>& cells) {
  const Eigen::Matrix3d R =
      guess.linear() * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  cells.resize(source.size());
  for (std::size_t i = 0; i < source.size(); ++i) {
    const Eigen::Vector3d q = R * source[i].cast<double>() + guess.translation();
    cells[i] = Eigen::Vector2i(static_cast<int>(std::floor((q.x() - g.origin.x()) / g.cell)),
                               static_cast<int>(std::floor((q.y() - g.origin.y()) / g.cell)));
  }
}

double score_at(const std::vector<Eigen::Vector2i>& cells, const ScoreGrid& g,
                const std::vector<float>& layer, int sx, int sy) {
  double sum = 0.0;
  for (const Eigen::Vector2i& c : cells) sum += g.at(layer, c.x() + sx, c.y() + sy);
  return sum / static_cast<double>(cells.size());
}

bool same_peak(const Candidate& a, const Candidate& b, double cell, double separation_m, double yaw_step) {
  const double dx = (a.sx - b.sx) * cell, dy = (a.sy - b.sy) * cell;
  return std::hypot(dx, dy) < separation_m && std::abs(a.yaw - b.yaw) < 2.0 * yaw_step;
}

// The best candidates, no two the same peak, at most `count`.
std::vector<Candidate> distinct(std::vector<Candidate> all, std::size_t count, double cell,
                                double separation_m, double yaw_step) {
  std::stable_sort(all.begin(), all.end(),
                   [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  std::vector<Candidate> out;
  for (const Candidate& c : all) {
    if (out.size() >= count) break;
    if (std::none_of(out.begin(), out.end(),
                     [&](const Candidate& o) { return same_peak(c, o, cell, separation_m, yaw_step); }))
      out.push_back(c);
  }
  return out;
}

}  // namespace

void CorrelativeSearchConfig::validate() const {
  require(positive(cell_m), "cell_m", "must be > 0");
  require(positive(sigma_m), "sigma_m", "must be > 0");
  require(coarse_factor >= 1 && coarse_factor <= 16, "coarse_factor", "must be in [1, 16]");
  require(window_x_m >= 0.0 && window_y_m >= 0.0 && window_yaw_rad >= 0.0, "window", "must be >= 0");
  require(positive(coarse_yaw_step_rad) && positive(fine_yaw_step_rad), "yaw_step", "must be > 0");
  require(band_high_m > band_low_m, "band_high_m", "must exceed band_low_m");
  require(positive(max_range_m), "max_range_m", "must be > 0");
  require(positive(source_leaf_m), "source_leaf_m", "must be > 0");
  require(coarse_peaks >= 1 && peaks >= 1, "peaks", "must be >= 1");
  require(peak_separation_m >= 0.0, "peak_separation_m", "must be >= 0");
}

std::vector<PosePeak> correlative_search(const std::vector<Eigen::Vector3f>& source,
                                         const std::vector<Eigen::Vector3f>& target,
                                         const Eigen::Isometry3d& guess,
                                         const CorrelativeSearchConfig& config) {
  config.validate();
  if (!guess.matrix().allFinite()) return {};
  const std::vector<Eigen::Vector3f> target_band = in_band(target, config);
  std::vector<Eigen::Vector3f> source_band = in_band(source, config);
  if (target_band.empty() || source_band.empty()) return {};
  source_band = voxel_centroids(source_band, config.source_leaf_m);
  if (config.max_source_points > 0 && source_band.size() > config.max_source_points) {
    std::vector<Eigen::Vector3f> kept;  // evenly through the cloud's order
    for (const std::size_t i : evenly_spaced(source_band.size(), config.max_source_points))
      kept.push_back(source_band[i]);
    source_band.swap(kept);
  }
  const ScoreGrid g = score_grid(target_band, config);

  // The window in the target's axes: the source-frame box turned by the guess's heading.
  const Eigen::Vector3d ax = guess.linear().col(0);
  const double heading = std::atan2(ax.y(), ax.x());
  const double c = std::abs(std::cos(heading)), s = std::abs(std::sin(heading));
  const double half_x = c * config.window_x_m + s * config.window_y_m;
  const double half_y = s * config.window_x_m + c * config.window_y_m;
  const int f = config.coarse_factor;
  const int reach_x = static_cast<int>(std::ceil(half_x / config.cell_m));
  const int reach_y = static_cast<int>(std::ceil(half_y / config.cell_m));

  std::vector<Candidate> coarse;
  std::vector<Eigen::Vector2i> cells;
  const int yaw_steps = static_cast<int>(std::floor(config.window_yaw_rad / config.coarse_yaw_step_rad));
  for (int k = -yaw_steps; k <= yaw_steps; ++k) {
    const double yaw = k * config.coarse_yaw_step_rad;
    source_cells(source_band, guess, yaw, g, cells);
    // A coarse pose covers the fine shifts [sx, sx + f) x [sy, sy + f): its pooled score bounds theirs.
    for (int sy = -reach_y; sy <= reach_y; sy += f)
      for (int sx = -reach_x; sx <= reach_x; sx += f)
        coarse.push_back({yaw, sx, sy, score_at(cells, g, g.pooled, sx, sy)});
  }
  const double coarse_sep = std::max(config.peak_separation_m, f * config.cell_m);
  const std::vector<Candidate> seeds =
      distinct(std::move(coarse), static_cast<std::size_t>(config.coarse_peaks), config.cell_m, coarse_sep,
               config.coarse_yaw_step_rad);
  std::vector<Candidate> fine;
  const int fine_steps =
      static_cast<int>(std::floor(0.5 * config.coarse_yaw_step_rad / config.fine_yaw_step_rad));
  for (const Candidate& seed : seeds) {
    for (int k = -fine_steps; k <= fine_steps; ++k) {
      const double yaw = seed.yaw + k * config.fine_yaw_step_rad;
      source_cells(source_band, guess, yaw, g, cells);
      for (int sy = seed.sy; sy < seed.sy + f; ++sy)
        for (int sx = seed.sx; sx < seed.sx + f; ++sx)
          fine.push_back({yaw, sx, sy, score_at(cells, g, g.fine, sx, sy)});
    }
  }
  std::vector<PosePeak> out;
  for (const Candidate& best :
       distinct(std::move(fine), static_cast<std::size_t>(config.peaks), config.cell_m,
                config.peak_separation_m, config.coarse_yaw_step_rad)) {
    PosePeak p;
    p.T_target_source = Eigen::Translation3d(best.sx * config.cell_m, best.sy * config.cell_m, 0.0) * guess *
                        Eigen::AngleAxisd(best.yaw, Eigen::Vector3d::UnitZ());
    p.score = best.score;
    out.push_back(p);
  }
  return out;
}

}  // namespace arbor::registration
