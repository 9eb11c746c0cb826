// Benchmarks of `dtm` beside its OpenCV peer, cv::matchTemplate (TM_CCOEFF_NORMED), on the same 1280×960 frames
// and the same templates (35×35 and 60×60):
//   - the windowed update: dtm's whole per-frame update (prediction, search in R_c = 2× the template, decision,
//     template update) vs. one cv::matchTemplate over the same 2N×2N window; also without the turned template's
//     proposal and without the verification (what each costs);
//   - the full-frame re-acquisition search (what dtm runs each frame after a loss: exhaustive ring criterion with
//     the re-acquisition threshold as bound) vs. one cv::matchTemplate over the whole frame, with the target
//     reappearing near the last prediction, far from it, or still hidden.
// Ratios and the command that produced them are in docs/dtm.md.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../tests/support/clutter.hpp"
#include "tmtrack/match/ring_matcher.hpp"
#include "tmtrack/track/dtm.hpp"

namespace {

using tmtrack::Box;
using tmtrack::Point;

const cv::Size kFrame(1280, 960);
constexpr int kPeriod = 48;           // frames per lap: the sequence repeats, so the tracker never needs re-init
constexpr double kLapRadius = 40.0;   // px: ~5.2 px per frame

/// A textured disc circling over clutter and turning 7.5° per frame; frame k and frame k + kPeriod are equal.
class LapSequence {
 public:
  explicit LapSequence(int size) : size_(size) {
    background_ = tmtrack::testing::clutter(kFrame, 3);
    cv::Mat texture = tmtrack::testing::clutter({4 * size, 4 * size}, 4);
    texture.convertTo(texture, CV_8U, 1.4, -50.0);
    const double radius = 0.6 * size;
    for (int k = 0; k < kPeriod; ++k) frames_.push_back(render(k, texture, radius));
    hidden_ = background_.clone();
  }

  [[nodiscard]] Point centre(int k) const {
    const double a = 2.0 * M_PI * (k % kPeriod) / kPeriod;
    return {kFrame.width * 0.37 + kLapRadius * std::cos(a), kFrame.height * 0.41 + kLapRadius * std::sin(a)};
  }
  [[nodiscard]] const cv::Mat& frame(int k) const { return frames_[static_cast<std::size_t>(k % kPeriod)]; }
  /// The background alone: the target hidden.
  [[nodiscard]] const cv::Mat& hidden() const { return hidden_; }
  [[nodiscard]] Box box(int k) const { return Box{0, 0, double(size_), double(size_)}.centred_at(centre(k)); }
  /// The top-left corner of the template square in frame k.
  [[nodiscard]] cv::Point top_left(int k) const {
    const Box b = box(k);
    return {static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y))};
  }
  [[nodiscard]] int size() const { return size_; }

 private:
  cv::Mat render(int k, const cv::Mat& texture, double radius) const {
    cv::Mat f = background_.clone();
    const Point c = centre(k);
    const cv::Point2f tc(static_cast<float>(texture.cols) / 2.0f - 0.5f, static_cast<float>(texture.rows) / 2.0f - 0.5f);
    cv::Mat warp = cv::getRotationMatrix2D(tc, 360.0 * k / kPeriod, 1.0);
    warp.at<double>(0, 2) += c.x - 0.5 - tc.x;
    warp.at<double>(1, 2) += c.y - 0.5 - tc.y;
    cv::Mat mask(texture.size(), CV_8U, cv::Scalar(0)), disc, warped_mask;
    cv::circle(mask, cv::Point(texture.cols / 2, texture.rows / 2), static_cast<int>(radius), cv::Scalar(255), -1);
    cv::warpAffine(texture, disc, warp, f.size());
    cv::warpAffine(mask, warped_mask, warp, f.size(), cv::INTER_NEAREST);
    disc.copyTo(f, warped_mask);
    return tmtrack::testing::with_noise(f, 2.0, k);
  }

  int size_;
  cv::Mat background_, hidden_;
  std::vector<cv::Mat> frames_;
};

const LapSequence& sequence(int size) {
  static const LapSequence s35(35), s60(60);
  return size == 35 ? s35 : s60;
}

/// dtm's whole per-frame update, frame after frame around the lap.
void run_update(benchmark::State& state, const tmtrack::DtmParams& params) {
  const LapSequence& seq = sequence(static_cast<int>(state.range(0)));
  auto tracker = tmtrack::create_dtm(params);
  tracker->init(seq.frame(0), seq.box(0));
  int k = 0, tracked = 0, updated = 0;
  for (auto _ : state) {
    const tmtrack::TrackResult r = tracker->update(seq.frame(++k));
    tracked += r.status == tmtrack::Status::tracking ? 1 : 0;
    updated += r.template_updated ? 1 : 0;
    benchmark::DoNotOptimize(r.box);
  }
  state.counters["tracking_share"] = static_cast<double>(tracked) / static_cast<double>(k);
  state.counters["update_share"] = static_cast<double>(updated) / static_cast<double>(k);
  state.counters["scale"] = tracker->scale();  // the target keeps its size: 1 when the estimate is unbiased
}
/// With the defaults.
void BM_DtmUpdateWindowed(benchmark::State& state) { run_update(state, {}); }
BENCHMARK(BM_DtmUpdateWindowed)->Arg(35)->Arg(60)->Unit(benchmark::kMicrosecond);

