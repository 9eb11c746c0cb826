#pragma once
// Runs the real tmtrack CLI in a child process and captures its exit code and output (for tests/cli/).

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace tmtrack::test {

/// The lines of a text file (none when it cannot be read).
inline std::vector<std::string> lines_of(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

struct CliResult {
  int exit_code = -1;  ///< the process's exit code; 128 + N when killed by signal N
  std::string output;  ///< stdout and stderr interleaved
};

/// Runs `tmtrack ARGS` (ARGS as one shell-quoted string) and waits for it.
inline CliResult run_cli(const std::string& args) {
  const std::string command = std::string(TMTRACK_CLI) + " " + args + " 2>&1";
  CliResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe)) r.output += buf.data();
  const int status = pclose(pipe);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status);
  return r;
}

/// Runs `tmtrack ARGS` in the background, waits until `started` (a file the run writes once it is under way, its
/// interrupt handler installed) holds at least `lines` lines, waits `settle_s` more and sends SIGINT. However loaded
/// the machine, the signal arrives mid-run. `scratch` is a folder for the driving script.
inline CliResult interrupt_cli(const std::string& args, const std::filesystem::path& started, int lines,
                               double settle_s, const std::filesystem::path& scratch) {
  const std::filesystem::path script = scratch / "interrupt.sh";
  {
    std::FILE* f = std::fopen(script.c_str(), "w");
    if (!f) return {};
    std::fprintf(f,
                 "set -m\n%s %s &\npid=$!\n"
                 "for i in $(seq 1200); do [ -f '%s' ] && [ $(wc -l < '%s') -ge %d ] && break; sleep 0.1; done\n"
                 "sleep %g\nkill -INT $pid\nwait $pid\necho \"exit=$?\"\n",
                 TMTRACK_CLI, args.c_str(), started.c_str(), started.c_str(), lines, settle_s);
    std::fclose(f);
  }
  CliResult r;
  FILE* pipe = popen(("sh " + script.string() + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe)) r.output += buf.data();
  pclose(pipe);
  const auto at = r.output.rfind("exit=");
  if (at != std::string::npos) r.exit_code = std::stoi(r.output.substr(at + 5));
  return r;
}

/// A fresh empty folder under the system temp directory.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("tmtrack_cli_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace tmtrack::test
