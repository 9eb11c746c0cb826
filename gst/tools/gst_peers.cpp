// tmtrack_gst_peers: the element tmtrack beside gst-plugins-bad's cvtracker in the same pipeline on the same video.
// For each sequence and each element: the pipeline's frames per second (decode, convert, track, fakesink without
// sync), the element's own time per buffer (pad probes on its sink and src pads: the same instrument for every
// element), and the OTB success AUC of the boxes it attaches as GstVideoRegionOfInterestMeta (what a downstream
// element reads; integers for both). Usage (scripts/gst-peers.sh makes the videos):
//   tmtrack_gst_peers OUT.json OTB_FOLDER VIDEO.mp4 [OTB_FOLDER VIDEO.mp4 ...]
#include <gst/gst.h>
#include <gst/video/gstvideometa.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gsttmtrack.hpp"
#include "tmtrack/eval/metrics.hpp"
#include "tmtrack/io/otb.hpp"
#include "tmtrack/track/run.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Probe {
  Clock::time_point entered;
  std::vector<double> element_ms;
  std::vector<double> own_ms;  ///< tmtrack's process-ms (its ROI meta's params), measured inside the element
  std::vector<std::optional<tmtrack::Box>> boxes;
};

GstPadProbeReturn on_sink(GstPad*, GstPadProbeInfo*, gpointer data) {
  static_cast<Probe*>(data)->entered = Clock::now();
  return GST_PAD_PROBE_OK;
}

GstPadProbeReturn on_src(GstPad*, GstPadProbeInfo* info, gpointer data) {
  auto* p = static_cast<Probe*>(data);
  p->element_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - p->entered).count());
  GstBuffer* buffer = GST_PAD_PROBE_INFO_BUFFER(info);
  const GstVideoRegionOfInterestMeta* roi = gst_buffer_get_video_region_of_interest_meta(buffer);
  if (roi) {
    if (const GstStructure* params = gst_video_region_of_interest_meta_get_param(
            const_cast<GstVideoRegionOfInterestMeta*>(roi), "tmtrack")) {
      double own = 0.0;
      if (gst_structure_get_double(params, "process-ms", &own)) p->own_ms.push_back(own);
    }
  }
  if (roi && roi->w > 0 && roi->h > 0) {
    p->boxes.push_back(tmtrack::Box{static_cast<double>(roi->x), static_cast<double>(roi->y),
                                    static_cast<double>(roi->w), static_cast<double>(roi->h)});
  } else {
    p->boxes.push_back(std::nullopt);
  }
  return GST_PAD_PROBE_OK;
}

struct Result {
  std::size_t frames = 0;
  double seconds = 0.0;
  tmtrack::TimingStats element;
  tmtrack::TimingStats own;  ///< tmtrack only: its own process-ms
  tmtrack::OnePassScores scores;
  std::string error;
};

