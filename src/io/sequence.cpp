#include "tmtrack/io/sequence.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "io/jpeg.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/io/files.hpp"

namespace tmtrack {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

bool is_image_file(const fs::path& p) {
  static constexpr std::array<std::string_view, 9> extensions = {".jpg", ".jpeg", ".png", ".bmp", ".tif",
                                                                 ".tiff", ".ppm", ".pgm", ".webp"};
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return std::find(extensions.begin(), extensions.end(), ext) != extensions.end();
}

/// "img2" < "img10": digit runs compare by value.
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      std::string_view da(a.data() + i, i2 - i), db(b.data() + j, j2 - j);
      while (da.size() > 1 && da.front() == '0') da.remove_prefix(1);
      while (db.size() > 1 && db.front() == '0') db.remove_prefix(1);
      if (da.size() != db.size()) return da.size() < db.size();
      if (da != db) return da < db;
      i = i2;
      j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

/// True when `bytes` are a JPEG (SOI marker first) cut short: no EOI marker after the last start-of-scan marker.
/// libjpeg decodes such a file anyway, paints the missing part grey and only prints a warning, so the frame
/// would reach the tracker silently wrong. Entropy-coded data never holds a marker (0xFF is stuffed as FF 00), so
/// an EOI after the last SOS means the scan is complete; data appended after the EOI does not matter.
bool truncated_jpeg(const std::vector<std::uint8_t>& bytes) {
  if (!is_jpeg(bytes)) return false;
  for (std::size_t i = bytes.size() - 1; i >= 1; --i) {
    if (bytes[i - 1] != 0xFF) continue;
    if (bytes[i] == 0xD9) return false;  // EOI after every scan
    if (bytes[i] == 0xDA) return true;   // a scan with no end
  }
  return true;
}

/// Reads and decodes one image file as 8-bit BGR. Returns an empty image and says why in `error` when the file
/// cannot be read, cannot be decoded, or is a truncated or damaged JPEG (one libjpeg warns about: io/jpeg.hpp).
cv::Mat read_image(const fs::path& path, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot read '" + path.string() + "'";
    return {};
  }
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (truncated_jpeg(bytes)) {
    error = "'" + path.string() + "' is a truncated JPEG (its data stops before the end-of-image marker)";
    return {};
  }
  if (is_jpeg(bytes)) {  // decoded by libjpeg here, which says when the data is damaged (cv::imdecode only prints it)
    JpegDecode jpeg = decode_jpeg(bytes);
    if (!jpeg.damage.empty()) {
      error = "'" + path.string() + "' is a damaged JPEG (libjpeg: " + jpeg.damage + ")";
    } else if (!jpeg.error.empty()) {
      error = "cannot decode '" + path.string() + "' (libjpeg: " + jpeg.error + ")";
    }
    return jpeg.image;
  }
  cv::Mat image;
  try {
    if (!bytes.empty()) image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) error = "cannot read or decode '" + path.string() + "'";
  return image;
}

class ImageListSource final : public FrameSource {
 public:
  explicit ImageListSource(std::vector<fs::path> files) : files_(std::move(files)) {}

  std::optional<Frame> next() override {
    if (next_ >= files_.size()) return std::nullopt;
    Frame f;
    f.index = next_;
    f.name = files_[next_].filename().string();
    const auto start = Clock::now();
    f.image = read_image(files_[next_], f.error);
    f.decode_ms = ms_since(start);
    ++next_;
    return f;
  }
  std::optional<std::size_t> frame_count() const override { return files_.size(); }

 private:
  std::vector<fs::path> files_;
  std::size_t next_ = 0;
};

class VideoSource final : public FrameSource {
 public:
  VideoSource(cv::VideoCapture capture, std::optional<std::size_t> count)
      : capture_(std::move(capture)), count_(count) {}

