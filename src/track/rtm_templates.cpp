#include "track/rtm_templates.hpp"

#include <opencv2/imgproc.hpp>

namespace tmtrack {

namespace {

/// Resampled templates kept per source (the captured one, the anchor): the scale search's three sizes and the
/// working size.
constexpr std::size_t kScaledTemplatesKept = 8;

}  // namespace

cv::Mat resampled(const cv::Mat& image, cv::Size size) {
  if (size == image.size()) return image;
  cv::Mat out;
  const bool shrink = size.area() < image.size().area();
  cv::resize(image, out, size, 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

void RtmTemplates::start(const cv::Mat& patch, Correlation mode) {
  mode_ = mode;
  captured_ = patch.clone();
  anchor_ = captured_;  // shared until a correction, which gives captured_ a buffer of its own
  anchor_is_captured_ = true;
  captured_scaled_.clear();
  anchor_scaled_.clear();
}

void RtmTemplates::recapture(const cv::Mat& patch) {
  // A new buffer, never the old one's (copyTo would rewrite it in place at the same size, and with it the anchor).
  captured_ = patch.clone();
  anchor_is_captured_ = false;
  captured_scaled_.clear();
}

PreparedTemplate& RtmTemplates::scaled(Cache& cache, const cv::Mat& source, cv::Size size) {
  for (auto& [s, prepared] : cache) {
    if (s == size) return prepared;
  }
  if (cache.size() >= kScaledTemplatesKept) cache.erase(cache.begin());
  cache.emplace_back(size, PreparedTemplate(resampled(source, size), mode_));
  return cache.back().second;
}

}  // namespace tmtrack
