#pragma once
// Helpers shared by the CLI's subcommands: parsing boxes, progress on a terminal, SIGINT, JSON conversions.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/core/params.hpp"
#include "tmtrack/eval/metrics.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/track/run.hpp"

namespace tmtrack::cli {

/// A wrong command line found by a subcommand rather than by CLI11 (e.g. a malformed `--box`): main() prints it
/// like any error and exits with 2, as for an unknown option.
class UsageError : public Error {
 public:
  using Error::Error;
};

/// Parses "x,y,w,h" (0-based pixels; spaces around the numbers allowed). Throws `UsageError` naming the text and
/// the expected form when it is not four finite numbers with a width and height of at least one pixel.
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

/// Checks the sections of `section.field=value` items (`--sweep` axes): a section no subcommand reads (a
/// misspelling) throws `Error` naming it and the known sections; a known section this subcommand does not read
/// (`used`) is a warning.
void check_set_sections(const std::vector<std::string>& sets, const std::vector<std::string>& used);

/// Checks a whole configuration (a `--config` file and the `--set` options on top of it), one rule for both: a
/// section no subcommand reads (`known_sections`), a field its section does not have, a value that does not parse
/// or breaks its rule, and a `tracker:` that names no tracker each throw `Error` that starts with where it was
/// given ("cfg.yaml:3:3: ..." or "--set 'dtm.x=1': ..."). Every section is checked, also those this command does
/// not read. Call it before anything applies the configuration.
void check_config(const Config& config);

/// Warns about each section of `config` this command does not read (not in `used`): it is ignored.
void warn_unread_sections(const Config& config, const std::vector<std::string>& used);

/// The flag set by SIGINT / SIGTERM once `install_interrupt_handler` has run.
const std::atomic<bool>& interrupt_flag();
void install_interrupt_handler();

/// Test hook, called by each command once per frame (or step) done, `frames_done` counting from 1: when the
/// environment variable TMTRACK_TEST_SIGNAL_AT_FRAME is `frames_done`, raises SIGTERM here, as a signal arriving
/// during that frame would. Lets tests deliver a signal at an exact frame however fast the machine is.
void signal_hook(std::size_t frames_done);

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

/// Creates the output folder `dir` given to `option` (e.g. "--out") if needed and checks that files can be written
/// in it. Throws `Error` naming the option, the folder and the reason when not.
void make_output_folder(const std::filesystem::path& dir, const std::string& option);

}  // namespace tmtrack::cli
