// Synthetic scenes: determinism, ground truth against the rendered pixels, scene properties, files and CLI.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tmtrack/camera/ground_plane.hpp"
#include "tmtrack/core/error.hpp"
#include "tmtrack/sim/ground.hpp"
#include "tmtrack/sim/satellite.hpp"
#include "tmtrack/sim/scene_source.hpp"
#include "tmtrack/sim/scenes.hpp"

namespace tmtrack {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

SceneOptions small_options(std::uint64_t seed = 7) {
  SceneOptions o;
  o.frames = 6;
  o.seed = seed;
  o.size = {160, 120};
  return o;
}

/// The satellite with nothing but the satellite: no noise, no stars, no Earth, no debris, black space.
SatelliteSceneParams clean_satellite() {
  SatelliteSceneParams p;
  p.noise_sigma = 0.0;
  p.star_count = 0;
  p.background_level = 0.0;
  p.earth = false;
  p.debris = false;
  return p;
}

/// `p` with every part of the satellite black except those whose radiance is set afterwards.
SatelliteSceneParams dark_parts(SatelliteSceneParams p) {
  p.body_radiance = 0.0;
  p.body_shading = 0.0;
  p.yoke_radiance = 0.0;
  p.boom_radiance = 0.0;
  p.panel_radiance = 0.0;
  p.panel_grid_radiance = 0.0;
  return p;
}

/// Intensity centroid of an image in continuous 0-based coordinates (pixel centres at +0.5, core/box.hpp).
Point centroid(const cv::Mat& image) {
  const cv::Moments m = cv::moments(image);
  return {m.m10 / m.m00 + 0.5, m.m01 / m.m00 + 0.5};
}

/// Where model point (mx, my) lands in the image for a satellite at `body` turned by `angle` at scale 1.
Point model_to_image(const Point& body, double angle, double mx, double my) {
  return {body.x + mx * std::cos(angle) + my * std::sin(angle), body.y - mx * std::sin(angle) + my * std::cos(angle)};
}

/// Normalised cross-correlation of two equal-size patches.
double ncc(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat r;
  cv::matchTemplate(a, b, r, cv::TM_CCOEFF_NORMED);
  return r.at<float>(0, 0);
}

/// Ring statistics around a point (Cai et al. 2015, Section 2.1): on each ring r = 1..R (pixels at rounded distance
/// r), the mean and the spread of the grey values and the mean gradient magnitude (central differences, Eq. (4)–(5)).
/// Each of the three radial profiles is standardised (zero mean, unit variance over the rings), so the descriptor
/// does not change with the illumination gain; it does not change with the in-plane angle by construction.
class RingStatistics {
 public:
  explicit RingStatistics(int radius) : radius_(radius), rings_(static_cast<std::size_t>(radius) + 1) {
    for (int dy = -radius; dy <= radius; ++dy) {
      for (int dx = -radius; dx <= radius; ++dx) {
        const auto r = static_cast<int>(std::lround(std::hypot(dx, dy)));
        if (r >= 1 && r <= radius) rings_[static_cast<std::size_t>(r)].push_back({dx, dy});
      }
    }
  }
  /// Prepares a frame: grey values and gradient magnitudes as float images.
  void set_frame(const cv::Mat& frame) {
    frame.convertTo(grey_, CV_32F);
    cv::Mat gx, gy;
    const cv::Mat kx = (cv::Mat_<float>(1, 3) << -1, 0, 1);
    const cv::Mat ky = (cv::Mat_<float>(3, 1) << -1, 0, 1);
    cv::filter2D(grey_, gx, CV_32F, kx);
    cv::filter2D(grey_, gy, CV_32F, ky);
    cv::magnitude(gx, gy, gradient_);
  }
  [[nodiscard]] std::vector<double> at(int x, int y) const {
    const auto n = static_cast<std::size_t>(radius_);
    std::vector<double> d(3 * n);
    for (std::size_t r = 1; r <= n; ++r) {
      double sum = 0.0, sum2 = 0.0, grad = 0.0;
      for (const cv::Point& o : rings_[r]) {
        const double v = grey_.at<float>(y + o.y, x + o.x);
        sum += v;
        sum2 += v * v;
        grad += gradient_.at<float>(y + o.y, x + o.x);
      }
      const double count = static_cast<double>(rings_[r].size());
      const double mean = sum / count;
      d[r - 1] = mean;
      d[n + r - 1] = std::sqrt(std::max(0.0, sum2 / count - mean * mean));
      d[2 * n + r - 1] = grad / count;
    }
    for (std::size_t b = 0; b < 3; ++b) {
      double mean = 0.0, var = 0.0;
      for (std::size_t i = 0; i < n; ++i) mean += d[b * n + i];
      mean /= static_cast<double>(n);
      for (std::size_t i = 0; i < n; ++i) var += (d[b * n + i] - mean) * (d[b * n + i] - mean);
      const double sd = std::sqrt(var / static_cast<double>(n)) + 1e-9;
      for (std::size_t i = 0; i < n; ++i) d[b * n + i] = (d[b * n + i] - mean) / sd;
    }
    return d;
  }
  /// Similarity in [−1, 1]: the mean of the three profiles' correlations.
  static double similarity(const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
    return s / static_cast<double>(a.size());
  }
  [[nodiscard]] int radius() const { return radius_; }
  [[nodiscard]] cv::Size size() const { return grey_.size(); }

 private:
  int radius_;
  std::vector<std::vector<cv::Point>> rings_;
  cv::Mat grey_, gradient_;
};

bool identical(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  return cv::countNonZero(diff.reshape(1)) == 0;
}

int count_different(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  return cv::countNonZero(diff.reshape(1));
}

/// Angle difference modulo π (an axis has no direction), in [0, π/2].
double axis_difference(double a, double b) {
  double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tmtrack_test_sim_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::vector<std::string> read_lines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<double> split_numbers(const std::string& line) {
  std::vector<double> values;
  std::stringstream ss(line);
  for (std::string item; std::getline(ss, item, ',');) values.push_back(std::stod(item));
  return values;
}

// --- Parameters and options -------------------------------------------------------------------------------

TEST(SimParams, DefaultsValidate) {
  EXPECT_NO_THROW(SatelliteSceneParams{}.validate());
  EXPECT_NO_THROW(OcclusionSceneParams{}.validate());
  EXPECT_NO_THROW(GroundSceneParams{}.validate());
  EXPECT_NO_THROW(SceneOptions{}.validate());
  EXPECT_NO_THROW(WriteOptions{}.validate());
}

TEST(SimParams, InvalidValueIsNamedWithRule) {
  SatelliteSceneParams p;
  p.roi_px = -3.0;
  try {
    p.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("satellite.roi_px"), std::string::npos) << msg;
    EXPECT_NE(msg.find("-3"), std::string::npos) << msg;
    EXPECT_NE(msg.find("in [4, 1000]"), std::string::npos) << msg;
  }
  GroundSceneParams g;
  g.object_height_m = 0.6;  // taller than the camera
  EXPECT_THROW(g.validate(), Error);
  SceneOptions o;
  o.size = {32, 480};
  try {
    o.validate();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.size.width"), std::string::npos) << e.what();
  }
}

TEST(SimParams, UnknownSceneListsKnownOnes) {
  EXPECT_EQ(parse_scene_kind("ground"), SceneKind::ground);
  try {
    (void)parse_scene_kind("mars");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'mars'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("satellite, occlusion, ground"), std::string::npos) << msg;
  }
}

