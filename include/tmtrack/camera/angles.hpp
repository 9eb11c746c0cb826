#pragma once
/// @file
/// Pixel → bearing angles of the line of sight: azimuth (position angle) α and elevation (site angle) β, Cai et
/// al. 2015, Section 2.5, Eq. (17)–(18):
///     α = atan((u − u0)·dx / f),   β = atan((v − v0)·dy / f)
/// with (u0, v0) the principal point, dx, dy the pixel pitch and f the focal length. α > 0 when the target is right
/// of the optical axis, β > 0 when it is below it (image v grows downwards).
///
/// Pixel coordinates follow box.hpp (0-based, continuous: the image centre of a W×H image is (W/2, H/2)). An OpenCV
/// calibration uses OpenCV's convention (the centre of pixel 0 is at 0); `BearingCamera` converts by subtracting
/// 0.5 before undistorting.

#include <filesystem>

#include <opencv2/core/mat.hpp>

#include "tmtrack/core/box.hpp"
#include "tmtrack/core/params.hpp"

namespace tmtrack {

/// A camera described by its sensor (the paper's way, Cai et al. 2015, Section 4.3.2: dx = 6.35/1280 mm,
/// dy = 4.76/960 mm, f = 16 mm). Defaults are that camera.
/// Each field's meaning, unit and valid range are in `visit` (`tmtrack params camera` prints them).
struct SensorSpec {
  double sensor_width_mm = 6.35;
  double sensor_height_mm = 4.76;
  double focal_mm = 16.0;
  int width = 1280;
  int height = 960;
  double u0 = std::numeric_limits<double>::quiet_NaN();
  double v0 = std::numeric_limits<double>::quiet_NaN();

  void visit(FieldVisitor& v) {
    v.field("sensor_width_mm", sensor_width_mm,
            {"Sensor width, millimetres, > 0. The paper's 1/3.2\" CMOS: 6.35.", "mm", "> 0"});
    v.field("sensor_height_mm", sensor_height_mm, {"Sensor height, millimetres, > 0. The paper's: 4.76.", "mm", "> 0"});
    v.field("focal_mm", focal_mm, {"Focal length, millimetres, > 0. The paper's Computar M1614: 16.", "mm", "> 0"});
    v.field("width", width, {"Image width, pixels, ≥ 1. The paper's: 1280.", "px", ">= 1"});
    v.field("height", height, {"Image height, pixels, ≥ 1. The paper's: 960.", "px", ">= 1"});
    v.field("u0", u0,
            {"Principal point column, pixels (0-based, continuous); NaN (the default) = the image centre width/2.",
             "px", "finite or NaN (image centre)"});
    v.field("v0", v0,
            {"Principal point row, pixels; NaN (the default) = the image centre height/2.", "px",
             "finite or NaN (image centre)"});
  }
  /// Throws `Error` naming the field, its value and the rule.
  void validate() const;
};

/// Bearing of a line of sight, radians.
struct Bearing {
  double alpha = 0.0;  ///< azimuth (position angle), positive to the right of the optical axis
  double beta = 0.0;   ///< elevation (site angle), positive below the optical axis
};

/// Converts pixels to bearings (Cai et al. 2015, Eq. (17)–(18)) and back. Immutable after construction.
class BearingCamera {
 public:
  /// The pinhole camera of `spec` (no distortion): fx = f/dx, fy = f/dy in pixels with dx = width_mm/width.
  /// Throws `Error` when `spec` is invalid.
  static BearingCamera from_sensor(const SensorSpec& spec);

  /// A camera from an OpenCV calibration: 3×3 `camera_matrix` (OpenCV pixel convention) and
  /// `distortion_coefficients` (empty or 4, 5, 8, 12 or 14 values, as `cv::undistortPoints` takes). `size` is the
  /// image size. Throws `Error` for a malformed matrix.
  static BearingCamera from_calibration(const cv::Mat& camera_matrix, const cv::Mat& distortion, cv::Size size);

  /// Reads a camera file of either kind, in plain YAML (as `--config`; a `%YAML:1.0` first line is optional), or
  /// cv::FileStorage's XML or JSON:
  /// - a sensor description: `sensor_width_mm, sensor_height_mm, focal_mm, width, height` and optionally `u0, v0`;
  /// - an OpenCV calibration: `camera_matrix`, `distortion_coefficients` (optional) and `image_width`,
  ///   `image_height` (optional; default 2·cx+1 × 2·cy+1).
  /// Throws `Error` naming the path and the missing or bad key.
  static BearingCamera load(const std::filesystem::path& path);

  /// Writes an OpenCV calibration file (`camera_matrix`, `distortion_coefficients`, `image_width`, `image_height`)
  /// that `load` reads back. Throws `Error` when the file cannot be written.
  void save_calibration(const std::filesystem::path& path) const;

  /// The bearing of `pixel` (0-based, continuous): the point is undistorted first (cv::undistortPoints) when the
  /// camera has distortion, then α = atan(x_n), β = atan(y_n) of the normalised coordinates — Eq. (18), since
  /// x_n = (u − u0)·dx/f. Non-finite pixels give NaN angles.
  [[nodiscard]] Bearing bearing(const Point& pixel) const;

  /// The pixel at which a line of sight of bearing `b` appears (inverse of `bearing`, distortion applied with
  /// cv::projectPoints). Requires |α|, |β| < π/2.
  [[nodiscard]] Point pixel(const Bearing& b) const;

  /// Focal length in pixels along x (f/dx) and y (f/dy).
  [[nodiscard]] double fx() const { return fx_; }
  [[nodiscard]] double fy() const { return fy_; }
  /// Principal point in tmtrack's pixel convention.
  [[nodiscard]] Point principal_point() const { return {u0_, v0_}; }
  [[nodiscard]] cv::Size size() const { return size_; }
  [[nodiscard]] bool has_distortion() const { return !distortion_.empty(); }
  /// Half field of view, radians, ignoring distortion: atan(min(u0, W − u0)/fx) horizontally and likewise
  /// vertically — the largest |α| (|β|) at which a line of sight is inside the image on both sides.
  [[nodiscard]] double half_fov_x() const;
  [[nodiscard]] double half_fov_y() const;

 private:
  BearingCamera() = default;
  double fx_ = 1.0, fy_ = 1.0, u0_ = 0.0, v0_ = 0.0;
  cv::Size size_;
  cv::Mat distortion_;  // CV_64F row, empty = none
};

}  // namespace tmtrack
