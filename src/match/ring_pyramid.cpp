#include "match/ring_pyramid.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

namespace tmtrack {

int RingPyramid::levels(int size) {
  int levels = 0;
  while ((size >> (levels + 1)) >= kMinSize) ++levels;
  return levels;
}

std::vector<MatchResult> RingPyramid::search(RingMatcher& fine_matcher, const cv::Mat& template_patch,
                                             const RingCriterionParams& criterion, const cv::Mat& grey,
                                             const cv::Rect& positions, const SearchOptions& options,
                                             cv::Point hint) {
  const int size = fine_matcher.layout().size();
  const int levels = RingPyramid::levels(size);
  CV_Assert(levels > 0);
  const int f = 1 << levels;
  const int coarse_size = size >> levels;
  if (!coarse_ || coarse_->layout().size() != coarse_size || stale_) {
    coarse_.emplace(coarse_size, criterion);
    cv::Mat coarse_template;
    cv::resize(template_patch, coarse_template, cv::Size(coarse_size + 2, coarse_size + 2), 0, 0, cv::INTER_AREA);
    coarse_->set_template(coarse_template);
    stale_ = false;
  }
  cv::Mat coarse;
  cv::resize(grey, coarse, cv::Size(grey.cols / f, grey.rows / f), 0, 0, cv::INTER_AREA);
  SearchOptions coarse_options;
  coarse_options.strategy = SearchStrategy::exhaustive;
  coarse_options.subpixel = false;
  coarse_options.matches = kCandidates;
  const cv::Rect coarse_positions(positions.x / f, positions.y / f, positions.width / f + 1, positions.height / f + 1);
  std::vector<MatchResult> refined;
  const std::vector<MatchResult> minima =
      coarse_->search_minima(coarse, coarse_positions, coarse_options, cv::Point(hint.x / f, hint.y / f));
  int visited = minima.front().positions;  // the coarse search's, then every refinement's
  for (const MatchResult& m : minima) {
    if (!m.found) continue;
    // The coarse square's centre, at full resolution, and the full-size square there.
    const double cx = f * (m.top_left.x + coarse_size / 2.0), cy = f * (m.top_left.y + coarse_size / 2.0);
    const cv::Point at(static_cast<int>(std::lround(cx - size / 2.0)), static_cast<int>(std::lround(cy - size / 2.0)));
    const int r = f + 1;
    const cv::Rect window = cv::Rect(at.x - r, at.y - r, 2 * r + 1, 2 * r + 1) & positions;
    if (window.empty()) continue;
    SearchOptions fine = options;
    fine.strategy = SearchStrategy::exhaustive;
    fine.matches = 1;
    const MatchResult best = fine_matcher.search(grey, window, fine, at);
    visited += best.positions;
    if (best.found) refined.push_back(best);
  }
  std::sort(refined.begin(), refined.end(), [](const MatchResult& a, const MatchResult& b) { return a.cost < b.cost; });
  std::vector<MatchResult> out;
  for (const MatchResult& m : refined) {
    const bool distinct =
        std::none_of(out.begin(), out.end(), [&](const MatchResult& o) { return same_place(o, m, size); });
    if (distinct) out.push_back(m);
    if (static_cast<int>(out.size()) == options.matches) break;
  }
  if (out.empty()) out.push_back(MatchResult{});
  for (MatchResult& m : out) m.positions = visited;
  return out;
}

}  // namespace tmtrack
