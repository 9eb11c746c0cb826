// The element `tmtrack` (GstVideoFilter, in place). Its state is one `ElementState` per instance: the properties
// under a mutex, and the `StreamTracker` the streaming thread works with. See docs/gstreamer.md.
#include "gsttmtrack.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <numbers>
#include <string>

#include <gst/video/gstvideofilter.h>
#include <gst/video/gstvideometa.h>
#include <gst/video/video.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "stream_tracker.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/io/annotated_video.hpp"
#include "tmtrack/track/tracker.hpp"

GST_DEBUG_CATEGORY_STATIC(gst_tmtrack_debug);
#define GST_CAT_DEFAULT gst_tmtrack_debug

namespace {

using tmtrack::gst::ElementSettings;
using tmtrack::gst::StreamTracker;

/// Everything an instance owns. Properties are written by the application's thread and read by the streaming
/// thread, both under `mutex`; a change of tracker, config, set or camera rebuilds the tracker at the next buffer, a
/// new box re-initialises it there.
struct ElementState {
  std::mutex mutex;
  ElementSettings settings;
  std::string box_text;  ///< the `box` property as given ("" = none)
  bool draw = false;
  bool rebuild = true;   ///< settings changed: a new StreamTracker at the next buffer
  bool reset = false;    ///< caps change or flush: the same settings, a fresh track
  std::unique_ptr<StreamTracker> tracker;
};

}  // namespace

G_BEGIN_DECLS
#define GST_TYPE_TMTRACK (gst_tmtrack_get_type())
G_DECLARE_FINAL_TYPE(GstTmtrack, gst_tmtrack, GST, TMTRACK, GstVideoFilter)
G_END_DECLS

struct _GstTmtrack {
  GstVideoFilter parent;
  ElementState* state;  // created in init, deleted in finalize
};

G_DEFINE_TYPE(GstTmtrack, gst_tmtrack, GST_TYPE_VIDEO_FILTER)

namespace {

enum Property { PROP_0, PROP_TRACKER, PROP_BOX, PROP_CONFIG, PROP_SET, PROP_DRAW, PROP_CAMERA };

constexpr const char* kCaps =
    "video/x-raw, format = (string) { GRAY8, BGR, RGB, BGRx, RGBx, BGRA, RGBA, I420, NV12 }, "
    "width = (int) [ 1, 32767 ], height = (int) [ 1, 32767 ], framerate = (fraction) [ 0/1, 2147483647/1 ]";

std::string tracker_names() {
  std::string names;
  for (const auto& info : tmtrack::available_trackers()) {
    if (!names.empty()) names += ", ";
    names += info.name;
  }
  return names;
}

void gst_tmtrack_set_property(GObject* object, guint id, const GValue* value, GParamSpec* pspec) {
  auto* self = GST_TMTRACK(object);
  ElementState& s = *self->state;
  std::lock_guard lock(s.mutex);
  auto text = [&] { const gchar* v = g_value_get_string(value); return std::string(v ? v : ""); };
  switch (id) {
    case PROP_TRACKER: s.settings.tracker = text(); s.rebuild = true; break;
    case PROP_BOX: s.box_text = text(); s.rebuild = true; break;
    case PROP_CONFIG: s.settings.config = text(); s.rebuild = true; break;
    case PROP_SET: s.settings.sets = text(); s.rebuild = true; break;
    case PROP_CAMERA: s.settings.camera = text(); s.rebuild = true; break;
    case PROP_DRAW: s.draw = g_value_get_boolean(value); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
  }
}

void gst_tmtrack_get_property(GObject* object, guint id, GValue* value, GParamSpec* pspec) {
  auto* self = GST_TMTRACK(object);
  ElementState& s = *self->state;
  std::lock_guard lock(s.mutex);
  switch (id) {
    case PROP_TRACKER: g_value_set_string(value, s.settings.tracker.c_str()); break;
    case PROP_BOX: g_value_set_string(value, s.box_text.c_str()); break;
    case PROP_CONFIG: g_value_set_string(value, s.settings.config.c_str()); break;
    case PROP_SET: g_value_set_string(value, s.settings.sets.c_str()); break;
    case PROP_CAMERA: g_value_set_string(value, s.settings.camera.c_str()); break;
    case PROP_DRAW: g_value_set_boolean(value, s.draw); break;
    default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, pspec); break;
  }
}

