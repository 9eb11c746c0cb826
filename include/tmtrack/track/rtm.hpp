#pragma once
/// @file
/// `rtm`: robust template matching, Mishra et al. 2013 ("Robust Template Matching Based Obstacle Tracking for
/// Autonomous Rovers"). Per frame:
///
///  1. a constant-velocity Kalman filter predicts the object's centre (Section II; `predict/kalman.hpp`);
///  2. the template is matched by zero-mean NCC (Eq. 1–3) in a window `window_scale` (paper: 2) times the object's
///     size centred on the prediction (Section III) — on BGR frames with `colour` on, by three-channel colour
///     correlation (III-C); with `resize` on, row-wise resized (III-A: the template rescaled to the size an object on
///     the ground has at each candidate row, from the camera geometry; see docs/ground-plane.md);
///  2b. beyond the paper (`scale_estimation`, on by default): the scale from the image, a 1-D scale search around
///     the match (1 ± `scale_step`, against the captured template and the track's first one); the box takes the
///     size and the template is resampled, not re-cut; with `resize` the geometry gives the size and the image
///     corrects it only with `scale_with_geometry`;
///  3. template correction (III-B, Eq. 8): when the score drops by more than Ω since the previous frame or falls
///     below μ (or, beyond the paper, has sunk by more than Ω since the template was captured:
///     `correction_on_decay`), a new template is captured by the moving-object detector run on the search window
///     only (`detect/detector.hpp`); when the detector finds nothing suitable there, the template is re-cut at the
///     matched box instead — only when the match itself is still trusted (score ≥ μ, i.e. the drop Ω fired), since
///     a template cut at a poor match would lock the track onto the background;
///  4. the Kalman update fuses prediction and measurement; the result carries the filtered box, the velocity
///     (pixels/frame), the raw peak (`cost`) and the score.
///
/// Score: the peak mapped to [0, 1] on the scale of one NCC — grey: max(peak, 0); colour: the cube root of the
/// product of the three clamped channel correlations (their geometric mean). Ω, μ and `coast_below` are in score
/// units, so they mean the same in grey and colour.
///
/// Status: score ≥ `coast_below` (or a detector measurement) → `tracking`; otherwise the measurement is rejected
/// and the box is the prediction (`coasting`); after more than `lost_after_frames` consecutive rejections → `lost`
/// (no box). While lost the template is searched over the whole frame (`reacquire_whole_frame`) and a score ≥
/// `reacquire_above` gives `reacquired`. Two extensions beyond the paper, both documented in docs/rtm.md: the wider
/// second search when the score is below `recovery_below` (`recovery_window_scale`) and the whole-frame search
/// while lost. A detection replaces the template only when it overlaps the expected box (`correction_min_overlap`).
///
/// The matching computes `correlation_map`'s NCC (equal to it up to float rounding) with the template prepared once
/// — its mean, norm, flat channels and spectra — and the colour peak found by an exact bound over the channels;
/// speed against `cv::matchTemplate`: docs/rtm.md, "Speed".
///
/// Where this differs from the paper, and why: docs/rtm.md.

#include <memory>

#include "tmtrack/camera/ground_plane.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/detect/detector.hpp"
#include "tmtrack/predict/kalman.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {

/// Which defaults `rtm` starts from.
enum class RtmPreset {
  tmtrack,  ///< tmtrack's defaults: the extensions on
  paper,    ///< Mishra et al. 2013 as printed: see RtmParams::effective
};
template <>
std::span<const std::string_view> enum_names<RtmPreset>();

