#include "tmtrack/match/rings.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "tmtrack/core/error.hpp"

namespace tmtrack {

RingLayout::RingLayout(int size) : size_(size) {
  if (size < kMinRingTemplateSize) {
    throw Error("ring layout: the template side must be >= " + std::to_string(kMinRingTemplateSize) + ", got " +
                std::to_string(size));
  }
  const double centre = (size - 1) / 2.0;
  const double limit = size / 2.0;
  ring_index_.assign(static_cast<std::size_t>(size) * size, -1);
  int first_ring = size;  // smallest round(d) present (0 for odd N, 1 for even N)
  int last_ring = -1;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double d = std::hypot(x - centre, y - centre);
      if (!(d < limit)) continue;
      const int r = static_cast<int>(std::floor(d + 0.5));
      ring_index_[static_cast<std::size_t>(y) * size + x] = r;
      first_ring = std::min(first_ring, r);
      last_ring = std::max(last_ring, r);
    }
  }
  const int rings = last_ring - first_ring + 1;
  std::vector<std::vector<cv::Point>> by_ring(static_cast<std::size_t>(rings));
  for (int y = 0; y < size; ++y) {
    int first_col = -1, last_col = -1;
    for (int x = 0; x < size; ++x) {
      int& r = ring_index_[static_cast<std::size_t>(y) * size + x];
      if (r < 0) continue;
      r -= first_ring;
      by_ring[static_cast<std::size_t>(r)].emplace_back(x, y);
      if (first_col < 0) first_col = x;
      last_col = x;
    }
    if (first_col >= 0) disc_rows_.push_back({y, first_col, last_col});
  }
  ring_begin_.push_back(0);
  for (const auto& ring : by_ring) {
    pixels_.insert(pixels_.end(), ring.begin(), ring.end());
    ring_begin_.push_back(static_cast<int>(pixels_.size()));
  }
}

std::span<const cv::Point> RingLayout::ring_pixels(int ring) const {
  return std::span<const cv::Point>(pixels_).subspan(static_cast<std::size_t>(ring_begin_[ring]),
                                                     static_cast<std::size_t>(ring_pixel_count(ring)));
}

int RingLayout::ring_of(int col, int row) const {
  if (col < 0 || row < 0 || col >= size_ || row >= size_) return -1;
  return ring_index_[static_cast<std::size_t>(row) * size_ + col];
}

}  // namespace tmtrack
