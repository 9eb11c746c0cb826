#pragma once
/// @file
/// `dtm`: the dynamic template matching tracker of Cai et al. 2015 (Sections 2.1–2.4). Design notes and measured
/// speed in docs/dtm.md; the matching criterion in docs/ring-criterion.md.
///
/// One frame:
///  1. Predict the target centre with the least-squares integrated predictor (Section 2.3, Eq. (15)).
///  2. Search the rotation-invariant ring criterion M_h (Section 2.1, Eq. (8)) over the candidate window R_c —
///     `window_scale` times the template's width and height, centred on the prediction (with `window_covers_last`
///     also around the last position) — or, after a loss, over the whole frame (Section 2.4.2; through a pyramid,
///     or coarse to fine on the paper's grid). With `scale`
///     the frame is searched resampled by 1/scale, so the target keeps the template's size; with `max_template`
///     a target larger than the cap is tracked in the frame resampled so its square has the cap's side.
///  3. Decide. With `verify` (the default; beyond the paper, docs/dtm.md "The decision layer"): candidates are
///     turned back to the template's orientation and compared pixel by pixel (u = 1 − ZNCC over the disc); the
///     lowest u is the match, its evidence e. In the window with `turned_proposal` the candidates are first the best
///     ZNCC match of the template turned by the predicted angle (`predict_turn`) and the rings' minimum within two
///     pixels of it, and the rings' minimum over the whole window is added only when neither is typical
///     (e > m + 2s); without the proposal, the window's minimum; in the whole frame (after a loss, or the check
///     below), its 3 lowest distinct minima. With m and s the median and spread of e over the recent tracking
///     frames of this sequence:
///     - e ≤ m + 6s: status `tracking`; the template is blended with the match (Eq. (16), robustly) when
///       e ≤ m + 3s (turned by the angle corrected toward the first template, `anchor_update`), and the scale
///       is re-estimated;
///     - else the whole frame is searched in the same frame (`global_check`): its best match with e ≤ m + 3s
///       and below the window's is taken, status `reacquired`;
///     - else, when the window's match stands out from its window's other minima (`hold_distinct`:
///       e < (m + r)/2, r the best rival's evidence), `tracking`, without a template update or a calibration
///       sample;
///     - else `lost`: no box, the predictor is not fed, and the next frames search the whole frame until a match
///       with e ≤ m + 3s is found (`reacquired`, the predictor restarts from it).
///     Without `verify`, the paper's rules on the ring cost d_M: d_M > T_d is `lost`; after a loss d_M ≤ T_d is
///     `reacquired`; DIS > D_t (distance from the prediction) is `coasting` on the prediction (after
///     `max_coasting_frames` the whole frame is searched); otherwise `tracking`, and the template is blended when
///     S = 1/M_h < S_t. T_d and S_t calibrate themselves from the recent costs, D_t = N/4, unless given.
///
/// With `target_model` (the default) the claim is then judged by a memory of the first frame that the template's
/// updates do not move (target_model.hpp): the score is its confidence that the box is on the target, and a box
/// it gives less than one half is reported `lost` (with its box; the tracker follows it on, and says `reacquired`
/// when the confidence returns).
///
/// TrackResult: `box` = the initial box's size (times the scale) centred on the reported centre (none when the
/// decision layer lost the target); `predicted`, `measured` (the match before any decision) and `cost` (M_h of the
/// match; none on a lost frame); `score` = the target model's confidence, or without it 1 / (1 + M_h / 0.1) = S / (S
/// + 10): 1 for a perfect match, ½ at M_h = 0.1; 0 when no match was found at all.
///
/// Input frames: 8-bit grey or BGR (converted to grey). The template is the largest centred square of the initial
/// box, at least 7×7 pixels. With `scale` the box follows the target's size (see DtmParams::scale); without it (and
/// in the paper preset) the box keeps its initial size, as in the paper.

#include <limits>
#include <memory>
#include <span>
#include <string_view>

#include "tmtrack/core/params.hpp"
#include "tmtrack/match/ring_criterion.hpp"
#include "tmtrack/match/ring_matcher.hpp"
#include "tmtrack/predict/least_squares.hpp"
#include "tmtrack/track/target_model.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {

/// The cost at which `dtm`'s score is one half (score = 1 / (1 + M_h / kDtmScoreScale)).
inline constexpr double kDtmScoreScale = 0.1;

/// Which defaults `dtm` starts from.
enum class DtmPreset {
  tmtrack,  ///< tmtrack's defaults: every extension on
  paper,    ///< Cai et al. 2015 in tmtrack's reading: every extension beyond the paper off (see DtmParams::effective)
};
template <>
std::span<const std::string_view> enum_names<DtmPreset>();

/// Parameters of `dtm`. Defaults come from the parts' own parameter structs where they exist; each field's meaning,
/// unit and valid range are listed in `visit`.
struct DtmParams {
  DtmPreset preset = DtmPreset::tmtrack;

  // --- Matching criterion (Section 2.1) ---------------------------------------------------------------------------
  RingCriterion criterion = RingCriterionParams{}.criterion;
  double grey_weight = RingCriterionParams{}.grey_weight;
  double gradient_weight = RingCriterionParams{}.gradient_weight;
  bool ring_dipole = RingCriterionParams{}.ring_dipole;
  GradientOperator gradient = RingCriterionParams{}.gradient;
  RingWeighting ring_weights = RingCriterionParams{}.ring_weights;

  // --- Search (Sections 2.2, 2.3) ---------------------------------------------------------------------------------
  double window_scale = 2.0;
  bool window_covers_last = true;
  SearchStrategy window_search = SearchStrategy::exhaustive;
  SearchStrategy reacquire_search = SearchStrategy::coarse_to_fine;
  int coarse_step = SearchOptions{}.coarse_step;
  bool pyramid = true;
  int coarse_candidates = SearchOptions{}.coarse_candidates;
  FineSquare fine_square = SearchOptions{}.fine_square;
  bool subpixel = SearchOptions{}.subpixel;

  // --- Least-squares integrated predictor (Section 2.3) -----------------------------------------------------------
  int linear_points = PredictorParams{}.linear_points;
  int quadratic_points = PredictorParams{}.quadratic_points;
  double linear_weight = PredictorParams{}.linear_weight;

  // --- Template update (Section 2.4.1) ----------------------------------------------------------------------------
  double blend_weight = 0.85;
  bool align_update = true;
  bool anchor_update = true;

  // --- Scale (beyond the paper; Cai et al. name it future work) -------------------------------------------------
  bool scale = true;
  int max_template = 48;
  double scale_step = 0.05;
  double scale_rate = 0.5;

  // --- The paper's thresholds (Section 2.4), used without `verify`; 0 = self-calibrating -------------------------
  double distance_threshold = 0.0;
  double similarity_threshold = 0.0;
  double occlusion_threshold = 0.0;
  int calibration_frames = 30;
  double occlusion_ratio = 3.0;
  double update_ratio = 1.5;
  int max_coasting_frames = 5;

  // --- The decision layer (beyond the paper) ----------------------------------------------------------------------
  bool verify = true;
  bool turned_proposal = true;
  bool predict_turn = true;
  bool global_check = true;
  bool refine = true;
  bool hold_distinct = true;
  bool robust_update = true;

  // --- The target model: what the status and the score say (beyond the papers; target_model.hpp) ---------------
  bool target_model = true;
  bool model_appearance = TargetModelParams{}.appearance;
  bool model_colour = TargetModelParams{}.colour;
  bool redetect = true;