/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params rtm` prints them).
struct RtmParams {
  RtmPreset preset = RtmPreset::tmtrack;
  bool colour = true;
  double window_scale = 2.0;
  int max_template = 48;

  bool resize = false;
  int resize_every_rows = 10;
  double camera_height_m = 0.5;
  double camera_tilt_rad = 0.2;
  double focal_px = 500.0;
  double cx = 320.0;
  double cy = 240.0;

  bool scale_estimation = true;
  double scale_step = 0.04;
  double scale_anchor_weight = 0.5;
  double scale_min_gain = 0.02;
  double scale_margin_spread = 1.0;
  bool scale_with_geometry = false;

  bool correction = true;
  double omega = 0.3;
  double mu = 0.4;
  double correction_min_overlap = 0.7;
  bool correction_on_decay = false;
  double correction_context = 2.0;

  double coast_below = 0.4;
  int lost_after_frames = 10;
  double recovery_window_scale = 4.0;
  double recovery_below = 0.7;
  bool reacquire_whole_frame = true;
  bool reacquire_coarse = true;
  double reacquire_above = 0.7;
  bool claim_evidence = true;
  bool lost_without_evidence = false;

  /// The Kalman filter (fields prefixed `kalman_`).
  KalmanParams kalman;
  /// The detector used for template correction (fields prefixed `detector_`; persistence is not used there).
  DetectorParams detector;

  /// The camera geometry as a `GroundCamera`.
  [[nodiscard]] GroundCamera camera() const { return {camera_height_m, camera_tilt_rad, focal_px, cx, cy}; }

  /// Lists the fields; nested `kalman` and `detector` fields are named `kalman_<field>` and `detector_<field>`.
  void visit(FieldVisitor& v) {
    v.field("preset", preset,
            {"tmtrack (the defaults below) or paper: the paper's configuration (Mishra et al. 2013) — ground-plane "
             "resizing on (III-A; the camera geometry below must describe the video), colour correlation, template "
             "correction by Eq. (8), a 2× window, and every extension beyond the paper off: scale_estimation, "
             "scale_with_geometry, max_template, recovery_window_scale, reacquire_whole_frame, correction_on_decay, "
             "claim_evidence. `paper` overrides those fields. Default tmtrack.",
             "", ""});
    v.field("colour", colour,
            {"Three-channel colour correlation on BGR frames (Mishra et al. 2013, III-C). Grey frames always use grey "
             "NCC: one-channel frames, and BGR frames whose three channels are equal (grey frames read from a folder). "
             "Default on.",
             "", ""});
    v.field("window_scale", window_scale,
            {"Side of the search window as a multiple of the object's size, in [1, 10]. Paper: 2 (Section III).", "",
             "in [1, 10]"});
    v.field("max_template", max_template,
            {"Not in the paper. The working resolution: a template whose larger side exceeds this many pixels is "
             "matched at a resolution where it has this side — the template and every search region resampled (area "
             "averaging) by max_template / side, the box kept at full resolution — so the cost of a frame is bounded "
             "whatever the target's size. Chosen again at every captured template (init, correction). 0 (off) or >= "
             "8. Default 48 (as dtm's `max_template`; measured on and off in docs/rtm.md, \"Working resolution\").",
             "px", "0 (off) or >= 8"});
    v.field("resize", resize,
            {"Row-wise template resizing (III-A). Needs the camera geometry below to describe the video: a camera at a "
             "known height and tilt over a flat ground on which the object stands. Default off, because on video that "
             "breaks that assumption (most benchmark sequences) a wrong geometry rescales the template wrongly.",
             "", ""});
    v.field("resize_every_rows", resize_every_rows,
            {"Rescale the template once every this many candidate rows, ≥ 1. Paper: 10.", "", ">= 1"});
    v.field("camera_height_m", camera_height_m,
            {"Camera height above the ground, metres, > 0. Typical for a small rover: 0.3–1.5.", "m", "> 0"});
    v.field("camera_tilt_rad", camera_tilt_rad,
            {"Downward pitch of the optical axis, radians, in [0, π/2). Only the horizon row v_h = cy − "
             "focal_px·tan(tilt) matters for resizing: to use a calibrated horizon row, set tilt 0 and cy = that row.",
             "rad", "in [0, pi/2)"});
    v.field("focal_px", focal_px,
            {"Focal length, pixels, > 0. Typical: 500–1500 for 640×480 to 1280×960.", "px", "> 0"});
    v.field("cx", cx,
            {"Principal point column, pixels (the image centre: 320 for 640-pixel-wide video).", "px", "finite"});
    v.field("cy", cy, {"Principal point row, pixels (the image centre: 240 for 480-row video).", "px", "finite"});
    v.field("scale_estimation", scale_estimation,
            {"Not in the paper. Estimate the object's scale from the image every frame (a 1-D scale search as in DSST, "
             "Danelljan et al. 2014): after the position match, the template resampled to (1 − scale_step), 1 and (1 + "
             "scale_step) times the matched size is matched around the match; the scale moves by whole steps to a "
             "neighbour that beats the current scale by the measured margin (scale_margin_spread), away from the "
             "first frame's size only when the first template confirms it; the box takes that size and the position "
             "the new scale's best placement. The template is resampled from the pixels it was captured "
             "with, never re-cut (only correction re-cuts it), and correction re-cuts it at the estimated size. With "
             "`resize` active the geometry predicts the size, and this corrects it only with `scale_with_geometry`. Up "
             "to 3 steps a frame without geometry. Default on; off: the box keeps the template's size (or the "
             "geometry's), as in the paper. On the 19 real sequences: success AUC 0.285 → 0.356 with μ = 0.4 "
             "(docs/rtm.md, dev and held-out subsets).",
             "", ""});
    v.field("scale_step", scale_step,
            {"Relative step of the scale search, in (0, 0.5]. Default 0.04 (one search follows up to 4 % per frame).",
             "", "in (0, 0.5]"});
    v.field(
        "scale_anchor_weight", scale_anchor_weight,
        {"Weight of the anchor — the track's first template — in the scale score, in [0, 1]: score = (1 − w)·current + "
         "w·anchor, each resampled to the candidate size. A template compared only with itself drifts towards smaller "
         "scales (a part of the object matches better than the object with a margin of background); the anchor does "
         "not follow the drift. Used only while the anchor still matches (score ≥ coast_below). Default 0.5.",
         "", "in [0, 1]"});
    v.field("scale_min_gain", scale_min_gain,
            {"A step of the whole scale_step is taken only when the neighbouring scale beats the current one by at "
             "least this much score, in [0, 1]. On real video the score is nearly flat over a few percent of scale and "
             "following its noise lets the scale drift (mostly shrink). Default 0.02 (chosen on the dev subset of "
             "docs/rtm.md: 0.01, 0.02, 0.03, 0.05 gave AUC 0.303, 0.335, 0.310, 0.299 there; 0 gave 0.261).",
             "", "in [0, 1]"});
    v.field("scale_margin_spread", scale_margin_spread,
            {"Not in the paper. A scale step must beat the current scale by this many times the spread of the score "
             "measured in the sequence (σ of the frame-to-frame changes of the score over the last 30 tracking "
             "frames, from their median absolute value), and at least by scale_min_gain; ≥ 0, 0 = scale_min_gain "
             "alone. Default 1: a neighbouring scale must win by more than the score's own noise.",
             "", ">= 0"});
    v.field(
        "scale_with_geometry", scale_with_geometry,
        {"With `resize` active, let the image correct the geometry's size (by one scale step a frame, within 30 % of "
         "it; the matched ground-contact row is kept). Default off: with the right geometry the correction costs "
         "accuracy — success AUC 0.841 → 0.813 on the rover scene of docs/rtm.md, 0.698 → 0.513 on `ground` seed 2, "
         "and `rover avoid`'s minimum clearance falls from 0.315 m to 0.160 m; it pays when the geometry is wrong (a "
         "horizon 60 rows off: final size error 27 % → 1 %, test RtmScale.ImageCorrectsAWrongGeometry).",
         "", ""});
    v.field("correction", correction, {"Template correction (III-B, Eq. 8). Default on.", "", ""});
    v.field(
        "omega", omega,
        {"Ω of Eq. (8): capture a new template when the score drops by more than this between two frames, in (0, 1]. "
         "The paper gives no value. Default 0.3: a sudden change of appearance drops the score by far more, while the "
         "frame-to-frame jitter of the score on real video is 0.1–0.2 and the decay under scaling is slower still.",
         "", "in (0, 1]"});
    v.field("mu", mu,
            {"μ of Eq. (8): capture a new template when the score falls below this, in [0, 1]. The paper gives no "
             "value. Default 0.4, equal to `coast_below`: a score between the two would reject the measurement without "
             "correcting the template, and the track coasts into loss (OTB Coke). Chosen on the dev subset "
             "(docs/rtm.md): 0.345 against 0.335 with the earlier 0.35; on real video scores of 0.4–0.6 are common for "
             "a correctly tracked object, and each correction risks a worse template.",
             "", "in [0, 1]"});
    v.field("correction_min_overlap", correction_min_overlap,
            {"A detection becomes the new template only when its box overlaps the expected box (the matched box, else "
             "the predicted one) by at least this intersection-over-union, in (0, 1]. Not in the paper, which takes "
             "the detector's template as it comes; frame differencing on a hand-held camera's video also finds "
             "background edges. Default 0.7.",
             "", "in (0, 1]"});
    v.field("correction_on_decay", correction_on_decay,
            {"Not in the paper. Correct the template also when the score has sunk by more than Ω below the first score "
             "the current template got (a slow decay — the object turning, the light changing — that Eq. (8)'s "
             "frame-to-frame drop never sees). Default off (the paper's Eq. (8)): on the 19 real sequences it lowers "
             "the success AUC from 0.285 to 0.267 (more re-cut templates, each a chance to drift); the rover loops "
             "turn it on, where it keeps a turning, darkening crate that the paper's rule loses (docs/rtm.md).",
             "", ""});
    v.field("correction_context", correction_context,
            {"Not in the paper. The detector of a correction sees this many times the widest search window (around "
             "the prediction) of the previous and the current frame, clipped to the frame: its difference image is "
             "restricted to the search window, the rest is context for its camera-motion estimate. Only that region "
             "of each frame is kept for the next update, so the per-frame cost grows with the object, not the frame. "
             "0 or in [1, 10]; 0 = the whole frames (the camera motion estimated over the whole frame; every update "
             "copies the whole frame). Default 2 (8 times the object's size with the default 4× wider search): on "
             "the 19 real sequences one correction of three changes, by 2 px (docs/rtm.md).",
             "", "0 (whole frames) or in [1, 10]"});
    v.field(
        "coast_below", coast_below,
        {"The measurement is rejected (status `coasting`) when the score is below this, in [0, 1]. Default 0.4: the "
         "best chance match of a 30×30 template in a textured 60×60 window scores about 0.3 in grey and 0.2 in colour.",
         "", "in [0, 1]"});
    v.field(
        "lost_after_frames", lost_after_frames,
        {"After more than this many consecutive rejected frames the track is `lost`, ≥ 0. Default 10.", "", ">= 0"});
    v.field("recovery_window_scale", recovery_window_scale,
            {"Not in the paper. When the best score in the search window is below `recovery_below`, the template is "
             "matched again in a window this many times the object's size (same centre) and the better match is kept: "
             "it lets the paper's small window survive a jump the constant-velocity prediction misses. 0 (off) or in "
             "[window_scale, 20]. Default 4.",
             "", "0 (off) or in [window_scale, 20]"});
    v.field("recovery_below", recovery_below,
            {"The wider search runs when the score in the search window is below this, in [0, 1]. Default 0.7.", "",
             "in [0, 1]"});
    v.field("reacquire_whole_frame", reacquire_whole_frame,
            {"Not in the paper. While lost, search the whole frame (as `tm` does); off: keep searching the window "
             "around the last position. Default on.",
             "", ""});
    v.field("reacquire_coarse", reacquire_coarse,
            {"Not in the paper. The whole-frame search while lost runs first at a coarse resolution (the template's "
             "larger side 16 pixels), then at the working resolution in the search window around the coarse match; "
             "off: the whole frame at the working resolution. Default on (measured in docs/rtm.md).",
             "", ""});
    v.field("claim_evidence", claim_evidence,
            {"Not in the paper. Report `tracking` (or `reacquired`) only when the evidence says the target is there: "
             "the current template scores at least its distractor level around the box — the best score it had off "
             "the target in the widest search window of the frame it was captured in — and, once a correction has "
             "replaced the first template, the first template does too. Otherwise the frame is reported `lost` (with "
             "the box the tracker follows); a lost track is reacquired only with the evidence, and the fallback "
             "re-cut of template correction needs it. The score is then that evidence (the lower of the two scores). "
             "Off: every accepted match is claimed and the score is the match's. Default on.",
             "", ""});
    v.field("lost_without_evidence", lost_without_evidence,
            {"Not in the paper; with claim_evidence. A track that has followed its match for more than "
             "lost_after_frames frames in a row without the evidence is lost (the whole-frame search, "
             "reacquire_whole_frame, takes over, and only the evidence reacquires). Off: it follows the match as "
             "long as the match scores coast_below. Default off: on the dev half (docs/rtm.md) it lowered the success "
             "AUC from 0.368 to 0.345 and raised the false-claim rate from 10.6 % to 19.2 %.",
             "", ""});
    v.field("reacquire_above", reacquire_above,
            {"A lost track is reacquired by a score of at least this, in [0, 1]. Default 0.7: the best chance match of "
             "a 30×30 template over a textured 320×240 frame scores about 0.5–0.6 in grey.",
             "", "in [0, 1]"});
    PrefixedVisitor kalman_visitor(v, "kalman_");
    kalman.visit(kalman_visitor);
    PrefixedVisitor detector_visitor(v, "detector_");
    detector.visit(detector_visitor);
  }
  /// Throws `Error` naming the field (`rtm.<field>`), its value and the rule.
  void validate() const;
  /// These parameters with the preset applied. `paper`: resize and colour on, window_scale 2, resize_every_rows 10,
  /// scale_estimation, scale_with_geometry, correction_on_decay, reacquire_whole_frame and claim_evidence off,
  /// max_template and recovery_window_scale 0.
  [[nodiscard]] RtmParams effective() const;
};

/// Creates the `rtm` tracker (validates `params`; throws `Error`).
std::unique_ptr<Tracker> create_rtm_tracker(const RtmParams& params = {});

}  // namespace tmtrack
