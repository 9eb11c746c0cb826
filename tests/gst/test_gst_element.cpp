// The GStreamer element `tmtrack` (gst/): the same boxes as the CLI on the same decoded frames, independence of
// several elements, formats by caps, re-initialisation on caps changes, flushes and new boxes, metas, messages,
// drawing, camera angles, clear errors, and a soak of random caps, flushes, boxes and garbage pixels.
#include <gst/check/gstharness.h>
#include <gst/video/gstvideometa.h>
#include <gst/video/video.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli/cli_runner.hpp"
#include "gst_support.hpp"
#include "tmtrack/camera/angles.hpp"

namespace tmtrack::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFootball = "OTB_Football1";  // 74 frames, 352x288
constexpr const char* kFootballBox = "152,104,26,43";  // its first ground-truth box, 0-based
constexpr const char* kDeer = "OTB_Deer";  // 71 frames, 704x400
constexpr const char* kDeerBox = "305,4,95,65";

/// Skips the test unless the elements the pipelines use are installed (make deps installs them).
#define REQUIRE_ELEMENTS(...)                                                                                   \
  do {                                                                                                          \
    std::string missing_;                                                                                       \
    if (!have_elements({__VA_ARGS__}, &missing_)) {                                                             \
      GTEST_SKIP() << "GStreamer element '" << missing_ << "' is not installed; make deps installs it "         \
                   << "(gstreamer1.0-plugins-good/-ugly/-libav/-opencv)";                                       \
    }                                                                                                           \
  } while (0)

/// The decoding part shared by the element's pipeline and the CLI's source: the same decoder, the same BGR.
std::string decode(const fs::path& mp4) {
  return "filesrc location=" + mp4.string() + " ! decodebin ! videoconvert ! video/x-raw,format=BGR";
}

/// The test video of a sequence, encoded once per test process.
fs::path video_of(const std::string& sequence) {
  struct Videos {
    fs::path dir = fs::temp_directory_path() / ("tmtrack_gst_" + std::to_string(::getpid()));
    std::map<std::string, fs::path> made;
    ~Videos() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  };
  static Videos videos;
  auto& made = videos.made;
  if (auto it = made.find(sequence); it != made.end()) return it->second;
  const fs::path dir = videos.dir;
  fs::create_directories(dir);
  const fs::path mp4 = dir / (sequence + ".mp4");
  const std::string error = encode_sequence(datasets() / sequence, 1000, mp4);
  EXPECT_EQ(error, "") << "encoding " << sequence;
  made[sequence] = mp4;
  return mp4;
}

struct CsvBox {
  double x, y, w, h;
  std::string status;
};

/// The boxes of `tmtrack track --csv` (frame,name,x,y,w,h,cx,cy,score,status,...).
std::vector<CsvBox> read_csv(const fs::path& csv) {
  std::vector<CsvBox> rows;
  const auto lines = lines_of(csv);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> f;
    std::stringstream ss(lines[i]);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (f.size() < 10) continue;
    rows.push_back({std::stod(f[2]), std::stod(f[3]), std::stod(f[4]), std::stod(f[5]), f[9]});
  }
  return rows;
}

void expect_same_boxes(const std::vector<TrackMessage>& got, const std::vector<TrackMessage>& want,
                       const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].frame, want[i].frame) << what;
    ASSERT_EQ(got[i].has_box, want[i].has_box) << what << " frame " << i;
    ASSERT_EQ(got[i].status, want[i].status) << what << " frame " << i;
    if (!got[i].has_box) continue;
    EXPECT_EQ(got[i].x, want[i].x) << what << " frame " << i;
    EXPECT_EQ(got[i].y, want[i].y) << what << " frame " << i;
    EXPECT_EQ(got[i].width, want[i].width) << what << " frame " << i;
    EXPECT_EQ(got[i].height, want[i].height) << what << " frame " << i;
  }
}

