#pragma once
/// @file
/// Zero-mean normalised cross-correlation and the three measurement schemes of Mishra et al. 2013, Section III:
/// plain NCC in a search window (Eq. 1–3), row-wise resized template matching (III-A, Eq. 5–7, re-derived in
/// docs/ground-plane.md), and three-channel colour correlation with its false-peak diagnostic (III-C, Figure 6).
///
/// Conventions: images are `cv::Mat` of 8-bit (or 32-bit float) pixels, grey (1 channel) or BGR (3 channels) as
/// OpenCV reads them. Response maps are `CV_32F`. A search window is a `cv::Rect` in image pixels; it is clipped to
/// the image.

#include <limits>

#include <opencv2/core/mat.hpp>

#include "tmtrack/camera/ground_plane.hpp"
#include "tmtrack/core/box.hpp"

namespace tmtrack {

/// The correlation a matcher computes.
enum class Correlation {
  grey,    ///< zero-mean NCC of one channel (Eq. 1–3); values in [−1, 1]
  colour,  ///< product of the zero-mean NCC of each of B, G, R, each clamped to ≥ 0 first (III-C); values in [0, 1]
};

/// Zero-mean normalised cross-correlation of `templ` over `image` (Mishra et al. 2013, Eq. (1)–(3)):
///     R(x, y) = Σ T'(x', y') I'(x + x', y + y') / sqrt(Σ T'(x', y')² · Σ I'(x + x', y + y')²),
/// with T' and I' the template and the image window under it, each minus its own mean. Both one channel, the same
/// depth (8U or 32F), `image` at least as large as `templ`. The result is CV_32F of size
/// (image.cols − templ.cols + 1) × (image.rows − templ.rows + 1); element (r, c) is the template placed with its
/// top-left corner on image pixel (c, r). Where the template or the window under it is flat (zero variance) the
/// value is 0. Kernel: `cv::matchTemplate(…, TM_CCOEFF_NORMED)`. Throws `Error` on a contract violation.
cv::Mat ncc_map(const cv::Mat& image, const cv::Mat& templ);

/// Three-channel colour correlation (Mishra et al. 2013, Section III-C): the zero-mean NCC of each channel, each
/// clamped to ≥ 0, multiplied. Clamping is our choice (the paper does not say): a product of two negative
/// correlations would otherwise be a strong positive response to an inverted pattern. A channel whose template is
/// flat (standard deviation below `kFlatChannelStd` grey levels) carries no pattern and would make the product 0
/// everywhere; it is left out, and `channels_used` (when given) receives the number of maps multiplied (0 when
/// every channel is flat: the response is then 0). Both images BGR (3 channels), same depth. Same size convention
/// as `ncc_map`.
cv::Mat colour_ncc_map(const cv::Mat& image, const cv::Mat& templ, int* channels_used = nullptr);

/// Template channels with a standard deviation below this (grey levels of an 8-bit image) count as flat.
inline constexpr double kFlatChannelStd = 0.5;

/// `ncc_map` for `Correlation::grey`, `colour_ncc_map` for `Correlation::colour` (channel counts must be 1 and 3).
cv::Mat correlation_map(const cv::Mat& image, const cv::Mat& templ, Correlation mode, int* channels_used = nullptr);

/// A correlation peak mapped to a confidence in [0, 1] on the scale of one NCC: grey → max(peak, 0); colour → the
/// geometric mean peak^(1/channels) of the clamped per-channel correlations (so the thresholds Ω and μ of template
/// correction mean the same in both modes). `channels` ≤ 0 or a non-finite peak give 0.
double peak_score(double peak, int channels);

/// The best placement of a template in a search window.
struct WindowMatch {
  /// The best placement in image coordinates; its size is the size of the template used there (for resized
  /// matching, the template resized for that row). Invalid (zero size) when nothing could be matched.
  Box box;
  /// The response at the best placement (`Correlation` units). −1 when nothing could be matched.
  double peak = -1.0;
  /// Number of correlation maps multiplied into the response (1 for grey; 0–3 for colour, see `colour_ncc_map`).
  int channels = 1;
  /// Peak mapped to [0, 1] by `peak_score`.
  double score = 0.0;
  /// The response over the window, CV_32F. For `match_in_window`: element (r, c) ↔ template top-left at
  /// window.tl() + (c, r). For `match_resized`: element (r, c) ↔ template left edge at column window.x + c and
  /// bottom edge (exclusive, continuous coordinates) at row window.y + 1 + r; −1 where no template fits.
  cv::Mat response;
  /// The window actually searched (the requested one clipped to the image).
  cv::Rect window;
};

/// Zero-mean NCC (grey or colour) of `templ` over the window `window` of `image` (Mishra et al. 2013, Section III:
/// "the rectangular window in the image centred at the predicted position"). When the clipped window is smaller
/// than the template the result has peak −1 and an invalid box.
WindowMatch match_in_window(const cv::Mat& image, const cv::Rect& window, const cv::Mat& templ, Correlation mode);

/// Options of row-wise resized matching.
struct ResizeOptions {
  /// Rescale the template once every this many candidate rows (Mishra et al. 2013, Section III-A: n = 10 was
  /// found optimal), ≥ 1. 1 = rescale at every row.
  int every_rows = 10;
  /// Candidate rows whose rescaled template would be narrower or lower than this (pixels) are skipped, ≥ 1.
  int min_template_side = 4;
};

/// Row-wise resized template matching (Mishra et al. 2013, Section III-A, Eq. (7)). `templ` was captured with its
/// bottom edge (ground contact, continuous row coordinate = box.y + box.height) at row `template_bottom`. The
/// window is scanned from its bottom: the candidate bottom-edge rows are cut into bands of `every_rows` rows, and in
/// each band the template is rescaled by `camera.scale_between_rows(template_bottom, band centre)` — the size an
/// object on the ground has at that row — and correlated over the placements whose bottom edge lies in the band.
/// The band centre (not its first row) sets the scale: it halves the largest scale error within a band. Bands at or
/// above the horizon are skipped. Throws `Error` when `template_bottom` is not below the horizon, `camera` or
/// `options` are invalid, or on the contract violations of `correlation_map`.
WindowMatch match_resized(const cv::Mat& image, const cv::Rect& window, const cv::Mat& templ, double template_bottom,
                          const GroundCamera& camera, Correlation mode, const ResizeOptions& options = {});

/// The best (maximum) of a response map: location (column, row) and value. Value −∞ for an empty map.
struct Peak {
  cv::Point location{-1, -1};
  double value = -std::numeric_limits<double>::infinity();
};
Peak best_peak(const cv::Mat& response);

/// The false-peak diagnostic of Mishra et al. 2013, Figure 6: the number of local maxima of `response` (CV_32F)
/// above `threshold` that lie outside the neighbourhood of the true peak. A local maximum is an element not smaller
/// than any element within Chebyshev distance `suppression_radius` (≥ 1); the true peak's neighbourhood is the
/// elements within Chebyshev distance `exclusion_radius` (≥ 0) of `true_peak` (response coordinates).
int count_false_peaks(const cv::Mat& response, double threshold, const cv::Point& true_peak, int exclusion_radius,
                      int suppression_radius = 1);

}  // namespace tmtrack
