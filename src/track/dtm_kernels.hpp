#pragma once
// Internal: the per-pixel kernels of `dtm` (src/track/dtm.cpp): the working image, the disc's samples and sums, the
// template's turn and the robust update's loops. Each is compiled for AVX2 and the x86-64 baseline (src/match/simd.hpp)
// and gives the same values on both.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace tmtrack::dtm_kernels {

/// The whole working image for a frame of `size` resampled by `k` (at least one pixel each way).
cv::Rect working_rect(cv::Size size, double k);

/// The part `rect` of the working image — the frame resampled by `k` (working pixels per frame pixel), pixel
/// centres aligned: working pixel x covers frame position (x + ½)/k − ½ — in grey (`resample`: bilinear when
/// enlarging, a tent as wide as a working pixel when reducing, so the working image does not alias). With k = 1
/// it is to_grey of the frame's part.
cv::Mat working_grey(const cv::Mat& frame, const cv::Rect& rect, double k);

/// Grey values at the template's disc pixels, in the ring layout's order.
using Disc = std::vector<float>;

/// The origin disc_sums measures values from.
constexpr double kSumOrigin = 128.0;

/// Σx, Σx² and Σxy, with x = b[i] − 128 and y = a[i] − 128 over i < n, into sums[0 … 3): 8-bit values held as
/// floats, centred (the moments do not depend on the origin, and centred lanes keep their sums of a few hundred
/// squares exact to 1e-7). Eight lanes at a time in float, the lanes' totals in double; one running double sum is
/// a chain of dependent additions several times slower.
void disc_sums(const float* a, const float* b, std::size_t n, double* sums);

/// A disc the samples are compared with (a template's), with its own sums (disc_sums) taken once.
struct Reference {
  Disc disc;
  double sx = 0.0, sxx = 0.0;  // Σ(v − 128) and Σ(v − 128)²
  /// After `disc` changes.
  void update() {
    std::array<double, 3> sums{};
    disc_sums(disc.data(), disc.data(), disc.size(), sums.data());
    sx = sums[0];
    sxx = sums[1];
  }
};

/// Bilinear samples of the 8-bit image at `data` (row step `step`) at the points (cx + c·dx_i + s·dy_i,
/// cy − s·dx_i + c·dy_i), i < count, into `out`; every point's pixel and its right and lower neighbours must be
/// inside the image, and two bytes more to the right of each (the AVX2 version reads four bytes at a time; the
/// callers keep a margin of two pixels). Eight points at a time (the verification samples ~10 000 points per
/// frame, and scalar reads were most of its cost). Portably, a pixel and its right neighbour are read as one
/// 16-bit value and the lanes built in registers (scalar stores reloaded as one vector would stall on store
/// forwarding); with AVX2, by two gathers. The arithmetic is bilinear_inside's, lane by lane, so the samples do
/// not depend on the instruction set.
void sample_inside(const std::uint8_t* data, std::ptrdiff_t step, float cx, float cy, float c, float s,
                   const float* dx, const float* dy, std::size_t count, float* out);

/// out[i] = p[index[i]], i < n: a disc's pixels gathered from its square.
void gather(const float* p, const int* index, std::size_t n, float* out);

/// The size×size square of the (size+2)² float template `t` turned about its centre by (c, s) = (cos, sin) of the
/// angle, bilinearly, rounded to 8 bits into `out` (row step `out_step`); `index`, `wxs`, `wys`: size floats of
/// scratch. The sample coordinates are clamped a thousandth short of the last pixel, so every tap and the next
/// stay inside with no integer clamp (at the clamped edge the sample is the edge pixel to a thousandth of a grey
/// level).
void turn_square(const float* t, int size, float c, float s, int* index, float* wxs, float* wys,
                 std::uint8_t* out, std::ptrdiff_t out_step);

/// residual[i] = ((t[i] − ma)·ia − (q[i] − mb)·ib)², i < n: template and patch each standardised.
void squared_residuals(const float* t, const float* q, std::size_t n, float ma, float ia, float mb, float ib,
                       float* residual);

/// t[i] = keep·t[i] + take·q[i] where residual[i] ≤ limit, i < n (elsewhere t[i] is kept).
void blend_inliers(float* t, const float* q, const float* residual, std::size_t n, float keep, float take,
                   float limit);

}  // namespace tmtrack::dtm_kernels
