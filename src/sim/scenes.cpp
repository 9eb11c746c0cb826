#include "tmtrack/sim/scenes.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string>

#include "sim/random.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/sim/ground.hpp"
#include "tmtrack/sim/satellite.hpp"

namespace tmtrack {
namespace {

constexpr std::array<std::string_view, 3> kSceneNames{"satellite", "occlusion", "ground"};
constexpr std::array<std::string_view, 2> kImageFormatNames{"jpeg", "png"};
constexpr std::array<std::string_view, 5> kConditionNames{"none", "illumination", "scale", "blur", "noise"};

// --- The conditions' presets (docs/scenes.md, "Conditions") ---
constexpr double kConditionGain = 1.0;                 // every condition: constant nominal illumination gain
constexpr double kFlickerAmplitude = 0.45;             // illumination: gain 1 ± 0.45 = 0.55 … 1.45
constexpr double kFlickerPeriodFrames = 100.0;         // illumination: one bright and one dark phase per 100 frames
constexpr double kFlickerNoiseSigma = 5.0;             // illumination: sensor noise, grey levels
constexpr double kScaleStart = 0.5;                    // scale: first frame, truth box 24 px
constexpr double kScaleEnd = 2.0;                      // scale: last frame, truth box 96 px
constexpr double kBlurExposureFraction = 1.0;          // blur: the shutter is open for the whole frame time
constexpr double kBlurShakePx = 10.0;                  // blur: camera shake added along the motion, px
constexpr double kHeavyNoiseSigma = 12.0;              // noise: sensor noise, grey levels
constexpr int kMinSide = 64;
constexpr int kMaxSide = 8192;

std::string number(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc{} ? std::string(buf, end) : std::to_string(v);
}

ParamEntry entry(std::string name, double value) { return {std::move(name), number(value), "number"}; }

void check_frame(const SceneOptions& options, int frame) {
  if (frame < 1 || frame > options.frames) {
    throw Error("scene frame " + std::to_string(frame) + " is outside [1, " + std::to_string(options.frames) + "]");
  }
}

FrameTruth satellite_truth(const SatelliteSceneParams& p, const SatelliteView& view, int frame, cv::Size size) {
  FrameTruth t;
  t.frame = frame;
  t.box = satellite_roi(p, view);
  t.angle_rad = view.angle_rad;
  t.scale = view.scale;
  t.visible_fraction = satellite_visible_fraction(p, view, size);
  t.illumination = view.illumination;
  t.blur_px = view.blur_px;
  return t;
}

std::vector<ParamEntry> satellite_geometry(const SatelliteSceneParams& p, const SceneOptions& o,
                                           const SatelliteRenderer& renderer) {
  double travelled = 0.0;
  double body_travelled = 0.0;
  for (int f = 2; f <= o.frames; ++f) {
    const SatelliteView a = satellite_view_at(p, f - 1, o.frames, o.size);
    const SatelliteView b = satellite_view_at(p, f, o.frames, o.size);
    travelled += distance(satellite_roi_centre(p, a), satellite_roi_centre(p, b));
    body_travelled += distance(a.body_centre, b.body_centre);
  }
  const double span = p.body_size_px + p.yoke_length_px + p.other_boom_length_px + 2.0 * p.panel_length_px;
  const double steps = o.frames > 1 ? o.frames - 1 : 1;
  std::vector<ParamEntry> g = {
      entry("roi_px_at_scale_1", p.roi_px),
      entry("roi_orbit_radius_px_at_scale_1", std::hypot(p.roi_offset_x_px, p.roi_offset_y_px)),
      entry("model_span_px_at_scale_1", span),
      entry("turns", std::abs(p.rotation_rate_deg_per_frame) * (o.frames - 1) / 360.0),
      entry("mean_speed_px_per_frame", travelled / steps),
      entry("mean_body_speed_px_per_frame", body_travelled / steps)};
  if (p.earth) {
    g.push_back(entry("earth_centre_x", renderer.earth_centre().x));
    g.push_back(entry("earth_centre_y", renderer.earth_centre().y));
    g.push_back(entry("earth_radius_px", renderer.earth_radius_px()));
  }
  return g;
}

class SatelliteScene final : public Scene {
 public:
  SatelliteScene(const SatelliteSceneParams& params, const SceneOptions& options)
      : params_(params), options_(options), renderer_(params, options.size, options.seed) {}

