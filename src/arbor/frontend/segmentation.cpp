// Segmentation: the BFS over the non-ground pixels (LeGO-LOAM's labelComponents), the keep rules,
// and the final labels and cluster ids. The second pass over the leftovers is in
// segmentation_regroup.cpp.
#include "arbor/frontend/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "arbor/frontend/detail/segmentation_buffers.hpp"

namespace arbor::frontend {
namespace {

using detail::PixelBuffers;

constexpr double kPi = 3.14159265358979323846;
constexpr std::int32_t kNone = -1;        // empty or ground: not segmented
constexpr std::int32_t kUnlabelled = -2;  // waiting for the BFS

// LeGO-LOAM's criterion for neighbours at ranges d1 >= d2 seen alpha apart:
//
//   beta = atan2(d2 sin(alpha), d1 - d2 cos(alpha)) > theta
//   <=>  (d1 - d2 cos(alpha)) / (d2 sin(alpha)) < cot(theta)          (beta in (0, pi), cot falls)
//   <=>  d1 / d2 < cos(alpha) + sin(alpha) cot(theta) = sin(alpha + theta) / sin(theta)
//
// so each beam pair has one range ratio, and the BFS needs no trigonometry.
double join_ratio(double alpha_rad, double theta_rad) {
  return std::sin(alpha_rad + theta_rad) / std::sin(theta_rad);
}

struct JoinRatios {
  double horizontal = 1.0;
  std::vector<double> vertical;  ///< [r]: between rows r and r + 1
  float gap_m = 0.0f;            ///< ranges this close join whatever beta
};

JoinRatios join_ratios(const RangeImage& image, float theta_deg, float gap_m) {
  if (static_cast<int>(image.row_elevation_rad.size()) != image.rows) {
    throw std::invalid_argument("segment: the image needs one beam elevation per row (row_elevation_rad)");
  }
  const double theta = static_cast<double>(theta_deg) * kPi / 180.0;
  JoinRatios ratios;
  ratios.gap_m = gap_m;
  ratios.horizontal = join_ratio(2.0 * kPi / image.cols, theta);
  for (int r = 0; r + 1 < image.rows; ++r) {
    const double alpha =
        std::abs(static_cast<double>(image.row_elevation_rad[static_cast<std::size_t>(r) + 1]) -
                 image.row_elevation_rad[static_cast<std::size_t>(r)]);
    ratios.vertical.push_back(join_ratio(alpha, theta));
  }
  return ratios;
}

bool joins(float a, float b, double ratio, float gap_m) {
  const float near = std::min(a, b), far = std::max(a, b);
  return static_cast<double>(far) < static_cast<double>(near) * ratio || far - near <= gap_m;
}

void check_inputs(const RangeImage& image, const std::vector<std::uint8_t>& ground) {
  const std::size_t pixels = static_cast<std::size_t>(image.rows) * static_cast<std::size_t>(image.cols);
  if (image.rows < 1 || image.cols < 1 || image.range_m.size() != pixels) {
    throw std::invalid_argument("segment: the image's range channel does not hold rows x cols pixels");
  }
  if (ground.size() != pixels) throw std::invalid_argument("segment: need one ground flag per pixel");
}

/// Size and number of distinct rows of every component.
struct ComponentShape {
  std::vector<int> size;
  std::vector<int> rows;
};

ComponentShape component_shapes(const std::vector<std::int32_t>& label, int count, int cols) {
  ComponentShape shape{std::vector<int>(static_cast<std::size_t>(count), 0),
                       std::vector<int>(static_cast<std::size_t>(count), 0)};
  std::vector<int> last_row(static_cast<std::size_t>(count), -1);
  for (std::size_t k = 0; k < label.size(); ++k) {
    if (label[k] < 0) continue;
    const auto c = static_cast<std::size_t>(label[k]);
    const int row = static_cast<int>(k / static_cast<std::size_t>(cols));
    ++shape.size[c];
    if (last_row[c] != row) {  // pixels come row by row, so this counts distinct rows
      last_row[c] = row;
      ++shape.rows[c];
    }
  }
  return shape;
}

}  // namespace

void SegmentationConfig::validate() const {
  const auto fail = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("segmentation." + field + ": " + why);
  };
  if (!(theta_deg > 0.0f && theta_deg < 90.0f)) fail("theta_deg", "must be in (0, 90) deg");
  if (!(join_range_gap_m >= 0.0f && join_range_gap_m <= 10.0f))
    fail("join_range_gap_m", "must be in [0, 10] m");
  if (min_cluster_points < 1) fail("min_cluster_points", "must be >= 1");
  if (min_line_points < 1) fail("min_line_points", "must be >= 1");
  if (min_rows < 1) fail("min_rows", "must be >= 1");
  if (merge_window_rows < 0 || merge_window_rows > 16) fail("merge_window_rows", "must be in [0, 16]");
  if (merge_window_cols < 0 || merge_window_cols > 64) fail("merge_window_cols", "must be in [0, 64]");
  if (!(merge_range_m >= 0.0f && std::isfinite(merge_range_m))) fail("merge_range_m", "must be >= 0");
  if (!(merge_range_fraction >= 0.0f && merge_range_fraction <= 1.0f)) {
    fail("merge_range_fraction", "must be in [0, 1]");
  }
}

