// Selection of a row's features by roughness (LeGO-LOAM's featureAssociation; features.hpp says
// which points each class takes).
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "arbor/frontend/detail/feature_rows.hpp"
#include "arbor/frontend/features.hpp"

namespace arbor::frontend::detail {
namespace {

// A selected point makes its neighbours unselectable, up to a column gap.
void suppress_neighbours(const FeatureConfig& cfg, RowCloud& rc, std::size_t i) {
  const auto k = static_cast<std::size_t>(cfg.neighbours_per_side);
  rc.picked[i] = 1;
  for (std::size_t l = 1; l <= k && i + l < rc.size(); ++l) {
    if (rc.col[i + l] - rc.col[i + l - 1] > cfg.max_column_gap) break;
    rc.picked[i + l] = 1;
  }
  for (std::size_t l = 1; l <= k && l <= i; ++l) {
    if (rc.col[i - l + 1] - rc.col[i - l] > cfg.max_column_gap) break;
    rc.picked[i - l] = 1;
  }
}

FeaturePoint feature_point(const SegmentedScan& scan, const RowCloud& rc, std::size_t i) {
  const RangeImage& im = scan.image;
  FeaturePoint f;
  f.p = im.point[rc.pixel[i]];
  f.time_s = im.time_s.empty() ? 0.0f : im.time_s[rc.pixel[i]];
  f.curvature = rc.c[i];
  f.ground = rc.ground[i] != 0;
  return f;
}

// Sort key of candidate i: c in the high half (a non-negative float's bits order as the float does;
// complemented for a descending order), the index in the low half so that ties go to the lower
// index. Sorting plain integers is several times faster than sorting indices by c[i].
std::uint64_t sort_key(const RowCloud& rc, std::size_t i, bool descending) {
  std::uint32_t bits = 0;
  const float c = rc.c[i] > 0.0f ? rc.c[i] : 0.0f;  // also maps -0 to +0
  std::memcpy(&bits, &c, sizeof bits);
  if (descending) bits = ~bits;
  return (static_cast<std::uint64_t>(bits) << 32) | static_cast<std::uint32_t>(i);
}

// Visits the selectable points of [begin, end) that pass `keep`, by c (descending or ascending, ties
// by index: a strict total order, so the result is fixed), until `visit` returns false. Sorting is
// lazy, a batch at a time (nth_element, then sort the batch): a sub-region holds many candidates but
// only a few are taken. The order is exactly that of a full sort.
template <class Keep, class Visit>
void visit_candidates(const RowCloud& rc, std::size_t begin, std::size_t end, bool descending,
                      const Keep& keep, std::size_t batch, std::vector<std::uint64_t>& order,
                      const Visit& visit) {
  order.clear();
  for (std::size_t i = begin; i < end; ++i) {
    if (!rc.picked[i] && keep(i)) order.push_back(sort_key(rc, i, descending));
  }
  for (std::size_t done = 0; done < order.size(); batch *= 4) {
    const auto first = order.begin() + static_cast<std::ptrdiff_t>(done);
    const std::size_t stop = std::min(order.size(), done + batch);
    const auto last = order.begin() + static_cast<std::ptrdiff_t>(stop);
    std::nth_element(first, last - 1, order.end());
    std::sort(first, last);
    for (; done < stop; ++done) {
      if (!visit(static_cast<std::size_t>(order[done] & 0xFFFFFFFFu))) return;
    }
  }
}

void select_edges(const SegmentedScan& scan, const FeatureConfig& cfg, std::size_t begin, std::size_t end,
                  RowCloud& rc, std::vector<std::uint64_t>& order, FeatureSet& out) {
  const auto edge = [&](std::size_t i) { return edge_candidate(cfg, rc, i); };
  int taken = 0;
  const auto take = [&](std::size_t i) {
    if (taken >= cfg.max_less_sharp) return false;
    if (rc.picked[i]) return true;  // suppressed by a stronger one
    ++taken;
    const FeaturePoint f = feature_point(scan, rc, i);
    if (taken <= cfg.max_sharp) {
      out.sharp.push_back(f);
      rc.cls[i] = FeatureClass::Sharp;
    } else {
      rc.cls[i] = FeatureClass::LessSharp;
    }
    out.less_sharp.push_back(f);
    suppress_neighbours(cfg, rc, i);
    return true;
  };
  const auto batch = static_cast<std::size_t>(2 * cfg.max_less_sharp + 1);
  visit_candidates(rc, begin, end, true, edge, batch, order, take);
}

// LeGO-LOAM takes its flat points from the ground only (they drive the first, tz-roll-pitch step).
void select_flat(const SegmentedScan& scan, const FeatureConfig& cfg, std::size_t begin, std::size_t end,
                 RowCloud& rc, std::vector<std::uint64_t>& order, FeatureSet& out) {
  const auto flat = [&](std::size_t i) { return flat_candidate(cfg, rc, i); };
  int taken = 0;
  const auto take = [&](std::size_t i) {
    if (taken >= cfg.max_flat) return false;
    if (rc.picked[i]) return true;
    ++taken;
    out.flat.push_back(feature_point(scan, rc, i));
    rc.cls[i] = FeatureClass::Flat;
    suppress_neighbours(cfg, rc, i);
    return true;
  };
  const auto batch = static_cast<std::size_t>(2 * cfg.max_flat + 1);
  visit_candidates(rc, begin, end, false, flat, batch, order, take);
}

// Every non-edge point of the row's sub-regions, one per voxel.
void collect_less_flat(const SegmentedScan& scan, const FeatureConfig& cfg, const RowCloud& rc, Worker& w,
                       FeatureSet& out) {
  w.less_flat.clear();
  w.less_flat_pt.clear();
  for (std::size_t i = 0; i < rc.size(); ++i) {
    const FeatureClass c = rc.cls[i];
    if (c == FeatureClass::Border || c == FeatureClass::Sharp || c == FeatureClass::LessSharp) continue;
    w.less_flat.push_back(i);
    w.less_flat_pt.push_back(scan.image.point[rc.pixel[i]]);
  }
  if (cfg.less_flat_leaf_m <= 0.0) {
    for (const std::size_t i : w.less_flat) out.less_flat.push_back(feature_point(scan, rc, i));
    return;
  }
  if (!w.grid) w.grid.emplace(cfg.less_flat_leaf_m);
  for (const std::size_t v : w.grid->representatives(w.less_flat_pt)) {
    out.less_flat.push_back(feature_point(scan, rc, w.less_flat[v]));
  }
}

}  // namespace

void select_row(const SegmentedScan& scan, const FeatureConfig& cfg, RowCloud& rc, Worker& w,
                FeatureSet& out) {
  const std::size_t k = static_cast<std::size_t>(cfg.neighbours_per_side);
  if (rc.size() <= 2 * k) return;
  const std::size_t m = rc.size() - 2 * k;
  const auto parts = static_cast<std::size_t>(cfg.sub_regions);
  for (std::size_t s = 0; s < parts; ++s) {
    const std::size_t begin = k + m * s / parts;
    const std::size_t end = k + m * (s + 1) / parts;
    if (begin >= end) continue;
    select_edges(scan, cfg, begin, end, rc, w.order, out);
    select_flat(scan, cfg, begin, end, rc, w.order, out);
  }
  collect_less_flat(scan, cfg, rc, w, out);
}

}  // namespace arbor::frontend::detail
