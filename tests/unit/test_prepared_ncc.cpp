// The prepared NCC that rtm matches with (src/match/prepared_ncc.hpp) against the reference `correlation_map`
// (cv::matchTemplate per channel): the same maps up to float rounding and the same peaks, on both of its methods
// (direct for small searches, DFT for large ones), in grey and colour, with a flat colour channel, and for a poor
// match, where the colour peak's branch and bound has many placements to keep.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "match/prepared_ncc.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/match/ncc.hpp"

namespace tmtrack {
namespace {

/// A blurred random image (`channels` 1 or 3) and a template cut from it at (x, y).
struct Case {
  cv::Mat image, templ;
};

Case make_case(int image_side, int templ_side, int channels, int seed, double noise = 0.0) {
  Case c;
  c.image.create(image_side, image_side, CV_8UC(channels));
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(c.image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(c.image, c.image, {0, 0}, 2.0);
  const int at = (image_side - templ_side) / 3;
  c.image(cv::Rect(at, at, templ_side, templ_side)).copyTo(c.templ);
  if (noise > 0.0) {  // the template no longer matches exactly: a poor peak, many placements near it
    cv::Mat n(c.templ.size(), CV_16SC(channels));
    rng.fill(n, cv::RNG::NORMAL, 0, noise);
    cv::Mat t16;
    c.templ.convertTo(t16, CV_16S);
    t16 += n;
    t16.convertTo(c.templ, CV_8U);
  }
  return c;
}

void expect_same(const Case& c, Correlation mode) {
  int used_reference = -1, used = -1, used_best = -1;
  const cv::Mat reference = correlation_map(c.image, c.templ, mode, &used_reference);
  PreparedTemplate prepared(c.templ, mode);
  for (int repeat = 0; repeat < 2; ++repeat) {  // the second time from the kept spectra and buffers
    const cv::Mat map = prepared.correlate(c.image, &used);
    ASSERT_EQ(map.size(), reference.size());
    EXPECT_EQ(used, used_reference);
    // cv::matchTemplate itself is off the exact (double) NCC by up to 1.1e-4 on these small blurred windows (it
    // correlates the raw pixels and subtracts the means' product afterwards); the prepared map by about 1e-6.
    EXPECT_LT(cv::norm(map, reference, cv::NORM_INF), 5e-4);
    const Peak expected = best_peak(reference);
    const Peak p = prepared.best(c.image, &used_best);
    EXPECT_EQ(used_best, used_reference);
    EXPECT_NEAR(p.value, expected.value, 5e-4);
    EXPECT_EQ(p.location, expected.location);
  }
}

TEST(PreparedNcc, MatchesTheReferenceInGreyAndColourDirectAndByDft) {
  // Image sides just above the template's (a few placements: direct) and twice it (a search window: DFT).
  for (const int side : {9, 15, 35, 60}) {
    for (const int image_side : {side + 6, 2 * side}) {
      for (const int channels : {1, 3}) {
        SCOPED_TRACE("template " + std::to_string(side) + ", image " + std::to_string(image_side) + ", channels " +
                     std::to_string(channels));
        expect_same(make_case(image_side, side, channels, side + image_side),
                    channels == 3 ? Correlation::colour : Correlation::grey);
      }
    }
  }
}

TEST(PreparedNcc, PoorColourMatchKeepsThePeakOfTheFullProduct) {
  for (const double noise : {20.0, 60.0}) {
    for (const int side : {15, 35}) {
      SCOPED_TRACE("noise " + std::to_string(noise) + ", template " + std::to_string(side));
      expect_same(make_case(2 * side, side, 3, 5 + side, noise), Correlation::colour);
    }
  }
}

TEST(PreparedNcc, FlatColourChannelIsLeftOutAsInTheReference) {
  Case c = make_case(70, 35, 3, 3);
  std::vector<cv::Mat> planes;
  cv::split(c.templ, planes);
  planes[1].setTo(128);  // green flat: left out of the product
  cv::merge(planes, c.templ);
  expect_same(c, Correlation::colour);
  for (cv::Mat& p : planes) p.setTo(90);  // every channel flat: the response is 0
  cv::merge(planes, c.templ);
  expect_same(c, Correlation::colour);
}

TEST(PreparedNcc, FlatGreyTemplateFollowsMatchTemplate) {
  Case c = make_case(40, 20, 1, 4);
  c.templ.setTo(77);
  expect_same(c, Correlation::grey);
}

TEST(PreparedNcc, RejectsAWrongImage) {
  const Case c = make_case(40, 20, 3, 6);
  PreparedTemplate prepared(c.templ, Correlation::colour);
  cv::Mat grey;
  cv::cvtColor(c.image, grey, cv::COLOR_BGR2GRAY);
  EXPECT_THROW(prepared.correlate(grey, nullptr), Error);
  EXPECT_THROW(prepared.correlate(c.image(cv::Rect(0, 0, 10, 10)), nullptr), Error);
  EXPECT_THROW(PreparedTemplate(grey, Correlation::colour), Error);
}

}  // namespace
}  // namespace tmtrack
