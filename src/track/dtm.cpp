#include "tmtrack/track/dtm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "match/ring_pyramid.hpp"
#include "track/dtm_disc.hpp"
#include "track/dtm_kernels.hpp"
#include "track/dtm_proposal.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/match/similarity.hpp"

namespace tmtrack {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
/// Accepted frames needed before the calibration trusts its own statistics instead of the first-frame prior.
constexpr std::size_t kMinCalibrationSamples = 5;
/// The scaled MAD (1.4826·MAD) estimates a standard deviation for normally distributed samples.
constexpr double kMadToSigma = 1.4826;
/// Bounds of the first-frame prior of the typical cost and disagreement (a one-pixel misregistration).
constexpr double kMinPriorCost = 0.02;
constexpr double kMaxPriorCost = 0.1;
/// The paper's rules: the floor of the automatic T_d (cost units), and the automatic D_t as a fraction of N.
constexpr double kMinOcclusionCost = 0.1;
constexpr double kDistanceFraction = 0.25;
/// The decision layer's thresholds on the evidence e, as m + k·s (m, s: its median and spread in this sequence):
/// typical (above it a candidate's verification retries a full turn), re-acquisition (a whole-frame match; the
/// template update), and the target's while tracking (above it: the whole-frame check, then lost).
constexpr double kTypicalSpreads = 2.0;
constexpr double kReacquireSpreads = 3.0;
constexpr double kLostSpreads = 6.0;
/// The spread s is at least this fraction of the level m: in a calm period the MAD of e collapses (a still
/// synthetic target gives e within ±5 % for many frames), and thresholds a hair above m would call every
/// later frame atypical. With it the thresholds are at least 1.5, 1.75 and 2.5 × m.
constexpr double kMinRelativeSpread = 0.25;
/// Until kMinCalibrationSamples frames are accepted the spread of e is unknown: the target's threshold is then at
/// least this (ZNCC 0.5), so a first frames' appearance change is not taken for a loss.
constexpr double kUncalibratedLost = 0.5;
/// `robust_update`: a pixel whose standardised residual against the template is beyond this many robust standard
/// deviations of the residuals keeps its template value.
constexpr double kOutlierSpreads = 3.0;
/// `robust_update`: the residuals' median is taken over every this-many-th pixel of the square.
constexpr std::size_t kMedianStride = 5;
/// The angle step (degrees) of the verification's retry over a full turn.
constexpr double kRetryTurnDeg = 15.0;
/// `turned_proposal`: the rings measure the proposal over the positions within this many pixels of it.
constexpr int kProposalReach = 2;

/// The whole frame's lowest distinct minima verified (with `verify`).
constexpr int kWholeFrameCandidates = 3;
/// `hold_distinct`: the other minima of the window judged as rivals.
constexpr int kDistinctRivals = 3;

/// The range of the scale estimate (target size over its initial size): the working image is the frame resampled
/// by its inverse, so 4 (a target grown 4×) works at a quarter of the frame's resolution and 0.25 at 4 times it.
// `target_model`: a box is claimed (tracking) when the target model's confidence, a probability, is at least one
// half: the box is then more likely on the target than not.
constexpr double kClaimConfidence = 0.5;
// `target_model`: the box is judged turned back by dtm's angle when that is more than this (degrees). Set by hand.
constexpr double kModelTurnDeg = 10.0;
// `redetect`: the whole-frame detection looks for the target at its current size and this factor either side.
constexpr double kRedetectStep = 1.25;
// `redetect`: while the decision layer still follows a box, the target model searches the whole frame once its
// box has gone unclaimed this many frames in a row (a one-frame dip of the confidence is not a loss: DTB70_Surfing06
// frame 57, 0.499, was on the target, and the search then jumped to a look-alike). A constant, set by hand.
constexpr int kDoubtFrames = 3;
// `redetect`: a whole-frame detection is accepted at this confidence, when it is this much more confident than the
// best detection elsewhere (IoU below kSamePlaceOverlap). Chosen on the development half of ../shared/datasets (the
// first 10 sequences; every 4th frame, detections at the true size): the least strict pair whose accepted
// detections were on the target (IoU >= 0.1) in at least 97.5 % of the frames (0.975 there; held out 1.000,
// 32 % of the frames accepted). Without the margin, 0.78 / 0.89 (docs/dtm.md "Re-detection").
constexpr double kRedetectConfidence = 0.9;
constexpr double kRedetectMargin = 0.1;
constexpr double kSamePlaceOverlap = 0.3;
constexpr double kMinScale = 0.25;
constexpr double kMaxScale = 8.0;

using dtm_disc::Moments;
using dtm_disc::moments;
using dtm_kernels::blend_inliers;
using dtm_kernels::Disc;
using dtm_kernels::Reference;
using dtm_kernels::squared_residuals;
using dtm_kernels::working_grey;
using dtm_kernels::working_rect;

/// Median and scaled MAD of a sample.
struct Robust {
  double median = kNaN;
  double sigma = kNaN;
};

Robust robust(const std::deque<double>& values) {
  if (values.empty()) return {};
  thread_local std::vector<double> v;  // scratch: called a few times per frame
  v.assign(values.begin(), values.end());
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  const double median = *mid;
  for (double& x : v) x = std::abs(x - median);
  std::nth_element(v.begin(), mid, v.end());
  return {median, kMadToSigma * *mid};
}

/// A search's minimum with its verification (see Dtm::judge).
struct Candidate {
  MatchResult match;      // in the coordinates of the grey image searched
  double evidence = kInf;  // e: with `verify` its u = 1 − ZNCC against the current template, else the ring cost
  double angle = 0.0;      // the angle the match was turned back by
  Disc sample;             // the match turned back, over the disc
  [[nodiscard]] bool found() const { return match.found; }
};

class Dtm final : public DtmTracker {
 public:
  explicit Dtm(const DtmParams& params)
      : declared_(params),
        params_(params.effective()),
        predictor_(params_.predictor_params()),
        turn_(params_.predict_turn) {}

  std::string_view name() const override { return "dtm"; }
  std::vector<ParamEntry> params() const override { return param_entries(declared_); }
  DtmThresholds thresholds() const override { return current_thresholds(); }
  cv::Mat template_patch() const override { return template_.clone(); }
  double last_distance() const override { return last_distance_; }
  double last_agreement() const override { return last_agreement_; }
  double scale() const override { return scale_; }
  int last_search_positions() const override { return last_positions_; }

