// `tmtrack rover follow|avoid`: the rover behaviours of Mishra et al. 2013, Section IV, in pure ground-plane
// geometry (no rendering, no tracker: see servo/rover.hpp), with a JSON summary.
#include <iostream>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli_util.hpp"
#include "commands.hpp"
#include "tmtrack/io/config.hpp"
#include "tmtrack/io/files.hpp"
#include "tmtrack/servo/rover.hpp"

namespace tmtrack::cli {
namespace {

struct RoverOptions {
  std::string behaviour;
  std::string config;
  std::vector<std::string> sets;
  std::string out = "rover_out";
  std::string json;
  double duration_s = 40.0;
  double dt_s = 0.05;
  bool quiet = false;
};

void run_rover(const RoverOptions& o) {
  Config config = o.config.empty() ? Config{} : load_config(o.config);
  for (const auto& s : o.sets) config.set(s);
  nlohmann::ordered_json summary;
  std::string line;
  if (o.behaviour == "follow") {
    FollowerParams p;
    apply_params(p, config.section("follow"), "follow");
    p.validate();
    const FollowResult r = simulate_follow(p, 0.5, o.duration_s, o.dt_s);
    summary = {{"behaviour", "follow"},
               {"simulation", "pure geometry (no rendering)"},
               {"steps", r.steps},
               {"distance_band_violations", r.distance_band_violations},
               {"min_distance_m", r.min_distance_m},
               {"max_distance_m", r.max_distance_m},
               {"params", to_json(param_entries(p))}};
    line = fmt::format("rover follow: {} steps, distance {:.3f}–{:.3f} m, {} band violations", r.steps,
                       r.min_distance_m, r.max_distance_m, r.distance_band_violations);
  } else {
    AvoidParams p;
    apply_params(p, config.section("avoid"), "avoid");
    p.validate();
    const AvoidResult straight = simulate_avoid(p, false, o.duration_s, o.dt_s);
    const AvoidResult r = simulate_avoid(p, true, o.duration_s, o.dt_s);
    summary = {{"behaviour", "avoid"},
               {"simulation", "pure geometry (no rendering)"},
               {"steps", r.steps},
               {"min_clearance_m", r.min_clearance_m},
               {"reached_goal", r.reached_goal},
               {"straight_min_clearance_m", straight.min_clearance_m},
               {"params", to_json(param_entries(p))}};
    line = fmt::format("rover avoid: {} steps, min clearance {:.3f} m (driving straight: {:.3f} m), goal {}", r.steps,
                       r.min_clearance_m, straight.min_clearance_m, r.reached_goal ? "reached" : "not reached");
  }
  const std::string text = summary.dump(2) + "\n";
  write_file_atomic(std::filesystem::path(o.out) / (o.behaviour + ".json"), text);
  if (!o.json.empty()) write_file_atomic(o.json, text);
  if (!o.quiet) std::cout << line << "\n";
}

}  // namespace

void add_rover_command(CLI::App& app) {
  auto o = std::make_shared<RoverOptions>();
  auto* cmd = app.add_subcommand("rover", "Simulate a rover behaviour (pure geometry): follow an object or avoid one");
  cmd->add_option("BEHAVIOUR", o->behaviour, "follow or avoid")->required()->check(CLI::IsMember({"follow", "avoid"}));
  cmd->add_option("-c,--config", o->config, "YAML configuration: sections follow, avoid")->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "Override a parameter: section.field=value (repeatable)");
  cmd->add_option("-o,--out", o->out, "Output folder (BEHAVIOUR.json)")->capture_default_str();
  cmd->add_option("--json", o->json, "Also write the JSON summary here");
  cmd->add_option("--duration", o->duration_s, "Simulated time, s")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--dt", o->dt_s, "Time step, s")->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_flag("-q,--quiet", o->quiet, "Do not print the summary");
  cmd->callback([o] { run_rover(*o); });
}

}  // namespace tmtrack::cli
