#include "core/image.hpp"

#include <opencv2/imgproc.hpp>

namespace tmtrack {

cv::Mat to_grey(const cv::Mat& frame) {
  if (frame.channels() == 1) return frame;
  cv::Mat grey;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

cv::Mat to_bgr(const cv::Mat& frame) {
  if (frame.channels() == 3) return frame;
  cv::Mat bgr;
  cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

bool has_colour(const cv::Mat& frame) {
  if (frame.channels() != 3) return false;
  const int columns = frame.cols;
  for (int y = 0; y < frame.rows; ++y) {
    const auto* p = frame.ptr<cv::Vec3b>(y);
    for (int x = 0; x < columns; ++x) {
      if (p[x][0] != p[x][1] || p[x][1] != p[x][2]) return true;
    }
  }
  return false;
}

}  // namespace tmtrack
