// `tmtrack scenes`: run trackers on synthetic scenes over many seeds and frame sizes and judge each run by the
// criteria of eval/scene_trial.hpp (keeps the target, flags the occlusion, re-acquires in time).
#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "cli_util.hpp"
#include "commands.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/eval/scene_trial.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/io/files.hpp"

namespace tmtrack::cli {
namespace {

struct ScenesArgs {
  std::string scene = "occlusion";
  std::string condition = "none";
  std::string trackers = "dtm";
  std::string seeds = "1-13";
  std::string sizes = "640x480";
  bool every_size = false;
  int frames = 180;
  std::vector<std::string> scene_sets;
  std::string config;
  std::vector<std::string> sets;
  unsigned jobs = 1;
  std::string csv;
};

/// One run: a tracker on one seed at one size.
struct Run {
  std::uint64_t seed = 0;
  cv::Size size;
  std::string tracker;
  SceneTrialResult result;
  std::string error;  // what the run threw, if it did
  bool done = false;
};

std::uint64_t parse_seed(std::string_view text, const std::string& whole) {
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size()) {
    throw Error("--seeds must list seeds and ranges like 1-13,21,23-25 (non-negative integers), got '" + whole +
                "'");
  }
  return value;
}

/// "1-3,7" → 1, 2, 3, 7 (in the order given).
std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  for (const std::string& item : split_list(text)) {
    const auto dash = item.find('-');
    if (dash == std::string::npos) {
      seeds.push_back(parse_seed(item, text));
      continue;
    }
    const std::string_view all(item);
    const std::uint64_t first = parse_seed(all.substr(0, dash), text);
    const std::uint64_t last = parse_seed(all.substr(dash + 1), text);
    if (last < first) throw Error("--seeds: the range '" + item + "' runs backwards");
    if (last - first >= 100000) throw Error("--seeds: the range '" + item + "' has more than 100000 seeds");
    for (std::uint64_t s = first; s <= last; ++s) seeds.push_back(s);
  }
  if (seeds.empty()) throw Error("--seeds '" + text + "' names no seed");
  return seeds;
}

/// "satellite seed 1 640x480", or "satellite/blur seed 1 640x480" under a condition.
std::string label(SceneKind kind, SceneCondition condition, const Run& r) {
  const std::string scene = condition == SceneCondition::none
                                ? std::string(to_string(kind))
                                : fmt::format("{}/{}", to_string(kind), to_string(condition));
  return fmt::format("{} seed {} {}x{}", scene, r.seed, r.size.width, r.size.height);
}

std::string optional_frame(const std::optional<int>& f) { return f ? std::to_string(*f) : "-"; }

std::string csv_text(SceneKind kind, SceneCondition condition, const std::vector<Run>& runs) {
  std::string out =
      "scene,seed,width,height,tracker,passed,precision,mean_error_px,hidden,hidden_flagged,visible_again,"
      "tracking_again,failures,condition\n";
  for (const Run& r : runs) {
    if (!r.done) continue;
    const SceneTrialResult& t = r.result;
    std::string failures = r.error.empty() ? "" : "error: " + r.error;
    for (const std::string& f : t.failures) failures += (failures.empty() ? "" : "; ") + f;
    std::replace(failures.begin(), failures.end(), '"', '\'');
    out += fmt::format("{},{},{},{},{},{},{:.4f},{:.3f},{},{},{},{},\"{}\",{}\n", to_string(kind), r.seed,
                       r.size.width, r.size.height, r.tracker, r.error.empty() && t.passed() ? 1 : 0, t.precision(),
                       t.mean_error, t.hidden, t.hidden_flagged,
                       t.visible_again ? std::to_string(*t.visible_again) : "",
                       t.tracking_again ? std::to_string(*t.tracking_again) : "", failures, to_string(condition));
  }
  return out;
}

