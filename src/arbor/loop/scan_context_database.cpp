#include "arbor/loop/scan_context_database.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace arbor::loop {

namespace {

void require(bool ok, const char* field, const char* why) {
  if (!ok) throw std::invalid_argument(std::string("scan_context_search.") + field + ": " + why);
}

float squared_distance(const Eigen::VectorXf& a, const Eigen::VectorXf& b) { return (a - b).squaredNorm(); }

}  // namespace

void ScanContextSearchConfig::validate() const {
  descriptor.validate();
  require(exclude_recent >= 0, "exclude_recent", "must be >= 0");
  require(std::isfinite(exclude_recent_s) && exclude_recent_s >= 0.0, "exclude_recent_s", "must be >= 0");
  require(tree_candidates >= 1, "tree_candidates", "must be >= 1");
  require(std::isfinite(search_ratio) && search_ratio >= 0.0, "search_ratio", "must be >= 0");
  require(rebuild_every >= 1, "rebuild_every", "must be >= 1");
  require(std::isfinite(threshold) && threshold >= 0.0, "threshold", "must be >= 0");
  require(std::isfinite(uniqueness_ratio) && uniqueness_ratio > 0.0, "uniqueness_ratio", "must be > 0");
  require(uniqueness_gap >= 1, "uniqueness_gap", "must be >= 1");
}

// The ring keys of ids [0, size) in a KD-tree of run-time dimension (nanoflann's adaptor names).
struct ScanContextDatabase::Tree {
  struct Keys {
    const std::vector<Entry>* entries = nullptr;
    std::size_t count = 0;
    std::size_t kdtree_get_point_count() const { return count; }
    float kdtree_get_pt(std::size_t i, std::size_t d) const {
      return (*entries)[i].sc.ring_key[static_cast<Eigen::Index>(d)];
    }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
      return false;
    }
  };
  using Index =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Keys, float, std::uint32_t>,
                                          Keys, -1, std::uint32_t>;
  Keys keys;
  std::unique_ptr<Index> index;
  std::size_t size() const { return keys.count; }
};

ScanContextDatabase::ScanContextDatabase(const ScanContextSearchConfig& config) : config_(config) {
  config_.validate();
}
ScanContextDatabase::~ScanContextDatabase() = default;
ScanContextDatabase::ScanContextDatabase(ScanContextDatabase&&) noexcept = default;
ScanContextDatabase& ScanContextDatabase::operator=(ScanContextDatabase&&) noexcept = default;

std::size_t ScanContextDatabase::add(ScanContext sc, double stamp_s) {
  if (!std::isfinite(stamp_s)) throw std::invalid_argument("ScanContextDatabase::add: non-finite stamp");
  if (!entries_.empty() && stamp_s < entries_.back().stamp_s)
    throw std::invalid_argument("ScanContextDatabase::add: stamp goes back in time");
  if (sc.descriptor.rows() != config_.descriptor.rings || sc.descriptor.cols() != config_.descriptor.sectors)
    throw std::invalid_argument("ScanContextDatabase::add: descriptor size differs from the config's");
  const bool rebuild = entries_.size() % static_cast<std::size_t>(config_.rebuild_every) == 0;
  entries_.push_back({std::move(sc), stamp_s});
  if (rebuild && entries_.size() > 1) {
    // The tree over every keyframe but the newest: the entries vector may have moved, so the
    // adaptor is re-pointed each time.
    auto tree = std::make_unique<Tree>();
    tree->keys.entries = &entries_;
    tree->keys.count = entries_.size() - 1;
    tree->index = std::make_unique<Tree::Index>(config_.descriptor.rings, tree->keys,
                                                nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree_ = std::move(tree);
  }
  if (tree_) tree_->keys.entries = &entries_;
  return entries_.size() - 1;
}

std::size_t ScanContextDatabase::add(const std::vector<Eigen::Vector3f>& points, double stamp_s) {
  return add(make_scan_context(points, config_.descriptor), stamp_s);
}

std::size_t ScanContextDatabase::eligible_end(std::size_t id) const {
  if (id >= entries_.size()) throw std::out_of_range("ScanContextDatabase: no keyframe with this id");
  const auto recent = static_cast<std::size_t>(config_.exclude_recent);
  std::size_t end = id > recent ? id - recent : 0;
  const double latest = entries_[id].stamp_s - config_.exclude_recent_s;
  // Stamps are non-decreasing: the eligible ones are a prefix.
  while (end > 0 && entries_[end - 1].stamp_s > latest) --end;
  return end;
}

std::vector<std::size_t> ScanContextDatabase::ring_key_candidates_brute_force(std::size_t id) const {
  const std::size_t end = eligible_end(id);
  std::vector<std::pair<float, std::size_t>> all;
  all.reserve(end);
  for (std::size_t i = 0; i < end; ++i)
    all.emplace_back(squared_distance(entries_[id].sc.ring_key, entries_[i].sc.ring_key), i);
  const std::size_t k = std::min(all.size(), static_cast<std::size_t>(config_.tree_candidates));
  std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(k), all.end());
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < k; ++i) out.push_back(all[i].second);
  return out;
}

