// rtm on the `ground` scene (Mishra et al. 2013, Section III-A, Figure 3): with template resizing the correlation
// peak stays high and the centre error low while the crate recedes from 2 m to 10 m and comes back to 3 m;
// without resizing the peak collapses as the crate shrinks and the track slides off it. Template correction is off
// in both runs, as in Figure 3 (one template). 60 frames at 640×480, rendered without supersampling to keep the
// test fast.
//
// With TMTRACK_PLOT_DIR set, the test also writes the two peak curves per frame to
// $TMTRACK_PLOT_DIR/rtm_resize_peaks.csv and draws them, like the paper's Figure 3, to
// $TMTRACK_PLOT_DIR/rtm_resize_peaks.png (docs/img/rtm_resize_peaks.png was made so).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tmtrack/sim/ground.hpp"
#include "tmtrack/sim/scenes.hpp"
#include "tmtrack/track/rtm.hpp"

namespace tmtrack {
namespace {

constexpr int kFrames = 60;

struct Curves {
  std::vector<double> peak;      // correlation peak per frame (frames 2..kFrames)
  std::vector<double> error;     // centre error per frame, pixels (NaN when no box)
  std::vector<double> distance;  // the crate's ground distance, metres
  int lost_frames = 0;
};

RtmParams ground_params(const Scene& scene, bool resize, bool colour) {
  // The scene's camera: height, tilt and focal length from its parameters, principal point at the image centre.
  const cv::Size size = scene.options().size;
  const GroundCamera camera = ground_camera(GroundSceneParams{}, size);
  RtmParams p;
  p.resize = resize;
  p.colour = colour;
  // The paper's configuration for Figure 3: one template (no correction) in the fixed 2× window, none of our
  // recovery extensions.
  p.correction = false;
  p.recovery_window_scale = 0.0;
  p.reacquire_whole_frame = false;
  p.scale_estimation = false;  // the paper's resizing alone, against none (scale from the image: RtmScale tests)
  p.max_template = 0;            // the paper matches at full resolution
  p.claim_evidence = false;      // and has no notion of loss but the score
  p.lost_without_evidence = false;
  p.camera_height_m = camera.height_m;
  p.camera_tilt_rad = camera.tilt_rad;
  p.focal_px = camera.focal_px;
  p.cx = camera.cx;
  p.cy = camera.cy;
  return p;
}

Curves run(const Scene& scene, const std::vector<cv::Mat>& frames, bool resize, bool colour) {
  auto tracker = create_rtm_tracker(ground_params(scene, resize, colour));
  tracker->init(frames[0], scene.truth(1).box);
  Curves c;
  for (int k = 2; k <= kFrames; ++k) {
    const TrackResult r = tracker->update(frames[k - 1]);
    const FrameTruth t = scene.truth(k);
    c.peak.push_back(r.cost);
    c.error.push_back(r.box ? distance(r.centre(), t.centre()) : std::nan(""));
    c.distance.push_back(t.distance_m);
    c.lost_frames += r.status == Status::lost ? 1 : 0;
  }
  return c;
}

double mean(const std::vector<double>& v, double missing) {
  double s = 0.0;
  for (double x : v) s += std::isfinite(x) ? x : missing;
  return s / static_cast<double>(v.size());
}

/// Figure 3 of the paper: the maximum of each correlation output against the frame number.
void write_plot(const std::filesystem::path& dir, const Curves& with, const Curves& without) {
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir / "rtm_resize_peaks.csv");
    csv << "frame,distance_m,peak_with_resizing,peak_without_resizing,error_with_resizing_px,"
           "error_without_resizing_px\n";
    for (std::size_t i = 0; i < with.peak.size(); ++i) {
      csv << i + 2 << "," << with.distance[i] << "," << with.peak[i] << "," << without.peak[i] << "," << with.error[i]
          << "," << without.error[i] << "\n";
    }
  }
  const int w = 800, h = 420, left = 70, right = 20, top = 40, bottom = 60;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto px = [&](double frame) {
    return left + static_cast<int>(std::lround((frame - 2) / (kFrames - 2) * (w - left - right)));
  };
  const auto py = [&](double peak) { return top + static_cast<int>(std::lround((1.0 - peak) * (h - top - bottom))); };
  const cv::Scalar grid(225, 225, 225), axis(0, 0, 0);
  for (int i = 0; i <= 10; ++i) {
    const double v = i / 10.0;
    cv::line(img, {left, py(v)}, {w - right, py(v)}, grid);
    cv::putText(img, cv::format("%.1f", v), {left - 40, py(v) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis);
  }
  for (int f = 0; f <= kFrames; f += 10) {
    if (f < 2) continue;
    cv::line(img, {px(f), top}, {px(f), h - bottom}, grid);
    cv::putText(img, std::to_string(f), {px(f) - 10, h - bottom + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis);
  }
  cv::rectangle(img, {left, top}, {w - right, h - bottom}, axis);
  const auto curve = [&](const std::vector<double>& v, const cv::Scalar& colour) {
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < v.size(); ++i)
      pts.emplace_back(px(static_cast<double>(i) + 2), py(std::max(v[i], 0.0)));
    cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
  };
  const cv::Scalar blue(200, 90, 20), red(30, 30, 210);
  curve(with.peak, blue);
  curve(without.peak, red);
  cv::putText(img, "rtm, grey NCC, ground scene: correlation peak per frame (crate 2 m -> 10 m -> 3 m)", {left, 25},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, axis, 1, cv::LINE_AA);
  cv::putText(img, "frame", {w / 2 - 20, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, axis, 1, cv::LINE_AA);
  const int legend = w / 2 + 40;  // lower right, below both curves
  cv::line(img, {legend, h - bottom - 40}, {legend + 30, h - bottom - 40}, blue, 2);
  cv::putText(img, "with resizing (every 10 rows)", {legend + 38, h - bottom - 35}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              axis, 1, cv::LINE_AA);
  cv::line(img, {legend, h - bottom - 18}, {legend + 30, h - bottom - 18}, red, 2);
  cv::putText(img, "without resizing", {legend + 38, h - bottom - 13}, cv::FONT_HERSHEY_SIMPLEX, 0.45, axis, 1,
              cv::LINE_AA);
  cv::imwrite((dir / "rtm_resize_peaks.png").string(), img);
}

struct Summary {
  double mean_peak = 0.0;
  double far_peak = 0.0;  // frames where the crate is farther than 6 m (smallest)
  double mean_error = 0.0;
};

Summary summarise(const Curves& c) {
  Summary s;
  s.mean_peak = mean(c.peak, 0.0);
  s.mean_error = mean(c.error, 100.0);  // a frame without a box counts as 100 px
  int far = 0;
  for (std::size_t i = 0; i < c.peak.size(); ++i) {
    if (c.distance[i] < 6.0) continue;
    s.far_peak += c.peak[i];
    ++far;
  }
  s.far_peak /= far;
  return s;
}

TEST(RtmGround, ResizingKeepsHigherPeakAndLowerCentreError) {
  SceneOptions options;
  options.frames = kFrames;  // the crate goes 2 m → 10 m → 3 m over the sequence
  options.seed = 3;
  const auto scene = make_scene(SceneKind::ground, options, {{"supersampling", "1"}});
  std::vector<cv::Mat> frames;
  for (int k = 1; k <= kFrames; ++k) frames.push_back(scene->render(k));

  // Grey NCC, as in the paper's Section III-A experiment (Figure 3).
  const Curves with = run(*scene, frames, true, false);
  const Curves without = run(*scene, frames, false, false);
  const Summary a = summarise(with), b = summarise(without);
  RecordProperty("grey_mean_peak_with_resizing", std::to_string(a.mean_peak));
  RecordProperty("grey_mean_peak_without_resizing", std::to_string(b.mean_peak));
  RecordProperty("grey_far_peak_with_resizing", std::to_string(a.far_peak));
  RecordProperty("grey_far_peak_without_resizing", std::to_string(b.far_peak));
  RecordProperty("grey_mean_error_with_resizing_px", std::to_string(a.mean_error));
  RecordProperty("grey_mean_error_without_resizing_px", std::to_string(b.mean_error));
  EXPECT_GT(a.mean_peak, b.mean_peak + 0.15);
  EXPECT_GT(a.far_peak, b.far_peak + 0.15);
  EXPECT_LT(a.mean_error, 3.0);
  EXPECT_GT(b.mean_error, 10.0 * a.mean_error);
  EXPECT_EQ(with.lost_frames, 0);

  // The same with three-channel colour correlation (the scene is BGR).
  const Summary c = summarise(run(*scene, frames, true, true));
  const Summary d = summarise(run(*scene, frames, false, true));
  RecordProperty("colour_mean_peak_with_resizing", std::to_string(c.mean_peak));
  RecordProperty("colour_mean_peak_without_resizing", std::to_string(d.mean_peak));
  RecordProperty("colour_mean_error_with_resizing_px", std::to_string(c.mean_error));
  RecordProperty("colour_mean_error_without_resizing_px", std::to_string(d.mean_error));
  EXPECT_GT(c.mean_peak, d.mean_peak + 0.1);
  EXPECT_LT(c.mean_error, 3.0);
  EXPECT_GT(d.mean_error, 10.0 * c.mean_error);

  if (const char* dir = std::getenv("TMTRACK_PLOT_DIR")) write_plot(dir, with, without);
}

}  // namespace
}  // namespace tmtrack
