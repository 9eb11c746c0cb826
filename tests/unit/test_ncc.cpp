#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "rtm_scenes.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/match/ncc.hpp"

namespace tmtrack {
namespace {

/// Eq. (1)–(3) written out with double loops.
double ncc_by_hand(const cv::Mat& image, const cv::Mat& templ, int x, int y) {
  double mean_t = 0.0, mean_i = 0.0;
  const int n = templ.rows * templ.cols;
  for (int r = 0; r < templ.rows; ++r) {
    for (int c = 0; c < templ.cols; ++c) {
      mean_t += templ.at<float>(r, c);
      mean_i += image.at<float>(y + r, x + c);
    }
  }
  mean_t /= n;
  mean_i /= n;
  double num = 0.0, st = 0.0, si = 0.0;
  for (int r = 0; r < templ.rows; ++r) {
    for (int c = 0; c < templ.cols; ++c) {
      const double t = templ.at<float>(r, c) - mean_t;
      const double i = image.at<float>(y + r, x + c) - mean_i;
      num += t * i;
      st += t * t;
      si += i * i;
    }
  }
  return num / std::sqrt(st * si);
}

TEST(Ncc, MatchesEquationsOneToThreeByHand) {
  const cv::Mat image = (cv::Mat_<float>(4, 5) << 3, 8, 1, 6, 2,  //
                         7, 2, 9, 4, 5,                           //
                         1, 6, 3, 8, 0,                           //
                         5, 4, 7, 2, 9);
  const cv::Mat templ = (cv::Mat_<float>(2, 3) << 8, 1, 6,  //
                         2, 9, 4);
  const cv::Mat r = ncc_map(image, templ);
  ASSERT_EQ(r.rows, 3);
  ASSERT_EQ(r.cols, 3);
  for (int y = 0; y < r.rows; ++y) {
    for (int x = 0; x < r.cols; ++x) EXPECT_NEAR(r.at<float>(y, x), ncc_by_hand(image, templ, x, y), 1e-5);
  }
  // The template is the image at (1, 0): a perfect match.
  EXPECT_NEAR(r.at<float>(0, 1), 1.0, 1e-6);
}

TEST(Ncc, InvariantToGainAndOffsetAndSignedForInversion) {
  const cv::Mat templ = (cv::Mat_<float>(2, 2) << 1, 2, 3, 4);
  cv::Mat brighter = templ * 3.0 + 10.0;
  cv::Mat inverted = 50.0 - templ;
  EXPECT_NEAR(ncc_map(brighter, templ).at<float>(0, 0), 1.0, 1e-6);
  EXPECT_NEAR(ncc_map(inverted, templ).at<float>(0, 0), -1.0, 1e-6);
}

TEST(Ncc, RejectsBadInput) {
  const cv::Mat grey(10, 10, CV_8UC1, cv::Scalar(1));
  const cv::Mat bgr(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  EXPECT_THROW(ncc_map(bgr, bgr(cv::Rect(0, 0, 3, 3))), Error);
  EXPECT_THROW(ncc_map(grey(cv::Rect(0, 0, 3, 3)), grey), Error);  // template larger than the image
  EXPECT_THROW(colour_ncc_map(grey, grey(cv::Rect(0, 0, 3, 3))), Error);
}

TEST(ColourNcc, IsProductOfClampedChannelCorrelations) {
  const cv::Mat image = test::texture({40, 30}, 3, 5, 1.0);
  const cv::Mat templ = image(cv::Rect(12, 8, 9, 7)).clone();
  int used = 0;
  const cv::Mat product = colour_ncc_map(image, templ, &used);
  EXPECT_EQ(used, 3);
  std::vector<cv::Mat> ic, tc;
  cv::split(image, ic);
  cv::split(templ, tc);
  cv::Mat expected(product.size(), CV_32F, cv::Scalar(1.0));
  for (int c = 0; c < 3; ++c) {
    cv::Mat r = ncc_map(ic[c], tc[c]);
    cv::max(r, 0.0, r);
    expected = expected.mul(r);
  }
  EXPECT_LT(cv::norm(product, expected, cv::NORM_INF), 1e-6);
  EXPECT_NEAR(product.at<float>(8, 12), 1.0, 1e-4);
  double min_value = 0.0;
  cv::minMaxLoc(product, &min_value);
  EXPECT_GE(min_value, 0.0);
}

TEST(ColourNcc, FlatChannelIsLeftOut) {
  cv::Mat image = test::texture({30, 30}, 3, 9, 1.0);
  std::vector<cv::Mat> planes;
  cv::split(image, planes);
  planes[0].setTo(77);  // blue is flat everywhere
  cv::merge(planes, image);
  int used = 0;
  const cv::Mat r = colour_ncc_map(image, image(cv::Rect(5, 6, 8, 8)).clone(), &used);
  EXPECT_EQ(used, 2);
  EXPECT_NEAR(r.at<float>(6, 5), 1.0, 1e-4);
  EXPECT_NEAR(peak_score(0.64, 2), 0.8, 1e-12);
  EXPECT_NEAR(peak_score(0.729, 3), 0.9, 1e-12);
  EXPECT_DOUBLE_EQ(peak_score(-0.5, 1), 0.0);
}

TEST(FalsePeaks, CountsLocalMaximaAboveThresholdOutsideTruePeak) {
  cv::Mat r(9, 9, CV_32F, cv::Scalar(0.0));
  r.at<float>(4, 4) = 0.9f;   // true peak
  r.at<float>(4, 5) = 0.7f;   // its shoulder: not a local maximum
  r.at<float>(1, 1) = 0.6f;   // false peak
  r.at<float>(7, 2) = 0.55f;  // false peak
  r.at<float>(1, 7) = 0.3f;   // below the threshold
  EXPECT_EQ(count_false_peaks(r, 0.5, {4, 4}, 1), 2);
  EXPECT_EQ(count_false_peaks(r, 0.58, {4, 4}, 1), 1);
  EXPECT_EQ(count_false_peaks(r, 0.2, {4, 4}, 1), 3);
  EXPECT_EQ(count_false_peaks(r, 0.5, {4, 4}, 4), 0);  // everything within Chebyshev distance 4
}

/// A cluttered colour scene: random coloured rectangles, the object (a colour texture with independent channels),
/// and look-alikes that are identical to it in grey but not in colour: grey copies (its luminance in all three
/// channels) and copies with red and blue swapped.
struct ClutterScene {
  cv::Mat image;
  cv::Mat templ;
  cv::Point object;  // top-left
  int lookalikes = 0;
};

ClutterScene clutter_scene() {
  ClutterScene s;
  s.image = cv::Mat(260, 260, CV_8UC3, cv::Scalar(120, 120, 120));
  cv::RNG rng(2013);
  for (int i = 0; i < 220; ++i) {
    const cv::Point p(rng.uniform(0, 250), rng.uniform(0, 250));
    const cv::Size sz(rng.uniform(4, 22), rng.uniform(4, 22));
    cv::rectangle(s.image, cv::Rect(p, sz), cv::Scalar(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256)),
                  cv::FILLED);
  }
  s.templ = test::texture({20, 20}, 3, 77, 1.2);
  cv::Mat grey, grey_copy, swapped;
  cv::cvtColor(s.templ, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey_copy, cv::COLOR_GRAY2BGR);
  cv::cvtColor(s.templ, swapped, cv::COLOR_BGR2RGB);
  s.object = {120, 120};
  s.templ.copyTo(s.image(cv::Rect(s.object, s.templ.size())));
  int k = 0;
  for (int gy = 0; gy < 4; ++gy) {
    for (int gx = 0; gx < 4; ++gx) {
      if (gx >= 1 && gx <= 2 && gy >= 1 && gy <= 2) continue;  // leave the centre to the object
      const cv::Point p(15 + gx * 62, 15 + gy * 62);
      ((k++ % 2 == 0) ? grey_copy : swapped).copyTo(s.image(cv::Rect(p, s.templ.size())));
      ++s.lookalikes;
    }
  }
  return s;
}

TEST(ColourNcc, FewerFalsePeaksThanGreyOnClutteredColourScene) {
  const ClutterScene s = clutter_scene();
  ASSERT_EQ(s.lookalikes, 12);
  cv::Mat grey_image, grey_templ;
  cv::cvtColor(s.image, grey_image, cv::COLOR_BGR2GRAY);
  cv::cvtColor(s.templ, grey_templ, cv::COLOR_BGR2GRAY);
  const cv::Mat grey = ncc_map(grey_image, grey_templ);
  int used = 0;
  cv::Mat colour = colour_ncc_map(s.image, s.templ, &used);
  ASSERT_EQ(used, 3);
  // Compare on the scale of one NCC (peak_score: the cube root of the product), so that the product's smaller
  // values do not by themselves reduce the count.
  cv::Mat colour_score;
  cv::pow(colour, 1.0 / 3.0, colour_score);

  EXPECT_EQ(best_peak(colour).location, s.object);
  EXPECT_NEAR(grey.at<float>(s.object), 1.0, 1e-4);
  const double threshold = 0.6;
  const int grey_false = count_false_peaks(grey, threshold, s.object, 5, 2);
  const int colour_false = count_false_peaks(colour_score, threshold, s.object, 5, 2);
  RecordProperty("grey_false_peaks", grey_false);
  RecordProperty("colour_false_peaks", colour_false);
  EXPECT_GE(grey_false, s.lookalikes);  // every look-alike is a grey false peak
  EXPECT_LE(colour_false, 1);
  EXPECT_LT(colour_false, grey_false);
}

// Row-wise resized matching on a ground-plane scene rendered with GroundCamera: the object recedes from 2.5 m to
// 3.5 m, shrinking to ~72 % of its template.
struct GroundScene {
  GroundCamera camera{0.8, 0.2, 500.0, 320.0, 240.0};
  cv::Mat background = test::texture({640, 480}, 1, 11, 2.0, 40, 200);
  cv::Mat object = test::texture({64, 64}, 1, 12, 3.0, 0, 255);