// The element on a real sequence's H.264 video gives, through its bus messages, the boxes `tmtrack track` gives
// on the same decoded frames (the CLI reading the same decoding pipeline through appsink), within 0.01 px.
TEST(GstElement, SameBoxesAsCliOnTheSameFrames) {
  REQUIRE_ELEMENTS("x264enc", "mp4mux", "avdec_h264", "jpegdec", "multifilesrc");
  const fs::path mp4 = video_of(kFootball);
  const PipelineRun run =
      run_pipeline(decode(mp4) + " ! tmtrack name=t tracker=dtm box=" + kFootballBox + " ! fakesink");
  ASSERT_EQ(run.error, "");
  const auto messages = run.of("t");
  ASSERT_EQ(messages.size(), 74u);

  const fs::path dir = fresh_dir("gst_same_boxes");
  const CliResult cli = run_cli("track \"" + decode(mp4) + " ! appsink\" -t dtm --box " + kFootballBox + " --csv " +
                                (dir / "cli.csv").string() + " -q");
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  const auto rows = read_csv(dir / "cli.csv");
  ASSERT_EQ(rows.size(), messages.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    // A frame without a box (dtm lost the target) is one in both; x264's output, and so where dtm loses the
    // target, may differ between two encodings of the same frames.
    ASSERT_EQ(messages[i].has_box, !std::isnan(rows[i].x)) << "frame " << i;
    EXPECT_EQ(messages[i].frame, i);
    EXPECT_EQ(messages[i].status, rows[i].status) << "frame " << i;
    if (!messages[i].has_box) continue;
    EXPECT_NEAR(messages[i].x, rows[i].x, 0.01) << "frame " << i;
    EXPECT_NEAR(messages[i].y, rows[i].y, 0.01) << "frame " << i;
    EXPECT_NEAR(messages[i].width, rows[i].w, 0.01) << "frame " << i;
    EXPECT_NEAR(messages[i].height, rows[i].h, 0.01) << "frame " << i;
  }
}

// Two streams in one pipeline, each with its own element and tracker, give each stream's single-stream results;
// two elements on one stream behind a tee (two targets) give what each gives alone.
TEST(GstElement, SeveralElementsAreIndependent) {
  REQUIRE_ELEMENTS("x264enc", "mp4mux", "avdec_h264", "jpegdec", "multifilesrc", "tee", "queue");
  const fs::path football = video_of(kFootball), deer = video_of(kDeer);
  const std::string a = decode(football) + " ! tmtrack name=a tracker=dtm box=" + kFootballBox + " ! fakesink";
  const std::string b = decode(deer) + " ! tmtrack name=b tracker=rtm box=" + kDeerBox + " ! fakesink";
  const PipelineRun alone_a = run_pipeline(a), alone_b = run_pipeline(b), both = run_pipeline(a + "  " + b);
  ASSERT_EQ(alone_a.error, "");
  ASSERT_EQ(alone_b.error, "");
  ASSERT_EQ(both.error, "");
  ASSERT_EQ(alone_a.of("a").size(), 74u);
  ASSERT_EQ(alone_b.of("b").size(), 71u);
  expect_same_boxes(both.of("a"), alone_a.of("a"), "stream a");
  expect_same_boxes(both.of("b"), alone_b.of("b"), "stream b");

  const std::string second_box = "200,60,30,30";
  const PipelineRun tee = run_pipeline(decode(football) + " ! tee name=split split. ! queue ! tmtrack name=t1 " +
                                       "tracker=dtm box=" + kFootballBox + " ! fakesink split. ! queue ! tmtrack " +
                                       "name=t2 tracker=dtm box=" + second_box + " ! fakesink");
  const PipelineRun t2_alone =
      run_pipeline(decode(football) + " ! tmtrack name=t2 tracker=dtm box=" + second_box + " ! fakesink");
  ASSERT_EQ(tee.error, "");
  ASSERT_EQ(t2_alone.error, "");
  expect_same_boxes(tee.of("t1"), alone_a.of("a"), "tee target 1");
  expect_same_boxes(tee.of("t2"), t2_alone.of("t2"), "tee target 2");
}

// --- GstHarness: buffers pushed by hand ---------------------------------------------------------------------

/// The first `n` frames of a sequence as BGR images.
std::vector<cv::Mat> frames_of(const std::string& sequence, int n) {
  std::vector<cv::Mat> frames;
  for (int i = 1; i <= n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%04d.jpg", i);
    frames.push_back(cv::imread((datasets() / sequence / "img" / name).string(), cv::IMREAD_COLOR));
  }
  return frames;
}

