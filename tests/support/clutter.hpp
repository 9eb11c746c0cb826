#pragma once
// Test helpers: deterministic cluttered images for the matching and tracking tests.

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace tmtrack::testing {

/// An 8-bit grey image of blurred noise (levels 40..200) with random filled and outlined circles, rectangles and
/// anti-aliased lines: texture at several scales, edges in every direction. Deterministic for a given seed.
inline cv::Mat clutter(cv::Size size, int seed) {
  cv::RNG rng(static_cast<std::uint64_t>(seed) * 7919u + 17u);
  cv::Mat noise(size, CV_32F);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(noise, noise, {0, 0}, 3.0);
  cv::normalize(noise, noise, 40, 200, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, CV_8U);
  const int shapes = size.area() / 900;
  for (int i = 0; i < shapes; ++i) {
    const cv::Scalar colour(rng.uniform(0, 256));
    const cv::Point p(rng.uniform(0, size.width), rng.uniform(0, size.height));
    switch (rng.uniform(0, 3)) {
      case 0: cv::circle(out, p, rng.uniform(3, 25), colour, rng.uniform(0, 2) != 0 ? -1 : 2, cv::LINE_AA); break;
      case 1:
        cv::rectangle(out, cv::Rect(p, cv::Size(rng.uniform(4, 40), rng.uniform(4, 40))), colour,
                      rng.uniform(0, 2) != 0 ? -1 : 2);
        break;
      default:
        cv::line(out, p, p + cv::Point(rng.uniform(-50, 50), rng.uniform(-50, 50)), colour, rng.uniform(1, 4),
                 cv::LINE_AA);
        break;
    }
  }
  return out;
}

/// `image` rotated by `degrees` (counter-clockwise, OpenCV's convention) about `centre`, bilinear, same size.
inline cv::Mat rotated(const cv::Mat& image, cv::Point2f centre, double degrees) {
  cv::Mat out;
  cv::warpAffine(image, out, cv::getRotationMatrix2D(centre, degrees, 1.0), image.size(), cv::INTER_LINEAR,
                 cv::BORDER_REFLECT);
  return out;
}

/// `image` with independent Gaussian noise of standard deviation `sigma` (grey levels), saturated to 8 bits.
inline cv::Mat with_noise(const cv::Mat& image, double sigma, int seed) {
  cv::Mat f, noise(image.size(), CV_32F);
  image.convertTo(f, CV_32F);
  cv::RNG rng(static_cast<std::uint64_t>(seed) + 1u);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  cv::Mat out;
  cv::Mat(f + noise).convertTo(out, CV_8U);
  return out;
}

}  // namespace tmtrack::testing