void gst_tmtrack_finalize(GObject* object) {
  auto* self = GST_TMTRACK(object);
  delete self->state;
  self->state = nullptr;
  G_OBJECT_CLASS(gst_tmtrack_parent_class)->finalize(object);
}

gboolean gst_tmtrack_start(GstBaseTransform* trans) {
  auto* self = GST_TMTRACK(trans);
  ElementState& s = *self->state;
  std::lock_guard lock(s.mutex);
  // Check the settings now, so that a wrong property stops the pipeline before the first buffer.
  try {
    s.settings.box = tmtrack::gst::parse_box_property(s.box_text);
    s.tracker = std::make_unique<StreamTracker>(s.settings);
    s.rebuild = false;
    s.reset = false;
  } catch (const tmtrack::Error& e) {
    GST_ELEMENT_ERROR(self, LIBRARY, SETTINGS, ("tmtrack: %s", e.what()), (nullptr));
    return FALSE;
  }
  return TRUE;
}

gboolean gst_tmtrack_stop(GstBaseTransform* trans) {
  auto* self = GST_TMTRACK(trans);
  std::lock_guard lock(self->state->mutex);
  self->state->tracker.reset();
  self->state->rebuild = true;
  return TRUE;
}

gboolean gst_tmtrack_sink_event(GstBaseTransform* trans, GstEvent* event) {
  if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_STOP) {  // a flushing seek: the next buffer is elsewhere in time
    auto* self = GST_TMTRACK(trans);
    std::lock_guard lock(self->state->mutex);
    self->state->reset = true;
  }
  return GST_BASE_TRANSFORM_CLASS(gst_tmtrack_parent_class)->sink_event(trans, event);
}

gboolean gst_tmtrack_set_info(GstVideoFilter* filter, GstCaps*, GstVideoInfo*, GstCaps*, GstVideoInfo*) {
  auto* self = GST_TMTRACK(filter);
  std::lock_guard lock(self->state->mutex);
  self->state->reset = true;  // new size or format: positions do not carry over
  return TRUE;
}

/// The frame as the tracker takes it (BGR or grey), without a copy where the format is BGR or has a luma plane.
/// `owned` tells whether the result is a conversion (true) or a view of the buffer (false).
cv::Mat tracker_view(GstVideoFrame* frame, bool& owned) {
  const int w = GST_VIDEO_FRAME_WIDTH(frame), h = GST_VIDEO_FRAME_HEIGHT(frame);
  void* data = GST_VIDEO_FRAME_PLANE_DATA(frame, 0);
  const auto stride = static_cast<std::size_t>(GST_VIDEO_FRAME_PLANE_STRIDE(frame, 0));
  owned = false;
  switch (GST_VIDEO_FRAME_FORMAT(frame)) {
    case GST_VIDEO_FORMAT_GRAY8:
    case GST_VIDEO_FORMAT_I420:
    case GST_VIDEO_FORMAT_NV12: return cv::Mat(h, w, CV_8UC1, data, stride);
    case GST_VIDEO_FORMAT_BGR: return cv::Mat(h, w, CV_8UC3, data, stride);
    default: break;
  }
  cv::Mat bgr;
  owned = true;
  switch (GST_VIDEO_FRAME_FORMAT(frame)) {
    case GST_VIDEO_FORMAT_RGB: cv::cvtColor(cv::Mat(h, w, CV_8UC3, data, stride), bgr, cv::COLOR_RGB2BGR); break;
    case GST_VIDEO_FORMAT_BGRx:
    case GST_VIDEO_FORMAT_BGRA: cv::cvtColor(cv::Mat(h, w, CV_8UC4, data, stride), bgr, cv::COLOR_BGRA2BGR); break;
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_RGBA: cv::cvtColor(cv::Mat(h, w, CV_8UC4, data, stride), bgr, cv::COLOR_RGBA2BGR); break;
    default: break;  // not in the caps
  }
  return bgr;
}