void run_scenes(const ScenesArgs& a) {
  const SceneKind kind = parse_scene_kind(a.scene);
  const SceneCondition condition = parse_scene_condition(a.condition);
  const std::vector<std::uint64_t> seeds = parse_seeds(a.seeds);
  std::vector<cv::Size> sizes;
  for (const std::string& s : split_list(a.sizes)) sizes.push_back(parse_scene_size(s, "--sizes"));
  if (sizes.empty()) throw Error("--sizes '" + a.sizes + "' names no size");
  const std::vector<std::string> trackers = split_list(a.trackers);
  if (trackers.empty()) throw Error("--trackers '" + a.trackers + "' names no tracker");
  if (a.frames < 2) throw Error("--frames must be >= 2 (frame 1 initialises), got " + std::to_string(a.frames));
  if (a.jobs < 1) throw Error("--jobs must be >= 1");
  const ParamMap scene_params = parse_assignments(a.scene_sets, "--scene-set");
  Config config = a.config.empty() ? Config{} : load_config(a.config);
  for (const auto& s : a.sets) config.set(s);
  check_config(config);
  warn_unread_sections(config, trackers);
  if (!a.csv.empty()) check_writable(a.csv);

  // Every run, and every bad name or value found now rather than after the first runs.
  std::vector<Run> runs;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const auto add = [&](cv::Size size) {
      for (const std::string& t : trackers) runs.push_back({seeds[i], size, t, {}, {}, false});
    };
    if (a.every_size) {
      for (const cv::Size& size : sizes) add(size);
    } else {
      add(sizes[i % sizes.size()]);
    }
  }
  for (const std::string& t : trackers) (void)create_tracker(t, config.section(t));
  for (const cv::Size& size : sizes) {
    SceneOptions options;
    options.frames = a.frames;
    options.seed = seeds.front();
    options.size = size;
    options.condition = condition;
    (void)make_scene(kind, options, scene_params);
  }

  // Labels line up: 28 columns, plus "/condition" under a condition.
  const std::size_t label_width =
      28 + (condition == SceneCondition::none ? 0 : 1 + to_string(condition).size());
  install_interrupt_handler();
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  Progress progress("scenes", runs.size());
  std::size_t completed = 0;
  const auto worker = [&] {
    for (std::size_t i = next++; i < runs.size() && !interrupt_flag(); i = next++) {
      Run& run = runs[i];
      SceneOptions options;
      options.frames = a.frames;
      options.seed = run.seed;
      options.size = run.size;
      options.condition = condition;
      try {
        const auto scene = make_scene(kind, options, scene_params);
        auto tracker = create_tracker(run.tracker, config.section(run.tracker));
        run.result = run_scene_trial(*scene, *tracker);
      } catch (const std::exception& e) {
        run.error = e.what();
      }
      const std::lock_guard lock(mutex);
      run.done = true;
      const SceneTrialResult& t = run.result;
      progress.finish();
      if (!run.error.empty()) {
        std::cout << fmt::format("{:<{}} {:<8} ERROR {}\n", label(kind, condition, run), label_width, run.tracker,
                                 run.error);
      } else {
        const std::string error = std::isfinite(t.mean_error) ? fmt::format("{:5.2f} px", t.mean_error) : "    - px";
        std::cout << fmt::format("{:<{}} {:<8} {}  precision {:.3f}  error {}  hidden {}/{} flagged  "
                                 "visible again {}  tracking again {}{}\n",
                                 label(kind, condition, run), label_width, run.tracker, t.passed() ? "pass" : "FAIL",
                                 t.precision(),
                                 error, t.hidden_flagged, t.hidden, optional_frame(t.visible_again),
                                 optional_frame(t.tracking_again), t.passed() ? "" : "  (" + t.failures.front() + ")");
      }
      std::cout.flush();
      progress.update(++completed);
    }
  };
  std::vector<std::thread> threads;
  for (unsigned j = 1; j < std::min<std::size_t>(a.jobs, runs.size()); ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  progress.finish();

  for (const std::string& t : trackers) {
    int passed = 0, done = 0;
    for (const Run& r : runs) {
      if (r.tracker != t || !r.done) continue;
      ++done;
      if (r.error.empty() && r.result.passed()) ++passed;
    }
    std::cout << fmt::format("{}: {} of {} runs passed\n", t, passed, done);
  }
  if (!a.csv.empty()) write_file_atomic(a.csv, csv_text(kind, condition, runs));
  if (interrupt_flag()) {
    throw Interrupted("interrupted; the summary and --csv hold the runs that finished");
  }
}

}  // namespace

void add_scenes_command(CLI::App& app) {
  auto a = std::make_shared<ScenesArgs>();
  auto* cmd = app.add_subcommand(
      "scenes",
      "Run trackers on synthetic scenes over seeds and frame sizes; judge each run: precision@20 >= 0.95 and mean "
      "error < 3 px on fully visible frames, every hidden frame lost or coasting, tracking again within 3 frames");
  cmd->add_option("--scene", a->scene, "Scene: satellite, occlusion or ground")->capture_default_str();
  cmd->add_option("--condition", a->condition,
                  "Appearance-change preset of the satellite scenes, applied before --scene-set: none, "
                  "illumination, scale, blur or noise (docs/scenes.md, Conditions)")
      ->capture_default_str();
  cmd->add_option("-t,--trackers", a->trackers, "Comma-separated trackers (see `tmtrack trackers`)")
      ->capture_default_str();
  cmd->add_option("--seeds", a->seeds, "Seeds and ranges, e.g. 1-13,21,23-25")->capture_default_str();
  cmd->add_option("--sizes", a->sizes,
                  "Comma-separated frame sizes WxH; seed i runs at size i mod count (see --every-size)")
      ->capture_default_str();
  cmd->add_flag("--every-size", a->every_size, "Run every seed at every size");
  cmd->add_option("--frames", a->frames, "Frames per run (the occlusion scene hides the target in 120-150)")
      ->capture_default_str();
  cmd->add_option("--scene-set", a->scene_sets, "Override a scene parameter, NAME=VALUE (see docs/scenes.md)");
  cmd->add_option("-c,--config", a->config, "YAML configuration with parameter sections per tracker")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", a->sets, "Override a tracker parameter: section.field=value (repeatable)");
  cmd->add_option("-j,--jobs", a->jobs, "Runs in parallel")->capture_default_str();
  cmd->add_option("--csv", a->csv, "One line per run: figures, pass/fail and what failed");
  cmd->callback([a] { run_scenes(*a); });
}

}  // namespace tmtrack::cli