namespace {

void check_join_test(float theta_deg, float join_range_gap_m) {
  if (!(theta_deg > 0.0f && theta_deg < 90.0f)) {
    throw std::invalid_argument("segment: theta must be in (0, 90) deg");
  }
  if (!(join_range_gap_m >= 0.0f && std::isfinite(join_range_gap_m))) {
    throw std::invalid_argument("segment: the join range gap must be >= 0 m");
  }
}

/// The BFS into `label`; returns the number of components.
int bfs_components(const RangeImage& image, const std::vector<std::uint8_t>& ground, const JoinRatios& ratios,
                   std::vector<std::int32_t>& label, std::vector<std::int32_t>& queue) {
  const std::size_t pixels = image.range_m.size();
  label.resize(pixels);
  queue.resize(pixels);
  for (std::size_t k = 0; k < pixels; ++k)
    label[k] = image.range_m[k] > 0.0f && ground[k] == 0 ? kUnlabelled : kNone;
  std::int32_t next = 0;
  const int cols = image.cols;
  for (std::size_t seed = 0; seed < pixels; ++seed) {
    if (label[seed] != kUnlabelled) continue;
    label[seed] = next;
    std::size_t head = 0, tail = 0;
    queue[tail++] = static_cast<std::int32_t>(seed);
    while (head < tail) {
      const auto p = static_cast<std::size_t>(queue[head++]);
      const int r = static_cast<int>(p / static_cast<std::size_t>(cols));
      const int c = static_cast<int>(p % static_cast<std::size_t>(cols));
      const float range = image.range_m[p];
      const auto visit = [&](int rr, int cc, double ratio) {
        const std::size_t q = image.index(rr, cc);
        if (label[q] != kUnlabelled || !joins(range, image.range_m[q], ratio, ratios.gap_m)) return;
        label[q] = next;
        queue[tail++] = static_cast<std::int32_t>(q);
      };
      visit(r, c == 0 ? cols - 1 : c - 1, ratios.horizontal);
      visit(r, c == cols - 1 ? 0 : c + 1, ratios.horizontal);
      if (r > 0) visit(r - 1, c, ratios.vertical[static_cast<std::size_t>(r) - 1]);
      if (r + 1 < image.rows) visit(r + 1, c, ratios.vertical[static_cast<std::size_t>(r)]);
    }
    ++next;
  }
  return next;
}

}  // namespace

