#include "tmtrack/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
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

namespace tmtrack {

LongTermSequence::LongTermSequence(const std::vector<ClaimFrame>& frames) {
  std::vector<std::pair<double, double>> predictions;  // score, IoU
  for (const ClaimFrame& f : frames) {
    visible_ += f.visible() ? 1 : 0;
    if (!f.claimed) continue;
    predictions.emplace_back(std::isnan(f.score) ? 1.0 : f.score, f.visible() ? f.overlap : 0.0);
  }
  std::sort(predictions.begin(), predictions.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  scores_.reserve(predictions.size());
  iou_prefix_.reserve(predictions.size() + 1);
  iou_prefix_.push_back(0.0);
  for (const auto& [score, overlap] : predictions) {
    scores_.push_back(score);
    iou_prefix_.push_back(iou_prefix_.back() + overlap);
    if (thresholds_.empty() || thresholds_.back() != score) thresholds_.push_back(score);
  }
}

LongTermPoint LongTermSequence::at(double threshold) const {
  LongTermPoint p;
  p.threshold = threshold;
  // scores_ is descending: the predictions with score >= threshold are its first k.
  const auto k = static_cast<std::size_t>(
      std::upper_bound(scores_.begin(), scores_.end(), threshold, std::greater<>()) - scores_.begin());
  if (k == 0) return p;  // no prediction passes: Pr 1, Re 0 (the VOT toolkit's convention)
  p.precision = iou_prefix_[k] / static_cast<double>(k);
  p.recall = visible_ ? iou_prefix_[k] / static_cast<double>(visible_) : 0.0;
  p.f = p.precision + p.recall > 0.0 ? 2.0 * p.precision * p.recall / (p.precision + p.recall) : 0.0;
  return p;
}

LongTermScores long_term_scores(const std::vector<const LongTermSequence*>& sequences) {
  std::vector<const LongTermSequence*> used;
  std::vector<double> thresholds;
  for (const auto* s : sequences) {
    if (!s || s->visible() == 0) continue;
    used.push_back(s);
    thresholds.insert(thresholds.end(), s->thresholds().begin(), s->thresholds().end());
  }
  std::sort(thresholds.begin(), thresholds.end(), std::greater<>());
  thresholds.erase(std::unique(thresholds.begin(), thresholds.end()), thresholds.end());
  LongTermScores out;
  out.curve.reserve(thresholds.size());
  for (const double t : thresholds) {
    LongTermPoint p;
    p.threshold = t;
    p.precision = 0.0;
    for (const auto* s : used) {
      const LongTermPoint q = s->at(t);
      p.precision += q.precision;
      p.recall += q.recall;
    }
    p.precision /= static_cast<double>(used.size());
    p.recall /= static_cast<double>(used.size());
    p.f = p.precision + p.recall > 0.0 ? 2.0 * p.precision * p.recall / (p.precision + p.recall) : 0.0;
    if (p.f > out.best.f) out.best = p;  // strictly greater: among ties the highest threshold stays
    out.curve.push_back(p);
  }
  return out;
}

double ClaimScores::false_claim_rate() const {
  return claimed ? static_cast<double>(false_claims) / static_cast<double>(claimed)
                 : std::numeric_limits<double>::quiet_NaN();
}

double ClaimScores::missed_rate() const {
  return unclaimed ? static_cast<double>(missed) / static_cast<double>(unclaimed)
                   : std::numeric_limits<double>::quiet_NaN();
}

void ClaimScores::add(const ClaimScores& o) {
  frames += o.frames;
  visible += o.visible;
  claimed += o.claimed;
  false_claims += o.false_claims;
  unclaimed += o.unclaimed;
  missed += o.missed;
  claimed_absent += o.claimed_absent;
}

ClaimScores score_claims(const std::vector<ClaimFrame>& frames) {
  ClaimScores s;
  for (const ClaimFrame& f : frames) {
    ++s.frames;
    if (!f.visible()) {
      s.claimed_absent += f.claimed ? 1 : 0;
      continue;
    }
    ++s.visible;
    if (f.claimed) {
      ++s.claimed;
      s.false_claims += f.overlap < kFalseClaimIou ? 1 : 0;
    } else {
      ++s.unclaimed;
      s.missed += f.overlap >= kMissedIou ? 1 : 0;
    }
  }
  return s;
}

}  // namespace tmtrack