/// Draws the track (tmtrack::draw_track: box coloured by status, centre, caption with frame, status, score) into
/// the frame in its own format: on the BGR conversion, written back; on the luma plane of grey and YUV formats.
void draw_into(GstVideoFrame* frame, const cv::Mat& view, bool owned, const tmtrack::FrameRecord& record) {
  const int w = GST_VIDEO_FRAME_WIDTH(frame), h = GST_VIDEO_FRAME_HEIGHT(frame);
  void* data = GST_VIDEO_FRAME_PLANE_DATA(frame, 0);
  const auto stride = static_cast<std::size_t>(GST_VIDEO_FRAME_PLANE_STRIDE(frame, 0));
  const GstVideoFormat format = GST_VIDEO_FRAME_FORMAT(frame);
  if (format == GST_VIDEO_FORMAT_BGR) {
    cv::Mat target(h, w, CV_8UC3, data, stride);
    tmtrack::draw_track(target, record.index, record.result);
    return;
  }
  if (view.channels() == 1) {  // GRAY8, I420, NV12: draw in colour, keep the grey of it
    cv::Mat bgr, luma(h, w, CV_8UC1, data, stride);
    cv::cvtColor(luma, bgr, cv::COLOR_GRAY2BGR);
    tmtrack::draw_track(bgr, record.index, record.result);
    cv::cvtColor(bgr, luma, cv::COLOR_BGR2GRAY);  // same size and type: written into the plane
    return;
  }
  cv::Mat bgr = owned ? view : view.clone();
  tmtrack::draw_track(bgr, record.index, record.result);
  if (format == GST_VIDEO_FORMAT_RGB) {
    cv::Mat target(h, w, CV_8UC3, data, stride);
    cv::cvtColor(bgr, target, cv::COLOR_BGR2RGB);
    return;
  }
  // 4 bytes per pixel: copy B, G, R into their positions, leaving the x/alpha byte alone.
  cv::Mat target(h, w, CV_8UC4, data, stride);
  const bool rgb_order = format == GST_VIDEO_FORMAT_RGBx || format == GST_VIDEO_FORMAT_RGBA;
  const int pairs[] = {0, rgb_order ? 2 : 0, 1, 1, 2, rgb_order ? 0 : 2};
  cv::mixChannels(&bgr, 1, &target, 1, pairs, 3);
}

constexpr double kDegrees = 180.0 / std::numbers::pi;

/// The result's fields as a structure named `name` (the ROI meta's params and the bus message share them).
GstStructure* result_structure(const char* name, const tmtrack::gst::StreamOutput& out, GstClockTime pts,
                               double process_ms) {
  const tmtrack::TrackResult& r = out.record.result;
  GstStructure* st = gst_structure_new(name, "frame", G_TYPE_UINT64, static_cast<guint64>(out.record.index), "pts",
                                       G_TYPE_UINT64, static_cast<guint64>(pts), "status", G_TYPE_STRING,
                                       std::string(tmtrack::to_string(r.status)).c_str(), "score", G_TYPE_DOUBLE,
                                       r.score, "has-box", G_TYPE_BOOLEAN, r.box.has_value(), "update-ms",
                                       G_TYPE_DOUBLE, r.update_ms, "process-ms", G_TYPE_DOUBLE, process_ms, nullptr);
  if (r.box) {
    gst_structure_set(st, "x", G_TYPE_DOUBLE, r.box->x, "y", G_TYPE_DOUBLE, r.box->y, "width", G_TYPE_DOUBLE,
                      r.box->width, "height", G_TYPE_DOUBLE, r.box->height, nullptr);
  }
  if (out.bearing) {
    gst_structure_set(st, "alpha-deg", G_TYPE_DOUBLE, out.bearing->alpha * kDegrees, "beta-deg", G_TYPE_DOUBLE,
                      out.bearing->beta * kDegrees, nullptr);
  }
  if (!out.record.error.empty()) gst_structure_set(st, "error", G_TYPE_STRING, out.record.error.c_str(), nullptr);
  return st;
}