/// `bgr` as a buffer of `format` (luma formats carry the grey image of cv::cvtColor as their Y plane).
GstBuffer* make_buffer(const cv::Mat& bgr, GstVideoFormat format) {
  GstVideoInfo info;
  gst_video_info_set_format(&info, format, static_cast<guint>(bgr.cols), static_cast<guint>(bgr.rows));
  GstBuffer* buffer = gst_buffer_new_allocate(nullptr, info.size, nullptr);
  GstVideoFrame frame;
  gst_video_frame_map(&frame, &info, buffer, GST_MAP_WRITE);
  auto plane = [&](int p, int rows, int cols, int type) {
    return cv::Mat(rows, cols, type, GST_VIDEO_FRAME_PLANE_DATA(&frame, p),
                   static_cast<std::size_t>(GST_VIDEO_FRAME_PLANE_STRIDE(&frame, p)));
  };
  const int w = bgr.cols, h = bgr.rows;
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  switch (format) {
    case GST_VIDEO_FORMAT_GRAY8: grey.copyTo(plane(0, h, w, CV_8UC1)); break;
    case GST_VIDEO_FORMAT_BGR: bgr.copyTo(plane(0, h, w, CV_8UC3)); break;
    case GST_VIDEO_FORMAT_RGB: { cv::Mat t = plane(0, h, w, CV_8UC3); cv::cvtColor(bgr, t, cv::COLOR_BGR2RGB); break; }
    case GST_VIDEO_FORMAT_BGRx:
    case GST_VIDEO_FORMAT_BGRA: { cv::Mat t = plane(0, h, w, CV_8UC4); cv::cvtColor(bgr, t, cv::COLOR_BGR2BGRA); break; }
    case GST_VIDEO_FORMAT_RGBx:
    case GST_VIDEO_FORMAT_RGBA: { cv::Mat t = plane(0, h, w, CV_8UC4); cv::cvtColor(bgr, t, cv::COLOR_BGR2RGBA); break; }
    case GST_VIDEO_FORMAT_I420:
    case GST_VIDEO_FORMAT_NV12: {
      cv::Mat yuv, half;  // chroma at half resolution, any even size
      cv::cvtColor(bgr, yuv, cv::COLOR_BGR2YUV);
      cv::resize(yuv, half, {w / 2, h / 2}, 0, 0, cv::INTER_AREA);
      cv::Mat channels[3];
      cv::split(half, channels);
      grey.copyTo(plane(0, h, w, CV_8UC1));
      if (format == GST_VIDEO_FORMAT_I420) {
        channels[1].copyTo(plane(1, h / 2, w / 2, CV_8UC1));
        channels[2].copyTo(plane(2, h / 2, w / 2, CV_8UC1));
      } else {
        cv::Mat uv = plane(1, h / 2, w / 2, CV_8UC2);
        const cv::Mat parts[] = {channels[1], channels[2]};
        cv::merge(parts, 2, uv);
      }
      break;
    }
    default: ADD_FAILURE() << "format not handled by the test";
  }
  gst_video_frame_unmap(&frame);
  return buffer;
}

std::string caps_of(GstVideoFormat format, int w, int h) {
  return std::string("video/x-raw,format=") + gst_video_format_to_string(format) + ",width=" + std::to_string(w) +
         ",height=" + std::to_string(h) + ",framerate=30/1";
}

/// A harness around one `tmtrack` element with a bus to read its messages from.
struct Harness {
  GstHarness* h;
  GstBus* bus;
  explicit Harness(const std::string& properties) {
    ensure_gst();
    GstElement* element = gst_element_factory_make("tmtrack", nullptr);
    std::stringstream ss(properties);
    for (std::string item; ss >> item;) {
      const auto eq = item.find('=');
      gst_util_set_object_arg(G_OBJECT(element), item.substr(0, eq).c_str(), item.substr(eq + 1).c_str());
    }
    h = gst_harness_new_with_element(element, "sink", "src");
    gst_object_unref(element);
    bus = gst_bus_new();
    gst_element_set_bus(h->element, bus);
  }
  ~Harness() {
    gst_element_set_bus(h->element, nullptr);
    gst_harness_teardown(h);
    gst_object_unref(bus);
  }
  Harness(const Harness&) = delete;
  Harness& operator=(const Harness&) = delete;

  /// Pushes one frame; returns the flow and, on success, the element's message (and the output buffer's meta).
  GstFlowReturn push(const cv::Mat& bgr, GstVideoFormat format, TrackMessage* message = nullptr,
                     GstVideoRegionOfInterestMeta* roi_copy = nullptr, bool* has_roi = nullptr) {
    const GstFlowReturn flow = gst_harness_push(h, make_buffer(bgr, format));
    if (flow != GST_FLOW_OK) return flow;
    GstBuffer* out = gst_harness_pull(h);
    if (has_roi) {
      GstVideoRegionOfInterestMeta* meta = gst_buffer_get_video_region_of_interest_meta(out);
      *has_roi = meta != nullptr;
      if (meta && roi_copy) *roi_copy = *meta;
      if (meta && message) {
        const GstStructure* p = gst_video_region_of_interest_meta_get_param(meta, "tmtrack");
        EXPECT_NE(p, nullptr) << "the ROI meta carries the result's params";
      }
    }
    gst_buffer_unref(out);
    if (message) {
      GstMessage* msg = gst_bus_pop_filtered(bus, GST_MESSAGE_ELEMENT);
      EXPECT_NE(msg, nullptr) << "one message per buffer";
      if (msg) {
        *message = parse_track_structure(gst_message_get_structure(msg), GST_OBJECT_NAME(GST_MESSAGE_SRC(msg)));
        gst_message_unref(msg);
      }
    }
    return flow;
  }
};

