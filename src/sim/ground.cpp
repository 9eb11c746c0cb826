#include "tmtrack/sim/ground.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>  // cv::parallel_for_

#include "sim/random.hpp"
#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kReferenceWidthPx = 640.0;  // the image width `focal_px` refers to

bool in_range(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// Colours are BGR, 0–255. The target is red-ish; clutter boxes take other hues scaled to the target's grey level.
const cv::Vec3d kTargetColour{45.0, 55.0, 190.0};
const std::array<cv::Vec3d, 5> kClutterHues{{
    {60.0, 170.0, 40.0},   // green
    {200.0, 110.0, 30.0},  // blue
    {170.0, 40.0, 150.0},  // purple
    {150.0, 140.0, 20.0},  // teal
    {40.0, 180.0, 190.0},  // yellow-olive
}};
const cv::Vec3d kGroundColour{95.0, 120.0, 140.0};
const cv::Vec3d kHazeColour{200.0, 195.0, 190.0};
const cv::Vec3d kSkyHorizon{225.0, 215.0, 205.0};
const cv::Vec3d kSkyZenith{200.0, 150.0, 100.0};
constexpr double kHazeDistanceM = 60.0;  // ground fades into haze with this e-folding distance
// Ground texture: value-noise octaves (wavelength in metres, weight), band-limited by the pixel footprint.
constexpr std::array<std::array<double, 2>, 5> kGroundOctaves{
    {{2.0, 0.35}, {0.5, 0.25}, {0.15, 0.20}, {0.05, 0.12}, {0.015, 0.08}}};
constexpr double kGroundTint = 0.06;          // relative hue variation of the ground (a second noise field)
// Box faces: mottling, a dark frame along the edges and a diagonal brace (a crate).
constexpr double kFaceNoiseM = 0.04;          // value-noise cell on the faces, metres
constexpr double kFaceNoiseContrast = 0.12;
constexpr double kFaceFrameM = 0.025;         // frame width, metres
constexpr double kFaceFrameFactor = 0.55;
constexpr double kFaceBraceWidth = 0.06;      // brace half-width, fraction of the face
constexpr double kFaceBraceFactor = 0.65;
// Lambert shading under a fixed sun (from the left, behind the camera, above), plus ambient light.
constexpr double kAmbient = 0.40;
constexpr double kDiffuse = 0.60;
constexpr std::array<double, 3> kSun{-0.45, -0.6, 0.66};  // direction toward the sun, world frame (x, y, z)
// Clutter placement.
constexpr double kClutterClearanceM = 0.5;    // between the target's lateral range and a clutter box
constexpr double kClutterSpreadM = 1.0;       // clutter boxes stand within this band beyond the clearance
constexpr double kClutterSpacingM = 0.3;      // minimum gap between two clutter boxes
constexpr double kPatchSpreadM = 3.5;         // discs lie within ±this of the path's mean lateral position
constexpr double kPatchMinRadiusM = 0.08;
constexpr double kPatchMaxRadiusM = 0.30;
constexpr std::uint64_t kFaceKey = 0xC0A7E5ULL;    // fixed: the crate's texture is the same for every seed
constexpr std::uint64_t kGroundKey = 0x6D0D5ULL;   // mixed with the seed: the ground differs per seed
constexpr std::uint64_t kTintKey = 0x7147ULL;
constexpr double kMinDepthM = 0.01;
constexpr double kPatchCellM = 1.0;       // disc grid cell, metres (larger when the discs spread wide)
constexpr double kMaxPatchCells = 256.0;  // at most this many cells along a side  // a corner nearer the camera plane than this cannot be projected

double luma(const cv::Vec3d& bgr) { return 0.114 * bgr[0] + 0.587 * bgr[1] + 0.299 * bgr[2]; }

cv::Vec3d hsv_to_bgr(double hue_deg, double sat, double val) {
  const double c = val * sat;
  const double h = std::fmod(hue_deg, 360.0) / 60.0;
  const double x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0));
  // Channel values (r, g, b) before adding m, by sextant of the hue circle.
  const std::array<std::array<double, 3>, 6> sextants{
      {{c, x, 0}, {x, c, 0}, {0, c, x}, {0, x, c}, {x, 0, c}, {c, 0, x}}};
  const auto& rgb = sextants[static_cast<std::size_t>(std::clamp(static_cast<int>(h), 0, 5))];
  const double r = rgb[0], g = rgb[1], b = rgb[2];
  const double m = val - c;
  return {255.0 * (b + m), 255.0 * (g + m), 255.0 * (r + m)};
}

struct Solid {
  double x0, x1, y0, y1, height;
  cv::Vec3d colour;
  double yaw = 0.0;  // turned by this about its footprint centre, counter-clockwise, radians (0: axis-aligned)
};

// A world point in the local frame of a turned solid (where it is axis-aligned), or back (`sign` −1 / +1).
std::array<double, 3> turn_about_centre(const Solid& s, const std::array<double, 3>& p, double sign) {
  const double c = std::cos(s.yaw), n = sign * std::sin(s.yaw);
  const double cx = (s.x0 + s.x1) / 2.0, cy = (s.y0 + s.y1) / 2.0;
  const double dx = p[0] - cx, dy = p[1] - cy;
  return {cx + dx * c - dy * n, cy + dx * n + dy * c, p[2]};
}

