#include "tmtrack/eval/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <numeric>
#include <thread>

#include <nlohmann/json.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/io/otb.hpp"
#include "tmtrack/io/sequence.hpp"
#include "tmtrack/io/track_csv.hpp"
#include "tmtrack/track/run.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack {
namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;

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
  std::vector<const LongTermSequence*> long_term;
  for (const auto* r : results) {
    if (!r->has_claims) continue;
    ++a.claim_sequences;
    a.claims.add(r->claims);
    long_term.push_back(&r->long_term);
  }
  a.long_term = long_term_scores(long_term);
  a.timed_frames = times.size();
  if (!times.empty()) {
    const TimingStats t = timing_stats(std::move(times));
    a.mean_ms = t.mean;
    a.p99_ms = t.p99;
  }
  return a;
}

}  // namespace

std::vector<ClaimFrame> claim_frames(const std::vector<TrackCsvRow>& rows, std::optional<std::size_t> iou_column,
                                     const std::vector<std::optional<Box>>& truth) {
  std::size_t n = truth.size();
  for (const auto& r : rows) n = std::max(n, r.frame);
  std::vector<const TrackCsvRow*> by_frame(n, nullptr);
  for (const auto& r : rows) {
    if (r.frame >= 1) by_frame[r.frame - 1] = &r;
  }
  std::vector<ClaimFrame> frames;
  frames.reserve(n > 0 ? n - 1 : 0);
  for (std::size_t i = 1; i < n; ++i) {  // the first frame is the initial box: not a claim
    const std::optional<Box>& t = i < truth.size() ? truth[i] : std::nullopt;
    const bool visible = t && t->valid();
    ClaimFrame f;
    if (const TrackCsvRow* r = by_frame[i]) {
      f.claimed = r->status == Status::tracking || r->status == Status::reacquired;
      f.score = r->score;
      if (iou_column && *iou_column < r->extra.size()) {
        f.overlap = r->extra[*iou_column];
      } else {
        f.overlap = visible ? (r->box ? iou(*r->box, *t) : 0.0) : NAN;
      }
    } else {
      f.overlap = visible ? 0.0 : NAN;  // no record: unclaimed, no box
    }
    frames.push_back(f);
  }
  return frames;
}

std::uint64_t fnv1a64(std::string_view text) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a offset basis and prime, 64 bits
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

namespace {

/// The canonical JSON of a tracker and its resolved parameters (compact, declaration order).
std::string canonical_params(const std::string& tracker, const ordered_json& params) {
  ordered_json j;
  j["tracker"] = tracker;
  j["params"] = params;
  return j.dump();
}

}  // namespace

ResultSet make_result_set(const std::string& tracker, const ParamMap& overrides) {
  ResultSet set;
  set.tracker = tracker;
  set.overrides = overrides;
  ordered_json params = ordered_json::object();
  for (const auto& e : tracker_params(tracker, overrides)) params[e.name] = e.value;
  set.params_json = canonical_params(tracker, params);
  char key[17];
  std::snprintf(key, sizeof key, "%016llx", static_cast<unsigned long long>(fnv1a64(set.params_json)));
  set.key = std::string(key, 12);
  set.label = tracker;
  return set;
}

void label_result_sets(std::vector<ResultSet>& sets) {
  std::map<std::string, std::size_t> per_tracker;
  for (const auto& s : sets) ++per_tracker[s.tracker];
  for (auto& s : sets) s.label = per_tracker[s.tracker] > 1 ? s.tracker + "@" + s.key : s.tracker;
}

fs::path result_dir(const fs::path& out_dir, const ResultSet& set) {
  return out_dir / "results" / set.tracker / set.key;
}

fs::path result_path(const fs::path& out_dir, const ResultSet& set, const std::string& sequence,
                     const std::string& kind) {
  return result_dir(out_dir, set) / (sequence + kind + (kind == "_frames" ? ".csv" : ".txt"));
}

void write_result_params(const fs::path& out_dir, const ResultSet& set) {
  const fs::path file = result_dir(out_dir, set) / "params.json";
  std::error_code ec;
  if (fs::exists(file, ec)) {
    std::string found;
    try {
      const ordered_json j = ordered_json::parse(read_text_file(file));
      found = canonical_params(j.at("tracker").get<std::string>(), j.at("params"));
    } catch (const nlohmann::json::exception& e) {
      found = std::string("unreadable JSON: ") + e.what();
    }
    if (found == set.params_json) return;
    throw Error(file.string() + " describes other parameters than its key " + set.key + " (" + found + " instead of " +
                    set.params_json + "); its results cannot be trusted: move the folder away and run again",
                ErrorKind::invalid_value);
  }
  const ordered_json canonical = ordered_json::parse(set.params_json);
  ordered_json j;
  j["tracker"] = set.tracker;
  j["key"] = set.key;
  j["key_of"] = "the first 12 hex digits of FNV-1a 64 of the compact JSON {\"tracker\":...,\"params\":{...}}";
  ordered_json overrides = ordered_json::object();
  for (const auto& [name, value] : set.overrides) overrides[name] = value;
  j["overrides"] = overrides;
  j["params"] = canonical.at("params");
  write_file_atomic(file, j.dump(2) + "\n");
}

