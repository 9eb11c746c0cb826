#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../support/clutter.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/track/dtm.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace {

using testing::clutter;
using testing::with_noise;

// ---------------------------------------------------------------------------------------------------------------
// A small synthetic sequence built here: a textured disc moving along a wave and turning 3° per frame over
// clutter, passing behind a flat plate, and coming out on the other side.

constexpr int kSize = 35;              // template side
constexpr double kDiscRadius = 21.0;   // the disc covers the template's inscribed circle (17.5 px) and a bit
constexpr double kDegreesPerFrame = 3.0;

struct Frame {
  cv::Mat image;
  Point centre;       // true centre of the disc
  double visible = 1.0;  // share of the template's inscribed disc not covered by the plate
};

class DiscSequence {
 public:
  /// `plate`: the rectangle of the occluding plate (empty for none). `jump_at`: from this frame on the disc is
  /// displaced by `jump` (a sudden change).
  explicit DiscSequence(cv::Rect plate = {}, int jump_at = -1, Point jump = {0, 0})
      : background_(clutter({320, 240}, 77)), texture_(clutter({120, 120}, 5)), plate_(plate), jump_at_(jump_at),
        jump_(jump) {
    // A bolder texture than the background: the target is what the tracker should prefer.
    texture_.convertTo(texture_, CV_8U, 1.4, -50.0);
  }

  [[nodiscard]] Point centre(int t) const {
    Point c{50.0 + 3.0 * t, 120.0 + 30.0 * std::sin(t / 14.0)};
    if (jump_at_ >= 0 && t >= jump_at_) c = {c.x + jump_.x, c.y + jump_.y};
    return c;
  }

  [[nodiscard]] Frame frame(int t) const {
    Frame f;
    f.centre = centre(t);
    f.image = background_.clone();
    // Texture turned by 3°·t about its centre, placed with its centre at f.centre (pixel index = continuous − ½).
    const cv::Point2f tex_centre(59.5f, 59.5f);
    cv::Mat warp = cv::getRotationMatrix2D(tex_centre, kDegreesPerFrame * t, 1.0);
    warp.at<double>(0, 2) += f.centre.x - 0.5 - tex_centre.x;
    warp.at<double>(1, 2) += f.centre.y - 0.5 - tex_centre.y;
    cv::Mat disc, mask(texture_.size(), CV_8U, cv::Scalar(0)), warped_mask;
    cv::circle(mask, cv::Point(60, 60), static_cast<int>(kDiscRadius), cv::Scalar(255), -1, cv::LINE_8);
    cv::warpAffine(texture_, disc, warp, f.image.size(), cv::INTER_LINEAR);
    cv::warpAffine(mask, warped_mask, warp, f.image.size(), cv::INTER_NEAREST);
    disc.copyTo(f.image, warped_mask);
    if (plate_.area() > 0) {
      cv::rectangle(f.image, plate_, cv::Scalar(30), cv::FILLED);  // a dark plate, like the `occlusion` scene's
      f.visible = visible_fraction(f.centre);
    }
    f.image = with_noise(f.image, 2.0, t);
    return f;
  }

  [[nodiscard]] Box initial_box() const {
    const Point c = centre(0);
    return Box{0, 0, kSize, kSize}.centred_at(c);
  }

 private:
  /// Share of the template's inscribed circle (radius 17.5) outside the plate, by counting a fine grid.
  [[nodiscard]] double visible_fraction(const Point& c) const {
    int inside = 0, outside = 0;
    for (double dy = -17.25; dy <= 17.25; dy += 0.5) {
      for (double dx = -17.25; dx <= 17.25; dx += 0.5) {
        if (dx * dx + dy * dy > 17.5 * 17.5) continue;
        const double x = c.x + dx, y = c.y + dy;
        const bool covered = x >= plate_.x && x < plate_.x + plate_.width && y >= plate_.y && y < plate_.y + plate_.height;
        (covered ? inside : outside)++;
      }
    }
    return static_cast<double>(outside) / (inside + outside);
  }

  cv::Mat background_, texture_;
  cv::Rect plate_;
  int jump_at_;
  Point jump_;
};

/// The plate the disc passes behind: it covers the disc completely for frames 30–59 (x from 140 to 227).
const cv::Rect kPlate(118, 72, 132, 100);

double error(const TrackResult& r, const Point& truth) {
  return r.box ? distance(r.box->centre(), truth) : std::numeric_limits<double>::infinity();
}

/// Frames 1..`frames` on which dtm with `p`, started on a `side`×`side` box at centre(0), reports a box within
/// 3 px of centre(t).
template <class FrameAt, class CentreAt>
int frames_held(const DtmParams& p, const FrameAt& frame, const CentreAt& centre, int side, int frames) {
  auto tracker = create_dtm(p);
  tracker->init(frame(0), Box{0, 0, double(side), double(side)}.centred_at(centre(0)));
  int n = 0;
  for (int t = 1; t <= frames; ++t) {
    const TrackResult r = tracker->update(frame(t));
    if (r.status != Status::lost && error(r, centre(t)) < 3.0) ++n;
  }
  return n;
}

// ---------------------------------------------------------------------------------------------------------------

