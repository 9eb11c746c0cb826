#pragma once
/// @file
/// The `satellite` and `occlusion` synthetic scenes: a TSR-like view of a non-cooperative satellite (Cai et al.
/// 2015, Sections 1.2 and 4.3) with exact ground truth. Full description, defaults and file formats:
/// docs/scenes.md.
///
/// The renderer works per frame from a `SatelliteView` (where the satellite is, how it is turned, scaled, lit and
/// blurred), so a closed-loop simulation can render from its own relative pose. `satellite_view_at` gives the view
/// of one frame of the batch scene (a Lissajous path, constant spin, an illumination ramp, a scale ramp).
///
/// Model frame: pixels at scale 1, origin at the body centre, x along the solar-panel span, y down. The model is
/// placed in the image by `image = centre + scale · R(angle) · model`, where a positive angle turns the satellite
/// counter-clockwise *as seen on screen* (the convention of `cv::getRotationMatrix2D`).

#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>  // cv::Mat, cv::RNG

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/params.hpp"

namespace tmtrack {

/// Parameters of the satellite scene. Appearance fields are used by `SatelliteRenderer`; motion fields only by
/// `satellite_view_at`. Radiances are fractions of full scale (1 = grey level 255 at illumination 1).
struct SatelliteSceneParams {
  // --- Appearance (model sizes in pixels at scale 1) ---
  /// Side of the square satellite body, pixels, [4, 1000]. Typical 30–60.
  double body_size_px = 44.0;
  /// Side of the square target ROI centred on the body centre, pixels, [4, 1000]: the ground-truth box at scale 1.
  /// Cai et al. track a 35×35 to 60×60 ROI; the default covers the body plus the roots of the booms.
  double roi_px = 48.0;
  /// Length of each boom between the body and a solar panel, pixels, [0, 1000]. Typical 5–20.
  double boom_length_px = 10.0;
  /// Width of a boom, pixels, [0, 1000]. Typical 2–6.
  double boom_width_px = 4.0;
  /// Length of each solar panel along the span, pixels, (0, 2000]. Typical 40–100.
  double panel_length_px = 60.0;
  /// Width of each solar panel across the span, pixels, (0, 1000]. Typical 20–40.
  double panel_width_px = 28.0;
  /// Side of the cells of the panels' grid, pixels, [1, 1000]. Typical 8–12.
  double panel_cell_px = 10.0;
  /// Mean radiance of the body, [0, 1]. Typical 0.5–0.7: a mostly textureless grey box.
  double body_radiance = 0.60;
  /// Relative brightness change across the body (a linear shading along its diagonal), [0, 1]. Typical 0.05–0.15.
  double body_shading = 0.08;
  /// Radiance of the booms, [0, 1]. Typical 0.4–0.5.
  double boom_radiance = 0.45;
  /// Radiance of the panel cells, [0, 1]. Typical 0.25–0.35 (darker than the body).
  double panel_radiance = 0.30;
  /// Radiance of the panels' grid lines and frame, [0, 1]. Typical 0.4.
  double panel_grid_radiance = 0.42;
  /// Radiance of the empty space behind the satellite, [0, 1]. Typical 0.02 (dark, never quite black).
  double background_level = 0.02;
  /// Number of faint stars in the static background, [0, 100000]. Typical 20–60.
  int star_count = 40;
  /// Peak radiance of the brightest star, [0, 1]. Typical 0.2–0.4 (faint, below the body).
  double star_max_radiance = 0.30;
  /// Standard deviation of the additive Gaussian sensor noise, grey levels (of 255), [0, 100]. Typical 2–5.
  double noise_sigma = 3.0;
  /// Samples per pixel side for anti-aliasing (n×n per pixel), [1, 8]. Typical 3.
  int supersampling = 3;

