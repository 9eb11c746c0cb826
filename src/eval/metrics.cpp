#include "tmtrack/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace tmtrack {

double iou(const Box& a, const Box& b) {
  if (!a.valid() || !b.valid()) return 0.0;
  const double ix = std::min(a.x + a.width, b.x + b.width) - std::max(a.x, b.x);
  const double iy = std::min(a.y + a.height, b.y + b.height) - std::max(a.y, b.y);
  if (ix <= 0.0 || iy <= 0.0) return 0.0;
  const double inter = ix * iy;
  return inter / (a.area() + b.area() - inter);
}

double centre_error(const Box& a, const Box& b) { return distance(a.centre(), b.centre()); }

double normalised_centre_error(const Box& result, const Box& truth) {
  const Point r = result.centre();
  const Point t = truth.centre();
  return std::hypot((r.x - t.x) / truth.width, (r.y - t.y) / truth.height);
}

double success_threshold(std::size_t i) { return static_cast<double>(i) * 0.05; }
double precision_threshold(std::size_t i) { return static_cast<double>(i); }

FrameScores score_frames(const std::vector<std::optional<Box>>& results,
                         const std::vector<std::optional<Box>>& truth) {
  FrameScores s;
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!truth[i] || !truth[i]->valid()) continue;
    const std::optional<Box>& r = i < results.size() ? results[i] : std::nullopt;
    if (r && r->valid()) {
      s.iou.push_back(iou(*r, *truth[i]));
      s.centre_error.push_back(centre_error(*r, *truth[i]));
      s.normalised_error.push_back(normalised_centre_error(*r, *truth[i]));
    } else {
      s.iou.push_back(0.0);
      s.centre_error.push_back(inf);
      s.normalised_error.push_back(inf);
    }
  }
  return s;
}

OnePassScores summarise(const FrameScores& frames) {
  OnePassScores s;
  s.frames_scored = frames.iou.size();
  if (s.frames_scored == 0) return s;
  const auto n = static_cast<double>(s.frames_scored);
  const auto fraction = [n](const std::vector<double>& values, auto pred) {
    return static_cast<double>(std::count_if(values.begin(), values.end(), pred)) / n;
  };
  for (std::size_t i = 0; i < kSuccessPoints; ++i) {
    const double t = success_threshold(i);
    s.success[i] = fraction(frames.iou, [t](double v) { return v > t; });
  }
  for (std::size_t i = 0; i < kPrecisionPoints; ++i) {
    const double t = precision_threshold(i);
    s.precision[i] = fraction(frames.centre_error, [t](double v) { return v <= t; });
  }
  for (std::size_t i = 0; i < kNormPrecisionPoints; ++i) {
    const double t = static_cast<double>(i) * 0.01;
    s.normalised_precision[i] = fraction(frames.normalised_error, [t](double v) { return v <= t; });
  }
  s.auc = std::accumulate(s.success.begin(), s.success.end(), 0.0) / static_cast<double>(kSuccessPoints);
  s.precision20 = s.precision[20];
  s.normalised_precision_auc =
      std::accumulate(s.normalised_precision.begin(), s.normalised_precision.end(), 0.0) /
      static_cast<double>(kNormPrecisionPoints);
  s.mean_iou = std::accumulate(frames.iou.begin(), frames.iou.end(), 0.0) / n;
  return s;
}

OnePassScores score_one_pass(const std::vector<std::optional<Box>>& results,
                             const std::vector<std::optional<Box>>& truth) {
  return summarise(score_frames(results, truth));
}

}  // namespace tmtrack
