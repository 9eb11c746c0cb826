#pragma once
/// @file
/// Synthetic scenes with exact ground truth, and writing them in OTB layout (`tmtrack synth`).
///
/// A `Scene` is a deterministic sequence: the same kind, options and parameters give byte-identical frames, and
/// any frame can be rendered on its own (its noise is seeded from the scene seed and the frame number). On disk:
///
///     OUT_DIR/img/0001.jpg …          frames, JPEG quality 95 (or PNG)
///     OUT_DIR/groundtruth_rect.txt    one `x,y,w,h` line per frame, 1-based (OTB)
///     OUT_DIR/truth.csv               frame,cx,cy,angle_deg,scale,visible_fraction,illumination,blur_px,distance_m
///     OUT_DIR/scene.json              scene name, condition, seed, size, frame count, parameters, geometry
///
/// During a complete occlusion the OTB box still gives the true (hidden) target box; `visible_fraction` in
/// truth.csv says how much of it can be seen. Formats in docs/scenes.md.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/params.hpp"

namespace tmtrack {

/// The synthetic scenes.
enum class SceneKind {
  satellite,  ///< TSR-like satellite before the Earth: the ROI is a solar-panel span root that orbits the spin
              ///< centre; Lissajous path, spin, illumination ramp, clouds, debris, noise, motion blur
  occlusion,  ///< the satellite scene plus a plate hiding the target completely for a while
  ground,     ///< rover camera over a ground plane, a crate moving toward and away from it
};
template <>
std::span<const std::string_view> enum_names<SceneKind>();

/// Lower-case name of a scene ("satellite", "occlusion", "ground").
std::string_view to_string(SceneKind kind);

/// The scene called `name`. Throws `Error` for an unknown name, listing the known ones.
SceneKind parse_scene_kind(std::string_view name);

struct SatelliteSceneParams;
struct OcclusionSceneParams;
struct GroundSceneParams;

/// Appearance-change conditions of the satellite scenes: named presets of `SatelliteSceneParams`, each isolating
/// one change of a rigid target (the span-root ROI, spinning and moving as usual). Every condition but `none`
/// starts from the same base — black space (no Earth, no debris: nothing ever covers the target) and a constant
/// nominal illumination gain of 1 — and then sets its own parameters (docs/scenes.md, "Conditions"). Explicit
/// parameter overrides are applied after the preset, so any of its values can still be changed.
enum class SceneCondition {
  none,          ///< the scene's own defaults, unchanged
  illumination,  ///< gain flickers 0.55–1.45 (triangle wave, 100 frames): the body clips at 255; noise σ = 5
  scale,         ///< image scale 0.5 → 2 over the sequence (geometric): the truth box 24 → 96 px
  blur,          ///< strong blur: full-frame shutter plus 10 px of camera shake, 11.5–18 px at 640×480
  noise,         ///< heavy sensor noise, σ = 12 grey levels
};
template <>
std::span<const std::string_view> enum_names<SceneCondition>();

/// Lower-case name of a condition ("none", "illumination", "scale", "blur", "noise").
std::string_view to_string(SceneCondition condition);

/// The condition called `name`. Throws `Error` for an unknown name, listing the known ones.
SceneCondition parse_scene_condition(std::string_view name);

/// Sets the parameters of `condition` in `params` (nothing for `none`). Leaves every other field as it is.
void apply_condition(SatelliteSceneParams& params, SceneCondition condition);

/// What every scene needs besides its own parameters.
struct SceneOptions {
  int frames = 300;             ///< number of frames, ≥ 1
  std::uint64_t seed = 1;       ///< seed of every random choice (stars, clutter, texture, noise)
  cv::Size size{640, 480};      ///< image size in pixels, each side in [64, 8192]
  /// Appearance-change preset applied by `make_scene` before the parameter overrides; only the satellite and
  /// occlusion scenes have conditions (`make_scene` throws for another scene with a condition other than `none`).
  SceneCondition condition = SceneCondition::none;

  /// Throws `Error` naming the field, its value and the rule.
  void validate() const;
};

/// The exact ground truth of one frame.
struct FrameTruth {
  int frame = 1;                  ///< 1-based, as in the image file name
  Box box;                        ///< the target box, 0-based (see core/box.hpp); kept during occlusion
  double angle_rad = 0.0;         ///< in-plane angle of the target, counter-clockwise on screen, unwrapped
  double scale = 1.0;             ///< image size of the target relative to its size in the scene's reference
  double visible_fraction = 1.0;  ///< share of the target that can be seen, [0, 1]
  double illumination = 1.0;      ///< illumination gain of the frame
  double blur_px = 0.0;           ///< motion-blur length, pixels
  /// Forward ground distance of the target, metres (ground scene); NaN for scenes without one.
  double distance_m = std::numeric_limits<double>::quiet_NaN();