  cv::Mat render(const cv::Rect& rect) const {
    cv::Mat frame = background.clone();
    test::paste(frame, object, rect);
    return frame;
  }
};

TEST(ResizedMatching, FindsScaledObjectBetterThanPlainMatching) {
  const GroundScene scene;
  const cv::Rect near_rect = test::ground_object_rect(scene.camera, {0.0, 2.5, 0.3, 0.3});
  const cv::Rect far_rect = test::ground_object_rect(scene.camera, {0.1, 3.5, 0.3, 0.3});
  ASSERT_LT(far_rect.width, 0.8 * near_rect.width);
  const cv::Mat templ = scene.render(near_rect)(near_rect).clone();
  const double template_bottom = near_rect.y + near_rect.height;
  const cv::Mat frame = scene.render(far_rect);
  // Search window: twice the object's size, centred on a prediction 3 px right and 4 px above the truth.
  const Point truth = test::to_box(far_rect).centre();
  const Box window_box = Box{0, 0, 2.0 * far_rect.width, 2.0 * far_rect.height}.centred_at({truth.x + 3, truth.y - 4});
  const cv::Rect window = window_box.to_rect();

  const WindowMatch plain = match_in_window(frame, window, templ, Correlation::grey);
  const WindowMatch resized = match_resized(frame, window, templ, template_bottom, scene.camera, Correlation::grey);
  const double plain_error = distance(plain.box.centre(), truth);
  const double resized_error = distance(resized.box.centre(), truth);
  RecordProperty("plain_peak", std::to_string(plain.peak));
  RecordProperty("resized_peak", std::to_string(resized.peak));
  EXPECT_GT(resized.peak, 0.9);
  EXPECT_GT(resized.peak, plain.peak + 0.2);
  EXPECT_LT(resized_error, 2.0);
  EXPECT_LT(resized_error, plain_error);
  EXPECT_NEAR(resized.box.width, far_rect.width, 0.1 * far_rect.width);
  EXPECT_NEAR(resized.box.height, far_rect.height, 0.1 * far_rect.height);

  // The paper's observation: rescaling every 10 rows is almost as good as at every row.
  const WindowMatch every_row =
      match_resized(frame, window, templ, template_bottom, scene.camera, Correlation::grey, {1, 4});
  EXPECT_NEAR(every_row.peak, resized.peak, 0.05);
  EXPECT_LT(distance(every_row.box.centre(), truth), 2.0);
}

TEST(ResizedMatching, ExactOnTheTemplatesOwnFrameAndResponseIndexing) {
  const GroundScene scene;
  const cv::Rect rect = test::ground_object_rect(scene.camera, {-0.2, 3.0, 0.3, 0.4});
  const cv::Mat frame = scene.render(rect);
  const cv::Mat templ = frame(rect).clone();
  const cv::Rect window(rect.x - rect.width / 2, rect.y - rect.height / 2, 2 * rect.width, 2 * rect.height);
  const WindowMatch m =
      match_resized(frame, window, templ, rect.y + rect.height, scene.camera, Correlation::grey, {1, 4});
  EXPECT_GT(m.peak, 0.999);
  EXPECT_EQ(m.box, test::to_box(rect));
  // Response element (r, c) ↔ left edge window.x + c, bottom edge window.y + 1 + r.
  const int r = rect.y + rect.height - m.window.y - 1;
  const int c = rect.x - m.window.x;
  EXPECT_NEAR(m.response.at<float>(r, c), m.peak, 1e-6);
  EXPECT_EQ(m.response.size(), m.window.size());
}

TEST(ResizedMatching, ColourModeAndInvalidTemplateRow) {
  GroundScene scene;
  const cv::Mat colour_object = test::texture({64, 64}, 3, 31, 1.5);
  cv::Mat background;
  cv::cvtColor(scene.background, background, cv::COLOR_GRAY2BGR);
  const cv::Rect near_rect = test::ground_object_rect(scene.camera, {0.0, 2.5, 0.3, 0.3});
  const cv::Rect far_rect = test::ground_object_rect(scene.camera, {0.0, 3.2, 0.3, 0.3});
  cv::Mat first = background.clone(), second = background.clone();
  test::paste(first, colour_object, near_rect);
  test::paste(second, colour_object, far_rect);
  const cv::Mat templ = first(near_rect).clone();
  const Box wb = Box{0, 0, 2.0 * far_rect.width, 2.0 * far_rect.height}.centred_at(test::to_box(far_rect).centre());
  const WindowMatch m =
      match_resized(second, wb.to_rect(), templ, near_rect.y + near_rect.height, scene.camera, Correlation::colour);
  EXPECT_EQ(m.channels, 3);
  EXPECT_GT(m.score, 0.85);
  EXPECT_LT(distance(m.box.centre(), test::to_box(far_rect).centre()), 2.0);
  // A template whose bottom edge is above the horizon cannot be resized.
  EXPECT_THROW(
      match_resized(second, wb.to_rect(), templ, scene.camera.horizon_row() - 5.0, scene.camera, Correlation::colour),
      Error);
}

}  // namespace
}  // namespace tmtrack