 protected:
  void do_init(const cv::Mat& frame, const Box& box) override {
    // `max_template`: the tracker works on the frame resampled by base_k_, where the template's square has at most
    // max_template pixels a side (every position below is in those working coordinates).
    // The cap is the visible part's: a box reaching out of the frame is tracked by what of it is inside.
    const Box visible = clip(box, frame.size());
    const double side = std::min(visible.width, visible.height);
    base_k_ = params_.max_template > 0 && side > params_.max_template ? params_.max_template / side : 1.0;
    const cv::Mat grey = working_grey(frame, working_rect(frame.size(), base_k_), base_k_);
    const Box working_box{box.x * base_k_, box.y * base_k_, box.width * base_k_, box.height * base_k_};
    const cv::Rect rect = working_box.to_rect() & cv::Rect(0, 0, grey.cols, grey.rows);
    size_ = std::min(rect.width, rect.height);
    if (size_ < kMinRingTemplateSize) {
      throw Error("dtm: the initial box must be at least " + std::to_string(kMinRingTemplateSize) + "x" +
                  std::to_string(kMinRingTemplateSize) + " pixels inside the frame, got " +
                  std::to_string(rect.width) + "x" + std::to_string(rect.height));
    }
    const cv::Point square(rect.x + (rect.width - size_) / 2, rect.y + (rect.height - size_) / 2);
    box_size_ = {box.width, box.height};
    // The box centre relative to the square's centre (non-zero for boxes that are not square or not whole pixels).
    offset_ = {working_box.centre().x - (square.x + size_ / 2.0), working_box.centre().y - (square.y + size_ / 2.0)};
    matcher_.emplace(size_, params_.criterion_params());
    template_ = patch_with_margin(grey, square, size_);
    matcher_->set_template(template_);
    pyramid_.invalidate();
    geometry_ = dtm_disc::Geometry(size_, matcher_->layout());
    refresh_template_disc();
    first_disc_ = template_disc_;
    first_template_ = template_.clone();
    scale_ = 1.0;
    zoom_ = 1.0;
    predictor_.reset();
    frame_index_ = 0;
    predictor_.add(frame_index_, box.centre());
    lost_ = false;
    turn_.reset();
    coasting_ = 0;
    costs_.clear();
    evidence_.clear();
    last_distance_ = kNaN;
    model_ = TargetModel({params_.model_appearance, params_.model_colour});
    model_.init(frame, box);
    claimed_ = true;
    unclaimed_run_ = 0;
    last_angle_ = 0.0;
    // Priors of the typical cost and disagreement: a one-pixel misregistration of the template in its own frame.
    double sum = 0.0, u_sum = 0.0;
    int count = 0;
    for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
      const cv::Point p = square + d;
      if (p.x >= 0 && p.y >= 0 && p.x + size_ <= grey.cols && p.y + size_ <= grey.rows) {
        sum += matcher_->cost_at(grey, p);
        ++count;
      }
      MatchResult shifted;
      shifted.top_left = square;
      shifted.centre = {square.x + size_ / 2.0 + d.x, square.y + size_ / 2.0 + d.y};
      Disc sample;
      sample_disc(grey, shifted, 0.0, sample);
      u_sum += disagreement(sample);
    }
    prior_cost_ = std::clamp(count > 0 ? sum / count : kMaxPriorCost, kMinPriorCost, kMaxPriorCost);
    prior_evidence_ = std::clamp(u_sum / 4.0, kMinPriorCost, kMaxPriorCost);
  }

  /// One frame: the decision layer's result (`decide`), its claim judged by the target model (`target_model`).
  TrackResult do_update(const cv::Mat& frame) override {
    TrackResult r = decide(frame);
    if (!params_.target_model) return r;
    const bool claimed = r.box && (r.status == Status::tracking || r.status == Status::reacquired);
    if (!claimed) {
      claimed_ = false;
      ++unclaimed_run_;
      if (!r.box) r.score = 0.0;
      return r;
    }
    // Turned back only when the target has turned by more than kModelTurnDeg: the coefficients were fitted on
    // unturned boxes, and below it dtm's angle is mostly its noise (turned at every angle, the false-claim rate on
    // the 19 sequences was 10.0 % against 4.8 %; unturned, a spinning satellite is not claimed).
    const double turn = std::remainder(last_angle_, 360.0);  // in [−180, 180]
    const TargetEvidence e = model_.judge(frame, *r.box, std::abs(turn) > kModelTurnDeg ? turn : 0.0);
    r.score = e.confidence;
    if (e.confidence < kClaimConfidence) {
      r.status = Status::lost;  // the box is kept: the tracker follows it, but does not vouch for it
      claimed_ = false;
      ++unclaimed_run_;
    } else {
      if (!claimed_) r.status = Status::reacquired;
      claimed_ = true;
      unclaimed_run_ = 0;
    }
    return r;
  }

