#include "tmtrack/track/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <string>

#include <opencv2/core.hpp>

#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace {

std::string size_text(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

std::string size_change(const Frame& frame, cv::Size first) {
  return "frame " + std::to_string(frame.index + 1) + " (" + frame.name + ") is " + size_text(frame.image.size()) +
         " but the sequence started with " + size_text(first) +
         " frames; boxes cannot carry over a change of frame size: give a sequence whose frames all have one size";
}

}  // namespace

FrameStepper::FrameStepper(Tracker& tracker, Initialiser initialiser)
    : tracker_(&tracker), initialiser_(std::move(initialiser)) {}

FrameRecord FrameStepper::step(const Frame& frame) {
  if (!frame.image.empty()) {
    if (!frame_size_) frame_size_ = frame.image.size();
    if (frame.image.size() != *frame_size_) throw Error(size_change(frame, *frame_size_));
  }
  FrameRecord record;
  record.index = frame.index;
  record.name = frame.name;
  record.decode_ms = frame.decode_ms;
  if (!initialised_) {
    const std::optional<Box> box = initialiser_(frame);  // may throw: no track can start
    if (box) {
      const auto start = std::chrono::steady_clock::now();
      tracker_->init(frame.image, *box);
      record.result.update_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      record.result.box = clip(*box, frame.image.size());
      record.result.status = Status::tracking;
      record.result.score = 1.0;
      initialised_ = true;
    } else if (frame.image.empty()) {
      record.error = frame.error;
    }
  } else if (frame.image.empty()) {
    record.error = frame.error;
  } else {
    try {
      record.result = tracker_->update(frame.image);
    } catch (const cv::Exception& e) {
      record.result = TrackResult{};
      record.error = "the tracker failed on this frame: " + std::string(e.what());
    } catch (const Error& e) {
      record.result = TrackResult{};
      record.error = e.what();
    }
  }
  return record;
}

RunResult run_tracker(Tracker& tracker, FrameSource& frames, const Initialiser& initialiser,
                      const RunOptions& options) {
  RunResult run;
  FrameStepper stepper(tracker, initialiser);
  while (options.max_frames == 0 || run.frame_count < options.max_frames) {
    if (options.stop && options.stop->load()) {
      run.interrupted = true;
      break;
    }
    std::optional<Frame> frame = frames.next();
    if (!frame) break;
    FrameRecord record = stepper.step(*frame);
    if (!record.error.empty()) ++run.failed_frames;
    ++run.frame_count;
    if (options.on_frame) options.on_frame(record, *frame);
    if (options.keep_frames) run.frames.push_back(std::move(record));
  }
  if (run.frame_count == 0 && !run.interrupted) throw Error("the sequence has no frames");
  run.initialised = stepper.initialised();
  return run;
}

RunResult run_tracker(Tracker& tracker, FrameSource& frames, const Box& initial_box, const RunOptions& options) {
  return run_tracker(
      tracker, frames,
      [&](const Frame& first) -> std::optional<Box> {
        if (first.image.empty()) throw Error("cannot start: the first frame is unreadable (" + first.error + ")");
        return initial_box;
      },
      options);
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

void RunStats::add(const FrameRecord& record) {
  if (!started_) {
    if (record.result.box) {  // the frame the track starts on: its time is init()'s
      started_ = true;
      init_ms_ = record.result.update_ms;
    }
  } else if (record.error.empty()) {
    update_ms_.push_back(static_cast<float>(record.result.update_ms));
  }
  decode_ms_.push_back(static_cast<float>(record.decode_ms));
  ++frames_;
  if (!record.error.empty()) ++failed_;
  ++status_counts_[static_cast<std::size_t>(record.result.status)];
}

TimingStats RunStats::update_timing() const { return timing_stats({update_ms_.begin(), update_ms_.end()}); }
TimingStats RunStats::decode_timing() const { return timing_stats({decode_ms_.begin(), decode_ms_.end()}); }

TimingStats update_timing(const RunResult& run) {
  RunStats stats;  // one definition of which frames count: the frames after the start, without errors
  for (const auto& f : run.frames) stats.add(f);
  return stats.update_timing();
}

}  // namespace tmtrack
