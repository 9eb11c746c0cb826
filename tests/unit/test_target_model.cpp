// The target model (include/tmtrack/track/target_model.hpp): what it says of boxes on and off a synthetic target.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/track/target_model.hpp"

namespace tmtrack::test {
namespace {

/// A textured background (green-grey noise) with a red, textured target drawn in `box`.
cv::Mat scene(const Box& target, unsigned seed) {
  cv::RNG rng(seed);
  cv::Mat frame(240, 320, CV_8UC3);
  rng.fill(frame, cv::RNG::UNIFORM, cv::Scalar(40, 90, 40), cv::Scalar(110, 160, 110));
  cv::GaussianBlur(frame, frame, cv::Size(5, 5), 1.5);
  cv::Mat target_pixels(static_cast<int>(target.height), static_cast<int>(target.width), CV_8UC3);
  cv::RNG texture(7);  // the same texture wherever the target is drawn
  texture.fill(target_pixels, cv::RNG::UNIFORM, cv::Scalar(20, 20, 150), cv::Scalar(90, 90, 250));
  cv::GaussianBlur(target_pixels, target_pixels, cv::Size(5, 5), 1.5);
  target_pixels.copyTo(frame(target.to_rect()));
  return frame;
}

TEST(TargetModel, VouchesForTheTargetAndNotForTheBackground) {
  const Box target{100, 80, 40, 30};
  const cv::Mat frame = scene(target, 1);
  TargetModel model;
  model.init(frame, target);
  const TargetEvidence on = model.judge(frame, target);
  EXPECT_NEAR(on.appearance, 1.0, 1e-5);
  EXPECT_GT(on.colour, 0.5);
  EXPECT_GT(on.confidence, 0.95);
  const TargetEvidence off = model.judge(frame, Box{220, 150, 40, 30});
  EXPECT_LT(off.appearance, 0.3);
  EXPECT_LT(off.colour, 0.1);
  EXPECT_LT(off.confidence, 0.2);
  // Half on the target: in between.
  const TargetEvidence half = model.judge(frame, Box{120, 80, 40, 30});
  EXPECT_GT(half.confidence, off.confidence);
  EXPECT_LT(half.confidence, on.confidence);
}

TEST(TargetModel, EachTermCanBeSwitchedOffAndAGreyFrameHasNoColourTerm) {
  const Box target{100, 80, 40, 30};
  const cv::Mat frame = scene(target, 2);
  TargetModel appearance_only({true, false});
  appearance_only.init(frame, target);
  EXPECT_EQ(appearance_only.judge(frame, target).colour, 0.0);
  TargetModel colour_only({false, true});
  colour_only.init(frame, target);
  const TargetEvidence c = colour_only.judge(frame, target);
  EXPECT_EQ(c.appearance, 0.0);
  EXPECT_GT(c.confidence, 0.9);
  EXPECT_LT(colour_only.judge(frame, Box{220, 150, 40, 30}).confidence, 0.5);

  cv::Mat grey;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  TargetModel on_grey;
  on_grey.init(grey, target);
  const TargetEvidence g = on_grey.judge(grey, target);
  EXPECT_EQ(g.colour, 0.0);
  EXPECT_GT(g.confidence, 0.9);  // the appearance-only coefficients
  // The same confidence as a model that never had the colour term.
  EXPECT_DOUBLE_EQ(g.confidence, appearance_only.judge(frame, target).confidence);
}

TEST(TargetModel, DetectFindsTheTargetElsewhereAtAnotherSize) {
  const Box first{60, 50, 40, 30};
  TargetModel model;
  model.init(scene(first, 3), first);
  // The target moved across the frame and grew by a quarter (its texture resampled with it).
  cv::Mat frame = scene(Box{0, 0, 1, 1}, 4);
  const Box moved{200, 140, 50, 37.5};
  cv::Mat big;
  cv::resize(scene(first, 3)(first.to_rect()), big, moved.to_rect().size(), 0, 0, cv::INTER_LINEAR);
  big.copyTo(frame(moved.to_rect()));
  const std::vector<cv::Size2d> sizes = {{40, 30}, {50, 37.5}, {32, 24}};
  const std::vector<TargetDetection> found = model.detect(frame, sizes);
  ASSERT_FALSE(found.empty());
  EXPECT_GT(iou(found.front().box, moved), 0.7);
  EXPECT_GT(found.front().evidence.confidence, 0.9);
  for (std::size_t i = 1; i < found.size(); ++i) {
    EXPECT_GE(found[i - 1].evidence.confidence, found[i].evidence.confidence) << "most confident first";
  }
}

// A look-alike in grey: the target's luminance texture in the colours of its surroundings (green-grey). The
// appearance term (grey) cannot tell them apart; the colour term can. (A look-alike in colours the first frame showed
// nowhere is not told apart: an unseen colour's likelihood is ½, docs/dtm.md "A status a robot can trust".)
TEST(TargetModel, TheColourTermTellsTheTargetFromAGreyLookAlike) {
  const Box target{60, 50, 40, 30};
  const Box twin{200, 140, 40, 30};
  cv::Mat frame = scene(target, 6);
  cv::Mat grey_target;
  cv::cvtColor(frame(target.to_rect()), grey_target, cv::COLOR_BGR2GRAY);
  // The twin: each pixel the target's grey value g as (0.75 g, 1.25 g, 0.75 g), the background's hue.
  std::vector<cv::Mat> channels = {grey_target * 0.75, grey_target * 1.25, grey_target * 0.75};
  cv::Mat twin_pixels;
  cv::merge(channels, twin_pixels);
  // Its grey value differs by a constant factor from the target's: ZNCC ignores gain and offset.
  twin_pixels.copyTo(frame(twin.to_rect()));
  TargetModel appearance_only({true, false});
  appearance_only.init(frame, target);
  const TargetEvidence grey_twin = appearance_only.judge(frame, twin);
  EXPECT_GT(grey_twin.appearance, 0.99) << "the grey look-alike is the target in grey";
  TargetModel both;
  both.init(frame, target);
  const TargetEvidence on = both.judge(frame, target);
  const TargetEvidence off = both.judge(frame, twin);
  EXPECT_GT(on.colour, 0.5);
  EXPECT_LT(off.colour, 0.0) << "its colours are its surroundings'";
  // The appearance dominates the fitted model (an exact grey twin stays above one half), but the colour term
  // ranks the target first and lowers the twin's confidence below the appearance-only model's.
  EXPECT_GT(on.confidence, off.confidence);
  EXPECT_LT(off.confidence, grey_twin.confidence);
}

// A target turned in the image plane: judged at the angle the tracker measured (dtm's convention: positive turns
// the content counter-clockwise on screen, as cv::getRotationMatrix2D does), it is the target again.
TEST(TargetModel, JudgesATurnedTargetAtItsAngle) {
  const Box target{130, 90, 48, 48};
  const cv::Mat frame = scene(target, 8);
  TargetModel model;
  model.init(frame, target);
  cv::Mat turned;
  const cv::Point2f centre(static_cast<float>(target.centre().x - 0.5), static_cast<float>(target.centre().y - 0.5));
  cv::warpAffine(frame, turned, cv::getRotationMatrix2D(centre, 40.0, 1.0), frame.size(), cv::INTER_LINEAR,
                 cv::BORDER_REFLECT);
  const TargetEvidence unturned = model.judge(turned, target);
  const TargetEvidence at_angle = model.judge(turned, target, 40.0);
  const TargetEvidence wrong_way = model.judge(turned, target, -40.0);
  EXPECT_GT(at_angle.appearance, 0.9);
  EXPECT_LT(unturned.appearance, 0.7);
  EXPECT_LT(wrong_way.appearance, 0.7);
  EXPECT_GT(at_angle.confidence, unturned.confidence);
  // At angle 0 the turned sampling is the plain one's equal, up to the interpolation.
  EXPECT_NEAR(model.judge(frame, target, 1e-9).appearance, 1.0, 0.03);
}

TEST(TargetModel, RefusesAnEmptyBox) {
  TargetModel model;
  EXPECT_THROW(model.init(scene(Box{10, 10, 20, 20}, 5), Box{10, 10, 0, 5}), Error);
  EXPECT_FALSE(model.initialised());
  EXPECT_EQ(model.judge(scene(Box{10, 10, 20, 20}, 5), Box{10, 10, 20, 20}).confidence, 0.0);
}

}  // namespace
}  // namespace tmtrack::test
