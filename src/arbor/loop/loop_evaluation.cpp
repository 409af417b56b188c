#include "arbor/loop/loop_evaluation.hpp"

#include <algorithm>
#include <stdexcept>

#include "arbor/core/kdtree.hpp"

namespace arbor::loop {

namespace {

void finish(PrPoint& p, std::size_t revisits) {
  const std::size_t proposed = p.true_positives + p.false_positives;
  p.precision = proposed == 0 ? 1.0 : static_cast<double>(p.true_positives) / static_cast<double>(proposed);
  p.recall = revisits == 0 ? 0.0 : static_cast<double>(p.true_positives) / static_cast<double>(revisits);
  p.f1 = p.precision + p.recall > 0.0 ? 2.0 * p.precision * p.recall / (p.precision + p.recall) : 0.0;
}

// Within the radius and old enough: so a true loop is always at a revisiting keyframe.
bool is_true_loop(const std::vector<Eigen::Vector3d>& positions, const std::vector<double>& stamps_s,
                  const LoopCandidate& c, const LoopTruthConfig& truth) {
  return (positions.at(c.match) - positions.at(c.query)).norm() <= truth.radius_m &&
         stamps_s.at(c.match) <= stamps_s.at(c.query) - truth.min_age_s;
}

}  // namespace

std::vector<bool> ground_truth_revisits(const std::vector<Eigen::Vector3d>& positions,
                                        const std::vector<double>& stamps_s, const LoopTruthConfig& truth) {
  if (positions.size() != stamps_s.size())
    throw std::invalid_argument("ground_truth_revisits: one stamp per position expected");
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(positions.size());
  for (const auto& p : positions) pts.push_back(p.cast<float>());
  const KdTree3f tree(pts);
  std::vector<bool> revisit(positions.size(), false);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    for (const Neighbour& n : tree.radius_search(pts[i], static_cast<float>(truth.radius_m))) {
      if (stamps_s[n.index] <= stamps_s[i] - truth.min_age_s &&
          (positions[n.index] - positions[i]).norm() <= truth.radius_m) {
        revisit[i] = true;
        break;
      }
    }
  }
  return revisit;
}

LoopScore score_loops(const std::vector<Eigen::Vector3d>& positions, const std::vector<double>& stamps_s,
                      const std::vector<Proposal>& proposals, const LoopTruthConfig& truth,
                      double threshold) {
  if (proposals.size() != positions.size())
    throw std::invalid_argument("score_loops: one proposal per keyframe expected");
  const std::vector<bool> revisit = ground_truth_revisits(positions, stamps_s, truth);
  LoopScore s;
  s.keyframes = positions.size();
  for (std::size_t i = 0; i < revisit.size(); ++i) {
    s.revisits += revisit[i];
    if (revisit[i] && (i == 0 || !revisit[i - 1])) ++s.revisit_events;
  }
  // The curve: proposals sorted by distance, each step one more proposal counted.
  std::vector<std::pair<double, bool>> ranked;  // (distance, true loop)
  for (const Proposal& p : proposals)
    if (p.candidate)
      ranked.emplace_back(p.candidate->distance, is_true_loop(positions, stamps_s, *p.candidate, truth));
  std::sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  PrPoint running;
  for (std::size_t k = 0; k < ranked.size(); ++k) {
    (ranked[k].second ? running.true_positives : running.false_positives) += 1;
    if (k + 1 < ranked.size() && ranked[k + 1].first == ranked[k].first) continue;
    running.threshold = ranked[k].first;
    finish(running, s.revisits);
    s.curve.push_back(running);
    if (running.f1 > s.best_f1.f1) s.best_f1 = running;
  }
  // The operating threshold, before and after verification, and the events it detects.
  s.at_threshold.threshold = s.verified.threshold = threshold;
  std::size_t revisits_verified = 0;  // revisiting keyframes with a true accepted loop
  bool in_event = false, event_hit = false, event_hit_verified = false;
  auto close_event = [&] {
    if (in_event) {
      s.events_detected += event_hit;
      s.events_detected_verified += event_hit_verified;
    }
    in_event = event_hit = event_hit_verified = false;
  };
  for (std::size_t i = 0; i < proposals.size(); ++i) {
    if (!revisit[i]) close_event();
    if (revisit[i]) in_event = true;
    const auto& c = proposals[i].candidate;
    if (!c || c->distance > threshold) continue;
    const bool ok = is_true_loop(positions, stamps_s, *c, truth);
    (ok ? s.at_threshold.true_positives : s.at_threshold.false_positives) += 1;
    event_hit = event_hit || (ok && revisit[i]);
    if (!proposals[i].accepted) continue;
    const bool constraint_ok = proposals[i].transform_ok;
    (constraint_ok ? s.verified.true_positives : s.verified.false_positives) += 1;
    if (constraint_ok && revisit[i]) {
      ++revisits_verified;
      event_hit_verified = true;
    }
  }
  close_event();
  finish(s.at_threshold, s.revisits);
  finish(s.verified, s.revisits);
  s.verified.recall =
      s.revisits == 0 ? 0.0 : static_cast<double>(revisits_verified) / static_cast<double>(s.revisits);
  const PrPoint& v = s.verified;
  s.verified.f1 =
      v.precision + v.recall > 0.0 ? 2.0 * v.precision * v.recall / (v.precision + v.recall) : 0.0;
  return s;
}

}  // namespace arbor::loop
