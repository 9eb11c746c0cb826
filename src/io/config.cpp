#include "tmtrack/io/config.hpp"

#include <yaml-cpp/yaml.h>

#include "tmtrack/core/error.hpp"
#include "tmtrack/io/files.hpp"

namespace tmtrack {
namespace {

std::string where(std::string_view origin, const YAML::Mark& mark) {
  return std::string(origin) + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

}  // namespace

const ParamMap& Config::section(std::string_view name) const {
  static const ParamMap empty;
  auto it = sections.find(name);
  return it == sections.end() ? empty : it->second;
}

void Config::set(std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  const std::size_t dot = assignment.substr(0, eq).find('.');
  if (eq == std::string_view::npos || dot == std::string_view::npos || dot == 0 || dot + 1 >= eq ||
      eq + 1 > assignment.size()) {
    throw Error("'" + std::string(assignment) + "' is not of the form section.field=value (e.g. dtm.w1=0.6)");
  }
  sections[std::string(assignment.substr(0, dot))][std::string(assignment.substr(dot + 1, eq - dot - 1))] =
      std::string(assignment.substr(eq + 1));
}

Config parse_config(std::string_view text, std::string_view origin) {
  Config config;
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw Error(where(origin, e.mark) + ": not valid YAML: " + e.msg);
  }
  if (root.IsNull()) return config;
  if (!root.IsMap()) throw Error(std::string(origin) + ": expected a mapping of sections (e.g. 'dtm:' with fields)");
  for (const auto& item : root) {
    const std::string key = item.first.as<std::string>();
    const YAML::Node& value = item.second;
    if (key == "tracker") {
      if (!value.IsScalar()) throw Error(where(origin, value.Mark()) + ": 'tracker' must be a tracker name");
      config.tracker = value.as<std::string>();
      continue;
    }
    if (value.IsNull()) continue;
    if (!value.IsMap()) {
      throw Error(where(origin, value.Mark()) + ": section '" + key + "' must be a mapping of field: value");
    }
    ParamMap& section = config.sections[key];
    for (const auto& field : value) {
      if (!field.second.IsScalar()) {
        throw Error(where(origin, field.second.Mark()) + ": " + key + "." + field.first.as<std::string>() +
                    " must be a single value");
      }
      section[field.first.as<std::string>()] = field.second.as<std::string>();
    }
  }
  return config;
}

Config load_config(const std::filesystem::path& path) { return parse_config(read_text_file(path), path.string()); }

}  // namespace tmtrack