struct Patch {
  double x, y, radius;
  cv::Vec3d colour;
};

enum class Face { front, back, left, right, top };

struct Hit {
  double t = kInf;  // ray parameter: camera = 0, ground point behind the pixel = 1
  cv::Vec3d colour;
};

Solid target_solid(const GroundSceneParams& p, const GroundView& view) {
  return {view.x_m - p.object_width_m / 2.0, view.x_m + p.object_width_m / 2.0, view.y_m - p.object_depth_m / 2.0,
          view.y_m + p.object_depth_m / 2.0, p.object_height_m, kTargetColour, view.yaw_rad};
}

std::array<GroundPoint, 8> corners(const Solid& s) {
  std::array<GroundPoint, 8> c{{{s.x0, s.y0, 0.0}, {s.x1, s.y0, 0.0}, {s.x0, s.y1, 0.0}, {s.x1, s.y1, 0.0},
                                {s.x0, s.y0, s.height}, {s.x1, s.y0, s.height}, {s.x0, s.y1, s.height},
                                {s.x1, s.y1, s.height}}};
  if (s.yaw != 0.0) {
    for (GroundPoint& g : c) {
      const std::array<double, 3> w = turn_about_centre(s, {g.x, g.y, g.z}, 1.0);
      g = {w[0], w[1], w[2]};
    }
  }
  return c;
}

Box projected_box(const GroundCamera& cam, const Solid& s) {
  double minx = kInf, miny = kInf, maxx = -kInf, maxy = -kInf;
  for (const GroundPoint& g : corners(s)) {
    const Point p = cam.project(g);
    minx = std::min(minx, p.x);
    maxx = std::max(maxx, p.x);
    miny = std::min(miny, p.y);
    maxy = std::max(maxy, p.y);
  }
  return {minx, miny, maxx - minx, maxy - miny};
}

// `sun`: the direction toward the sun in the solid's own (axis-aligned) frame.
double shade(Face face, const std::array<double, 3>& sun) {
  const double norm = std::hypot(sun[0], sun[1], sun[2]);
  double n_dot_l = 0.0;
  switch (face) {
    case Face::front: n_dot_l = -sun[1]; break;
    case Face::back: n_dot_l = sun[1]; break;
    case Face::left: n_dot_l = -sun[0]; break;
    case Face::right: n_dot_l = sun[0]; break;
    case Face::top: n_dot_l = sun[2]; break;
  }
  return kAmbient + kDiffuse * std::max(0.0, n_dot_l / norm);
}

// Texture factor of a face at (u, w) metres within a face of size (fu, fw).
double face_pattern(Face face, double u, double w, double fu, double fw) {
  double f = 1.0 + kFaceNoiseContrast * sim::value_noise(u / kFaceNoiseM, w / kFaceNoiseM,
                                                         kFaceKey + static_cast<std::uint64_t>(face));
  if (face != Face::top && std::abs(u / fu - w / fw) < kFaceBraceWidth) f *= kFaceBraceFactor;
  if (std::min({u, fu - u, w, fw - w}) < kFaceFrameM) f *= kFaceFrameFactor;
  return f;
}

// A ray from the camera centre `o` (world frame) toward the ground point `g` seen at a pixel below the horizon.
struct Ray {
  std::array<double, 3> o;
  GroundPoint g;
};

// The ray of the fixed camera (at (0, 0, h)) through `pixel`, when the pixel is below the horizon.
bool fixed_ray(const GroundCamera& cam, const Point& pixel, Ray& ray) {
  if (pixel.y <= cam.horizon_row() + 1e-9) return false;
  ray = {{0.0, 0.0, cam.height_m}, cam.ground_point(pixel)};
  return true;
}

// The ray against box `s` (slab method). Returns false when it misses.
bool cast_ray(const Ray& ray, const Solid& s, Hit& hit) {
  // A turned solid: the ray and the sun in its local frame, where it is axis-aligned (t is unchanged).
  const bool turned = s.yaw != 0.0;
  const std::array<double, 3> o = turned ? turn_about_centre(s, ray.o, -1.0) : ray.o;
  std::array<double, 3> d{ray.g.x - ray.o[0], ray.g.y - ray.o[1], -ray.o[2]};
  std::array<double, 3> sun = kSun;
  if (turned) {
    const double c = std::cos(s.yaw), n = std::sin(s.yaw);
    d = {d[0] * c + d[1] * n, -d[0] * n + d[1] * c, d[2]};
    sun = {kSun[0] * c + kSun[1] * n, -kSun[0] * n + kSun[1] * c, kSun[2]};
  }
  const std::array<double, 3> lo{s.x0, s.y0, 0.0};
  const std::array<double, 3> hi{s.x1, s.y1, s.height};
  double t_enter = -kInf, t_exit = kInf;
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double t1 = (lo[a] - o[a]) / d[a];
    double t2 = (hi[a] - o[a]) / d[a];
    if (t1 > t2) std::swap(t1, t2);
    if (t1 > t_enter) {
      t_enter = t1;
      axis = a;
    }
    t_exit = std::min(t_exit, t2);
  }
  if (axis < 0 || t_enter > t_exit || t_enter <= 0.0) return false;
  const double px = o[0] + t_enter * d[0];
  const double py = o[1] + t_enter * d[1];
  const double pz = o[2] + t_enter * d[2];
  Face face = Face::top;
  double u = 0, w = 0, fu = 1, fw = 1;
  if (axis == 0) {
    face = d[0] > 0 ? Face::left : Face::right;
    u = d[0] > 0 ? py - s.y0 : s.y1 - py;
    w = pz;
    fu = s.y1 - s.y0;
    fw = s.height;
  } else if (axis == 1) {
    face = d[1] > 0 ? Face::front : Face::back;
    u = d[1] > 0 ? px - s.x0 : s.x1 - px;
    w = pz;
    fu = s.x1 - s.x0;
    fw = s.height;
  } else {
    face = Face::top;  // seen from above: the camera is higher than every box
    u = px - s.x0;
    w = py - s.y0;
    fu = s.x1 - s.x0;
    fw = s.y1 - s.y0;
  }
  hit.t = t_enter;
  hit.colour = s.colour * (shade(face, sun) * face_pattern(face, u, w, fu, fw));
  return true;
}