std::vector<TrackMessage> track_in_format(const std::vector<cv::Mat>& frames, GstVideoFormat format) {
  Harness hr(std::string("tracker=dtm box=") + kFootballBox);
  gst_harness_set_src_caps_str(hr.h, caps_of(format, frames[0].cols, frames[0].rows).c_str());
  std::vector<TrackMessage> out;
  for (const auto& f : frames) {
    TrackMessage m;
    EXPECT_EQ(hr.push(f, format, &m), GST_FLOW_OK) << gst_video_format_to_string(format);
    out.push_back(m);
  }
  return out;
}

// Every format the caps allow tracks: the colour formats give the boxes of BGR (the same pixels after conversion),
// the luma formats (GRAY8, and the Y plane of I420, NV12) give those of GRAY8.
TEST(GstElement, FormatsByCaps) {
  const auto frames = frames_of(kFootball, 20);
  const auto bgr = track_in_format(frames, GST_VIDEO_FORMAT_BGR);
  for (GstVideoFormat f : {GST_VIDEO_FORMAT_RGB, GST_VIDEO_FORMAT_BGRx, GST_VIDEO_FORMAT_RGBx, GST_VIDEO_FORMAT_BGRA,
                           GST_VIDEO_FORMAT_RGBA}) {
    expect_same_boxes(track_in_format(frames, f), bgr, gst_video_format_to_string(f));
  }
  const auto grey = track_in_format(frames, GST_VIDEO_FORMAT_GRAY8);
  ASSERT_EQ(grey.size(), 20u);
  EXPECT_EQ(grey.back().status, "tracking");
  for (GstVideoFormat f : {GST_VIDEO_FORMAT_I420, GST_VIDEO_FORMAT_NV12}) {
    expect_same_boxes(track_in_format(frames, f), grey, gst_video_format_to_string(f));
  }
}

// Each buffer carries a GstVideoRegionOfInterestMeta with the box (rounded, within the frame) and the result as
// its params; the message's fields match.
TEST(GstElement, RegionOfInterestMetaPerBuffer) {
  const auto frames = frames_of(kFootball, 5);
  Harness hr(std::string("tracker=dtm box=") + kFootballBox);
  gst_harness_set_src_caps_str(hr.h, caps_of(GST_VIDEO_FORMAT_BGR, 352, 288).c_str());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    TrackMessage m;
    GstVideoRegionOfInterestMeta roi{};
    bool has_roi = false;
    ASSERT_EQ(hr.push(frames[i], GST_VIDEO_FORMAT_BGR, &m, &roi, &has_roi), GST_FLOW_OK);
    ASSERT_TRUE(has_roi);
    ASSERT_TRUE(m.has_box);
    EXPECT_EQ(m.frame, i);
    EXPECT_EQ(g_quark_to_string(roi.roi_type), std::string("tmtrack"));
    EXPECT_EQ(roi.x, static_cast<guint>(std::lround(m.x)));
    EXPECT_EQ(roi.y, static_cast<guint>(std::lround(m.y)));
    EXPECT_EQ(roi.w, static_cast<guint>(std::lround(m.width)));
    EXPECT_EQ(roi.h, static_cast<guint>(std::lround(m.height)));
    EXPECT_GE(m.score, 0.0);
    EXPECT_LE(m.score, 1.0);
  }
}

