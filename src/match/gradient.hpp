#pragma once
// Internal: the one implementation of the quantised gradient modulus (Eq. (4)–(5)) that both the public
// `gradient_magnitude` and the search engine use, so template and candidates see identical values.

#include <cstddef>
#include <cstdint>

#include <opencv2/core/mat.hpp>

#include "tmtrack/match/ring_criterion.hpp"

namespace tmtrack::detail {

/// Writes round(|g| / √2) for every pixel of `region` of `src` (CV_8UC1 or CV_32FC1) to `out` (row stride `stride`
/// elements). Neighbours come from `src`, clamped to its border (edge pixel repeated).
void gradient_levels(const cv::Mat& src, const cv::Rect& region, GradientOperator op, std::uint16_t* out,
                     std::ptrdiff_t stride);

}  // namespace tmtrack::detail
