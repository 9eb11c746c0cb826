#pragma once
/// @file
/// Where frames come from: an OTB-layout folder, a plain image folder, a video file or a camera.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tmtrack/io/otb.hpp"

namespace tmtrack {

/// One frame as read from a source.
struct Frame {
  cv::Mat image;         ///< 8-bit BGR or grey, as OpenCV decodes it; empty when the frame could not be read
  std::size_t index = 0; ///< 0-based position in the sequence
  std::string name;      ///< file name, or "frame N" for video
  double decode_ms = 0.0;///< time spent reading and decoding this frame
  std::string error;     ///< why `image` is empty (unreadable, truncated or damaged file), else empty
};

/// A stream of frames. `next()` returns `std::nullopt` at the end; a frame that cannot be decoded in mid-sequence
/// (unreadable, corrupt, a JPEG cut short, or a JPEG whose data libjpeg finds damaged: corrupt entropy-coded data, a
/// segment ending early) comes back with an empty image and `error` set naming the file, and the stream carries on.
/// Nothing is printed (libjpeg's own warnings included). JPEG has no checksum: damage that still decodes as valid
/// data cannot be seen.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual std::optional<Frame> next() = 0;
  /// The number of frames when known in advance (image folders; video containers that report it).
  [[nodiscard]] virtual std::optional<std::size_t> frame_count() const = 0;
};

/// What kind of source a path is.
enum class SourceKind {
  otb_folder,
  image_folder,
  video_file,
  camera,
  synthetic,
  stream,  ///< a GStreamer pipeline ending in appsink, or a network URL (rtsp://, http://): length unknown
};

/// An opened sequence: its frames and, for OTB folders, the ground truth.
struct Sequence {
  std::string name;                     ///< folder or file stem ("Coke"), or "camera N"
  SourceKind kind = SourceKind::image_folder;
  std::unique_ptr<FrameSource> frames;
  BoxSequence groundtruth;              ///< 0-based; empty when the source has none
  std::vector<std::string> attributes;  ///< OTB attribute tags from SOURCE.txt, when present
  /// Frames per second as the source reports it (video files and cameras whose container or driver gives one);
  /// empty for image folders, OTB folders and synthetic scenes, which carry no frame rate.
  std::optional<double> fps;
};

/// Opens `source`:
/// - a folder with `img/` and `groundtruth_rect.txt` (OTB layout; `frames.txt`, when present, gives the frame order);
/// - a folder of images (`.jpg .jpeg .png .bmp .tif .tiff .ppm .pgm .webp`, natural sort order: 2 before 10);
/// - a video file (anything OpenCV's FFmpeg back end reads);
/// - a camera index ("0", "1", ...);
/// - a GStreamer pipeline ending in `appsink` ("videotestsrc ! videoconvert ! appsink": any text with a '!') or a
///   network URL (`rtsp://`, `rtsps://`, `http://`, `https://`), through OpenCV's GStreamer back end; the frame
///   count is unknown. Throws `Error` when the pipeline does not parse or end in appsink, or the URL cannot be
///   opened.
/// Throws `Error` naming the path when it does not exist, holds no frames, or cannot be opened.
Sequence open_sequence(const std::string& source);

/// The image files of `folder`, in natural sort order. Throws `Error` when the folder does not exist.
std::vector<std::filesystem::path> list_images(const std::filesystem::path& folder);

}  // namespace tmtrack
