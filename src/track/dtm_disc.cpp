#include "track/dtm_disc.hpp"

#include <algorithm>
#include <cstdint>

namespace tmtrack::dtm_disc {

Geometry::Geometry(int size, const RingLayout& layout) : size_(size) {
  const auto half = static_cast<float>((size - 1) / 2.0);  // the disc pixels' offsets from the square's centre
  for (int y = 0; y < size + 2; ++y) {  // the (N+2)² patch's pixels from its centre, row by row
    for (int x = 0; x < size + 2; ++x) {
      square_dx_.push_back(static_cast<float>(x - (size + 1) / 2.0));
      square_dy_.push_back(static_cast<float>(y - (size + 1) / 2.0));
    }
  }
  for (const cv::Point& p : layout.pixels()) {
    disc_dx_.push_back(static_cast<float>(p.x) - half);
    disc_dy_.push_back(static_cast<float>(p.y) - half);
    disc_index_.push_back((p.y + 1) * (size + 2) + p.x + 1);
  }
}

void Geometry::sample_disc(const cv::Mat& grey, const MatchResult& match, double angle, double zoom, Disc& out) const {
  out.resize(disc_dx_.size());
  sample_points(grey, match, angle, zoom, disc_dx_, disc_dy_, out.data());
}

cv::Mat Geometry::turned_patch(const cv::Mat& grey, const MatchResult& match, double angle, double zoom) const {
  cv::Mat patch(size_ + 2, size_ + 2, CV_32F);  // continuous: its pixels in row order, as square_dx_
  sample_points(grey, match, angle, zoom, square_dx_, square_dy_, patch.ptr<float>());
  return patch;
}

Disc Geometry::disc_of(const cv::Mat& patch) const {
  CV_Assert(patch.isContinuous() && patch.cols == size_ + 2);
  Disc disc(disc_index_.size());
  dtm_kernels::gather(patch.ptr<float>(), disc_index_.data(), disc.size(), disc.data());
  return disc;
}

/// The frame sampled bilinearly (its edge repeated) at the points (dx_i, dy_i) from the match's pixel-index centre
/// (continuous centre − ½), turned by `angle` degrees and scaled by `zoom`, into out[0 … dxs.size()).
void Geometry::sample_points(const cv::Mat& grey, const MatchResult& match, double angle, double zoom,
                             const std::vector<float>& dxs, const std::vector<float>& dys, float* out) const {
  const std::size_t count = dxs.size();
  const double rad = angle * std::acos(-1.0) / 180.0;
  const auto c = static_cast<float>(zoom * std::cos(rad)), s = static_cast<float>(zoom * std::sin(rad));
  const auto cx = static_cast<float>(match.centre.x - 0.5), cy = static_cast<float>(match.centre.y - 0.5);
  const int max_x = grey.cols - 1, max_y = grey.rows - 1;
  // Inside the frame with a pixel to spare, no sample needs the edge rule (the common case).
  const double reach = zoom * (size_ + 2) * 0.7072 + 2.0;  // the square's half-diagonal, with its margin
  const bool inside = cx - reach >= 0 && cy - reach >= 0 && cx + reach <= max_x && cy + reach <= max_y;
  const auto step = static_cast<std::ptrdiff_t>(grey.step[0]);
  if (inside) {
    dtm_kernels::sample_inside(grey.data, step, cx, cy, c, s, dxs.data(), dys.data(), count, out);
    return;
  }
  // Near the edge, in blocks: first the sample coordinates (a loop the compiler vectorises), then the four
  // reads of each, clamped to the frame.
  constexpr std::size_t kBlock = 256;
  std::array<int, kBlock> xs{}, ys{};
  std::array<float, kBlock> wxs{}, wys{};
  for (std::size_t begin = 0; begin < count; begin += kBlock) {
    const std::size_t n = std::min(kBlock, count - begin);
    const float* dx = dxs.data() + begin;
    const float* dy = dys.data() + begin;
    for (std::size_t i = 0; i < n; ++i) {
      const float fx = cx + c * dx[i] + s * dy[i], fy = cy - s * dx[i] + c * dy[i];
      int xa = static_cast<int>(fx), ya = static_cast<int>(fy);  // ⌊·⌋: truncation, corrected below zero
      xa -= fx < static_cast<float>(xa) ? 1 : 0;
      ya -= fy < static_cast<float>(ya) ? 1 : 0;
      xs[i] = xa;
      ys[i] = ya;
      wxs[i] = fx - static_cast<float>(xa);
      wys[i] = fy - static_cast<float>(ya);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const int xa = std::clamp(xs[i], 0, max_x), xb = std::clamp(xs[i] + 1, 0, max_x);
      const int ya = std::clamp(ys[i], 0, max_y), yb = std::clamp(ys[i] + 1, 0, max_y);
      const uchar* r0 = grey.data + ya * step;
      const uchar* r1 = grey.data + yb * step;
      const float top = static_cast<float>(r0[xa]) + wxs[i] * static_cast<float>(r0[xb] - r0[xa]);
      const float bottom = static_cast<float>(r1[xa]) + wxs[i] * static_cast<float>(r1[xb] - r1[xa]);
      out[begin + i] = top + wys[i] * (bottom - top);
    }
  }
}

}  // namespace tmtrack::dtm_disc
