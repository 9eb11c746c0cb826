#pragma once
/// @file
/// Writing frames with the track drawn on them (box, centre, status, ground truth when known).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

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

/// A video file of annotated frames. The container follows the extension: `.avi` (Motion JPEG) or `.mp4` (H.264,
/// fourcc `avc1` or `H264`, when the installed OpenCV/FFmpeg back end has an H.264 encoder; else MPEG-4 Part 2,
/// `mp4v`, which browsers do not play). Frames of another size than the first are resized to it; grey frames are
/// converted to BGR.
class AnnotatedVideo {
 public:
  /// Throws `Error` when the extension is not supported or `fps` is not positive. The file is opened at the first
  /// frame.
  AnnotatedVideo(std::filesystem::path path, double fps);
  /// Draws and appends one frame. Throws `Error` when the file cannot be opened for writing.
  void write(const cv::Mat& frame, std::size_t frame_index, const TrackResult& result,
             const std::optional<Box>& truth = std::nullopt);
  /// Finishes the file (index, trailer) so that it opens with every frame written. Idempotent; the destructor
  /// calls it too.
  void close();
  [[nodiscard]] std::size_t frames_written() const { return frames_; }
  [[nodiscard]] double fps() const { return fps_; }
  /// The fourcc the file is written with ("avc1", "H264", "mp4v", "MJPG"); empty before the first frame.
  [[nodiscard]] const std::string& codec() const { return codec_; }
  /// The codec in words ("H.264", "MPEG-4 Part 2", "Motion JPEG"); empty before the first frame.
  [[nodiscard]] std::string codec_name() const;

 private:
  std::filesystem::path path_;
  double fps_;
  std::vector<std::string> fourccs_;  ///< tried in order at the first frame
  std::string codec_;
  cv::VideoWriter writer_;
  cv::Size size_;
  std::size_t frames_ = 0;
};

}  // namespace tmtrack
