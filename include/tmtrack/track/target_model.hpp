#pragma once
/// @file
/// A memory of what the target looked like when the track started, which judges whether a box is on it.
///
/// A tracker that updates its template follows its own mistakes: once it has drifted onto the background, the
/// background is what its template shows, and its own match cost says "a good match". The claim that the target is
/// in the box (the status `tracking`) therefore needs evidence that does not move with the tracker. The target
/// model keeps two such memories of the first frame:
///  - **appearance**: the whole box (at its aspect ratio) resampled to at most 32×32 pixels, in grey; a box is
///    compared with it by ZNCC (zero-mean normalised cross-correlation, in [−1, 1]);
///  - **colour** (Mishra et al. 2013's three-channel evidence, used as a discriminative model the way DAT and
///    Staple do): histograms of the box's and of its surroundings' colours (16 levels per channel) give each colour
///    the likelihood that a pixel of it belongs to the target, P(O | c) = p_O(c) / (p_O(c) + p_S(c)). A box on the
///    target holds target colours and is surrounded by others: the colour term is the mean P(O | c) inside the box
///    minus the mean over its surroundings (the box grown by half its larger side each way), in [−1, 1].
///
/// The confidence is P(the box overlaps the target by IoU ≥ 0.1 | both terms), a logistic function of the two
/// whose coefficients were fitted once on the development half of the real sequences (the first 10 of
/// `../shared/datasets` in sorted order) from `dtm`'s own boxes, and judged on the other 9:
/// `scripts/target_model_fit.py` (docs/dtm.md "A status a robot can trust"). A term switched off (or the colour
/// term on a grey frame) uses the coefficients fitted without it.

#include <array>
#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tmtrack/core/box.hpp"

namespace tmtrack {

/// Which terms the target model uses.
struct TargetModelParams {
  bool appearance = true;  ///< ZNCC of the box with the first frame's box
  bool colour = true;      ///< the colour contrast of the box against its surroundings (colour frames only)
};

/// What the target model says of one box.
struct TargetEvidence {
  double appearance = 0.0;  ///< ZNCC with the first frame's box, in [−1, 1] (0 when not used)
  double colour = 0.0;      ///< mean P(O|c) inside the box minus around it, in [−1, 1] (0 when not used)
  double confidence = 0.0;  ///< P(on target | the terms used), in [0, 1]
};

/// The logistic model of the confidence: confidence = 1 / (1 + exp(−(a·appearance + c·colour + b))).
struct TargetModelCoefficients {
  double appearance = 0.0;
  double colour = 0.0;
  double bias = 0.0;
};

/// The coefficients fitted for a set of terms (see the file comment); both terms off: confidence 1.
TargetModelCoefficients target_model_coefficients(bool appearance, bool colour);

/// A place where the target model finds the target (`TargetModel::detect`).
struct TargetDetection {
  Box box;
  TargetEvidence evidence;
};

class TargetModel {
 public:
  /// Side of the appearance patch along each axis: the box's own, within [8, 32] pixels.
  static constexpr int kMinPatch = 8;
  static constexpr int kMaxPatch = 32;
  /// Colour levels per channel.
  static constexpr int kLevels = 16;

  explicit TargetModel(TargetModelParams params = {}) : params_(params) {}

  /// Learns the target from `box` in `frame` (8-bit grey or BGR). Throws `Error` for an empty box.
  void init(const cv::Mat& frame, const Box& box);
  /// Judges `box` in `frame` (the same size as the frame `init` saw). `angle`: the target's in-plane rotation
  /// since the first frame in degrees, as `dtm` measures it (the frame is sampled turned back by it, bilinearly,
  /// after an area reduction to the patch's scale; 0 samples the box as `init` did).
  [[nodiscard]] TargetEvidence judge(const cv::Mat& frame, const Box& box, double angle = 0.0) const;
  [[nodiscard]] bool initialised() const { return !first_.empty(); }

  /// Re-detection: searches the whole frame for boxes of each of `sizes` (width, height in pixels) with the first
  /// frame's appearance — the frame resampled so that a box of that size has the appearance patch's size, and the
  /// patch's ZNCC computed at every position (`cv::matchTemplate`, TM_CCOEFF_NORMED) — and judges the best
  /// `per_size` distinct peaks of each size (more than half a box apart) as `judge` does. Returns them with the
  /// most confident first. The frame is resampled by area averaging, so the cost is in proportion to the frame's
  /// area over the box's times the patch's area (about a millisecond at 1280×720 for a 100×100 box).
  [[nodiscard]] std::vector<TargetDetection> detect(const cv::Mat& frame, std::span<const cv::Size2d> sizes,
                                                    int per_size = 3) const;

 private:
  TargetModelParams params_;
  cv::Mat first_;                 // the first box's appearance patch, CV_32F, zero mean and unit norm
  bool colour_ = false;           // the first frame had colour (and the term is on)
  std::vector<float> likelihood_; // P(O | c) per quantised colour, kLevels³ entries
};

}  // namespace tmtrack
