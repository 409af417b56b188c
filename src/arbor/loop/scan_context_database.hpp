#pragma once
// The two-stage Scan Context search over past keyframes. Stage 1: the K nearest ring keys among the
// eligible keyframes (a nanoflann KD-tree over the ring keys, rebuilt every rebuild_every
// keyframes; the keyframes added since the last rebuild are compared one by one, so the search is
// exact over every eligible keyframe, never limited by when the tree was built). Stage 2: per
// candidate, the sector-key shift and the column distance around it; the nearest candidate wins.
#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "arbor/loop/scan_context.hpp"

namespace arbor::loop {

struct ScanContextSearchConfig {
  ScanContextConfig descriptor;
  /// Keyframes this recent are never candidates (Scan Context: 50), nor those newer than
  /// exclude_recent_s before the query: the robot has not left them yet.
  int exclude_recent = 50;
  double exclude_recent_s = 30.0;
  int tree_candidates = 10;   ///< stage 1's K (Scan Context: 10)
  double search_ratio = 0.1;  ///< stage 2's shift window, fraction of the sectors (Scan Context: 0.1)
  int rebuild_every = 50;     ///< keyframes between KD-tree rebuilds (Scan Context: 50)
  double threshold = 0.2;     ///< a match at most this distant is a loop (Scan Context: 0.1 - 0.2)
  void validate() const;      ///< throws std::invalid_argument("scan_context_search.<field>: ...")
};

struct LoopCandidate {
  std::size_t query = 0;  ///< keyframe id of the query
  std::size_t match = 0;  ///< keyframe id of the best past keyframe
  double distance = 1.0;  ///< stage 2's column distance
  int shift = 0;
  double yaw_rad = 0.0;  ///< initial yaw of the query in the match's frame
};

class ScanContextDatabase {
 public:
  explicit ScanContextDatabase(const ScanContextSearchConfig& config = {});
  ~ScanContextDatabase();
  ScanContextDatabase(ScanContextDatabase&&) noexcept;
  ScanContextDatabase& operator=(ScanContextDatabase&&) noexcept;
  ScanContextDatabase(const ScanContextDatabase&) = delete;
  ScanContextDatabase& operator=(const ScanContextDatabase&) = delete;

  /// Adds a keyframe's descriptor; ids are 0, 1, ... in order of addition. Stamps must not go back
  /// (std::invalid_argument).
  std::size_t add(ScanContext sc, double stamp_s);
  /// The descriptor of scan `points` (config().descriptor) added as above.
  std::size_t add(const std::vector<Eigen::Vector3f>& points, double stamp_s);

  /// The best match of keyframe `id` among the keyframes eligible for it, whatever its distance
  /// (the caller applies config().threshold, or sweeps it for a precision/recall curve); nullopt
  /// when none is eligible.
  std::optional<LoopCandidate> best_match(std::size_t id) const;

  /// Stage 1 for keyframe `id`: up to tree_candidates eligible ids, nearest ring key first (ties:
  /// lower id). The brute-force version is the reference the tests compare against.
  std::vector<std::size_t> ring_key_candidates(std::size_t id) const;
  std::vector<std::size_t> ring_key_candidates_brute_force(std::size_t id) const;

  std::size_t size() const { return entries_.size(); }
  const ScanContext& context(std::size_t id) const { return entries_.at(id).sc; }
  const ScanContextSearchConfig& config() const { return config_; }

 private:
  struct Entry {
    ScanContext sc;
    double stamp_s;
  };
  struct Tree;
  std::size_t eligible_end(std::size_t id) const;  ///< eligible ids are [0, eligible_end)

  ScanContextSearchConfig config_;
  std::vector<Entry> entries_;
  std::unique_ptr<Tree> tree_;  ///< over ids [0, tree_->size)
};

}  // namespace arbor::loop
