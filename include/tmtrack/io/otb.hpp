#pragma once
/// @file
/// Box files in the OTB convention: one box per line, `x,y,w,h`, **1-based** pixels. On reading, values may be
/// separated by commas, tabs or spaces (OTB ships all three); `NaN,NaN,NaN,NaN` (or any non-finite or
/// non-positive-size row) means "no box" for that frame. Boxes are converted to the library's 0-based convention
/// here and only here (see core/box.hpp).

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tmtrack/core/box.hpp"

namespace tmtrack {

/// One box or none per frame.
using BoxSequence = std::vector<std::optional<Box>>;

/// Parses OTB box text (the content of a `groundtruth_rect.txt` or a result file). `origin` names the source in
/// error messages. Blank lines at the end are ignored; a malformed line throws `Error` naming origin and line.
BoxSequence parse_otb_boxes(std::string_view text, std::string_view origin);

/// Reads an OTB box file. Throws `Error` when it cannot be read or a line is malformed.
BoxSequence read_otb_boxes(const std::filesystem::path& path);

/// One OTB line for `box` (1-based, commas, up to 4 decimals), or `nan,nan,nan,nan` when there is none.
std::string format_otb_box(const std::optional<Box>& box);

/// The full text of an OTB box file (one `format_otb_box` line per frame).
std::string format_otb_boxes(const BoxSequence& boxes);

}  // namespace tmtrack
