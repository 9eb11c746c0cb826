#pragma once
/// @file
/// A pinhole camera above a flat ground plane: the geometry behind Mishra et al. 2013, Section III-A (template
/// resizing) and the `ground` synthetic scene. Derivation in docs/ground-plane.md.
///
/// The camera sits `height_m` above the ground, pitched down by `tilt_rad`, with focal length `focal_px` (pixels)
/// and principal point (`cx`, `cy`). World frame: X to the right, Y forward along the ground, Z up; the camera is
/// at (0, 0, height_m). A ground point at forward distance Y has optical-axis depth z = Y·cos θ + h·sin θ and
/// appears at image row v with
///     v − v_h = f·h / (z·cos θ),   v_h = cy − f·tan θ  (the horizon row),
/// so the image size of an object on the ground, f·S/z, is exactly proportional to (v − v_h): the row of its
/// ground contact point fixes its scale.

#include "tmtrack/core/box.hpp"

namespace tmtrack {

/// A 3-D point in the ground frame (metres): x right, y forward, z up.
struct GroundPoint {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

/// Pinhole camera above a flat ground plane.
struct GroundCamera {
  double height_m = 0.5;   ///< camera height above the ground, metres, > 0 (a small rover: 0.3–1.5)
  double tilt_rad = 0.2;   ///< downward pitch of the optical axis, radians, in [0, π/2)
  double focal_px = 500.0; ///< focal length in pixels, > 0
  double cx = 320.0;       ///< principal point, column (pixels)
  double cy = 240.0;       ///< principal point, row (pixels)

  /// Throws `Error` naming the field when a value is out of range.
  void validate() const;

  /// The image row of the horizon (points at infinite distance on the ground).
  [[nodiscard]] double horizon_row() const;
  /// Depth along the optical axis of a world point (metres); ≤ 0 means behind the camera.
  [[nodiscard]] double depth(const GroundPoint& p) const;
  /// Projects a world point to pixel coordinates (0-based, continuous). Requires depth(p) > 0.
  [[nodiscard]] Point project(const GroundPoint& p) const;
  /// The ground point seen at pixel `pixel` (ray–plane intersection). Requires the pixel to be below the horizon.
  [[nodiscard]] GroundPoint ground_point(const Point& pixel) const;
  /// Optical-axis depth of the ground point seen at image row `row` (below the horizon).
  [[nodiscard]] double depth_at_row(double row) const;
  /// The factor by which an object's image size changes when its ground contact point moves from image row
  /// `from_row` to `to_row`: (to_row − v_h) / (from_row − v_h). Mishra et al. 2013, Eq. (5)–(6), re-derived.
  [[nodiscard]] double scale_between_rows(double from_row, double to_row) const;
};

}  // namespace tmtrack