  /// The decision layer's result for one frame (status, box, score from the ring cost).
  TrackResult decide(const cv::Mat& frame) {
    ++frame_index_;
    TrackResult r;
    r.score = 0.0;  // until a match is found: no confidence
    r.predicted = predictor_.predict(frame_index_);
    last_distance_ = kNaN;
    last_agreement_ = kNaN;
    last_positions_ = 0;
    const DtmThresholds t = current_thresholds();

    // The working image: the frame resampled by k = 1/scale, in which the target keeps the template's size. Every
    // position below is in its coordinates; the box's offset from the square's centre scales with the target.
    const double k = working_resolution();
    zoom_ = scale_ * k / base_k_;
    const Point offset = {offset_.x * zoom_, offset_.y * zoom_};
    const cv::Rect working = working_rect(frame.size(), k);
    const Point square_centre = {r.predicted.x * k - offset.x, r.predicted.y * k - offset.y};
    const cv::Point hint(static_cast<int>(std::lround(square_centre.x - size_ / 2.0)),
                         static_cast<int>(std::lround(square_centre.y - size_ / 2.0)));
    // Only the part of the frame the search and the template update can reach is converted to grey: inside it
    // every cost is the one the whole frame gives (the margin covers the gradient's neighbours and the update's
    // turned patch), and a windowed update does not pay for the whole frame.
    const int margin = size_ / 4 + 4;
    Frame f{frame, k, working, {}, {}};

    Candidate chosen;
    Status status = Status::tracking;
    bool held = false;  // `hold_distinct`: a window match past the target's threshold, kept
    if (lost_) {
      chosen = search_whole(f, hint, t);
      if (!params_.verify) {
        if (chosen.found() && chosen.match.cost > t.occlusion) chosen = {};
      } else if (chosen.evidence > t.reacquire) {
        chosen = {};
      }
      status = Status::reacquired;
      if (!chosen.found() && redetecting()) {
        if (const std::optional<TargetDetection> d = redetect(frame, std::nullopt)) return restart_at(*d, r);
      }
    } else {
      // R_c: window_scale × the box, centred on the prediction; the box may move by (scale − 1)·size / 2 each way.
      // With `window_covers_last`, the bounding rectangle of that and the same window around the last position.
      const int reach_x = static_cast<int>(std::lround((params_.window_scale - 1.0) * base_k_ * box_size_.x / 2.0));
      const int reach_y = static_cast<int>(std::lround((params_.window_scale - 1.0) * base_k_ * box_size_.y / 2.0));
      cv::Rect positions(hint.x - reach_x, hint.y - reach_y, 2 * reach_x + 1, 2 * reach_y + 1);
      if (params_.window_covers_last && !predictor_.empty()) {  // its last sample: the last frame's centre
        const Point centre = predictor_.last();
        const cv::Point last(static_cast<int>(std::lround(centre.x * k - offset.x - size_ / 2.0)),
                             static_cast<int>(std::lround(centre.y * k - offset.y - size_ / 2.0)));
        positions |= cv::Rect(last.x - reach_x, last.y - reach_y, 2 * reach_x + 1, 2 * reach_y + 1);
      }
      const cv::Rect region = cv::Rect(positions.x - margin, positions.y - margin,
                                       positions.width + size_ - 1 + 2 * margin,
                                       positions.height + size_ - 1 + 2 * margin) &
                              working;
      if (!region.empty()) {
        f.region = region;
        f.grey = working_grey(frame, region, k);
        chosen = search_window(f.grey, positions - region.tl(), hint - region.tl(), t);
        if (chosen.found()) shift(chosen, region.tl());
      }
      if (params_.verify && params_.global_check && !(chosen.evidence <= t.lost)) {
        // An atypical window match: the target may have left the window, or the window holds a look-alike. The
        // whole frame's best verified match replaces it when it agrees better and passes the re-acquisition bar.
        Candidate far = search_whole(f, hint, t);
        if (far.found() && far.evidence < chosen.evidence) {
          if (chosen.found() && same_place(far.match, chosen.match)) {
            // The window's match, better placed and turned by the whole frame's search: still tracking.
            chosen = std::move(far);
          } else if (far.evidence <= t.reacquire) {
            chosen = std::move(far);
            status = Status::reacquired;
          }
        }
      }
      if (params_.verify && chosen.evidence > t.lost) {
        // Past the target's threshold (a re-acquired match never is): held while it stands out, else lost.
        held = params_.hold_distinct && chosen.found() &&
               stands_out(f.grey, positions - f.region.tl(), in_region(f, chosen.match), chosen.evidence, t);
        if (!held) chosen = {};
      }
      if (!params_.verify && chosen.found() && chosen.match.cost > t.occlusion) chosen = {};
      if (unclaimed_run_ >= kDoubtFrames && redetecting()) {
        // The last frame's box was not the target's by the target model: it searches the whole frame itself.
        std::optional<Box> current;
        if (chosen.found()) current = box_at({(chosen.match.centre.x + offset.x) / k, (chosen.match.centre.y + offset.y) / k});
        if (const std::optional<TargetDetection> d = redetect(frame, current)) return restart_at(*d, r);
      }
    }
    if (!chosen.found()) {
      lost_ = true;
      coasting_ = 0;
      r.status = Status::lost;  // no box: the tracker vouches for none
      turn_.forget();
      return r;
    }

    last_angle_ = chosen.angle;
    const MatchResult& match = chosen.match;  // working coordinates of the whole image
    r.measured = {(match.centre.x + offset.x) / k, (match.centre.y + offset.y) / k};
    r.cost = match.cost;
    r.score = 1.0 / (1.0 + match.cost / kDtmScoreScale);
    last_agreement_ = params_.verify ? 1.0 - chosen.evidence : kNaN;
    if (status == Status::reacquired) {
      lost_ = false;
      coasting_ = 0;
      predictor_.reset();
      predictor_.add(frame_index_, r.measured);
      r.status = Status::reacquired;
      turn_.forget();
      r.box = box_at(r.measured);
      return r;
    }

    // Updating strategy (Section 2.4.1). DIS in working pixels (template-sized units, as D_t): the same motion of
    // a target twice as large is half as sudden. Reported in frame pixels. Without the verification, the paper's
    // rule: a match farther than D_t from a prediction with a velocity is a sudden change, and the tracker coasts
    // (the verification judges such a match by what it shows instead).
    last_distance_ = distance(r.predicted, r.measured);
    const double dis = last_distance_ * k;
    if (!params_.verify && predictor_.size() >= 2 && dis > t.distance) {
      r.status = Status::coasting;
      turn_.forget();
      r.box = box_at(r.predicted);
      predictor_.add(frame_index_, r.predicted);
      ++coasting_;  // after max_coasting_frames in a row (0: no limit) the next frame searches the whole frame
      if (params_.max_coasting_frames > 0 && coasting_ >= params_.max_coasting_frames) lost_ = true;
      return r;
    }
    coasting_ = 0;
    r.status = Status::tracking;
    predictor_.add(frame_index_, r.measured);
    // A match held past the target's threshold (`hold_distinct`) places the target, and that is all it is trusted
    // for: it is not a typical frame of it (partly covered, or changed), so it feeds the predictor and the angle's
    // history but neither the calibration (the thresholds it is judged by would widen), nor the scale (a partly
    // covered target's size is misread: occlusion seed 202 was then found again five frames late), the
    // orientation's anchor or the template.
    if (held) {
      turn_.remember(chosen.angle);
      r.box = box_at(r.measured);
      return r;
    }
    remember(costs_, match.cost);
    if (params_.verify) remember(evidence_, chosen.evidence);
    // The working image's part around the match, for the scale estimate and the template update.
    const MatchResult local = in_region(f, chosen.match);
    if (params_.verify && params_.align_update && params_.anchor_update) anchor_angle(f.grey, local, chosen);
    last_angle_ = chosen.angle;  // as corrected toward the first template (`anchor_update`)
    turn_.remember(chosen.angle);
    if (params_.scale) {
      if (params_.verify) {
        estimate_scale(f.grey, local, chosen.angle, &chosen.sample);
      } else {
        estimate_scale(f.grey, local, aligned_rotation(f.grey, local));
      }
    }
    r.box = box_at(r.measured);  // at the scale of this frame
    // Eq. (16). The paper's rule (without the verification): when S < S_t. With it: every tracking frame whose
    // evidence would pass a re-acquisition (e ≤ m + 3s) — the update then follows a gradual change of appearance
    // frame by frame, and `robust_update` keeps an occluder arriving over the target out of it.
    const bool update = params_.verify ? chosen.evidence <= t.reacquire : match.cost > t.update;
    if (update && params_.blend_weight < 1.0) {
      update_template(params_.verify && params_.align_update ? turned_patch(f.grey, local, chosen.angle)
                                                             : aligned_patch(f.grey, local, params_.align_update));
      r.template_updated = true;
    }
    return r;
  }

