#include "tmtrack/track/dtm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/image.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/match/similarity.hpp"

namespace tmtrack {

void DtmParams::validate() const {
  criterion_params().validate();
  require(window_scale >= 1.0, "dtm.window_scale", window_scale, ">= 1");
  require(coarse_step >= 0, "dtm.coarse_step", coarse_step, ">= 0 (0 = automatic)");
  require(coarse_candidates >= 1, "dtm.coarse_candidates", coarse_candidates, ">= 1");
  predictor_params().validate();
  require(blend_weight >= 0.0 && blend_weight <= 1.0, "dtm.blend_weight", blend_weight, "in [0, 1]");
  require(distance_threshold >= 0.0, "dtm.distance_threshold", distance_threshold, ">= 0 (0 = automatic)");
  require(similarity_threshold >= 0.0, "dtm.similarity_threshold", similarity_threshold, ">= 0 (0 = automatic)");
  require(occlusion_threshold >= 0.0, "dtm.occlusion_threshold", occlusion_threshold, ">= 0 (0 = automatic)");
  require(calibration_frames >= 5, "dtm.calibration_frames", calibration_frames, ">= 5");
  require(occlusion_ratio > 1.0, "dtm.occlusion_ratio", occlusion_ratio, "> 1");
  require(reacquire_ratio >= 1.0, "dtm.reacquire_ratio", reacquire_ratio, ">= 1");
  require(update_ratio >= 1.0, "dtm.update_ratio", update_ratio, ">= 1");
  require(min_occlusion_cost >= 0.0, "dtm.min_occlusion_cost", min_occlusion_cost, ">= 0");
  require(min_distance_fraction >= 0.0, "dtm.min_distance_fraction", min_distance_fraction, ">= 0");
  require(distractor_fraction > 0.0 && distractor_fraction <= 1.0, "dtm.distractor_fraction", distractor_fraction,
          "in (0, 1]");
  require(max_coasting_frames >= 1, "dtm.max_coasting_frames", max_coasting_frames, ">= 1");
  require(min_disagreement > 0.0 && min_disagreement <= 2.0, "dtm.min_disagreement", min_disagreement, "in (0, 2]");
  require(scale_step > 0.0 && scale_step <= 0.5, "dtm.scale_step", scale_step, "in (0, 0.5]");
  require(scale_rate > 0.0 && scale_rate <= 1.0, "dtm.scale_rate", scale_rate, "in (0, 1]");
  require(min_reacquire_disagreement > 0.0 && min_reacquire_disagreement <= min_disagreement,
          "dtm.min_reacquire_disagreement", min_reacquire_disagreement, "in (0, dtm.min_disagreement]");
}

template <>
std::span<const std::string_view> enum_names<DtmPreset>() {
  static constexpr std::array<std::string_view, 2> names = {"tmtrack", "paper"};
  return names;
}

DtmParams DtmParams::effective() const {
  DtmParams p = *this;
  if (preset == DtmPreset::paper) {
    p.verify = false;
    p.learn_reliability = false;
    p.align_update = false;
    p.revert_on_loss = false;
    p.distractor_check = false;
    p.reject_static_lookalikes = false;
    p.strong_reacquire = false;
    p.scale = false;
    p.pyramid = false;
    p.reacquire_search = SearchStrategy::coarse_to_fine;
  }
  return p;
}

RingCriterionParams DtmParams::criterion_params() const {
  RingCriterionParams p;
  p.criterion = criterion;
  p.grey_weight = grey_weight;
  p.gradient_weight = gradient_weight;
  p.ring_dipole = ring_dipole;
  p.gradient = gradient;
  return p;
}

PredictorParams DtmParams::predictor_params() const { return {linear_points, quadratic_points, linear_weight}; }

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Accepted frames needed before the calibration trusts its own statistics instead of the first-frame prior.
constexpr std::size_t kMinCalibrationSamples = 5;
/// The scaled MAD (1.4826·MAD) estimates a standard deviation for normally distributed samples.
constexpr double kMadToSigma = 1.4826;
/// Bounds of the first-frame prior of the typical cost (a one-pixel misregistration).
constexpr double kMinPriorCost = 0.02;
constexpr double kMaxPriorCost = 0.1;
/// Learning rate of the pixel reliability (an exponential moving average over about 10 typical frames).
constexpr double kReliabilityRate = 0.1;
/// Every how many learning frames the reliability weights' scale (the median residual) is re-measured. It drifts
/// at the learning rate, so a few frames' delay changes the weights by far less than one frame's residuals do.
constexpr int kReliabilityScalePeriod = 8;
/// The angle step (degrees) of the verification's retry over a full turn.
constexpr double kRetryTurnDeg = 15.0;
/// Distinct minima of the window verified when the best one agrees atypically with the template.
constexpr int kWindowCandidates = 3;
/// Matches a re-acquisition search verifies before it gives up for this frame.
constexpr int kReacquireCandidates = 3;
/// A re-acquisition candidate whose square correlates this well with the same place of a reference frame (ZNCC)
/// is still background. Measured on 73 candidates of 71 `occlusion` runs: the target come back reached 0.77 (partly
/// visible, the plate in both squares), 8 of 12 false acceptances (clouds) 0.81–0.98.
constexpr double kStaticCorrelation = 0.8;
/// Lost frames back whose grey frame is the third reference of the still look-alike check.
constexpr std::size_t kLostHistory = 8;
/// How far from the typical cost toward the distractor cost a re-acquisition above the threshold may go.
constexpr double kStrongDistractorFraction = 0.75;
/// Template updates happen for costs in (1/S_t, 1/S_t + kUpdateBand·(T_d − 1/S_t)).
constexpr double kUpdateBand = 0.25;
/// The misregistration (pixels along each axis) up to which the cost basin is measured: coarse steps up to 17.
constexpr int kBasinReach = 8;
/// Share of the room between a typical cost and the re-acquisition threshold a coarse grid may use up.
constexpr double kBasinMargin = 0.6;

/// `pyramid`: the smallest template side a pyramid level may reduce the template to, and the coarse minima refined.
constexpr int kPyramidMinSize = 12;
constexpr int kPyramidCandidates = 8;

/// The range of the scale estimate (target size over its initial size): the working image is the frame resampled
/// by its inverse, so 4 (a target grown 4×) works at a quarter of the frame's resolution and 0.25 at 4 times it.
constexpr double kMinScale = 0.25;
constexpr double kMaxScale = 8.0;

/// The whole working image for a frame of `size` resampled by `k` (at least one pixel each way).
cv::Rect working_rect(cv::Size size, double k) {
  return {0, 0, std::max(1, static_cast<int>(std::lround(size.width * k))),
          std::max(1, static_cast<int>(std::lround(size.height * k)))};
}

/// The part `rect` of the working image — the frame resampled by `k` (working pixels per frame pixel), pixel
/// centres aligned: working pixel x covers frame position (x + ½)/k − ½ — in grey. With k = 1 it is to_grey of the
/// frame's part, as before scale estimation existed. A reduction is smoothed first (Gaussian, σ = ½·√(1/k² − 1)
/// frame pixels), so the working image does not alias.
cv::Mat working_grey(const cv::Mat& frame, const cv::Rect& rect, double k) {
  if (k == 1.0) return to_grey(frame(rect));
  const cv::Rect source = cv::Rect(static_cast<int>(std::floor(rect.x / k)) - 3,
                                   static_cast<int>(std::floor(rect.y / k)) - 3,
                                   static_cast<int>(std::ceil(rect.width / k)) + 7,
                                   static_cast<int>(std::ceil(rect.height / k)) + 7) &
                          cv::Rect(0, 0, frame.cols, frame.rows);
  cv::Mat grey = to_grey(frame(source));
  if (k < 1.0) {
    cv::Mat smooth;
    cv::GaussianBlur(grey, smooth, cv::Size(0, 0), 0.5 * std::sqrt(1.0 / (k * k) - 1.0));
    grey = smooth;
  }
  // Working pixel x of `rect` ← source pixel (x + rect.x + ½)/k − ½ − source.x.
  const cv::Matx23d to_source(1.0 / k, 0.0, (rect.x + 0.5) / k - 0.5 - source.x, 0.0, 1.0 / k,
                              (rect.y + 0.5) / k - 0.5 - source.y);
  cv::Mat out;
  cv::warpAffine(grey, out, to_source, rect.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  return out;
}

/// Grey values at the template's disc pixels, in the ring layout's order.
using Disc = std::vector<float>;

/// Median and scaled MAD of a sample.
struct Robust {
  double median = kNaN;
  double sigma = kNaN;
};

Robust robust(const std::deque<double>& values) {
  if (values.empty()) return {};
  std::vector<double> v(values.begin(), values.end());
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  const double median = *mid;
  for (double& x : v) x = std::abs(x - median);
  std::nth_element(v.begin(), mid, v.end());
  return {median, kMadToSigma * *mid};
}

class Dtm final : public DtmTracker {
 public:
  explicit Dtm(const DtmParams& params)
      : declared_(params), params_(params.effective()), predictor_(params_.predictor_params()) {}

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
    const cv::Mat grey = to_grey(frame);
    const cv::Rect rect = box.to_rect() & cv::Rect(0, 0, grey.cols, grey.rows);
    size_ = std::min(rect.width, rect.height);
    if (size_ < kMinRingTemplateSize) {
      throw Error("dtm: the initial box must be at least " + std::to_string(kMinRingTemplateSize) + "x" +
                  std::to_string(kMinRingTemplateSize) + " pixels inside the frame, got " +
                  std::to_string(rect.width) + "x" + std::to_string(rect.height));
    }
    const cv::Point square(rect.x + (rect.width - size_) / 2, rect.y + (rect.height - size_) / 2);
    box_size_ = {box.width, box.height};
    // The box centre relative to the square's centre (non-zero for boxes that are not square or not whole pixels).
    offset_ = {box.centre().x - (square.x + size_ / 2.0), box.centre().y - (square.y + size_ / 2.0)};
    matcher_.emplace(size_, params_.criterion_params());
    template_ = patch_with_margin(grey, square, size_);
    matcher_->set_template(template_);
    coarse_template_stale_ = true;
    const auto half = static_cast<float>((size_ - 1) / 2.0);  // the disc pixels' offsets from the square's centre
    disc_dx_.clear();
    disc_dy_.clear();
    for (const cv::Point& p : matcher_->layout().pixels()) {
      disc_dx_.push_back(static_cast<float>(p.x) - half);
      disc_dy_.push_back(static_cast<float>(p.y) - half);
    }
    refresh_template_disc();
    first_disc_ = template_disc_;
    scale_ = 1.0;
    predictor_.reset();
    frame_index_ = 0;
    predictor_.add(frame_index_, box.centre());
    lost_ = false;
    coasting_ = 0;
    costs_.clear();
    distances_.clear();
    disagreements_.clear();
    residual_.clear();
    weights_.clear();
    residual_count_ = 0;
    reliability_scale_ = 1.0F;
    last_distance_ = kNaN;
    // Prior of the typical cost: a one-pixel misregistration of the template in its own frame.
    double sum = 0.0;
    int count = 0;
    for (const cv::Point d : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
      const cv::Point p = square + d;
      if (p.x >= 0 && p.y >= 0 && p.x + size_ <= grey.cols && p.y + size_ <= grey.rows) {
        sum += matcher_->cost_at(grey, p);
        ++count;
      }
    }
    prior_cost_ = std::clamp(count > 0 ? sum / count : kMaxPriorCost, kMinPriorCost, kMaxPriorCost);
    // The same for the verification: the disagreement of the template with itself one pixel off.
    double u_sum = 0.0;
    for (const Point d : {Point{1, 0}, Point{-1, 0}, Point{0, 1}, Point{0, -1}}) {
      MatchResult shifted;
      shifted.top_left = square;
      shifted.centre = {square.x + size_ / 2.0 + d.x, square.y + size_ / 2.0 + d.y};
      Disc sample;
      sample_disc(grey, shifted, 0.0, sample);
      u_sum += disagreement(sample);
    }
    prior_disagreement_ = std::clamp(u_sum / 4.0, kMinPriorCost, kMaxPriorCost);
    measure_basin(grey, square);
    distractor_cost_ = params_.distractor_check ? measure_distractor(grey, square)
                                                : std::numeric_limits<double>::infinity();
    last_square_ = square;
    typical_template_.release();
    typical_basin_.clear();
    typical_since_update_ = false;
    updates_since_typical_ = 0;
    references_.clear();
    lost_greys_.clear();
    if (params_.reject_static_lookalikes) references_.push_back({own_copy(grey, frame), square, 1.0});
  }

  TrackResult do_update(const cv::Mat& frame) override {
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
    const double k = 1.0 / scale_;
    const cv::Rect working = working_rect(frame.size(), k);
    // Search: R_c around the prediction, or the whole frame after a loss.
    const Point square_centre = {r.predicted.x * k - offset_.x, r.predicted.y * k - offset_.y};
    const cv::Point hint(static_cast<int>(std::lround(square_centre.x - size_ / 2.0)),
                         static_cast<int>(std::lround(square_centre.y - size_ / 2.0)));
    SearchOptions options;
    options.coarse_step = params_.coarse_step;
    options.coarse_candidates = params_.coarse_candidates;
    options.subpixel = params_.subpixel;
    options.rotation = params_.verify;  // the angle the verification turns the match by, read by the search itself
    cv::Rect positions;
    if (lost_) {
      options.strategy = params_.reacquire_search;
      if (options.strategy == SearchStrategy::coarse_to_fine) {
        options.coarse_step = t.coarse_step;
        if (t.coarse_step <= 1) options.strategy = SearchStrategy::exhaustive;  // the basin is too narrow for a grid
      }
      // Only an acceptable match is of interest: everything else is pruned early. Not on a coarse grid: its points
      // sit up to ⌊N/2⌋ px off the target, where the cost is above the threshold, and the fine stage decides.
      if (options.strategy == SearchStrategy::exhaustive) {
        options.max_cost = params_.verify ? strong_reacquire_cost(t) : t.reacquire;
      }
      positions = working;
    } else {
      options.strategy = params_.window_search;
      // R_c: window_scale × the box, centred on the prediction; the box may move by (scale − 1)·size / 2 each way.
      const int reach_x = static_cast<int>(std::lround((params_.window_scale - 1.0) * box_size_.x / 2.0));
      const int reach_y = static_cast<int>(std::lround((params_.window_scale - 1.0) * box_size_.y / 2.0));
      positions = cv::Rect(hint.x - reach_x, hint.y - reach_y, 2 * reach_x + 1, 2 * reach_y + 1);
    }
    // Only the part of the frame the search, the template update and the basin measurement can reach is converted
    // to grey: inside it every cost is the one the whole frame gives (the margin covers the gradient's neighbours,
    // the update's turned patch and the basin's offsets), and a windowed update does not pay for the whole frame.
    const int margin = std::max(size_ / 4 + 4, kBasinReach + 2);
    const cv::Rect region = cv::Rect(positions.x - margin, positions.y - margin,
                                     positions.width + size_ - 1 + 2 * margin, positions.height + size_ - 1 + 2 * margin) &
                            working;
    MatchResult match;
    cv::Mat grey;
    Disc sample;         // the verified match turned back, over the disc
    double angle = 0.0;  // the angle it was turned by
    double u = kNaN;  // the match's disagreement (verification; NaN without it)
    if (!region.empty()) {
      grey = working_grey(frame, region, k);
      match = find(grey, region.tl(), positions - region.tl(), options, hint - region.tl(), t, lost_, sample, angle,
                   u);
    }
    if (!match.found) {  // the window left the frame, or nothing in the frame is acceptable
      if (lost_ && params_.reject_static_lookalikes) remember_lost_frame(own_copy(grey, frame));  // a full frame
      enter_lost(frame);
      return r;
    }
    // Working coordinates of the whole image from here on; `grey` and `local` (the match in the region) serve the
    // template update. The measured centre is in frame coordinates.
    const MatchResult local = match;
    match.top_left += region.tl();
    match.centre = {match.centre.x + region.x, match.centre.y + region.y};
    r.measured = {(match.centre.x + offset_.x) / k, (match.centre.y + offset_.y) / k};
    r.cost = match.cost;
    r.score = 1.0 / (1.0 + match.cost / kDtmScoreScale);
    last_agreement_ = 1.0 - u;

    // Anti-occlusion (Section 2.4.2), and the verification of the match (beyond the paper).
    const bool was_lost = lost_;
    // After a loss with the verification, `find` has applied the re-acquisition's rules already.
    const bool judged = was_lost && params_.verify;
    if (!judged && (match.cost > (was_lost ? t.reacquire : t.occlusion) ||
                    (params_.verify && u > (was_lost ? t.reacquire_disagreement : t.occlusion_disagreement)))) {
      enter_lost(frame);
      r.status = Status::lost;  // no box: the tracker vouches for none
      return r;
    }
    last_square_ = match.top_left;
    if (was_lost) {
      lost_ = false;
      coasting_ = 0;
      lost_greys_.clear();
      predictor_.reset();
      predictor_.add(frame_index_, r.measured);
      calibrate(match.cost, kNaN, u, sample, t);
      r.status = Status::reacquired;
      r.box = box_at(r.measured);
      return r;
    }

    // Updating strategy (Section 2.4.1). A prediction from a single sample (the first frame after init or after a
    // re-acquisition) carries no velocity, so its distance to the match says nothing about a sudden change.
    // DIS in working pixels (template-sized units, as D_t): the same motion of a target twice as large is half as
    // sudden. Reported in frame pixels.
    last_distance_ = distance(r.predicted, r.measured);
    const double dis = last_distance_ * k;
    const bool prediction_has_velocity = predictor_.size() >= 2;
    if (prediction_has_velocity && dis > t.distance) {
      r.status = Status::coasting;
      r.box = box_at(r.predicted);
      predictor_.add(frame_index_, r.predicted);
      if (++coasting_ >= params_.max_coasting_frames) enter_lost(frame);  // search the whole frame next time
      return r;
    }
    coasting_ = 0;
    r.status = Status::tracking;
    r.box = box_at(r.measured);
    predictor_.add(frame_index_, r.measured);
    calibrate(match.cost, dis, u, sample, t);
    // A match much worse than usual, or off the predicted track, is more likely the start of an occlusion than a
    // change of appearance: blending it would copy the occluder into the template. So updates stop a quarter of
    // the way from 1/S_t to T_d, and need DIS ≤ D_t / 2 and (when verifying) a typical agreement.
    const bool modest = match.cost < t.update + kUpdateBand * (t.occlusion - t.update) && dis <= 0.5 * t.distance &&
                        (!params_.verify || u <= t.update_disagreement);
    // The scale follows on every tracking frame near the predicted track, not only on the typical ones that may
    // update the template: a scale that is off makes the match atypical, and would never be corrected.
    if (params_.scale && dis <= 0.5 * t.distance) {
      estimate_scale(grey, local, params_.verify ? angle : aligned_rotation(grey, local));
    }
    r.box = box_at(r.measured);  // at the scale of this frame
    if (match.cost > t.update && modest && params_.blend_weight < 1.0) {
      // Turned by the angle the verification found; without verification, by the harmonic one.
      update_template(grey, local,
                      params_.verify && params_.align_update ? turned_patch(grey, local, angle)
                                                             : aligned_patch(grey, local, params_.align_update));
      r.template_updated = true;
    }
    return r;
  }

 private:
  /// How the cost grows with misregistration around `top_left` in `grey`: basin_[d] = the largest cost at the four
  /// diagonal offsets (±d, ±d), d = 1..kBasinReach. It sets the coarse step of the re-acquisition search.
  void measure_basin(const cv::Mat& grey, cv::Point top_left) {
    basin_.assign(kBasinReach + 1, std::numeric_limits<double>::infinity());
    basin_[0] = 0.0;
    for (int d = 1; d <= kBasinReach; ++d) {
      double worst = 0.0;
      for (const cv::Point dir : {cv::Point(1, 1), cv::Point(1, -1), cv::Point(-1, 1), cv::Point(-1, -1)}) {
        const cv::Point p = top_left + d * dir;
        if (p.x < 0 || p.y < 0 || p.x + size_ > grey.cols || p.y + size_ > grey.rows) return;  // keep ∞: unknown
        worst = std::max(worst, matcher_->cost_at(grey, p));
      }
      basin_[static_cast<std::size_t>(d)] = worst;
    }
  }

  /// The coarse step of the re-acquisition search: the widest grid whose worst offset from the target,
  /// (⌊s/2⌋, ⌊s/2⌋), keeps a typical match below the re-acquisition threshold with a margin, i.e.
  /// m + basin(⌊s/2⌋) ≤ m + kBasinMargin·(T_reacquire − m). 1 means exhaustive.
  [[nodiscard]] int coarse_step(const DtmThresholds& t) const {
    if (params_.coarse_step > 0) return params_.coarse_step;
    if (params_.preset == DtmPreset::paper) return automatic_coarse_step(size_);  // the paper's grid
    const double typical = typical_cost();
    const double allowance = kBasinMargin * (t.reacquire - typical);
    int step = 1;
    for (int s = 2; s <= 2 * kBasinReach + 1; ++s) {
      if (basin_[static_cast<std::size_t>(s / 2)] <= allowance) step = s;
      else break;
    }
    return step;
  }

  /// The lowest distinct minimum of the cost in `grey` away from the target square at `top_left` (more than N/2
  /// from it along some axis): the best a look-alike in the scene achieves. +∞ when the frame has no room for one.
  [[nodiscard]] double measure_distractor(const cv::Mat& grey, cv::Point top_left) {
    const int r = size_ / 2;
    SearchOptions options;
    options.strategy = SearchStrategy::exhaustive;
    options.subpixel = false;
    options.matches = 2;  // the target itself and the best look-alike
    for (const MatchResult& m :
         matcher_->search_minima(grey, cv::Rect(0, 0, grey.cols, grey.rows), options, top_left)) {
      if (m.found && std::max(std::abs(m.top_left.x - top_left.x), std::abs(m.top_left.y - top_left.y)) > r) {
        return m.cost;
      }
    }
    return std::numeric_limits<double>::infinity();
  }

  /// From here on the whole frame is searched. On the way from tracking to lost, the frame becomes the loss
  /// reference of `reject_static_lookalikes`: the target was at its last accepted square then.
  void enter_lost(const cv::Mat& frame) {
    if (!lost_ && params_.reject_static_lookalikes) {
      if (references_.size() > 1) references_.pop_back();
      const double k = 1.0 / scale_;
      const cv::Mat grey = working_grey(frame, working_rect(frame.size(), k), k);
      references_.push_back({own_copy(grey, frame), last_square_, scale_});
    }
    if (!lost_ && params_.revert_on_loss && updates_since_typical_ > 0 && !typical_template_.empty()) {
      template_ = typical_template_.clone();
      matcher_->set_template(template_);
    coarse_template_stale_ = true;
      refresh_template_disc();
      basin_ = typical_basin_;
      updates_since_typical_ = 0;
    }
    lost_ = true;
    coasting_ = 0;
  }

  /// The highest ring cost a verified re-acquisition accepts (`strong_reacquire`): as far above the
  /// re-acquisition threshold as that is above the typical cost m, but never above T_d, nor past three quarters of
  /// the way from m to the distractor cost (a look-alike there must stay out), nor below the threshold itself.
  [[nodiscard]] double strong_reacquire_cost(const DtmThresholds& t) const {
    if (!params_.strong_reacquire) return t.reacquire;
    const double m = typical_cost();
    const double ceiling =
        std::min({t.occlusion, 2.0 * t.reacquire - m, toward_distractor(m, kStrongDistractorFraction)});
    return std::max(ceiling, t.reacquire);
  }

  /// The cost `fraction` of the way from the typical cost m to the distractor cost d: m + fraction·(d − m), +∞
  /// when d is (without `distractor_check`, or when the frame has no room for a look-alike).
  [[nodiscard]] double toward_distractor(double m, double fraction) const {
    if (!std::isfinite(distractor_cost_)) return std::numeric_limits<double>::infinity();
    return m + fraction * (distractor_cost_ - m);
  }

  /// `grey`, converted from `frame` by to_grey, as pixels of its own: to_grey returns a grey frame itself, which
  /// the caller may overwrite after the update; a converted frame is already a copy.
  [[nodiscard]] static cv::Mat own_copy(const cv::Mat& grey, const cv::Mat& frame) {
    return grey.data == frame.data ? grey.clone() : grey;
  }

  /// Keeps the grey full frame of a lost frame that found nothing, the last kLostHistory of them: the oldest is a
  /// reference for `static_lookalike` (what each place showed a while ago, while the target was hidden).
  void remember_lost_frame(cv::Mat grey) {
    lost_greys_.push_back(std::move(grey));
    while (lost_greys_.size() > kLostHistory) lost_greys_.pop_front();
  }

  /// True when the re-acquisition candidate at `local` in `grey` (the frame's region at `origin`) shows what its
  /// place showed in a reference frame in which the target was elsewhere (more than N/2 away): the same content,
  /// ZNCC ≥ kStaticCorrelation over the square, so part of the still background and not the target come back.
  [[nodiscard]] bool static_lookalike(const cv::Mat& grey, cv::Point origin, cv::Point local) const {
    const cv::Rect square(origin + local, cv::Size(size_, size_));
    const auto shows_it = [&](const cv::Mat& ref_grey, cv::Point ref_square) {
      const cv::Point d = square.tl() - ref_square;
      if (std::max(std::abs(d.x), std::abs(d.y)) <= size_ / 2) return false;  // the target's own place then
      if ((square & cv::Rect(0, 0, ref_grey.cols, ref_grey.rows)) != square) return false;
      return zncc(grey(cv::Rect(local, square.size())), ref_grey(square)) >= kStaticCorrelation;
    };
    // Like is compared with like: a reference of another working scale (the first frame after the scale changed)
    // shows each place at another size, and is not used.
    for (const Reference& ref : references_) {
      if (ref.scale == scale_ && shows_it(ref.grey, ref.square)) return true;
    }
    // The lost frame kLostHistory frames back (the scale does not change while lost), with the target's square of
    // the loss frame excluded.
    return lost_greys_.size() == kLostHistory && !references_.empty() && references_.back().scale == scale_ &&
           shows_it(lost_greys_.front(), references_.back().square);
  }

  /// Adds an accepted frame to the calibration window — only a typical one (cost not above 1/S_t) once the window
  /// has its first samples: accepted but unusual frames (a partial occlusion, a blurred frame) must not drag the
  /// thresholds up with them.
  void calibrate(double cost, double dis, double u, const Disc& sample, const DtmThresholds& t) {
    if (costs_.size() >= kMinCalibrationSamples && cost > t.update) return;
    if (params_.verify && disagreements_.size() >= kMinCalibrationSamples && u > t.update_disagreement) return;
    remember(costs_, cost);
    typical_since_update_ = true;
    updates_since_typical_ = 0;
    if (std::isfinite(dis)) remember(distances_, dis);
    if (!params_.verify) return;
    remember(disagreements_, u);
    if (params_.learn_reliability) learn_reliability(sample);
  }

  /// Searches `positions` of `grey` and, with `verify`, verifies the best match (`verify()`: u, its disc in
  /// `sample`, its angle in `angle`); when its u is atypical, the kWindowCandidates − 1 next distinct minima below
  /// T_d too, and the best-agreeing of them is the match. After a loss the kReacquireCandidates lowest
  /// distinct minima (pairwise more than N/2 apart, below strong_reacquire_cost) are verified cheapest first, and
  /// the first with u below the re-acquisition's verification threshold that is not a still look-alike is the
  /// match. `found` is false when none passes.
  MatchResult find(const cv::Mat& grey, cv::Point origin, const cv::Rect& positions, SearchOptions options,
                   cv::Point hint, const DtmThresholds& t, bool after_loss, Disc& sample, double& angle, double& u) {
    if (!params_.verify) {
      options.matches = 1;
      const MatchResult m = after_loss && pyramid_levels() ? pyramid_search(grey, positions, options, hint).front()
                                                           : matcher_->search(grey, positions, options, hint);
      last_positions_ = m.positions;
      return m;
    }
    if (!after_loss) {
      const MatchResult best = matcher_->search(grey, positions, options, hint);
      last_positions_ = best.positions;
      if (!best.found) return best;
      u = verify(grey, best, t.occlusion_disagreement, sample, angle);
      if (u <= t.update_disagreement) return best;
      // An atypical agreement: the window may hold a look-alike the ring statistics prefer to the target. The
      // window's next distinct minima below T_d are verified too, and the one that agrees best is the match.
      options.matches = kWindowCandidates;
      options.max_cost = t.occlusion;
      MatchResult chosen = best;
      Disc other;
      double other_angle = 0.0;
      for (const MatchResult& candidate : matcher_->search_minima(grey, positions, options, hint)) {
        if (!candidate.found || candidate.top_left == best.top_left) continue;
        // At the angle the rings' harmonics give, without the full-turn retry: an alternative has to agree at once.
        const double v = verify(grey, candidate, std::numeric_limits<double>::infinity(), other, other_angle);
        if (v < u) {
          u = v;
          chosen = candidate;
          angle = other_angle;
          std::swap(sample, other);
        }
      }
      return chosen;
    }
    options.matches = kReacquireCandidates;
    const double ceiling = strong_reacquire_cost(t);  // the search's bound, except on a coarse grid
    const std::vector<MatchResult> candidates = pyramid_levels() ? pyramid_search(grey, positions, options, hint)
                                                                 : matcher_->search_minima(grey, positions, options, hint);
    last_positions_ = candidates.front().positions;
    for (const MatchResult& candidate : candidates) {
      if (!candidate.found || candidate.cost > ceiling) break;
      // The verification tells the target from a look-alike far better than the ring statistics, whose cost for
      // the target come back can sit just above the re-acquisition threshold for many frames: up to the ceiling of
      // strong_reacquire_cost, the verification decides.
      u = verify(grey, candidate, t.reacquire_disagreement, sample, angle);
      if (u <= t.reacquire_disagreement && !static_lookalike(grey, origin, candidate.top_left)) return candidate;
    }
    return {};
  }

  /// `pyramid`: the levels of the whole-frame search's coarse stage, L with the template at N/2^L ≥ kPyramidMinSize
  /// pixels (0: no pyramid, the template is too small for one level).
  [[nodiscard]] int pyramid_levels() const {
    if (!params_.pyramid) return 0;
    int levels = 0;
    while ((size_ >> (levels + 1)) >= kPyramidMinSize) ++levels;
    return levels;
  }

  /// The whole-frame search through a pyramid (`pyramid`): the ring criterion with the template reduced by f = 2^L
  /// over the frame reduced by f gives kPyramidCandidates distinct minima; each is refined at full resolution over
  /// the positions within f + 1 pixels of it (with `options`: its bound, its sub-pixel fit), and the best
  /// `options.matches` distinct results are returned, cheapest first (one with found = false when none is). The
  /// cost is about 1/f² of the full search plus a few small windows.
  std::vector<MatchResult> pyramid_search(const cv::Mat& grey, const cv::Rect& positions, const SearchOptions& options,
                                          cv::Point hint) {
    const int levels = pyramid_levels();
    const int f = 1 << levels;
    const int coarse_size = size_ >> levels;
    if (!coarse_matcher_ || coarse_matcher_->layout().size() != coarse_size || coarse_template_stale_) {
      coarse_matcher_.emplace(coarse_size, params_.criterion_params());
      cv::Mat coarse_template;
      cv::resize(template_, coarse_template, cv::Size(coarse_size + 2, coarse_size + 2), 0, 0, cv::INTER_AREA);
      coarse_matcher_->set_template(coarse_template);
      coarse_template_stale_ = false;
    }
    cv::Mat coarse;
    cv::resize(grey, coarse, cv::Size(grey.cols / f, grey.rows / f), 0, 0, cv::INTER_AREA);
    SearchOptions coarse_options;
    coarse_options.strategy = SearchStrategy::exhaustive;
    coarse_options.subpixel = false;
    coarse_options.matches = kPyramidCandidates;
    const cv::Rect coarse_positions(positions.x / f, positions.y / f, positions.width / f + 1, positions.height / f + 1);
    std::vector<MatchResult> refined;
    const std::vector<MatchResult> minima =
        coarse_matcher_->search_minima(coarse, coarse_positions, coarse_options, cv::Point(hint.x / f, hint.y / f));
    int visited = minima.front().positions;  // the coarse search's, then every refinement's
    for (const MatchResult& m : minima) {
      if (!m.found) continue;
      // The coarse square's centre, at full resolution, and the full-size square there.
      const double cx = f * (m.top_left.x + coarse_size / 2.0), cy = f * (m.top_left.y + coarse_size / 2.0);
      const cv::Point at(static_cast<int>(std::lround(cx - size_ / 2.0)), static_cast<int>(std::lround(cy - size_ / 2.0)));
      const int r = f + 1;
      const cv::Rect window = cv::Rect(at.x - r, at.y - r, 2 * r + 1, 2 * r + 1) & positions;
      if (window.empty()) continue;
      SearchOptions fine = options;
      fine.strategy = SearchStrategy::exhaustive;
      fine.matches = 1;
      const MatchResult best = matcher_->search(grey, window, fine, at);
      visited += best.positions;
      if (best.found) refined.push_back(best);
    }
    std::sort(refined.begin(), refined.end(), [](const MatchResult& a, const MatchResult& b) { return a.cost < b.cost; });
    std::vector<MatchResult> out;
    for (const MatchResult& m : refined) {
      const bool distinct = std::all_of(out.begin(), out.end(), [&](const MatchResult& o) {
        return std::max(std::abs(o.top_left.x - m.top_left.x), std::abs(o.top_left.y - m.top_left.y)) > size_ / 2;
      });
      if (distinct) out.push_back(m);
      if (static_cast<int>(out.size()) == options.matches) break;
    }
    if (out.empty()) out.push_back(MatchResult{});
    for (MatchResult& m : out) m.positions = visited;
    return out;
  }

  void remember(std::deque<double>& values, double v) const {
    values.push_back(v);
    while (values.size() > static_cast<std::size_t>(params_.calibration_frames)) values.pop_front();
  }

  /// Median and spread of the calibration costs (the first-frame prior until there are enough of them).
  [[nodiscard]] Robust cost_statistics() const {
    Robust cost = robust(costs_);
    if (costs_.size() < kMinCalibrationSamples) {
      cost.median = std::max(prior_cost_, costs_.empty() ? 0.0 : cost.median);
      cost.sigma = 0.0;
    }
    return cost;
  }
  [[nodiscard]] double typical_cost() const { return cost_statistics().median; }

  DtmThresholds current_thresholds() const {
    const Robust cost = cost_statistics();
    const double m = cost.median;
    DtmThresholds t;
    t.occlusion = params_.occlusion_threshold > 0.0
                      ? params_.occlusion_threshold
                      : std::max({params_.occlusion_ratio * m, m + 6.0 * cost.sigma, params_.min_occlusion_cost});
    t.reacquire = std::min(t.occlusion, std::max(params_.reacquire_ratio * m, params_.min_occlusion_cost));
    t.update = params_.similarity_threshold > 0.0 ? 1.0 / params_.similarity_threshold
                                                  : std::max(params_.update_ratio * m, m + 2.0 * cost.sigma);
    t.distractor = distractor_cost_;
    // A look-alike elsewhere in the frame matches at d: a full-frame search accepts only a match with a clear
    // margin below it.
    t.reacquire = std::min(t.reacquire, toward_distractor(m, params_.distractor_fraction));
    if (params_.distance_threshold > 0.0) {
      t.distance = params_.distance_threshold;
    } else {
      const Robust d = robust(distances_);
      const double statistical = distances_.size() >= kMinCalibrationSamples ? d.median + 6.0 * d.sigma : 0.0;
      t.distance = std::max(params_.min_distance_fraction * size_, statistical);
    }
    t.coarse_step = basin_.empty() ? 1 : coarse_step(t);
    // The verification thresholds follow the same rules on the disagreement u = 1 − z.
    Robust u = robust(disagreements_);
    if (disagreements_.size() < kMinCalibrationSamples) {
      u.median = std::max(prior_disagreement_, disagreements_.empty() ? 0.0 : u.median);
      u.sigma = 0.0;
    }
    t.occlusion_disagreement =
        std::max({params_.occlusion_ratio * u.median, u.median + 6.0 * u.sigma, params_.min_disagreement});
    t.reacquire_disagreement = std::min(t.occlusion_disagreement,
                                        std::max(params_.reacquire_ratio * u.median, params_.min_reacquire_disagreement));
    t.update_disagreement =
        std::max({params_.update_ratio * u.median, u.median + 2.0 * u.sigma, 0.5 * params_.min_disagreement});
    return t;
  }

  /// The matched patch P_t without verification: the frame around the sub-pixel match, turned back to the
  /// template's orientation (by the rotation the rings' first harmonics show there, measured only on the frames
  /// that update) when `align`, as an (N+2)×(N+2) CV_32F patch like the template.
  [[nodiscard]] cv::Mat aligned_patch(const cv::Mat& grey, const MatchResult& match, bool align) {
    const double a = align ? matcher_->rotation_at(grey, match.top_left) : 0.0;
    return turned_patch(grey, match, std::isfinite(a) ? a : 0.0);
  }

  /// The frame around the sub-pixel match turned by −`angle` degrees, as an (N+2)×(N+2) CV_32F patch.
  [[nodiscard]] cv::Mat turned_patch(const cv::Mat& grey, const MatchResult& match, double angle) const {
    // The frame turned by −α about the match (undoing the rotation the template shows there), its pixel-index
    // centre (continuous centre − ½) mapped onto the centre of the (N+2)² patch.
    // Only the neighbourhood the turned patch can reach is converted to float (half-diagonal plus a pixel).
    const int reach = static_cast<int>(std::ceil((size_ + 2) * 0.7072)) + 2;
    const cv::Rect roi = cv::Rect(static_cast<int>(std::floor(match.centre.x)) - reach,
                                  static_cast<int>(std::floor(match.centre.y)) - reach, 2 * reach + 1, 2 * reach + 1) &
                         cv::Rect(0, 0, grey.cols, grey.rows);
    cv::Mat local;
    grey(roi).convertTo(local, CV_32F);
    const cv::Point2f centre(static_cast<float>(match.centre.x - 0.5 - roi.x),
                             static_cast<float>(match.centre.y - 0.5 - roi.y));
    cv::Mat warp = cv::getRotationMatrix2D(centre, -angle, 1.0);
    const double out_centre = (size_ + 2 - 1) / 2.0;
    warp.at<double>(0, 2) += out_centre - centre.x;
    warp.at<double>(1, 2) += out_centre - centre.y;
    cv::Mat patch;  // outside the ROI only where the ROI met the frame's edge: repeating it is the frame's rule
    cv::warpAffine(local, patch, warp, cv::Size(size_ + 2, size_ + 2), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    return patch;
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

  /// The disagreement of an aligned patch with the template over the inscribed disc (the pixels a rotation keeps
  /// inside the square): 1 − ZNCC, 0 = the same up to gain and offset, 1 when either is flat.
  [[nodiscard]] double disagreement(const Disc& sample) const { return disagreement(template_disc_, sample); }
  [[nodiscard]] double disagreement(const Disc& reference, const Disc& sample) const {
    const Moments m = moments(reference, sample);
    const double floor = kRingMinContrast * kRingMinContrast;
    if (!(m.var_a > floor && m.var_b > floor)) return 1.0;
    return 1.0 - m.cov / std::sqrt(m.var_a * m.var_b);
  }

  /// Weighted means, variances and covariance of the template (a) and an aligned patch (b) over the disc, with the
  /// reliability weights (uniform until learned).
  struct Moments {
    double mean_a = 0.0, mean_b = 0.0, var_a = 0.0, var_b = 0.0, cov = 0.0;
  };
  [[nodiscard]] Moments moments(const Disc& sample) const { return moments(template_disc_, sample); }
  [[nodiscard]] Moments moments(const Disc& reference, const Disc& sample) const {
    const bool weighted = weights_.size() == sample.size();
    double sw = 0.0, sa = 0.0, sb = 0.0, saa = 0.0, sbb = 0.0, sab = 0.0;
    for (std::size_t i = 0; i < sample.size(); ++i) {
      const double w = weighted ? weights_[i] : 1.0;
      const double a = reference[i], b = sample[i];
      sw += w;
      sa += w * a;
      sb += w * b;
      saa += w * a * a;
      sbb += w * b * b;
      sab += w * a * b;
    }
    Moments m;
    m.mean_a = sa / sw;
    m.mean_b = sb / sw;
    m.var_a = saa / sw - m.mean_a * m.mean_a;
    m.var_b = sbb / sw - m.mean_b * m.mean_b;
    m.cov = sab / sw - m.mean_a * m.mean_b;
    return m;
  }

  /// The frame around the sub-pixel match turned by −`angle` degrees, sampled bilinearly (the frame's edge repeated)
  /// at the template's disc pixels in layout order: the disc of `turned_patch` without the rest of the square.
  void sample_disc(const cv::Mat& grey, const MatchResult& match, double angle, Disc& out, double zoom = 1.0) const {
    const std::size_t count = disc_dx_.size();
    out.resize(count);
    const double rad = angle * std::acos(-1.0) / 180.0;
    const auto c = static_cast<float>(zoom * std::cos(rad)), s = static_cast<float>(zoom * std::sin(rad));
    const auto cx = static_cast<float>(match.centre.x - 0.5), cy = static_cast<float>(match.centre.y - 0.5);
    const int max_x = grey.cols - 1, max_y = grey.rows - 1;
    // Inside the frame with a pixel to spare, no sample needs the edge rule (the common case).
    const double reach = zoom * size_ / 2.0 + 2.0;
    const bool inside = cx - reach >= 0 && cy - reach >= 0 && cx + reach <= max_x && cy + reach <= max_y;
    const auto step = static_cast<std::ptrdiff_t>(grey.step[0]);
    // In blocks: first the sample coordinates (a loop the compiler vectorises), then the four reads of each.
    constexpr std::size_t kBlock = 256;
    std::array<int, kBlock> xs{}, ys{};
    std::array<float, kBlock> wxs{}, wys{};
    for (std::size_t begin = 0; begin < count; begin += kBlock) {
      const std::size_t n = std::min(kBlock, count - begin);
      const float* dx = disc_dx_.data() + begin;
      const float* dy = disc_dy_.data() + begin;
      for (std::size_t i = 0; i < n; ++i) {
        const float fx = cx + c * dx[i] + s * dy[i], fy = cy - s * dx[i] + c * dy[i];
        int xa = static_cast<int>(fx), ya = static_cast<int>(fy);  // ⌊·⌋: truncation, corrected below zero
        xa -= fx < static_cast<float>(xa) ? 1 : 0;
        ya -= fy < static_cast<float>(ya) ? 1 : 0;
        xs[i] = xa;
        ys[i] = ya;
        wxs[i] = fx - static_cast<float>(xa);
        wys[i] = fy - static_cast<float>(ya);
      }
      for (std::size_t i = 0; i < n; ++i) {
        int xa = xs[i], ya = ys[i], xb = xa + 1, yb = ya + 1;
        if (!inside) {
          xa = std::clamp(xa, 0, max_x);
          xb = std::clamp(xb, 0, max_x);
          ya = std::clamp(ya, 0, max_y);
          yb = std::clamp(yb, 0, max_y);
        }
        const uchar* r0 = grey.data + ya * step;
        const uchar* r1 = grey.data + yb * step;
        const float top = static_cast<float>(r0[xa]) + wxs[i] * static_cast<float>(r0[xb] - r0[xa]);
        const float bottom = static_cast<float>(r1[xa]) + wxs[i] * static_cast<float>(r1[xb] - r1[xa]);
        out[begin + i] = top + wys[i] * (bottom - top);
      }
    }
  }

  /// The template's disc pixels in layout order (one side of every verification).
  void refresh_template_disc() {
    const auto pixels = matcher_->layout().pixels();
    template_disc_.resize(pixels.size());
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      template_disc_[i] = template_.at<float>(pixels[i].y + 1, pixels[i].x + 1);
    }
  }

  /// Learns which template pixels are reliable (beyond the paper): the running mean of the squared difference of the
  /// standardised aligned patch and template per disc pixel, over the typical frames. Pixels of the target agree
  /// frame after frame; background pixels (the square template's corners of the disc, the gaps of a structure)
  /// change as the target moves or turns against its background. Weights 1 / (r_p + median r).
  void learn_reliability(const Disc& sample) {
    const Moments m = moments(sample);
    if (!(m.var_a > 0.0 && m.var_b > 0.0)) return;
    // Float lanes (the loops vectorise): residuals are averages of squares of standardised values, order 1.
    const auto mean_a = static_cast<float>(m.mean_a), mean_b = static_cast<float>(m.mean_b);
    const auto inv_a = static_cast<float>(1.0 / std::sqrt(m.var_a)), inv_b = static_cast<float>(1.0 / std::sqrt(m.var_b));
    residual_.resize(sample.size(), 0.0F);
    ++residual_count_;
    const auto beta = static_cast<float>(std::max(kReliabilityRate, 1.0 / residual_count_));
    for (std::size_t i = 0; i < sample.size(); ++i) {
      const float d = (template_disc_[i] - mean_a) * inv_a - (sample[i] - mean_b) * inv_b;
      residual_[i] += beta * (d * d - residual_[i]);
    }
    const int learned = residual_count_ - static_cast<int>(kMinCalibrationSamples);
    if (learned < 0) return;
    if (learned % kReliabilityScalePeriod == 0) {
      std::vector<float> sorted = residual_;
      const auto mid = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
      std::nth_element(sorted.begin(), mid, sorted.end());
      reliability_scale_ = std::max(*mid, 1e-6F);
    }
    weights_.resize(sample.size());
    for (std::size_t i = 0; i < sample.size(); ++i) weights_[i] = 1.0F / (residual_[i] + reliability_scale_);
  }

  /// The rotation of the template at the match by the rings' first harmonics (0 when they carry no phase).
  [[nodiscard]] double aligned_rotation(const cv::Mat& grey, const MatchResult& match) {
    const double a = matcher_->rotation_at(grey, match.top_left);
    return std::isfinite(a) ? a : 0.0;
  }

  /// `scale`: the disagreement of the match (turned by `angle`) sampled at 1/(1 + δ), 1 and 1 + δ times the
  /// template's size, against the current and the first template (summed); the vertex of the parabola through the
  /// three, in log scale and clamped to ±δ, is the frame's measurement (the current size while neither neighbour
  /// beats it), and the scale moves `scale_rate` of the way to it.
  void estimate_scale(const cv::Mat& grey, const MatchResult& match, double angle) {
    const double l = std::log1p(params_.scale_step);
    std::array<double, 3> u{};
    Disc sample;
    for (int i = 0; i < 3; ++i) {
      sample_disc(grey, match, angle, sample, std::exp((i - 1) * l));
      u[static_cast<std::size_t>(i)] = disagreement(template_disc_, sample) + disagreement(first_disc_, sample);
    }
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
  /// orientation when `align_update`), sampled at the sub-pixel match.
  void update_template(const cv::Mat& grey, const MatchResult& match, const cv::Mat& patch) {
    if (typical_since_update_) {  // the template as the last typical frame saw it, for `revert_on_loss`
      typical_template_ = template_.clone();
      typical_basin_ = basin_;
      typical_since_update_ = false;
    }
    ++updates_since_typical_;
    const double w3 = params_.blend_weight;
    cv::addWeighted(template_, w3, patch, 1.0 - w3, 0.0, template_);
    matcher_->set_template(template_);
    coarse_template_stale_ = true;
    refresh_template_disc();
    measure_basin(grey, match.top_left);
  }

  [[nodiscard]] Box box_at(const Point& centre) const {
    return Box{0.0, 0.0, box_size_.x * scale_, box_size_.y * scale_}.centred_at(centre);
  }

  DtmParams declared_;  // as given (reported)
  DtmParams params_;    // with the preset applied
  std::optional<RingMatcher> matcher_;
  std::optional<RingMatcher> coarse_matcher_;  // `pyramid`: the template reduced, for the whole-frame search
  bool coarse_template_stale_ = true;
  int last_positions_ = 0;  // positions the last update's search visited
  LeastSquaresPredictor predictor_;
  cv::Mat template_;  // (N+2)×(N+2) CV_32F
  int size_ = 0;      // N
  Point box_size_;
  Point offset_;
  int frame_index_ = 0;
  bool lost_ = false;
  int coasting_ = 0;
  std::deque<double> costs_, distances_, disagreements_;
  Disc template_disc_;                     // the template's disc pixels, see refresh_template_disc
  Disc first_disc_;                        // the first template's (the scale estimate's anchor)
  double scale_ = 1.0;                     // the target's size over its initial size
  std::vector<float> disc_dx_, disc_dy_;   // their offsets from the square's centre (layout order)
  std::vector<float> residual_, weights_;  // per disc pixel (layout order), see learn_reliability
  int residual_count_ = 0;
  float reliability_scale_ = 1.0F;  // median residual, see learn_reliability
  double prior_disagreement_ = kMaxPriorCost;
  double prior_cost_ = kMaxPriorCost;
  std::vector<double> basin_;  // see measure_basin
  double last_distance_ = kNaN;
  double last_agreement_ = kNaN;
  double distractor_cost_ = std::numeric_limits<double>::infinity();
  /// A grey frame and the template square where the target was in it (see `reject_static_lookalikes`).
  struct Reference {
    cv::Mat grey;       // the working image (the frame resampled by 1/scale)
    cv::Point square;   // the target's square in it
    double scale = 1.0;
  };
  std::vector<Reference> references_;  // the first frame, then the frame of the latest loss
  // `revert_on_loss`: the template (and its basin) in use at the last typical frame before the latest blend, and
  // the blends since the last typical frame.
  cv::Mat typical_template_;
  std::vector<double> typical_basin_;
  bool typical_since_update_ = false;
  int updates_since_typical_ = 0;
  cv::Point last_square_;              // top-left of the last accepted match, frame coordinates
  std::deque<cv::Mat> lost_greys_;     // see remember_lost_frame
};

}  // namespace

std::unique_ptr<DtmTracker> create_dtm(const DtmParams& params) {
  params.validate();
  return std::make_unique<Dtm>(params);
}

std::unique_ptr<Tracker> create_dtm_tracker(const DtmParams& params) { return create_dtm(params); }

}  // namespace tmtrack
