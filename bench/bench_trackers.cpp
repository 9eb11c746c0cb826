// Per-frame update of every tracker of the factory at 640×480 and 1280×960 (48×48 target), and of tmtrack's own
// trackers (dtm, rtm, tm) vs template size (15..121 px, 640×480) and vs frame size (320×240..1920×1080, 35×35),
// each beside the peer of windowed template matching: cv::matchTemplate (TM_CCOEFF_NORMED) of the same template
// over a window twice its size around the target, on the same frame, in the same iteration (x_peer, peer_ms).
// The target circles (radius 4 px, 12 frames per lap), so every update has a real match to find.
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "peer.hpp"
#include "tmtrack/track/tracker.hpp"

namespace {

/// A textured frame with a textured `side`×`side` target whose top-left is at `at`.
cv::Mat frame_with_target(cv::Size size, cv::Point at, int side) {
  cv::Mat frame(size, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 140);
  cv::GaussianBlur(frame, frame, {0, 0}, 2.0);
  cv::Mat target(side, side, CV_8UC3);
  cv::RNG(11).fill(target, cv::RNG::UNIFORM, 60, 255);
  cv::GaussianBlur(target, target, {0, 0}, 1.0);
  target.copyTo(frame(cv::Rect(at, target.size())));
  return frame;
}

/// Frames per lap of the target's circular path (radius kLapRadius px, ~2 px per frame): smooth motion a
/// predictor can follow, and the sequence repeats so the tracker never needs re-initialising.
constexpr int kLap = 12;
constexpr double kLapRadius = 4.0;

void tracker_update(benchmark::State& state, const std::string& name, cv::Size size, int side) {
  const cv::Point centre((size.width - side) / 2, (size.height - side) / 2);
  std::vector<cv::Mat> frames, greys;
  std::vector<cv::Point> at;
  for (int k = 0; k < kLap; ++k) {
    const double a = 2.0 * CV_PI * k / kLap;
    at.push_back(centre + cv::Point(static_cast<int>(std::lround(kLapRadius * std::cos(a))),
                                    static_cast<int>(std::lround(kLapRadius * std::sin(a)))));
    frames.push_back(frame_with_target(size, at.back(), side));
    greys.emplace_back();
    cv::cvtColor(frames.back(), greys.back(), cv::COLOR_BGR2GRAY);
  }
  auto tracker = tmtrack::create_tracker(name);
  tracker->init(frames[0], {double(at[0].x), double(at[0].y), double(side), double(side)});
  cv::Mat response;
  std::size_t k = 0;
  tmtrack::bench::run_against_peer(
      state, [&] { benchmark::DoNotOptimize(tracker->update(frames[++k % kLap])); },
      [&] {
        const cv::Point p = at[k % kLap];
        const cv::Mat& grey = greys[k % kLap];
        const cv::Rect window = cv::Rect(p.x - side / 2, p.y - side / 2, 2 * side, 2 * side) & cv::Rect({}, size);
        cv::matchTemplate(grey(window), grey(cv::Rect(p, cv::Size(side, side))), response, cv::TM_CCOEFF_NORMED);
        benchmark::DoNotOptimize(response.data);
      });
}

void add(const std::string& group, const std::string& name, cv::Size size, int side) {
  const std::string label = group + "/" + name + "/" + std::to_string(size.width) + "x" +
                            std::to_string(size.height) + "/" + std::to_string(side);
  benchmark::RegisterBenchmark(label.c_str(),
                               [name, size, side](benchmark::State& s) { tracker_update(s, name, size, side); })
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
}

const int registered = [] {
  for (const auto& info : tmtrack::available_trackers()) {
    for (const cv::Size size : {cv::Size(640, 480), cv::Size(1280, 960)}) add("TrackerUpdate", std::string(info.name), size, 48);
  }
  for (const std::string name : {"dtm", "rtm", "tm"}) {
    for (const int side : {15, 35, 60, 90, 121}) add("TemplateSize", name, {640, 480}, side);
    for (const cv::Size size : {cv::Size(320, 240), cv::Size(640, 480), cv::Size(1280, 960), cv::Size(1920, 1080)}) {
      add("FrameSize", name, size, 35);
    }
  }
  return 0;
}();

}  // namespace
