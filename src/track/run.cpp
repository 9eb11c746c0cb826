#include "tmtrack/track/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include <opencv2/core.hpp>

#include "tmtrack/core/error.hpp"

namespace tmtrack {

RunResult run_tracker(Tracker& tracker, FrameSource& frames, const Box& initial_box, const RunOptions& options) {
  RunResult run;
  std::optional<Frame> first = frames.next();
  if (!first) throw Error("the sequence has no frames");
  if (first->image.empty()) throw Error("cannot start: the first frame is unreadable (" + first->error + ")");

  FrameRecord init;
  init.index = first->index;
  init.name = first->name;
  init.decode_ms = first->decode_ms;
  const auto start = std::chrono::steady_clock::now();
  tracker.init(first->image, initial_box);
  init.result.update_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  init.result.box = clip(initial_box, first->image.size());
  init.result.status = Status::tracking;
  init.result.score = 1.0;
  run.frames.push_back(init);
  if (options.on_frame) options.on_frame(run.frames.back(), *first);

  while (options.max_frames == 0 || run.frames.size() < options.max_frames) {
    if (options.stop && options.stop->load()) {
      run.interrupted = true;
      break;
    }
    std::optional<Frame> frame = frames.next();
    if (!frame) break;
    FrameRecord record;
    record.index = frame->index;
    record.name = frame->name;
    record.decode_ms = frame->decode_ms;
    if (frame->image.empty()) {
      record.error = frame->error;
    } else {
      try {
        record.result = tracker.update(frame->image);
      } catch (const cv::Exception& e) {
        record.result = TrackResult{};
        record.error = "the tracker failed on this frame: " + std::string(e.what());
      } catch (const Error& e) {
        record.result = TrackResult{};
        record.error = e.what();
      }
    }
    if (!record.error.empty()) ++run.failed_frames;
    run.frames.push_back(std::move(record));
    if (options.on_frame) options.on_frame(run.frames.back(), *frame);
  }
  return run;
}

std::vector<std::optional<Box>> boxes_of(const RunResult& run) {
  std::vector<std::optional<Box>> boxes;
  boxes.reserve(run.frames.size());
  for (const auto& f : run.frames) boxes.push_back(f.result.box);
  return boxes;
}

TimingStats timing_stats(std::vector<double> ms) {
  TimingStats s;
  s.count = ms.size();
  if (ms.empty()) return s;
  std::sort(ms.begin(), ms.end());
  s.mean = std::accumulate(ms.begin(), ms.end(), 0.0) / static_cast<double>(ms.size());
  const std::size_t n = ms.size();
  s.median = n % 2 == 1 ? ms[n / 2] : 0.5 * (ms[n / 2 - 1] + ms[n / 2]);
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n)));
  s.p99 = ms[std::clamp<std::size_t>(rank, 1, n) - 1];
  s.max = ms.back();
  return s;
}

TimingStats update_timing(const RunResult& run) {
  std::vector<double> ms;
  for (std::size_t i = 1; i < run.frames.size(); ++i) {
    if (run.frames[i].error.empty()) ms.push_back(run.frames[i].result.update_ms);
  }
  return timing_stats(std::move(ms));
}

}  // namespace tmtrack
