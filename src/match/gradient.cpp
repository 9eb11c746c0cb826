#include "match/gradient.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace tmtrack::detail {
namespace {

/// Row `row` of `src` (clamped) as floats, columns region.x − 1 .. region.x + width (clamped), into `dst`.
void load_row(const cv::Mat& src, int row, int x0, int width, float* dst) {
  row = std::clamp(row, 0, src.rows - 1);
  const int last = src.cols - 1;
  if (src.depth() == CV_8U) {
    const std::uint8_t* s = src.ptr<std::uint8_t>(row);
    for (int i = 0; i < width + 2; ++i) dst[i] = s[std::clamp(x0 - 1 + i, 0, last)];
  } else {
    const float* s = src.ptr<float>(row);
    for (int i = 0; i < width + 2; ++i) dst[i] = s[std::clamp(x0 - 1 + i, 0, last)];
  }
}

/// round(|g| / √2), clamped to 255 (reached only for |gx| = |gy| = 255).
inline std::uint16_t level(float gx, float gy, float scale) {
  return static_cast<std::uint16_t>(std::min(std::sqrt(gx * gx + gy * gy) * scale + 0.5f, 255.0f));
}

}  // namespace

void gradient_levels(const cv::Mat& src, const cv::Rect& region, GradientOperator op, std::uint16_t* out,
                     std::ptrdiff_t stride) {
  const int w = region.width;
  const auto row_len = static_cast<std::size_t>(w + 2);
  std::vector<float> buffer(3 * row_len);
  std::array<float*, 3> rows = {buffer.data(), buffer.data() + row_len, buffer.data() + 2 * row_len};
  load_row(src, region.y - 1, region.x, w, rows[0]);
  load_row(src, region.y, region.x, w, rows[1]);
  const float scale = static_cast<float>(1.0 / std::sqrt(2.0));
  for (int y = 0; y < region.height; ++y) {
    load_row(src, region.y + y + 1, region.x, w, rows[2]);
    const float* up = rows[0];
    const float* mid = rows[1];
    const float* down = rows[2];
    std::uint16_t* o = out + y * stride;
    if (op == GradientOperator::central_difference) {
      for (int x = 0; x < w; ++x) {
        const float gx = mid[x + 2] - mid[x];
        const float gy = down[x + 1] - up[x + 1];
        o[x] = level(gx, gy, scale);
      }
    } else {
      for (int x = 0; x < w; ++x) {
        const float gx = ((up[x + 2] - up[x]) + 2.0f * (mid[x + 2] - mid[x]) + (down[x + 2] - down[x])) * 0.25f;
        const float gy = ((down[x] - up[x]) + 2.0f * (down[x + 1] - up[x + 1]) + (down[x + 2] - up[x + 2])) * 0.25f;
        o[x] = level(gx, gy, scale);
      }
    }
    std::rotate(rows.begin(), rows.begin() + 1, rows.end());
  }
}

}  // namespace tmtrack::detail
