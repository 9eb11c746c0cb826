#include "tmtrack/io/annotated_video.hpp"

#include <cstdio>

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
    fourcc_ = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  } else if (ext == ".mp4") {
    fourcc_ = cv::VideoWriter::fourcc('m', 'p', '4', 'v');
  } else {
    throw Error("video output '" + path_.string() + "': use a .avi or .mp4 file name");
  }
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
    if (!writer_.open(path_.string(), fourcc_, fps_, size_, true)) {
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