TEST(SimParams, OverridesReachTheScene) {
  const auto scene = make_scene(SceneKind::satellite, small_options(), {{"roi_px", "60"}});
  EXPECT_DOUBLE_EQ(scene->truth(1).box.width, 60.0);
  EXPECT_THROW((void)make_scene(SceneKind::satellite, small_options(), {{"no_such_field", "1"}}), Error);
  // The occlusion must end before the last frame, or the target never reappears.
  EXPECT_THROW((void)make_scene(SceneKind::occlusion, small_options()), Error);
}

// --- Determinism ---------------------------------------------------------------------------------------------

TEST(SimDeterminism, SameSeedSameBytesOtherSeedDiffers) {
  for (const SceneKind kind : {SceneKind::satellite, SceneKind::ground}) {
    const auto a = make_scene(kind, small_options(7));
    const auto b = make_scene(kind, small_options(7));
    const auto c = make_scene(kind, small_options(8));
    for (const int f : {1, 4}) {
      const cv::Mat fa = a->render(f);
      EXPECT_TRUE(identical(fa, b->render(f))) << to_string(kind) << " frame " << f;
      EXPECT_GT(count_different(fa, c->render(f)), 100) << to_string(kind) << " frame " << f;
    }
    // Frames can be rendered in any order.
    EXPECT_TRUE(identical(a->render(2), b->render(2))) << to_string(kind);
  }
  OcclusionSceneParams occ;
  occ.occlusion_start_frame = 2;
  occ.occlusion_end_frame = 3;
  const auto a = make_occlusion_scene(occ, small_options(3));
  const auto b = make_occlusion_scene(occ, small_options(3));
  EXPECT_TRUE(identical(a->render(3), b->render(3)));
}

// --- Satellite ----------------------------------------------------------------------------------------------

TEST(SatelliteScene, TruthCentreIsTheRenderedSpanRoot) {
  // Three clean renders of the same frame, each with one part lit: the body (its centroid is the spin centre), the
  // yoke (its centroid is known from the trapezoid's geometry) and the whole satellite (its principal axis is the
  // span: the model is mirror-symmetric about it). The truth must sit where the model puts the ROI part.
  for (const double exposure : {0.0, 0.5}) {
    SatelliteSceneParams p = clean_satellite();
    p.exposure_fraction = exposure;
    SatelliteSceneParams body_only = dark_parts(p);
    body_only.body_radiance = 1.0;
    SatelliteSceneParams yoke_only = dark_parts(p);
    yoke_only.yoke_radiance = 1.0;
    const auto whole = make_satellite_scene(p, SceneOptions{});
    const auto body = make_satellite_scene(body_only, SceneOptions{});
    const auto yoke = make_satellite_scene(yoke_only, SceneOptions{});
    // Centroid of the yoke along the span: a trapezoid of widths a (at the body face) and b (at the panel) and
    // length L has its centroid at L (a + 2b) / (3 (a + b)) from the narrow end.
    const double a = p.yoke_root_width_px, b = p.yoke_width_px, L = p.yoke_length_px;
    const double yoke_x = p.body_size_px / 2.0 + L * (a + 2.0 * b) / (3.0 * (a + b));
    for (const int f : {1, 37, 120, 233}) {
      const FrameTruth t = whole->truth(f);
      const Point spin = centroid(body->render(f));
      EXPECT_NEAR(distance(spin, satellite_view_at(p, f, 300, {640, 480}).body_centre), 0.0, 0.2) << "frame " << f;
      const Point roi = model_to_image(spin, t.angle_rad, p.roi_offset_x_px, p.roi_offset_y_px);
      EXPECT_LT(distance(t.centre(), roi), 0.5) << "frame " << f << " exposure " << exposure;
      const Point yoke_seen = centroid(yoke->render(f));
      EXPECT_LT(distance(yoke_seen, model_to_image(spin, t.angle_rad, yoke_x, 0.0)), 0.5) << "frame " << f;
      EXPECT_LT(distance(yoke_seen, t.centre()), 1.5) << "frame " << f;  // the ROI is centred on the yoke
      // The orbit: the truth centre is 27 px from the spin centre, on the yoke's side.
      EXPECT_NEAR(distance(t.centre(), spin), 27.0, 0.5) << "frame " << f;
      const cv::Moments m = cv::moments(whole->render(f));
      // Image-moment orientation is measured with y down; the truth angle is counter-clockwise on screen.
      const double axis = 0.5 * std::atan2(2.0 * m.mu11, m.mu20 - m.mu02);
      EXPECT_LT(axis_difference(axis, -t.angle_rad), 2.0 * kPi / 180.0) << "frame " << f;
    }
  }
}

TEST(SatelliteScene, RoiPartIsAsymmetricAndNotCopiedByTheOtherRoot) {
  // Clean renders with the ROI centre held at one pixel: the content turns with the satellite (nothing
  // rotation-symmetric at the centre), and the other span root, turned to the same side, is no copy of it.
  const SatelliteSceneParams p = clean_satellite();
  const cv::Size size{320, 240};
  const SatelliteRenderer renderer(p, size, 1);
  cv::RNG unused;
  const Point here{160.0, 120.0};
  // The 48×48 patch centred on `here` when model point (offset, 0) is there and the satellite is at `deg`.
  const auto patch = [&](double deg, double offset) {
    SatelliteView v;
    v.angle_rad = deg * kPi / 180.0;
    const Point at_origin = model_to_image({0.0, 0.0}, v.angle_rad, offset, 0.0);
    v.body_centre = {here.x - at_origin.x, here.y - at_origin.y};
    return renderer.render(v, unused)(cv::Rect(136, 96, 48, 48)).clone();
  };
  const cv::Mat reference = patch(0.0, p.roi_offset_x_px);
  EXPECT_GT(ncc(reference, patch(4.0, p.roi_offset_x_px)), 0.8);  // one frame of spin: still alike
  for (const double deg : {45.0, 90.0, 180.0, 270.0}) {
    EXPECT_LT(ncc(reference, patch(deg, p.roi_offset_x_px)), 0.3) << deg << "°";
  }
  // The other root (body face at −22, a 30 px boom, its panel at −52), turned by 180° so that it points the same
  // way, at every offset from the body face to the boom's middle: alike (a body edge against a dark side; measured
  // at most 0.81), never a copy.
  double best_other = -1.0;
  for (double offset = -20.0; offset >= -40.0; offset -= 1.0) {
    best_other = std::max(best_other, ncc(reference, patch(180.0, offset)));
  }
  EXPECT_LT(best_other, 0.85);
}