// Integer pixel bounds [x0, x1) × [y0, y1) covering a box.
cv::Rect pixel_bounds(const Box& b) {
  const int x0 = static_cast<int>(std::floor(b.x));
  const int y0 = static_cast<int>(std::floor(b.y));
  const int x1 = static_cast<int>(std::ceil(b.x + b.width));
  const int y1 = static_cast<int>(std::ceil(b.y + b.height));
  return {x0, y0, std::max(1, x1 - x0), std::max(1, y1 - y0)};
}

// A point of the camera frame at `pose` in the world frame, with c = cos θ, s = sin θ of the heading.
GroundPoint rotate_to_world(const GroundPose& pose, double c, double s, const GroundPoint& p) {
  return {pose.x_m + p.x * s + p.y * c, pose.y_m - p.x * c + p.y * s, p.z};
}

// The ground seen by one row of sub-pixel samples of a camera (its own frame): the ground point at column u is
// ((u − cx)·x_per_px, forward_m). Exact, since a pixel row's ray meets the ground at one forward distance.
struct SampleRow {
  double forward_m = kInf;  // inf above the horizon
  double x_per_px = 0.0;
};

// How one frame sees the world: the camera at a pose, and the pixel bounds of each clutter box in its image.
struct Viewpoint {
  const GroundCamera* camera = nullptr;
  /// The scene's fixed camera: the world frame is the camera's frame, used as is (no rotation, bit-exact).
  bool fixed = true;
  GroundPose pose;
  std::vector<cv::Rect> crate_bounds;
  // Moving camera only: cos and sin of the heading, and the sample rows (index: row · supersampling + sub-row).
  double cos_heading = 0.0, sin_heading = 1.0;
  const std::vector<SampleRow>* rows = nullptr;
  int supersampling = 1;

  // The ray through `pixel` and the ground point's forward distance in the camera frame; false above the horizon.
  bool ray(const Point& pixel, Ray& r, double& forward_m) const {
    if (fixed) {
      if (!fixed_ray(*camera, pixel, r)) return false;
      forward_m = r.g.y;
      return true;
    }
    const auto index = static_cast<long>(std::floor(pixel.y * supersampling));
    if (index < 0 || index >= static_cast<long>(rows->size())) return false;
    const SampleRow& row = (*rows)[static_cast<std::size_t>(index)];
    if (!std::isfinite(row.forward_m)) return false;
    const GroundPoint g{(pixel.x - camera->cx) * row.x_per_px, row.forward_m, 0.0};
    r = {{pose.x_m, pose.y_m, camera->height_m}, rotate_to_world(pose, cos_heading, sin_heading, g)};
    forward_m = g.y;
    return true;
  }
};

// The projected box of `s` seen from `pose`, or nothing when a corner is not in front of the camera. `any_in_front`
// says whether at least one corner is.
std::optional<Box> projected_box_at(const GroundCamera& cam, const GroundPose& pose, const Solid& s,
                                    bool& any_in_front) {
  double minx = kInf, miny = kInf, maxx = -kInf, maxy = -kInf;
  bool all_in_front = true;
  any_in_front = false;
  for (const GroundPoint& g : corners(s)) {
    const GroundPoint c = to_camera_frame(pose, g);
    if (cam.depth(c) <= kMinDepthM) {
      all_in_front = false;
      continue;
    }
    any_in_front = true;
    const Point p = cam.project(c);
    minx = std::min(minx, p.x);
    maxx = std::max(maxx, p.x);
    miny = std::min(miny, p.y);
    maxy = std::max(maxy, p.y);
  }
  if (!all_in_front) return std::nullopt;
  return Box{minx, miny, maxx - minx, maxy - miny};
}