  std::optional<Frame> next() override {
    Frame f;
    f.index = next_;
    f.name = "frame " + std::to_string(next_ + 1);
    const auto start = Clock::now();
    bool ok = false;
    try {
      ok = capture_.read(f.image);
    } catch (const cv::Exception&) {
      ok = false;
    }
    f.decode_ms = ms_since(start);
    if (!ok || f.image.empty()) return std::nullopt;  // end of stream (or a truncated file: stop cleanly)
    ++next_;
    return f;
  }
  std::optional<std::size_t> frame_count() const override { return count_; }

 private:
  cv::VideoCapture capture_;
  std::optional<std::size_t> count_;
  std::size_t next_ = 0;
};

std::vector<fs::path> frames_from_list(const fs::path& img_dir, const fs::path& list_file) {
  std::vector<fs::path> files;
  const std::string text = read_text_file(list_file);
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (!line.empty()) files.push_back(img_dir / line);
    start = end + 1;
  }
  return files;
}

std::vector<std::string> read_attributes(const fs::path& source_txt) {
  std::vector<std::string> tags;
  std::error_code ec;
  if (!fs::exists(source_txt, ec)) return tags;
  const std::string text = read_text_file(source_txt);
  const std::size_t at = text.find("attributes:");
  if (at == std::string::npos) return tags;
  std::size_t end = text.find('\n', at);
  if (end == std::string::npos) end = text.size();
  std::string line = text.substr(at + 11, end - at - 11);
  std::string tag;
  for (char c : line + ",") {
    if (c == ',' || c == ' ' || c == '\t') {
      if (!tag.empty()) tags.push_back(tag);
      tag.clear();
    } else if (std::isupper(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c))) {
      tag += c;
    } else {
      tag.clear();  // words such as "not verified" are not tags
      return {};
    }
  }
  return tags;
}

}  // namespace

std::vector<fs::path> list_images(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw Error("'" + folder.string() + "' is not a folder");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.is_regular_file(ec) && is_image_file(entry.path())) files.push_back(entry.path());
  }
  if (ec) throw Error("cannot list '" + folder.string() + "': " + ec.message());
  std::sort(files.begin(), files.end(),
            [](const fs::path& a, const fs::path& b) { return natural_less(a.filename().string(), b.filename().string()); });
  return files;
}

namespace {

// The frame rate a capture reports, when it reports a plausible one (0 when the back end does not know it).
std::optional<double> reported_fps(const cv::VideoCapture& capture) {
  const double fps = capture.get(cv::CAP_PROP_FPS);
  if (!std::isfinite(fps) || fps <= 0.0 || fps > 1000.0) return std::nullopt;
  return fps;
}

}  // namespace

namespace {

/// A network URL OpenCV's GStreamer back end opens (uridecodebin): rtsp, rtsps, http, https.
bool is_stream_url(const std::string& source) {
  for (std::string_view scheme : {"rtsp://", "rtsps://", "http://", "https://"}) {
    if (source.size() > scheme.size() && source.compare(0, scheme.size(), scheme) == 0) return true;
  }
  return false;
}

/// A GStreamer pipeline description ("videotestsrc ! videoconvert ! appsink"): elements joined by '!'.
bool is_gstreamer_pipeline(const std::string& source) { return source.find('!') != std::string::npos; }

/// Opens a live source through OpenCV's GStreamer back end: a pipeline ending in appsink, or a network URL.
Sequence open_gstreamer_source(const std::string& source) {
  const bool url = is_stream_url(source);
  if (!url && source.find("appsink") == std::string::npos) {
    throw Error("GStreamer pipeline '" + source + "' does not end in appsink; end it with '! videoconvert ! appsink' "
                "so that tmtrack receives its frames");
  }
  if (cv::getBuildInformation().find("GStreamer:                   YES") == std::string::npos) {
    throw Error("cannot open '" + source + "': this OpenCV is built without GStreamer; live pipelines and URLs need "
                "OpenCV's GStreamer back end (Debian's libopencv-videoio has it)");
  }
  cv::VideoCapture capture;
  try {
    capture.open(source, cv::CAP_GSTREAMER);
  } catch (const cv::Exception& e) {
    throw Error("cannot open '" + source + "' with GStreamer: " + e.what());
  }
  if (!capture.isOpened()) {
    throw Error(url ? "cannot open the stream '" + source + "': nothing answered there or it sends no video (check "
                      "the address, the port and that the server is running)"
                    : "cannot start the GStreamer pipeline '" + source + "': it does not parse, names an element "
                      "that is not installed (gst-inspect-1.0 NAME), or produced no frame; check it with "
                      "gst-launch-1.0 (with fakesink in place of appsink)");
  }
  Sequence seq;
  seq.kind = SourceKind::stream;
  seq.name = url ? source.substr(source.find("://") + 3) : "pipeline";
  if (url) {
    const std::size_t slash = seq.name.find('/');
    if (slash != std::string::npos) seq.name = seq.name.substr(0, slash);  // the host
  }
  seq.fps = reported_fps(capture);
  seq.frames = std::make_unique<VideoSource>(std::move(capture), std::nullopt);  // live: length unknown
  return seq;
}

}  // namespace