TEST(SatelliteScene, DefaultsSpinSeveralTurnsMoveSeveralPixelsAndBrighten) {
  const auto scene = make_scene(SceneKind::satellite, SceneOptions{});  // 300 frames, 640×480
  const SatelliteSceneParams p;
  const int n = scene->options().frames;
  double travelled = 0.0;
  for (int f = 2; f <= n; ++f) travelled += distance(scene->truth(f - 1).centre(), scene->truth(f).centre());
  const double mean_speed = travelled / (n - 1);
  EXPECT_GE(mean_speed, 3.0);
  EXPECT_LE(mean_speed, 8.0);
  const FrameTruth first = scene->truth(1);
  const FrameTruth last = scene->truth(n);
  EXPECT_GE((last.angle_rad - first.angle_rad) / (2.0 * kPi), 3.0);  // ≥ 3 full turns
  EXPECT_LE(first.illumination, 0.25);                               // a dark start …
  EXPECT_DOUBLE_EQ(last.illumination, 1.0);                          // … ending bright
  EXPECT_DOUBLE_EQ(first.box.width, 48.0);
  EXPECT_DOUBLE_EQ(last.box.width, 48.0);
  for (int f = 1; f <= n; ++f) {
    const FrameTruth t = scene->truth(f);
    const SatelliteView v = satellite_view_at(p, f, n, scene->options().size);
    EXPECT_TRUE(inside(t.box, scene->options().size)) << "frame " << f;
    EXPECT_DOUBLE_EQ(t.visible_fraction, 1.0);
    EXPECT_GT(t.blur_px, 0.0);
    // The ROI centre orbits the spin centre at 27 px, turning with the satellite.
    EXPECT_NEAR(distance(t.centre(), v.body_centre), 27.0, 1e-9) << "frame " << f;
    const double direction = std::atan2(-(t.centre().y - v.body_centre.y), t.centre().x - v.body_centre.x);
    EXPECT_NEAR(std::remainder(direction - t.angle_rad, 2.0 * kPi), 0.0, 1e-9) << "frame " << f;
  }
}

TEST(SatelliteScene, DarkPhaseIsDarkButTheTargetKeepsItsContrast) {
  // Frame 1 of the default scene (illumination 0.25, over the Earth): nothing is brighter than grey level 90, yet
  // the body and the panel inside the ROI differ by more than 6σ of the sensor noise.
  const SatelliteSceneParams p;
  const SceneOptions o;
  const cv::Mat frame = make_satellite_scene(p, o)->render(1);
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(frame, &lo, &hi);
  EXPECT_LT(hi, 90.0);
  const cv::Rect roi = make_satellite_scene(p, o)->truth(1).box.to_rect();
  SatelliteSceneParams body_only = dark_parts(clean_satellite());
  body_only.body_radiance = 1.0;
  body_only.illumination_start = 1.0;
  SatelliteSceneParams panel_only = dark_parts(clean_satellite());
  panel_only.panel_radiance = 1.0;
  panel_only.panel_grid_radiance = 1.0;
  panel_only.illumination_start = 1.0;
  // Pixels fully covered by one part (coverage ≥ 0.99 in its clean render).
  const cv::Mat body_mask = make_satellite_scene(body_only, o)->render(1)(roi) >= 253;
  const cv::Mat panel_mask = make_satellite_scene(panel_only, o)->render(1)(roi) >= 253;
  ASSERT_GT(cv::countNonZero(body_mask), 300);
  ASSERT_GT(cv::countNonZero(panel_mask), 200);
  const double body_level = cv::mean(frame(roi), body_mask)[0];
  const double panel_level = cv::mean(frame(roi), panel_mask)[0];
  EXPECT_GT(body_level - panel_level, 6.0 * p.noise_sigma) << body_level << " vs " << panel_level;
}

TEST(SatelliteScene, FixedTemplateLosesTheSpinningTargetRingStatisticsDoNot) {
  // The point of the scene (Cai et al. 2015, Section 4.3.2): a fixed, unrotated template matched by whole-frame
  // NCC loses the spinning ROI to clutter, while the ROI's ring statistics from frame 1 still single it out.
  // Twelve frames, one every 25, none within 40° of the template's orientation.
  const auto scene = make_scene(SceneKind::satellite, SceneOptions{});  // seed 1, 640×480, 300 frames
  const cv::Mat first = scene->render(1);
  const FrameTruth t1 = scene->truth(1);
  const cv::Mat templ = first(t1.box.to_rect()).clone();
  RingStatistics rings(23);
  rings.set_frame(first);
  const auto cell = [](double v) { return static_cast<int>(std::floor(v)); };
  const std::vector<double> reference = rings.at(cell(t1.centre().x), cell(t1.centre().y));
  int ncc_lost = 0, rings_found = 0, frames = 0;
  for (int f = 13; f <= 300; f += 25) {
    const FrameTruth t = scene->truth(f);
    const double turned = std::remainder(t.angle_rad - t1.angle_rad, 2.0 * kPi);
    if (std::abs(turned) < 40.0 * kPi / 180.0) continue;
    ++frames;
    const cv::Mat frame = scene->render(f);
    cv::Mat response;
    cv::matchTemplate(frame, templ, response, cv::TM_CCOEFF_NORMED);
    cv::Point best;
    cv::minMaxLoc(response, nullptr, nullptr, nullptr, &best);
    const Point found{best.x + templ.cols / 2.0, best.y + templ.rows / 2.0};
    if (distance(found, t.centre()) > 20.0) ++ncc_lost;
    // Ring statistics: the best score within 2 px of the truth against the best on a 4-px grid elsewhere
    // (farther than 16 px).
    rings.set_frame(frame);
    const int tx = cell(t.centre().x), ty = cell(t.centre().y), r = rings.radius();
    double at_truth = -1.0, elsewhere = -1.0;
    for (int y = ty - 2; y <= ty + 2; ++y) {
      for (int x = tx - 2; x <= tx + 2; ++x) {
        at_truth = std::max(at_truth, RingStatistics::similarity(reference, rings.at(x, y)));
      }
    }
    for (int y = r + 1; y < frame.rows - r - 1; y += 4) {
      for (int x = r + 1; x < frame.cols - r - 1; x += 4) {
        if (std::hypot(x - tx, y - ty) <= 16.0) continue;
        elsewhere = std::max(elsewhere, RingStatistics::similarity(reference, rings.at(x, y)));
      }
    }
    if (at_truth > elsewhere) ++rings_found;
  }
  ASSERT_GE(frames, 9);
  EXPECT_GE(ncc_lost, frames - 1) << "of " << frames;
  EXPECT_GE(rings_found, frames - 1) << "of " << frames;
}

