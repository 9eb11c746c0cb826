#pragma once
/// @file
/// Running one tracker over one sequence: the loop every command (track, eval, demo) and test shares.

#include <array>
#include <atomic>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tmtrack/core/track_result.hpp"
#include "tmtrack/io/sequence.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {

/// What happened in one frame of a run.
struct FrameRecord {
  std::size_t index = 0;   ///< 0-based frame index
  std::string name;        ///< frame file name or "frame N"
  double decode_ms = 0.0;  ///< reading + decoding time (not part of the tracker's time)
  /// The tracker's result. Frame 0 holds the initial box (status `tracking`, score 1) and its `update_ms` is the
  /// time `init()` took; later frames hold `update()`'s result.
  TrackResult result;
  /// Non-empty when the frame could not be read or the tracker failed on it; the frame then has no box.
  std::string error;
};

struct RunOptions {
  /// Stop after this many frames (0 = all).
  std::size_t max_frames = 0;
  /// When set and true, the run stops after the current frame (e.g. from a SIGINT handler).
  const std::atomic<bool>* stop = nullptr;
  /// Called after every frame with its record and image (for streaming outputs, video, progress).
  std::function<void(const FrameRecord&, const Frame&)> on_frame;
  /// Keep every `FrameRecord` in `RunResult::frames`. Turn off for unbounded streams (memory then stays
  /// constant: consume the records in `on_frame`, e.g. with `RunStats`).
  bool keep_frames = true;
};

struct RunResult {
  std::vector<FrameRecord> frames;  ///< every frame, unless `RunOptions::keep_frames` is off
  std::size_t frame_count = 0;      ///< frames processed, including the first
  bool interrupted = false;  ///< stopped by `RunOptions::stop` before the end of the sequence
  bool initialised = false;  ///< the initialiser gave a box (false: no frame had a target to start on)
  std::size_t failed_frames = 0;  ///< frames with an `error`
};

/// Decides where a track starts: called on each frame until it returns a box, on which the tracker is
/// initialised (e.g. the first frame with a fixed box, or the first frame where a detector finds an object).
/// Frames before that are recorded without a box. Throws `Error` when no track can start.
using Initialiser = std::function<std::optional<Box>(const Frame&)>;

/// The body of `run_tracker` for frames that arrive one at a time (a GStreamer element, a callback): each `step`
/// does what `run_tracker` does with one frame, with the same rules — frames before the initialiser's box get no
/// box, the first frame with a box initialises `tracker` (record: the clipped box, `tracking`, score 1, `init()`'s
/// time), later frames update it, unreadable frames and tracker failures are recorded in `FrameRecord::error`.
/// `step` throws `Error` when the initialiser throws, `init` rejects the box, or a frame's size differs from the
/// first readable frame's (re-create the stepper and the tracker to start afresh). `tracker` must outlive it.
class FrameStepper {
 public:
  FrameStepper(Tracker& tracker, Initialiser initialiser);
  FrameRecord step(const Frame& frame);
  /// True once a frame has initialised the tracker.
  [[nodiscard]] bool initialised() const { return initialised_; }

 private:
  Tracker* tracker_;
  Initialiser initialiser_;
  bool initialised_ = false;
  std::optional<cv::Size> frame_size_;  ///< of the first readable frame; every later frame must have it
};

/// Runs `tracker` over `frames`, starting where `initialiser` says, updating on every following frame.
/// Unreadable frames and tracker failures after the start are recorded (`FrameRecord::error`) and the run goes on.
/// A frame whose size differs from the first readable frame's stops the run: it throws `Error` naming the frame
/// and both sizes, after `on_frame` has seen every frame before it.
RunResult run_tracker(Tracker& tracker, FrameSource& frames, const Initialiser& initialiser,
                      const RunOptions& options = {});

/// Initialises `tracker` on the first frame at `initial_box` and updates it on every following frame.
/// Throws `Error` when the first frame cannot be read, `init` rejects the box or the frame size changes; later
/// unreadable frames and tracker failures are recorded (`FrameRecord::error`) and the run carries on.
RunResult run_tracker(Tracker& tracker, FrameSource& frames, const Box& initial_box, const RunOptions& options = {});

/// The boxes of a run, one per frame (for OTB result files and scoring).
std::vector<std::optional<Box>> boxes_of(const RunResult& run);

/// Summary statistics of per-frame times in milliseconds.
struct TimingStats {
  std::size_t count = 0;
  double mean = 0.0;
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};

/// Statistics of `update_ms` over the frames after the start (the same rule as `RunStats::update_timing`).
TimingStats update_timing(const RunResult& run);

/// Statistics of a list of times (p99 by the nearest-rank method).
TimingStats timing_stats(std::vector<double> ms);

/// Summary figures of a run, accumulated record by record (for streams whose records are not kept).
/// Memory grows by 8 bytes per frame (two float times, for exact medians and percentiles).
class RunStats {
 public:
  void add(const FrameRecord& record);
  [[nodiscard]] std::size_t frames() const { return frames_; }
  [[nodiscard]] std::size_t failed_frames() const { return failed_; }
  [[nodiscard]] std::size_t count(Status status) const { return status_counts_[static_cast<std::size_t>(status)]; }
  /// `init()` time of the frame the track started on, ms.
  [[nodiscard]] double init_ms() const { return init_ms_; }
  /// Update times of the frames after the start that had no error.
  [[nodiscard]] TimingStats update_timing() const;
  [[nodiscard]] TimingStats decode_timing() const;

 private:
  std::size_t frames_ = 0;
  std::size_t failed_ = 0;
  bool started_ = false;
  std::array<std::size_t, 4> status_counts_{};
  double init_ms_ = 0.0;
  std::vector<float> update_ms_;
  std::vector<float> decode_ms_;
};

}  // namespace tmtrack
