// Feature extraction: the extractor (rows in parallel, merged in row order), and per row the
// segmented cloud, its roughness and the points that may not be selected. The selection itself is in
// features_selection.cpp.
#include "arbor/frontend/features.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "arbor/frontend/detail/feature_rows.hpp"

namespace arbor::frontend {
namespace {

using detail::edge_candidate;
using detail::flat_candidate;
using detail::RowCloud;
using detail::Worker;

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw std::invalid_argument(std::string("features.") + field + ": " + why);
}

void check_scan(const SegmentedScan& scan) {
  const RangeImage& im = scan.image;
  if (im.rows < 0 || im.cols < 0) throw std::invalid_argument("extract_features: negative image size");
  const std::size_t n = static_cast<std::size_t>(im.rows) * static_cast<std::size_t>(im.cols);
  const auto check = [n](std::size_t size, bool optional, const char* what) {
    if (size != n && !(optional && size == 0)) {
      throw std::invalid_argument(std::string("extract_features: ") + what + " has " + std::to_string(size) +
                                  " entries, expected rows * cols = " + std::to_string(n));
    }
  };
  check(im.range_m.size(), false, "image.range_m");
  check(im.point.size(), false, "image.point");
  check(im.time_s.size(), true, "image.time_s");
  check(scan.label.size(), false, "label");
}

constexpr std::vector<FeaturePoint> FeatureSet::*kSets[] = {&FeatureSet::sharp, &FeatureSet::less_sharp,
                                                            &FeatureSet::flat, &FeatureSet::less_flat};

void gather_row(const SegmentedScan& scan, const FeatureConfig& cfg, int row, RowCloud& rc) {
  const RangeImage& im = scan.image;
  rc.pixel.clear();
  rc.col.clear();
  rc.range.clear();
  rc.ground.clear();
  // phase = col % ground_column_stride, kept without a division per pixel.
  for (int col = 0, phase = 0; col < im.cols;
       ++col, phase = phase + 1 == cfg.ground_column_stride ? 0 : phase + 1) {
    const std::size_t i = im.index(row, col);
    const bool ground = scan.label[i] == PixelLabel::Ground;
    // Most ground is skipped: it would dominate the cloud and it is smooth anyway.
    if (ground ? phase != 0 : scan.label[i] != PixelLabel::Segment) continue;
    const float r = im.range_m[i];
    if (!(std::isfinite(r) && r > 0.0f)) continue;
    rc.pixel.push_back(i);
    rc.col.push_back(col);
    rc.range.push_back(r);
    rc.ground.push_back(ground ? 1 : 0);
  }
  const std::size_t n = rc.size();
  rc.c.assign(n, -1.0f);
  rc.picked.assign(n, 1);
  rc.cls.assign(n, FeatureClass::Border);
}

void compute_roughness(const FeatureConfig& cfg, RowCloud& rc) {
  const auto k = static_cast<std::size_t>(cfg.neighbours_per_side);
  if (rc.size() <= 2 * k) return;
  // A running sum over the window [i - k, i + k], in double so that it does not drift.
  double window = 0.0;
  for (std::size_t j = 0; j <= 2 * k; ++j) window += rc.range[j];
  for (std::size_t i = k;; ++i) {
    const double sum = window - (2.0 * static_cast<double>(k) + 1.0) * rc.range[i];
    rc.c[i] = static_cast<float>(sum * sum);
    rc.picked[i] = 0;
    rc.cls[i] = FeatureClass::Plain;
    if (i + k + 1 >= rc.size()) break;
    window += static_cast<double>(rc.range[i + k + 1]) - rc.range[i - k];
  }
}

void mark(RowCloud& rc, std::size_t i, FeatureClass why) {
  if (rc.cls[i] == FeatureClass::Plain) rc.cls[i] = why;
  rc.picked[i] = 1;
}

// The farther side of a depth jump between adjacent points may be hidden behind the nearer side as
// the sensor moves, and its window mixes the two surfaces: its first neighbours_per_side points
// (those whose window reaches across the jump) are not selectable.
void mark_occluded(const FeatureConfig& cfg, RowCloud& rc) {
  const auto k = static_cast<std::size_t>(cfg.neighbours_per_side);
  for (std::size_t i = 0; i + 1 < rc.size(); ++i) {
    if (rc.col[i + 1] - rc.col[i] > cfg.max_column_gap) continue;
    const float step = rc.range[i + 1] - rc.range[i];
    if (step < -cfg.occlusion_jump_m) {  // i is the farther one
      for (std::size_t l = 0; l < k && l <= i; ++l) mark(rc, i - l, FeatureClass::Occluded);
    } else if (step > cfg.occlusion_jump_m) {
      for (std::size_t l = 1; l <= k && i + l < rc.size(); ++l) mark(rc, i + l, FeatureClass::Occluded);
    }
  }
}

// Surfaces nearly parallel to the beam give unreliable ranges: reject i when the chords to both
// ends of its window meet the beam at less than parallel_beam_deg. Only candidates are tested (the
// others are never selected).
void mark_parallel_beam(const SegmentedScan& scan, const FeatureConfig& cfg, RowCloud& rc) {
  if (cfg.parallel_beam_deg <= 0.0) return;
  const auto k = static_cast<std::size_t>(cfg.neighbours_per_side);
  const double sin_limit = std::sin(cfg.parallel_beam_deg * kPi / 180.0);
  const auto sin2 = static_cast<float>(sin_limit * sin_limit);
  const auto& pts = scan.image.point;
  // |chord x beam| < sin(limit) |chord| |beam|, squared: no square roots.
  const auto parallel = [&](const Eigen::Vector3f& beam, float beam2, std::size_t a, std::size_t b) {
    const Eigen::Vector3f chord = pts[rc.pixel[b]] - pts[rc.pixel[a]];
    return chord.cross(beam).squaredNorm() < sin2 * chord.squaredNorm() * beam2;
  };
  for (std::size_t i = k; i + k < rc.size(); ++i) {
    if (rc.picked[i] || !(edge_candidate(cfg, rc, i) || flat_candidate(cfg, rc, i))) continue;
    const Eigen::Vector3f& beam = pts[rc.pixel[i]];
    const float beam2 = beam.squaredNorm();
    if (parallel(beam, beam2, i - k, i) && parallel(beam, beam2, i, i + k)) {
      mark(rc, i, FeatureClass::ParallelBeam);
    }
  }
}

void process_row(const SegmentedScan& scan, const FeatureConfig& cfg, int row, RowCloud& rc, Worker& w) {
  FeatureSet& out = rc.features;
  for (const auto set : kSets) (out.*set).clear();
  gather_row(scan, cfg, row, rc);
  compute_roughness(cfg, rc);
  mark_occluded(cfg, rc);
  mark_parallel_beam(scan, cfg, rc);
  detail::select_row(scan, cfg, rc, w, out);
}

// Rows in row order: the same result whatever the thread count.
void merge(const std::vector<RowCloud>& rows, std::size_t count, FeatureSet& all) {
  for (const auto set : kSets) {
    std::size_t n = 0;
    for (std::size_t r = 0; r < count; ++r) n += (rows[r].features.*set).size();
    std::vector<FeaturePoint>& to = all.*set;
    to.clear();
    to.reserve(n);
    for (std::size_t r = 0; r < count; ++r) {
      const std::vector<FeaturePoint>& from = rows[r].features.*set;
      to.insert(to.end(), from.begin(), from.end());
    }
  }
  all.stamp_s = 0.0;
}

}  // namespace

