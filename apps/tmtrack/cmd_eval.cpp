// `tmtrack eval DATASET_DIR`: run trackers over every OTB sequence of a folder, score them from their result files,
// and write summary.json, summary.md, plots and a self-contained report.html.
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cli_util.hpp"
#include "commands.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/eval/experiment.hpp"
#include "tmtrack/eval/report.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack::cli {
namespace {

struct EvalOptions {
  std::string dataset;
  std::string trackers;
  std::string out = "out/eval";
  unsigned jobs = 1;
  std::string config;
  std::vector<std::string> sets;
  bool force = false;
  std::string figures_sequence;
  std::string figures_tracker;
  std::string figures_baseline = "tm";
  std::string command;
};

/// Default: every tracker of the factory except TLD (slow, and rarely a peer of template matching).
std::vector<std::string> default_trackers() {
  std::vector<std::string> names;
  for (const auto& t : available_trackers()) {
    if (t.name != "tld") names.emplace_back(t.name);
  }
  return names;
}

void run_eval(const EvalOptions& o) {
  Config config = o.config.empty() ? Config{} : load_config(o.config);
  for (const auto& s : o.sets) config.set(s);
  const std::vector<std::string> trackers = o.trackers.empty() ? default_trackers() : split_list(o.trackers);
  if (trackers.empty()) throw Error("--trackers '" + o.trackers + "' names no tracker");
  check_set_sections(o.sets, trackers);
  const std::vector<DatasetSequence> sequences = discover_sequences(o.dataset);
  const std::filesystem::path out(o.out);

  install_interrupt_handler();
  ExperimentOptions options;
  options.out_dir = out;
  options.trackers = trackers;
  for (const auto& [section, values] : config.sections) options.params[section] = values;
  options.jobs = o.jobs;
  options.force = o.force;
  options.stop = &interrupt_flag();
  Progress progress("eval", trackers.size() * sequences.size());
  std::size_t ran = 0, skipped = 0;
  options.on_task = [&](const TaskEvent& e) {
    if (e.outcome == TaskEvent::Outcome::failed) {
      progress.finish();
      spdlog::error("{} on {} failed: {}", e.tracker, e.sequence, e.error);
    } else {
      if (e.outcome == TaskEvent::Outcome::ran) ++ran;
      if (e.outcome == TaskEvent::Outcome::skipped) ++skipped;
      const char* what = e.outcome == TaskEvent::Outcome::ran       ? "done"
                         : e.outcome == TaskEvent::Outcome::skipped ? "skipped (results present)"
                                                                    : "interrupted (nothing kept; it runs next time)";
      // Off a terminal (a log file, CI) there is no bar: one line per finished run says how far the eval is.
      if (progress.enabled()) {
        spdlog::debug("{} on {}: {}", e.tracker, e.sequence, what);
      } else {
        spdlog::info("eval {}/{}: {} on {} {}", e.completed, e.total, e.tracker, e.sequence, what);
      }
    }
    progress.update(e.completed);
  };
  spdlog::info("{} trackers x {} sequences -> {}", trackers.size(), sequences.size(), out.string());
  const std::size_t failed = run_experiment(sequences, options);
  progress.finish();
  spdlog::info("{} runs, {} already present, {} failed", ran, skipped, failed);

  const EvaluationSummary summary = score_experiment(out, sequences, trackers);
  const RunContext context = current_context(o.command);
  write_file_atomic(out / "summary.json", summary_json(summary, context));
  const std::string markdown = summary_markdown(summary, context);
  write_file_atomic(out / "summary.md", markdown);
  const std::vector<std::filesystem::path> plots = write_summary_plots(summary, out / "plots");

  std::optional<RunFigures> figures;
  const std::string figures_tracker = !o.figures_tracker.empty() ? o.figures_tracker : trackers.front();
  const std::string figures_sequence = !o.figures_sequence.empty() ? o.figures_sequence : sequences.front().name;
  for (const auto& seq : sequences) {
    if (seq.name != figures_sequence) continue;
    const auto run_csv = result_path(out, figures_tracker, seq.name, "_frames");
    std::error_code ec;
    if (std::filesystem::exists(run_csv, ec)) {
      figures = write_run_figures(run_csv, result_path(out, o.figures_baseline, seq.name, "_frames"),
                                  read_otb_boxes(seq.path / "groundtruth_rect.txt"), seq.name, figures_tracker,
                                  o.figures_baseline, out / "plots");
    }
  }
  if (!o.figures_sequence.empty() && !figures) {
    throw Error("--figures-sequence '" + o.figures_sequence + "': no results of " + figures_tracker +
                " on that sequence under " + out.string());
  }
  write_file_atomic(out / "report.html", summary_html(summary, context, plots, figures));

  std::cout << markdown << "\n";
  std::cout << fmt::format("wrote {0}/summary.json, {0}/summary.md, {0}/report.html and {0}/plots/\n", out.string());
  if (interrupt_flag().load()) {
    throw Interrupted("interrupted; finished pairs are kept and the next run resumes");
  }
  if (failed > 0) throw Error(std::to_string(failed) + " tracker runs failed (see the messages above)");
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  auto* cmd = app.add_subcommand("eval", "Compare trackers on every OTB sequence of a folder (results, plots, report)");
  cmd->footer(
      "Result layout under --out (a tracker/sequence pair whose .txt and _time.txt exist is skipped, so an\n"
      "interrupted eval resumes):\n"
      "  results/<tracker>/<sequence>.txt         boxes in OTB format: x,y,w,h, 1-based, one line per frame\n"
      "                                           (the first is the initial box; nan,nan,nan,nan = no box)\n"
      "  results/<tracker>/<sequence>_time.txt    seconds per frame, one line per frame (the first is init)\n"
      "  results/<tracker>/<sequence>_frames.csv  every per-frame field (0-based box, status, score, prediction,\n"
      "                                           update_ms, ...; the header names them)\n"
      "  summary.json, summary.md, report.html    scored from the result files alone; plots/ holds the PNGs\n"
      "On a terminal a progress bar is drawn; otherwise one line is logged per finished run.");
  cmd->add_option("DATASET_DIR", o->dataset, "Folder of OTB-layout sequences (or one sequence)")->required();
  cmd->add_option("--trackers", o->trackers, "Comma-separated tracker names (default: all but tld)");
  cmd->add_option("-o,--out", o->out, "Output folder")->capture_default_str();
  cmd->add_option("-j,--jobs", o->jobs, "Parallel runs (timings are distorted when above the core count)")
      ->check(CLI::Range(1u, 64u))
      ->capture_default_str();
  cmd->add_option("-c,--config", o->config, "YAML configuration with parameter sections per tracker")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "Override a parameter: section.field=value (repeatable)");
  cmd->add_flag("--force", o->force, "Re-run pairs whose results already exist");
  cmd->add_option("--figures-sequence", o->figures_sequence,
                  "Sequence for the paper-style run figures (default: the first)");
  cmd->add_option("--figures-tracker", o->figures_tracker, "Tracker of the run figures (default: the first)");
  cmd->add_option("--figures-baseline", o->figures_baseline, "Baseline of the time-per-frame figure")
      ->capture_default_str();
  cmd->callback([o] {
    o->command = command_line();
    run_eval(*o);
  });
}

}  // namespace tmtrack::cli