 private:
  /// A frame being processed: the frame, its working resampling k, the working image's extent, and the grey part
  /// of the working image converted so far (`region`: the window's, or the whole working image).
  struct Frame {
    const cv::Mat& frame;
    double k;
    cv::Rect working;
    cv::Rect region;
    cv::Mat grey;
  };

  /// Moves a match from the coordinates of a region at `origin` to those of the whole image.
  static void shift(Candidate& c, cv::Point origin) {
    c.match.top_left += origin;
    c.match.centre = {c.match.centre.x + origin.x, c.match.centre.y + origin.y};
  }
  /// The match (whole-image coordinates) in the coordinates of `f.region`.
  static MatchResult in_region(const Frame& f, MatchResult m) {
    m.top_left -= f.region.tl();
    m.centre = {m.centre.x - f.region.x, m.centre.y - f.region.y};
    return m;
  }
  /// True when two matches' sub-pixel centres are at most a pixel apart along either axis (one match, judged once).
  [[nodiscard]] static bool within_a_pixel(const MatchResult& a, const MatchResult& b) {
    return std::max(std::abs(a.centre.x - b.centre.x), std::abs(a.centre.y - b.centre.y)) <= 1.0;
  }
  /// True when two matches are the same place (at most N/2 apart; tmtrack::same_place).
  [[nodiscard]] bool same_place(const MatchResult& a, const MatchResult& b) const {
    return tmtrack::same_place(a, b, size_);
  }

  SearchOptions base_options() const {
    SearchOptions options;
    options.coarse_step = params_.coarse_step;
    options.coarse_candidates = params_.coarse_candidates;
    options.fine_square = params_.fine_square;
    options.subpixel = params_.subpixel;
    options.rotation = params_.verify;  // the angle the verification turns the match by, read by the search itself
    return options;
  }

  /// The window search. With `turned_proposal`, the turned template's proposal first: the rings' minimum within
  /// kProposalReach pixels of it, judged at the rings' angle and at the predicted one, and the proposal too unless
  /// their centres are within a pixel; the better is the match when its evidence is typical (e ≤ m + 2s).
  /// Otherwise, and without it, the rings' search over the whole window: its minimum, judged; the better of it and
  /// the proposal is the match (without `verify`: the rings' minimum).
  Candidate search_window(const cv::Mat& grey, const cv::Rect& positions, cv::Point hint, const DtmThresholds& t) {
    SearchOptions options = base_options();
    Candidate proposed;
    if (params_.verify && params_.turned_proposal) {
      if (const std::optional<MatchResult> p =
            proposal_.find(grey, positions, template_, size_, turn_.predicted(),
                           params_.pyramid && size_ / 2 >= RingPyramid::kMinSize, last_positions_)) {
        // The proposal, and the rings' minimum near it: the ZNCC over the square keeps the pixels' layout, the
        // rings' cost over the disc ignores the square's corners (often background, which biases the ZNCC peak)
        // and their phase is a second reading of the angle. Both judged; the rings' alone when within a pixel.
        const cv::Rect near = cv::Rect(p->top_left.x - kProposalReach, p->top_left.y - kProposalReach,
                                       2 * kProposalReach + 1, 2 * kProposalReach + 1) &
                              positions;
        SearchOptions local = options;
        local.strategy = SearchStrategy::exhaustive;
        const MatchResult ring = matcher_->search(grey, near, local, p->top_left);
        last_positions_ += ring.positions;
        if (ring.found) proposed = judge_one(grey, ring, kInf, turn_.predicted());
        if (!ring.found || !within_a_pixel(ring, *p)) {
          Candidate c = judge_one(grey, *p, kInf);
          if (c.evidence < proposed.evidence) {
            // Its ring cost, so the thresholds on the cost see it like any minimum (measured once it is kept).
            // (At the frame's edge the refined square may reach past it: then at the nearest square inside.)
            const cv::Point at(std::clamp(c.match.top_left.x, 0, grey.cols - size_),
                               std::clamp(c.match.top_left.y, 0, grey.rows - size_));
            c.match.cost = matcher_->cost_at(grey, at);
            std::swap(proposed, c);
          }
        }
        if (proposed.evidence <= t.typical) return proposed;
      }
    }
    options.strategy = params_.window_search;
    const std::vector<MatchResult> minima = matcher_->search_minima(grey, positions, options, hint);
    last_positions_ += minima.front().positions;
    Candidate best = judge(grey, minima, t);
    return proposed.evidence < best.evidence ? proposed : best;
  }

  /// The whole working image searched (through the pyramid where the template has room for a level, else by
  /// `reacquire_search`): its kWholeFrameCandidates lowest distinct minima, the best judged. Converts the whole working
  /// image to grey in `f` (once per frame).
  Candidate search_whole(Frame& f, cv::Point hint, const DtmThresholds& t) {
    if (f.region != f.working) {
      f.region = f.working;
      f.grey = working_grey(f.frame, f.working, f.k);
    }
    SearchOptions options = base_options();
    options.strategy = params_.reacquire_search;
    options.coarse_step = t.coarse_step;
    if (options.coarse_step <= 1) options.strategy = SearchStrategy::exhaustive;
    options.matches = params_.verify ? kWholeFrameCandidates : 1;
    const cv::Rect positions(0, 0, f.grey.cols, f.grey.rows);
    const std::vector<MatchResult> minima = pyramid_levels() > 0
                                                ? pyramid_.search(*matcher_, template_, params_.criterion_params(), f.grey, positions, options, hint)
                                                : matcher_->search_minima(f.grey, positions, options, hint);
    last_positions_ += minima.front().positions;
    return judge(f.grey, minima, t);
  }