void FeatureConfig::validate() const {
  require(neighbours_per_side >= 1, "neighbours_per_side", "must be at least 1");
  require(sub_regions >= 1, "sub_regions", "must be at least 1");
  require(std::isfinite(edge_threshold) && edge_threshold >= 0.0, "edge_threshold",
          "must be finite and >= 0");
  require(std::isfinite(surf_threshold) && surf_threshold >= 0.0, "surf_threshold",
          "must be finite and >= 0");
  require(max_sharp >= 0, "max_sharp", "must be >= 0");
  require(max_less_sharp >= max_sharp, "max_less_sharp",
          "must be >= max_sharp (it includes the sharp points)");
  require(max_flat >= 0, "max_flat", "must be >= 0");
  require(std::isfinite(less_flat_leaf_m) && less_flat_leaf_m >= 0.0, "less_flat_leaf_m",
          "must be finite and >= 0 (0 keeps every point)");
  require(ground_column_stride >= 1, "ground_column_stride", "must be at least 1");
  require(std::isfinite(occlusion_jump_m) && occlusion_jump_m > 0.0, "occlusion_jump_m",
          "must be finite and > 0");
  require(max_column_gap >= 1, "max_column_gap", "must be at least 1");
  require(std::isfinite(parallel_beam_deg) && parallel_beam_deg >= 0.0 && parallel_beam_deg < 90.0,
          "parallel_beam_deg", "must be in [0, 90)");
  require(threads >= 0, "threads", "must be >= 0 (0 = all cores)");
}

