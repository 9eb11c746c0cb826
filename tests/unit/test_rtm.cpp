#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "rtm_scenes.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/track/rtm.hpp"

namespace tmtrack {
namespace {

TEST(RtmParams, DefaultsValidate) { EXPECT_NO_THROW(RtmParams{}.validate()); }

TEST(RtmParams, InvalidFieldIsNamed) {
  RtmParams p;
  p.omega = 0.0;
  try {
    p.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rtm.omega"), std::string::npos) << e.what();
  }
  RtmParams q;
  q.kalman.process_noise = -1.0;
  EXPECT_THROW(q.validate(), Error);
}

TEST(RtmParams, ScaleFieldsAreValidatedAndNamed) {
  const auto message = [](auto change) {
    RtmParams p;
    change(p);
    try {
      p.validate();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([](RtmParams& p) { p.scale_step = 0.0; }).find("rtm.scale_step"), std::string::npos);
  EXPECT_NE(message([](RtmParams& p) { p.scale_step = 0.6; }).find("rtm.scale_step"), std::string::npos);
  EXPECT_NE(message([](RtmParams& p) { p.scale_anchor_weight = 1.5; }).find("rtm.scale_anchor_weight"),
            std::string::npos);
  EXPECT_NE(message([](RtmParams& p) { p.scale_min_gain = -0.1; }).find("rtm.scale_min_gain"), std::string::npos);
  EXPECT_NE(message([](RtmParams& p) { p.correction_context = 0.5; }).find("rtm.correction_context"),
            std::string::npos);
  EXPECT_EQ(message([](RtmParams& p) { p.correction_context = 0.0; }), "no error");
  RtmParams p;
  apply_params(p, {{"scale_estimation", "false"}, {"scale_step", "0.05"}, {"scale_with_geometry", "true"}}, "rtm");
  EXPECT_FALSE(p.scale_estimation);
  EXPECT_DOUBLE_EQ(p.scale_step, 0.05);
  EXPECT_TRUE(p.scale_with_geometry);
}

TEST(RtmParams, NestedFieldsAreFlatAndSettable) {
  RtmParams p;
  apply_params(p,
               {{"kalman_process_noise", "0.25"},
                {"detector_min_area", "40"},
                {"resize", "true"},
                {"detector_camera_motion", "none"},
                {"focal_px", "800"}},
               "rtm");
  EXPECT_DOUBLE_EQ(p.kalman.process_noise, 0.25);
  EXPECT_EQ(p.detector.min_area, 40);
  EXPECT_EQ(p.detector.camera_motion, CameraMotion::none);
  EXPECT_TRUE(p.resize);
  EXPECT_DOUBLE_EQ(p.camera().focal_px, 800.0);
  const auto entries = param_entries(p);
  const auto has = [&](std::string_view name) {
    return std::any_of(entries.begin(), entries.end(), [&](const ParamEntry& e) { return e.name == name; });
  };
  EXPECT_TRUE(has("omega"));
  EXPECT_TRUE(has("mu"));
  EXPECT_TRUE(has("resize_every_rows"));
  EXPECT_TRUE(has("camera_height_m"));
  EXPECT_TRUE(has("kalman_measurement_noise"));
  EXPECT_TRUE(has("detector_persistence_frames"));
  EXPECT_THROW(apply_params(p, {{"kalman_nonsense", "1"}}, "rtm"), Error);
}

TEST(RtmFactory, CreatesByName) {
  const auto t = create_tracker("rtm", {{"colour", "false"}, {"window_scale", "3"}});
  EXPECT_EQ(t->name(), "rtm");
  EXPECT_THROW(create_tracker("rtm", {{"window_scale", "0.5"}}), Error);
}

/// A static textured background with a textured square that moves by `step` per frame; its texture switches to a
/// second, unrelated one from frame `switch_at` on.
struct FlatScene {
  int channels = 3;
  cv::Mat background;
  cv::Mat first, second;
  Point start{60.0, 50.0};
  Point step{3.0, 2.0};
  int side = 30;
  int switch_at = 1 << 30;
  bool visible_after_switch = true;

  explicit FlatScene(int ch, cv::Size frame_size = {320, 240}) : channels(ch) {
    background = test::texture(frame_size, ch, 1, 2.0, 40, 200);
    first = test::texture({side, side}, ch, 2, 1.5, 0, 255);
    second = test::texture({side, side}, ch, 3, 1.5, 0, 255);
  }
  Box box(int k) const {
    return {start.x + step.x * k, start.y + step.y * k, static_cast<double>(side), static_cast<double>(side)};
  }
  cv::Mat frame(int k) const {
    cv::Mat f = background.clone();
    if (k >= switch_at && !visible_after_switch) return f;
    (k >= switch_at ? second : first).copyTo(f(box(k).to_rect()));
    return f;
  }
};

TEST(Rtm, TracksTranslatingObjectInGreyAndColour) {
  for (const auto& [channels, claim] : {std::pair{1, true}, {3, true}, {1, false}, {3, false}}) {
    const FlatScene scene(channels);
    RtmParams p;
    p.claim_evidence = claim;  // on: the score is the claim's evidence, off: the match's peak
    auto tracker = create_rtm_tracker(p);
    tracker->init(scene.frame(0), scene.box(0));
    double worst_error = 0.0;
    int updates = 0;
    TrackResult last;
    for (int k = 1; k <= 30; ++k) {
      last = tracker->update(scene.frame(k));
      ASSERT_EQ(last.status, Status::tracking) << "frame " << k;
      ASSERT_TRUE(last.box.has_value());
      worst_error = std::max(worst_error, distance(last.centre(), scene.box(k).centre()));
      updates += last.template_updated ? 1 : 0;
      EXPECT_GT(last.score, 0.95) << "frame " << k;
      EXPECT_GE(last.update_ms, 0.0);
    }
    EXPECT_LT(worst_error, 1.5) << channels << " channels";
    EXPECT_EQ(updates, 0);
    EXPECT_NEAR(last.velocity.x, scene.step.x, 0.3);
    EXPECT_NEAR(last.velocity.y, scene.step.y, 0.3);
    EXPECT_TRUE(is_finite(last.predicted));
    EXPECT_LT(distance(last.measured, scene.box(30).centre()), 1.0);
    if (!claim) {
      EXPECT_NEAR(last.cost, channels == 3 ? std::pow(last.score, 3.0) : last.score, 1e-9);
    }
  }
}

TEST(Rtm, ACoastingBoxStaysInsideTheFrame) {
  // The object runs right at 8 px/frame and vanishes at frame 10, 10 px from the right border: the prediction
  // runs on out of the frame; the coasting box is clipped to it (its centre inside).
  FlatScene scene(3);
  scene.start = {200.0, 100.0};
  scene.step = {8.0, 0.0};
  scene.switch_at = 10;
  scene.visible_after_switch = false;
  RtmParams p;
  p.correction = false;
  auto tracker = create_rtm_tracker(p);
  tracker->init(scene.frame(0), scene.box(0));
  int coasting = 0;
  double furthest_prediction = 0.0;
  for (int k = 1; k <= 20; ++k) {
    const TrackResult r = tracker->update(scene.frame(k));
    furthest_prediction = std::max(furthest_prediction, r.predicted.x);
    if (r.status != Status::coasting) continue;
    ++coasting;
    ASSERT_TRUE(r.box.has_value());
    EXPECT_LE(r.centre().x, 320.0) << "frame " << k;
  }
  EXPECT_GE(coasting, 5);
  EXPECT_GT(furthest_prediction, 340.0);  // the prediction itself did leave the frame
}

TEST(Rtm, AMatchAlongAnEdgeIsNotClaimed) {
  // A static, noisy frame: dark above row 120, bright below, a faint texture on both. The box straddles the edge:
  // the template matches nearly as well anywhere along it (the aperture problem), so the match says nothing about
  // where the target is along the edge. Not claimed with claim_evidence; claimed (tracking) without it.
  cv::Mat base = test::texture({320, 240}, 3, 41, 2.0, 0, 12);
  base(cv::Rect(0, 120, 320, 120)) += cv::Scalar(180, 180, 180);
  cv::RNG rng(42);
  const auto frame = [&] {
    cv::Mat noise(base.size(), CV_16SC3), f;
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 3.0);
    base.convertTo(f, CV_16SC3);
    f += noise;
    f.convertTo(f, CV_8UC3);
    return f;
  };
  for (const bool claim : {true, false}) {
    RtmParams p;
    p.claim_evidence = claim;
    p.correction = false;
    auto tracker = create_rtm_tracker(p);
    tracker->init(frame(), {140, 105, 30, 30});
    int claimed = 0;
    for (int k = 1; k <= 20; ++k) {
      const TrackResult r = tracker->update(frame());
      claimed += r.status == Status::tracking || r.status == Status::reacquired;
    }
    if (claim) {
      EXPECT_EQ(claimed, 0);
    } else {
      EXPECT_EQ(claimed, 20);
    }
  }
}

TEST(Rtm, AnOccludedTargetIsNotClaimedWhereTheBackgroundStillMatches) {
  // The object sits on a background holding a look-alike (the object's texture blended half and half with the
  // background) 40 px to its right, inside the widest search window. From frame 10 the object is covered by plain
  // background: the wider search and the whole-frame search find the look-alike, which scores far above
  // coast_below but no better than it did as the background of the first frame (the template's distractor level),
  // so the track that follows it is not claimed.
  FlatScene scene(3);
  scene.start = {60.0, 100.0};
  scene.step = {0.0, 0.0};
  const cv::Rect alike(100, 100, 30, 30);
  cv::Mat faded;
  cv::addWeighted(scene.first, 0.5, scene.background(alike), 0.5, 0.0, faded);
  faded.copyTo(scene.background(alike));
  scene.switch_at = 10;
  scene.visible_after_switch = false;
  for (const bool claim : {true, false}) {
    RtmParams p;
    p.claim_evidence = claim;
    p.lost_without_evidence = claim;
    p.correction = false;
    auto tracker = create_rtm_tracker(p);
    tracker->init(scene.frame(0), scene.box(0));
    int claimed_after = 0;
    for (int k = 1; k <= 30; ++k) {
      const TrackResult r = tracker->update(scene.frame(k));
      if (k < 10) {
        EXPECT_EQ(r.status, Status::tracking) << "frame " << k;
      }
      if (k >= 10) claimed_after += r.status == Status::tracking || r.status == Status::reacquired;
    }
    RecordProperty(claim ? "claimed_after_with" : "claimed_after_without", claimed_after);
    if (claim) {
      EXPECT_EQ(claimed_after, 0);
    } else {
      EXPECT_GT(claimed_after, 5);
    }
  }
}

TEST(Rtm, TemplateCorrectionFiresWhenAppearanceChangesAndTrackingContinues) {
  FlatScene scene(3);
  scene.switch_at = 15;
  scene.step = {2.0, 1.0};
  auto tracker = create_rtm_tracker();
  tracker->init(scene.frame(0), scene.box(0));
  std::vector<int> updated_frames;
  double worst_error_after = 0.0;
  TrackResult last;
  for (int k = 1; k <= 40; ++k) {
    last = tracker->update(scene.frame(k));
    if (last.template_updated) updated_frames.push_back(k);
    if (k >= scene.switch_at) {
      ASSERT_TRUE(last.box.has_value()) << "frame " << k;
      EXPECT_NE(last.status, Status::lost) << "frame " << k;
      worst_error_after = std::max(worst_error_after, distance(last.centre(), scene.box(k).centre()));
    }
  }
  ASSERT_FALSE(updated_frames.empty());
  EXPECT_EQ(updated_frames.front(), scene.switch_at);  // fires exactly where the appearance changes…
  EXPECT_LE(updated_frames.size(), 2u);                // …and settles
  EXPECT_LT(worst_error_after, 3.0);
  EXPECT_GT(last.score, 0.9);  // the new template matches the new appearance
  EXPECT_EQ(last.status, Status::tracking);

  // Control: without correction the old template no longer matches.
  RtmParams off;
  off.correction = false;
  auto uncorrected = create_rtm_tracker(off);
  uncorrected->init(scene.frame(0), scene.box(0));
  double late_score = 0.0;
  for (int k = 1; k <= 40; ++k) {
    const TrackResult r = uncorrected->update(scene.frame(k));
    if (k == 40) late_score = r.score;
    EXPECT_FALSE(r.template_updated);
  }
  EXPECT_LT(late_score, 0.5);
}

TEST(Rtm, CorrectionOnALargeFrameDetectsInARegionAroundTheWindow) {
  // A 960×720 frame, a 30 px object: the detector's region (8 × 30 px around the prediction, `correction_context`
  // 2) is a small part of the frame. The correction fires where the appearance changes and the track continues,
  // as with the whole frames (`correction_context` 0), within a pixel.
  FlatScene scene(3, {960, 720});
  scene.start = {400.0, 300.0};
  scene.switch_at = 15;
  scene.step = {2.0, 1.0};
  std::vector<std::vector<int>> updated(2);
  std::vector<std::vector<Box>> boxes(2);
  for (int run = 0; run < 2; ++run) {
    RtmParams p;
    p.correction_context = run == 0 ? 2.0 : 0.0;
    auto tracker = create_rtm_tracker(p);
    tracker->init(scene.frame(0), scene.box(0));
    for (int k = 1; k <= 40; ++k) {
      const TrackResult r = tracker->update(scene.frame(k));
      ASSERT_TRUE(r.box.has_value()) << "frame " << k;
      if (r.template_updated) updated[run].push_back(k);
      boxes[run].push_back(*r.box);
      if (k >= scene.switch_at) {
        EXPECT_LT(distance(r.box->centre(), scene.box(k).centre()), 3.0) << "frame " << k;
      }
    }
  }
  ASSERT_FALSE(updated[0].empty());
  EXPECT_EQ(updated[0].front(), scene.switch_at);
  EXPECT_EQ(updated[0], updated[1]);
  for (std::size_t i = 0; i < boxes[0].size(); ++i) {
    EXPECT_LT(distance(boxes[0][i].centre(), boxes[1][i].centre()), 1.0) << "frame " << i + 1;
    EXPECT_NEAR(boxes[0][i].width, boxes[1][i].width, 1.0) << "frame " << i + 1;
  }
}

TEST(Rtm, AModestFirstScoreDoesNotFireACorrection) {
  // Heavy sensor noise (independent per frame) keeps every score near 0.55: above μ, and steady. Eq. (8)'s drop is
  // measured from the first real score, not from an assumed 1.0 (which would see a drop of 0.45 > Ω on frame 1).
  FlatScene scene(1);
  scene.step = {2.0, 1.0};
  const auto noisy = [&](int k) {
    cv::Mat f = scene.frame(k), noise(f.size(), CV_16S), out;
    cv::RNG rng(500 + k);
    rng.fill(noise, cv::RNG::NORMAL, 0, 40);
    cv::Mat f16;
    f.convertTo(f16, CV_16S);
    f16 += noise;
    f16.convertTo(out, CV_8U);
    return out;
  };
  auto tracker = create_rtm_tracker();
  tracker->init(noisy(0), scene.box(0));
  for (int k = 1; k <= 15; ++k) {
    const TrackResult r = tracker->update(noisy(k));
    if (k == 1) {
      EXPECT_GT(r.score, 0.4);
      EXPECT_LT(r.score, 0.7);
    }
    EXPECT_FALSE(r.template_updated) << "frame " << k << ", score " << r.score;
    ASSERT_TRUE(r.box.has_value()) << "frame " << k;
    EXPECT_LT(distance(r.centre(), scene.box(k).centre()), 3.0) << "frame " << k;
  }
}

TEST(Rtm, CoastsThenLosesWhenTheObjectVanishes) {
  for (int channels : {1, 3}) {
    FlatScene scene(channels);
    scene.switch_at = 10;
    scene.visible_after_switch = false;
    RtmParams p;
    p.correction = false;  // the detector would take the vanishing object's old place as a new template
    p.lost_after_frames = 5;
    auto tracker = create_rtm_tracker(p);
    tracker->init(scene.frame(0), scene.box(0));
    std::vector<Status> statuses;
    for (int k = 1; k <= 20; ++k) {
      const TrackResult r = tracker->update(scene.frame(k));
      statuses.push_back(r.status);
      if (r.status == Status::lost) {
        EXPECT_FALSE(r.box.has_value());
      }
      if (r.status == Status::coasting) {
        ASSERT_TRUE(r.box.has_value());
        EXPECT_NEAR(r.centre().x, r.predicted.x, 1e-9);  // the box is the prediction
      }
    }
    for (int k = 1; k < 10; ++k) EXPECT_EQ(statuses[k - 1], Status::tracking) << "frame " << k;
    for (int k = 10; k <= 14; ++k) EXPECT_EQ(statuses[k - 1], Status::coasting) << "frame " << k;
    for (int k = 15; k <= 20; ++k) EXPECT_EQ(statuses[k - 1], Status::lost) << "frame " << k;
  }
}

TEST(Rtm, WiderSecondSearchFollowsAJumpThePredictionMisses) {
  // The object moves 2 px/frame, then jumps by 40 px (1.3× its size) at frame 10: outside the 2× window.
  const FlatScene base(3);
  const auto frame = [&](int k) {
    cv::Mat f = base.background.clone();
    base.first.copyTo(f(cv::Rect(60 + 2 * k + (k >= 10 ? 40 : 0), 80, base.side, base.side)));
    return f;
  };
  const auto truth = [&](int k) { return Point{60.0 + 2 * k + (k >= 10 ? 40 : 0) + 15.0, 95.0}; };
  for (const bool wide : {true, false}) {
    RtmParams p;
    p.correction = false;
    p.recovery_window_scale = wide ? 4.0 : 0.0;
    p.reacquire_whole_frame = false;
    auto tracker = create_rtm_tracker(p);
    tracker->init(frame(0), {60, 80, 30, 30});
    double error_after_jump = 0.0, worst_measured_error = 0.0, final_error = 0.0;
    for (int k = 1; k <= 25; ++k) {
      const TrackResult r = tracker->update(frame(k));
      const double error = r.box ? distance(r.centre(), truth(k)) : 1e9;
      if (k >= 10) {
        worst_measured_error = std::max(worst_measured_error, distance(r.measured, truth(k)));
        error_after_jump = std::max(error_after_jump, error);
      }
      final_error = error;
    }
    if (wide) {
      EXPECT_LT(worst_measured_error, 1.0);  // every measurement after the jump is on the object
      EXPECT_LT(final_error, 1.0);           // and the filter has absorbed the jump
    } else {
      EXPECT_GT(error_after_jump, 20.0);  // the paper's fixed window cannot follow
    }
  }
}

TEST(Rtm, ReacquiresOverTheWholeFrameAfterLoss) {
  // Visible in frames 0–9, hidden in 10–24, back at a far place (static) from frame 25 on.
  const FlatScene base(3);
  const cv::Rect back(230, 170, base.side, base.side);
  const auto frame = [&](int k) {
    cv::Mat f = base.background.clone();
    if (k < 10) base.first.copyTo(f(cv::Rect(60 + 2 * k, 50 + k, base.side, base.side)));
    if (k >= 25) base.first.copyTo(f(back));
    return f;
  };
  RtmParams p;
  p.correction = false;
  p.lost_after_frames = 5;
  auto tracker = create_rtm_tracker(p);
  tracker->init(frame(0), {60, 50, 30, 30});
  std::vector<Status> statuses;
  TrackResult last;
  for (int k = 1; k <= 30; ++k) {
    last = tracker->update(frame(k));
    statuses.push_back(last.status);
  }
  EXPECT_EQ(statuses[15 - 1], Status::lost);
  EXPECT_EQ(statuses[24 - 1], Status::lost);
  EXPECT_EQ(statuses[25 - 1], Status::reacquired);
  EXPECT_EQ(statuses[26 - 1], Status::tracking);
  ASSERT_TRUE(last.box.has_value());
  EXPECT_LT(distance(last.centre(), test::to_box(back).centre()), 1.0);
  EXPECT_LT(std::hypot(last.velocity.x, last.velocity.y), 0.5);  // the filter restarted at rest
}

/// An object receding along the ground from 2 m to 4.5 m in front of a rover camera (0.8 m high, tilted 0.2 rad):
/// its image shrinks to less than half. Rendered with GroundCamera.
struct RecedingScene {
  GroundCamera camera{0.8, 0.2, 500.0, 320.0, 240.0};
  cv::Mat background = test::texture({640, 480}, 1, 21, 2.0, 40, 200);
  cv::Mat object = test::texture({64, 64}, 1, 22, 3.0, 0, 255);
  static constexpr int kFrames = 40;

