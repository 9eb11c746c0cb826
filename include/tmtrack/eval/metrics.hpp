#pragma once
/// @file
/// Tracking accuracy metrics: pure functions, with the protocol written down once.
///
/// Box convention: see core/box.hpp (x, y, width, height; 0-based in memory; centre = x + width/2).
///
/// **OTB one-pass evaluation (OPE)**, as in the got-10k and pysot toolkits:
/// - A frame is *scored* when its ground-truth box is valid (finite, positive size). Frames without a valid
///   ground-truth box are skipped entirely.
/// - A scored frame with no reported box counts as IoU 0 and centre error +∞ (it fails every threshold).
/// - **Success curve**: for each IoU threshold t in 0, 0.05, …, 1 (21 values), the fraction of scored frames with
///   IoU **strictly greater** than t. **AUC** = the mean of the 21 values. (So a frame with IoU 0 never counts,
///   and AUC equals the mean IoU up to the 0.05 discretisation.)
/// - **Precision curve**: for each centre-error threshold t in 0, 1, …, 50 pixels (51 values), the fraction of
///   scored frames with error **≤ t**. **Precision@20** = the value at 20 px.
/// - **Normalised precision** (Müller et al. 2018, TrackingNet): the centre error measured in units of the
///   ground-truth box size, per axis: ‖((cx−gx)/gw, (cy−gy)/gh)‖; curve over thresholds 0, 0.01, …, 0.5
///   (51 values), score = mean of that curve (the area under it, normalised to [0, 1]).
/// Results and ground truth are compared frame by frame up to the shorter of the two sequences; missing result
/// frames at the end count as "no box".

#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include "tmtrack/core/box.hpp"

namespace tmtrack {

// iou(a, b): core/box.hpp.

/// Euclidean distance between the centres of two boxes, in pixels.
double centre_error(const Box& a, const Box& b);

/// Centre error in units of the ground-truth size (TrackingNet's normalised precision).
double normalised_centre_error(const Box& result, const Box& truth);

/// Number of points on each curve.
inline constexpr std::size_t kSuccessPoints = 21;    ///< IoU thresholds 0, 0.05, …, 1
inline constexpr std::size_t kPrecisionPoints = 51;  ///< centre-error thresholds 0, 1, …, 50 px
inline constexpr std::size_t kNormPrecisionPoints = 51;  ///< normalised thresholds 0, 0.01, …, 0.5

/// The IoU threshold of success-curve point `i` (i·0.05).
double success_threshold(std::size_t i);
/// The centre-error threshold of precision-curve point `i` (i pixels).
double precision_threshold(std::size_t i);

/// One-pass scores of a whole sequence.
struct OnePassScores {
  std::size_t frames_scored = 0;
  std::array<double, kSuccessPoints> success{};
  std::array<double, kPrecisionPoints> precision{};
  std::array<double, kNormPrecisionPoints> normalised_precision{};
  double auc = 0.0;                   ///< mean of `success`
  double precision20 = 0.0;           ///< `precision[20]`
  double normalised_precision_auc = 0.0;  ///< mean of `normalised_precision`
  double mean_iou = 0.0;
};

/// Accumulates one-pass scores frame by frame in constant memory (counts per threshold), for streams of any
/// length. `score_one_pass` is this over two whole sequences.
class OnePassAccumulator {
 public:
  /// Adds one frame. Frames without a valid `truth` are not scored (see the protocol above).
  void add(const std::optional<Box>& result, const std::optional<Box>& truth);
  /// The scores of the frames added so far.
  [[nodiscard]] OnePassScores scores() const;
  [[nodiscard]] std::size_t frames_scored() const { return frames_; }

