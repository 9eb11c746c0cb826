#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "rtm_scenes.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/detect/detector.hpp"
#include "tmtrack/eval/metrics.hpp"

namespace tmtrack {
namespace {

/// A rover's view: a 320×240 crop of a large textured world that moves by `camera_step` per frame (the camera's
/// motion), with, optionally, a textured 24×24 object that moves by `object_step` per frame in the image.
struct MovingScene {
  cv::Mat world;
  cv::Mat object;
  Point camera_step{3.0, 1.0};
  Point object_step{2.0, 1.0};
  Point object_start{120.0, 90.0};
  bool with_object = true;
  static constexpr int kObjectSide = 24;

  explicit MovingScene(int channels = 1)
      : world(test::texture({900, 600}, channels, 101, 2.0, 30, 220)),
        object(test::texture({kObjectSide, kObjectSide}, channels, 202, 1.5, 0, 255)) {}

  cv::Mat frame(int k) const {
    // Crop with sub-pixel offset: warp the world by −camera position.
    const cv::Matx23d shift(1, 0, -(50.0 + camera_step.x * k), 0, 1, -(50.0 + camera_step.y * k));
    cv::Mat f;
    cv::warpAffine(world, f, shift, {320, 240}, cv::INTER_LINEAR, cv::BORDER_REFLECT);
    if (with_object) {
      const Box b = object_box(k);
      object.copyTo(f(b.to_rect()));
    }
    return f;
  }
  Box object_box(int k) const {
    return {std::round(object_start.x + object_step.x * k), std::round(object_start.y + object_step.y * k), kObjectSide,
            kObjectSide};
  }
};

TEST(Detector, DefaultsValidate) { EXPECT_NO_THROW(DetectorParams{}.validate()); }

TEST(Detector, InvalidFieldIsNamed) {
  DetectorParams p;
  p.motion_scale = 1.5;
  try {
    p.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("detector.motion_scale"), std::string::npos) << e.what();
  }
}

TEST(CameraMotionEstimate, RecoversIntegerAndSubpixelTranslation) {
  MovingScene scene;
  scene.with_object = false;
  for (const Point step : {Point{3.0, 1.0}, Point{-2.5, 1.5}}) {
    scene.camera_step = step;
    const cv::Mat a = scene.frame(0), b = scene.frame(1);
    for (CameraMotion model : {CameraMotion::phase_correlation, CameraMotion::ecc_translation}) {
      DetectorParams p;
      p.camera_motion = model;
      // Phase correlation alone is accurate at full resolution; ECC refines a downscaled estimate.
      p.motion_scale = model == CameraMotion::phase_correlation ? 1.0 : 0.5;
      const cv::Matx23d w = estimate_camera_motion(a, b, p);
      // The world moves opposite to the camera: a scene point at p appears at p − step.
      EXPECT_NEAR(w(0, 2), -step.x, 0.15) << "model " << static_cast<int>(model);
      EXPECT_NEAR(w(1, 2), -step.y, 0.15) << "model " << static_cast<int>(model);
    }
  }
  DetectorParams none;
  none.camera_motion = CameraMotion::none;
  EXPECT_EQ(estimate_camera_motion(scene.frame(0), scene.frame(1), none), cv::Matx23d(1, 0, 0, 0, 1, 0));
}

TEST(CameraMotionEstimate, EuclideanRecoversSmallRotation) {
  const cv::Mat world = test::texture({320, 240}, 1, 303, 2.0, 30, 220);
  const double angle_deg = 1.5;
  const cv::Mat rotation = cv::getRotationMatrix2D({160.0, 120.0}, angle_deg, 1.0);
  cv::Mat rotated;
  cv::warpAffine(world, rotated, rotation, world.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  DetectorParams p;
  p.camera_motion = CameraMotion::ecc_euclidean;
  p.motion_scale = 1.0;
  const cv::Matx23d w = estimate_camera_motion(world, rotated, p);
  // getRotationMatrix2D(angle) = [cos sin; −sin cos] (+ translation keeping the centre).
  const double estimated_deg = std::atan2(w(0, 1), w(0, 0)) * 180.0 / CV_PI;
  EXPECT_NEAR(estimated_deg, angle_deg, 0.1);
  // The centre stays put.
  EXPECT_NEAR(w(0, 0) * 160 + w(0, 1) * 120 + w(0, 2), 160.0, 0.5);
  EXPECT_NEAR(w(1, 0) * 160 + w(1, 1) * 120 + w(1, 2), 120.0, 0.5);
}

TEST(Detector, FindsMovingObjectOnTranslatingBackground) {
  for (int channels : {1, 3}) {
    const MovingScene scene(channels);
    MovingObjectDetector detector;  // persistence 3
    int frames_with_detection = 0;
    double worst_centre_error = 0.0, worst_size_error = 0.0;
    for (int k = 0; k < 10; ++k) {
      const auto detections = detector.process(scene.frame(k));
      if (k < 3) {
        EXPECT_TRUE(detections.empty()) << "frame " << k << ": before persistence_frames frames of motion";
        continue;
      }
      ASSERT_EQ(detections.size(), 1u) << "frame " << k;
      const Detection& d = detections[0];
      ++frames_with_detection;
      EXPECT_EQ(d.frame_index, k);
      EXPECT_EQ(d.id, 0);
      EXPECT_EQ(d.frames_seen, k);
      EXPECT_EQ(d.templ.channels(), channels);
      EXPECT_EQ(d.templ.size(), d.box.to_rect().size());
      const Box truth = scene.object_box(k);
      worst_centre_error = std::max(worst_centre_error, distance(d.box.centre(), truth.centre()));
      worst_size_error =
          std::max({worst_size_error, std::abs(d.box.width - truth.width), std::abs(d.box.height - truth.height)});
    }
    EXPECT_EQ(frames_with_detection, 7);
    EXPECT_LT(worst_centre_error, 3.0) << channels << " channels";
    EXPECT_LT(worst_size_error, 5.0) << channels << " channels";
    // The camera motion was compensated: the estimate is the world's shift.
    EXPECT_NEAR(detector.last_camera_motion()(0, 2), -scene.camera_step.x, 0.2);
    EXPECT_NEAR(detector.last_camera_motion()(1, 2), -scene.camera_step.y, 0.2);
  }
}

TEST(Detector, IgnoresPureCameraMotion) {
  MovingScene scene;
  scene.with_object = false;
  scene.camera_step = {2.5, -1.5};  // sub-pixel: the aligned frames differ by interpolation only
  MovingObjectDetector detector;
  int detections = 0;
  int moving_pixels = 0;
  for (int k = 0; k < 12; ++k) {
    detections += static_cast<int>(detector.process(scene.frame(k)).size());
    if (k > 0) moving_pixels += cv::countNonZero(detector.last_mask());
  }
  EXPECT_EQ(detections, 0);
  EXPECT_EQ(moving_pixels, 0);
}

TEST(Detector, WithoutCompensationCameraMotionLooksLikeMotionEverywhere) {
  // The control experiment: the same scene, camera motion not compensated, is full of "moving" pixels.
  MovingScene scene;
  scene.with_object = false;
  DetectorParams p;
  p.camera_motion = CameraMotion::none;
  const cv::Mat mask =
      motion_mask(scene.frame(0), scene.frame(1), cv::Matx23d(1, 0, 0, 0, 1, 0), cv::Rect(0, 0, 320, 240), p);
  EXPECT_GT(cv::countNonZero(mask), 320 * 240 / 10);  // more than 10 % of the frame
}

TEST(Detector, DetectInRegionFindsTheObjectOnlyInsideTheRegion) {
  const MovingScene scene;
  const cv::Mat previous = scene.frame(4), current = scene.frame(5);
  const Box truth = scene.object_box(5);
  const cv::Rect around = Box{0, 0, 2 * truth.width, 2 * truth.height}.centred_at(truth.centre()).to_rect();
  const auto found = detect_in_region(previous, current, around, DetectorParams{}, scene.object_step, 5);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_LT(distance(found[0].box.centre(), truth.centre()), 2.0);
  EXPECT_NEAR(found[0].box.width, truth.width, 3.0);
  EXPECT_NEAR(found[0].box.height, truth.height, 3.0);
  EXPECT_EQ(found[0].frame_index, 5);
  // Without the displacement the box is the union of the previous and current positions: larger by the step.
  const auto untrimmed = detect_in_region(previous, current, around, DetectorParams{}, {0.0, 0.0}, 5);
  ASSERT_EQ(untrimmed.size(), 1u);
  EXPECT_GT(untrimmed[0].box.width, found[0].box.width + 1.0);
  // A region away from the object finds nothing.
  EXPECT_TRUE(detect_in_region(previous, current, cv::Rect(200, 150, 80, 60), DetectorParams{}).empty());
}

TEST(Detector, DetectInRegionTrimsByTheDisplacementRelativeToTheCamera) {
  // The camera pans by 5 px/frame, the object moves 1 px/frame in the image: relative to the (compensated)
  // background it moved 6 px, which is what the differenced union box spans. Trimming by the image velocity alone
  // (1 px) would leave a box 5 px too wide, shifted towards the previous position.
  MovingScene scene;
  scene.camera_step = {5.0, 0.0};
  scene.object_step = {1.0, 0.0};
  const cv::Mat previous = scene.frame(4), current = scene.frame(5);
  const Box truth = scene.object_box(5);
  const cv::Rect around = Box{0, 0, 2 * truth.width, 2 * truth.height}.centred_at(truth.centre()).to_rect();
  const auto found = detect_in_region(previous, current, around, DetectorParams{}, scene.object_step, 5);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].box.width, truth.width, 2.0);
  EXPECT_LT(std::abs(found[0].box.centre().x - truth.centre().x), 1.5);
}