  test::GroundObject at(int k) const { return {0.1 + 0.005 * k, 2.0 + 2.5 * k / kFrames, 0.3, 0.3}; }
  cv::Rect rect(int k) const { return test::ground_object_rect(camera, at(k)); }
  cv::Mat frame(int k) const {
    cv::Mat f = background.clone();
    test::paste(f, object, rect(k));
    return f;
  }
};

struct RunSummary {
  double mean_late_peak = 0.0;
  double mean_error = 0.0;
  double worst_late_size_error = 0.0;  // relative
};

RunSummary run_receding(bool resize) {
  const RecedingScene scene;
  RtmParams p;
  p.resize = resize;
  p.correction = false;         // isolate the effect of resizing
  p.scale_estimation = false;   // (the scale from the image: RtmScale tests)
  const GroundCamera& c = scene.camera;
  p.camera_height_m = c.height_m;
  p.camera_tilt_rad = c.tilt_rad;
  p.focal_px = c.focal_px;
  p.cx = c.cx;
  p.cy = c.cy;
  auto tracker = create_rtm_tracker(p);
  tracker->init(scene.frame(0), test::to_box(scene.rect(0)));
  RunSummary s;
  int late = 0;
  for (int k = 1; k <= RecedingScene::kFrames; ++k) {
    const TrackResult r = tracker->update(scene.frame(k));
    const Box truth = test::to_box(scene.rect(k));
    s.mean_error += r.box ? distance(r.centre(), truth.centre()) : truth.width;
    if (k > RecedingScene::kFrames - 10) {
      s.mean_late_peak += r.cost;
      ++late;
      if (r.box) s.worst_late_size_error = std::max(s.worst_late_size_error, std::abs(r.box->width / truth.width - 1));
    }
  }
  s.mean_error /= RecedingScene::kFrames;
  s.mean_late_peak /= late;
  return s;
}

TEST(Rtm, ResizingKeepsPeakAndAccuracyOnRecedingObject) {
  const RecedingScene scene;
  ASSERT_LT(scene.rect(RecedingScene::kFrames).width, 0.5 * scene.rect(0).width);
  const RunSummary with = run_receding(true);
  const RunSummary without = run_receding(false);
  RecordProperty("peak_with_resize", std::to_string(with.mean_late_peak));
  RecordProperty("peak_without_resize", std::to_string(without.mean_late_peak));
  RecordProperty("error_with_resize", std::to_string(with.mean_error));
  RecordProperty("error_without_resize", std::to_string(without.mean_error));
  EXPECT_GT(with.mean_late_peak, 0.9);
  EXPECT_GT(with.mean_late_peak, without.mean_late_peak + 0.2);
  EXPECT_LT(with.mean_error, 1.5);
  EXPECT_LT(with.mean_error, without.mean_error);
  EXPECT_LT(with.worst_late_size_error, 0.1);
}

/// A textured object on a static textured background whose side goes from `side0` to `side1` (linearly) over
/// `frames` frames while it drifts by `step` per frame; its texture switches to an unrelated one from `switch_at`.
struct ScalingScene {
  int channels = 3;
  cv::Mat background, first, second;
  double side0 = 30.0, side1 = 45.0;
  int frames = 60;
  Point start{100.0, 80.0};
  Point step{1.0, 0.5};
  int switch_at = 1 << 30;

