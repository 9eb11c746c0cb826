#pragma once
/// @file
/// JPEG decoding that says when a file is damaged. cv::imdecode leaves libjpeg's default error manager in place:
/// libjpeg's warnings ("Corrupt JPEG data: ...", "Premature end of JPEG file") go to stderr, and the image comes back
/// as if nothing had happened, its damaged part filled with whatever the decoder made of the data. This decodes with
/// libjpeg itself, with an error manager that keeps the warnings.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace tmtrack {

/// What decode_jpeg made of a file.
struct JpegDecode {
  cv::Mat image;        ///< 8-bit BGR, pixel for pixel what cv::imdecode(bytes, IMREAD_COLOR) gives; empty on failure
  std::string damage;   ///< libjpeg's first warning about the data ("Corrupt JPEG data: bad Huffman code"), else empty
  std::string error;    ///< libjpeg's error when it could not decode the file at all, else empty
};

/// True when `bytes` start with a JPEG's start-of-image marker.
[[nodiscard]] bool is_jpeg(const std::vector<std::uint8_t>& bytes);

/// Decodes the JPEG `bytes`. A warning of libjpeg about the compressed data (corrupt entropy-coded data, a data
/// segment or the file ending early, a bad progression) sets `damage` and leaves `image` empty: the pixels are not
/// the ones the file was written with. Warnings about metadata only (an unknown JFIF revision, an unknown Adobe
/// colour transform code) do not count. Nothing is printed. The pixels are cv::imdecode's: libjpeg's defaults, BGR
/// output; for CMYK files and files with an Exif block (whose orientation cv::imdecode applies), decoded here for the
/// check, the pixels are cv::imdecode's own.
[[nodiscard]] JpegDecode decode_jpeg(const std::vector<std::uint8_t>& bytes);

}  // namespace tmtrack