std::vector<std::int32_t> label_components(const RangeImage& image, const std::vector<std::uint8_t>& ground,
                                           float theta_deg, float join_range_gap_m, int* count) {
  check_inputs(image, ground);
  check_join_test(theta_deg, join_range_gap_m);
  std::vector<std::int32_t> label, queue;
  const int n = bfs_components(image, ground, join_ratios(image, theta_deg, join_range_gap_m), label, queue);
  if (count) *count = n;
  return label;
}

struct Segmenter::Workspace {
  PixelBuffers buffers;
};

Segmenter::Segmenter(SegmentationConfig config) : config_(config), workspace_(std::make_unique<Workspace>()) {
  config_.validate();
}
Segmenter::~Segmenter() = default;
Segmenter::Segmenter(Segmenter&&) noexcept = default;
Segmenter& Segmenter::operator=(Segmenter&&) noexcept = default;

void Segmenter::segment(const RangeImage& image, const std::vector<std::uint8_t>& ground, int ground_rows,
                        Segmentation& out) {
  label(image, ground, ground_rows, out);
  out.scan.image = image;  // copy-assigned: reuses out's storage
}

void Segmenter::label(const RangeImage& image, const std::vector<std::uint8_t>& ground, int ground_rows,
                      Segmentation& out) {
  check_inputs(image, ground);
  PixelBuffers& buffers = workspace_->buffers;
  const int count =
      bfs_components(image, ground, join_ratios(image, config_.theta_deg, config_.join_range_gap_m),
                     buffers.component, buffers.queue);
  const std::vector<std::int32_t>& component = buffers.component;
  const ComponentShape shape = component_shapes(component, count, image.cols);

  SegmentationStats& stats = out.stats;
  stats = SegmentationStats{};
  stats.clusters = count;
  std::vector<bool> kept(static_cast<std::size_t>(count), false);
  for (std::size_t c = 0; c < kept.size(); ++c) {
    const bool by_size = shape.size[c] >= config_.min_cluster_points;
    const bool by_rows =
        !by_size && shape.size[c] >= config_.min_line_points && shape.rows[c] >= config_.min_rows;
    kept[c] = by_size || by_rows;
    stats.kept_by_size += by_size ? 1 : 0;
    stats.kept_by_rows += by_rows ? 1 : 0;
  }
  detail::regroup_leftovers(image, component, kept, config_, buffers, stats);
  const std::vector<std::int32_t>& final_of = buffers.final_of;

  // Final clusters are numbered in the order of their first pixel.
  SegmentedScan& scan = out.scan;
  const std::size_t pixels = image.range_m.size();
  scan.label.assign(pixels, PixelLabel::Empty);
  scan.cluster_id.assign(pixels, -1);
  std::vector<std::int32_t>& id_of = buffers.id_of;
  id_of.assign(kept.size() + pixels, -1);
  std::int32_t next = 0;
  for (std::size_t k = 0; k < pixels; ++k) {
    if (!(image.range_m[k] > 0.0f)) continue;
    if (ground[k] != 0) {
      scan.label[k] = PixelLabel::Ground;
      ++stats.ground_points;
      continue;
    }
    const std::int32_t f = final_of[k];
    if (f < 0) {
      scan.label[k] = PixelLabel::Outlier;
      ++stats.outlier_points;
      continue;
    }
    std::int32_t& id = id_of[static_cast<std::size_t>(f)];
    if (id < 0) id = next++;
    scan.label[k] = PixelLabel::Segment;
    scan.cluster_id[k] = id;
    ++stats.segment_points;
  }
  scan.ground_rows = ground_rows;
  scan.num_clusters = next;
}

Segmentation segment(RangeImage image, const std::vector<std::uint8_t>& ground, int ground_rows,
                     const SegmentationConfig& config) {
  Segmenter segmenter(config);
  Segmentation out;
  segmenter.label(image, ground, ground_rows, out);
  out.scan.image = std::move(image);
  return out;
}

}  // namespace arbor::frontend
