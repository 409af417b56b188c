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
  /// Stage 1's K (Scan Context: 10). 25 so that the uniqueness test below sees other places: on
  /// the vineyard serpentine route K = 10, 20, 25, 30 and 50 left 152, 120, 112, 106 and 95
  /// proposals under 0.3 for the same 5 of 5 revisit events; 0.9 ms per query at 5,000 keyframes.
  int tree_candidates = 25;
  double search_ratio = 0.1;  ///< stage 2's shift window, fraction of the sectors (Scan Context: 0.1)
  int rebuild_every = 50;     ///< keyframes between KD-tree rebuilds (Scan Context: 50)
  /// A unique match at most this distant is proposed (Scan Context: 0.1 - 0.2, for revisits in the
  /// same lane). A vineyard headland revisited the other way 2 m across measured 0.19 - 0.33 (80 m,
  /// serpentine route) and the best F1 lay at 0.32 (vineyard) and 0.34 (orchard): 0.3, with the
  /// uniqueness test, the drift gate and the registration to reject what slips through.
  double threshold = 0.3;
  /// The uniqueness test (ours, after Lowe's ratio test): the best match must be at most this
  /// fraction of the distance to the best candidate from another place, one at least
  /// uniqueness_gap keyframes away from it. Inside a vineyard row every row looks alike, and a
  /// query matches a dozen places equally well: none of them is a loop. >= 1 turns it off.
  double uniqueness_ratio = 0.85;
  int uniqueness_gap = 10;
  void validate() const;  ///< throws std::invalid_argument("scan_context_search.<field>: ...")
};

struct LoopCandidate {
  std::size_t query = 0;  ///< keyframe id of the query
  std::size_t match = 0;  ///< keyframe id of the best past keyframe
  double distance = 1.0;  ///< stage 2's column distance
  int shift = 0;
  double yaw_rad = 0.0;  ///< initial yaw of the query in the match's frame
  /// Distance of the best candidate at least uniqueness_gap keyframes from `match`; 1 (the
  /// largest distance) when stage 1 found none.
  double runner_up_distance = 1.0;
  /// distance < uniqueness_ratio * runner_up_distance: the match stands out.
  bool unique = true;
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
  /// and whether it is unique (the caller applies config().threshold, or sweeps it for a
  /// precision/recall curve, and is_loop); nullopt when none is eligible.
  std::optional<LoopCandidate> best_match(std::size_t id) const;

  /// Stage 1 for keyframe `id`: up to tree_candidates eligible ids, nearest ring key first (ties:
  /// lower id). The brute-force version is the reference the tests compare against.
  std::vector<std::size_t> ring_key_candidates(std::size_t id) const;
  std::vector<std::size_t> ring_key_candidates_brute_force(std::size_t id) const;

  /// The detector's decision: unique and at most config().threshold.
  bool is_loop(const LoopCandidate& c) const { return c.unique && c.distance <= config_.threshold; }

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
