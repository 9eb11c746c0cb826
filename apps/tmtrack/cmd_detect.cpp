// `tmtrack detect SOURCE`: find moving objects (camera motion compensated) and write their boxes and templates.
#include <iostream>
#include <set>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>

#include "cli_util.hpp"
#include "commands.hpp"
#include "tmtrack/detect/detector.hpp"
#include "tmtrack/eval/metrics.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/io/sequence.hpp"
#include "tmtrack/sim/scene_source.hpp"

namespace tmtrack::cli {
namespace {

/// A detection is on the target when it overlaps the ground-truth box by at least this IoU.
constexpr double kDetectionMinIou = 0.5;

struct DetectOptions {
  std::string source;
  std::string output;
  std::string templates;
  std::string config;
  std::vector<std::string> sets;
  std::size_t max_frames = 0;
};

void run_detect(const DetectOptions& o) {
  Config config = o.config.empty() ? Config{} : load_config(o.config);
  for (const auto& s : o.sets) config.set(s);
  check_config(config);
  warn_unread_sections(config, {"detector"});
  DetectorParams params;
  apply_params(params, config.section("detector"), "detector");
  MovingObjectDetector detector(params);

  Sequence seq = is_scene_spec(o.source) ? open_scene_spec(o.source) : open_sequence(o.source);
  if (!o.output.empty()) check_writable(o.output);
  std::unique_ptr<StreamingFile> out;
  if (!o.output.empty()) {
    out = std::make_unique<StreamingFile>(o.output);
    out->write("frame,id,frames_seen,x,y,w,h,area\n");
  }
  install_interrupt_handler();
  Progress progress("detect", seq.frames->frame_count());
  std::size_t frames = 0, detections = 0;
  std::set<int> objects;
  std::vector<std::vector<Box>> per_frame;  // every frame's detections, for the score against the ground truth
  while (auto frame = seq.frames->next()) {
    if (interrupt_flag().load() || (o.max_frames > 0 && frames >= o.max_frames)) break;
    ++frames;
    per_frame.resize(frame->index + 1);
    if (frame->image.empty()) {
      progress.finish();
      spdlog::warn("frame {} ({}): {}; skipped", frame->index + 1, frame->name, frame->error);
      continue;
    }
    for (const Detection& d : detector.process(frame->image)) {
      ++detections;
      objects.insert(d.id);
      per_frame[frame->index].push_back(d.box);
      if (out) {
        out->write(fmt::format("{},{},{},{:.1f},{:.1f},{:.1f},{:.1f},{:.0f}\n", frame->index + 1, d.id, d.frames_seen,
                               d.box.x, d.box.y, d.box.width, d.box.height, d.area));
      }
      if (!o.templates.empty() && d.frames_seen == params.persistence_frames) {  // one snapshot per new object
        const auto path = std::filesystem::path(o.templates) / fmt::format("object{}_frame{:04d}.png", d.id,
                                                                           frame->index + 1);
        std::filesystem::create_directories(path.parent_path());
        if (!cv::imwrite(path.string(), d.templ)) throw Error("cannot write '" + path.string() + "'");
      }
    }
    progress.update(frames);
    signal_hook(frames);
  }
  progress.finish();
  if (out) out->commit();
  std::cout << fmt::format("detect on {}: {} frames, {} detections of {} objects\n", seq.name, frames, detections,
                           objects.size());
  if (!seq.groundtruth.empty()) {
    const DetectionScores s = score_detections(per_frame, seq.groundtruth, kDetectionMinIou);
    std::cout << fmt::format(
        "  against the ground truth (IoU >= {}): target found in {} of {} frames (recall {:.3f}), {} detections on "
        "it, {} elsewhere (precision {:.3f})\n",
        kDetectionMinIou, s.frames_found, s.frames_scored, s.recall(), s.on_target, s.false_detections, s.precision());
  }
  if (!o.output.empty()) std::cout << fmt::format("  detections {}\n", o.output);
  if (!o.templates.empty()) std::cout << fmt::format("  templates  {}/\n", o.templates);
  if (interrupt_flag().load()) {
    throw Interrupted(fmt::format("interrupted after {} frames; the outputs hold every frame so far", frames));
  }
}

}  // namespace

void add_detect_command(CLI::App& app) {
  auto o = std::make_shared<DetectOptions>();
  auto* cmd = app.add_subcommand(
      "detect", "Find moving objects (camera motion compensated), write their boxes and template snapshots");
  cmd->add_option("SOURCE", o->source, "OTB folder, image folder, video file, camera index or synth:SCENE")
      ->required();
  cmd->add_option("-o,--output", o->output,
                  "CSV of detections: frame (1-based), id, frames_seen, x,y,w,h (0-based pixels), area");
  cmd->add_option("--templates", o->templates, "Folder for one PNG snapshot (template) per detected object");
  cmd->add_option("-c,--config", o->config, "YAML configuration (section `detector`)")->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "Override a detector parameter: detector.field=value (repeatable)");
  cmd->add_option("-n,--max-frames", o->max_frames, "Stop after this many frames (0 = all)");
  cmd->callback([o] { run_detect(*o); });
}

}  // namespace tmtrack::cli
