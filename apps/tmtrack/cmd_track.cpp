// `tmtrack track SOURCE`: run one tracker over a sequence and write what it saw.
#include <atomic>
#include <iostream>
#include <memory>
#include <numbers>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli_util.hpp"
#include "commands.hpp"
#include "live_view.hpp"
#include "tmtrack/camera/angles.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/detect/detector.hpp"
#include "tmtrack/eval/metrics.hpp"
#include "tmtrack/io/annotated_video.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/io/otb.hpp"
#include "tmtrack/io/sequence.hpp"
#include "tmtrack/io/track_csv.hpp"
#include "tmtrack/sim/scene_source.hpp"
#include "tmtrack/track/run.hpp"

namespace tmtrack::cli {
namespace {

/// The tracker used when neither --tracker nor the config file names one.
/// The tracker with the best measured success AUC on the real sequences among tmtrack's own (README, "Which tracker").
constexpr const char* kDefaultTracker = "dtm";
/// The annotated video's frame rate for sources without one (image and OTB folders, synthetic scenes).
constexpr double kDefaultVideoFps = 25.0;

struct TrackOptions {
  std::string source;
  std::string tracker;
  std::string box;
  std::string config;
  std::vector<std::string> sets;
  std::string output;
  std::string csv;
  std::string json;
  std::string video;
  std::string camera;
  std::string groundtruth;
  std::optional<double> video_fps;
  std::size_t max_frames = 0;
  bool quiet = false;
  bool show = false;
};

std::string_view kind_name(SourceKind k) {
  switch (k) {
    case SourceKind::otb_folder: return "OTB folder";
    case SourceKind::image_folder: return "image folder";
    case SourceKind::video_file: return "video";
    case SourceKind::camera: return "camera";
    case SourceKind::synthetic: return "synthetic scene";
    case SourceKind::stream: return "live stream";
  }
  return "source";
}

/// `--groundtruth FILE`: OTB boxes for a source without its own (a video, an image folder), read by the same parser
/// as an OTB folder's `groundtruth_rect.txt`. Throws `Error` naming the file (and line) when it is missing or
/// malformed, or when it has fewer lines than the source has frames (when the source knows its frame count).
BoxSequence read_groundtruth_option(const std::string& path, const Sequence& seq, std::size_t max_frames) {
  BoxSequence boxes;
  try {
    boxes = read_otb_boxes(path);
  } catch (const Error& e) {
    throw Error(std::string("--groundtruth: ") + e.what());
  }
  if (boxes.empty()) throw Error("--groundtruth '" + path + "' holds no box; expected one x,y,w,h line per frame");
  // Image folders know their frame count exactly; a video container's count can be an estimate, so videos are
  // checked frame by frame as they are read.
  if (seq.kind == SourceKind::image_folder || seq.kind == SourceKind::otb_folder) {
    std::optional<std::size_t> frames = seq.frames->frame_count();
    if (frames && max_frames > 0) frames = std::min(*frames, max_frames);
    if (frames && boxes.size() < *frames) {
      throw Error(fmt::format("--groundtruth {}:{}: missing: the file has {} lines, the source has {} frames; every "
                              "frame needs a line (nan,nan,nan,nan for a frame without a box)",
                              path, boxes.size() + 1, boxes.size(), *frames));
    }
  }
  if (seq.kind == SourceKind::otb_folder) spdlog::warn("--groundtruth '{}' replaces the OTB folder's own", path);
  return boxes;
}

void run_track(const TrackOptions& o) {
  const std::optional<Box> given_box = o.box.empty() ? std::nullopt : std::optional<Box>(parse_box(o.box));
  Config config = o.config.empty() ? Config{} : load_config(o.config);
  for (const auto& s : o.sets) config.set(s);
  check_config(config);
  const std::string tracker_name = !o.tracker.empty() ? o.tracker : config.tracker.value_or(kDefaultTracker);
  warn_unread_sections(config, {tracker_name, "detector"});
  auto tracker = create_tracker(tracker_name, config.section(tracker_name));

  Sequence seq = is_scene_spec(o.source) ? open_scene_spec(o.source) : open_sequence(o.source);
  if (!o.groundtruth.empty()) seq.groundtruth = read_groundtruth_option(o.groundtruth, seq, o.max_frames);
  // Where the track starts: --box, else the first ground-truth box, else the first moving object the detector finds.
  std::optional<Box> initial;
  if (given_box) {
    initial = given_box;
  } else if (!seq.groundtruth.empty()) {
    initial = seq.groundtruth.front();
    if (!initial) {
      throw Error("the first ground-truth box of '" + (o.groundtruth.empty() ? o.source : o.groundtruth) +
                  "' is empty; give --box x,y,w,h");
    }
  }
  DetectorParams detector_params;
  apply_params(detector_params, config.section("detector"), "detector");
  detector_params.validate();
  const bool from_detector = !initial.has_value();
  if (from_detector) spdlog::info("no --box and no ground truth: starting on the first moving object detected");

  for (const auto* path : {&o.output, &o.csv, &o.json, &o.video}) {
    if (!path->empty()) check_writable(*path);
  }
  // From here on a signal ends the run at the next frame boundary, with every output closed.
  install_interrupt_handler();
  // --camera: bearing angles of the box centre (Cai et al. 2015, Eq. (18)) as extra CSV columns.
  std::optional<BearingCamera> camera;
  if (!o.camera.empty()) camera = BearingCamera::load(o.camera);
  constexpr std::string_view kAngleColumns[] = {"alpha_deg", "beta_deg"};
  std::unique_ptr<StreamingFile> results_file, csv_file;
  if (!o.output.empty()) results_file = std::make_unique<StreamingFile>(o.output);
  if (!o.csv.empty()) {
    csv_file = std::make_unique<StreamingFile>(o.csv);
    csv_file->write(camera ? track_csv_header(kAngleColumns) : track_csv_header());
  }
  std::unique_ptr<AnnotatedVideo> video;
  if (!o.video.empty()) {
    video = std::make_unique<AnnotatedVideo>(o.video, o.video_fps.value_or(seq.fps.value_or(kDefaultVideoFps)));
  }

  // --show: a window; q/Esc (or closing it) stops the run as SIGINT does.
  std::unique_ptr<LiveView> view;
  if (o.show) view = std::make_unique<LiveView>("tmtrack " + tracker_name + ": " + seq.name);
  std::atomic<bool> stop_requested{false};

  std::optional<std::size_t> total = seq.frames->frame_count();
  if (total && o.max_frames > 0) total = std::min(*total, o.max_frames);
  Progress progress(tracker_name, total);
  RunOptions run_options;
  run_options.max_frames = o.max_frames;
  run_options.stop = view ? &stop_requested : &interrupt_flag();
  run_options.keep_frames = false;  // constant memory on streams of any length
  RunStats stats;
  OnePassAccumulator accuracy;
  std::optional<cv::Size> frame_size;  // of the first readable frame, checked against --camera
  // Where the track started (the first frame with a box: the initial box, clipped to the frame, or the box the
  // detector picked), for the summary and the JSON.
  std::optional<Box> start_box;
  std::size_t start_frame = 0;
  run_options.on_frame = [&](const FrameRecord& record, const Frame& frame) {
    if (!o.groundtruth.empty() && record.index >= seq.groundtruth.size()) {
      throw Error(fmt::format("--groundtruth {}:{}: missing: the file has {} lines, the source has a frame {}; every "
                              "frame needs a line (nan,nan,nan,nan for a frame without a box)",
                              o.groundtruth, seq.groundtruth.size() + 1, seq.groundtruth.size(), record.index + 1));
    }
    stats.add(record);
    if (!start_box && record.result.box) {
      start_box = record.result.box;
      start_frame = record.index;
    }
    if (!seq.groundtruth.empty()) {
      accuracy.add(record.result.box,
                   record.index < seq.groundtruth.size() ? seq.groundtruth[record.index] : std::nullopt);
    }
    if (!record.error.empty()) {
      progress.finish();
      spdlog::warn("frame {} ({}): {}; reported as no box", record.index + 1, record.name, record.error);
    }
    if (camera && !frame_size && !frame.image.empty()) {
      frame_size = frame.image.size();
      if (*frame_size != camera->size()) {
        progress.finish();
        spdlog::warn("--camera '{}' describes {}x{} images, the frames are {}x{}: its focal length and principal "
                     "point are in other pixels, so the bearing angles are wrong; give the camera of these frames",
                     o.camera, camera->size().width, camera->size().height, frame_size->width, frame_size->height);
      }
    }
    if (results_file) results_file->write(format_otb_box(record.result.box) + "\n");
    if (csv_file && camera) {
      constexpr double kDeg = 180.0 / std::numbers::pi;
      const Bearing b = camera->bearing(record.result.centre());
      const double angles[] = {b.alpha * kDeg, b.beta * kDeg};
      csv_file->write(track_csv_row(record, angles));
    } else if (csv_file) {
      csv_file->write(track_csv_row(record));
    }
    if (video && !frame.image.empty()) {
      const std::optional<Box> truth =
          record.index < seq.groundtruth.size() ? seq.groundtruth[record.index] : std::nullopt;
      video->write(frame.image, record.index, record.result, truth);
    }
    progress.update(record.index + 1);
    signal_hook(record.index + 1);
    if (view) {
      if (!frame.image.empty() && !view->show(frame.image, record.index, record.result)) stop_requested = true;
      if (interrupt_flag()) stop_requested = true;
    }
  };
  const double rss_start = resident_mib();
  const RunResult run = from_detector ? run_tracker(*tracker, *seq.frames, detector_initialiser(detector_params), run_options)
                                      : run_tracker(*tracker, *seq.frames, *initial, run_options);
  const double rss_end = resident_mib();
  // A signal during the last frame stops nothing more, but the run was still interrupted.
  const bool interrupted = run.interrupted || interrupt_flag().load();
  if (!o.groundtruth.empty() && !interrupted && (o.max_frames == 0 || stats.frames() < o.max_frames) &&
      seq.groundtruth.size() > stats.frames()) {
    spdlog::warn("--groundtruth '{}' has {} lines, the source ended after {} frames; the last {} are not scored",
                 o.groundtruth, seq.groundtruth.size(), stats.frames(), seq.groundtruth.size() - stats.frames());
  }
  progress.finish();
  if (results_file) results_file->commit();
  if (csv_file) csv_file->commit();
  if (video) video->close();  // index and trailer written: the file opens with every frame, also when interrupted
  if (!run.initialised && !interrupted) {
    // Nothing was tracked: a summary of zeros would read as a run. The result files keep a line per frame.
    throw Error(fmt::format(
        "no track started: no --box, no ground truth, and the detector found no moving object in {} frames of '{}'; "
        "give the initial box (--box x,y,w,h in 0-based pixels, or --groundtruth FILE), or let the detector see "
        "smaller or fainter motion (e.g. --set detector.min_area=20 --set detector.difference_threshold=10; "
        "`tmtrack params detector` lists its settings)",
        stats.frames(), o.source));
  }

  const TimingStats timing = stats.update_timing();
  std::map<std::string, std::size_t> status_counts;
  for (Status st : {Status::tracking, Status::coasting, Status::lost, Status::reacquired}) {
    status_counts[std::string(to_string(st))] = stats.count(st);
  }

  nlohmann::ordered_json summary = {
      {"tracker", tracker_name},
      {"params", to_json(tracker->params())},
      {"source", o.source},
      {"sequence", seq.name},
      {"frames", stats.frames()},
      {"frames_failed", run.failed_frames},
      {"interrupted", interrupted},
      {"init", from_detector ? "detector" : (o.box.empty() ? "groundtruth" : "box")},
      {"init_ms", stats.init_ms()},
      {"update_ms", to_json(timing)},
      {"fps", timing.mean > 0 ? 1000.0 / timing.mean : 0.0},
      {"decode_ms", to_json(stats.decode_timing())},
      {"status_counts", status_counts},
      {"resident_mib", {{"start", rss_start}, {"end", rss_end}}},
  };
  if (start_box) {
    summary["init_box"] = {{"x", start_box->x}, {"y", start_box->y}, {"width", start_box->width},
                           {"height", start_box->height}, {"frame", start_frame + 1}};
  }
  if (camera) {
    summary["camera"] = {{"path", o.camera},
                         {"width", camera->size().width},
                         {"height", camera->size().height},
                         {"size_matches_frames", !frame_size || *frame_size == camera->size()}};
  }
  if (video) {
    summary["video"] = {{"path", o.video},
                        {"frames", video->frames_written()},
                        {"fps", video->fps()},
                        {"codec", video->codec()},
                        {"codec_name", video->codec_name()}};
  }
  std::optional<OnePassScores> scores;
  if (!seq.groundtruth.empty()) {
    scores = accuracy.scores();
    summary.update(to_json(*scores));
  }
  if (!o.json.empty()) write_file_atomic(o.json, summary.dump(2) + "\n");

  if (!o.quiet) {
    std::cout << fmt::format("{} on {} ({}, {} frames{})\n", tracker_name, seq.name, kind_name(seq.kind),
                             stats.frames(), interrupted ? ", interrupted" : "");
    if (start_box && from_detector) {
      std::cout << fmt::format("  start      detector box {:g},{:g},{:g},{:g} (x,y,w,h, 0-based) on frame {}\n",
                               start_box->x, start_box->y, start_box->width, start_box->height, start_frame + 1);
    }
    std::cout << fmt::format("  update     mean {:.2f} ms, median {:.2f} ms, p99 {:.2f} ms ({:.0f} fps)\n",
                             timing.mean, timing.median, timing.p99, timing.mean > 0 ? 1000.0 / timing.mean : 0.0);
    std::cout << fmt::format("  status     tracking {}, coasting {}, lost {}, reacquired {}{}\n",
                             status_counts["tracking"], status_counts["coasting"], status_counts["lost"],
                             status_counts["reacquired"],
                             run.failed_frames ? fmt::format(" ({} unreadable/failed)", run.failed_frames) : "");
    if (scores) {
      std::cout << fmt::format("  accuracy   AUC {:.3f}, precision@20 {:.3f}, mean IoU {:.3f} ({} frames scored)\n",
                               scores->auc, scores->precision20, scores->mean_iou, scores->frames_scored);
    }
    for (const auto& [label, path] : {std::pair{"results", &o.output}, std::pair{"csv", &o.csv},
                                      std::pair{"json", &o.json}}) {
      if (!path->empty()) std::cout << fmt::format("  {:<10} {}\n", label, *path);
    }
    if (video) {
      std::cout << fmt::format("  {:<10} {} ({}, {}, {:g} fps, {} frames)\n", "video", o.video, video->codec_name(),
                               video->codec(), video->fps(), video->frames_written());
    }
  }
  if (interrupted || interrupt_flag().load()) {
    throw Interrupted(fmt::format("interrupted after {} frames; outputs hold every frame so far", stats.frames()));
  }
}

}  // namespace

void add_track_command(CLI::App& app) {
  auto o = std::make_shared<TrackOptions>();
  auto* cmd = app.add_subcommand("track", "Track one target through a sequence and write the results");
  cmd->add_option("SOURCE", o->source,
                  "OTB folder (img/ + groundtruth_rect.txt), image folder, video file, camera index, a synthetic "
                  "scene rendered on the fly: synth:SCENE[?frames=N&seed=S&size=WxH&condition=C&PARAM=VALUE], a "
                  "GStreamer pipeline ending in appsink (\"videotestsrc ! videoconvert ! appsink\"), or an "
                  "rtsp:// or http(s):// URL (through OpenCV's GStreamer back end)")
      ->required();
  cmd->add_option("-t,--tracker", o->tracker,
                  std::string("Tracker name (see `tmtrack trackers`); default: the config's `tracker:` or ") +
                      kDefaultTracker);
  cmd->add_option("-b,--box", o->box,
                  "Initial box x,y,w,h in 0-based pixels (default: the first ground-truth box of an OTB folder or of "
                  "--groundtruth; without either, the first moving object the detector finds)");
  cmd->add_option("-c,--config", o->config, "YAML configuration file (sections per tracker, see docs/config.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "Override a parameter: section.field=value (repeatable), e.g. kcf.sigma=0.3");
  cmd->add_option("-o,--output", o->output, "Results in OTB format: one x,y,w,h line per frame, 1-based");
  cmd->add_option("--csv", o->csv, "Per-frame CSV with every field of the track result (0-based pixels)");
  cmd->add_option("--groundtruth", o->groundtruth,
                  "Ground truth of a video or image folder in OTB format (groundtruth_rect.txt: one x,y,w,h line per "
                  "frame, 1-based; nan,nan,nan,nan for none): the run is scored like an OTB folder, and its first box "
                  "starts the track unless --box is given");
  cmd->add_option("--camera", o->camera,
                  "Camera file (plain YAML like --config, or OpenCV YAML/XML/JSON): sensor_width_mm, "
                  "sensor_height_mm, focal_mm, width, height[, u0, v0] or an OpenCV calibration (camera_matrix, "
                  "distortion_coefficients); adds alpha_deg,beta_deg to --csv")
      ->check(CLI::ExistingFile);
  cmd->add_option("--json", o->json, "JSON summary: tracker, params, frames, timing, status counts, accuracy");
  cmd->add_option("--video", o->video,
                  "Annotated video with box, centre and status drawn: .avi (Motion JPEG) or .mp4 (H.264 where the "
                  "installed FFmpeg has an encoder, else MPEG-4 Part 2; the summary says which)");
  cmd->add_option("--video-fps", o->video_fps,
                  "Frame rate of the annotated video (default: the source's, as its container reports it; 25 for "
                  "image folders, OTB folders and synthetic scenes)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("-n,--max-frames", o->max_frames, "Stop after this many frames (0 = all)");
  cmd->add_flag("-q,--quiet", o->quiet, "Do not print the summary");
  cmd->add_flag("--show", o->show,
                "Show the frames with box, status and score in a window while tracking; q or Esc stops the run as "
                "Ctrl-C does (outputs whole, exit code 3)");
  cmd->callback([o] { run_track(*o); });
}

}  // namespace tmtrack::cli