GstFlowReturn gst_tmtrack_transform_frame_ip(GstVideoFilter* filter, GstVideoFrame* frame) {
  const auto start = std::chrono::steady_clock::now();
  auto* self = GST_TMTRACK(filter);
  ElementState& s = *self->state;
  std::unique_lock lock(s.mutex);
  tmtrack::gst::StreamOutput out;
  bool owned = false;
  cv::Mat view;
  try {
    if (s.rebuild || !s.tracker) {
      s.settings.box = tmtrack::gst::parse_box_property(s.box_text);
      s.tracker = std::make_unique<StreamTracker>(s.settings);
      s.rebuild = false;
      s.reset = false;
    } else if (s.reset) {
      s.tracker->reset();
      s.reset = false;
    }
    view = tracker_view(frame, owned);
    // Trackers may keep a frame (the detector keeps the previous one): give them pixels they own.
    out = s.tracker->process(owned ? view : view.clone());
  } catch (const tmtrack::Error& e) {
    GST_ELEMENT_ERROR(self, LIBRARY, SETTINGS, ("tmtrack: %s", e.what()), (nullptr));
    return GST_FLOW_ERROR;
  } catch (const cv::Exception& e) {
    GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("tmtrack: OpenCV failed: %s", e.what()), (nullptr));
    return GST_FLOW_ERROR;
  } catch (const std::exception& e) {  // no exception crosses into GStreamer's C
    GST_ELEMENT_ERROR(self, LIBRARY, FAILED, ("tmtrack: %s", e.what()), (nullptr));
    return GST_FLOW_ERROR;
  }
  const bool draw = s.draw;
  lock.unlock();
  if (!out.record.error.empty()) GST_WARNING_OBJECT(self, "frame %zu: %s", out.record.index, out.record.error.c_str());
  if (draw) draw_into(frame, view, owned, out.record);

  const double process_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  GstBuffer* buffer = frame->buffer;
  const GstClockTime pts = GST_BUFFER_PTS(buffer);
  if (out.record.result.box) {
    const tmtrack::Box b = tmtrack::clip(*out.record.result.box, {GST_VIDEO_FRAME_WIDTH(frame),
                                                                  GST_VIDEO_FRAME_HEIGHT(frame)});
    const auto round = [](double v) { return static_cast<guint>(std::lround(std::max(0.0, v))); };
    GstVideoRegionOfInterestMeta* meta =
        gst_buffer_add_video_region_of_interest_meta(buffer, "tmtrack", round(b.x), round(b.y), round(b.width),
                                                     round(b.height));
    gst_video_region_of_interest_meta_add_param(meta, result_structure("tmtrack", out, pts, process_ms));
  }
  gst_element_post_message(GST_ELEMENT(self),
                           gst_message_new_element(GST_OBJECT(self), result_structure("tmtrack", out, pts, process_ms)));
  return GST_FLOW_OK;
}

}  // namespace

