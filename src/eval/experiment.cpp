#include "tmtrack/eval/experiment.hpp"

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <numeric>
#include <thread>

#include "tmtrack/core/error.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/io/otb.hpp"
#include "tmtrack/io/sequence.hpp"
#include "tmtrack/io/track_csv.hpp"
#include "tmtrack/track/run.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace fs = std::filesystem;

namespace {

bool is_otb_folder(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p / "img", ec) && fs::exists(p / "groundtruth_rect.txt", ec);
}

/// Reads one number per line (seconds) from a `_time.txt` file.
std::vector<double> read_times(const fs::path& path) {
  std::vector<double> times;
  const std::string text = read_text_file(path);
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    if (!line.empty()) times.push_back(std::strtod(line.c_str(), nullptr));
    start = end + 1;
  }
  return times;
}

/// Runs one pair and writes its result files. Returns false when the run was interrupted (nothing written).
bool run_task(const DatasetSequence& seq, const std::string& tracker_name, const ExperimentOptions& options) {
  const auto it = options.params.find(tracker_name);
  auto tracker = create_tracker(tracker_name, it == options.params.end() ? ParamMap{} : it->second);
  Sequence s = open_sequence(seq.path.string());
  if (s.groundtruth.empty() || !s.groundtruth.front()) {
    throw Error(seq.path.string() + ": the first ground-truth box is missing");
  }
  RunOptions run_options;
  run_options.stop = options.stop;
  const RunResult run = run_tracker(*tracker, *s.frames, *s.groundtruth.front(), run_options);
  if (run.interrupted) return false;  // leave no partial result: the pair runs again next time

  std::string times, csv = track_csv_header();
  for (const auto& f : run.frames) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6f\n", f.result.update_ms / 1000.0);
    times += buf;
    csv += track_csv_row(f);
  }
  // The boxes file is written last: its presence marks the pair as done.
  write_file_atomic(result_path(options.out_dir, tracker_name, seq.name, "_frames"), csv);
  write_file_atomic(result_path(options.out_dir, tracker_name, seq.name, "_time"), times);
  write_file_atomic(result_path(options.out_dir, tracker_name, seq.name), format_otb_boxes(boxes_of(run)));
  return true;
}

template <std::size_t N>
void add_to(std::array<double, N>& sum, const std::array<double, N>& v) {
  for (std::size_t i = 0; i < N; ++i) sum[i] += v[i];
}

AggregateResult aggregate(const std::string& tracker, const std::vector<const SequenceResult*>& results) {
  AggregateResult a;
  a.tracker = tracker;
  a.sequences = results.size();
  if (results.empty()) return a;
  std::vector<double> times;
  for (const auto* r : results) {
    times.insert(times.end(), r->update_ms.begin(), r->update_ms.end());
    a.result_lines += r->frames;
    a.frames_scored += r->scores.frames_scored;
    a.auc += r->scores.auc;
    a.precision20 += r->scores.precision20;
    a.normalised_precision += r->scores.normalised_precision_auc;
    a.mean_iou += r->scores.mean_iou;
    a.fps += r->fps;
    add_to(a.success, r->scores.success);
    add_to(a.precision, r->scores.precision);
  }
  const auto n = static_cast<double>(results.size());
  a.auc /= n;
  a.precision20 /= n;
  a.normalised_precision /= n;
  a.mean_iou /= n;
  a.fps /= n;
  for (auto& v : a.success) v /= n;
  for (auto& v : a.precision) v /= n;
  a.timed_frames = times.size();
  if (!times.empty()) {
    const TimingStats t = timing_stats(std::move(times));
    a.mean_ms = t.mean;
    a.p99_ms = t.p99;
  }
  return a;
}

}  // namespace

fs::path result_path(const fs::path& out_dir, const std::string& tracker, const std::string& sequence,
                     const std::string& kind) {
  return out_dir / "results" / tracker / (sequence + kind + (kind == "_frames" ? ".csv" : ".txt"));
}

std::vector<DatasetSequence> discover_sequences(const fs::path& dataset_dir) {
  std::error_code ec;
  if (!fs::is_directory(dataset_dir, ec)) {
    throw Error("dataset folder '" + dataset_dir.string() + "' does not exist; give a folder of OTB sequences");
  }
  std::vector<fs::path> folders;
  if (is_otb_folder(dataset_dir)) {
    folders.push_back(dataset_dir);
  } else {
    for (const auto& entry : fs::directory_iterator(dataset_dir, ec)) {
      if (entry.is_directory(ec) && is_otb_folder(entry.path())) folders.push_back(entry.path());
    }
  }
  std::sort(folders.begin(), folders.end());
  if (folders.empty()) {
    throw Error("'" + dataset_dir.string() + "' holds no OTB sequence (a folder with img/ and groundtruth_rect.txt)");
  }
  std::vector<DatasetSequence> sequences;
  for (const auto& f : folders) {
    Sequence s = open_sequence(f.string());
    sequences.push_back({f.filename().string(), f, s.attributes});
  }
  return sequences;
}