// Pixels that may show `s` from `pose`: its projected bounds; the whole image when it straddles the camera plane;
// none when it is entirely behind.
cv::Rect pose_bounds(const GroundCamera& cam, const GroundPose& pose, const Solid& s, cv::Size size) {
  bool any_in_front = false;
  const std::optional<Box> b = projected_box_at(cam, pose, s, any_in_front);
  if (b) return pixel_bounds(*b);
  return any_in_front ? cv::Rect({0, 0}, size) : cv::Rect();
}

}  // namespace

GroundPoint to_camera_frame(const GroundPose& pose, const GroundPoint& world) {
  const double c = std::cos(pose.heading_rad), s = std::sin(pose.heading_rad);
  const double dx = world.x - pose.x_m, dy = world.y - pose.y_m;
  // Forward = (cos θ, sin θ); right = (sin θ, −cos θ).
  return {dx * s - dy * c, dx * c + dy * s, world.z};
}

GroundPoint to_world_frame(const GroundPose& pose, const GroundPoint& camera) {
  return rotate_to_world(pose, std::cos(pose.heading_rad), std::sin(pose.heading_rad), camera);
}

struct GroundRenderer::Impl {
  GroundSceneParams params;
  cv::Size size;
  GroundCamera camera;
  double horizon = 0.0;  // camera.horizon_row()
  std::uint64_t seed = 0;
  std::vector<Solid> boxes;
  std::vector<Patch> patches;
  // The discs by cell of a square grid (cell side `patch_cell_m`, origin `patch_origin`), in list order: a ground
  // point only tests the discs that overlap its cell.
  std::vector<std::vector<std::size_t>> patch_cells;
  double patch_cell_m = 1.0;
  Point patch_origin{0.0, 0.0};
  int patch_columns = 0, patch_rows = 0;
  std::uint64_t ground_key = 0, tint_key = 0;  // value-noise keys of the ground texture and tint
  std::vector<SampleRow> sample_rows;           // for moving cameras (see SampleRow)
  Viewpoint fixed_view;  // the fixed camera, with the crates' bounds
  cv::Mat background;    // CV_32FC3, 0–255: the fixed camera's static background

  // The ground's colour at world point `g`, `forward_m` ahead of the camera, for a pixel footprint of `footprint` m.
  cv::Vec3d ground_colour(const GroundPoint& g, double forward_m, double footprint) const;
  cv::Vec3d sky_colour(double row) const;
  // The nearest clutter box hit by `ray` (t = inf when none); `x`, `y` is the integer pixel.
  Hit nearest_clutter(const Viewpoint& view, const Ray& ray, int x, int y) const;
  // One background sample (sky, ground or clutter) at `pixel` of integer pixel (x, y).
  cv::Vec3d background_sample(const Viewpoint& view, const Point& pixel, int x, int y, double footprint) const;
  // Ground distance covered by one pixel row at row y (the texture is band-limited to it); inf above the horizon.
  double row_footprint(int y) const;
  // The background (sky, ground, clutter) of rows [y0, y1) into `image` (CV_32FC3).
  void draw_background(const Viewpoint& view, int y0, int y1, cv::Mat& image) const;
  // Visible fraction of the target, and (when `image` is given) the target drawn into it.
  double draw_target(const Viewpoint& view, const GroundView& target_view, cv::Mat* image) const;
  Viewpoint viewpoint(const GroundPose& pose) const;
  cv::Mat finish(cv::Mat image, cv::RNG& noise) const;
};

void GroundSceneParams::validate() const {
  require(in_range(camera_height_m, 0.0, 10.0) && camera_height_m > 0.0, "ground.camera_height_m", camera_height_m,
          "in (0, 10]");
  require(in_range(camera_tilt_rad, 0.0, 1.5), "ground.camera_tilt_rad", camera_tilt_rad, "in [0, 1.5]");
  require(in_range(focal_px, 0.0, 1e5) && focal_px > 0.0, "ground.focal_px", focal_px, "in (0, 1e5]");
  require(in_range(object_width_m, 0.0, 10.0) && object_width_m > 0.0, "ground.object_width_m", object_width_m,
          "in (0, 10]");
  require(std::isfinite(object_height_m) && object_height_m > 0.0 && object_height_m < camera_height_m,
          "ground.object_height_m", object_height_m,
          "in (0, camera_height_m = " + std::to_string(camera_height_m) + ") so the object stays below the horizon");
  require(in_range(object_depth_m, 0.0, 10.0) && object_depth_m > 0.0, "ground.object_depth_m", object_depth_m,
          "in (0, 10]");
  const double nearest = object_depth_m / 2.0 + 0.05;
  const std::string distance_rule = "in [object_depth_m/2 + 0.05 = " + std::to_string(nearest) + ", 1000]";
  require(in_range(distance_start_m, nearest, 1000.0), "ground.distance_start_m", distance_start_m, distance_rule);
  require(in_range(distance_far_m, nearest, 1000.0), "ground.distance_far_m", distance_far_m, distance_rule);
  require(in_range(distance_end_m, nearest, 1000.0), "ground.distance_end_m", distance_end_m, distance_rule);
  require(in_range(turn_at_fraction, 0.0, 1.0) && turn_at_fraction > 0.0, "ground.turn_at_fraction",
          turn_at_fraction, "in (0, 1]");
  require(in_range(lateral_offset_m, -10.0, 10.0), "ground.lateral_offset_m", lateral_offset_m, "in [-10, 10]");
  require(in_range(lateral_amplitude_m, 0.0, 10.0), "ground.lateral_amplitude_m", lateral_amplitude_m,
          "in [0, 10]");
  require(in_range(lateral_period_frames, 1.0, 1e6), "ground.lateral_period_frames", lateral_period_frames,
          "in [1, 1e6]");
  require(clutter_box_count >= 0 && clutter_box_count <= 20, "ground.clutter_box_count", clutter_box_count,
          "in [0, 20]");
  require(clutter_patch_count >= 0 && clutter_patch_count <= 200, "ground.clutter_patch_count",
          clutter_patch_count, "in [0, 200]");
  require(in_range(ground_contrast, 0.0, 1.0), "ground.ground_contrast", ground_contrast, "in [0, 1]");
  require(in_range(noise_sigma, 0.0, 100.0), "ground.noise_sigma", noise_sigma, "in [0, 100]");
  require(supersampling >= 1 && supersampling <= 8, "ground.supersampling", supersampling, "in [1, 8]");
}

