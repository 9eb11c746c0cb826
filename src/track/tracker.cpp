#include "tmtrack/track/tracker.hpp"

#include <chrono>
#include <functional>
#include <sstream>

#include "tmtrack/core/error.hpp"
#include "tmtrack/track/dtm.hpp"
#include "tmtrack/track/opencv_trackers.hpp"
#include "tmtrack/track/rtm.hpp"
#include "tmtrack/track/tm.hpp"

namespace tmtrack {
namespace {

void check_frame(const cv::Mat& frame, std::string_view what) {
  if (frame.empty()) throw Error(std::string(what) + ": the frame is empty", ErrorKind::invalid_value);
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3)) {
    throw Error(std::string(what) + ": expected an 8-bit grey or BGR frame, got depth " +
                    std::to_string(frame.depth()) + " with " + std::to_string(frame.channels()) + " channels",
                ErrorKind::invalid_value);
  }
}

std::string describe(const Box& b) {
  std::ostringstream s;
  s << b.x << "," << b.y << "," << b.width << "," << b.height;
  return s.str();
}

}  // namespace

void Tracker::init(const cv::Mat& frame, const Box& box) {
  check_frame(frame, "init");
  if (!box.valid()) {
    throw Error("init: the initial box " + describe(box) +
                    " (x,y,w,h, 0-based) must have finite values and a positive width and height",
                ErrorKind::invalid_value);
  }
  if (box.width > frame.cols || box.height > frame.rows) {
    throw Error("init: the initial box " + describe(box) + " is larger than the " + std::to_string(frame.cols) + "x" +
                    std::to_string(frame.rows) + " frame; give a box inside the frame",
                ErrorKind::invalid_value);
  }
  if (box.width < 1.0 || box.height < 1.0) {
    throw Error("init: the initial box " + describe(box) +
                    " is smaller than one pixel: x,y,w,h are in pixels (0-based, not fractions of the frame) and "
                    "the width and height must be at least 1",
                ErrorKind::invalid_value);
  }
  const Box clipped = clip(box, frame.size());
  if (!clipped.valid() || clipped.width < 1.0 || clipped.height < 1.0) {
    throw Error("init: the initial box " + describe(box) + " lies outside the " + std::to_string(frame.cols) + "x" +
                    std::to_string(frame.rows) + " frame (less than one pixel of it is inside); give a box inside "
                    "the frame",
                ErrorKind::invalid_value);
  }
  do_init(frame, clipped);
  initialised_ = true;
  frame_size_ = frame.size();
}

TrackResult Tracker::update(const cv::Mat& frame) {
  if (!initialised_) throw Error("update: the tracker '" + std::string(name()) + "' was not initialised");
  check_frame(frame, "update");
  if (frame.size() != frame_size_) {
    throw Error("update: the frame is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
                    " but the tracker '" + std::string(name()) + "' was initialised on a " +
                    std::to_string(frame_size_.width) + "x" + std::to_string(frame_size_.height) +
                    " frame; call init again after a change of frame size",
                ErrorKind::invalid_value);
  }
  const auto start = std::chrono::steady_clock::now();
  TrackResult result = do_update(frame);
  const auto stop = std::chrono::steady_clock::now();
  result.update_ms = std::chrono::duration<double, std::milli>(stop - start).count();
  return result;
}

namespace {

/// One factory entry: how to build the tracker from overrides, and how to list its parameters.
struct Entry {
  TrackerInfo info;
  std::function<std::unique_ptr<Tracker>(const ParamMap&)> create;
  std::function<std::vector<ParamEntry>(const ParamMap&)> params;
};

template <class P>
P configured(const ParamMap& overrides, std::string_view section) {
  P params;
  apply_params(params, overrides, section);
  params.validate();
  return params;
}

template <class P, auto Create>
Entry entry(std::string_view name, std::string_view description) {
  return {{name, description},
          [name](const ParamMap& o) { return Create(configured<P>(o, name)); },
          [name](const ParamMap& o) { return param_entries(configured<P>(o, name)); }};
}

const std::vector<Entry>& registry() {
  static const std::vector<Entry> entries = {
      entry<DtmParams, create_dtm_tracker>("dtm", "dynamic template matching (Cai et al. 2015): rotation-invariant ring "
                                                  "criterion, least-squares predictor, template update, anti-occlusion"),
      entry<TmParams, create_tm_tracker>("tm", "standard template matching: first-frame template, full-frame NCC"),
      entry<RtmParams, create_rtm_tracker>("rtm", "robust template matching (Mishra et al. 2013): Kalman, colour NCC, resizing, correction"),
      entry<KcfParams, create_kcf_tracker>("kcf", "OpenCV KCF (kernelized correlation filter)"),
      entry<CsrtParams, create_csrt_tracker>("csrt", "OpenCV CSRT (discriminative correlation filter, spatial reliability)"),
      entry<MosseParams, create_mosse_tracker>("mosse", "OpenCV MOSSE (minimum output sum of squared error filter)"),
      entry<MilParams, create_mil_tracker>("mil", "OpenCV MIL (multiple instance learning)"),
      entry<MedianFlowParams, create_medianflow_tracker>("medianflow", "OpenCV Median Flow (forward-backward flow)"),
      entry<TldParams, create_tld_tracker>("tld", "OpenCV TLD (tracking-learning-detection)"),
  };
  return entries;
}

const Entry& find_entry(std::string_view name) {
  for (const auto& e : registry()) {
    if (e.info.name == name) return e;
  }
  std::string known;
  for (const auto& e : registry()) known += (known.empty() ? "" : ", ") + std::string(e.info.name);
  throw Error("unknown tracker '" + std::string(name) + "'; available trackers: " + known, ErrorKind::unknown_name);
}

}  // namespace

std::span<const TrackerInfo> available_trackers() {
  static const std::vector<TrackerInfo> infos = [] {
    std::vector<TrackerInfo> v;
    for (const auto& e : registry()) v.push_back(e.info);
    return v;
  }();
  return infos;
}

std::unique_ptr<Tracker> create_tracker(std::string_view name, const ParamMap& overrides) {
  return find_entry(name).create(overrides);
}

std::vector<ParamEntry> tracker_params(std::string_view name, const ParamMap& overrides) {
  return find_entry(name).params(overrides);
}

}  // namespace tmtrack