/// What the turned template's proposal costs: the window's rings' minima alone.
void BM_DtmUpdateWindowedWithoutTurnedProposal(benchmark::State& state) {
  tmtrack::DtmParams params;
  params.turned_proposal = false;
  run_update(state, params);
}
BENCHMARK(BM_DtmUpdateWindowedWithoutTurnedProposal)->Arg(35)->Arg(60)->Unit(benchmark::kMicrosecond);

/// What the verification costs: the paper's tracker without it.
void BM_DtmUpdateWindowedWithoutVerification(benchmark::State& state) {
  tmtrack::DtmParams params;
  params.verify = false;
  run_update(state, params);
}
BENCHMARK(BM_DtmUpdateWindowedWithoutVerification)->Arg(35)->Arg(60)->Unit(benchmark::kMicrosecond);

/// dtm's search alone (RingMatcher::search over R_c from the prediction), without the tracker around it.
void BM_DtmSearchWindow(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const LapSequence& seq = sequence(n);
  tmtrack::RingMatcher matcher(n);
  matcher.set_template(tmtrack::patch_with_margin(seq.frame(0), seq.top_left(0), n));
  int k = 0;
  for (auto _ : state) {
    ++k;
    const cv::Point predicted = seq.top_left(k);
    const cv::Rect window(predicted - cv::Point(n / 2, n / 2), cv::Size(n + 1, n + 1));
    benchmark::DoNotOptimize(matcher.search(seq.frame(k), window, {}, predicted));
  }
}
BENCHMARK(BM_DtmSearchWindow)->Arg(35)->Arg(60)->Unit(benchmark::kMicrosecond);

/// The peer: one cv::matchTemplate of the first-frame template over the same 2N×2N window R_c.
void BM_MatchTemplateWindow(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const LapSequence& seq = sequence(n);
  const cv::Mat templ = seq.frame(0)(cv::Rect(seq.top_left(0), cv::Size(n, n))).clone();
  cv::Mat response;
  int k = 0;
  for (auto _ : state) {
    ++k;
    const cv::Point tl = seq.top_left(k) - cv::Point(n / 2, n / 2);
    cv::matchTemplate(seq.frame(k)(cv::Rect(tl, cv::Size(2 * n, 2 * n))), templ, response, cv::TM_CCOEFF_NORMED);
    benchmark::DoNotOptimize(response.data);
  }
}
BENCHMARK(BM_MatchTemplateWindow)->Arg(35)->Arg(60)->Unit(benchmark::kMicrosecond);

/// Where the target is when the full-frame search runs.
enum Reappearance { near_prediction = 0, far_from_prediction = 1, still_hidden = 2 };

/// The whole-frame ring search at full resolution (dtm's `reacquire_search=exhaustive` without the pyramid),
/// scanned from the hint (the tracker's last prediction).
void BM_DtmReacquireFullFrame(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto where = static_cast<Reappearance>(state.range(1));
  const LapSequence& seq = sequence(n);
  tmtrack::RingMatcher matcher(n);
  matcher.set_template(tmtrack::patch_with_margin(seq.frame(0), seq.top_left(0), n));
  const int k = 7;  // the target has moved and turned 52° since the template was taken
  const cv::Mat& frame = where == still_hidden ? seq.hidden() : seq.frame(k);
  const cv::Point hint = where == far_from_prediction ? cv::Point(kFrame.width - 2 * n, kFrame.height - 2 * n)
                                                      : seq.top_left(k - 2);
  const tmtrack::SearchOptions options;
  for (auto _ : state) {
    const tmtrack::MatchResult r = matcher.search(frame, cv::Rect(0, 0, kFrame.width, kFrame.height), options, hint);
    benchmark::DoNotOptimize(r.centre);
  }
}
BENCHMARK(BM_DtmReacquireFullFrame)
    ->ArgsProduct({{35, 60}, {near_prediction, far_from_prediction, still_hidden}})
    ->ArgNames({"size", "where"})
    ->Unit(benchmark::kMillisecond);

/// The peer: one cv::matchTemplate of the template over the whole frame.
void BM_MatchTemplateFullFrame1280(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const LapSequence& seq = sequence(n);
  const cv::Mat templ = seq.frame(0)(cv::Rect(seq.top_left(0), cv::Size(n, n))).clone();
  cv::Mat response;
  for (auto _ : state) {
    cv::matchTemplate(seq.frame(7), templ, response, cv::TM_CCOEFF_NORMED);
    benchmark::DoNotOptimize(response.data);
  }
}
BENCHMARK(BM_MatchTemplateFullFrame1280)->Arg(35)->Arg(60)->Unit(benchmark::kMillisecond);

}  // namespace
