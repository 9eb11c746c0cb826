// Per-frame update of every tracker of the factory at 640×480 and 1280×960, each beside the peer of windowed
// template matching: cv::matchTemplate (TM_CCOEFF_NORMED) of the same 48×48 template over a window twice its size.
// And cv::matchTemplate over the full frame vs template size (15..121 px) and frame size.
#include <opencv2/imgproc.hpp>

#include "peer.hpp"
#include "tmtrack/track/tracker.hpp"

namespace {

constexpr int kTemplate = 48;

/// A textured frame with a textured target whose top-left is at `at`.
cv::Mat frame_with_target(cv::Size size, cv::Point at) {
  cv::Mat frame(size, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 140);
  cv::GaussianBlur(frame, frame, {0, 0}, 2.0);
  cv::Mat target(kTemplate, kTemplate, CV_8UC3);
  cv::RNG(11).fill(target, cv::RNG::UNIFORM, 60, 255);
  cv::GaussianBlur(target, target, {0, 0}, 1.0);
  target.copyTo(frame(cv::Rect(at, target.size())));
  return frame;
}

void tracker_update(benchmark::State& state, std::string name, cv::Size size) {
  const cv::Point at(size.width / 2, size.height / 2);
  const cv::Mat frames[2] = {frame_with_target(size, at), frame_with_target(size, at + cv::Point(3, 2))};
  auto tracker = tmtrack::create_tracker(name);
  tracker->init(frames[0], {static_cast<double>(at.x), static_cast<double>(at.y), kTemplate, kTemplate});
  cv::Mat grey, response;
  cv::cvtColor(frames[1], grey, cv::COLOR_BGR2GRAY);
  const cv::Mat templ = grey(cv::Rect(at, cv::Size(kTemplate, kTemplate))).clone();
  const cv::Rect window(at.x - kTemplate / 2, at.y - kTemplate / 2, 2 * kTemplate, 2 * kTemplate);
  std::size_t k = 1;
  tmtrack::bench::run_against_peer(
      state, [&] { benchmark::DoNotOptimize(tracker->update(frames[k++ % 2])); },
      [&] {
        cv::matchTemplate(grey(window), templ, response, cv::TM_CCOEFF_NORMED);
        benchmark::DoNotOptimize(response.data);
      });
}

void full_frame_match(benchmark::State& state) {
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const int side = static_cast<int>(state.range(2));
  cv::Mat grey;
  cv::cvtColor(frame_with_target(size, {size.width / 3, size.height / 3}), grey, cv::COLOR_BGR2GRAY);
  const cv::Mat templ = grey(cv::Rect(size.width / 3, size.height / 3, side, side)).clone();
  cv::Mat response;
  for (auto _ : state) {
    cv::matchTemplate(grey, templ, response, cv::TM_CCOEFF_NORMED);
    benchmark::DoNotOptimize(response.data);
  }
}

const int registered = [] {
  for (const auto& info : tmtrack::available_trackers()) {
    for (const cv::Size size : {cv::Size(640, 480), cv::Size(1280, 960)}) {
      const std::string name(info.name);
      benchmark::RegisterBenchmark(("TrackerUpdate/" + name + "/" + std::to_string(size.width) + "x" +
                                    std::to_string(size.height)).c_str(),
                                   [name, size](benchmark::State& s) { tracker_update(s, name, size); })
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond);
    }
  }
  auto* sweep = benchmark::RegisterBenchmark("MatchTemplateFullFrame/WxH/template", full_frame_match);
  for (int side : {15, 35, 60, 90, 121}) sweep->Args({640, 480, side});
  for (auto [w, h] : {std::pair{320, 240}, std::pair{1280, 960}, std::pair{1920, 1080}}) sweep->Args({w, h, 35});
  sweep->Unit(benchmark::kMillisecond);
  return 0;
}();

}  // namespace