  /// `hold_distinct`: true when a match (in the coordinates of `grey`, the window's region) stands out from the
  /// window's other minima: its evidence `e` is nearer the target's typical level m than the best rival's, the
  /// lowest evidence r of up to kDistinctRivals distinct other minima of the rings' cost over `positions` (any
  /// cost: the runner-up filter would leave out exactly the minima that look like an occluded target), e < (m+r)/2.
  /// False when there is no other minimum: then nothing shows that the match stands out.
  bool stands_out(const cv::Mat& grey, const cv::Rect& positions, const MatchResult& match, double e,
                  const DtmThresholds& t) {
    SearchOptions options = base_options();
    options.strategy = SearchStrategy::exhaustive;
    options.matches = kDistinctRivals + 1;
    const cv::Rect reach = positions & cv::Rect(0, 0, grey.cols - size_ + 1, grey.rows - size_ + 1);
    if (reach.empty()) return false;
    const std::vector<MatchResult> minima = matcher_->search_minima(grey, reach, options, match.top_left);
    last_positions_ += minima.front().positions;
    double rival = kInf;
    for (const MatchResult& m : minima) {
      if (!m.found || same_place(m, match)) continue;
      rival = std::min(rival, judge_one(grey, m, t.typical).evidence);
    }
    return std::isfinite(rival) && e < (t.level + rival) / 2.0;
  }

  /// The best of a search's minima. With `verify`, each is judged (`judge_one`, the full-turn retry when its u is
  /// above the typical level) and the lowest evidence wins. Without, the cheapest (the first).
  Candidate judge(const cv::Mat& grey, const std::vector<MatchResult>& minima, const DtmThresholds& t) {
    Candidate best;
    if (!params_.verify) {
      best.match = minima.front();
      best.evidence = best.match.found ? best.match.cost : kInf;
      return best;
    }
    for (const MatchResult& m : minima) {
      if (!m.found) continue;
      Candidate c = judge_one(grey, m, t.typical);
      if (c.evidence < best.evidence) std::swap(best, c);
    }
    return best;
  }

  /// One match verified (`verify`: at the rings' angle, retried over a full turn when its u is above `bound`; at
  /// `other_angle` too when it is finite, the lower u kept), moved to its lowest u (`refine`); its evidence e is
  /// that u.
  Candidate judge_one(const cv::Mat& grey, const MatchResult& m, double bound, double other_angle = kNaN) {
    Candidate c;
    c.match = m;
    c.evidence = verify(grey, m, bound, c.sample, c.angle);
    if (std::isfinite(other_angle) && other_angle != c.angle) {
      Disc& other = neighbour_samples_[0];
      sample_disc(grey, m, other_angle, other);
      const double u = disagreement(other);
      if (u < c.evidence) {
        c.evidence = u;
        c.angle = other_angle;
        std::swap(c.sample, other);
      }
    }
    if (params_.refine) refine(grey, c);
    return c;
  }

  /// `pyramid`: the levels of the whole-frame search's coarse stage (0: no pyramid, or the template is too small for
  /// one level).
  [[nodiscard]] int pyramid_levels() const { return params_.pyramid ? RingPyramid::levels(size_) : 0; }

  void remember(std::deque<double>& values, double v) const {
    values.push_back(v);
    while (values.size() > static_cast<std::size_t>(params_.calibration_frames)) values.pop_front();
  }

  /// Median and spread of a calibration sample, the first-frame prior until there are kMinCalibrationSamples.
  [[nodiscard]] static Robust statistics(const std::deque<double>& values, double prior) {
    Robust r = robust(values);
    if (values.size() < kMinCalibrationSamples) {
      r.median = std::max(prior, values.empty() ? 0.0 : r.median);
      r.sigma = 0.0;
    }
    return r;
  }

  DtmThresholds current_thresholds() const {
    DtmThresholds t;
    // The paper's thresholds on the ring cost.
    const Robust cost = statistics(costs_, prior_cost_);
    t.occlusion = params_.occlusion_threshold > 0.0
                      ? params_.occlusion_threshold
                      : std::max({params_.occlusion_ratio * cost.median, cost.median + 6.0 * cost.sigma,
                                  kMinOcclusionCost});
    t.update = params_.similarity_threshold > 0.0
                   ? 1.0 / params_.similarity_threshold
                   : std::max(params_.update_ratio * cost.median, cost.median + 2.0 * cost.sigma);
    t.distance = params_.distance_threshold > 0.0 ? params_.distance_threshold : kDistanceFraction * size_;
    t.coarse_step = params_.coarse_step > 0 ? params_.coarse_step : automatic_coarse_step(size_);
    // The decision layer's, on the evidence e.
    const Robust e = statistics(evidence_, prior_evidence_);
    const double m = e.median;
    const double s = std::max({e.sigma, kMinRelativeSpread * m, kMinRelativeSpread * prior_evidence_});
    t.typical = m + kTypicalSpreads * s;
    t.reacquire = m + kReacquireSpreads * s;
    t.lost = m + kLostSpreads * s;
    if (evidence_.size() < kMinCalibrationSamples) t.lost = std::max(t.lost, kUncalibratedLost);
    t.level = m;
    t.spread = s;
    if (evidence_.size() >= kMinCalibrationSamples) t.measured_spread = e.sigma;
    t.first_frame = prior_evidence_;
    return t;
  }

  /// The matched patch P_t without verification: the frame around the sub-pixel match, turned back to the
  /// template's orientation (by the rotation the rings' first harmonics show there, measured only on the frames
  /// that update) when `align`, as an (N+2)×(N+2) CV_32F patch like the template.
  [[nodiscard]] cv::Mat aligned_patch(const cv::Mat& grey, const MatchResult& match, bool align) {
    const double a = align ? matcher_->rotation_at(grey, match.top_left) : 0.0;
    return turned_patch(grey, match, std::isfinite(a) ? a : 0.0);
  }

