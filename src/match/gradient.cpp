#include "match/gradient.hpp"

#include <algorithm>
#include <array>
#include <vector>

#include "match/simd.hpp"

namespace tmtrack::detail {
namespace {

using simd::F32V;
using simd::I32V;
using simd::U16H;

/// Row `row` of `src` (clamped), columns x0 − 1 .. x0 + width (clamped), as floats into `dst`.
void load_row(const cv::Mat& src, int row, int x0, int width, float* dst) {
  row = std::clamp(row, 0, src.rows - 1);
  const int last = src.cols - 1;
  const int first_col = x0 - 1;
  // Columns inside the image are copied in one run; only the (at most two) outside ones are clamped.
  const int begin = std::clamp(-first_col, 0, width + 2);
  const int end = std::clamp(src.cols - first_col, begin, width + 2);
  if (src.depth() == CV_8U) {
    const std::uint8_t* s = src.ptr<std::uint8_t>(row);
    for (int i = begin; i < end; ++i) dst[i] = s[first_col + i];
    for (int i = 0; i < begin; ++i) dst[i] = s[0];
    for (int i = end; i < width + 2; ++i) dst[i] = s[std::clamp(first_col + i, 0, last)];
  } else {
    const float* s = src.ptr<float>(row);
    for (int i = begin; i < end; ++i) dst[i] = s[first_col + i];
    for (int i = 0; i < begin; ++i) dst[i] = s[0];
    for (int i = end; i < width + 2; ++i) dst[i] = s[std::clamp(first_col + i, 0, last)];
  }
}

/// round(√t) with halves rounding up, for 0 ≤ t ≤ 255.5², exactly, for 8 lanes. With a correctly rounded square
/// root (SSE `sqrtps` on x86-64) ⌊√t + ½⌋ is exact here: t is a multiple of 1/32, so √t is either exactly a
/// half-integer or at least 6·10⁻⁵ away from one, far more than float's rounding error near 256. Elsewhere a float
/// estimate of √t is corrected by comparing t with (L ± ½)², which float represents exactly in this range.
[[gnu::always_inline]] inline void rounded_sqrt(const F32V& t, F32V& level) {
#if defined(__x86_64__) && defined(__GNUC__)
  using F4 = float __attribute__((vector_size(16)));
  F4 lo, hi;
  simd::split(t, lo, hi);
  simd::join(__builtin_ia32_sqrtps(lo), __builtin_ia32_sqrtps(hi), level);
  level = __builtin_convertvector(__builtin_convertvector(level + 0.5f, I32V), F32V);
#else
  const F32V guard = t > 1e-12f ? t : F32V{} + 1e-12f;
  F32V inv;
  simd::inverse_sqrt<F32V, simd::U32V>(guard, inv);
  level = __builtin_convertvector(__builtin_convertvector(t * inv + 0.5f, I32V), F32V);
  level = (level + 0.5f) * (level + 0.5f) <= t ? level + 1.0f : level;
  level = (level > 0.0f) & ((level - 0.5f) * (level - 0.5f) > t) ? level - 1.0f : level;
#endif
  level = level > 255.0f ? F32V{} + 255.0f : level;
}

/// One output row: `width` levels from three source rows of width + 2 floats (padded to whole vectors).
TMTRACK_SIMD_CLONES void gradient_row(const float* up, const float* mid, const float* down, int width, bool sobel,
                                      std::uint16_t* out) {
  for (int x = 0; x < width; x += 8) {
    F32V ul, ur, ml, mr, dl, dr, uc, dc;
    simd::load(ul, up + x);
    simd::load(ur, up + x + 2);
    simd::load(ml, mid + x);
    simd::load(mr, mid + x + 2);
    simd::load(dl, down + x);
    simd::load(dr, down + x + 2);
    simd::load(uc, up + x + 1);
    simd::load(dc, down + x + 1);
    F32V gx, gy;
    if (sobel) {
      gx = ((ur - ul) + 2.0f * (mr - ml) + (dr - dl)) * 0.25f;
      gy = ((dl - ul) + 2.0f * (dc - uc) + (dr - ur)) * 0.25f;
    } else {
      gx = mr - ml;
      gy = dc - uc;
    }
    F32V level;
    rounded_sqrt((gx * gx + gy * gy) * 0.5f, level);
    const U16H packed = __builtin_convertvector(__builtin_convertvector(level, I32V), U16H);
    if (x + 8 <= width) {
      std::memcpy(out + x, &packed, sizeof packed);  // a fixed size: one vector store
    } else {
      std::memcpy(out + x, &packed, static_cast<std::size_t>(width - x) * sizeof(std::uint16_t));
    }
  }
}

}  // namespace

void gradient_levels(const cv::Mat& src, const cv::Rect& region, GradientOperator op, std::uint16_t* out,
                     std::ptrdiff_t stride) {
  const int w = region.width;
  const auto row_len = static_cast<std::size_t>((w + 7) / 8 * 8 + 8);  // whole vectors, zero padding beyond w + 2
  std::vector<float> buffer(3 * row_len, 0.0f);
  std::array<float*, 3> rows = {buffer.data(), buffer.data() + row_len, buffer.data() + 2 * row_len};
  load_row(src, region.y - 1, region.x, w, rows[0]);
  load_row(src, region.y, region.x, w, rows[1]);
  const bool sobel = op == GradientOperator::sobel;
  for (int y = 0; y < region.height; ++y) {
    load_row(src, region.y + y + 1, region.x, w, rows[2]);
    // level = round(|g| / √2) = round(√((gx² + gy²) / 2)), halves up.
    gradient_row(rows[0], rows[1], rows[2], w, sobel, out + y * stride);
    std::rotate(rows.begin(), rows.begin() + 1, rows.end());
  }
}

}  // namespace tmtrack::detail