 private:
  std::size_t frames_ = 0;
  std::array<std::size_t, kSuccessPoints> success_{};
  std::array<std::size_t, kPrecisionPoints> precision_{};
  std::array<std::size_t, kNormPrecisionPoints> normalised_{};
  double iou_sum_ = 0.0;
};

/// OTB one-pass scores of `results` against `truth`. With no scored frame, every figure is 0 and frames_scored 0.
OnePassScores score_one_pass(const std::vector<std::optional<Box>>& results,
                             const std::vector<std::optional<Box>>& truth);

}  // namespace tmtrack

/// @name Can the tracker's status be trusted? (claim measures)
/// A robot steers by the status, so beside the OPE accuracy the evaluator measures how often the status is wrong.
///
/// - A frame is **claimed** when the tracker's status is `tracking` or `reacquired` (an OpenCV tracker claims a
///   frame when its `update()` returned true: the adapter reports `tracking` with a box). `coasting` and `lost`
///   frames are **unclaimed**. The first frame (the initial box, given, not decided) is left out of every measure
///   below.
/// - A frame is **visible** when its ground-truth box is valid (finite, positive size). Frames whose ground truth is
///   NaN or absent are left out of the false-claim and missed rates.
/// - The IoU of a frame is that of its box (any status; no box = IoU 0) with the ground truth.
/// - **False-claim rate** = visible claimed frames with IoU < 0.1 (`kFalseClaimIou`) / visible claimed frames.
/// - **Missed rate** = visible unclaimed frames with IoU >= 0.5 (`kMissedIou`) / visible unclaimed frames: how often
///   the tracker says it is not on the target while its box is. The counts of both are reported beside the rates.
/// - **Long-term precision / recall / F** (VOT long-term protocol, Lukežič et al. 2018, "Now you see me: evaluating
///   performance in long-term visual tracking"): a claimed frame holds a *prediction* whose confidence is the
///   tracker's score (a NaN score on a claimed frame counts as 1: OpenCV's trackers have no score, so their
///   confidence is constant); an unclaimed frame holds none. For a threshold τ,
///   Pr(τ) = mean IoU over the predictions with score >= τ (a prediction on a frame whose ground truth is absent has
///   IoU 0), Re(τ) = sum of the IoU of those predictions over visible frames / number of visible frames (a visible
///   frame without such a prediction counts 0), F(τ) = 2·Pr·Re / (Pr + Re) (0 when both are 0). When no prediction
///   passes τ, Pr(τ) = 1 and Re(τ) = 0 (the VOT toolkit's convention). τ runs over the observed scores of the
///   predictions, and **F = max over τ**; Pr and Re are reported at that τ.
/// - **Overall** (over sequences): the rates and counts are pooled over every frame of every sequence (so a rate is
///   its two reported counts' ratio); Pr(τ) and Re(τ) are averaged over the sequences at each τ of the union of the
///   sequences' observed scores, then F(τ) and its maximum are taken (the VOT way), which is not the mean of the
///   per-sequence F. A sequence without a visible frame after the first is left out of the long-term average.
/// @{

namespace tmtrack {

/// IoU below which a claimed frame is a false claim.
inline constexpr double kFalseClaimIou = 0.1;
/// IoU at or above which an unclaimed frame is a missed one (its box was on the target).
inline constexpr double kMissedIou = 0.5;

/// One frame as the claim measures see it.
struct ClaimFrame {
  bool claimed = false;  ///< status `tracking` or `reacquired`
  /// The tracker's confidence; NaN when it has none (on a claimed frame it then counts as 1).
  double score = std::numeric_limits<double>::quiet_NaN();
  /// IoU of the frame's box with the ground truth (0 without a box); NaN when the ground truth is absent.
  double overlap = std::numeric_limits<double>::quiet_NaN();
  [[nodiscard]] bool visible() const { return std::isfinite(overlap); }
};

/// One point of a long-term precision–recall curve.
struct LongTermPoint {
  double threshold = std::numeric_limits<double>::infinity();  ///< τ: predictions with score >= τ count
  double precision = 1.0;                                       ///< Pr(τ)
  double recall = 0.0;                                          ///< Re(τ)
  double f = 0.0;                                               ///< F(τ)
};

/// The long-term measures of one sequence as functions of the threshold (Lukežič et al. 2018; see above).
class LongTermSequence {
 public:
  LongTermSequence() = default;
  /// From the frames of a sequence after the first.
  explicit LongTermSequence(const std::vector<ClaimFrame>& frames);
  /// Pr(τ), Re(τ) and F(τ) at `threshold`.
  [[nodiscard]] LongTermPoint at(double threshold) const;
  /// The distinct scores of the predictions, descending (the thresholds of this sequence).
  [[nodiscard]] const std::vector<double>& thresholds() const { return thresholds_; }
  [[nodiscard]] std::size_t visible() const { return visible_; }

