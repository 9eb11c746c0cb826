#pragma once
// Shared by the element's tests: GStreamer set up once per process with the element registered statically (the
// code of libgsttmtrack.so, linked in, so that sanitizer builds test it too), pipelines run in-process, the bus's
// `tmtrack` messages collected, and test videos encoded from real sequences.

#include <gst/gst.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "gsttmtrack.hpp"

namespace tmtrack::test {

inline void ensure_gst() {
  static std::once_flag once;
  std::call_once(once, [] {
    gst_init(nullptr, nullptr);
    gst_plugin_register_static(GST_VERSION_MAJOR, GST_VERSION_MINOR, "tmtrack", "tmtrack (linked into the tests)",
                               gst_tmtrack_plugin_init, "test", "unknown", "tmtrack", "tmtrack", "tmtrack");
  });
}

/// True when every element factory in `names` is installed.
inline bool have_elements(const std::vector<std::string>& names, std::string* missing = nullptr) {
  ensure_gst();
  for (const auto& n : names) {
    GstElementFactory* f = gst_element_factory_find(n.c_str());
    if (!f) {
      if (missing) *missing = n;
      return false;
    }
    gst_object_unref(f);
  }
  return true;
}

/// One `tmtrack` bus message.
struct TrackMessage {
  std::string element;  ///< the element's name
  std::uint64_t frame = 0;
  std::string status;
  double score = NAN;
  bool has_box = false;
  double x = NAN, y = NAN, width = NAN, height = NAN;
  double alpha_deg = NAN, beta_deg = NAN;
  double process_ms = NAN;
};

inline double double_field(const GstStructure* s, const char* name) {
  double v = NAN;
  gst_structure_get_double(s, name, &v);
  return v;
}

inline TrackMessage parse_track_structure(const GstStructure* s, std::string element) {
  TrackMessage m;
  m.element = std::move(element);
  guint64 frame = 0;
  gst_structure_get_uint64(s, "frame", &frame);
  m.frame = frame;
  if (const gchar* st = gst_structure_get_string(s, "status")) m.status = st;
  m.score = double_field(s, "score");
  gboolean has_box = FALSE;
  gst_structure_get_boolean(s, "has-box", &has_box);
  m.has_box = has_box;
  m.x = double_field(s, "x");
  m.y = double_field(s, "y");
  m.width = double_field(s, "width");
  m.height = double_field(s, "height");
  m.alpha_deg = double_field(s, "alpha-deg");
  m.beta_deg = double_field(s, "beta-deg");
  m.process_ms = double_field(s, "process-ms");
  return m;
}

struct PipelineRun {
  std::string error;  ///< the first error message (with its debug text), empty when the pipeline reached EOS
  std::vector<TrackMessage> messages;  ///< in bus order
  /// The messages of one element.
  [[nodiscard]] std::vector<TrackMessage> of(const std::string& element) const {
    std::vector<TrackMessage> out;
    for (const auto& m : messages) {
      if (m.element == element) out.push_back(m);
    }
    return out;
  }
};

/// Runs `description` (gst-launch syntax) to EOS or error, at most `timeout_s` seconds.
inline PipelineRun run_pipeline(const std::string& description, int timeout_s = 300) {
  ensure_gst();
  PipelineRun run;
  GError* parse_error = nullptr;
  GstElement* pipeline = gst_parse_launch(description.c_str(), &parse_error);
  if (parse_error) {
    run.error = std::string("parse: ") + parse_error->message;
    g_error_free(parse_error);
    if (pipeline) gst_object_unref(pipeline);
    return run;
  }
  GstBus* bus = gst_element_get_bus(pipeline);
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  const auto types = static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS | GST_MESSAGE_ELEMENT);
  for (;;) {
    GstMessage* msg = gst_bus_timed_pop_filtered(bus, static_cast<GstClockTime>(timeout_s) * GST_SECOND, types);
    if (!msg) {
      run.error = "timeout: no EOS after " + std::to_string(timeout_s) + " s";
      break;
    }
    bool done = false;
    if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
      GError* err = nullptr;
      gchar* debug = nullptr;
      gst_message_parse_error(msg, &err, &debug);
      run.error = std::string(err ? err->message : "?") + " | " + (debug ? debug : "");
      if (err) g_error_free(err);
      g_free(debug);
      done = true;
    } else if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_EOS) {
      done = true;
    } else if (const GstStructure* s = gst_message_get_structure(msg); s && gst_structure_has_name(s, "tmtrack")) {
      run.messages.push_back(parse_track_structure(s, GST_OBJECT_NAME(GST_MESSAGE_SRC(msg))));
    }
    gst_message_unref(msg);
    if (done) break;
  }
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(pipeline);
  return run;
}

/// An H.264 mp4 of the first `frames` JPEGs of an OTB folder (img/0001.jpg, ...), 30 fps, made with x264enc.
/// Returns the error of the encoding pipeline, empty on success.
inline std::string encode_sequence(const std::filesystem::path& otb_folder, int frames,
                                   const std::filesystem::path& mp4) {
  const std::string desc = "multifilesrc location=" + (otb_folder / "img" / "%04d.jpg").string() +
                           " index=1 stop-index=" + std::to_string(frames) +
                           " caps=image/jpeg,framerate=30/1 ! jpegdec ! videoconvert ! x264enc speed-preset=ultrafast "
                           "! mp4mux ! filesink location=" + mp4.string();
  return run_pipeline(desc).error;
}

inline std::filesystem::path datasets() { return TMTRACK_DATASETS_DIR; }

}  // namespace tmtrack::test