GroundCamera ground_camera(const GroundSceneParams& params, cv::Size size) {
  GroundCamera cam;
  cam.height_m = params.camera_height_m;
  cam.tilt_rad = params.camera_tilt_rad;
  cam.focal_px = params.focal_px * size.width / kReferenceWidthPx;
  cam.cx = size.width / 2.0;
  cam.cy = size.height / 2.0;
  return cam;
}

GroundView ground_view_at(const GroundSceneParams& p, int frame, int frame_count) {
  if (frame_count < 1 || frame < 1 || frame > frame_count) {
    throw Error("ground: frame " + std::to_string(frame) + " is outside [1, " + std::to_string(frame_count) + "]");
  }
  const double t = frame - 1;
  const double u = frame_count > 1 ? t / (frame_count - 1) : 0.0;
  const double turn = p.turn_at_fraction;
  GroundView view;
  if (u <= turn) {
    view.y_m = p.distance_start_m + (p.distance_far_m - p.distance_start_m) * (1.0 - std::cos(kPi * u / turn)) / 2.0;
  } else {
    const double v = (u - turn) / (1.0 - turn);
    view.y_m = p.distance_far_m + (p.distance_end_m - p.distance_far_m) * (1.0 - std::cos(kPi * v)) / 2.0;
  }
  view.x_m = p.lateral_offset_m + p.lateral_amplitude_m * std::sin(2.0 * kPi * t / p.lateral_period_frames);
  return view;
}

Box ground_object_box(const GroundSceneParams& params, const GroundView& view, cv::Size size) {
  return projected_box(ground_camera(params, size), target_solid(params, view));
}

Box ground_object_box(const GroundSceneParams& params, const GroundView& view, cv::Size size,
                      const GroundPose& pose) {
  bool any_in_front = false;
  const std::optional<Box> b =
      projected_box_at(ground_camera(params, size), pose, target_solid(params, view), any_in_front);
  if (!b) {
    throw Error("ground: the target at (" + std::to_string(view.x_m) + ", " + std::to_string(view.y_m) +
                ") m is not in front of the camera at (" + std::to_string(pose.x_m) + ", " +
                std::to_string(pose.y_m) + ") m, heading " + std::to_string(pose.heading_rad) +
                " rad: check visible_fraction before asking for its box");
  }
  return *b;
}

GroundLayout ground_layout(const GroundSceneParams& params, std::uint64_t seed) {
  params.validate();
  GroundLayout layout;
  cv::RNG rng = sim::make_rng(seed, sim::kClutter);
  const double near_m = std::min({params.distance_start_m, params.distance_far_m, params.distance_end_m});
  const double far_m = std::max({params.distance_start_m, params.distance_far_m, params.distance_end_m});
  const double clearance = params.lateral_amplitude_m + params.object_width_m + kClutterClearanceM;
  // Boxes: one per distance band between the nearest and farthest target distance (so they appear at several
  // scales), alternating sides, at least kClutterSpacingM apart.
  const double side0 = rng.uniform(0, 2) == 0 ? -1.0 : 1.0;
  std::vector<Solid> placed;
  for (int i = 0, attempts = 0; i < params.clutter_box_count && attempts < 1000; ++attempts) {
    const double side = i % 2 == 0 ? side0 : -side0;
    const double cx = params.lateral_offset_m + side * (clearance + rng.uniform(0.0, kClutterSpreadM));
    const double band = (far_m - near_m + 2.0) / params.clutter_box_count;
    const double cy = near_m + 0.5 + band * (i + rng.uniform(0.0, 1.0));
    Solid s{cx - params.object_width_m / 2.0, cx + params.object_width_m / 2.0, cy - params.object_depth_m / 2.0,
            cy + params.object_depth_m / 2.0, params.object_height_m, {}};
    bool apart = true;
    for (const Solid& o : placed) {
      apart = apart && (s.x0 > o.x1 + kClutterSpacingM || o.x0 > s.x1 + kClutterSpacingM ||
                        s.y0 > o.y1 + kClutterSpacingM || o.y0 > s.y1 + kClutterSpacingM);
    }
    if (!apart) continue;
    placed.push_back(s);
    layout.crates.push_back({cx, cy, i});
    ++i;
  }
  for (int i = 0; i < params.clutter_patch_count; ++i) {
    GroundLayout::Disc disc;
    disc.x_m = params.lateral_offset_m + rng.uniform(-kPatchSpreadM, kPatchSpreadM);
    disc.y_m = rng.uniform(1.0, far_m + 5.0);
    disc.radius_m = rng.uniform(kPatchMinRadiusM, kPatchMaxRadiusM);
    disc.bgr = hsv_to_bgr(rng.uniform(0.0, 360.0), rng.uniform(0.5, 0.9), rng.uniform(0.45, 0.8));
    layout.discs.push_back(disc);
  }
  return layout;
}

