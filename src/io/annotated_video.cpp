#include "tmtrack/io/annotated_video.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include <opencv2/imgproc.hpp>

#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace {

cv::Scalar status_colour(Status s) {
  switch (s) {
    case Status::tracking: return {60, 200, 60};
    case Status::coasting: return {0, 210, 255};
    case Status::lost: return {40, 40, 230};
    case Status::reacquired: return {230, 200, 0};
  }
  return {255, 255, 255};
}

cv::Point2d pt(const Point& p) { return {p.x, p.y}; }

}  // namespace

void draw_track(cv::Mat& image, std::size_t frame_index, const TrackResult& result, const std::optional<Box>& truth) {
  const int thickness = std::max(1, image.cols / 400);
  if (truth && truth->valid()) {
    cv::rectangle(image, truth->to_rect(), {255, 255, 255}, thickness, cv::LINE_AA);
  }
  const cv::Scalar colour = status_colour(result.status);
  if (is_finite(result.predicted)) {
    cv::drawMarker(image, pt(result.predicted), {255, 0, 255}, cv::MARKER_TILTED_CROSS, 10, thickness, cv::LINE_AA);
  }
  if (result.box) {
    cv::rectangle(image, result.box->to_rect(), colour, thickness + 1, cv::LINE_AA);
    cv::drawMarker(image, pt(result.box->centre()), colour, cv::MARKER_CROSS, 12, thickness, cv::LINE_AA);
  }
  char caption[128];
  if (std::isfinite(result.score)) {
    std::snprintf(caption, sizeof caption, "#%zu %s %.2f", frame_index + 1, std::string(to_string(result.status)).c_str(),
                  result.score);
  } else {
    std::snprintf(caption, sizeof caption, "#%zu %s", frame_index + 1, std::string(to_string(result.status)).c_str());
  }
  const double scale = std::max(0.4, image.cols / 1000.0);
  cv::putText(image, caption, {8, static_cast<int>(24 * scale + 4)}, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0},
              thickness + 2, cv::LINE_AA);
  cv::putText(image, caption, {8, static_cast<int>(24 * scale + 4)}, cv::FONT_HERSHEY_SIMPLEX, scale, colour,
              thickness, cv::LINE_AA);
}

AnnotatedVideo::AnnotatedVideo(std::filesystem::path path, double fps) : path_(std::move(path)), fps_(fps) {
  const std::string ext = path_.extension().string();
  if (ext == ".avi") {
    fourccs_ = {"MJPG"};
  } else if (ext == ".mp4") {
    fourccs_ = {"avc1", "H264", "mp4v"};  // H.264 where an encoder is installed, else MPEG-4 Part 2
  } else {
    throw Error("video output '" + path_.string() + "': use a .avi or .mp4 file name");
  }
  if (!(fps_ > 0.0) || !std::isfinite(fps_)) {
    throw Error("video output '" + path_.string() + "': the frame rate must be > 0, got " + std::to_string(fps_));
  }
}

std::string AnnotatedVideo::codec_name() const {
  if (codec_ == "avc1" || codec_ == "H264") return "H.264";
  if (codec_ == "mp4v") return "MPEG-4 Part 2";
  if (codec_ == "MJPG") return "Motion JPEG";
  return codec_;
}

void AnnotatedVideo::write(const cv::Mat& frame, std::size_t frame_index, const TrackResult& result,
                           const std::optional<Box>& truth) {
  cv::Mat canvas;
  if (frame.channels() == 1) {
    cv::cvtColor(frame, canvas, cv::COLOR_GRAY2BGR);
  } else {
    canvas = frame.clone();
  }
  if (!writer_.isOpened()) {
    size_ = canvas.size();
    for (const std::string& f : fourccs_) {
      const int fourcc = cv::VideoWriter::fourcc(f[0], f[1], f[2], f[3]);
      bool opened = false;
      try {
        opened = writer_.open(path_.string(), fourcc, fps_, size_, true);
      } catch (const cv::Exception&) {
        opened = false;
      }
      if (opened) {
        codec_ = f;
        break;
      }
    }
    if (!writer_.isOpened()) {
      throw Error("cannot write the video '" + path_.string() + "'; check the folder exists and is writable");
    }
  }
  draw_track(canvas, frame_index, result, truth);
  if (canvas.size() != size_) cv::resize(canvas, canvas, size_);
  writer_.write(canvas);
  ++frames_;
}

void AnnotatedVideo::close() { writer_.release(); }

}  // namespace tmtrack