// A caps change mid-stream (another size) re-initialises: frame count from 0, the track starts again at the box.
// A flushing seek (FLUSH_START/FLUSH_STOP) does the same. A new box while playing starts a track there.
TEST(GstElement, CapsChangeFlushAndNewBoxReinitialise) {
  const auto frames = frames_of(kFootball, 6);
  Harness hr(std::string("tracker=dtm box=") + kFootballBox);
  gst_harness_set_src_caps_str(hr.h, caps_of(GST_VIDEO_FORMAT_BGR, 352, 288).c_str());
  TrackMessage m;
  for (int i = 0; i < 3; ++i) ASSERT_EQ(hr.push(frames[i], GST_VIDEO_FORMAT_BGR, &m), GST_FLOW_OK);
  ASSERT_EQ(m.frame, 2u);
  ASSERT_NE(m.score, 1.0);  // tracked, not the initial box

  cv::Mat half;
  cv::resize(frames[3], half, {176, 144});
  gst_harness_set_src_caps_str(hr.h, caps_of(GST_VIDEO_FORMAT_GRAY8, 176, 144).c_str());
  ASSERT_EQ(hr.push(half, GST_VIDEO_FORMAT_GRAY8, &m), GST_FLOW_OK);
  EXPECT_EQ(m.frame, 0u);
  EXPECT_EQ(m.score, 1.0);
  EXPECT_EQ(m.x, 152.0);
  EXPECT_EQ(m.width, 176.0 - 152.0);  // clipped to the smaller frame
  cv::resize(frames[4], half, {176, 144});
  ASSERT_EQ(hr.push(half, GST_VIDEO_FORMAT_GRAY8, &m), GST_FLOW_OK);
  EXPECT_EQ(m.frame, 1u);

  ASSERT_TRUE(gst_harness_push_event(hr.h, gst_event_new_flush_start()));
  ASSERT_TRUE(gst_harness_push_event(hr.h, gst_event_new_flush_stop(TRUE)));
  GstSegment segment;
  gst_segment_init(&segment, GST_FORMAT_TIME);
  ASSERT_TRUE(gst_harness_push_event(hr.h, gst_event_new_segment(&segment)));
  ASSERT_EQ(hr.push(half, GST_VIDEO_FORMAT_GRAY8, &m), GST_FLOW_OK);
  EXPECT_EQ(m.frame, 0u) << "a flush resets the track";
  EXPECT_EQ(m.score, 1.0);

  g_object_set(hr.h->element, "box", "10,20,30,40", nullptr);
  ASSERT_EQ(hr.push(half, GST_VIDEO_FORMAT_GRAY8, &m), GST_FLOW_OK);
  EXPECT_EQ(m.frame, 0u);
  EXPECT_EQ(m.x, 10.0);
  EXPECT_EQ(m.y, 20.0);
  EXPECT_EQ(m.width, 30.0);
  EXPECT_EQ(m.height, 40.0);
  gchar* box = nullptr;
  g_object_get(hr.h->element, "box", &box, nullptr);
  EXPECT_STREQ(box, "10,20,30,40");
  g_free(box);
}

// Without a box the element starts where the CLI does without --box: on the detector's first settled object.
TEST(GstElement, WithoutBoxStartsLikeTheCliDetector) {
  REQUIRE_ELEMENTS("x264enc", "mp4mux", "avdec_h264", "jpegdec", "multifilesrc");
  const fs::path mp4 = video_of(kFootball);
  const PipelineRun run = run_pipeline(decode(mp4) + " ! tmtrack name=t tracker=dtm ! fakesink");
  ASSERT_EQ(run.error, "");
  const auto messages = run.of("t");
  const fs::path dir = fresh_dir("gst_detector");
  const CliResult cli =
      run_cli("track \"" + decode(mp4) + " ! appsink\" -t dtm --csv " + (dir / "cli.csv").string() + " -q");
  ASSERT_EQ(cli.exit_code, 0) << cli.output;
  const auto rows = read_csv(dir / "cli.csv");
  ASSERT_EQ(rows.size(), messages.size());
  std::size_t boxes = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(messages[i].has_box, !std::isnan(rows[i].x)) << "frame " << i;
    if (!messages[i].has_box) continue;
    ++boxes;
    EXPECT_NEAR(messages[i].x, rows[i].x, 0.01) << "frame " << i;
    EXPECT_NEAR(messages[i].y, rows[i].y, 0.01) << "frame " << i;
    EXPECT_NEAR(messages[i].width, rows[i].w, 0.01) << "frame " << i;
    EXPECT_NEAR(messages[i].height, rows[i].h, 0.01) << "frame " << i;
  }
  EXPECT_GT(boxes, 0u) << "the detector started a track";
}

