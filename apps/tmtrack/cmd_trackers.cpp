// `tmtrack trackers [NAME]`: list the trackers, or the parameters of one with their defaults and descriptions.
// `tmtrack params [SECTION]`: the same for every parameter section (trackers, detector, servo, pd, rover, scenes).
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "tmtrack/sections.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack::cli {
namespace {

/// `text` wrapped at word boundaries into lines of at most `width` columns (counting bytes), each after `indent`.
std::string wrapped(const std::string& text, std::string_view indent, std::size_t width) {
  std::istringstream words(text);
  std::string word;
  std::string out;
  std::string line;
  while (words >> word) {
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += std::string(indent) + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out += std::string(indent) + line + "\n";
  return out;
}

/// Each field as `section.name = default`, then its meaning, unit and valid range, indented.
void print_fields(std::string_view section, const std::vector<ParamEntry>& entries) {
  for (const ParamEntry& p : entries) {
    std::cout << section << "." << p.name << " = " << p.value << "\n";
    std::cout << wrapped(p.meaning.empty() ? "(no description)" : p.meaning, "    ", 100);
    std::string facts = "type: " + (p.choices.empty() ? p.kind : "choice");
    if (!p.unit.empty()) facts += "; unit: " + p.unit;
    if (!p.choices.empty()) {
      facts += "; one of:";
      for (const std::string& c : p.choices) facts += " " + c;
    } else if (!p.range.empty()) {
      facts += "; valid: " + p.range;
    }
    std::cout << "    (" << facts << ")\n";
  }
}

}  // namespace

void add_trackers_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("trackers",
                                 "List the trackers, or the parameters of one tracker: default, meaning, unit and "
                                 "valid range of each");
  auto name = std::make_shared<std::string>();
  cmd->add_option("NAME", *name, "Tracker whose parameters to list");
  cmd->callback([name] {
    if (name->empty()) {
      for (const auto& t : available_trackers()) std::cout << t.name << "\t" << t.description << "\n";
      return;
    }
    print_fields(*name, tracker_params(*name));
  });
}

void add_params_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("params",
                                 "List the parameter sections (trackers, detector, servo, pd, rover, follow, avoid, "
                                 "scenes, camera), or the fields of one: default, meaning, unit and valid range");
  auto name = std::make_shared<std::string>();
  cmd->add_option("SECTION", *name, "Section whose fields to list (as in --set SECTION.field=value)");
  cmd->callback([name] {
    if (name->empty()) {
      for (const auto& s : param_sections()) std::cout << s.name << "\t" << s.description << "\n";
      return;
    }
    print_fields(*name, section_params(*name));
  });
}

}  // namespace tmtrack::cli