Sequence open_sequence(const std::string& source) {
  Sequence seq;
  std::error_code exists_ec;  // a file whose name holds a '!' is still a file
  if (is_stream_url(source) || (is_gstreamer_pipeline(source) && !fs::exists(source, exists_ec))) {
    return open_gstreamer_source(source);
  }
  const bool all_digits = !source.empty() && source.size() < 4 &&
                          std::all_of(source.begin(), source.end(), [](unsigned char c) { return std::isdigit(c); });
  std::error_code ec;
  if (all_digits && !fs::exists(source, ec)) {
    const int index = std::stoi(source);
    cv::VideoCapture capture(index);
    if (!capture.isOpened()) {
      throw Error("cannot open camera " + source + "; check that it is connected and not used by another program");
    }
    seq.kind = SourceKind::camera;
    seq.name = "camera " + source;
    seq.fps = reported_fps(capture);
    seq.frames = std::make_unique<VideoSource>(std::move(capture), std::nullopt);
    return seq;
  }

  const fs::path path(source);
  if (!fs::exists(path, ec)) throw Error("source '" + source + "' does not exist; give an OTB folder, an image folder, a video file or a camera index");
  fs::path canonical = fs::weakly_canonical(path, ec);
  seq.name = (canonical.has_filename() ? canonical : canonical.parent_path()).filename().string();

  if (fs::is_directory(path, ec)) {
    const fs::path img = path / "img";
    const fs::path gt = path / "groundtruth_rect.txt";
    std::vector<fs::path> files;
    if (fs::is_directory(img, ec) && fs::exists(gt, ec)) {
      seq.kind = SourceKind::otb_folder;
      const fs::path list = path / "frames.txt";
      files = fs::exists(list, ec) ? frames_from_list(img, list) : list_images(img);
      seq.groundtruth = read_otb_boxes(gt);
      seq.attributes = read_attributes(path / "SOURCE.txt");
    } else {
      seq.kind = SourceKind::image_folder;
      files = list_images(fs::is_directory(img, ec) ? img : path);
    }
    if (files.empty()) {
      throw Error("'" + source + "' holds no image frames (.jpg .png .bmp .tif ...); give a folder of frames");
    }
    seq.frames = std::make_unique<ImageListSource>(std::move(files));
    return seq;
  }

  cv::VideoCapture capture;
  try {
    capture.open(source, cv::CAP_FFMPEG);  // FFmpeg only: other back ends guess wildly at non-video files
  } catch (const cv::Exception&) {
  }
  if (!capture.isOpened()) {
    throw Error("cannot open '" + source + "' as a video; give a video file OpenCV can read, or a folder of frames");
  }
  const double count = capture.get(cv::CAP_PROP_FRAME_COUNT);
  seq.kind = SourceKind::video_file;
  seq.name = path.stem().string();
  seq.fps = reported_fps(capture);
  seq.frames = std::make_unique<VideoSource>(
      std::move(capture), count > 0 ? std::optional<std::size_t>(static_cast<std::size_t>(count)) : std::nullopt);
  return seq;
}

}  // namespace tmtrack
