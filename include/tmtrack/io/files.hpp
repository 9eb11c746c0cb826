#pragma once
/// @file
/// Writing outputs safely: a file is written to `<path>.partial` and renamed over `<path>` only when complete, so
/// a reader never sees half a file and a crash never destroys the previous version.

#include <filesystem>
#include <fstream>
#include <string_view>

namespace tmtrack {

/// Writes `content` to `path` atomically (a temporary file of this writer alone in the same folder,
/// `path.HOST-PID-N.partial`, then rename). Creates missing parent folders. Throws `Error` naming the path when it cannot be written.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// Reads a whole text file. Throws `Error` naming the path when it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

/// A file written line by line (flushed after each `write`) under `<path>.partial`, renamed to `<path>` by
/// `commit()`. For outputs that must keep every complete line when a run is interrupted: the partial file holds
/// every line written so far. The destructor commits, so an exception unwinding the run still publishes the lines
/// written before it.
class StreamingFile {
 public:
  /// Opens `<path>.partial` for writing. Throws `Error` naming the path when that is impossible.
  explicit StreamingFile(std::filesystem::path path);
  StreamingFile(const StreamingFile&) = delete;
  StreamingFile& operator=(const StreamingFile&) = delete;
  ~StreamingFile();

  /// Appends `text` and flushes it.
  void write(std::string_view text);
  /// Closes the partial file and renames it to the final path. Idempotent.
  void commit();
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::filesystem::path partial_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace tmtrack
