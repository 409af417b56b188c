// Precision / recall of loop proposals against ground-truth revisits.
#include <gtest/gtest.h>

#include <stdexcept>

#include "arbor/loop/loop_evaluation.hpp"

namespace al = arbor::loop;

TEST(LoopEvaluation, CountsRevisitsEventsAndThePrCurve) {
  // 0-59: out along x; 60-119: back along the same line (a revisit event of 60 keyframes, minus
  // those within 30 s of the turn); 1 keyframe per second.
  std::vector<Eigen::Vector3d> pos;
  std::vector<double> t;
  for (int i = 0; i < 60; ++i) pos.emplace_back(i, 0, 0), t.push_back(i);
  for (int i = 0; i < 60; ++i) pos.emplace_back(59 - i, 1.0, 0), t.push_back(60 + i);
  const al::LoopTruthConfig truth;  // 3 m, 30 s
  const auto revisit = al::ground_truth_revisits(pos, t, truth);
  EXPECT_FALSE(revisit[70]);  // x = 49: the keyframes near it are < 30 s old
  EXPECT_TRUE(revisit[90]);   // x = 29, t = 90: x = 29 at t = 29
  std::vector<al::Proposal> props(pos.size());
  // Keyframes 80-119 propose: true matches with distance 0.1, except 100-104 wrong (distance 0.15)
  // and 110 a true match at distance 0.3 (above the threshold).
  for (std::size_t i = 80; i < 120; ++i) {
    const std::size_t right = 119 - i;
    const bool wrong = i >= 100 && i < 105;
    props[i].candidate =
        al::LoopCandidate{i, wrong ? right + 20 : right, wrong ? 0.15 : (i == 110 ? 0.3 : 0.1), 0, 0.0};
    props[i].accepted = !wrong || i == 100;  // 100: a wrong place accepted with a wrong transform
    props[i].transform_ok = !wrong;
  }
  // 65 (x = 54, no revisit: the keyframes near it are too recent) proposes keyframe 10, 44 m away,
  // and registration finds the right transform: a false proposal, but a true constraint.
  ASSERT_FALSE(revisit[65]);
  props[65].candidate = al::LoopCandidate{65, 10, 0.12, 0, 0.0};
  props[65].accepted = props[65].transform_ok = true;
  const al::LoopScore s = al::score_loops(pos, t, props, truth, 0.2);
  EXPECT_EQ(s.revisit_events, 1u);
  EXPECT_EQ(s.at_threshold.true_positives, 34u);
  EXPECT_EQ(s.at_threshold.false_positives, 6u);
  EXPECT_EQ(s.verified.true_positives, 35u);  // 34 and 65's
  EXPECT_EQ(s.verified.false_positives, 1u);  // 100
  EXPECT_DOUBLE_EQ(s.verified.precision, 35.0 / 36.0);
  EXPECT_NEAR(s.verified.recall, 34.0 / static_cast<double>(s.revisits), 1e-12);  // 65 is no revisit
  EXPECT_EQ(s.events_detected, 1u);
  EXPECT_EQ(s.events_detected_verified, 1u);
  ASSERT_EQ(s.curve.size(), 4u);  // distances 0.1, 0.12, 0.15, 0.3
  EXPECT_DOUBLE_EQ(s.curve[0].precision, 1.0);
  EXPECT_EQ(s.curve[3].true_positives, 35u);
  EXPECT_NEAR(s.curve[0].recall, 34.0 / static_cast<double>(s.revisits), 1e-12);
  EXPECT_GE(s.best_f1.f1, s.curve[1].f1);
  props.pop_back();
  EXPECT_THROW(al::score_loops(pos, t, props, truth, 0.2), std::invalid_argument);
}