std::size_t run_experiment(const std::vector<DatasetSequence>& sequences, const ExperimentOptions& options) {
  // Validate tracker names and parameters before any work starts.
  for (const auto& t : options.trackers) {
    const auto it = options.params.find(t);
    (void)tracker_params(t, it == options.params.end() ? ParamMap{} : it->second);
  }

  struct Task {
    const DatasetSequence* sequence;
    const std::string* tracker;
  };
  std::vector<Task> tasks;
  for (const auto& t : options.trackers) {
    for (const auto& s : sequences) tasks.push_back({&s, &t});
  }
  std::mutex mutex;
  std::size_t next = 0, completed = 0, failed = 0;
  auto worker = [&] {
    while (true) {
      Task task{};
      {
        std::lock_guard lock(mutex);
        if (next >= tasks.size() || (options.stop && options.stop->load())) return;
        task = tasks[next++];
      }
      TaskEvent event;
      event.tracker = *task.tracker;
      event.sequence = task.sequence->name;
      std::error_code ec;
      const bool done = fs::exists(result_path(options.out_dir, *task.tracker, task.sequence->name), ec) &&
                        fs::exists(result_path(options.out_dir, *task.tracker, task.sequence->name, "_time"), ec);
      if (done && !options.force) {
        event.outcome = TaskEvent::Outcome::skipped;
      } else {
        try {
          if (!run_task(*task.sequence, *task.tracker, options)) event.outcome = TaskEvent::Outcome::interrupted;
        } catch (const std::exception& e) {
          event.outcome = TaskEvent::Outcome::failed;
          event.error = e.what();
        }
      }
      std::lock_guard lock(mutex);
      if (event.outcome == TaskEvent::Outcome::failed) ++failed;
      event.completed = ++completed;
      event.total = tasks.size();
      if (options.on_task) options.on_task(event);
    }
  };
  const unsigned jobs = std::max(1u, std::min<unsigned>(options.jobs, static_cast<unsigned>(tasks.size())));
  std::vector<std::thread> threads;
  for (unsigned i = 1; i < jobs; ++i) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  return failed;
}

EvaluationSummary score_experiment(const fs::path& out_dir, const std::vector<DatasetSequence>& sequences,
                                   const std::vector<std::string>& trackers) {
  EvaluationSummary summary;
  summary.trackers = trackers;
  for (const auto& s : sequences) summary.sequences.push_back(s.name);
  std::map<std::string, BoxSequence> truth;
  for (const auto& s : sequences) truth[s.name] = read_otb_boxes(s.path / "groundtruth_rect.txt");

  for (const auto& t : trackers) {
    for (const auto& s : sequences) {
      const fs::path boxes_file = result_path(out_dir, t, s.name);
      std::error_code ec;
      if (!fs::exists(boxes_file, ec)) {
        summary.missing.push_back(t + "/" + s.name);
        continue;
      }
      SequenceResult r;
      r.tracker = t;
      r.sequence = s.name;
      const BoxSequence boxes = read_otb_boxes(boxes_file);
      r.frames = boxes.size();
      r.scores = score_one_pass(boxes, truth[s.name]);
      const fs::path time_file = result_path(out_dir, t, s.name, "_time");
      if (fs::exists(time_file, ec)) {
        const std::vector<double> times = read_times(time_file);
        if (times.size() > 1) {
          const double mean_s = std::accumulate(times.begin() + 1, times.end(), 0.0) /
                                static_cast<double>(times.size() - 1);
          r.mean_update_ms = mean_s * 1000.0;
          r.fps = mean_s > 0 ? 1.0 / mean_s : 0.0;
          r.update_ms.reserve(times.size() - 1);
          for (auto it = times.begin() + 1; it != times.end(); ++it) r.update_ms.push_back(*it * 1000.0);
        }
      }
      summary.per_sequence.push_back(r);
    }
  }

  std::map<std::string, std::vector<std::string>> by_attribute;
  for (const auto& s : sequences) {
    for (const auto& a : s.attributes) by_attribute[a].push_back(s.name);
  }
  for (const auto& t : trackers) {
    std::vector<const SequenceResult*> all;
    for (const auto& r : summary.per_sequence) {
      if (r.tracker == t) all.push_back(&r);
    }
    summary.overall.push_back(aggregate(t, all));
    for (const auto& [attribute, names] : by_attribute) {
      std::vector<const SequenceResult*> subset;
      for (const auto* r : all) {
        if (std::find(names.begin(), names.end(), r->sequence) != names.end()) subset.push_back(r);
      }
      summary.per_attribute[attribute].push_back(aggregate(t, subset));
    }
  }
  return summary;
}

}  // namespace tmtrack
