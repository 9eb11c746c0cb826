#pragma once
// Helpers shared by the CLI's subcommands: parsing boxes, progress on a terminal, SIGINT, JSON conversions.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/eval/metrics.hpp"
#include "tmtrack/track/run.hpp"

namespace tmtrack::cli {

/// A wrong command line found by a subcommand rather than by CLI11 (e.g. a malformed `--box`): main() prints it
/// like any error and exits with 2, as for an unknown option.
class UsageError : public Error {
 public:
  using Error::Error;
};

/// Parses "x,y,w,h" (0-based pixels). Throws `UsageError` naming the text and the expected form when it is not
/// four finite numbers with a positive width and height.
Box parse_box(const std::string& text);

/// Parses "WxH" (e.g. 640x480). Throws `Error` when malformed.
cv::Size parse_size(const std::string& text);

/// A synthetic scene's frame size given to `option` (--size, --sizes): parse_size, and each side at least 64.
cv::Size parse_scene_size(const std::string& text, const std::string& option);

/// The comma-separated items of `text`, spaces dropped, empty items skipped ("dtm, kcf" → {"dtm", "kcf"}).
std::vector<std::string> split_list(const std::string& text);

/// NAME=VALUE items (repeated `--set` options) as a map. Throws `Error` naming `option` and the item when one
/// has no `=` or no name.
ParamMap parse_assignments(const std::vector<std::string>& items, const std::string& option);

/// The configuration sections some subcommand reads: every tracker's name, then detector, servo, pd, satellite,
/// rover, follow, avoid and ground.
std::vector<std::string> known_sections();

/// Checks the sections of `--set section.field=value` items: a section no subcommand reads (a misspelling) throws
/// `Error` naming it and the known sections; a known section this subcommand does not read (`used`) is a warning.
void check_set_sections(const std::vector<std::string>& sets, const std::vector<std::string>& used);

/// The flag set by SIGINT / SIGTERM once `install_interrupt_handler` has run.
const std::atomic<bool>& interrupt_flag();
void install_interrupt_handler();

/// A one-line progress bar on stderr, drawn only when stderr is a terminal.
class Progress {
 public:
  Progress(std::string label, std::optional<std::size_t> total);
  ~Progress();
  void update(std::size_t done);
  void finish();
  /// True when the bar is drawn (stderr is a terminal); commands log progress line by line otherwise.
  [[nodiscard]] bool enabled() const { return enabled_; }

 private:
  std::string label_;
  std::optional<std::size_t> total_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_;
};

/// Parameter entries as a JSON object with numbers, booleans and strings typed.
nlohmann::ordered_json to_json(const std::vector<ParamEntry>& params);
nlohmann::ordered_json to_json(const TimingStats& stats);
/// The scores of a one-pass evaluation, including the curves.
nlohmann::ordered_json to_json(const OnePassScores& scores);

/// The command line this process was started with ("tmtrack eval ../shared/datasets --jobs 2"), for reports.
const std::string& command_line();
void set_command_line(int argc, char** argv);

/// Resident memory of this process in MiB (VmRSS from /proc/self/status; 0 where unavailable).
double resident_mib();

/// Checks now that `path` can be written (so a long run does not fail at its end). Throws `Error` if not.
void check_writable(const std::string& path);

}  // namespace tmtrack::cli
