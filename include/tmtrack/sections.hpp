#pragma once
/// @file
/// Every parameter section tmtrack knows, by name: the trackers (`dtm`, `rtm`, ...), the moving-object `detector`,
/// the closed-loop simulations (`servo`, `pd`, `rover`, `follow`, `avoid`), the synthetic scenes (`satellite`,
/// `occlusion`, `ground`) and the `camera` file. A section's fields are those of its `Params` struct's `visit`,
/// with their defaults and descriptions: what `tmtrack params SECTION`, a config file's `SECTION:` block,
/// `--set SECTION.field=value` and Python's `tmtrack.params(SECTION)` all refer to. It sits above the layers it
/// lists (track, detect, servo, sim, camera), not in core, which they build on.

#include <span>
#include <string_view>
#include <vector>

#include "tmtrack/core/params.hpp"

namespace tmtrack {

/// One parameter section.
struct SectionInfo {
  std::string_view name;
  std::string_view description;
  /// True for a tracker's section (`create_tracker` accepts the name).
  bool tracker = false;
};

/// Every section: the trackers first (in `available_trackers()` order), then the others.
std::span<const SectionInfo> param_sections();

/// The fields of section `name` with their defaults, after applying `overrides` (validated), each with its
/// description. Throws `Error` (kind `unknown_name`) for an unknown section, listing the known ones, or an unknown
/// field; `invalid_value` for a value that does not parse or breaks its rule.
std::vector<ParamEntry> section_params(std::string_view name, const ParamMap& overrides = {});

}  // namespace tmtrack
