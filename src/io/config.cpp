#include "tmtrack/io/config.hpp"

#include <yaml-cpp/yaml.h>

#include "tmtrack/core/error.hpp"
#include "tmtrack/io/files.hpp"

namespace tmtrack {
namespace {

std::string where(std::string_view origin, const YAML::Mark& mark) {
  return std::string(origin) + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

std::string scalar_key(const YAML::Node& key, std::string_view origin) {
  if (!key.IsScalar()) throw Error(where(origin, key.Mark()) + ": keys must be plain names");
  return key.as<std::string>();
}

void read_sections(const YAML::Node& root, std::string_view origin, Config& config) {
  for (const auto& item : root) {
    const std::string key = scalar_key(item.first, origin);
    const YAML::Node& value = item.second;
    if (key == "tracker") {
      if (!value.IsScalar()) throw Error(where(origin, value.Mark()) + ": 'tracker' must be a tracker name");
      config.tracker = value.as<std::string>();
      config.origins["tracker"] = where(origin, item.first.Mark());
      continue;
    }
    if (!value.IsNull() && !value.IsMap()) {
      throw Error(where(origin, value.Mark()) + ": section '" + key + "' must be a mapping of field: value");
    }
    // An empty section ("rtm:") is kept too, so that a misspelt one is found like any other.
    ParamMap& section = config.sections[key];
    config.origins.try_emplace(key, where(origin, item.first.Mark()));
    if (value.IsNull()) continue;
    for (const auto& field : value) {
      const std::string name = scalar_key(field.first, origin);
      if (!field.second.IsScalar()) {
        throw Error(where(origin, field.second.Mark()) + ": " + key + "." + name + " must be a single value");
      }
      section[name] = field.second.as<std::string>();
      config.origins[key + "." + name] = where(origin, field.first.Mark());
    }
  }
}

}  // namespace

const ParamMap& Config::section(std::string_view name) const {
  static const ParamMap empty;
  auto it = sections.find(name);
  return it == sections.end() ? empty : it->second;
}

std::string Config::origin(std::string_view key) const {
  auto it = origins.find(key);
  return it == origins.end() ? std::string() : it->second;
}

void Config::set(std::string_view assignment) {
  const std::size_t eq = assignment.find('=');
  const std::size_t dot = assignment.substr(0, eq).find('.');
  if (eq == std::string_view::npos || dot == std::string_view::npos || dot == 0 || dot + 1 >= eq) {
    throw Error("'" + std::string(assignment) +
                "' is not of the form section.field=value (e.g. dtm.window_scale=2.5; `tmtrack params SECTION` "
                "lists the fields)");
  }
  const std::string section(assignment.substr(0, dot));
  const std::string field(assignment.substr(dot + 1, eq - dot - 1));
  sections[section][field] = std::string(assignment.substr(eq + 1));
  const std::string from = "--set '" + std::string(assignment) + "'";
  origins.try_emplace(section, from);
  origins[section + "." + field] = from;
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
  try {
    read_sections(root, origin, config);
  } catch (const YAML::Exception& e) {
    throw Error(where(origin, e.mark) + ": " + e.msg);
  }
  return config;
}

Config load_config(const std::filesystem::path& path) { return parse_config(read_text_file(path), path.string()); }

}  // namespace tmtrack
