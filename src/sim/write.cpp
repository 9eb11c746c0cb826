// write_scene: a scene in OTB layout (img/NNNN.jpg, groundtruth_rect.txt) plus truth.csv and scene.json.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "tmtrack/core/error.hpp"
#include "tmtrack/sim/scenes.hpp"

namespace tmtrack {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

/// Shortest text that reads back to the same double; "nan" for NaN.
std::string number(double v) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc{} ? std::string(buf, end) : std::to_string(v);
}

std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string json_object(const std::vector<ParamEntry>& entries, std::string_view indent) {
  if (entries.empty()) return "{}";
  std::string out = "{\n";
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const ParamEntry& e = entries[i];
    out += std::string(indent) + "  " + json_string(e.name) + ": ";
    out += e.kind == "string" ? json_string(e.value) : e.value;
    out += i + 1 < entries.size() ? ",\n" : "\n";
  }
  return out + std::string(indent) + "}";
}

/// Writes `bytes` to `path` through `path.partial` and a rename, so readers never see half a file.
void write_atomically(const fs::path& path, const char* data, std::size_t size) {
  fs::path partial = path;
  partial += ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot open '" + partial.string() + "' for writing; check that the folder is writable");
    out.write(data, static_cast<std::streamsize>(size));
    out.close();
    if (!out) throw Error("cannot write '" + partial.string() + "' (disk full?)");
  }
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) throw Error("cannot rename '" + partial.string() + "' to '" + path.string() + "': " + ec.message());
}

void write_text(const fs::path& path, const std::string& text) { write_atomically(path, text.data(), text.size()); }

std::string frame_name(int frame, int digits, std::string_view ext) {
  std::string n = std::to_string(frame);
  if (static_cast<int>(n.size()) < digits) n.insert(0, static_cast<std::size_t>(digits) - n.size(), '0');
  return n + std::string(ext);
}

