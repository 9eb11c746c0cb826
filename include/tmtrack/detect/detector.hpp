#pragma once
/// @file
/// The moving-object detector of Mishra et al. 2013, Section II: "an object detector detects any new moving object
/// within the visual scope of the camera and stores a snapshot of this object … its template … its position in the
/// frame it was initially detected in and its size". The paper's camera rides a rover, so the detector first
/// compensates the camera's own motion, then differences consecutive frames:
///
///  1. global (camera) motion between the previous and the current frame, estimated on downscaled grey images by
///     phase correlation (translation), optionally refined by ECC (`cv::findTransformECC`, translation or
///     Euclidean);
///  2. the previous frame warped onto the current one; absolute difference of the (blurred) aligned frames,
///     thresholded, restricted to where both frames overlap;
///  3. morphology (opening removes speckle, closing joins the pieces of one object), connected components, a
///     minimum area and side, and nearby components merged;
///  4. each component covers the object's previous and current positions (their union); the box is trimmed on the
///     trailing side by the object's displacement since the previous frame, which leaves its current position;
///  5. persistence: a candidate is reported once it has been detected in `persistence_frames` consecutive frames.
///
/// Two extensions for a moving camera, not in the paper (both off by default): differencing against the frame
/// `difference_frames` back (the camera motion chained frame to frame), which lets a slowly moving object move far
/// enough to be seen; and rejecting candidates that do not move consistently (`min_motion_consistency`,
/// `min_net_motion_px`): a background edge left by imperfect compensation flickers in place, an object travels.
///
/// The same steps restricted to a region (`detect_in_region`) give `rtm` its new templates (Section III-B).

#include <deque>
#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/track/run.hpp"

namespace tmtrack {

/// How the camera's own motion between two frames is estimated.
enum class CameraMotion {
  none,               ///< a static camera: no compensation
  phase_correlation,  ///< translation by phase correlation (`cv::phaseCorrelate`, Hanning window). Its sub-pixel
                      ///< estimate is coarse (errors up to ~0.6 px at half-pixel shifts on a downscaled image)
  ecc_translation,    ///< translation, phase correlation refined by ECC (`cv::findTransformECC`, MOTION_TRANSLATION);
                      ///< the default
  ecc_euclidean,      ///< rotation + translation, phase correlation then ECC (MOTION_EUCLIDEAN)
};
template <>
std::span<const std::string_view> enum_names<CameraMotion>();

/// Parameters of `MovingObjectDetector`. Defaults suit 320×240 to 1280×960 video with objects of 15 px or more.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params detector` prints them).
struct DetectorParams {
  CameraMotion camera_motion = CameraMotion::ecc_translation;
  double motion_scale = 0.5;
  int ecc_iterations = 50;
  double ecc_epsilon = 1e-4;
  double blur_sigma = 0.5;
  int difference_threshold = 25;
  int border_margin = 3;
  int opening_radius = 1;
  int closing_radius = 3;
  int min_area = 80;
  int min_side = 6;
  int merge_gap = 4;
  int persistence_frames = 3;
  double association_factor = 1.0;
  int difference_frames = 1;
  double min_motion_consistency = 0.0;
  double min_net_motion_px = 0.0;