// draw=false passes the pixels unchanged; draw=true draws the box (green while tracking) on its edge.
TEST(GstElement, DrawChangesPixelsOnlyWhenAsked) {
  const auto frames = frames_of(kFootball, 1);
  for (bool draw : {false, true}) {
    Harness hr(std::string("tracker=dtm box=") + kFootballBox + (draw ? " draw=true" : ""));
    gst_harness_set_src_caps_str(hr.h, caps_of(GST_VIDEO_FORMAT_BGR, 352, 288).c_str());
    ASSERT_EQ(gst_harness_push(hr.h, make_buffer(frames[0], GST_VIDEO_FORMAT_BGR)), GST_FLOW_OK);
    GstBuffer* out = gst_harness_pull(hr.h);
    GstMapInfo map;
    ASSERT_TRUE(gst_buffer_map(out, &map, GST_MAP_READ));
    const cv::Mat got(288, 352, CV_8UC3, map.data);
    const double changed = cv::norm(got, frames[0], cv::NORM_L1);
    const cv::Vec3b edge = got.at<cv::Vec3b>(104 + 20, 152);  // left edge of the box
    gst_buffer_unmap(out, &map);
    gst_buffer_unref(out);
    if (draw) {
      EXPECT_GT(changed, 0.0);
      EXPECT_GT(edge[1], 150) << "green box edge";
      EXPECT_LT(edge[2], 100);
    } else {
      EXPECT_EQ(changed, 0.0);
    }
  }
}

// A pipeline with draw=true recording to a file gives a video with every tracked frame (ffprobe's count), and
// writes frame 40 as a PNG beside it for a look.
TEST(GstElement, DrawRecordsAVideoWithEveryFrame) {
  REQUIRE_ELEMENTS("x264enc", "mp4mux", "avdec_h264", "jpegdec", "multifilesrc");
  const fs::path mp4 = video_of(kFootball);
  const fs::path dir = fresh_dir("gst_record");
  const fs::path out = dir / "tracked.mp4";
  const PipelineRun run = run_pipeline(decode(mp4) + " ! tmtrack name=t tracker=dtm draw=true box=" + kFootballBox +
                                       " ! videoconvert ! x264enc speed-preset=ultrafast ! mp4mux ! filesink location=" +
                                       out.string());
  ASSERT_EQ(run.error, "");
  const std::size_t tracked = run.of("t").size();
  ASSERT_EQ(tracked, 74u);
  std::size_t counted = 0;
  if (std::system("command -v ffprobe >/dev/null 2>&1") == 0) {
    const CliResult probe = [&] {
      CliResult r;
      FILE* p = popen(("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of "
                       "csv=p=0 " + out.string()).c_str(), "r");
      char buf[256] = {};
      while (p && std::fgets(buf, sizeof buf, p)) r.output += buf;
      r.exit_code = p ? pclose(p) : -1;
      return r;
    }();
    ASSERT_EQ(probe.exit_code, 0) << probe.output;
    counted = std::stoul(probe.output);
  } else {  // OpenCV reads the file frame by frame
    cv::VideoCapture cap(out.string(), cv::CAP_FFMPEG);
    for (cv::Mat f; cap.read(f);) ++counted;
  }
  EXPECT_EQ(counted, tracked);
  cv::VideoCapture cap(out.string(), cv::CAP_FFMPEG);
  cv::Mat frame;
  for (int i = 0; i < 40; ++i) ASSERT_TRUE(cap.read(frame));
  ASSERT_TRUE(cv::imwrite((dir / "frame40.png").string(), frame));
  std::cout << "frame 40 of the recording: " << (dir / "frame40.png").string() << "\n";
}

// camera=FILE adds the bearing angles of the box centre, as BearingCamera computes them.
TEST(GstElement, CameraAddsBearingAngles) {
  const fs::path dir = fresh_dir("gst_camera");
  const fs::path cam = dir / "camera.yaml";
  std::ofstream(cam) << "sensor_width_mm: 6.35\nsensor_height_mm: 4.76\nfocal_mm: 16\nwidth: 352\nheight: 288\n";
  const auto frames = frames_of(kFootball, 3);
  Harness hr(std::string("tracker=dtm box=") + kFootballBox + " camera=" + cam.string());
  gst_harness_set_src_caps_str(hr.h, caps_of(GST_VIDEO_FORMAT_BGR, 352, 288).c_str());
  const BearingCamera camera = BearingCamera::load(cam);
  for (const auto& f : frames) {
    TrackMessage m;
    ASSERT_EQ(hr.push(f, GST_VIDEO_FORMAT_BGR, &m), GST_FLOW_OK);
    ASSERT_TRUE(m.has_box);
    const Bearing b = camera.bearing({m.x + m.width / 2, m.y + m.height / 2});
    EXPECT_NEAR(m.alpha_deg, b.alpha * 180.0 / M_PI, 1e-9);
    EXPECT_NEAR(m.beta_deg, b.beta * 180.0 / M_PI, 1e-9);
  }
}

