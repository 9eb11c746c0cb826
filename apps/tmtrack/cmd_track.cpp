// `tmtrack track SOURCE`: run one tracker over a sequence.
#include "commands.hpp"
#include "tmtrack/core/error.hpp"

namespace tmtrack::cli {

void add_track_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("track", "Track one target through a sequence");
  cmd->callback([] { throw Error("track: not built yet"); });
}

}  // namespace tmtrack::cli
