// Fuzzes init()/update() of every tracker of the factory (tmtrack's dtm, tm, rtm and the OpenCV adapters) on random
// frames and boxes: sizes, grey and colour frames mixed in one stream, boxes on or past the border, frames of another
// size in the stream, and a target patch that moves (also out of the frame and back). Only tmtrack::Error may escape:
// from init() for a rejected initial box, from update() for a frame of another size (which must be refused); every
// box a tracker reports is valid.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/track/tracker.hpp"

namespace {

/// Reads bytes from the fuzzer input, zeros when it runs out.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t next() { return pos_ < size_ ? data_[pos_++] : 0; }
  int in(int lo, int hi) { return lo + next() % (hi - lo + 1); }
  /// A noise frame (grey or BGR) from a seed read from the input.
  cv::Mat frame(int w, int h, int channels) {
    cv::Mat m(h, w, channels == 3 ? CV_8UC3 : CV_8UC1);
    const std::uint64_t seed = (static_cast<std::uint64_t>(next()) << 8) | next();
    cv::RNG rng(seed + 1);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    return m;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// Pastes `patch` (converted to `frame`'s channel count) with its top-left at `at`, clipped to the frame.
void paste(const cv::Mat& patch, cv::Point at, cv::Mat& frame) {
  const cv::Rect where = cv::Rect(at, patch.size()) & cv::Rect(0, 0, frame.cols, frame.rows);
  if (where.empty()) return;
  cv::Mat source = patch;
  if (patch.channels() != frame.channels()) {
    cv::Mat converted;
    if (frame.channels() == 3) cv::merge(std::vector<cv::Mat>(3, patch), converted);
    else cv::extractChannel(patch, converted, 1);
    source = converted;
  }
  source(where - at).copyTo(frame(where));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes in(data, size);
  const auto trackers = tmtrack::available_trackers();
  const std::string name(trackers[in.next() % trackers.size()].name);
  const int w = in.in(8, 160), h = in.in(8, 120);
  const int channels = in.next() % 2 ? 3 : 1;
  const tmtrack::Box box{in.in(-20, 170) + in.next() / 256.0, in.in(-20, 130) + in.next() / 256.0,
                         static_cast<double>(in.in(-2, 80)), static_cast<double>(in.in(-2, 80))};
  auto tracker = tmtrack::create_tracker(name);
  const cv::Mat first = in.frame(w, h, channels);
  try {
    tracker->init(first, box);
  } catch (const tmtrack::Error&) {
    return 0;  // rejected initial box: the documented contract
  }
  // The target: what the initial box covers, moved by a per-frame step (negative steps walk it out of the frame).
  const cv::Rect target_rect = box.to_rect() & cv::Rect(0, 0, w, h);
  const cv::Mat target = first(target_rect).clone();
  cv::Point at = target_rect.tl();
  const int updates = in.in(1, 8);
  for (int k = 0; k < updates; ++k) {
    int fw = w, fh = h;
    if (in.next() % 8 == 0) {  // a frame of another size: refused with tmtrack::Error, the track goes on after it
      fw = in.in(8, 160);
      fh = in.in(8, 120);
    }
    const int frame_channels = in.next() % 4 ? channels : 4 - channels;  // grey frames in colour and back
    cv::Mat frame = in.frame(fw, fh, frame_channels);
    at += cv::Point(in.in(-24, 24), in.in(-24, 24));
    paste(target, at, frame);
    if (fw != w || fh != h) {
      try {
        (void)tracker->update(frame);
      } catch (const tmtrack::Error&) {
        continue;
      }
      __builtin_trap();  // a frame of another size must be refused
    }
    const tmtrack::TrackResult r = tracker->update(frame);
    if (r.box && !r.box->valid()) __builtin_trap();
  }
  return 0;
}
