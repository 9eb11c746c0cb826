#pragma once
/// @file
/// Running trackers over a dataset and scoring them from their result files alone (got-10k / pysot style).
///
/// Layout of an experiment folder; KEY names the tracker's full parameter set (`ResultSet::key`):
/// ```
/// OUT/results/<tracker>/<KEY>/params.json           the tracker and every parameter (defaults + overrides)
/// OUT/results/<tracker>/<KEY>/<sequence>.txt         OTB boxes, 1-based, one line per frame (first = initial box)
/// OUT/results/<tracker>/<KEY>/<sequence>_time.txt    seconds per frame, one line per frame (first = init)
/// OUT/results/<tracker>/<KEY>/<sequence>_frames.csv  the per-frame CSV of io/track_csv.hpp, plus a column `iou`
///                                                     (IoU with the ground truth; 0 without a box, nan where
///                                                     the ground truth is absent)
/// ```
/// The claim measures (metrics.hpp: false-claim and missed rates, long-term Pr/Re/F) are computed from the
/// `_frames.csv` rows alone: `status`, `score` and `iou` (for older files without `iou`, the IoU of the row's box
/// with the ground truth).
/// A (result set, sequence) pair whose `.txt` and `_time.txt` exist is skipped, so an interrupted evaluation
/// resumes; results of other parameters live under another key and are never reused. (Results of the layout before
/// keys, `OUT/results/<tracker>/<sequence>.txt`, are not read.)

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tmtrack/core/params.hpp"
#include "tmtrack/eval/metrics.hpp"
#include "tmtrack/io/track_csv.hpp"