bool result_present(const fs::path& out_dir, const ResultSet& set, const std::string& sequence) {
  std::error_code ec;
  return fs::exists(result_path(out_dir, set, sequence), ec) &&
         fs::exists(result_path(out_dir, set, sequence, "_time"), ec);
}

bool run_result_task(const DatasetSequence& seq, const ResultSet& set, const fs::path& out_dir,
                     const std::atomic<bool>* stop) {
  auto tracker = create_tracker(set.tracker, set.overrides);
  Sequence s = open_sequence(seq.path.string());
  if (s.groundtruth.empty() || !s.groundtruth.front()) {
    throw Error(seq.path.string() + ": the first ground-truth box is missing");
  }
  RunOptions run_options;
  run_options.stop = stop;
  const RunResult run = run_tracker(*tracker, *s.frames, *s.groundtruth.front(), run_options);
  if (run.interrupted) return false;  // leave no partial result: the pair runs again next time

  // The `iou` column: what the claim measures read (metrics.hpp), beside the status and score of the same row.
  static constexpr std::string_view kIouColumn[] = {"iou"};
  std::string times, csv = track_csv_header(kIouColumn);
  for (const auto& f : run.frames) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6f\n", f.result.update_ms / 1000.0);
    times += buf;
    const std::optional<Box>& truth = f.index < s.groundtruth.size() ? s.groundtruth[f.index] : std::nullopt;
    const double overlap[] = {truth && truth->valid() ? (f.result.box ? iou(*f.result.box, *truth) : 0.0) : NAN};
    csv += track_csv_row(f, overlap);
  }
  write_result_params(out_dir, set);
  // The boxes file is written last: its presence marks the pair as done.
  write_file_atomic(result_path(out_dir, set, seq.name, "_frames"), csv);
  write_file_atomic(result_path(out_dir, set, seq.name, "_time"), times);
  write_file_atomic(result_path(out_dir, set, seq.name), format_otb_boxes(boxes_of(run)));
  return true;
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
  // Every set's params.json before any work starts: a key collision stops the experiment before it runs.
  for (const auto& set : options.sets) write_result_params(options.out_dir, set);

  struct Task {
    const DatasetSequence* sequence;
    const ResultSet* set;
  };
  std::vector<Task> tasks;
  for (const auto& set : options.sets) {
    for (const auto& s : sequences) tasks.push_back({&s, &set});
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
      event.tracker = task.set->label;
      event.sequence = task.sequence->name;
      if (!options.force && result_present(options.out_dir, *task.set, task.sequence->name)) {
        event.outcome = TaskEvent::Outcome::skipped;
      } else {
        try {
          if (!run_result_task(*task.sequence, *task.set, options.out_dir, options.stop)) {
            event.outcome = TaskEvent::Outcome::interrupted;
          }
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
                                   const std::vector<ResultSet>& sets) {
  EvaluationSummary summary;
  summary.sets = sets;
  for (const auto& set : sets) summary.trackers.push_back(set.label);
  for (const auto& s : sequences) summary.sequences.push_back(s.name);
  std::map<std::string, BoxSequence> truth;
  for (const auto& s : sequences) truth[s.name] = read_otb_boxes(s.path / "groundtruth_rect.txt");

  for (const auto& set : sets) {
    const std::string& t = set.label;
    for (const auto& s : sequences) {
      const fs::path boxes_file = result_path(out_dir, set, s.name);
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
      const fs::path time_file = result_path(out_dir, set, s.name, "_time");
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
      const fs::path frames_file = result_path(out_dir, set, s.name, "_frames");
      if (fs::exists(frames_file, ec)) {
        std::vector<std::string> extra;
        const std::vector<TrackCsvRow> rows = read_track_csv(frames_file, &extra);
        const auto column = std::find(extra.begin(), extra.end(), "iou");
        const std::optional<std::size_t> iou_column =
            column == extra.end() ? std::nullopt : std::optional<std::size_t>(column - extra.begin());
        const std::vector<ClaimFrame> frames = claim_frames(rows, iou_column, truth[s.name]);
        r.has_claims = true;
        r.claims = score_claims(frames);
        r.long_term = LongTermSequence(frames);
        r.long_term_best = long_term_scores({&r.long_term}).best;
      }
      summary.per_sequence.push_back(r);
    }
  }

  std::map<std::string, std::vector<std::string>> by_attribute;
  for (const auto& s : sequences) {
    for (const auto& a : s.attributes) by_attribute[a].push_back(s.name);
  }
  for (const auto& t : summary.trackers) {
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
