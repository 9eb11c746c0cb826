// `tmtrack trackers [NAME]`: list the trackers, or the parameters of one with their defaults.
#include <iostream>

#include "commands.hpp"
#include "tmtrack/track/tracker.hpp"

namespace tmtrack::cli {

void add_trackers_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("trackers", "List the trackers, or the parameters and defaults of one tracker");
  auto name = std::make_shared<std::string>();
  cmd->add_option("NAME", *name, "Tracker whose parameters to list");
  cmd->callback([name] {
    if (name->empty()) {
      for (const auto& t : available_trackers()) std::cout << t.name << "\t" << t.description << "\n";
      return;
    }
    for (const auto& p : tracker_params(*name)) std::cout << *name << "." << p.name << " = " << p.value << "\n";
  });
}

}  // namespace tmtrack::cli