// Wrong properties stop the pipeline with an error that says what is wrong.
TEST(GstElement, BadPropertiesGiveClearErrors) {
  const std::string src = "videotestsrc num-buffers=3 ! video/x-raw,width=64,height=64 ! tmtrack ";
  const PipelineRun unknown = run_pipeline(src + "tracker=nosuch box=1,1,10,10 ! fakesink");
  EXPECT_NE(unknown.error.find("nosuch"), std::string::npos) << unknown.error;
  const PipelineRun box = run_pipeline(src + "box=1,2,3 ! fakesink");
  EXPECT_NE(box.error.find("box '1,2,3' must be x,y,w,h"), std::string::npos) << box.error;
  const PipelineRun outside = run_pipeline(src + "box=500,500,10,10 ! fakesink");
  EXPECT_NE(outside.error.find("tmtrack"), std::string::npos) << outside.error;
  const PipelineRun config = run_pipeline(src + "config=/nonexistent.yaml box=1,1,10,10 ! fakesink");
  EXPECT_NE(config.error.find("/nonexistent.yaml"), std::string::npos) << config.error;
  const PipelineRun set = run_pipeline(src + "set=dtm.nosuchfield=1 tracker=dtm box=1,1,10,10 ! fakesink");
  EXPECT_NE(set.error.find("nosuchfield"), std::string::npos) << set.error;
}

// Every property has a description naming its default or range, as gst-inspect-1.0 prints it.
TEST(GstElement, EveryPropertyDocumented) {
  ensure_gst();
  GstElement* e = gst_element_factory_make("tmtrack", nullptr);
  ASSERT_NE(e, nullptr);
  for (const char* name : {"tracker", "box", "config", "set", "draw", "camera"}) {
    GParamSpec* spec = g_object_class_find_property(G_OBJECT_GET_CLASS(e), name);
    ASSERT_NE(spec, nullptr) << name;
    EXPECT_GT(std::string(g_param_spec_get_blurb(spec)).size(), 40u) << name;
    EXPECT_TRUE(spec->flags & GST_PARAM_MUTABLE_PLAYING) << name;
  }
  const std::string trackers = g_param_spec_get_blurb(g_object_class_find_property(G_OBJECT_GET_CLASS(e), "tracker"));
  for (const char* t : {"dtm", "rtm", "kcf", "csrt", "medianflow"}) EXPECT_NE(trackers.find(t), std::string::npos);
  gst_object_unref(e);
}