  // --- Motion of the batch scene (satellite_view_at) ---
  /// Amplitude of the horizontal sinusoid as a fraction of half the image width, [0, 1]. Typical 0.5–0.6.
  double path_amplitude_x = 0.55;
  /// Amplitude of the vertical sinusoid as a fraction of half the image height, [0, 1]. Typical 0.5.
  double path_amplitude_y = 0.50;
  /// Period of the horizontal sinusoid, frames, [1, 1e6]. With the defaults at 640×480 the centre moves 5.4
  /// px/frame on average (1.5–8).
  double path_period_x_frames = 200.0;
  /// Period of the vertical sinusoid, frames, [1, 1e6]. Typical 100–150.
  double path_period_y_frames = 130.0;
  /// Phase of the horizontal sinusoid at frame 1, degrees, finite.
  double path_phase_x_deg = 0.0;
  /// Phase of the vertical sinusoid at frame 1, degrees, finite. 90 starts at the bottom of the path.
  double path_phase_y_deg = 90.0;
  /// In-plane angle at frame 1, degrees, finite.
  double rotation_start_deg = 0.0;
  /// Spin rate, degrees per frame (counter-clockwise on screen), [-180, 180]. 4 gives 3.3 turns in 300 frames.
  double rotation_rate_deg_per_frame = 4.0;
  /// Scale at frame 1 (model pixels → image pixels), (0, 100]. Typical 1.
  double scale_start = 1.0;
  /// Scale at the last frame; in between the scale changes geometrically (constant ratio per frame), (0, 100].
  /// Equal to `scale_start` (the default) for constant size.
  double scale_end = 1.0;
  /// Illumination gain at frame 1, [0.01, 4]. Typical 0.2–0.4 (dark).
  double illumination_start = 0.30;
  /// Illumination gain at the last frame, [0.01, 4]. Typical 1 (bright).
  double illumination_end = 1.0;
  /// Shape of the ramp: gain = start + (end − start)·u^exponent with u = 0…1 over the sequence, [0.1, 10].
  /// 1 is linear; the default 2 stays dark longer and brightens quickly at the end (non-linear, as in the paper).
  double illumination_exponent = 2.0;
  /// Motion-blur length as a fraction of the frame-to-frame displacement (the shutter's share of the frame time),
  /// [0, 1]. 0 disables blur; the default 0.5 gives 1–4 px of blur.
  double exposure_fraction = 0.5;

  void visit(FieldVisitor& v) {
    v.field("body_size_px", body_size_px);
    v.field("roi_px", roi_px);
    v.field("boom_length_px", boom_length_px);
    v.field("boom_width_px", boom_width_px);
    v.field("panel_length_px", panel_length_px);
    v.field("panel_width_px", panel_width_px);
    v.field("panel_cell_px", panel_cell_px);
    v.field("body_radiance", body_radiance);
    v.field("body_shading", body_shading);
    v.field("boom_radiance", boom_radiance);
    v.field("panel_radiance", panel_radiance);
    v.field("panel_grid_radiance", panel_grid_radiance);
    v.field("background_level", background_level);
    v.field("star_count", star_count);
    v.field("star_max_radiance", star_max_radiance);
    v.field("noise_sigma", noise_sigma);
    v.field("supersampling", supersampling);
    v.field("path_amplitude_x", path_amplitude_x);
    v.field("path_amplitude_y", path_amplitude_y);
    v.field("path_period_x_frames", path_period_x_frames);
    v.field("path_period_y_frames", path_period_y_frames);
    v.field("path_phase_x_deg", path_phase_x_deg);
    v.field("path_phase_y_deg", path_phase_y_deg);
    v.field("rotation_start_deg", rotation_start_deg);
    v.field("rotation_rate_deg_per_frame", rotation_rate_deg_per_frame);
    v.field("scale_start", scale_start);
    v.field("scale_end", scale_end);
    v.field("illumination_start", illumination_start);
    v.field("illumination_end", illumination_end);
    v.field("illumination_exponent", illumination_exponent);
    v.field("exposure_fraction", exposure_fraction);
  }
  /// Throws `Error` naming the field, its value and the rule when a value is out of range.
  void validate() const;
};

/// A plate in front of the satellite (the `occlusion` scene): a textured rectangle, drawn sharp, lit by the same
/// illumination gain as the satellite.
struct OccluderView {
  Point centre;              ///< centre in the image, 0-based pixels
  double length_px = 0.0;    ///< side along `angle_rad`, pixels
  double width_px = 0.0;     ///< side across `angle_rad`, pixels
  double angle_rad = 0.0;    ///< direction of the long side, counter-clockwise on screen
  double radiance = 0.22;    ///< mean radiance of the plate, [0, 1]
};

/// Everything about one frame of the satellite that changes over time.
struct SatelliteView {
  Point centre;                 ///< body centre = target centre in the image, 0-based pixels
  double angle_rad = 0.0;       ///< in-plane angle, counter-clockwise on screen; not wrapped
  double scale = 1.0;           ///< model pixels → image pixels, > 0
  double illumination = 1.0;    ///< gain on the satellite's (and occluder's) radiance, > 0
  double blur_px = 0.0;         ///< motion-blur length in pixels, ≥ 0 (below 0.5: none)
  double blur_angle_rad = 0.0;  ///< direction of the blur (the direction of motion), on screen
  std::optional<OccluderView> occluder;  ///< a plate in front of the satellite, if any
};

/// The ground-truth box of a view: the square of side `roi_px · scale` centred on `view.centre` (axis-aligned; it
/// does not turn with the satellite).
Box satellite_roi(const SatelliteSceneParams& params, const SatelliteView& view);

/// The fraction of the ROI's area that is inside an image of `size` and not covered by `view.occluder`, in [0, 1]
/// (exact polygon clipping: 0 when the plate covers the ROI completely, 1 when nothing hides it).
double satellite_visible_fraction(const SatelliteSceneParams& params, const SatelliteView& view, cv::Size size);

/// The view of frame `frame` (1-based) of a `frame_count`-frame batch scene in an image of `size`: centre on the
/// Lissajous path, spin, geometric scale ramp, illumination ramp and the blur of the frame's motion. No occluder.
/// Throws `Error` when `frame` is outside [1, frame_count].
SatelliteView satellite_view_at(const SatelliteSceneParams& params, int frame, int frame_count, cv::Size size);

/// Renders satellite frames of one image size. Construction validates the parameters and draws the static star
/// field from `seed`; `render` is then a pure function of the view and the noise generator.
class SatelliteRenderer {
 public:
  /// Throws `Error` for invalid parameters or an image side below 1.
  SatelliteRenderer(const SatelliteSceneParams& params, cv::Size size, std::uint64_t seed);