 private:
  std::vector<double> scores_;      ///< every prediction's score, descending
  std::vector<double> iou_prefix_;  ///< iou_prefix_[k] = IoU sum of the first k predictions in that order
  std::vector<double> thresholds_;
  std::size_t visible_ = 0;
};

/// A precision–recall curve (one point per threshold, descending thresholds) and its F-maximising point.
struct LongTermScores {
  std::vector<LongTermPoint> curve;
  LongTermPoint best;  ///< the point of maximal F (the highest threshold among ties); {+inf, 1, 0, 0} when empty
};

/// The long-term curve of a set of sequences: Pr(τ) and Re(τ) averaged over the sequences with a visible frame at
/// each τ of the union of their thresholds, then F. With one sequence, that sequence's own curve.
LongTermScores long_term_scores(const std::vector<const LongTermSequence*>& sequences);

/// The claim measures of one sequence (or of several, pooled: `add`).
struct ClaimScores {
  std::size_t frames = 0;          ///< frames after the first
  std::size_t visible = 0;         ///< of those, with a valid ground-truth box
  std::size_t claimed = 0;         ///< visible and claimed
  std::size_t false_claims = 0;    ///< visible, claimed, IoU < kFalseClaimIou
  std::size_t unclaimed = 0;       ///< visible and unclaimed
  std::size_t missed = 0;          ///< visible, unclaimed, IoU >= kMissedIou
  std::size_t claimed_absent = 0;  ///< claimed on a frame whose ground truth is absent (in Pr, not in the rates)
  /// false_claims / claimed; NaN without a visible claimed frame.
  [[nodiscard]] double false_claim_rate() const;
  /// missed / unclaimed; NaN without a visible unclaimed frame.
  [[nodiscard]] double missed_rate() const;
  /// Adds the counts of `other` (pooling over sequences).
  void add(const ClaimScores& other);
};

/// Counts the claim measures of `frames` (the frames after the first).
ClaimScores score_claims(const std::vector<ClaimFrame>& frames);

}  // namespace tmtrack
/// @}

namespace tmtrack {

/// Detections scored against one ground-truth object per frame (the detector of `detect/detector.hpp`). A detection
/// is *on the target* when its IoU with the frame's truth box is at least the threshold given to `score_detections`;
/// every other detection in a frame with a valid truth box is *false*. Frames without a valid truth box are skipped.
struct DetectionScores {
  std::size_t frames_scored = 0;     ///< frames with a valid truth box
  std::size_t frames_found = 0;      ///< of those, frames with a detection on the target
  std::size_t on_target = 0;         ///< detections on the target
  std::size_t false_detections = 0;  ///< detections elsewhere
  /// frames_found / frames_scored (0 when nothing was scored).
  [[nodiscard]] double recall() const;
  /// on_target / (on_target + false_detections) (1 when there was no detection: nothing false was said).
  [[nodiscard]] double precision() const;
};

/// Scores `detections` (per frame, any number) against `truth` frame by frame, up to the shorter of the two.
/// `min_iou` in (0, 1]; typical 0.5.
DetectionScores score_detections(const std::vector<std::vector<Box>>& detections,
                                 const std::vector<std::optional<Box>>& truth, double min_iou = 0.5);

}  // namespace tmtrack