  /// Lists the fields with their meaning, unit and valid range (`tmtrack trackers dtm`, `tmtrack params dtm`).
  void visit(FieldVisitor& v) {
    v.field("preset", preset,
            {"tmtrack (every extension on) or paper (Cai et al. 2015 as printed: every extension off, the rings' "
             "means only, central differences, pixel-count ring weights, no sub-pixel fit, one coarse minimum "
             "refined over a square of side N, coasting without a limit, the whole frame searched coarse to fine "
             "on the paper's grid; docs/dtm.md). `paper` overrides the switches it sets. Typical tmtrack.",
             "", ""});
    v.field("criterion", criterion,
            {"Criterion form: ring_statistics (rotation-invariant) or ring_pixel_nsad (the paper's printed Eq. "
             "(6), slower).",
             "", ""});
    v.field("grey_weight", grey_weight,
            {"W1 of Eq. (8), weight of the grey criterion M_o, ≥ 0. Typical 0.7.",
             "", ">= 0"});
    v.field("gradient_weight", gradient_weight,
            {"W2 of Eq. (8), weight of the gradient criterion M_g, ≥ 0 (W1 + W2 > 0). Typical 0.3.",
             "", ">= 0"});
    v.field("ring_dipole", ring_dipole,
            {"Compare the rings' first-harmonic magnitudes as well as their means. Typical true.",
             "", ""});
    v.field("gradient", gradient,
            {"Gradient of Eq. (4): central_difference (as printed) or sobel (more isotropic). Typical sobel.",
             "", ""});
    v.field("ring_weights", ring_weights,
            {"Weights of the rings in M_o and M_g: sqrt_pixels (√N_i, more discriminative in clutter) or pixels "
             "(N_i: every disc pixel once, as Eq. (2)–(3) and (6)–(7) sum them). Typical sqrt_pixels.",
             "", ""});
    v.field("window_scale", window_scale,
            {"Size of the candidate window R_c relative to the template's width and height, ≥ 1. The paper: 2.",
             "", ">= 1"});
    v.field("window_covers_last", window_covers_last,
            {"R_c covers the window around the last position as well as the one around the prediction (their "
             "bounding rectangle; beyond the paper). A target whose motion reverses, or stops, while the predictor "
             "extrapolates its past motion stays inside; the window grows by the predicted displacement only. "
             "Typical true.",
             "", ""});
    v.field("window_search", window_search,
            {"Strategy inside R_c. Typical exhaustive (exact; with early termination it is the fast choice here).",
             "", ""});
    v.field("reacquire_search", reacquire_search,
            {"Strategy over the whole frame after a loss (where the pyramid does not apply). The paper (and the "
             "default): coarse_to_fine on the grid `coarse_step`; exhaustive is exact but slower.",
             "", ""});
    v.field("coarse_step", coarse_step,
            {"Coarse step N of Section 2.2 in pixels, ≥ 0. 0 = automatic_coarse_step(N): max(2, round(N/8)) (the "
             "paper's range is 5–50).",
             "px", ">= 0 (0 = automatic)"});
    v.field("pyramid", pyramid,
            {"Search the whole frame after a loss through an image pyramid (beyond the paper): the template and "
             "the frame reduced by 2^L (the template at ≥ 12 px), the 8 lowest distinct minima there refined at "
             "full resolution within 2^L + 1 px. A full-resolution search of a frame costs frame × template; the "
             "reduced one 1/4^L of it. Replaces `reacquire_search` where the template has room for a level (N ≥ "
             "24). The turned template's proposal is found the same way (reduced by 2, its 2 best peaks searched "
             "at full resolution within 2 px). Typical true.",
             "", ""});
    v.field("coarse_candidates", coarse_candidates,
            {"Distinct coarse minima refined by the fine search, ≥ 1. The paper: 1. Typical 5.",
             "", ">= 1"});
    v.field("fine_square", fine_square,
            {"The fine search around each refined coarse minimum, for the coarse step N: two_steps (±N, every "
             "position of the neighbouring grid cells) or one_step (±N/2, the square of side N of Section 2.2). "
             "Typical two_steps.",
             "", ""});
    v.field("subpixel", subpixel,
            {"Sub-pixel refinement of the match (parabola fits). Typical true.",
             "", ""});
    v.field("linear_points", linear_points,
            {"Samples of the linear fit (Eq. (9)–(13)), ≥ 2. The paper: 3.",
             "", ">= 2"});
    v.field("quadratic_points", quadratic_points,
            {"Samples of the quadratic fit (Eq. (14)), ≥ 3. The paper: 5.",
             "", ">= 3"});
    v.field("linear_weight", linear_weight,
            {"W4 of Eq. (15), weight of the linear prediction, in [0, 1]. The paper: 0.8.",
             "", "in [0, 1]"});
    v.field("blend_weight", blend_weight,
            {"W3 of Eq. (16): weight of the previous template in the blend, in [0, 1] (1 = never change). Typical "
             "0.85.",
             "", "in [0, 1]"});
    v.field("align_update", align_update,
            {"Turn the matched patch to the template's orientation (the angle the verification found, or the "
             "rings' harmonic phase without it) before blending, so a rotating target does not smear the template. "
             "Beyond the paper. Typical true.",
             "", ""});
    v.field("anchor_update", anchor_update,
            {"With `verify` and `align_update`: the angle the patch is turned by before blending (and the scale "
             "estimate's) is corrected toward the first template (Matthews, Ishikawa & Baker 2004, \"The Template "
             "Update Problem\"): the vertex of the parabola through the disagreements with the current and the first "
             "template (summed) at the verified angle and one rim pixel either side, at most one rim pixel away. "
             "Without it the template's orientation drifts as a random walk of the angle's errors, the first "
             "template stops fitting, and the scale estimate then drifts. Beyond the paper. Typical true.",
             "", ""});
    v.field("scale", scale,
            {"Estimate the target's scale every tracking frame: the match is verified at 1/(1 + "
             "scale_step), 1 and 1 + scale_step times the template's size, against the current and the first "
             "template (the sum of both disagreements); when a neighbour beats the current size, a parabola "
             "through the three gives the new scale. The frame is then searched resampled by 1/scale, so the "
             "template keeps its N×N pixels, and the box follows the target's size. Needs no `verify`. Typical "
             "true.",
             "", ""});
    v.field("max_template", max_template,
            {"Largest side of the template's square in working pixels, ≥ 7 (0 = off): a larger target is tracked in "
             "the frame resampled so its square has this side, and a frame's search costs the same whatever the "
             "target's size. Beyond the paper. Typical 48.",
             "px", ">= 7 (0 = off)"});
    v.field("scale_step", scale_step,
            {"The relative step of the scale estimate's three samples, in (0, 0.5]. Typical 0.05.",
             "", "in (0, 0.5]"});
    v.field("scale_rate", scale_rate,
            {"How far the scale moves toward each frame's measurement, in (0, 1]: a learning rate. Typical 0.5.",
             "", "in (0, 1]"});
    v.field("distance_threshold", distance_threshold,
            {"D_t in pixels, ≥ 0: a match farther than this from the prediction is \"a sudden change\" and the "
             "tracker coasts. 0 = a quarter of the template size.",
             "px", ">= 0 (0 = automatic)"});
    v.field("similarity_threshold", similarity_threshold,
            {"S_t (similarity, S = 1/M_h), ≥ 0: update the template when S < S_t. Typical 0 (update_ratio × the "
             "median recent cost).",
             "", ">= 0 (0 = automatic)"});
    v.field("occlusion_threshold", occlusion_threshold,
            {"T_d in cost units (M_h), ≥ 0: a match costlier than this is an occlusion. Typical 0 (occlusion_ratio "
             "× the median recent cost, at least 0.1).",
             "", ">= 0 (0 = automatic)"});
    v.field("calibration_frames", calibration_frames,
            {"Accepted frames whose costs (and verification disagreements) calibrate the thresholds, ≥ 5. Typical "
             "30.",
             "", ">= 5"});
    v.field("occlusion_ratio", occlusion_ratio,
            {"T_d = occlusion_ratio × the median recent cost (at least 0.1), > 1. Typical 3.",
             "", "> 1"});
    v.field("update_ratio", update_ratio,
            {"The template is updated when the cost exceeds update_ratio × the median recent cost (S < S_t), ≥ 1. "
             "Typical 1.5.",
             "", ">= 1"});
    v.field("max_coasting_frames", max_coasting_frames,
            {"Coasting frames in a row after which the next frame searches the whole frame, ≥ 0 (0 = no limit: "
             "coast until the match is near the prediction again or costs more than T_d, as Section 2.4 "
             "describes). Typical 5.",
             "", ">= 0 (0 = no limit)"});
    v.field("verify", verify,
            {"Decide by verification: the candidates of a search (the window's minimum and proposal, the whole "
             "frame's 3 lowest distinct minima) are each turned back to the template's orientation (the rings' harmonic phase, with a full-turn retry) and compared pixel "
             "by pixel, u = 1 − ZNCC over the disc with the template: its evidence e. The lowest e is the match. It "
             "is accepted by thresholds on e measured in this sequence (median m and spread s of e over the recent "
             "tracking frames): the target's while tracking up to m + 6s; after a loss, and for a template update, "
             "up to m + 3s (a whole frame offers a look-alike many more chances); typical up to m + 2s (above it a "
             "candidate's angle is retried over a full turn). Without it: the paper's rules (T_d, D_t, S_t on the "
             "ring cost). Typical true.",
             "", ""});
    v.field("turned_proposal", turned_proposal,
            {"With verify: the window search starts from the best ZNCC match of the template turned by the "
             "predicted angle (`predict_turn`; coarse to fine with `pyramid`) and the rings' minimum within 2 px of "
             "it (their "
             "phase a second reading of the angle), both verified; when neither is typical (e > m + 2s) the rings "
             "search the whole window and the best of all is the match. Between frames a target turns little, so "
             "the proposal keeps the pixels' spatial layout the rotation-invariant rings discard (they stay the "
             "search on doubt, after a loss and for a large turn). Typical true.",
             "", ""});
    v.field("predict_turn", predict_turn,
            {"With `turned_proposal`: the template is turned by the angle predicted for this frame, the last "
             "verified one plus the turn per frame (the least-squares slope of the last 5 tracking frames' angles) "
             "when that slope is significant (more than 3.18 standard errors, Student's t at 95 %), instead of the "
             "last angle: a target turning several degrees per frame is proposed where it is, not where it was. "
             "Beyond the paper. Typical true.",
             "", ""});
    v.field("global_check", global_check,
            {"When the window's best match is not the target's (e above the target's threshold), search the whole "
             "frame as well and take its best verified match when that has the lower evidence and passes the "
             "re-acquisition threshold: a target that left the window (a fast motion) is found in the same frame "
             "instead of the next. Typical true.",
             "", ""});
    v.field("refine", refine,
            {"Move each verified minimum by a one-pixel step (along x, y or both) to where its disagreement u with "
             "the template is lower: the rings' cost is rotation-invariant and nearly flat over a few pixels of the "
             "target, the verification is not. Typical true.",
             "", ""});
    v.field("hold_distinct", hold_distinct,
            {"A window match whose evidence is past the target's threshold (e > m + 6s) is still the target while it "
             "stands out from the window's other minima: its evidence e nearer the target's typical level m than "
             "the best rival's r (e < (m + r)/2, the rivals being up to 3 other distinct minima of the rings' cost "
             "in the window, verified). The frame is then `tracking`: its position and angle are measured, but it "
             "updates neither the scale, nor the template, nor the thresholds' calibration. A loss then needs "
             "evidence that the target is gone (nothing in the window stands out), not only a cost past a calm "
             "period's level, so a background changing behind the target does not end the track. Beyond the "
             "paper. Typical true.",
             "", ""});
    v.field("robust_update", robust_update,
            {"Blend only the pixels of the match that agree with the template: a pixel whose standardised residual "
             "is more than 3 robust standard deviations of the patch's residuals keeps its template value. An "
             "occluder arriving over the target changes its part of the square abruptly and stays out of the "
             "template; a change of the whole appearance moves every pixel a little and is blended. Typical true.",
             "", ""});
    v.field("target_model", target_model,
            {"The status and the score come from the target model (include/tmtrack/track/target_model.hpp): a "
             "memory of the first frame's box, its appearance and its colours against its surroundings, that does "
             "not follow the template's updates. The score is its confidence that the box is on the target, in [0, "
             "1]; a box it gives less than one half is reported with the status `lost` (the tracker still follows "
             "it, and says `reacquired` when the confidence returns). Without it the status is the decision "
             "layer's and the score 1 / (1 + M_h / 0.1). Beyond the papers. Typical true.",
             "", ""});
    v.field("model_appearance", model_appearance,
            {"With `target_model`: the appearance term, ZNCC of the box (at its aspect ratio, at most 32×32 pixels) "
             "with the first frame's box. Typical true.",
             "", ""});
    v.field("model_colour", model_colour,
            {"With `target_model`: the colour term (Mishra et al. 2013's three-channel evidence as a discriminative "
             "model): the mean likelihood that a pixel's colour is the target's, inside the box minus around it, "
             "from the first frame's histograms of the box and its surroundings (16 levels per channel). Colour "
             "frames only. Typical true.",
             "", ""});
    v.field("redetect", redetect,
            {"With `target_model`: after a loss, and once the target model has not vouched for the box 3 frames in a "
             "row, it searches the whole frame with the first frame's appearance at the current size, "
             "1.25 times either side and the first frame's size (TargetModel::detect), and the track restarts at "
             "its most confident detection (status `reacquired`, the first template again) when its confidence is "
             "at least 0.9, 0.1 above the best detection elsewhere, and above the tracker's own box's, elsewhere. "
             "Typical true.",
             "", ""});
  }
  /// Throws `Error` naming the field (as "dtm.<field>"), its value and the rule it breaks.
  void validate() const;
  /// These parameters with the preset applied. `paper` (Cai et al. 2015 as printed, docs/dtm.md "The paper's
  /// tracker"): every extension off — verify (and the decision layer's checks with it), window_covers_last,
  /// align_update, anchor_update, robust_update, scale, max_template, pyramid, ring_dipole, subpixel — the
  /// gradient of Eq. (4) by central differences, the rings weighted by their pixel counts, one coarse minimum
  /// refined over the square of side N of Section 2.2, coasting without a frame limit, and the whole frame
  /// searched coarse to fine on the grid `coarse_step` (0: automatic_coarse_step(N)).
  [[nodiscard]] DtmParams effective() const;