  void visit(FieldVisitor& v) {
    v.field("camera_motion", camera_motion,
            {"Camera-motion model. Typical: ecc_translation (a rover translating or panning slowly); ecc_euclidean "
             "when the camera also rolls; none for a static camera.",
             "", "a CameraMotion value"});
    v.field("motion_scale", motion_scale,
            {"Images are downscaled by this factor before motion estimation, in (0, 1]. Typical 0.25–1; default 0.5.",
             "", "in (0, 1]"});
    v.field("ecc_iterations", ecc_iterations, {"ECC iterations (ecc_* models only), ≥ 1. Default 50.", "", ">= 1"});
    v.field("ecc_epsilon", ecc_epsilon,
            {"ECC convergence threshold on the correlation increment, > 0. Default 1e-4.", "", "> 0"});
    v.field("blur_sigma", blur_sigma,
            {"Gaussian blur applied to both frames before differencing, pixels (σ), ≥ 0 (0 = none). Suppresses "
             "residual misalignment of fine texture; it also widens the moving regions by about 2σ. Default 0.5.",
             "px", ">= 0"});
    v.field(
        "difference_threshold", difference_threshold,
        {"A pixel is moving when the aligned frames differ by more than this, grey levels, in [1, 254]. Default 25.",
         "grey levels", "in [1, 254]"});
    v.field("border_margin", border_margin,
            {"Pixels this close to the border of the two frames' overlap are ignored, pixels, ≥ 0. Default 3.", "px",
             ">= 0"});
    v.field("opening_radius", opening_radius,
            {"Radius of the opening that removes isolated moving pixels, pixels, ≥ 0 (0 = none). Default 1 (3×3).",
             "px", ">= 0"});
    v.field("closing_radius", closing_radius,
            {"Radius of the closing that joins the parts of one object, pixels, ≥ 0 (0 = none). Default 3 (7×7).", "px",
             ">= 0"});
    v.field("min_area", min_area,
            {"Components with fewer moving pixels than this are dropped, pixels, ≥ 1. Default 80.", "px", ">= 1"});
    v.field("min_side", min_side,
            {"Components whose box is narrower or lower than this are dropped, pixels, ≥ 1. Default 6.", "px", ">= 1"});
    v.field("merge_gap", merge_gap,
            {"Boxes of components separated by at most this gap are merged into one object, pixels, ≥ 0. Default 4.",
             "px", ">= 0"});
    v.field("persistence_frames", persistence_frames,
            {"A candidate is reported once detected in this many consecutive frames, ≥ 1. Default 3.", "", ">= 1"});
    v.field("association_factor", association_factor,
            {"A component continues a candidate of the previous frame when their centres are closer than this factor "
             "times the larger side of the candidate's box, > 0. Default 1.",
             "", "> 0"});
    v.field("difference_frames", difference_frames,
            {"Not in the paper. The streaming detector differences the current frame against the frame this many "
             "frames back (the camera motion chained over the frames between), in [1, 10]. 1 = the paper's two "
             "consecutive frames. A slow object moves k times as far in k frames and stands out from the residue of "
             "the compensation; the moving region is the union of its positions k frames apart and is trimmed by k "
             "times its per-frame displacement. Default 1. `detect_in_region` always differences two frames.",
             "", "in [1, 10]"});
    v.field("min_motion_consistency", min_motion_consistency,
            {"Not in the paper. A candidate is reported only when its motion relative to the (compensated) background "
             "is consistent over the frames it has been seen in: |Σ d| / Σ |d| of its per-frame displacements d is at "
             "least this, in [0, 1]. 0 = off (default); typical 0.5. A background edge left by imperfect compensation "
             "flickers in place (displacements that cancel); an object travels.",
             "", "in [0, 1]"});
    v.field("min_net_motion_px", min_net_motion_px,
            {"Not in the paper. A candidate is reported only once its centre has travelled at least this far relative "
             "to the background since it was first seen, pixels, ≥ 0. 0 = off (default); typical 2–5.",
             "px", ">= 0"});
  }
  /// Throws `Error` naming the field (`detector.<field>`), its value and the rule.
  void validate() const;
};

/// A moving object found by the detector.
struct Detection {
  /// The object's position and size in frame `frame_index` (0-based box, see box.hpp).
  Box box;
  /// Snapshot of the object: the frame cut at `box` (clipped to the frame), same type as the frame. Its template.
  cv::Mat templ;
  /// Index of the frame the box refers to: the number of frames processed before it (0-based).
  int frame_index = -1;
  /// Identifier of the candidate, stable over the frames it is detected in. −1 from `detect_in_region`.
  int id = -1;
  /// Consecutive frames the candidate has been detected in, including this one.
  int frames_seen = 1;
  /// Moving pixels in the component(s), pixels.
  double area = 0.0;
};

/// The camera motion between two frames as a 2×3 affine map: a scene point at pixel p in the previous frame
/// appears at warp·(p, 1) in the current one. Identity for `CameraMotion::none`. Both images grey or BGR, 8-bit, of
/// the same size (throws `Error` otherwise). When ECC does not converge, the phase-correlation estimate is kept.
cv::Matx23d estimate_camera_motion(const cv::Mat& previous, const cv::Mat& current, const DetectorParams& params);

/// The moving-pixel mask (CV_8U, 255 = moving) of `current` inside `region` (clipped to the frame) after warping
/// `previous` by `warp` (steps 2–3 above: difference, threshold, overlap, opening, closing). The mask has the size
/// of the clipped region.
cv::Mat motion_mask(const cv::Mat& previous, const cv::Mat& current, const cv::Matx23d& warp, const cv::Rect& region,
                    const DetectorParams& params);

/// One-shot detection inside `region` of `current` (Mishra et al. 2013, Section III-B: "new templates are captured
/// by applying our object detection algorithm only around the search window"): camera motion over the whole frames,
/// then steps 2–4 inside the region. `displacement` is the object's displacement in the image since `previous`
/// (pixels/frame, e.g. a Kalman velocity: camera motion included); the boxes are trimmed by the part of it relative
/// to the estimated camera motion, which is what the camera-compensated difference shows. No persistence. Detections are sorted by decreasing area; `frame_index` is set to `frame_index`.
std::vector<Detection> detect_in_region(const cv::Mat& previous, const cv::Mat& current, const cv::Rect& region,
                                        const DetectorParams& params, const Point& displacement = {0.0, 0.0},
                                        int frame_index = -1);

/// The streaming detector: feed every frame to `process`.
class MovingObjectDetector {
 public:
  /// Validates `params` (throws `Error`).
  explicit MovingObjectDetector(const DetectorParams& params = {});

