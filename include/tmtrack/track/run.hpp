#pragma once
/// @file
/// Running one tracker over one sequence: the loop every command (track, eval, demo) and test shares.

#include <atomic>
#include <cstddef>
#include <functional>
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
};

struct RunResult {
  std::vector<FrameRecord> frames;
  bool interrupted = false;  ///< stopped by `RunOptions::stop` before the end of the sequence
  std::size_t failed_frames = 0;  ///< frames with an `error`
};

/// Initialises `tracker` on the first frame at `initial_box` and updates it on every following frame.
/// Throws `Error` when the first frame cannot be read or `init` rejects the box; later unreadable frames and
/// tracker failures are recorded (`FrameRecord::error`) and the run carries on.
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

/// Statistics of `update_ms` over the frames after the first (the first frame's time is `init`).
TimingStats update_timing(const RunResult& run);

/// Statistics of a list of times (p99 by the nearest-rank method).
TimingStats timing_stats(std::vector<double> ms);

}  // namespace tmtrack
