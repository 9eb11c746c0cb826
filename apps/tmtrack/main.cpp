// tmtrack: template-matching tracking and visual servoing from the command line.
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>

#include <opencv2/core/utils/logger.hpp>
#include <spdlog/spdlog.h>

#include "cli_util.hpp"
#include "commands.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/version.hpp"

namespace {

/// Keeps the libraries' own messages (OpenCV's `[ WARN:0@…]`, FFmpeg's `[mov,mp4 @ 0x…] moov atom not found`,
/// GStreamer's) off stderr, where they would come before tmtrack's one-line message; `-v` lets them through. Set
/// before any capture is opened: OpenCV reads OPENCV_FFMPEG_LOGLEVEL when its FFmpeg back end first starts, and
/// GStreamer reads GST_DEBUG when it initialises. A variable the user set is left alone.
void quiet_libraries(bool verbose) {
  if (verbose) return;  // OpenCV's default level (warnings) and the back ends' own defaults
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);  // AV_LOG_QUIET
  ::setenv("GST_DEBUG", "0", 0);
}

}  // namespace

int main(int argc, char** argv) {
  // Named here, so usage lines say `tmtrack`, not the path the binary was started by.
  CLI::App app{"tmtrack — track one target through video by template matching, and servo on it", "tmtrack"};
  app.set_version_flag("--version", std::string("tmtrack ") + tmtrack::kVersion, "Print the version and exit");
  app.require_subcommand(1);
  app.fallthrough();  // global options (-v) may follow the subcommand
  app.set_help_all_flag("--help-all", "Show the help of every subcommand");
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "Log debug messages");
  app.parse_complete_callback([&] {
    spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::info);
    quiet_libraries(verbose);
  });
  spdlog::set_pattern("%^[%l]%$ %v");

  tmtrack::cli::set_command_line(argc, argv);
  tmtrack::cli::add_track_command(app);
  tmtrack::cli::add_synth_command(app);
  tmtrack::cli::add_scenes_command(app);
  tmtrack::cli::add_detect_command(app);
  tmtrack::cli::add_eval_command(app);
  tmtrack::cli::add_trackers_command(app);
  tmtrack::cli::add_params_command(app);
  tmtrack::cli::add_servo_command(app);
  tmtrack::cli::add_rover_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? tmtrack::cli::kOk : tmtrack::cli::kUsage;
  } catch (const tmtrack::cli::Interrupted& e) {
    std::cerr << "tmtrack: " << e.what() << "\n";
    return tmtrack::cli::kInterrupted;
  } catch (const tmtrack::cli::UsageError& e) {
    std::cerr << "tmtrack: error: " << e.what() << "\n";
    return tmtrack::cli::kUsage;
  } catch (const tmtrack::Error& e) {
    std::cerr << "tmtrack: error: " << e.what() << "\n";
    return tmtrack::cli::kFailure;
  } catch (const std::exception& e) {
    std::cerr << "tmtrack: error: " << e.what() << "\n";
    return tmtrack::cli::kFailure;
  }
  return tmtrack::cli::kOk;
}
