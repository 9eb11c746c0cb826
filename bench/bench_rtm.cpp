// Benchmarks of rtm's matching (Mishra et al. 2013, Section III) against cv::matchTemplate over the same search
// window: a window twice the object's size (an 40×40 object at 640×480, 80×80 at 1280×960), grey, colour
// (three-channel product) and row-wise resized (rescaled every 10 rows), plus the tracker's whole update beside
// one grey cv::matchTemplate over the same window (x_peer).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "peer.hpp"
#include "tmtrack/match/ncc.hpp"
#include "tmtrack/track/rtm.hpp"

namespace {

struct Setup {
  cv::Mat bgr;
  cv::Mat grey;
  cv::Rect object;
  cv::Rect window;
  tmtrack::GroundCamera camera;

  explicit Setup(const benchmark::State& state) {
    const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
    bgr.create(size, CV_8UC3);
    cv::RNG rng(7);
    rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(bgr, bgr, {0, 0}, 2.0);
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    const int side = size.width / 16;  // 40 px at 640, 80 px at 1280
    // An object standing on the ground in the lower half of the frame; the window is twice its size.
    object = {size.width / 2 - side / 2, size.height * 3 / 4 - side, side, side};
    window = {object.x - side / 2, object.y - side / 2, 2 * side, 2 * side};
    const double k = size.width / 640.0;
    camera = {0.8, 0.2, 500.0 * k, size.width / 2.0, size.height / 2.0};
  }
};

void BM_MatchTemplateWindowGrey(benchmark::State& state) {
  const Setup s(state);
  const cv::Mat templ = s.grey(s.object).clone();
  cv::Mat response;
  for (auto _ : state) {
    cv::matchTemplate(s.grey(s.window), templ, response, cv::TM_CCOEFF_NORMED);
    benchmark::DoNotOptimize(response.data);
  }
}

void BM_MatchTemplateWindowBgr(benchmark::State& state) {
  // OpenCV's own 3-channel TM_CCOEFF_NORMED (one joint correlation over B, G, R): the peer of colour NCC.
  const Setup s(state);
  const cv::Mat templ = s.bgr(s.object).clone();
  cv::Mat response;
  for (auto _ : state) {
    cv::matchTemplate(s.bgr(s.window), templ, response, cv::TM_CCOEFF_NORMED);
    benchmark::DoNotOptimize(response.data);
  }
}

void BM_RtmMatchGrey(benchmark::State& state) {
  const Setup s(state);
  const cv::Mat templ = s.grey(s.object).clone();
  for (auto _ : state) {
    benchmark::DoNotOptimize(tmtrack::match_in_window(s.grey, s.window, templ, tmtrack::Correlation::grey));
  }
}

void BM_RtmMatchColour(benchmark::State& state) {
  const Setup s(state);
  const cv::Mat templ = s.bgr(s.object).clone();
  for (auto _ : state) {
    benchmark::DoNotOptimize(tmtrack::match_in_window(s.bgr, s.window, templ, tmtrack::Correlation::colour));
  }
}

void BM_RtmMatchResizedGrey(benchmark::State& state) {
  const Setup s(state);
  const cv::Mat templ = s.grey(s.object).clone();
  const double bottom = s.object.y + s.object.height;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        tmtrack::match_resized(s.grey, s.window, templ, bottom, s.camera, tmtrack::Correlation::grey, {10, 4}));
  }
}

void BM_RtmMatchResizedColour(benchmark::State& state) {
  const Setup s(state);
  const cv::Mat templ = s.bgr(s.object).clone();
  const double bottom = s.object.y + s.object.height;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        tmtrack::match_resized(s.bgr, s.window, templ, bottom, s.camera, tmtrack::Correlation::colour, {10, 4}));
  }
}

/// The whole update (predict, colour match, scale search, Kalman update, the copy for the detector) on a static BGR
/// frame; correction cannot fire since the match is perfect, but with it on (the default) every update copies the
/// region around the search window that correction's detector would read (`correction_context`); the rows with
/// correction off show that copy's share. Beside its peer in the same iteration
/// (peer.hpp): one grey cv::matchTemplate of the object over the same window (x_peer = update time / that time).
void BM_RtmUpdate(benchmark::State& state) {
  const Setup s(state);
  tmtrack::RtmParams p;
  p.resize = state.range(2) != 0;
  p.correction = state.range(3) != 0;  // off: no copy for the detector either
  p.focal_px = s.camera.focal_px;
  p.cx = s.camera.cx;
  p.cy = s.camera.cy;
  p.camera_height_m = s.camera.height_m;
  p.camera_tilt_rad = s.camera.tilt_rad;
  auto tracker = tmtrack::create_rtm_tracker(p);
  tracker->init(s.bgr, tmtrack::Box::from_rect(s.object));
  const cv::Mat templ = s.grey(s.object).clone();
  cv::Mat response;
  tmtrack::bench::run_against_peer(
      state, [&] { benchmark::DoNotOptimize(tracker->update(s.bgr)); },
      [&] {
        cv::matchTemplate(s.grey(s.window), templ, response, cv::TM_CCOEFF_NORMED);
        benchmark::DoNotOptimize(response.data);
      });
}

#define TMTRACK_SIZES ->Args({640, 480})->Args({1280, 960})->Unit(benchmark::kMicrosecond)
BENCHMARK(BM_MatchTemplateWindowGrey) TMTRACK_SIZES;
BENCHMARK(BM_RtmMatchGrey) TMTRACK_SIZES;
BENCHMARK(BM_MatchTemplateWindowBgr) TMTRACK_SIZES;
BENCHMARK(BM_RtmMatchColour) TMTRACK_SIZES;
BENCHMARK(BM_RtmMatchResizedGrey) TMTRACK_SIZES;
BENCHMARK(BM_RtmMatchResizedColour) TMTRACK_SIZES;
BENCHMARK(BM_RtmUpdate)
    ->ArgNames({"w", "h", "resize", "correction"})
    ->Args({640, 480, 0, 1})
    ->Args({640, 480, 0, 0})
    ->Args({640, 480, 1, 1})
    ->Args({1280, 960, 0, 1})
    ->Args({1280, 960, 0, 0})
    ->Args({1280, 960, 1, 1})
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);
#undef TMTRACK_SIZES

}  // namespace
