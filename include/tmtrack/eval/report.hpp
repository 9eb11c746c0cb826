#pragma once
/// @file
/// Reports of an evaluation: `summary.json`, a markdown table, PNG plots and a self-contained HTML page.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tmtrack/eval/experiment.hpp"
#include "tmtrack/io/otb.hpp"

namespace tmtrack {

/// Where and when a report was made (printed in every report).
struct RunContext {
  std::string date;     ///< ISO date and time, UTC
  std::string machine;  ///< CPU model and core count
  std::string command;  ///< the command line that produced it
};

/// The current date and this machine's description.
RunContext current_context(std::string command);

/// The summary as JSON text: per tracker overall and per attribute, per sequence, with the protocol named.
std::string summary_json(const EvaluationSummary& summary, const RunContext& context);

/// A markdown table of overall figures (one row per tracker), then per-sequence AUC.
std::string summary_markdown(const EvaluationSummary& summary, const RunContext& context);

/// Writes success.png, precision.png, auc_per_sequence.png, speed_vs_accuracy.png and long_term_pr.png (the
/// long-term precision–recall curve of each tracker) into `dir`; returns the paths written. A chart with nothing to
/// draw (no tracker with results, as after an evaluation interrupted before any pair finished) is not written.
std::vector<std::filesystem::path> write_summary_plots(const EvaluationSummary& summary,
                                                       const std::filesystem::path& dir);

/// The paper-style figures of one run (Cai et al. 2015, Figures 8, 10, 11, 12) from per-frame CSVs:
/// centroid x and y over frames against the ground truth, prediction error per frame, real vs predicted path, and
/// time per frame of `run_csv` beside `baseline_csv` (e.g. dtm vs tm; the tracker alone when `baseline_csv` does not
/// exist). Lost frames break the centroid curves and are left out of the prediction error and the path (a lost
/// tracker's prediction is an extrapolation it does not act on); a tracker without predictions gets neither of those
/// two figures. Returns the PNG paths written into `dir`.
struct RunFigures {
  std::string sequence;
  std::string tracker;
  std::string baseline;
  std::vector<std::filesystem::path> pngs;
  /// Prediction error statistics (Figure 10): max and mean absolute error in x, y and distance, in pixels.
  double max_err_x = 0, mean_err_x = 0, max_err_y = 0, mean_err_y = 0, max_err_d = 0, mean_err_d = 0;
  std::size_t predicted_frames = 0;
  double mean_ms = 0;
  /// The baseline's mean update time; empty when the baseline has no results on the sequence (not run), in which
  /// case the time figure shows the tracker alone.
  std::optional<double> baseline_mean_ms;
};
RunFigures write_run_figures(const std::filesystem::path& run_csv, const std::filesystem::path& baseline_csv,
                             const BoxSequence& truth, const std::string& sequence, const std::string& tracker,
                             const std::string& baseline, const std::filesystem::path& dir);

/// A self-contained HTML page (PNG images embedded) with the tables, the summary plots and the run figures.
std::string summary_html(const EvaluationSummary& summary, const RunContext& context,
                         const std::vector<std::filesystem::path>& plots, const std::optional<RunFigures>& figures);

}  // namespace tmtrack