static void gst_tmtrack_class_init(GstTmtrackClass* klass) {
  auto* gobject_class = G_OBJECT_CLASS(klass);
  auto* element_class = GST_ELEMENT_CLASS(klass);
  auto* trans_class = GST_BASE_TRANSFORM_CLASS(klass);
  auto* filter_class = GST_VIDEO_FILTER_CLASS(klass);
  gobject_class->set_property = gst_tmtrack_set_property;
  gobject_class->get_property = gst_tmtrack_get_property;
  gobject_class->finalize = gst_tmtrack_finalize;

  const auto flags = static_cast<GParamFlags>(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);
  static const std::string tracker_blurb =
      "Tracker name, one of: " + tracker_names() +
      " (`tmtrack trackers` describes them). Empty: the config file's `tracker:`, else " +
      tmtrack::gst::kDefaultTracker + ". A change while playing starts a new track at the next buffer";
  g_object_class_install_property(gobject_class, PROP_TRACKER,
                                  g_param_spec_string("tracker", "Tracker", tracker_blurb.c_str(), "", flags));
  g_object_class_install_property(
      gobject_class, PROP_BOX,
      g_param_spec_string("box", "Initial box",
                          "Initial box x,y,w,h in 0-based pixels of the first buffer (w, h > 0), e.g. 120,80,40,40. "
                          "Empty or \"none\": start on the first object the moving-object detector finds and that "
                          "has settled (its section `detector` of config/set tunes it). A new box while playing "
                          "re-initialises the track at the next buffer",
                          "", flags));
  g_object_class_install_property(
      gobject_class, PROP_CONFIG,
      g_param_spec_string("config", "Configuration file",
                          "YAML configuration file, as `tmtrack track --config` (sections per tracker and "
                          "`detector`, see docs/config.md). Empty: the defaults",
                          "", flags));
  g_object_class_install_property(
      gobject_class, PROP_SET,
      g_param_spec_string("set", "Parameter overrides",
                          "Overrides section.field=value, as `tmtrack track --set`, several separated by ';' or "
                          "spaces, e.g. \"dtm.blend_weight=0.9;detector.min_area=40\". Applied after the config file",
                          "", flags));
  g_object_class_install_property(
      gobject_class, PROP_DRAW,
      g_param_spec_boolean("draw", "Draw",
                           "Draw the box (coloured by status), its centre and a caption with frame, status and score "
                           "into the video. Off: the pixels pass unchanged",
                           FALSE, flags));
  g_object_class_install_property(
      gobject_class, PROP_CAMERA,
      g_param_spec_string("camera", "Camera file",
                          "Camera file as `tmtrack track --camera` (sensor_width_mm, sensor_height_mm, focal_mm, width, "
                          "height[, u0, v0], or an OpenCV calibration): adds alpha-deg, beta-deg (azimuth, elevation "
                          "of the box centre, Cai et al. 2015 Eq. (18)) to the messages and metas. Empty: no angles",
                          "", flags));

  gst_element_class_set_static_metadata(
      element_class, "tmtrack", "Filter/Analyzer/Video",
      "Tracks one target by template matching (tmtrack's dtm, rtm) or with OpenCV's trackers; the box, status and "
      "score go to a GstVideoRegionOfInterestMeta per buffer and an element message `tmtrack` on the bus",
      "tmtrack");
  GstCaps* caps = gst_caps_from_string(kCaps);
  gst_element_class_add_pad_template(element_class, gst_pad_template_new("sink", GST_PAD_SINK, GST_PAD_ALWAYS, caps));
  gst_element_class_add_pad_template(element_class, gst_pad_template_new("src", GST_PAD_SRC, GST_PAD_ALWAYS, caps));
  gst_caps_unref(caps);

  trans_class->start = GST_DEBUG_FUNCPTR(gst_tmtrack_start);
  trans_class->stop = GST_DEBUG_FUNCPTR(gst_tmtrack_stop);
  trans_class->sink_event = GST_DEBUG_FUNCPTR(gst_tmtrack_sink_event);
  trans_class->passthrough_on_same_caps = FALSE;
  filter_class->set_info = GST_DEBUG_FUNCPTR(gst_tmtrack_set_info);
  filter_class->transform_frame_ip = GST_DEBUG_FUNCPTR(gst_tmtrack_transform_frame_ip);
}

static void gst_tmtrack_init(GstTmtrack* self) {
  self->state = new ElementState();
  gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
}

gboolean gst_tmtrack_register(GstPlugin* plugin) {
  return gst_element_register(plugin, "tmtrack", GST_RANK_NONE, GST_TYPE_TMTRACK);
}

gboolean gst_tmtrack_plugin_init(GstPlugin* plugin) {
  GST_DEBUG_CATEGORY_INIT(gst_tmtrack_debug, "tmtrack", 0, "tmtrack tracking element");
  return gst_tmtrack_register(plugin);
}
