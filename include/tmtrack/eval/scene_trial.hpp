#pragma once
/// @file
/// A tracker on a synthetic scene, judged by what a user of an occlusion-robust tracker needs (issue 3): it keeps
/// the target while it can be seen, says so (`lost` or `coasting`) while it is hidden, and has it again soon after
/// it reappears. `tmtrack scenes` runs these trials over seeds and frame sizes; tests/synthetic/test_dtm_scenes.cpp
/// asserts them for dtm.
///
/// Frames are judged by the scene's exact truth:
/// - fully visible (`visible_fraction` = 1): the centre error counts toward precision and the mean error;
/// - completely hidden (0): the status must be `lost` or `coasting`;
/// - partly covered: no claim either way (whether a half-hidden target should still be reported is a matter of
///   taste, not of correctness).
/// After the last hidden frame, the trial records the first fully visible frame and the first frame whose status is
/// `tracking` or `reacquired` with the centre within the precision radius.

#include <optional>
#include <string>
#include <vector>

#include "tmtrack/sim/scenes.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {

/// The thresholds a trial is passed against.
struct SceneCriteria {
  double radius_px = 20.0;       ///< a frame is precise when the centre error is at most this (OTB's 20 px)
  double min_precision = 0.95;   ///< share of the fully visible frames that must be precise
  double max_mean_error = 3.0;   ///< mean centre error over the fully visible frames, pixels (strictly below)
  int reacquire_frames = 3;      ///< tracking again at most this many frames after the target is fully visible
};

/// What happened in one trial.
struct SceneTrialResult {
  int visible = 0;         ///< fully visible frames judged (frames 2..N)
  int precise = 0;         ///< of those, within `radius_px`
  double mean_error = 0.0; ///< centre error over the fully visible frames with a box (a frame without one is
                           ///< counted by the precision alone); NaN when none has a box
  int hidden = 0;          ///< completely hidden frames
  int hidden_flagged = 0;  ///< of those, reported `lost` or `coasting`
  /// First fully visible frame after the last hidden one (none when the target was never hidden or never
  /// reappears).
  std::optional<int> visible_again;
  /// First frame after the last hidden one that tracks the target again (status `tracking`/`reacquired`, precise).
  std::optional<int> tracking_again;
  /// The criteria it missed, in words ("precision 0.91 < 0.95"); empty when it passed.
  std::vector<std::string> failures;

  [[nodiscard]] double precision() const { return visible > 0 ? static_cast<double>(precise) / visible : 0.0; }
  [[nodiscard]] bool passed() const { return failures.empty(); }
};

/// Initialises `tracker` on frame 1 of `scene` with the true box, runs it over frames 2..N and judges every frame
/// as above. Throws what the tracker or the scene throws.
SceneTrialResult run_scene_trial(const Scene& scene, Tracker& tracker, const SceneCriteria& criteria = {});

}  // namespace tmtrack