namespace tmtrack {

/// An OTB-layout sequence of a dataset folder.
struct DatasetSequence {
  std::string name;
  std::filesystem::path path;
  std::vector<std::string> attributes;  ///< from SOURCE.txt, when listed
};

/// The OTB-layout folders directly under `dataset_dir` (or `dataset_dir` itself when it is one), sorted by name.
/// Throws `Error` when the folder does not exist or holds no OTB sequence.
std::vector<DatasetSequence> discover_sequences(const std::filesystem::path& dataset_dir);

/// What produced a set of results: a tracker and its full parameter set. Results are keyed by it.
struct ResultSet {
  std::string tracker;  ///< factory name ("dtm")
  ParamMap overrides;   ///< the values given (config file, `--set`, a sweep point); the rest are defaults
  /// The canonical JSON of the tracker and every parameter after the overrides (compact, declaration order):
  /// `{"tracker":"dtm","params":{"field":"value",...}}`, values as `tracker_params` formats them.
  std::string params_json;
  /// 12 hex digits of the FNV-1a 64-bit hash of `params_json`: stable across runs, builds and machines.
  std::string key;
  /// Its name in reports: the tracker name, or "tracker@key" when the experiment has several sets of the tracker.
  std::string label;
};

/// The result set of `tracker` with `overrides` (validated: throws `Error` for an unknown tracker or field or a bad
/// value). `label` is the tracker name.
ResultSet make_result_set(const std::string& tracker, const ParamMap& overrides = {});

/// Gives sets of a tracker that appears with several keys the label "tracker@key" (the others keep the tracker
/// name), so every label is unique.
void label_result_sets(std::vector<ResultSet>& sets);

/// FNV-1a, 64 bits (Fowler, Noll, Vo), of `text`.
std::uint64_t fnv1a64(std::string_view text);

/// `OUT/results/<tracker>/<key>`.
std::filesystem::path result_dir(const std::filesystem::path& out_dir, const ResultSet& set);

/// Writes `params.json` of `set` into its result folder (once; an existing identical one is left alone). Throws
/// `Error` when the folder's `params.json` names other parameters (a key collision, or a file edited by hand).
void write_result_params(const std::filesystem::path& out_dir, const ResultSet& set);

/// True when the pair's boxes and times files exist (the boxes file is written last).
bool result_present(const std::filesystem::path& out_dir, const ResultSet& set, const std::string& sequence);

/// Runs `set` on one sequence and writes its result files (each atomically: temporary file + rename, the boxes file
/// last) and `params.json`. The one code path of local and distributed evaluations. Returns false when `stop` was
/// raised mid-run (nothing written). Throws `Error` when the sequence cannot be read or the tracker fails.
bool run_result_task(const DatasetSequence& sequence, const ResultSet& set, const std::filesystem::path& out_dir,
                     const std::atomic<bool>* stop = nullptr);

/// Progress of an experiment, reported after each (tracker, sequence) task.
struct TaskEvent {
  std::string tracker;  ///< the result set's label
  std::string sequence;
  /// `interrupted`: stopped by `ExperimentOptions::stop` mid-run; nothing is written, the pair runs again next time.
  enum class Outcome { ran, skipped, failed, interrupted } outcome = Outcome::ran;
  std::string error;         ///< why it failed
  std::size_t completed = 0; ///< tasks finished so far (including this one)
  std::size_t total = 0;
};

struct ExperimentOptions {
  std::filesystem::path out_dir;
  /// What to run: one result set per tracker and parameter set (`make_result_set`, `label_result_sets`).
  std::vector<ResultSet> sets;
  /// Parallel tasks. Timings are measured per task; more jobs than cores distorts them.
  unsigned jobs = 1;
  /// Re-run pairs whose results already exist.
  bool force = false;
  const std::atomic<bool>* stop = nullptr;
  std::function<void(const TaskEvent&)> on_task;  ///< called from worker threads, one call at a time
};

/// Runs every result set on every sequence, writing the result files above. Tracker failures on a sequence are
/// reported through `on_task` and do not stop the experiment. Returns the number of failed tasks.
std::size_t run_experiment(const std::vector<DatasetSequence>& sequences, const ExperimentOptions& options);

/// The scores of one tracker on one sequence, from its result files.
struct SequenceResult {
  std::string tracker;       ///< the result set's label
  std::string sequence;
  OnePassScores scores;      ///< `scores.frames_scored`: frames with a valid ground-truth box
  std::size_t frames = 0;    ///< result lines (every frame run, the initial box included); not the scored frames
  double fps = 0.0;          ///< 1 / mean update time over frames 2..N
  double mean_update_ms = 0.0;
  std::vector<double> update_ms;  ///< the update time of each of frames 2..N, ms (from `_time.txt`)
  /// True when the pair has a `_frames.csv`: the claim measures below exist.
  bool has_claims = false;
  ClaimScores claims;                ///< false-claim and missed counts of frames 2..N
  LongTermSequence long_term;        ///< Pr(τ), Re(τ) of frames 2..N
  LongTermPoint long_term_best;      ///< this sequence's F-maximising point (over its own scores)
};

/// The frames 2..N of a `_frames.csv` as the claim measures see them: `rows` with their `iou` column at
/// `iou_column` (an index into `TrackCsvRow::extra`; none: the IoU of the row's box with `truth`). Frames missing
/// from `rows` are unclaimed without a box; frames past `truth` have no ground truth.
std::vector<ClaimFrame> claim_frames(const std::vector<TrackCsvRow>& rows,
                                     std::optional<std::size_t> iou_column,
                                     const std::vector<std::optional<Box>>& truth);

/// Averages over a set of sequences (mean of per-sequence figures and curves, the OTB convention), and the update
/// time over all their frames.
struct AggregateResult {
  std::string tracker;
  std::size_t sequences = 0;
  double auc = 0.0;
  double precision20 = 0.0;
  double normalised_precision = 0.0;
  double mean_iou = 0.0;
  /// Mean over sequences of per-sequence fps. Kept for compatibility; a few short, near-instant sequences dominate
  /// it, so `mean_ms` is the speed figure to quote.
  double fps = 0.0;
  /// Frame-weighted mean update time per frame, ms: the total update time of frames 2..N of every sequence over
  /// their number (`timed_frames`), lost frames included.
  double mean_ms = 0.0;
  double p99_ms = 0.0;             ///< 99th percentile (nearest rank) of those per-frame times, ms
  std::size_t timed_frames = 0;    ///< frames 2..N with a time, over the sequences
  std::size_t result_lines = 0;    ///< result lines over the sequences (`SequenceResult::frames`)
  std::size_t frames_scored = 0;   ///< frames with a valid ground-truth box, over the sequences
  std::array<double, kSuccessPoints> success{};
  std::array<double, kPrecisionPoints> precision{};
  std::size_t claim_sequences = 0;  ///< sequences with claim measures (a `_frames.csv`)
  ClaimScores claims;               ///< pooled over those sequences
  /// Pr(τ), Re(τ) averaged over those sequences at each τ, F and its maximum (the VOT long-term way).
  LongTermScores long_term;
};

struct EvaluationSummary {
  std::vector<std::string> trackers;  ///< labels of the result sets, in `sets` order
  std::vector<ResultSet> sets;
  std::vector<std::string> sequences;
  std::vector<SequenceResult> per_sequence;                 ///< every (tracker, sequence) with results
  std::vector<AggregateResult> overall;                     ///< one per tracker, in `trackers` order
  std::map<std::string, std::vector<AggregateResult>> per_attribute;  ///< attribute → one per tracker
  std::vector<std::string> missing;                         ///< "tracker/sequence" pairs without results
  /// "tracker/sequence: error" of the runs that failed in this evaluation (filled by the caller of the runs)
  std::vector<std::string> failed;
};

/// Scores the result files under `out_dir` against the sequences' ground truth.
EvaluationSummary score_experiment(const std::filesystem::path& out_dir, const std::vector<DatasetSequence>& sequences,
                                   const std::vector<ResultSet>& sets);

/// Path of a result file: `kind` is "" (boxes), "_time" or "_frames" (CSV).
std::filesystem::path result_path(const std::filesystem::path& out_dir, const ResultSet& set,
                                  const std::string& sequence, const std::string& kind = "");

}  // namespace tmtrack
