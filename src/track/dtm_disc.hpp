#pragma once
// Internal: how `dtm` (src/track/dtm.cpp) compares a match with its template. The match is sampled turned back to the
// template's orientation at the template's disc pixels (the inscribed disc of the ring layout: what a rotation keeps
// inside the square), and compared by ZNCC: u = 1 − ZNCC, 0 for the same patch up to gain and offset.

#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

#include "tmtrack/match/ring_criterion.hpp"
#include "tmtrack/match/ring_matcher.hpp"
#include "track/dtm_kernels.hpp"

namespace tmtrack::dtm_disc {

using dtm_kernels::Disc;
using dtm_kernels::Reference;

/// Means, variances and covariance of a reference (a) and an aligned sample (b) over the disc.
struct Moments {
  double mean_a = 0.0, mean_b = 0.0, var_a = 0.0, var_b = 0.0, cov = 0.0;
};

/// The moments of several samples (of one size) against one reference (the reference's sums taken once).
template <std::size_t S>
[[nodiscard]] std::array<Moments, S> moments(const Reference& reference, const std::array<const Disc*, S>& samples) {
  const std::size_t count = samples[0]->size();
  const auto sw = static_cast<double>(count);
  const double ma = reference.sx / sw;  // the reference's centred mean
  std::array<Moments, S> out;
  for (std::size_t j = 0; j < S; ++j) {
    std::array<double, 3> v{};
    dtm_kernels::disc_sums(reference.disc.data(), samples[j]->data(), count, v.data());
    const double mb = v[0] / sw;
    Moments& m = out[j];
    m.mean_a = ma + dtm_kernels::kSumOrigin;
    m.mean_b = mb + dtm_kernels::kSumOrigin;
    m.var_a = reference.sxx / sw - ma * ma;
    m.var_b = v[1] / sw - mb * mb;
    m.cov = v[2] / sw - ma * mb;
  }
  return out;
}
[[nodiscard]] inline Moments moments(const Reference& reference, const Disc& sample) {
  return moments<1>(reference, {&sample})[0];
}

/// u = 1 − ZNCC from the moments: 0 = the same up to gain and offset, 1 when either side is flat.
[[nodiscard]] inline double disagreement(const Moments& m) {
  const double floor = kRingMinContrast * kRingMinContrast;
  if (!(m.var_a > floor && m.var_b > floor)) return 1.0;
  return 1.0 - m.cov / std::sqrt(m.var_a * m.var_b);
}
[[nodiscard]] inline double disagreement(const Reference& reference, const Disc& sample) {
  return disagreement(moments(reference, sample));
}

/// Where a template of N×N pixels is sampled: its disc pixels (layout order) and the (N+2)² patch's pixels (row
/// order, the template's margin included), as offsets from the square's centre.
class Geometry {
 public:
  Geometry() = default;
  Geometry(int size, const RingLayout& layout);

  /// The frame around the sub-pixel match turned by −`angle` degrees and scaled by `zoom`, sampled bilinearly (the
  /// frame's edge repeated) at the disc pixels: the disc of `turned_patch` without the rest of the square.
  void sample_disc(const cv::Mat& grey, const MatchResult& match, double angle, double zoom, Disc& out) const;
  /// The frame around the sub-pixel match turned by −`angle` degrees and scaled by `zoom`, as an (N+2)×(N+2)
  /// CV_32F patch like the template, its pixel-index centre on the match.
  [[nodiscard]] cv::Mat turned_patch(const cv::Mat& grey, const MatchResult& match, double angle, double zoom) const;
  /// The disc pixels of an (N+2)×(N+2) CV_32F patch like the template, in layout order.
  [[nodiscard]] Disc disc_of(const cv::Mat& patch) const;

 private:
  void sample_points(const cv::Mat& grey, const MatchResult& match, double angle, double zoom,
                     const std::vector<float>& dxs, const std::vector<float>& dys, float* out) const;

  int size_ = 0;
  std::vector<int> disc_index_;               // the disc pixels' element indices in an (N+2)² patch
  std::vector<float> disc_dx_, disc_dy_;      // their offsets from the square's centre (layout order)
  std::vector<float> square_dx_, square_dy_;  // the (N+2)² patch's pixels' offsets from its centre (row order)
};

}  // namespace tmtrack::dtm_disc
