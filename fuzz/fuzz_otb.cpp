// Fuzzes the OTB box parser (ground truth and result files): any input either parses or throws tmtrack::Error;
// parsed boxes are valid and survive a format → parse round trip.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tmtrack/core/error.hpp"
#include "tmtrack/io/otb.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const tmtrack::BoxSequence boxes = tmtrack::parse_otb_boxes(text, "fuzz");
    for (const auto& b : boxes) {
      if (b && !b->valid()) std::abort();
    }
    const tmtrack::BoxSequence again = tmtrack::parse_otb_boxes(tmtrack::format_otb_boxes(boxes), "roundtrip");
    if (again.size() != boxes.size()) std::abort();
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      if (boxes[i].has_value() != again[i].has_value()) std::abort();
    }
  } catch (const tmtrack::Error&) {
  }
  return 0;
}
