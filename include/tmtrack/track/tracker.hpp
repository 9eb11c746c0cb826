#pragma once
/// @file
/// The tracker interface every algorithm of tmtrack implements, and the factory that creates one by name.
///
/// The contract feels like OpenCV's: `init(frame, box)` then `update(frame)` per frame. `update` returns a
/// `TrackResult` (box, confidence, status, timing) instead of a bool.

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/core/track_result.hpp"

namespace tmtrack {

/// A single-target tracker. Not thread-safe; one instance per video stream.
class Tracker {
 public:
  virtual ~Tracker() = default;

  /// Starts a track on `frame` (8-bit, 1 or 3 channels, BGR as OpenCV reads it) at `box` (0-based).
  /// Throws `Error` when the frame is empty or not 8-bit, or the box is not valid (non-finite, width or height
  /// ≤ 0), larger than the frame, or does not overlap the frame. A box partly outside the frame is clipped to it.
  void init(const cv::Mat& frame, const Box& box);

  /// Tracks into the next frame. The result's `update_ms` is measured here, around the algorithm's own work.
  /// Grey and BGR frames may alternate. Throws `Error` (and keeps its state) when called before `init`, with an
  /// empty or non-8-bit frame, or with a frame whose size differs from the one `init` saw: positions do not carry
  /// over a change of frame size (and OpenCV's flow-based trackers assert on it), so re-initialise instead.
  TrackResult update(const cv::Mat& frame);

  /// The factory name of this tracker ("dtm", "kcf", ...).
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// The parameters in use, as text (for reports).
  [[nodiscard]] virtual std::vector<ParamEntry> params() const = 0;

 protected:
  virtual void do_init(const cv::Mat& frame, const Box& box) = 0;
  virtual TrackResult do_update(const cv::Mat& frame) = 0;

 private:
  bool initialised_ = false;
  cv::Size frame_size_;  ///< of the frame `init` saw; every update must have it
};

/// One entry of the factory.
struct TrackerInfo {
  std::string_view name;
  std::string_view description;
};

/// All trackers the factory knows, in the order reports list them.
std::span<const TrackerInfo> available_trackers();

/// Creates the tracker called `name` with its default parameters overridden by `overrides` (field name → text)
/// and validated. Throws `Error` for an unknown name (listing the known ones) or an invalid parameter.
std::unique_ptr<Tracker> create_tracker(std::string_view name, const ParamMap& overrides = {});

/// The parameters of tracker `name` after applying `overrides` (without creating it). For `tmtrack params`.
std::vector<ParamEntry> tracker_params(std::string_view name, const ParamMap& overrides = {});

}  // namespace tmtrack