  [[nodiscard]] SceneKind kind() const override { return SceneKind::satellite; }
  [[nodiscard]] const SceneOptions& options() const override { return options_; }
  [[nodiscard]] FrameTruth truth(int frame) const override {
    check_frame(options_, frame);
    return satellite_truth(params_, view(frame), frame, options_.size);
  }
  [[nodiscard]] cv::Mat render(int frame) const override {
    check_frame(options_, frame);
    cv::RNG noise = sim::make_rng(options_.seed, sim::kSatelliteNoise, static_cast<std::uint64_t>(frame));
    return renderer_.render(view(frame), noise);
  }
  [[nodiscard]] std::vector<ParamEntry> params() const override { return param_entries(params_); }
  [[nodiscard]] std::vector<ParamEntry> geometry() const override {
    return satellite_geometry(params_, options_, renderer_);
  }

 private:
  [[nodiscard]] SatelliteView view(int frame) const {
    return satellite_view_at(params_, frame, options_.frames, options_.size);
  }
  SatelliteSceneParams params_;
  SceneOptions options_;
  SatelliteRenderer renderer_;
};

class OcclusionScene final : public Scene {
 public:
  OcclusionScene(const OcclusionSceneParams& params, const SceneOptions& options)
      : params_(params), options_(options), renderer_(params.satellite, options.size, options.seed) {
    (void)occlusion_view_at(params_, 1, options_.frames, options_.size);  // throws when the occlusion never ends
  }

  [[nodiscard]] SceneKind kind() const override { return SceneKind::occlusion; }
  [[nodiscard]] const SceneOptions& options() const override { return options_; }
  [[nodiscard]] FrameTruth truth(int frame) const override {
    check_frame(options_, frame);
    return satellite_truth(params_.satellite, view(frame), frame, options_.size);
  }
  [[nodiscard]] cv::Mat render(int frame) const override {
    check_frame(options_, frame);
    cv::RNG noise = sim::make_rng(options_.seed, sim::kSatelliteNoise, static_cast<std::uint64_t>(frame));
    return renderer_.render(view(frame), noise);
  }
  [[nodiscard]] std::vector<ParamEntry> params() const override { return param_entries(params_); }
  [[nodiscard]] std::vector<ParamEntry> geometry() const override {
    std::vector<ParamEntry> g = satellite_geometry(params_.satellite, options_, renderer_);
    const SatelliteView v = view(params_.occlusion_start_frame);
    g.push_back(entry("occluder_length_px", v.occluder->length_px));
    g.push_back(entry("occluder_width_px", v.occluder->width_px));
    g.push_back(entry("hidden_frames", params_.occlusion_end_frame - params_.occlusion_start_frame + 1));
    return g;
  }

 private:
  [[nodiscard]] SatelliteView view(int frame) const {
    return occlusion_view_at(params_, frame, options_.frames, options_.size);
  }
  OcclusionSceneParams params_;
  SceneOptions options_;
  SatelliteRenderer renderer_;
};

class GroundScene final : public Scene {
 public:
  GroundScene(const GroundSceneParams& params, const SceneOptions& options)
      : params_(params), options_(options), renderer_(params, options.size, options.seed) {
    reference_row_ = bottom_row(1);
  }

  [[nodiscard]] SceneKind kind() const override { return SceneKind::ground; }
  [[nodiscard]] const SceneOptions& options() const override { return options_; }
  [[nodiscard]] FrameTruth truth(int frame) const override {
    check_frame(options_, frame);
    const GroundView v = ground_view_at(params_, frame, options_.frames);
    FrameTruth t;
    t.frame = frame;
    t.box = ground_object_box(params_, v, options_.size);
    t.angle_rad = 0.0;
    t.scale = renderer_.camera().scale_between_rows(reference_row_, t.box.y + t.box.height);
    t.visible_fraction = renderer_.visible_fraction(v);
    t.illumination = 1.0;
    t.blur_px = 0.0;
    t.distance_m = v.y_m;
    return t;
  }
  [[nodiscard]] cv::Mat render(int frame) const override {
    check_frame(options_, frame);
    cv::RNG noise = sim::make_rng(options_.seed, sim::kGroundNoise, static_cast<std::uint64_t>(frame));
    return renderer_.render(ground_view_at(params_, frame, options_.frames), noise);
  }
  [[nodiscard]] std::vector<ParamEntry> params() const override { return param_entries(params_); }
  [[nodiscard]] std::vector<ParamEntry> geometry() const override {
    const GroundCamera& cam = renderer_.camera();
    return {entry("camera_height_m", cam.height_m), entry("camera_tilt_rad", cam.tilt_rad),
            entry("focal_px", cam.focal_px),         entry("cx", cam.cx),
            entry("cy", cam.cy),                     entry("horizon_row", cam.horizon_row()),
            entry("reference_bottom_row", reference_row_)};
  }

