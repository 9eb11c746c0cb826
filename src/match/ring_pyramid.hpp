#pragma once
// Internal: a ring search of a whole image through an image pyramid (`dtm.pyramid`, docs/dtm.md "The whole-frame
// search through a pyramid"): the template and the image reduced by 2^L, the lowest distinct minima there refined at
// full resolution. A full-resolution search of a frame costs frame × template; the reduced one 1/4^L of it.

#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "tmtrack/match/ring_criterion.hpp"
#include "tmtrack/match/ring_matcher.hpp"

namespace tmtrack {

class RingPyramid {
 public:
  /// The smallest template side a level may reduce the template to, and the coarse minima refined.
  static constexpr int kMinSize = 12;
  static constexpr int kCandidates = 8;

  /// The levels L for an N×N template: the most with N/2^L ≥ kMinSize (0: too small for one level).
  [[nodiscard]] static int levels(int size);

  /// The template changed: the reduced one is made again at the next search.
  void invalidate() { stale_ = true; }

  /// `positions` (top-left corners in `grey`) searched for the template of `fine` (`template_patch`, its (N+2)²
  /// CV_32F patch, and `criterion`, its parameters) through `levels(N)` > 0 levels: the ring criterion with the
  /// template reduced by f = 2^L over the image reduced by f gives kCandidates distinct minima; each is refined at
  /// full resolution over the positions within f + 1 pixels of it (with `options`: its bound, its sub-pixel fit),
  /// and the best `options.matches` results pairwise more than N/2 apart are returned, cheapest first (one with
  /// found = false when none is); each result's `positions` counts every position evaluated. The cost is about
  /// 1/f² of the full search plus a few small windows.
  std::vector<MatchResult> search(RingMatcher& fine, const cv::Mat& template_patch,
                                  const RingCriterionParams& criterion, const cv::Mat& grey,
                                  const cv::Rect& positions, const SearchOptions& options, cv::Point hint);

 private:
  std::optional<RingMatcher> coarse_;  // the template reduced
  bool stale_ = true;
};

}  // namespace tmtrack
