#include "tmtrack/track/rtm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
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

namespace {

/// Resizing needs the template's bottom edge at least this many rows below the horizon.
constexpr double kMinRowsBelowHorizon = 1.0;
/// Resized templates smaller than this (pixels, either side) are not matched.
constexpr int kMinResizedSide = 4;
/// The scale search looks for each candidate scale's best placement within this fraction of the object's larger
/// side around the position match (plus one pixel): a change of scale moves the best placement by a pixel or two.
constexpr double kScaleSearchRadius = 0.05;
/// The scale search keeps the current scale unless its estimate is at least this many steps away: every
/// resampling blurs the template a little, and a scale that follows the estimate's frame-to-frame noise random-walks.
/// An object that grows slowly is followed in steps of about half a `scale_step`.
constexpr double kScaleDeadZone = 0.5;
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
    rejected_ = 0;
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
    WindowMatch m = match(image, window);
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
    Box measurement = m.box;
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
      } else if (matched && m.score >= params_.mu) {
        // Fallback: re-cut the template at the (still trusted) matched box.
        capture_template(image, measurement, false);
        r.template_updated = true;
      }
    }
    previous_score_ = m.score;

    if (accepted) {
      if (lost_) kalman_.reset(measurement.centre());  // a jump across the frame: start the filter afresh
      const Point filtered = lost_ ? measurement.centre() : kalman_.correct(measurement.centre());
      size_ = {measurement.width, measurement.height};
      r.box = object_box(filtered);
      r.status = lost_ ? Status::reacquired : Status::tracking;
      rejected_ = 0;
      lost_ = false;
    } else {
      ++rejected_;
      if (rejected_ > params_.lost_after_frames) {
        if (!lost_) kalman_.set_velocity({0.0, 0.0});  // stop drifting; search around the last position
        lost_ = true;
        r.status = Status::lost;
      } else {
        r.box = object_box(predicted);
        r.status = Status::coasting;
      }
    }
    r.velocity = kalman_.velocity();
    keep_detector_region(frame);
    return r;
  }

 private:
  /// Cuts the template at `box`: the track's first (`first`: init) or a correction's.
  void capture_template(const ModeImage& image, const Box& box, bool first) {
    const cv::Rect rect = box.to_rect() & image.bounds();
    if (first) {
      templates_.start(image.region(rect), mode_);
    } else {
      templates_.recapture(image.region(rect));
    }
    template_ = templates_.captured();
    template_scale_ = 1.0;
    template_bottom_ = rect.y + rect.height;
    size_ = {static_cast<double>(rect.width), static_cast<double>(rect.height)};
    resize_active_ = params_.resize && template_bottom_ > camera_.horizon_row() + kMinRowsBelowHorizon;
    reference_score_ = std::numeric_limits<double>::quiet_NaN();  // the next match's score becomes the reference
  }

  Box object_box(const Point& centre) const { return Box{0.0, 0.0, size_.x, size_.y}.centred_at(centre); }

  /// Sets the working template to the captured one resampled by `scale` (never re-cut from a frame).
  void set_template_scale(double scale) {
    template_scale_ = scale;
    const cv::Mat& captured = templates_.captured();
    const cv::Size size(std::max(kMinResizedSide, static_cast<int>(std::lround(captured.cols * scale))),
                        std::max(kMinResizedSide, static_cast<int>(std::lround(captured.rows * scale))));
    template_ = resampled(captured, size);
  }

  /// The 1-D scale search (not in the paper; `scale_estimation`). The matched size B — the working template's, or
  /// with geometry the size the geometry gives at the matched row (exactly: the band of `resize_every_rows` rows
  /// the match came from is sized at its centre) — times f ∈ {1 − δ, 1, 1 + δ}: for each f the captured template
  /// (and the anchor) resampled to B·f is matched in a small neighbourhood of the match, and a parabola through the
  /// three combined scores (in steps of δ) gives f̂. When an end wins, the search repeats from there (at most
  /// `kScaleIterations` times: an object that recedes quickly changes size by more than δ per frame). Returns the
  /// measurement, the match's centre with size B·f̂; the working template follows. Returns the match's box unchanged
  /// when a candidate cannot be matched (at the border, or at the minimum size).
  Box estimate_scale(const ModeImage& image, const WindowMatch& m) {
    const double delta = params_.scale_step;
    const Point centre = m.box.centre();
    const double geometry = resize_active_ ? camera_.scale_between_rows(template_bottom_, m.box.y + m.box.height) : 1.0;
    const cv::Mat& captured = templates_.captured();
    Point base{captured.cols * template_scale_ * geometry, captured.rows * template_scale_ * geometry};
    const Box unchanged =
        resize_active_ ? Box{centre.x - base.x / 2.0, m.box.y + m.box.height - base.y, base.x, base.y} : m.box;
    double total = 1.0;
    // With geometry, the geometry follows the large changes: the image corrects by one step a frame at most.
    const int iterations = resize_active_ ? 1 : kScaleIterations;
    for (int iteration = 0; iteration < iterations; ++iteration) {
      const int radius = 1 + static_cast<int>(std::ceil(kScaleSearchRadius * std::max(base.x, base.y)));
      std::array<double, 3> y{};
      const std::array<double, 3> factors = {1.0 - delta, 1.0, 1.0 + delta};
      std::array<double, 3> current{}, anchor{};
      for (std::size_t i = 0; i < factors.size(); ++i) {
        const cv::Size size(static_cast<int>(std::lround(base.x * factors[i])),
                            static_cast<int>(std::lround(base.y * factors[i])));
        if (size.width < kMinResizedSide || size.height < kMinResizedSide) return unchanged;
        const cv::Rect region =
            Box{0.0, 0.0, size.width + 2.0 * radius, size.height + 2.0 * radius}.centred_at(centre).to_rect() &
            image.bounds();
        if (region.width < size.width || region.height < size.height) return unchanged;
        // The current scale of the first search is the position match itself (same template, same best
        // placement): its score is known.
        const bool known = iteration == 0 && i == 1 && !resize_active_ && size == template_.size();
        current[i] = known ? m.score : score_in(image, region, templates_.captured_at(size));
        anchor[i] = templates_.anchor_is_captured() ? current[i] : score_in(image, region, templates_.anchor_at(size));
      }
      const double w = anchor[1] >= params_.coast_below ? params_.scale_anchor_weight : 0.0;
      for (std::size_t i = 0; i < y.size(); ++i) y[i] = (1.0 - w) * current[i] + w * anchor[i];
      // Parabola through (−1, y0), (0, y1), (1, y2); at an end when the middle is not the best.
      double offset = 0.0;
      if (y[1] >= y[0] && y[1] >= y[2]) {
        const double curvature = y[0] - 2.0 * y[1] + y[2];
        if (curvature < 0.0) offset = std::clamp(0.5 * (y[0] - y[2]) / curvature, -1.0, 1.0);
      } else {
        offset = y[2] > y[0] ? 1.0 : -1.0;
      }
      if (std::abs(offset) < kScaleDeadZone) break;
      // A step to a neighbouring scale needs evidence: on real video the score is nearly flat over a few percent
      // of scale, and following its noise lets the scale drift (mostly shrink).
      if (std::abs(offset) >= 1.0 && std::max(y[0], y[2]) - y[1] < params_.scale_min_gain) break;
      const double f = 1.0 + offset * delta;
      total *= f;
      base = {base.x * f, base.y * f};
      if (std::abs(offset) < 1.0) break;
    }
    if (resize_active_) {  // the correction stays within kMaxGeometryCorrection of the geometry's size
      const double limited =
          std::clamp(template_scale_ * total, 1.0 / (1.0 + kMaxGeometryCorrection), 1.0 + kMaxGeometryCorrection);
      total = limited / template_scale_;
      base = {captured.cols * limited * geometry, captured.rows * limited * geometry};
    }
    if (total != 1.0) set_template_scale(template_scale_ * total);
    if (!resize_active_) return Box{0.0, 0.0, base.x, base.y}.centred_at(centre);
    // With geometry the matched bottom edge is the ground contact row the geometry sized the object for: the
    // correction keeps it and changes the size upwards.
    const double bottom = m.box.y + m.box.height;
    return Box{centre.x - base.x / 2.0, bottom - base.y, base.x, base.y};
  }

  /// Zero-mean NCC (grey or colour), row-wise resized when resizing is active, over `window`.
  WindowMatch match(ModeImage& image, const cv::Rect& window) {
    if (resize_active_) {
      return match_resized(image.whole(), window, template_, template_bottom_, camera_, mode_,
                           {params_.resize_every_rows, kMinResizedSide});
    }
    return match_in(image, window, templates_.captured_at(template_.size()));
  }

  /// `match_in_window` over `window` of the frame, converting only the window.
  static WindowMatch match_in(const ModeImage& image, const cv::Rect& window, PreparedTemplate& templ) {
    const cv::Rect clipped = window & image.bounds();
    if (clipped.width < templ.size().width || clipped.height < templ.size().height) {
      WindowMatch none;
      none.window = clipped;
      none.channels = templ.mode() == Correlation::colour ? 0 : 1;
      return none;
    }
    WindowMatch m = match_in_window(image.region(clipped), cv::Rect({0, 0}, clipped.size()), templ);
    m.window = clipped;
    m.box.x += clipped.x;
    m.box.y += clipped.y;
    return m;
  }

  /// The best score of `templ` in `region` (clipped to the frame, at least the template's size).
  static double score_in(const ModeImage& image, const cv::Rect& region, PreparedTemplate& templ) {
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
  bool resize_active_ = false;
  Point size_;
  cv::Rect detector_region_;  // where previous_region_ lies in the frame (empty: nothing kept)
  cv::Mat previous_region_;   // the previous frame there: all that correction's detector reads of it
  double previous_score_ = std::numeric_limits<double>::quiet_NaN();   // the previous frame's score (NaN: none yet)
  double reference_score_ = std::numeric_limits<double>::quiet_NaN();  // first score of the current template
  int rejected_ = 0;
  bool lost_ = false;
  int frame_index_ = 0;
};

}  // namespace

std::unique_ptr<Tracker> create_rtm_tracker(const RtmParams& params) {
  params.validate();
  return std::make_unique<RtmTracker>(params);
}

}  // namespace tmtrack
