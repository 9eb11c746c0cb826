#include <gtest/gtest.h>

#include <cmath>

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