std::vector<std::size_t> ScanContextDatabase::ring_key_candidates(std::size_t id) const {
  const std::size_t end = eligible_end(id);
  const auto k = static_cast<std::size_t>(config_.tree_candidates);
  const Eigen::VectorXf& key = entries_[id].sc.ring_key;
  std::vector<std::pair<float, std::size_t>> found;
  std::size_t tree_end = 0;
  if (tree_ && tree_->size() > 0 && end > 0) {
    // The tree may hold ids past `end` (not yet eligible): ask for enough to keep k of them.
    tree_end = std::min(tree_->size(), end);
    const std::size_t ask = std::min(tree_->size(), k + (tree_->size() - tree_end));
    std::vector<std::uint32_t> idx(ask);
    std::vector<float> dist(ask);
    nanoflann::KNNResultSet<float, std::uint32_t> result(static_cast<std::uint32_t>(ask));
    result.init(idx.data(), dist.data());
    tree_->index->findNeighbors(result, key.data(), nanoflann::SearchParams());
    for (std::size_t i = 0; i < result.size(); ++i)
      if (idx[i] < tree_end) found.emplace_back(dist[i], idx[i]);
  }
  for (std::size_t i = tree_end; i < end; ++i)
    found.emplace_back(squared_distance(key, entries_[i].sc.ring_key), i);
  const std::size_t keep = std::min(found.size(), k);
  std::partial_sort(found.begin(), found.begin() + static_cast<std::ptrdiff_t>(keep), found.end());
  found.resize(keep);
  std::vector<std::size_t> out;
  for (const auto& f : found) out.push_back(f.second);
  return out;
}

std::optional<LoopCandidate> ScanContextDatabase::best_match(std::size_t id) const {
  std::vector<LoopCandidate> scored;
  for (const std::size_t c : ring_key_candidates(id)) {
    const ScanContextMatch m = match_scan_contexts(entries_[id].sc, entries_[c].sc, config_.search_ratio);
    scored.push_back(LoopCandidate{id, c, m.distance, m.shift, m.yaw_rad});
  }
  if (scored.empty()) return std::nullopt;
  // Ties keep the candidate stage 1 ranked first.
  LoopCandidate best = *std::min_element(
      scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.distance < b.distance; });
  const auto gap = static_cast<std::size_t>(config_.uniqueness_gap);
  for (const LoopCandidate& c : scored) {
    const std::size_t apart = c.match > best.match ? c.match - best.match : best.match - c.match;
    if (apart >= gap) best.runner_up_distance = std::min(best.runner_up_distance, c.distance);
  }
  // Strict: two places that both match perfectly are not unique.
  best.unique =
      config_.uniqueness_ratio >= 1.0 || best.distance < config_.uniqueness_ratio * best.runner_up_distance;
  return best;
}

}  // namespace arbor::loop
