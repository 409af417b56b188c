// The second pass of segmentation: the leftovers of the rejected BFS components regrouped by their
// row and column and their range, joined to a kept cluster or kept on their own (the paper's
// re-clustering; SegmentationConfig says what it recovers).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "arbor/frontend/detail/segmentation_buffers.hpp"

namespace arbor::frontend::detail {
namespace {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) {
    for (std::size_t i = 0; i < n; ++i) parent_[i] = static_cast<std::int32_t>(i);
  }
  std::int32_t find(std::int32_t x) {
    while (parent_[static_cast<std::size_t>(x)] != x) {
      const std::int32_t up = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(x)])];
      parent_[static_cast<std::size_t>(x)] = up;  // path halving
      x = up;
    }
    return x;
  }
  void unite(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }

 private:
  std::vector<std::int32_t> parent_;
};

/// Calls fn(q) for the pixels of the merge window around (r, c), columns wrapping around.
template <class Fn>
void for_window(const RangeImage& image, int r, int c, const SegmentationConfig& config, const Fn& fn) {
  for (int dr = -config.merge_window_rows; dr <= config.merge_window_rows; ++dr) {
    const int rr = r + dr;
    if (rr < 0 || rr >= image.rows) continue;
    const int half_cols = std::min(config.merge_window_cols, (image.cols - 1) / 2);
    for (int dc = -half_cols; dc <= half_cols; ++dc) {
      if (dr == 0 && dc == 0) continue;
      int cc = c + dc;  // the window is narrower than the image: one wrap at most, no division
      cc += cc < 0 ? image.cols : (cc >= image.cols ? -image.cols : 0);
      fn(image.index(rr, cc));
    }
  }
}

bool close_ranges(float a, float b, const SegmentationConfig& config) {
  return std::abs(a - b) <= config.merge_range_m + config.merge_range_fraction * std::min(a, b);
}

/// The leftovers in compact indices (row-major) and their groups: the work scales with them, not
/// with the image.
struct Leftovers {
  std::vector<std::size_t> pixel_of;                           ///< compact index -> pixel
  std::vector<std::pair<std::int32_t, std::int32_t>> sighted;  ///< (leftover, kept component), unique
  UnionFind groups{0};
};

Leftovers group_leftovers(const RangeImage& image, const std::vector<std::int32_t>& comp,
                          const std::vector<bool>& kept, const SegmentationConfig& config,
                          std::vector<std::int32_t>& slot) {
  Leftovers l;
  slot.assign(comp.size(), -1);
  for (std::size_t k = 0; k < comp.size(); ++k) {
    if (comp[k] < 0 || kept[static_cast<std::size_t>(comp[k])]) continue;
    slot[k] = static_cast<std::int32_t>(l.pixel_of.size());
    l.pixel_of.push_back(k);
  }
  l.groups = UnionFind(l.pixel_of.size());
  std::vector<std::int32_t> first_of_comp(kept.size(), -1);
  std::vector<std::int32_t> seen;
  for (std::size_t i = 0; i < l.pixel_of.size(); ++i) {
    const std::size_t k = l.pixel_of[i];
    std::int32_t& first = first_of_comp[static_cast<std::size_t>(comp[k])];
    if (first < 0) first = static_cast<std::int32_t>(i);
    l.groups.unite(first, static_cast<std::int32_t>(i));
    const int r = static_cast<int>(k / static_cast<std::size_t>(image.cols));
    const int c = static_cast<int>(k % static_cast<std::size_t>(image.cols));
    seen.clear();
    for_window(image, r, c, config, [&](std::size_t q) {
      if (comp[q] < 0 || !close_ranges(image.range_m[k], image.range_m[q], config)) return;
      if (slot[q] >= 0) {
        l.groups.unite(static_cast<std::int32_t>(i), slot[q]);
      } else if (std::find(seen.begin(), seen.end(), comp[q]) == seen.end()) {
        seen.push_back(comp[q]);  // a kept component is sighted once per pixel, however often
      }
    });
    for (const std::int32_t kc : seen) l.sighted.emplace_back(static_cast<std::int32_t>(i), kc);
  }
  std::sort(l.sighted.begin(), l.sighted.end());
  l.sighted.erase(std::unique(l.sighted.begin(), l.sighted.end()), l.sighted.end());
  return l;
}

/// Per group root, the kept component the most of its pixels see (ties: the lower id), or -1.
std::vector<std::int32_t> most_seen(Leftovers& l) {
  std::vector<std::pair<std::int32_t, std::int32_t>> votes;  // (group, kept component), one per pixel
  for (const auto& [i, k] : l.sighted) votes.emplace_back(l.groups.find(i), k);
  std::sort(votes.begin(), votes.end());
  std::vector<std::int32_t> fate(l.pixel_of.size(), -1);
  std::vector<int> best_votes(l.pixel_of.size(), 0);
  for (std::size_t v = 0; v < votes.size();) {
    std::size_t w = v;
    while (w < votes.size() && votes[w] == votes[v]) ++w;
    const auto g = static_cast<std::size_t>(votes[v].first);
    if (static_cast<int>(w - v) > best_votes[g]) {  // ascending ids: ties keep the lower id
      best_votes[g] = static_cast<int>(w - v);
      fate[g] = votes[v].second;
    }
    v = w;
  }
  return fate;
}

}  // namespace

void regroup_leftovers(const RangeImage& image, const std::vector<std::int32_t>& comp,
                       const std::vector<bool>& kept, const SegmentationConfig& config, PixelBuffers& buffers,
                       SegmentationStats& stats) {
  std::vector<std::int32_t>& out = buffers.final_of;
  out.resize(comp.size());
  for (std::size_t k = 0; k < comp.size(); ++k) {
    out[k] = comp[k] >= 0 && kept[static_cast<std::size_t>(comp[k])] ? comp[k] : -1;
  }
  if (!config.merge_leftovers) return;
  Leftovers l = group_leftovers(image, comp, kept, config, buffers.slot);
  const std::size_t n = l.pixel_of.size();
  std::vector<int> size(n, 0), rows(n, 0), last_row(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const auto g = static_cast<std::size_t>(l.groups.find(static_cast<std::int32_t>(i)));
    const int row = static_cast<int>(l.pixel_of[i] / static_cast<std::size_t>(image.cols));
    ++size[g];
    if (last_row[g] != row) {  // leftovers come row by row
      last_row[g] = row;
      ++rows[g];
    }
  }
  std::vector<std::int32_t> fate = most_seen(l);
  for (std::size_t g = 0; g < n; ++g) {
    if (size[g] == 0) continue;
    if (fate[g] >= 0) {
      ++stats.merged_clusters;
      stats.merged_points += static_cast<std::size_t>(size[g]);
    } else if (size[g] >= config.min_cluster_points ||
               (size[g] >= config.min_line_points && rows[g] >= config.min_rows)) {
      fate[g] = static_cast<std::int32_t>(kept.size() + g);
      ++stats.regrouped_clusters;
      stats.regrouped_points += static_cast<std::size_t>(size[g]);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    out[l.pixel_of[i]] = fate[static_cast<std::size_t>(l.groups.find(static_cast<std::int32_t>(i)))];
  }
}

}  // namespace arbor::frontend::detail
