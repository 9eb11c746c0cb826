#include "track/dtm_proposal.hpp"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "match/subpixel.hpp"
#include "track/dtm_kernels.hpp"

namespace tmtrack::dtm_proposal {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
/// The coarse peaks searched at full resolution, and how far from each (pixels).
constexpr int kProposalCandidates = 2;
constexpr int kProposalFine = 2;
}  // namespace

void TurnPredictor::remember(double angle) {
  angles_.push_back(angles_.empty() ? angle : angles_.back() + std::remainder(angle - angles_.back(), 360.0));
  if (angles_.size() > kTurnFramePoints) angles_.pop_front();
  velocity_ = predict_ ? significant_turn(angles_) : 0.0;
  last_ = angle;
}

void TurnPredictor::forget() {
  angles_.clear();
  velocity_ = 0.0;
}

double TurnPredictor::significant_turn(const std::deque<double>& angles) {
  const std::size_t n = angles.size();
  if (n < kTurnFramePoints) return 0.0;
  const double mean_t = (static_cast<double>(n) - 1.0) / 2.0;
  double mean_a = 0.0;
  for (const double a : angles) mean_a += a / static_cast<double>(n);
  double stt = 0.0, sta = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dt = static_cast<double>(i) - mean_t;
    stt += dt * dt;
    sta += dt * (angles[i] - mean_a);
  }
  const double slope = sta / stt;
  double residuals = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = angles[i] - (mean_a + slope * (static_cast<double>(i) - mean_t));
    residuals += r * r;
  }
  const double standard_error = std::sqrt(residuals / (static_cast<double>(n) - 2.0) / stt);
  return std::abs(slope) > kTurnSignificance * standard_error ? slope : 0.0;
}

std::optional<MatchResult> TurnedProposal::find(const cv::Mat& grey, const cv::Rect& positions,
                                                const cv::Mat& template_patch, int size, double angle,
                                                bool coarse_to_fine, int& visited) {
  const cv::Rect area = cv::Rect(positions.x, positions.y, positions.width + size - 1,
                                 positions.height + size - 1) &
                        cv::Rect(0, 0, grey.cols, grey.rows);
  if (area.width < size || area.height < size) return std::nullopt;
  turn_template(template_patch, size, angle);
  PreparedTemplate& full = prepared_turned_;
  full.assign(turned_, Correlation::grey);
  cv::Mat zncc;    // the ZNCC map the peak is in
  cv::Point best;  // the peak in zncc, whose element (0, 0) is the top-left corner `origin`
  cv::Point origin = area.tl();
  if (!coarse_to_fine) {
    zncc = full.correlate(grey(area), nullptr);
    visited += static_cast<int>(zncc.total());
    cv::minMaxLoc(zncc, nullptr, nullptr, nullptr, &best);
  } else {
    // Coarse to fine: the template and the window reduced by 2 give kProposalCandidates distinct peaks (each
    // outside the others' full-resolution search); each is searched at full resolution within kProposalFine
    // pixels of it, and the best full-resolution peak is the proposal. A reduced template has a quarter of the
    // pixels, and a peak that stands out only at full resolution is among the coarse runners-up.
    // Even sizes: each reduced pixel is the mean of 2×2 (an odd template loses its last row and column).
    cv::Mat coarse, coarse_template;
    const int even = size & ~1;
    cv::resize(grey(cv::Rect(area.x, area.y, area.width & ~1, area.height & ~1)), coarse,
               cv::Size(area.width / 2, area.height / 2), 0, 0, cv::INTER_AREA);
    cv::resize(turned_(cv::Rect(0, 0, even, even)), coarse_template, cv::Size(even / 2, even / 2), 0, 0,
               cv::INTER_AREA);
    if (coarse.cols < coarse_template.cols || coarse.rows < coarse_template.rows) return std::nullopt;
    prepared_coarse_.assign(coarse_template, Correlation::grey);
    cv::Mat map = prepared_coarse_.correlate(coarse, nullptr);
    visited += static_cast<int>(map.total());
    double best_score = -kInf;
    // Suppressed around each peak: kProposalFine coarse pixels, twice its full-resolution search's reach, so
    // the next peak's search does not repeat this one's.
    const int suppress = kProposalFine;
    for (int k = 0; k < kProposalCandidates; ++k) {
      double score = 0.0;
      cv::Point at;
      cv::minMaxLoc(map, nullptr, &score, nullptr, &at);
      if (!(score > -1.0)) break;
      cv::rectangle(map, cv::Rect(at.x - suppress, at.y - suppress, 2 * suppress + 1, 2 * suppress + 1),
                    cv::Scalar(-std::numeric_limits<float>::max()), cv::FILLED);
      const cv::Point guess = area.tl() + 2 * at;
      const cv::Rect fine = cv::Rect(guess.x - kProposalFine, guess.y - kProposalFine, 2 * kProposalFine + 1,
                                     2 * kProposalFine + 1) &
                            positions;
      const cv::Rect roi = cv::Rect(fine.x, fine.y, fine.width + size - 1, fine.height + size - 1) &
                           cv::Rect(0, 0, grey.cols, grey.rows);
      if (roi.width < size || roi.height < size) continue;
      cv::Mat fine_map = full.correlate(grey(roi), nullptr);
      visited += static_cast<int>(fine_map.total());
      double fine_score = 0.0;
      cv::Point fine_peak;
      cv::minMaxLoc(fine_map, nullptr, &fine_score, nullptr, &fine_peak);
      if (fine_score > best_score) {
        best_score = fine_score;
        best = fine_peak;
        origin = roi.tl();
        zncc = fine_map;
      }
    }
    if (zncc.empty()) return std::nullopt;
  }
  MatchResult m;
  m.found = true;
  m.top_left = origin + best;
  // Sub-pixel, like the rings' minima: the parabola through the peak's negated scores and its two neighbours
  // along each axis (none at the map's edge).
  const auto r = [&](int dx, int dy) { return -static_cast<double>(zncc.at<float>(best.y + dy, best.x + dx)); };
  const double dx = best.x > 0 && best.x + 1 < zncc.cols ? parabola_offset(r(-1, 0), r(0, 0), r(1, 0)) : 0.0;
  const double dy = best.y > 0 && best.y + 1 < zncc.rows ? parabola_offset(r(0, -1), r(0, 0), r(0, 1)) : 0.0;
  m.centre = {m.top_left.x + size / 2.0 + dx, m.top_left.y + size / 2.0 + dy};
  m.rotation = angle;
  return m;
}

void TurnedProposal::turn_template(const cv::Mat& template_patch, int size, double angle) {
  turned_.create(size, size, CV_8U);
  const double rad = angle * std::acos(-1.0) / 180.0;
  CV_Assert(template_patch.isContinuous());
  turn_index_.resize(static_cast<std::size_t>(size));
  turn_wx_.resize(static_cast<std::size_t>(size));
  turn_wy_.resize(static_cast<std::size_t>(size));
  dtm_kernels::turn_square(template_patch.ptr<float>(), size, static_cast<float>(std::cos(rad)), static_cast<float>(std::sin(rad)),
              turn_index_.data(), turn_wx_.data(), turn_wy_.data(), turned_.data,
              static_cast<std::ptrdiff_t>(turned_.step[0]));
}

}  // namespace tmtrack::dtm_proposal
