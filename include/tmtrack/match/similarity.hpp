#pragma once
/// @file
/// Correlation-based similarity functions between two equally sized single-channel patches (Cai et al. 2015,
/// Section 1 and Section 2.1): SAD, SSD, ZNCC and the paper's normalised SAD (NSAD, Eq. (1)).
///
/// Inputs are `cv::Mat` of type CV_8UC1, CV_32FC1 or CV_64FC1 (the two may differ in type), of the same non-zero
/// size. Anything else throws `tmtrack::Error`. Sums are accumulated in double.

#include <opencv2/core/mat.hpp>

namespace tmtrack {

/// Sum of absolute differences Σ |A − B|. A cost: 0 for identical patches.
double sad(const cv::Mat& a, const cv::Mat& b);

/// Sum of squared differences Σ (A − B)². A cost: 0 for identical patches.
double ssd(const cv::Mat& a, const cv::Mat& b);

/// Zero-mean normalised cross-correlation Σ (A − A_m)(B − B_m) / √(Σ (A − A_m)² · Σ (B − B_m)²), in [−1, 1].
/// A similarity: 1 for B = g·A + o with g > 0. When either patch is flat (zero variance) the correlation is
/// undefined and 0 is returned (no evidence either way), like OpenCV's TM_CCOEFF_NORMED on a flat region.
double zncc(const cv::Mat& a, const cv::Mat& b);

/// The denominator NSAD uses where the paper's max(A, B) is 0: both pixels are black, and the term still counts
/// its mean difference |B_m − A_m| with the weight of one grey level instead of dividing by zero or being dropped.
inline constexpr double kNsadMinDenominator = 1.0;

/// Normalised SAD, Cai et al. 2015, Eq. (1):
///     d(A, B) = Σ |(A(x,y) − A_m) − (B(x,y) − B_m)| / max(A(x,y), B(x,y), 1)
/// with A_m, B_m the patch means. A cost: 0 when B = A + o for any offset o. Intensities are non-negative
/// (grey levels); max(A, B) = 0 happens only when both pixels are 0, and then the denominator is
/// `kNsadMinDenominator` (one grey level), so the function is finite for every input and unchanged elsewhere.
double nsad(const cv::Mat& a, const cv::Mat& b);

}  // namespace tmtrack
