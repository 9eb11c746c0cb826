#include "cli_util.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "tmtrack/core/error.hpp"
#include "tmtrack/sections.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack::cli {
namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void on_signal(int) { g_interrupted.store(true); }

std::vector<double> parse_numbers(const std::string& text, char sep) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find(sep, start);
    if (end == std::string::npos) end = text.size();
    // Spaces around a number are allowed ("10, 10, 20, 20").
    std::string token = text.substr(start, end - start);
    const std::size_t first = token.find_first_not_of(" \t");
    token = first == std::string::npos ? std::string() : token.substr(first, token.find_last_not_of(" \t") - first + 1);
    double v = 0.0;
    auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (token.empty() || ec != std::errc{} || ptr != token.data() + token.size()) return {};
    values.push_back(v);
    start = end + 1;
  }
  return values;
}

}  // namespace

Box parse_box(const std::string& text) {
  const auto v = parse_numbers(text, ',');
  if (v.size() != 4) {
    throw UsageError("--box '" + text + "' must be four numbers x,y,w,h (0-based pixels, e.g. --box 120,80,40,40)");
  }
  const Box box{v[0], v[1], v[2], v[3]};
  if (!box.valid()) {
    throw UsageError("--box '" + text + "' must be x,y,w,h with finite values and a positive width and height");
  }
  if (box.width < 1.0 || box.height < 1.0) {
    throw UsageError(fmt::format("--box '{}': the width and height are {:g} and {:g} pixels; x,y,w,h are in pixels "
                                 "(0-based, not fractions of the frame) and w and h must be at least 1",
                                 text, box.width, box.height));
  }
  return box;
}

cv::Size parse_size(const std::string& text) {
  const auto v = parse_numbers(text, 'x');
  if (v.size() != 2 || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) || v[0] < 1 || v[1] < 1 ||
      v[0] > 16384 || v[1] > 16384) {
    throw Error("size '" + text + "' must be WIDTHxHEIGHT in whole pixels, e.g. 640x480");
  }
  return {static_cast<int>(v[0]), static_cast<int>(v[1])};
}

cv::Size parse_scene_size(const std::string& text, const std::string& option) {
  const cv::Size size = parse_size(text);
  if (size.width < 64 || size.height < 64) throw Error(option + " must be at least 64x64, got '" + text + "'");
  return size;
}

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> out;
  std::string item;
  for (const char c : text + ",") {
    if (c == ',') {
      if (!item.empty()) out.push_back(item);
      item.clear();
    } else if (c != ' ') {
      item += c;
    }
  }
  return out;
}