  /// One 8-bit single-channel (grey) frame. Sensor noise is drawn from `noise`; everything else is deterministic.
  /// Order: stars over the background, the satellite (motion-blurred), the occluder, illumination gain, noise.
  [[nodiscard]] cv::Mat render(const SatelliteView& view, cv::RNG& noise) const;

  [[nodiscard]] const SatelliteSceneParams& params() const { return params_; }
  [[nodiscard]] cv::Size size() const { return size_; }

 private:
  SatelliteSceneParams params_;
  cv::Size size_;
  cv::Mat background_;  // CV_32F radiance: background level plus stars
};

/// Convenience: one frame rendered by a fresh `SatelliteRenderer(params, size, seed)` with noise seeded from `seed`.
cv::Mat render_satellite(const SatelliteSceneParams& params, const SatelliteView& view, cv::Size size,
                         std::uint64_t seed);

/// Parameters of the `occlusion` scene: the satellite scene plus a plate that slides across the target and hides
/// the ROI completely from `occlusion_start_frame` to `occlusion_end_frame`.
///
/// The plate moves relative to the target at a constant speed along `occluder_direction_deg`, passing the target
/// centre half-way through the occlusion. Its length is chosen so that it covers the ROI (plus `margin_px` on each
/// side) for exactly those frames; before and after, the visible fraction goes 1 → 0 and 0 → 1.
struct OcclusionSceneParams {
  SatelliteSceneParams satellite;  ///< the target, its motion and appearance
  /// First frame (1-based) of complete occlusion, ≥ 2. Default 120.
  int occlusion_start_frame = 120;
  /// Last frame (1-based) of complete occlusion, ≥ occlusion_start_frame, < the frame count. Default 150 (31
  /// frames hidden).
  int occlusion_end_frame = 150;
  /// Speed of the plate relative to the target, pixels per frame, [0.5, 100]. Typical 3–6. It sets how long the
  /// plate takes to slide over the ROI (ROI side / speed frames each way).
  double occluder_speed_px_per_frame = 4.0;
  /// Direction of the plate's motion relative to the target, degrees, counter-clockwise on screen from +x, finite.
  double occluder_direction_deg = 0.0;
  /// Extent of the plate across its motion, as a multiple of the ROI's extent in that direction, [1, 20].
  /// Typical 2–3.
  double occluder_width_factor = 2.5;
  /// Clearance between the ROI and the plate's edges during complete occlusion, pixels, [0, 100]. Keeps the
  /// plate's anti-aliased edge off the ROI. Typical 2.
  double margin_px = 2.0;
  /// Mean radiance of the plate, [0, 1]. Typical 0.2–0.3 (a dark grey, textured plate).
  double occluder_radiance = 0.22;

  void visit(FieldVisitor& v) {
    satellite.visit(v);
    v.field("occlusion_start_frame", occlusion_start_frame);
    v.field("occlusion_end_frame", occlusion_end_frame);
    v.field("occluder_speed_px_per_frame", occluder_speed_px_per_frame);
    v.field("occluder_direction_deg", occluder_direction_deg);
    v.field("occluder_width_factor", occluder_width_factor);
    v.field("margin_px", margin_px);
    v.field("occluder_radiance", occluder_radiance);
  }
  /// Throws `Error` naming the field, its value and the rule (including the satellite fields).
  void validate() const;
};

/// The view of frame `frame` of the occlusion scene: `satellite_view_at` plus the plate. Throws `Error` when the
/// occlusion does not end before the last frame (`occlusion_end_frame` ≥ `frame_count`).
SatelliteView occlusion_view_at(const OcclusionSceneParams& params, int frame, int frame_count, cv::Size size);

}  // namespace tmtrack