  /// The frame around the sub-pixel match turned by −`angle` degrees, as an (N+2)×(N+2) CV_32F patch like the
  /// template (at the target's zoom in the working image).
  [[nodiscard]] cv::Mat turned_patch(const cv::Mat& grey, const MatchResult& match, double angle) const {
    return geometry_.turned_patch(grey, match, angle, zoom_);
  }

  /// The disagreement of the match with the template once turned back to the template's orientation, the rotation
  /// read from the rings' first harmonics. Their phase is unreliable on a nearly symmetric target (its first
  /// harmonics are weak), so a disagreement above `bound` (the level that would reject the match) is retried at
  /// every kRetryTurnDeg step of a full turn and refined by ±kRetryTurnDeg/3 around the best; the best is kept.
  /// `sample` receives its disc, `angle` its angle.
  double verify(const cv::Mat& grey, const MatchResult& match, double bound, Disc& sample, double& angle) {
    angle = std::isfinite(match.rotation) ? match.rotation : 0.0;
    sample_disc(grey, match, angle, sample);
    double best = disagreement(sample);
    if (best <= bound) return best;
    Disc other;
    const auto consider = [&](double candidate) {
      sample_disc(grey, match, candidate, other);
      const double u = disagreement(other);
      if (u < best) {
        best = u;
        angle = candidate;
        std::swap(sample, other);
      }
    };
    const double start = angle;
    for (double turn = kRetryTurnDeg; turn < 360.0; turn += kRetryTurnDeg) consider(start + turn);
    const double coarse = angle;
    for (const double d : {-kRetryTurnDeg / 3.0, kRetryTurnDeg / 3.0}) consider(coarse + d);
    return best;
  }

  /// The verified match moved by one pixel step toward its lower neighbours (along an axis, or the diagonal between)
  /// when that lowers its disagreement u, the match's angle kept, `c.evidence` its u there. The rings' cost is
  /// rotation-invariant and so flat across a few pixels of the target; u is not.
  void refine(const cv::Mat& grey, Candidate& c) {
    // The four neighbours along the axes (their moments in one pass, see the batched `moments`); each axis moves
    // to its better neighbour when that lowers u, and a move along both is kept only when the diagonal it reaches
    // (sampled then) is lower still: the eight neighbours' answer in a basin, from five samples or four.
    static const std::array<cv::Point, 4> kAxes = {cv::Point(-1, 0), cv::Point(1, 0), cv::Point(0, -1),
                                                   cv::Point(0, 1)};
    std::array<const Disc*, 4> samples{};
    for (std::size_t i = 0; i < kAxes.size(); ++i) {
      sample_disc(grey, moved(c.match, kAxes[i]), c.angle, neighbour_samples_[i]);
      samples[i] = &neighbour_samples_[i];
    }
    const std::array<Moments, 4> m = moments(template_disc_, samples);
    std::array<double, 4> u{};
    for (std::size_t i = 0; i < 4; ++i) u[i] = dtm_disc::disagreement(m[i]);
    const std::size_t x = u[0] < u[1] ? 0 : 1, y = u[2] < u[3] ? 2 : 3;  // each axis's better side
    const bool move_x = u[x] < c.evidence, move_y = u[y] < c.evidence;
    std::size_t best_i = 4;  // none: no neighbour lowers u
    if (move_x && move_y) {
      sample_disc(grey, moved(c.match, kAxes[x] + kAxes[y]), c.angle, neighbour_samples_[4]);
      const double diagonal = disagreement(neighbour_samples_[4]);
      best_i = u[x] < u[y] ? x : y;
      if (diagonal < u[best_i]) {
        c.match = moved(c.match, kAxes[x] + kAxes[y]);
        c.evidence = diagonal;
        std::swap(c.sample, neighbour_samples_[4]);
        return;
      }
    } else if (move_x) {
      best_i = x;
    } else if (move_y) {
      best_i = y;
    }
    if (best_i == 4) return;
    c.match = moved(c.match, kAxes[best_i]);
    c.evidence = u[best_i];
    std::swap(c.sample, neighbour_samples_[best_i]);  // c.sample's buffer is reused for a later neighbour
  }
  /// The match moved by whole pixels.
  [[nodiscard]] static MatchResult moved(MatchResult m, cv::Point d) {
    m.centre = {m.centre.x + d.x, m.centre.y + d.y};
    m.top_left += d;
    return m;
  }

  /// The disagreement of an aligned sample with the template over the disc (dtm_disc::disagreement).
  [[nodiscard]] double disagreement(const Disc& sample) const { return dtm_disc::disagreement(template_disc_, sample); }

  /// The frame around the sub-pixel match turned by −`angle` degrees at the template's disc pixels, scaled by
  /// `zoom` times the target's zoom in the working image.
  void sample_disc(const cv::Mat& grey, const MatchResult& match, double angle, Disc& out, double zoom = 1.0) const {
    geometry_.sample_disc(grey, match, angle, zoom * zoom_, out);
  }

  /// The template's disc pixels in layout order (one side of every verification).
  void refresh_template_disc() {
    template_disc_.disc = geometry_.disc_of(template_);
    template_disc_.update();
  }

  /// The rotation of the template at the match by the rings' first harmonics (0 when they carry no phase).
  [[nodiscard]] double aligned_rotation(const cv::Mat& grey, const MatchResult& match) {
    const double a = matcher_->rotation_at(grey, match.top_left);
    return std::isfinite(a) ? a : 0.0;
  }

