#include "track/dtm_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include "core/image.hpp"
#include "match/simd.hpp"

namespace tmtrack::dtm_kernels {

cv::Rect working_rect(cv::Size size, double k) {
  return {0, 0, std::max(1, static_cast<int>(std::lround(size.width * k))),
          std::max(1, static_cast<int>(std::lround(size.height * k)))};
}

cv::Mat working_grey(const cv::Mat& frame, const cv::Rect& rect, double k) {
  if (k == 1.0) return to_grey(frame(rect));
  const double reach = std::max(1.0, 1.0 / k) + 2.0;  // the kernel's half-width, and a pixel of rounding each way
  const cv::Rect source = cv::Rect(static_cast<int>(std::floor((rect.x + 0.5) / k - 0.5 - reach)),
                                   static_cast<int>(std::floor((rect.y + 0.5) / k - 0.5 - reach)),
                                   static_cast<int>(std::ceil(rect.width / k + 2.0 * reach)) + 1,
                                   static_cast<int>(std::ceil(rect.height / k + 2.0 * reach)) + 1) &
                          cv::Rect(0, 0, frame.cols, frame.rows);
  return resample(to_grey(frame(source)), rect, k, source.tl());
}

namespace {

/// The bilinear sample of the 8-bit image at (fx, fy), whose pixel and its right and lower neighbours are inside.
/// The scalar twin of sample_inside's lanes (the same operations in the same order, so both give the same value).
[[gnu::always_inline]] inline float bilinear_inside(const uchar* data, std::ptrdiff_t step, float fx, float fy) {
  int xa = static_cast<int>(fx), ya = static_cast<int>(fy);  // ⌊·⌋: truncation, corrected below zero
  xa -= fx < static_cast<float>(xa) ? 1 : 0;
  ya -= fy < static_cast<float>(ya) ? 1 : 0;
  const float wx = fx - static_cast<float>(xa), wy = fy - static_cast<float>(ya);
  const uchar* r0 = data + ya * step + xa;
  const uchar* r1 = r0 + step;
  const float top = static_cast<float>(r0[0]) + wx * static_cast<float>(r0[1] - r0[0]);
  const float bottom = static_cast<float>(r1[0]) + wx * static_cast<float>(r1[1] - r1[0]);
  return top + wy * (bottom - top);
}

/// The pixel at `p` (low byte) and its right neighbour (high byte): the compiler makes it one 16-bit load.
[[gnu::always_inline]] inline std::int32_t pixel_pair(const uchar* p) {
  return static_cast<std::int32_t>(p[0]) | static_cast<std::int32_t>(p[1]) << 8;
}

/// Σx, Σx² and Σxy, with x = b[i] − 128 and y = a[i] − 128 over i < n, into sums[0 … 3): 8-bit values held as
/// floats, centred (the moments do not depend on the origin, and centred lanes keep their sums of a few hundred
/// squares exact to 1e-7). Eight lanes at a time in float, the lanes' totals in double; one running double sum is
/// a chain of dependent additions several times slower.
TMTRACK_SIMD_CLONES void disc_sums_impl(const float* a, const float* b, std::size_t n, double* sums) {
  using F8 = simd::Lanes<16>::F32;
  constexpr std::size_t kLanes = 8;
  const F8 origin = F8{} + static_cast<float>(kSumOrigin);
  F8 sx{}, sxx{}, sxy{};
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    F8 x, y;
    simd::load(x, b + i);
    simd::load(y, a + i);
    x -= origin;
    y -= origin;
    sx += x;
    sxx += x * x;
    sxy += x * y;
  }
  double tx = 0.0, txx = 0.0, txy = 0.0;
  for (std::size_t k = 0; k < kLanes; ++k) {
    tx += sx[k];
    txx += sxx[k];
    txy += sxy[k];
  }
  for (; i < n; ++i) {
    const double x = b[i] - kSumOrigin, y = a[i] - kSumOrigin;
    tx += x;
    txx += x * x;
    txy += x * y;
  }
  sums[0] = tx;
  sums[1] = txx;
  sums[2] = txy;
}

/// Eight points of sample_inside: their pixels' offsets in the image and their bilinear weights.
struct SampleLanes {
  simd::I32V at;
  simd::F32V wx, wy;
};
[[gnu::always_inline]] inline SampleLanes sample_lanes(std::ptrdiff_t step, float cx, float cy, float c, float s,
                                                       const float* dx, const float* dy) {
  using simd::F32V;
  using simd::I32V;
  F32V vdx, vdy;
  simd::load(vdx, dx);
  simd::load(vdy, dy);
  const F32V fx = cx + c * vdx + s * vdy, fy = cy - s * vdx + c * vdy;
  I32V xa = __builtin_convertvector(fx, I32V), ya = __builtin_convertvector(fy, I32V);
  xa += fx < __builtin_convertvector(xa, F32V);  // a true comparison is −1: ⌊·⌋ below zero
  ya += fy < __builtin_convertvector(ya, F32V);
  return {ya * static_cast<std::int32_t>(step) + xa, fx - __builtin_convertvector(xa, F32V),
          fy - __builtin_convertvector(ya, F32V)};
}
/// The bilinear values of eight points from their pixels and right neighbours in the row (p0) and the row below
/// (p1), each lane the pixel in its low byte and the neighbour in the next (higher bytes ignored), into out[0 … 8):
/// the arithmetic of bilinear_inside, lane by lane. (Vectors by reference: the ABI must not depend on the
/// instruction set.)
[[gnu::always_inline]] inline void bilinear_lanes(const simd::I32V& p0, const simd::I32V& p1, const SampleLanes& l,
                                                  float* out) {
  using simd::F32V;
  using simd::I32V;
  const I32V a0 = p0 & 0xff, b0 = (p0 >> 8) & 0xff, a1 = p1 & 0xff, b1 = (p1 >> 8) & 0xff;
  const F32V top = __builtin_convertvector(a0, F32V) + l.wx * __builtin_convertvector(b0 - a0, F32V);
  const F32V bottom = __builtin_convertvector(a1, F32V) + l.wx * __builtin_convertvector(b1 - a1, F32V);
  const F32V v = top + l.wy * (bottom - top);
  std::memcpy(out, &v, sizeof v);
}

/// Bilinear samples of the 8-bit image at `data` (row step `step`) at the points (cx + c·dx_i + s·dy_i,
/// cy − s·dx_i + c·dy_i), i < count, into `out`; every point's pixel and its right and lower neighbours must be
/// inside the image, and two bytes more to the right of each (the AVX2 version reads four bytes at a time; the
/// callers keep a margin of two pixels). Eight points at a time (the verification samples ~10 000 points per
/// frame, and scalar reads were most of its cost). Portably, a pixel and its right neighbour are read as one
/// 16-bit value and the lanes built in registers (scalar stores reloaded as one vector would stall on store
/// forwarding); with AVX2, by two gathers. The arithmetic is bilinear_inside's, lane by lane, so the samples do
/// not depend on the instruction set.
TMTRACK_SIMD_DEFAULT void sample_inside_impl(const uchar* data, std::ptrdiff_t step, float cx, float cy, float c, float s,
                                        const float* dx, const float* dy, std::size_t count, float* out) {
  std::size_t i = 0;
  for (; i + 8 <= count; i += 8) {
    const SampleLanes l = sample_lanes(step, cx, cy, c, s, dx + i, dy + i);
    const simd::I32V& at = l.at;
    const std::ptrdiff_t st = step;
    const simd::I32V p0 = {pixel_pair(data + at[0]), pixel_pair(data + at[1]), pixel_pair(data + at[2]),
                           pixel_pair(data + at[3]), pixel_pair(data + at[4]), pixel_pair(data + at[5]),
                           pixel_pair(data + at[6]), pixel_pair(data + at[7])};
    const simd::I32V p1 = {pixel_pair(data + at[0] + st), pixel_pair(data + at[1] + st), pixel_pair(data + at[2] + st),
                           pixel_pair(data + at[3] + st), pixel_pair(data + at[4] + st), pixel_pair(data + at[5] + st),
                           pixel_pair(data + at[6] + st), pixel_pair(data + at[7] + st)};
    bilinear_lanes(p0, p1, l, out + i);
  }
  for (; i < count; ++i) out[i] = bilinear_inside(data, step, cx + c * dx[i] + s * dy[i], cy - s * dx[i] + c * dy[i]);
}
#if TMTRACK_SIMD_DISPATCH
#if defined(__clang__)
// Clang does not count the dispatcher's call as a use of this version (and rejects `maybe_unused` on it).
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wunused-function"
#endif
TMTRACK_SIMD_AVX2 void sample_inside_impl(const uchar* data, std::ptrdiff_t step, float cx, float cy, float c, float s,
                                     const float* dx, const float* dy, std::size_t count, float* out) {
  std::size_t i = 0;
  const auto* row0 = reinterpret_cast<const int*>(data);
  const auto* row1 = reinterpret_cast<const int*>(data + step);
  for (; i + 8 <= count; i += 8) {
    const SampleLanes l = sample_lanes(step, cx, cy, c, s, dx + i, dy + i);
    const auto at = reinterpret_cast<__m256i>(l.at);
    const auto p0 = reinterpret_cast<simd::I32V>(_mm256_i32gather_epi32(row0, at, 1));
    const auto p1 = reinterpret_cast<simd::I32V>(_mm256_i32gather_epi32(row1, at, 1));
    bilinear_lanes(p0, p1, l, out + i);
  }
  for (; i < count; ++i) out[i] = bilinear_inside(data, step, cx + c * dx[i] + s * dy[i], cy - s * dx[i] + c * dy[i]);
}
#if defined(__clang__)
#pragma clang diagnostic pop
#endif
#endif

/// out[i] = p[index[i]], i < n: a disc's pixels gathered from its square.
TMTRACK_SIMD_CLONES void gather_impl(const float* __restrict p, const int* __restrict index, std::size_t n,
                                float* __restrict out) {
  for (std::size_t i = 0; i < n; ++i) out[i] = p[index[i]];
}

/// The size×size square of the (size+2)² float template `t` turned about its centre by (c, s) = (cos, sin) of the
/// angle, bilinearly, rounded to 8 bits into `out` (row step `out_step`); `index`, `wxs`, `wys`: size floats of
/// scratch. The sample coordinates are clamped a thousandth short of the last pixel, so every tap and the next
/// stay inside with no integer clamp (at the clamped edge the sample is the edge pixel to a thousandth of a grey
/// level).
TMTRACK_SIMD_CLONES void turn_square_impl(const float* __restrict t, int size, float c, float s, int* __restrict index,
                                     float* __restrict wxs, float* __restrict wys, uchar* out,
                                     std::ptrdiff_t out_step) {
  const auto centre = static_cast<float>((size + 1) / 2.0);  // the square's centre in the (N+2)² template
  const auto half = static_cast<float>((size - 1) / 2.0);
  const float inner_last = static_cast<float>(size + 1) - 1e-3f;
  const int row = size + 2;
  for (int y = 0; y < size; ++y, out += out_step) {
    const float dy = static_cast<float>(y) - half;
    // Row by row: the sample coordinates first, then the four reads of each.
    for (int x = 0; x < size; ++x) {
      const float dx = static_cast<float>(x) - half;
      const float fx = std::clamp(centre + c * dx - s * dy, 0.0f, inner_last);
      const float fy = std::clamp(centre + s * dx + c * dy, 0.0f, inner_last);
      const int xa = static_cast<int>(fx), ya = static_cast<int>(fy);
      index[x] = ya * row + xa;
      wxs[x] = fx - static_cast<float>(xa);
      wys[x] = fy - static_cast<float>(ya);
    }
    for (int x = 0; x < size; ++x) {
      const int at = index[x];
      const float wx = wxs[x];
      const float top = t[at] + wx * (t[at + 1] - t[at]), bottom = t[at + row] + wx * (t[at + row + 1] - t[at + row]);
      const float v = top + wys[x] * (bottom - top);
      out[x] = static_cast<uchar>(std::clamp(v + 0.5f, 0.0f, 255.0f));  // rounded, as saturate_cast
    }
  }
}

/// residual[i] = ((t[i] − ma)·ia − (q[i] − mb)·ib)², i < n: template and patch each standardised.
TMTRACK_SIMD_CLONES void squared_residuals_impl(const float* __restrict t, const float* __restrict q, std::size_t n,
                                           float ma, float ia, float mb, float ib, float* __restrict residual) {
  for (std::size_t i = 0; i < n; ++i) {
    const float d = (t[i] - ma) * ia - (q[i] - mb) * ib;
    residual[i] = d * d;
  }
}

/// t[i] = keep·t[i] + take·q[i] where residual[i] ≤ limit, i < n (elsewhere t[i] is kept).
TMTRACK_SIMD_CLONES void blend_inliers_impl(float* __restrict t, const float* __restrict q,
                                       const float* __restrict residual, std::size_t n, float keep, float take,
                                       float limit) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {  // written in lanes: GCC keeps the scalar loop's select as a branch
    simd::F32V vt, vq, vr;
    simd::load(vt, t + i);
    simd::load(vq, q + i);
    simd::load(vr, residual + i);
    const simd::F32V blended = keep * vt + take * vq;
    const simd::F32V v = vr <= limit ? blended : vt;
    std::memcpy(t + i, &v, sizeof v);
  }
  for (; i < n; ++i) {
    const float blended = keep * t[i] + take * q[i];
    t[i] = residual[i] <= limit ? blended : t[i];
  }
}

}  // namespace

// The entry points: each calls the variant the loader picked for this machine.
void disc_sums(const float* a, const float* b, std::size_t n, double* sums) { disc_sums_impl(a, b, n, sums); }
void sample_inside(const std::uint8_t* data, std::ptrdiff_t step, float cx, float cy, float c, float s,
                   const float* dx, const float* dy, std::size_t count, float* out) {
  sample_inside_impl(data, step, cx, cy, c, s, dx, dy, count, out);
}
void gather(const float* p, const int* index, std::size_t n, float* out) { gather_impl(p, index, n, out); }
void turn_square(const float* t, int size, float c, float s, int* index, float* wxs, float* wys, std::uint8_t* out,
                 std::ptrdiff_t out_step) {
  turn_square_impl(t, size, c, s, index, wxs, wys, out, out_step);
}
void squared_residuals(const float* t, const float* q, std::size_t n, float ma, float ia, float mb, float ib,
                       float* residual) {
  squared_residuals_impl(t, q, n, ma, ia, mb, ib, residual);
}
void blend_inliers(float* t, const float* q, const float* residual, std::size_t n, float keep, float take,
                   float limit) {
  blend_inliers_impl(t, q, residual, n, keep, take, limit);
}

}  // namespace tmtrack::dtm_kernels