/// Removes numbered images in `img_dir` that are not part of the sequence just written (a longer earlier run,
/// another format, another number width). Only names made of digits plus .jpg/.png are touched.
int remove_stale_images(const fs::path& img_dir, int frames, int digits, std::string_view ext) {
  int removed = 0;
  std::error_code ec;
  std::vector<fs::path> stale;
  for (const auto& item : fs::directory_iterator(img_dir, ec)) {
    if (!item.is_regular_file()) continue;
    const std::string stem = item.path().stem().string();
    const std::string e = item.path().extension().string();
    if (stem.empty() || (e != ".jpg" && e != ".png")) continue;
    if (!std::all_of(stem.begin(), stem.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    int index = 0;
    auto [end, perr] = std::from_chars(stem.data(), stem.data() + stem.size(), index);
    const bool ours = perr == std::errc{} && end == stem.data() + stem.size() && index >= 1 && index <= frames &&
                      item.path().filename().string() == frame_name(index, digits, ext);
    if (!ours) stale.push_back(item.path());
  }
  if (ec) throw Error("cannot list '" + img_dir.string() + "': " + ec.message());
  for (const fs::path& p : stale) {
    if (fs::remove(p, ec)) ++removed;
    if (ec) throw Error("cannot remove stale frame '" + p.string() + "': " + ec.message());
  }
  return removed;
}

}  // namespace

WriteSummary write_scene(const Scene& scene, const fs::path& out_dir, const WriteOptions& options) {
  options.validate();
  const SceneOptions& so = scene.options();
  so.validate();
  const fs::path img_dir = out_dir / "img";
  std::error_code ec;
  fs::create_directories(img_dir, ec);
  if (ec || !fs::is_directory(img_dir)) {
    throw Error("cannot create output folder '" + img_dir.string() + "'" + (ec ? ": " + ec.message() : "") +
                "; choose an OUT_DIR that is a writable folder (or does not exist yet)");
  }

  const bool jpeg = options.format == ImageFormat::jpeg;
  const std::string ext = jpeg ? ".jpg" : ".png";
  const std::vector<int> encode_params =
      jpeg ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality} : std::vector<int>{};
  const int digits = std::max(4, static_cast<int>(std::to_string(so.frames).size()));

  WriteSummary summary;
  summary.out_dir = out_dir;
  std::ostringstream gt;
  std::ostringstream csv;
  csv << "frame,cx,cy,angle_deg,scale,visible_fraction,illumination,blur_px,distance_m\n";
  std::vector<uchar> bytes;
  for (int f = 1; f <= so.frames; ++f) {
    if (options.stop && options.stop->load()) {
      summary.interrupted = true;
      break;
    }
    const cv::Mat image = scene.render(f);
    if (!cv::imencode(ext, image, bytes, encode_params)) {
      throw Error("cannot encode frame " + std::to_string(f) + " as " + ext);
    }
    const fs::path path = img_dir / frame_name(f, digits, ext);
    write_atomically(path, reinterpret_cast<const char*>(bytes.data()), bytes.size());
    if (f == 1) summary.first_image = path;
    summary.last_image = path;
    ++summary.frames;

    const FrameTruth t = scene.truth(f);
    // OTB: 1-based top-left corner (core/box.hpp).
    gt << number(t.box.x + 1.0) << ',' << number(t.box.y + 1.0) << ',' << number(t.box.width) << ','
       << number(t.box.height) << '\n';
    const Point c = t.centre();
    csv << t.frame << ',' << number(c.x) << ',' << number(c.y) << ',' << number(t.angle_rad * 180.0 / kPi) << ','
        << number(t.scale) << ',' << number(t.visible_fraction) << ',' << number(t.illumination) << ','
        << number(t.blur_px) << ',' << number(t.distance_m) << '\n';
    if (options.on_frame) options.on_frame(f);
  }
  // A stop during the last frame: every frame is written, but the writing was still interrupted.
  if (options.stop && options.stop->load()) summary.interrupted = true;
  summary.stale_images_removed = remove_stale_images(img_dir, summary.frames, digits, ext);
  write_text(out_dir / "groundtruth_rect.txt", gt.str());
  write_text(out_dir / "truth.csv", csv.str());

  std::ostringstream json;
  json << "{\n"
       << "  \"scene\": " << json_string(to_string(scene.kind())) << ",\n"
       << "  \"condition\": " << json_string(to_string(so.condition)) << ",\n"
       << "  \"seed\": " << so.seed << ",\n"
       << "  \"width\": " << so.size.width << ",\n"
       << "  \"height\": " << so.size.height << ",\n"
       << "  \"frames\": " << summary.frames << ",\n"
       << "  \"interrupted\": " << (summary.interrupted ? "true" : "false") << ",\n"
       << "  \"images\": " << json_string("img/%0" + std::to_string(digits) + "d" + ext) << ",\n"
       << "  \"image_format\": " << json_string(enum_names<ImageFormat>()[static_cast<std::size_t>(options.format)])
       << ",\n";
  if (jpeg) json << "  \"jpeg_quality\": " << options.jpeg_quality << ",\n";
  json << "  \"groundtruth\": \"groundtruth_rect.txt\",\n"
       << "  \"groundtruth_convention\": \"x,y,w,h per frame, 1-based top-left (OTB); kept while the target is "
          "hidden\",\n"
       << "  \"truth\": \"truth.csv\",\n"
       << "  \"truth_convention\": \"frame 1-based; cx,cy = box centre, 0-based continuous pixels; angle_deg "
          "counter-clockwise on screen, unwrapped; nan = not defined for this scene\",\n"
       << "  \"params\": " << json_object(scene.params(), "  ") << ",\n"
       << "  \"geometry\": " << json_object(scene.geometry(), "  ") << "\n"
       << "}\n";
  write_text(out_dir / "scene.json", json.str());
  return summary;
}

}  // namespace tmtrack