  /// `anchor_update`: the chosen match's angle corrected toward the first template (Matthews et al. 2004's drift
  /// correction, for the angle). The verified angle is measured against the current template, whose own
  /// orientation is the blend of every update's: each update's angle error moves it by (1 − W3) of that error, a
  /// random walk that the current template cannot see. Against the sum of both templates' disagreements, at the
  /// verified angle a and at a ± δ (δ: the turn that moves the disc's rim by one pixel), the angle moves to the
  /// parabola's vertex, at most δ away; while the first template fits, its basin is the sharper and holds the
  /// orientation; when it no longer does (the appearance changed), it is flat and the current template decides.
  /// `c.sample` is re-taken at the new angle (`c.angle`).
  void anchor_angle(const cv::Mat& grey, const MatchResult& match, Candidate& c) {
    const double delta = 180.0 / (std::acos(-1.0) * (size_ / 2.0));  // degrees: one pixel at the rim
    std::array<const Disc*, 3> samples{&neighbour_samples_[0], &c.sample, &neighbour_samples_[1]};
    sample_disc(grey, match, c.angle - delta, neighbour_samples_[0]);
    sample_disc(grey, match, c.angle + delta, neighbour_samples_[1]);
    const std::array<Moments, 3> current = moments(template_disc_, samples), first = moments(first_disc_, samples);
    std::array<double, 3> u{};
    for (std::size_t i = 0; i < 3; ++i) u[i] = dtm_disc::disagreement(current[i]) + dtm_disc::disagreement(first[i]);
    const double curvature = u[0] - 2.0 * u[1] + u[2];
    double step = 0.0;  // in units of delta
    if (curvature > 1e-12) {
      step = std::clamp(0.5 * (u[0] - u[2]) / curvature, -1.0, 1.0);
    } else if (std::min(u[0], u[2]) < u[1]) {
      step = u[0] < u[2] ? -1.0 : 1.0;
    }
    if (step == 0.0) return;
    c.angle += step * delta;
    sample_disc(grey, match, c.angle, c.sample);
  }

  /// `scale`: the disagreement of the match (turned by `angle`; `at_size`: its sample at 1 when already taken)
  /// sampled at 1/(1 + δ), 1 and 1 + δ times the template's size, against the current and the first template
  /// (summed); the vertex of the parabola through the three, in log scale and clamped to ±δ, is the frame's
  /// measurement (the current size while neither neighbour beats it), and the scale moves `scale_rate` of the way
  /// to it. The first template is the anchor: each update teaches the current template the size it was sampled
  /// at, so the current template alone would follow any error; the first holds while the update's orientation is
  /// anchored to it (`anchor_update`).
  void estimate_scale(const cv::Mat& grey, const MatchResult& match, double angle, const Disc* at_size = nullptr) {
    const double l = std::log1p(params_.scale_step);
    std::array<double, 3> u{};
    std::array<const Disc*, 3> samples{};
    for (std::size_t i = 0; i < 3; ++i) {
      if (i == 1 && at_size) {  // the verification's own sample: the match at the current size
        samples[i] = at_size;
        continue;
      }
      sample_disc(grey, match, angle, neighbour_samples_[i], std::exp((static_cast<double>(i) - 1.0) * l));
      samples[i] = &neighbour_samples_[i];
    }
    const std::array<Moments, 3> current = moments(template_disc_, samples), first = moments(first_disc_, samples);
    for (std::size_t i = 0; i < 3; ++i) u[i] = dtm_disc::disagreement(current[i]) + dtm_disc::disagreement(first[i]);
    // The scale changes only when a neighbour beats the current size: a parabola's vertex is biased by any
    // asymmetry of the basin (a still target, u = 0 at 1, would drift). Then toward the better side, by the vertex
    // where the three bend upward (at least half a step, the point where that side starts to win), else a full step.
    double step = 0.0;  // in units of l
    if (std::min(u[0], u[2]) < u[1]) {
      const double side = u[0] < u[2] ? -1.0 : 1.0;
      const double curvature = u[0] - 2.0 * u[1] + u[2];
      step = curvature > 1e-12 ? side * std::clamp(std::abs(0.5 * (u[0] - u[2]) / curvature), 0.5, 1.0) : side;
    }
    scale_ = std::clamp(scale_ * std::exp(params_.scale_rate * step * l), kMinScale, kMaxScale);
  }

  /// Eq. (16): TM_t = W3·TM_{t−1} + (1 − W3)·P_t, with P_t the matched patch (turned back to the template's
  /// orientation when `align_update`), sampled at the sub-pixel match. With `robust_update`, only where P_t agrees
  /// with the template: P_t is fitted to the template by gain and offset (least squares over the square), and a
  /// pixel whose residual is more than kOutlierSpreads robust standard deviations (1.4826·MAD of this patch's
  /// residuals) keeps its template value. An occluder arriving over the target, a specular glint, changes a part of
  /// the square abruptly and stays out; a change of the whole appearance (illumination, a slow turn) moves every
  /// pixel a little and is blended.
  void update_template(const cv::Mat& patch) {
    const double w3 = params_.blend_weight;
    if (!params_.robust_update) {
      cv::addWeighted(template_, w3, patch, 1.0 - w3, 0.0, template_);
    } else {
      // Standardised residual per pixel of the square: patch and template each brought to zero mean and unit
      // spread over the disc (the verification's moments).
      const Moments mo = moments(template_disc_, geometry_.disc_of(patch));
      if (!(mo.var_a > 0.0 && mo.var_b > 0.0)) return;
      const auto ia = static_cast<float>(1.0 / std::sqrt(mo.var_a)), ib = static_cast<float>(1.0 / std::sqrt(mo.var_b));
      const auto ma = static_cast<float>(mo.mean_a), mb = static_cast<float>(mo.mean_b);
      CV_Assert(template_.isContinuous() && patch.isContinuous() && patch.total() == template_.total());
      float* t = template_.ptr<float>();
      const float* q = patch.ptr<float>();
      const std::size_t n = template_.total();
      residuals_.resize(n);
      const float* residual = residuals_.data();
      squared_residuals(t, q, n, ma, ia, mb, ib, residuals_.data());
      // The limit: kOutlierSpreads robust standard deviations of the residual, this patch's own (1.4826·MAD,
      // robust while less than half the square is covered). One limit for every pixel: per-pixel spreads would
      // learn an occluder's pixels as unreliable and then let it in.
      // The median from every kMedianStride-th pixel (a fifth of the square, spread over every row: 274 of the
      // 1 369 pixels of a 35 px template): the same robust level within a few percent, at a fifth of the cost.
      sorted_.clear();
      for (std::size_t i = 0; i < n; i += kMedianStride) sorted_.push_back(residual[i]);
      const auto mid = sorted_.begin() + static_cast<std::ptrdiff_t>(sorted_.size() / 2);
      std::nth_element(sorted_.begin(), mid, sorted_.end());
      const float limit =
          static_cast<float>(kMadToSigma * kMadToSigma * kOutlierSpreads * kOutlierSpreads) * *mid;
      blend_inliers(t, q, residual, n, static_cast<float>(w3), static_cast<float>(1.0 - w3), limit);
    }
    matcher_->set_template(template_);
    pyramid_.invalidate();
    refresh_template_disc();
  }