  explicit ScalingScene(int ch) : channels(ch) {
    background = test::texture({320, 240}, ch, 31, 2.0, 40, 200);
    first = test::texture({96, 96}, ch, 32, 3.0, 0, 255);
    second = test::texture({96, 96}, ch, 33, 3.0, 0, 255);
  }
  double side(int k) const { return side0 + (side1 - side0) * std::min(k, frames) / frames; }
  Box box(int k) const {
    const double s = side(k);
    return Box{0.0, 0.0, s, s}.centred_at({start.x + step.x * k, start.y + step.y * k});
  }
  cv::Rect rect(int k) const { return box(k).to_rect(); }
  cv::Mat frame(int k) const {
    cv::Mat f = background.clone();
    test::paste(f, k >= switch_at ? second : first, rect(k));
    return f;
  }
};

struct ScaleRun {
  double final_size_error = 0.0;  // relative, width
  double worst_centre_error = 0.0;
  double final_centre_error = 0.0;
  int corrections = 0;
};

ScaleRun run_scaling(const ScalingScene& scene, RtmParams p, int frames) {
  auto tracker = create_rtm_tracker(p);
  tracker->init(scene.frame(0), test::to_box(scene.rect(0)));
  ScaleRun s;
  for (int k = 1; k <= frames; ++k) {
    const TrackResult r = tracker->update(scene.frame(k));
    const Box truth = test::to_box(scene.rect(k));
    const double error = r.box ? distance(r.centre(), truth.centre()) : 1e9;
    s.worst_centre_error = std::max(s.worst_centre_error, error);
    s.final_centre_error = error;
    s.final_size_error = r.box ? std::abs(r.box->width / truth.width - 1.0) : 1.0;
    s.corrections += r.template_updated ? 1 : 0;
  }
  return s;
}

TEST(RtmScale, BoxFollowsAGrowingObject) {
  for (int channels : {1, 3}) {
    const ScalingScene scene(channels);  // 30 → 45 px (1.5×) over 60 frames
    RtmParams on;
    on.correction = false;  // isolate the scale search
    RtmParams off = on;
    off.scale_estimation = false;
    const ScaleRun with = run_scaling(scene, on, 60);
    const ScaleRun without = run_scaling(scene, off, 60);
    RecordProperty("size_error_on_" + std::to_string(channels), std::to_string(with.final_size_error));
    RecordProperty("size_error_off_" + std::to_string(channels), std::to_string(without.final_size_error));
    EXPECT_LT(with.final_size_error, 0.06) << channels << " channels";
    EXPECT_GT(without.final_size_error, 0.3) << channels << " channels";
    EXPECT_LT(with.worst_centre_error, 2.5) << channels << " channels";
  }
}

TEST(RtmScale, BoxFollowsAShrinkingObjectAndStaysPutOnAFixedOne) {
  ScalingScene shrinking(3);
  shrinking.side0 = 48.0;
  shrinking.side1 = 32.0;
  RtmParams p;
  p.correction = false;
  const ScaleRun s = run_scaling(shrinking, p, 60);
  EXPECT_LT(s.final_size_error, 0.06);
  EXPECT_LT(s.worst_centre_error, 2.5);
  // No drift of the scale on an object of constant size (the anchor counters the shrink bias).
  ScalingScene fixed(3);
  fixed.side1 = fixed.side0;
  const ScaleRun f = run_scaling(fixed, p, 60);
  EXPECT_LT(f.final_size_error, 0.04);
  EXPECT_LT(f.worst_centre_error, 1.5);
}

TEST(RtmScale, CorrectionAfterAScaleChangeCapturesTheObjectNotTheBackground) {
  // The object shrinks from 48 to 30 px over 40 frames, then its texture changes (frame 40): correction fires
  // and must capture the object at its new size. Afterwards it keeps moving.
  ScalingScene scene(3);
  scene.side0 = 48.0;
  scene.side1 = 30.0;
  scene.frames = 40;
  scene.step = {1.5, 0.5};
  scene.switch_at = 40;
  RtmParams on;
  const ScaleRun with = run_scaling(scene, on, 60);
  RtmParams off;
  off.scale_estimation = false;
  const ScaleRun without = run_scaling(scene, off, 60);
  RecordProperty("final_error_on", std::to_string(with.final_centre_error));
  RecordProperty("final_error_off", std::to_string(without.final_centre_error));
  EXPECT_GE(with.corrections, 1);
  EXPECT_LT(with.final_centre_error, 2.5);
  EXPECT_LT(with.final_size_error, 0.1);
  EXPECT_GT(without.final_centre_error, 10.0);  // a template of the old size: mostly background
}

TEST(RtmScale, NoDriftOnANoisyObjectOfConstantSize) {
  // A fixed-size object under heavy pixel noise, 150 frames: the score of neighbouring scales differs by noise
  // alone. With a margin measured in the sequence and the first template's confirmation, the box keeps its size;
  // following every gain (no margin at all) lets it wander.
  ScalingScene scene(3);
  scene.side0 = scene.side1 = 40.0;
  scene.step = {0.3, 0.2};
  cv::RNG rng(5);
  const auto noisy = [&](int k) {
    cv::Mat noise(scene.background.size(), CV_16SC3), f;
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 30.0);
    scene.frame(k).convertTo(f, CV_16SC3);
    f += noise;
    f.convertTo(f, CV_8UC3);
    return f;
  };
  std::vector<cv::Mat> frames;
  for (int k = 0; k <= 150; ++k) frames.push_back(noisy(k));
  double worst_on = 0.0, worst_off = 0.0;
  int changes_on = 0, changes_off = 0;
  for (const bool margin : {true, false}) {
    RtmParams p;
    p.correction = false;
    if (!margin) {
      p.scale_min_gain = 0.0;
      p.scale_margin_spread = 0.0;
    }
    auto tracker = create_rtm_tracker(p);
    tracker->init(frames[0], test::to_box(scene.rect(0)));
    double worst = 0.0, width = 40.0;
    int changes = 0;
    for (int k = 1; k <= 150; ++k) {
      const TrackResult r = tracker->update(frames[k]);
      ASSERT_TRUE(r.box.has_value()) << "frame " << k;
      worst = std::max(worst, std::abs(r.box->width / 40.0 - 1.0));
      changes += r.box->width != width;
      width = r.box->width;
    }
    (margin ? worst_on : worst_off) = worst;
    (margin ? changes_on : changes_off) = changes;
  }
  RecordProperty("worst_size_error_on", std::to_string(worst_on));
  RecordProperty("worst_size_error_off", std::to_string(worst_off));
  RecordProperty("scale_changes_on", changes_on);
  RecordProperty("scale_changes_off", changes_off);
  EXPECT_LE(worst_on, 0.06);  // at most one step of 4 % (the template rounded to whole pixels)
  EXPECT_LE(changes_on, 2);
  EXPECT_GE(changes_off, 10);  // without a margin the scale follows the noise
}

TEST(RtmScale, ThePositionIsReestimatedAtTheAcceptedScale) {
  // An object growing 40 → 60 px about its top-left corner (its centre moves by half the growth): the box's centre
  // follows within 2 px, the match of the accepted scale's template placing it.
  ScalingScene scene(3);
  scene.side0 = 40.0;
  scene.side1 = 60.0;
  scene.frames = 40;
  scene.step = {0.0, 0.0};
  const auto rect = [&](int k) {
    const int s = static_cast<int>(std::lround(scene.side(k)));
    return cv::Rect(100, 80, s, s);
  };
  RtmParams p;
  p.correction = false;
  auto tracker = create_rtm_tracker(p);
  const auto frame = [&](int k) {
    cv::Mat f = scene.background.clone();
    test::paste(f, scene.first, rect(k));
    return f;
  };
  tracker->init(frame(0), test::to_box(rect(0)));
  double worst = 0.0;
  TrackResult r;
  for (int k = 1; k <= 50; ++k) {
    r = tracker->update(frame(k));
    ASSERT_TRUE(r.box.has_value()) << "frame " << k;
    worst = std::max(worst, distance(r.centre(), test::to_box(rect(k)).centre()));
  }
  EXPECT_LT(worst, 2.5);
  EXPECT_LT(std::abs(r.box->width / 60.0 - 1.0), 0.06);
}

TEST(RtmWorkingResolution, ALargeNoisyObjectIsTrackedAtTheWorkingResolutionWithItsFullSize) {
  // A 120 px object (smooth texture) translating under pixel noise on a 480×360 frame. max_template = 48 matches
  // at 0.4× resolution: the box is the same within a pixel, keeps the full-resolution size, and the score is
  // higher (area averaging over 2.5×2.5 pixels lowers the noise).
  const cv::Mat background = test::texture({480, 360}, 3, 51, 6.0, 40, 200);
  const cv::Mat object = test::texture({120, 120}, 3, 52, 6.0, 0, 255);
  cv::RNG rng(53);
  std::vector<cv::Mat> frames;
  const auto rect = [](int k) { return cv::Rect(100 + 3 * k, 80 + 2 * k, 120, 120); };
  for (int k = 0; k <= 20; ++k) {
    cv::Mat f = background.clone();
    object.copyTo(f(rect(k)));
    cv::Mat noise(f.size(), CV_16SC3), g;
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 40.0);
    f.convertTo(g, CV_16SC3);
    g += noise;
    g.convertTo(f, CV_8UC3);
    frames.push_back(f);
  }
  std::array<double, 2> score{}, worst{};
  for (const int max_template : {48, 0}) {
    RtmParams p;
    p.max_template = max_template;
    p.correction = false;
    p.claim_evidence = false;  // the score is the match's peak
    auto tracker = create_rtm_tracker(p);
    tracker->init(frames[0], test::to_box(rect(0)));
    const std::size_t i = max_template > 0 ? 0 : 1;
    for (int k = 1; k <= 20; ++k) {
      const TrackResult r = tracker->update(frames[k]);
      ASSERT_TRUE(r.box.has_value());
      ASSERT_EQ(r.status, Status::tracking);
      worst[i] = std::max(worst[i], distance(r.centre(), test::to_box(rect(k)).centre()));
      EXPECT_NEAR(r.box->width, 120.0, 120.0 * 0.05);
      score[i] += r.score / 20.0;
    }
  }
  RecordProperty("score_working", std::to_string(score[0]));
  RecordProperty("score_full", std::to_string(score[1]));
  EXPECT_LT(worst[0], 1.5);
  EXPECT_LT(worst[1], 1.5);
  EXPECT_GT(score[0], score[1] + 0.05);
}