/// Detections of `detector` over frames [0, frames) of `frame(k)`, scored against `truth(k)` from frame `from` on.
template <typename FrameFn, typename TruthFn>
DetectionScores run_detector(MovingObjectDetector& detector, FrameFn frame, TruthFn truth, int frames, int from) {
  std::vector<std::vector<Box>> found;
  std::vector<std::optional<Box>> truths;
  for (int k = 0; k < frames; ++k) {
    std::vector<Box> boxes;
    for (const Detection& d : detector.process(frame(k))) boxes.push_back(d.box);
    found.push_back(std::move(boxes));
    truths.push_back(k >= from ? std::optional<Box>(truth(k)) : std::nullopt);
  }
  return score_detections(found, truths, 0.5);
}

TEST(Detector, DifferencingOverSeveralFramesFindsASlowObject) {
  // The camera pans by (2, 1) px/frame and the object moves with the background but for 1 px every 4 frames
  // (whole pixels): between two consecutive frames it has mostly not moved relative to the background, and its
  // persistence never builds up.
  MovingScene scene;
  scene.camera_step = {2.0, 1.0};
  scene.object_step = {-1.75, -1.0};
  const auto frame = [&](int k) { return scene.frame(k); };
  const auto truth = [&](int k) { return scene.object_box(k); };
  MovingObjectDetector two_frames;
  const DetectionScores paper = run_detector(two_frames, frame, truth, 40, 12);
  DetectorParams p;
  p.difference_frames = 8;
  MovingObjectDetector k_frames(p);
  const DetectionScores kept = run_detector(k_frames, frame, truth, 40, 12);
  RecordProperty("recall_two_frames", std::to_string(paper.recall()));
  RecordProperty("recall_eight_frames", std::to_string(kept.recall()));
  EXPECT_LT(paper.recall(), 0.2);
  EXPECT_GT(kept.recall(), 0.8);
  EXPECT_EQ(kept.false_detections, 0u);
}