cv::Vec3d GroundRenderer::Impl::ground_colour(const GroundPoint& g, double forward_m, double footprint) const {
  const double cell_x = std::floor((g.x - patch_origin.x) / patch_cell_m);
  const double cell_y = std::floor((g.y - patch_origin.y) / patch_cell_m);
  if (cell_x >= 0 && cell_x < patch_columns && cell_y >= 0 && cell_y < patch_rows) {
    const auto cell = static_cast<std::size_t>(cell_y) * static_cast<std::size_t>(patch_columns) +
                      static_cast<std::size_t>(cell_x);
    for (const std::size_t i : patch_cells[cell]) {
      const Patch& patch = patches[i];
      const double dx = g.x - patch.x;
      const double dy = g.y - patch.y;
      if (dx * dx + dy * dy <= patch.radius * patch.radius) return patch.colour;
    }
  }
  const std::uint64_t key = ground_key;
  double n = 0.0;
  for (const auto& [wavelength, weight] : kGroundOctaves) {
    const double band = std::clamp((wavelength / footprint - 2.0) / 2.0, 0.0, 1.0);
    if (band > 0.0) n += weight * band * sim::value_noise(g.x / wavelength, g.y / wavelength, key);
  }
  const double tint = kGroundTint * sim::value_noise(g.x / 1.0, g.y / 1.0, tint_key);
  cv::Vec3d c = kGroundColour * (1.0 + params.ground_contrast * n);
  c[0] *= 1.0 - tint;
  c[2] *= 1.0 + tint;
  const double haze = 1.0 - std::exp(-forward_m / kHazeDistanceM);
  return c * (1.0 - haze) + kHazeColour * haze;
}

cv::Vec3d GroundRenderer::Impl::sky_colour(double row) const {
  const double vh = horizon;
  const double t = vh > 0.0 ? std::clamp((vh - row) / vh, 0.0, 1.0) : 1.0;
  return kSkyHorizon * (1.0 - t) + kSkyZenith * t;
}

Hit GroundRenderer::Impl::nearest_clutter(const Viewpoint& view, const Ray& ray, int x, int y) const {
  Hit best;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!view.crate_bounds[i].contains(cv::Point(x, y))) continue;
    Hit h;
    if (cast_ray(ray, boxes[i], h) && h.t < best.t) best = h;
  }
  return best;
}

cv::Vec3d GroundRenderer::Impl::background_sample(const Viewpoint& view, const Point& pixel, int x, int y,
                                                  double footprint) const {
  Ray ray;
  double forward_m = 0.0;
  if (!view.ray(pixel, ray, forward_m)) return sky_colour(pixel.y);
  const Hit h = nearest_clutter(view, ray, x, y);
  if (std::isfinite(h.t)) return h.colour;
  if (pixel.y <= horizon + 1e-6) return sky_colour(pixel.y);
  return ground_colour(ray.g, forward_m, footprint);
}

double GroundRenderer::Impl::row_footprint(int y) const {
  if (y <= horizon) return kInf;
  const double gx = camera.cx;
  return std::abs(camera.ground_point({gx, y + 1.0}).y - camera.ground_point({gx, y + 0.0}).y);
}

void GroundRenderer::Impl::draw_background(const Viewpoint& view, int y0, int y1, cv::Mat& image) const {
  const int ss = params.supersampling;
  const double inv_samples = 1.0 / (ss * ss);
  for (int y = y0; y < y1; ++y) {
    const double footprint = row_footprint(y);
    cv::Vec3f* row = image.ptr<cv::Vec3f>(y);
    for (int x = 0; x < size.width; ++x) {
      cv::Vec3d sum(0.0, 0.0, 0.0);
      for (int j = 0; j < ss; ++j) {
        for (int i = 0; i < ss; ++i) {
          sum += background_sample(view, {x + (i + 0.5) / ss, y + (j + 0.5) / ss}, x, y, footprint);
        }
      }
      for (int c = 0; c < 3; ++c) row[x][c] = static_cast<float>(sum[c] * inv_samples);
    }
  }
}

