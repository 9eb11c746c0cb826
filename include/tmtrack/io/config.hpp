#pragma once
/// @file
/// Configuration files (YAML). A file sets parameters of any part by section, with the same field names as the
/// `Params` structs (`tmtrack trackers NAME` lists them):
/// ```yaml
/// tracker: dtm          # optional: the tracker `tmtrack track` uses when --tracker is not given
/// dtm:
///   window_scale: 2.5
/// kcf:
///   detect_thresh: 0.4
/// ```
/// Every value is a scalar; it is parsed and validated by the part that owns the section. `origin` records where
/// each section and field was given (file, line and column; or the `--set` option), so a command that checks the
/// configuration (the CLI: an unknown section or field, or a bad value, is an error) can say where it was written.

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "tmtrack/core/params.hpp"

namespace tmtrack {

struct Config {
  std::optional<std::string> tracker;  ///< the `tracker:` key, when present
  std::map<std::string, ParamMap, std::less<>> sections;  ///< section name → field → value text
  /// Where each entry was given, by "tracker", "SECTION" or "SECTION.field": "FILE:LINE:COLUMN" for a file's (the
  /// key's position), "--set 'SECTION.field=value'" for an override. A section keeps where it was first named; a
  /// field, where it was last set.
  std::map<std::string, std::string, std::less<>> origins;

  /// The values of `section`, or an empty map.
  [[nodiscard]] const ParamMap& section(std::string_view name) const;
  /// Where `key` ("tracker", "SECTION" or "SECTION.field") was given (see `origins`); empty when it was not.
  [[nodiscard]] std::string origin(std::string_view key) const;
  /// Sets `section.field = value` (for `--set section.field=value`). Throws `Error` when `assignment` is not of
  /// that form.
  void set(std::string_view assignment);
};

/// Parses YAML text. `origin` names the source in error messages (with line and column).
Config parse_config(std::string_view text, std::string_view origin);

/// Reads a YAML configuration file. Throws `Error` naming the path, line and problem.
Config load_config(const std::filesystem::path& path);

}  // namespace tmtrack