  /// The criterion, search and predictor parts as their own parameter structs.
  [[nodiscard]] RingCriterionParams criterion_params() const;
  [[nodiscard]] PredictorParams predictor_params() const;
};

/// The thresholds `dtm` applies in a frame (after calibration), reported for logs and tests.
struct DtmThresholds {
  double occlusion = 0.0;  ///< T_d, cost units (the paper's rules, without `verify`)
  double update = 0.0;     ///< 1/S_t: the template is updated above this cost
  double distance = 0.0;   ///< D_t, pixels (the paper's rules, without `verify`)
  int coarse_step = 1;     ///< the coarse step of the whole-frame coarse-to-fine search (1: exhaustive)
  double typical = 0.0;    ///< verification: evidence e up to this is typical (above it: the full-turn retry)
  double lost = 0.0;       ///< verification: a match with e above this is not the target
  double reacquire = 0.0;  ///< verification: a whole-frame match is accepted, and the template updated, up to this
  double level = 0.0;      ///< verification: m, the typical evidence e (its median) the thresholds above are m + k·s of
  double spread = 0.0;     ///< verification: s, the spread of the evidence e the thresholds above are m + k·s of
  /// verification: the spread s as measured (the scaled MAD of e over the recent tracking frames) before its floors
  /// (a quarter of m, a quarter of the first frame's one-pixel disagreement); NaN until 5 frames are measured.
  /// s > measured_spread: a floor set s.
  double measured_spread = std::numeric_limits<double>::quiet_NaN();
  /// verification: the first frame's one-pixel misregistration disagreement u₁ (the prior of m, s ≥ u₁/4).
  double first_frame = 0.0;
};

