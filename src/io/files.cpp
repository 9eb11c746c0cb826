#include "tmtrack/io/files.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <sstream>
#include <string>

#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace fs = std::filesystem;

namespace {

/// `path.partial`: where StreamingFile keeps the lines of a file not yet committed.
fs::path partial_path(const fs::path& path) {
  fs::path p = path;
  p += ".partial";
  return p;
}

/// `path.HOST-PID-N.partial`: a temporary name of this writer alone, so two writers of the same file (a Dask task
/// run again while the first run still finishes, on this machine or another one sharing the folder) never write
/// into one temporary file; the last rename wins, and each renamed file is whole.
fs::path private_partial_path(const fs::path& path) {
  static std::atomic<unsigned long> counter{0};
  char host[256] = "host";
  if (gethostname(host, sizeof host) != 0) host[0] = '\0';
  host[sizeof host - 1] = '\0';
  fs::path p = path;
  p += "." + std::string(host) + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".partial";
  return p;
}

void ensure_parent(const fs::path& path) {
  const fs::path parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) {
    throw Error("cannot create the folder '" + parent.string() + "' for '" + path.string() + "': " + ec.message() +
                "; choose a writable output path");
  }
}

[[noreturn]] void cannot_write(const fs::path& path, const std::string& reason) {
  throw Error("cannot write '" + path.string() + "': " + reason + "; choose a writable output path");
}

}  // namespace

void write_file_atomic(const fs::path& path, std::string_view content) {
  ensure_parent(path);
  const fs::path tmp = private_partial_path(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) cannot_write(path, std::strerror(errno));
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) cannot_write(path, std::strerror(errno));
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    cannot_write(path, ec.message());
  }
}

std::string read_text_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error("cannot read '" + path.string() + "': no such file");
  if (fs::is_directory(path, ec)) throw Error("cannot read '" + path.string() + "': it is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read '" + path.string() + "': " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

StreamingFile::StreamingFile(fs::path path) : path_(std::move(path)), partial_(partial_path(path_)) {
  ensure_parent(path_);
  out_.open(partial_, std::ios::binary | std::ios::trunc);
  if (!out_) cannot_write(path_, std::strerror(errno));
}

StreamingFile::~StreamingFile() {
  try {
    commit();
  } catch (...) {  // never throw from a destructor; the partial file stays for inspection
  }
}

void StreamingFile::write(std::string_view text) {
  out_.write(text.data(), static_cast<std::streamsize>(text.size()));
  out_.flush();
  if (!out_) cannot_write(path_, std::strerror(errno));
}

void StreamingFile::commit() {
  if (committed_) return;
  committed_ = true;
  out_.close();
  std::error_code ec;
  fs::rename(partial_, path_, ec);
  if (ec) cannot_write(path_, ec.message());
}

}  // namespace tmtrack
