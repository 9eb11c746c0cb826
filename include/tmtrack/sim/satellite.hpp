#pragma once
/// @file
/// The `satellite` and `occlusion` synthetic scenes: a TSR-like view of a non-cooperative satellite (Cai et al.
/// 2015, Sections 1.1, 1.2 and 4) with exact ground truth. Full description, defaults and file formats:
/// docs/scenes.md.
///
/// The tracked target (the ROI) is not the whole satellite but one asymmetric part of it, as in the paper: the
/// root of the +x solar-panel span where it joins the body (part body edge with the drive housing, the yoke, part
/// panel). The ROI centre is offset from the spin centre, so it orbits the body centre as the
/// satellite spins. Behind the satellite: the Earth's limb with drifting clouds and a tumbling piece of debris
/// (both optional), a few stars on dark space.
///
/// The renderer works per frame from a `SatelliteView` (where the satellite is, how it is turned, scaled, lit and
/// blurred, how far the clouds have drifted, where the debris is), so a closed-loop simulation can render from its
/// own relative pose. `satellite_view_at` gives the view of one frame of the batch scene (a Lissajous path of the
/// body centre, constant spin, an illumination ramp, a scale ramp, slow drifts).
///
/// Model frame: pixels at scale 1, origin at the body centre (= the spin centre), x along the solar-panel span
/// (+x = the tracked wing), y down. The model is placed in the image by `image = body_centre + scale · R(angle) ·
/// model`, where a positive angle turns the satellite counter-clockwise *as seen on screen* (the convention of
/// `cv::getRotationMatrix2D`): R(a)·(mx, my) = (mx cos a + my sin a, −mx sin a + my cos a).

#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>  // cv::Mat, cv::RNG

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/params.hpp"