/// `dtm` with its internal state exposed for tests and reports.
class DtmTracker : public Tracker {
 public:
  /// The thresholds the next update will use.
  [[nodiscard]] virtual DtmThresholds thresholds() const = 0;
  /// The current template: an (N+2)×(N+2) CV_32F patch (the N×N square plus a one-pixel margin).
  [[nodiscard]] virtual cv::Mat template_patch() const = 0;
  /// DIS of the last update in pixels (NaN when there was no prediction or no match).
  [[nodiscard]] virtual double last_distance() const = 0;
  /// The positions the last update's search visited (coarse and fine; 0 when it searched nothing).
  [[nodiscard]] virtual int last_search_positions() const = 0;
  /// The target's size over its initial size (1 without `scale`).
  [[nodiscard]] virtual double scale() const = 0;
  /// ZNCC over the inscribed disc between the template and the last match turned back to the template's
  /// orientation (NaN when the last update found no match).
  [[nodiscard]] virtual double last_agreement() const = 0;
};

/// Creates the `dtm` tracker. Throws `Error` for invalid parameters.
std::unique_ptr<DtmTracker> create_dtm(const DtmParams& params = {});

/// Creates the `dtm` tracker as a plain `Tracker` (the factory's signature).
std::unique_ptr<Tracker> create_dtm_tracker(const DtmParams& params = {});

}  // namespace tmtrack
