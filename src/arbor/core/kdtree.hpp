#pragma once
// A 3-D KD-tree over a point set it owns, on nanoflann 1.4 (uint32_t indices, nanoflann::SearchParams).
// Header-only so that core stays a thin Eigen-only target; nanoflann is a system header.
#include <Eigen/Core>
#include <nanoflann.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

namespace arbor {

/// One neighbour: index into KdTree3f::points() and squared Euclidean distance.
struct Neighbour {
  std::uint32_t index = 0;
  float dist_sq = 0.0f;
};

/// Exact nearest-neighbour and radius queries over a copy of a point set. Queries are const and
/// may run concurrently; the tree is immutable after construction (rebuild to change the points).
class KdTree3f {
 public:
  KdTree3f() : KdTree3f(std::vector<Eigen::Vector3f>{}) {}
  explicit KdTree3f(std::vector<Eigen::Vector3f> points, std::size_t leaf_max_size = 10)
      : data_(std::make_unique<Data>(std::move(points))) {
    if (leaf_max_size == 0) throw std::invalid_argument("KdTree3f: leaf_max_size must be >= 1");
    if (data_->points.size() >= std::numeric_limits<std::uint32_t>::max())
      throw std::length_error("KdTree3f: more points than uint32_t indices can address");
    index_ = std::make_unique<Index>(3, *data_, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_max_size));
  }

  std::size_t size() const { return data_->points.size(); }
  bool empty() const { return data_->points.empty(); }
  const std::vector<Eigen::Vector3f>& points() const { return data_->points; }

  /// The k nearest points, nearest first; fewer when the tree holds fewer than k.
  std::vector<Neighbour> knn(const Eigen::Vector3f& query, std::size_t k) const {
    std::vector<Neighbour> out;
    knn(query, k, out);
    return out;
  }

  /// As above, reusing `out` to avoid an allocation per query.
  void knn(const Eigen::Vector3f& query, std::size_t k, std::vector<Neighbour>& out) const {
    out.clear();
    if (empty() || k == 0) return;
    k = std::min(k, size());
    // Small k (every feature matcher) stays on the stack; the scratch is local so that concurrent
    // queries on one tree are safe.
    constexpr std::size_t kStack = 32;
    std::array<std::uint32_t, kStack> idx_stack{};
    std::array<float, kStack> dist_stack{};
    std::vector<std::uint32_t> idx_heap;
    std::vector<float> dist_heap;
    std::uint32_t* idx = idx_stack.data();
    float* dist = dist_stack.data();
    if (k > kStack) {
      idx_heap.resize(k);
      dist_heap.resize(k);
      idx = idx_heap.data();
      dist = dist_heap.data();
    }
    const std::size_t found = knn(query, k, idx, dist);
    out.reserve(found);
    for (std::size_t i = 0; i < found; ++i) out.push_back({idx[i], dist[i]});
  }

  /// The k nearest into caller-owned arrays of at least k entries (nearest first); returns how many
  /// were found. No allocation: the form for hot loops.
  std::size_t knn(const Eigen::Vector3f& query, std::size_t k, std::uint32_t* idx, float* dist) const {
    if (empty() || k == 0) return 0;
    k = std::min(k, size());
    nanoflann::KNNResultSet<float, std::uint32_t> result(static_cast<std::uint32_t>(k));
    result.init(idx, dist);
    index_->findNeighbors(result, query.data(), nanoflann::SearchParams());
    return result.size();
  }

  /// Every point within `radius` (inclusive bound on the squared distance), nearest first.
  std::vector<Neighbour> radius_search(const Eigen::Vector3f& query, float radius) const {
    std::vector<Neighbour> out;
    if (empty() || !(radius >= 0.0f)) return out;
    std::vector<std::pair<std::uint32_t, float>> hits;
    nanoflann::SearchParams params;
    params.sorted = true;
    // nanoflann's radius result set keeps points with dist_sq < bound; nudging the bound one ulp up
    // makes the radius inclusive, matching a linear scan with `<=`.
    const float bound = std::nextafter(radius * radius, std::numeric_limits<float>::infinity());
    index_->radiusSearch(query.data(), bound, hits, params);
    out.reserve(hits.size());
    for (const auto& h : hits) out.push_back({h.first, h.second});
    return out;
  }

 private:
  // The dataset adaptor nanoflann expects (its method names are fixed by nanoflann).
  struct Data {
    explicit Data(std::vector<Eigen::Vector3f> p) : points(std::move(p)) {}
    std::vector<Eigen::Vector3f> points;
    std::size_t kdtree_get_point_count() const { return points.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][static_cast<int>(dim)]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
      return false;
    }
  };
  using Index =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Data, float, std::uint32_t>,
                                          Data, 3, std::uint32_t>;

  // Heap-held so the index's reference to the data survives moves of the KdTree3f.
  std::unique_ptr<Data> data_;
  std::unique_ptr<Index> index_;
};

}  // namespace arbor
