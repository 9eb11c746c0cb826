#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "core/image.hpp"
#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace {

/// A smooth ramp: value = 2x + 3y (8-bit for x, y < 40), so bilinear interpolation of it is exact.
cv::Mat ramp() {
  cv::Mat m(40, 40, CV_8U);
  for (int y = 0; y < m.rows; ++y) {
    for (int x = 0; x < m.cols; ++x) m.at<uchar>(y, x) = static_cast<uchar>(2 * x + 3 * y);
  }
  return m;
}

TEST(Resample, EnlargingInterpolatesBilinearlyWithThePixelCentresAligned) {
  // Output pixel x samples the input at (x + ½)/k − ½: with k = 2, output 10 → input 4.75.
  const cv::Mat out = resample(ramp(), cv::Rect(10, 12, 8, 6), 2.0);
  ASSERT_EQ(out.size(), cv::Size(8, 6));
  for (int y = 0; y < out.rows; ++y) {
    for (int x = 0; x < out.cols; ++x) {
      const double sx = (x + 10 + 0.5) / 2.0 - 0.5, sy = (y + 12 + 0.5) / 2.0 - 0.5;
      EXPECT_NEAR(out.at<uchar>(y, x), 2.0 * sx + 3.0 * sy, 0.51) << x << "," << y;
    }
  }
}

TEST(Resample, APartOfALargerImageGivesTheSameOutputAsTheWholeImage) {
  const cv::Mat image = ramp();
  const cv::Rect rect(9, 7, 12, 10);
  const double k = 1.23;
  const cv::Mat whole = resample(image, rect, k);
  const cv::Point origin(3, 2);
  const cv::Mat part = resample(image(cv::Rect(origin, cv::Size(30, 30))), rect, k, origin);
  EXPECT_EQ(cv::norm(whole, part, cv::NORM_INF), 0.0);
}

TEST(Resample, ReducingAveragesSoAOnePixelCheckerboardDoesNotAlias) {
  // Bilinear sampling alone would pick single pixels of the checkerboard (0 or 255); the tent as wide as an output
  // pixel averages them.
  cv::Mat board(64, 64, CV_8U);
  for (int y = 0; y < board.rows; ++y) {
    for (int x = 0; x < board.cols; ++x) board.at<uchar>(y, x) = (x + y) % 2 == 0 ? 255 : 0;
  }
  const cv::Mat out = resample(board, cv::Rect(4, 4, 20, 20), 0.4);
  double low = 255.0, high = 0.0;
  cv::minMaxLoc(out, &low, &high);
  EXPECT_GT(low, 100.0);
  EXPECT_LT(high, 155.0);
}

TEST(Resample, TheEdgeIsRepeated) {
  const cv::Mat image = ramp();
  const cv::Mat out = resample(image, cv::Rect(-3, -3, 3, 3), 1.0);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 3; ++x) EXPECT_EQ(out.at<uchar>(y, x), image.at<uchar>(0, 0));
  }
}

TEST(Resample, BadInputIsAnError) {
  EXPECT_THROW((void)resample(cv::Mat(), cv::Rect(0, 0, 2, 2), 1.0), Error);
  EXPECT_THROW((void)resample(ramp(), cv::Rect(0, 0, 2, 2), 0.0), Error);
  EXPECT_THROW((void)resample(ramp(), cv::Rect(0, 0, 0, 2), 1.0), Error);
  EXPECT_THROW((void)resample(cv::Mat(4, 4, CV_8UC3), cv::Rect(0, 0, 2, 2), 1.0), Error);
}

}  // namespace
}  // namespace tmtrack
