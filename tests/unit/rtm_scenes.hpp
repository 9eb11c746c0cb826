#pragma once
// Small synthetic images for the rtm, ncc and detector tests: textures, pasted objects, and objects standing on a
// ground plane seen by a GroundCamera. Everything is deterministic (fixed seeds).

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "tmtrack/camera/ground_plane.hpp"
#include "tmtrack/core/box.hpp"

namespace tmtrack::test {

/// Smooth random texture: uniform noise blurred by `sigma`, stretched to [low, high]. `channels` 1 or 3 (independent).
inline cv::Mat texture(cv::Size size, int channels, unsigned seed, double sigma, int low = 0, int high = 255) {
  cv::RNG rng(seed);
  cv::Mat noise(size, CV_32FC(channels));
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  if (sigma > 0.0) cv::GaussianBlur(noise, noise, {0, 0}, sigma, sigma, cv::BORDER_REFLECT);
  std::vector<cv::Mat> planes;
  cv::split(noise, planes);
  for (auto& p : planes) cv::normalize(p, p, low, high, cv::NORM_MINMAX);
  cv::Mat merged, out;
  cv::merge(planes, merged);
  merged.convertTo(out, CV_8UC(channels));
  return out;
}

/// Pastes `patch` resized to `rect`'s size at `rect` (clipped to the frame).
inline void paste(cv::Mat& frame, const cv::Mat& patch, const cv::Rect& rect) {
  if (rect.width < 1 || rect.height < 1) return;
  cv::Mat resized;
  const bool shrink = rect.area() < patch.size().area();
  cv::resize(patch, resized, rect.size(), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  const cv::Rect clipped = rect & cv::Rect(0, 0, frame.cols, frame.rows);
  resized(cv::Rect(clipped.tl() - rect.tl(), clipped.size())).copyTo(frame(clipped));
}

/// An upright planar object standing on the ground (metres): centre of its base at (x, y) on the ground.
struct GroundObject {
  double x_m = 0.0;
  double y_m = 3.0;
  double width_m = 0.3;
  double height_m = 0.3;
};

/// The object's image rectangle: its base's projection gives the bottom row and the width; the height follows with
/// the same scale (the size is proportional to the distance of the bottom row below the horizon, see
/// docs/ground-plane.md).
inline cv::Rect ground_object_rect(const GroundCamera& cam, const GroundObject& o) {
  const Point left = cam.project({o.x_m - o.width_m / 2.0, o.y_m, 0.0});
  const Point right = cam.project({o.x_m + o.width_m / 2.0, o.y_m, 0.0});
  const double width = right.x - left.x;
  const double height = width * o.height_m / o.width_m;
  const int x0 = static_cast<int>(std::lround(left.x));
  const int bottom = static_cast<int>(std::lround(left.y));
  const int w = std::max(1, static_cast<int>(std::lround(width)));
  const int h = std::max(1, static_cast<int>(std::lround(height)));
  return {x0, bottom - h, w, h};
}

inline Box to_box(const cv::Rect& r) {
  return {static_cast<double>(r.x), static_cast<double>(r.y), static_cast<double>(r.width),
          static_cast<double>(r.height)};
}

}  // namespace tmtrack::test