struct FeatureExtractor::State {
  std::vector<RowCloud> rows;
  tbb::enumerable_thread_specific<Worker> workers;
  std::unique_ptr<tbb::task_arena> arena;  ///< none when serial
};

FeatureExtractor::FeatureExtractor(FeatureConfig config)
    : config_(std::move(config)), state_(std::make_unique<State>()) {
  config_.validate();
  if (config_.threads != 1) {
    int concurrency = tbb::task_arena::automatic;  // a copy: the constant has no out-of-class definition
    if (config_.threads > 0) concurrency = config_.threads;
    state_->arena = std::make_unique<tbb::task_arena>(concurrency);
  }
}

FeatureExtractor::~FeatureExtractor() = default;
FeatureExtractor::FeatureExtractor(FeatureExtractor&&) noexcept = default;
FeatureExtractor& FeatureExtractor::operator=(FeatureExtractor&&) noexcept = default;

void FeatureExtractor::run(const SegmentedScan& scan) {
  check_scan(scan);
  const int rows = scan.image.rows;
  std::vector<RowCloud>& state = state_->rows;
  if (state.size() < static_cast<std::size_t>(rows)) state.resize(static_cast<std::size_t>(rows));
  const auto work = [&](int begin, int end) {
    Worker& w = state_->workers.local();
    for (int r = begin; r < end; ++r) process_row(scan, config_, r, state[static_cast<std::size_t>(r)], w);
  };
  if (!state_->arena || rows < 2) {
    work(0, rows);
    return;
  }
  // Rows are independent and merged in row order afterwards, so the result is the serial one.
  state_->arena->execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, rows),
                      [&](const tbb::blocked_range<int>& r) { work(r.begin(), r.end()); });
  });
}

void FeatureExtractor::extract(const SegmentedScan& scan, FeatureSet& out) {
  run(scan);
  merge(state_->rows, static_cast<std::size_t>(scan.image.rows), out);
}

FeatureSet FeatureExtractor::extract(const SegmentedScan& scan) {
  FeatureSet out;
  extract(scan, out);
  return out;
}

FeatureExtraction FeatureExtractor::extract_classified(const SegmentedScan& scan) {
  FeatureExtraction out;
  extract(scan, out.features);
  out.pixel_class.assign(scan.label.size(), FeatureClass::Unused);
  out.pixel_curvature.assign(scan.label.size(), -1.0f);
  for (std::size_t r = 0; r < static_cast<std::size_t>(scan.image.rows); ++r) {
    const RowCloud& rc = state_->rows[r];
    for (std::size_t i = 0; i < rc.size(); ++i) {
      out.pixel_class[rc.pixel[i]] = rc.cls[i];
      out.pixel_curvature[rc.pixel[i]] = rc.c[i];
    }
  }
  return out;
}

FeatureSet extract_features(const SegmentedScan& scan, const FeatureConfig& config) {
  return FeatureExtractor(config).extract(scan);
}

FeatureExtraction extract_features_classified(const SegmentedScan& scan, const FeatureConfig& config) {
  return FeatureExtractor(config).extract_classified(scan);
}

}  // namespace arbor::frontend
