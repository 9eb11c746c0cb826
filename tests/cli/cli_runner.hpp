#pragma once
// Runs the real tmtrack CLI in a child process and captures its exit code and output (for tests/cli/).

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace tmtrack::test {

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

/// A fresh empty folder under the system temp directory.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("tmtrack_cli_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace tmtrack::test