TEST(SatelliteScene, EarthLimbCloudsAndDebrisLieBehindTheSatellite) {
  SatelliteSceneParams p;
  p.noise_sigma = 0.0;
  p.star_count = 0;
  const cv::Size size{640, 480};
  const SatelliteRenderer with_earth(p, size, 2);
  SatelliteSceneParams no_earth_p = p;
  no_earth_p.earth = false;
  const SatelliteRenderer no_earth(no_earth_p, size, 2);
  cv::RNG unused;
  SatelliteView away;  // the satellite far outside the image
  away.body_centre = {-1000.0, -1000.0};
  const cv::Mat earth = with_earth.render(away, unused);
  const cv::Mat space = no_earth.render(away, unused);
  // Depth of each pixel centre below the limb (negative above it).
  const Point c = with_earth.earth_centre();
  const double radius = with_earth.earth_radius_px();
  EXPECT_NEAR(radius, 2.0 * 640.0, 1e-9);
  cv::Mat depth(size, CV_64F);
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) depth.at<double>(y, x) = radius - std::hypot(x + 0.5 - c.x, y + 0.5 - c.y);
  }
  const cv::Mat deep = depth > 40.0, high = depth < -40.0;
  // The Earth covers part of the frame (its limb crosses it) and hides the space behind it; far above the limb
  // the frame is untouched.
  const double covered = cv::countNonZero(depth > 0.0) / static_cast<double>(size.area());
  EXPECT_GT(covered, 0.3);
  EXPECT_LT(covered, 0.6);
  cv::Mat changed = earth != space;
  EXPECT_EQ(cv::countNonZero(changed & high), 0);
  EXPECT_GT(cv::countNonZero(changed & deep), 0.99 * cv::countNonZero(deep));
  // Ocean and cloud: both dark and bright surface, with structure at the target's scale.
  double darkest = 0.0, brightest = 0.0;
  cv::minMaxLoc(earth, &darkest, &brightest, nullptr, nullptr, deep);
  EXPECT_LT(darkest, 0.10 * 255.0);
  EXPECT_GT(brightest, 0.30 * 255.0);
  // Drift: the clouds move, the limb stays.
  SatelliteView drifted = away;
  drifted.earth_drift_px = 60.0;
  changed = with_earth.render(drifted, unused) != earth;
  EXPECT_GT(cv::countNonZero(changed & deep), 0.5 * cv::countNonZero(deep));
  EXPECT_EQ(cv::countNonZero(changed & (depth < 0.0)), 0);
  // The Earth is lit like the satellite (earth_illumination_exponent 1): a quarter of the light, a quarter of the
  // radiance.
  SatelliteView dim = away;
  dim.illumination = 0.25;
  const double ratio = cv::mean(with_earth.render(dim, unused), deep)[0] / cv::mean(earth, deep)[0];
  EXPECT_NEAR(ratio, 0.25, 0.01);

  // The debris is drawn behind the satellite: half under the body, it changes nothing inside the body, but shows
  // around it.
  SatelliteView sat;
  sat.body_centre = {320.0, 120.0};
  sat.angle_rad = 0.3;
  SatelliteView both = sat;
  both.debris = DebrisView{{320.0, 145.0}, 1.0, 1.0};
  const cv::Mat plain = no_earth.render(sat, unused);
  const cv::Mat with_debris = no_earth.render(both, unused);
  const cv::Mat body_inside = with_debris(cv::Rect(306, 106, 28, 28)) != plain(cv::Rect(306, 106, 28, 28));
  EXPECT_EQ(cv::countNonZero(body_inside), 0);
  EXPECT_GT(cv::countNonZero(with_debris != plain), 200);
  // In the batch scene the debris drifts slowly and tumbles.
  const SatelliteView v1 = satellite_view_at(p, 1, 300, size);
  const SatelliteView v101 = satellite_view_at(p, 101, 300, size);
  ASSERT_TRUE(v1.debris && v101.debris);
  EXPECT_NEAR(distance(v1.debris->centre, v101.debris->centre), 100.0 * p.debris_speed_px_per_frame, 1e-9);
  EXPECT_NEAR(v101.debris->angle_rad - v1.debris->angle_rad, 100.0 * p.debris_rate_deg_per_frame * kPi / 180.0,
              1e-12);
  EXPECT_NEAR(v101.earth_drift_px - v1.earth_drift_px, 100.0 * p.earth_drift_px_per_frame, 1e-9);
}

TEST(SatelliteScene, ScaleRampScalesBoxOrbitAndRenderedArea) {
  SatelliteSceneParams p = clean_satellite();
  p.scale_end = 2.0;
  p.illumination_start = 1.0;
  p.illumination_end = 1.0;
  p.exposure_fraction = 0.0;
  p.rotation_rate_deg_per_frame = 0.0;
  p.rotation_start_deg = 17.0;  // grid lines off the pixel grid, so 3×3 samples measure their coverage fairly
  SceneOptions o;
  o.frames = 11;
  const auto scene = make_satellite_scene(p, o);
  EXPECT_DOUBLE_EQ(scene->truth(1).box.width, 48.0);
  EXPECT_NEAR(scene->truth(11).box.width, 96.0, 1e-9);
  EXPECT_NEAR(scene->truth(6).scale, std::sqrt(2.0), 1e-12);  // geometric ramp
  // The ROI's offset from the spin centre scales too.
  EXPECT_NEAR(distance(scene->truth(11).centre(), satellite_view_at(p, 11, 11, o.size).body_centre), 54.0, 1e-9);
  // Total rendered radiance grows with the area: 4× at twice the size.
  const double near_mass = cv::sum(scene->render(11))[0];
  const double far_mass = cv::sum(scene->render(1))[0];
  EXPECT_NEAR(near_mass / far_mass, 4.0, 0.08);
}

// --- Conditions ---------------------------------------------------------------------------------------------

SceneOptions condition_options(SceneCondition condition, int frames = 300) {
  SceneOptions o;
  o.frames = frames;
  o.condition = condition;
  return o;
}

