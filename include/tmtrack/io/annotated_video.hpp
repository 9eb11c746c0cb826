#pragma once
/// @file
/// Writing frames with the track drawn on them (box, centre, status, ground truth when known).

#include <filesystem>
#include <optional>

#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/track_result.hpp"

namespace tmtrack {

/// Draws `result` on `image` (BGR, modified in place): the box coloured by status (tracking green, coasting
/// yellow, lost red, reacquired cyan), its centre, the predicted position when present, the ground truth in
/// white when given, and a caption with the frame number, status and score.
void draw_track(cv::Mat& image, std::size_t frame_index, const TrackResult& result,
                const std::optional<Box>& truth = std::nullopt);

/// A video file of annotated frames. The container follows the extension: `.avi` (MJPG) or `.mp4` (mp4v).
/// Frames of another size than the first are resized to it; grey frames are converted to BGR.
class AnnotatedVideo {
 public:
  /// Throws `Error` when the extension is not supported. The file is opened at the first frame.
  AnnotatedVideo(std::filesystem::path path, double fps);
  /// Draws and appends one frame. Throws `Error` when the file cannot be opened for writing.
  void write(const cv::Mat& frame, std::size_t frame_index, const TrackResult& result,
             const std::optional<Box>& truth = std::nullopt);
  /// Finishes the file (index, trailer) so that it opens with every frame written. Idempotent; the destructor
  /// calls it too.
  void close();
  [[nodiscard]] std::size_t frames_written() const { return frames_; }

 private:
  std::filesystem::path path_;
  double fps_;
  int fourcc_;
  cv::VideoWriter writer_;
  cv::Size size_;
  std::size_t frames_ = 0;
};

}  // namespace tmtrack
