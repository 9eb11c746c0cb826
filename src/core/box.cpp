#include "tmtrack/core/box.hpp"

#include <algorithm>

namespace tmtrack {

cv::Rect Box::to_rect() const {
  const int w = std::max(1, static_cast<int>(std::lround(width)));
  const int h = std::max(1, static_cast<int>(std::lround(height)));
  return {static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)), w, h};
}

bool inside(const Box& box, cv::Size image_size) {
  return box.valid() && box.x >= 0.0 && box.y >= 0.0 && box.x + box.width <= image_size.width &&
         box.y + box.height <= image_size.height;
}

double iou(const Box& a, const Box& b) {
  if (!a.valid() || !b.valid()) return 0.0;
  const double ix = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
  const double iy = std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y);
  if (ix <= 0.0 || iy <= 0.0) return 0.0;
  const double inter = ix * iy;
  return inter / (a.area() + b.area() - inter);
}

Box clip(const Box& box, cv::Size image_size) {
  const double x0 = std::max(box.x, 0.0);
  const double y0 = std::max(box.y, 0.0);
  const double x1 = std::min(box.x + box.width, static_cast<double>(image_size.width));
  const double y1 = std::min(box.y + box.height, static_cast<double>(image_size.height));
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace tmtrack