TEST(Detector, RejectsBlobsThatDoNotMoveConsistently) {
  // A moving object, and a patch of the background that flickers in place every other frame (a blinking sign; on
  // real video, an edge the compensation leaves behind): both change the difference image, only one travels. The
  // patch is fixed in the world, so it moves with the background as the camera pans.
  MovingScene scene;
  const cv::Mat other = test::texture({30, 30}, 1, 303, 1.5, 0, 255);
  const auto frame = [&](int k) {
    cv::Mat f = scene.frame(k);
    const cv::Rect flicker(static_cast<int>(250 - scene.camera_step.x * k), static_cast<int>(170 - scene.camera_step.y * k),
                           30, 30);
    if (k % 2 == 1) other.copyTo(f(flicker));
    return f;
  };
  const auto truth = [&](int k) { return scene.object_box(k); };
  MovingObjectDetector plain;
  const DetectionScores all = run_detector(plain, frame, truth, 16, 4);
  DetectorParams p;
  p.min_motion_consistency = 0.5;
  p.min_net_motion_px = 3.0;
  MovingObjectDetector consistent(p);
  const DetectionScores kept = run_detector(consistent, frame, truth, 16, 4);
  EXPECT_GT(all.false_detections, 5u);  // the flickering patch is reported frame after frame
  EXPECT_EQ(kept.false_detections, 0u);
  EXPECT_GE(kept.frames_found, all.frames_found - 1);  // the object is still found (one frame later at most)
}

TEST(Detector, ExtensionParametersAreValidated) {
  DetectorParams p;
  p.difference_frames = 0;
  EXPECT_THROW(p.validate(), Error);
  p = {};
  p.min_motion_consistency = 1.5;
  EXPECT_THROW(p.validate(), Error);
  p = {};
  p.min_net_motion_px = -1.0;
  EXPECT_THROW(p.validate(), Error);
}

TEST(Detector, RejectsFramesOfDifferentSize) {
  MovingObjectDetector detector;
  detector.process(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)));
  EXPECT_THROW(detector.process(cv::Mat(90, 100, CV_8UC1, cv::Scalar(0))), Error);
  EXPECT_THROW(detector.process(cv::Mat()), Error);
}

}  // namespace
}  // namespace tmtrack
