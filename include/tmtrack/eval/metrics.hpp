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
