// Benchmarks of the `tm` baseline against the call it wraps.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "tmtrack/track/tracker.hpp"

namespace {

cv::Mat textured_frame(cv::Size size) {
  cv::Mat frame(size, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(frame, frame, {0, 0}, 2.0);
  return frame;
}

/// The peer: one full-frame cv::matchTemplate (TM_CCOEFF_NORMED) of a 35×35 template.
void BM_MatchTemplateFullFrame(benchmark::State& state) {
  const cv::Mat frame = textured_frame({static_cast<int>(state.range(0)), static_cast<int>(state.range(1))});
  const cv::Mat templ = frame(cv::Rect(100, 100, 35, 35)).clone();
  cv::Mat response;
  for (auto _ : state) {
    cv::matchTemplate(frame, templ, response, cv::TM_CCOEFF_NORMED);
    benchmark::DoNotOptimize(response.data);
  }
}
BENCHMARK(BM_MatchTemplateFullFrame)->Args({640, 480})->Args({1280, 960})->Unit(benchmark::kMillisecond);

/// `tm`'s update on the same frame and template: the wrapper's overhead over the peer.
void BM_TmUpdate(benchmark::State& state) {
  const cv::Mat frame = textured_frame({static_cast<int>(state.range(0)), static_cast<int>(state.range(1))});
  auto tracker = tmtrack::create_tracker("tm");
  tracker->init(frame, {100, 100, 35, 35});
  for (auto _ : state) benchmark::DoNotOptimize(tracker->update(frame));
}
BENCHMARK(BM_TmUpdate)->Args({640, 480})->Args({1280, 960})->Unit(benchmark::kMillisecond);

}  // namespace