TEST(SceneConditions, NamesParseNoneIsTheDefaultAndOverridesComeAfterThePreset) {
  for (const std::string_view name : enum_names<SceneCondition>()) {
    EXPECT_EQ(to_string(parse_scene_condition(name)), name);
  }
  try {
    (void)parse_scene_condition("fog");
    ADD_FAILURE() << "an unknown condition must throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("known conditions: none, illumination, scale, blur, noise"),
              std::string::npos)
        << e.what();
  }
  // `none` is the scene as it always was: same pixels, same truth.
  const auto plain = make_scene(SceneKind::satellite, small_options());
  SceneOptions none = small_options();
  none.condition = SceneCondition::none;
  const auto same = make_scene(SceneKind::satellite, none);
  for (const int f : {1, 6}) {
    EXPECT_TRUE(identical(plain->render(f), same->render(f)));
    EXPECT_EQ(plain->truth(f).box, same->truth(f).box);
  }
  // The preset comes first, so an explicit override wins; the rest of the preset stays.
  SceneOptions noisy = small_options();
  noisy.condition = SceneCondition::noise;
  const auto overridden = make_scene(SceneKind::satellite, noisy, {{"noise_sigma", "7"}, {"earth", "true"}});
  const auto value_of = [&](std::string_view name) {
    for (const ParamEntry& e : overridden->params()) {
      if (e.name == name) return e.value;
    }
    return std::string("?");
  };
  EXPECT_EQ(value_of("noise_sigma"), "7");
  EXPECT_EQ(value_of("earth"), "true");
  EXPECT_EQ(value_of("debris"), "false");
  EXPECT_EQ(value_of("illumination_start"), "1");
  // Conditions belong to the satellite scenes; the occlusion scene takes them too.
  SceneOptions ground = small_options();
  ground.condition = SceneCondition::blur;
  EXPECT_THROW((void)make_scene(SceneKind::ground, ground), Error);
  SceneOptions occlusion = condition_options(SceneCondition::blur, 200);
  EXPECT_GT(make_scene(SceneKind::occlusion, occlusion)->truth(2).blur_px, 10.0);
  // Deterministic like every scene.
  SceneOptions flicker = small_options(4);
  flicker.condition = SceneCondition::illumination;
  EXPECT_TRUE(identical(make_scene(SceneKind::satellite, flicker)->render(3),
                        make_scene(SceneKind::satellite, flicker)->render(3)));
}

TEST(SceneConditions, IlluminationFlickersAndTheBodyClipsAt255OverBlackSpace) {
  const auto scene = make_scene(SceneKind::satellite, condition_options(SceneCondition::illumination));
  double lowest = 10.0, highest = 0.0;
  int crossings = 0;  // times the gain passes 1 upward: one per 100-frame period
  for (int f = 1; f <= 300; ++f) {
    const FrameTruth t = scene->truth(f);
    lowest = std::min(lowest, t.illumination);
    highest = std::max(highest, t.illumination);
    if (f > 1 && scene->truth(f - 1).illumination < 1.0 && t.illumination >= 1.0) ++crossings;
    EXPECT_DOUBLE_EQ(t.visible_fraction, 1.0) << "frame " << f;
  }
  EXPECT_NEAR(lowest, 0.55, 1e-12);
  EXPECT_NEAR(highest, 1.45, 1e-12);
  EXPECT_EQ(crossings, 2);  // up through 1 at frames 101 and 201 (frame 1 starts there)
  EXPECT_DOUBLE_EQ(scene->truth(1).illumination, 1.0);  // initialised at the nominal exposure
  EXPECT_DOUBLE_EQ(scene->truth(26).illumination, 1.45);
  EXPECT_DOUBLE_EQ(scene->truth(76).illumination, 0.55);
  for (const ParamEntry& e : scene->params()) {
    if (e.name == "earth" || e.name == "debris") {
      EXPECT_EQ(e.value, "false") << e.name;
    }
    if (e.name == "noise_sigma") {
      EXPECT_EQ(e.value, "5") << e.name;
    }
  }

  // Bright phase (gain 1.45): the body inside the truth box saturates at 255 — clipped, not wrapped round (a wrap
  // would leave the brightest part of the model near 0).
  const cv::Rect image_rect(0, 0, 640, 480);
  const FrameTruth bright = scene->truth(26);
  const cv::Mat frame = scene->render(26);
  const cv::Rect box = bright.box.to_rect() & image_rect;
  const int saturated = cv::countNonZero(frame(box) == 255);
  EXPECT_GT(saturated, 200) << "pixels at 255 in the box";
  const SatelliteView view = satellite_view_at(SatelliteSceneParams{}, 26, 300, {640, 480});
  const cv::Rect body_core(static_cast<int>(view.body_centre.x) - 6, static_cast<int>(view.body_centre.y) - 6, 12, 12);
  double core_min = 0.0;
  cv::minMaxLoc(frame(body_core), &core_min);
  EXPECT_GT(core_min, 230.0);
  // Dark phase (0.55): nothing clips; the body is about 0.55 of its nominal grey level.
  const cv::Mat dark = scene->render(76);
  EXPECT_EQ(cv::countNonZero(dark(scene->truth(76).box.to_rect() & image_rect) == 255), 0);
  // The default scene never clips in the box even at its brightest (the last frame, gain 1).
  const auto plain = make_scene(SceneKind::satellite, condition_options(SceneCondition::none));
  EXPECT_EQ(cv::countNonZero(plain->render(300)(plain->truth(300).box.to_rect() & image_rect) == 255), 0);
}

TEST(SceneConditions, ScaleGoesFromHalfToTwiceTheBoxFollowsAndStaysInTheFrame) {
  for (const auto& [size, frames] : {std::pair{cv::Size(640, 480), 300}, std::pair{cv::Size(640, 480), 180},
                                     std::pair{cv::Size(1280, 960), 300}}) {
    SceneOptions o = condition_options(SceneCondition::scale, frames);
    o.size = size;
    const auto scene = make_scene(SceneKind::satellite, o);
    EXPECT_NEAR(scene->truth(1).scale, 0.5, 1e-12);
    EXPECT_NEAR(scene->truth(frames).scale, 2.0, 1e-12);
    double previous = 0.0;
    for (int f = 1; f <= frames; ++f) {
      const FrameTruth t = scene->truth(f);
      EXPECT_GT(t.scale, previous) << "frame " << f;
      previous = t.scale;
      EXPECT_NEAR(t.box.width, 48.0 * t.scale, 1e-9) << "frame " << f;
      EXPECT_NEAR(t.box.height, 48.0 * t.scale, 1e-9) << "frame " << f;
      EXPECT_DOUBLE_EQ(t.visible_fraction, 1.0) << size << " " << frames << " frames, frame " << f;
    }
  }
  // The rendered satellite follows: 16× the radiance at 4× the size (no noise, no stars).
  const auto clean = make_scene(SceneKind::satellite, condition_options(SceneCondition::scale),
                                {{"noise_sigma", "0"}, {"star_count", "0"}, {"background_level", "0"}});
  EXPECT_NEAR(cv::sum(clean->render(300))[0] / cv::sum(clean->render(1))[0], 16.0, 0.5);
}