TEST(DtmParams, DefaultsValidateAndBadValuesAreNamed) {
  EXPECT_NO_THROW(DtmParams{}.validate());
  const auto expect_named = [](DtmParams p, const std::string& field) {
    try {
      p.validate();
      FAIL() << "expected an error for " << field;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  DtmParams p;
  p.window_scale = 0.5;
  expect_named(p, "dtm.window_scale");
  p = {};
  p.blend_weight = 1.2;
  expect_named(p, "dtm.blend_weight");
  p = {};
  p.occlusion_ratio = 1.0;
  expect_named(p, "dtm.occlusion_ratio");
  p = {};
  p.calibration_frames = 2;
  expect_named(p, "dtm.calibration_frames");
  p = {};
  p.linear_weight = -0.1;
  expect_named(p, "linear_weight");
  p = {};
  p.gradient_weight = -1.0;
  expect_named(p, "gradient_weight");
}

TEST(DtmParams, DefaultsFollowThePaperAndTheParts) {
  const DtmParams p;
  EXPECT_DOUBLE_EQ(p.window_scale, 2.0);   // R_c: twice the template (Section 2.3)
  EXPECT_DOUBLE_EQ(p.linear_weight, 0.8);  // W4 (Eq. (15))
  EXPECT_EQ(p.linear_points, 3);
  EXPECT_EQ(p.quadratic_points, 5);
  EXPECT_DOUBLE_EQ(p.grey_weight, RingCriterionParams{}.grey_weight);
  EXPECT_EQ(p.criterion_params().gradient, GradientOperator::sobel);
}

TEST(DtmFactory, IsTheFirstTrackerAndTakesOverrides) {
  ASSERT_FALSE(available_trackers().empty());
  EXPECT_EQ(available_trackers().front().name, "dtm");
  auto tracker = create_tracker("dtm", {{"blend_weight", "0.5"}, {"window_search", "coarse_to_fine"}});
  EXPECT_EQ(tracker->name(), "dtm");
  bool seen_blend = false, seen_search = false;
  for (const ParamEntry& e : tracker->params()) {
    if (e.name == "blend_weight") {
      seen_blend = true;
      EXPECT_EQ(e.value, "0.5");
    }
    if (e.name == "window_search") {
      seen_search = true;
      EXPECT_EQ(e.value, "coarse_to_fine");
    }
  }
  EXPECT_TRUE(seen_blend);
  EXPECT_TRUE(seen_search);
  EXPECT_THROW(create_tracker("dtm", {{"no_such_field", "1"}}), Error);
  EXPECT_THROW(create_tracker("dtm", {{"window_scale", "0"}}), Error);
}

TEST(Dtm, RejectsBoxesSmallerThanTheRingLayout) {
  const cv::Mat image = clutter({100, 100}, 1);
  auto tracker = create_dtm();
  EXPECT_THROW(tracker->init(image, {10, 10, 6, 20}), Error);
  EXPECT_NO_THROW(tracker->init(image, {10, 10, 7, 20}));
}

TEST(Dtm, AStillTargetIsTrackedExactlyWithScoreOne) {
  const cv::Mat image = clutter({200, 160}, 3);
  auto tracker = create_dtm();
  const Box box{60.0, 50.0, 35.0, 35.0};
  tracker->init(image, box);
  for (int i = 0; i < 5; ++i) {
    const TrackResult r = tracker->update(image);
    ASSERT_TRUE(r.box);
    EXPECT_EQ(r.status, Status::tracking);
    // The integer match is exact; the parabola through asymmetric neighbour costs moves it by a few hundredths.
    // The template is the frame's square blended with its own resampling (the update turns the match back by the
    // angle the verification found, a few hundredths of a degree): the cost stays within a thousandth or so.
    EXPECT_NEAR(r.box->centre().x, box.centre().x, 0.1);
    EXPECT_NEAR(r.box->centre().y, box.centre().y, 0.1);
    EXPECT_NEAR(r.cost, 0.0, 5e-3);
    EXPECT_GT(r.score, 0.95);
    EXPECT_NEAR(r.predicted.x, box.centre().x, 0.15);
    EXPECT_TRUE(r.template_updated);  // a match that stands out updates the template (by itself: no change)
    // Measured around the update (TrackResult's default is 0): an update does work, so it takes some time.
    EXPECT_GT(r.update_ms, 0.0);
    EXPECT_TRUE(std::isfinite(r.update_ms));
  }
}

TEST(Dtm, BoxesThatAreNotSquareKeepTheirSizeAndCentre) {
  // A 31×47 box: the template is the central 31×31 square; the box (its size and centre) follows the target.
  const DiscSequence seq;
  DtmParams p;
  p.scale = false;  // the box keeps its size only without the scale estimate
  auto tracker = create_dtm(p);
  const Point c0 = seq.centre(0);
  tracker->init(seq.frame(0).image, Box{0, 0, 31, 47}.centred_at(c0));
  for (int t = 1; t <= 20; ++t) {
    const Frame f = seq.frame(t);
    const TrackResult r = tracker->update(f.image);
    ASSERT_TRUE(r.box) << "frame " << t;
    EXPECT_DOUBLE_EQ(r.box->width, 31.0);
    EXPECT_DOUBLE_EQ(r.box->height, 47.0);
    EXPECT_LT(error(r, f.centre), 1.5) << "frame " << t;
  }
}

TEST(Dtm, TracksThroughAnOcclusionAndReacquires) {
  const DiscSequence seq(kPlate);
  auto tracker = create_dtm();
  tracker->init(seq.frame(0).image, seq.initial_box());
  int hidden = 0, first_visible_after = -1, reacquired_at = -1, updates = 0;
  bool seen_hidden = false;
  double worst_before = 0.0, worst_after = 0.0;
  for (int t = 1; t <= 82; ++t) {  // the disc leaves the 320-px frame after t = 84
    const Frame f = seq.frame(t);
    const TrackResult r = tracker->update(f.image);
    EXPECT_TRUE(is_finite(r.predicted)) << "frame " << t;
    EXPECT_GE(r.score, 0.0);
    EXPECT_LE(r.score, 1.0);
    if (r.status == Status::coasting) {
      ASSERT_TRUE(r.box);
      EXPECT_NEAR(r.box->centre().x, r.predicted.x, 1e-9);  // coasting reports the prediction
    }
    if (r.status == Status::lost) {
      EXPECT_FALSE(r.box);  // lost vouches for no box
    }
    if (r.template_updated) ++updates;  // robust: the plate's part of the square stays out (RobustUpdate…)
    if (f.visible == 0.0) {
      seen_hidden = true;
      ++hidden;
      EXPECT_TRUE(r.status == Status::lost || r.status == Status::coasting)
          << "frame " << t << " is hidden but reported " << to_string(r.status);
      continue;
    }
    if (!seen_hidden) {
      if (f.visible == 1.0) {
        worst_before = std::max(worst_before, error(r, f.centre));
      }
      continue;
    }
    if (f.visible == 1.0 && first_visible_after < 0) first_visible_after = t;
    if (reacquired_at < 0 && r.box && error(r, f.centre) <= 3.0 &&
        (r.status == Status::reacquired || r.status == Status::tracking)) {
      reacquired_at = t;
    }
    if (first_visible_after >= 0 && t > first_visible_after + 3) worst_after = std::max(worst_after, error(r, f.centre));
  }
  EXPECT_GE(hidden, 25);
  ASSERT_GE(first_visible_after, 0);
  ASSERT_GE(reacquired_at, 0) << "never reacquired";
  EXPECT_LE(reacquired_at, first_visible_after + 3) << "reacquired too late";
  EXPECT_LT(worst_before, 2.0);
  EXPECT_LT(worst_after, 2.0);
  RecordProperty("updates", updates);
}

TEST(Dtm, ASuddenJumpIsFollowedWhereTheVerificationConfirmsIt) {
  // At frame 25 the disc jumps 14 px to the right (inside R_c, beyond D_t = 0.25·35 ≈ 8.8 px). The verified match
  // is the disc: dtm follows it at once.
  const DiscSequence seq({}, 25, {14.0, 0.0});
  auto tracker = create_dtm();
  tracker->init(seq.frame(0).image, seq.initial_box());
  for (int t = 1; t <= 40; ++t) {
    const Frame f = seq.frame(t);
    const TrackResult r = tracker->update(f.image);
    EXPECT_EQ(r.status, Status::tracking) << "frame " << t;
    EXPECT_LT(error(r, f.centre), 2.0) << "frame " << t;
    if (t == 25) {
      EXPECT_GT(dynamic_cast<DtmTracker&>(*tracker).last_distance(), 10.0);
    }
  }
}

TEST(Dtm, WithoutVerificationASuddenJumpCoastsOnThePredictionThenRelocks) {
  // The paper's rule (Section 2.4.1): DIS > D_t is a sudden change; the tracker reports the prediction.
  const DiscSequence seq({}, 25, {14.0, 0.0});
  DtmParams p;
  p.verify = false;
  p.target_model = false;  // the paper's rules decide the status here
  auto tracker = create_dtm(p);
  tracker->init(seq.frame(0).image, seq.initial_box());
  int relocked_at = -1;
  for (int t = 1; t <= 40; ++t) {
    const Frame f = seq.frame(t);
    const TrackResult r = tracker->update(f.image);
    if (t < 25) {
      EXPECT_EQ(r.status, Status::tracking) << "frame " << t;
      EXPECT_LT(error(r, f.centre), 2.0) << "frame " << t;
    } else if (t == 25) {
      EXPECT_EQ(r.status, Status::coasting);
      EXPECT_NEAR(distance(r.measured, f.centre), 0.0, 2.0);  // the match is right …
      ASSERT_TRUE(r.box);
      EXPECT_GT(error(r, f.centre), 10.0);  // … but the reported box is the prediction
      EXPECT_GT(dynamic_cast<DtmTracker&>(*tracker).last_distance(), 10.0);
    } else if (relocked_at < 0 && r.box && error(r, f.centre) < 2.0 && r.status != Status::coasting) {
      relocked_at = t;
    }
  }
  ASSERT_GE(relocked_at, 0);
  EXPECT_LE(relocked_at, 25 + DtmParams{}.max_coasting_frames + 1);
}

// `max_coasting_frames = 0` (the paper's preset): the tracker coasts on the prediction for as long as the match
// stays farther than D_t from it. D_t is set tiny here, so that the sub-pixel difference between a wave's
// position and its least-squares prediction is a "sudden change" on every frame: the run coasts while its
// prediction (fed with itself) still finds the disc in the window. With the default limit of 5 the sixth frame
// searches the whole frame and re-acquires.
TEST(Dtm, WithoutACoastingLimitTheTrackerCoastsUntilTheMatchIsNearThePrediction) {
  const DiscSequence seq;
  const auto run = [&](int limit) {
    DtmParams p;
    p.verify = false;
    p.distance_threshold = 0.01;
    p.max_coasting_frames = limit;
    auto tracker = create_dtm(p);
    tracker->init(seq.frame(0).image, seq.initial_box());
    int longest = 0, run_length = 0, reacquired = 0;
    for (int t = 1; t <= 14; ++t) {
      const Frame f = seq.frame(t);
      const TrackResult r = tracker->update(f.image);
      run_length = r.status == Status::coasting ? run_length + 1 : 0;
      longest = std::max(longest, run_length);
      reacquired += r.status == Status::reacquired ? 1 : 0;
      if (r.status == Status::coasting) {
        EXPECT_LT(error(r, f.centre), 8.0) << "limit " << limit << ", frame " << t;  // the prediction holds it
      }
    }
    return std::pair{longest, reacquired};
  };
  const auto [unlimited_longest, unlimited_reacquired] = run(0);
  EXPECT_GE(unlimited_longest, 10);
  EXPECT_EQ(unlimited_reacquired, 0);
  const auto [limited_longest, limited_reacquired] = run(5);
  EXPECT_LE(limited_longest, 5);
  EXPECT_GE(limited_reacquired, 1);
  DtmParams bad;
  bad.max_coasting_frames = -1;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(Dtm, ThresholdsCalibrateThemselvesAndExplicitOnesWin) {
  const DiscSequence seq;
  auto tracker = create_dtm();
  tracker->init(seq.frame(0).image, seq.initial_box());
  for (int t = 1; t <= 40; ++t) tracker->update(seq.frame(t).image);
  const DtmThresholds t = tracker->thresholds();
  // The decision layer's, on the evidence: typical < re-acquisition < the target's.
  EXPECT_GT(t.typical, 0.0);
  EXPECT_LT(t.typical, t.reacquire);
  EXPECT_LT(t.reacquire, t.lost);
  // The paper's, on the ring cost.
  EXPECT_GE(t.occlusion, 0.1);
  EXPECT_LT(t.update, t.occlusion);
  EXPECT_DOUBLE_EQ(t.distance, 0.25 * kSize);
  EXPECT_EQ(t.coarse_step, automatic_coarse_step(kSize));

  DtmParams fixed;
  fixed.occlusion_threshold = 0.3;
  fixed.distance_threshold = 6.0;
  fixed.similarity_threshold = 20.0;  // update when M_h > 1/20
  fixed.coarse_step = 4;
  auto explicit_tracker = create_dtm(fixed);
  explicit_tracker->init(seq.frame(0).image, seq.initial_box());
  explicit_tracker->update(seq.frame(1).image);
  const DtmThresholds e = explicit_tracker->thresholds();
  EXPECT_DOUBLE_EQ(e.occlusion, 0.3);
  EXPECT_DOUBLE_EQ(e.distance, 6.0);
  EXPECT_DOUBLE_EQ(e.update, 1.0 / 20.0);
  EXPECT_EQ(e.coarse_step, 4);
}

TEST(Dtm, PaperPresetTurnsEveryExtensionOffAndSearchesCoarseToFine) {
  DtmParams p;
  p.preset = DtmPreset::paper;
  const DtmParams e = p.effective();
  EXPECT_FALSE(e.verify);
  EXPECT_FALSE(e.align_update);
  EXPECT_FALSE(e.robust_update);
  EXPECT_FALSE(e.global_check);
  EXPECT_FALSE(e.turned_proposal);
  EXPECT_FALSE(e.window_covers_last);
  EXPECT_FALSE(e.scale);
  EXPECT_FALSE(e.pyramid);
  EXPECT_EQ(e.max_template, 0);
  EXPECT_EQ(e.reacquire_search, SearchStrategy::coarse_to_fine);
  EXPECT_FALSE(e.refine);
  EXPECT_FALSE(e.hold_distinct);
  EXPECT_FALSE(e.anchor_update);
  EXPECT_FALSE(e.predict_turn);
  // The criterion and the search as printed: ring means only, Eq. (4)'s central differences, every disc pixel
  // counted once, no sub-pixel fit, one coarse minimum refined over the square of side N (Section 2.2), and
  // coasting without a frame limit (Section 2.4.1 (a)).
  EXPECT_FALSE(e.ring_dipole);
  EXPECT_EQ(e.gradient, GradientOperator::central_difference);
  EXPECT_EQ(e.ring_weights, RingWeighting::pixels);
  EXPECT_FALSE(e.subpixel);
  EXPECT_EQ(e.coarse_candidates, 1);
  EXPECT_EQ(e.fine_square, FineSquare::one_step);
  EXPECT_EQ(e.max_coasting_frames, 0);
  EXPECT_EQ(e.criterion_params().ring_weights, RingWeighting::pixels);
  EXPECT_EQ(e.criterion_params().gradient, GradientOperator::central_difference);
  EXPECT_FALSE(e.criterion_params().ring_dipole);
  // The paper's own numbers are the defaults (W4, the fits' points, R_c twice the template).
  EXPECT_DOUBLE_EQ(e.window_scale, 2.0);
  EXPECT_EQ(e.linear_points, 3);
  EXPECT_EQ(e.quadratic_points, 5);
  EXPECT_DOUBLE_EQ(e.linear_weight, 0.8);
  EXPECT_NO_THROW(e.validate());
  const DtmParams d = DtmParams{}.effective();
  EXPECT_TRUE(d.verify) << "the default preset changes nothing";
  EXPECT_TRUE(d.ring_dipole);
  EXPECT_EQ(d.gradient, GradientOperator::sobel);
  EXPECT_EQ(d.ring_weights, RingWeighting::sqrt_pixels);
  EXPECT_TRUE(d.subpixel);
  EXPECT_EQ(d.coarse_candidates, 5);
  EXPECT_EQ(d.fine_square, FineSquare::two_steps);
  EXPECT_EQ(d.max_coasting_frames, 5);
  // The paper's tracker loses a target that vanishes and finds it again, elsewhere, through the coarse grid of
  // the paper's step (Section 2.2). Its criterion compares the rings' means alone, which this clutter imitates (the
  // whole-frame minimum is then a look-alike 95 px away); a target with a radial profile, a bullseye, it tells
  // from the clutter.
  cv::Mat scene = clutter({320, 240}, 31);
  cv::GaussianBlur(scene, scene, {0, 0}, 1.5);
  const Box box{100, 80, kSize, kSize};
  for (int radius = 17; radius >= 1; radius -= 2) {
    cv::circle(scene, cv::Point(117, 97), radius, cv::Scalar(radius % 4 == 1 ? 220 : 40), cv::FILLED, cv::LINE_AA);
  }
  auto tracker = create_dtm(p);
  tracker->init(scene, box);
  for (int t = 0; t < 6; ++t) EXPECT_EQ(tracker->update(with_noise(scene, 1.0, t)).status, Status::tracking);
  EXPECT_EQ(tracker->thresholds().coarse_step, automatic_coarse_step(kSize));
  const cv::Mat blank(scene.size(), CV_8U, cv::Scalar(128));
  EXPECT_EQ(tracker->update(with_noise(blank, 1.0, 10)).status, Status::lost);
  cv::Mat moved;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 60, 0, 1, 45);
  cv::warpAffine(scene, moved, shift, scene.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const TrackResult back = tracker->update(with_noise(moved, 1.0, 11));
  EXPECT_EQ(back.status, Status::reacquired);
  EXPECT_LT(error(back, {box.centre().x + 60, box.centre().y + 45}), 1.0);
  bool reported = false;
  for (const ParamEntry& entry : create_tracker("dtm", {{"preset", "paper"}})->params()) {
    reported |= entry.name == "preset" && entry.value == "paper";
  }
  EXPECT_TRUE(reported);
}

// A textured disc over clutter that grows from 1× to 1.6× its first size in 60 frames while it drifts and turns
// 1° per frame: with `scale` the box follows its size and the track stays on its centre; without it the box keeps
// its first size.
struct GrowingRun {
  double final_scale = 0.0;
  double final_width = 0.0;
  double worst_error = 0.0;  // over the last 20 frames
};
GrowingRun run_disc(bool scale, double growth, double turn_deg, int frames) {
  const cv::Mat background = clutter({320, 240}, 41);
  cv::Mat texture = clutter({160, 160}, 9);
  texture.convertTo(texture, CV_8U, 1.4, -50.0);
  const auto render = [&](int t, Point& centre, double& s) {
    s = 1.0 + growth * std::min(t, 60) / 60.0;
    centre = {140.0 + 0.8 * t, 120.0 + 10.0 * std::sin(t / 10.0)};
    const cv::Point2f tex_centre(79.5f, 79.5f);
    cv::Mat warp = cv::getRotationMatrix2D(tex_centre, turn_deg * t, s);
    warp.at<double>(0, 2) += centre.x - 0.5 - tex_centre.x;
    warp.at<double>(1, 2) += centre.y - 0.5 - tex_centre.y;
    cv::Mat disc, mask(texture.size(), CV_8U, cv::Scalar(0)), warped_mask;
    cv::circle(mask, cv::Point(80, 80), static_cast<int>(kDiscRadius), cv::Scalar(255), -1, cv::LINE_8);
    cv::warpAffine(texture, disc, warp, background.size(), cv::INTER_LINEAR);
    cv::warpAffine(mask, warped_mask, warp, background.size(), cv::INTER_NEAREST);
    cv::Mat image = background.clone();
    disc.copyTo(image, warped_mask);
    return with_noise(image, 2.0, t);
  };
  DtmParams p;
  p.scale = scale;
  auto tracker = create_dtm(p);
  Point centre;
  double s = 1.0;
  const cv::Mat first = render(0, centre, s);
  tracker->init(first, Box{0, 0, kSize, kSize}.centred_at(centre));
  GrowingRun run;
  TrackResult r;
  for (int t = 1; t <= frames; ++t) {
    r = tracker->update(render(t, centre, s));
    if (t > frames - 20) run.worst_error = std::max(run.worst_error, error(r, centre));
  }
  run.final_scale = tracker->scale();
  run.final_width = r.box ? r.box->width : 0.0;
  return run;
}

GrowingRun run_growing_disc(bool scale) { return run_disc(scale, 0.6, 1.0, 60); }

TEST(Dtm, ScaleEstimateFollowsAGrowingTarget) {
  const GrowingRun on = run_growing_disc(true);
  EXPECT_NEAR(on.final_scale, 1.6, 0.16);  // within 10 % (it lags by about one scale step)
  EXPECT_NEAR(on.final_width, kSize * on.final_scale, 1e-9);
  EXPECT_LT(on.worst_error, 4.0);
  const GrowingRun off = run_growing_disc(false);
  EXPECT_EQ(off.final_scale, 1.0);
  EXPECT_TRUE(off.final_width == 0.0 || off.final_width == kSize);  // lost, or the first size
}


// A textured disc (radius 0.6 × the box side, so it fills the square) circling 40 px around a point over clutter,
// 5.2 px and `turn` degrees per frame; frame t and t + 48 are the same (the benchmark's sequence, smaller frames).
class LapScene {
 public:
  LapScene(int side, double turn, cv::Size size = {400, 300}) : side_(side), size_(size) {
    const cv::Mat background = clutter(size, 3);
    cv::Mat texture = clutter({4 * side, 4 * side}, 4);
    texture.convertTo(texture, CV_8U, 1.4, -50.0);
    for (int t = 0; t < kPeriod; ++t) {
      const Point c = centre(t);
      const cv::Point2f tc(static_cast<float>(texture.cols) / 2.0f - 0.5f, static_cast<float>(texture.rows) / 2.0f - 0.5f);
      cv::Mat warp = cv::getRotationMatrix2D(tc, turn * t, 1.0);
      warp.at<double>(0, 2) += c.x - 0.5 - tc.x;
      warp.at<double>(1, 2) += c.y - 0.5 - tc.y;
      cv::Mat mask(texture.size(), CV_8U, cv::Scalar(0)), disc, warped_mask;
      cv::circle(mask, cv::Point(texture.cols / 2, texture.rows / 2), static_cast<int>(0.6 * side), cv::Scalar(255), -1);
      cv::warpAffine(texture, disc, warp, background.size());
      cv::warpAffine(mask, warped_mask, warp, background.size(), cv::INTER_NEAREST);
      cv::Mat f = background.clone();
      disc.copyTo(f, warped_mask);
      frames_.push_back(with_noise(f, 2.0, t));
    }
  }
  static constexpr int kPeriod = 48;
  [[nodiscard]] Point centre(int t) const {
    const double a = 2.0 * M_PI * (t % kPeriod) / kPeriod;
    return {size_.width * 0.37 + 40.0 * std::cos(a), size_.height * 0.41 + 40.0 * std::sin(a)};
  }
  [[nodiscard]] const cv::Mat& frame(int t) const { return frames_[static_cast<std::size_t>(t % kPeriod)]; }
  [[nodiscard]] Box box() const { return Box{0, 0, double(side_), double(side_)}.centred_at(centre(0)); }

 private:
  int side_;
  cv::Size size_;
  std::vector<cv::Mat> frames_;
};

// A 60 px target turning 7.5° per frame: at the last frame's angle its template is 4 px off at the rim, and the
// proposal misses it on some frames of every lap; turned by the predicted angle, it tracks every frame (the
// benchmark's 1280×960 frames: 1 frame of 192 missed without the prediction, 0 with; 6 without it before
// `hold_distinct` held five of them).
TEST(Dtm, TheProposalIsTurnedByThePredictedTurn) {
  const LapScene scene(60, 7.5, {1280, 960});
  const auto not_tracking = [&](bool predict) {
    DtmParams p;
    p.predict_turn = predict;
    auto tracker = create_dtm(p);
    tracker->init(scene.frame(0), scene.box());
    int n = 0;
    for (int t = 1; t <= 4 * LapScene::kPeriod; ++t) {
      const TrackResult r = tracker->update(scene.frame(t));
      n += r.status == Status::tracking && error(r, scene.centre(t)) < 3.0 ? 0 : 1;
    }
    return n;
  };
  const int with = not_tracking(true), without = not_tracking(false);
  EXPECT_EQ(with, 0);
  EXPECT_GE(without, 1);
}

// A constant-size target for 3000 frames (the benchmark's sequence: 60 px, 1280×960, 7.5° per frame). Each update
// turns the matched patch back by the verified angle, measured against the current template; without
// `anchor_update` the template's own orientation is a random walk of those angles' errors, the first template
// (the scale estimate's anchor) stops fitting, and session 14's tracker walked this target's scale to 0.25 by frame
// 1800 and lost it. With the defaults the scale stays within half a percent of 1 (measured: exactly 1) and the box
// within 3 px on all but a few frames (measured: every frame).
// With `anchor_update` off the scale walks away from 1 (measured: 1.4 %); with `predict_turn` off (the proposal
// turned by the last angle, 7.5° behind) the box is off on many frames (measured: 60; 137 before `hold_distinct`
// held the frames where the proposal is a few pixels off but still stands out).
struct LongRun {
  double worst_scale = 0.0;  // max |log scale|
  int missed = 0;            // frames without a box, or with the box 3 px or more off
};
LongRun run_long(const DtmParams& p) {
  static const LapScene scene(60, 7.5, {1280, 960});
  auto tracker = create_dtm(p);
  tracker->init(scene.frame(0), scene.box());
  LongRun run;
  for (int t = 1; t <= 3000; ++t) {
    const TrackResult r = tracker->update(scene.frame(t));
    run.worst_scale = std::max(run.worst_scale, std::abs(std::log(tracker->scale())));
    run.missed += error(r, scene.centre(t)) < 3.0 ? 0 : 1;
  }
  return run;
}

TEST(Dtm, AConstantSizeTargetIsHeldOverALongRun) {
  const LongRun on = run_long({});
  EXPECT_LT(on.worst_scale, std::log(1.005));
  EXPECT_LE(on.missed, 15);
  DtmParams unanchored;
  unanchored.anchor_update = false;
  EXPECT_GT(run_long(unanchored).worst_scale, std::log(1.01));
  DtmParams unpredicted;
  unpredicted.predict_turn = false;
  EXPECT_GT(run_long(unpredicted).missed, 30);
}

// After a loss the whole frame is searched through the pyramid: the reduced template over the reduced frame, its
// best minima refined at full resolution. It finds the target where the full-resolution search does, visiting about a
// quarter of the positions.
TEST(Dtm, PyramidReacquiresWhereTheFullSearchDoesAtAQuarterOfThePositions) {
  cv::Mat scene = clutter({320, 240}, 31);
  cv::GaussianBlur(scene, scene, {0, 0}, 1.5);
  const Box box{100, 80, kSize, kSize};
  const cv::Mat blank(scene.size(), CV_8U, cv::Scalar(128));
  cv::Mat moved;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 60, 0, 1, 45);
  cv::warpAffine(scene, moved, shift, scene.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  const auto reacquire = [&](bool pyramid, int& positions) {
    DtmParams p;
    p.pyramid = pyramid;
    p.reacquire_search = SearchStrategy::exhaustive;  // without the pyramid: every position
    auto tracker = create_dtm(p);
    tracker->init(scene, box);
    for (int t = 0; t < 6; ++t) tracker->update(with_noise(scene, 1.0, t));
    EXPECT_EQ(tracker->update(with_noise(blank, 1.0, 10)).status, Status::lost);
    const TrackResult back = tracker->update(with_noise(moved, 1.0, 11));
    positions = tracker->last_search_positions();
    return back;
  };
  int with_pyramid = 0, without = 0;
  const TrackResult a = reacquire(true, with_pyramid);
  const TrackResult b = reacquire(false, without);
  EXPECT_EQ(a.status, Status::reacquired);
  EXPECT_EQ(b.status, Status::reacquired);
  EXPECT_LT(error(a, {box.centre().x + 60, box.centre().y + 45}), 1.0);
  EXPECT_LT(error(b, {box.centre().x + 60, box.centre().y + 45}), 1.0);
  EXPECT_GT(without, 50000);  // (320 − 35 + 1) × (240 − 35 + 1) positions
  EXPECT_LT(with_pyramid, 0.35 * without);
}

TEST(Dtm, ATargetThatLeftTheWindowIsFoundInTheSameFrame) {
  // The target square jumps 100 px (out of R_c) at frame 8. With the whole-frame check the window's match is not
  // the target's, the whole frame is searched at once and the target is found in that frame (status reacquired);
  // without it that frame is lost, and the next one re-acquires it.
  const cv::Mat scene = clutter({320, 240}, 61);
  const cv::Rect target(60, 100, kSize, kSize);
  const auto frame_at = [&](int t) {
    cv::Mat f(240, 320, CV_8U, cv::Scalar(110));  // nothing like the target in the window
    const cv::Rect at = t < 8 ? target : cv::Rect(160, 100, kSize, kSize);
    scene(target).copyTo(f(at));
    return with_noise(f, 2.0, t);
  };
  const auto run = [&](bool check) {
    DtmParams p;
    p.global_check = check;
    auto tracker = create_dtm(p);
    tracker->init(frame_at(0), Box{60, 100, kSize, kSize});
    std::vector<TrackResult> out;
    for (int t = 1; t <= 9; ++t) {
      out.push_back(tracker->update(frame_at(t)));
    }
    return out;
  };
  const Point moved = Box{160, 100, kSize, kSize}.centre();
  const auto checked = run(true);  // out[i] is frame i + 1: the jump is out[7]
  for (int i = 0; i < 7; ++i) EXPECT_EQ(checked[i].status, Status::tracking) << "frame " << i + 1;
  EXPECT_EQ(checked[7].status, Status::reacquired);
  EXPECT_LT(error(checked[7], moved), 1.0);
  const auto unchecked = run(false);
  EXPECT_EQ(unchecked[7].status, Status::lost);
  EXPECT_EQ(unchecked[8].status, Status::reacquired);
  EXPECT_LT(error(unchecked[8], moved), 1.0);
}

TEST(Dtm, RobustUpdateKeepsAnOccluderOutOfTheTemplate) {
  // A flat plate slides over the still target from the left, a column a frame, for 18 frames. While the match
  // passes the update's threshold the template is updated: the robust update keeps the covered columns as the
  // target showed them; a plain blend copies the plate in (Eq. (16), W3 = 0.85). Measured: 0.68 against 4.49 grey
  // levels per pixel (10+ while the verification was weighted by learned pixel reliabilities, which kept more of
  // the covered frames updating).
  const cv::Mat scene = clutter({240, 200}, 71);
  const Box box{100, 80, kSize, kSize};
  const auto run = [&](bool robust) {
    DtmParams p;
    p.robust_update = robust;
    p.scale = false;
    auto tracker = create_dtm(p);
    tracker->init(scene, box);
    const cv::Mat first = tracker->template_patch();
    for (int t = 0; t < 26; ++t) {
      cv::Mat frame = scene.clone();
      if (t >= 8) frame(cv::Rect(100, 80, t - 7, kSize)).setTo(cv::Scalar(128));
      tracker->update(with_noise(frame, 1.0, t));
    }
    // The template's first four columns (the patch has a one-pixel margin), covered for 15 frames and more.
    const cv::Rect part(1, 1, 4, kSize);
    return cv::norm(tracker->template_patch()(part), first(part), cv::NORM_L1) / part.area();
  };
  const double robust = run(true), plain = run(false);
  EXPECT_LT(robust, 0.25 * plain) << "robust " << robust << " plain " << plain;
  EXPECT_GT(plain, 3.0) << "robust " << robust << " plain " << plain;  // grey levels per pixel: the plate is in
}

TEST(Dtm, VerificationRejectsAMirrorTwinTheRingsCannotTellApart) {
  // A mirror image has the same ring means, the same harmonic magnitudes and the same gradient moduli as the
  // original: to the ring criterion it is a perfect look-alike. No rotation maps one onto the other, so the
  // pixel-wise verification of the turned match tells them apart. While the target is hidden the mirror twin 150 px
  // away must not be taken for it; without the verification it is.
  const cv::Mat scene = clutter({360, 200}, 43);
  const cv::Rect target(40, 80, kSize, kSize);
  const cv::Rect twin_at(190, 80, kSize, kSize);
  cv::Mat mirrored;
  cv::flip(scene(target), mirrored, 1);
  cv::Mat with_twin = scene.clone();
  mirrored.copyTo(with_twin(twin_at));
  cv::Mat hidden = with_twin.clone();
  hidden(target).setTo(cv::Scalar(120));
  const Box box{40, 80, kSize, kSize};
  const Point twin_centre = Box{190, 80, kSize, kSize}.centre();

  const auto run = [&](bool verify) {
    DtmParams p;
    p.verify = verify;
    auto tracker = create_dtm(p);
    tracker->init(with_twin, box);
    for (int t = 0; t < 10; ++t) tracker->update(with_noise(with_twin, 1.0, t));
    std::vector<TrackResult> out;
    for (int t = 0; t < 8; ++t) out.push_back(tracker->update(with_noise(hidden, 1.0, 100 + t)));
    out.push_back(tracker->update(with_noise(with_twin, 1.0, 200)));
    return out;
  };
  const auto verified = run(true);
  for (std::size_t i = 0; i + 1 < verified.size(); ++i) {
    EXPECT_EQ(verified[i].status, Status::lost) << "hidden frame " << i << ": the mirror twin was taken for the target";
  }
  EXPECT_EQ(verified.back().status, Status::reacquired);
  EXPECT_LT(error(verified.back(), box.centre()), 1.0);

  const auto unverified = run(false);
  bool twin_taken = false;
  for (std::size_t i = 0; i + 1 < unverified.size(); ++i) {
    if (unverified[i].box && error(unverified[i], twin_centre) < 2.0) twin_taken = true;
  }
  EXPECT_TRUE(twin_taken) << "without the verification the ring criterion should accept the mirror twin";
}

TEST(Dtm, AnImpossibleOcclusionThresholdLosesEveryFrame) {
  const DiscSequence seq;
  DtmParams p;
  p.verify = false;              // T_d is the paper's rule
  p.occlusion_threshold = 1e-9;  // nothing but a perfect match is accepted
  auto tracker = create_dtm(p);
  tracker->init(seq.frame(0).image, seq.initial_box());
  for (int t = 1; t <= 5; ++t) {
    const TrackResult r = tracker->update(seq.frame(t).image);
    EXPECT_EQ(r.status, Status::lost) << "frame " << t;
    EXPECT_FALSE(r.box);
  }
}

TEST(Dtm, TemplateUpdateBlendsTheAlignedMatch) {
  // With W3 = 0.5 and an update every frame the template is mostly the last few matches: aligned, they are turned
  // back to the first frame's orientation, so the template stays close to the first one pixel by pixel; without
  // alignment it becomes a blur of turned copies.
  const DiscSequence seq;
  DtmParams p;
  p.blend_weight = 0.5;
  p.robust_update = false;  // the turned copies' pixels would be outliers: this test is about the alignment alone
  p.similarity_threshold = 1e9;  // update every tracking frame (M_h > 1e-9) …
  p.occlusion_threshold = 1.0;   // … up to a quarter of T_d
  auto tracker = create_dtm(p);
  tracker->init(seq.frame(0).image, seq.initial_box());
  const cv::Mat first = tracker->template_patch();
  int updates = 0;
  for (int t = 1; t <= 12; ++t) {
    const TrackResult r = tracker->update(seq.frame(t).image);
    updates += r.template_updated ? 1 : 0;
    EXPECT_LT(error(r, seq.centre(t)), 2.0);
  }
  EXPECT_GE(updates, 10);
  const cv::Mat now = tracker->template_patch();
  ASSERT_EQ(now.size(), first.size());
  // Aligned: close to the first template (36° of rotation undone), far closer than unaligned.
  DtmParams unaligned = p;
  unaligned.align_update = false;
  auto plain = create_dtm(unaligned);
  plain->init(seq.frame(0).image, seq.initial_box());
  for (int t = 1; t <= 12; ++t) plain->update(seq.frame(t).image);
  const cv::Rect core(8, 8, first.cols - 16, first.rows - 16);  // inside the disc
  const double aligned_diff = cv::norm(now(core), first(core), cv::NORM_L1) / core.area();
  const double plain_diff = cv::norm(plain->template_patch()(core), first(core), cv::NORM_L1) / core.area();
  EXPECT_LT(aligned_diff, 0.5 * plain_diff);
  EXPECT_LT(aligned_diff, 12.0);  // grey levels per pixel
}

TEST(Dtm, PixelWiseCriterionTracksATranslatingTarget) {
  // The paper's Eq. (6) form, not rotation-invariant: fine while the target does not turn.
  cv::Mat background = clutter({260, 200}, 13);
  const cv::Mat target = clutter({60, 60}, 14);
  DtmParams p;
  p.criterion = RingCriterion::ring_pixel_nsad;
  auto tracker = create_tracker("dtm", {{"criterion", "ring_pixel_nsad"}});
  const auto frame_at = [&](int t) {
    cv::Mat f = background.clone();
    target(cv::Rect(10, 10, 40, 40)).copyTo(f(cv::Rect(40 + 2 * t, 60 + t, 40, 40)));
    return f;
  };
  tracker->init(frame_at(0), {42, 62, 35, 35});
  for (int t = 1; t <= 15; ++t) {
    const TrackResult r = tracker->update(frame_at(t));
    ASSERT_TRUE(r.box);
    EXPECT_NEAR(r.box->x, 42 + 2 * t, 0.75) << "frame " << t;
    EXPECT_NEAR(r.box->y, 62 + t, 0.75) << "frame " << t;
  }
}

TEST(Dtm, GreyAndColourFramesGiveTheSameTrack) {
  const DiscSequence seq;
  auto grey = create_dtm();
  auto colour = create_dtm();
  cv::Mat bgr;
  cv::cvtColor(seq.frame(0).image, bgr, cv::COLOR_GRAY2BGR);
  grey->init(seq.frame(0).image, seq.initial_box());
  colour->init(bgr, seq.initial_box());
  for (int t = 1; t <= 5; ++t) {
    const cv::Mat g = seq.frame(t).image;
    cv::cvtColor(g, bgr, cv::COLOR_GRAY2BGR);
    const TrackResult a = grey->update(g), b = colour->update(bgr);
    ASSERT_TRUE(a.box && b.box);
    EXPECT_NEAR(a.box->x, b.box->x, 1e-9);
    EXPECT_NEAR(a.cost, b.cost, 1e-9);
  }
}

TEST(Dtm, RefiningEachMinimumByTheVerificationPlacesTheMatchCloser) {
  // A still target under heavy sensor noise (sigma 30): the rotation-invariant ring cost is nearly flat over a
  // pixel or two of the target, the verification (pixel-wise, turned back) is not. Moving each verified minimum to
  // where u is lowest places the match closer; measured over three clutter targets, 20 frames each.
  const auto mean_error = [](bool refine) {
    double sum = 0.0;
    int count = 0;
    for (const int seed : {81, 82, 83}) {
      const cv::Mat scene = clutter({240, 200}, seed);
      const Box box{100, 80, kSize, kSize};
      DtmParams p;
      p.refine = refine;
      p.turned_proposal = false;  // its ZNCC peak, sub-pixel, places the match as well: the rings' minima under test
      p.scale = false;
      auto tracker = create_dtm(p);
      tracker->init(scene, box);
      for (int t = 0; t < 20; ++t, ++count) sum += error(tracker->update(with_noise(scene, 30.0, t)), box.centre());
    }
    return sum / count;
  };
  const double refined = mean_error(true), plain = mean_error(false);
  EXPECT_LT(refined, 0.75 * plain) << "refined " << refined << " px, plain " << plain << " px";
}

// `max_template`: a target larger than the cap is tracked in the frame resampled so its square has the cap's side.
// The box stays on the target at the frame's scale, and a window search visits about (cap / side)² of the
// positions a full-resolution one does.
TEST(Dtm, MaxTemplateTracksALargeTargetAtTheCappedResolution) {
  constexpr int kLarge = 96;
  const cv::Mat background = clutter({480, 360}, 41);
  cv::Mat texture = clutter({kLarge, kLarge}, 42);
  texture.convertTo(texture, CV_8U, 1.4, -50.0);
  const auto centre = [](int t) { return Point{150.0 + 4.0 * t, 170.0 + 2.0 * t}; };
  const auto frame = [&](int t) {
    cv::Mat f = background.clone();
    const Point c = centre(t);
    texture.copyTo(f(cv::Rect(static_cast<int>(c.x) - kLarge / 2, static_cast<int>(c.y) - kLarge / 2, kLarge, kLarge)));
    return with_noise(f, 2.0, t);
  };
  struct Run {
    int template_side = 0;
    int positions = 0;
    double worst = 0.0;
  };
  const auto run = [&](int cap) {
    DtmParams p;
    p.max_template = cap;
    auto tracker = create_dtm(p);
    tracker->init(frame(0), Box{0, 0, kLarge, kLarge}.centred_at(centre(0)));
    Run out;
    out.template_side = tracker->template_patch().rows - 2;
    for (int t = 1; t <= 20; ++t) {
      const TrackResult r = tracker->update(frame(t));
      EXPECT_EQ(r.status, Status::tracking) << "cap " << cap << ", frame " << t;
      EXPECT_TRUE(r.box && std::abs(r.box->width - kLarge) < 0.1 * kLarge) << "cap " << cap << ", frame " << t;
      out.worst = std::max(out.worst, error(r, centre(t)));
      out.positions = std::max(out.positions, tracker->last_search_positions());
    }
    return out;
  };
  const Run capped = run(48);
  const Run full = run(0);
  EXPECT_EQ(capped.template_side, 48);
  EXPECT_EQ(full.template_side, kLarge);
  EXPECT_LT(capped.worst, 2.0);
  EXPECT_LT(full.worst, 2.0);
  EXPECT_LT(capped.positions, 0.35 * full.positions);
  // A large box mostly outside the frame is capped by its visible part (10 px wide here), not by its own size.
  auto tracker = create_dtm();
  EXPECT_NO_THROW(tracker->init(frame(0), Box{-190.0, 20.0, 200.0, 200.0}));
  EXPECT_EQ(tracker->template_patch().rows - 2, 10);
}

TEST(Dtm, TheRingsSearchTheWholeWindowOnlyWhenTheProposalIsInDoubt) {
  // A textured disc turning 3° per frame over clutter: with the turned template's proposal typical on nearly every
  // frame, the update searches the proposal's coarse and fine maps and the rings within 2 px of it, not the rings
  // over all of R_c (35 × 35 positions and more); without the proposal the rings search all of it every frame.
  const DiscSequence seq;
  const auto positions = [&](bool proposal, int& whole_window) {
    DtmParams p;
    p.turned_proposal = proposal;
    auto tracker = create_dtm(p);
    tracker->init(seq.frame(0).image, seq.initial_box());
    long total = 0;
    whole_window = 0;
    for (int t = 1; t <= 40; ++t) {
      const TrackResult r = tracker->update(seq.frame(t).image);
      EXPECT_EQ(r.status, Status::tracking) << "frame " << t;
      EXPECT_LT(error(r, seq.frame(t).centre), 3.0) << "frame " << t;
      total += tracker->last_search_positions();
      whole_window += tracker->last_search_positions() >= kSize * kSize ? 1 : 0;
    }
    return total;
  };
  int with_whole = 0, without_whole = 0;
  const long with = positions(true, with_whole), without = positions(false, without_whole);
  EXPECT_EQ(without_whole, 40);
  EXPECT_LE(with_whole, 4);
  EXPECT_LT(with, without / 2);
}

TEST(Dtm, TheTurnedTemplateProposesTheTargetWhereTheRingsMissIt) {
  // A 21 px textured target in a 31 px box over clutter: a third of the square is background that changes as the
  // target moves, so the outer rings' statistics no longer match and the rings' lowest minima miss the target.
  // The template turned by the last verified angle keeps the pixels' layout; its ZNCC over the window proposes the
  // target, and the verification takes it. Over five scenes (seeds 1–5, each 40 frames; one is lost either way,
  // and which of the others holds longest changes with any detail of the tracker), it holds the target on more
  // than 1.5 times as many frames as the rings alone.
  constexpr int kSide = 31;
  constexpr int kInner = 21;
  constexpr int kFrames = 40;
  int with = 0, without = 0;
  for (const int seed : {1, 2, 3, 4, 5}) {
    const cv::Mat background = clutter({400, 300}, 60 + seed);
    const cv::Mat target = clutter({kInner, kInner}, 70 + seed);
    const auto centre = [](int t) {
      return Point{120.0 + 4.0 * t + 2.0 * std::sin(0.7 * t), 150.0 + 3.0 * std::cos(0.5 * t)};
    };
    const auto frame = [&](int t) {
      cv::Mat f = background.clone();
      const Point c = centre(t);
      target.copyTo(
          f(cv::Rect(static_cast<int>(c.x) - kInner / 2, static_cast<int>(c.y) - kInner / 2, kInner, kInner)));
      return with_noise(f, 3.0, t);
    };
    const auto held = [&](bool proposal) {
      DtmParams p;
      p.turned_proposal = proposal;
      return frames_held(p, frame, centre, kSide, kFrames);
    };
    with += held(true);
    without += held(false);
  }
  EXPECT_GT(with, 1.5 * without) << with << " frames held with the proposal, " << without << " without";
}

TEST(Dtm, TheWindowAroundTheLastPositionHoldsATargetWhoseMotionReverses) {
  // A textured target over clutter going up and down at 14 px per frame, turning back every 3 frames (a jumping
  // face). At each turn the predictor extrapolates the past motion: the prediction is about 2 steps past the
  // target, beyond R_c's reach (17 px), while the last position is one step from it. Seeds 1–3 (all of the 3
  // tried: 40 of 40 frames held with it, 25–27 without; 7 speeds and periods tried to find a case the window
  // around the prediction alone loses).
  constexpr int kFrames = 40;
  for (const int seed : {1, 2, 3}) {
    const cv::Mat background = clutter({320, 300}, 80 + seed);
    const cv::Mat target = clutter({kSize, kSize}, 90 + seed);
    const auto centre = [](int t) {
      const int phase = t % 6;  // 0..2 down, 3..5 up
      const double y = phase < 3 ? 14.0 * phase : 14.0 * (6 - phase);
      return Point{160.0 + 0.5 * t, 110.0 + y};
    };
    const auto frame = [&](int t) {
      cv::Mat f = background.clone();
      const Point c = centre(t);
      target.copyTo(f(cv::Rect(static_cast<int>(std::lround(c.x - kSize / 2.0)),
                               static_cast<int>(std::lround(c.y - kSize / 2.0)), kSize, kSize)));
      return with_noise(f, 3.0, t);
    };
    const auto held = [&](bool covers_last) {
      DtmParams p;
      p.window_covers_last = covers_last;
      p.global_check = false;  // the whole frame would find the target too: the window alone is under test
      return frames_held(p, frame, centre, kSize, kFrames);
    };
    EXPECT_GE(held(true), 38) << "seed " << seed;
    EXPECT_LE(held(false), 30) << "seed " << seed;
  }
}

// A target over a background that changes behind it: a textured square in the middle of its box, over black space,
// while a lit limb (the Earth's, in the `satellite` scene: grey 80) sweeps across the frame and under the target.
// Half of the box is background, so the evidence against the space-backed template rises far past the calm period's
// level though nothing covers the target; it still stands out from everything else in its window.
TEST(Dtm, ABackgroundChangingBehindTheTargetDoesNotEndTheTrack) {
  const cv::Mat texture = clutter({25, 25}, 91);
  const auto centre = [](int t) { return Point{80.0 + 1.5 * t, 100.0 + 0.5 * t}; };
  const auto frame = [&](int t) {
    cv::Mat image(200, 260, CV_8U, cv::Scalar(8));
    const int limb = 40 + 6 * t;  // left of it, the lit Earth
    if (limb > 0) image(cv::Rect(0, 0, std::min(limb, image.cols), image.rows)).setTo(cv::Scalar(80));
    const Point c = centre(t);
    texture.copyTo(image(cv::Rect(static_cast<int>(std::lround(c.x - 12.5)), static_cast<int>(std::lround(c.y - 12.5)),
                                  25, 25)));
    return with_noise(image, 3.0, t);
  };
  DtmParams hold, no_hold;
  no_hold.hold_distinct = false;
  // The decision layer's own status (the target model would keep following the box without hold_distinct and say
  // `lost` or `reacquired` by its own evidence: tests/dataset/test_dtm_target_model.cpp).
  hold.target_model = no_hold.target_model = false;
  // Measured: the evidence rises from 0.005 to 0.25 against a target threshold of 0.15, while the best rival in the
  // window stays at 0.55-0.63. Held on all 40 frames; without `hold_distinct`, lost from frame 9 on (8 of 40 held).
  EXPECT_EQ(frames_held(hold, frame, centre, kSize, 40), 40);
  EXPECT_LE(frames_held(no_hold, frame, centre, kSize, 40), 20);
}

}  // namespace
}  // namespace tmtrack
