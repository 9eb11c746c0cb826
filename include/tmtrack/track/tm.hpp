#pragma once
/// @file
/// `tm`: the papers' "standard template matching" baseline.
///
/// The first-frame template, converted to grey, is matched by `cv::matchTemplate` over the whole frame in every
/// frame and never updated. No prediction, no search window, no loss detection unless `lost_below` is set.
/// Cai et al. 2015 (Section 4.3.2, method M2) and Mishra et al. 2013 (Section III) compare against this.

#include <memory>

#include "tmtrack/core/params.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {

/// The similarity `tm` maximises (names follow OpenCV's `TM_*` modes).
enum class TmMethod {
  ccoeff_normed,  ///< zero-mean normalised cross-correlation (TM_CCOEFF_NORMED), the default
  ccorr_normed,   ///< normalised cross-correlation without mean removal (TM_CCORR_NORMED)
  sqdiff_normed,  ///< normalised squared difference (TM_SQDIFF_NORMED), minimised
};
template <>
std::span<const std::string_view> enum_names<TmMethod>();

/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params tm` prints them).
struct TmParams {
  TmMethod method = TmMethod::ccoeff_normed;
  double lost_below = -1.0;

  void visit(FieldVisitor& v) {
    v.field("method", method, {"Similarity measure. Typical: ccoeff_normed.", "", ""});
    v.field("lost_below", lost_below,
            {"Report `lost` (no box) when the best score falls below this value, in [-1, 1] (score units: 1 = "
             "perfect). -1 disables loss detection, as in the papers' baseline.",
             "", "in [-1, 1]"});
  }
  void validate() const;
};

/// Creates the `tm` tracker.
std::unique_ptr<Tracker> create_tm_tracker(const TmParams& params = {});

}  // namespace tmtrack