TEST(SceneConditions, BlurIsAbove10PxInEveryFrameAndSoftensTheTarget) {
  const auto scene = make_scene(SceneKind::satellite, condition_options(SceneCondition::blur));
  const auto plain = make_scene(SceneKind::satellite, condition_options(SceneCondition::none));
  double shortest = 1e9, longest = 0.0;
  for (int f = 1; f <= 300; ++f) {
    shortest = std::min(shortest, scene->truth(f).blur_px);
    longest = std::max(longest, scene->truth(f).blur_px);
    EXPECT_NEAR(scene->truth(f).blur_px, 2.0 * plain->truth(f).blur_px + 10.0, 1e-9) << "frame " << f;
  }
  EXPECT_GT(shortest, 11.0);  // measured 11.47 at 640×480
  EXPECT_LT(longest, 19.0);   // measured 18.00
  // In the pixels: the edges inside the box carry much less gradient energy than in the same frame without blur
  // (measured 0.33 and 0.16 of it).
  const auto sharp = make_scene(SceneKind::satellite, condition_options(SceneCondition::blur),
                                {{"exposure_fraction", "0"}, {"camera_shake_blur_px", "0"}, {"noise_sigma", "0"}});
  const auto blurred = make_scene(SceneKind::satellite, condition_options(SceneCondition::blur), {{"noise_sigma", "0"}});
  const auto edge_energy = [](const cv::Mat& patch) {
    cv::Mat gx, gy;
    cv::Sobel(patch, gx, CV_32F, 1, 0);
    cv::Sobel(patch, gy, CV_32F, 0, 1);
    return cv::norm(gx, cv::NORM_L2SQR) + cv::norm(gy, cv::NORM_L2SQR);  // a blur spreads edges: less energy
  };
  for (const int f : {40, 150}) {
    const cv::Rect box = scene->truth(f).box.to_rect() & cv::Rect(0, 0, 640, 480);
    const double ratio = edge_energy(blurred->render(f)(box)) / edge_energy(sharp->render(f)(box));
    EXPECT_LT(ratio, 0.4) << "frame " << f;
    RecordProperty("blur_energy_ratio_frame_" + std::to_string(f), std::to_string(ratio));
  }
}

TEST(SceneConditions, NoiseHasSigma12GreyLevels) {
  const auto noisy = make_scene(SceneKind::satellite, condition_options(SceneCondition::noise));
  const auto clean = make_scene(SceneKind::satellite, condition_options(SceneCondition::noise), {{"noise_sigma", "0"}});
  const auto plain = make_scene(SceneKind::satellite, condition_options(SceneCondition::none));
  const auto plain_clean = make_scene(SceneKind::satellite, condition_options(SceneCondition::none),
                                      {{"noise_sigma", "0"}});
  // The noise is the difference to the clean frame, measured where neither 0 nor 255 clips it: on the body, the
  // yoke and the panels' grid (grey levels 50–205).
  const auto measured_sigma = [](const cv::Mat& frame, const cv::Mat& clean_frame) {
    double sum = 0.0, sum2 = 0.0;
    int n = 0;
    for (int y = 0; y < frame.rows; ++y) {
      for (int x = 0; x < frame.cols; ++x) {
        const int c = clean_frame.at<std::uint8_t>(y, x);
        if (c < 50 || c > 205) continue;
        const double d = frame.at<std::uint8_t>(y, x) - c;
        sum += d;
        sum2 += d * d;
        ++n;
      }
    }
    EXPECT_GT(n, 1500);
    const double mean = sum / n;
    return std::sqrt(sum2 / n - mean * mean);
  };
  for (const int f : {1, 200}) {
    EXPECT_NEAR(measured_sigma(noisy->render(f), clean->render(f)), 12.0, 0.6) << "frame " << f;
  }
  EXPECT_NEAR(measured_sigma(plain->render(300), plain_clean->render(300)), 3.0, 0.3);
}

TEST(SceneConditions, SynthSourceTakesTheConditionLikeTheScene) {
  SceneOptions o = small_options(5);
  o.condition = SceneCondition::illumination;
  const auto scene = make_scene(SceneKind::satellite, o, {{"noise_sigma", "2"}});
  // Parameters before the condition in the query: the condition still comes first.
  Sequence seq = open_scene_spec("synth:satellite?noise_sigma=2&frames=6&seed=5&size=160x120&condition=illumination");
  ASSERT_EQ(seq.groundtruth.size(), 6u);
  for (int f = 1; f <= 6; ++f) {
    const std::optional<Frame> frame = seq.frames->next();
    ASSERT_TRUE(frame.has_value());
    EXPECT_TRUE(identical(frame->image, scene->render(f))) << "frame " << f;
    EXPECT_EQ(seq.groundtruth[static_cast<std::size_t>(f - 1)], scene->truth(f).box);
  }
  EXPECT_THROW((void)open_scene_spec("synth:satellite?condition=fog"), Error);
}

// --- Occlusion ----------------------------------------------------------------------------------------------

TEST(OcclusionScene, HidesTheTargetForAtLeast25FramesThenReleasesIt) {
  const auto scene = make_scene(SceneKind::occlusion, SceneOptions{});
  const int n = scene->options().frames;
  std::vector<double> visible(static_cast<std::size_t>(n) + 1, 0.0);
  for (int f = 1; f <= n; ++f) visible[static_cast<std::size_t>(f)] = scene->truth(f).visible_fraction;
  int longest = 0, run = 0, run_start = 0, best_start = 0;
  for (int f = 1; f <= n; ++f) {
    if (visible[static_cast<std::size_t>(f)] == 0.0) {
      if (run++ == 0) run_start = f;
      if (run > longest) {
        longest = run;
        best_start = run_start;
      }
    } else {
      run = 0;
    }
  }
  EXPECT_GE(longest, 25);
  EXPECT_EQ(best_start, 120);
  EXPECT_EQ(best_start + longest - 1, 150);
  EXPECT_DOUBLE_EQ(visible[1], 1.0);
  EXPECT_DOUBLE_EQ(visible[static_cast<std::size_t>(n)], 1.0);
  // 1 → 0 → 1: non-increasing before the occlusion, non-decreasing after, partial on both sides of it.
  for (int f = 2; f <= 120; ++f) EXPECT_LE(visible[f], visible[f - 1]) << "frame " << f;
  for (int f = 151; f <= n; ++f) EXPECT_GE(visible[f], visible[f - 1]) << "frame " << f;
  EXPECT_GT(visible[119], 0.0);
  EXPECT_LT(visible[119], 1.0);
  EXPECT_GT(visible[151], 0.0);
  EXPECT_LT(visible[151], 1.0);
  // The OTB box is kept while the target is hidden.
  EXPECT_DOUBLE_EQ(scene->truth(135).box.width, 48.0);
}

