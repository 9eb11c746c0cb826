#pragma once
/// @file
/// The per-stream work of the GStreamer element `tmtrack`, free of GStreamer: the element's settings (its
/// properties), turned into a tracker, an initialiser and a camera by the library's public API (tracker factory,
/// configuration, detector, bearing camera), and one step per frame (`FrameStepper`, the body of `run_tracker`).
/// One `StreamTracker` per element instance: nothing is global, so elements are independent.

#include <memory>
#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>

#include "tmtrack/camera/angles.hpp"
#include "tmtrack/core/box.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/track/run.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack::gst {

/// The tracker used when neither the `tracker` property nor the config file's `tracker:` names one: the CLI's.
inline constexpr const char* kDefaultTracker = "rtm";

/// The element's properties as plain values. Empty strings mean "not set".
struct ElementSettings {
  std::string tracker;        ///< factory name; empty = the config's `tracker:`, else kDefaultTracker
  std::optional<Box> box;     ///< initial box (0-based pixels); none = start on the detector's first settled object
  std::string config;         ///< YAML configuration file
  std::string sets;           ///< `section.field=value` overrides, separated by ';' or white space
  std::string camera;         ///< camera file (sensor or OpenCV calibration) for the bearing angles
};

/// Parses the `box` property: "x,y,w,h" (0-based pixels, finite, w and h > 0), or "" / "none" for no box.
/// Throws `Error` naming the text and the expected form.
std::optional<Box> parse_box_property(const std::string& text);

/// The `section.field=value` items of the `set` property (separated by ';' or white space).
std::vector<std::string> split_sets(const std::string& text);

/// What the element reports for one frame.
struct StreamOutput {
  FrameRecord record;              ///< box, status, score, timing; `index` counts frames since the last reset
  std::optional<Bearing> bearing;  ///< of the box centre, when a camera is set and there is a box
};

class StreamTracker {
 public:
  /// Loads the config and camera files, applies the overrides and creates the tracker. Throws `Error` (naming
  /// the property and the problem) for an unknown tracker, an unreadable file, a bad override or parameter.
  explicit StreamTracker(const ElementSettings& settings);

  /// Tracks in the next frame (8-bit BGR or grey; the caller keeps it alive only for this call). Throws `Error`
  /// when the tracker cannot start (a box outside the frame) or the frame size changed without a `reset`.
  StreamOutput process(const cv::Mat& image);

  /// Forgets the track: a new tracker (and detector), frame count from 0. For a caps change or a flushing seek.
  void reset();

  [[nodiscard]] const std::string& tracker_name() const { return tracker_name_; }
  [[nodiscard]] const std::optional<BearingCamera>& camera() const { return camera_; }

 private:
  ElementSettings settings_;
  Config config_;
  std::string tracker_name_;
  std::optional<BearingCamera> camera_;
  std::unique_ptr<Tracker> tracker_;
  std::unique_ptr<FrameStepper> stepper_;
  std::size_t frames_ = 0;
};

}  // namespace tmtrack::gst