ParamMap parse_assignments(const std::vector<std::string>& items, const std::string& option) {
  ParamMap map;
  for (const auto& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw Error(option + " expects NAME=VALUE, got '" + item + "'");
    map[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return map;
}

std::vector<std::string> known_sections() {
  std::vector<std::string> names;
  for (const TrackerInfo& t : available_trackers()) names.emplace_back(t.name);
  for (const char* s : {"detector", "servo", "pd", "satellite", "rover", "follow", "avoid", "ground"}) {
    names.emplace_back(s);
  }
  return names;
}

void check_set_sections(const std::vector<std::string>& sets, const std::vector<std::string>& used) {
  const std::vector<std::string> known = known_sections();
  for (const std::string& item : sets) {
    const std::string section = item.substr(0, item.find('.'));
    if (std::find(known.begin(), known.end(), section) == known.end()) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      throw Error("--set '" + item + "': unknown section '" + section + "'; the sections are " + list);
    }
    if (std::find(used.begin(), used.end(), section) == used.end()) {
      std::string list;
      for (const std::string& u : used) list += (list.empty() ? "" : ", ") + u;
      spdlog::warn("--set '{}': this command does not read section '{}' (it reads {}); ignored", item, section, list);
    }
  }
}

namespace {

std::string joined(const std::vector<std::string>& items) {
  std::string list;
  for (const std::string& item : items) list += (list.empty() ? "" : ", ") + item;
  return list;
}

/// Checks one section's fields together; when they fail, points at the field that is wrong by itself (an unknown
/// name, a value that does not parse or breaks its own rule), else at the section (a rule between its fields).
void check_section(const Config& config, const std::string& section, const ParamMap& fields) {
  try {
    (void)section_params(section, fields);
    return;
  } catch (const Error& whole) {
    for (const auto& [field, value] : fields) {
      try {
        (void)section_params(section, {{field, value}});
      } catch (const Error& e) {
        throw Error(config.origin(section + "." + field) + ": " + e.what(), e.kind());
      }
    }
    throw Error(config.origin(section) + ": section '" + section + "': " + whole.what(), whole.kind());
  }
}

}  // namespace

void check_config(const Config& config) {
  if (config.tracker) {
    try {
      (void)tracker_params(*config.tracker);
    } catch (const Error& e) {
      throw Error(config.origin("tracker") + ": " + e.what(), e.kind());
    }
  }
  const std::vector<std::string> known = known_sections();
  for (const auto& [section, fields] : config.sections) {
    if (std::find(known.begin(), known.end(), section) == known.end()) {
      throw Error(config.origin(section) + ": unknown section '" + section + "'; the sections are " + joined(known),
                  ErrorKind::unknown_name);
    }
    check_section(config, section, fields);
  }
}

void warn_unread_sections(const Config& config, const std::vector<std::string>& used) {
  for (const auto& [section, fields] : config.sections) {
    if (std::find(used.begin(), used.end(), section) == used.end()) {
      spdlog::warn("{}: this command does not read section '{}' (it reads {}); ignored", config.origin(section),
                   section, joined(used));
    }
  }
}

const std::atomic<bool>& interrupt_flag() { return g_interrupted; }

void install_interrupt_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

void signal_hook(std::size_t frames_done) {
  static const std::size_t at = [] {
    const char* text = std::getenv("TMTRACK_TEST_SIGNAL_AT_FRAME");
    std::size_t n = 0;
    if (text) std::from_chars(text, text + std::strlen(text), n);
    return n;
  }();
  if (at > 0 && frames_done == at) std::raise(SIGTERM);
}

Progress::Progress(std::string label, std::optional<std::size_t> total)
    : label_(std::move(label)), total_(total), enabled_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() { finish(); }

void Progress::update(std::size_t done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(100) && (!total_ || done < *total_)) return;
  last_ = now;
  drawn_ = true;
  const double seconds = std::chrono::duration<double>(now - start_).count();
  const double rate = seconds > 0 ? static_cast<double>(done) / seconds : 0.0;
  if (total_ && *total_ > 0) {
    constexpr int width = 30;
    const double fraction = std::min(1.0, static_cast<double>(done) / static_cast<double>(*total_));
    const int filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r%s [%s%s] %zu/%zu frames %6.1f fps", label_.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done, *total_, rate);
  } else {
    std::fprintf(stderr, "\r%s %zu frames %6.1f fps", label_.c_str(), done, rate);
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (enabled_ && drawn_) {
    std::fprintf(stderr, "\n");
    drawn_ = false;
  }
}

nlohmann::ordered_json to_json(const std::vector<ParamEntry>& params) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& p : params) {
    if (p.kind == "number") {
      j[p.name] = std::stod(p.value);
    } else if (p.kind == "integer") {
      j[p.name] = std::stoll(p.value);
    } else if (p.kind == "bool") {
      j[p.name] = p.value == "true";
    } else {
      j[p.name] = p.value;
    }
  }
  return j;
}

nlohmann::ordered_json to_json(const TimingStats& s) {
  return {{"count", s.count}, {"mean", s.mean}, {"median", s.median}, {"p99", s.p99}, {"max", s.max}};
}

nlohmann::ordered_json to_json(const OnePassScores& s) {
  return {{"frames_scored", s.frames_scored},
          {"auc", s.auc},
          {"precision20", s.precision20},
          {"normalized_precision", s.normalised_precision_auc},
          {"mean_iou", s.mean_iou},
          {"success_curve", s.success},
          {"precision_curve", s.precision}};
}

namespace {
std::string g_command_line = "tmtrack";
}  // namespace

const std::string& command_line() { return g_command_line; }

void set_command_line(int argc, char** argv) {
  g_command_line = "tmtrack";
  for (int i = 1; i < argc; ++i) g_command_line += std::string(" ") + argv[i];
}

double resident_mib() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;  // kB
  }
  return 0.0;
}

void check_writable(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw Error("cannot write '" + path + "': it is a folder; give a file name");
  if (!p.parent_path().empty()) fs::create_directories(p.parent_path(), ec);
  fs::path probe = p;
  probe += ".partial";
  {
    std::ofstream out(probe, std::ios::app);
    if (!out) throw Error("cannot write '" + path + "': the folder is missing or not writable; choose another path");
  }
  fs::remove(probe, ec);
}

void make_output_folder(const std::filesystem::path& dir, const std::string& option) {
  namespace fs = std::filesystem;
  const std::string what = option + " '" + dir.string() + "'";
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw Error(what + " is a file, not a folder; give a folder for the outputs");
  }
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create the folder " + what + ": " + ec.message() + "; choose a folder you can write");
  const fs::path probe = dir / ".tmtrack-write-test.partial";
  {
    std::ofstream out(probe, std::ios::app);
    if (!out) throw Error("cannot write in the folder " + what + ": it is not writable; choose a folder you can write");
  }
  fs::remove(probe, ec);
}

}  // namespace tmtrack::cli
