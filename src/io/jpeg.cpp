#include "io/jpeg.hpp"

#include <csetjmp>
#include <cstddef>
#include <cstdio>  // jpeglib.h needs FILE and size_t declared first
#include <cstring>

#include <jpeglib.h>
#include <jerror.h>

#include <opencv2/imgcodecs.hpp>

namespace tmtrack {
namespace {

/// cv::imdecode's limit on the pixels of one image (OpenCV's CV_IO_MAX_IMAGE_PIXELS default, 2^30): a header that
/// claims more is refused before anything is allocated.
constexpr double kMaxPixels = 1073741824.0;

/// libjpeg's error manager with a way out of an error (longjmp, as libjpeg's own example does) and the first warning
/// about the data kept instead of printed. `pub` is the first member: libjpeg's pointer to it points to the whole.
struct ErrorManager {
  jpeg_error_mgr pub;
  std::jmp_buf jump;
  bool damaged;
  char first_warning[JMSG_LENGTH_MAX];
};

ErrorManager& manager_of(j_common_ptr cinfo) { return *reinterpret_cast<ErrorManager*>(cinfo->err); }

[[noreturn]] void on_error(j_common_ptr cinfo) { std::longjmp(manager_of(cinfo).jump, 1); }

/// Level < 0 is a warning, the others are trace messages. Warnings about metadata only leave the pixels as written.
void on_message(j_common_ptr cinfo, int level) {
  if (level >= 0) return;
  ErrorManager& m = manager_of(cinfo);
  ++m.pub.num_warnings;
  const int code = m.pub.msg_code;
  if (code == JWRN_JFIF_MAJOR || code == JWRN_ADOBE_XFORM || code == JWRN_BOGUS_ICC) return;
  if (!m.damaged) {
    m.pub.format_message(cinfo, m.first_warning);
    m.damaged = true;
  }
}

void no_output(j_common_ptr /*cinfo*/) {}

/// libjpeg's state for one file, destroyed on every way out.
struct Decompressor {
  jpeg_decompress_struct cinfo{};
  ErrorManager errors{};
  bool created = false;

  Decompressor() {
    cinfo.err = jpeg_std_error(&errors.pub);
    errors.pub.error_exit = on_error;
    errors.pub.emit_message = on_message;
    errors.pub.output_message = no_output;
  }
  ~Decompressor() {
    if (created) jpeg_destroy_decompress(&cinfo);
  }
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;

  [[nodiscard]] std::string last_message() {
    char text[JMSG_LENGTH_MAX];
    errors.pub.format_message(reinterpret_cast<j_common_ptr>(&cinfo), text);
    return text;
  }
};

// The two steps that libjpeg may leave by longjmp. Neither has a local object with a destructor: all state lives in
// *d, outside these frames, so the jump skips nothing that must be undone.

bool read_header(Decompressor* d, const std::uint8_t* data, std::size_t size) {
  if (setjmp(d->errors.jump) != 0) return false;
  jpeg_create_decompress(&d->cinfo);
  d->created = true;
  jpeg_mem_src(&d->cinfo, data, static_cast<unsigned long>(size));
  jpeg_save_markers(&d->cinfo, JPEG_APP0 + 1, 0xFFFF);  // to see an Exif block
  jpeg_read_header(&d->cinfo, TRUE);
  return true;
}

bool read_pixels(Decompressor* d, J_COLOR_SPACE space, std::uint8_t* out, std::size_t step) {
  if (setjmp(d->errors.jump) != 0) return false;
  d->cinfo.out_color_space = space;
  jpeg_start_decompress(&d->cinfo);
  while (d->cinfo.output_scanline < d->cinfo.output_height) {
    JSAMPROW row = out + static_cast<std::size_t>(d->cinfo.output_scanline) * step;
    jpeg_read_scanlines(&d->cinfo, &row, 1);
  }
  jpeg_finish_decompress(&d->cinfo);
  return true;
}

bool has_exif(const jpeg_decompress_struct& cinfo) {
  for (jpeg_saved_marker_ptr m = cinfo.marker_list; m != nullptr; m = m->next) {
    if (m->marker == JPEG_APP0 + 1 && m->data_length >= 6 && std::memcmp(m->data, "Exif\0\0", 6) == 0) return true;
  }
  return false;
}

}  // namespace

bool is_jpeg(const std::vector<std::uint8_t>& bytes) {
  return bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8;
}

JpegDecode decode_jpeg(const std::vector<std::uint8_t>& bytes) {
  JpegDecode out;
  Decompressor d;
  if (!read_header(&d, bytes.data(), bytes.size())) {
    out.error = d.last_message();
    return out;
  }
  const double pixels = static_cast<double>(d.cinfo.image_width) * d.cinfo.image_height;
  if (pixels > kMaxPixels) {
    out.error = "the image is " + std::to_string(d.cinfo.image_width) + "x" + std::to_string(d.cinfo.image_height) +
                ", over the 2^30 pixels OpenCV decodes";
    return out;
  }
  const bool exif = has_exif(d.cinfo);  // now: jpeg_finish_decompress frees the saved markers
  // As cv::imdecode(IMREAD_COLOR): BGR straight from libjpeg, except for CMYK (4 components), which OpenCV converts
  // itself.
  const bool cmyk = d.cinfo.num_components == 4;
  cv::Mat image(static_cast<int>(d.cinfo.image_height), static_cast<int>(d.cinfo.image_width),
                cmyk ? CV_8UC4 : CV_8UC3);
  if (!read_pixels(&d, cmyk ? JCS_CMYK : JCS_EXT_BGR, image.data, image.step)) {
    out.error = d.last_message();
    return out;
  }
  if (d.errors.damaged) {
    out.damage = d.errors.first_warning;
    return out;
  }
  if (cmyk || exif) {  // the data is sound; OpenCV's own conversion and Exif orientation
    try {
      out.image = cv::imdecode(bytes, cv::IMREAD_COLOR);
    } catch (const cv::Exception&) {
      out.image.release();
    }
    if (out.image.empty()) out.error = "OpenCV could not decode it";
    return out;
  }
  out.image = image;
  return out;
}

}  // namespace tmtrack
