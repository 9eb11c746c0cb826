#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "tmtrack/eval/metrics.hpp"

namespace tmtrack {
namespace {

TEST(Metrics, IouHandComputed) {
  // Two 10×10 boxes overlapping in a 5×10 strip: 50 / (100 + 100 − 50) = 1/3.
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {5, 0, 10, 10}), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
  EXPECT_DOUBLE_EQ(iou({0, 0, 10, 10}, {10, 0, 10, 10}), 0.0);  // touching edges: no overlap
  EXPECT_DOUBLE_EQ(iou({0, 0, 4, 4}, {1, 1, 2, 2}), 4.0 / 16.0);  // contained
  EXPECT_DOUBLE_EQ(iou({0, 0, 0, 4}, {0, 0, 4, 4}), 0.0);        // invalid box
}

TEST(Metrics, CentreErrorHandComputed) {
  // Centres (5, 5) and (8, 9): distance 5.
  EXPECT_DOUBLE_EQ(centre_error({0, 0, 10, 10}, {3, 4, 10, 10}), 5.0);
  // Normalised by the truth size 10×20: (3/10, 4/20) → hypot(0.3, 0.2).
  EXPECT_DOUBLE_EQ(normalised_centre_error({3, 4, 10, 10}, {0, 0, 10, 20}),
                   std::hypot(0.3, ((4 + 5.0) - 10.0) / 20.0));
}

TEST(Metrics, ThresholdsFollowTheOtbProtocol) {
  EXPECT_DOUBLE_EQ(success_threshold(0), 0.0);
  EXPECT_DOUBLE_EQ(success_threshold(20), 1.0);
  EXPECT_DOUBLE_EQ(precision_threshold(20), 20.0);
  EXPECT_EQ(kSuccessPoints, 21u);
  EXPECT_EQ(kPrecisionPoints, 51u);
}

TEST(Metrics, OnePassSmallCaseByHand) {
  // Four frames: a perfect box, IoU 1/3, a miss (no box), and a frame without ground truth (not scored).
  const std::vector<std::optional<Box>> truth = {Box{0, 0, 10, 10}, Box{0, 0, 10, 10}, Box{0, 0, 10, 10},
                                                 std::nullopt};
  const std::vector<std::optional<Box>> result = {Box{0, 0, 10, 10}, Box{5, 0, 10, 10}, std::nullopt,
                                                  Box{0, 0, 10, 10}};
  const OnePassScores s = score_one_pass(result, truth);
  ASSERT_EQ(s.frames_scored, 3u);
  // Success: t = 0: IoU > 0 for frames 1, 2 → 2/3. t = 0.05..0.30: same 2/3. t = 0.35..0.95: only frame 1 → 1/3.
  // t = 1: none (IoU must be strictly greater) → 0.
  EXPECT_DOUBLE_EQ(s.success[0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.success[6], 2.0 / 3.0);   // t = 0.30 < 1/3
  EXPECT_DOUBLE_EQ(s.success[7], 1.0 / 3.0);   // t = 0.35 > 1/3
  EXPECT_DOUBLE_EQ(s.success[20], 0.0);
  // AUC = (7 · 2/3 + 13 · 1/3 + 0) / 21.
  EXPECT_NEAR(s.auc, (7.0 * 2.0 / 3.0 + 13.0 / 3.0) / 21.0, 1e-12);
  // Precision: errors 0, 5, ∞. At t = 0: 1/3; t = 5..50: 2/3.
  EXPECT_DOUBLE_EQ(s.precision[0], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.precision[4], 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.precision[5], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.precision20, 2.0 / 3.0);
  EXPECT_NEAR(s.mean_iou, (1.0 + 1.0 / 3.0 + 0.0) / 3.0, 1e-12);
}

TEST(Metrics, MissingResultFramesCountAsNoBox) {
  const std::vector<std::optional<Box>> truth = {Box{0, 0, 10, 10}, Box{0, 0, 10, 10}};
  const std::vector<std::optional<Box>> result = {Box{0, 0, 10, 10}};
  const OnePassScores s = score_one_pass(result, truth);
  EXPECT_EQ(s.frames_scored, 2u);
  EXPECT_DOUBLE_EQ(s.precision20, 0.5);
}

TEST(Metrics, NoScoredFramesGiveZeros) {
  const OnePassScores s = score_one_pass({Box{0, 0, 1, 1}}, {std::nullopt});
  EXPECT_EQ(s.frames_scored, 0u);
  EXPECT_DOUBLE_EQ(s.auc, 0.0);
}

TEST(DetectionScores, CountsDetectionsOnAndOffTheTarget) {
  const std::vector<std::vector<Box>> detections = {
      {{10, 10, 20, 20}},                    // on the target
      {{11, 10, 20, 20}, {100, 100, 20, 20}},  // on it, and one elsewhere
      {},                                    // missed
      {{50, 50, 10, 10}},                    // no truth: not scored
  };
  const std::vector<std::optional<Box>> truth = {Box{10, 10, 20, 20}, Box{10, 10, 20, 20}, Box{10, 10, 20, 20},
                                                 std::nullopt};
  const DetectionScores s = score_detections(detections, truth, 0.5);
  EXPECT_EQ(s.frames_scored, 3u);
  EXPECT_EQ(s.frames_found, 2u);
  EXPECT_EQ(s.on_target, 2u);
  EXPECT_EQ(s.false_detections, 1u);
  EXPECT_NEAR(s.recall(), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(s.precision(), 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(DetectionScores{}.precision(), 1.0);
  EXPECT_DOUBLE_EQ(DetectionScores{}.recall(), 0.0);
}

}  // namespace
}  // namespace tmtrack

namespace tmtrack {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Seven frames after the first, one of each case: claimed on/off the target (one with a NaN score), unclaimed
// without a box and with a box on the target, claimed and unclaimed where the ground truth is absent.
std::vector<ClaimFrame> seven_frames() {
  return {{true, 0.9, 0.8}, {true, 0.5, 0.05}, {true, kNaN, 0.6}, {false, 0.2, 0.0},
          {false, 0.3, 0.7}, {true, 0.5, kNaN}, {false, kNaN, kNaN}};
}

TEST(ClaimScores, CountsAndRatesByHand) {
  const ClaimScores s = score_claims(seven_frames());
  EXPECT_EQ(s.frames, 7u);
  EXPECT_EQ(s.visible, 5u);
  EXPECT_EQ(s.claimed, 3u);
  EXPECT_EQ(s.false_claims, 1u);   // IoU 0.05 < 0.1
  EXPECT_EQ(s.unclaimed, 2u);
  EXPECT_EQ(s.missed, 1u);         // the unclaimed box at IoU 0.7
  EXPECT_EQ(s.claimed_absent, 1u);  // not in either rate
  EXPECT_DOUBLE_EQ(s.false_claim_rate(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.missed_rate(), 0.5);
}

TEST(ClaimScores, ThresholdsAreStrictBelowAndInclusiveAbove) {
  // IoU exactly 0.1 on a claimed frame is not false; exactly 0.5 on an unclaimed one is missed.
  const ClaimScores s = score_claims({{true, 1.0, kFalseClaimIou}, {false, 1.0, kMissedIou}});
  EXPECT_EQ(s.false_claims, 0u);
  EXPECT_EQ(s.missed, 1u);
}

TEST(ClaimScores, RatesWithoutFramesAreNaNAndPoolingAddsCounts) {
  const ClaimScores none = score_claims({{false, kNaN, kNaN}});
  EXPECT_TRUE(std::isnan(none.false_claim_rate()));
  EXPECT_TRUE(std::isnan(none.missed_rate()));
  ClaimScores pooled = score_claims(seven_frames());
  pooled.add(score_claims({{true, 1.0, 0.0}, {true, 1.0, 0.9}}));
  EXPECT_EQ(pooled.claimed, 5u);
  EXPECT_EQ(pooled.false_claims, 2u);
  EXPECT_DOUBLE_EQ(pooled.false_claim_rate(), 2.0 / 5.0);  // pooled: the ratio of the pooled counts
}

TEST(LongTerm, OneSequenceByHand) {
  // Predictions (score, IoU): (1 [NaN], 0.6), (0.9, 0.8), (0.5, 0.05), (0.5, 0 [truth absent]); 5 visible frames.
  const LongTermSequence seq(seven_frames());
  EXPECT_EQ(seq.visible(), 5u);
  EXPECT_EQ(seq.thresholds(), (std::vector<double>{1.0, 0.9, 0.5}));
  const LongTermScores s = long_term_scores({&seq});
  ASSERT_EQ(s.curve.size(), 3u);
  EXPECT_DOUBLE_EQ(s.curve[0].precision, 0.6);
  EXPECT_DOUBLE_EQ(s.curve[0].recall, 0.6 / 5.0);
  EXPECT_NEAR(s.curve[0].f, 0.2, 1e-12);
  EXPECT_NEAR(s.curve[1].precision, 0.7, 1e-12);
  EXPECT_NEAR(s.curve[1].recall, 1.4 / 5.0, 1e-12);
  EXPECT_NEAR(s.curve[1].f, 0.4, 1e-12);
  EXPECT_NEAR(s.curve[2].precision, 1.45 / 4.0, 1e-12);  // the absent-truth prediction counts IoU 0
  EXPECT_NEAR(s.curve[2].recall, 1.45 / 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(s.best.threshold, 0.9);
  EXPECT_NEAR(s.best.f, 0.4, 1e-12);
  // Above every score nothing passes: Pr 1, Re 0 (the VOT toolkit's convention).
  const LongTermPoint above = seq.at(2.0);
  EXPECT_DOUBLE_EQ(above.precision, 1.0);
  EXPECT_DOUBLE_EQ(above.recall, 0.0);
  EXPECT_DOUBLE_EQ(above.f, 0.0);
}

TEST(LongTerm, OverallAveragesPrecisionAndRecallPerThresholdThenTakesF) {
  const LongTermSequence a(seven_frames());
  const LongTermSequence b({{true, 0.7, 1.0}, {false, kNaN, 0.0}});  // one prediction, 2 visible frames
  const LongTermSequence empty({{false, kNaN, kNaN}});               // no visible frame: left out
  const LongTermScores s = long_term_scores({&a, &b, &empty});
  ASSERT_EQ(s.curve.size(), 4u);  // the union of thresholds: 1, 0.9, 0.7, 0.5
  // τ = 1: a (0.6, 0.12), b nothing passes (1, 0).
  EXPECT_NEAR(s.curve[0].precision, 0.8, 1e-12);
  EXPECT_NEAR(s.curve[0].recall, 0.06, 1e-12);
  // τ = 0.7: a (0.7, 0.28), b (1, 0.5) → Pr 0.85, Re 0.39.
  EXPECT_DOUBLE_EQ(s.curve[2].threshold, 0.7);
  EXPECT_NEAR(s.curve[2].precision, 0.85, 1e-12);
  EXPECT_NEAR(s.curve[2].recall, 0.39, 1e-12);
  EXPECT_DOUBLE_EQ(s.best.threshold, 0.7);
  EXPECT_NEAR(s.best.f, 2 * 0.85 * 0.39 / 1.24, 1e-12);
  // Not the mean of the per-sequence F (0.4 and 2/3: 0.5333).
  EXPECT_GT(std::abs(s.best.f - (0.4 + 2.0 / 3.0) / 2.0), 1e-3);
}

TEST(LongTerm, NoPredictionGivesTheEmptyCurve) {
  const LongTermSequence never({{false, 0.1, 0.9}, {false, 0.1, 0.8}});
  const LongTermScores s = long_term_scores({&never});
  EXPECT_TRUE(s.curve.empty());
  EXPECT_DOUBLE_EQ(s.best.f, 0.0);
  EXPECT_DOUBLE_EQ(s.best.recall, 0.0);
}

}  // namespace
}  // namespace tmtrack
