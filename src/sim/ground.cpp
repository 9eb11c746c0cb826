#include "tmtrack/sim/ground.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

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
};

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
          view.y_m + p.object_depth_m / 2.0, p.object_height_m, kTargetColour};
}

std::array<GroundPoint, 8> corners(const Solid& s) {
  return {{{s.x0, s.y0, 0.0}, {s.x1, s.y0, 0.0}, {s.x0, s.y1, 0.0}, {s.x1, s.y1, 0.0},
           {s.x0, s.y0, s.height}, {s.x1, s.y0, s.height}, {s.x0, s.y1, s.height}, {s.x1, s.y1, s.height}}};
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

double shade(Face face) {
  const double norm = std::hypot(kSun[0], kSun[1], kSun[2]);
  double n_dot_l = 0.0;
  switch (face) {
    case Face::front: n_dot_l = -kSun[1]; break;
    case Face::back: n_dot_l = kSun[1]; break;
    case Face::left: n_dot_l = -kSun[0]; break;
    case Face::right: n_dot_l = kSun[0]; break;
    case Face::top: n_dot_l = kSun[2]; break;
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

// Ray from the camera centre (0, 0, h) toward the ground point seen at `pixel`, against box `s` (slab method).
// Returns false when the ray misses or the pixel is not below the horizon.
bool cast_ray(const GroundCamera& cam, const Point& pixel, const Solid& s, Hit& hit) {
  if (pixel.y <= cam.horizon_row() + 1e-9) return false;
  const GroundPoint g = cam.ground_point(pixel);
  const std::array<double, 3> o{0.0, 0.0, cam.height_m};
  const std::array<double, 3> d{g.x, g.y, -cam.height_m};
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
  hit.colour = s.colour * (shade(face) * face_pattern(face, u, w, fu, fw));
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

}  // namespace

struct GroundRenderer::Impl {
  GroundSceneParams params;
  cv::Size size;
  GroundCamera camera;
  std::uint64_t seed = 0;
  std::vector<Solid> boxes;
  std::vector<cv::Rect> box_bounds;
  std::vector<Patch> patches;
  cv::Mat background;  // CV_32FC3, 0–255

  cv::Vec3d ground_colour(const Point& pixel, double footprint) const;
  cv::Vec3d background_sample(const Point& pixel, double footprint) const;
  // The nearest clutter box hit at `pixel` (t = inf when none); `x`, `y` is the integer pixel.
  Hit nearest_clutter(const Point& pixel, int x, int y) const;
  // Visible fraction of the target, and (when `image` is given) the target drawn into it.
  double draw_target(const GroundView& view, cv::Mat* image) const;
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

cv::Vec3d GroundRenderer::Impl::ground_colour(const Point& pixel, double footprint) const {
  const GroundPoint g = camera.ground_point(pixel);
  for (const Patch& patch : patches) {
    const double dx = g.x - patch.x;
    const double dy = g.y - patch.y;
    if (dx * dx + dy * dy <= patch.radius * patch.radius) return patch.colour;
  }
  const std::uint64_t key = sim::mix(seed, sim::kTexture, kGroundKey);
  double n = 0.0;
  for (const auto& [wavelength, weight] : kGroundOctaves) {
    const double band = std::clamp((wavelength / footprint - 2.0) / 2.0, 0.0, 1.0);
    if (band > 0.0) n += weight * band * sim::value_noise(g.x / wavelength, g.y / wavelength, key);
  }
  const double tint = kGroundTint * sim::value_noise(g.x / 1.0, g.y / 1.0, sim::mix(seed, sim::kTexture, kTintKey));
  cv::Vec3d c = kGroundColour * (1.0 + params.ground_contrast * n);
  c[0] *= 1.0 - tint;
  c[2] *= 1.0 + tint;
  const double haze = 1.0 - std::exp(-g.y / kHazeDistanceM);
  return c * (1.0 - haze) + kHazeColour * haze;
}

cv::Vec3d GroundRenderer::Impl::background_sample(const Point& pixel, double footprint) const {
  const double vh = camera.horizon_row();
  if (pixel.y <= vh + 1e-6) {
    const double t = vh > 0.0 ? std::clamp((vh - pixel.y) / vh, 0.0, 1.0) : 1.0;
    return kSkyHorizon * (1.0 - t) + kSkyZenith * t;
  }
  return ground_colour(pixel, footprint);
}

Hit GroundRenderer::Impl::nearest_clutter(const Point& pixel, int x, int y) const {
  Hit best;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!box_bounds[i].contains(cv::Point(x, y))) continue;
    Hit h;
    if (cast_ray(camera, pixel, boxes[i], h) && h.t < best.t) best = h;
  }
  return best;
}

double GroundRenderer::Impl::draw_target(const GroundView& view, cv::Mat* image) const {
  const Solid target = target_solid(params, view);
  const cv::Rect bounds = pixel_bounds(projected_box(camera, target));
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
          Hit h;
          if (!cast_ray(camera, pixel, target, h)) continue;
          ++covered;
          if (!inside) continue;
          if (nearest_clutter(pixel, x, y).t < h.t) continue;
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

GroundRenderer::GroundRenderer(const GroundSceneParams& params, cv::Size size, std::uint64_t seed) {
  params.validate();
  require(size.width >= 1, "ground renderer size.width", size.width, ">= 1");
  require(size.height >= 1, "ground renderer size.height", size.height, ">= 1");
  auto impl = std::make_shared<Impl>();
  impl->params = params;
  impl->size = size;
  impl->camera = ground_camera(params, size);
  impl->camera.validate();
  impl->seed = seed;

  // --- Clutter, placed from the seed: boxes beside the path, discs anywhere on the ground. ---
  cv::RNG rng = sim::make_rng(seed, sim::kClutter);
  const double target_luma = luma(kTargetColour);
  const double near_m = std::min({params.distance_start_m, params.distance_far_m, params.distance_end_m});
  const double far_m = std::max({params.distance_start_m, params.distance_far_m, params.distance_end_m});
  const double clearance = params.lateral_amplitude_m + params.object_width_m + kClutterClearanceM;
  // Boxes: one per distance band between the nearest and farthest target distance (so they appear at several
  // scales), alternating sides, at least kClutterSpacingM apart.
  const double side0 = rng.uniform(0, 2) == 0 ? -1.0 : 1.0;
  for (int i = 0, attempts = 0; i < params.clutter_box_count && attempts < 1000; ++attempts) {
    const double side = i % 2 == 0 ? side0 : -side0;
    const double cx = params.lateral_offset_m + side * (clearance + rng.uniform(0.0, kClutterSpreadM));
    const double band = (far_m - near_m + 2.0) / params.clutter_box_count;
    const double cy = near_m + 0.5 + band * (i + rng.uniform(0.0, 1.0));
    Solid s{cx - params.object_width_m / 2.0, cx + params.object_width_m / 2.0, cy - params.object_depth_m / 2.0,
            cy + params.object_depth_m / 2.0, params.object_height_m, {}};
    bool apart = true;
    for (const Solid& o : impl->boxes) {
      apart = apart && (s.x0 > o.x1 + kClutterSpacingM || o.x0 > s.x1 + kClutterSpacingM ||
                        s.y0 > o.y1 + kClutterSpacingM || o.y0 > s.y1 + kClutterSpacingM);
    }
    if (!apart) continue;
    const cv::Vec3d hue = kClutterHues[static_cast<std::size_t>(i) % kClutterHues.size()];
    s.colour = hue * (target_luma / luma(hue));
    impl->boxes.push_back(s);
    impl->box_bounds.push_back(pixel_bounds(projected_box(impl->camera, s)));
    ++i;
  }
  for (int i = 0; i < params.clutter_patch_count; ++i) {
    Patch patch;
    patch.x = params.lateral_offset_m + rng.uniform(-kPatchSpreadM, kPatchSpreadM);
    patch.y = rng.uniform(1.0, far_m + 5.0);
    patch.radius = rng.uniform(kPatchMinRadiusM, kPatchMaxRadiusM);
    patch.colour = hsv_to_bgr(rng.uniform(0.0, 360.0), rng.uniform(0.5, 0.9), rng.uniform(0.45, 0.8));
    impl->patches.push_back(patch);
  }

  // --- The static background: sky, ground (inverse-mapped per sample), clutter boxes. ---
  const int ss = params.supersampling;
  const double inv_samples = 1.0 / (ss * ss);
  const double vh = impl->camera.horizon_row();
  impl->background = cv::Mat(size, CV_32FC3);
  for (int y = 0; y < size.height; ++y) {
    // Ground distance covered by one pixel row here (the texture is band-limited to it).
    double footprint = kInf;
    if (y > vh) {
      const double gx = impl->camera.cx;
      footprint = std::abs(impl->camera.ground_point({gx, y + 1.0}).y - impl->camera.ground_point({gx, y + 0.0}).y);
    }
    cv::Vec3f* row = impl->background.ptr<cv::Vec3f>(y);
    for (int x = 0; x < size.width; ++x) {
      cv::Vec3d sum(0.0, 0.0, 0.0);
      for (int j = 0; j < ss; ++j) {
        for (int i = 0; i < ss; ++i) {
          const Point pixel{x + (i + 0.5) / ss, y + (j + 0.5) / ss};
          const Hit h = impl->nearest_clutter(pixel, x, y);
          sum += std::isfinite(h.t) ? h.colour : impl->background_sample(pixel, footprint);
        }
      }
      for (int c = 0; c < 3; ++c) row[x][c] = static_cast<float>(sum[c] * inv_samples);
    }
  }
  impl_ = std::move(impl);
}

cv::Mat GroundRenderer::render(const GroundView& view, cv::RNG& noise) const {
  require(std::isfinite(view.x_m), "ground_view.x_m", view.x_m, "finite");
  require(std::isfinite(view.y_m) && view.y_m >= impl_->params.object_depth_m / 2.0 + 0.05, "ground_view.y_m",
          view.y_m, ">= object_depth_m/2 + 0.05 (in front of the camera)");
  cv::Mat image = impl_->background.clone();
  impl_->draw_target(view, &image);
  if (impl_->params.noise_sigma > 0.0) {
    cv::Mat n(impl_->size, CV_32FC3);
    noise.fill(n, cv::RNG::NORMAL, cv::Scalar::all(0.0), cv::Scalar::all(impl_->params.noise_sigma));
    image += n;
  }
  cv::Mat frame;
  image.convertTo(frame, CV_8UC3);
  return frame;
}

double GroundRenderer::visible_fraction(const GroundView& view) const {
  require(std::isfinite(view.x_m), "ground_view.x_m", view.x_m, "finite");
  require(std::isfinite(view.y_m) && view.y_m >= impl_->params.object_depth_m / 2.0 + 0.05, "ground_view.y_m",
          view.y_m, ">= object_depth_m/2 + 0.05 (in front of the camera)");
  return impl_->draw_target(view, nullptr);
}

const GroundSceneParams& GroundRenderer::params() const { return impl_->params; }
const GroundCamera& GroundRenderer::camera() const { return impl_->camera; }
cv::Size GroundRenderer::size() const { return impl_->size; }

}  // namespace tmtrack
