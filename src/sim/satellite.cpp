#include "tmtrack/sim/satellite.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/polygon.hpp"
#include "sim/random.hpp"
#include "tmtrack/core/error.hpp"

namespace tmtrack {
namespace {

constexpr double kPi = std::numbers::pi;
double deg_to_rad(double deg) { return deg * kPi / 180.0; }

bool in_range(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

// A triangle wave of period 1 in [−1, 1]: 0 at x = 0, rising to 1 at x = 1/4, −1 at 3/4, back to 0 at 1.
double triangle_wave(double x) {
  const double phase = x - std::floor(x);
  if (phase < 0.25) return 4.0 * phase;
  if (phase < 0.75) return 2.0 - 4.0 * phase;
  return 4.0 * phase - 4.0;
}

double smoothstep(double lo, double hi, double x) {
  if (!(hi > lo)) return x >= hi ? 1.0 : 0.0;
  const double t = std::clamp((x - lo) / (hi - lo), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Model details that are proportions or fixed drawing constants (documented in docs/scenes.md).
// --- satellite ---
constexpr double kBevelPx = 1.5;             // darker rim of the body, model pixels
constexpr double kBevelFactor = 0.85;        // brightness of the rim relative to the body
constexpr double kHousingDepthPx = 5.0;      // solar-array drive housing on the +x face: depth into the body
constexpr double kHousingHalfPx = 7.0;       // half its height across the span
constexpr double kHousingFactor = 0.82;      // its brightness relative to the body
constexpr double kYokeRimPx = 1.0;           // darker rim along the yoke's tapered edges, model pixels
constexpr double kGridLinePx = 1.2;          // width of the panel grid lines and frame, model pixels
constexpr double kCellVariation = 0.06;      // relative radiance variation between panel cells
constexpr std::uint64_t kPanelKey = 0x5A7E111735ULL;  // fixed: the model looks the same for every seed
// --- debris: a broken panel fragment (proportions of debris_length_px) with a strut and a bracket ---
constexpr double kDebrisWidth = 0.62;        // fragment width / length
constexpr double kDebrisCut = 0.50;          // the broken corner: cut this fraction of the width off a corner
constexpr double kDebrisStrutLength = 0.42;  // strut length / fragment length
constexpr double kDebrisStrutWidthPx = 3.0;  // strut width, model pixels
constexpr double kDebrisStrutAngle = 0.45;   // strut direction off the fragment's −x axis, radians
constexpr double kDebrisBracket = 0.20;      // side of the square bracket at the strut's end / fragment length
constexpr double kDebrisBracketFactor = 0.92;  // bracket brightness relative to body_radiance
constexpr double kDebrisStartAngle = 0.6;    // angle of the debris at frame 1, radians
constexpr std::uint64_t kDebrisPanelKey = 0xDEB215ULL;
// --- stars ---
constexpr double kStarSigmaPx = 0.5;         // star PSF standard deviation, pixels
constexpr double kStarMinFraction = 0.2;     // faintest star relative to star_max_radiance
// --- Earth ---
constexpr double kLimbRadiance = 0.30;       // the bright atmosphere at the limb
constexpr double kLimbHazePx = 18.0;         // inside the limb: haze fades into the surface over this depth
constexpr double kGlowPx = 3.0;              // outside the limb: the airglow fades out over this height
constexpr double kGlowReach = 10.0;          // glow drawn up to kGlowReach · kGlowPx above the limb
constexpr int kCloudOctaves = 4;             // cloud wavelengths cloud_scale_px · 1, 1/2, 1/4, 1/8
constexpr double kCloudPersistence = 0.6;    // weight ratio between successive cloud octaves
constexpr double kCloudEdge = 0.10;          // soft cloud edge, in units of the cloud noise
constexpr double kCloudCoreGain = 0.35;      // cloud radiance rises by up to this fraction toward thick cores
constexpr double kLandScale = 2.5;           // land/ocean pattern wavelength / cloud_scale_px
constexpr double kLandFactor = 2.0;          // land brightness relative to the ocean
constexpr double kSurfaceContrast = 0.15;    // relative fine texture of the surface (at cloud_scale_px / 4)
constexpr std::uint64_t kCloudKey = 0xC10D5ULL;
constexpr std::uint64_t kLandKey = 0x1A2DULL;
constexpr std::uint64_t kSurfaceKey = 0x5EAULL;
constexpr int kCoverSamples = 4096;          // samples of the cloud noise used to turn cloud_cover into a threshold
// --- occluder plate ---
constexpr double kPlateNoiseCellPx = 12.0;   // occluder texture: value-noise cell, pixels
constexpr double kPlateNoiseContrast = 0.30; // relative contrast of the occluder's mottling
constexpr double kPlateStripePx = 16.0;      // occluder texture: stripe spacing along its length, pixels
constexpr double kPlateStripeWidthPx = 2.0;  // stripe width, pixels
constexpr double kPlateStripeFactor = 0.6;   // stripe brightness relative to the plate
constexpr double kPlateFramePx = 3.0;        // bright frame along the plate's edges, pixels
constexpr double kPlateFrameFactor = 1.6;    // frame brightness relative to the plate
constexpr std::uint64_t kPlateKey = 0x0CC1DE4ULL;

// A model's coverage and radiance at one model point.
struct ModelSample {
  bool hit = false;
  double radiance = 0.0;
};

double segment_distance(double px, double py, double ax, double ay, double bx, double by) {
  const double vx = bx - ax, vy = by - ay;
  const double len2 = vx * vx + vy * vy;
  const double t = len2 > 0.0 ? std::clamp(((px - ax) * vx + (py - ay) * vy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(px - ax - t * vx, py - ay - t * vy);
}

// A gridded solar panel at (u along 0…length, v across 0…width); `side` and `key` vary the cells' jitter.
double panel_radiance(const SatelliteSceneParams& p, double u, double v, double length, double width,
                      std::int64_t side, std::uint64_t key) {
  const double cell = p.panel_cell_px;
  const bool frame = u < kGridLinePx || length - u < kGridLinePx || v < kGridLinePx || width - v < kGridLinePx;
  const bool grid = std::abs(u - cell * std::round(u / cell)) < kGridLinePx / 2.0 ||
                    std::abs(v - cell * std::round(v / cell)) < kGridLinePx / 2.0;
  if (frame || grid) return p.panel_grid_radiance;
  const auto ci = static_cast<std::int64_t>(std::floor(u / cell)) * side;
  const auto cj = static_cast<std::int64_t>(std::floor(v / cell));
  const double jitter = 2.0 * sim::lattice_value(ci, cj, key) - 1.0;
  return std::clamp(p.panel_radiance * (1.0 + kCellVariation * jitter), 0.0, 1.0);
}

// The satellite at scale 1: body, the tracked +x wing (yoke, panel) and the other −x wing (boom, panel).
ModelSample sample_satellite(const SatelliteSceneParams& p, double mx, double my) {
  const double hb = p.body_size_px / 2.0;
  const double ax = std::abs(mx);
  const double ay = std::abs(my);
  if (ax <= hb && ay <= hb) {
    double r = p.body_radiance * (1.0 + p.body_shading * (mx - my) / p.body_size_px);
    if (std::min(hb - ax, hb - ay) < kBevelPx) r *= kBevelFactor;
    if (mx >= hb - kHousingDepthPx && ay <= kHousingHalfPx) r *= kHousingFactor;
    return {true, std::clamp(r, 0.0, 1.0)};
  }
  if (ax <= hb) return {};
  const bool tracked = mx > 0.0;
  const double u = ax - hb;  // distance from the body face along the span
  const double root = tracked ? p.yoke_length_px : p.other_boom_length_px;
  if (u <= root) {
    if (!tracked) return ay <= p.other_boom_width_px / 2.0 ? ModelSample{true, p.boom_radiance} : ModelSample{};
    // The yoke: a trapezoid widening from yoke_root_width_px at the body to yoke_width_px at the panel.
    const double f = p.yoke_length_px > 0.0 ? u / p.yoke_length_px : 1.0;
    const double half = (p.yoke_root_width_px + (p.yoke_width_px - p.yoke_root_width_px) * f) / 2.0;
    if (ay > half) return {};
    return {true, half - ay < kYokeRimPx ? p.yoke_radiance * kBevelFactor : p.yoke_radiance};
  }
  const double pu = u - root;  // 0 … panel length, from the root outward
  if (pu <= p.panel_length_px && ay <= p.panel_width_px / 2.0) {
    return {true, panel_radiance(p, pu, my + p.panel_width_px / 2.0, p.panel_length_px, p.panel_width_px,
                                 tracked ? 1 : -1, kPanelKey)};
  }
  return {};
}

// Distance from the body centre to the farthest model point, model pixels.
double satellite_radius(const SatelliteSceneParams& p) {
  const double half_span =
      p.body_size_px / 2.0 + std::max(p.yoke_length_px, p.other_boom_length_px) + p.panel_length_px;
  const double half_height = std::max({p.body_size_px / 2.0, p.panel_width_px / 2.0, p.other_boom_width_px / 2.0,
                                       p.yoke_root_width_px / 2.0, p.yoke_width_px / 2.0});
  return std::hypot(half_span, half_height);
}

// The debris at scale 1, origin at the fragment's centre: a panel fragment with one corner broken off, a strut
// from its −x end and a bracket at the strut's end.
ModelSample sample_debris(const SatelliteSceneParams& p, double mx, double my) {
  const double len = p.debris_length_px;
  const double hl = len / 2.0;
  const double hw = kDebrisWidth * len / 2.0;
  if (std::abs(mx) <= hl && std::abs(my) <= hw && mx + my <= hl + hw - kDebrisCut * 2.0 * hw) {
    return {true, panel_radiance(p, mx + hl, my + hw, len, 2.0 * hw, 1, kDebrisPanelKey)};
  }
  const double sx = -hl, sy = -hw / 2.0;
  const double ex = sx - kDebrisStrutLength * len * std::cos(kDebrisStrutAngle);
  const double ey = sy - kDebrisStrutLength * len * std::sin(kDebrisStrutAngle);
  const double half_bracket = kDebrisBracket * len / 2.0;
  if (std::abs(mx - ex) <= half_bracket && std::abs(my - ey) <= half_bracket) {
    return {true, std::clamp(p.body_radiance * kDebrisBracketFactor, 0.0, 1.0)};
  }
  if (segment_distance(mx, my, sx, sy, ex, ey) <= kDebrisStrutWidthPx / 2.0) return {true, p.boom_radiance};
  return {};
}

double debris_radius(const SatelliteSceneParams& p) {
  const double len = p.debris_length_px;
  return std::hypot(len / 2.0, kDebrisWidth * len / 2.0) + kDebrisStrutLength * len + kDebrisBracket * len;
}

// A normalised line kernel of length `length` along on-screen direction `angle` (counter-clockwise), symmetric
// about its centre so that blurring keeps the centroid.
cv::Mat line_kernel(double length, double angle) {
  const int radius = static_cast<int>(std::ceil(length / 2.0)) + 1;
  const int side = 2 * radius + 1;
  cv::Mat k = cv::Mat::zeros(side, side, CV_32F);
  const double dx = std::cos(angle);
  const double dy = -std::sin(angle);
  const int steps = std::max(2, static_cast<int>(std::ceil(length * 8.0))) | 1;  // odd: includes the centre
  for (int i = 0; i < steps; ++i) {
    const double t = length * (static_cast<double>(i) / (steps - 1) - 0.5);
    const double x = radius + t * dx;
    const double y = radius + t * dy;
    const int x0 = static_cast<int>(std::floor(x));
    const int y0 = static_cast<int>(std::floor(y));
    const double fx = x - x0;
    const double fy = y - y0;
    k.at<float>(y0, x0) += static_cast<float>((1 - fx) * (1 - fy));
    k.at<float>(y0, x0 + 1) += static_cast<float>(fx * (1 - fy));
    k.at<float>(y0 + 1, x0) += static_cast<float>((1 - fx) * fy);
    k.at<float>(y0 + 1, x0 + 1) += static_cast<float>(fx * fy);
  }
  k /= cv::sum(k)[0];
  return k;
}

// Rasterises a model placed by `image = centre + scale · R(angle) · model` with ss×ss samples per pixel (exact
// coverage), optionally motion-blurs it, and composites it over `radiance` (CV_32F) with the gain `gain`.
// `reach` bounds the model's distance from its origin, model pixels.
template <class Sample>
void composite_model(cv::Mat& radiance, const Sample& sample, double reach, const Point& centre, double angle,
                     double scale, double gain, int ss, double blur_px, double blur_angle) {
  const double inv_samples = 1.0 / (ss * ss);
  const bool blurred = blur_px >= 0.5;
  const cv::Mat kernel = blurred ? line_kernel(blur_px, blur_angle) : cv::Mat();
  const int kernel_radius = blurred ? kernel.rows / 2 : 0;
  const double extent = scale * reach + 1.0;
  const cv::Rect image_rect(0, 0, radiance.cols, radiance.rows);
  const cv::Rect grown(-kernel_radius - 1, -kernel_radius - 1, radiance.cols + 2 * kernel_radius + 2,
                       radiance.rows + 2 * kernel_radius + 2);
  const int x0 = static_cast<int>(std::floor(centre.x - extent)) - kernel_radius;
  const int y0 = static_cast<int>(std::floor(centre.y - extent)) - kernel_radius;
  const int x1 = static_cast<int>(std::ceil(centre.x + extent)) + kernel_radius;
  const int y1 = static_cast<int>(std::ceil(centre.y + extent)) + kernel_radius;
  const cv::Rect patch = cv::Rect(x0, y0, x1 - x0, y1 - y0) & grown;
  if (patch.area() <= 0 || (patch & image_rect).area() <= 0) return;
  cv::Mat premultiplied = cv::Mat::zeros(patch.size(), CV_32F);
  cv::Mat coverage = cv::Mat::zeros(patch.size(), CV_32F);
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  const double inv_scale = 1.0 / scale;
  for (int r = 0; r < patch.height; ++r) {
    float* pre = premultiplied.ptr<float>(r);
    float* cov = coverage.ptr<float>(r);
    for (int q = 0; q < patch.width; ++q) {
      double sum = 0.0;
      int hits = 0;
      for (int j = 0; j < ss; ++j) {
        const double dy = patch.y + r + (j + 0.5) / ss - centre.y;
        for (int i = 0; i < ss; ++i) {
          const double dx = patch.x + q + (i + 0.5) / ss - centre.x;
          // Inverse of image = centre + scale·R(angle)·model, R counter-clockwise on screen.
          const double mx = (dx * c - dy * s) * inv_scale;
          const double my = (dx * s + dy * c) * inv_scale;
          const ModelSample m = sample(mx, my);
          if (m.hit) {
            sum += m.radiance;
            ++hits;
          }
        }
      }
      pre[q] = static_cast<float>(sum * inv_samples);
      cov[q] = static_cast<float>(hits * inv_samples);
    }
  }
  if (blurred) {
    cv::filter2D(premultiplied, premultiplied, CV_32F, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
    cv::filter2D(coverage, coverage, CV_32F, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_CONSTANT);
  }
  const cv::Rect visible = patch & image_rect;
  const cv::Rect local = visible - patch.tl();
  cv::Mat target = radiance(visible);
  const cv::Mat pre = premultiplied(local);
  const cv::Mat cov = coverage(local);
  const auto g = static_cast<float>(gain);
  for (int r = 0; r < visible.height; ++r) {
    float* out = target.ptr<float>(r);
    const float* pr = pre.ptr<float>(r);
    const float* alpha = cov.ptr<float>(r);
    for (int q = 0; q < visible.width; ++q) out[q] = out[q] * (1.0f - alpha[q]) + g * pr[q];
  }
}

// Fractal value noise in [−1, 1]: `octaves` octaves from `wavelength` down, each of half the wavelength and
// `persistence` times the weight of the one before.
double fbm(double x, double y, double wavelength, int octaves, double persistence, std::uint64_t key) {
  double sum = 0.0, norm = 0.0, weight = 1.0;
  for (int k = 0; k < octaves; ++k) {
    sum += weight * sim::value_noise(x / wavelength, y / wavelength, key + static_cast<std::uint64_t>(k));
    norm += weight;
    weight *= persistence;
    wavelength *= 0.5;
  }
  return sum / norm;
}

double cloud_noise(const SatelliteSceneParams& p, double x, double y, std::uint64_t key) {
  return fbm(x, y, p.cloud_scale_px, kCloudOctaves, kCloudPersistence, key ^ kCloudKey);
}

// Radiance (before the illumination gain) of the Earth's surface with its clouds at Earth-fixed point (x, y),
// pixels from the Earth's centre.
double earth_surface(const SatelliteSceneParams& p, double x, double y, std::uint64_t key, double threshold) {
  const double land = smoothstep(0.05, 0.25, fbm(x, y, kLandScale * p.cloud_scale_px, 2, 0.5, key ^ kLandKey));
  const double fine = sim::value_noise(4.0 * x / p.cloud_scale_px, 4.0 * y / p.cloud_scale_px, key ^ kSurfaceKey);
  const double surface = p.earth_radiance * (1.0 + (kLandFactor - 1.0) * land) * (1.0 + kSurfaceContrast * fine);
  const double n = cloud_noise(p, x, y, key);
  const double cover = smoothstep(threshold - kCloudEdge, threshold + kCloudEdge, n);
  const double core = std::clamp((n - threshold) / (3.0 * kCloudEdge), 0.0, 1.0);
  const double cloud = p.cloud_radiance * (1.0 - kCloudCoreGain + kCloudCoreGain * core);
  return std::clamp(surface * (1.0 - cover) + cloud * cover, 0.0, 1.0);
}

// Radiance of the occluder plate at plate coordinates (u along, w across), relative to its centre.
double plate_radiance(const OccluderView& o, double u, double w) {
  double r = o.radiance * (1.0 + kPlateNoiseContrast * sim::value_noise(u / kPlateNoiseCellPx,
                                                                        w / kPlateNoiseCellPx, kPlateKey));
  const double along = u + o.length_px / 2.0;
  if (std::abs(along - kPlateStripePx * std::round(along / kPlateStripePx)) < kPlateStripeWidthPx / 2.0) {
    r *= kPlateStripeFactor;
  }
  if (o.length_px / 2.0 - std::abs(u) < kPlateFramePx || o.width_px / 2.0 - std::abs(w) < kPlateFramePx) {
    r = o.radiance * kPlateFrameFactor;
  }
  return std::clamp(r, 0.0, 1.0);
}

void validate_view(const SatelliteView& view) {
  require(is_finite(view.body_centre), "satellite_view.body_centre.x", view.body_centre.x,
          "finite (both coordinates)");
  require(std::isfinite(view.angle_rad), "satellite_view.angle_rad", view.angle_rad, "finite");
  require(std::isfinite(view.scale) && view.scale > 0.0, "satellite_view.scale", view.scale, "> 0");
  require(std::isfinite(view.illumination) && view.illumination > 0.0, "satellite_view.illumination",
          view.illumination, "> 0");
  require(in_range(view.blur_px, 0.0, 1000.0), "satellite_view.blur_px", view.blur_px, "in [0, 1000]");
  require(std::isfinite(view.blur_angle_rad), "satellite_view.blur_angle_rad", view.blur_angle_rad, "finite");
  require(std::isfinite(view.earth_drift_px), "satellite_view.earth_drift_px", view.earth_drift_px, "finite");
  if (view.debris) {
    const DebrisView& d = *view.debris;
    require(is_finite(d.centre), "debris.centre.x", d.centre.x, "finite (both coordinates)");
    require(std::isfinite(d.angle_rad), "debris.angle_rad", d.angle_rad, "finite");
    require(std::isfinite(d.scale) && d.scale > 0.0, "debris.scale", d.scale, "> 0");
  }
  if (view.occluder) {
    const OccluderView& o = *view.occluder;
    require(is_finite(o.centre), "occluder.centre.x", o.centre.x, "finite (both coordinates)");
    require(std::isfinite(o.length_px) && o.length_px > 0.0, "occluder.length_px", o.length_px, "> 0");
    require(std::isfinite(o.width_px) && o.width_px > 0.0, "occluder.width_px", o.width_px, "> 0");
    require(std::isfinite(o.angle_rad), "occluder.angle_rad", o.angle_rad, "finite");
    require(in_range(o.radiance, 0.0, 1.0), "occluder.radiance", o.radiance, "in [0, 1]");
  }
}

}  // namespace

void SatelliteSceneParams::validate() const {
  require(in_range(body_size_px, 4.0, 1000.0), "satellite.body_size_px", body_size_px, "in [4, 1000]");
  require(in_range(yoke_length_px, 0.0, 1000.0), "satellite.yoke_length_px", yoke_length_px, "in [0, 1000]");
  require(in_range(yoke_root_width_px, 0.0, 1000.0), "satellite.yoke_root_width_px", yoke_root_width_px,
          "in [0, 1000]");
  require(in_range(yoke_width_px, 0.0, 1000.0), "satellite.yoke_width_px", yoke_width_px, "in [0, 1000]");
  require(in_range(other_boom_length_px, 0.0, 1000.0), "satellite.other_boom_length_px", other_boom_length_px,
          "in [0, 1000]");
  require(in_range(other_boom_width_px, 0.0, 1000.0), "satellite.other_boom_width_px", other_boom_width_px,
          "in [0, 1000]");
  require(in_range(panel_length_px, 0.0, 2000.0) && panel_length_px > 0.0, "satellite.panel_length_px",
          panel_length_px, "in (0, 2000]");
  require(in_range(panel_width_px, 0.0, 1000.0) && panel_width_px > 0.0, "satellite.panel_width_px",
          panel_width_px, "in (0, 1000]");
  require(in_range(panel_cell_px, 1.0, 1000.0), "satellite.panel_cell_px", panel_cell_px, "in [1, 1000]");
  require(in_range(body_radiance, 0.0, 1.0), "satellite.body_radiance", body_radiance, "in [0, 1]");
  require(in_range(body_shading, 0.0, 1.0), "satellite.body_shading", body_shading, "in [0, 1]");
  require(in_range(yoke_radiance, 0.0, 1.0), "satellite.yoke_radiance", yoke_radiance, "in [0, 1]");
  require(in_range(boom_radiance, 0.0, 1.0), "satellite.boom_radiance", boom_radiance, "in [0, 1]");
  require(in_range(panel_radiance, 0.0, 1.0), "satellite.panel_radiance", panel_radiance, "in [0, 1]");
  require(in_range(panel_grid_radiance, 0.0, 1.0), "satellite.panel_grid_radiance", panel_grid_radiance,
          "in [0, 1]");
  require(in_range(roi_px, 4.0, 1000.0), "satellite.roi_px", roi_px, "in [4, 1000]");
  require(in_range(roi_offset_x_px, -2000.0, 2000.0), "satellite.roi_offset_x_px", roi_offset_x_px,
          "in [-2000, 2000]");
  require(in_range(roi_offset_y_px, -2000.0, 2000.0), "satellite.roi_offset_y_px", roi_offset_y_px,
          "in [-2000, 2000]");
  require(in_range(background_level, 0.0, 1.0), "satellite.background_level", background_level, "in [0, 1]");
  require(star_count >= 0 && star_count <= 100000, "satellite.star_count", star_count, "in [0, 100000]");
  require(in_range(star_max_radiance, 0.0, 1.0), "satellite.star_max_radiance", star_max_radiance, "in [0, 1]");
  require(in_range(earth_radius, 0.2, 100.0), "satellite.earth_radius", earth_radius, "in [0.2, 100]");
  require(std::isfinite(earth_direction_deg), "satellite.earth_direction_deg", earth_direction_deg, "finite");
  require(in_range(earth_limb_offset, -2.0, 2.0), "satellite.earth_limb_offset", earth_limb_offset, "in [-2, 2]");
  require(in_range(earth_radiance, 0.0, 1.0), "satellite.earth_radiance", earth_radiance, "in [0, 1]");
  require(in_range(earth_illumination_exponent, 0.0, 1.0), "satellite.earth_illumination_exponent",
          earth_illumination_exponent, "in [0, 1]");
  require(in_range(cloud_radiance, 0.0, 1.0), "satellite.cloud_radiance", cloud_radiance, "in [0, 1]");
  require(in_range(cloud_cover, 0.0, 1.0), "satellite.cloud_cover", cloud_cover, "in [0, 1]");
  require(in_range(cloud_scale_px, 4.0, 10000.0), "satellite.cloud_scale_px", cloud_scale_px, "in [4, 10000]");
  require(in_range(debris_length_px, 4.0, 1000.0), "satellite.debris_length_px", debris_length_px,
          "in [4, 1000]");
  require(in_range(noise_sigma, 0.0, 100.0), "satellite.noise_sigma", noise_sigma, "in [0, 100]");
  require(supersampling >= 1 && supersampling <= 8, "satellite.supersampling", supersampling, "in [1, 8]");
  require(in_range(path_amplitude_x, 0.0, 1.0), "satellite.path_amplitude_x", path_amplitude_x, "in [0, 1]");
  require(in_range(path_amplitude_y, 0.0, 1.0), "satellite.path_amplitude_y", path_amplitude_y, "in [0, 1]");
  require(in_range(path_period_x_frames, 1.0, 1e6), "satellite.path_period_x_frames", path_period_x_frames,
          "in [1, 1e6]");
  require(in_range(path_period_y_frames, 1.0, 1e6), "satellite.path_period_y_frames", path_period_y_frames,
          "in [1, 1e6]");
  require(std::isfinite(path_phase_x_deg), "satellite.path_phase_x_deg", path_phase_x_deg, "finite");
  require(std::isfinite(path_phase_y_deg), "satellite.path_phase_y_deg", path_phase_y_deg, "finite");
  require(std::isfinite(rotation_start_deg), "satellite.rotation_start_deg", rotation_start_deg, "finite");
  require(in_range(rotation_rate_deg_per_frame, -180.0, 180.0), "satellite.rotation_rate_deg_per_frame",
          rotation_rate_deg_per_frame, "in [-180, 180]");
  require(in_range(scale_start, 0.0, 100.0) && scale_start > 0.0, "satellite.scale_start", scale_start,
          "in (0, 100]");
  require(in_range(scale_end, 0.0, 100.0) && scale_end > 0.0, "satellite.scale_end", scale_end, "in (0, 100]");
  require(in_range(illumination_start, 0.01, 4.0), "satellite.illumination_start", illumination_start,
          "in [0.01, 4]");
  require(in_range(illumination_end, 0.01, 4.0), "satellite.illumination_end", illumination_end, "in [0.01, 4]");
  require(in_range(illumination_exponent, 0.1, 10.0), "satellite.illumination_exponent", illumination_exponent,
          "in [0.1, 10]");
  require(in_range(illumination_wave_amplitude, 0.0, 0.99), "satellite.illumination_wave_amplitude",
          illumination_wave_amplitude, "in [0, 0.99]");
  require(in_range(illumination_wave_period_frames, 2.0, 1e6), "satellite.illumination_wave_period_frames",
          illumination_wave_period_frames, "in [2, 1e6]");
  require(in_range(exposure_fraction, 0.0, 1.0), "satellite.exposure_fraction", exposure_fraction, "in [0, 1]");
  require(in_range(camera_shake_blur_px, 0.0, 200.0), "satellite.camera_shake_blur_px", camera_shake_blur_px,
          "in [0, 200]");
  require(in_range(earth_drift_px_per_frame, -100.0, 100.0), "satellite.earth_drift_px_per_frame",
          earth_drift_px_per_frame, "in [-100, 100]");
  require(in_range(debris_start_x, 0.0, 1.0), "satellite.debris_start_x", debris_start_x, "in [0, 1]");
  require(in_range(debris_start_y, 0.0, 1.0), "satellite.debris_start_y", debris_start_y, "in [0, 1]");
  require(std::isfinite(debris_direction_deg), "satellite.debris_direction_deg", debris_direction_deg, "finite");
  require(in_range(debris_speed_px_per_frame, 0.0, 100.0), "satellite.debris_speed_px_per_frame",
          debris_speed_px_per_frame, "in [0, 100]");
  require(in_range(debris_rate_deg_per_frame, -180.0, 180.0), "satellite.debris_rate_deg_per_frame",
          debris_rate_deg_per_frame, "in [-180, 180]");
}

Point satellite_roi_centre(const SatelliteSceneParams& params, const SatelliteView& view) {
  const double c = std::cos(view.angle_rad);
  const double s = std::sin(view.angle_rad);
  const double mx = params.roi_offset_x_px;
  const double my = params.roi_offset_y_px;
  return {view.body_centre.x + view.scale * (mx * c + my * s), view.body_centre.y + view.scale * (-mx * s + my * c)};
}

Box satellite_roi(const SatelliteSceneParams& params, const SatelliteView& view) {
  const double side = params.roi_px * view.scale;
  return Box{0.0, 0.0, side, side}.centred_at(satellite_roi_centre(params, view));
}

double satellite_visible_fraction(const SatelliteSceneParams& params, const SatelliteView& view, cv::Size size) {
  const Box roi = satellite_roi(params, view);
  const sim::Polygon image = sim::box_polygon(Box{0.0, 0.0, double(size.width), double(size.height)});
  const sim::Polygon whole = sim::box_polygon(roi);
  const sim::Polygon in_image = sim::clip_convex(whole, image);
  const double visible_area = sim::area(in_image);
  double hidden_area = 0.0;
  if (view.occluder && !in_image.empty()) {
    const OccluderView& o = *view.occluder;
    hidden_area = sim::area(sim::clip_convex(in_image, sim::rotated_rectangle(o.centre, o.length_px, o.width_px,
                                                                              o.angle_rad)));
  }
  // Same shoelace sum for numerator and denominator: exactly 1 when nothing is clipped, exactly 0 when the plate
  // contains the ROI (clipping then returns the subject polygon unchanged).
  return std::clamp((visible_area - hidden_area) / sim::area(whole), 0.0, 1.0);
}

SatelliteView satellite_view_at(const SatelliteSceneParams& p, int frame, int frame_count, cv::Size size) {
  if (frame_count < 1 || frame < 1 || frame > frame_count) {
    throw Error("satellite: frame " + std::to_string(frame) + " is outside [1, " + std::to_string(frame_count) +
                "]");
  }
  const double t = frame - 1;  // frames since the first
  const double u = frame_count > 1 ? t / (frame_count - 1) : 0.0;
  const double ax = p.path_amplitude_x * size.width / 2.0;
  const double ay = p.path_amplitude_y * size.height / 2.0;
  const double wx = 2.0 * kPi / p.path_period_x_frames;
  const double wy = 2.0 * kPi / p.path_period_y_frames;
  const double phx = wx * t + deg_to_rad(p.path_phase_x_deg);
  const double phy = wy * t + deg_to_rad(p.path_phase_y_deg);

  SatelliteView view;
  view.body_centre = {size.width / 2.0 + ax * std::sin(phx), size.height / 2.0 + ay * std::sin(phy)};
  const double vx = ax * wx * std::cos(phx);  // pixels per frame
  const double vy = ay * wy * std::cos(phy);
  view.angle_rad = deg_to_rad(p.rotation_start_deg + p.rotation_rate_deg_per_frame * t);
  view.scale = p.scale_start * std::pow(p.scale_end / p.scale_start, u);
  view.illumination =
      p.illumination_start + (p.illumination_end - p.illumination_start) * std::pow(u, p.illumination_exponent);
  if (p.illumination_wave_amplitude > 0.0) {
    view.illumination *= 1.0 + p.illumination_wave_amplitude * triangle_wave(t / p.illumination_wave_period_frames);
  }
  view.blur_px = p.exposure_fraction * std::hypot(vx, vy) + p.camera_shake_blur_px;
  view.blur_angle_rad = std::atan2(-vy, vx);  // counter-clockwise on screen (image y points down)
  view.earth_drift_px = p.earth_drift_px_per_frame * t;
  if (p.debris) {
    const double d = deg_to_rad(p.debris_direction_deg);
    const double travelled = p.debris_speed_px_per_frame * t;
    DebrisView debris;
    debris.centre = {p.debris_start_x * size.width + travelled * std::cos(d),
                     p.debris_start_y * size.height - travelled * std::sin(d)};
    debris.angle_rad = kDebrisStartAngle + deg_to_rad(p.debris_rate_deg_per_frame * t);
    view.debris = debris;
  }
  return view;
}

SatelliteRenderer::SatelliteRenderer(const SatelliteSceneParams& params, cv::Size size, std::uint64_t seed)
    : params_(params), size_(size) {
  params_.validate();
  require(size.width >= 1, "satellite renderer size.width", size.width, ">= 1");
  require(size.height >= 1, "satellite renderer size.height", size.height, ">= 1");
  background_ = cv::Mat(size, CV_32F, cv::Scalar(params_.background_level));
  cv::RNG rng = sim::make_rng(seed, sim::kStars);
  for (int i = 0; i < params_.star_count; ++i) {
    const double sx = rng.uniform(0.0, double(size.width));
    const double sy = rng.uniform(0.0, double(size.height));
    const double peak = params_.star_max_radiance * rng.uniform(kStarMinFraction, 1.0);
    const int px = static_cast<int>(std::floor(sx));
    const int py = static_cast<int>(std::floor(sy));
    for (int y = std::max(0, py - 1); y <= std::min(size.height - 1, py + 1); ++y) {
      for (int x = std::max(0, px - 1); x <= std::min(size.width - 1, px + 1); ++x) {
        const double d2 = (x + 0.5 - sx) * (x + 0.5 - sx) + (y + 0.5 - sy) * (y + 0.5 - sy);
        float& b = background_.at<float>(y, x);
        b = std::min(1.0f, b + static_cast<float>(peak * std::exp(-d2 / (2.0 * kStarSigmaPx * kStarSigmaPx))));
      }
    }
  }

  // The Earth: a disc of radius earth_radius · width whose limb crosses the line from the image centre toward its
  // centre at earth_limb_offset · height/2.
  texture_key_ = sim::mix(seed, sim::kTexture, kCloudKey);
  earth_radius_px_ = params_.earth_radius * size.width;
  const double a = deg_to_rad(params_.earth_direction_deg);
  const double reach = params_.earth_limb_offset * size.height / 2.0 + earth_radius_px_;
  earth_centre_ = {size.width / 2.0 + reach * std::cos(a), size.height / 2.0 - reach * std::sin(a)};
  // cloud_cover → threshold: the (1 − cover) quantile of the cloud noise over a fixed spread of sample points.
  std::vector<double> samples(kCoverSamples);
  for (int i = 0; i < kCoverSamples; ++i) {
    const double x = (i % 64) * 0.377 * params_.cloud_scale_px;
    const double y = (i / 64) * 0.377 * params_.cloud_scale_px;
    samples[static_cast<std::size_t>(i)] = cloud_noise(params_, x, y, texture_key_);
  }
  std::sort(samples.begin(), samples.end());
  if (params_.cloud_cover <= 0.0) {
    cloud_threshold_ = 2.0 + kCloudEdge;  // above the noise's range: no cloud
  } else if (params_.cloud_cover >= 1.0) {
    cloud_threshold_ = -2.0 - kCloudEdge;
  } else {
    const auto k = static_cast<std::size_t>(std::floor((1.0 - params_.cloud_cover) * (kCoverSamples - 1)));
    cloud_threshold_ = samples[k];
  }
}

cv::Mat SatelliteRenderer::render(const SatelliteView& view, cv::RNG& noise) const {
  validate_view(view);
  const SatelliteSceneParams& p = params_;
  const int ss = p.supersampling;
  const double inv_samples = 1.0 / (ss * ss);
  cv::Mat radiance = background_.clone();  // CV_32F, full scale = 1
  const cv::Rect image_rect(0, 0, size_.width, size_.height);

  // --- The Earth: surface and clouds turned by the drift about the Earth's centre, limb haze and airglow. ---
  if (p.earth) {
    const double R = earth_radius_px_;
    const double phi = view.earth_drift_px / R;  // counter-clockwise on screen
    const double c = std::cos(phi);
    const double s = std::sin(phi);
    const double gain = std::pow(view.illumination, p.earth_illumination_exponent);
    const double outer = R + kGlowReach * kGlowPx;
    const Point E = earth_centre_;
    const std::uint64_t key = texture_key_;
    const double threshold = cloud_threshold_;
    cv::parallel_for_(cv::Range(0, size_.height), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        float* out = radiance.ptr<float>(y);
        const double dy = y + 0.5 - E.y;
        if (std::abs(dy) > outer) continue;
        for (int x = 0; x < size_.width; ++x) {
          const double dx = x + 0.5 - E.x;
          const double d = std::hypot(dx, dy);
          const double depth = R - d;  // > 0 inside the disc
          if (depth < -kGlowReach * kGlowPx) continue;
          if (depth < 0.0) {
            out[x] += static_cast<float>(gain * kLimbRadiance * std::exp(depth / kGlowPx));
            continue;
          }
          // Earth-fixed coordinates: the image offset turned back by the drift (screen CCW: y is down).
          const double ex = dx * c - dy * s;
          const double ey = dx * s + dy * c;
          const double surface = earth_surface(p, ex, ey, key, threshold);
          const double haze = std::exp(-depth / kLimbHazePx);
          out[x] = static_cast<float>(gain * (surface * (1.0 - haze) + kLimbRadiance * haze));
        }
      }
    });
  }

  // --- The debris, behind the satellite, drawn sharp. ---
  if (view.debris) {
    const DebrisView& d = *view.debris;
    composite_model(
        radiance, [&p](double mx, double my) { return sample_debris(p, mx, my); }, debris_radius(p), d.centre,
        d.angle_rad, d.scale, view.illumination, ss, 0.0, 0.0);
  }

  // --- The satellite: exact coverage, motion blur, composited. ---
  composite_model(
      radiance, [&p](double mx, double my) { return sample_satellite(p, mx, my); }, satellite_radius(p),
      view.body_centre, view.angle_rad, view.scale, view.illumination, ss, view.blur_px, view.blur_angle_rad);

  // --- The occluder plate, drawn sharp (anti-aliased) over everything. ---
  if (view.occluder) {
    const OccluderView& o = *view.occluder;
    const sim::Polygon corners = sim::rotated_rectangle(o.centre, o.length_px, o.width_px, o.angle_rad);
    double minx = corners[0].x, maxx = corners[0].x, miny = corners[0].y, maxy = corners[0].y;
    for (const Point& pt : corners) {
      minx = std::min(minx, pt.x);
      maxx = std::max(maxx, pt.x);
      miny = std::min(miny, pt.y);
      maxy = std::max(maxy, pt.y);
    }
    const cv::Rect bounds(static_cast<int>(std::floor(minx)), static_cast<int>(std::floor(miny)),
                          static_cast<int>(std::ceil(maxx)) - static_cast<int>(std::floor(minx)) + 1,
                          static_cast<int>(std::ceil(maxy)) - static_cast<int>(std::floor(miny)) + 1);
    const cv::Rect region = bounds & image_rect;
    const double c = std::cos(o.angle_rad);
    const double s = std::sin(o.angle_rad);
    const double gain = view.illumination;
    for (int y = region.y; y < region.y + region.height; ++y) {
      float* out = radiance.ptr<float>(y);
      for (int x = region.x; x < region.x + region.width; ++x) {
        double sum = 0.0;
        int hits = 0;
        for (int j = 0; j < ss; ++j) {
          const double dy = y + (j + 0.5) / ss - o.centre.y;
          for (int i = 0; i < ss; ++i) {
            const double dx = x + (i + 0.5) / ss - o.centre.x;
            const double u = dx * c - dy * s;  // along the long side (cos a, −sin a)
            const double w = dx * s + dy * c;  // across (sin a, cos a)
            if (std::abs(u) <= o.length_px / 2.0 && std::abs(w) <= o.width_px / 2.0) {
              sum += plate_radiance(o, u, w);
              ++hits;
            }
          }
        }
        if (hits > 0) {
          const double a = hits * inv_samples;
          out[x] = static_cast<float>(out[x] * (1.0 - a) + gain * sum * inv_samples);
        }
      }
    }
  }

  // --- Sensor: grey levels, additive Gaussian noise, 8 bits. ---
  radiance *= 255.0;
  if (p.noise_sigma > 0.0) {
    cv::Mat n(size_, CV_32F);
    noise.fill(n, cv::RNG::NORMAL, 0.0, p.noise_sigma);
    radiance += n;
  }
  cv::Mat frame;
  radiance.convertTo(frame, CV_8U);
  return frame;
}

cv::Mat render_satellite(const SatelliteSceneParams& params, const SatelliteView& view, cv::Size size,
                         std::uint64_t seed) {
  cv::RNG noise = sim::make_rng(seed, sim::kSatelliteNoise);
  return SatelliteRenderer(params, size, seed).render(view, noise);
}

void OcclusionSceneParams::validate() const {
  satellite.validate();
  require(occlusion_start_frame >= 2, "occlusion.occlusion_start_frame", occlusion_start_frame,
          ">= 2 (the target must be visible in frame 1)");
  require(occlusion_end_frame >= occlusion_start_frame, "occlusion.occlusion_end_frame", occlusion_end_frame,
          ">= occlusion_start_frame (" + std::to_string(occlusion_start_frame) + ")");
  require(in_range(occluder_speed_px_per_frame, 0.5, 100.0), "occlusion.occluder_speed_px_per_frame",
          occluder_speed_px_per_frame, "in [0.5, 100]");
  require(std::isfinite(occluder_direction_deg), "occlusion.occluder_direction_deg", occluder_direction_deg,
          "finite");
  require(in_range(occluder_width_factor, 1.0, 20.0), "occlusion.occluder_width_factor", occluder_width_factor,
          "in [1, 20]");
  require(in_range(margin_px, 0.0, 100.0), "occlusion.margin_px", margin_px, "in [0, 100]");
  require(occluder_speed_px_per_frame > margin_px, "occlusion.occluder_speed_px_per_frame",
          occluder_speed_px_per_frame,
          "> margin_px (" + std::to_string(margin_px) + ") so that the occlusion is complete for exactly "
          "occlusion_start_frame…occlusion_end_frame");
  require(in_range(occluder_radiance, 0.0, 1.0), "occlusion.occluder_radiance", occluder_radiance, "in [0, 1]");
}

SatelliteView occlusion_view_at(const OcclusionSceneParams& params, int frame, int frame_count, cv::Size size) {
  if (params.occlusion_end_frame >= frame_count) {
    throw Error("occlusion: occlusion_end_frame (" + std::to_string(params.occlusion_end_frame) +
                ") must be < the frame count (" + std::to_string(frame_count) +
                ") so that the target reappears; write more frames or set occlusion_start_frame and "
                "occlusion_end_frame below the frame count");
  }
  SatelliteView view = satellite_view_at(params.satellite, frame, frame_count, size);
  const double direction = deg_to_rad(params.occluder_direction_deg);
  const double spread = std::abs(std::cos(direction)) + std::abs(std::sin(direction));
  // The ROI's largest extent along (and across) the motion during the occlusion; the scale ramp is geometric,
  // hence monotonic, so its extremes are at the window's ends.
  const double scale_max =
      std::max(satellite_view_at(params.satellite, params.occlusion_start_frame, frame_count, size).scale,
               satellite_view_at(params.satellite, params.occlusion_end_frame, frame_count, size).scale);
  const double extent = params.satellite.roi_px * scale_max * spread;
  const double speed = params.occluder_speed_px_per_frame;
  OccluderView o;
  o.length_px = speed * (params.occlusion_end_frame - params.occlusion_start_frame) + extent + 2.0 * params.margin_px;
  o.width_px = std::max(params.occluder_width_factor * extent, extent + 2.0 * params.margin_px);
  o.angle_rad = direction;
  o.radiance = params.occluder_radiance;
  // The plate moves relative to the target, i.e. the ROI centre (which orbits the body centre as it spins).
  const Point target = satellite_roi_centre(params.satellite, view);
  const double mid = (params.occlusion_start_frame + params.occlusion_end_frame) / 2.0;
  const double offset = (frame - mid) * speed;
  o.centre = {target.x + offset * std::cos(direction), target.y - offset * std::sin(direction)};
  view.occluder = o;
  return view;
}

}  // namespace tmtrack
