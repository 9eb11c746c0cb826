#include "cli_util.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include <spdlog/spdlog.h>

#include "tmtrack/core/error.hpp"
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
    const std::string token = text.substr(start, end - start);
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

const std::atomic<bool>& interrupt_flag() { return g_interrupted; }

void install_interrupt_handler() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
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

}  // namespace tmtrack::cli
