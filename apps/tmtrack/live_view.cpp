#include "live_view.hpp"

#include <cstdlib>
#include <filesystem>

#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/io/annotated_video.hpp"

namespace tmtrack::cli {
namespace {

/// Why no window can open here, or empty. A toolkit that cannot reach its display aborts the process, so this is
/// checked first: DISPLAY (or WAYLAND_DISPLAY) set and, for a local X display ":N", its socket present.
std::string no_display_reason() {
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if (wayland && *wayland) return {};
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) return "DISPLAY is not set";
  const std::string d = display;
  if (d.front() == ':') {
    const std::string number = d.substr(1, d.find('.') == std::string::npos ? std::string::npos : d.find('.') - 1);
    std::error_code ec;
    if (!std::filesystem::exists("/tmp/.X11-unix/X" + number, ec)) {
      return "no X server answers on DISPLAY=" + d + " (/tmp/.X11-unix/X" + number + " does not exist)";
    }
  }
  return {};
}

}  // namespace

LiveView::LiveView(std::string title) : title_(std::move(title)) {
  if (const std::string reason = no_display_reason(); !reason.empty()) {
    throw Error("--show needs a display: " + reason +
                "; run on a desktop, over ssh -X, or under xvfb-run (or drop --show and write --video)");
  }
  try {
    cv::namedWindow(title_, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
  } catch (const cv::Exception& e) {
    throw Error("--show cannot open a window: " + std::string(e.what()));
  }
}

LiveView::~LiveView() {
  try {
    cv::destroyWindow(title_);
    cv::waitKey(1);  // lets the toolkit process the close
  } catch (const cv::Exception&) {
  }
}

bool LiveView::show(const cv::Mat& frame, std::size_t frame_index, const TrackResult& result) {
  cv::Mat canvas;
  if (frame.channels() == 1) {
    cv::cvtColor(frame, canvas, cv::COLOR_GRAY2BGR);
  } else {
    canvas = frame.clone();
  }
  draw_track(canvas, frame_index, result);
  cv::imshow(title_, canvas);
  const int key = cv::waitKey(1);
  if (key == 'q' || key == 'Q' || key == 27) return false;
  return cv::getWindowProperty(title_, cv::WND_PROP_VISIBLE) >= 1.0;
}

}  // namespace tmtrack::cli
