#include "stream_tracker.hpp"

#include <cmath>
#include <cstdlib>

#include "tmtrack/core/error.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/detect/detector.hpp"

namespace tmtrack::gst {

std::optional<Box> parse_box_property(const std::string& text) {
  if (text.empty() || text == "none") return std::nullopt;
  const std::string form = "box '" + text +
                           "' must be x,y,w,h: four numbers in 0-based pixels with a positive width and height, e.g. "
                           "box=120,80,40,40 (or box=none to start on the first object the detector finds)";
  double v[4];
  const char* p = text.c_str();
  for (int i = 0; i < 4; ++i) {
    char* end = nullptr;
    v[i] = std::strtod(p, &end);
    if (end == p) throw Error(form, ErrorKind::invalid_value);
    p = end;
    while (*p == ' ') ++p;
    if (i < 3) {
      if (*p != ',') throw Error(form, ErrorKind::invalid_value);
      ++p;
    }
  }
  if (*p != '\0') throw Error(form, ErrorKind::invalid_value);
  const Box box{v[0], v[1], v[2], v[3]};
  if (!box.valid()) throw Error(form, ErrorKind::invalid_value);
  return box;
}

std::vector<std::string> split_sets(const std::string& text) {
  std::vector<std::string> items;
  std::string item;
  for (char c : text + ";") {
    if (c == ';' || c == ' ' || c == '\t' || c == '\n') {
      if (!item.empty()) items.push_back(item);
      item.clear();
    } else {
      item += c;
    }
  }
  return items;
}

StreamTracker::StreamTracker(const ElementSettings& settings) : settings_(settings) {
  if (!settings_.config.empty()) {
    try {
      config_ = load_config(settings_.config);
    } catch (const Error& e) {
      throw Error(std::string("property config: ") + e.what(), e.kind());
    }
  }
  for (const auto& s : split_sets(settings_.sets)) {
    try {
      config_.set(s);
    } catch (const Error& e) {
      throw Error(std::string("property set: ") + e.what(), e.kind());
    }
  }
  tracker_name_ = !settings_.tracker.empty() ? settings_.tracker : config_.tracker.value_or(kDefaultTracker);
  if (!settings_.camera.empty()) {
    try {
      camera_ = BearingCamera::load(settings_.camera);
    } catch (const Error& e) {
      throw Error(std::string("property camera: ") + e.what(), e.kind());
    }
  }
  reset();  // creates the tracker: an unknown name or a bad parameter throws here, before the first frame
}

void StreamTracker::reset() {
  tracker_ = create_tracker(tracker_name_, config_.section(tracker_name_));
  Initialiser initialiser;
  if (settings_.box) {
    initialiser = [box = *settings_.box](const Frame& frame) -> std::optional<Box> {
      if (frame.image.empty()) return std::nullopt;
      return box;
    };
  } else {
    DetectorParams detector;
    apply_params(detector, config_.section("detector"), "detector");
    detector.validate();
    initialiser = detector_initialiser(detector);
  }
  stepper_ = std::make_unique<FrameStepper>(*tracker_, std::move(initialiser));
  frames_ = 0;
}

StreamOutput StreamTracker::process(const cv::Mat& image) {
  Frame frame;
  frame.image = image;
  frame.index = frames_;
  frame.name = "frame " + std::to_string(frames_ + 1);
  StreamOutput out;
  out.record = stepper_->step(frame);
  ++frames_;
  if (camera_ && out.record.result.box) out.bearing = camera_->bearing(out.record.result.centre());
  return out;
}

}  // namespace tmtrack::gst