namespace tmtrack {

/// Parameters of the satellite scene. Appearance and background fields are used by `SatelliteRenderer`; motion
/// fields only by `satellite_view_at`. Radiances are fractions of full scale (1 = grey level 255 at illumination 1).
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params satellite` prints them).
struct SatelliteSceneParams {
  // --- The satellite (model sizes in pixels at scale 1) ---
  double body_size_px = 44.0;
  double yoke_length_px = 10.0;
  double yoke_root_width_px = 12.0;
  double yoke_width_px = 32.0;
  double other_boom_length_px = 30.0;
  double other_boom_width_px = 4.0;
  double panel_length_px = 64.0;
  double panel_width_px = 40.0;
  double panel_cell_px = 8.0;
  double body_radiance = 0.70;
  double body_shading = 0.08;
  double yoke_radiance = 0.52;
  double boom_radiance = 0.50;
  double panel_radiance = 0.18;
  double panel_grid_radiance = 0.45;

  // --- The target ROI ---
  double roi_px = 48.0;
  double roi_offset_x_px = 27.0;
  double roi_offset_y_px = 0.0;

  // --- Background: space, the Earth, debris ---
  double background_level = 0.02;
  int star_count = 40;
  double star_max_radiance = 0.30;
  bool earth = true;
  double earth_radius = 2.0;
  double earth_direction_deg = -105.0;
  double earth_limb_offset = 0.15;
  double earth_radiance = 0.06;
  double cloud_radiance = 0.40;
  double earth_illumination_exponent = 1.0;
  double cloud_cover = 0.45;
  double cloud_scale_px = 160.0;
  bool debris = true;
  double debris_length_px = 38.0;

  // --- Sensor ---
  double noise_sigma = 3.0;
  int supersampling = 3;

  // --- Motion of the batch scene (satellite_view_at) ---
  double path_amplitude_x = 0.55;
  double path_amplitude_y = 0.50;
  double path_period_x_frames = 200.0;
  double path_period_y_frames = 130.0;
  double path_phase_x_deg = 0.0;
  double path_phase_y_deg = 90.0;
  double rotation_start_deg = 0.0;
  double rotation_rate_deg_per_frame = 4.0;
  double scale_start = 1.0;
  double scale_end = 1.0;
  double illumination_start = 0.25;
  double illumination_end = 1.0;
  double illumination_exponent = 2.0;
  double illumination_wave_amplitude = 0.0;
  double illumination_wave_period_frames = 100.0;
  double exposure_fraction = 0.5;
  double camera_shake_blur_px = 0.0;
  double earth_drift_px_per_frame = 0.5;
  double debris_start_x = 0.20;
  double debris_start_y = 0.30;
  double debris_direction_deg = -15.0;
  double debris_speed_px_per_frame = 0.4;
  double debris_rate_deg_per_frame = -1.5;

  void visit(FieldVisitor& v) {
    v.field("body_size_px", body_size_px,
            {"Side of the square satellite body, pixels, [4, 1000]. Typical 30–60.", "px", "in [4, 1000]"});
    v.field("yoke_length_px", yoke_length_px,
            {"Length of the yoke of the tracked (+x) wing: the tapered bracket that joins the body face to the first "
             "panel, pixels, [0, 1000]. Typical 6–15.",
             "px", "in [0, 1000]"});
    v.field("yoke_root_width_px", yoke_root_width_px,
            {"Width of the yoke where it leaves the body (at the drive housing), pixels, [0, 1000]. Typical 8–16.",
             "px", "in [0, 1000]"});
    v.field("yoke_width_px", yoke_width_px,
            {"Width of the yoke where it meets the panel, pixels, [0, 1000]. Typical 25–40.", "px", "in [0, 1000]"});
    v.field("other_boom_length_px", other_boom_length_px,
            {"Length of the boom of the other (−x) wing, pixels, [0, 1000]. That wing hangs on a thin boom, without a "
             "yoke or a drive housing, so its root is not a rotated copy of the target. Typical 20–40.",
             "px", "in [0, 1000]"});
    v.field("other_boom_width_px", other_boom_width_px,
            {"Width of that boom, pixels, [0, 1000]. Typical 2–6.", "px", "in [0, 1000]"});
    v.field("panel_length_px", panel_length_px,
            {"Length of each solar panel along the span, pixels, (0, 2000]. Typical 40–100.", "px", "in (0, 2000]"});
    v.field("panel_width_px", panel_width_px,
            {"Width of each solar panel across the span, pixels, (0, 1000]. Typical 30–50 (about the body's size).",
             "px", "in (0, 1000]"});
    v.field("panel_cell_px", panel_cell_px,
            {"Side of the cells of the panels' grid, pixels, [1, 1000]. Typical 6–12.", "px", "in [1, 1000]"});
    v.field("body_radiance", body_radiance,
            {"Mean radiance of the body, [0, 1]. Typical 0.6–0.8: a textureless metal box (thermal blanket), the "
             "brightest part of the scene.",
             "", "in [0, 1]"});
    v.field(
        "body_shading", body_shading,
        {"Relative brightness change across the body (a linear shading along its diagonal), [0, 1]. Typical 0.05–0.15.",
         "", "in [0, 1]"});
    v.field("yoke_radiance", yoke_radiance,
            {"Radiance of the yoke, [0, 1]. Typical 0.45–0.6 (bare metal, a little darker than the body).", "",
             "in [0, 1]"});
    v.field("boom_radiance", boom_radiance,
            {"Radiance of the other wing's boom, [0, 1]. Typical 0.4–0.6.", "", "in [0, 1]"});
    v.field("panel_radiance", panel_radiance,
            {"Radiance of the panel cells, [0, 1]. Typical 0.15–0.25 (dark solar cells, far darker than the body).", "",
             "in [0, 1]"});
    v.field("panel_grid_radiance", panel_grid_radiance,
            {"Radiance of the panels' grid lines and frame, [0, 1]. Typical 0.4–0.5.", "", "in [0, 1]"});
    v.field("roi_px", roi_px,
            {"Side of the square target ROI, pixels at scale 1, [4, 1000]: the ground-truth box at scale 1. Cai et al. "
             "track a 35×35 to 60×60 ROI.",
             "px", "in [4, 1000]"});
    v.field(
        "roi_offset_x_px", roi_offset_x_px,
        {"Centre of the ROI in the model frame, along the span, pixels, [−2000, 2000]. The default 27 is the middle of "
         "the yoke (body_size_px/2 + yoke_length_px/2): the ROI holds the body's edge with the drive housing, the yoke "
         "and the root of the panel. Not 0: the ROI centre orbits the spin centre at this radius.",
         "px", "in [-2000, 2000]"});
    v.field("roi_offset_y_px", roi_offset_y_px,
            {"Centre of the ROI in the model frame, across the span, pixels, [−2000, 2000]. Typical 0.", "px",
             "in [-2000, 2000]"});
    v.field(
        "background_level", background_level,
        {"Radiance of the empty space behind the satellite, [0, 1]. Typical 0.02 (dark, never quite black; not lit).",
         "", "in [0, 1]"});
    v.field("star_count", star_count,
            {"Number of faint stars in the static background, [0, 100000]. Typical 20–60.", "", "in [0, 100000]"});
    v.field("star_max_radiance", star_max_radiance,
            {"Peak radiance of the brightest star, [0, 1]. Typical 0.2–0.4 (faint, below the body).", "", "in [0, 1]"});
    v.field("earth", earth,
            {"Draw the Earth (limb, atmosphere, ocean, land and clouds) behind the satellite.", "", ""});
    v.field("earth_radius", earth_radius,
            {"Radius of the Earth's disc in the image, as a multiple of the image width, [0.2, 100]. Typical 1.5–3.",
             "", "in [0.2, 100]"});
    v.field("earth_direction_deg", earth_direction_deg,
            {"Direction from the image centre toward the Earth's centre, degrees, counter-clockwise on screen from +x, "
             "finite. −90 = straight down.",
             "deg", "finite"});
    v.field(
        "earth_limb_offset", earth_limb_offset,
        {"Where the limb crosses the line from the image centre toward the Earth's centre: signed distance from the "
         "image centre, as a fraction of half the image height, [−2, 2]. 0 = through the centre (the Earth fills about "
         "half the frame), 1 = at the bottom edge; negative values put the image centre over the Earth.",
         "", "in [-2, 2]"});
    v.field("earth_radiance", earth_radiance,
            {"Radiance of the cloud-free ocean (land is twice as bright), [0, 1]. Typical 0.04–0.1: dark, as seen by a "
             "camera exposed for the satellite.",
             "", "in [0, 1]"});
    v.field("cloud_radiance", cloud_radiance,
            {"Radiance of thick cloud, [0, 1]; thin cloud is down to 0.65 of it. Typical 0.35–0.45: between the panels "
             "and the body, so the body stays brighter and the panels darker than any cloud.",
             "", "in [0, 1]"});
    v.field(
        "earth_illumination_exponent", earth_illumination_exponent,
        {"How much the Earth follows the illumination ramp: its gain is illumination^exponent, [0, 1]. 1 (the default) "
         "= lit like the satellite (one sun; the contrast between target and clouds keeps its sign, and the dark phase "
         "is dark all over), 0 = a constant sunlit Earth behind a satellite whose own lighting changes.",
         "", "in [0, 1]"});
    v.field("cloud_cover", cloud_cover,
            {"Fraction of the Earth's surface under cloud, [0, 1]. Typical 0.3–0.6.", "", "in [0, 1]"});
    v.field("cloud_scale_px", cloud_scale_px,
            {"Largest wavelength of the cloud texture, pixels, [4, 10000]. The texture has octaves down to 1/8 of it "
             "(mid-frequency structure at the target's size). Typical 100–200.",
             "px", "in [4, 10000]"});
    v.field("debris", debris,
            {"Draw a tumbling piece of debris (a broken panel fragment with a strut and a bracket, in the satellite's "
             "grey levels) between the Earth and the satellite.",
             "", ""});
    v.field("debris_length_px", debris_length_px,
            {"Length of the debris fragment, pixels at scale 1, [4, 1000]. Typical 30–45.", "px", "in [4, 1000]"});
    v.field("noise_sigma", noise_sigma,
            {"Standard deviation of the additive Gaussian sensor noise, grey levels (of 255), [0, 100]. Typical 2–5.",
             "grey levels", "in [0, 100]"});
    v.field("supersampling", supersampling,
            {"Samples per pixel side for anti-aliasing (n×n per pixel), [1, 8]. Typical 3.", "", "in [1, 8]"});
    v.field("path_amplitude_x", path_amplitude_x,
            {"Amplitude of the horizontal sinusoid of the body centre, as a fraction of half the image width, [0, 1]. "
             "Typical 0.5–0.6.",
             "", "in [0, 1]"});
    v.field("path_amplitude_y", path_amplitude_y,
            {"Amplitude of the vertical sinusoid as a fraction of half the image height, [0, 1]. Typical 0.5.", "",
             "in [0, 1]"});
    v.field("path_period_x_frames", path_period_x_frames,
            {"Period of the horizontal sinusoid, frames, [1, 1e6]. With the defaults at 640×480 the body centre moves "
             "5.4 px/frame on average (1.5–8); the ROI centre adds its orbit about the body centre.",
             "frames", "in [1, 1e6]"});
    v.field("path_period_y_frames", path_period_y_frames,
            {"Period of the vertical sinusoid, frames, [1, 1e6]. Typical 100–150.", "frames", "in [1, 1e6]"});
    v.field("path_phase_x_deg", path_phase_x_deg,
            {"Phase of the horizontal sinusoid at frame 1, degrees, finite.", "deg", "finite"});
    v.field("path_phase_y_deg", path_phase_y_deg,
            {"Phase of the vertical sinusoid at frame 1, degrees, finite. 90 starts at the bottom of the path.", "deg",
             "finite"});
    v.field("rotation_start_deg", rotation_start_deg, {"In-plane angle at frame 1, degrees, finite.", "deg", "finite"});
    v.field(
        "rotation_rate_deg_per_frame", rotation_rate_deg_per_frame,
        {"Spin rate, degrees per frame (counter-clockwise on screen), [-180, 180]. 4 gives 3.3 turns in 300 frames.",
         "deg/frame", "in [-180, 180]"});
    v.field("scale_start", scale_start,
            {"Scale at frame 1 (model pixels → image pixels), (0, 100]. Typical 1.", "", "in (0, 100]"});
    v.field("scale_end", scale_end,
            {"Scale at the last frame; in between the scale changes geometrically (constant ratio per frame), (0, "
             "100]. Equal to `scale_start` (the default) for constant size.",
             "", "in (0, 100]"});
    v.field("illumination_start", illumination_start,
            {"Illumination gain at frame 1, [0.01, 4]. Typical 0.2–0.3 (dark: the body is then grey level 45).", "",
             "in [0.01, 4]"});
    v.field("illumination_end", illumination_end,
            {"Illumination gain at the last frame, [0.01, 4]. Typical 1 (bright).", "", "in [0.01, 4]"});
    v.field(
        "illumination_exponent", illumination_exponent,
        {"Shape of the ramp: gain = start + (end − start)·u^exponent with u = 0…1 over the sequence, [0.1, 10]. 1 is "
         "linear; the default 2 stays dark longer and brightens quickly at the end (non-linear, as in the paper).",
         "", "in [0.1, 10]"});
    v.field("illumination_wave_amplitude", illumination_wave_amplitude,
            {"Relative amplitude of a flicker on top of the ramp, [0, 0.99]: the gain is multiplied by (1 + amplitude "
             "· w) with w a triangle wave in [−1, 1] that starts at 0 and rises first (exposure changes, sun glints, "
             "an auto-exposure that hunts). 0 (the default) = the ramp alone. The `illumination` condition uses 0.45 "
             "on a constant gain of 1: 0.55–1.45, so the body clips at grey level 255 on the bright phases.",
             "", "in [0, 0.99]"});
    v.field("illumination_wave_period_frames", illumination_wave_period_frames,
            {"Period of that triangle wave, frames, [2, 1e6]. Typical 50–200 (the `illumination` condition: 100).",
             "frames", "in [2, 1e6]"});
    v.field("exposure_fraction", exposure_fraction,
            {"Motion-blur length as a fraction of the frame-to-frame displacement (the shutter's share of the frame "
             "time), [0, 1]. 0 disables blur; the default 0.5 gives 1–4 px of blur.",
             "", "in [0, 1]"});
    v.field("camera_shake_blur_px", camera_shake_blur_px,
            {"Blur added to the satellite's motion blur, along its motion, px, [0, 200]: a camera that shakes or pans "
             "during the exposure smears the target by more than its frame-to-frame motion. The blur length is then "
             "exposure_fraction · displacement + this. 0 (the default) = motion blur only. Typical 5–20 px for "
             "hand-held or arm-mounted cameras at 640×480 (a 30°/s pan with a 65° field of view and a 1/30 s shutter: "
             "10 px). The Earth, the stars and the debris stay sharp.",
             "px", "in [0, 200]"});
    v.field("earth_drift_px_per_frame", earth_drift_px_per_frame,
            {"Speed at which the Earth's surface (its clouds) drifts along the limb, pixels per frame at the limb, "
             "[−100, 100]. The limb itself stays put. Typical 0.2–1.",
             "px/frame", "in [-100, 100]"});
    v.field(
        "debris_start_x", debris_start_x,
        {"Position of the debris at frame 1, as fractions of the image width and height, [0, 1].", "", "in [0, 1]"});
    v.field(
        "debris_start_y", debris_start_y,
        {"Position of the debris at frame 1, as fractions of the image width and height, [0, 1].", "", "in [0, 1]"});
    v.field("debris_direction_deg", debris_direction_deg,
            {"Direction of the debris' drift, degrees, counter-clockwise on screen from +x, finite.", "deg", "finite"});
    v.field("debris_speed_px_per_frame", debris_speed_px_per_frame,
            {"Speed of the debris' drift, pixels per frame, [0, 100]. Typical 0.2–0.6.", "px/frame", "in [0, 100]"});
    v.field(
        "debris_rate_deg_per_frame", debris_rate_deg_per_frame,
        {"Tumble rate of the debris, degrees per frame, [−180, 180]. Typical 1–3 (opposite to the satellite's spin).",
         "deg/frame", "in [-180, 180]"});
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

/// The piece of debris behind the satellite: where it is and how it is turned. Its size is
/// `SatelliteSceneParams::debris_length_px · scale`.
struct DebrisView {
  Point centre;            ///< centre of the fragment in the image, 0-based pixels
  double angle_rad = 0.0;  ///< in-plane angle, counter-clockwise on screen
  double scale = 1.0;      ///< model pixels → image pixels, > 0
};

/// Everything about one frame of the satellite scene that changes over time.
struct SatelliteView {
  /// Body centre = spin centre of the satellite in the image, 0-based pixels. Not the target centre: that is
  /// `satellite_roi_centre`, offset from here by `scale · R(angle) · (roi_offset_x_px, roi_offset_y_px)`.
  Point body_centre;
  double angle_rad = 0.0;       ///< in-plane angle, counter-clockwise on screen; not wrapped
  double scale = 1.0;           ///< model pixels → image pixels, > 0
  /// Gain on the satellite's, the debris' and the occluder's radiance, > 0; the Earth's gain is
  /// illumination^earth_illumination_exponent.
  double illumination = 1.0;
  double blur_px = 0.0;         ///< motion-blur length of the satellite in pixels, ≥ 0 (below 0.5: none)
  double blur_angle_rad = 0.0;  ///< direction of the blur (the direction of motion), on screen
  /// How far the Earth's surface has drifted along the limb, pixels at the limb (the Earth turns about its centre
  /// by earth_drift_px / radius). Ignored when the renderer has no Earth.
  double earth_drift_px = 0.0;
  std::optional<DebrisView> debris;      ///< the debris behind the satellite, if any
  std::optional<OccluderView> occluder;  ///< a plate in front of the satellite, if any
};

/// The target centre of a view: `body_centre + scale · R(angle) · (roi_offset_x_px, roi_offset_y_px)`.
Point satellite_roi_centre(const SatelliteSceneParams& params, const SatelliteView& view);

/// The ground-truth box of a view: the square of side `roi_px · scale` centred on `satellite_roi_centre`
/// (axis-aligned; it does not turn with the satellite).
Box satellite_roi(const SatelliteSceneParams& params, const SatelliteView& view);

/// The fraction of the ROI's area that is inside an image of `size` and not covered by `view.occluder`, in [0, 1]
/// (exact polygon clipping: 0 when the plate covers the ROI completely, 1 when nothing hides it). The debris is
/// behind the satellite and never hides it.
double satellite_visible_fraction(const SatelliteSceneParams& params, const SatelliteView& view, cv::Size size);

/// The view of frame `frame` (1-based) of a `frame_count`-frame batch scene in an image of `size`: body centre on
/// the Lissajous path, spin, geometric scale ramp, illumination ramp, the blur of the body's motion, the Earth's
/// drift and (when `params.debris`) the debris' straight drift and tumble. No occluder. Throws `Error` when
/// `frame` is outside [1, frame_count].
SatelliteView satellite_view_at(const SatelliteSceneParams& params, int frame, int frame_count, cv::Size size);

/// Renders satellite frames of one image size. Construction validates the parameters, draws the static star
/// field and the cloud texture's key from `seed` and fixes the Earth's geometry for `size`; `render` is then a pure
/// function of the view and the noise generator.
class SatelliteRenderer {
 public:
  /// Throws `Error` for invalid parameters or an image side below 1.
  SatelliteRenderer(const SatelliteSceneParams& params, cv::Size size, std::uint64_t seed);

  /// One 8-bit single-channel (grey) frame. Sensor noise is drawn from `noise`; everything else is deterministic.
  /// Order, back to front: space and stars, the Earth (hides the stars behind it), the debris, the satellite
  /// (motion-blurred), the occluder; sunlit layers are multiplied by the illumination gain; then noise, 8 bits.
  [[nodiscard]] cv::Mat render(const SatelliteView& view, cv::RNG& noise) const;

  [[nodiscard]] const SatelliteSceneParams& params() const { return params_; }
  [[nodiscard]] cv::Size size() const { return size_; }
  /// Centre of the Earth's disc in the image (usually far outside it), 0-based pixels, and its radius in pixels.
  /// Meaningful only when `params().earth`.
  [[nodiscard]] Point earth_centre() const { return earth_centre_; }
  [[nodiscard]] double earth_radius_px() const { return earth_radius_px_; }

 private:
  SatelliteSceneParams params_;
  cv::Size size_;
  cv::Mat background_;  // CV_32F radiance: background level plus stars
  std::uint64_t texture_key_ = 0;  // cloud and land texture of this seed
  Point earth_centre_;
  double earth_radius_px_ = 0.0;
  double cloud_threshold_ = 0.0;  // value of the cloud noise above which the surface is cloudy (from cloud_cover)
};

/// Convenience: one frame rendered by a fresh `SatelliteRenderer(params, size, seed)` with noise seeded from `seed`.
cv::Mat render_satellite(const SatelliteSceneParams& params, const SatelliteView& view, cv::Size size,
                         std::uint64_t seed);

/// Parameters of the `occlusion` scene: the satellite scene plus a plate that slides across the target and hides
/// the ROI completely from `occlusion_start_frame` to `occlusion_end_frame`.
///
/// The plate moves relative to the target (the ROI centre) at a constant speed along `occluder_direction_deg`,
/// passing the ROI centre half-way through the occlusion. Its length is chosen so that it covers the ROI (plus
/// `margin_px` on each side) for exactly those frames; before and after, the visible fraction goes 1 → 0 and 0 → 1.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params occlusion` prints them).
struct OcclusionSceneParams {
  SatelliteSceneParams satellite;  ///< the target, its motion and appearance
  int occlusion_start_frame = 120;
  int occlusion_end_frame = 150;
  double occluder_speed_px_per_frame = 4.0;
  double occluder_direction_deg = 0.0;
  double occluder_width_factor = 2.5;
  double margin_px = 2.0;
  double occluder_radiance = 0.22;

