// `tmtrack synth SCENE OUT_DIR`: write a synthetic scene with exact ground truth (placeholder until sim lands).
#include "commands.hpp"
#include "tmtrack/core/error.hpp"

namespace tmtrack::cli {

void add_synth_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("synth", "Write a synthetic scene (satellite, occlusion, ground) in OTB layout");
  cmd->callback([] { throw Error("synth: not built yet"); });
}

}  // namespace tmtrack::cli
