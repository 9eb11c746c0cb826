// Fuzzes the YAML config parser and the parameter mechanism: any input either yields a config whose sections apply
// to a tracker (or are rejected with tmtrack::Error), never a crash or another exception type.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tmtrack/core/error.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/track/tracker.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const tmtrack::Config config = tmtrack::parse_config(text, "fuzz.yaml");
    for (const auto& info : tmtrack::available_trackers()) {
      try {
        (void)tmtrack::tracker_params(info.name, config.section(info.name));
      } catch (const tmtrack::Error&) {
      }
    }
  } catch (const tmtrack::Error&) {
  }
  return 0;
}