double GroundRenderer::Impl::draw_target(const Viewpoint& view, const GroundView& target_view,
                                         cv::Mat* image) const {
  const Solid target = target_solid(params, target_view);
  const cv::Rect bounds = view.fixed ? pixel_bounds(projected_box(camera, target))
                                     : pose_bounds(camera, view.pose, target, size);
  const int ss = params.supersampling;
  const double inv_samples = 1.0 / (ss * ss);
  long long covered = 0;
  long long visible = 0;
  for (int y = bounds.y; y < bounds.y + bounds.height; ++y) {
    const bool row_inside = y >= 0 && y < size.height;
    for (int x = bounds.x; x < bounds.x + bounds.width; ++x) {
      const bool inside = row_inside && x >= 0 && x < size.width;
      cv::Vec3d sum(0.0, 0.0, 0.0);
      int shown = 0;
      for (int j = 0; j < ss; ++j) {
        for (int i = 0; i < ss; ++i) {
          const Point pixel{x + (i + 0.5) / ss, y + (j + 0.5) / ss};
          Ray ray;
          double forward_m = 0.0;
          Hit h;
          if (!view.ray(pixel, ray, forward_m) || !cast_ray(ray, target, h)) continue;
          ++covered;
          if (!inside) continue;
          if (nearest_clutter(view, ray, x, y).t < h.t) continue;
          ++visible;
          ++shown;
          sum += h.colour;
        }
      }
      if (image != nullptr && shown > 0) {
        cv::Vec3f& out = image->at<cv::Vec3f>(y, x);
        const double keep = 1.0 - shown * inv_samples;
        for (int c = 0; c < 3; ++c) out[c] = static_cast<float>(out[c] * keep + sum[c] * inv_samples);
      }
    }
  }
  return covered > 0 ? static_cast<double>(visible) / static_cast<double>(covered) : 0.0;
}

Viewpoint GroundRenderer::Impl::viewpoint(const GroundPose& pose) const {
  require(std::isfinite(pose.x_m), "ground_pose.x_m", pose.x_m, "finite");
  require(std::isfinite(pose.y_m), "ground_pose.y_m", pose.y_m, "finite");
  require(std::isfinite(pose.heading_rad), "ground_pose.heading_rad", pose.heading_rad, "finite");
  Viewpoint view{&camera, false, pose, {}, std::cos(pose.heading_rad), std::sin(pose.heading_rad), &sample_rows,
                 params.supersampling};
  for (const Solid& s : boxes) view.crate_bounds.push_back(pose_bounds(camera, pose, s, size));
  return view;
}

cv::Mat GroundRenderer::Impl::finish(cv::Mat image, cv::RNG& noise) const {
  if (params.noise_sigma > 0.0) {
    cv::Mat n(size, CV_32FC3);
    noise.fill(n, cv::RNG::NORMAL, cv::Scalar::all(0.0), cv::Scalar::all(params.noise_sigma));
    image += n;
  }
  cv::Mat frame;
  image.convertTo(frame, CV_8UC3);
  return frame;
}

GroundRenderer::GroundRenderer(const GroundSceneParams& params, cv::Size size, std::uint64_t seed)
    : GroundRenderer(params, size, seed, ground_layout(params, seed)) {}

