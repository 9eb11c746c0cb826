#pragma once
/// @file
/// A synthetic scene as a sequence that renders each frame when it is read: no files, constant memory per frame,
/// any length (`tmtrack track synth:satellite?frames=100000`).

#include <memory>
#include <string_view>

#include "tmtrack/io/sequence.hpp"
#include "tmtrack/sim/scenes.hpp"

namespace tmtrack {

/// A sequence whose frames are `scene`'s, rendered on demand, with its exact ground truth.
Sequence scene_sequence(std::unique_ptr<Scene> scene);

/// True when `source` names a synthetic scene: `synth:SCENE[?key=value&...]`.
bool is_scene_spec(std::string_view source);

/// Opens `synth:SCENE[?frames=N&seed=S&size=WxH&condition=C&PARAM=VALUE...]`, e.g.
/// `synth:occlusion?frames=400&seed=3` or `synth:satellite?condition=illumination`. `condition` is the
/// `SceneOptions::condition` preset (applied before the parameters, whatever their order); keys other than frames,
/// seed, size and condition set scene parameters (names as in docs/scenes.md). Throws `Error` for an unknown scene,
/// condition, key or value.
Sequence open_scene_spec(std::string_view source);

}  // namespace tmtrack
