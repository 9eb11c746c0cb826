#pragma once
// Internal: rtm's templates. The template captured last (at init, or by a template correction, Mishra et al. 2013,
// III-B) and the track's first template, the anchor of the scale search (issue 16), each kept as its own copy of
// the pixels, and both resampled and prepared for matching per size (the scale search's sizes recur frame after
// frame until the scale changes).

#include <cstddef>
#include <opencv2/core/mat.hpp>
#include <utility>
#include <vector>

#include "match/prepared_ncc.hpp"
#include "tmtrack/match/ncc.hpp"

namespace tmtrack {

class RtmTemplates {
 public:
  /// A new track: `patch` (copied) is both the captured template and the anchor, correlated in `mode`.
  void start(const cv::Mat& patch, Correlation mode);
  /// A template correction: `patch` (copied) becomes the captured template; the anchor stays the track's first
  /// template, whatever the sizes.
  void recapture(const cv::Mat& patch);

  [[nodiscard]] const cv::Mat& captured() const { return captured_; }
  [[nodiscard]] const cv::Mat& anchor() const { return anchor_; }
  /// True until the first correction of the track: the anchor is then the captured template itself.
  [[nodiscard]] bool anchor_is_captured() const { return anchor_is_captured_; }

  /// The captured template resampled to `size` (area averaging when shrinking, bilinear when enlarging) and
  /// prepared; kept until the next `start` or `recapture`.
  PreparedTemplate& captured_at(cv::Size size) { return scaled(captured_scaled_, captured_, size); }
  /// The anchor, likewise.
  PreparedTemplate& anchor_at(cv::Size size) { return scaled(anchor_scaled_, anchor_, size); }

 private:
  using Cache = std::vector<std::pair<cv::Size, PreparedTemplate>>;
  PreparedTemplate& scaled(Cache& cache, const cv::Mat& source, cv::Size size);

  Correlation mode_ = Correlation::grey;
  cv::Mat captured_;
  cv::Mat anchor_;
  bool anchor_is_captured_ = true;
  Cache captured_scaled_, anchor_scaled_;
};

/// `image` resampled to `size` (area averaging when shrinking, bilinear when enlarging); `image` itself (not a
/// copy) when it already has that size.
cv::Mat resampled(const cv::Mat& image, cv::Size size);

}  // namespace tmtrack