 private:
  [[nodiscard]] double bottom_row(int frame) const {
    const Box b = ground_object_box(params_, ground_view_at(params_, frame, options_.frames), options_.size);
    return b.y + b.height;
  }
  GroundSceneParams params_;
  SceneOptions options_;
  GroundRenderer renderer_;
  double reference_row_ = 0.0;
};

}  // namespace

template <>
std::span<const std::string_view> enum_names<SceneKind>() {
  return kSceneNames;
}

template <>
std::span<const std::string_view> enum_names<ImageFormat>() {
  return kImageFormatNames;
}

template <>
std::span<const std::string_view> enum_names<SceneCondition>() {
  return kConditionNames;
}

std::string_view to_string(SceneKind kind) { return kSceneNames.at(static_cast<std::size_t>(kind)); }

std::string_view to_string(SceneCondition condition) {
  return kConditionNames.at(static_cast<std::size_t>(condition));
}

namespace {
/// The enumerator whose name in `names` is `name`; an `Error` listing the known names otherwise.
template <typename E, std::size_t N>
E parse_named(const std::array<std::string_view, N>& names, std::string_view name, const std::string& what,
              const std::string& plural) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<E>(i);
  }
  std::string known;
  for (auto n : names) known += (known.empty() ? "" : ", ") + std::string(n);
  throw Error("unknown " + what + " '" + std::string(name) + "'; known " + plural + ": " + known,
              ErrorKind::unknown_name);
}
}  // namespace

SceneCondition parse_scene_condition(std::string_view name) {
  return parse_named<SceneCondition>(kConditionNames, name, "scene condition", "conditions");
}

void apply_condition(SatelliteSceneParams& p, SceneCondition condition) {
  if (condition == SceneCondition::none) return;
  p.earth = false;
  p.debris = false;
  p.illumination_start = kConditionGain;
  p.illumination_end = kConditionGain;
  switch (condition) {
    case SceneCondition::none:
      break;
    case SceneCondition::illumination:
      p.illumination_wave_amplitude = kFlickerAmplitude;
      p.illumination_wave_period_frames = kFlickerPeriodFrames;
      p.noise_sigma = kFlickerNoiseSigma;
      break;
    case SceneCondition::scale:
      p.scale_start = kScaleStart;
      p.scale_end = kScaleEnd;
      break;
    case SceneCondition::blur:
      p.exposure_fraction = kBlurExposureFraction;
      p.camera_shake_blur_px = kBlurShakePx;
      break;
    case SceneCondition::noise:
      p.noise_sigma = kHeavyNoiseSigma;
      break;
  }
}

SceneKind parse_scene_kind(std::string_view name) {
  return parse_named<SceneKind>(kSceneNames, name, "scene", "scenes");
}

void SceneOptions::validate() const {
  require(frames >= 1, "scene.frames", frames, ">= 1");
  require(size.width >= kMinSide && size.width <= kMaxSide, "scene.size.width", size.width, "in [64, 8192]");
  require(size.height >= kMinSide && size.height <= kMaxSide, "scene.size.height", size.height, "in [64, 8192]");
}

void WriteOptions::validate() const {
  require(jpeg_quality >= 1 && jpeg_quality <= 100, "write.jpeg_quality", jpeg_quality, "in [1, 100]");
}

std::unique_ptr<Scene> make_satellite_scene(const SatelliteSceneParams& params, const SceneOptions& options) {
  options.validate();
  params.validate();
  return std::make_unique<SatelliteScene>(params, options);
}

std::unique_ptr<Scene> make_occlusion_scene(const OcclusionSceneParams& params, const SceneOptions& options) {
  options.validate();
  params.validate();
  return std::make_unique<OcclusionScene>(params, options);
}

std::unique_ptr<Scene> make_ground_scene(const GroundSceneParams& params, const SceneOptions& options) {
  options.validate();
  params.validate();
  return std::make_unique<GroundScene>(params, options);
}

std::unique_ptr<Scene> make_scene(SceneKind kind, const SceneOptions& options, const ParamMap& overrides) {
  options.validate();
  switch (kind) {
    case SceneKind::satellite: {
      SatelliteSceneParams p;
      apply_condition(p, options.condition);
      apply_params(p, overrides, "satellite");
      return make_satellite_scene(p, options);
    }
    case SceneKind::occlusion: {
      OcclusionSceneParams p;
      apply_condition(p.satellite, options.condition);
      apply_params(p, overrides, "occlusion");
      return make_occlusion_scene(p, options);
    }
    case SceneKind::ground: {
      if (options.condition != SceneCondition::none) {
        throw Error("scene condition '" + std::string(to_string(options.condition)) +
                    "' applies to the satellite and occlusion scenes, not to ground");
      }
      GroundSceneParams p;
      apply_params(p, overrides, "ground");
      return make_ground_scene(p, options);
    }
  }
  throw Error("unknown scene kind " + std::to_string(static_cast<int>(kind)));
}

}  // namespace tmtrack