TEST(OcclusionScene, TargetPixelsAreReallyHidden) {
  OcclusionSceneParams p;  // default background (Earth, debris), no noise
  p.satellite.noise_sigma = 0.0;
  const cv::Size size{640, 480};
  const SatelliteRenderer renderer(p.satellite, size, 1);
  cv::RNG unused;
  const auto roi_of = [&](const SatelliteView& v) {
    return satellite_roi(p.satellite, v).to_rect() & cv::Rect(cv::Point(0, 0), size);
  };

  // Fully hidden: turning or moving the satellite changes nothing inside the ROI.
  const SatelliteView hidden = occlusion_view_at(p, 135, 300, size);
  ASSERT_DOUBLE_EQ(satellite_visible_fraction(p.satellite, hidden, size), 0.0);
  SatelliteView turned = hidden;
  turned.angle_rad += 1.0;
  turned.scale = 0.8;
  const cv::Rect roi = roi_of(hidden);
  EXPECT_EQ(count_different(renderer.render(hidden, unused)(roi), renderer.render(turned, unused)(roi)), 0);
  // … and so does taking the satellite away altogether.
  SatelliteView gone = hidden;
  gone.body_centre = {-1000.0, -1000.0};
  EXPECT_EQ(count_different(renderer.render(hidden, unused)(roi), renderer.render(gone, unused)(roi)), 0);
  // Without the plate the same ROI shows the satellite.
  SatelliteView bare = hidden;
  bare.occluder.reset();
  EXPECT_GT(cv::norm(renderer.render(hidden, unused)(roi), renderer.render(bare, unused)(roi), cv::NORM_L1) /
                roi.area(),
            10.0);

  // Visible (frame 60): the same change does show in the ROI.
  const SatelliteView seen = occlusion_view_at(p, 60, 300, size);
  ASSERT_DOUBLE_EQ(satellite_visible_fraction(p.satellite, seen, size), 1.0);
  SatelliteView seen_turned = seen;
  seen_turned.angle_rad += 1.0;
  const cv::Rect roi_seen = roi_of(seen);
  EXPECT_GT(count_different(renderer.render(seen, unused)(roi_seen), renderer.render(seen_turned, unused)(roi_seen)),
            100);
}

// --- Ground -------------------------------------------------------------------------------------------------

TEST(GroundScene, BoxHeightFollowsTheGroundPlaneScale) {
  const GroundSceneParams p;
  const cv::Size size{320, 240};
  const int n = 300;
  const GroundCamera cam = ground_camera(p, size);
  EXPECT_NEAR(cam.focal_px, 250.0, 1e-12);  // 500 at 640 px wide
  EXPECT_NEAR(cam.horizon_row(), 120.0 - 250.0 * std::tan(0.2), 1e-12);

  const GroundView v1 = ground_view_at(p, 1, n);
  EXPECT_NEAR(v1.y_m, 2.0, 1e-12);
  EXPECT_NEAR(ground_view_at(p, n, n).y_m, 3.0, 1e-12);
  double farthest = 0.0;
  for (int f = 1; f <= n; ++f) farthest = std::max(farthest, ground_view_at(p, f, n).y_m);
  EXPECT_NEAR(farthest, 10.0, 0.01);

  const Box b1 = ground_object_box(p, v1, size);
  // The bottom edge is the ground contact row: the projection of the front bottom edge.
  EXPECT_NEAR(b1.y + b1.height, cam.project({v1.x_m, v1.y_m - p.object_depth_m / 2.0, 0.0}).y, 1e-9);
  double worst = 0.0;
  for (int f = 2; f <= n; ++f) {
    const Box b = ground_object_box(p, ground_view_at(p, f, n), size);
    const double expected = cam.scale_between_rows(b1.y + b1.height, b.y + b.height);
    worst = std::max(worst, std::abs(b.height / b1.height / expected - 1.0));
  }
  EXPECT_LT(worst, 0.02);
  // At 10 m the box is about a fifth of its size at 2 m.
  const Box far_box = ground_object_box(p, ground_view_at(p, n / 2, n), size);
  EXPECT_NEAR(far_box.height / b1.height, 0.2, 0.03);
}

TEST(GroundScene, RenderedTargetFillsItsTruthBox) {
  GroundSceneParams p;
  p.noise_sigma = 0.0;
  const cv::Size size{320, 240};
  const GroundRenderer renderer(p, size, 5);
  cv::RNG unused;
  const cv::Mat empty = renderer.render({100.0, 5.0}, unused);  // target far out of view
  for (const GroundView v : {GroundView{0.0, 2.0}, GroundView{0.2, 6.0}, GroundView{-0.25, 9.5}}) {
    const cv::Mat frame = renderer.render(v, unused);
    cv::Mat diff, mask;
    cv::absdiff(frame, empty, diff);
    cv::cvtColor(diff, mask, cv::COLOR_BGR2GRAY);
    const cv::Rect changed = cv::boundingRect(mask > 0);
    const Box truth = ground_object_box(p, v, size);
    EXPECT_NEAR(changed.x, truth.x, 1.0) << v.y_m;
    EXPECT_NEAR(changed.y, truth.y, 1.0) << v.y_m;
    EXPECT_NEAR(changed.x + changed.width, truth.x + truth.width, 1.0) << v.y_m;
    EXPECT_NEAR(changed.y + changed.height, truth.y + truth.height, 1.0) << v.y_m;
    EXPECT_DOUBLE_EQ(renderer.visible_fraction(v), 1.0);
    // The target is red: its mean colour inside the box has R well above G and B.
    const cv::Scalar mean = cv::mean(frame(changed));
    EXPECT_GT(mean[2], mean[1] + 40.0) << v.y_m;
    EXPECT_GT(mean[2], mean[0] + 40.0) << v.y_m;
  }
  // Partly out of the image: the visible fraction drops below 1.
  const GroundView edge{-1.3, 2.0};
  const Box edge_box = ground_object_box(p, edge, size);
  ASSERT_LT(edge_box.x, 0.0);
  const double expected = (edge_box.x + edge_box.width) / edge_box.width;  // the front face dominates
  EXPECT_NEAR(renderer.visible_fraction(edge), expected, 0.1);
}

// --- Files and CLI ------------------------------------------------------------------------------------------

