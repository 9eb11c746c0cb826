#include "tmtrack/camera/ground_plane.hpp"

#include <cmath>
#include <numbers>

#include "tmtrack/core/params.hpp"

namespace tmtrack {

void GroundCamera::validate() const {
  require(std::isfinite(height_m) && height_m > 0.0, "ground_camera.height_m", height_m, "> 0");
  require(std::isfinite(tilt_rad) && tilt_rad >= 0.0 && tilt_rad < std::numbers::pi / 2, "ground_camera.tilt_rad",
          tilt_rad, "in [0, pi/2)");
  require(std::isfinite(focal_px) && focal_px > 0.0, "ground_camera.focal_px", focal_px, "> 0");
  require(std::isfinite(cx), "ground_camera.cx", cx, "finite");
  require(std::isfinite(cy), "ground_camera.cy", cy, "finite");
}

double GroundCamera::horizon_row() const { return cy - focal_px * std::tan(tilt_rad); }

double GroundCamera::depth(const GroundPoint& p) const {
  // Optical axis direction in the world: (0, cos θ, −sin θ). The camera is at (0, 0, h).
  return p.y * std::cos(tilt_rad) - (p.z - height_m) * std::sin(tilt_rad);
}

Point GroundCamera::project(const GroundPoint& p) const {
  const double c = std::cos(tilt_rad);
  const double s = std::sin(tilt_rad);
  const double dz = p.z - height_m;
  const double z_cam = p.y * c - dz * s;         // forward
  const double y_cam = -(p.y * s + dz * c);      // image down
  return {cx + focal_px * p.x / z_cam, cy + focal_px * y_cam / z_cam};
}

GroundPoint GroundCamera::ground_point(const Point& pixel) const {
  const double c = std::cos(tilt_rad);
  const double s = std::sin(tilt_rad);
  // Ray direction in camera coordinates (x right, y down, z forward), rotated into the world frame.
  const double xr = (pixel.x - cx) / focal_px;
  const double yr = (pixel.y - cy) / focal_px;
  const double dir_y = c - yr * s;    // forward component
  const double dir_z = -s - yr * c;   // up component (negative: going down)
  const double t = height_m / -dir_z; // reach z = 0
  return {t * xr, t * dir_y, 0.0};
}

double GroundCamera::depth_at_row(double row) const {
  return focal_px * height_m / ((row - horizon_row()) * std::cos(tilt_rad));
}

double GroundCamera::scale_between_rows(double from_row, double to_row) const {
  const double vh = horizon_row();
  return (to_row - vh) / (from_row - vh);
}

}  // namespace tmtrack