  /// The working image's resolution (working pixels per frame pixel) for the current scale: base_k / scale, on a
  /// grid of steps of `scale_step` (the nearest to it). The search is insensitive to a few percent of scale, and
  /// resampling the window costs as much as searching it: the working image is resampled only when the scale has
  /// moved half a step away from the grid point it works at (a target at its initial size and below the cap is not
  /// resampled at all).
  /// The remainder, zoom_ = scale · k / base_k within (1 + scale_step)^±½, is sampled by the verification, the
  /// scale estimate and the template update.
  [[nodiscard]] double working_resolution() const {
    const double l = std::log1p(params_.scale_step);
    return base_k_ * std::exp(-std::round(std::log(scale_) / l) * l);
  }

  /// `redetect`: the target model searches the whole frame after a loss, or after a frame it did not vouch for.
  [[nodiscard]] bool redetecting() const { return params_.target_model && params_.redetect && model_.initialised(); }

  /// The target model's most confident whole-frame detection at the current size and a step either side
  /// (kRedetectStep), and at the first frame's size: returned when its confidence is at least kRedetectConfidence
  /// and kRedetectMargin above the most confident detection elsewhere, and, when the tracker has a `current` box,
  /// more confident than that box and elsewhere (IoU < ½).
  std::optional<TargetDetection> redetect(const cv::Mat& frame, const std::optional<Box>& current) {
    const cv::Size2d now(box_size_.x * scale_, box_size_.y * scale_);
    std::vector<cv::Size2d> sizes = {now, now * (1.0 / kRedetectStep), now * kRedetectStep};
    if (std::abs(std::log(scale_)) > std::log(kRedetectStep) / 2.0) sizes.emplace_back(box_size_.x, box_size_.y);
    const std::vector<TargetDetection> found = model_.detect(frame, sizes);
    if (found.empty() || found.front().evidence.confidence < kRedetectConfidence) return std::nullopt;
    const TargetDetection& best = found.front();
    // The best of a whole frame's search is the best of many chances: it must also stand out from the most
    // confident detection elsewhere (the same place at another size is not a rival).
    for (std::size_t i = 1; i < found.size(); ++i) {
      if (iou(found[i].box, best.box) >= kSamePlaceOverlap) continue;
      if (best.evidence.confidence - found[i].evidence.confidence < kRedetectMargin) return std::nullopt;
      break;
    }
    if (current) {
      if (iou(best.box, *current) >= 0.5) return std::nullopt;
      if (best.evidence.confidence <= model_.judge(frame, *current).confidence) return std::nullopt;
    }
    return best;
  }

  /// Restarts the track at a detection of the target model: its size sets the scale, the template is the first
  /// frame's again, the predictor and the angle's history start afresh. The frame's result: `reacquired` there.
  TrackResult restart_at(const TargetDetection& d, TrackResult& r) {
    scale_ = std::clamp(std::sqrt(d.box.width * d.box.height / (box_size_.x * box_size_.y)), kMinScale, kMaxScale);
    template_ = first_template_.clone();
    matcher_->set_template(template_);
    pyramid_.invalidate();
    refresh_template_disc();
    lost_ = false;
    coasting_ = 0;
    turn_.reset();
    last_angle_ = 0.0;
    r.measured = d.box.centre();
    predictor_.reset();
    predictor_.add(frame_index_, r.measured);
    r.box = box_at(r.measured);
    r.status = Status::reacquired;
    r.score = d.evidence.confidence;
    r.template_updated = true;
    return r;
  }

  [[nodiscard]] Box box_at(const Point& centre) const {
    return Box{0.0, 0.0, box_size_.x * scale_, box_size_.y * scale_}.centred_at(centre);
  }

  DtmParams declared_;  // as given (reported)
  DtmParams params_;    // with the preset applied
  std::optional<RingMatcher> matcher_;
  TargetModel model_;  // `target_model`: the first frame's memory that judges the claim
  bool claimed_ = true;  // the last frame was claimed (tracking or reacquired)
  int unclaimed_run_ = 0;  // frames in a row not claimed
  double last_angle_ = 0.0;  // the last match's angle (degrees; the target model judges its box turned back by it)
  RingPyramid pyramid_;                    // `pyramid`: the whole-frame search
  int last_positions_ = 0;  // positions the last update's searches visited
  LeastSquaresPredictor predictor_;
  cv::Mat template_;  // (N+2)×(N+2) CV_32F
  cv::Mat first_template_;  // the template as `init` captured it (`redetect` restarts from it)
  int size_ = 0;      // N
  Point box_size_;          // the initial box's size, frame pixels
  double base_k_ = 1.0;     // `max_template`: working pixels per frame pixel at scale 1
  Point offset_;             // the box centre from the square's centre, working pixels at zoom 1
  double zoom_ = 1.0;       // this frame: the target's size in the working image over the template's
  int frame_index_ = 0;
  bool lost_ = false;
  int coasting_ = 0;
  std::deque<double> costs_;               // ring costs of the accepted tracking frames (the paper's thresholds)
  std::deque<double> evidence_;            // their evidence e (the decision layer's thresholds)
  Reference template_disc_;                // the template's disc pixels, see refresh_template_disc
  Reference first_disc_;                   // the first template's (the scale estimate's anchor)
  double scale_ = 1.0;                     // the target's size over its initial size
  dtm_proposal::TurnPredictor turn_;       // the angle the target is expected at (`predict_turn`)
  dtm_proposal::TurnedProposal proposal_;  // `turned_proposal`
  dtm_disc::Geometry geometry_;            // where the verification samples the template's disc and square
  std::array<Disc, 8> neighbour_samples_;  // refine's and estimate_scale's samples (buffers kept between frames)
  std::vector<float> residuals_, sorted_;  // `robust_update`'s squared residuals (buffers kept between frames)
  double prior_evidence_ = kMaxPriorCost;
  double prior_cost_ = kMaxPriorCost;
  double last_distance_ = kNaN;
  double last_agreement_ = kNaN;
};

}  // namespace

std::unique_ptr<DtmTracker> create_dtm(const DtmParams& params) {
  params.validate();
  return std::make_unique<Dtm>(params);
}

std::unique_ptr<Tracker> create_dtm_tracker(const DtmParams& params) { return create_dtm(params); }

}  // namespace tmtrack
