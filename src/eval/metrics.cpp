#include "tmtrack/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace tmtrack {

double centre_error(const Box& a, const Box& b) { return distance(a.centre(), b.centre()); }

double normalised_centre_error(const Box& result, const Box& truth) {
  const Point r = result.centre();
  const Point t = truth.centre();
  return std::hypot((r.x - t.x) / truth.width, (r.y - t.y) / truth.height);
}

double success_threshold(std::size_t i) { return static_cast<double>(i) * 0.05; }
double precision_threshold(std::size_t i) { return static_cast<double>(i); }

void OnePassAccumulator::add(const std::optional<Box>& result, const std::optional<Box>& truth) {
  if (!truth || !truth->valid()) return;
  ++frames_;
  if (!result || !result->valid()) return;  // IoU 0, error +inf: fails every threshold
  const double overlap = iou(*result, *truth);
  const double error = centre_error(*result, *truth);
  const double normalised = normalised_centre_error(*result, *truth);
  iou_sum_ += overlap;
  for (std::size_t i = 0; i < kSuccessPoints; ++i) success_[i] += overlap > success_threshold(i) ? 1 : 0;
  for (std::size_t i = 0; i < kPrecisionPoints; ++i) precision_[i] += error <= precision_threshold(i) ? 1 : 0;
  for (std::size_t i = 0; i < kNormPrecisionPoints; ++i) {
    normalised_[i] += normalised <= static_cast<double>(i) * 0.01 ? 1 : 0;
  }
}

OnePassScores OnePassAccumulator::scores() const {
  OnePassScores s;
  s.frames_scored = frames_;
  if (frames_ == 0) return s;
  const auto n = static_cast<double>(frames_);
  for (std::size_t i = 0; i < kSuccessPoints; ++i) s.success[i] = static_cast<double>(success_[i]) / n;
  for (std::size_t i = 0; i < kPrecisionPoints; ++i) s.precision[i] = static_cast<double>(precision_[i]) / n;
  for (std::size_t i = 0; i < kNormPrecisionPoints; ++i) {
    s.normalised_precision[i] = static_cast<double>(normalised_[i]) / n;
  }
  s.auc = std::accumulate(s.success.begin(), s.success.end(), 0.0) / static_cast<double>(kSuccessPoints);
  s.precision20 = s.precision[20];
  s.normalised_precision_auc = std::accumulate(s.normalised_precision.begin(), s.normalised_precision.end(), 0.0) /
                               static_cast<double>(kNormPrecisionPoints);
  s.mean_iou = iou_sum_ / n;
  return s;
}

OnePassScores score_one_pass(const std::vector<std::optional<Box>>& results,
                             const std::vector<std::optional<Box>>& truth) {
  OnePassAccumulator acc;
  for (std::size_t i = 0; i < truth.size(); ++i) acc.add(i < results.size() ? results[i] : std::nullopt, truth[i]);
  return acc.scores();
}

}  // namespace tmtrack

namespace tmtrack {

double DetectionScores::recall() const {
  return frames_scored == 0 ? 0.0 : static_cast<double>(frames_found) / static_cast<double>(frames_scored);
}

double DetectionScores::precision() const {
  const std::size_t all = on_target + false_detections;
  return all == 0 ? 1.0 : static_cast<double>(on_target) / static_cast<double>(all);
}

DetectionScores score_detections(const std::vector<std::vector<Box>>& detections,
                                 const std::vector<std::optional<Box>>& truth, double min_iou) {
  DetectionScores s;
  const std::size_t n = std::min(detections.size(), truth.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!truth[i] || !truth[i]->valid()) continue;
    ++s.frames_scored;
    bool found = false;
    for (const Box& d : detections[i]) {
      if (iou(d, *truth[i]) >= min_iou) {
        ++s.on_target;
        found = true;
      } else {
        ++s.false_detections;
      }
    }
    s.frames_found += found ? 1 : 0;
  }
  return s;
}

}  // namespace tmtrack
