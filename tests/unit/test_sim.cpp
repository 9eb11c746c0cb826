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

/// The satellite with nothing but the satellite: no noise, no stars, black space.
SatelliteSceneParams clean_satellite() {
  SatelliteSceneParams p;
  p.noise_sigma = 0.0;
  p.star_count = 0;
  p.background_level = 0.0;
  return p;
}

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

TEST(SatelliteScene, TruthCentreAndAngleMatchTheRenderedTarget) {
  // Whole-image moments of a clean render: the centroid is the body centre, the principal axis the panel span.
  for (const double exposure : {0.0, 0.5}) {
    SatelliteSceneParams p = clean_satellite();
    p.exposure_fraction = exposure;
    const auto scene = make_satellite_scene(p, SceneOptions{});
    for (const int f : {1, 37, 120, 233}) {
      const FrameTruth t = scene->truth(f);
      const cv::Moments m = cv::moments(scene->render(f));
      ASSERT_GT(m.m00, 0.0);
      // Moments index pixels from 0; pixel centres are at +0.5 in continuous coordinates (core/box.hpp).
      const double cx = m.m10 / m.m00 + 0.5;
      const double cy = m.m01 / m.m00 + 0.5;
      EXPECT_NEAR(cx, t.centre().x, 0.75) << "frame " << f << " exposure " << exposure;
      EXPECT_NEAR(cy, t.centre().y, 0.75) << "frame " << f << " exposure " << exposure;
      // Image-moment orientation is measured with y down; the truth angle is counter-clockwise on screen.
      const double axis = 0.5 * std::atan2(2.0 * m.mu11, m.mu20 - m.mu02);
      EXPECT_LT(axis_difference(axis, -t.angle_rad), 2.0 * kPi / 180.0) << "frame " << f;
    }
  }
}

TEST(SatelliteScene, DefaultsSpinSeveralTurnsMoveSeveralPixelsAndBrighten) {
  const auto scene = make_scene(SceneKind::satellite, SceneOptions{});  // 300 frames, 640×480
  const int n = scene->options().frames;
  double travelled = 0.0;
  for (int f = 2; f <= n; ++f) travelled += distance(scene->truth(f - 1).centre(), scene->truth(f).centre());
  const double mean_speed = travelled / (n - 1);
  EXPECT_GE(mean_speed, 3.0);
  EXPECT_LE(mean_speed, 8.0);
  const FrameTruth first = scene->truth(1);
  const FrameTruth last = scene->truth(n);
  EXPECT_GE((last.angle_rad - first.angle_rad) / (2.0 * kPi), 3.0);  // ≥ 3 full turns
  EXPECT_LT(first.illumination, 0.5 * last.illumination);            // dark → bright
  EXPECT_DOUBLE_EQ(first.box.width, 48.0);
  EXPECT_DOUBLE_EQ(last.box.width, 48.0);
  for (int f = 1; f <= n; ++f) {
    const FrameTruth t = scene->truth(f);
    EXPECT_TRUE(inside(t.box, scene->options().size)) << "frame " << f;
    EXPECT_DOUBLE_EQ(t.visible_fraction, 1.0);
    EXPECT_GT(t.blur_px, 0.0);
  }
}

TEST(SatelliteScene, ScaleRampScalesBoxAndRenderedArea) {
  SatelliteSceneParams p = clean_satellite();
  p.scale_end = 2.0;
  p.illumination_start = 1.0;
  p.illumination_end = 1.0;
  p.exposure_fraction = 0.0;
  p.rotation_rate_deg_per_frame = 0.0;
  SceneOptions o;
  o.frames = 11;
  const auto scene = make_satellite_scene(p, o);
  EXPECT_DOUBLE_EQ(scene->truth(1).box.width, 48.0);
  EXPECT_NEAR(scene->truth(11).box.width, 96.0, 1e-9);
  EXPECT_NEAR(scene->truth(6).scale, std::sqrt(2.0), 1e-12);  // geometric ramp
  // Total rendered radiance grows with the area: 4× at twice the size.
  const double near_mass = cv::sum(scene->render(11))[0];
  const double far_mass = cv::sum(scene->render(1))[0];
  EXPECT_NEAR(near_mass / far_mass, 4.0, 0.08);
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
  OcclusionSceneParams p;
  p.satellite = clean_satellite();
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
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tmtrack
