#pragma once
/// @file
/// What a tracker says about one frame.

#include <optional>
#include <string_view>

#include "tmtrack/core/box.hpp"

namespace tmtrack {

/// The state of a track after one update.
enum class Status {
  tracking,    ///< the target was measured in this frame
  coasting,    ///< the measurement was rejected; the box is the predicted position
  lost,        ///< the target was not found; no box (or a box the tracker does not vouch for)
  reacquired,  ///< found again after one or more `lost` frames
};

/// Lower-case name of a status ("tracking", "coasting", "lost", "reacquired").
std::string_view to_string(Status status);

/// The result of `Tracker::update` for one frame. Fields a tracker does not produce are NaN / `false`.
struct TrackResult {
  /// The reported box, 0-based (see box.hpp). Empty when the tracker reports no position for this frame.
  std::optional<Box> box;
  /// Confidence in [0, 1]: 1 = perfect match. Trackers map their own criterion onto this scale (documented per
  /// tracker); NaN when a tracker has no notion of confidence (e.g. MedianFlow).
  double score = std::numeric_limits<double>::quiet_NaN();
  Status status = Status::lost;
  /// Wall-clock time of this `update()` call in milliseconds (decoding the frame is not included).
  double update_ms = 0.0;

  /// Position predicted for this frame before matching (centre), when the tracker has a predictor.
  Point predicted = kNoPoint;
  /// Best-match position (centre) found in this frame, before any decision to coast or reject it.
  Point measured = kNoPoint;
  /// Velocity estimate in pixels per frame, when the tracker has one (e.g. a Kalman filter).
  Point velocity = kNoPoint;
  /// The raw matching cost or similarity of the best match, in the tracker's own units (NaN when not exposed).
  double cost = std::numeric_limits<double>::quiet_NaN();
  /// True when the tracker changed its template (blend or re-capture) in this frame.
  bool template_updated = false;

  /// The box centre, or `kNoPoint` when there is no box.
  [[nodiscard]] Point centre() const { return box ? box->centre() : kNoPoint; }
};

}  // namespace tmtrack