GroundRenderer::GroundRenderer(const GroundSceneParams& params, cv::Size size, std::uint64_t seed,
                               GroundLayout layout) {
  params.validate();
  require(size.width >= 1, "ground renderer size.width", size.width, ">= 1");
  require(size.height >= 1, "ground renderer size.height", size.height, ">= 1");
  auto impl = std::make_shared<Impl>();
  impl->params = params;
  impl->size = size;
  impl->camera = ground_camera(params, size);
  impl->camera.validate();
  impl->horizon = impl->camera.horizon_row();
  impl->seed = seed;
  impl->fixed_view.camera = &impl->camera;

  const double target_luma = luma(kTargetColour);
  for (const GroundLayout::Crate& crate : layout.crates) {
    require(std::isfinite(crate.x_m) && std::isfinite(crate.y_m), "ground layout crate position",
            std::isfinite(crate.x_m) ? crate.y_m : crate.x_m, "finite");
    const Solid s{crate.x_m - params.object_width_m / 2.0, crate.x_m + params.object_width_m / 2.0,
                  crate.y_m - params.object_depth_m / 2.0, crate.y_m + params.object_depth_m / 2.0,
                  params.object_height_m, {}};
    const cv::Vec3d hue = kClutterHues[static_cast<std::size_t>(std::abs(crate.hue)) % kClutterHues.size()];
    impl->boxes.push_back({s.x0, s.x1, s.y0, s.y1, s.height, hue * (target_luma / luma(hue))});
    impl->fixed_view.crate_bounds.push_back(pixel_bounds(projected_box(impl->camera, s)));
  }
  double x0 = kInf, x1 = -kInf, y0 = kInf, y1 = -kInf;
  for (const GroundLayout::Disc& disc : layout.discs) {
    require(std::isfinite(disc.radius_m) && disc.radius_m > 0.0, "ground layout disc radius_m", disc.radius_m,
            "> 0");
    require(std::isfinite(disc.x_m) && std::isfinite(disc.y_m), "ground layout disc position",
            std::isfinite(disc.x_m) ? disc.y_m : disc.x_m, "finite");
    impl->patches.push_back({disc.x_m, disc.y_m, disc.radius_m, disc.bgr});
    x0 = std::min(x0, disc.x_m - disc.radius_m);
    x1 = std::max(x1, disc.x_m + disc.radius_m);
    y0 = std::min(y0, disc.y_m - disc.radius_m);
    y1 = std::max(y1, disc.y_m + disc.radius_m);
  }
  if (!impl->patches.empty()) {
    impl->patch_cell_m = std::max({kPatchCellM, (x1 - x0) / kMaxPatchCells, (y1 - y0) / kMaxPatchCells});
    impl->patch_origin = {x0, y0};
    impl->patch_columns = static_cast<int>(std::floor((x1 - x0) / impl->patch_cell_m)) + 1;
    impl->patch_rows = static_cast<int>(std::floor((y1 - y0) / impl->patch_cell_m)) + 1;
    impl->patch_cells.resize(static_cast<std::size_t>(impl->patch_columns) *
                             static_cast<std::size_t>(impl->patch_rows));
    for (std::size_t i = 0; i < impl->patches.size(); ++i) {
      const Patch& d = impl->patches[i];
      const auto cell = [&](double v, double origin, int count) {
        return std::clamp(static_cast<int>(std::floor((v - origin) / impl->patch_cell_m)), 0, count - 1);
      };
      for (int cy = cell(d.y - d.radius, y0, impl->patch_rows); cy <= cell(d.y + d.radius, y0, impl->patch_rows);
           ++cy) {
        for (int cx = cell(d.x - d.radius, x0, impl->patch_columns);
             cx <= cell(d.x + d.radius, x0, impl->patch_columns); ++cx) {
          impl->patch_cells[static_cast<std::size_t>(cy) * static_cast<std::size_t>(impl->patch_columns) +
                            static_cast<std::size_t>(cx)]
              .push_back(i);
        }
      }
    }
  }
  impl->ground_key = sim::mix(seed, sim::kTexture, kGroundKey);
  impl->tint_key = sim::mix(seed, sim::kTexture, kTintKey);
  const int ss = params.supersampling;
  const double vh = impl->camera.horizon_row();
  for (int k = 0; k < size.height * ss; ++k) {
    const double v = (k + 0.5) / ss;
    SampleRow row;
    if (v > vh + 1e-9) {
      const GroundPoint g = impl->camera.ground_point({impl->camera.cx, v});
      row = {g.y, impl->camera.ground_point({impl->camera.cx + 1.0, v}).x};
    }
    impl->sample_rows.push_back(row);
  }

  // The fixed camera's static background: sky, ground (inverse-mapped per sample), clutter boxes.
  impl->background = cv::Mat(size, CV_32FC3);
  impl->draw_background(impl->fixed_view, 0, size.height, impl->background);
  impl_ = std::move(impl);
}

namespace {

void require_target_view(const GroundSceneParams& p, const GroundView& view, bool fixed) {
  require(std::isfinite(view.x_m), "ground_view.x_m", view.x_m, "finite");
  require(std::isfinite(view.yaw_rad), "ground_view.yaw_rad", view.yaw_rad, "finite");
  if (fixed) {
    require(std::isfinite(view.y_m) && view.y_m >= p.object_depth_m / 2.0 + 0.05, "ground_view.y_m", view.y_m,
            ">= object_depth_m/2 + 0.05 (in front of the camera)");
  } else {
    require(std::isfinite(view.y_m), "ground_view.y_m", view.y_m, "finite");
  }
}

}  // namespace

cv::Mat GroundRenderer::render(const GroundView& view, cv::RNG& noise) const {
  require_target_view(impl_->params, view, true);
  cv::Mat image = impl_->background.clone();
  impl_->draw_target(impl_->fixed_view, view, &image);
  return impl_->finish(image, noise);
}

cv::Mat GroundRenderer::render(const GroundPose& pose, const GroundView& view, cv::RNG& noise) const {
  require_target_view(impl_->params, view, false);
  const Viewpoint viewpoint = impl_->viewpoint(pose);
  cv::Mat image(impl_->size, CV_32FC3);
  const Impl& impl = *impl_;
  cv::parallel_for_(cv::Range(0, impl.size.height), [&](const cv::Range& rows) {
    impl.draw_background(viewpoint, rows.start, rows.end, image);
  });
  impl.draw_target(viewpoint, view, &image);
  return impl.finish(image, noise);
}

double GroundRenderer::visible_fraction(const GroundView& view) const {
  require_target_view(impl_->params, view, true);
  return impl_->draw_target(impl_->fixed_view, view, nullptr);
}

double GroundRenderer::visible_fraction(const GroundPose& pose, const GroundView& view) const {
  require_target_view(impl_->params, view, false);
  const Viewpoint viewpoint = impl_->viewpoint(pose);
  bool any_in_front = false;
  if (!projected_box_at(impl_->camera, pose, target_solid(impl_->params, view), any_in_front)) return 0.0;
  return impl_->draw_target(viewpoint, view, nullptr);
}

const GroundSceneParams& GroundRenderer::params() const { return impl_->params; }
const GroundCamera& GroundRenderer::camera() const { return impl_->camera; }
cv::Size GroundRenderer::size() const { return impl_->size; }

}  // namespace tmtrack
