#pragma once
// `tmtrack track --show`: a window (OpenCV highgui) with the frame, the box, status and score as the annotated
// video draws them (draw_track); q or Esc, or closing the window, asks the run to stop like an interrupt.

#include <cstddef>
#include <string>

#include <opencv2/core/mat.hpp>

#include "tmtrack/core/track_result.hpp"

namespace tmtrack::cli {

class LiveView {
 public:
  /// Opens the window `title`. Throws `Error` when there is no display to open it on (DISPLAY unset, or a local X
  /// display whose socket does not exist), saying how to get one.
  explicit LiveView(std::string title);
  ~LiveView();
  LiveView(const LiveView&) = delete;
  LiveView& operator=(const LiveView&) = delete;

  /// Shows `frame` (BGR or grey; not modified) with the track drawn. Returns false when the user pressed q or Esc
  /// or closed the window.
  bool show(const cv::Mat& frame, std::size_t frame_index, const TrackResult& result);

 private:
  std::string title_;
};

}  // namespace tmtrack::cli
