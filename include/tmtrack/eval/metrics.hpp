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

/// Intersection over union of two boxes (0 when either is invalid or they do not overlap).
double iou(const Box& a, const Box& b);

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

/// Per-frame overlap and error of a result sequence against ground truth (scored frames only).
struct FrameScores {
  std::vector<double> iou;           ///< IoU per scored frame (0 when no box was reported)
  std::vector<double> centre_error;  ///< pixels per scored frame (+∞ when no box was reported)
  std::vector<double> normalised_error;
};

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

/// Scores frame by frame (see the protocol above).
FrameScores score_frames(const std::vector<std::optional<Box>>& results, const std::vector<std::optional<Box>>& truth);

/// OTB one-pass scores of `results` against `truth`. With no scored frame, every figure is 0 and frames_scored 0.
OnePassScores score_one_pass(const std::vector<std::optional<Box>>& results,
                             const std::vector<std::optional<Box>>& truth);

/// The same curves from already-computed per-frame scores (e.g. pooled over several sequences).
OnePassScores summarise(const FrameScores& frames);

}  // namespace tmtrack