// Properties written from another thread while the pipeline plays (new boxes, trackers, draw, overrides) never
// race the streaming thread: the run reaches EOS without an error and every buffer gets its message.
TEST(GstElement, PropertyChangesWhilePlayingAreThreadSafe) {
  ensure_gst();
  GstElement* pipeline = gst_parse_launch(
      "videotestsrc num-buffers=300 pattern=ball ! video/x-raw,width=160,height=120 ! videoconvert ! "
      "tmtrack name=t tracker=dtm box=60,40,40,40 ! fakesink", nullptr);
  ASSERT_NE(pipeline, nullptr);
  GstElement* element = gst_bin_get_by_name(GST_BIN(pipeline), "t");
  GstBus* bus = gst_element_get_bus(pipeline);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    const char* trackers[] = {"dtm", "rtm", "tm", "kcf"};
    for (int i = 0; !done; ++i) {
      const std::string box = std::to_string(10 + i % 50) + "," + std::to_string(10 + i % 30) + ",30,30";
      g_object_set(element, "box", box.c_str(), "tracker", trackers[i % 4], "draw", static_cast<gboolean>(i % 2),
                   "set", i % 3 == 0 ? "dtm.blend_weight=0.9;detector.min_area=40" : "", nullptr);
      gchar* read_back = nullptr;
      g_object_get(element, "box", &read_back, nullptr);
      g_free(read_back);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  gst_element_set_state(pipeline, GST_STATE_PLAYING);
  std::size_t messages = 0;
  std::string error;
  for (;;) {
    GstMessage* msg = gst_bus_timed_pop_filtered(
        bus, 300 * GST_SECOND,
        static_cast<GstMessageType>(GST_MESSAGE_ERROR | GST_MESSAGE_EOS | GST_MESSAGE_ELEMENT));
    if (!msg) {
      error = "timeout";
      break;
    }
    const GstMessageType type = GST_MESSAGE_TYPE(msg);
    if (type == GST_MESSAGE_ERROR) {
      GError* err = nullptr;
      gst_message_parse_error(msg, &err, nullptr);
      error = err ? err->message : "error";
      if (err) g_error_free(err);
    }
    if (type == GST_MESSAGE_ELEMENT) ++messages;
    gst_message_unref(msg);
    if (type != GST_MESSAGE_ELEMENT) break;
  }
  done = true;
  writer.join();
  gst_element_set_state(pipeline, GST_STATE_NULL);
  gst_object_unref(bus);
  gst_object_unref(element);
  gst_object_unref(pipeline);
  EXPECT_EQ(error, "");
  EXPECT_EQ(messages, 300u);
}

// A soak of what a live pipeline can throw at the element: random formats and sizes (caps changes), random and
// flat pixels, flushes, new boxes (some outside the frame) and tracker changes — every push returns OK or a clean
// GST_FLOW_ERROR (a box outside the frame), never a crash; each successful buffer gets its message.
TEST(GstElement, SoakRandomCapsFlushesBoxesAndGarbage) {
  const GstVideoFormat formats[] = {GST_VIDEO_FORMAT_GRAY8, GST_VIDEO_FORMAT_BGR,  GST_VIDEO_FORMAT_RGB,
                                    GST_VIDEO_FORMAT_BGRx,  GST_VIDEO_FORMAT_RGBx, GST_VIDEO_FORMAT_BGRA,
                                    GST_VIDEO_FORMAT_RGBA,  GST_VIDEO_FORMAT_I420, GST_VIDEO_FORMAT_NV12};
  const char* trackers[] = {"dtm", "rtm", "tm", "kcf", "mosse"};
  std::mt19937 rng(33);
  Harness hr("tracker=dtm box=4,4,12,12");
  std::size_t ok = 0, errors = 0;
  GstVideoFormat format = GST_VIDEO_FORMAT_BGR;
  int w = 64, h = 48;
  gst_harness_set_src_caps_str(hr.h, caps_of(format, w, h).c_str());
  for (int step = 0; step < 400; ++step) {
    const int action = static_cast<int>(rng() % 20);
    if (action == 0) {  // caps change
      format = formats[rng() % std::size(formats)];
      w = 2 * static_cast<int>(8 + rng() % 100);
      h = 2 * static_cast<int>(8 + rng() % 80);
      gst_harness_set_src_caps_str(hr.h, caps_of(format, w, h).c_str());
    } else if (action == 1) {  // flushing seek
      gst_harness_push_event(hr.h, gst_event_new_flush_start());
      gst_harness_push_event(hr.h, gst_event_new_flush_stop(TRUE));
      GstSegment segment;
      gst_segment_init(&segment, GST_FORMAT_TIME);
      gst_harness_push_event(hr.h, gst_event_new_segment(&segment));
    } else if (action == 2) {  // new box, sometimes outside
      const std::string box = std::to_string(rng() % 150) + "," + std::to_string(rng() % 120) + "," +
                              std::to_string(4 + rng() % 30) + "," + std::to_string(4 + rng() % 30);
      g_object_set(hr.h->element, "box", box.c_str(), nullptr);
    } else if (action == 3) {
      g_object_set(hr.h->element, "tracker", trackers[rng() % std::size(trackers)], "draw",
                   static_cast<gboolean>(rng() % 2), nullptr);
    }
    cv::Mat bgr(h, w, CV_8UC3);
    if (rng() % 5 == 0) {
      bgr.setTo(cv::Scalar::all(static_cast<double>(rng() % 256)));  // flat: no texture to match
    } else {
      cv::randu(bgr, 0, 256);
    }
    const GstFlowReturn flow = gst_harness_push(hr.h, make_buffer(bgr, format));
    ASSERT_TRUE(flow == GST_FLOW_OK || flow == GST_FLOW_ERROR) << gst_flow_get_name(flow);
    if (flow == GST_FLOW_OK) {
      ++ok;
      gst_buffer_unref(gst_harness_pull(hr.h));
      GstMessage* msg = gst_bus_pop_filtered(hr.bus, GST_MESSAGE_ELEMENT);
      ASSERT_NE(msg, nullptr);
      gst_message_unref(msg);
    } else {
      ++errors;
      GstMessage* msg = gst_bus_pop_filtered(hr.bus, GST_MESSAGE_ERROR);
      ASSERT_NE(msg, nullptr) << "a failed buffer posts an error";
      gst_message_unref(msg);
      g_object_set(hr.h->element, "box", "2,2,10,10", nullptr);  // a box every frame holds
    }
  }
  EXPECT_GT(ok, 300u);
  std::cout << ok << " buffers tracked, " << errors << " refused with an error\n";
}

}  // namespace
}  // namespace tmtrack::test
