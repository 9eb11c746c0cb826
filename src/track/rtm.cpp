#include "tmtrack/track/rtm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/image.hpp"
#include "match/prepared_ncc.hpp"
#include "tmtrack/match/ncc.hpp"
#include "track/rtm_templates.hpp"

namespace tmtrack {

void RtmParams::validate() const {
  require(std::isfinite(window_scale) && window_scale >= 1.0 && window_scale <= 10.0, "rtm.window_scale", window_scale,
          "in [1, 10]");
  require(max_template == 0 || max_template >= 8, "rtm.max_template", max_template, "0 (off) or >= 8");
  require(resize_every_rows >= 1, "rtm.resize_every_rows", resize_every_rows, ">= 1");
  require(std::isfinite(camera_height_m) && camera_height_m > 0.0, "rtm.camera_height_m", camera_height_m, "> 0");
  require(std::isfinite(camera_tilt_rad) && camera_tilt_rad >= 0.0 && camera_tilt_rad < std::numbers::pi / 2,
          "rtm.camera_tilt_rad", camera_tilt_rad, "in [0, pi/2)");
  require(std::isfinite(focal_px) && focal_px > 0.0, "rtm.focal_px", focal_px, "> 0");
  require(std::isfinite(cx), "rtm.cx", cx, "finite");
  require(std::isfinite(cy), "rtm.cy", cy, "finite");
  require(std::isfinite(scale_step) && scale_step > 0.0 && scale_step <= 0.5, "rtm.scale_step", scale_step,
          "in (0, 0.5]");
  require(std::isfinite(scale_anchor_weight) && scale_anchor_weight >= 0.0 && scale_anchor_weight <= 1.0,
          "rtm.scale_anchor_weight", scale_anchor_weight, "in [0, 1]");
  require(std::isfinite(scale_min_gain) && scale_min_gain >= 0.0 && scale_min_gain <= 1.0, "rtm.scale_min_gain",
          scale_min_gain, "in [0, 1]");
  require(std::isfinite(scale_margin_spread) && scale_margin_spread >= 0.0, "rtm.scale_margin_spread",
          scale_margin_spread, ">= 0");
  require(std::isfinite(omega) && omega > 0.0 && omega <= 1.0, "rtm.omega", omega, "in (0, 1]");
  require(std::isfinite(mu) && mu >= 0.0 && mu <= 1.0, "rtm.mu", mu, "in [0, 1]");
  require(std::isfinite(correction_min_overlap) && correction_min_overlap > 0.0 && correction_min_overlap <= 1.0,
          "rtm.correction_min_overlap", correction_min_overlap, "in (0, 1]");
  require(std::isfinite(correction_context) &&
              (correction_context == 0.0 || (correction_context >= 1.0 && correction_context <= 10.0)),
          "rtm.correction_context", correction_context, "0 (whole frames) or in [1, 10]");
  require(std::isfinite(coast_below) && coast_below >= 0.0 && coast_below <= 1.0, "rtm.coast_below", coast_below,
          "in [0, 1]");
  require(lost_after_frames >= 0, "rtm.lost_after_frames", lost_after_frames, ">= 0");
  require(
      std::isfinite(recovery_window_scale) &&
          (recovery_window_scale == 0.0 || (recovery_window_scale >= window_scale && recovery_window_scale <= 20.0)),
      "rtm.recovery_window_scale", recovery_window_scale, "0 (off) or in [window_scale, 20]");
  require(std::isfinite(recovery_below) && recovery_below >= 0.0 && recovery_below <= 1.0, "rtm.recovery_below",
          recovery_below, "in [0, 1]");
  require(std::isfinite(reacquire_above) && reacquire_above >= 0.0 && reacquire_above <= 1.0, "rtm.reacquire_above",
          reacquire_above, "in [0, 1]");
  kalman.validate();
  detector.validate();
}

template <>
std::span<const std::string_view> enum_names<RtmPreset>() {
  static constexpr std::array<std::string_view, 2> names = {"tmtrack", "paper"};
  return names;
}

RtmParams RtmParams::effective() const {
  RtmParams p = *this;
  if (preset == RtmPreset::paper) {
    p.resize = true;
    p.colour = true;
    p.window_scale = 2.0;
    p.resize_every_rows = 10;
    p.scale_estimation = false;
    p.scale_with_geometry = false;
    p.max_template = 0;
    p.correction = true;
    p.correction_on_decay = false;
    p.recovery_window_scale = 0.0;
    p.reacquire_whole_frame = false;
    p.claim_evidence = false;
    p.lost_without_evidence = false;
  }
  return p;
}

namespace {

/// Resizing needs the template's bottom edge at least this many rows below the horizon.
constexpr double kMinRowsBelowHorizon = 1.0;
/// Resized templates smaller than this (pixels, either side) are not matched.
constexpr int kMinResizedSide = 4;
/// The scale search looks for each candidate scale's best placement within this fraction of the object's larger
/// side around the position match (plus one pixel): a change of scale moves the best placement by a pixel or two.
constexpr double kScaleSearchRadius = 0.05;
/// The scale margin (`scale_margin_spread`) is measured over the scores of this many recent tracking frames, once
/// at least kMarginMinFrames are known.
constexpr std::size_t kMarginFrames = 30;
constexpr std::size_t kMarginMinFrames = 8;
/// The whole-frame search while lost (`reacquire_coarse`) first runs at a resolution where the template's larger
/// side has this many pixels.
constexpr int kCoarseSide = 16;
/// `claim_evidence`: the peak must beat the best placement off it by this many spreads of the score, and at least
/// by kMinClaimGap.
constexpr double kClaimGapSpreads = 3.0;
constexpr double kMinClaimGap = 0.05;
/// ... off the peak: placements whose centre is at least this fraction of the template's size from the peak's,
/// either way. A quarter: along an edge or a line (the aperture problem) a template slid by a quarter of its size
/// still matches nearly as well, on a textured target it does not.
constexpr double kClaimPeakRadius = 0.25;
/// At most this many scale searches per frame (each step at most `scale_step`) without geometry; with it, one.
constexpr int kScaleIterations = 3;
/// With geometry, the image's correction of the geometry's size stays within this fraction (either way): the
/// geometry is the model of the scene, the image only trims its errors (a horizon a few rows off, a box that is
/// not quite the object's).
constexpr double kMaxGeometryCorrection = 0.3;

/// A frame in the correlation's colour space, converted only where it is read: a BGR frame tracked in grey is
/// converted region by region (the search windows are a small part of the frame, and converting the whole frame
/// cost more than the match); the conversion is per pixel, so a region is what the whole frame's conversion holds
/// there.
class ModeImage {
 public:
  ModeImage(const cv::Mat& frame, Correlation mode) : frame_(frame), mode_(mode) {}