TEST(RtmParams, PaperPresetIsThePapersConfiguration) {
  RtmParams paper;
  paper.preset = RtmPreset::paper;
  const RtmParams e = paper.effective();
  EXPECT_TRUE(e.resize);
  EXPECT_TRUE(e.colour);
  EXPECT_TRUE(e.correction);
  EXPECT_FALSE(e.scale_estimation);
  EXPECT_FALSE(e.scale_with_geometry);
  EXPECT_FALSE(e.correction_on_decay);
  EXPECT_FALSE(e.reacquire_whole_frame);
  EXPECT_FALSE(e.claim_evidence);
  EXPECT_FALSE(e.lost_without_evidence);
  EXPECT_EQ(e.max_template, 0);
  EXPECT_EQ(e.recovery_window_scale, 0.0);
  EXPECT_EQ(e.window_scale, 2.0);
  EXPECT_EQ(e.resize_every_rows, 10);
  EXPECT_TRUE(RtmParams{}.effective().scale_estimation);  // the default preset changes nothing
  // The preset overrides the fields it names, whatever they were set to.
  paper.scale_estimation = true;
  paper.max_template = 32;
  EXPECT_FALSE(paper.effective().scale_estimation);
  EXPECT_EQ(paper.effective().max_template, 0);
  // The tracker runs with the preset applied: the same boxes as the paper's fields set by hand, on the receding
  // object of the resizing test (the camera geometry the same in both).
  const RecedingScene scene;
  const GroundCamera& c = scene.camera;
  RtmParams by_hand = e;
  by_hand.preset = RtmPreset::tmtrack;
  for (RtmParams* q : {&paper, &by_hand}) {
    q->camera_height_m = c.height_m;
    q->camera_tilt_rad = c.tilt_rad;
    q->focal_px = c.focal_px;
    q->cx = c.cx;
    q->cy = c.cy;
  }
  auto a = create_rtm_tracker(paper);
  auto b = create_rtm_tracker(by_hand);
  a->init(scene.frame(0), test::to_box(scene.rect(0)));
  b->init(scene.frame(0), test::to_box(scene.rect(0)));
  for (int k = 1; k <= RecedingScene::kFrames; ++k) {
    const TrackResult ra = a->update(scene.frame(k));
    const TrackResult rb = b->update(scene.frame(k));
    ASSERT_EQ(ra.box.has_value(), rb.box.has_value());
    if (ra.box) {
      EXPECT_EQ(ra.box->x, rb.box->x) << "frame " << k;
      EXPECT_EQ(ra.box->width, rb.box->width) << "frame " << k;
    }
  }
}

