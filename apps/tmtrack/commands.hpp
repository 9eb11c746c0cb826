#pragma once
// The CLI's subcommands: each file `cmd_<name>.cpp` adds one subcommand to the app.
// A subcommand's callback throws `tmtrack::Error` (or CLI11's errors) on bad input; main() turns that into a
// one-line message and an exit code (see exit_codes below).

#include <stdexcept>

#include <CLI/CLI.hpp>

namespace tmtrack::cli {

/// Exit codes of the tmtrack CLI (documented in the README).
enum ExitCode : int {
  kOk = 0,
  kFailure = 1,      ///< the run failed (bad input, unreadable file, invalid parameter)
  kUsage = 2,        ///< the command line is wrong (unknown option, missing argument)
  kInterrupted = 3,  ///< interrupted by SIGINT/SIGTERM; outputs hold every frame processed so far
};

/// Thrown by a subcommand stopped by SIGINT/SIGTERM once it has written and closed every output; main() prints
/// `what()` and exits with kInterrupted. Unwinding (not std::exit) lets every writer's destructor run.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void add_track_command(CLI::App& app);
void add_synth_command(CLI::App& app);
void add_trackers_command(CLI::App& app);
void add_params_command(CLI::App& app);
void add_eval_command(CLI::App& app);
void add_detect_command(CLI::App& app);
void add_servo_command(CLI::App& app);
void add_rover_command(CLI::App& app);
void add_scenes_command(CLI::App& app);

}  // namespace tmtrack::cli