TEST(WriteScene, WritesOtbLayoutWithOneBasedBoxes) {
  const fs::path dir = fresh_dir("write");
  SceneOptions o = small_options();
  o.frames = 4;
  o.size = {96, 64};
  const auto scene = make_scene(SceneKind::satellite, o);
  const WriteSummary s = write_scene(*scene, dir);
  EXPECT_EQ(s.frames, 4);
  EXPECT_EQ(s.first_image, dir / "img" / "0001.jpg");
  EXPECT_EQ(s.last_image, dir / "img" / "0004.jpg");
  int images = 0;
  for (const auto& item : fs::directory_iterator(dir / "img")) {
    EXPECT_EQ(item.path().extension(), ".jpg") << item.path();
    ++images;
  }
  EXPECT_EQ(images, 4);
  const cv::Mat img = cv::imread((dir / "img" / "0003.jpg").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(img.cols, 96);
  EXPECT_EQ(img.rows, 64);

  const auto gt = read_lines(dir / "groundtruth_rect.txt");
  ASSERT_EQ(gt.size(), 4u);
  for (int f = 1; f <= 4; ++f) {
    const std::vector<double> v = split_numbers(gt[static_cast<std::size_t>(f - 1)]);
    ASSERT_EQ(v.size(), 4u);
    const Box t = scene->truth(f).box;
    EXPECT_DOUBLE_EQ(v[0], t.x + 1.0);  // 1-based on disk
    EXPECT_DOUBLE_EQ(v[1], t.y + 1.0);
    EXPECT_DOUBLE_EQ(v[2], t.width);
    EXPECT_DOUBLE_EQ(v[3], t.height);
  }
  const auto csv = read_lines(dir / "truth.csv");
  ASSERT_EQ(csv.size(), 5u);
  EXPECT_EQ(csv[0].rfind("frame,cx,cy,angle_deg,scale,visible_fraction", 0), 0u) << csv[0];
  const std::vector<double> row2 = split_numbers(csv[2]);
  EXPECT_DOUBLE_EQ(row2[0], 2.0);
  EXPECT_DOUBLE_EQ(row2[1], scene->truth(2).centre().x);  // 0-based centre
  EXPECT_DOUBLE_EQ(row2[3], 4.0);                          // 4°/frame
  EXPECT_TRUE(fs::exists(dir / "scene.json"));
  for (const auto& item : fs::recursive_directory_iterator(dir)) {
    EXPECT_NE(item.path().extension(), ".partial") << item.path();
  }

  // A shorter rewrite leaves one consistent sequence.
  o.frames = 2;
  const WriteSummary again = write_scene(*make_scene(SceneKind::satellite, o), dir, {ImageFormat::png, 95});
  EXPECT_EQ(again.stale_images_removed, 4);  // 0001–0004.jpg (the format changed)
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "img"), fs::directory_iterator{}), 2);
  EXPECT_TRUE(fs::exists(dir / "img" / "0002.png"));
  EXPECT_EQ(read_lines(dir / "groundtruth_rect.txt").size(), 2u);
  fs::remove_all(dir);
}

TEST(WriteScene, UncreatableFolderNamesThePath) {
  const fs::path dir = fresh_dir("blocked");
  fs::create_directories(dir);
  std::ofstream(dir / "file") << "not a folder";
  const auto scene = make_scene(SceneKind::satellite, small_options());
  try {
    (void)write_scene(*scene, dir / "file" / "out");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "file" / "out").string()), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

int run_cli(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(TMTRACK_CLI) + " " + args + " >" + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(SynthCli, WritesASceneAndRejectsBadInput) {
  const fs::path dir = fresh_dir("cli");
  fs::create_directories(dir);
  const fs::path log = dir / "log.txt";
  ASSERT_EQ(run_cli("synth ground " + (dir / "out").string() + " --frames 2 --size 96x64 --seed 3", log), 0)
      << slurp(log);
  EXPECT_NE(slurp(log).find("wrote ground (2 frames, 96x64, seed 3)"), std::string::npos) << slurp(log);
  EXPECT_TRUE(fs::exists(dir / "out" / "img" / "0002.jpg"));
  EXPECT_EQ(read_lines(dir / "out" / "groundtruth_rect.txt").size(), 2u);

  EXPECT_EQ(run_cli("synth mars " + (dir / "x").string(), log), 1);
  EXPECT_NE(slurp(log).find("known scenes: satellite, occlusion, ground"), std::string::npos) << slurp(log);
  EXPECT_EQ(run_cli("synth satellite " + (dir / "x").string() + " --size 32x32", log), 1);
  EXPECT_NE(slurp(log).find("--size"), std::string::npos) << slurp(log);
  EXPECT_EQ(run_cli("synth satellite " + (dir / "x").string() + " --size 640by480", log), 1);
  EXPECT_EQ(run_cli("synth satellite " + (dir / "x").string() + " --frames 0", log), 1);
  EXPECT_NE(slurp(log).find("--frames must be >= 1"), std::string::npos) << slurp(log);
  EXPECT_EQ(run_cli("synth satellite " + (dir / "x").string() + " --set roi_px=-1 --frames 1", log), 1);
  EXPECT_NE(slurp(log).find("satellite.roi_px"), std::string::npos) << slurp(log);
  EXPECT_FALSE(fs::exists(dir / "x" / "groundtruth_rect.txt"));

  // --condition: the preset, then --set; scene.json names it; an unknown one lists the known ones.
  ASSERT_EQ(run_cli("synth satellite " + (dir / "c").string() +
                        " --frames 2 --size 96x64 --condition illumination --set noise_sigma=1",
                    log),
            0)
      << slurp(log);
  EXPECT_NE(slurp(log).find("wrote satellite, condition illumination (2 frames"), std::string::npos) << slurp(log);
  const std::string json = slurp(dir / "c" / "scene.json");
  EXPECT_NE(json.find("\"condition\": \"illumination\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"illumination_wave_amplitude\": 0.45"), std::string::npos) << json;
  EXPECT_NE(json.find("\"noise_sigma\": 1,"), std::string::npos) << json;
  EXPECT_EQ(read_lines(dir / "c" / "truth.csv")[2].substr(0, 2), "2,");
  EXPECT_EQ(run_cli("synth satellite " + (dir / "x").string() + " --condition fog --frames 1", log), 1);
  EXPECT_NE(slurp(log).find("known conditions: none, illumination, scale, blur, noise"), std::string::npos)
      << slurp(log);
  EXPECT_EQ(run_cli("synth ground " + (dir / "x").string() + " --condition noise --frames 1", log), 1);
  EXPECT_NE(slurp(log).find("not to ground"), std::string::npos) << slurp(log);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tmtrack