TEST(RtmScale, ImageCorrectsAWrongGeometry) {
  // The receding object with resizing on, but a horizon 60 rows too high: geometry alone mis-predicts the size.
  const RecedingScene scene;
  RtmParams p;
  p.resize = true;
  p.correction = false;
  const GroundCamera& c = scene.camera;
  p.camera_height_m = c.height_m;
  p.camera_tilt_rad = c.tilt_rad;
  p.focal_px = c.focal_px;
  p.cx = c.cx;
  p.cy = c.cy - 60.0;
  double error_on = 0.0, error_off = 0.0;
  for (const bool scale : {true, false}) {
    p.scale_estimation = scale;
    p.scale_with_geometry = true;
    auto tracker = create_rtm_tracker(p);
    tracker->init(scene.frame(0), test::to_box(scene.rect(0)));
    TrackResult r;
    for (int k = 1; k <= RecedingScene::kFrames; ++k) r = tracker->update(scene.frame(k));
    const Box truth = test::to_box(scene.rect(RecedingScene::kFrames));
    (scale ? error_on : error_off) = r.box ? std::abs(r.box->width / truth.width - 1.0) : 1.0;
  }
  RecordProperty("size_error_on", std::to_string(error_on));
  RecordProperty("size_error_off", std::to_string(error_off));
  EXPECT_LT(error_on, 0.08);
  EXPECT_GT(error_off, 0.15);
}

}  // namespace
}  // namespace tmtrack