  /// Processes the next frame (8-bit grey or BGR, the same size as the previous ones; throws `Error` otherwise)
  /// and returns the candidates detected in it that have persisted for at least `persistence_frames` frames, in
  /// order of id. The first frame returns nothing.
  std::vector<Detection> process(const cv::Mat& frame);
  /// Forgets the previous frame and all candidates.
  void reset();

  /// Frames processed since construction or `reset`.
  [[nodiscard]] int frames_processed() const { return frames_; }
  /// The camera motion estimated for the last frame (identity before the second frame).
  [[nodiscard]] const cv::Matx23d& last_camera_motion() const { return last_warp_; }
  /// The moving-pixel mask of the last frame (empty before the second frame).
  [[nodiscard]] const cv::Mat& last_mask() const { return last_mask_; }
  [[nodiscard]] const DetectorParams& params() const { return params_; }

 private:
  struct Candidate {
    int id = 0;
    Box union_box;  ///< untrimmed component box (previous ∪ current position)
    Point displacement{0.0, 0.0};  ///< per frame, relative to the background
    Point net{0.0, 0.0};           ///< sum of the displacements since first seen
    double path = 0.0;             ///< sum of their lengths
    int frames_seen = 1;
  };

  DetectorParams params_;
  cv::Mat previous_;
  std::deque<cv::Mat> history_;        ///< up to difference_frames earlier frames, oldest first
  std::deque<cv::Matx23d> history_warps_;  ///< warp from history_[i] to the frame after it
  cv::Matx23d last_warp_ = cv::Matx23d(1, 0, 0, 0, 1, 0);
  cv::Mat last_mask_;
  std::vector<Candidate> candidates_;
  int frames_ = 0;
  int next_id_ = 0;
};

/// An initialiser for `run_tracker` (track/run.hpp): feeds each readable frame to a `MovingObjectDetector` and
/// starts the track, on that frame, at the largest object detected in it (Mishra et al. 2013, Section II: the
/// detector captures the template the tracker then follows). Frames before the first detection get no box.
Initialiser detector_initialiser(const DetectorParams& params = {});

}  // namespace tmtrack