Result run(const std::string& video, const std::string& element, const tmtrack::BoxSequence& truth) {
  const std::string desc = "filesrc location=" + video +
                           " ! decodebin ! videoconvert ! video/x-raw,format=RGB ! " + element +
                           " name=subject ! fakesink sync=false";
  Result r;
  GError* err = nullptr;
  GstElement* pipeline = gst_parse_launch(desc.c_str(), &err);
  if (err) {
    r.error = err->message;
    g_error_free(err);
    return r;
  }
  GstElement* subject = gst_bin_get_by_name(GST_BIN(pipeline), "subject");
  Probe probe;
  GstPad* sink = gst_element_get_static_pad(subject, "sink");
  GstPad* src = gst_element_get_static_pad(subject, "src");
  gst_pad_add_probe(sink, GST_PAD_PROBE_TYPE_BUFFER, on_sink, &probe, nullptr);
  gst_pad_add_probe(src, GST_PAD_PROBE_TYPE_BUFFER, on_src, &probe, nullptr);
  GstBus* bus = gst_element_get_bus(pipeline);
  // tmtrack's element messages are consumed in the streaming thread: this tool reads the boxes from the metas, and
  // a message queued for the waiting main thread wakes it on every buffer (milliseconds on a loaded machine).
  gst_bus_set_sync_handler(
      bus,
      [](GstBus*, GstMessage* m, gpointer) {
        return GST_MESSAGE_TYPE(m) == GST_MESSAGE_ELEMENT ? GST_BUS_DROP : GST_BUS_PASS;
      },
      nullptr, nullptr);
  const auto start = Clock::now();
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  GstMessage* msg = gst_bus_timed_pop_filtered(bus, 600 * GST_SECOND,
                                               static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS));
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (!msg) {
    r.error = "timeout";
  } else if (GST_MESSAGE_TYPE(msg) == GST_MESSAGE_ERROR) {
    GError* e = nullptr;
    gst_message_parse_error(msg, &e, nullptr);
    r.error = e ? e->message : "error";
    if (e) g_error_free(e);
  }
  if (msg) gst_message_unref(msg);
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(sink);
  gst_object_unref(src);
  gst_object_unref(subject);
  gst_object_unref(bus);
  gst_object_unref(pipeline);
  r.frames = probe.boxes.size();
  r.element = tmtrack::timing_stats({probe.element_ms.begin(), probe.element_ms.end()});
  r.own = tmtrack::timing_stats({probe.own_ms.begin(), probe.own_ms.end()});
  tmtrack::OnePassAccumulator acc;
  for (std::size_t i = 0; i < probe.boxes.size(); ++i) acc.add(probe.boxes[i], i < truth.size() ? truth[i] : std::nullopt);
  r.scores = acc.scores();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4 || argc % 2 != 0) {
    std::fprintf(stderr, "usage: %s OUT.json OTB_FOLDER VIDEO.mp4 [OTB_FOLDER VIDEO.mp4 ...]\n", argv[0]);
    return 2;
  }
  gst_init(&argc, &argv);
  gst_plugin_register_static(GST_VERSION_MAJOR, GST_VERSION_MINOR, "tmtrack", "tmtrack", gst_tmtrack_plugin_init,
                             "peers", "unknown", "tmtrack", "tmtrack", "tmtrack");
  if (GstElementFactory* f = gst_element_factory_find("cvtracker")) {
    gst_object_unref(f);
  } else {
    std::fprintf(stderr, "cvtracker is not installed (Debian gstreamer1.0-opencv; make deps installs it)\n");
    return 1;
  }
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  std::map<std::string, std::vector<double>> auc, fps, ms;
  std::printf("| sequence | element | frames | pipeline fps | element ms/buffer (mean, median) | success AUC |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string folder = argv[i], video = argv[i + 1];
    const tmtrack::BoxSequence truth = tmtrack::read_otb_boxes(folder + "/groundtruth_rect.txt");
    const tmtrack::Box b = *truth.front();
    const auto x = std::lround(b.x), y = std::lround(b.y), w = std::lround(b.width), h = std::lround(b.height);
    const std::string box = std::to_string(x) + "," + std::to_string(y) + "," + std::to_string(w) + "," + std::to_string(h);
    const std::string cv_box = "object-initial-x=" + std::to_string(x) + " object-initial-y=" + std::to_string(y) +
                               " object-initial-width=" + std::to_string(w) +
                               " object-initial-height=" + std::to_string(h) + " draw-rect=false";
    const std::vector<std::pair<std::string, std::string>> elements = {
        {"tmtrack tracker=dtm", "tmtrack tracker=dtm box=" + box},
        {"cvtracker algorithm=csrt", "cvtracker algorithm=CSRT " + cv_box},
        {"cvtracker algorithm=kcf", "cvtracker algorithm=KCF " + cv_box},
        {"cvtracker algorithm=medianflow", "cvtracker algorithm=MedianFlow " + cv_box},
    };
    const std::string name = folder.substr(folder.find_last_of('/') + 1);
    for (const auto& [label, element] : elements) {
      const Result r = run(video, element, truth);
      if (!r.error.empty()) {
        std::fprintf(stderr, "%s on %s: %s\n", label.c_str(), name.c_str(), r.error.c_str());
        return 1;
      }
      const double f = static_cast<double>(r.frames) / r.seconds;
      std::printf("| %s | %s | %zu | %.1f | %.2f, %.2f | %.3f |\n", name.c_str(), label.c_str(), r.frames, f,
                  r.element.mean, r.element.median, r.scores.auc);
      if (r.own.count > 0) std::fprintf(stderr, "  %s: process-ms inside the element: mean %.2f, median %.2f\n",
                                        label.c_str(), r.own.mean, r.own.median);
      std::fflush(stdout);
      auc[label].push_back(r.scores.auc);
      fps[label].push_back(f);
      ms[label].push_back(r.element.mean);
      out.push_back({{"sequence", name}, {"element", label}, {"frames", r.frames}, {"pipeline_fps", f},
                     {"element_ms_mean", r.element.mean}, {"element_ms_median", r.element.median},
                     {"auc", r.scores.auc}});
    }
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  };
  const double ref_ms = mean(ms["tmtrack tracker=dtm"]), ref_auc = mean(auc["tmtrack tracker=dtm"]);
  std::printf("\n| element | mean pipeline fps | mean element ms/buffer | its ms / dtm's | mean AUC | its AUC / dtm's |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (const auto& label : {"tmtrack tracker=dtm", "cvtracker algorithm=csrt", "cvtracker algorithm=kcf",
                            "cvtracker algorithm=medianflow"}) {
    std::printf("| %s | %.1f | %.2f | %.2f | %.3f | %.2f |\n", label, mean(fps[label]), mean(ms[label]),
                mean(ms[label]) / ref_ms, mean(auc[label]), ref_auc > 0 ? mean(auc[label]) / ref_auc : 0.0);
  }
  std::ofstream(argv[1]) << out.dump(2) << "\n";
  return 0;
}