  /// The centre of the box (0-based).
  [[nodiscard]] Point centre() const { return box.centre(); }
};

/// A synthetic sequence: ground truth and frames, both computed on demand.
class Scene {
 public:
  virtual ~Scene() = default;

  [[nodiscard]] virtual SceneKind kind() const = 0;
  [[nodiscard]] virtual const SceneOptions& options() const = 0;
  /// The truth of frame `frame` (1-based), without rendering. Throws `Error` when out of [1, frames].
  [[nodiscard]] virtual FrameTruth truth(int frame) const = 0;
  /// The image of frame `frame` (1-based): 8-bit grey (satellite scenes) or BGR (ground). Throws `Error` when out
  /// of range.
  [[nodiscard]] virtual cv::Mat render(int frame) const = 0;
  /// The scene's parameters as text, in declaration order (for scene.json).
  [[nodiscard]] virtual std::vector<ParamEntry> params() const = 0;
  /// Values derived from the parameters and the image size that a reader of the files needs (e.g. the ground
  /// camera's focal length and horizon row at this size), as text.
  [[nodiscard]] virtual std::vector<ParamEntry> geometry() const = 0;
};

/// The scene of `kind` with its default parameters, then `options.condition`'s preset, then `overrides` (field
/// name → text, see `apply_params`), validated. Throws `Error` for invalid options, an unknown or invalid
/// parameter, or a condition on a scene that has none.
std::unique_ptr<Scene> make_scene(SceneKind kind, const SceneOptions& options, const ParamMap& overrides = {});

/// The scenes with explicit parameters (validated; throws `Error`). `options.condition` is only recorded (in
/// scene.json): call `apply_condition` on the parameters first for its preset.
std::unique_ptr<Scene> make_satellite_scene(const SatelliteSceneParams& params, const SceneOptions& options);
std::unique_ptr<Scene> make_occlusion_scene(const OcclusionSceneParams& params, const SceneOptions& options);
std::unique_ptr<Scene> make_ground_scene(const GroundSceneParams& params, const SceneOptions& options);

/// Image file format of `write_scene`.
enum class ImageFormat {
  jpeg,  ///< `.jpg`, like the OTB sequences (lossy)
  png,   ///< `.png`, lossless: the pixels are exactly the rendered ones
};
template <>
std::span<const std::string_view> enum_names<ImageFormat>();

struct WriteOptions {
  ImageFormat format = ImageFormat::jpeg;  ///< image format
  int jpeg_quality = 95;                   ///< JPEG quality, [1, 100]. Typical 95.
  /// When set and true (e.g. from a SIGINT handler), writing stops after the current frame: the truth files and
  /// scene.json then describe the frames written, and the folder is a shorter sequence of its own.
  const std::atomic<bool>* stop = nullptr;
  std::function<void(int)> on_frame;       ///< optional: called with each frame number (1-based) once it is written

  void validate() const;
};

/// What `write_scene` wrote.
struct WriteSummary {
  std::filesystem::path out_dir;        ///< the output folder
  int frames = 0;                       ///< images written (= ground-truth lines)
  std::filesystem::path first_image;    ///< e.g. OUT_DIR/img/0001.jpg
  std::filesystem::path last_image;     ///< e.g. OUT_DIR/img/0300.jpg
  int stale_images_removed = 0;         ///< numbered frames beyond `frames` left by an earlier, longer run
  bool interrupted = false;             ///< `WriteOptions::stop` was set while writing (`frames` may be short)
};

/// Writes every frame of `scene` and its truth to `out_dir` (created with its parents if missing). Each file is
/// written to `NAME.partial` and renamed, so a reader never sees half a file; images come first, then
/// groundtruth_rect.txt, truth.csv and scene.json. Frames of an earlier run in `out_dir/img` whose numbers lie
/// beyond the new frame count (files named exactly like ours) are removed so the folder stays one sequence.
/// Throws `Error` naming the path when a folder cannot be created or a file cannot be written.
WriteSummary write_scene(const Scene& scene, const std::filesystem::path& out_dir, const WriteOptions& options = {});

}  // namespace tmtrack
