#include "core/image.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "match/simd.hpp"
#include "tmtrack/core/error.hpp"

namespace tmtrack {

cv::Mat to_grey(const cv::Mat& frame) {
  if (frame.channels() == 1) return frame;
  cv::Mat grey;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

namespace {

/// The taps of one axis of `resample`: output sample i reads input samples first[i] + t, t < count (beyond the
/// input, its edge repeated), with weights weight[i·count + t] summing to one.
struct Taps {
  int count = 0;
  std::vector<int> first;
  std::vector<float> weight;
};

Taps taps(int origin, int n, double k, int input_origin) {
  const double h = std::max(1.0, 1.0 / k);  // the tent's half-width in input pixels
  Taps t;
  t.count = static_cast<int>(std::ceil(2.0 * h));  // the most integers within (s − h, s + h): the non-zero taps
  t.first.resize(static_cast<std::size_t>(n));
  t.weight.assign(static_cast<std::size_t>(n) * t.count, 0.0f);
  for (int i = 0; i < n; ++i) {
    const double s = (i + origin + 0.5) / k - 0.5 - input_origin;
    const int first = static_cast<int>(std::floor(s - h)) + 1;
    t.first[static_cast<std::size_t>(i)] = first;
    double sum = 0.0;
    float* w = t.weight.data() + static_cast<std::size_t>(i) * t.count;
    for (int j = 0; j < t.count; ++j) {
      const double v = std::max(0.0, 1.0 - std::abs(first + j - s) / h);
      w[j] = static_cast<float>(v);
      sum += v;
    }
    for (int j = 0; j < t.count; ++j) w[j] = static_cast<float>(w[j] / sum);
  }
  return t;
}

/// `resample`'s horizontal pass over one row: out[x] = Σ_j w[x·count + j] · row[first[x] − x0 + j], j < count.
/// Inlined with a constant `count` for the common tap counts, so the inner loop unrolls.
[[gnu::always_inline]] inline void horizontal_taps(const float* row, const int* first, const float* w, int count,
                                                   int x0, int n, uchar* out) {
  for (int x = 0; x < n; ++x) {
    const float* r = row + (first[x] - x0);
    const float* wx = w + static_cast<std::ptrdiff_t>(x) * count;
    float v = 0.0f;
    for (int j = 0; j < count; ++j) v += wx[j] * r[j];
    out[x] = static_cast<uchar>(v + 0.5f);  // the weights are a convex combination: v is in [0, 255]
  }
}

TMTRACK_SIMD_CLONES
void horizontal(const float* row, const Taps& t, int x0, int n, uchar* out) {
  const int* first = t.first.data();
  const float* w = t.weight.data();
  switch (t.count) {
    case 2: return horizontal_taps(row, first, w, 2, x0, n, out);
    case 3: return horizontal_taps(row, first, w, 3, x0, n, out);
    case 4: return horizontal_taps(row, first, w, 4, x0, n, out);
    default: return horizontal_taps(row, first, w, t.count, x0, n, out);
  }
}

/// `resample`'s vertical pass: line[x] += w · in[x], x < n.
TMTRACK_SIMD_CLONES
void accumulate(const uchar* in, float w, int n, float* line) {
  for (int x = 0; x < n; ++x) line[x] += w * static_cast<float>(in[x]);
}

}  // namespace

cv::Mat resample(const cv::Mat& grey, const cv::Rect& rect, double k, cv::Point input_origin) {
  if (grey.empty() || grey.type() != CV_8UC1 || !(k > 0.0) || rect.width <= 0 || rect.height <= 0) {
    throw Error("resample: expected a non-empty 8-bit grey image, a positive factor and a non-empty rectangle");
  }
  const Taps tx = taps(rect.x, rect.width, k, input_origin.x), ty = taps(rect.y, rect.height, k, input_origin.y);
  // The input columns the output reads, [x0, x1); those outside the image repeat its edge.
  const int x0 = tx.first.front(), x1 = tx.first.back() + tx.count;
  const int lo = std::clamp(x0, 0, grey.cols - 1), hi = std::clamp(x1, lo + 1, grey.cols);
  std::vector<float> line(static_cast<std::size_t>(x1 - x0));
  cv::Mat out(rect.size(), CV_8UC1);
  for (int y = 0; y < rect.height; ++y) {
    // Vertical first (contiguous rows, vectorised) over the columns inside the image, then the edge repeated.
    const float* wy = ty.weight.data() + static_cast<std::size_t>(y) * ty.count;
    float* l = line.data() + (lo - x0);
    std::fill(l, l + (hi - lo), 0.0f);
    for (int t = 0; t < ty.count; ++t) {
      if (wy[t] == 0.0f) continue;
      const uchar* in = grey.ptr<uchar>(std::clamp(ty.first[static_cast<std::size_t>(y)] + t, 0, grey.rows - 1));
      const float w = wy[t];
      accumulate(in + lo, w, hi - lo, l);
    }
    std::fill(line.data(), l, l[0]);
    std::fill(l + (hi - lo), line.data() + line.size(), l[hi - lo - 1]);
    uchar* o = out.ptr<uchar>(y);
    horizontal(line.data(), tx, x0, rect.width, o);
  }
  return out;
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
