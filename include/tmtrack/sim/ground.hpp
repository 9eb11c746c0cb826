#pragma once
/// @file
/// The `ground` synthetic scene: a rover camera over a flat textured ground plane and a red crate standing on the
/// ground (Mishra et al. 2013, Section III-A), so its image size follows the ground-plane geometry exactly. All
/// geometry goes through `tmtrack::GroundCamera`: object corners are projected with `project`, every pixel below the
/// horizon is inverse-mapped with `ground_point`, and rays toward the objects run from the camera centre through
/// that ground point. Details: docs/scenes.md.
///
/// Two ways to render: from the scene's fixed camera (at the world origin, looking along +y; the static background
/// is rendered once), or from a camera carried by a moving rover (`GroundPose`: every frame renders the ground
/// texture, discs and clutter boxes, which stay fixed in the world while the camera drives and turns).

#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include <opencv2/core.hpp>  // cv::Mat, cv::RNG

#include "tmtrack/camera/ground_plane.hpp"
#include "tmtrack/core/box.hpp"
#include "tmtrack/core/params.hpp"

namespace tmtrack {

/// Parameters of the ground scene. Lengths in metres on the ground frame of `GroundCamera` (x right, y forward,
/// z up, camera foot at the origin).
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params ground` prints them).
struct GroundSceneParams {
  // --- Camera ---
  double camera_height_m = 0.5;
  double camera_tilt_rad = 0.2;
  double focal_px = 500.0;

  // --- The target: a box standing on the ground, faces parallel to the ground axes ---
  double object_width_m = 0.30;
  double object_height_m = 0.30;
  double object_depth_m = 0.12;
  double distance_start_m = 2.0;
  double distance_far_m = 10.0;
  double distance_end_m = 3.0;
  double turn_at_fraction = 0.5;
  double lateral_offset_m = 0.0;
  double lateral_amplitude_m = 0.25;
  double lateral_period_frames = 150.0;

  // --- Clutter and sensor ---
  int clutter_box_count = 3;
  int clutter_patch_count = 14;
  double ground_contrast = 0.35;
  double noise_sigma = 2.0;
  int supersampling = 2;

  void visit(FieldVisitor& v) {
    v.field("camera_height_m", camera_height_m,
            {"Camera height above the ground, metres, (0, 10]. A small rover: 0.3–1.5.", "m", "in (0, 10]"});
    v.field("camera_tilt_rad", camera_tilt_rad,
            {"Downward pitch of the optical axis, radians, [0, 1.5]. Typical 0.1–0.4.", "rad", "in [0, 1.5]"});
    v.field(
        "focal_px", focal_px,
        {"Focal length in pixels *of a 640-pixel-wide image*, (0, 1e5]. An image of width W uses focal_px·W/640, so "
         "every size shows the same view (500 → 65.2° horizontal field of view). Principal point: the image centre.",
         "px", "in (0, 1e5]"});
    v.field("object_width_m", object_width_m,
            {"Width of the target (along x), metres, (0, 10]. Typical 0.2–0.5.", "m", "in (0, 10]"});
    v.field("object_height_m", object_height_m,
            {"Height of the target, metres, (0, camera_height_m): the whole object stays below the camera, hence below "
             "the horizon. Typical 0.2–0.4.",
             "m", "in (0, camera_height_m)"});
    v.field("object_depth_m", object_depth_m,
            {"Depth of the target (along y), metres, (0, 10]. Kept small by default (a crate seen face-on) so the box "
             "height follows the front face's scale law to within about 1 % over 2–10 m; a cube of depth 0.3 m "
             "deviates by up to 5 %.",
             "m", "in (0, 10]"});
    v.field(
        "distance_start_m", distance_start_m,
        {"Forward distance (y of the footprint centre) at frame 1, metres, [object_depth_m/2 + 0.05, 1000]. Typical 2.",
         "m", "in [object_depth_m/2 + 0.05, 1000]"});
    v.field("distance_far_m", distance_far_m,
            {"Forward distance at the turning point, metres, same range. Typical 10.", "m",
             "in [object_depth_m/2 + 0.05, 1000]"});
    v.field("distance_end_m", distance_end_m,
            {"Forward distance at the last frame, metres, same range. Typical 3.", "m",
             "in [object_depth_m/2 + 0.05, 1000]"});
    v.field("turn_at_fraction", turn_at_fraction,
            {"Where in the sequence the target turns back, as a fraction of the sequence, (0, 1]. Each leg is a "
             "half-cosine (smooth start and stop).",
             "", "in (0, 1]"});
    v.field("lateral_offset_m", lateral_offset_m,
            {"Mean lateral position (x of the footprint centre), metres, [-10, 10]. Typical 0.", "m", "in [-10, 10]"});
    v.field("lateral_amplitude_m", lateral_amplitude_m,
            {"Amplitude of a sinusoidal sideways sway, metres, [0, 10]. Typical 0.2–0.3.", "m", "in [0, 10]"});
    v.field("lateral_period_frames", lateral_period_frames,
            {"Period of the sway, frames, [1, 1e6]. Typical 100–200.", "frames", "in [1, 1e6]"});
    v.field("clutter_box_count", clutter_box_count,
            {"Static boxes standing beside the path: same size and texture as the target, other hues with the target's "
             "grey level (they fool grey correlation, not colour correlation), [0, 20]. Typical 3.",
             "", "in [0, 20]"});
    v.field("clutter_patch_count", clutter_patch_count,
            {"Flat coloured discs painted on the ground, [0, 200]. Typical 10–20.", "", "in [0, 200]"});
    v.field("ground_contrast", ground_contrast,
            {"Relative contrast of the ground texture, [0, 1]. Typical 0.3–0.4.", "", "in [0, 1]"});
    v.field("noise_sigma", noise_sigma,
            {"Standard deviation of the additive Gaussian sensor noise per channel, grey levels, [0, 100]. Typical 2.",
             "grey levels", "in [0, 100]"});
    v.field("supersampling", supersampling,
            {"Samples per pixel side for anti-aliasing, [1, 8]. Typical 2.", "", "in [1, 8]"});
  }
  /// Throws `Error` naming the field, its value and the rule when a value is out of range.
  void validate() const;
};

/// The camera of the ground scene for an image of `size`: height and tilt from `params`, focal length
/// `focal_px · size.width / 640`, principal point at the image centre (`width/2`, `height/2`).
GroundCamera ground_camera(const GroundSceneParams& params, cv::Size size);

/// Where the target stands in one frame: its footprint centre on the ground (world frame), metres, and how it is
/// turned.
struct GroundView {
  double x_m = 0.0;  ///< lateral position (right positive)
  double y_m = 2.0;  ///< forward distance from the camera foot (from the world origin for a moving camera)
  /// Turn of the target about its vertical axis, counter-clockwise, radians; 0 (the default, and the scene's
  /// sequence) keeps its faces parallel to the world axes, its front face toward −y.
  double yaw_rad = 0.0;
};

/// The pose of a camera carried by a rover on the ground plane, world frame: the camera's foot at (`x_m`, `y_m`),
/// metres, and `heading_rad`, the direction of the optical axis projected on the ground, measured from +x
/// counter-clockwise (radians, any finite value). The camera's height, tilt and focal length are the scene's. The
/// scene's fixed camera is the pose (0, 0, π/2); in the camera's own frame (that of `GroundCamera`) x points
/// right of the heading and y along it.
struct GroundPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = std::numbers::pi / 2.0;
};

/// A world point expressed in the frame of a camera at `pose` (x right, y forward, z up; `GroundCamera`'s frame).
GroundPoint to_camera_frame(const GroundPose& pose, const GroundPoint& world);
/// The inverse of `to_camera_frame`: a point in the camera's frame expressed in the world frame.
GroundPoint to_world_frame(const GroundPose& pose, const GroundPoint& camera);

/// What stands and lies on the ground besides the target, world frame, metres.
struct GroundLayout {
  /// A static clutter box of the target's size and texture, faces parallel to the world axes.
  struct Crate {
    double x_m = 0.0;  ///< footprint centre
    double y_m = 0.0;
    /// Hue, an index into green, blue, purple, teal, yellow-olive (taken modulo 5), its base colour scaled to the
    /// target's grey level.
    int hue = 0;
  };
  /// A flat coloured disc painted on the ground.
  struct Disc {
    double x_m = 0.0;       ///< centre
    double y_m = 0.0;
    double radius_m = 0.1;  ///< > 0
    cv::Vec3d bgr;          ///< colour, 0–255 per channel
  };
  std::vector<Crate> crates;
  std::vector<Disc> discs;
};

/// The scene's own layout for `seed`: `clutter_box_count` crates beside the target's path of `ground_view_at`, one
/// per distance band, alternating sides, and `clutter_patch_count` discs (docs/scenes.md).
GroundLayout ground_layout(const GroundSceneParams& params, std::uint64_t seed);

/// The target's position in frame `frame` (1-based) of a `frame_count`-frame sequence. Throws `Error` when `frame`
/// is outside [1, frame_count].
GroundView ground_view_at(const GroundSceneParams& params, int frame, int frame_count);

/// The ground-truth box: the axis-aligned bounding box of the target's 8 projected corners (exact for a box).
/// Its bottom edge is the image row of the front bottom edge, the ground contact row.
Box ground_object_box(const GroundSceneParams& params, const GroundView& view, cv::Size size);
/// The ground-truth box seen from a camera at `pose` (the bounding box of the projected corners). Throws `Error`
/// when a corner of the target is not in front of the camera (depth ≤ 0.01 m).
Box ground_object_box(const GroundSceneParams& params, const GroundView& view, cv::Size size,
                      const GroundPose& pose);

/// Renders ground-scene frames of one image size. Construction validates the parameters, takes the layout
/// (`ground_layout` from `seed` unless given) and renders the fixed camera's static background (sky, ground,
/// clutter) once; the renderer is then immutable, cheap to copy and safe to use from several threads.
class GroundRenderer {
 public:
  /// Throws `Error` for invalid parameters or an image side below 1.
  GroundRenderer(const GroundSceneParams& params, cv::Size size, std::uint64_t seed);
  /// With an explicit `layout` (e.g. clutter placed beside a rover's route). `seed` still chooses the ground
  /// texture. Throws `Error` for invalid parameters, an image side below 1 or a disc radius ≤ 0.
  GroundRenderer(const GroundSceneParams& params, cv::Size size, std::uint64_t seed, GroundLayout layout);

  /// One frame from the fixed camera: an 8-bit BGR image with the target at `view`, sensor noise drawn from
  /// `noise`.
  [[nodiscard]] cv::Mat render(const GroundView& view, cv::RNG& noise) const;
  /// One frame from a camera at `pose`: sky, ground, discs, crates and the target all rendered for this pose
  /// (nothing is cached), same sampling and noise as `render`. The target may be anywhere, also behind the camera
  /// or outside the view. Cost: about W·H·supersampling² texture samples, spread over OpenCV's threads.
  [[nodiscard]] cv::Mat render(const GroundPose& pose, const GroundView& view, cv::RNG& noise) const;

  /// The fraction of the target's projected area that is inside the image and not hidden behind a clutter box,
  /// in [0, 1] (counted on the renderer's sub-pixel samples), from the fixed camera.
  [[nodiscard]] double visible_fraction(const GroundView& view) const;
  /// The same from a camera at `pose`; 0 when the target is not entirely in front of the camera.
  [[nodiscard]] double visible_fraction(const GroundPose& pose, const GroundView& view) const;

  [[nodiscard]] const GroundSceneParams& params() const;
  [[nodiscard]] const GroundCamera& camera() const;
  [[nodiscard]] cv::Size size() const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace tmtrack
