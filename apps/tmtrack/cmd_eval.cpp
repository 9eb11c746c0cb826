// `tmtrack eval DATASET_DIR`: run trackers over every OTB sequence of a folder, score them from their result files,
// and write summary.json, summary.md, plots and a self-contained report.html.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <iostream>
#include <sys/wait.h>
#include <unistd.h>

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

#ifndef TMTRACK_PYTHON_EXECUTABLE
#define TMTRACK_PYTHON_EXECUTABLE "/usr/bin/python3"
#endif

namespace tmtrack::cli {
namespace {

struct EvalOptions {
  std::string dataset;
  std::string trackers;
  std::string out = "out/eval";
  unsigned jobs = 1;
  std::string config;
  std::vector<std::string> sets;
  std::vector<std::string> sweeps;
  std::string scheduler;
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


/// The run figures' tracker when `--figures-tracker` is not given: the project's own tracker listed first (dtm, rtm,
/// tm: the figures are those of Cai et al. 2015, about template matching), else the first result set.
std::string default_figures_tracker(const std::vector<ResultSet>& sets) {
  for (const auto& s : sets) {
    if (s.tracker == "dtm" || s.tracker == "rtm" || s.tracker == "tm") return s.label;
  }
  return sets.front().label;
}

/// One `--sweep section.field=v1,v2,...`: the assignments it stands for, one per value.
std::vector<std::string> sweep_axis(const std::string& item) {
  const auto eq = item.find('=');
  const auto dot = item.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
    throw UsageError("--sweep '" + item +
                     "': expected section.field=value1,value2,... (e.g. dtm.window_scale=1.5,2,3)");
  }
  std::vector<std::string> assignments;
  for (const auto& v : split_list(item.substr(eq + 1))) assignments.push_back(item.substr(0, eq + 1) + v);
  if (assignments.empty()) throw UsageError("--sweep '" + item + "' gives no value");
  return assignments;
}

/// The result sets of an evaluation: each tracker with the configuration, once per point of the sweep grid (the
/// product of the `--sweep` axes). A point that does not touch a tracker's section gives the same key again and is
/// kept once.
std::vector<ResultSet> result_sets(const Config& config, const std::vector<std::string>& trackers,
                                   const std::vector<std::string>& sweeps) {
  std::vector<std::vector<std::string>> points{{}};
  for (const auto& item : sweeps) {
    std::vector<std::vector<std::string>> next;
    for (const auto& point : points) {
      for (const auto& a : sweep_axis(item)) {
        next.push_back(point);
        next.back().push_back(a);
      }
    }
    points = std::move(next);
  }
  std::vector<ResultSet> sets;
  for (const auto& t : trackers) {
    for (const auto& point : points) {
      Config c = config;
      for (const auto& a : point) c.set(a);
      const auto it = c.sections.find(t);
      ResultSet set = make_result_set(t, it == c.sections.end() ? ParamMap{} : it->second);
      const bool seen = std::any_of(sets.begin(), sets.end(), [&](const ResultSet& s) { return s.key == set.key; });
      if (!seen) sets.push_back(std::move(set));
    }
  }
  label_result_sets(sets);
  return sets;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

/// The Python driver of distributed runs (python/tmtrack_dask.py, beside the module `tmtrack`): $TMTRACK_DASK_DRIVER,
/// else the one beside this binary's own files, found from the binary's path (/proc/self/exe) and never from paths of
/// the machine it was built on: an installed binary (PREFIX/bin/tmtrack) takes PREFIX/TMTRACK_PYTHON_INSTALL_DIR,
/// wherever PREFIX was installed or moved to; a binary in the build tree takes the build tree's (BUILD/python).
std::filesystem::path dask_driver() {
  std::vector<std::filesystem::path> candidates;
  if (const char* v = std::getenv("TMTRACK_DASK_DRIVER"); v && *v) candidates.emplace_back(v);
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
#if defined(TMTRACK_DRIVER_FROM_INSTALLED_BINARY) && defined(TMTRACK_DRIVER_FROM_BUILD_BINARY)
  if (!ec) {
    for (const char* relative : {TMTRACK_DRIVER_FROM_INSTALLED_BINARY, TMTRACK_DRIVER_FROM_BUILD_BINARY}) {
      candidates.push_back((exe.parent_path() / relative / "tmtrack_dask.py").lexically_normal());
    }
  }
#endif
  std::string looked;
  for (const auto& c : candidates) {
    if (std::filesystem::exists(c, ec)) return c;
    looked += (looked.empty() ? "" : ", ") + c.string();
  }
  if (looked.empty()) looked = "nowhere: this build has no Python module";
  throw Error("--scheduler: the distributed driver tmtrack_dask.py is not found (looked in: " + looked +
              "); build the Python module (cmake -DTMTRACK_BUILD_PYTHON=ON) and install it with the binary "
              "(cmake --install), or set TMTRACK_DASK_DRIVER");
}

struct DaskOutcome {
  std::size_t ran = 0;
  std::vector<std::string> failed;  ///< "label/sequence: error"
};

/// Runs the pairs without results as Dask tasks (one per result set and sequence) on the cluster at `scheduler`
/// through the Python driver; each task writes its result files into `out` exactly as a local run does.
DaskOutcome run_on_dask(const std::string& scheduler, const std::vector<DatasetSequence>& sequences,
                        const std::vector<ResultSet>& sets, const std::filesystem::path& out, bool force,
                        std::size_t& skipped) {
  const std::filesystem::path driver = dask_driver();
  const std::filesystem::path out_abs = std::filesystem::absolute(out);
  nlohmann::json tasks = nlohmann::json::array();
  for (const auto& set : sets) {
    write_result_params(out_abs, set);
    for (const auto& seq : sequences) {
      if (!force && result_present(out_abs, set, seq.name)) {
        ++skipped;
        continue;
      }
      nlohmann::json overrides = nlohmann::json::object();
      for (const auto& [k, v] : set.overrides) overrides[k] = v;
      tasks.push_back({{"tracker", set.tracker},
                       {"key", set.key},
                       {"label", set.label},
                       {"overrides", overrides},
                       {"sequence", seq.name},
                       {"sequence_dir", std::filesystem::absolute(seq.path).string()}});
    }
  }
  DaskOutcome outcome;
  if (tasks.empty()) return outcome;
  const nlohmann::json request = {{"scheduler", scheduler},
                                  {"module_dir", driver.parent_path().string()},
                                  {"out", out_abs.string()},
                                  {"tasks", tasks}};
  const std::filesystem::path request_file = out_abs / (".dask-request-" + std::to_string(::getpid()) + ".json");
  write_file_atomic(request_file, request.dump(1) + "\n");
  const std::string python = env_or("TMTRACK_PYTHON", TMTRACK_PYTHON_EXECUTABLE);
  // exec: the driver replaces the shell, so it is this process's child and ends with it (PR_SET_PDEATHSIG).
  const std::string command =
      "exec " + shell_quote(python) + " " + shell_quote(driver.string()) + " " + shell_quote(request_file.string());
  spdlog::info("{} tasks on the Dask scheduler {} ({})", tasks.size(), scheduler, driver.string());
  std::string reply;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw Error("--scheduler: cannot start " + python + ": " + std::strerror(errno));
  char buf[4096];
  while (const std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) reply.append(buf, n);
  const int status = pclose(pipe);
  // The driver prints its reply as one stdout line after kReplyTag; its progress goes to stderr.
  static constexpr std::string_view kReplyTag = "tmtrack-dask-reply: ";
  const auto at = reply.rfind(kReplyTag);
  nlohmann::json j;
  try {
    if (at == std::string::npos) throw std::runtime_error("no reply");
    j = nlohmann::json::parse(reply.substr(at + kReplyTag.size()));
  } catch (const std::exception&) {
    throw Error("--scheduler " + scheduler + ": the driver " + driver.string() + " ended (status " +
                std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                ") without a reply; see its messages above, or run it alone: " + command);
  }
  std::error_code ec;
  std::filesystem::remove(request_file, ec);
  // Interrupted (SIGINT reaches the driver too): score what finished, as a local eval does; run_eval then exits 3.
  const std::string error = j.value("error", nlohmann::json()).is_string() ? j["error"].get<std::string>() : "";
  if (!error.empty() && !(error == "interrupted" && interrupt_flag().load())) throw Error(error);
  outcome.ran = j.value("ran", std::size_t{0});
  for (const auto& f : j.value("failed", nlohmann::json::array())) {
    outcome.failed.push_back(f.value("label", "") + "/" + f.value("sequence", "") + ": " + f.value("error", ""));
  }
  return outcome;
}

void run_eval(const EvalOptions& o) {
  Config config = o.config.empty() ? Config{} : load_config(o.config);
  for (const auto& s : o.sets) config.set(s);
  const std::vector<std::string> trackers = o.trackers.empty() ? default_trackers() : split_list(o.trackers);
  if (trackers.empty()) throw Error("--trackers '" + o.trackers + "' names no tracker");
  check_config(config);
  warn_unread_sections(config, trackers);
  std::vector<std::string> swept;
  for (const auto& item : o.sweeps) swept.push_back(sweep_axis(item).front());
  check_set_sections(swept, trackers);
  const std::vector<DatasetSequence> sequences = discover_sequences(o.dataset);
  const std::filesystem::path out(o.out);
  const std::vector<ResultSet> sets = result_sets(config, trackers, o.sweeps);

  install_interrupt_handler();
  std::size_t ran = 0, skipped = 0, failed = 0;
  std::vector<std::string> failures;
  if (!o.scheduler.empty()) {
    spdlog::info("{} result sets x {} sequences -> {} (on Dask)", sets.size(), sequences.size(), out.string());
    DaskOutcome d = run_on_dask(o.scheduler, sequences, sets, out, o.force, skipped);
    ran = d.ran;
    failed = d.failed.size();
    for (const auto& f : d.failed) spdlog::error("{}", f);
    failures = std::move(d.failed);
  } else {
    ExperimentOptions options;
    options.out_dir = out;
    options.sets = sets;
    options.jobs = o.jobs;
    options.force = o.force;
    options.stop = &interrupt_flag();
    Progress progress("eval", sets.size() * sequences.size());
    options.on_task = [&](const TaskEvent& e) {
      if (e.outcome == TaskEvent::Outcome::failed) {
        progress.finish();
        spdlog::error("{} on {} failed: {}", e.tracker, e.sequence, e.error);
        failures.push_back(e.tracker + "/" + e.sequence + ": " + e.error);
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
    spdlog::info("{} result sets x {} sequences -> {}", sets.size(), sequences.size(), out.string());
    failed = run_experiment(sequences, options);
    progress.finish();
  }
  spdlog::info("{} runs, {} already present, {} failed", ran, skipped, failed);

  EvaluationSummary summary = score_experiment(out, sequences, sets);
  summary.failed = failures;
  const RunContext context = current_context(o.command);
  write_file_atomic(out / "summary.json", summary_json(summary, context));
  const std::string markdown = summary_markdown(summary, context);
  write_file_atomic(out / "summary.md", markdown);
  const std::vector<std::filesystem::path> plots = write_summary_plots(summary, out / "plots");

  std::optional<RunFigures> figures;
  const std::string figures_tracker = !o.figures_tracker.empty() ? o.figures_tracker : default_figures_tracker(sets);
  const std::string figures_sequence = !o.figures_sequence.empty() ? o.figures_sequence : sequences.front().name;
  // A tracker is named by its label ("dtm", "dtm@KEY") or by its name (its first result set).
  const auto find_set = [&](const std::string& name) -> const ResultSet* {
    for (const auto& s : sets) {
      if (s.label == name) return &s;
    }
    for (const auto& s : sets) {
      if (s.tracker == name) return &s;
    }
    return nullptr;
  };
  const ResultSet* figures_set = find_set(figures_tracker);
  const ResultSet* baseline_set = find_set(o.figures_baseline);
  for (const auto& seq : sequences) {
    if (seq.name != figures_sequence || !figures_set) continue;
    const auto run_csv = result_path(out, *figures_set, seq.name, "_frames");
    std::error_code ec;
    if (std::filesystem::exists(run_csv, ec)) {
      const std::filesystem::path baseline_csv =
          baseline_set ? result_path(out, *baseline_set, seq.name, "_frames") : std::filesystem::path{};
      figures = write_run_figures(run_csv, baseline_csv, read_otb_boxes(seq.path / "groundtruth_rect.txt"), seq.name,
                                  figures_tracker, o.figures_baseline, out / "plots");
    }
  }
  // Interrupted before that pair finished: the figures are simply not there (exit 3 below says why).
  if (!o.figures_sequence.empty() && !figures && !interrupt_flag().load()) {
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
      "Result layout under --out; KEY = 12 hex digits of FNV-1a 64 of the tracker's full parameter set (defaults +\n"
      "overrides), so results of other parameters are never reused (a pair whose .txt and _time.txt exist under\n"
      "its key is skipped, so an interrupted eval resumes):\n"
      "  results/<tracker>/<KEY>/params.json            the tracker, the overrides and every parameter\n"
      "  results/<tracker>/<KEY>/<sequence>.txt         boxes in OTB format: x,y,w,h, 1-based, one line per frame\n"
      "                                                 (the first is the initial box; nan,nan,nan,nan = no box)\n"
      "  results/<tracker>/<KEY>/<sequence>_time.txt    seconds per frame, one line per frame (the first is init)\n"
      "  results/<tracker>/<KEY>/<sequence>_frames.csv  every per-frame field (0-based box, status, score,\n"
      "                                                 prediction, update_ms, ...; the header names them)\n"
      "  summary.json, summary.md, report.html          scored from the result files alone; plots/ the PNGs\n"
      "A tracker with several parameter sets (--sweep) is reported as tracker@KEY.\n"
      "--scheduler tcp://HOST:PORT runs one Dask task per (tracker, KEY, sequence) on that cluster (Debian:\n"
      "python3-dask python3-distributed; workers need DATASET_DIR and --out at the same paths), then scores here.\n"
      "On a terminal a progress bar is drawn; otherwise one line is logged per finished run.");
  cmd->add_option("DATASET_DIR", o->dataset, "Folder of OTB-layout sequences (or one sequence)")->required();
  cmd->add_option("--trackers", o->trackers, "Comma-separated tracker names (default: all but tld)");
  cmd->add_option("-o,--out", o->out, "Output folder")->capture_default_str();
  cmd->add_option("-j,--jobs", o->jobs,
                  "Parallel runs here (timings are distorted when above the core count; with --scheduler the "
                  "workers' threads decide)")
      ->check(CLI::Range(1u, 64u))
      ->capture_default_str();
  cmd->add_option("-c,--config", o->config, "YAML configuration with parameter sections per tracker")
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "Override a parameter: section.field=value (repeatable)");
  cmd->add_option("--sweep", o->sweeps,
                  "Evaluate every value of a parameter: section.field=v1,v2,... (repeatable: the grid of all)");
  cmd->add_option("--scheduler", o->scheduler,
                  "Run the tasks on the Dask cluster of this scheduler (tcp://HOST:PORT) instead of here");
  cmd->add_flag("--force", o->force, "Re-run pairs whose results already exist");
  cmd->add_option("--figures-sequence", o->figures_sequence,
                  "Sequence for the paper-style run figures (default: the first)");
  cmd->add_option("--figures-tracker", o->figures_tracker,
                  "Tracker of the run figures (default: the first of dtm, rtm, tm listed, else the first)");
  cmd->add_option("--figures-baseline", o->figures_baseline, "Baseline of the time-per-frame figure")
      ->capture_default_str();
  cmd->callback([o] {
    o->command = command_line();
    run_eval(*o);
  });
}

}  // namespace tmtrack::cli
