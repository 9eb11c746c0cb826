// rtm's templates (src/track/rtm_templates.hpp): the captured template and the track's first one, the anchor of the
// scale search, each its own copy. Before this was checked, a correction at the template's own size rewrote the
// captured template's buffer in place, which the anchor shared since init: the anchor became the new template.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "rtm_scenes.hpp"
#include "track/rtm_templates.hpp"

namespace tmtrack {
namespace {

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(RtmTemplates, ACorrectionAtTheSameSizeKeepsTheFirstTemplate) {
  for (int channels : {1, 3}) {
    const Correlation mode = channels == 3 ? Correlation::colour : Correlation::grey;
    const cv::Mat first = test::texture({24, 20}, channels, 2, 1.5);
    const cv::Mat second = test::texture({24, 20}, channels, 3, 1.5);
    ASSERT_FALSE(same_pixels(first, second));
    RtmTemplates templates;
    templates.start(first, mode);
    EXPECT_TRUE(templates.anchor_is_captured());
    EXPECT_TRUE(same_pixels(templates.anchor(), first));

    templates.recapture(second);
    EXPECT_FALSE(templates.anchor_is_captured());
    EXPECT_TRUE(same_pixels(templates.captured(), second)) << channels << " channels";
    EXPECT_TRUE(same_pixels(templates.anchor(), first)) << channels << " channels";
    // The prepared anchor at its own size is the first template: it matches the first patch exactly, the captured
    // one the second.
    int used = 0;
    EXPECT_NEAR(templates.anchor_at(first.size()).best(first, &used).value, 1.0, 1e-4);
    EXPECT_LT(templates.anchor_at(first.size()).best(second, &used).value, 0.9);
    EXPECT_NEAR(templates.captured_at(second.size()).best(second, &used).value, 1.0, 1e-4);

    // A second correction, at another size: the anchor is still the first template.
    const cv::Mat third = test::texture({30, 26}, channels, 4, 1.5);
    templates.recapture(third);
    EXPECT_TRUE(same_pixels(templates.captured(), third));
    EXPECT_TRUE(same_pixels(templates.anchor(), first));
  }
}

TEST(RtmTemplates, KeepsCopiesNotTheCallersPixels) {
  cv::Mat patch = test::texture({16, 16}, 3, 5, 1.5);
  const cv::Mat original = patch.clone();
  RtmTemplates templates;
  templates.start(patch, Correlation::colour);
  patch.setTo(cv::Scalar::all(0));  // the caller reuses its buffer (the next frame)
  EXPECT_TRUE(same_pixels(templates.captured(), original));
  EXPECT_TRUE(same_pixels(templates.anchor(), original));
  cv::Mat next = test::texture({16, 16}, 3, 6, 1.5);
  const cv::Mat next_original = next.clone();
  templates.recapture(next);
  next.setTo(cv::Scalar::all(0));
  EXPECT_TRUE(same_pixels(templates.captured(), next_original));
  EXPECT_TRUE(same_pixels(templates.anchor(), original));
}

}  // namespace
}  // namespace tmtrack
