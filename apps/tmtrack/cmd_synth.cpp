// `tmtrack synth SCENE OUT_DIR`: write a synthetic scene with exact ground truth in OTB layout.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "commands.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/sim/scenes.hpp"

namespace tmtrack::cli {
namespace {

struct SynthArgs {
  std::string scene;
  std::string out_dir;
  int frames = SceneOptions{}.frames;
  std::uint64_t seed = SceneOptions{}.seed;
  std::string size = "640x480";
  std::string format = "jpg";
  std::string condition = "none";
  std::vector<std::string> set;
};

}  // namespace

void add_synth_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "synth",
      "Write a synthetic scene with exact ground truth in OTB layout: OUT_DIR/img/0001.jpg..., "
      "groundtruth_rect.txt (1-based x,y,w,h), truth.csv and scene.json (see docs/scenes.md)");
  auto args = std::make_shared<SynthArgs>();
  cmd->add_option("SCENE", args->scene, "Scene to render: satellite, occlusion or ground")->required();
  cmd->add_option("OUT_DIR", args->out_dir, "Output folder (created if missing; earlier frames are replaced)")
      ->required();
  cmd->add_option("--frames", args->frames, "Number of frames, >= 1")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Seed of every random choice (stars, clutter, textures, noise), >= 0")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--size", args->size, "Image size WIDTHxHEIGHT, each side >= 64")->capture_default_str();
  cmd->add_option("--format", args->format, "Image format: jpg (quality 95, like OTB) or png (lossless)")
      ->capture_default_str();
  cmd->add_option("--condition", args->condition,
                  "Appearance-change preset of the satellite scenes, applied before --set: none, illumination, "
                  "scale, blur or noise (docs/scenes.md, Conditions)")
      ->capture_default_str();
  cmd->add_option("--set", args->set,
                  "Override a scene parameter, NAME=VALUE (repeatable; names and defaults in docs/scenes.md)");
  cmd->callback([args] {
    const SceneKind kind = parse_scene_kind(args->scene);
    SceneOptions options;
    if (args->frames < 1) throw Error("--frames must be >= 1, got " + std::to_string(args->frames));
    options.frames = args->frames;
    options.seed = args->seed;
    options.size = parse_scene_size(args->size, "--size");
    options.condition = parse_scene_condition(args->condition);
    WriteOptions write;
    if (args->format == "jpg" || args->format == "jpeg") {
      write.format = ImageFormat::jpeg;
    } else if (args->format == "png") {
      write.format = ImageFormat::png;
    } else {
      throw Error("--format must be jpg or png, got '" + args->format + "'");
    }
    const auto scene = make_scene(kind, options, parse_assignments(args->set, "--set"));
    install_interrupt_handler();  // a signal ends the writing after the current frame, the truth files written
    write.stop = &interrupt_flag();
    write.on_frame = [](int f) { signal_hook(static_cast<std::size_t>(f)); };
    const WriteSummary s = write_scene(*scene, args->out_dir, write);
    const std::string first = s.first_image.filename().string();
    const std::string last = s.last_image.filename().string();
    std::cout << "synth: wrote " << to_string(kind)
              << (options.condition == SceneCondition::none ? "" : ", condition " + std::string(to_string(options.condition)))
              << " (" << s.frames << (s.frames == 1 ? " frame, " : " frames, ")
              << options.size.width << "x" << options.size.height << ", seed " << options.seed << ") to "
              << s.out_dir.string() << ": img/" << first << (s.frames > 1 ? "..img/" + last : "")
              << ", groundtruth_rect.txt, truth.csv, scene.json";
    if (s.stale_images_removed > 0) std::cout << " (removed " << s.stale_images_removed << " stale frames)";
    std::cout << "\n";
    if (s.interrupted || interrupt_flag().load()) {
      throw Interrupted("interrupted after " + std::to_string(s.frames) +
                        " frames; the folder holds them with their ground truth, truth.csv and scene.json");
    }
  });
}

}  // namespace tmtrack::cli