  void visit(FieldVisitor& v) {
    satellite.visit(v);
    v.field("occlusion_start_frame", occlusion_start_frame,
            {"First frame (1-based) of complete occlusion, ≥ 2. Default 120.", "",
             ">= 2 (the target must be visible in frame 1)"});
    v.field("occlusion_end_frame", occlusion_end_frame,
            {"Last frame (1-based) of complete occlusion, ≥ occlusion_start_frame, < the frame count. Default 150 (31 "
             "frames hidden).",
             "", ">= occlusion_start_frame"});
    v.field("occluder_speed_px_per_frame", occluder_speed_px_per_frame,
            {"Speed of the plate relative to the target, pixels per frame, [0.5, 100]. Typical 3–6. It sets how long "
             "the plate takes to slide over the ROI (ROI side / speed frames each way).",
             "px/frame", "in [0.5, 100]"});
    v.field("occluder_direction_deg", occluder_direction_deg,
            {"Direction of the plate's motion relative to the target, degrees, counter-clockwise on screen from +x, "
             "finite.",
             "deg", "finite"});
    v.field("occluder_width_factor", occluder_width_factor,
            {"Extent of the plate across its motion, as a multiple of the ROI's extent in that direction, [1, 20]. "
             "Typical 2–3.",
             "", "in [1, 20]"});
    v.field("margin_px", margin_px,
            {"Clearance between the ROI and the plate's edges during complete occlusion, pixels, [0, 100]. Keeps the "
             "plate's anti-aliased edge off the ROI. Typical 2.",
             "px", "in [0, 100]"});
    v.field("occluder_radiance", occluder_radiance,
            {"Mean radiance of the plate, [0, 1]. Typical 0.2–0.3 (a dark grey, textured plate).", "", "in [0, 1]"});
  }
  /// Throws `Error` naming the field, its value and the rule (including the satellite fields).
  void validate() const;
};

/// The view of frame `frame` of the occlusion scene: `satellite_view_at` plus the plate. Throws `Error` when the
/// occlusion does not end before the last frame (`occlusion_end_frame` ≥ `frame_count`).
SatelliteView occlusion_view_at(const OcclusionSceneParams& params, int frame, int frame_count, cv::Size size);

}  // namespace tmtrack