  [[nodiscard]] cv::Rect bounds() const { return {0, 0, frame_.cols, frame_.rows}; }

  /// `rect` clipped to the frame, in the correlation's colour space: a view of the frame when it already is, else
  /// a converted copy.
  [[nodiscard]] cv::Mat region(const cv::Rect& rect) const {
    const cv::Mat roi = frame_(rect & bounds());
    if (mode_ == Correlation::grey) return to_grey(roi);
    if (roi.channels() == 3) return roi;
    cv::Mat bgr;
    cv::cvtColor(roi, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }

  /// `rect` (inside the frame) resampled to `size` by area averaging, in the correlation's colour space: resampled
  /// first, converted after (both are linear per pixel, so this is the conversion's resampling up to rounding, at a
  /// fraction of the cost).
  [[nodiscard]] cv::Mat resized_region(const cv::Rect& rect, cv::Size size) const {
    cv::Mat small;
    cv::resize(frame_(rect), small, size, 0, 0, cv::INTER_AREA);
    if (mode_ == Correlation::grey) return to_grey(small);
    if (small.channels() == 3) return small;
    cv::Mat bgr;
    cv::cvtColor(small, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }

  /// The whole frame in the correlation's colour space (converted once).
  const cv::Mat& whole() {
    if (whole_.empty()) whole_ = region(bounds());
    return whole_;
  }

 private:
  const cv::Mat& frame_;
  Correlation mode_;
  cv::Mat whole_;
};

class RtmTracker final : public Tracker {
 public:
  explicit RtmTracker(const RtmParams& params) : params_(params), kalman_(params.kalman), camera_(params.camera()) {}

  std::string_view name() const override { return "rtm"; }
  std::vector<ParamEntry> params() const override { return param_entries(params_); }

 protected:
  void do_init(const cv::Mat& frame, const Box& box) override {
    // A grey frame read as BGR (three equal channels) is tracked in grey, exactly like the grey frame itself.
    mode_ = params_.colour && has_colour(frame) ? Correlation::colour : Correlation::grey;
    ModeImage image(frame, mode_);
    capture_template(image, box, true);
    kalman_.reset(box.centre());
    previous_score_ = std::numeric_limits<double>::quiet_NaN();  // Eq. (8)'s drop starts from the first real score
    recent_scores_.clear();
    rejected_ = 0;
    unconfirmed_ = 0;
    lost_ = false;
    frame_index_ = 0;
    keep_detector_region(frame);
  }

  TrackResult do_update(const cv::Mat& frame) override {
    ++frame_index_;
    TrackResult r;
    ModeImage image(frame, mode_);
    const Point predicted = kalman_.predict();
    r.predicted = predicted;

    // Search window: window_scale × the object's size, centred on the prediction (Section III). While lost: the
    // whole frame, when reacquire_whole_frame is on.
    const bool whole_frame = lost_ && params_.reacquire_whole_frame;
    const cv::Rect window = whole_frame ? image.bounds() : search_window(predicted, params_.window_scale);
    WindowMatch m = whole_frame ? match_whole_frame(image) : match(image, window);
    if (!whole_frame && m.score < params_.recovery_below && params_.recovery_window_scale > 0.0) {
      WindowMatch wide = match(image, search_window(predicted, params_.recovery_window_scale));
      if (wide.score > m.score) m = std::move(wide);
    }
    r.cost = m.peak;
    r.score = m.score;
    // A lost track is reacquired only by a strong match (a whole-frame search finds chance matches).
    const double accept_from = lost_ ? std::max(params_.reacquire_above, params_.coast_below) : params_.coast_below;
    const bool matched = m.box.valid() && m.score >= accept_from;
    if (m.box.valid()) r.measured = m.box.centre();
    // At the working resolution the match's box has the working template's size, rounded to working pixels: the
    // box keeps the template's size at full resolution.
    Box measurement = k_ < 1.0 && !resize_active_ && m.box.valid() ? full_box(m.box.centre()) : m.box;
    bool accepted = matched;
    // The scale from the image: the size the match suggests, corrected by the 1-D scale search.
    if (matched && params_.scale_estimation && (!resize_active_ || params_.scale_with_geometry) && !whole_frame) {
      measurement = estimate_scale(image, m);
    }

    // Template correction, Eq. (8): peak(i−1) − peak(i) > Ω or peak(i) < μ; the detector runs on the window the
    // match came from. Not while lost: there is no trustworthy region to run the detector on.
    // Beyond the paper (`correction_on_decay`): also when the score has sunk by more than Ω below the first score of
    // the current template, a slow decay the frame-to-frame test misses.
    if (!lost_ && std::isnan(reference_score_)) reference_score_ = m.score;
    const bool decayed = params_.correction_on_decay && reference_score_ - m.score > params_.omega;
    const bool dropped = std::isfinite(previous_score_) && previous_score_ - m.score > params_.omega;
    if (params_.correction && !lost_ && (dropped || m.score < params_.mu || decayed)) {
      // The expected box has the estimated size: a template re-cut at a stale size after a change of scale would
      // hold background (a shrinking object) or part of the object only (a growing one).
      const Box expected = matched ? measurement : object_box(predicted);
      if (const auto detected = detect_object(frame, m.window, expected)) {
        measurement = *detected;
        capture_template(image, measurement, false);
        accepted = true;
        r.template_updated = true;
      } else if (matched && m.score >= params_.mu && (!params_.claim_evidence || evidence_present(image, measurement))) {
        // Fallback: re-cut the template at the (still trusted) matched box.
        capture_template(image, measurement, false, false);
        r.template_updated = true;
      }
    }
    previous_score_ = m.score;

    // The claim (`claim_evidence`, beyond the paper): `tracking` only when the evidence says the target is there.
    // A lost track is not reacquired without it; a tracked one keeps following the match, reported `lost`.
    bool present = true;
    if (accepted && params_.claim_evidence) {
      present = evidence_present(image, measurement);
      r.score = evidence_;
      if (lost_ && !present) accepted = false;
    }

    if (accepted) {
      if (lost_) kalman_.reset(measurement.centre());  // a jump across the frame: start the filter afresh
      const Point filtered = lost_ ? measurement.centre() : kalman_.correct(measurement.centre());
      size_ = {measurement.width, measurement.height};
      r.box = object_box(filtered);
      if (!lost_) {
        recent_scores_.push_back(m.score);
        if (recent_scores_.size() > kMarginFrames) recent_scores_.pop_front();
      }
      r.status = !present ? Status::lost : lost_ ? Status::reacquired : Status::tracking;
      rejected_ = 0;
      lost_ = false;
      // `lost_without_evidence`: a match followed for more than lost_after_frames frames without the evidence is
      // not the target; the track is lost and searched for over the whole frame.
      unconfirmed_ = present ? 0 : unconfirmed_ + 1;
      if (params_.lost_without_evidence && unconfirmed_ > params_.lost_after_frames) {
        kalman_.set_velocity({0.0, 0.0});
        lost_ = true;
        unconfirmed_ = 0;
      }
    } else {
      ++rejected_;
      if (rejected_ > params_.lost_after_frames) {
        if (!lost_) kalman_.set_velocity({0.0, 0.0});  // stop drifting; search around the last position
        lost_ = true;
        r.status = Status::lost;
      } else {
        // The prediction, its centre kept inside the frame (a coasting prediction runs on at constant velocity).
        const Point inside{std::clamp(predicted.x, 0.0, static_cast<double>(frame.cols)),
                           std::clamp(predicted.y, 0.0, static_cast<double>(frame.rows))};
        r.box = object_box(inside);
        r.status = Status::coasting;
      }
    }
    r.velocity = kalman_.velocity();
    keep_detector_region(frame);
    return r;
  }

 private:
  /// Cuts the template at `box`: the track's first (`first`: init) or a correction's.
  void capture_template(const ModeImage& image, const Box& box, bool first, bool confirmed = true) {
    const cv::Rect rect = box.to_rect() & image.bounds();
    if (first) {
      templates_.start(image.region(rect), mode_);
    } else {
      templates_.recapture(image.region(rect));
    }
    template_confirmed_ = confirmed;
    // The working resolution (`max_template`), chosen for each captured template.
    const int side = std::max(rect.width, rect.height);
    k_ = params_.max_template > 0 && side > params_.max_template ? double(params_.max_template) / side : 1.0;
    template_ = k_ < 1.0 ? resampled(templates_.captured(), working_size(rect.width, rect.height))
                         : templates_.captured();
    template_scale_ = 1.0;
    template_bottom_ = rect.y + rect.height;
    size_ = {static_cast<double>(rect.width), static_cast<double>(rect.height)};
    resize_active_ = params_.resize && template_bottom_ > camera_.horizon_row() + kMinRowsBelowHorizon;
    reference_score_ = std::numeric_limits<double>::quiet_NaN();  // the next match's score becomes the reference
    if (params_.claim_evidence) {
      distractor_ = distractor_level(image, Box::from_rect(rect), templates_.captured_at(template_.size()));
      if (first) anchor_distractor_ = distractor_;
    }
  }

  Box object_box(const Point& centre) const { return Box{0.0, 0.0, size_.x, size_.y}.centred_at(centre); }

  /// The evidence that the target is at `box` (`claim_evidence`), kept in evidence_ (a score in [0, 1]). In the
  /// search window around the box (window_scale times its size), the current template's response has its peak and
  /// its best placement off the peak (the placement's centre at least half the template's size from the peak's,
  /// either way: Mishra et al.'s false peaks, Figure 6). Present when
  ///  - the peak is at least coast_below and beats the template's distractor level (the best score it had off
  ///    the target in the widest search window of the frame it was captured in: what the background offered it)
  ///    by the claim gap;
  ///  - the peak stands out: it beats the best placement off it by the claim gap too (kClaimGapSpreads times the
  ///    spread of the score measured in the sequence, at least kMinClaimGap) — a flat response (a plain region, an
  ///    edge, a repeated pattern) has no one place the target is at;
  ///  - a template re-cut at a match (correction's fallback, not confirmed by the detector) is confirmed by the
  ///    first template, whose best score around the box is at least coast_below and its own distractor level.
  /// evidence_ = the peak less the off-peak score's excess over peak − gap, clamped to [0, 1] (the lower of that
  /// and the first template's score when it is asked).
  bool evidence_present(const ModeImage& image, const Box& box) {
    PreparedTemplate& templ = templates_.captured_at(working_size(box.width, box.height));
    const Working w = working(image, search_window_of(box, params_.window_scale));
    evidence_ = 0.0;
    if (w.image.cols < templ.size().width || w.image.rows < templ.size().height) return false;
    int channels = 0;
    cv::Mat map = templ.correlate(w.image, &channels);
    double best = -1.0;
    cv::Point at;
    cv::minMaxLoc(map, nullptr, &best, nullptr, &at);
    const double peak = best < 0.0 ? 0.0 : peak_score(best, channels);
    const double off = off_target_best(map, at, templ.size(), channels, kClaimPeakRadius);
    const double gap = std::max(kMinClaimGap, kClaimGapSpreads * score_spread());
    bool present = peak >= params_.coast_below && peak - distractor_ >= gap && peak - off >= gap;
    evidence_ = std::clamp(peak - std::max(0.0, off - (peak - gap)), 0.0, 1.0);
    if (!template_confirmed_) {
      const int radius = 1 + static_cast<int>(std::ceil(kScaleSearchRadius * std::max(box.width, box.height)));
      const cv::Rect region =
          Box{0.0, 0.0, box.width + 2.0 * radius, box.height + 2.0 * radius}.centred_at(box.centre()).to_rect();
      const double first = score_in(image, region, templates_.anchor_at(working_size(box.width, box.height)));
      present = present && first >= params_.coast_below && first - anchor_distractor_ >= gap;
      evidence_ = std::min(evidence_, first);
    }
    return present;
  }

  /// The best score of a response `map` (correlation units, `channels` maps multiplied) off the placement `at`:
  /// placements whose centre is at least half the template's size (`templ`) from it, either way. 0 when none.
  static double off_target_best(cv::Mat& map, cv::Point at, cv::Size templ, int channels, double fraction) {
    const int hx = std::max(1, static_cast<int>(std::lround(templ.width * fraction)));
    const int hy = std::max(1, static_cast<int>(std::lround(templ.height * fraction)));
    const cv::Rect near = cv::Rect(at.x - hx + 1, at.y - hy + 1, 2 * hx - 1, 2 * hy - 1) & cv::Rect(0, 0, map.cols, map.rows);
    if (!near.empty()) map(near).setTo(-1.0f);
    double best = -1.0;
    cv::minMaxLoc(map, nullptr, &best);
    return best < 0.0 ? 0.0 : peak_score(best, channels);
  }

  /// The distractor level of `templ` (working size) in `image` around `box` (the target, frame pixels): its best
  /// score over the widest search window's placements off the target. 0 when the window holds no such placement.
  double distractor_level(const ModeImage& image, const Box& box, PreparedTemplate& templ) const {
    const double scale = std::max(params_.window_scale, params_.recovery_window_scale);
    const Working w = working(image, search_window_of(box, scale));
    if (w.image.cols < templ.size().width || w.image.rows < templ.size().height) return 0.0;
    int channels = 0;
    cv::Mat map = templ.correlate(w.image, &channels);
    const cv::Point at(static_cast<int>(std::lround((box.x - w.full.x) * w.kx)),
                       static_cast<int>(std::lround((box.y - w.full.y) * w.ky)));
    return off_target_best(map, at, templ.size(), channels, 0.5);
  }

  cv::Rect search_window_of(const Box& box, double scale) const {
    const double w = scale * box.width;
    const double h = scale * box.height;
    return Box{0.0, 0.0, w, h}.centred_at(box.centre()).to_rect();
  }

  /// The whole-frame search while lost: at a coarse resolution where the template's larger side is kCoarseSide
  /// working pixels (when it is larger), then at the working resolution in the search window around the coarse
  /// match. With geometry (row-wise resizing), the whole frame at the working resolution.
  WindowMatch match_whole_frame(ModeImage& image) {
    const int side = std::max(template_.cols, template_.rows);
    if (resize_active_ || !params_.reacquire_coarse || side <= kCoarseSide) return match(image, image.bounds());
    const double c = static_cast<double>(kCoarseSide) / side;
    const cv::Size coarse(std::max(kMinResizedSide, static_cast<int>(std::lround(template_.cols * c))),
                          std::max(kMinResizedSide, static_cast<int>(std::lround(template_.rows * c))));
    const WindowMatch first = match_in(image, image.bounds(), templates_.captured_at(coarse), k_ * c);
    if (!first.box.valid()) return first;
    return match(image, search_window(first.box.centre(), params_.window_scale));
  }

  /// The box of the working template's size at full resolution (the captured size times `template_scale_`).
  Box full_box(const Point& centre) const {
    const cv::Mat& captured = templates_.captured();
    return Box{0.0, 0.0, captured.cols * template_scale_, captured.rows * template_scale_}.centred_at(centre);
  }

  /// A size at full resolution in working pixels (rounded, at least kMinResizedSide).
  cv::Size working_size(double width, double height) const {
    return {std::max(kMinResizedSide, static_cast<int>(std::lround(width * k_))),
            std::max(kMinResizedSide, static_cast<int>(std::lround(height * k_)))};
  }

  /// A region of the frame at the working resolution: `image` holds the rectangle `full` of the frame (clipped to
  /// it) resampled by (kx, ky), the ratio of the sizes, ≈ k_ (1 and a view of the frame without `max_template`).
  struct Working {
    cv::Mat image;
    cv::Rect full;
    double kx = 1.0;
    double ky = 1.0;
  };
  Working working(const ModeImage& image, const cv::Rect& rect) const { return working(image, rect, k_); }
  Working working(const ModeImage& image, const cv::Rect& rect, double k) const {
    Working w;
    w.full = rect & image.bounds();
    if (w.full.empty()) return w;
    if (k >= 1.0) {
      w.image = image.region(w.full);
      return w;
    }
    const cv::Size size(std::max(1, static_cast<int>(std::lround(w.full.width * k))),
                        std::max(1, static_cast<int>(std::lround(w.full.height * k))));
    w.image = image.resized_region(w.full, size);
    w.kx = static_cast<double>(size.width) / w.full.width;
    w.ky = static_cast<double>(size.height) / w.full.height;
    return w;
  }
  /// A box in `w.image`'s pixels in frame pixels (continuous coordinates: pixel edges map onto pixel edges).
  static Box to_frame(const Working& w, const Box& b) {
    return {w.full.x + b.x / w.kx, w.full.y + b.y / w.ky, b.width / w.kx, b.height / w.ky};
  }

  /// Sets the working template to the captured one resampled by `scale` (never re-cut from a frame).
  void set_template_scale(double scale) {
    template_scale_ = scale;
    const cv::Mat& captured = templates_.captured();
    template_ = resampled(captured, working_size(captured.cols * scale, captured.rows * scale));
  }

  /// The 1-D scale search (not in the paper; `scale_estimation`). The matched size B — the working template's, or
  /// with geometry the size the geometry gives at the matched row (exactly: the band of `resize_every_rows` rows
  /// the match came from is sized at its centre) — times f ∈ {1 − δ, 1, 1 + δ}: for each f the captured template
  /// (and the anchor) resampled to B·f is matched in a small neighbourhood of the position (its best placement
  /// there kept). The scale moves by whole steps of δ, to the better neighbour, only when
  ///  - its combined score beats the current scale's by the margin (`scale_margin`, measured in the sequence), and
  ///  - a step away from the first frame's size (relative to the anchor's) is confirmed by the first template: the
  ///    anchor at the new size matches (score ≥ coast_below) and better than at its own, the first frame's, size;
  ///  - the box stays within the frame's size;
  /// the position is then the new scale's best placement, and the search repeats from there (at most
  /// `kScaleIterations` times without geometry: an object that recedes quickly changes size by more than δ per
  /// frame). Returns the measurement at the accepted scale; the working template follows. The search stops where a
  /// candidate cannot be matched (at the border, or below kMinResizedSide working pixels).
  Box estimate_scale(const ModeImage& image, const WindowMatch& m) {
    const double delta = params_.scale_step;
    Point centre = m.box.centre();
    const double geometry = resize_active_ ? camera_.scale_between_rows(template_bottom_, m.box.y + m.box.height) : 1.0;
    const cv::Mat& captured = templates_.captured();
    Point base{captured.cols * template_scale_ * geometry, captured.rows * template_scale_ * geometry};
    double total = 1.0;
    const double margin = scale_margin();
    const cv::Mat& first = templates_.anchor();
    // With geometry, the geometry follows the large changes: the image corrects by one step a frame at most.
    const int iterations = resize_active_ ? 1 : kScaleIterations;
    for (int iteration = 0; iteration < iterations; ++iteration) {
      const int radius = 1 + static_cast<int>(std::ceil(kScaleSearchRadius * std::max(base.x, base.y)));
      const std::array<double, 3> factors = {1.0 - delta, 1.0, 1.0 + delta};
      std::array<double, 3> y{}, current{}, anchor{};
      std::array<Point, 3> placed{};
      bool matchable = true;
      // The neighbourhood of a size (frame pixels) around the current position, clipped to the frame; empty when
      // a template of that size does not fit in it.
      const auto region_for = [&](const Point& full) {
        const cv::Rect region =
            Box{0.0, 0.0, full.x + 2.0 * radius, full.y + 2.0 * radius}.centred_at(centre).to_rect() & image.bounds();
        return region.width < full.x || region.height < full.y ? cv::Rect() : region;
      };
      for (std::size_t i = 0; i < factors.size() && matchable; ++i) {
        // The candidate's size at full resolution, and in working pixels (the template matched).
        const Point full{base.x * factors[i], base.y * factors[i]};
        const cv::Size size(static_cast<int>(std::lround(full.x * k_)), static_cast<int>(std::lround(full.y * k_)));
        const cv::Rect region = region_for(k_ < 1.0 ? full : Point{double(size.width), double(size.height)});
        if (size.width < kMinResizedSide || size.height < kMinResizedSide || region.empty()) {
          matchable = false;
          break;
        }
        // The current scale of the first search is the position match itself (same template, same best
        // placement): its score is known.
        if (iteration == 0 && i == 1 && !resize_active_ && size == template_.size()) {
          current[i] = m.score;
          placed[i] = centre;
        } else {
          const WindowMatch c = match_in(image, region, templates_.captured_at(size));
          current[i] = c.score;
          placed[i] = c.box.valid() ? c.box.centre() : centre;
        }
        anchor[i] = templates_.anchor_is_captured() ? current[i] : score_in(image, region, templates_.anchor_at(size));
      }
      if (!matchable) break;
      const double w = anchor[1] >= params_.coast_below ? params_.scale_anchor_weight : 0.0;
      for (std::size_t i = 0; i < y.size(); ++i) y[i] = (1.0 - w) * current[i] + w * anchor[i];
      // Whole steps only: on real video the score is nearly flat over a few percent of scale, and a step must beat
      // the current scale by more than the score's own frame-to-frame noise.
      const std::size_t j = y[2] > y[0] ? 2 : 0;
      if (y[j] - y[1] < margin) break;
      const double f = factors[j];
      const Point next{base.x * f, base.y * f};
      if (next.x > image.bounds().width || next.y > image.bounds().height) break;  // geometry: within the frame
      // The bound relative to the first frame, from the first template's evidence.
      const double before = std::abs(std::log(base.x / geometry / first.cols));
      const double after = std::abs(std::log(next.x / geometry / first.cols));
      if (!resize_active_ && after > before) {
        const cv::Rect own = region_for({static_cast<double>(first.cols), static_cast<double>(first.rows)});
        if (anchor[j] < params_.coast_below || own.empty()) break;
        const double at_own = score_in(image, own, templates_.anchor_at(working_size(first.cols, first.rows)));
        if (anchor[j] <= at_own) break;
      }
      total *= f;
      base = next;
      centre = placed[j];
    }
    if (resize_active_) {  // the correction stays within kMaxGeometryCorrection of the geometry's size
      const double limited =
          std::clamp(template_scale_ * total, 1.0 / (1.0 + kMaxGeometryCorrection), 1.0 + kMaxGeometryCorrection);
      total = limited / template_scale_;
      base = {captured.cols * limited * geometry, captured.rows * limited * geometry};
    }
    if (total != 1.0) set_template_scale(template_scale_ * total);
    if (!resize_active_) {
      if (total == 1.0 && k_ >= 1.0) return m.box;
      return Box{0.0, 0.0, base.x, base.y}.centred_at(centre);
    }
    // With geometry the matched bottom edge is the ground contact row the geometry sized the object for: the
    // correction keeps it and changes the size upwards.
    const double bottom = m.box.y + m.box.height;
    return Box{centre.x - base.x / 2.0, bottom - base.y, base.x, base.y};
  }

  /// The margin a scale step must win by: `scale_margin_spread` times the spread of the score over the recent
  /// tracking frames (σ of its frame-to-frame changes, from their median absolute value), at least scale_min_gain;
  /// scale_min_gain alone until kMarginMinFrames scores are known.
  double scale_margin() const {
    if (params_.scale_margin_spread <= 0.0 || recent_scores_.size() < kMarginMinFrames) return params_.scale_min_gain;
    return std::max(params_.scale_min_gain, params_.scale_margin_spread * score_spread());
  }

  /// The spread of the score over the recent tracking frames: σ of its frame-to-frame changes, from their median
  /// absolute value (0 until kMarginMinFrames scores are known).
  double score_spread() const {
    if (recent_scores_.size() < kMarginMinFrames) return 0.0;
    std::vector<double> changes;
    changes.reserve(recent_scores_.size());
    for (std::size_t i = 1; i < recent_scores_.size(); ++i) {
      changes.push_back(std::abs(recent_scores_[i] - recent_scores_[i - 1]));
    }
    std::nth_element(changes.begin(), changes.begin() + changes.size() / 2, changes.end());
    return 1.4826 * changes[changes.size() / 2] / std::numbers::sqrt2;
  }

  /// Zero-mean NCC (grey or colour), row-wise resized when resizing is active, over `window` (frame pixels; the
  /// result too), at the working resolution.
  WindowMatch match(ModeImage& image, const cv::Rect& window) {
    if (resize_active_ && k_ >= 1.0) {
      return match_resized(image.whole(), window, template_, template_bottom_, camera_, mode_,
                           {params_.resize_every_rows, kMinResizedSide});
    }
    if (resize_active_) {
      // The geometry in the working region's pixels: rows map by q' = (q − y0)·ky, so the horizon row does, with
      // the focal length scaled by ky and the principal point moved.
      const Working w = working(image, window);
      WindowMatch m;
      m.window = w.full;
      if (w.image.empty()) return m;
      const GroundCamera camera{params_.camera_height_m, params_.camera_tilt_rad, params_.focal_px * w.ky,
                                (params_.cx - w.full.x) * w.kx, (params_.cy - w.full.y) * w.ky};
      const int every = std::max(1, static_cast<int>(std::lround(params_.resize_every_rows * w.ky)));
      m = match_resized(w.image, cv::Rect({0, 0}, w.image.size()), template_, (template_bottom_ - w.full.y) * w.ky,
                        camera, mode_, {every, kMinResizedSide});
      if (m.box.valid()) m.box = to_frame(w, m.box);
      m.window = w.full;
      return m;
    }
    return match_in(image, window, templates_.captured_at(template_.size()));
  }

  /// `match_in_window` over `window` of the frame (frame pixels; the result too), at the working resolution,
  /// converting only the window.
  WindowMatch match_in(const ModeImage& image, const cv::Rect& window, PreparedTemplate& templ) const {
    return match_in(image, window, templ, k_);
  }
  WindowMatch match_in(const ModeImage& image, const cv::Rect& window, PreparedTemplate& templ, double k) const {
    const Working w = working(image, window, k);
    if (w.image.cols < templ.size().width || w.image.rows < templ.size().height) {
      WindowMatch none;
      none.window = w.full;
      none.channels = templ.mode() == Correlation::colour ? 0 : 1;
      return none;
    }
    WindowMatch m = match_in_window(w.image, cv::Rect({0, 0}, w.image.size()), templ);
    m.window = w.full;
    m.box = to_frame(w, m.box);
    return m;
  }

  /// The best score of `templ` in `region` (clipped to the frame, at least the template's size).
  double score_in(const ModeImage& image, const cv::Rect& region, PreparedTemplate& templ) const {
    return match_in(image, region, templ).score;
  }

  cv::Rect search_window(const Point& centre, double scale) const {
    const double w = scale * size_.x;
    const double h = scale * size_.y;
    return Box{centre.x - w / 2.0, centre.y - h / 2.0, w, h}.to_rect();
  }

  /// Keeps the part of `frame` that correction's detector can read at the next update: the next frame's widest
  /// search window (around the Kalman filter's next prediction, x + v) grown by `correction_context`, clipped to
  /// the frame (0: the whole frame). Nothing while lost (no correction then) or with correction off. A copy: the
  /// caller may reuse or draw on its frame buffer.
  void keep_detector_region(const cv::Mat& frame) {
    detector_region_ = {};
    if (!params_.correction || lost_) return;
    const cv::Rect bounds(0, 0, frame.cols, frame.rows);
    const Point next{kalman_.position().x + kalman_.velocity().x, kalman_.position().y + kalman_.velocity().y};
    const double widest = std::max(params_.window_scale, params_.recovery_window_scale);
    detector_region_ =
        params_.correction_context > 0.0 ? search_window(next, params_.correction_context * widest) & bounds : bounds;
    if (!detector_region_.empty()) frame(detector_region_).copyTo(previous_region_);
  }

  /// Section III-B: the detector, run on the search window only, gives the new template. The frame difference and
  /// the camera motion come from the region kept at the previous update (`keep_detector_region`) and the same
  /// region of `frame`. A detection counts when its box overlaps `expected` (the matched box, or the predicted one)
  /// by an IoU of at least `correction_min_overlap`; the one overlapping most wins.
  std::optional<Box> detect_object(const cv::Mat& frame, const cv::Rect& window, const Box& expected) const {
    const cv::Rect inside = window & detector_region_;
    if (inside.empty()) return std::nullopt;
    const cv::Point origin = detector_region_.tl();
    const auto detections = detect_in_region(previous_region_, frame(detector_region_), inside - origin,
                                             params_.detector, kalman_.velocity(), frame_index_);
    std::optional<Box> best;
    double best_overlap = 0.0;
    for (Detection d : detections) {
      d.box.x += origin.x;
      d.box.y += origin.y;
      const double overlap = iou(d.box, expected);
      if (overlap >= params_.correction_min_overlap && overlap > best_overlap) {
        best = d.box;
        best_overlap = overlap;
      }
    }
    return best;
  }

  RtmParams params_;
  KalmanFilter kalman_;
  GroundCamera camera_;
  Correlation mode_ = Correlation::grey;
  RtmTemplates templates_;       // the captured template (init or correction) and the anchor (the track's first)
  cv::Mat template_;             // the working template: the captured one resampled by template_scale_
  double template_scale_ = 1.0;  // scale of template_ relative to the captured one (with geometry: the image's
                                 // correction)
  double template_bottom_ = 0.0;
  double distractor_ = 0.0;         // the current template's distractor level (`claim_evidence`)
  double anchor_distractor_ = 0.0;  // the first template's
  double evidence_ = 0.0;           // the last evidence (`claim_evidence`)
  bool template_confirmed_ = true;  // the current template is the first or the detector's (not a re-cut)
  std::deque<double> recent_scores_;  // the scores of the recent tracking frames (the scale margin's spread)
  double k_ = 1.0;  // the working resolution (`max_template`): working pixels per frame pixel
  bool resize_active_ = false;
  Point size_;
  cv::Rect detector_region_;  // where previous_region_ lies in the frame (empty: nothing kept)
  cv::Mat previous_region_;   // the previous frame there: all that correction's detector reads of it
  double previous_score_ = std::numeric_limits<double>::quiet_NaN();   // the previous frame's score (NaN: none yet)
  double reference_score_ = std::numeric_limits<double>::quiet_NaN();  // first score of the current template
  int rejected_ = 0;
  int unconfirmed_ = 0;  // consecutive followed frames without the evidence (`lost_without_evidence`)
  bool lost_ = false;
  int frame_index_ = 0;
};

}  // namespace

std::unique_ptr<Tracker> create_rtm_tracker(const RtmParams& params) {
  params.validate();
  const RtmParams effective = params.effective();
  effective.validate();
  return std::make_unique<RtmTracker>(effective);
}

}  // namespace tmtrack
